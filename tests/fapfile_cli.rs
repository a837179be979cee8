//! `fba fap info`, `fba fap convert` and `fba compare` on the test vectors.

use std::path::{Path, PathBuf};
use std::process::Command;

fn v(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vectors/fba").join(p)
}

fn fba(args: &[&std::ffi::OsStr]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_fba")).args(args).output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn info_reports_frames_rate_and_ranges() {
    let (code, out, _) = fba(&["fap".as_ref(), "info".as_ref(), v("fap/anger.fap").as_os_str()]);
    assert_eq!(code, 0);
    assert!(out.contains("frames    108 (header 108)"), "{out}");
    assert!(out.contains("rate      25 fps"));
    assert!(out.contains("FAPs used 48"));
    assert!(out.lines().any(|l| l.contains("open_jaw") && l.contains("-6 .. 315")), "{out}");
    let (code, out, _) =
        fba(&["fap".as_ref(), "info".as_ref(), "--json".as_ref(), "-".as_ref(), v("fap/anger.fap").as_os_str()]);
    assert_eq!(code, 0);
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["summary"]["frames"], 108);
}

#[test]
fn compare_exit_status_follows_the_tolerance() {
    let a = v("fap/anger.fap");
    let b = v("anger_q1_ip0.recon.fap");
    let (code, out, _) = fba(&["compare".as_ref(), a.as_os_str(), b.as_os_str()]);
    assert_eq!(code, 1, "{out}");
    let (code, out, _) = fba(&[
        "compare".as_ref(),
        a.as_os_str(),
        b.as_os_str(),
        "--tolerance".as_ref(),
        "85".as_ref(),
        "--json".as_ref(),
        "-".as_ref(),
    ]);
    assert_eq!(code, 0, "{out}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["comparison"]["max_abs_diff"], 85);
    let (code, _, _) = fba(&["compare".as_ref(), b.as_os_str(), b.as_os_str()]);
    assert_eq!(code, 0);
    let (code, _, _) = fba(&[
        "compare".as_ref(),
        v("bap/gait.bap").as_os_str(),
        v("bap/gait_bq1_ip0.recon.bap").as_os_str(),
        "--tolerance".as_ref(),
        "128".as_ref(),
    ]);
    assert_eq!(code, 0);
    let (code, _, err) = fba(&["compare".as_ref(), v("bap/gait.bap").as_os_str(), a.as_os_str()]);
    assert_eq!(code, 2, "{err}");
    let (code, _, err) = fba(&["compare".as_ref(), a.as_os_str(), "/nonexistent/x.fap".as_ref()]);
    assert_eq!(code, 2);
    assert!(err.contains("/nonexistent/x.fap"), "{err}");
}

#[test]
fn convert_resamples_and_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let up = dir.path().join("up.fap");
    let down = dir.path().join("down.fap");
    let (code, _, err) = fba(&[
        "fap".as_ref(),
        "convert".as_ref(),
        v("fap/anger.fap").as_os_str(),
        "-o".as_ref(),
        up.as_os_str(),
        "--fps".as_ref(),
        "50".as_ref(),
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = fba(&[
        "fap".as_ref(),
        "convert".as_ref(),
        up.as_os_str(),
        "-o".as_ref(),
        down.as_os_str(),
        "--fps".as_ref(),
        "25".as_ref(),
        "--cubic".as_ref(),
    ]);
    assert_eq!(code, 0, "{err}");
    // Up by two then down by two lands on the original frames exactly.
    let (code, out, _) = fba(&["compare".as_ref(), v("fap/anger.fap").as_os_str(), down.as_os_str()]);
    assert_eq!(code, 0, "{out}");
    let greta = dir.path().join("g.fap");
    let (code, _, _) = fba(&[
        "fap".as_ref(),
        "convert".as_ref(),
        v("fap/anger.fap").as_os_str(),
        "-o".as_ref(),
        greta.as_os_str(),
        "--greta".as_ref(),
    ]);
    assert_eq!(code, 0);
    let first_mask = std::fs::read_to_string(&greta).unwrap().lines().nth(1).unwrap().split(' ').count();
    assert_eq!(first_mask, 69);
}
