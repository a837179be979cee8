//! Rate control properties (issue 21): for random sequences and random limits E, the stream
//! decoded by the project's strict decoder stays within E on held values at every input frame,
//! decodes exactly as the encoder's reconstruction predicts, and is never larger than the
//! default encoder at the equivalent setting (E = the default stream's own worst error).

use fba::bap::{BapFrame, BapSequence};
use fba::bitstream::rate::{encode_max_error, RateRequest};
use fba::bitstream::{decode, encode_fba, DecoderOptions, EncoderSettings};
use fba::fap::{FapFrame, FapSequence};
use proptest::prelude::*;

/// One frame as the held-value check sees it: number, mask, values.
type Row<'a> = (u32, &'a [bool], &'a [i32]);

/// Held-value worst distance, computed here independently of the library's checker: decoded
/// frame number d stands for input number first + d; a value not decoded keeps the last one.
/// The first `skip` parameters (FAPs 1 and 2 for faces) are not compared.
fn held_error<'a>(input: &[Row<'a>], decoded: &[Row<'a>], width: usize, skip: usize) -> i64 {
    let first = input.first().map_or(0, |f| f.0);
    let mut held = vec![0i32; width];
    let mut next = decoded.iter().peekable();
    let mut worst = 0;
    for &(number, mask, values) in input {
        while let Some(&(_, dm, dv)) = next.next_if(|d| d.0 <= number - first) {
            for ((h, &m), &v) in held.iter_mut().zip(dm).zip(dv) {
                if m {
                    *h = v;
                }
            }
        }
        for ((&m, &v), &h) in mask.iter().zip(values).zip(&held).skip(skip) {
            if m {
                worst = worst.max((i64::from(v) - i64::from(h)).abs());
            }
        }
    }
    worst
}

fn face_rows(s: &FapSequence) -> Vec<Row<'_>> {
    s.frames.iter().map(|f| (f.number, f.mask.as_slice(), f.values.as_slice())).collect()
}

fn body_rows(s: &BapSequence) -> Vec<Row<'_>> {
    s.frames.iter().map(|f| (f.number, f.mask.as_slice(), f.values.as_slice())).collect()
}

fn held_error_face(input: &FapSequence, decoded: &FapSequence) -> i64 {
    held_error(&face_rows(input), &face_rows(decoded), 68, 2)
}

fn held_error_body(input: &BapSequence, decoded: &BapSequence) -> i64 {
    held_error(&body_rows(input), &body_rows(decoded), 296, 0)
}

/// Random walks of a few FAPs (values within what fap_quant 0 carries), with gaps in the
/// frame numbers and the mask changing at random frames.
fn face_seq() -> impl Strategy<Value = FapSequence> {
    let faps = prop::collection::btree_set(3u8..=68, 1..5);
    (faps, 1usize..50, any::<u64>()).prop_map(|(faps, n, seed)| {
        let mut rng = seed;
        let mut step = move || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            rng
        };
        let faps: Vec<u8> = faps.into_iter().collect();
        let mut seq = FapSequence::new("prop", 25.0);
        let mut vals: Vec<i32> = faps.iter().map(|_| (step() % 1001) as i32 - 500).collect();
        let mut number = 0u32;
        for _ in 0..n {
            let mut f = FapFrame::new(number);
            for (k, &fap) in faps.iter().enumerate() {
                let r = step();
                vals[k] = (vals[k] + (r % 81) as i32 - 40).clamp(-1800, 1800);
                if r % 11 != 0 {
                    f.set(fap, vals[k]);
                }
            }
            seq.frames.push(f);
            number += 1 + u32::from(step() % 5 == 0) * (step() % 3) as u32;
        }
        seq
    })
}

fn fap_settings() -> EncoderSettings {
    EncoderSettings::default()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn face_streams_stay_within_e_and_beat_the_default(seq in face_seq(), e in 0i32..400) {
        let settings = fap_settings();
        let req = RateRequest::uniform(e, &settings);
        let tight = EncoderSettings { ranges: fba::bitstream::RangeChoice::Tightest, ..settings.clone() };
        let got = encode_max_error(Some(&seq), None, &tight, &req).unwrap();
        let out = decode(&got.encoded.bytes, &DecoderOptions { strict: true, ..DecoderOptions::default() });
        prop_assert!(out.error.is_none(), "{:?}", out.error);
        prop_assert_eq!(&out.sequence.frames, &got.encoded.reconstruction.frames);
        let err = held_error_face(&seq, &out.sequence);
        prop_assert!(err <= i64::from(e), "held error {} > E {}", err, e);
        prop_assert_eq!(err, got.report.max_error);

        // The default encoder's own worst error is the equivalent setting.
        let plain = encode_fba(Some(&seq), None, &settings).unwrap();
        let plain_out = decode(&plain.bytes, &DecoderOptions::default());
        let e_default = held_error_face(&seq, &plain_out.sequence) as i32;
        let at_default = encode_max_error(Some(&seq), None, &tight, &RateRequest::uniform(e_default, &settings)).unwrap();
        prop_assert!(at_default.encoded.stats.bits <= plain.stats.bits,
            "{} bits > default {} at E {}", at_default.encoded.stats.bits, plain.stats.bits, e_default);
        // Without baselines the search alone still keeps the bound.
        let alone = RateRequest { baselines: Vec::new(), ..RateRequest::uniform(e_default, &settings) };
        let a = encode_max_error(Some(&seq), None, &tight, &alone).unwrap();
        let a_out = decode(&a.encoded.bytes, &DecoderOptions { strict: true, ..DecoderOptions::default() });
        prop_assert!(held_error_face(&seq, &a_out.sequence) <= i64::from(e_default));
    }

    #[test]
    fn body_streams_stay_within_e(n in 1usize..30, seed in any::<u64>(), e in 0i32..3000) {
        let mut rng = seed | 1;
        let mut step = move || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            rng
        };
        let baps = [4u16, 10, 181, 190];
        let mut vals = [0i32; 4];
        let mut body = BapSequence::new("prop", 25.0);
        for k in 0..n {
            let mut f = BapFrame::new(k as u32);
            for (j, &b) in baps.iter().enumerate() {
                // Within what bap_quant 0 carries (±1860), so every E can be met.
                vals[j] = (vals[j] + (step() % 401) as i32 - 200).clamp(-1800, 1800);
                f.set(b, vals[j]);
            }
            body.frames.push(f);
        }
        let settings = EncoderSettings::default();
        let tight = EncoderSettings { ranges: fba::bitstream::RangeChoice::Tightest, ..settings.clone() };
        let got = encode_max_error(None, Some(&body), &tight, &RateRequest::uniform(e, &settings)).unwrap();
        let out = decode(&got.encoded.bytes, &DecoderOptions { strict: true, ..DecoderOptions::default() });
        prop_assert!(out.error.is_none(), "{:?}", out.error);
        let err = held_error_body(&body, &out.body);
        prop_assert!(err <= i64::from(e), "held error {} > E {}", err, e);
        prop_assert_eq!(Some(&out.body.frames), got.encoded.body_reconstruction.as_ref().map(|b| &b.frames));
    }
}
