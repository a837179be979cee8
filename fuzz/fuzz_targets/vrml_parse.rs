//! Fuzz the VRML97 parser, the writer round trip and the avatar loader.
//! See `fuzz/checks/vrml_parse.rs` for the property checked.
#![no_main]

use libfuzzer_sys::fuzz_target;

mod check {
    include!("../checks/vrml_parse.rs");
}

fuzz_target!(|data: &[u8]| {
    check::check(data);
});
