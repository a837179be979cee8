//! What ffmpeg itself says about its input and output before the first frame (its log at
//! `-loglevel level+info`): frame size, rate and duration, so a clip needs no separate
//! ffprobe run (95 ms of CPU per clip, most of it the dynamic linker, BENCHMARKS.md "Video").
//!
//! The lines read (ffmpeg 4 to 7 print them so):
//!
//! ```text
//! [info] Input #0, mov,mp4,m4a,3gp,3g2,mj2, from 'clip.mp4':
//! [info]   Duration: 00:00:02.00, start: 0.000000, bitrate: 311 kb/s
//! [info]   Stream #0:0[0x1](und): Video: h264 (High) (...), yuv420p(progressive), 640x480, 307 kb/s, 25 fps, 25 tbr, 12800 tbn
//! [info] Output #0, rawvideo, to 'pipe:1':
//! [info]   Stream #0:0(und): Video: rawvideo (RGB[24] / 0x18424752), rgb24(pc, ...), 640x480, q=2-31, 184320 kb/s, 25 fps, 25 tbn
//! ```
//!
//! The size is the output stream's (what the pipe carries), the rate and duration the
//! input's (its first video stream: `fps` is the average rate, as ffprobe's
//! `avg_frame_rate`, `tbr` the fallback, as `r_frame_rate`). Lines at error level and above
//! are kept as the messages errors quote.

use super::probe::VideoInfo;

/// Which part of the log a line belongs to.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Section {
    Before,
    Input,
    Output,
}

/// Reads ffmpeg's log line by line until the output stream is known.
#[derive(Clone, Debug)]
pub struct HeaderParser {
    section: Section,
    rate: Option<f64>,
    duration: Option<f64>,
    size: Option<(u32, u32)>,
}

impl Default for HeaderParser {
    fn default() -> Self {
        HeaderParser { section: Section::Before, rate: None, duration: None, size: None }
    }
}

/// A log line split into its level (`info`, `error`, ...; `None` without a level tag) and
/// its text (context tags such as `[h264 @ 0x...]` kept).
pub fn split_level(line: &str) -> (Option<&str>, String) {
    const LEVELS: [&str; 8] = ["quiet", "panic", "fatal", "error", "warning", "info", "verbose", "debug"];
    for level in LEVELS.iter().chain(&["trace"]) {
        let tag = format!("[{level}] ");
        if let Some(i) = line.find(&tag) {
            let text =
                format!("{}{}", line.get(..i).unwrap_or_default(), line.get(i + tag.len()..).unwrap_or_default());
            return (Some(level), text);
        }
    }
    (None, line.to_string())
}

/// The text of a log line at error level or above (what `-v error` would print), else `None`.
pub fn message(line: &str) -> Option<String> {
    match split_level(line) {
        (Some("panic" | "fatal" | "error") | None, text) if !text.trim().is_empty() => Some(text),
        _ => None,
    }
}

/// A rate as ffmpeg prints it (`25`, `29.97`, `1k`); the NTSC rates printed to two decimals
/// (29.97, 23.98, 59.94) are taken back to their exact N*1000/1001.
fn parse_fps(s: &str) -> Option<f64> {
    let (num, k) = match s.strip_suffix('k') {
        Some(n) => (n, 1000.0),
        None => (s, 1.0),
    };
    let r = num.trim().parse::<f64>().ok()? * k;
    if !(r.is_finite() && r > 0.0) {
        return None;
    }
    let ntsc = r * 1.001;
    if (r - r.round()).abs() > 1e-6 && (ntsc - ntsc.round()).abs() < 0.006 {
        return Some(ntsc.round() * 1000.0 / 1001.0);
    }
    Some(r)
}

/// `HH:MM:SS.ss` in seconds.
fn parse_duration(s: &str) -> Option<f64> {
    let mut parts = s.trim().split(':');
    let (h, m, sec) = (parts.next()?, parts.next()?, parts.next()?);
    let t = h.parse::<f64>().ok()? * 3600.0 + m.parse::<f64>().ok()? * 60.0 + sec.parse::<f64>().ok()?;
    (parts.next().is_none() && t.is_finite() && t >= 0.0).then_some(t)
}

/// A `WxH` size token.
fn parse_size(s: &str) -> Option<(u32, u32)> {
    let (w, h) = s.split_once('x')?;
    let (w, h) = (w.parse::<u32>().ok()?, h.parse::<u32>().ok()?);
    (w > 0 && h > 0).then_some((w, h))
}

/// Size, average rate and fallback rate of a `Stream ... Video: ...` line.
fn parse_video_stream(text: &str) -> (Option<(u32, u32)>, Option<f64>, Option<f64>) {
    let Some((_, spec)) = text.split_once(": Video: ") else { return (None, None, None) };
    let (mut size, mut fps, mut tbr) = (None, None, None);
    for piece in spec.split(", ") {
        let piece = piece.trim();
        if let Some(n) = piece.strip_suffix(" fps") {
            fps = fps.or_else(|| parse_fps(n));
        } else if let Some(n) = piece.strip_suffix(" tbr") {
            tbr = tbr.or_else(|| parse_fps(n));
        } else if size.is_none() {
            size = piece.split_whitespace().next().and_then(parse_size);
        }
    }
    (size, fps, tbr)
}

