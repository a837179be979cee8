//! Rate control for the FAP/BAP encoder (issue 21): the smallest stream whose every input
//! value decodes within a limit on held values, or the smallest limit that fits a bit rate.
//!
//! One sub-job per file:
//! - [`limits`]: the limits (one E, or per group / per FAP / per BAP from a file);
//! - [`parts`]: face and body inputs as slots with their steps and limits;
//! - [`track`]: one segment's closed loop: mask, frames sent, levels (the held-value bound);
//! - [`assemble`]: segments to target sequences and frame controls for the encoder;
//! - [`search`]: quantisers, strategies and segment lengths compared by real bits;
//! - [`verify`]: decode the stream strictly and measure the held-value distances;
//! - [`report`]: what was chosen, for `--stats` and `--json`;
//! - [`bitrate`]: the smallest limit whose stream fits a rate and buffer.
//!
//! The stream is written by the project's encoder ([`crate::bitstream::encode_fba_controlled`])
//! from per-frame controls: I frames send all four range blocks for every masked FAP, so the
//! stream parses from every I frame; hazard avoidance (VQ-14, VQ-28) applies as usual.
//! A parameter a segment does not mask keeps the value decoded before that segment, so a
//! decoder that starts at a later I frame sees it only once a segment masks it again.

pub mod assemble;
pub mod bitrate;
pub mod limits;
pub mod parts;
pub mod report;
pub mod search;
pub mod track;
pub mod verify;

pub use bitrate::{encode_bitrate, BitrateRequest, BitrateResult};
pub use limits::{ErrorLimits, LimitsError};
pub use report::RateReport;
pub use search::SearchSpace;
pub use track::Strategy;

use crate::bap::BapSequence;
use crate::bitstream::{encode_fba, DecoderOptions, EncodeError, Encoded, EncoderSettings};
use crate::fap::FapSequence;
use parts::{PartInput, PartKind};

