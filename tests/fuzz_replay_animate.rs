//! Replays the `animate` fuzz corpus (and its `regressions/`) through the same library entry
//! point (stable CI).

mod common;

#[test]
fn replay_corpus() {
    let files = common::corpus_files("animate");
    let accepted = files.iter().filter(|p| fba::animate::fuzzing::fit_and_deform(&std::fs::read(p).unwrap())).count();
    assert!(files.len() >= 4, "corpus has {} files", files.len());
    assert!(accepted >= 1, "no corpus entry reaches the engine's posing path");
}
