//! Property tests: `.fap` / `.bap` write-then-read identity (both FAP dialects), line breaks
//! anywhere, no panic on arbitrary input, resampling identities.

use fba::bap::{file as bapfile, BapFrame, BapSequence, NUM_BAPS};
use fba::fap::file::{parse_fap, write_fap, write_fap_with, Dialect, WriteOptions};
use fba::fap::ops::{resample, Interpolation};
use fba::fap::{ExpressionParams, FapFrame, FapSequence, VisemeParams, NUM_FAPS};
use proptest::prelude::*;

fn name() -> impl Strategy<Value = String> {
    "[A-Za-z0-9_.:-]{1,8}( [A-Za-z0-9_.:\\\\-]{1,8}){0,2}"
}

fn fap_frame(greta: bool) -> impl Strategy<Value = FapFrame> {
    (
        any::<u32>(),
        prop::collection::vec(any::<bool>(), NUM_FAPS),
        prop::collection::vec(any::<i32>(), NUM_FAPS),
        (0u8..=14, 0u8..=14, 0u8..=63, any::<bool>()),
        (0u8..=6, 0u8..=63, 0u8..=6, 0u8..=63, any::<bool>(), any::<bool>()),
    )
        .prop_map(move |(number, mask, vals, v, e)| {
            let mut f = FapFrame::new(number);
            for n in 3..=NUM_FAPS {
                if mask[n - 1] {
                    f.set(n as u8, vals[n - 1]);
                }
            }
            f.mask[0] = mask[0];
            f.mask[1] = mask[1];
            if greta {
                // Greta: FAP 1 / 2 are one raw integer each.
                for i in 0..2 {
                    if mask[i] {
                        f.values[i] = vals[i];
                    }
                }
            } else {
                if mask[0] {
                    f.viseme = VisemeParams { select1: v.0, select2: v.1, blend: v.2, def: v.3 };
                }
                if mask[1] {
                    f.expression = ExpressionParams {
                        select1: e.0,
                        intensity1: e.1,
                        select2: e.2,
                        intensity2: e.3,
                        init_face: e.4,
                        def: e.5,
                    };
                }
            }
            f
        })
}

fn fap_seq(greta: bool) -> impl Strategy<Value = FapSequence> {
    (name(), 1u32..=255, prop::collection::vec(fap_frame(greta), 0..6)).prop_map(|(name, rate, frames)| FapSequence {
        name,
        frame_rate: f64::from(rate),
        frames,
    })
}

fn bap_seq() -> impl Strategy<Value = BapSequence> {
    let frame = (any::<u32>(), prop::collection::vec((any::<bool>(), any::<i32>()), NUM_BAPS)).prop_map(|(n, mv)| {
        let mut f = BapFrame::new(n);
        for (i, (m, v)) in mv.into_iter().enumerate() {
            if m {
                f.set(i as u16 + 1, v);
            }
        }
        f
    });
    (name(), 1u32..=255, prop::collection::vec(frame, 0..4)).prop_map(|(name, rate, frames)| BapSequence {
        name,
        frame_rate: f64::from(rate),
        frames,
    })
}

