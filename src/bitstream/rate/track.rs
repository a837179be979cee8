//! The closed loop of rate control for one segment (an I frame and the P frames up to the
//! next I frame): which parameters the segment masks, which frames it sends, and the exact
//! reconstruction it sends for each, so that every input value stays within its limit on
//! held values (a parameter not sent, or a frame skipped, keeps its last decoded value).
//!
//! The reconstruction of every sent value is an exact multiple of the quantiser step away
//! from the previous one, so the encoder's own closed loop (`quantise` of an exact multiple)
//! gives back exactly these levels: the plan is the decoder's output by construction.

use super::parts::{PartInput, SlotKind};
use crate::bitstream::quant::{self, MAX_RANGE_CODE};

/// How a parameter that leaves its bound moves back.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Strategy {
    /// The smallest level that brings it back within the bound (small symbols, more updates).
    Lazy,
    /// The nearest level (the default quantiser: fewer updates, larger symbols).
    Nearest,
}

/// Why a segment cannot be planned as asked.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TrackError {
    /// A P-frame difference at this frame exceeds the widest range: an I frame is needed here.
    Split(usize),
    /// The quantiser cannot carry a value of the I frame (message says which).
    Infeasible(String),
}

/// The plan of one part in one segment.
#[derive(Clone, Debug, PartialEq)]
pub struct PartSegment {
    /// Mask of the segment, per unit (FAP index or BAP index).
    pub units: Vec<bool>,
    /// Reconstruction (per slot) of each sent frame of the part, with its frame index.
    pub sent: Vec<(usize, Vec<i32>)>,
    /// Reconstruction after the segment.
    pub rec_end: Vec<i32>,
    /// Quantiser of the segment (fap_quant or bap_quant).
    pub quant: u8,
}

/// The plan of one segment (all parts share the sent frames).
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    /// First frame (the I frame).
    pub start: usize,
    /// One past the last frame.
    pub end: usize,
    /// Frame indices sent.
    pub sent: Vec<usize>,
    /// Per part.
    pub parts: Vec<PartSegment>,
    /// Strategy used.
    pub strategy: Strategy,
    /// The segment starts with an I frame (false: a continuation of the previous segment's
    /// mask that sends at most the last frame, every value held).
    pub intra: bool,
}

/// The units a segment must mask: those with an input value in `[s, e)` beyond its limit of
/// the held reconstruction `held`.
pub fn segment_units(part: &PartInput, held: &[i32], s: usize, e: usize) -> Vec<bool> {
    let mut units = vec![false; part.units];
    for f in s..e.min(part.frames()) {
        let (Some(mask), Some(values)) = (part.mask.get(f), part.values.get(f)) else { continue };
        for (slot, ((&m, &v), &h)) in mask.iter().zip(values).zip(held).enumerate() {
            if !m {
                continue;
            }
            let limit = part.limit(slot);
            let off = (i64::from(v) - i64::from(h)).abs();
            let needed = match part.kind(slot) {
                SlotKind::Select => off != 0,
                _ => off > i64::from(limit),
            };
            if needed {
                if let Some(u) = units.get_mut(part.unit(slot)) {
                    *u = true;
                }
            }
        }
    }
    units
}

/// The coarsest quantiser (0..=31, in the part's quantiser scale) that keeps every masked slot
/// within its limit: `floor(step / 2) <= limit` for every slot of a masked unit.
pub fn max_quant(part: &PartInput, units: &[bool]) -> u8 {
    let mut best = MAX_RANGE_CODE;
    for slot in 0..part.slots() {
        if !units.get(part.unit(slot)).copied().unwrap_or(false) || part.kind(slot) == SlotKind::Select {
            continue;
        }
        let limit = i64::from(part.limit(slot));
        while best > 0 && i64::from(part.step(slot, best)) / 2 > limit {
            best -= 1;
        }
    }
    best
}

/// Intra level of `v` (the default quantiser: nearest).
fn intra_level(v: i32, step: i32) -> i32 {
    quant::quantise(v, step)
}

/// P level of difference `d` within `limit`, or 0 when the held value is within it.
fn inter_level(d: i64, step: i32, limit: i32, kind: SlotKind, strategy: Strategy) -> i64 {
    if kind == SlotKind::Select {
        return d;
    }
    if d.abs() <= i64::from(limit) {
        return 0;
    }
    let st = i64::from(step.max(1));
    match (kind, strategy) {
        (SlotKind::Low, Strategy::Lazy) => d.signum() * ((d.abs() - i64::from(limit) + st - 1) / st),
        _ => i64::from(quant::quantise(d.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32, step)),
    }
}

