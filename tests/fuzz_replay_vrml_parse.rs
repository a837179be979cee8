//! Replays the `vrml_parse` fuzz corpus (and its `regressions/`, minimised crashers) on stable
//! Rust through the fuzz target's entry point.

mod common;

#[test]
fn replay_vrml_parse_corpus() {
    let files = common::corpus_files("vrml_parse");
    for path in &files {
        fba::vrml::fuzz_entry(&std::fs::read(path).unwrap());
    }
    assert!(files.len() >= 10, "corpus too small: {} files", files.len());
}
