//! High-level FAPs: viseme (FAP 1) and expression (FAP 2) through FaceDefTables with
//! fapID 1 / 2 and highLevelSelect (vrml-face-nodes.md §1.3, §1.8, §1.9, §3.2).
//!
//! **Amplitude convention** (§3.2 leaves it open, "implementer decides"): a fapID-1 table
//! with highLevelSelect v is driven like a low-level FAP whose value F is the amplitude of
//! viseme v in 0..=63, with FAPU 1 (FAPs 1 and 2 have no unit, §4.4):
//! * visemes: select1 gets `viseme_blend`, select2 gets `63 - viseme_blend`
//!   (bitstream.md §5: "63 = only viseme 1, 0 = only viseme 2, linear in between");
//!   both selecting the same viseme gives it 63;
//! * expressions: select1 gets `expression_intensity1`, select2 `expression_intensity2`
//!   (the two add when they select the same expression).
//!
//! Tables therefore use interval borders in 0..=63 (e.g. `[0 63]`). Viseme 0 (sil) and
//! expression 0 (neutral) are the neutral face and have no table (highLevelSelect >= 1).
//!
//! **Combination with low-level FAPs** ([`HighLevelMix`]): the rule implemented by default is
//! the one MPEG-4 overviews give for the standard's FAP semantics (Tekalp & Ostermann 2000,
//! "Face and 2-D mesh animation in MPEG-4", §2; the normative ISO/IEC 14496-2 text was not
//! consulted, *uncertain*): high-level and low-level FAPs may be used together, and where
//! they affect the same part of the face the low-level FAPs take priority over the
//! deformation caused by FAP 1 or 2. Here "the same part" is per vertex for FaceDefMesh (a
//! vertex moved by a *sent* low-level FAP of the frame ignores the fapID-1/2 displacements)
//! and per Transform field for FaceDefTransform. FAPs computed by the FIT or copied left /
//! right are not "sent" and do not take priority. [`HighLevelMix::Add`] superposes everything.

use crate::fap::tables::{NUM_EXPRESSIONS, NUM_VISEMES};
use crate::fap::{ExpressionParams, VisemeParams};

/// Largest viseme_blend / expression_intensity (§1.8, §1.9).
pub const MAX_AMPLITUDE: f64 = 63.0;

/// How FAPs 1 / 2 combine with the low-level FAPs of the same frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum HighLevelMix {
    /// Sent low-level FAPs take priority where they act (module doc). Default.
    #[default]
    LowLevelPriority,
    /// Superpose high-level and low-level displacements / transform drivers.
    Add,
}

/// Amplitude of each viseme for a FAP-1 value (module doc). Out-of-range selects
/// (above 14, possible in a hostile stream: the field has 5 bits) are ignored; blend is
/// clamped to 0..=63.
pub fn viseme_amplitudes(v: &VisemeParams) -> [f64; NUM_VISEMES] {
    let mut out = [0.0; NUM_VISEMES];
    let blend = f64::from(v.blend).min(MAX_AMPLITUDE);
    if let Some(a) = out.get_mut(usize::from(v.select1)) {
        *a += blend;
    }
    if let Some(a) = out.get_mut(usize::from(v.select2)) {
        *a += MAX_AMPLITUDE - blend;
    }
    out
}

/// Amplitude of each expression for a FAP-2 value (module doc); intensities clamped to
/// 0..=63, out-of-range selects ignored.
pub fn expression_amplitudes(e: &ExpressionParams) -> [f64; NUM_EXPRESSIONS] {
    let mut out = [0.0; NUM_EXPRESSIONS];
    if let Some(a) = out.get_mut(usize::from(e.select1)) {
        *a += f64::from(e.intensity1).min(MAX_AMPLITUDE);
    }
    if let Some(a) = out.get_mut(usize::from(e.select2)) {
        *a += f64::from(e.intensity2).min(MAX_AMPLITUDE);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viseme_blend_sides() {
        let a = viseme_amplitudes(&VisemeParams { select1: 3, select2: 7, blend: 21, def: false });
        assert_eq!(a[3], 21.0);
        assert_eq!(a[7], 42.0);
        assert_eq!(a.iter().sum::<f64>(), 63.0);
        let same = viseme_amplitudes(&VisemeParams { select1: 4, select2: 4, blend: 10, def: false });
        assert_eq!(same[4], 63.0);
        let hostile = viseme_amplitudes(&VisemeParams { select1: 31, select2: 2, blend: 255, def: false });
        assert_eq!(hostile[2], 0.0);
        assert_eq!(hostile.iter().sum::<f64>(), 0.0);
    }

    #[test]
    fn expression_intensities() {
        let e = ExpressionParams { select1: 1, intensity1: 63, select2: 1, intensity2: 10, ..Default::default() };
        let a = expression_amplitudes(&e);
        assert_eq!(a[1], 73.0);
        assert_eq!(a.iter().sum::<f64>(), 73.0);
    }
}
