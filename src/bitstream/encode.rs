//! The encoder: I/P decisions, closed-loop quantisation, range choice, emission, and the
//! checks for streams a visage decoder would misread (VQ-14, VQ-28).
//!
//! Three passes: [`plan`] quantises every frame against the previous reconstruction (this
//! does not depend on the ranges), [`choose_ranges`] picks the range codes of every I frame
//! from the levels of its group of pictures, and `emit` writes the bits. The result is
//! checked for the visage hazards; with [`HazardPolicy::Avoid`] a plane start code is put
//! before the frame concerned, or a P frame becomes an I frame, and the stream is rebuilt.

use std::collections::BTreeSet;

use super::arith::{ArithEncoder, SegmentEnd, REWIND_BITS, ZERO_RUN_LIMIT};
use super::bits::{peek_position, BitWriter};
use super::error::EncodeError;
use super::model::{AdaptiveModel, CumTable, FenwickModel, Uniform};
use super::quant::{self, MAX_RANGE_CODE};
use super::settings::{EncoderSettings, FrameControl, HazardPolicy, MaskTypeChoice, RangeChoice};
use super::state::{BodyState, FaceState, EXPRESSION_FIELDS, MAX_EXPRESSION, MAX_VISEME, VISEME_FIELDS};
use super::syntax::{
    is_plane_start_code, FaceIntraHeader, FrameRate, GroupMask, MaskType, PlaneHeader, RangeBlock, Timing,
    BAP_PARAMSET_MASK, END_CODE, FAP_PARAMSET_MASK, FBA_OBJECT_PLANE_START_CODE, FBA_OBJECT_START_CODE,
    PREDICTIVE_CODING_TYPE, STUFFING_BYTE,
};
use crate::bap::BapSequence;
use crate::fap::frame::fap_label;
use crate::fap::tables::{group_index_ranges, FAPS, GROUP_START, NUM_FAPS, NUM_FAP_GROUPS};
use crate::fap::{ExpressionParams, FapFrame, FapSequence, VisemeParams};

/// Rebuild rounds the hazard avoidance may take.
const MAX_AVOIDANCE_ROUNDS: usize = 16;
/// At most this many frames become I frames by [`EncoderSettings::intra_fallback`] (each costs
/// one more planning round); past it the range error is returned.
const MAX_INTRA_FALLBACKS: usize = 256;

/// What a visage decoder would get wrong.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub enum HazardKind {
    /// VQ-14: the decoder's look-ahead beyond this segment's end meets the 22-zero rule.
    LookaheadStuffing {
        /// "viseme", "expression" or "fap".
        segment: &'static str,
    },
    /// VQ-28: the 32 bits at the peek before this frame read as a start or end code.
    StartCodeEmulation {
        /// The word seen.
        word: u32,
    },
}

/// One hazard found in the produced stream.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Hazard {
    /// Frame index.
    pub frame: usize,
    /// Bit position (segment end or peek position).
    pub bit: u64,
    /// What.
    pub kind: HazardKind,
}

