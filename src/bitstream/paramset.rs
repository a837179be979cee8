//! What the face part's low-level FAPs (3..68) and the body part's BAPs share (§1.4, §1.6,
//! §3.3, §4.2): a count, groups with masks, a quantiser step per parameter, range codes and
//! their divisor, the I-frame header up to the range blocks. [`ParamSet`] says how each set
//! does these; [`ParamState`] is the coding state both directions keep for either set, so the
//! parameter loops exist once: the decoder's segment (`decode::param_segment`), the encoder's
//! quantisation (`encode::plan::quantise_params`), range choice (`encode::ranges`) and
//! emission (`encode::emit::param_segment`). FAP-only syntax (FAP 1 and 2: visemes and
//! expressions, mask type 2, the decoder default ranges) extends the face part around them.

use std::marker::PhantomData;

use super::bits::BitWriter;
use super::model::AdaptiveModel;
use super::quant;
use super::settings::MaskTypeChoice;
use super::syntax::{BapRangeBlock, BodyIntraHeader, FaceIntraHeader, GroupMask, MaskType, RangeBlock};
use crate::bap::tables::{bap_label, BqpTable, BAPS, BAP_GROUPS, BAP_PRED_SCALE, NUM_BAPS, NUM_BAP_GROUPS};
use crate::fap::frame::fap_label;
use crate::fap::tables::{group_index_ranges, FAPS, GROUP_START, NUM_FAPS, NUM_FAP_GROUPS};

/// I/P range of one parameter in quantised levels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Ranges {
    /// I max.
    pub i_max: i32,
    /// I min (<= 0).
    pub i_min: i32,
    /// P max.
    pub p_max: i32,
    /// P min (<= 0).
    pub p_min: i32,
}

impl Ranges {
    /// Intra alphabet size.
    pub fn intra_symbols(&self) -> usize {
        (self.i_max - self.i_min + 1).max(1) as usize
    }
    /// Inter alphabet size.
    pub fn inter_symbols(&self) -> usize {
        (self.p_max - self.p_min + 1).max(1) as usize
    }
}

/// One set of parameters coded by the predictive coder: the low-level FAPs or the BAPs.
pub trait ParamSet {
    /// Mask and value entries of a frame (68 FAPs, 296 BAPs).
    const COUNT: usize;
    /// First index coded by the shared loop (FAPs 1 and 2 are the face part's own).
    const FIRST: usize;
    /// The segment's name in errors, traces and hazards ("fap", "bap").
    const SEGMENT: &'static str;
    /// Prefix of the set's messages ("" for FAPs, "BAP " for BAPs).
    const PREFIX: &'static str;
    /// The group masks of an I frame.
    type Groups: Copy + PartialEq + std::fmt::Debug + AsRef<[GroupMask]>;

    /// "FAP 3 open_jaw", "BAP 4 l_hip_flexion" for index `i`.
    fn label(i: usize) -> String;
    /// Quantiser step of index `i` at quantiser `quant` (0 = no quantisation).
    fn step(quant: i32, table: BqpTable, i: usize) -> i32;
    /// The divisor of range limits at quantiser `quant`.
    fn range_scaler(quant: i32) -> i32;
    /// Masked indices from `FIRST` on, in coding order.
    fn coding_order(mask: &[bool]) -> Vec<usize>;
    /// Group masks for `mask` (`interpolate`: bit g-1 for a group whose partial mask is type 2).
    fn group_masks(mask: &[bool], interpolate: u16, choice: MaskTypeChoice) -> Self::Groups;
    /// The I-frame header up to the range blocks, with every range flag set.
    fn write_intra_header(w: &mut BitWriter, quant: u8, groups: &Self::Groups, gender: bool);
    /// One range block: markers at their fixed places, a code for every masked parameter.
    fn write_range_block(w: &mut BitWriter, mask: &[bool], codes: &[u8]);
}

/// The low-level FAPs 3..68 (FAPs 1 and 2 have their own segments).
#[derive(Clone, Copy, Debug)]
pub struct Faps;

/// The 296 BAPs.
#[derive(Clone, Copy, Debug)]
pub struct Baps;

