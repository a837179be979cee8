//! Command-line conventions: a closed stdout pipe ends a command quietly, and a missing
//! required argument is a usage error.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::{Command, Stdio};

fn fba() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fba"))
}

#[test]
fn closed_pipe_ends_quietly() {
    // The reader is gone before the first byte is written (`fba faps | head -0`).
    for args in [
        &["faps"][..],
        &["dump", "tests/vectors/fba/anger_q1_ip0.fba"][..],
        &["fap", "info", "tests/vectors/fba/anger_q1_ip0.recon.fap"][..],
    ] {
        let mut child = fba().args(args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    }
}

#[test]
fn missing_required_argument_is_a_usage_error() {
    let out = fba().arg("eval-landmarks").output().unwrap();
    assert_eq!(out.status.code(), Some(2), "clap's usage-error status");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("required") && err.contains("<XML>"), "{err}");
}
