//! From planned segments to the encoder's input: target sequences (the exact reconstruction
//! of every sent frame) and one [`FrameControl`] per sent frame (I/P, quantisers, timing with
//! the skips), encoded by the project's encoder with the real bit count.

use super::parts::{PartInput, PartKind};
use super::track::Segment;
use crate::bap::BapSequence;
use crate::bitstream::model::FenwickModel;
use crate::bitstream::syntax::{FrameRate, Timing};
use crate::bitstream::{encode_fba_controlled, EncodeError, Encoded, EncoderSettings, FrameControl};
use crate::fap::FapSequence;

/// What the encoder gets for a list of segments.
pub struct Assembled {
    /// Face targets (when there is a face part).
    pub face: Option<FapSequence>,
    /// Body targets.
    pub body: Option<BapSequence>,
    /// One control per sent frame.
    pub controls: Vec<FrameControl>,
    /// Input frame index of each sent frame.
    pub sent: Vec<usize>,
}

/// The frame number of input frame `f` (face numbers first).
pub fn number(parts: &[&PartInput], f: usize) -> u32 {
    parts.iter().find_map(|p| p.numbers.get(f).copied()).unwrap_or(0)
}

/// Build the encoder input of `segments` (in order; the first sent frame of a segment whose
/// `intra` is set is an I frame).
pub fn assemble(parts: &[&PartInput], segments: &[Segment], rate: FrameRate, name: &str, fps: f64) -> Assembled {
    let mut face = FapSequence::new(name, fps);
    let mut body = BapSequence::new(name, fps);
    let mut controls = Vec::new();
    let mut sent = Vec::new();
    for seg in segments {
        let mut cursor = vec![0usize; parts.len()];
        for (j, &f) in seg.sent.iter().enumerate() {
            let intra = seg.intra && j == 0;
            let num = number(parts, f);
            let mut control = FrameControl { intra, ..FrameControl::default() };
            for ((part, ps), cur) in parts.iter().zip(&seg.parts).zip(cursor.iter_mut()) {
                if f >= part.frames() {
                    continue;
                }
                let Some((g, rec)) = ps.sent.get(*cur) else { continue };
                if *g != f {
                    continue;
                }
                *cur += 1;
                match part.kind {
                    PartKind::Face => {
                        face.frames.push(part.face_frame(f, num, &ps.units, rec));
                        if intra {
                            control.fap_quant = Some(ps.quant);
                        }
                    }
                    PartKind::Body(_) => {
                        body.frames.push(part.body_frame(num, &ps.units, rec));
                        if intra {
                            control.bap_quant = Some(ps.quant);
                        }
                    }
                }
            }
            controls.push(control);
            sent.push(f);
        }
    }
    // Timing: the frame rate in every I frame, the gap to the next sent frame as the skip.
    let numbers: Vec<u32> = sent.iter().map(|&f| number(parts, f)).collect();
    for (k, c) in controls.iter_mut().enumerate() {
        let next = numbers.get(k + 1).copied();
        let skip = match (numbers.get(k), next) {
            (Some(&a), Some(b)) if b > a + 1 => Some(b - a - 1),
            _ => None,
        };
        c.timing = Some(Timing { frame_rate: Some(rate), time_code: None, skip });
    }
    Assembled {
        face: parts.iter().any(|p| p.kind == PartKind::Face).then_some(face),
        body: parts.iter().any(|p| matches!(p.kind, PartKind::Body(_))).then_some(body),
        controls,
        sent,
    }
}

/// Encode assembled segments.
pub fn encode_segments(
    parts: &[&PartInput],
    segments: &[Segment],
    settings: &EncoderSettings,
    rate: FrameRate,
) -> Result<(Encoded, Vec<usize>), EncodeError> {
    let fps = rate.rate(false);
    let a = assemble(parts, segments, rate, "", fps);
    let enc = encode_fba_controlled::<FenwickModel>(a.face.as_ref(), a.body.as_ref(), settings, &a.controls)?;
    Ok((enc, a.sent))
}