/// Plan segment `[s, e)` of every part from the held reconstructions `held` with quantiser
/// `quants[p]` for part p. `last` is the index of the last input frame (always sent, so the
/// stream keeps its duration).
pub fn plan_segment(
    parts: &[&PartInput],
    held: &[Vec<i32>],
    s: usize,
    e: usize,
    quants: &[u8],
    strategy: Strategy,
    last: usize,
) -> Result<Segment, TrackError> {
    let mut out = Vec::with_capacity(parts.len());
    let mut rec: Vec<Vec<i32>> = held.to_vec();
    for ((part, h), &q) in parts.iter().zip(held).zip(quants) {
        out.push(PartSegment { units: segment_units(part, h, s, e), sent: Vec::new(), rec_end: Vec::new(), quant: q });
    }
    let mut sent = Vec::new();
    for f in s..e {
        let mut levels: Vec<Vec<i64>> = Vec::with_capacity(parts.len());
        let mut any = false;
        for ((part, ps), r) in parts.iter().zip(&out).zip(&rec) {
            let mut lv = vec![0i64; part.slots()];
            let (Some(mask), Some(values)) = (part.mask.get(f), part.values.get(f)) else {
                levels.push(lv);
                continue;
            };
            let rmax = i64::from(quant::range_limit(MAX_RANGE_CODE, part.range_scaler(ps.quant)));
            for slot in 0..part.slots() {
                if !ps.units.get(part.unit(slot)).copied().unwrap_or(false) {
                    continue;
                }
                let kind = part.kind(slot);
                let step = part.step(slot, ps.quant);
                let (held_v, masked) = (r.get(slot).copied().unwrap_or(0), mask.get(slot).copied().unwrap_or(false));
                let v = values.get(slot).copied().unwrap_or(0);
                let level = if f == s {
                    // The I frame codes a value: the input, or what is held when the input has none.
                    let target = if masked { v } else { held_v };
                    let l = if kind == SlotKind::Select { target } else { intra_level(target, step) };
                    if kind == SlotKind::Low && i64::from(l).abs() > rmax {
                        return Err(TrackError::Infeasible(format!(
                            "{} value {target} needs level {l}, beyond ±{rmax} at quantiser {}",
                            part.label(slot),
                            ps.quant
                        )));
                    }
                    i64::from(l)
                } else if masked {
                    let l = inter_level(i64::from(v) - i64::from(held_v), step, part.limit(slot), kind, strategy);
                    if kind == SlotKind::Low && l.abs() > rmax {
                        return Err(TrackError::Split(f));
                    }
                    l
                } else {
                    0
                };
                any |= level != 0;
                if let Some(x) = lv.get_mut(slot) {
                    *x = level;
                }
            }
            levels.push(lv);
        }
        if !(f == s || any || f == last) {
            continue;
        }
        sent.push(f);
        for (((part, ps), r), lv) in parts.iter().zip(out.iter_mut()).zip(rec.iter_mut()).zip(&levels) {
            if f >= part.frames() {
                continue;
            }
            for (slot, (x, &l)) in r.iter_mut().zip(lv).enumerate() {
                if !ps.units.get(part.unit(slot)).copied().unwrap_or(false) {
                    continue;
                }
                let kind = part.kind(slot);
                let st = i64::from(part.step(slot, ps.quant).max(1));
                let delta = if kind == SlotKind::Select { l } else { l * st };
                let new = if f == s { delta } else { i64::from(*x) + delta };
                *x = i32::try_from(new).map_err(|_| {
                    TrackError::Infeasible(format!("{} reconstruction {new} overflows", part.label(slot)))
                })?;
            }
            ps.sent.push((f, r.clone()));
        }
    }
    for (ps, r) in out.iter_mut().zip(rec) {
        ps.rec_end = r;
    }
    Ok(Segment { start: s, end: e, sent, parts: out, strategy, intra: true })
}

/// A stretch `[s, e)` in which every input value holds within its limit: nothing is sent but
/// the last input frame (when it lies here) as a P frame of the previous segment, `prev`.
pub fn continuation(prev: &Segment, held: &[Vec<i32>], s: usize, e: usize, last: usize) -> Segment {
    let sent: Vec<usize> = (s..e).filter(|&f| f == last).collect();
    let parts = prev
        .parts
        .iter()
        .zip(held)
        .map(|(p, h)| PartSegment {
            units: p.units.clone(),
            sent: sent.iter().map(|&f| (f, h.clone())).collect(),
            rec_end: h.clone(),
            quant: p.quant,
        })
        .collect();
    Segment { start: s, end: e, sent, parts, strategy: prev.strategy, intra: false }
}

