//! The first difference between an expected and an actual FAP or BAP sequence: frames in
//! order, per frame the frame number, then every parameter's mask and value (FAP 1 and 2 field
//! by field); then the frame count. Values may differ by a tolerance, masks and numbers not.

use crate::bap::BapSequence;
use crate::fap::{FapFrame, FapSequence};

/// One difference.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Difference {
    /// "FAP" or "BAP".
    pub part: &'static str,
    /// Frame index (position in the part's frames).
    pub frame: usize,
    /// Expected frame number at that index, when the expected output has the frame.
    pub frame_number: Option<u32>,
    /// FAP or BAP number (`None` for the frame count and frame numbers).
    pub parameter: Option<u16>,
    /// What differs: "frame count", "frame number", "mask", "value", or a FAP 1/2 field
    /// ("viseme_select1", "expression_intensity2", ...).
    pub field: String,
    /// Expected value (masks as 0/1).
    pub expected: i64,
    /// Value found.
    pub got: i64,
    /// Bit offset of the frame in the stream (from the syntax trace), when known.
    pub bit_offset: Option<u64>,
}

impl std::fmt::Display for Difference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "frame {}", self.frame)?;
        if let Some(n) = self.frame_number {
            write!(f, " (number {n})")?;
        }
        if let Some(b) = self.bit_offset {
            write!(f, " at bit {b}")?;
        }
        match self.parameter {
            Some(p) => write!(f, ": {} {p} {}", self.part, self.field)?,
            None => write!(f, ": {} {}", self.part, self.field)?,
        }
        write!(f, ": expected {}, got {}", self.expected, self.got)
    }
}

/// The per-parameter fields of one FAP frame: (FAP number, field, masked, value).
fn fap_fields(f: &FapFrame) -> Vec<(u16, &'static str, bool, i64)> {
    let m = |i: usize| f.mask.get(i).copied().unwrap_or(false);
    let v = &f.viseme;
    let e = &f.expression;
    let mut out = vec![
        (1, "viseme_select1", m(0), i64::from(v.select1)),
        (1, "viseme_select2", m(0), i64::from(v.select2)),
        (1, "viseme_blend", m(0), i64::from(v.blend)),
        (1, "viseme_def", m(0), i64::from(v.def)),
        (2, "expression_select1", m(1), i64::from(e.select1)),
        (2, "expression_intensity1", m(1), i64::from(e.intensity1)),
        (2, "expression_select2", m(1), i64::from(e.select2)),
        (2, "expression_intensity2", m(1), i64::from(e.intensity2)),
        (2, "expression_init_face", m(1), i64::from(e.init_face)),
        (2, "expression_def", m(1), i64::from(e.def)),
    ];
    for (i, (&mask, &val)) in f.mask.iter().zip(f.values.iter()).enumerate().skip(2) {
        out.push((i as u16 + 1, "value", mask, i64::from(val)));
    }
    out
}

