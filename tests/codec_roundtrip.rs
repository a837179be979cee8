//! Properties of the codec over generated sequences: decode(encode(x)) is the encoder's
//! reconstruction, the reconstruction is within half a step of the input, and the fast and
//! the linear model produce the same bytes.
#![allow(clippy::needless_range_loop, clippy::type_complexity)] // index loops mirror the spec tables

use fba::bitstream::{
    decode, encode, encode_with, model::LinearModel, DecoderOptions, EncoderSettings, HazardPolicy, MaskTypeChoice,
    RangeChoice,
};
use fba::fap::tables::FAPS;
use fba::fap::{ExpressionParams, FapFrame, FapSequence, VisemeParams};
use proptest::prelude::*;
use proptest::strategy::ValueTree;

/// A few masks to choose from, so that runs of P frames occur.
fn mask_choices() -> Vec<[bool; 68]> {
    let mut all = [true; 68];
    let mut jaw = [false; 68];
    jaw[2] = true;
    jaw[3] = true;
    let mut mixed = [false; 68];
    for i in [0usize, 1, 2, 5, 18, 19, 22, 30, 47, 48, 49, 60, 67] {
        mixed[i] = true;
    }
    all[46] = false; // a partial group 6
    vec![all, jaw, mixed, [false; 68]]
}

fn frame_strategy(q: u8) -> impl Strategy<Value = (usize, Vec<i32>, [u8; 3], [u8; 4], [bool; 3], u32, bool)> {
    (
        0usize..4,
        proptest::collection::vec(-1000i32..=1000, 68),
        (0u8..=14, 0u8..=14, 0u8..=63).prop_map(|(a, b, c)| [a, b, c]),
        (0u8..=6, 0u8..=63, 0u8..=6, 0u8..=63).prop_map(|(a, b, c, d)| [a, b, c, d]),
        any::<[bool; 3]>(),
        prop_oneof![8 => Just(1u32), 1 => 2u32..40],
        any::<bool>(),
    )
        .prop_map(move |(m, raw, vis, exp, flags, gap, interp)| {
            // Scale to stay inside code 31: |level| <= 900/q (I limit 1860/q, P twice that).
            let vals = raw
                .iter()
                .enumerate()
                .map(|(i, &v)| if q == 0 { v * 9 / 10 } else { v * 9 / 10 * FAPS[i].qp })
                .collect();
            (m, vals, vis, exp, flags, gap, interp)
        })
}

fn sequence(q: u8) -> impl Strategy<Value = FapSequence> {
    proptest::collection::vec(frame_strategy(q), 1..14).prop_map(|frames| {
        let masks = mask_choices();
        let mut seq = FapSequence::new("prop", 25.0);
        let mut number = 0;
        for (m, vals, vis, exp, flags, gap, interp) in frames {
            let mut f = FapFrame::new(number);
            number += gap;
            f.mask = masks[m];
            for i in 2..68 {
                if f.mask[i] {
                    f.values[i] = vals[i];
                }
            }
            if f.mask[0] {
                f.viseme = VisemeParams { select1: vis[0], select2: vis[1], blend: vis[2], def: flags[0] };
            }
            if f.mask[1] {
                f.expression = ExpressionParams {
                    select1: exp[0],
                    intensity1: exp[1],
                    select2: exp[2],
                    intensity2: exp[3],
                    init_face: flags[1],
                    def: flags[2],
                };
            }
            f.interpolate_groups = if interp { 0b10 } else { 0 };
            seq.frames.push(f);
        }
        seq
    })
}

