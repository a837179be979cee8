//! The encoder: I/P decisions, closed-loop quantisation, range choice, emission, and the
//! checks for streams a visage decoder would misread (VQ-14, VQ-28). One file per sub-job:
//!
//! - [`schedule`]: which frames are I frames, quantisers and given codes per frame, timing;
//! - [`plan`]: quantises every frame against the previous reconstruction (this does not
//!   depend on the ranges);
//! - [`ranges`]: the range codes of every I frame from the levels of its group of pictures;
//! - [`emit`]: writes the bits;
//! - [`hazard`]: finds the visage hazards in the result; with [`HazardPolicy::Avoid`] a plane
//!   start code is put before the frame concerned, or a P frame becomes an I frame, and the
//!   stream is rebuilt.
//!
//! FAPs 3..68 and BAPs go through the same loops ([`super::paramset::ParamSet`]); FAPs 1 and 2
//! (visemes, expressions) are the face part's extension of them.

use std::collections::BTreeSet;

use super::error::EncodeError;
use super::model::{AdaptiveModel, FenwickModel};
use super::paramset::{Baps, Faps};
use super::quant::MAX_RANGE_CODE;
use super::settings::{EncoderSettings, FrameControl, HazardPolicy, RangeChoice};
use crate::bap::BapSequence;
use crate::fap::FapSequence;

pub mod emit;
pub mod hazard;
pub mod plan;
pub mod ranges;
pub mod schedule;

pub use hazard::{Hazard, HazardKind};
pub use plan::{PlannedBody, PlannedFrame, PlannedParams};
pub(crate) use schedule::frame_rate_fields;
use schedule::Schedule;

/// Rebuild rounds the hazard avoidance may take.
const MAX_AVOIDANCE_ROUNDS: usize = 16;
/// At most this many frames become I frames by [`EncoderSettings::intra_fallback`] (each costs
/// one more planning round); past it the range error is returned.
const MAX_INTRA_FALLBACKS: usize = 256;

/// Encoder statistics.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct EncodeStats {
    /// Frames coded.
    pub frames: usize,
    /// I frames among them.
    pub intra_frames: usize,
    /// Stream length in bits.
    pub bits: u64,
    /// Stuffing bits inserted by the arithmetic coder.
    pub stuffing_bits: u64,
    /// Bits per frame.
    pub frame_bits: Vec<u64>,
    /// Frames preceded by a plane start code to avoid a hazard.
    pub start_codes_inserted: Vec<usize>,
    /// Frames made I frames to avoid a hazard.
    pub forced_intra: Vec<usize>,
    /// Hazards left in the stream (policy Report, or not avoidable).
    pub hazards: Vec<Hazard>,
    /// Notes (frame rate not representable, ...).
    pub warnings: Vec<String>,
}

/// The encoder's result.
#[derive(Clone, Debug, PartialEq)]
pub struct Encoded {
    /// The `.fba` stream.
    pub bytes: Vec<u8>,
    /// What a decoder reconstructs from it (face part).
    pub reconstruction: FapSequence,
    /// The body part's reconstruction (when a body sequence was given).
    pub body_reconstruction: Option<BapSequence>,
    /// Statistics.
    pub stats: EncodeStats,
}

/// Encode a face-only sequence with the fast model.
pub fn encode(seq: &FapSequence, settings: &EncoderSettings) -> Result<Encoded, EncodeError> {
    encode_with::<FenwickModel>(seq, settings)
}

/// Encode a face-only sequence with a chosen model implementation (bit-identical for every
/// correct model).
pub fn encode_with<M: AdaptiveModel>(seq: &FapSequence, settings: &EncoderSettings) -> Result<Encoded, EncodeError> {
    encode_fba_with::<M>(Some(seq), None, settings)
}

/// Encode face and/or body animation with the fast model. Frame k carries the face part when
/// `face` has a frame k and the body part when `body` has one; frame numbers (and skips)
/// come from the face frames when present, else from the body frames.
pub fn encode_fba(
    face: Option<&FapSequence>,
    body: Option<&BapSequence>,
    settings: &EncoderSettings,
) -> Result<Encoded, EncodeError> {
    encode_fba_with::<FenwickModel>(face, body, settings)
}

/// [`encode_fba`] with a chosen model implementation.
pub fn encode_fba_with<M: AdaptiveModel>(
    face: Option<&FapSequence>,
    body: Option<&BapSequence>,
    settings: &EncoderSettings,
) -> Result<Encoded, EncodeError> {
    encode_fba_controlled::<M>(face, body, settings, &[])
}

