//! Frames of a video input, decoded on a reader thread: `ffmpeg` writes raw rgb24 frames to
//! a pipe (clips and printf patterns), or the images are read here (folders and globs). The
//! thread hands frames over through a queue of [`QUEUE_FRAMES`], so memory stays bounded
//! whatever the clip length, and decoding overlaps estimation.

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;

use image::RgbImage;

use super::header::{message, HeaderParser};
use super::probe::{self, Input, VideoInfo};
use super::{tail, VideoError, FFMPEG};

/// Frames waiting between the reader thread and the consumer (plus one on each side).
pub const QUEUE_FRAMES: usize = 2;

/// Which part of the input is decoded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DecodeOptions {
    /// Start time in seconds.
    pub start: Option<f64>,
    /// Duration in seconds.
    pub duration: Option<f64>,
    /// Keep every Nth frame (1 = all).
    pub every: u32,
}

impl Default for DecodeOptions {
    fn default() -> Self {
        DecodeOptions { start: None, duration: None, every: 1 }
    }
}

/// One decoded frame, or a frame that could not be decoded (an unreadable image of a
/// sequence; the caller holds the previous value).
#[derive(Debug)]
pub enum Item {
    /// A frame; `index` counts every frame from the start (skipped ones included).
    Frame {
        /// Frame index from the start.
        index: u64,
        /// The picture.
        image: RgbImage,
    },
    /// A frame that failed.
    Failed {
        /// Frame index from the start.
        index: u64,
        /// Which file (image sequences) and why.
        reason: String,
    },
    /// The input ended normally after this many frames (skipped ones included).
    End {
        /// Frames in the decoded part.
        frames: u64,
    },
}

/// An iterator over the frames of an input; the reader thread stops when it is dropped.
pub struct Decoder {
    rx: Option<Receiver<Result<Item, VideoError>>>,
    thread: Option<JoinHandle<()>>,
}

impl Iterator for Decoder {
    type Item = Result<Item, VideoError>;
    fn next(&mut self) -> Option<Self::Item> {
        self.rx.as_ref()?.recv().ok()
    }
}

