// Shared by `fuzz_targets/bap_parse.rs` and `tests/fuzz_replay_bap_parse.rs` (via `include!`).
//
// Parse `data`; if it is accepted, write it back and check that the result parses to the same
// frames. Panics only when that invariant breaks (a reader/writer bug).

pub fn check(data: &[u8]) {
    if let Ok(f) = fba::bap::file::parse_bap(data, "fuzz") {
        let text = fba::bap::file::write_bap(&f.sequence);
        match fba::bap::file::parse_bap(text.as_bytes(), "rewritten") {
            Ok(again) => assert!(again.sequence.frames == f.sequence.frames, "frames changed by write + read"),
            Err(e) => panic!("re-reading the writer's output failed: {e}"),
        }
    }
}
