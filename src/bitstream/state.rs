//! Coding state of the face part shared by the encoder and the decoder: the mask, quantiser,
//! ranges and models of the last I frame, and the previous reconstruction (§1.4, §2.7,
//! §3.3, §4.3). Keeping it in one place makes the two sides agree by construction.

use super::model::{AdaptiveModel, Uniform};
use super::quant::{self, DEFAULT_BLEND_MAX};
use crate::bap::tables::{BqpTable, BAPS, BAP_GROUPS, BAP_PRED_SCALE, NUM_BAPS};
use crate::fap::tables::{FAPS, NUM_EXPRESSIONS, NUM_FAPS, NUM_VISEMES};

/// Names of the viseme sub-fields in segment A order (§1.5).
pub const VISEME_FIELDS: [&str; 3] = ["viseme_select1", "viseme_select2", "viseme_blend"];
/// Names of the expression sub-fields in segment B order (§1.5).
pub const EXPRESSION_FIELDS: [&str; 4] =
    ["expression_select1", "expression_intensity1", "expression_select2", "expression_intensity2"];

/// Largest viseme number (the select alphabet is 0..=14).
pub const MAX_VISEME: i32 = NUM_VISEMES as i32 - 1;
/// Largest expression number.
pub const MAX_EXPRESSION: i32 = NUM_EXPRESSIONS as i32 - 1;

/// I/P range of one low-level FAP in quantised levels.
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

/// Alphabet of viseme/expression sub-field `k` of a high-level FAP: returns
/// (intra size, inter size, inter offset) (§2.8).
pub fn high_level_alphabet(select_max: i32, blend_max: i32, is_select: bool) -> (usize, usize, i32) {
    let m = if is_select { select_max } else { blend_max };
    ((m + 1) as usize, (2 * m + 1) as usize, m)
}

/// Whether sub-field `k` (0-based) of FAP 1 (`fap == 1`) or FAP 2 is a select.
pub fn is_select(fap: u8, k: usize) -> bool {
    if fap == 1 {
        k < 2
    } else {
        k % 2 == 0
    }
}

/// The face part's state.
#[derive(Clone, Debug)]
pub struct FaceState<M> {
    /// An I frame has been coded.
    pub seen_intra: bool,
    /// fap_quant of the last I frame.
    pub fap_quant: i32,
    /// Mask of the last I frame.
    pub mask: [bool; NUM_FAPS],
    /// Groups with mask type 2.
    pub interpolate_groups: u16,
    /// Ranges in levels (entries 0 and 1 unused).
    pub ranges: [Ranges; NUM_FAPS],
    /// Viseme/expression alphabet bound M (§2.8, VQ-32).
    pub blend_max: i32,
    /// Inter models of FAPs 3..68 (index n-1), created at every I frame.
    pub inter: Vec<Option<M>>,
    /// Inter models of the viseme sub-fields.
    pub viseme_inter: Vec<M>,
    /// Inter models of the expression sub-fields.
    pub expression_inter: Vec<M>,
    /// Previous reconstruction of FAPs 3..68.
    pub rec: [i32; NUM_FAPS],
    /// Previous viseme sub-field values (select1, select2, blend).
    pub viseme_rec: [i32; 3],
    /// Previous expression sub-field values.
    pub expression_rec: [i32; 4],
}

impl<M: AdaptiveModel> Default for FaceState<M> {
    fn default() -> Self {
        FaceState {
            seen_intra: false,
            fap_quant: 1,
            mask: [false; NUM_FAPS],
            interpolate_groups: 0,
            ranges: [Ranges::default(); NUM_FAPS],
            blend_max: DEFAULT_BLEND_MAX,
            inter: vec![None; NUM_FAPS],
            viseme_inter: Vec::new(),
            expression_inter: Vec::new(),
            rec: [0; NUM_FAPS],
            viseme_rec: [0; 3],
            expression_rec: [0; 4],
        }
    }
}

impl<M: AdaptiveModel> FaceState<M> {
    /// Quantiser step of FAP index `i` (QP × fap_quant; 0 = none).
    pub fn step(&self, i: usize) -> i32 {
        FAPS.get(i).map_or(0, |f| f.qp) * self.fap_quant
    }

    /// Step of the blend and intensity fields (fap_quant alone).
    pub fn high_level_step(&self) -> i32 {
        self.fap_quant
    }

    /// Start an I frame: quantiser, M (recomputed when q >= 1, else kept: VQ-32), and the
    /// decoder default ranges when FAP 4's range is still 0/0 (§4.3, VQ-16).
    ///
    /// *Uncertain* (§4.3): the defaults are loaded before the frame's range blocks are
    /// applied, so signalled codes override them.
    pub fn begin_intra(&mut self, fap_quant: i32, mask: [bool; NUM_FAPS], interpolate_groups: u16) {
        self.fap_quant = fap_quant;
        if fap_quant >= 1 {
            self.blend_max = quant::blend_max(fap_quant);
        }
        self.mask = mask;
        self.interpolate_groups = interpolate_groups;
        let fap4 = self.ranges[3];
        if fap4.i_max == 0 && fap4.i_min == 0 {
            let scaler = quant::range_scaler(fap_quant);
            for (r, f) in self.ranges.iter_mut().zip(FAPS.iter()).skip(2) {
                let ci = quant::code_for_value(f.default_i_range).clamp(0, 31) as u8;
                let cp = quant::code_for_value(f.default_p_range).clamp(0, 31) as u8;
                let (imax, pmax) = (quant::range_limit(ci, scaler), quant::range_limit(cp, scaler));
                *r = Ranges { i_max: imax, i_min: -imax, p_max: pmax, p_min: -pmax };
            }
        }
        self.seen_intra = true;
    }