impl Drop for Decoder {
    fn drop(&mut self) {
        // Dropping the receiver makes the thread's next send fail; it then stops ffmpeg.
        self.rx.take();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Start decoding `input` (probed as `info`).
pub fn open(input: &Input, info: &VideoInfo, opts: DecodeOptions) -> Result<Decoder, VideoError> {
    if opts.every == 0 {
        return Err(VideoError::Options("--every must be at least 1".into()));
    }
    let (tx, rx) = sync_channel(QUEUE_FRAMES);
    let thread = match input {
        Input::Images(list) => {
            let rate = info.frame_rate;
            let first = opts.start.map_or(0, |s| (s * rate).round().max(0.0) as usize);
            let count = opts.duration.map_or(usize::MAX, |d| (d * rate).round().max(0.0) as usize);
            let list: Vec<PathBuf> = list.iter().skip(first).take(count).cloned().collect();
            let size = (info.width, info.height);
            std::thread::spawn(move || read_images(&list, size, opts.every, &tx))
        }
        Input::Clip(p) | Input::Pattern(p) => {
            let mut child = spawn_ffmpeg(input, p, info.frame_rate, opts)?;
            let stderr = read_log(&mut child, None);
            let (path, size) = (p.clone(), (info.width, info.height));
            std::thread::spawn(move || read_pipe(child, stderr, &path, size, opts.every, &tx))
        }
    };
    Ok(Decoder { rx: Some(rx), thread: Some(thread) })
}

/// Probe and start decoding `input` in one go: a clip or pattern is probed from ffmpeg's
/// own log ([`super::header`]), without a separate ffprobe run; `rate` is that of image
/// sequences (a pattern's, as [`probe::probe`] takes it). When ffmpeg stops before its
/// header is complete, [`probe::probe`] runs to say why (a missing file, no video stream
/// ...). Image lists are probed as [`probe::probe`] does.
pub fn open_probed(input: &Input, rate: f64, opts: DecodeOptions) -> Result<(VideoInfo, Decoder), VideoError> {
    let p = match input {
        Input::Images(_) => {
            let info = probe::probe(input, rate)?;
            let dec = open(input, &info, opts)?;
            return Ok((info, dec));
        }
        Input::Clip(p) | Input::Pattern(p) => p,
    };
    if opts.every == 0 {
        return Err(VideoError::Options("--every must be at least 1".into()));
    }
    if matches!(input, Input::Clip(_)) && !p.is_file() {
        return Err(VideoError::Unreadable { path: p.clone(), reason: "no such file".into() });
    }
    let mut child = spawn_ffmpeg(input, p, rate, opts)?;
    let (header_tx, header_rx) = std::sync::mpsc::channel();
    let stderr = read_log(&mut child, Some(header_tx));
    let pattern_rate = matches!(input, Input::Pattern(_)).then_some(rate);
    let Some(info) = header_rx.recv().ok().flatten().and_then(|h| h.info(pattern_rate)) else {
        let _ = child.kill();
        let _ = child.wait();
        let messages = stderr.and_then(|t| t.join().ok()).unwrap_or_default();
        // ffprobe names the problem as it always has; if it finds none, ffmpeg's words.
        probe::probe(input, rate)?;
        let reason =
            if messages.trim().is_empty() { "ffmpeg gave no stream header".into() } else { tail(&messages, 3) };
        return Err(VideoError::Unreadable { path: p.clone(), reason });
    };
    let (tx, rx) = sync_channel(QUEUE_FRAMES);
    let (path, size) = (p.clone(), (info.width, info.height));
    let thread = std::thread::spawn(move || read_pipe(child, stderr, &path, size, opts.every, &tx));
    Ok((info, Decoder { rx: Some(rx), thread: Some(thread) }))
}

/// A thread reading ffmpeg's log: the header goes to `header` (once complete, or `None` when
/// the log ends first), the lines at error level and above are returned joined.
fn read_log(
    child: &mut Child,
    header: Option<std::sync::mpsc::Sender<Option<HeaderParser>>>,
) -> Option<JoinHandle<String>> {
    let e = child.stderr.take()?;
    Some(std::thread::spawn(move || {
        let mut parser = header.map(|tx| (HeaderParser::default(), tx));
        let mut text = String::new();
        for line in BufReader::new(e).split(b'\n') {
            let Ok(line) = line else { break };
            let line = String::from_utf8_lossy(&line);
            if let Some(m) = message(line.trim_end_matches('\r')) {
                text.push_str(&m);
                text.push('\n');
            }
            if let Some((p, tx)) = parser.as_mut() {
                if p.line(&line) {
                    let _ = tx.send(Some(p.clone()));
                    parser = None;
                }
            }
        }
        if let Some((_, tx)) = parser {
            let _ = tx.send(None);
        }
        text
    }))
}

fn spawn_ffmpeg(input: &Input, path: &Path, rate: f64, opts: DecodeOptions) -> Result<Child, VideoError> {
    let mut cmd = Command::new(FFMPEG);
    // One decoding thread: frame threads cost CPU (170 against 186 ms for 60 frames 640x480)
    // and the decoder already has a core of its own beside the estimating thread.
    // The log at info level with level tags: the header lines give size, rate and duration
    // (`super::header`), the error lines the messages.
    cmd.args(["-hide_banner", "-nostdin", "-nostats", "-loglevel", "level+info", "-threads", "1"]);
    if let Some(s) = opts.start {
        cmd.args(["-ss", &format!("{s}")]);
    }
    if matches!(input, Input::Pattern(_)) {
        cmd.args(["-f", "image2", "-framerate", &format!("{rate}")]);
    }
    cmd.arg("-i").arg(path);
    if let Some(d) = opts.duration {
        cmd.args(["-t", &format!("{d}")]);
    }
    cmd.args(["-an", "-sn", "-vsync", "passthrough", "-f", "rawvideo", "-pix_fmt", "rgb24", "pipe:1"])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    cmd.spawn().map_err(|e| VideoError::ToolMissing { tool: FFMPEG, path: path.to_path_buf(), reason: e.to_string() })
}

/// Read up to `buf.len()` bytes; the count read (short only at the end of the data).
fn read_full(r: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut got = 0;
    while let Some(rest) = buf.get_mut(got..).filter(|r| !r.is_empty()) {
        match r.read(rest) {
            Ok(0) => break,
            Ok(n) => got += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(got)
}

fn read_pipe(
    mut child: Child,
    stderr: Option<JoinHandle<String>>,
    path: &Path,
    (w, h): (u32, u32),
    every: u32,
    tx: &SyncSender<Result<Item, VideoError>>,
) {
    let frame_bytes = w as usize * h as usize * 3;
    let mut index = 0u64;
    let mut failure = None;
    if let Some(mut out) = child.stdout.take() {
        loop {
            let mut buf = vec![0u8; frame_bytes];
            let got = match read_full(&mut out, &mut buf) {
                Ok(n) => n,
                Err(e) => {
                    failure = Some(VideoError::Unreadable { path: path.to_path_buf(), reason: e.to_string() });
                    break;
                }
            };
            if got == 0 {
                break;
            }
            if got < frame_bytes {
                failure =
                    Some(VideoError::Truncated { path: path.to_path_buf(), frame: index, got, expected: frame_bytes });
                break;
            }
            if index.is_multiple_of(u64::from(every)) {
                let Some(image) = RgbImage::from_raw(w, h, buf) else { break };
                if tx.send(Ok(Item::Frame { index, image })).is_err() {
                    // The consumer stopped: stop ffmpeg.
                    let _ = child.kill();
                    let _ = child.wait();
                    return;
                }
            }
            index += 1;
        }
    }
    let status = child.wait();
    let messages = stderr.and_then(|t| t.join().ok()).unwrap_or_default();
    let failure = match (failure, status) {
        (Some(f), _) => Some(f),
        (None, Ok(s)) if s.success() => None,
        (None, s) => Some(VideoError::DecodeFailed {
            path: path.to_path_buf(),
            frames: index,
            status: s.map_or_else(|e| e.to_string(), |s| s.to_string()),
            stderr: tail(&messages, 3),
        }),
    };
    if let Some(f) = failure {
        let _ = tx.send(Err(f));
    } else if index == 0 {
        let reason = if messages.trim().is_empty() { "no frame decoded".to_string() } else { tail(&messages, 3) };
        let _ = tx.send(Err(VideoError::Unreadable { path: path.to_path_buf(), reason }));
    } else {
        let _ = tx.send(Ok(Item::End { frames: index }));
    }
}

fn read_images(list: &[PathBuf], (w, h): (u32, u32), every: u32, tx: &SyncSender<Result<Item, VideoError>>) {
    for (i, p) in list.iter().enumerate().step_by(every as usize) {
        let index = i as u64;
        let item = match crate::io::read_file(p)
            .map_err(|e| e.to_string())
            .and_then(|b| image::load_from_memory(&b).map(|i| i.to_rgb8()).map_err(|e| format!("{}: {e}", p.display())))
        {
            Ok(image) if image.dimensions() != (w, h) => {
                let (got_w, got_h) = image.dimensions();
                let _ = tx.send(Err(VideoError::SizeChange { path: p.clone(), frame: index, got_w, got_h, w, h }));
                return;
            }
            Ok(image) => Item::Frame { index, image },
            Err(reason) => Item::Failed { index, reason },
        };
        if tx.send(Ok(item)).is_err() {
            return;
        }
    }
    let _ = tx.send(Ok(Item::End { frames: list.len() as u64 }));
}
