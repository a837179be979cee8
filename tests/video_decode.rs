//! The video path's decoding (issue 20): ffprobe's size, rate and count (and the same read
//! from ffmpeg's own log), frames through the
//! ffmpeg pipe in order, `--every`, image folders and patterns, and a clear error naming the
//! file for a missing, non-video, audio-only or truncated input, or a size change.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use fba::video::decode::{open, open_probed, DecodeOptions, Item};
use fba::video::probe::{probe, Input};
use fba::video::VideoError;

fn tools() -> bool {
    common::require_tool(
        fba::render::output::tool_available("ffmpeg") && fba::render::output::tool_available("ffprobe"),
        "ffmpeg",
        "apt-get install ffmpeg",
    )
}

fn ffmpeg(args: &[&str]) {
    let out = Command::new("ffmpeg").args(["-hide_banner", "-v", "error", "-y"]).args(args).output().unwrap();
    assert!(out.status.success(), "ffmpeg {args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

/// A 320x240 H.264 yuv420p test pattern of `frames` frames at 25 fps.
fn test_clip(dir: &Path, name: &str, frames: u32, extra: &[&str]) -> PathBuf {
    let p = dir.join(name);
    let src = format!("testsrc=size=320x240:rate=25:duration={}", f64::from(frames) / 25.0);
    let mut args = vec!["-f", "lavfi", "-i", &src, "-c:v", "libx264", "-pix_fmt", "yuv420p"];
    args.extend_from_slice(extra);
    args.push(p.to_str().unwrap());
    ffmpeg(&args);
    p
}

fn frames(input: &Input, opts: DecodeOptions) -> (Vec<u64>, Vec<(u32, u32)>, Option<u64>) {
    let info = probe(input, 25.0).unwrap();
    let (mut idx, mut sizes, mut end) = (Vec::new(), Vec::new(), None);
    for item in open(input, &info, opts).unwrap() {
        match item.unwrap() {
            Item::Frame { index, image } => {
                idx.push(index);
                sizes.push(image.dimensions());
            }
            Item::Failed { index, reason } => panic!("frame {index} failed: {reason}"),
            Item::End { frames } => end = Some(frames),
        }
    }
    (idx, sizes, end)
}

#[test]
fn a_clip_is_probed_and_decoded_in_order() {
    if !tools() {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let clip = test_clip(d.path(), "c.mp4", 40, &[]);
    let input = Input::Clip(clip);
    let info = probe(&input, 25.0).unwrap();
    assert_eq!((info.width, info.height, info.frame_rate, info.frames), (320, 240, 25.0, Some(40)));
    let (idx, sizes, end) = frames(&input, DecodeOptions::default());
    assert_eq!(idx, (0..40).collect::<Vec<u64>>());
    assert!(sizes.iter().all(|&s| s == (320, 240)));
    assert_eq!(end, Some(40));
    let (idx, _, _) = frames(&input, DecodeOptions { every: 3, ..DecodeOptions::default() });
    assert_eq!(idx, (0..40).step_by(3).collect::<Vec<u64>>());
    let (idx, _, _) = frames(&input, DecodeOptions { start: Some(0.4), duration: Some(0.8), every: 1 });
    assert_eq!(idx.len(), 20, "0.8 s at 25 fps");
    // Dropping the decoder early stops ffmpeg without hanging.
    let mut dec = open(&input, &info, DecodeOptions::default()).unwrap();
    assert!(matches!(dec.next(), Some(Ok(Item::Frame { index: 0, .. }))));
    drop(dec);
}

/// `open_probed` reads size, rate and count from ffmpeg's own log, without ffprobe: the
/// same figures as ffprobe's, the same frames as after ffprobe, for a clip, a cut-out part
/// and an NTSC rate.
#[test]
fn a_clip_is_probed_from_ffmpegs_log() {
    if !tools() {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let clip = test_clip(d.path(), "c.mp4", 40, &[]);
    let ntsc = test_clip(d.path(), "ntsc.mkv", 30, &["-r", "30000/1001"]);
    for input in [Input::Clip(clip), Input::Clip(ntsc)] {
        let want = probe(&input, 25.0).unwrap();
        let (info, dec) = open_probed(&input, 25.0, DecodeOptions::default()).unwrap();
        assert_eq!((info.width, info.height, info.frames), (want.width, want.height, want.frames), "{input:?}");
        assert!((info.frame_rate - want.frame_rate).abs() < 1e-9, "{} vs {}", info.frame_rate, want.frame_rate);
        let items: Vec<Item> = dec.map(Result::unwrap).collect();
        let (idx, _, end) = frames(&input, DecodeOptions::default());
        assert_eq!(items.len(), idx.len() + 1, "every frame, then the end");
        assert!(matches!(items.last(), Some(Item::End { frames }) if Some(*frames) == end));
    }
    let part = DecodeOptions { start: Some(0.4), duration: Some(0.8), every: 2 };
    let (_, dec) = open_probed(&Input::Clip(d.path().join("c.mp4")), 25.0, part).unwrap();
    let idx: Vec<u64> = dec
        .filter_map(|i| match i.unwrap() {
            Item::Frame { index, .. } => Some(index),
            _ => None,
        })
        .collect();
    assert_eq!(idx, (0..20).step_by(2).collect::<Vec<u64>>());
}

#[test]
fn bad_inputs_name_the_file() {
    if !tools() {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let missing = d.path().join("missing.mp4");
    let e = probe(&Input::Clip(missing.clone()), 25.0).unwrap_err();
    assert!(matches!(e, VideoError::Unreadable { .. }) && e.to_string().contains("missing.mp4"), "{e}");

    let text = d.path().join("notes.mp4");
    std::fs::write(&text, b"this is not a video").unwrap();
    let e = probe(&Input::Clip(text), 25.0).unwrap_err();
    assert!(matches!(e, VideoError::Unreadable { .. }) && e.to_string().contains("notes.mp4"), "{e}");

    let audio = d.path().join("audio.mkv");
    ffmpeg(&["-f", "lavfi", "-i", "sine=duration=0.5", audio.to_str().unwrap()]);
    let e = probe(&Input::Clip(audio), 25.0).unwrap_err();
    assert!(matches!(e, VideoError::NoVideo { .. }) && e.to_string().contains("audio.mkv"), "{e}");

    // An MP4 cut in half (its index at the end is lost).
    let clip = test_clip(d.path(), "whole.mp4", 40, &[]);
    let bytes = std::fs::read(&clip).unwrap();
    let cut = d.path().join("cut.mp4");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let e = probe(&Input::Clip(cut.clone()), 25.0).unwrap_err();
    assert!(e.to_string().contains("cut.mp4"), "{e}");

    // Probed from ffmpeg's log: the same errors.
    let probed = |p: &Path| open_probed(&Input::Clip(p.to_path_buf()), 25.0, DecodeOptions::default()).err().unwrap();
    let e = probed(&missing);
    assert!(matches!(e, VideoError::Unreadable { .. }) && e.to_string().contains("missing.mp4"), "{e}");
    let e = probed(&d.path().join("notes.mp4"));
    assert!(matches!(e, VideoError::Unreadable { .. }) && e.to_string().contains("notes.mp4"), "{e}");
    let e = probed(&d.path().join("audio.mkv"));
    assert!(matches!(e, VideoError::NoVideo { .. }) && e.to_string().contains("audio.mkv"), "{e}");
    let e = probed(&cut);
    assert!(e.to_string().contains("cut.mp4"), "{e}");
}

#[test]
fn image_folders_and_patterns_are_sequences() {
    if !tools() {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    for k in 0..6u8 {
        let img = image::RgbImage::from_pixel(64, 48, image::Rgb([k * 40, 0, 0]));
        img.save(d.path().join(format!("f{k:03}.png"))).unwrap();
    }
    let pattern = Input::Pattern(d.path().join("f%03d.png"));
    let (idx, sizes, end) = frames(&pattern, DecodeOptions::default());
    assert_eq!((idx.len(), sizes.first().copied(), end), (6, Some((64, 48)), Some(6)));
    let (info, dec) = open_probed(&pattern, 10.0, DecodeOptions::default()).unwrap();
    assert_eq!((info.width, info.height, info.frame_rate, info.frames), (64, 48, 10.0, Some(6)));
    assert_eq!(dec.count(), 7, "6 frames and the end");
    let list: Vec<PathBuf> = (0..6).map(|k| d.path().join(format!("f{k:03}.png"))).collect();
    let (idx, _, end) = frames(&Input::Images(list.clone()), DecodeOptions { every: 2, ..DecodeOptions::default() });
    assert_eq!((idx, end), (vec![0, 2, 4], Some(6)));

    // An unreadable image mid-sequence is a failed frame; a size change stops with an error.
    std::fs::write(d.path().join("f002.png"), b"broken").unwrap();
    image::RgbImage::new(32, 32).save(d.path().join("f004.png")).unwrap();
    let input = Input::Images(list);
    let info = probe(&input, 25.0).unwrap();
    let items: Vec<Result<Item, VideoError>> = open(&input, &info, DecodeOptions::default()).unwrap().collect();
    assert!(matches!(items.get(2), Some(Ok(Item::Failed { index: 2, reason })) if reason.contains("f002.png")));
    let last = items.last().unwrap().as_ref().unwrap_err();
    assert!(matches!(last, VideoError::SizeChange { frame: 4, .. }) && last.to_string().contains("f004.png"), "{last}");
}