/// Type of one group's mask from its bits and size (compact: 3 full, 0 empty, else 1 or 2).
fn group_mask(bits: u32, size: usize, interpolate: bool, choice: MaskTypeChoice) -> GroupMask {
    let partial = if interpolate { MaskType::Interpolate } else { MaskType::Keep };
    let mask_type = match (choice, bits.count_ones() as usize) {
        (_, 0) => MaskType::None,
        (MaskTypeChoice::Compact, n) if n == size => MaskType::All,
        _ => partial,
    };
    GroupMask { marker: true, mask_type, bits: if mask_type.has_bits() { bits } else { 0 } }
}

impl ParamSet for Faps {
    const COUNT: usize = NUM_FAPS;
    const FIRST: usize = GROUP_START[1];
    const SEGMENT: &'static str = "fap";
    const PREFIX: &'static str = "";
    type Groups = [GroupMask; NUM_FAP_GROUPS];

    fn label(i: usize) -> String {
        fap_label(u8::try_from(i + 1).unwrap_or(u8::MAX))
    }

    fn step(quant: i32, _table: BqpTable, i: usize) -> i32 {
        FAPS.get(i).map_or(0, |f| f.qp) * quant
    }

    fn range_scaler(quant: i32) -> i32 {
        quant::range_scaler(quant)
    }

    fn coding_order(mask: &[bool]) -> Vec<usize> {
        mask.iter().enumerate().skip(Self::FIRST).filter(|(_, &m)| m).map(|(i, _)| i).collect()
    }

    fn group_masks(mask: &[bool], interpolate: u16, choice: MaskTypeChoice) -> Self::Groups {
        let mut groups = [GroupMask::default(); NUM_FAP_GROUPS];
        for (g, (gm, range)) in groups.iter_mut().zip(group_index_ranges()).enumerate() {
            let size = range.len();
            let slice = mask.get(range).unwrap_or_default();
            let bits = slice.iter().enumerate().filter(|(_, &m)| m).fold(0u32, |acc, (k, _)| acc | 1 << k);
            *gm = group_mask(bits, size, interpolate >> g & 1 == 1, choice);
        }
        groups
    }

    fn write_intra_header(w: &mut BitWriter, quant: u8, groups: &Self::Groups, gender: bool) {
        let h = FaceIntraHeader {
            fap_quant: quant,
            groups: *groups,
            gender,
            coding_type: super::syntax::PREDICTIVE_CODING_TYPE,
            range_flags: [true; 4],
            ranges: [None, None, None, None],
        };
        h.write(w);
    }

    fn write_range_block(w: &mut BitWriter, mask: &[bool], codes: &[u8]) {
        RangeBlock::write(w, mask, codes);
    }
}

impl ParamSet for Baps {
    const COUNT: usize = NUM_BAPS;
    const FIRST: usize = 0;
    const SEGMENT: &'static str = "bap";
    const PREFIX: &'static str = "BAP ";
    type Groups = [GroupMask; NUM_BAP_GROUPS];

    fn label(i: usize) -> String {
        bap_label(u16::try_from(i + 1).unwrap_or(u16::MAX))
    }

    fn step(quant: i32, table: BqpTable, i: usize) -> i32 {
        let scale = BAP_PRED_SCALE.get(quant.clamp(0, 31) as usize).copied().unwrap_or(0);
        BAPS.get(i).map_or(0, |b| b.bqp(table)) * scale
    }

    fn range_scaler(quant: i32) -> i32 {
        match BAP_PRED_SCALE.get(quant.clamp(0, 31) as usize).copied().unwrap_or(1) {
            0 => 1,
            s => s,
        }
    }

    fn coding_order(mask: &[bool]) -> Vec<usize> {
        BAP_GROUPS
            .iter()
            .flat_map(|g| g.iter())
            .map(|&b| usize::from(b) - 1)
            .filter(|&i| mask.get(i).copied().unwrap_or(false))
            .collect()
    }

    /// Bits in list order; never type 2 (VQ-9).
    fn group_masks(mask: &[bool], _interpolate: u16, choice: MaskTypeChoice) -> Self::Groups {
        let mut groups = [GroupMask::default(); NUM_BAP_GROUPS];
        for (gm, group) in groups.iter_mut().zip(BAP_GROUPS.iter()) {
            let bits = group
                .iter()
                .enumerate()
                .filter(|(_, &b)| mask.get(usize::from(b) - 1).copied().unwrap_or(false))
                .fold(0u32, |acc, (j, _)| acc | 1 << j);
            *gm = group_mask(bits, group.len(), false, choice);
        }
        groups
    }

