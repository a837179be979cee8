//! Shared by the integration tests that walk the reference face vectors (`mod common;`).

use std::path::{Path, PathBuf};

/// The reference streams, `tests/vectors/fba/`.
pub fn vector_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vectors/fba")
}

/// Every face vector as (stream stem, input stem, fap_quant, intra period), parsed from
/// `NAME_qQ_ipP.fba`; the input is `fap/STEM.fap` when it exists, else `fap/NAME.fap`. Sorted;
/// at least the 10 face vectors.
pub fn face_vectors() -> Vec<(String, String, u8, usize)> {
    let dir = vector_dir();
    let mut out = Vec::new();
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().and_then(|x| x.to_str()) != Some("fba") {
            continue;
        }
        let stem = p.file_stem().unwrap().to_str().unwrap().to_string();
        let parts: Vec<&str> = stem.rsplitn(3, '_').collect();
        let ip: usize = parts[0].strip_prefix("ip").unwrap().parse().unwrap();
        let q: u8 = parts[1].strip_prefix('q').unwrap().parse().unwrap();
        let name = parts[2].to_string();
        let input = if dir.join(format!("fap/{stem}.fap")).exists() { stem.clone() } else { name };
        out.push((stem, input, q, ip));
    }
    out.sort();
    assert!(out.len() >= 10, "expected the 10 face vectors, found {}", out.len());
    out
}
