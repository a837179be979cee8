//! The intra schedule and per-frame decisions: which frames are I frames (frame 0, a part's
//! first frame, mask changes, the intra period, frames forced by the intra fallback or hazard
//! avoidance, or the controls of an EPF run), the quantisers and given range codes in force,
//! the timing fields (frame rate, skips).

use std::collections::BTreeSet;

use crate::bap::BapSequence;
use crate::bitstream::error::EncodeError;
use crate::bitstream::paramset::{Baps, Faps, ParamSet};
use crate::bitstream::quant::MAX_RANGE_CODE;
use crate::bitstream::settings::{EncoderSettings, FrameControl};
use crate::bitstream::syntax::{FrameRate, Timing};
use crate::fap::tables::NUM_FAPS;
use crate::fap::FapSequence;

/// Group masks of frame `k` of each part (`None` where the part has no frame `k`).
type FrameGroups = (Option<<Faps as ParamSet>::Groups>, Option<<Baps as ParamSet>::Groups>);

fn frame_groups(face: &FapSequence, body: &BapSequence, settings: &EncoderSettings, k: usize) -> FrameGroups {
    let fg = face.frames.get(k).map(|f| Faps::group_masks(&f.mask, f.interpolate_groups, settings.mask_types));
    let bg = body.frames.get(k).map(|b| Baps::group_masks(&b.mask, 0, settings.mask_types));
    (fg, bg)
}

/// Tracks the last group masks of each part: whether a frame changes them.
#[derive(Default)]
struct MaskChanges {
    face: Option<<Faps as ParamSet>::Groups>,
    body: Option<<Baps as ParamSet>::Groups>,
}

impl MaskChanges {
    /// Whether either part's masks differ from the part's last frame (or it appears first).
    fn changed(&mut self, (fg, bg): FrameGroups) -> bool {
        let face_change = fg.is_some() && fg != self.face;
        let body_change = bg.is_some() && bg != self.body;
        if fg.is_some() {
            self.face = fg;
        }
        if bg.is_some() {
            self.body = bg;
        }
        face_change || body_change
    }
}

/// I-frame decisions (§1.4, §1.6): frame 0, a part appearing for the first time, any FAP or
/// BAP mask change (against the part's last frame), the intra period, and forced frames.
pub(super) fn intra_flags(
    face: &FapSequence,
    body: &BapSequence,
    n: usize,
    settings: &EncoderSettings,
    forced: &BTreeSet<usize>,
) -> Vec<bool> {
    let mut changes = MaskChanges::default();
    (0..n)
        .map(|k| {
            let change = changes.changed(frame_groups(face, body, settings, k));
            k == 0 || change || (settings.intra_period > 0 && k % settings.intra_period == 0) || forced.contains(&k)
        })
        .collect()
}

/// I-frame decisions given by the controls (plus frames forced by hazard avoidance), checked:
/// the first frame of each part and every mask change must be intra.
pub(super) fn controlled_intra_flags(
    face: &FapSequence,
    body: &BapSequence,
    settings: &EncoderSettings,
    controls: &[FrameControl],
    forced: &BTreeSet<usize>,
) -> Result<Vec<bool>, EncodeError> {
    let mut changes = MaskChanges::default();
    let mut out = Vec::with_capacity(controls.len());
    for (k, c) in controls.iter().enumerate() {
        let intra = c.intra || forced.contains(&k);
        let change = changes.changed(frame_groups(face, body, settings, k));
        if !intra && (k == 0 || change) {
            let why = if k == 0 { "the first frame" } else { "a frame whose mask changes" };
            return Err(EncodeError::Setting(format!(
                "frame {k}: {why} must be an I frame, but its control says P (EPF ISI 0)"
            )));
        }
        out.push(intra);
    }
    Ok(out)
}

