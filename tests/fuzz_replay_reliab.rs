//! Replays the corpora of the reliab fuzz targets (`codec_roundtrip`, `codec_prefix`,
//! `epf_parse`, `points_json`, `obj_parse`, `annotations_parse`, including their `regressions/` folders) on stable
//! Rust through the same check functions the targets call (`fuzz/checks/*.rs`).

mod common;

mod codec_roundtrip {
    include!("../fuzz/checks/codec_roundtrip.rs");
}
mod codec_prefix {
    include!("../fuzz/checks/codec_prefix.rs");
}
mod epf_parse {
    include!("../fuzz/checks/epf_parse.rs");
}
mod points_json {
    include!("../fuzz/checks/points_json.rs");
}
mod obj_parse {
    include!("../fuzz/checks/obj_parse.rs");
}
mod annotations_parse {
    include!("../fuzz/checks/annotations_parse.rs");
}

fn replay(target: &str, check: fn(&[u8]), min: usize) {
    let files = common::corpus_files(target);
    for p in &files {
        check(&std::fs::read(p).unwrap());
    }
    assert!(files.len() >= min, "{target}: only {} corpus files", files.len());
}

#[test]
fn replay_codec_roundtrip() {
    replay("codec_roundtrip", codec_roundtrip::check, 5);
}

#[test]
fn replay_codec_prefix() {
    replay("codec_prefix", codec_prefix::check, 4);
}

#[test]
fn replay_epf_parse() {
    replay("epf_parse", epf_parse::check, 4);
}

#[test]
fn replay_points_json() {
    replay("points_json", points_json::check, 3);
}

#[test]
fn replay_obj_parse() {
    replay("obj_parse", obj_parse::check, 2);
}

#[test]
fn replay_annotations_parse() {
    replay("annotations_parse", annotations_parse::check, 7);
}

/// The generator of the round-trip target yields encodable sequences for typical seeds
/// (otherwise the target would only exercise the encoder's refusals).
#[test]
fn codec_roundtrip_generator_reaches_the_decoder() {
    let mut encoded = 0;
    for i in 0..64u8 {
        let data: Vec<u8> = (0..200u32).map(|k| (k as u8).wrapping_mul(31).wrapping_add(i.wrapping_mul(7))).collect();
        let (seq, settings) = codec_roundtrip::seq_from_bytes(&data);
        match fba::bitstream::encode(&seq, &settings) {
            Ok(_) => encoded += 1,
            Err(e) => eprintln!("seed {i}: {e}"),
        }
        codec_roundtrip::check(&data);
    }
    assert!(encoded >= 16, "only {encoded} of 64 generated sequences encode");
}
