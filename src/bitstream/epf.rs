//! The EPF front end of the encoder: an encoder parameter file (`.epf`, §8.2, read by
//! [`crate::stream::epf`]) decides, frame by frame, which FAP/BAP file frame is coded, I or P,
//! the masks, the quantisers, the range codes and the timing fields.
//!
//! Policies (spec quirk register):
//! - Frames and masks follow the visage EPF front end (VQ-25): see [`EpfFile::fap_frames`].
//! - Range values (`FIX`/`FIN`/`FPX`/`FPN`, `BIX`/…) are read as written, in units of QP at
//!   quantiser 1 (the \[VO\] "Min/Max quantized values"), and signalled with code
//!   `ceil(|v| / 60)` (§4.2). The decoder divides the code by the quantiser of the frame, so
//!   the coded range and the signalled range always agree. This is the decoder-consistent
//!   reading of VQ-18 / VQ-34 (visage divides by the quantiser current at parse time; the two
//!   readings coincide at quantiser 1, which every known EPF example uses). *Uncertain*.
//! - Ranges persist: an I frame without range lines re-signals the codes in force. FAPs whose
//!   ranges were never given use the decoder defaults of §4.3, so nothing is coded with a range
//!   the decoder does not hold (VQ-17 not reproduced). BAPs have no defaults: a masked BAP
//!   without a range is refused (VQ-31, VQ-34).
//! - The time-code marker bit is always written as 1 (VQ-3); a `TC` marker 0 gives a warning.
//! - `FQU`/`BQU` outside an I frame have no effect (the quantiser is sent in I frames only);
//!   a warning says so.
//! - Layout limit of this encoder: the frames that code FAPs (and those that code BAPs) must be
//!   the first ones of the run, without a frame in between that lacks the part (`FBM 1, 3, 1`
//!   is fine, `FBM 1, 2, 1` is refused with [`EncodeError::Setting`]).

use super::encode::encode_fba_controlled;
use super::error::EncodeError;
use super::model::FenwickModel;
use super::quant::{self, MAX_RANGE_CODE};
use super::settings::{EncoderSettings, FrameControl};
use super::syntax::{FrameRate, TimeCode, Timing};
use super::Encoded;
use crate::bap::tables::NUM_BAPS;
use crate::bap::{BapFrame, BapSequence};
use crate::fap::tables::{FAPS, NUM_FAPS};
use crate::fap::FapSequence;
use crate::stream::epf::{EpfFile, EpfFrame, EpfRanges};

/// Encode the run an EPF describes. `face` / `body` are the FAP and BAP files it refers to
/// (`FFR` / `BFR`); `settings` supplies what an EPF cannot say (mask-type choice, BQP table,
/// hazard policy, gender default) and the quantisers before the first `FQU` / `BQU`.
pub fn encode_epf(
    epf: &EpfFile,
    face: Option<&FapSequence>,
    body: Option<&BapSequence>,
    settings: &EncoderSettings,
) -> Result<Encoded, EncodeError> {
    let setting = |m: String| EncodeError::Setting(m);
    if epf.frames.is_empty() {
        return Err(setting("the EPF file has no frame (no FBM line)".into()));
    }
    let mut warnings = Vec::new();
    let face_frames = match face {
        Some(seq) => {
            let (frames, w) = epf.fap_frames(seq).map_err(|e| setting(e.to_string()))?;
            warnings.extend(w.iter().map(|w| format!("EPF: {w}")));
            frames
        }
        None => {
            if let Some(f) = epf.frames.iter().find(|f| f.has_faps()) {
                return Err(setting(format!("EPF line {}: the frame codes FAPs but no .fap file was given", f.line)));
            }
            vec![None; epf.frames.len()]
        }
    };
    let body_frames = match body {
        Some(seq) => {
            let (frames, w) = epf.bap_frames(seq).map_err(|e| setting(e.to_string()))?;
            warnings.extend(w.iter().map(|w| format!("EPF: {w}")));
            frames
        }
        None => {
            if let Some(f) = epf.frames.iter().find(|f| f.has_baps()) {
                return Err(setting(format!("EPF line {}: the frame codes BAPs but no .bap file was given", f.line)));
            }
            vec![None; epf.frames.len()]
        }
    };
    let rate = face.map(|f| f.frame_rate).or(body.map(|b| b.frame_rate)).unwrap_or(25.0);
    let face_seq = as_prefix(face_frames, "FAP", epf, |frames| FapSequence {
        name: face.map(|f| f.name.clone()).unwrap_or_default(),
        frame_rate: rate,
        frames,
    })?;
    let body_seq = as_prefix(body_frames, "BAP", epf, |frames: Vec<BapFrame>| BapSequence {
        name: body.map(|b| b.name.clone()).unwrap_or_default(),
        frame_rate: rate,
        frames,
    })?;

    let controls = controls(epf, &mut warnings)?;
    let mut s = settings.clone();
    if let Some(g) = epf.frames.iter().find_map(|f| f.gender) {
        s.gender = g;
    }
    let face_ref = face.and(Some(&face_seq));
    let body_ref = body.and(Some(&body_seq));
    let mut enc = encode_fba_controlled::<FenwickModel>(face_ref, body_ref, &s, &controls)?;
    warnings.append(&mut enc.stats.warnings);
    enc.stats.warnings = warnings;
    Ok(enc)
}