impl std::fmt::Display for Hazard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.kind {
            HazardKind::LookaheadStuffing { segment } => write!(
                f,
                "bit {}: the {segment} segment of frame {} ends in zeros that a visage decoder's look-ahead \
                 takes for stuffing (VQ-14)",
                self.bit, self.frame
            ),
            HazardKind::StartCodeEmulation { word } => write!(
                f,
                "bit {}: the byte-aligned peek before frame {} reads {word:#010x}, a start/end code (VQ-28)",
                self.bit, self.frame
            ),
        }
    }
}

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
        skips(&numbers, settings)?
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
            intra_flags(face_seq, body_seq, n, settings, &forced)
        } else {
            controlled_intra_flags(face_seq, body_seq, settings, controls, &forced)?
        };
        let sched = Schedule::new(settings, controls, &intra)?;
        let mut plan = plan_scheduled(face_seq, settings, &intra, &sched.fap_quant)?;
        let mut bplan = super::body::plan(body_seq, settings, &intra, &sched.bap_quant)?;
        renumber(&mut plan, &mut bplan, &numbers, settings.skips_from_numbers || !controls.is_empty());
        let ranges = choose_ranges_scheduled(face_seq, &plan, settings, &sched)
            .and_then(|codes| Ok((codes, super::body::choose_ranges(body_seq, &bplan, settings, &sched)?)));
        let (codes, bcodes) = match ranges {
            Ok(c) => c,
            Err(e) => match intra_fallback_frame(&e, settings, controls, &intra) {
                Some(frame) if fallbacks < MAX_INTRA_FALLBACKS => {
                    fallbacks += 1;
                    forced.insert(frame);
                    warnings.push(format!("frame {frame} coded as an I frame: {e}"));
                    continue;
                }
                _ => return Err(e),
            },
        };
        let parts = Parts { face: face_seq, plan: &plan, codes: &codes, bplan: &bplan, bcodes: &bcodes };
        let built = emit::<M>(&parts, settings, &intra, rate, &skips, &start_codes, &sched)?;
        let hazards = find_hazards(&built);
        round += 1;
        let mut changed = false;
        if settings.hazards == HazardPolicy::Avoid && round < MAX_AVOIDANCE_ROUNDS {
            for h in &hazards {
                changed |= avoid(h, &built, &intra, &mut forced, &mut start_codes);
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
fn renumber(plan: &mut [PlannedFrame], bplan: &mut [super::body::PlannedBody], numbers: &[u32], from_numbers: bool) {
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

/// I-frame decisions (§1.4, §1.6): frame 0, a part appearing for the first time, any FAP or
/// BAP mask change (against the part's last frame), the intra period, and forced frames.
fn intra_flags(
    face: &FapSequence,
    body: &BapSequence,
    n: usize,
    settings: &EncoderSettings,
    forced: &BTreeSet<usize>,
) -> Vec<bool> {
    let mut last_face = None;
    let mut last_body = None;
    (0..n)
        .map(|k| {
            let fg = face.frames.get(k).map(|f| group_masks(f, settings.mask_types));
            let bg = body.frames.get(k).map(|b| super::body::group_masks(&b.mask, settings.mask_types));
            let face_change = fg.is_some() && fg != last_face;
            let body_change = bg.is_some() && bg != last_body;
            if fg.is_some() {
                last_face = fg;
            }
            if bg.is_some() {
                last_body = bg;
            }
            k == 0
                || face_change
                || body_change
                || (settings.intra_period > 0 && k % settings.intra_period == 0)
                || forced.contains(&k)
        })
        .collect()
}

/// I-frame decisions given by the controls (plus frames forced by hazard avoidance), checked:
/// the first frame of each part and every mask change must be intra.
fn controlled_intra_flags(
    face: &FapSequence,
    body: &BapSequence,
    settings: &EncoderSettings,
    controls: &[FrameControl],
    forced: &BTreeSet<usize>,
) -> Result<Vec<bool>, EncodeError> {
    let mut last_face = None;
    let mut last_body = None;
    let mut out = Vec::with_capacity(controls.len());
    for (k, c) in controls.iter().enumerate() {
        let intra = c.intra || forced.contains(&k);
        let fg = face.frames.get(k).map(|f| group_masks(f, settings.mask_types));
        let bg = body.frames.get(k).map(|b| super::body::group_masks(&b.mask, settings.mask_types));
        let face_change = fg.is_some() && fg != last_face;
        let body_change = bg.is_some() && bg != last_body;
        if !intra && (k == 0 || face_change || body_change) {
            let why = if k == 0 { "the first frame" } else { "a frame whose mask changes" };
            return Err(EncodeError::Setting(format!(
                "frame {k}: {why} must be an I frame, but its control says P (EPF ISI 0)"
            )));
        }
        if fg.is_some() {
            last_face = fg;
        }
        if bg.is_some() {
            last_body = bg;
        }
        out.push(intra);
    }
    Ok(out)
}

/// The per-frame decisions every pass needs: the quantisers in force and, for I frames, range
/// codes and timing fields given by the controls.
pub(crate) struct Schedule {
    /// fap_quant in force at each frame.
    pub fap_quant: Vec<u8>,
    /// bap_quant in force at each frame.
    pub bap_quant: Vec<u8>,
    /// Given FAP range codes of I frames.
    pub fap_codes: Vec<Option<[[u8; NUM_FAPS]; 4]>>,
    /// Given BAP range codes of I frames.
    pub bap_codes: Vec<Option<Vec<[u8; 4]>>>,
    /// Given timing fields.
    pub timing: Vec<Option<Timing>>,
}

impl Schedule {
    fn new(settings: &EncoderSettings, controls: &[FrameControl], intra: &[bool]) -> Result<Schedule, EncodeError> {
        let n = intra.len();
        let (mut fq, mut bq) = (settings.fap_quant, settings.bap_quant);
        let mut s = Schedule {
            fap_quant: Vec::with_capacity(n),
            bap_quant: Vec::with_capacity(n),
            fap_codes: vec![None; n],
            bap_codes: vec![None; n],
            timing: vec![None; n],
        };
        for (k, &is_intra) in intra.iter().enumerate() {
            if let (Some(c), true) = (controls.get(k), is_intra) {
                fq = c.fap_quant.unwrap_or(fq);
                bq = c.bap_quant.unwrap_or(bq);
                // The three lists have one entry per frame.
                if let Some(slot) = s.fap_codes.get_mut(k) {
                    *slot = c.fap_range_codes;
                }
                if let Some(slot) = s.bap_codes.get_mut(k) {
                    slot.clone_from(&c.bap_range_codes);
                }
            }
            if fq > 31 || bq > 31 {
                return Err(EncodeError::Setting(format!("frame {k}: fap_quant {fq} / bap_quant {bq} not in 0..=31")));
            }
            if let (Some(c), Some(slot)) = (controls.get(k), s.timing.get_mut(k)) {
                *slot = c.timing;
            }
            s.fap_quant.push(fq);
            s.bap_quant.push(bq);
        }
        let bad =
            s.fap_codes.iter().flatten().flatten().flatten().chain(s.bap_codes.iter().flatten().flatten().flatten());
        if let Some(c) = bad.copied().find(|&c| c > MAX_RANGE_CODE) {
            return Err(EncodeError::Setting(format!("range code {c} is not in 0..=31")));
        }
        Ok(s)
    }

    /// The schedule of an automatic run: the settings' quantisers everywhere, nothing given.
    pub(crate) fn automatic(settings: &EncoderSettings, frames: usize) -> Schedule {
        Schedule {
            fap_quant: vec![settings.fap_quant; frames],
            bap_quant: vec![settings.bap_quant; frames],
            fap_codes: vec![None; frames],
            bap_codes: vec![None; frames],
            timing: vec![None; frames],
        }
    }
}

/// Fields for a frame rate (§1.3): integer part and sixteenths.
pub(crate) fn frame_rate_fields(
    rate: f64,
    settings: &EncoderSettings,
    warnings: &mut Vec<String>,
) -> Result<FrameRate, EncodeError> {
    if !(rate.is_finite() && rate > 0.0 && rate < 256.0) {
        return Err(EncodeError::Setting(format!("frame rate {rate} cannot be signalled (0 < rate < 256)")));
    }
    let mut int = rate.floor();
    let mut sixteenths = ((rate - int) * 16.0).round();
    if ((rate - int) * 16.0 - sixteenths).abs() > 1e-6 {
        warnings.push(format!("frame rate {rate} is signalled as {}", int + sixteenths / 16.0));
    }
    if sixteenths >= 16.0 {
        int += 1.0;
        sixteenths = 0.0;
    }
    if int > 255.0 {
        return Err(EncodeError::Setting(format!("frame rate {rate} cannot be signalled")));
    }
    if settings.frequency_offset {
        warnings.push("frequency_offset = 1: a visage decoder derives frame rate 0 from it (VQ-4)".into());
    }
    Ok(FrameRate { frame_rate: int as u8, seconds: sixteenths as u8, frequency_offset: settings.frequency_offset })
}

/// skip_frames of every frame: the gap to the next frame number.
fn skips(numbers: &[u32], settings: &EncoderSettings) -> Result<Vec<u32>, EncodeError> {
    let mut out = vec![0; numbers.len()];
    // Frame k + 1 against frame k; the skip is stored at k.
    let pairs = numbers.iter().zip(numbers.iter().skip(1));
    for (k, (slot, (&prev, &cur))) in out.iter_mut().zip(pairs).enumerate() {
        if cur <= prev {
            if settings.skips_from_numbers {
                return Err(EncodeError::FrameOrder { frame: k + 1, number: cur, previous: prev });
            }
            continue;
        }
        if settings.skips_from_numbers {
            *slot = cur - prev - 1;
        }
    }
    Ok(out)
}

/// One planned frame: decisions and quantised levels.
#[derive(Clone, Debug)]
pub struct PlannedFrame {
    /// I frame.
    pub intra: bool,
    /// Group masks to signal (I frames).
    pub groups: [GroupMask; NUM_FAP_GROUPS],
    /// The mask.
    pub mask: [bool; NUM_FAPS],
    /// Levels of FAPs 3..68 (value levels in I frames, difference levels in P frames).
    pub levels: [i32; NUM_FAPS],
    /// Viseme sub-field symbols' levels (values in I, differences in P).
    pub viseme: [i32; 3],
    /// Expression sub-field levels.
    pub expression: [i32; 4],
    /// The reconstruction.
    pub rec: FapFrame,
}

pub(crate) fn group_masks(frame: &FapFrame, choice: MaskTypeChoice) -> [GroupMask; NUM_FAP_GROUPS] {
    let mut groups = [GroupMask::default(); NUM_FAP_GROUPS];
    for (g, (gm, range)) in groups.iter_mut().zip(group_index_ranges()).enumerate() {
        let slice = frame.mask.get(range).unwrap_or_default();
        let bits = slice.iter().enumerate().filter(|(_, &m)| m).fold(0u32, |acc, (k, _)| acc | 1 << k);
        let count = slice.iter().filter(|&&m| m).count();
        let interpolate = frame.group_interpolates(g as u8 + 1);
        let partial_type = if interpolate { MaskType::Interpolate } else { MaskType::Keep };
        let mask_type = match (choice, count) {
            (_, 0) => MaskType::None,
            (MaskTypeChoice::Compact, n) if n == slice.len() => MaskType::All,
            _ => partial_type,
        };
        *gm = GroupMask { marker: true, mask_type, bits: if mask_type.has_bits() { bits } else { 0 } };
    }
    groups
}

fn frame_error(k: usize, f: &FapFrame, param: &str, value: i64, min: i64, max: i64) -> EncodeError {
    EncodeError::InvalidValue { frame: k, number: f.number, param: param.to_string(), value, min, max }
}

/// Closed-loop quantisation of every frame (§3.3) with the settings' fap_quant.
pub fn plan(
    seq: &FapSequence,
    settings: &EncoderSettings,
    intra_flags: &[bool],
) -> Result<Vec<PlannedFrame>, EncodeError> {
    plan_scheduled(seq, settings, intra_flags, &vec![settings.fap_quant; seq.frames.len()])
}

/// [`plan`] with the fap_quant in force at each frame (it changes only in I frames).
fn plan_scheduled(
    seq: &FapSequence,
    settings: &EncoderSettings,
    intra_flags: &[bool],
    quants: &[u8],
) -> Result<Vec<PlannedFrame>, EncodeError> {
    let mut q = i32::from(settings.fap_quant);
    let mut blend_max = quant::DEFAULT_BLEND_MAX;
    let mut out: Vec<PlannedFrame> = Vec::with_capacity(seq.frames.len());
    let mut rec_vals = [0i32; NUM_FAPS];
    let mut vis_rec = [0i32; 3];
    let mut exp_rec = [0i32; 4];
    let mut number: u32 = 0;
    for (k, f) in seq.frames.iter().enumerate() {
        let groups = group_masks(f, settings.mask_types);
        let intra = intra_flags.get(k).copied().unwrap_or(true);
        if intra {
            q = i32::from(quants.get(k).copied().unwrap_or(settings.fap_quant));
        }
        if intra && q >= 1 {
            blend_max = quant::blend_max(q);
        }
        let mut mask = [false; NUM_FAPS];
        for (gm, range) in groups.iter().zip(group_index_ranges()) {
            for (j, m) in mask.get_mut(range).unwrap_or_default().iter_mut().enumerate() {
                *m = match gm.mask_type {
                    MaskType::None => false,
                    MaskType::All => true,
                    _ => gm.bits >> j & 1 == 1,
                };
            }
        }
        let mut p = PlannedFrame {
            intra,
            groups,
            mask,
            levels: [0; NUM_FAPS],
            viseme: [0; 3],
            expression: [0; 4],
            rec: FapFrame::new(number),
        };
        p.rec.mask = mask;
        p.rec.interpolate_groups = groups
            .iter()
            .enumerate()
            .filter(|(_, g)| g.mask_type == MaskType::Interpolate)
            .fold(0, |acc, (i, _)| acc | 1 << i);

        // FAP 1 and FAP 2 (§5, §3.3): selects unquantised, blend/intensity step fap_quant.
        let high = |fap: u8, vals: &[i32], rec: &mut [i32], levels: &mut [i32]| -> Result<(), EncodeError> {
            let names: &[&str] = if fap == 1 { &VISEME_FIELDS } else { &EXPRESSION_FIELDS };
            // vals, rec, levels and names all have one entry per sub-field.
            let fields = vals.iter().zip(rec.iter_mut()).zip(levels.iter_mut()).zip(names);
            for (j, (((&v, rec_j), level_j), &name)) in fields.enumerate() {
                let select = super::state::is_select(fap, j);
                let max = if select {
                    if fap == 1 {
                        MAX_VISEME
                    } else {
                        MAX_EXPRESSION
                    }
                } else {
                    blend_max
                };
                if select && !(0..=max).contains(&v) {
                    return Err(frame_error(k, f, name, i64::from(v), 0, i64::from(max)));
                }
                let d = if intra { v } else { v - *rec_j };
                let level = if select { d } else { quant::quantise(d, q) };
                let ok = if intra { (0..=max).contains(&level) } else { (-max..=max).contains(&level) };
                if !ok {
                    return Err(EncodeError::OutOfRange {
                        frame: k,
                        number: f.number,
                        param: name.to_string(),
                        what: if intra { "value" } else { "difference" },
                        value: i64::from(d),
                        level: i64::from(level),
                        kind: if intra { "I" } else { "P" },
                        min: if intra { 0 } else { -i64::from(max) },
                        max: i64::from(max),
                        code: 0,
                        hint: "raise the quantiser",
                    });
                }
                let delta = if select { level } else { quant::dequantise(level, q) };
                *rec_j = if intra { delta } else { *rec_j + delta };
                if !(0..=i32::from(u8::MAX)).contains(rec_j) {
                    return Err(frame_error(k, f, name, i64::from(*rec_j), 0, 255));
                }
                *level_j = level;
            }
            Ok(())
        };
        if mask[0] {
            let v = f.viseme;
            high(1, &[i32::from(v.select1), i32::from(v.select2), i32::from(v.blend)], &mut vis_rec, &mut p.viseme)?;
            p.rec.viseme = VisemeParams {
                select1: vis_rec[0] as u8,
                select2: vis_rec[1] as u8,
                blend: vis_rec[2] as u8,
                def: v.def,
            };
        }
        if mask[1] {
            let e = f.expression;
            high(
                2,
                &[i32::from(e.select1), i32::from(e.intensity1), i32::from(e.select2), i32::from(e.intensity2)],
                &mut exp_rec,
                &mut p.expression,
            )?;
            p.rec.expression = ExpressionParams {
                select1: exp_rec[0] as u8,
                intensity1: exp_rec[1] as u8,
                select2: exp_rec[2] as u8,
                intensity2: exp_rec[3] as u8,
                init_face: e.init_face,
                def: e.def,
            };
        }
        // All NUM_FAPS long.
        let inputs = mask.iter().zip(FAPS.iter()).zip(f.values.iter());
        let outputs = rec_vals.iter_mut().zip(p.levels.iter_mut().zip(p.rec.values.iter_mut()));
        for (i, (((&masked, info), &v), (rec_i, (level_i, rec_value_i)))) in
            inputs.zip(outputs).enumerate().skip(GROUP_START[1])
        {
            if !masked {
                continue;
            }
            let step = info.qp * q;
            let d = if intra { i64::from(v) } else { i64::from(v) - i64::from(*rec_i) };
            let d32 = i32::try_from(d).map_err(|_| frame_error(k, f, &fap_label(i as u8 + 1), d, 0, 0))?;
            let level = quant::quantise(d32, step);
            let delta = i64::from(level) * i64::from(step.max(1));
            let r = if intra { delta } else { i64::from(*rec_i) + delta };
            *rec_i = i32::try_from(r).map_err(|_| frame_error(k, f, &fap_label(i as u8 + 1), r, 0, 0))?;
            *level_i = level;
            *rec_value_i = *rec_i;
        }
        number = number.saturating_add(1);
        out.push(p);
    }
    Ok(out)
}

/// Range codes of each I frame: `codes[k][block][i]` for I frame k (empty for P frames).
pub fn choose_ranges(
    seq: &FapSequence,
    plan: &[PlannedFrame],
    settings: &EncoderSettings,
) -> Result<Vec<Option<[[u8; NUM_FAPS]; 4]>>, EncodeError> {
    choose_ranges_scheduled(seq, plan, settings, &Schedule::automatic(settings, plan.len()))
}

/// [`choose_ranges`] with the quantiser of each I frame and the codes given for it (a given
/// code is used as [`RangeChoice::Fixed`] without widening: values it cannot carry are refused).
fn choose_ranges_scheduled(
    seq: &FapSequence,
    plan: &[PlannedFrame],
    settings: &EncoderSettings,
    sched: &Schedule,
) -> Result<Vec<Option<[[u8; NUM_FAPS]; 4]>>, EncodeError> {
    let mut out = vec![None; plan.len()];
    let mut k = 0;
    while k < plan.len() {
        let scaler = quant::range_scaler(i32::from(sched.fap_quant.get(k).copied().unwrap_or(settings.fap_quant)));
        let given = sched.fap_codes.get(k).copied().flatten();
        let end = plan.iter().enumerate().skip(k + 1).find(|(_, p)| p.intra).map_or(plan.len(), |(j, _)| j);
        // Extreme levels per block (I max, I min, P max, P min): (magnitude, frame).
        let mut need = [[(0i32, k); NUM_FAPS]; 4];
        for (j, p) in plan.iter().enumerate().take(end).skip(k) {
            let [i_max, i_min, p_max, p_min] = &mut need;
            let (bmax, bmin) = if p.intra { (i_max, i_min) } else { (p_max, p_min) };
            let cells = p.mask.iter().zip(&p.levels).zip(bmax.iter_mut().zip(bmin.iter_mut()));
            for ((&masked, &l), (nmax, nmin)) in cells.skip(GROUP_START[1]) {
                if !masked {
                    continue;
                }
                if l > nmax.0 {
                    *nmax = (l, j);
                }
                if -l > nmin.0 {
                    *nmin = (-l, j);
                }
            }
        }
        let Some(first) = plan.get(k) else { break };
        let mut codes = [[0u8; NUM_FAPS]; 4];
        for (b, (codes_b, need_b)) in codes.iter_mut().zip(&need).enumerate() {
            let given_b = given.as_ref().and_then(|g| g.get(b));
            let cells = codes_b.iter_mut().zip(need_b).zip(&first.mask);
            for (i, ((code, &(mag, j)), &masked)) in cells.enumerate().skip(GROUP_START[1]) {
                if !masked {
                    continue;
                }
                let (choice, widen) = match given_b.and_then(|g| g.get(i)) {
                    Some(&g) => (RangeChoice::Fixed(g), false),
                    None => (settings.ranges, settings.auto_widen),
                };
                match quant::choose_code(choice, widen, mag, scaler) {
                    Ok(c) => *code = c,
                    Err(c) => return Err(fap_out_of_range(seq, plan, j, i, c, scaler)),
                }
            }
        }
        if let Some(slot) = out.get_mut(k) {
            *slot = Some(codes);
        }
        k = end;
    }
    Ok(out)
}

/// The error for FAP index `i` of frame `j` needing more than range code `c` allows.
fn fap_out_of_range(seq: &FapSequence, plan: &[PlannedFrame], j: usize, i: usize, c: u8, scaler: i32) -> EncodeError {
    let (Some(p), Some(f)) = (plan.get(j), seq.frames.get(j)) else {
        return EncodeError::Setting(format!("internal: frame {j} is not planned"));
    };
    // The previous reconstruction for a P frame (none before frame 0).
    let prev = j.checked_sub(1).and_then(|q| plan.get(q)).and_then(|q| q.rec.values.get(i)).copied();
    let wanted = ParamWanted {
        frame: j,
        number: f.number,
        intra: p.intra,
        value: f.values.get(i).copied().unwrap_or(0),
        prev: prev.unwrap_or(0),
        level: p.levels.get(i).copied().unwrap_or(0),
    };
    wanted.out_of_range(fap_label(i as u8 + 1), c, scaler)
}

/// What a frame wanted to code for one parameter, for [`EncodeError::OutOfRange`] (shared by
/// the face and body parts).
pub(super) struct ParamWanted {
    /// Frame index.
    pub frame: usize,
    /// Frame number.
    pub number: u32,
    /// I frame (values) or P frame (differences to `prev`).
    pub intra: bool,
    /// The value asked for.
    pub value: i32,
    /// The previous reconstruction (used only for a P frame).
    pub prev: i32,
    /// The quantised level.
    pub level: i32,
}

impl ParamWanted {
    /// The error for needing more than range code `c` (at `scaler`) allows.
    pub fn out_of_range(&self, param: String, c: u8, scaler: i32) -> EncodeError {
        let lim = quant::range_limit(c, scaler);
        let prev = if self.intra { 0 } else { self.prev };
        EncodeError::OutOfRange {
            frame: self.frame,
            number: self.number,
            param,
            what: if self.intra { "value" } else { "difference" },
            value: i64::from(self.value) - i64::from(prev),
            level: i64::from(self.level),
            kind: if self.intra { "I" } else { "P" },
            min: -i64::from(lim),
            max: i64::from(lim),
            code: c,
            hint: match (c >= MAX_RANGE_CODE, self.intra) {
                (false, _) => "widen the range (auto-widen) or raise the quantiser",
                (true, true) => "raise the quantiser",
                (true, false) => {
                    "raise the quantiser, or let the encoder code this frame as an I frame (intra fallback)"
                }
            },
        }
    }
}

struct FramePos {
    start: u64,
    end: u64,
    start_code: bool,
}

struct Built {
    writer: BitWriter,
    frames: Vec<FramePos>,
    segments: Vec<(usize, &'static str, SegmentEnd)>,
    stuffed: u64,
}

pub(crate) fn next_start_code(w: &mut BitWriter) {
    if w.is_aligned() {
        w.put_bits(STUFFING_BYTE, 8);
    } else {
        w.put_bit(false);
        while !w.is_aligned() {
            w.put_bit(true);
        }
    }
}

/// The symbol index of `sym` in `table`, or an error naming the parameter (`param` is only
/// formatted on failure: labels cost more than the coding itself).
pub(crate) fn symbol_check(
    sym: i64,
    table: &dyn CumTable,
    k: usize,
    param: impl FnOnce() -> String,
) -> Result<usize, EncodeError> {
    if (0..table.symbols() as i64).contains(&sym) {
        Ok(sym as usize)
    } else {
        Err(EncodeError::InvalidValue {
            frame: k,
            number: 0,
            param: format!("{} symbol", param()),
            value: sym,
            min: 0,
            max: table.symbols() as i64 - 1,
        })
    }
}

/// What `emit` writes.
struct Parts<'a> {
    face: &'a FapSequence,
    plan: &'a [PlannedFrame],
    codes: &'a [Option<[[u8; NUM_FAPS]; 4]>],
    bplan: &'a [super::body::PlannedBody],
    bcodes: &'a [Option<Vec<[u8; 4]>>],
}

fn emit<M: AdaptiveModel>(
    parts: &Parts<'_>,
    settings: &EncoderSettings,
    intra: &[bool],
    rate: FrameRate,
    skips: &[u32],
    start_codes: &BTreeSet<usize>,
    sched: &Schedule,
) -> Result<Built, EncodeError> {
    let mut w = BitWriter::new();
    w.put_bits(FBA_OBJECT_START_CODE, 32);
    let mut face = FaceState::<M>::default();
    let mut body = BodyState::<M>::new(settings.bqp_table);
    let mut enc = ArithEncoder::new();
    let mut frames = Vec::with_capacity(intra.len());
    let mut segments = Vec::new();
    for (k, &is_intra) in intra.iter().enumerate() {
        let start = w.len();
        let fp = parts.plan.get(k);
        let bp = parts.bplan.get(k);
        let sc = settings.plane_start_codes || start_codes.contains(&k);
        if sc {
            next_start_code(&mut w);
            w.put_bits(FBA_OBJECT_PLANE_START_CODE, 32);
        }
        let skip = skips.get(k).copied().unwrap_or(0);
        let timing = match sched.timing.get(k).copied().flatten() {
            Some(t) => Timing {
                frame_rate: t.frame_rate.filter(|_| is_intra),
                time_code: t.time_code.filter(|_| is_intra),
                ..t
            },
            None => Timing { frame_rate: is_intra.then_some(rate), time_code: None, skip: (skip > 0).then_some(skip) },
        };
        let object_mask =
            if fp.is_some() { FAP_PARAMSET_MASK } else { 0 } | if bp.is_some() { BAP_PARAMSET_MASK } else { 0 };
        let header = PlaneHeader {
            start_code: None,
            is_intra,
            object_mask,
            face_timing: fp.is_some().then_some(timing),
            body_timing: (fp.is_none() && bp.is_some()).then_some(timing),
        };
        header.write(&mut w);
        if let Some(p) = fp {
            let q = sched.fap_quant.get(k).copied().unwrap_or(settings.fap_quant);
            emit_face(&mut w, &mut enc, &mut face, &mut segments, parts, settings, k, p, q)?;
        }
        if let Some(p) = bp {
            let q = sched.bap_quant.get(k).copied().unwrap_or(settings.bap_quant);
            super::body::emit(&mut w, &mut enc, &mut body, &mut segments, parts.bcodes, settings, k, p, q)?;
        }
        frames.push(FramePos { start, end: w.len(), start_code: sc });
    }
    next_start_code(&mut w);
    w.put_bits(END_CODE, 32);
    Ok(Built { writer: w, frames, segments, stuffed: enc.stuffed })
}

/// The face part of frame k.
#[allow(clippy::too_many_arguments)]
fn emit_face<M: AdaptiveModel>(
    w: &mut BitWriter,
    enc: &mut ArithEncoder,
    face: &mut FaceState<M>,
    segments: &mut Vec<(usize, &'static str, SegmentEnd)>,
    parts: &Parts<'_>,
    settings: &EncoderSettings,
    k: usize,
    p: &PlannedFrame,
    fap_quant: u8,
) -> Result<(), EncodeError> {
    let codes = parts.codes;
    {
        if p.intra {
            let codes = codes
                .get(k)
                .and_then(|c| c.as_ref())
                .ok_or_else(|| EncodeError::Setting(format!("internal: no ranges chosen for I frame {k}")))?;
            let h = FaceIntraHeader {
                fap_quant,
                groups: p.groups,
                gender: settings.gender,
                coding_type: PREDICTIVE_CODING_TYPE,
                range_flags: [true; 4],
                ranges: [None, None, None, None],
            };
            h.write(w);
            face.begin_intra(i32::from(fap_quant), p.mask, p.rec.interpolate_groups);
            for (b, block) in codes.iter().enumerate() {
                RangeBlock::write(w, &p.mask, block);
                let as_opt: Vec<Option<u8>> = block.iter().map(|&c| Some(c)).collect();
                face.apply_range_codes(b, &as_opt);
            }
            face.reset_models();
        }
        let f = parts.face.frames.get(k).ok_or_else(|| EncodeError::Setting(format!("internal: no face frame {k}")))?;
        // Mask entries 0 and 1 are FAPs 1 and 2.
        for (fap, name, masked) in [(1u8, "viseme", p.mask[0]), (2u8, "expression", p.mask[1])] {
            if !masked {
                continue;
            }
            let levels: &[i32] = if fap == 1 { &p.viseme } else { &p.expression };
            for (j, &level) in levels.iter().enumerate() {
                let (n_intra, _, offset) = face.high_level(fap, j);
                if p.intra {
                    let t = Uniform::new(n_intra);
                    let s = symbol_check(i64::from(level), &t, k, || name.to_string())?;
                    enc.encode(w, &t, s);
                } else {
                    let models = if fap == 1 { &mut face.viseme_inter } else { &mut face.expression_inter };
                    let m = models
                        .get_mut(j)
                        .ok_or_else(|| EncodeError::Setting("internal: missing high-level model".into()))?;
                    let s = symbol_check(i64::from(level + offset), m, k, || name.to_string())?;
                    enc.encode(w, m, s);
                    m.update(s);
                }
            }
            segments.push((k, name, enc.flush(w)));
            if fap == 1 {
                w.put_bit(f.viseme.def);
            } else {
                w.put_bit(f.expression.init_face);
                w.put_bit(f.expression.def);
            }
        }
        for i in GROUP_START[1]..NUM_FAPS {
            // Mask, ranges and levels have NUM_FAPS entries.
            let (Some(true), Some(&r), Some(&level)) = (p.mask.get(i).copied(), face.ranges.get(i), p.levels.get(i))
            else {
                continue;
            };
            if p.intra {
                let t = face
                    .intra_table(i)
                    .ok_or_else(|| EncodeError::Setting(format!("internal: no intra model for FAP index {i}")))?;
                let s = symbol_check(i64::from(level) - i64::from(r.i_min), &t, k, || fap_label(i as u8 + 1))?;
                enc.encode(w, &t, s);
            } else {
                let m = face
                    .inter
                    .get_mut(i)
                    .and_then(Option::as_mut)
                    .ok_or_else(|| EncodeError::Setting("internal: missing inter model".into()))?;
                let s = symbol_check(i64::from(level) - i64::from(r.p_min), m, k, || fap_label(i as u8 + 1))?;
                enc.encode(w, m, s);
                m.update(s);
            }
        }
        segments.push((k, "fap", enc.flush(w)));
    }
    Ok(())
}

/// The hazards of §2.10 (VQ-14) and §1.2 (VQ-28) in a built stream.
fn find_hazards(b: &Built) -> Vec<Hazard> {
    let mut out = Vec::new();
    for &(frame, segment, end) in &b.segments {
        let mut zr = end.zerorun;
        for k in 0..REWIND_BITS {
            if zr == ZERO_RUN_LIMIT {
                out.push(Hazard { frame, bit: end.end, kind: HazardKind::LookaheadStuffing { segment } });
                break;
            }
            match b.writer.bit(end.end + k) {
                Some(true) => zr = 0,
                Some(false) => zr += 1,
                None => break,
            }
        }
    }
    for (k, f) in b.frames.iter().enumerate() {
        if f.start_code {
            continue;
        }
        let at = peek_position(f.start);
        if let Some(word) = b.writer.peek32(at) {
            if word == END_CODE || is_plane_start_code(word) {
                out.push(Hazard { frame: k, bit: at, kind: HazardKind::StartCodeEmulation { word } });
            }
        }
    }
    out.sort_by_key(|h| (h.frame, h.bit));
    out
}

/// The P frame that [`EncoderSettings::intra_fallback`] turns into an I frame for range error
/// `e`: only when the difference overflowed the widest range code, the setting is on, and
/// the frame types are not given by controls.
fn intra_fallback_frame(
    e: &EncodeError,
    settings: &EncoderSettings,
    controls: &[FrameControl],
    intra: &[bool],
) -> Option<usize> {
    match *e {
        EncodeError::OutOfRange { frame, kind: "P", code: MAX_RANGE_CODE, .. }
            if settings.intra_fallback && controls.is_empty() && intra.get(frame) == Some(&false) =>
        {
            Some(frame)
        }
        _ => None,
    }
}

/// One avoidance step for a hazard; returns whether anything changed.
fn avoid(
    h: &Hazard,
    b: &Built,
    intra: &[bool],
    forced: &mut BTreeSet<usize>,
    start_codes: &mut BTreeSet<usize>,
) -> bool {
    match h.kind {
        HazardKind::StartCodeEmulation { .. } => start_codes.insert(h.frame),
        HazardKind::LookaheadStuffing { .. } => {
            let at_frame_end = b.frames.get(h.frame).is_some_and(|f| f.end == h.bit);
            let next = h.frame + 1;
            if at_frame_end && next < intra.len() && !start_codes.contains(&next) {
                return start_codes.insert(next);
            }
            let p_frame = intra.get(h.frame).is_some_and(|&i| !i);
            p_frame && forced.insert(h.frame)
        }
    }
}
