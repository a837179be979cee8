//! The check of a written stream: decode it with the strict decoder and measure, for every
//! input frame and every parameter the input masks, the distance to the held decoded value
//! (the last value decoded for it at or before that frame; 0 before any). Nothing is trusted
//! from the plan: this is what a user of the stream gets.

use super::parts::{PartInput, PartKind, SlotKind};
use crate::bitstream::{decode, DecodeOutput, DecoderOptions};

/// The worst distance of one part.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Worst {
    /// Largest distance over low-level FAPs (FAPU / 1e-5 rad) or BAPs (BAP units).
    pub max_error: i64,
    /// Largest distance of a viseme blend or expression intensity (face only).
    pub max_blend_error: i64,
    /// Where: (input frame index, parameter label), when any distance is non-zero.
    pub at: Option<(usize, String)>,
    /// Values beyond their limit (0 in a stream rate control wrote).
    pub violations: u64,
    /// Worst distance per group (FAP groups 1..=10 or BAP groups 1..=24), index group - 1.
    pub per_group: Vec<i64>,
}

/// The check of one stream.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Check {
    /// Per part, in the order given.
    pub parts: Vec<Worst>,
    /// Decoded frames.
    pub decoded_frames: usize,
}

impl Check {
    /// The largest low-level / BAP distance of all parts.
    pub fn max_error(&self) -> i64 {
        self.parts.iter().map(|w| w.max_error).max().unwrap_or(0)
    }
    /// Values beyond their limits.
    pub fn violations(&self) -> u64 {
        self.parts.iter().map(|w| w.violations).sum()
    }
}

/// Decode `bytes` strictly; `Err` with the reason when it does not decode cleanly.
pub fn decode_strict(bytes: &[u8]) -> Result<DecodeOutput, String> {
    let out = decode(bytes, &DecoderOptions { strict: true, resync: false, ..DecoderOptions::default() });
    if let Some(e) = &out.error {
        return Err(format!("the stream does not decode: {e}"));
    }
    if out.end_bit.is_none() {
        return Err("the stream has no end code".into());
    }
    Ok(out)
}

/// Decoded slots per decoded frame number of one part.
fn decoded_slots(part: &PartInput, out: &DecodeOutput) -> Vec<(u32, Vec<bool>, Vec<i32>)> {
    match part.kind {
        PartKind::Face => out
            .sequence
            .frames
            .iter()
            .map(|f| {
                let (m, v) = PartInput::face_slots(f);
                (f.number, m, v)
            })
            .collect(),
        PartKind::Body(_) => out.body.frames.iter().map(|f| (f.number, f.mask.clone(), f.values.clone())).collect(),
    }
}

/// The group (1-based) of a slot's unit.
fn group_of(part: &PartInput, slot: usize) -> usize {
    let unit = part.unit(slot);
    match part.kind {
        PartKind::Face => crate::fap::tables::FAPS.get(unit).map_or(1, |f| usize::from(f.group)),
        PartKind::Body(_) => crate::bap::tables::BAPS.get(unit).map_or(1, |b| usize::from(b.group)),
    }
}

/// Measure the held-value distances of `out` against the inputs. Decoded frame number d
/// stands for input number `first + d` (the first input frame is always sent).
pub fn check(parts: &[&PartInput], out: &DecodeOutput) -> Check {
    let mut result = Check { parts: Vec::new(), decoded_frames: out.frames.len() };
    for part in parts {
        let groups = match part.kind {
            PartKind::Face => crate::fap::tables::NUM_FAP_GROUPS,
            PartKind::Body(_) => crate::bap::tables::NUM_BAP_GROUPS,
        };
        let mut w = Worst { per_group: vec![0; groups], ..Worst::default() };
        let decoded = decoded_slots(part, out);
        let first = part.numbers.first().copied().unwrap_or(0);
        let mut held = vec![0i32; part.slots()];
        let mut next = decoded.iter().peekable();
        for (f, ((mask, values), &number)) in part.mask.iter().zip(&part.values).zip(&part.numbers).enumerate() {
            let rel = number.saturating_sub(first);
            while let Some((_, m, v)) = next.next_if(|(d, _, _)| *d <= rel) {
                for (slot, h) in held.iter_mut().enumerate() {
                    if m.get(slot).copied().unwrap_or(false) {
                        *h = v.get(slot).copied().unwrap_or(0);
                    }
                }
            }
            for (slot, ((&m, &v), &h)) in mask.iter().zip(values).zip(&held).enumerate() {
                if !m {
                    continue;
                }
                let d = (i64::from(v) - i64::from(h)).abs();
                let kind = part.kind(slot);
                let limit = if kind == SlotKind::Select { 0 } else { i64::from(part.limit(slot)) };
                if d > limit {
                    w.violations += 1;
                }
                let worst = if kind == SlotKind::Low { &mut w.max_error } else { &mut w.max_blend_error };
                if d > *worst {
                    *worst = d;
                    w.at = Some((f, part.label(slot)));
                }
                if let Some(g) = w.per_group.get_mut(group_of(part, slot) - 1) {
                    *g = (*g).max(d);
                }
            }
        }
        result.parts.push(w);
    }
    result
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;
    use crate::bitstream::{encode, EncoderSettings};
    use crate::fap::{FapFrame, FapSequence};

    #[test]
    fn the_default_encoder_at_quant_2_is_off_by_at_most_half_a_step() {
        let mut seq = FapSequence::new("t", 25.0);
        for (n, v) in [250, 262, 270, 301].into_iter().enumerate() {
            let mut f = FapFrame::new(n as u32);
            f.set(3, v); // QP 4, fap_quant 2: step 8
            seq.frames.push(f);
        }
        let enc = encode(&seq, &EncoderSettings { fap_quant: 2, ..EncoderSettings::default() }).unwrap();
        let out = decode_strict(&enc.bytes).unwrap();
        let part = PartInput::face(&seq, &super::super::ErrorLimits::uniform(4));
        let c = check(&[&part], &out);
        // 250 -> 248, 262 -> 264, 270 -> 272, 301 -> 304: worst 3 at frame 3.
        assert_eq!(c.parts[0].max_error, 3);
        assert_eq!(c.parts[0].at, Some((3, "FAP 3 open_jaw".to_string())));
        assert_eq!(c.violations(), 0);
        assert_eq!(c.parts[0].per_group[1], 3);
        let tight = PartInput::face(&seq, &super::super::ErrorLimits::uniform(2));
        assert_eq!(check(&[&tight], &out).violations(), 1);
    }

    #[test]
    fn a_skipped_frame_is_measured_on_the_held_value() {
        let mut seq = FapSequence::new("t", 25.0);
        let mut sent = FapSequence::new("t", 25.0);
        for (n, v) in [100, 107, 90].into_iter().enumerate() {
            let mut f = FapFrame::new(n as u32);
            f.set(3, v);
            if n != 1 {
                sent.frames.push(f.clone());
            }
            seq.frames.push(f);
        }
        let enc = encode(&sent, &EncoderSettings { fap_quant: 0, ..EncoderSettings::default() }).unwrap();
        let out = decode_strict(&enc.bytes).unwrap();
        let c = check(&[&PartInput::face(&seq, &super::super::ErrorLimits::uniform(7))], &out);
        assert_eq!((c.parts[0].max_error, c.violations()), (7, 0));
        assert_eq!(c.parts[0].at, Some((1, "FAP 3 open_jaw".to_string())));
    }
}