/// The frames of one part as a sequence, checking that they come first (see the module doc).
fn as_prefix<F, S>(
    frames: Vec<Option<F>>,
    kind: &str,
    epf: &EpfFile,
    make: impl Fn(Vec<F>) -> S,
) -> Result<S, EncodeError> {
    let mut out = Vec::with_capacity(frames.len());
    let mut ended = None;
    for (k, f) in frames.into_iter().enumerate() {
        match (f, ended) {
            (Some(_), Some(gap)) => {
                let line = |i: usize| epf.frames.get(i).map_or(0, |f: &EpfFrame| f.line);
                return Err(EncodeError::Setting(format!(
                    "EPF line {}: frame {k} codes {kind}s after frame {gap} (line {}) without them; this encoder \
                     needs the {kind} frames first",
                    line(k),
                    line(gap)
                )));
            }
            (Some(f), None) => out.push(f),
            (None, None) => ended = Some(k),
            (None, Some(_)) => {}
        }
    }
    Ok(make(out))
}

/// One [`FrameControl`] per EPF frame, with ranges carried forward (module doc).
fn controls(epf: &EpfFile, warnings: &mut Vec<String>) -> Result<Vec<FrameControl>, EncodeError> {
    let mut fap_codes = default_fap_codes();
    let mut bap_codes: Vec<[Option<u8>; 4]> = vec![[None; 4]; NUM_BAPS];
    let mut out = Vec::with_capacity(epf.frames.len());
    for (k, f) in epf.frames.iter().enumerate() {
        let at = |what: &str| format!("EPF frame {k} (line {}): {what}", f.line);
        update_fap_codes(&mut fap_codes, &f.fap_ranges).map_err(|m| EncodeError::Setting(at(&m)))?;
        update_bap_codes(&mut bap_codes, &f.bap_ranges).map_err(|m| EncodeError::Setting(at(&m)))?;
        if !f.is_intra && (f.fap_quant.is_some() || f.bap_quant.is_some()) {
            warnings.push(at("FQU/BQU in a P frame has no effect (the quantiser is sent in I frames)"));
        }
        if !f.is_intra && (f.fap_ranges.any() || f.bap_ranges.any()) {
            warnings.push(at("range lines in a P frame take effect at the next I frame"));
        }
        // Codes in force go with every frame of the part: an I frame signals them, and a P
        // frame that hazard avoidance turns into an I frame re-signals them.
        let bap_range_codes = if f.has_baps() {
            let mask = f.bap_mask().or_else(|| last_bap_mask(epf, k)).unwrap_or_default();
            match bap_codes_for(&mask, &bap_codes) {
                Ok(codes) => Some(codes),
                Err(bap) if f.is_intra => {
                    return Err(EncodeError::Setting(at(&format!(
                        "BAP {bap} is masked but no BIX/BIN/BPX/BPN range was ever given (BAPs have no defaults, VQ-34)"
                    ))))
                }
                Err(_) => None,
            }
        } else {
            None
        };
        let (timing, marker_warning) = timing(f);
        if marker_warning {
            warnings.push(at("TC marker 0 is written as 1 (VQ-3)"));
        }
        out.push(FrameControl {
            intra: f.is_intra,
            fap_quant: f.fap_quant,
            bap_quant: f.bap_quant,
            fap_range_codes: f.has_faps().then_some(fap_codes),
            bap_range_codes,
            timing: Some(timing),
        });
    }
    Ok(out)
}