/// Why rate control refused or failed.
#[derive(Debug, thiserror::Error)]
pub enum RateError {
    /// The request cannot be met (the message says why).
    #[error("impossible request: {0}")]
    Impossible(String),
    /// The encoder refused the input.
    #[error(transparent)]
    Encode(#[from] EncodeError),
    /// A bad limits file.
    #[error(transparent)]
    Limits(#[from] LimitsError),
    /// The written stream broke its own bound (a bug; never returned as a stream).
    #[error("internal error: the rate-controlled stream {0}")]
    Internal(String),
}

/// A `--max-error` request.
#[derive(Clone, Debug, PartialEq)]
pub struct RateRequest {
    /// Limits per parameter.
    pub limits: ErrorLimits,
    /// Search space.
    pub space: SearchSpace,
    /// Plain encoder settings to compare against (their stream is kept when it is smaller
    /// and within the limits).
    pub baselines: Vec<(String, EncoderSettings)>,
}

impl RateRequest {
    /// One limit everywhere, automatic search, the default encoder (ranges 31 and tight) as
    /// baselines.
    pub fn uniform(e: i32, settings: &EncoderSettings) -> Self {
        let tight = EncoderSettings { ranges: crate::bitstream::RangeChoice::Tightest, ..settings.clone() };
        RateRequest {
            limits: ErrorLimits::uniform(e),
            space: SearchSpace::default(),
            baselines: vec![("default settings".into(), settings.clone()), ("--ranges tight".into(), tight)],
        }
    }
}

/// The stream and what was chosen.
#[derive(Clone, Debug)]
pub struct RateEncoded {
    /// The stream (as the encoder returns it).
    pub encoded: Encoded,
    /// The report.
    pub report: RateReport,
}

fn check_order(numbers: &[u32]) -> Result<(), EncodeError> {
    for (k, w) in numbers.windows(2).enumerate() {
        if let [a, b] = *w {
            if b <= a {
                return Err(EncodeError::FrameOrder { frame: k + 1, number: b, previous: a });
            }
        }
    }
    Ok(())
}

/// The smallest stream (of those searched, and of the baselines) in which every input value
/// decodes within its limit on held values. `settings` gives the switches the search does not
/// choose (mask types, hazards, BQP table, frame rate, ranges: [`crate::bitstream::RangeChoice::Tightest`]
/// is the rate-control default).
pub fn encode_max_error(
    face: Option<&FapSequence>,
    body: Option<&BapSequence>,
    settings: &EncoderSettings,
    req: &RateRequest,
) -> Result<RateEncoded, RateError> {
    if face.is_none() && body.is_none() {
        return Err(RateError::Impossible("no face and no body input".into()));
    }
    if let Some(e) = req.limits.fap.iter().chain(&req.limits.bap).find(|&&e| e < 0) {
        return Err(RateError::Impossible(format!("a negative error limit ({e}) cannot be met")));
    }
    let face_part = face.map(|f| PartInput::face(f, &req.limits));
    let body_part = body.map(|b| PartInput::body(b, &req.limits, settings.bqp_table));
    let parts: Vec<&PartInput> = face_part.iter().chain(body_part.iter()).collect();
    for p in &parts {
        check_order(&p.numbers)?;
    }
    let fps = settings
        .frame_rate
        .unwrap_or_else(|| face.map_or_else(|| body.map_or(25.0, |b| b.frame_rate), |f| f.frame_rate));
    let mut warnings = Vec::new();
    let rate = crate::bitstream::encode::frame_rate_fields(fps, settings, &mut warnings)?;
    let found = search::search(&parts, &req.space, settings, rate).map_err(|e| match e {
        search::SearchError::Impossible(m) => RateError::Impossible(m),
        search::SearchError::Encode(e) => RateError::Encode(e),
    })?;
    let out = verify::decode_strict(&found.encoded.bytes).map_err(RateError::Internal)?;
    let chk = verify::check(&parts, &out);
    if chk.violations() > 0 {
        return Err(RateError::Internal(format!(
            "has {} values beyond their limits (worst {} at {:?})",
            chk.violations(),
            chk.max_error(),
            chk.parts.iter().find_map(|w| w.at.clone())
        )));
    }
    if out.sequence.frames != found.encoded.reconstruction.frames {
        return Err(RateError::Internal("decodes differently from the encoder's reconstruction".into()));
    }
    let mut best = (found.encoded, "rate control".to_string(), Some(found.segments), found.segment_length);
    let mut baselines = Vec::new();
    for (label, s) in &req.baselines {
        let Ok(enc) = encode_fba(face, body, s) else { continue };
        let Ok(out) = verify::decode_strict(&enc.bytes) else { continue };
        let c = verify::check(&parts, &out);
        baselines.push((label.clone(), enc.stats.bits, c.max_error()));
        if c.violations() == 0 && enc.stats.bits < best.0.stats.bits {
            best = (enc, format!("baseline ({label}): smaller than rate control here"), None, 0);
        }
    }
    let (encoded, chosen, segments, segment_length) = best;
    let traced = crate::bitstream::decode(&encoded.bytes, &DecoderOptions { trace: true, ..DecoderOptions::default() });
    let chk = verify::check(&parts, &traced);
    let n = parts.iter().map(|p| p.frames()).max().unwrap_or(0);
    let span = parts.iter().filter_map(|p| Some(p.numbers.last()? - p.numbers.first()? + 1)).max().unwrap_or(0);
    let seconds = f64::from(span) / rate.rate(false).max(1e-9);
    let (fap_group_bits, mut bap_group_bits) = report::group_bits(&traced);
    if body.is_none() {
        bap_group_bits.clear();
    }
    let segs = segments.unwrap_or_default();
    let mut r = RateReport {
        chosen,
        input_frames: n,
        sent_frames: traced.frames.len(),
        skipped_frames: n.saturating_sub(traced.frames.len()),
        intra_frames: traced.frames.iter().filter(|f| f.is_intra).map(|f| f.index).collect(),
        segment_length,
        segments: segs
            .iter()
            .map(|s| report::SegmentReport {
                start: s.start,
                end: s.end,
                intra: s.intra,
                fap_quant: parts.iter().zip(&s.parts).find(|(p, _)| p.kind == PartKind::Face).map(|(_, ps)| ps.quant),
                bap_quant: parts
                    .iter()
                    .zip(&s.parts)
                    .find(|(p, _)| matches!(p.kind, PartKind::Body(_)))
                    .map(|(_, ps)| ps.quant),
                masked_faps: parts
                    .iter()
                    .zip(&s.parts)
                    .filter(|(p, _)| p.kind == PartKind::Face)
                    .map(|(_, ps)| ps.units.iter().filter(|&&u| u).count())
                    .sum(),
                masked_baps: parts
                    .iter()
                    .zip(&s.parts)
                    .filter(|(p, _)| matches!(p.kind, PartKind::Body(_)))
                    .map(|(_, ps)| ps.units.iter().filter(|&&u| u).count())
                    .sum(),
                sent: s.sent.len(),
                strategy: format!("{:?}", s.strategy),
            })
            .collect(),
        range_codes: report::range_codes(&traced),
        bits: encoded.stats.bits,
        bytes: encoded.bytes.len(),
        seconds,
        kbit_per_s: encoded.stats.bits as f64 / seconds.max(1e-9) / 1000.0,
        frame_bits: encoded.stats.frame_bits.clone(),
        fap_group_bits,
        bap_group_bits,
        max_error: 0,
        max_blend_error: 0,
        worst_at: None,
        group_error: Vec::new(),
        baselines,
        warnings: encoded.stats.warnings.iter().cloned().chain(warnings).collect(),
    };
    report::apply_check(&mut r, &chk);
    Ok(RateEncoded { encoded, report: r })
}
