//! `fba play`, `fba render`, `fba export` end to end on the engine's synthetic rigged head
//! (written to a temporary .wrl) and the Xface `.fap` vectors: GIF frame count and timing
//! decoded back, PNG folders, compare mode, MP4 through ffmpeg (or the typed error naming
//! it), one-pose render, glTF and VRML export.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use fba::animate::fixture::{synthetic_head, FixtureSize};

fn fba() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fba"))
}

fn vector(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/vectors/fba/fap").join(name)
}

fn avatar_file(dir: &Path) -> PathBuf {
    let path = dir.join("head.wrl");
    std::fs::write(&path, fba::face::write::avatar_to_vrml(&synthetic_head(FixtureSize::SMALL))).unwrap();
    path
}

fn run_ok(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{cmd:?} failed: {err}");
    err
}

/// Output frames the player makes for a `.fap` at its own rate (first to last frame).
fn expected_frames(fap: &Path) -> (usize, f64) {
    let seq = fba::fap::file::read_fap_file(fap).unwrap().sequence;
    let engine = fba::animate::Engine::new(&synthetic_head(FixtureSize::SMALL)).unwrap();
    let n = engine.timeline(&seq).unwrap().sample_times(seq.frame_rate).unwrap().count();
    (n, seq.frame_rate)
}

#[test]
fn gif_has_the_expected_frame_count_and_timing() {
    let dir = tempfile::tempdir().unwrap();
    let avatar = avatar_file(dir.path());
    let fap = vector("anger.fap");
    let out = dir.path().join("anger.gif");
    run_ok(fba().arg("play").arg(&avatar).arg(&fap).arg("-o").arg(&out).args(["--size", "96x72", "--quiet"]));
    let (n, fps) = expected_frames(&fap);
    assert_eq!(fps, 25.0);
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(std::fs::File::open(&out).unwrap()).unwrap();
    assert_eq!((dec.width(), dec.height()), (96, 72));
    let mut delays = Vec::new();
    let mut first: Option<Vec<u8>> = None;
    let mut changed = false;
    while let Some(frame) = dec.read_next_frame().unwrap() {
        delays.push(frame.delay);
        match &first {
            None => first = Some(frame.buffer.to_vec()),
            Some(f) => changed |= f.as_slice() != &*frame.buffer,
        }
    }
    assert_eq!(delays.len(), n, "frame count");
    assert!(delays.iter().all(|&d| d == 4), "25 fps is 4/100 s per frame: {delays:?}");
    assert!(changed, "the face never moved");

    // 30 fps: delays 3 or 4 adding up to the running time.
    let out30 = dir.path().join("anger30.gif");
    run_ok(
        fba().arg("play").arg(&avatar).arg(&fap).arg("-o").arg(&out30).args(["--size", "32x24", "--fps", "30", "-q"]),
    );
    let mut dec = gif::DecodeOptions::new().read_info(std::fs::File::open(&out30).unwrap()).unwrap();
    let mut d30 = Vec::new();
    while let Some(frame) = dec.read_next_frame().unwrap() {
        d30.push(u32::from(frame.delay));
    }
    assert!(d30.iter().all(|&d| d == 3 || d == 4));
    let total: u32 = d30.iter().sum();
    assert_eq!(total, (d30.len() as f64 * 100.0 / 30.0).round() as u32);
}

#[test]
fn folder_compare_and_single_png() {
    let dir = tempfile::tempdir().unwrap();
    let avatar = avatar_file(dir.path());
    let frames = dir.path().join("frames/");
    run_ok(
        fba().arg("play").arg(&avatar).arg(vector("fear.fap")).arg("-o").arg(&frames).args(["--size", "40x30", "-q"]),
    );
    let (n, _) = expected_frames(&vector("fear.fap"));
    assert_eq!(std::fs::read_dir(&frames).unwrap().count(), n);

    let cmp = dir.path().join("cmp/");
    run_ok(
        fba()
            .arg("play")
            .arg(&avatar)
            .arg("--compare")
            .arg(vector("fear.fap"))
            .arg(vector("anger.fap"))
            .arg("-o")
            .arg(&cmp)
            .args(["--size", "40x30", "-q"]),
    );
    let (na, _) = expected_frames(&vector("anger.fap"));
    assert_eq!(std::fs::read_dir(&cmp).unwrap().count(), n.max(na));
    let img = image::open(cmp.join("frame_00000.png")).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (82, 30));

    let png = dir.path().join("one.png");
    run_ok(
        fba()
            .arg("play")
            .arg(&avatar)
            .arg(vector("fear.fap"))
            .arg("-o")
            .arg(&png)
            .args(["--size", "40x30", "--frame", "3", "-q"]),
    );
    assert_eq!(image::open(&png).unwrap().to_rgb8().dimensions(), (40, 30));
}