    fn write_intra_header(w: &mut BitWriter, quant: u8, groups: &Self::Groups, gender: bool) {
        let h = BodyIntraHeader {
            bap_quant: quant,
            groups: *groups,
            gender,
            coding_type: super::syntax::PREDICTIVE_CODING_TYPE,
            range_flags: [true; 4],
            ranges: [None, None, None, None],
        };
        h.write(w);
    }

    fn write_range_block(w: &mut BitWriter, mask: &[bool], codes: &[u8]) {
        BapRangeBlock::write(w, mask, codes);
    }
}

/// The coding state of one parameter set, the same on both sides: quantiser, mask, ranges
/// and models of the last I frame, and the previous reconstruction. Ranges persist until a
/// block updates them (§1.6.3, §4.2).
#[derive(Clone, Debug)]
pub struct ParamState<P, M> {
    /// An I frame of this part has been coded.
    pub seen_intra: bool,
    /// Quantiser of the last I frame (fap_quant, bap_quant).
    pub quant: i32,
    /// BQP table (VQ-10; BAPs only).
    pub table: BqpTable,
    /// Mask of the last I frame (`P::COUNT` entries).
    pub mask: Vec<bool>,
    /// Masked indices in coding order.
    pub order: Vec<usize>,
    /// Quantiser step per index (0 = none).
    pub steps: Vec<i32>,
    /// Ranges in levels.
    pub ranges: Vec<Ranges>,
    /// Which of the four ranges of each parameter were ever signalled (VQ-31).
    pub signalled: Vec<[bool; 4]>,
    /// Inter models of masked parameters, created at every I frame.
    pub inter: Vec<Option<M>>,
    /// Previous reconstruction.
    pub rec: Vec<i32>,
    set: PhantomData<P>,
}

impl<P: ParamSet, M: AdaptiveModel> ParamState<P, M> {
    /// Fresh state: quantiser 1, nothing masked, ranges 0.
    pub fn new(table: BqpTable) -> Self {
        let steps = (0..P::COUNT).map(|i| P::step(1, table, i)).collect();
        ParamState {
            seen_intra: false,
            quant: 1,
            table,
            mask: vec![false; P::COUNT],
            order: Vec::new(),
            steps,
            ranges: vec![Ranges::default(); P::COUNT],
            signalled: vec![[false; 4]; P::COUNT],
            inter: vec![None; P::COUNT],
            rec: vec![0; P::COUNT],
            set: PhantomData,
        }
    }

    /// Quantiser step of index `i`.
    pub fn step(&self, i: usize) -> i32 {
        self.steps.get(i).copied().unwrap_or(0)
    }

    /// Start an I frame: its quantiser and mask (range blocks follow).
    pub fn begin_intra(&mut self, quant: i32, mask: &[bool]) {
        if quant != self.quant {
            self.quant = quant;
            for (i, s) in self.steps.iter_mut().enumerate() {
                *s = P::step(quant, self.table, i);
            }
        }
        for (m, &v) in self.mask.iter_mut().zip(mask.iter().chain(std::iter::repeat(&false))) {
            *m = v;
        }
        self.order = P::coding_order(&self.mask);
    }

    /// Apply one signalled range block (`which` = 0 I max, 1 I min, 2 P max, 3 P min) to the
    /// masked parameters (`codes[i]` for index `i`).
    pub fn apply_range_codes(&mut self, which: usize, codes: &[Option<u8>]) {
        let scaler = P::range_scaler(self.quant);
        let slots = self.mask.iter().zip(self.ranges.iter_mut()).zip(self.signalled.iter_mut());
        for (code, ((&masked, r), signalled)) in codes.iter().zip(slots).skip(P::FIRST) {
            if let (Some(c), true) = (code, masked) {
                let lim = quant::range_limit(*c, scaler);
                match which {
                    0 => r.i_max = lim,
                    1 => r.i_min = -lim,
                    2 => r.p_max = lim,
                    _ => r.p_min = -lim,
                }
                if let Some(s) = signalled.get_mut(which) {
                    *s = true;
                }
            }
        }
    }

    /// The first masked parameter (its index) with a range never signalled (VQ-31).
    pub fn unsignalled(&self) -> Option<usize> {
        self.mask
            .iter()
            .zip(&self.signalled)
            .skip(P::FIRST)
            .position(|(&m, s)| m && *s != [true; 4])
            .map(|i| i + P::FIRST)
    }