/// The codes of the masked BAPs, or the first masked BAP (1-based) without a full set.
fn bap_codes_for(mask: &[bool], given: &[[Option<u8>; 4]]) -> Result<Vec<[u8; 4]>, usize> {
    let mut codes = vec![[0u8; 4]; NUM_BAPS];
    for (i, (slot, g)) in codes.iter_mut().zip(given).enumerate() {
        if mask.get(i).copied().unwrap_or(false) {
            for (c, v) in slot.iter_mut().zip(g) {
                *c = v.ok_or(i + 1)?;
            }
        }
    }
    Ok(codes)
}

/// The BAP mask in force at EPF frame `k` from an earlier `BMT`.
fn last_bap_mask(epf: &EpfFile, k: usize) -> Option<Vec<bool>> {
    epf.frames.get(..k)?.iter().rev().find_map(EpfFrame::bap_mask)
}

/// The §4.3 decoder defaults as codes (each magnitude rounded up to a multiple of 60).
fn default_fap_codes() -> [[u8; NUM_FAPS]; 4] {
    let mut codes = [[0u8; NUM_FAPS]; 4];
    for (i, f) in FAPS.iter().enumerate().take(NUM_FAPS).skip(2) {
        let ci = clamp_code(quant::code_for_value(f.default_i_range));
        let cp = clamp_code(quant::code_for_value(f.default_p_range));
        for (b, c) in [ci, ci, cp, cp].into_iter().enumerate() {
            if let Some(slot) = codes.get_mut(b).and_then(|row| row.get_mut(i)) {
                *slot = c;
            }
        }
    }
    codes
}

fn clamp_code(c: i32) -> u8 {
    c.clamp(0, i32::from(MAX_RANGE_CODE)) as u8
}

/// The code of one EPF range value, refusing values no code carries.
fn code_of(value: i32, line: &str, param: usize) -> Result<u8, String> {
    let c = quant::code_for_value(value);
    u8::try_from(c).ok().filter(|&c| c <= MAX_RANGE_CODE).ok_or_else(|| {
        format!("{line} value {value} for parameter {param} needs range code {c}, above 31 (largest magnitude 1860)")
    })
}

/// The four lines in block order with their tags.
fn lines(r: &EpfRanges) -> [(Option<&Vec<i32>>, &'static str); 4] {
    [(r.i_max.as_ref(), "max I"), (r.i_min.as_ref(), "min I"), (r.p_max.as_ref(), "max P"), (r.p_min.as_ref(), "min P")]
}

fn update_fap_codes(codes: &mut [[u8; NUM_FAPS]; 4], r: &EpfRanges) -> Result<(), String> {
    for (b, (line, tag)) in lines(r).into_iter().enumerate() {
        let Some(values) = line else { continue };
        for (j, &v) in values.iter().enumerate() {
            let code = code_of(v, &format!("FAP range ({tag})"), j + 3)?;
            if let Some(slot) = codes.get_mut(b).and_then(|row| row.get_mut(j + 2)) {
                *slot = code;
            }
        }
    }
    Ok(())
}

fn update_bap_codes(codes: &mut [[Option<u8>; 4]], r: &EpfRanges) -> Result<(), String> {
    for (b, (line, tag)) in lines(r).into_iter().enumerate() {
        let Some(values) = line else { continue };
        for (j, (&v, slot)) in values.iter().zip(codes.iter_mut()).enumerate() {
            let code = code_of(v, &format!("BAP range ({tag})"), j + 1)?;
            if let Some(s) = slot.get_mut(b) {
                *s = Some(code);
            }
        }
    }
    Ok(())
}

/// The timing fields of an EPF frame (face fields, or body fields for a body-only frame) and
/// whether a marker bit 0 was overridden.
fn timing(f: &EpfFrame) -> (Timing, bool) {
    let body_only = !f.has_faps() && f.has_baps();
    let (rate, tc, skip) =
        if body_only { (f.bap_frame_rate, f.bap_time_code, f.bap_skip) } else { (f.frame_rate, f.time_code, f.skip) };
    let t = Timing {
        frame_rate: rate.map(|r| FrameRate {
            frame_rate: r.rate,
            seconds: r.seconds,
            frequency_offset: r.frequency_offset,
        }),
        time_code: tc.map(|t| TimeCode { hours: t.hours, minutes: t.minutes, marker: true, seconds: t.seconds }),
        skip: skip.filter(|&s| s > 0),
    };
    (t, tc.is_some_and(|t| !t.marker))
}
