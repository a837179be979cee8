// Shared by `fuzz_targets/fap_parse.rs` and `tests/fuzz_replay_fap_parse.rs` (via `include!`).
//
// Parse `data`; if it is accepted, write it back and check that the result parses to the same
// frames. Panics only when that invariant breaks (a reader/writer bug).

pub fn check(data: &[u8]) {
    if let Ok(f) = fba::fap::file::parse_fap(data, "fuzz") {
        let opts = fba::fap::file::WriteOptions { dialect: f.dialect, integer_rate: false };
        let text = fba::fap::file::write_fap_with(&f.sequence, &opts);
        match fba::fap::file::parse_fap(text.as_bytes(), "rewritten") {
            Ok(again) => {
                assert!(again.sequence.frames == f.sequence.frames, "frames changed by write + read");
                assert!(again.sequence.frame_rate == f.sequence.frame_rate, "frame rate changed by write + read");
            }
            Err(e) => panic!("re-reading the writer's output failed: {e}"),
        }
    }
}
