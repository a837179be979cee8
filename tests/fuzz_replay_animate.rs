//! Replays the `animate` fuzz corpus (and its `regressions/`) through the check the fuzz
//! target calls (`fuzz/checks/animate.rs`), on stable CI.

mod common;

mod check {
    include!("../fuzz/checks/animate.rs");
}

#[test]
fn replay_corpus() {
    let files = common::corpus_files("animate");
    let accepted = files.iter().filter(|p| check::check(&std::fs::read(p).unwrap())).count();
    assert!(files.len() >= 4, "corpus has {} files", files.len());
    assert!(accepted >= 1, "no corpus entry reaches the engine's posing path");
}