/// [`encode_fba_with`] with the I/P decision, quantisers, range codes and timing fields of
/// every frame given by `controls` (one per frame; an EPF run, see [`super::epf`]). An empty
/// slice decides everything from `settings`.
pub fn encode_fba_controlled<M: AdaptiveModel>(
    face: Option<&FapSequence>,
    body: Option<&BapSequence>,
    settings: &EncoderSettings,
    controls: &[FrameControl],
) -> Result<Encoded, EncodeError> {
    if settings.fap_quant > 31 || settings.bap_quant > 31 {
        return Err(EncodeError::Setting(format!(
            "fap_quant {} / bap_quant {} not in 0..=31",
            settings.fap_quant, settings.bap_quant
        )));
    }
    if let RangeChoice::Fixed(c) = settings.ranges {
        if c > MAX_RANGE_CODE {
            return Err(EncodeError::Setting(format!("range code {c} is not in 0..=31")));
        }
    }
    let empty_face = FapSequence::new("", face.or(None).map_or(25.0, |f| f.frame_rate));
    let face_seq = face.unwrap_or(&empty_face);
    let empty_body = BapSequence::new("", body.map_or(25.0, |b| b.frame_rate));
    let body_seq = body.unwrap_or(&empty_body);
    let n = face_seq.frames.len().max(body_seq.frames.len());
    let mut warnings = Vec::new();
    let default_rate = if face.is_some() { face_seq.frame_rate } else { body_seq.frame_rate };
    let rate = frame_rate_fields(settings.frame_rate.unwrap_or(default_rate), settings, &mut warnings)?;
    if face.is_none() && body.is_some() && rate.seconds != 0 {
        warnings.push("a visage decoder ignores the fraction of a body-only frame rate (VQ-29)".into());
    }
    if !controls.is_empty() && controls.len() != n {
        return Err(EncodeError::Setting(format!("{} frame controls for {n} frames", controls.len())));
    }
    let mut numbers: Vec<u32> = (0..n)
        .map(|k| face_seq.frames.get(k).map(|f| f.number).or(body_seq.frames.get(k).map(|f| f.number)).unwrap_or(0))
        .collect();
    let skips = if controls.is_empty() {
        schedule::skips(&numbers, settings)?
    } else {
        // Controlled timing: the decoder's frame count is the running sum of the skips.
        let s: Vec<u32> = controls.iter().map(|c| c.timing.and_then(|t| t.skip).unwrap_or(0)).collect();
        let mut next = 0u32;
        for (num, &skip) in numbers.iter_mut().zip(&s) {
            *num = next;
            next = next.saturating_add(1).saturating_add(skip);
        }
        s
    };

    let mut forced = BTreeSet::new();
    let mut start_codes = BTreeSet::new();
    let mut round = 0;
    let mut fallbacks = 0;
    loop {
        let intra = if controls.is_empty() {
            schedule::intra_flags(face_seq, body_seq, n, settings, &forced)
        } else {
            schedule::controlled_intra_flags(face_seq, body_seq, settings, controls, &forced)?
        };
        let sched = Schedule::new(settings, controls, &intra)?;
        let mut plan = plan::plan_face(face_seq, settings, &intra, &sched.fap_quant)?;
        let mut bplan = plan::plan_body(body_seq, settings, &intra, &sched.bap_quant)?;
        renumber(&mut plan, &mut bplan, &numbers, settings.skips_from_numbers || !controls.is_empty());
        let (fq, bq) = (settings.fap_quant, settings.bap_quant);
        let ranges =
            ranges::choose_ranges::<Faps, _>(face_seq, &plan, &sched.fap_quant, fq, &sched.fap_codes, settings)
                .and_then(|codes| {
                    let bcodes = ranges::choose_ranges::<Baps, _>(
                        body_seq,
                        &bplan,
                        &sched.bap_quant,
                        bq,
                        &sched.bap_codes,
                        settings,
                    )?;
                    Ok((codes, bcodes))
                });
        let (codes, bcodes) = match ranges {
            Ok(c) => c,
            Err(e) => match schedule::intra_fallback_frame(&e, settings, controls, &intra) {
                Some(frame) if fallbacks < MAX_INTRA_FALLBACKS => {
                    fallbacks += 1;
                    forced.insert(frame);
                    warnings.push(format!("frame {frame} coded as an I frame: {e}"));
                    continue;
                }
                _ => return Err(e),
            },
        };
        let parts = emit::Parts { face: face_seq, plan: &plan, codes: &codes, bplan: &bplan, bcodes: &bcodes };
        let built = emit::emit::<M>(&parts, settings, &intra, rate, &skips, &start_codes, &sched)?;
        let hazards = hazard::find_hazards(&built);
        round += 1;
        let mut changed = false;
        if settings.hazards == HazardPolicy::Avoid && round < MAX_AVOIDANCE_ROUNDS {
            for h in &hazards {
                changed |= hazard::avoid(h, &built, &intra, &mut forced, &mut start_codes);
            }
        }
        if changed {
            continue;
        }
        if settings.hazards == HazardPolicy::Refuse {
            if let Some(h) = hazards.first() {
                return Err(EncodeError::Hazard { frame: h.frame, hazard: h.to_string() });
            }
        }
        warnings.extend(hazards.iter().map(|h| h.to_string()));
        let stats = EncodeStats {
            frames: n,
            intra_frames: intra.iter().filter(|&&i| i).count(),
            bits: built.writer.len(),
            stuffing_bits: built.stuffed,
            frame_bits: built.frames.iter().map(|f| f.end - f.start).collect(),
            start_codes_inserted: start_codes.into_iter().collect(),
            forced_intra: forced.into_iter().collect(),
            hazards,
            warnings,
        };
        let reconstruction = FapSequence {
            name: face_seq.name.clone(),
            frame_rate: rate.rate(false),
            frames: plan.iter().map(|p| p.rec.clone()).collect(),
        };
        let body_reconstruction = body.map(|b| BapSequence {
            name: b.name.clone(),
            frame_rate: rate.rate(false),
            frames: bplan.iter().map(|p| p.rec.clone()).collect(),
        });
        return Ok(Encoded { bytes: built.writer.into_bytes(), reconstruction, body_reconstruction, stats });
    }
}

/// Frame numbers as the decoder counts them (skips included), starting at 0.
fn renumber(plan: &mut [PlannedFrame], bplan: &mut [PlannedBody], numbers: &[u32], from_numbers: bool) {
    let first = numbers.first().copied().unwrap_or(0);
    for (k, &num) in numbers.iter().enumerate() {
        let n = if from_numbers { num.saturating_sub(first) } else { k as u32 };
        if let Some(p) = plan.get_mut(k) {
            p.rec.number = n;
        }
        if let Some(p) = bplan.get_mut(k) {
            p.rec.number = n;
        }
    }
}
