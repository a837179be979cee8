// Shared by `fuzz_targets/epf_parse.rs` and `tests/fuzz_replay_reliab.rs` (via `include!`).
//
// The EPF reader never panics; on success every accessor is safe to call.

pub fn check(data: &[u8]) {
    let Ok(f) = fba::stream::epf::parse_epf(data, "fuzz") else { return };
    let _ = f.check_bap_ranges();
    for fr in &f.frames {
        let _ = fr.fap_mask();
        let _ = fr.bap_mask();
        let _ = (fr.has_faps(), fr.has_baps());
    }
}
