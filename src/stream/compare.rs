//! Comparing two FAP sequences or two BAP sequences: per-parameter maximum and mean absolute
//! difference, the first differing frame, mask and frame-number mismatches.
//!
//! Frames are paired by position (frame i of A with frame i of B). A parameter is compared in
//! a frame only when both frames mask it; a parameter masked in only one of them is a mask
//! mismatch. FAP 1 and FAP 2 are compared field by field (selects, blend/intensities, flags as
//! 0/1); their difference is the largest field difference.

use crate::bap::frame::BapSequence;
use crate::bap::tables::NUM_BAPS;
use crate::fap::frame::{FapFrame, FapSequence};
use crate::fap::tables::NUM_FAPS;

/// Statistics of one parameter.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ParamDiff {
    /// FAP or BAP number.
    pub number: u16,
    /// Frames in which both sides mask it.
    pub compared: usize,
    /// Largest absolute difference.
    pub max_abs_diff: u64,
    /// Mean absolute difference over the compared frames.
    pub mean_abs_diff: f64,
    /// Frames in which only one side masks it.
    pub mask_mismatches: usize,
}

/// Result of a comparison.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Comparison {
    /// "FAP" or "BAP".
    pub kind: &'static str,
    /// Frames in A and in B.
    pub frames: (usize, usize),
    /// Frame rates of A and B.
    pub frame_rates: (f64, f64),
    /// Frame pairs whose frame numbers differ.
    pub frame_number_mismatches: usize,
    /// Frame pairs whose masks differ.
    pub mask_mismatch_frames: usize,
    /// First frame index whose masks differ, and the first parameter that differs there.
    pub first_mask_mismatch: Option<(usize, u16)>,
    /// First frame index with any difference (value, mask or frame number).
    pub first_differing_frame: Option<usize>,
    /// Largest absolute value difference over all parameters.
    pub max_abs_diff: u64,
    /// Per parameter, for every parameter masked on either side at least once.
    pub params: Vec<ParamDiff>,
}

impl Comparison {
    /// Whether the two sequences agree: same frame count, rate, frame numbers and masks,
    /// and no value differing by more than `tolerance`.
    pub fn within(&self, tolerance: u64) -> bool {
        self.frames.0 == self.frames.1
            && self.frame_rates.0 == self.frame_rates.1
            && self.frame_number_mismatches == 0
            && self.mask_mismatch_frames == 0
            && self.max_abs_diff <= tolerance
    }

    /// The parameters with the largest differences first (at most `n`).
    pub fn worst(&self, n: usize) -> Vec<&ParamDiff> {
        let mut v: Vec<&ParamDiff> =
            self.params.iter().filter(|p| p.max_abs_diff > 0 || p.mask_mismatches > 0).collect();
        v.sort_by(|a, b| b.max_abs_diff.cmp(&a.max_abs_diff).then(b.mask_mismatches.cmp(&a.mask_mismatches)));
        v.truncate(n);
        v
    }
}

struct Acc {
    compared: Vec<usize>,
    sum: Vec<u128>,
    max: Vec<u64>,
    mism: Vec<usize>,
    seen: Vec<bool>,
}

impl Acc {
    fn new(n: usize) -> Self {
        Acc { compared: vec![0; n], sum: vec![0; n], max: vec![0; n], mism: vec![0; n], seen: vec![false; n] }
    }
}

/// Generic comparison over frames given as (number, mask, diff-per-parameter) closures.
fn compare_generic(
    kind: &'static str,
    n_params: usize,
    frames: (usize, usize),
    frame_rates: (f64, f64),
    pair: impl Fn(usize) -> Option<(u32, u32)>,
    masked: impl Fn(usize, usize) -> (bool, bool),
    diff: impl Fn(usize, usize) -> u64,
) -> Comparison {
    let mut acc = Acc::new(n_params);
    let mut c = Comparison {
        kind,
        frames,
        frame_rates,
        frame_number_mismatches: 0,
        mask_mismatch_frames: 0,
        first_mask_mismatch: None,
        first_differing_frame: None,
        max_abs_diff: 0,
        params: Vec::new(),
    };
    for i in 0..frames.0.min(frames.1) {
        let Some((na, nb)) = pair(i) else { continue };
        let mut differs = na != nb;
        if na != nb {
            c.frame_number_mismatches += 1;
        }
        let mut mask_differs = false;
        for p in 0..n_params {
            let (ma, mb) = masked(i, p);
            if ma || mb {
                if let Some(s) = acc.seen.get_mut(p) {
                    *s = true;
                }
            }
            if ma != mb {
                if let Some(m) = acc.mism.get_mut(p) {
                    *m += 1;
                }
                if !mask_differs {
                    mask_differs = true;
                    if c.first_mask_mismatch.is_none() {
                        c.first_mask_mismatch = Some((i, p as u16 + 1));
                    }
                }
            } else if ma {
                let d = diff(i, p);
                if let (Some(cnt), Some(sum), Some(mx)) =
                    (acc.compared.get_mut(p), acc.sum.get_mut(p), acc.max.get_mut(p))
                {
                    *cnt += 1;
                    *sum += u128::from(d);
                    *mx = (*mx).max(d);
                }
                if d > 0 {
                    differs = true;
                }
                c.max_abs_diff = c.max_abs_diff.max(d);
            }
        }
        if mask_differs {
            c.mask_mismatch_frames += 1;
            differs = true;
        }
        if differs && c.first_differing_frame.is_none() {
            c.first_differing_frame = Some(i);
        }
    }
    if frames.0 != frames.1 && c.first_differing_frame.is_none() {
        c.first_differing_frame = Some(frames.0.min(frames.1));
    }
    for p in 0..n_params {
        if !acc.seen.get(p).copied().unwrap_or(false) {
            continue;
        }
        let compared = acc.compared.get(p).copied().unwrap_or(0);
        let sum = acc.sum.get(p).copied().unwrap_or(0);
        c.params.push(ParamDiff {
            number: p as u16 + 1,
            compared,
            max_abs_diff: acc.max.get(p).copied().unwrap_or(0),
            mean_abs_diff: if compared > 0 { sum as f64 / compared as f64 } else { 0.0 },
            mask_mismatches: acc.mism.get(p).copied().unwrap_or(0),
        });
    }
    c
}

