//! The case table of the generated suite: one line per case (inputs from a seeded random walk,
//! encoder settings, the features the case is there for). Small on purpose: about 20 frames
//! each, so the committed suite stays a few hundred KB.

use crate::bap::tables::{bqp, BqpTable};
use crate::bap::{BapFrame, BapSequence};
use crate::bitstream::syntax::{FrameRate, TimeCode, Timing};
use crate::bitstream::{EncoderSettings, FrameControl, MaskTypeChoice, RangeChoice};
use crate::fap::tables::FAPS;
use crate::fap::{FapFrame, FapSequence};

/// One generated stream.
#[derive(Clone, Debug)]
pub struct Case {
    /// Name (file stem).
    pub name: String,
    /// Face input.
    pub face: Option<FapSequence>,
    /// Body input.
    pub body: Option<BapSequence>,
    /// Encoder settings.
    pub settings: EncoderSettings,
    /// Per-frame controls (empty: automatic).
    pub controls: Vec<FrameControl>,
    /// Features declared by the case (beyond those read from the stream).
    pub features: Vec<&'static str>,
    /// Features the stream must show (checked by the tests).
    pub expect: &'static [&'static str],
}

/// splitmix64: a small, fully specified generator, so a seed means the same suite everywhere.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator for `seed` and a stream name (each case has its own sequence).
    pub fn new(seed: u64, name: &str) -> Rng {
        let h = name.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3));
        Rng(seed ^ h)
    }
    /// Next 64 bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in `lo..=hi`.
    pub fn range(&mut self, lo: i32, hi: i32) -> i32 {
        let span = (i64::from(hi) - i64::from(lo) + 1).max(1) as u64;
        (i64::from(lo) + (self.next_u64() % span) as i64) as i32
    }
}

/// Largest |value| of the random walks (fits range code 31 at every quantiser).
const AMP: i32 = 1500;

/// A random walk of the given low-level FAPs (3..=68), `frames` frames numbered 0, 1, ...
fn face_walk(rng: &mut Rng, name: &str, frames: u32, faps: &[u8], step: i32) -> FapSequence {
    let mut s = FapSequence::new(name, 25.0);
    let mut v: Vec<i32> = faps.iter().map(|_| rng.range(-AMP / 2, AMP / 2)).collect();
    for n in 0..frames {
        let mut f = FapFrame::new(n);
        for (x, &p) in v.iter_mut().zip(faps) {
            *x = (*x + rng.range(-step, step)).clamp(-AMP, AMP);
            f.set(p, *x);
        }
        s.frames.push(f);
    }
    s
}

/// A random walk of the given BAPs.
fn body_walk(rng: &mut Rng, name: &str, frames: u32, baps: &[u16], step: i32) -> BapSequence {
    let mut s = BapSequence::new(name, 25.0);
    let mut v: Vec<i32> = baps.iter().map(|_| rng.range(-AMP / 2, AMP / 2)).collect();
    for n in 0..frames {
        let mut f = BapFrame::new(n);
        for (x, &p) in v.iter_mut().zip(baps) {
            *x = (*x + rng.range(-step, step)).clamp(-AMP, AMP);
            f.set(p, *x);
        }
        s.frames.push(f);
    }
    s
}

/// Visemes (FAP 1) and expressions (FAP 2) on the frames of `s`.
fn add_high_level(rng: &mut Rng, s: &mut FapSequence, visemes: bool, expressions: bool) {
    for f in &mut s.frames {
        if visemes {
            if let Some(m) = f.mask.get_mut(0) {
                *m = true;
            }
            f.viseme.select1 = rng.range(0, 14) as u8;
            f.viseme.select2 = rng.range(0, 14) as u8;
            f.viseme.blend = rng.range(0, 63) as u8;
            f.viseme.def = rng.range(0, 7) == 0;
        }
        if expressions {
            if let Some(m) = f.mask.get_mut(1) {
                *m = true;
            }
            f.expression.select1 = rng.range(0, 6) as u8;
            f.expression.intensity1 = rng.range(0, 63) as u8;
            f.expression.select2 = rng.range(0, 6) as u8;
            f.expression.intensity2 = rng.range(0, 63) as u8;
            f.expression.init_face = rng.range(0, 9) == 0;
            f.expression.def = rng.range(0, 9) == 0;
        }
    }
}

