// Shared by `fuzz_targets/vrml_parse.rs` and `tests/fuzz_replay_vrml_parse.rs` (via `include!`).
//
// Parse with small limits; on success the canonical text must parse back to the same tree,
// and loading the avatar must not panic. Panics on a round-trip mismatch (that is the bug a
// fuzzer reports).

pub fn check(data: &[u8]) {
    use fba::vrml::{parse_with_limits, write, ParseLimits};
    let limits = ParseLimits { max_depth: 64, max_nodes: 100_000, max_values: 1_000_000, max_total_values: 4_000_000 };
    let Ok(scene) = parse_with_limits(data, "fuzz", limits) else { return };
    let text = write(&scene);
    let relaxed = ParseLimits { max_depth: 64, max_nodes: 1_000_000, max_values: 1_000_000, max_total_values: 1 << 26 };
    match parse_with_limits(text.as_bytes(), "fuzz-rewritten", relaxed) {
        Ok(again) => assert!(again == scene, "write/parse round trip changed the tree"),
        Err(e) => panic!("rewritten text does not parse: {e}"),
    }
    let _ = fba::face::load::avatar_from_scene(&scene);
}