#[cfg(test)]
#[allow(clippy::indexing_slicing, clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::fap::{FapFrame, FapSequence};

    fn seq(values: &[i32]) -> FapSequence {
        let mut s = FapSequence::new("t", 25.0);
        for (n, &v) in values.iter().enumerate() {
            let mut f = FapFrame::new(n as u32);
            f.set(3, v); // open_jaw, QP 4
            s.frames.push(f);
        }
        s
    }

    #[test]
    fn held_values_within_the_limit_are_not_sent() {
        let part = PartInput::face(&seq(&[100, 104, 108, 140, 141]), &super::super::ErrorLimits::uniform(10));
        let held = vec![vec![0; part.slots()]];
        let seg = plan_segment(&[&part], &held, 0, 5, &[1], Strategy::Nearest, 4).unwrap();
        // 104 and 108 hold 100 within 10; 140 is sent; 141 is the last frame (sent, level 0).
        assert_eq!(seg.sent, vec![0, 3, 4]);
        let slot = part.slot_of_fap(3).unwrap();
        let recs: Vec<i32> = seg.parts[0].sent.iter().map(|(_, r)| r[slot]).collect();
        assert_eq!(recs, vec![100, 140, 140]);
        assert!(seg.parts[0].units[2]);
    }

    #[test]
    fn lazy_moves_the_least_and_nearest_to_the_value() {
        // Step 4 * 5 = 20, limit 10: from 0 to 100 lazy takes ceil(90/20) = 5 steps (100),
        // to 95 it takes 5 steps (100, off by 5); nearest takes quantise(95, 20) = 5 too.
        assert_eq!(inter_level(95, 20, 10, SlotKind::Low, Strategy::Lazy), 5);
        assert_eq!(inter_level(31, 20, 10, SlotKind::Low, Strategy::Lazy), 2);
        assert_eq!(inter_level(31, 20, 10, SlotKind::Low, Strategy::Nearest), 2);
        assert_eq!(inter_level(29, 20, 10, SlotKind::Low, Strategy::Lazy), 1);
        assert_eq!(inter_level(-29, 20, 10, SlotKind::Low, Strategy::Lazy), -1);
        assert_eq!(inter_level(10, 20, 10, SlotKind::Low, Strategy::Lazy), 0);
        assert_eq!(inter_level(3, 0, 0, SlotKind::Select, Strategy::Lazy), 3);
    }

    #[test]
    fn unchanged_parameters_leave_the_mask_and_the_quantiser_follows_the_limits() {
        let mut s = seq(&[0, 0, 0]);
        for f in &mut s.frames {
            f.set(48, 5000); // head_pitch, QP 128
        }
        s.frames[2].set(3, 30);
        let part = PartInput::face(&s, &super::super::ErrorLimits::uniform(20));
        let units = segment_units(&part, &vec![0; part.slots()], 0, 3);
        assert!(units[2] && units[47]);
        // FAP 3 (QP 4) with limit 20: floor(4 q / 2) <= 20 gives q <= 10; FAP 48 (QP 128) none.
        assert_eq!(max_quant(&part, &units), 0);
        let held = {
            let mut h = vec![0; part.slots()];
            h[part.slot_of_fap(48).unwrap()] = 5000;
            h
        };
        let units = segment_units(&part, &held, 0, 3);
        assert!(units[2] && !units[47]);
        assert_eq!(max_quant(&part, &units), 10);
    }

    #[test]
    fn a_difference_past_the_widest_range_asks_for_an_i_frame() {
        // q 1, QP 4: 1860 levels = 7440 units.
        let part = PartInput::face(&seq(&[-7000, 7000]), &super::super::ErrorLimits::uniform(0));
        let held = vec![vec![0; part.slots()]];
        assert_eq!(plan_segment(&[&part], &held, 0, 2, &[1], Strategy::Lazy, 1), Err(TrackError::Split(1)));
        let part = PartInput::face(&seq(&[8000]), &super::super::ErrorLimits::uniform(0));
        assert!(matches!(plan_segment(&[&part], &held, 0, 1, &[1], Strategy::Lazy, 0), Err(TrackError::Infeasible(_))));
    }
}
