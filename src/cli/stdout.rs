//! Command output on stdout. A reader that goes away (`fba faps | head`) is not an error: the
//! command stops quietly with status 0, as the buffered writers of `fba dump` and `fba fap`
//! already did (the reader took what it wanted). Output files are written atomically
//! elsewhere, so stopping leaves none half-written.

use std::io::Write;

/// Exit status after a closed pipe.
pub const BROKEN_PIPE_STATUS: i32 = 0;

/// Write `text` to stdout and flush; a closed pipe is `Ok(false)` (stop writing).
pub fn write(text: &str) -> std::io::Result<bool> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(true),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(false),
        Err(e) => Err(e),
    }
}

/// [`write()`], ending the process on a closed pipe (quietly) or another error (with a message).
pub fn write_or_exit(text: &str) {
    match write(text) {
        Ok(true) => {}
        Ok(false) => std::process::exit(BROKEN_PIPE_STATUS),
        Err(e) => {
            eprintln!("fba: error: writing to stdout: {e}");
            std::process::exit(1);
        }
    }
}