/// Re-break every line of a file at the given token positions (line breaks anywhere).
fn rebreak(text: &str, cuts: &[u8]) -> String {
    let mut out = String::new();
    for (li, line) in text.lines().enumerate() {
        if li == 0 {
            out.push_str(line);
            out.push('\n');
            continue;
        }
        for (ti, tok) in line.split(' ').enumerate() {
            if ti > 0 {
                let cut = cuts.get((li * 7 + ti) % cuts.len().max(1)).copied().unwrap_or(0) == 0;
                out.push_str(if cut { "\n" } else { " " });
            }
            out.push_str(tok);
        }
        out.push('\n');
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn fap_write_read_identity(seq in fap_seq(false)) {
        let text = write_fap(&seq);
        let f = parse_fap(text.as_bytes(), "gen.fap").unwrap();
        prop_assert_eq!(f.dialect, Dialect::Standard68);
        prop_assert_eq!(&f.sequence, &seq);
        prop_assert_eq!(write_fap(&f.sequence), text);
    }

    #[test]
    fn greta_write_read_identity(seq in fap_seq(true)) {
        let opts = WriteOptions { dialect: Dialect::Greta69, ..Default::default() };
        let text = write_fap_with(&seq, &opts);
        let f = parse_fap(text.as_bytes(), "gen.fap").unwrap();
        // Without frames there is no mask line to detect the dialect from.
        if !seq.frames.is_empty() {
            prop_assert_eq!(f.dialect, Dialect::Greta69);
        }
        prop_assert_eq!(&f.sequence, &seq);
    }

    #[test]
    fn line_breaks_inside_records_do_not_change_the_data(seq in fap_seq(false), cuts in prop::collection::vec(0u8..6, 1..20)) {
        let text = rebreak(&write_fap(&seq), &cuts);
        let f = parse_fap(text.as_bytes(), "broken.fap").unwrap();
        prop_assert_eq!(&f.sequence, &seq);
    }

    #[test]
    fn a_dropped_value_is_an_error_not_a_shift(seq in fap_seq(false), which in any::<prop::sample::Index>()) {
        let text = write_fap(&seq);
        let lines: Vec<&str> = text.lines().collect();
        // Value lines with at least one value: odd line indices >= 2.
        let candidates: Vec<usize> = (2..lines.len()).step_by(2).filter(|&i| lines[i].contains(' ')).collect();
        prop_assume!(!candidates.is_empty());
        let i = candidates[which.index(candidates.len())];
        let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
        let cut = l[i].rfind(' ').unwrap();
        l[i].truncate(cut);
        let broken = l.join("\n") + "\n";
        prop_assert!(parse_fap(broken.as_bytes(), "short.fap").is_err());
    }

    #[test]
    fn bap_write_read_identity(seq in bap_seq()) {
        let text = bapfile::write_bap(&seq);
        let f = bapfile::parse_bap(text.as_bytes(), "gen.bap").unwrap();
        prop_assert_eq!(f.columns, NUM_BAPS);
        prop_assert_eq!(&f.sequence, &seq);
        prop_assert_eq!(bapfile::write_bap(&f.sequence), text);
    }

    #[test]
    fn readers_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let _ = parse_fap(&bytes, "fuzz");
        let _ = bapfile::parse_bap(&bytes, "fuzz");
        let _ = fba::stream::epf::parse_epf(&bytes, "fuzz");
    }
}

fn increasing(seq: FapSequence, gaps: Vec<u32>) -> FapSequence {
    let mut n = 0u32;
    let frames = seq
        .frames
        .into_iter()
        .zip(gaps)
        .map(|(mut f, g)| {
            f.number = n;
            n += g;
            f
        })
        .collect();
    FapSequence { frames, ..seq }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn resample_to_the_same_rate_is_identity(seq in fap_seq(false), gaps in prop::collection::vec(1u32..4, 6), cubic in any::<bool>()) {
        let how = if cubic { Interpolation::Cubic } else { Interpolation::Linear };
        let contiguous = increasing(seq.clone(), vec![1; 6]);
        prop_assert_eq!(resample(&contiguous, seq.frame_rate, how).unwrap(), contiguous);
        // With gaps the output is the contiguous grid: every source frame kept unchanged.
        let gapped = increasing(seq, gaps);
        let out = resample(&gapped, gapped.frame_rate, how).unwrap();
        for f in &gapped.frames {
            let at = out.frames.iter().find(|o| o.number == f.number);
            prop_assert_eq!(at, Some(f));
        }
        prop_assert!(out.frames.windows(2).all(|w| w[1].number == w[0].number + 1));
    }

    #[test]
    fn integer_upsampling_then_downsampling_is_identity(seq in fap_seq(false), k in 2u32..5, cubic in any::<bool>()) {
        let seq = increasing(seq, vec![1; 6]);
        let how = if cubic { Interpolation::Cubic } else { Interpolation::Linear };
        let up = resample(&seq, seq.frame_rate * f64::from(k), how).unwrap();
        prop_assert_eq!(resample(&up, seq.frame_rate, how).unwrap(), seq);
    }

    #[test]
    fn up_then_down_at_other_rates_stays_within_one_on_ramps(
        starts in prop::collection::vec(-5000i32..5000, 66),
        slopes in prop::collection::vec(-300i32..300, 66),
        frames in 2usize..30,
        up in prop::sample::select(vec![30.0f64, 40.0, 60.0, 33.0]),
    ) {
        let mut seq = FapSequence::new("ramp", 25.0);
        for i in 0..frames {
            let mut f = FapFrame::new(i as u32);
            for n in 3..=68usize {
                f.set(n as u8, starts[n - 3] + slopes[n - 3] * i as i32);
            }
            seq.frames.push(f);
        }
        let there = resample(&seq, up, Interpolation::Linear).unwrap();
        let mut back = resample(&there, 25.0, Interpolation::Linear).unwrap();
        // Resampling never extrapolates: when the last source time is not on the new grid the
        // round trip ends up to one frame early. Compare the common frames.
        prop_assert!(seq.frames.len() - back.frames.len() <= 1);
        let mut orig = seq.clone();
        orig.frames.truncate(back.frames.len());
        back.frames.truncate(orig.frames.len());
        let c = fba::stream::compare::compare_faps(&orig, &back);
        prop_assert!(c.within(1), "{:?}", c.worst(3));
    }
}