fn settings() -> impl Strategy<Value = EncoderSettings> {
    (0u8..=31, 0usize..5, any::<bool>(), any::<bool>(), any::<bool>()).prop_map(|(q, ip, tight, explicit, sc)| {
        EncoderSettings {
            fap_quant: q,
            intra_period: ip,
            ranges: if tight { RangeChoice::Tightest } else { RangeChoice::Fixed(31) },
            mask_types: if explicit { MaskTypeChoice::Explicit } else { MaskTypeChoice::Compact },
            plane_start_codes: sc,
            hazards: HazardPolicy::Avoid,
            ..EncoderSettings::default()
        }
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 160, ..ProptestConfig::default() })]

    #[test]
    fn decode_of_encode_is_the_reconstruction(
        (s, seq) in settings().prop_flat_map(|s| { let q = s.fap_quant; (Just(s), sequence(q)) })
    ) {
        let enc = encode(&seq, &s).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let out = decode(&enc.bytes, &DecoderOptions::default());
        if enc.stats.hazards.is_empty() {
            prop_assert!(out.error.is_none(), "{:?}", out.error);
            prop_assert_eq!(&out.sequence.frames, &enc.reconstruction.frames);
        }
        let q = i32::from(s.fap_quant);
        for (x, r) in seq.frames.iter().zip(&enc.reconstruction.frames) {
            for i in 2..68 {
                if x.mask[i] {
                    let h = FAPS[i].qp * q / 2;
                    prop_assert!((x.values[i] - r.values[i]).abs() <= h, "FAP {} {} -> {}", i + 1, x.values[i], r.values[i]);
                }
            }
            if x.mask[0] {
                prop_assert!((i32::from(x.viseme.blend) - i32::from(r.viseme.blend)).abs() <= q / 2);
                prop_assert_eq!((x.viseme.select1, x.viseme.select2), (r.viseme.select1, r.viseme.select2));
            }
            if x.mask[1] {
                prop_assert!((i32::from(x.expression.intensity2) - i32::from(r.expression.intensity2)).abs() <= q / 2);
            }
        }
        let lin = encode_with::<LinearModel>(&seq, &s).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(lin.bytes, enc.bytes);
    }
}

fn body_sequence(bq: u8) -> impl Strategy<Value = fba::bap::BapSequence> {
    proptest::collection::vec((0usize..3, proptest::collection::vec(-1000i32..=1000, 296)), 1..10).prop_map(
        move |frames| {
            let mut seq = fba::bap::BapSequence::new("prop", 25.0);
            for (k, (m, raw)) in frames.into_iter().enumerate() {
                let mut f = fba::bap::BapFrame::new(k as u32);
                for (i, &v) in raw.iter().enumerate() {
                    let b = i as u16 + 1;
                    let on = match m {
                        0 => true,
                        1 => i % 7 == 0 || (3..23).contains(&i),
                        _ => fba::bap::tables::BAP_GROUPS[14].contains(&b),
                    };
                    if on {
                        let bqp = fba::bap::tables::bap(b).map_or(1, |x| x.bqp_experiment);
                        f.set(b, if bq == 0 { v * 9 / 10 } else { v * 9 / 10 * bqp });
                    }
                }
                seq.frames.push(f);
            }
            seq
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn face_and_body_round_trip(
        (fq, bq, ip, face_too) in (0u8..=31, 0u8..=31, 0usize..4, any::<bool>()),
        seed in any::<u64>(),
    ) {
        let mut runner = proptest::test_runner::TestRunner::new_with_rng(
            ProptestConfig::default(),
            proptest::test_runner::TestRng::from_seed(proptest::test_runner::RngAlgorithm::ChaCha, &[seed as u8; 32]),
        );
        let body = body_sequence(bq).new_tree(&mut runner).unwrap().current();
        let mut face = sequence(fq).new_tree(&mut runner).unwrap().current();
        face.frames.truncate(body.frames.len());
        // Both parts share the frame numbering (the body frames are numbered 0, 1, 2 ...).
        for (k, f) in face.frames.iter_mut().enumerate() {
            f.number = k as u32;
        }
        let s = EncoderSettings { fap_quant: fq, bap_quant: bq, intra_period: ip, ..EncoderSettings::default() };
        let enc = fba::bitstream::encode_fba(face_too.then_some(&face), Some(&body), &s)
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        let out = decode(&enc.bytes, &DecoderOptions::default());
        if enc.stats.hazards.is_empty() {
            prop_assert!(out.error.is_none(), "{:?}", out.error);
            prop_assert_eq!(Some(&out.body.frames), enc.body_reconstruction.as_ref().map(|b| &b.frames));
            prop_assert_eq!(&out.sequence.frames, &enc.reconstruction.frames);
        }
        let scale = fba::bap::tables::BAP_PRED_SCALE[usize::from(bq)];
        let rec = enc.body_reconstruction.unwrap();
        for (x, r) in body.frames.iter().zip(&rec.frames) {
            for i in 0..296 {
                if x.mask[i] {
                    let h = fba::bap::tables::BAPS[i].bqp_experiment * scale / 2;
                    prop_assert!((x.values[i] - r.values[i]).abs() <= h);
                }
            }
        }
    }
}
