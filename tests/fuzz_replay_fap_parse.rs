//! Replays every file of `fuzz/corpus/fap_parse/` through the fuzz target's entry point
//! (`fuzz/checks/fap_parse.rs`), so CI catches regressions without nightly.
//! Seed files with a `.fap` extension must parse, except those named `err_*`, which must
//! be rejected; files without the extension (found by the fuzzer) only must not panic.

use std::path::Path;

mod check {
    include!("../fuzz/checks/fap_parse.rs");
}

#[test]
fn replay_corpus() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/fap_parse");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if !path.is_file() {
            continue;
        }
        let data = std::fs::read(&path).unwrap();
        check::check(&data);
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if name.ends_with(".fap") {
            let ok = fba::fap::file::parse_fap(&data, &name).is_ok();
            assert_eq!(ok, !name.starts_with("err_"), "{name}");
        }
        n += 1;
    }
    assert!(n >= 5, "corpus too small: {n} files");
}
