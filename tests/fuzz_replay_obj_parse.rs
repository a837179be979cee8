//! Replays the `obj_parse` fuzz corpus (and its `regressions/`) through the same entry point
//! as the fuzz target.

mod common;

#[test]
fn replay_obj_parse_corpus() {
    let files = common::corpus_files("obj_parse");
    for path in &files {
        fba::face::obj::fuzz_one(&std::fs::read(path).unwrap());
    }
    assert!(files.len() >= 4, "corpus has {} files", files.len());
}
