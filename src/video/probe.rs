//! What a video input is (a clip, a printf-pattern image sequence, or a list of images) and
//! what `ffprobe` says about it: size, frame rate, frame count.

use std::path::{Path, PathBuf};
use std::process::Command;

use super::{tail, VideoError, FFPROBE};

/// File extensions read as video clips.
pub const VIDEO_EXTENSIONS: [&str; 7] = ["mp4", "mkv", "webm", "avi", "mov", "m4v", "mpg"];

/// A video input.
#[derive(Clone, Debug, PartialEq)]
pub enum Input {
    /// A clip file, decoded by ffmpeg.
    Clip(PathBuf),
    /// A printf pattern such as `f%04d.png`, decoded by ffmpeg's image2 reader.
    Pattern(PathBuf),
    /// Images in order (a folder or a glob, expanded), decoded here.
    Images(Vec<PathBuf>),
}

impl Input {
    /// The path named in messages.
    pub fn path(&self) -> PathBuf {
        match self {
            Input::Clip(p) | Input::Pattern(p) => p.clone(),
            Input::Images(v) => v.first().and_then(|p| p.parent()).map(Path::to_path_buf).unwrap_or_default(),
        }
    }
}

/// Whether `p` names a video clip by its extension.
pub fn is_clip(p: &Path) -> bool {
    p.extension().and_then(|e| e.to_str()).is_some_and(|e| VIDEO_EXTENSIONS.iter().any(|x| x.eq_ignore_ascii_case(e)))
}

/// Whether the file name of `p` holds a printf frame-number pattern (`%d`, `%04d`).
pub fn is_pattern(p: &Path) -> bool {
    let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let mut rest = name.as_str();
    while let Some(i) = rest.find('%') {
        let after = rest.get(i + 1..).unwrap_or_default();
        let digits = after.chars().take_while(char::is_ascii_digit).count();
        if after.get(digits..).is_some_and(|s| s.starts_with('d')) {
            return true;
        }
        rest = after;
    }
    false
}

/// What ffprobe (or the first image) says about an input.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct VideoInfo {
    /// Frame width.
    pub width: u32,
    /// Frame height.
    pub height: u32,
    /// Frames per second (the stream's average rate; image sequences: the rate asked for).
    pub frame_rate: f64,
    /// Frame count when known (container header, or the number of images).
    pub frames: Option<u64>,
    /// Duration in seconds when known.
    pub duration: Option<f64>,
}

/// A rate such as `30000/1001`; `None` for `0/0` and nonsense.
pub fn parse_rate(s: &str) -> Option<f64> {
    let r = match s.split_once('/') {
        Some((n, d)) => n.trim().parse::<f64>().ok()? / d.trim().parse::<f64>().ok()?,
        None => s.trim().parse().ok()?,
    };
    (r.is_finite() && r > 0.0).then_some(r)
}

fn start_error(tool: &'static str, path: &Path, e: &std::io::Error) -> VideoError {
    VideoError::ToolMissing { tool, path: path.to_path_buf(), reason: e.to_string() }
}

