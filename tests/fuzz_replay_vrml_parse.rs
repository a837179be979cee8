//! Replays the `vrml_parse` fuzz corpus (and its `regressions/`, minimised crashers) on stable
//! Rust through the fuzz target's entry point.

#[test]
fn replay_vrml_parse_corpus() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/vrml_parse");
    let mut n = 0;
    for folder in [dir.clone(), dir.join("regressions")] {
        let Ok(entries) = std::fs::read_dir(&folder) else { continue };
        for e in entries {
            let p = e.unwrap().path();
            if !p.is_file() {
                continue;
            }
            let data = std::fs::read(&p).unwrap();
            fba::vrml::fuzz_entry(&data);
            n += 1;
        }
    }
    assert!(n >= 10, "corpus too small: {n} files in {}", dir.display());
}
