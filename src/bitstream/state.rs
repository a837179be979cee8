//! Coding state shared by the encoder and the decoder: the low-level parameters' state is
//! [`ParamState`] (one for FAPs 3..68, one for BAPs); the face part adds FAPs 1 and 2 and the
//! decoder default ranges (§1.4, §2.7, §3.3, §4.3). Keeping it in one place makes the two
//! sides agree by construction.

use super::model::AdaptiveModel;
pub use super::paramset::Ranges;
use super::paramset::{Baps, Faps, ParamState};
use super::quant::{self, DEFAULT_BLEND_MAX};
use crate::bap::tables::BqpTable;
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
        k.is_multiple_of(2)
    }
}

/// The face part's state: the low-level FAPs' [`ParamState`] and what FAPs 1 and 2 add.
#[derive(Clone, Debug)]
pub struct FaceState<M> {
    /// Mask (all 68 entries, FAPs 1 and 2 included), quantiser, ranges, models and
    /// reconstruction of FAPs 3..68.
    pub params: ParamState<Faps, M>,
    /// Groups with mask type 2.
    pub interpolate_groups: u16,
    /// Viseme/expression alphabet bound M (§2.8, VQ-32).
    pub blend_max: i32,
    /// Inter models of the viseme sub-fields.
    pub viseme_inter: Vec<M>,
    /// Inter models of the expression sub-fields.
    pub expression_inter: Vec<M>,
    /// Previous viseme sub-field values (select1, select2, blend).
    pub viseme_rec: [i32; 3],
    /// Previous expression sub-field values.
    pub expression_rec: [i32; 4],
}

impl<M: AdaptiveModel> Default for FaceState<M> {
    fn default() -> Self {
        FaceState {
            params: ParamState::new(BqpTable::default()),
            interpolate_groups: 0,
            blend_max: DEFAULT_BLEND_MAX,
            viseme_inter: Vec::new(),
            expression_inter: Vec::new(),
            viseme_rec: [0; 3],
            expression_rec: [0; 4],
        }
    }
}

impl<M: AdaptiveModel> FaceState<M> {
    /// Step of the blend and intensity fields (fap_quant alone).
    pub fn high_level_step(&self) -> i32 {
        self.params.quant
    }

    /// Start an I frame: quantiser, M (recomputed when q >= 1, else kept: VQ-32), and the
    /// decoder default ranges when FAP 4's range is still 0/0 (§4.3, VQ-16).
    ///
    /// *Uncertain* (§4.3): the defaults are loaded before the frame's range blocks are
    /// applied, so signalled codes override them.
    pub fn begin_intra(&mut self, fap_quant: i32, mask: &[bool; NUM_FAPS], interpolate_groups: u16) {
        self.params.begin_intra(fap_quant, mask);
        if fap_quant >= 1 {
            self.blend_max = quant::blend_max(fap_quant);
        }
        self.interpolate_groups = interpolate_groups;
        let fap4 = self.params.ranges.get(3).copied().unwrap_or_default();
        if fap4.i_max == 0 && fap4.i_min == 0 {
            let scaler = quant::range_scaler(fap_quant);
            for (r, f) in self.params.ranges.iter_mut().zip(FAPS.iter()).skip(2) {
                let ci = quant::code_for_value(f.default_i_range).clamp(0, 31) as u8;
                let cp = quant::code_for_value(f.default_p_range).clamp(0, 31) as u8;
                let (imax, pmax) = (quant::range_limit(ci, scaler), quant::range_limit(cp, scaler));
                *r = Ranges { i_max: imax, i_min: -imax, p_max: pmax, p_min: -pmax };
            }
        }
    }

    /// Recreate every inter model uniform (end of the I-frame header, §2.7).
    pub fn reset_models(&mut self) {
        self.params.reset_models();
        self.viseme_inter = (0..3).map(|k| M::uniform(self.high_level(1, k).1)).collect();
        self.expression_inter = (0..4).map(|k| M::uniform(self.high_level(2, k).1)).collect();
    }

    /// (intra size, inter size, inter offset) of sub-field `k` of FAP 1 or 2.
    pub fn high_level(&self, fap: u8, k: usize) -> (usize, usize, i32) {
        let select_max = if fap == 1 { MAX_VISEME } else { MAX_EXPRESSION };
        high_level_alphabet(select_max, self.blend_max, is_select(fap, k))
    }
}

/// The body part's state (§1.6): kept through frames without BAPs.
pub type BodyState<M> = ParamState<Baps, M>;