/// A few FAPs of several groups (partial groups: mask type 1).
const SOME_FAPS: [u8; 8] = [3, 4, 5, 19, 31, 41, 48, 49];
/// A few BAPs of several groups (group 1 complete: mask type 3; the others partial).
const SOME_BAPS: [u16; 10] = [1, 2, 3, 4, 6, 8, 33, 48, 49, 181];

fn settings(f: impl FnOnce(&mut EncoderSettings)) -> EncoderSettings {
    let mut s = EncoderSettings::default();
    f(&mut s);
    s
}

fn case(
    name: &str,
    face: Option<FapSequence>,
    body: Option<BapSequence>,
    s: EncoderSettings,
    expect: &'static [&'static str],
) -> Case {
    Case { name: name.into(), face, body, settings: s, controls: Vec::new(), features: Vec::new(), expect }
}

/// Values at the limits of a small range code (code 2: 120 levels at quantiser 1): +L, 0,
/// -L, 0, +L, ... so every I value and P difference is at an end of its alphabet.
fn limits_face(name: &str) -> FapSequence {
    let mut s = FapSequence::new(name, 25.0);
    for n in 0..12u32 {
        let mut f = FapFrame::new(n);
        for p in [3u8, 19, 48] {
            let qp = FAPS.get(usize::from(p) - 1).map_or(1, |x| x.qp);
            let level = [120, 0, -120, 0].get(n as usize % 4).copied().unwrap_or(0);
            f.set(p, level * qp);
        }
        s.frames.push(f);
    }
    s
}

fn limits_body(name: &str) -> BapSequence {
    let mut s = BapSequence::new(name, 25.0);
    for n in 0..12u32 {
        let mut f = BapFrame::new(n);
        for b in [4u16, 48] {
            let step = bqp(b, BqpTable::Experiment).unwrap_or(1);
            f.set(b, [120, 0, -120, 0].get(n as usize % 4).copied().unwrap_or(0) * step);
        }
        s.frames.push(f);
    }
    s
}

/// Masks that change: partial group, full group, empty group, another group (I frames at the
/// changes, mask types 0, 1 and 3).
fn mask_changes(rng: &mut Rng, name: &str) -> FapSequence {
    let sets: [&[u8]; 4] =
        [&[3, 4, 5], &[3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18], &[48, 49, 50], &[19, 20, 41]];
    let mut s = FapSequence::new(name, 25.0);
    for (k, set) in sets.iter().enumerate() {
        let part = face_walk(rng, name, 5, set, 40);
        for (i, mut f) in part.frames.into_iter().enumerate() {
            f.number = (k * 5 + i) as u32;
            s.frames.push(f);
        }
    }
    s
}