/// The P frame that [`EncoderSettings::intra_fallback`] turns into an I frame for range error
/// `e`: only when the difference overflowed the widest range code, the setting is on, and
/// the frame types are not given by controls.
pub(super) fn intra_fallback_frame(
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

/// Range codes per parameter (index n - 1): [I max, I min, P max, P min].
pub(crate) type Codes = Vec<[u8; 4]>;

/// The per-frame decisions every pass needs: the quantisers in force and, for I frames, range
/// codes and timing fields given by the controls.
pub(crate) struct Schedule {
    /// fap_quant in force at each frame.
    pub fap_quant: Vec<u8>,
    /// bap_quant in force at each frame.
    pub bap_quant: Vec<u8>,
    /// Given FAP range codes of I frames (68 entries).
    pub fap_codes: Vec<Option<Codes>>,
    /// Given BAP range codes of I frames (296 entries).
    pub bap_codes: Vec<Option<Codes>>,
    /// Given timing fields.
    pub timing: Vec<Option<Timing>>,
}

/// FAP codes given block by block, per FAP.
fn per_parameter(blocks: &[[u8; NUM_FAPS]; 4]) -> Codes {
    let [a, b, c, d] = blocks;
    a.iter().zip(b).zip(c).zip(d).map(|(((&a, &b), &c), &d)| [a, b, c, d]).collect()
}

impl Schedule {
    pub(super) fn new(
        settings: &EncoderSettings,
        controls: &[FrameControl],
        intra: &[bool],
    ) -> Result<Schedule, EncodeError> {
        let mut s = Schedule::automatic(settings, 0);
        let (mut fq, mut bq) = (settings.fap_quant, settings.bap_quant);
        for (k, &is_intra) in intra.iter().enumerate() {
            let c = controls.get(k);
            let (mut fap_codes, mut bap_codes) = (None, None);
            if let (Some(c), true) = (c, is_intra) {
                fq = c.fap_quant.unwrap_or(fq);
                bq = c.bap_quant.unwrap_or(bq);
                fap_codes = c.fap_range_codes.as_ref().map(per_parameter);
                bap_codes.clone_from(&c.bap_range_codes);
            }
            if fq > 31 || bq > 31 {
                return Err(EncodeError::Setting(format!("frame {k}: fap_quant {fq} / bap_quant {bq} not in 0..=31")));
            }
            s.fap_quant.push(fq);
            s.bap_quant.push(bq);
            s.fap_codes.push(fap_codes);
            s.bap_codes.push(bap_codes);
            s.timing.push(c.and_then(|c| c.timing));
        }
        let bad = s.fap_codes.iter().chain(&s.bap_codes).flatten().flatten().flatten();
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

/// skip_frames of every frame: the gap to the next frame number (stored at the earlier frame).
pub(super) fn skips(numbers: &[u32], settings: &EncoderSettings) -> Result<Vec<u32>, EncodeError> {
    let mut out = vec![0; numbers.len()];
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bap::BapFrame;
    use crate::fap::FapFrame;

    fn faces(masks: &[&[usize]]) -> FapSequence {
        let mut s = FapSequence::new("t", 25.0);
        for (n, m) in masks.iter().enumerate() {
            let mut f = FapFrame::new(n as u32);
            for &fap in m.iter() {
                f.set(fap as u8, 10);
            }
            s.frames.push(f);
        }
        s
    }

    fn flags(face: &FapSequence, body: &BapSequence, settings: &EncoderSettings, forced: &[usize]) -> Vec<bool> {
        let n = face.frames.len().max(body.frames.len());
        intra_flags(face, body, n, settings, &forced.iter().copied().collect())
    }

    #[test]
    fn intra_at_the_start_on_mask_changes_periods_and_forced_frames() {
        let face = faces(&[&[3], &[3], &[3, 4], &[3, 4], &[3, 4], &[3, 4]]);
        let none = BapSequence::new("b", 25.0);
        let d = EncoderSettings::default();
        assert_eq!(flags(&face, &none, &d, &[]), [true, false, true, false, false, false]);
        assert_eq!(flags(&face, &none, &d, &[4]), [true, false, true, false, true, false]);
        let p = EncoderSettings { intra_period: 5, ..d.clone() };
        assert_eq!(flags(&face, &none, &p, &[]), [true, false, true, false, false, true]);
        // Values alone never make an I frame; a body part appearing at frame 3 does.
        let mut body = BapSequence::new("b", 25.0);
        for n in 0..4 {
            let mut b = BapFrame::new(n);
            if n == 3 {
                b.set(4, 100);
            }
            body.frames.push(b);
        }
        assert_eq!(flags(&face, &body, &d, &[]), [true, false, true, true, false, false]);
    }

    #[test]
    fn controls_must_keep_the_first_frame_and_mask_changes_intra() {
        let face = faces(&[&[3], &[3], &[3, 4]]);
        let none = BapSequence::new("b", 25.0);
        let d = EncoderSettings::default();
        let ctl = |intra: [bool; 3]| intra.map(|intra| FrameControl { intra, ..FrameControl::default() });
        let ok = controlled_intra_flags(&face, &none, &d, &ctl([true, true, true]), &BTreeSet::new()).unwrap();
        assert_eq!(ok, [true, true, true]);
        let forced = controlled_intra_flags(&face, &none, &d, &ctl([true, false, true]), &[1].into()).unwrap();
        assert_eq!(forced, [true, true, true]);
        for (bad, frame) in
            [([false, false, true], "frame 0: the first frame"), ([true, false, false], "frame 2: a frame")]
        {
            match controlled_intra_flags(&face, &none, &d, &ctl(bad), &BTreeSet::new()) {
                Err(EncodeError::Setting(m)) => assert!(m.starts_with(frame), "{m}"),
                other => panic!("{other:?}"),
            }
        }
    }

    #[test]
    fn intra_fallback_only_for_p_overflows_of_code_31_in_automatic_runs() {
        let d = EncoderSettings::default();
        let err = |kind: &'static str, code: u8| EncodeError::OutOfRange {
            frame: 1,
            number: 1,
            param: "FAP 3".into(),
            what: "difference",
            value: 0,
            level: 0,
            kind,
            min: 0,
            max: 0,
            code,
            hint: "",
        };
        let intra = [true, false];
        assert_eq!(intra_fallback_frame(&err("P", 31), &d, &[], &intra), Some(1));
        assert_eq!(intra_fallback_frame(&err("P", 30), &d, &[], &intra), None);
        assert_eq!(intra_fallback_frame(&err("I", 31), &d, &[], &intra), None);
        assert_eq!(intra_fallback_frame(&err("P", 31), &d, &[], &[true, true]), None);
        let off = EncoderSettings { intra_fallback: false, ..d.clone() };
        assert_eq!(intra_fallback_frame(&err("P", 31), &off, &[], &intra), None);
        let controls = vec![FrameControl::default(); 2];
        assert_eq!(intra_fallback_frame(&err("P", 31), &d, &controls, &intra), None);
    }

    #[test]
    fn skips_from_frame_numbers() {
        let d = EncoderSettings::default();
        assert_eq!(skips(&[0, 1, 17, 18, 60], &d).unwrap(), [0, 15, 0, 41, 0]);
        assert!(matches!(skips(&[0, 3, 3], &d), Err(EncodeError::FrameOrder { frame: 2, number: 3, previous: 3 })));
        let ignore = EncoderSettings { skips_from_numbers: false, ..d };
        assert_eq!(skips(&[0, 3, 3], &ignore).unwrap(), [0, 0, 0]);
    }

    #[test]
    fn schedule_keeps_quantisers_until_the_next_controlled_i_frame() {
        let d = EncoderSettings::default();
        let mut blocks = [[31u8; NUM_FAPS]; 4];
        blocks[2][2] = 7;
        let controls = vec![
            FrameControl { intra: true, fap_quant: Some(4), fap_range_codes: Some(blocks), ..FrameControl::default() },
            FrameControl { intra: false, fap_quant: Some(9), ..FrameControl::default() },
            FrameControl { intra: true, bap_quant: Some(2), ..FrameControl::default() },
        ];
        let s = Schedule::new(&d, &controls, &[true, false, true]).unwrap();
        assert_eq!(s.fap_quant, [4, 4, 4]);
        assert_eq!(s.bap_quant, [d.bap_quant, d.bap_quant, 2]);
        assert_eq!(s.fap_codes[0].as_ref().map(|c| c[2]), Some([31, 31, 7, 31]));
        assert!(s.fap_codes[1].is_none() && s.fap_codes[2].is_none());
        blocks[0][5] = 32;
        let bad = vec![FrameControl { intra: true, fap_range_codes: Some(blocks), ..FrameControl::default() }];
        assert!(matches!(Schedule::new(&d, &bad, &[true]), Err(EncodeError::Setting(_))));
    }

    #[test]
    fn frame_rates_in_sixteenths() {
        let d = EncoderSettings::default();
        let mut w = Vec::new();
        assert_eq!(
            frame_rate_fields(25.0, &d, &mut w).unwrap(),
            FrameRate { frame_rate: 25, seconds: 0, frequency_offset: false }
        );
        assert_eq!(frame_rate_fields(12.5, &d, &mut w).unwrap().seconds, 8);
        assert!(w.is_empty());
        // 29.97 = 29 + 15.52/16: rounds to 16 sixteenths, i.e. 30 (with a warning).
        let r = frame_rate_fields(29.97, &d, &mut w).unwrap();
        assert_eq!((r.frame_rate, r.seconds, w.len()), (30, 0, 1));
        assert!(frame_rate_fields(0.0, &d, &mut w).is_err());
        assert!(frame_rate_fields(256.0, &d, &mut w).is_err());
    }
}
