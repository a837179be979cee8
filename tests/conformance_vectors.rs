//! The bundled suite (`tests/vectors/suite/`) is exactly what `fba vectors generate --seed 1
//! --include ../fba --include ../fba/bap --include ../fba/fap` writes, byte for byte.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::collections::BTreeMap;
use std::path::Path;

/// The includes of the committed suite.
const INCLUDE: [&str; 3] = ["../fba", "../fba/bap", "../fba/fap"];

#[test]
fn generation_reproduces_the_bundled_suite_byte_for_byte() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vectors/suite");
    let include: Vec<String> = INCLUDE.iter().map(|s| s.to_string()).collect();
    let generated: BTreeMap<String, Vec<u8>> =
        fba::conformance::generate::suite_files(1, &include, false).unwrap().into_iter().collect();
    let mut committed = BTreeMap::new();
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        committed.insert(p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap());
    }
    let names = |m: &BTreeMap<String, Vec<u8>>| m.keys().cloned().collect::<Vec<_>>();
    assert_eq!(names(&generated), names(&committed), "regenerate: fba vectors generate --out tests/vectors/suite --include ../fba --include ../fba/bap --include ../fba/fap");
    for (name, bytes) in &generated {
        assert!(committed[name] == *bytes, "{name} differs from its generation");
    }
    // Small: a few hundred KB.
    let total: usize = committed.values().map(Vec::len).sum();
    assert!(total < 500_000, "{total} bytes");
}

#[test]
fn the_manifest_checks_out_and_covers_the_syntax() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vectors/suite");
    let m = fba::conformance::suite::read_manifest(&dir).unwrap();
    let all: std::collections::BTreeSet<&str> =
        m.streams.iter().flat_map(|s| s.features.iter().map(String::as_str)).collect();
    for want in [
        "face",
        "body",
        "face+body",
        "fap_quant=0",
        "fap_quant=31",
        "bap_quant=0",
        "bap_quant=31",
        "fap_mask_type=0",
        "fap_mask_type=1",
        "fap_mask_type=2",
        "fap_mask_type=3",
        "bap_mask_type=1",
        "bap_mask_type=3",
        "ranges=31",
        "ranges=varied",
        "p_frames",
        "i_frames>1",
        "skipped_frames",
        "time_code",
        "frequency_offset",
        "visemes",
        "expressions",
        "plane_start_codes",
        "range_limit_values",
        "gender",
    ] {
        assert!(all.contains(want), "no stream of the generated suite has {want}: {all:?}");
    }
    for s in &m.streams {
        assert!(s.sha256.contains_key(&format!("{}.fba", s.name)), "{}", s.name);
    }
}