#[test]
fn mp4_through_ffmpeg_or_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let avatar = avatar_file(dir.path());
    let out = dir.path().join("a.mp4");
    let res = fba()
        .arg("play")
        .arg(&avatar)
        .arg(vector("anger.fap"))
        .arg("-o")
        .arg(&out)
        .args(["--size", "63x47", "-q"])
        .output()
        .unwrap();
    if common::require_tool(fba::render::output::tool_available("ffmpeg"), "ffmpeg", "apt-get install ffmpeg") {
        assert!(res.status.success(), "{}", String::from_utf8_lossy(&res.stderr));
        let bytes = std::fs::read(&out).unwrap();
        assert!(bytes.len() > 1000 && &bytes[4..8] == b"ftyp", "not an MP4");
    } else {
        eprintln!("SKIPPED: ffmpeg is not installed; checking the error instead");
        assert!(!res.status.success());
        assert!(String::from_utf8_lossy(&res.stderr).contains("ffmpeg not found"));
        assert!(!out.exists());
    }
}

#[test]
fn render_one_pose_and_export() {
    let dir = tempfile::tempdir().unwrap();
    let avatar = avatar_file(dir.path());
    let neutral = dir.path().join("neutral.png");
    let open = dir.path().join("open.png");
    run_ok(fba().arg("render").arg(&avatar).arg("-o").arg(&neutral).args(["--size", "80x60"]));
    run_ok(
        fba()
            .arg("render")
            .arg(&avatar)
            .args(["--fap", "open_jaw=800", "--fap", "5=-300"])
            .arg("-o")
            .arg(&open)
            .args(["--size", "80x60"]),
    );
    let (a, b) = (image::open(&neutral).unwrap().to_rgb8(), image::open(&open).unwrap().to_rgb8());
    let changed = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert!(changed > 20, "opening the jaw changed only {changed} pixels");
    let bad = fba().arg("render").arg(&avatar).args(["--fap", "1=3"]).arg("-o").arg(&open).output().unwrap();
    assert!(!bad.status.success());

    let glb = dir.path().join("anger.glb");
    run_ok(fba().arg("export").arg(&avatar).arg(vector("anger.fap")).arg("-o").arg(&glb).arg("-q"));
    let bytes = std::fs::read(&glb).unwrap();
    assert_eq!(&bytes[0..4], b"glTF");
    let wrl = dir.path().join("anger.wrl");
    run_ok(fba().arg("export").arg(&avatar).arg(vector("anger.fap")).arg("-o").arg(&wrl).arg("-q"));
    let scene = fba::vrml::parse(&std::fs::read(&wrl).unwrap(), "anger.wrl").unwrap();
    assert!(scene.nodes().any(|n| n.type_name == "TimeSensor"));
    let bad = fba()
        .arg("export")
        .arg(&avatar)
        .arg(vector("anger.fap"))
        .arg("-o")
        .arg(dir.path().join("x.obj"))
        .output()
        .unwrap();
    assert!(!bad.status.success());
}

#[test]
fn plays_an_fba_bitstream() {
    let dir = tempfile::tempdir().unwrap();
    let avatar = avatar_file(dir.path());
    let fba_file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/vectors/fba/anger_q1_ip0.fba");
    let out = dir.path().join("f/");
    run_ok(fba().arg("play").arg(&avatar).arg(&fba_file).arg("-o").arg(&out).args(["--size", "32x24", "-q"]));
    let bytes = std::fs::read(&fba_file).unwrap();
    let seq = fba::bitstream::decode(&bytes, &Default::default()).sequence;
    let engine = fba::animate::Engine::new(&synthetic_head(FixtureSize::SMALL)).unwrap();
    let n = engine.timeline(&seq).unwrap().sample_times(seq.frame_rate).unwrap().count();
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), n);
    // Broken input is an error, not an empty output.
    let junk = dir.path().join("junk.fba");
    std::fs::write(&junk, b"\\x00\\x01garbage").unwrap();
    let res =
        fba().arg("play").arg(&avatar).arg(&junk).arg("-o").arg(dir.path().join("j.gif")).arg("-q").output().unwrap();
    assert!(!res.status.success());
}
