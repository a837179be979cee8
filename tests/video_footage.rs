//! Real footage end to end (issue 20): the committed GRID clip (`samples/footage/`, a real
//! talking face, CC BY 4.0) through `fba estimate CLIP`: every frame is tracked or detected
//! and none fails, the jaw FAP moves over a real range and follows the mouth opening measured
//! independently on each frame by the photo path (inner-lip gap of the Face Mesh over the eye
//! distance), and the iris model runs on fewer frames than it would on every frame.

mod common;

use std::path::Path;
use std::process::Command;

use fba::estimate::{Estimator, EstimatorOptions};
use fba::video::decode::{self, DecodeOptions, Item};
use fba::video::eval::compare;
use fba::video::probe::{self, Input};

const CLIP: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/samples/footage/grid-sbia1a.mp4");
const FRAMES: usize = 75;

/// Inner-lip gap (Face Mesh 13, 14) over the outer eye corners' distance (33, 263), per frame.
fn mouth_opening(est: &Estimator) -> Vec<f64> {
    let input = Input::Clip(CLIP.into());
    let info = probe::probe(&input, 25.0).unwrap();
    let mut out = Vec::new();
    for item in decode::open(&input, &info, DecodeOptions::default()).unwrap() {
        if let Item::Frame { image, .. } = item.unwrap() {
            let mesh = est.locate(&image, None).unwrap().mesh.unwrap();
            let d = |i, j| (mesh.xy(i).unwrap() - mesh.xy(j).unwrap()).length() as f64;
            out.push(d(13, 14) / d(33, 263));
        }
    }
    out
}

#[test]
fn a_real_talking_face_becomes_a_fap_stream_whose_jaw_follows_the_mouth() {
    if !common::require_tool(
        fba::render::output::tool_available("ffmpeg") && fba::render::output::tool_available("ffprobe"),
        "ffmpeg",
        "apt-get install ffmpeg",
    ) {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let (fap, json) = (d.path().join("out.fap"), d.path().join("r.json"));
    let out = Command::new(env!("CARGO_BIN_EXE_fba"))
        .arg("estimate")
        .arg(CLIP)
        .arg("-o")
        .arg(&fap)
        .arg("--json")
        .arg(&json)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(r["frames_estimated"], FRAMES as u64);
    assert_eq!(r["failed"], 0);
    let tracked = r["tracked"].as_u64().unwrap();
    assert!(tracked >= FRAMES as u64 - 3, "{tracked} of {FRAMES} tracked");
    assert!(r["frames"].as_array().unwrap().iter().all(|f| f["status"] == "ok" && !f["found"].is_null()));
    let iris_runs = r["iris_runs"].as_u64().unwrap();
    assert!((1..FRAMES as u64 / 2).contains(&iris_runs), "iris model on {iris_runs} of {FRAMES} frames");

    let f = fba::fap::parse_fap(&std::fs::read(&fap).unwrap(), "out.fap").unwrap();
    assert_eq!(f.sequence.frame_rate, 25.0);
    assert_eq!(f.sequence.frames.len(), FRAMES);
    let jaw: Vec<f64> = f.sequence.frames.iter().map(|f| f64::from(f.get(3).unwrap_or(0))).collect();
    let range = jaw.iter().fold(f64::MIN, |m, v| m.max(*v)) - jaw.iter().fold(f64::MAX, |m, v| m.min(*v));
    assert!(range >= 150.0, "open_jaw moves over {range} units only");

    let est = Estimator::new(EstimatorOptions::default()).unwrap();
    let mouth = mouth_opening(&est);
    assert_eq!(mouth.len(), FRAMES);
    let (corr, _, _) = compare(&mouth, &jaw);
    eprintln!("open_jaw range {range}, corr with the mouth opening {corr:.3}, iris model on {iris_runs} frames");
    assert!(corr >= 0.7, "open_jaw vs the measured mouth opening: corr {corr:.3}");
    // The clip itself: a real clip, small enough to commit.
    assert!(Path::new(CLIP).metadata().unwrap().len() < 2_000_000);
}