/// The case table for `seed`.
pub fn cases(seed: u64) -> Vec<Case> {
    let r = |name: &str| Rng::new(seed, name);
    let walk = |name: &str, frames: u32, faps: &[u8], step: i32| face_walk(&mut r(name), name, frames, faps, step);
    let bwalk = |name: &str, frames: u32, baps: &[u16], step: i32| body_walk(&mut r(name), name, frames, baps, step);
    let all_faps: Vec<u8> = (3..=68).collect();
    let mut v = vec![
        case(
            "face_q1_ip0",
            Some(walk("face_q1_ip0", 20, &SOME_FAPS, 30)),
            None,
            settings(|_| {}),
            &["face", "fap_quant=1", "p_frames", "fap_mask_type=1"],
        ),
        case(
            "face_q0",
            Some(walk("face_q0", 16, &SOME_FAPS, 30)),
            None,
            settings(|s| s.fap_quant = 0),
            &["fap_quant=0"],
        ),
        case(
            "face_q2_ip5",
            Some(walk("face_q2_ip5", 20, &SOME_FAPS, 60)),
            None,
            settings(|s| {
                s.fap_quant = 2;
                s.intra_period = 5
            }),
            &["fap_quant=2", "i_frames>1"],
        ),
        case(
            "face_q7_ip3",
            Some(walk("face_q7_ip3", 16, &SOME_FAPS, 90)),
            None,
            settings(|s| {
                s.fap_quant = 7;
                s.intra_period = 3
            }),
            &["fap_quant=7"],
        ),
        case(
            "face_q31",
            Some(walk("face_q31", 16, &SOME_FAPS, 200)),
            None,
            settings(|s| s.fap_quant = 31),
            &["fap_quant=31"],
        ),
        case(
            "face_all_faps",
            Some(walk("face_all_faps", 12, &all_faps, 20)),
            None,
            settings(|_| {}),
            &["fap_mask_type=3"],
        ),
        case(
            "face_explicit_masks",
            Some(walk("face_explicit_masks", 12, all_faps.get(..30).unwrap_or(&all_faps), 20)),
            None,
            settings(|s| s.mask_types = MaskTypeChoice::Explicit),
            &["fap_mask_type=1"],
        ),
        case(
            "face_mask_changes",
            Some(mask_changes(&mut r("face_mask_changes"), "face_mask_changes")),
            None,
            settings(|_| {}),
            &["i_frames>1", "fap_mask_type=0", "fap_mask_type=3"],
        ),
        case(
            "face_tight_ranges",
            Some(walk("face_tight_ranges", 20, &SOME_FAPS, 25)),
            None,
            settings(|s| {
                s.ranges = RangeChoice::Tightest;
                s.intra_period = 10
            }),
            &["ranges=varied"],
        ),
        case(
            "face_range_limits",
            Some(limits_face("face_range_limits")),
            None,
            settings(|s| s.ranges = RangeChoice::Fixed(2)),
            &["range_limit_values", "ranges=varied"],
        ),
        case(
            "face_rate_30",
            Some(walk("face_rate_30", 12, &SOME_FAPS, 30)),
            None,
            settings(|s| s.frame_rate = Some(30.0)),
            &["frame_rate=30"],
        ),
        case(
            "face_rate_ntsc",
            Some(walk("face_rate_ntsc", 12, &SOME_FAPS, 30)),
            None,
            settings(|s| {
                s.frame_rate = Some(30.0);
                s.frequency_offset = true
            }),
            &["frequency_offset"],
        ),
        case(
            "face_rate_12_5",
            Some(walk("face_rate_12_5", 12, &SOME_FAPS, 30)),
            None,
            settings(|s| s.frame_rate = Some(12.5)),
            &["frame_rate=12.5"],
        ),
        case(
            "face_plane_start_codes",
            Some(walk("face_plane_start_codes", 12, &SOME_FAPS, 30)),
            None,
            settings(|s| {
                s.plane_start_codes = true;
                s.intra_period = 4
            }),
            &["plane_start_codes"],
        ),
        case(
            "face_gender",
            Some(walk("face_gender", 8, &SOME_FAPS, 30)),
            None,
            settings(|s| s.gender = true),
            &["gender"],
        ),
        case(
            "body_bq1",
            None,
            Some(bwalk("body_bq1", 16, &SOME_BAPS, 40)),
            settings(|_| {}),
            &["body", "bap_quant=1", "bap_mask_type=1", "bap_mask_type=3"],
        ),
        case(
            "body_bq0",
            None,
            Some(bwalk("body_bq0", 12, &SOME_BAPS, 40)),
            settings(|s| s.bap_quant = 0),
            &["bap_quant=0"],
        ),
        case(
            "body_bq5_ip4",
            None,
            Some(bwalk("body_bq5_ip4", 16, &SOME_BAPS, 80)),
            settings(|s| {
                s.bap_quant = 5;
                s.intra_period = 4
            }),
            &["bap_quant=5", "i_frames>1"],
        ),
        case(
            "body_bq31",
            None,
            Some(bwalk("body_bq31", 12, &SOME_BAPS, 200)),
            settings(|s| s.bap_quant = 31),
            &["bap_quant=31"],
        ),
        case(
            "body_explicit_tight",
            None,
            Some(bwalk("body_explicit_tight", 12, &SOME_BAPS, 30)),
            settings(|s| {
                s.mask_types = MaskTypeChoice::Explicit;
                s.ranges = RangeChoice::Tightest
            }),
            &["ranges=varied"],
        ),
        case(
            "body_range_limits",
            None,
            Some(limits_body("body_range_limits")),
            settings(|s| s.ranges = RangeChoice::Fixed(2)),
            &["range_limit_values"],
        ),
        case(
            "body_rate_10",
            None,
            Some(bwalk("body_rate_10", 10, &SOME_BAPS, 30)),
            settings(|s| s.frame_rate = Some(10.0)),
            &["frame_rate=10"],
        ),
        case(
            "fb_fq2_bq3",
            Some(walk("fb_fq2_bq3", 14, &SOME_FAPS, 40)),
            Some(bwalk("fb_fq2_bq3", 14, &SOME_BAPS, 40)),
            settings(|s| {
                s.fap_quant = 2;
                s.bap_quant = 3;
                s.intra_period = 7
            }),
            &["face+body", "fap_quant=2", "bap_quant=3"],
        ),
    ];
    // Visemes and expressions, alone and together, with low-level FAPs.
    let mut vis = walk("face_visemes", 16, &[3, 4, 5], 30);
    add_high_level(&mut r("face_visemes+"), &mut vis, true, false);
    v.push(case("face_visemes", Some(vis), None, settings(|_| {}), &["visemes"]));
    let mut expr = walk("face_expressions_q3", 16, &[19, 20], 30);
    add_high_level(&mut r("face_expressions_q3+"), &mut expr, false, true);
    v.push(case(
        "face_expressions_q3",
        Some(expr),
        None,
        settings(|s| s.fap_quant = 3),
        &["expressions", "fap_quant=3"],
    ));
    let mut both = walk("fb_visemes_expressions", 12, &SOME_FAPS, 30);
    add_high_level(&mut r("fb_visemes_expressions+"), &mut both, true, true);
    let body = bwalk("fb_visemes_expressions", 12, &SOME_BAPS, 30);
    v.push(case(
        "fb_visemes_expressions",
        Some(both),
        Some(body),
        settings(|s| s.bap_quant = 2),
        &["visemes", "expressions", "face+body"],
    ));
    // Interpolated groups (mask type 2).
    let mut interp = walk("face_interpolate", 12, &SOME_FAPS, 30);
    for f in &mut interp.frames {
        f.interpolate_groups = 0b10; // group 2: 3, 4, 5 of 3..=18
    }
    v.push(case("face_interpolate", Some(interp), None, settings(|_| {}), &["fap_mask_type=2", "interpolate_groups"]));
    // Skipped frames (gaps in the frame numbers).
    let mut skips = walk("face_skips", 14, &SOME_FAPS, 30);
    for (k, f) in skips.frames.iter_mut().enumerate() {
        f.number = [0, 1, 2, 5, 6, 7, 20, 21, 22, 23, 40, 41, 42, 100].get(k).copied().unwrap_or(k as u32 + 100);
    }
    v.push(case("face_skips", Some(skips), None, settings(|s| s.intra_period = 5), &["skipped_frames"]));
    let mut bskips = bwalk("body_skips", 8, &SOME_BAPS, 30);
    for (k, f) in bskips.frames.iter_mut().enumerate() {
        f.number = [0, 3, 4, 5, 9, 10, 30, 31].get(k).copied().unwrap_or(k as u32 + 31);
    }
    v.push(case("body_skips", None, Some(bskips), settings(|_| {}), &["skipped_frames", "body"]));
    v.push(time_code_case(&mut r("face_time_code")));
    v
}