/// A frame as (number, fields).
type Fields = (u32, Vec<(u16, &'static str, bool, i64)>);

fn first_generic(
    part: &'static str,
    expected: &[Fields],
    got: &[Fields],
    tolerance: u64,
    tolerance_of: impl Fn(&str) -> bool,
) -> Option<Difference> {
    let diff = |frame: usize, number: Option<u32>, parameter: Option<u16>, field: &str, e: i64, g: i64| Difference {
        part,
        frame,
        frame_number: number,
        parameter,
        field: field.to_string(),
        expected: e,
        got: g,
        bit_offset: None,
    };
    for (i, ((ne, fe), (ng, fg))) in expected.iter().zip(got.iter()).enumerate() {
        if ne != ng {
            return Some(diff(i, Some(*ne), None, "frame number", i64::from(*ne), i64::from(*ng)));
        }
        for (a, b) in fe.iter().zip(fg.iter()) {
            let (p, field, ma, va) = *a;
            let (_, _, mb, vb) = *b;
            if ma != mb {
                let name = if field == "value" || field.ends_with("select1") { "mask" } else { continue };
                return Some(diff(i, Some(*ne), Some(p), name, i64::from(ma), i64::from(mb)));
            }
            let allowed = if tolerance_of(field) { tolerance } else { 0 };
            if ma && va.abs_diff(vb) > allowed {
                return Some(diff(i, Some(*ne), Some(p), field, va, vb));
            }
        }
    }
    if expected.len() != got.len() {
        let at = expected.len().min(got.len());
        let number = expected.get(at).map(|(n, _)| *n);
        return Some(diff(at, number, None, "frame count", expected.len() as i64, got.len() as i64));
    }
    None
}

/// Fields that a value tolerance applies to (not selects, flags, masks or numbers).
fn is_magnitude(field: &str) -> bool {
    matches!(field, "value" | "viseme_blend" | "expression_intensity1" | "expression_intensity2")
}

/// The first difference of two FAP sequences (`None`: equal within `tolerance`).
pub fn first_fap_difference(expected: &FapSequence, got: &FapSequence, tolerance: u64) -> Option<Difference> {
    let f = |s: &FapSequence| s.frames.iter().map(|f| (f.number, fap_fields(f))).collect::<Vec<_>>();
    first_generic("FAP", &f(expected), &f(got), tolerance, is_magnitude)
}

/// The first difference of two BAP sequences.
pub fn first_bap_difference(expected: &BapSequence, got: &BapSequence, tolerance: u64) -> Option<Difference> {
    let f = |s: &BapSequence| {
        s.frames
            .iter()
            .map(|f| {
                let fields = (1..=crate::bap::tables::NUM_BAPS as u16)
                    .map(|b| {
                        let i = usize::from(b - 1);
                        let m = f.mask.get(i).copied().unwrap_or(false);
                        (b, "value", m, i64::from(f.values.get(i).copied().unwrap_or(0)))
                    })
                    .collect();
                (f.number, fields)
            })
            .collect::<Vec<_>>()
    };
    first_generic("BAP", &f(expected), &f(got), tolerance, is_magnitude)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bap::BapFrame;

    fn seq() -> FapSequence {
        let mut s = FapSequence::new("x", 25.0);
        for n in 0..4 {
            let mut f = FapFrame::new(n);
            f.set(3, 100 + n as i32);
            f.set(48, -7);
            s.frames.push(f);
        }
        s
    }

    #[test]
    fn first_fap_difference_names_frame_parameter_and_values() {
        let e = seq();
        assert_eq!(first_fap_difference(&e, &e, 0), None);
        let mut g = e.clone();
        g.frames[2].set(48, -5);
        g.frames[3].set(3, 0);
        let d = first_fap_difference(&e, &g, 0).unwrap();
        assert_eq!((d.frame, d.parameter, d.field.as_str(), d.expected, d.got), (2, Some(48), "value", -7, -5));
        assert_eq!(d.frame_number, Some(2));
        assert_eq!(first_fap_difference(&e, &g, 2).map(|d| (d.frame, d.parameter)), Some((3, Some(3))));
        assert_eq!(first_fap_difference(&e, &g, 103), None);
        let mut g = e.clone();
        g.frames[1].clear(48);
        let d = first_fap_difference(&e, &g, 1000).unwrap();
        assert_eq!((d.frame, d.parameter, d.field.as_str(), d.expected, d.got), (1, Some(48), "mask", 1, 0));
        let mut g = e.clone();
        g.frames[1].number = 5;
        let d = first_fap_difference(&e, &g, 0).unwrap();
        assert_eq!((d.frame, d.field.as_str(), d.expected, d.got), (1, "frame number", 1, 5));
        let mut g = e.clone();
        g.frames.pop();
        let d = first_fap_difference(&e, &g, 0).unwrap();
        assert_eq!((d.frame, d.field.as_str(), d.expected, d.got, d.parameter), (3, "frame count", 4, 3, None));
        let mut g = e.clone();
        g.frames[0].mask[0] = true;
        g.frames[0].viseme.select1 = 3;
        let d = first_fap_difference(&e, &g, 0).unwrap();
        assert_eq!((d.parameter, d.field.as_str()), (Some(1), "mask"));
        let mut e2 = g.clone();
        e2.frames[0].viseme.select1 = 4;
        let d = first_fap_difference(&e2, &g, 63).unwrap();
        assert_eq!((d.parameter, d.field.as_str(), d.expected, d.got), (Some(1), "viseme_select1", 4, 3));
    }

    #[test]
    fn first_bap_difference_works_the_same() {
        let mut e = BapSequence::new("b", 25.0);
        for n in 0..3 {
            let mut f = BapFrame::new(n);
            f.set(4, 17000);
            f.set(296, -3);
            e.frames.push(f);
        }
        assert_eq!(first_bap_difference(&e, &e, 0), None);
        let mut g = e.clone();
        g.frames[2].set(296, -2);
        let d = first_bap_difference(&e, &g, 0).unwrap();
        assert_eq!((d.part, d.frame, d.parameter, d.expected, d.got), ("BAP", 2, Some(296), -3, -2));
        assert!(d.to_string().contains("BAP 296 value: expected -3, got -2"), "{d}");
    }
}
