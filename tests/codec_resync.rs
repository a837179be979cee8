//! Error resilience: after a damaged frame the decoder resynchronises at the next plane start
//! code whose frame is intra, reports what it lost, and decodes the rest exactly; with
//! `resync: false` (`fba decode --strict`) it stops at the first error.

use std::path::Path;

use fba::bitstream::{decode, encode, DecoderOptions, Encoded, EncoderSettings};
use fba::fap::file::read_fap_file;

fn anger_with_start_codes() -> Encoded {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vectors/fba/fap/anger.fap");
    let seq = read_fap_file(p).unwrap().sequence;
    let settings = EncoderSettings { plane_start_codes: true, intra_period: 10, ..EncoderSettings::default() };
    encode(&seq, &settings).unwrap()
}

/// Zero four bytes in the middle of frame `k` (the arithmetic coder never emits 22 zeros in a
/// row, so this is a certain stuffing error when it lands in a segment).
fn damage(bytes: &mut [u8], out: &fba::bitstream::DecodeOutput, k: usize) -> usize {
    let f = &out.frames[k];
    let mid = ((f.bit_offset + f.bit_len / 2) / 8) as usize;
    for b in &mut bytes[mid..mid + 4] {
        *b = 0;
    }
    mid
}

#[test]
fn a_damaged_p_frame_costs_frames_up_to_the_next_i_frame_only() {
    let enc = anger_with_start_codes();
    let clean = decode(&enc.bytes, &DecoderOptions::default());
    assert!(clean.error.is_none() && clean.resyncs.is_empty());
    assert!(clean.frames.len() >= 30, "{} frames", clean.frames.len());
    let mut bytes = enc.bytes.clone();
    damage(&mut bytes, &clean, 13);
    let out = decode(&bytes, &DecoderOptions::default());
    assert!(out.error.is_none(), "resynchronised, so no final error: {:?}", out.error);
    assert_eq!(out.resyncs.len(), 1, "{:?}", out.resyncs);
    let r = &out.resyncs[0];
    // Frames 13..19 are lost (every frame has a start code, so the count is exact); 20 is intra.
    assert_eq!(r.frames_lost, 7, "{r:?}");
    assert!(r.error.bit() >= clean.frames[13].bit_offset && r.error.bit() < clean.frames[14].bit_offset);
    let numbers: Vec<u32> = out.sequence.frames.iter().map(|f| f.number).collect();
    let want: Vec<u32> = (0..13).chain(20..clean.frames.len() as u32).collect();
    assert_eq!(numbers, want);
    for f in &out.sequence.frames {
        let reference = &clean.sequence.frames[f.number as usize];
        assert_eq!(f, reference, "frame {} after resync equals the clean decode", f.number);
    }
}

#[test]
fn strict_decoding_stops_at_the_first_error() {
    let enc = anger_with_start_codes();
    let clean = decode(&enc.bytes, &DecoderOptions::default());
    let mut bytes = enc.bytes.clone();
    damage(&mut bytes, &clean, 13);
    let out = decode(&bytes, &DecoderOptions { resync: false, ..DecoderOptions::default() });
    let e = out.error.expect("an error");
    assert!(e.bit() >= clean.frames[13].bit_offset, "{e}");
    assert_eq!(out.sequence.frames.len(), 13);
    assert!(out.resyncs.is_empty());
}

#[test]
fn without_start_codes_there_is_nowhere_to_resume() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vectors/fba/anger_q2_ip10.fba");
    let mut bytes = std::fs::read(p).unwrap();
    let clean = decode(&bytes, &DecoderOptions::default());
    damage(&mut bytes, &clean, 13);
    let out = decode(&bytes, &DecoderOptions::default());
    assert!(
        out.error.is_some(),
        "the error stands: {} frames of {}, resyncs {:?}, warnings {:?}",
        out.frames.len(),
        clean.frames.len(),
        out.resyncs,
        out.warnings
    );
    assert!(out.resyncs.is_empty());
    assert_eq!(out.sequence.frames[..], clean.sequence.frames[..out.sequence.frames.len()]);
}

#[test]
fn damage_in_every_frame_never_panics_and_every_resumed_frame_is_exact() {
    let enc = anger_with_start_codes();
    let clean = decode(&enc.bytes, &DecoderOptions::default());
    for k in 1..clean.frames.len() - 1 {
        let mut bytes = enc.bytes.clone();
        damage(&mut bytes, &clean, k);
        let out = decode(&bytes, &DecoderOptions::default());
        let lost: usize = out.resyncs.iter().map(|r| r.frames_lost).sum();
        assert!(out.sequence.frames.len() + lost >= clean.frames.len() - 1 || out.error.is_some(), "frame {k}");
        // Frames decoded after a resynchronisation are exact (before it, a damaged frame can
        // decode to wrong values without an error: arithmetic data has no checksum).
        let first_resumed = out.resyncs.first().map(|r| r.resumed_at);
        for (f, info) in out.sequence.frames.iter().zip(&out.frames) {
            if first_resumed.is_some_and(|at| info.bit_offset + 8 >= at) {
                assert_eq!(f, &clean.sequence.frames[f.number as usize], "damage in {k}, frame {}", f.number);
            }
        }
    }
}
