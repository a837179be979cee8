#![no_main]
use libfuzzer_sys::fuzz_target;

mod check {
    include!("../checks/animate.rs");
}

fuzz_target!(|data: &[u8]| {
    let _ = check::check(data);
});
