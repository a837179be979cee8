//! Replays the `vrml_parse` fuzz corpus (and its `regressions/`, minimised crashers) on stable
//! Rust through the check the fuzz target calls (`fuzz/checks/vrml_parse.rs`).

mod common;

mod check {
    include!("../fuzz/checks/vrml_parse.rs");
}

#[test]
fn replay_vrml_parse_corpus() {
    let files = common::corpus_files("vrml_parse");
    for path in &files {
        check::check(&std::fs::read(path).unwrap());
    }
    assert!(files.len() >= 10, "corpus too small: {} files", files.len());
}