impl HeaderParser {
    /// Read one log line; true once the output stream's size is known (the header is
    /// complete: frames follow).
    pub fn line(&mut self, line: &str) -> bool {
        let (level, text) = split_level(line);
        if level.is_some_and(|l| l != "info") {
            return self.done();
        }
        let t = text.trim_start();
        if t.starts_with("Input #0,") {
            self.section = Section::Input;
        } else if t.starts_with("Output #0,") {
            self.section = Section::Output;
        } else if t.starts_with("Input #") || t.starts_with("Output #") {
            // A further input or output: not ours.
            self.section = Section::Before;
        } else if let (Section::Input, Some(d)) = (self.section, t.strip_prefix("Duration: ")) {
            self.duration = self.duration.or_else(|| d.split(',').next().and_then(parse_duration));
        } else if t.starts_with("Stream #") && t.contains(": Video: ") {
            let (size, fps, tbr) = parse_video_stream(t);
            match self.section {
                Section::Input if self.rate.is_none() => self.rate = fps.or(tbr),
                Section::Output if self.size.is_none() => self.size = size,
                _ => {}
            }
        }
        self.done()
    }

    /// The output stream's size is known.
    pub fn done(&self) -> bool {
        self.size.is_some()
    }

    /// What was read, as a probe would give it: `rate` replaces the input's (image
    /// patterns); the frame count is the duration times the rate.
    pub fn info(&self, rate: Option<f64>) -> Option<VideoInfo> {
        let (width, height) = self.size?;
        let frame_rate = rate.or(self.rate)?;
        let frames = self.duration.map(|d| (d * frame_rate).round() as u64).filter(|&n| n > 0);
        Some(VideoInfo { width, height, frame_rate, frames, duration: self.duration })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MP4: &str = "[warning] -vsync is deprecated. Use -fps_mode
[info] Input #0, mov,mp4,m4a,3gp,3g2,mj2, from 'human150.mp4':
[info]   Metadata:
[info]     major_brand     : isom
[info]   Duration: 00:00:06.00, start: 0.000000, bitrate: 311 kb/s
[info]   Stream #0:0[0x1](und): Video: h264 (High) (avc1 / 0x31637661), yuv420p(progressive), 640x480 [SAR 1:1 DAR 4:3], 307 kb/s, 29.97 fps, 29.97 tbr, 12800 tbn (default)
[info]     Metadata:
[info]       handler_name    : VideoHandler
[info] Stream mapping:
[info]   Stream #0:0 -> #0:0 (h264 (native) -> rawvideo (native))
[info] Output #0, rawvideo, to 'pipe:1':
[info]   Stream #0:0(und): Video: rawvideo (RGB[24] / 0x18424752), rgb24(pc, gbr/unknown/unknown, progressive), 640x480, q=2-31, 184320 kb/s, 29.97 fps, 29.97 tbn (default)
";

    fn parse(log: &str) -> (HeaderParser, usize) {
        let mut p = HeaderParser::default();
        let at = log.lines().position(|l| p.line(l)).unwrap_or(usize::MAX);
        (p, at)
    }

    #[test]
    fn an_mp4_log_gives_size_rate_and_count() {
        let (p, at) = parse(MP4);
        assert_eq!(at, MP4.lines().count() - 1, "complete at the output stream line");
        let i = p.info(None).unwrap();
        assert_eq!((i.width, i.height, i.duration), (640, 480, Some(6.0)));
        assert!((i.frame_rate - 30000.0 / 1001.0).abs() < 1e-9, "{}", i.frame_rate);
        assert_eq!(i.frames, Some(180));
        // A pattern's rate is the one asked for.
        assert_eq!(p.info(Some(10.0)).unwrap().frames, Some(60));
    }

    #[test]
    fn the_output_size_and_the_tbr_fallback_count() {
        let log = "[info] Input #0, image2, from 'f%03d.png':
[info]   Duration: N/A, bitrate: N/A
[info]   Stream #0:0: Video: png, rgb24(pc), 64x48, 12.50 tbr, 25 tbn
[info] Output #0, rawvideo, to 'pipe:1':
[info]   Stream #0:0: Video: rawvideo (RGB[24] / 0x18424752), rgb24, 32x24, q=2-31, 25 fps
";
        let (p, _) = parse(log);
        let i = p.info(None).unwrap();
        assert_eq!((i.width, i.height, i.frame_rate, i.frames, i.duration), (32, 24, 12.5, None, None));
    }

    #[test]
    fn an_incomplete_log_gives_nothing_and_errors_are_kept() {
        let log = "[error] missing.mp4: No such file or directory\n";
        let (p, at) = parse(log);
        assert_eq!((at, p.info(Some(25.0))), (usize::MAX, None));
        assert_eq!(message(log.trim_end()).as_deref(), Some("missing.mp4: No such file or directory"));
        assert_eq!(message("[h264 @ 0x55d] [error] corrupt").as_deref(), Some("[h264 @ 0x55d] corrupt"));
        assert_eq!(message("[info]   Duration: N/A"), None);
        assert_eq!(message("[warning] -vsync is deprecated"), None);
        // An audio-only input: no video stream, so no header.
        let audio = "[info] Input #0, matroska,webm, from 'a.mkv':
[info]   Stream #0:0: Audio: vorbis, 44100 Hz, mono, fltp
[fatal] Output file #0 does not contain any stream
";
        assert_eq!(parse(audio).1, usize::MAX);
    }

    #[test]
    fn rates_sizes_and_durations() {
        assert_eq!(parse_fps("25"), Some(25.0));
        assert_eq!(parse_fps("1k"), Some(1000.0));
        assert!((parse_fps("23.98").unwrap() - 24000.0 / 1001.0).abs() < 1e-9);
        assert_eq!(parse_fps("12.50"), Some(12.5));
        assert_eq!(parse_fps("0"), None);
        assert_eq!(parse_duration("01:02:03.50"), Some(3723.5));
        assert_eq!(parse_duration("N/A"), None);
        assert_eq!(parse_size("640x480"), Some((640, 480)));
        assert_eq!(parse_size("0x31637661"), None);
    }
}
