#![no_main]
//! See `fuzz/checks/annotations_parse.rs` for the property checked.

use libfuzzer_sys::fuzz_target;

mod checks {
    include!("../checks/annotations_parse.rs");
}

fuzz_target!(|data: &[u8]| {
    checks::check(data);
});