/// Probe an input. `rate` is the frame rate of image sequences (clips carry their own).
pub fn probe(input: &Input, rate: f64) -> Result<VideoInfo, VideoError> {
    match input {
        Input::Images(list) => {
            let first = list.first().ok_or_else(|| VideoError::Options("no images given".into()))?;
            let (width, height) = image::image_dimensions(first)
                .map_err(|e| VideoError::Unreadable { path: first.clone(), reason: e.to_string() })?;
            Ok(VideoInfo { width, height, frame_rate: rate, frames: Some(list.len() as u64), duration: None })
        }
        Input::Clip(p) | Input::Pattern(p) => {
            if matches!(input, Input::Clip(_)) && !p.is_file() {
                return Err(VideoError::Unreadable { path: p.clone(), reason: "no such file".into() });
            }
            let mut cmd = Command::new(FFPROBE);
            cmd.args(["-v", "error", "-select_streams", "v:0", "-of", "json"])
                .args(["-show_entries", "stream=width,height,r_frame_rate,avg_frame_rate,nb_frames:format=duration"]);
            if matches!(input, Input::Pattern(_)) {
                cmd.args(["-f", "image2", "-framerate", &format!("{rate}")]);
            }
            let out = cmd.arg(p).output().map_err(|e| start_error(FFPROBE, p, &e))?;
            if !out.status.success() {
                let msg = tail(&String::from_utf8_lossy(&out.stderr), 3);
                return Err(VideoError::Unreadable { path: p.clone(), reason: msg });
            }
            let mut info = parse_probe(p, &out.stdout)?;
            if matches!(input, Input::Pattern(_)) {
                info.frame_rate = rate;
            }
            Ok(info)
        }
    }
}

/// Parse ffprobe's JSON (`-of json`, the entries [`probe`] asks for).
pub fn parse_probe(path: &Path, json: &[u8]) -> Result<VideoInfo, VideoError> {
    let bad = |reason: String| VideoError::Unreadable { path: path.to_path_buf(), reason };
    let v: serde_json::Value = serde_json::from_slice(json).map_err(|e| bad(format!("ffprobe output: {e}")))?;
    let Some(s) = v.get("streams").and_then(|s| s.get(0)) else {
        return Err(VideoError::NoVideo { path: path.to_path_buf() });
    };
    let num = |k: &str| s.get(k).and_then(serde_json::Value::as_u64);
    let text = |k: &str| s.get(k).and_then(serde_json::Value::as_str);
    let (Some(width), Some(height)) = (num("width"), num("height")) else {
        return Err(bad("the video stream has no frame size".into()));
    };
    let frame_rate = text("avg_frame_rate")
        .and_then(parse_rate)
        .or_else(|| text("r_frame_rate").and_then(parse_rate))
        .ok_or_else(|| bad("the video stream has no frame rate".into()))?;
    let duration =
        v.get("format").and_then(|f| f.get("duration")).and_then(|d| d.as_str()).and_then(|d| d.parse().ok());
    let frames = text("nb_frames")
        .and_then(|n| n.parse::<u64>().ok())
        .filter(|&n| n > 0)
        .or_else(|| duration.map(|d: f64| (d * frame_rate).round() as u64));
    let (width, height) = (u32::try_from(width).unwrap_or(0), u32::try_from(height).unwrap_or(0));
    if width == 0 || height == 0 {
        return Err(bad(format!("frame size {width}x{height}")));
    }
    Ok(VideoInfo { width, height, frame_rate, frames, duration })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_and_patterns() {
        assert_eq!(parse_rate("25/1"), Some(25.0));
        assert!((parse_rate("30000/1001").unwrap() - 29.97).abs() < 0.01);
        assert_eq!(parse_rate("0/0"), None);
        assert!(is_pattern(Path::new("dir/f%04d.png")));
        assert!(is_pattern(Path::new("%d.jpg")));
        assert!(!is_pattern(Path::new("100%.png")));
        assert!(is_clip(Path::new("a.MP4")) && !is_clip(Path::new("a.png")));
    }

    #[test]
    fn probe_json_is_parsed() {
        let j = br#"{"streams":[{"width":320,"height":240,"r_frame_rate":"25/1","avg_frame_rate":"25/1"}],
                    "format":{"duration":"2.000000"}}"#;
        let i = parse_probe(Path::new("c.mp4"), j).unwrap();
        assert_eq!((i.width, i.height, i.frame_rate, i.frames), (320, 240, 25.0, Some(50)));
        let none = parse_probe(Path::new("a.mp4"), br#"{"streams":[],"format":{}}"#).unwrap_err();
        assert!(matches!(none, VideoError::NoVideo { .. }), "{none}");
        assert!(none.to_string().contains("a.mp4"));
    }
}