fn fap_diff(a: &FapFrame, b: &FapFrame, p: usize) -> u64 {
    let d = |x: u8, y: u8| u64::from(x.abs_diff(y));
    let fl = |x: bool, y: bool| u64::from(x != y);
    match p {
        0 => {
            let (x, y) = (&a.viseme, &b.viseme);
            let raw = u64::from(a.values[0].abs_diff(b.values[0]));
            [d(x.select1, y.select1), d(x.select2, y.select2), d(x.blend, y.blend), fl(x.def, y.def), raw]
                .into_iter()
                .max()
                .unwrap_or(0)
        }
        1 => {
            let (x, y) = (&a.expression, &b.expression);
            let raw = u64::from(a.values[1].abs_diff(b.values[1]));
            [
                d(x.select1, y.select1),
                d(x.intensity1, y.intensity1),
                d(x.select2, y.select2),
                d(x.intensity2, y.intensity2),
                fl(x.init_face, y.init_face),
                fl(x.def, y.def),
                raw,
            ]
            .into_iter()
            .max()
            .unwrap_or(0)
        }
        _ => match (a.values.get(p), b.values.get(p)) {
            (Some(x), Some(y)) => u64::from(x.abs_diff(*y)),
            _ => 0,
        },
    }
}

/// Compare two FAP sequences.
pub fn compare_faps(a: &FapSequence, b: &FapSequence) -> Comparison {
    compare_generic(
        "FAP",
        NUM_FAPS,
        (a.frames.len(), b.frames.len()),
        (a.frame_rate, b.frame_rate),
        |i| Some((a.frames.get(i)?.number, b.frames.get(i)?.number)),
        |i, p| {
            let m = |s: &FapSequence| s.frames.get(i).and_then(|f| f.mask.get(p).copied()).unwrap_or(false);
            (m(a), m(b))
        },
        |i, p| match (a.frames.get(i), b.frames.get(i)) {
            (Some(x), Some(y)) => fap_diff(x, y, p),
            _ => 0,
        },
    )
}

/// Compare two BAP sequences.
pub fn compare_baps(a: &BapSequence, b: &BapSequence) -> Comparison {
    compare_generic(
        "BAP",
        NUM_BAPS,
        (a.frames.len(), b.frames.len()),
        (a.frame_rate, b.frame_rate),
        |i| Some((a.frames.get(i)?.number, b.frames.get(i)?.number)),
        |i, p| {
            let m = |s: &BapSequence| s.frames.get(i).and_then(|f| f.mask.get(p).copied()).unwrap_or(false);
            (m(a), m(b))
        },
        |i, p| {
            let v = |s: &BapSequence| s.frames.get(i).and_then(|f| f.values.get(p).copied()).unwrap_or(0);
            u64::from(v(a).abs_diff(v(b)))
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bap::frame::BapFrame;

    #[test]
    fn identical_sequences_are_within_zero() {
        let mut s = FapSequence::new("x", 25.0);
        let mut f = FapFrame::new(0);
        f.set(3, 100);
        s.frames.push(f);
        let c = compare_faps(&s, &s);
        assert!(c.within(0));
        assert_eq!(c.first_differing_frame, None);
        assert_eq!(c.params.len(), 1);
    }

    #[test]
    fn differences_are_located() {
        let mut a = FapSequence::new("x", 25.0);
        for i in 0..3 {
            let mut f = FapFrame::new(i);
            f.set(3, 100);
            f.set(4, 10);
            a.frames.push(f);
        }
        let mut b = a.clone();
        b.frames[1].set(3, 104);
        b.frames[2].clear(4);
        b.frames[2].set(5, 1);
        let c = compare_faps(&a, &b);
        assert_eq!(c.first_differing_frame, Some(1));
        assert_eq!(c.max_abs_diff, 4);
        assert_eq!(c.first_mask_mismatch, Some((2, 4)));
        assert_eq!(c.mask_mismatch_frames, 1);
        let p3 = c.params.iter().find(|p| p.number == 3).unwrap();
        assert_eq!((p3.compared, p3.max_abs_diff), (3, 4));
        assert!((p3.mean_abs_diff - 4.0 / 3.0).abs() < 1e-12);
        assert!(!c.within(10));
        assert_eq!(c.worst(1)[0].number, 3);
        b.frames[2] = a.frames[2].clone();
        assert!(compare_faps(&a, &b).within(4));
        assert!(!compare_faps(&a, &b).within(3));
        b.frames.pop();
        assert!(!compare_faps(&a, &b).within(100));
    }

    #[test]
    fn bap_comparison() {
        let mut a = BapSequence::new("b", 25.0);
        let mut f = BapFrame::new(0);
        f.set(296, -5);
        a.frames.push(f);
        let mut b = a.clone();
        b.frames[0].set(296, 5);
        let c = compare_baps(&a, &b);
        assert_eq!((c.kind, c.max_abs_diff, c.params.len()), ("BAP", 10, 1));
        assert_eq!(c.params[0].number, 296);
    }
}
