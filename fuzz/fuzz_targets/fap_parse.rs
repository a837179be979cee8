#![no_main]
//! `.fap` reader: never panics; whatever it accepts re-writes and re-reads to the same frames.

use libfuzzer_sys::fuzz_target;

mod check {
    include!("../checks/fap_parse.rs");
}

fuzz_target!(|data: &[u8]| {
    check::check(data);
});