/// Time codes in the I frames (frames 0 and 6), given through per-frame controls.
fn time_code_case(rng: &mut Rng) -> Case {
    let name = "face_time_code";
    let face = face_walk(rng, name, 12, &SOME_FAPS, 30);
    let rate = FrameRate { frame_rate: 25, seconds: 0, frequency_offset: false };
    let controls = (0..12)
        .map(|k| {
            let intra = k % 6 == 0;
            let timing = intra.then(|| Timing {
                frame_rate: Some(rate),
                time_code: Some(TimeCode { hours: 1, minutes: 2, marker: true, seconds: 3 + (k / 6) as u8 }),
                skip: None,
            });
            FrameControl { intra, timing, ..FrameControl::default() }
        })
        .collect();
    Case {
        name: name.into(),
        face: Some(face),
        body: None,
        settings: EncoderSettings::default(),
        controls,
        features: Vec::new(),
        expect: &["time_code", "i_frames>1"],
    }
}

/// A long stream: one FAP over enough P frames that its adaptive model's total reaches
/// MAX_FREQUENCY and is rescaled (about 13,000 frames; 2 MB of `.fap` text, so not part of
/// the committed suite: `fba vectors generate --long`).
pub fn long_case(seed: u64) -> Case {
    let name = "face_long_rescale";
    let mut rng = Rng::new(seed, name);
    let face = face_walk(&mut rng, name, 13_000, &[48], 2);
    Case {
        name: name.into(),
        face: Some(face),
        body: None,
        settings: EncoderSettings::default(),
        controls: Vec::new(),
        features: vec!["model_rescale"],
        expect: &["p_frames"],
    }
}
