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
    assert!(err.contains("required") && err.contains("<ANNOTATIONS>"), "{err}");
}

/// `--json FILE` has one meaning everywhere: the report as JSON into FILE, or on stdout in
/// place of the text with `-`.
#[test]
fn json_flag_means_the_same_in_every_command() {
    let dir = tempfile::tempdir().unwrap();
    let fap = "tests/vectors/fba/fap/anger.fap";
    let fba_stream = "tests/vectors/fba/anger_q1_ip0.fba";
    let cases: [(&str, Vec<&str>); 6] = [
        ("dump", vec!["dump", fba_stream]),
        ("inspect", vec!["inspect", "samples/avatar.wrl"]),
        ("compare", vec!["compare", fap, fap]),
        ("decode", vec!["decode", fba_stream]),
        ("fap-info", vec!["fap", "info", fap]),
        ("encode", vec!["encode", fap, "--max-error", "100"]),
    ];
    for (name, args) in &cases {
        // On stdout: the whole of stdout is one JSON document.
        let out = fba().args(args).args(["--json", "-"]).output().unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        let parsed: Result<serde_json::Value, _> = serde_json::from_str(&text);
        assert!(parsed.is_ok(), "{name}: stdout is not JSON: {}", &text[..text.len().min(200)]);
        // Into a file: the file is JSON, and the same document.
        let file = dir.path().join(format!("{name}.json"));
        let out2 = fba().args(args).arg("--json").arg(&file).output().unwrap();
        assert!(out2.status.success() || out.status.code() == out2.status.code(), "{name}");
        let written: serde_json::Value = serde_json::from_slice(&std::fs::read(&file).unwrap()).unwrap();
        assert_eq!(&written, parsed.as_ref().unwrap(), "{name}: file and stdout reports differ");
    }
}

#[test]
fn decode_writes_the_fap_and_the_json_report_together() {
    let dir = tempfile::tempdir().unwrap();
    let (fap, json) = (dir.path().join("o.fap"), dir.path().join("o.json"));
    let out = fba()
        .args(["decode", "tests/vectors/fba/anger_q1_ip0.fba", "-o"])
        .arg(&fap)
        .arg("--json")
        .arg(&json)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let same = fba().args(["compare", "tests/vectors/fba/anger_q1_ip0.recon.fap"]).arg(&fap).output().unwrap();
    assert!(same.status.success(), "the .fap is the reference decoder output");
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert!(report["sequence"]["frames"].as_array().is_some_and(|f| !f.is_empty()));
}

#[test]
fn sizes_are_wxh() {
    let out = fba().args(["eval-synthesis", "samples/avatar.wrl", "--size", "480"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--size"));
}
