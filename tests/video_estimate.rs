//! The video path end to end (issue 20): a short clip of the sample avatar opening its jaw
//! along the `fba eval-video` jaw trajectory, encoded by ffmpeg (H.264 yuv420p), becomes a FAP
//! stream at the clip's rate through `fba estimate CLIP`; the face is tracked after the first
//! frame and the jaw follows its truth. The floors are the levels measured on 21 Dec 2026
//! (correlation 0.93, gain 0.72: the photo pipeline underestimates the jaw on this avatar).
//! The 500-frame check with every driven FAP is `fba eval-video` (BENCHMARKS.md "Video").

mod common;

use std::path::Path;
use std::process::Command;

use fba::face::Avatar;
use fba::fap::FapFrame;
use fba::render::play::{render_frame, PlayOptions};
use fba::video::eval::{encode_clip, rows, trajectory};

const FRAMES: usize = 48;

fn clip(dir: &Path) -> std::path::PathBuf {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/samples/avatar.wrl");
    let avatar = Avatar::load(Path::new(path)).unwrap();
    let mut play = PlayOptions::default();
    play.render.width = 320;
    play.render.height = 240;
    let out = dir.join("clip.mp4");
    let jaw = |k: usize| {
        let mut f = FapFrame::new(k as u32);
        f.set(3, trajectory(3, k).unwrap());
        f
    };
    let frames = (0..FRAMES).map(|k| Ok(render_frame(&avatar, &jaw(k), &play).unwrap()));
    encode_clip(frames, &out, 25.0).unwrap();
    out
}

fn fba(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fba")).arg("estimate").args(args).output().unwrap()
}

#[test]
fn a_clip_becomes_a_tracked_fap_stream_at_its_rate() {
    if !common::require_tool(
        fba::render::output::tool_available("ffmpeg") && fba::render::output::tool_available("ffprobe"),
        "ffmpeg",
        "apt-get install ffmpeg",
    ) {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let clip = clip(d.path());
    let (fap, json) = (d.path().join("out.fap"), d.path().join("r.json"));
    let out = fba(&[
        clip.as_os_str(),
        "--lips".as_ref(),
        "outer".as_ref(),
        "-o".as_ref(),
        fap.as_os_str(),
        "--json".as_ref(),
        json.as_os_str(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let f = fba::fap::parse_fap(&std::fs::read(&fap).unwrap(), "out.fap").unwrap();
    assert_eq!(f.sequence.frame_rate, 25.0);
    let numbers: Vec<u32> = f.sequence.frames.iter().map(|f| f.number).collect();
    assert_eq!(numbers, (0..FRAMES as u32).collect::<Vec<_>>());
    let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let tracked = r["tracked"].as_u64().unwrap();
    assert!(tracked >= FRAMES as u64 - 2, "{tracked} of {FRAMES} frames tracked");
    assert_eq!(r["frames"][1]["found"], "tracked");
    assert!((r["frames"][10]["time"].as_f64().unwrap() - 0.4).abs() < 1e-9);
    let jaw = rows(&f.sequence, FRAMES).into_iter().find(|r| r.fap == 3).unwrap();
    assert!(jaw.correlation >= 0.9 && (0.6..=1.4).contains(&jaw.gain), "{jaw:?}");

    // --every 4 keeps the clip's timing (numbers skip); .fba carries the rate and the skips.
    let fba_out = d.path().join("out.fba");
    let out = fba(&[clip.as_os_str(), "--every".as_ref(), "4".as_ref(), "-o".as_ref(), fba_out.as_os_str()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let dec = fba::bitstream::decode(&std::fs::read(&fba_out).unwrap(), &Default::default());
    let seq = dec.sequence;
    let numbers: Vec<u32> = seq.frames.iter().map(|f| f.number).collect();
    assert_eq!(numbers, (0..FRAMES as u32).step_by(4).collect::<Vec<_>>());
    assert_eq!(seq.frame_rate, 25.0);

    // An audio track longer than the video (the container lasts 3 s, the video 1.92 s) is
    // not a truncated clip: every video frame, no error.
    let long_audio = d.path().join("long_audio.mp4");
    let mux = Command::new("ffmpeg")
        .args(["-hide_banner", "-v", "error", "-y", "-i"])
        .arg(&clip)
        .args(["-f", "lavfi", "-i", "sine=frequency=440:duration=3", "-c:v", "copy", "-c:a", "aac"])
        .arg(&long_audio)
        .output()
        .unwrap();
    assert!(mux.status.success(), "{}", String::from_utf8_lossy(&mux.stderr));
    let fap_audio = d.path().join("audio.fap");
    let out = fba(&[long_audio.as_os_str(), "--every".as_ref(), "4".as_ref(), "-o".as_ref(), fap_audio.as_os_str()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let f = fba::fap::parse_fap(&std::fs::read(&fap_audio).unwrap(), "audio.fap").unwrap();
    assert_eq!(f.sequence.frames.len(), FRAMES.div_ceil(4));

    // A neutral frame past the end: an error naming it, and nothing written.
    let none = d.path().join("none.fap");
    let out = fba(&[clip.as_os_str(), "--neutral-frame".as_ref(), "999".as_ref(), "-o".as_ref(), none.as_os_str()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("frame 999"), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(!none.exists());
}
