//! Replays the fuzz corpora of `fba_decode` and `fba_roundtrip` through the same library
//! calls as the fuzz targets, so CI catches regressions without a nightly toolchain.

mod common;

use fba::bitstream::{decode, dump, encode, DecoderOptions, EncoderSettings};

fn corpus(target: &str) -> Vec<(String, Vec<u8>)> {
    let files: Vec<(String, Vec<u8>)> = common::corpus_files(target)
        .into_iter()
        .map(|p| (p.display().to_string(), std::fs::read(&p).unwrap()))
        .collect();
    assert!(!files.is_empty(), "empty corpus {target}");
    files
}

#[test]
fn replay_fba_decode() {
    let mut decoded_ok = 0;
    for (name, data) in corpus("fba_decode") {
        let opts = DecoderOptions { max_frames: 10_000, trace: true, ..Default::default() };
        let out = decode(&data, &opts);
        let _ = dump::to_text(&out);
        if out.error.is_none() {
            decoded_ok += 1;
        } else {
            assert!(out.error.as_ref().is_some_and(|e| e.bit() <= data.len() as u64 * 8), "{name}");
        }
    }
    assert!(decoded_ok >= 2, "the intact seeds must decode");
}

#[test]
fn replay_fba_roundtrip() {
    for (name, data) in corpus("fba_roundtrip") {
        let opts = DecoderOptions { max_frames: 2_000, ..Default::default() };
        let out = decode(&data, &opts);
        let settings = EncoderSettings { fap_quant: 0, auto_widen: true, ..Default::default() };
        if let Ok(enc) = encode(&out.sequence, &settings) {
            let back = decode(&enc.bytes, &opts);
            if enc.stats.hazards.is_empty() {
                assert_eq!(back.error, None, "{name}");
                assert_eq!(back.sequence.frames, enc.reconstruction.frames, "{name}");
            }
        }
    }
}