    /// Apply one signalled range block (`which` = 0 I max, 1 I min, 2 P max, 3 P min).
    pub fn apply_range_codes(&mut self, which: usize, codes: &[Option<u8>]) {
        let scaler = quant::range_scaler(self.fap_quant);
        for ((code, &masked), r) in codes.iter().zip(&self.mask).zip(self.ranges.iter_mut()).take(NUM_FAPS).skip(2) {
            if let (Some(c), true) = (code, masked) {
                let lim = quant::range_limit(*c, scaler);
                match which {
                    0 => r.i_max = lim,
                    1 => r.i_min = -lim,
                    2 => r.p_max = lim,
                    _ => r.p_min = -lim,
                }
            }
        }
    }

    /// Recreate every inter model uniform (end of the I-frame header, §2.7).
    pub fn reset_models(&mut self) {
        for ((inter, &masked), r) in self.inter.iter_mut().zip(&self.mask).zip(&self.ranges).take(NUM_FAPS).skip(2) {
            *inter = masked.then(|| M::uniform(r.inter_symbols()));
        }
        self.viseme_inter = (0..3).map(|k| M::uniform(self.high_level(1, k).1)).collect();
        self.expression_inter = (0..4).map(|k| M::uniform(self.high_level(2, k).1)).collect();
    }

    /// (intra size, inter size, inter offset) of sub-field `k` of FAP 1 or 2.
    pub fn high_level(&self, fap: u8, k: usize) -> (usize, usize, i32) {
        let select_max = if fap == 1 { MAX_VISEME } else { MAX_EXPRESSION };
        high_level_alphabet(select_max, self.blend_max, is_select(fap, k))
    }

    /// The one-shot intra model of FAP index `i` (None past the last FAP).
    pub fn intra_table(&self, i: usize) -> Option<Uniform> {
        self.ranges.get(i).map(|r| Uniform::new(r.intra_symbols()))
    }
}

/// The body part's state (§1.6): kept through frames without BAPs.
#[derive(Clone, Debug)]
pub struct BodyState<M> {
    /// A BAP I frame has been coded.
    pub seen_intra: bool,
    /// bap_quant of the last BAP I frame.
    pub bap_quant: i32,
    /// BQP table (VQ-10).
    pub table: BqpTable,
    /// Mask of the last BAP I frame (296 entries).
    pub mask: Vec<bool>,
    /// Ranges in levels; they persist until a block updates them (§1.6.3).
    pub ranges: Vec<Ranges>,
    /// Which of the four ranges of each BAP were ever signalled (VQ-31).
    pub signalled: Vec<[bool; 4]>,
    /// Inter models of masked BAPs.
    pub inter: Vec<Option<M>>,
    /// Previous reconstruction.
    pub rec: Vec<i32>,
}

impl<M: AdaptiveModel> BodyState<M> {
    /// Fresh state.
    pub fn new(table: BqpTable) -> Self {
        BodyState {
            seen_intra: false,
            bap_quant: 1,
            table,
            mask: vec![false; NUM_BAPS],
            ranges: vec![Ranges::default(); NUM_BAPS],
            signalled: vec![[false; 4]; NUM_BAPS],
            inter: vec![None; NUM_BAPS],
            rec: vec![0; NUM_BAPS],
        }
    }

    /// bap_pred_scale of the quantiser (1 for bap_quant 0: the range divisor).
    pub fn scaler(&self) -> i32 {
        let s = BAP_PRED_SCALE.get(self.bap_quant.clamp(0, 31) as usize).copied().unwrap_or(1);
        if s == 0 {
            1
        } else {
            s
        }
    }

    /// Step of BAP index `i`: BQP × bap_pred_scale (0 = no quantisation).
    pub fn step(&self, i: usize) -> i32 {
        let scale = BAP_PRED_SCALE.get(self.bap_quant.clamp(0, 31) as usize).copied().unwrap_or(0);
        BAPS.get(i).map_or(0, |b| b.bqp(self.table)) * scale
    }

    /// Apply a block (`which` as for FAPs) to the masked BAPs.
    pub fn apply_range_codes(&mut self, which: usize, codes: &[Option<u8>]) {
        let scaler = self.scaler();
        let slots = self.mask.iter().zip(self.ranges.iter_mut()).zip(self.signalled.iter_mut());
        for (code, ((&masked, r), signalled)) in codes.iter().zip(slots).take(NUM_BAPS) {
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

    /// The first masked BAP with a range never signalled (VQ-31).
    pub fn unsignalled(&self) -> Option<u16> {
        self.mask
            .iter()
            .zip(&self.signalled)
            .take(NUM_BAPS)
            .position(|(&m, s)| m && *s != [true; 4])
            .map(|i| i as u16 + 1)
    }

    /// Recreate the inter models of masked BAPs.
    pub fn reset_models(&mut self) {
        for ((inter, &masked), r) in self.inter.iter_mut().zip(&self.mask).zip(&self.ranges).take(NUM_BAPS) {
            *inter = masked.then(|| M::uniform(r.inter_symbols()));
        }
    }

    /// Masked BAP indices in coding order (groups, list order).
    pub fn coding_order(&self) -> Vec<usize> {
        BAP_GROUPS
            .iter()
            .flat_map(|g| g.iter())
            .map(|&b| usize::from(b) - 1)
            .filter(|&i| self.mask.get(i).copied().unwrap_or(false))
            .collect()
    }
}