    /// Recreate the inter model of every masked parameter uniform (end of the I-frame header).
    pub fn reset_models(&mut self) {
        let slots = self.inter.iter_mut().zip(&self.mask).zip(&self.ranges).skip(P::FIRST);
        for ((inter, &masked), r) in slots {
            *inter = masked.then(|| M::uniform(r.inter_symbols()));
        }
    }

    /// Ranges in force of the masked parameters: (index, ranges), in index order.
    pub fn masked_ranges(&self) -> impl Iterator<Item = (usize, Ranges)> + '_ {
        self.mask
            .iter()
            .zip(&self.ranges)
            .enumerate()
            .skip(P::FIRST)
            .filter(|(_, (&m, _))| m)
            .map(|(i, (_, &r))| (i, r))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bitstream::model::FenwickModel;

    #[test]
    fn coding_orders() {
        let mut mask = vec![true; NUM_FAPS];
        mask[4] = false;
        let order = Faps::coding_order(&mask);
        assert_eq!(order.first(), Some(&2));
        assert_eq!(order.len(), NUM_FAPS - 3);
        assert!(!order.contains(&4));
        let mut bmask = vec![false; NUM_BAPS];
        for &b in BAP_GROUPS[1].iter().chain(BAP_GROUPS[0].iter()) {
            bmask[usize::from(b) - 1] = true;
        }
        let expected: Vec<usize> =
            BAP_GROUPS[0].iter().chain(BAP_GROUPS[1].iter()).map(|&b| usize::from(b) - 1).collect();
        assert_eq!(Baps::coding_order(&bmask), expected);
    }

    #[test]
    fn steps_and_scalers() {
        let open_jaw = FAPS[2].qp;
        assert_eq!(Faps::step(3, BqpTable::Experiment, 2), 3 * open_jaw);
        assert_eq!(Faps::range_scaler(0), 1);
        assert_eq!(Faps::range_scaler(7), 7);
        assert_eq!(Baps::range_scaler(0), 1);
        assert_eq!(Baps::range_scaler(4), BAP_PRED_SCALE[4]);
        assert_eq!(Baps::step(0, BqpTable::Standard, 3), 0);
        assert_eq!(Baps::step(2, BqpTable::Standard, 3), BAPS[3].bqp(BqpTable::Standard) * BAP_PRED_SCALE[2]);
    }

    #[test]
    fn compact_group_masks() {
        let mut mask = [false; NUM_FAPS];
        mask[2..18].iter_mut().for_each(|m| *m = true); // group 2 complete
        mask[18] = true; // group 3 partial
        let g = Faps::group_masks(&mask, 1 << 2, MaskTypeChoice::Compact);
        assert_eq!(g[0].mask_type, MaskType::None);
        assert_eq!(g[1].mask_type, MaskType::All);
        assert_eq!((g[2].mask_type, g[2].bits), (MaskType::Interpolate, 1));
        let e = Faps::group_masks(&mask, 0, MaskTypeChoice::Explicit);
        assert_eq!((e[1].mask_type, e[1].bits), (MaskType::Keep, 0xFFFF));
        let b = Baps::group_masks(&[true; NUM_BAPS], 0, MaskTypeChoice::Compact);
        assert!(b.iter().all(|g| g.mask_type == MaskType::All));
    }

    #[test]
    fn state_applies_blocks_to_masked_parameters_only() {
        let mut s = ParamState::<Baps, FenwickModel>::new(BqpTable::Experiment);
        let mut mask = vec![false; NUM_BAPS];
        mask[3] = true;
        s.begin_intra(2, &mask);
        assert_eq!(s.order, vec![3]);
        assert_eq!(s.step(3), Baps::step(2, BqpTable::Experiment, 3));
        let codes = vec![Some(31u8); NUM_BAPS];
        for which in 0..3 {
            s.apply_range_codes(which, &codes);
        }
        assert_eq!(s.unsignalled(), Some(3));
        s.apply_range_codes(3, &codes);
        assert_eq!(s.unsignalled(), None);
        let lim = quant::range_limit(31, Baps::range_scaler(2));
        assert_eq!(
            s.masked_ranges().collect::<Vec<_>>(),
            vec![(3, Ranges { i_max: lim, i_min: -lim, p_max: lim, p_min: -lim })]
        );
        assert_eq!(s.ranges[4], Ranges::default());
        s.reset_models();
        assert!(s.inter[3].is_some() && s.inter[4].is_none());
    }
}
