//! Where rendered frames go: one PNG, a folder of PNGs, an animated GIF, or an MP4 made by
//! the `ffmpeg` command-line tool. Every sink writes to a temporary file or folder beside
//! the destination and renames it into place only in [`FrameSink::finish`]; dropped
//! unfinished (an error, Ctrl-C unwinding), it removes its temporary output.

use std::fs;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

use image::RgbImage;
use rayon::prelude::*;

use crate::io::{AtomicFile, IoError};

/// GIF frame delays are whole hundredths of a second (GIF89a, Graphic Control Extension).
pub const GIF_TICKS_PER_SECOND: f64 = 100.0;
/// Highest GIF frame rate: every delay must be at least 2 ticks, since common viewers
/// replace delays of 0 or 1 tick by 10 ticks.
pub const GIF_MAX_FPS: f64 = 50.0;
/// Highest frame rate accepted by any sink.
pub const MAX_FPS: f64 = 1000.0;
/// NeuQuant speed for GIF palettes (1 = best, 30 = fastest; the `gif` crate's scale).
pub const GIF_QUANT_SPEED: i32 = 10;
/// The external tool for MP4.
pub const FFMPEG: &str = "ffmpeg";

/// Why frames could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    /// File system failure.
    #[error(transparent)]
    Io(#[from] IoError),
    /// PNG encoding failed.
    #[error("{path}: cannot encode PNG: {source}")]
    Png {
        /// File concerned.
        path: PathBuf,
        /// Encoder error.
        #[source]
        source: image::ImageError,
    },
    /// GIF encoding failed.
    #[error("{path}: cannot encode GIF: {source}")]
    Gif {
        /// File concerned.
        path: PathBuf,
        /// Encoder error.
        #[source]
        source: gif::EncodingError,
    },
    /// A frame rate that is not a positive finite number up to [`MAX_FPS`].
    #[error("frame rate {0} is not in (0, {MAX_FPS}] frames per second")]
    BadFps(f64),
    /// A GIF cannot show this rate faithfully.
    #[error("GIF frame delays are whole 1/100 s and viewers slow down delays under 2/100 s: {fps} fps is above {GIF_MAX_FPS}; use --fps {GIF_MAX_FPS} or less, or another format")]
    GifRate {
        /// Requested rate.
        fps: f64,
    },
    /// GIF sides are 16-bit.
    #[error("{width}x{height} is too large for GIF (65535 per side at most)")]
    GifSize {
        /// Width.
        width: u32,
        /// Height.
        height: u32,
    },
    /// A frame whose size differs from the first one.
    #[error("frame {index} is {got:?}, expected {expected:?}")]
    FrameSize {
        /// Frame index.
        index: usize,
        /// First frame's size.
        expected: (u32, u32),
        /// This frame's size.
        got: (u32, u32),
    },
    /// The output name says no format we write.
    #[error("{0}: unknown output format: use .png, .gif, .mp4 or a folder name ending in /")]
    UnknownFormat(PathBuf),
    /// The destination folder exists and is not a folder.
    #[error("{0}: exists and is not a folder")]
    NotAFolder(PathBuf),
    /// A required command-line tool is not installed.
    #[error("{tool} not found on PATH: {purpose} needs it (install it, e.g. `apt-get install {tool}`)")]
    ToolMissing {
        /// Tool name.
        tool: &'static str,
        /// What needed it.
        purpose: &'static str,
    },
    /// The tool ran and failed.
    #[error("{tool} failed ({status}): {stderr}")]
    ToolFailed {
        /// Tool name.
        tool: &'static str,
        /// Exit status text.
        status: String,
        /// The end of its error output.
        stderr: String,
    },
    /// No frame was given to a sink that needs at least one.
    #[error("{0}: no frames to write")]
    NoFrames(PathBuf),
}

/// The output formats, chosen from the destination name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum OutputKind {
    /// One PNG picture.
    Png(PathBuf),
    /// A folder of `frame_00000.png` ...
    PngFolder(PathBuf),
    /// Animated GIF, looping.
    Gif(PathBuf),
    /// H.264 (or ffmpeg's default) MP4 through ffmpeg.
    Mp4(PathBuf),
}

impl OutputKind {
    /// `.png`, `.gif`, `.mp4` by extension (any case); a name ending in `/` or an existing
    /// folder is a PNG folder.
    pub fn from_path(path: &Path) -> Result<OutputKind, OutputError> {
        let text = path.to_string_lossy();
        if text.ends_with('/') || text.ends_with(std::path::MAIN_SEPARATOR) || path.is_dir() {
            return Ok(OutputKind::PngFolder(path.to_path_buf()));
        }
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("png") => Ok(OutputKind::Png(path.to_path_buf())),
            Some("gif") => Ok(OutputKind::Gif(path.to_path_buf())),
            Some("mp4") => Ok(OutputKind::Mp4(path.to_path_buf())),
            _ => Err(OutputError::UnknownFormat(path.to_path_buf())),
        }
    }

    /// Destination path.
    pub fn path(&self) -> &Path {
        match self {
            OutputKind::Png(p) | OutputKind::PngFolder(p) | OutputKind::Gif(p) | OutputKind::Mp4(p) => p,
        }
    }
}

/// A destination for a sequence of equally sized frames.
pub trait FrameSink {
    /// Add the next frame.
    fn push(&mut self, frame: &RgbImage) -> Result<(), OutputError>;
    /// Complete the output and move it into place.
    fn finish(self: Box<Self>) -> Result<(), OutputError>;
}

/// Open a sink for `kind` at `fps` frames per second. A single-PNG sink keeps frame
/// `png_frame` (0-based) and ignores the others.
pub fn open_sink(kind: &OutputKind, fps: f64, png_frame: usize) -> Result<Box<dyn FrameSink>, OutputError> {
    check_fps(fps)?;
    Ok(match kind {
        OutputKind::Png(p) => Box::new(PngSink { path: p.clone(), wanted: png_frame, index: 0, kept: None }),
        OutputKind::PngFolder(p) => Box::new(PngFolderSink::create(p)?),
        OutputKind::Gif(p) => Box::new(GifSink::create(p, fps)?),
        OutputKind::Mp4(p) => Box::new(Mp4Sink::new(p, fps)?),
    })
}

fn check_fps(fps: f64) -> Result<(), OutputError> {
    if fps.is_finite() && fps > 0.0 && fps <= MAX_FPS {
        Ok(())
    } else {
        Err(OutputError::BadFps(fps))
    }
}

/// Write one picture as PNG, atomically.
pub fn write_png(path: &Path, img: &RgbImage) -> Result<(), OutputError> {
    crate::io::write_atomic_with(path, |w| encode_png(path, img, w))
}

fn encode_png(path: &Path, img: &RgbImage, w: &mut dyn Write) -> Result<(), OutputError> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use image::ImageEncoder;
    let encoder = PngEncoder::new_with_quality(w, CompressionType::Fast, FilterType::Adaptive);
    encoder
        .write_image(img.as_raw(), img.width(), img.height(), image::ExtendedColorType::Rgb8)
        .map_err(|source| OutputError::Png { path: path.to_path_buf(), source })
}

fn check_frame(index: usize, expected: &mut Option<(u32, u32)>, frame: &RgbImage) -> Result<(), OutputError> {
    match *expected {
        None => {
            *expected = Some(frame.dimensions());
            Ok(())
        }
        Some(e) if e == frame.dimensions() => Ok(()),
        Some(e) => Err(OutputError::FrameSize { index, expected: e, got: frame.dimensions() }),
    }
}

struct PngSink {
    path: PathBuf,
    wanted: usize,
    index: usize,
    kept: Option<RgbImage>,
}

impl FrameSink for PngSink {
    fn push(&mut self, frame: &RgbImage) -> Result<(), OutputError> {
        if self.index == self.wanted {
            self.kept = Some(frame.clone());
        }
        self.index += 1;
        Ok(())
    }

    fn finish(self: Box<Self>) -> Result<(), OutputError> {
        match &self.kept {
            Some(img) => write_png(&self.path, img),
            None => Err(OutputError::NoFrames(self.path.clone())),
        }
    }
}

/// A folder filled under a temporary name (`crate::io::temp_folder`) and renamed into place
/// at the end.
struct TempFolder {
    dest: PathBuf,
    temp: crate::io::TempFolder,
}

impl TempFolder {
    fn create(dest: &Path) -> Result<TempFolder, OutputError> {
        let clean: PathBuf = dest.components().collect();
        if clean.exists() && !clean.is_dir() {
            return Err(OutputError::NotAFolder(clean));
        }
        let temp = crate::io::temp_folder(&clean)?;
        Ok(TempFolder { dest: clean, temp })
    }

    /// The temporary folder being filled.
    fn path(&self) -> &Path {
        self.temp.dir.path()
    }

    /// Replace the destination: an existing folder is moved aside first and removed after.
    fn commit(self) -> Result<(), OutputError> {
        let temp = self.temp.dir.keep();
        let old = temp.with_extension("old");
        let had_old = self.dest.is_dir();
        let undo = |e: std::io::Error, action| {
            let _ = fs::remove_dir_all(&temp);
            IoError::new(&self.dest, action, e)
        };
        if had_old {
            fs::rename(&self.dest, &old).map_err(|e| undo(e, "cannot move aside"))?;
        }
        if let Err(e) = fs::rename(&temp, &self.dest) {
            if had_old {
                let _ = fs::rename(&old, &self.dest);
            }
            return Err(undo(e, "cannot replace").into());
        }
        if had_old {
            let _ = fs::remove_dir_all(&old);
        }
        Ok(())
    }
}

struct PngFolderSink {
    folder: TempFolder,
    index: usize,
    size: Option<(u32, u32)>,
}

impl PngFolderSink {
    fn create(dest: &Path) -> Result<PngFolderSink, OutputError> {
        Ok(PngFolderSink { folder: TempFolder::create(dest)?, index: 0, size: None })
    }
}

/// Name of frame `i` in a PNG folder.
pub fn frame_file_name(i: usize) -> String {
    format!("frame_{i:05}.png")
}

impl FrameSink for PngFolderSink {
    fn push(&mut self, frame: &RgbImage) -> Result<(), OutputError> {
        check_frame(self.index, &mut self.size, frame)?;
        let path = self.folder.path().join(frame_file_name(self.index));
        let file = fs::File::create(&path).map_err(|e| IoError::new(&path, "cannot create", e))?;
        let mut w = std::io::BufWriter::new(file);
        encode_png(&path, frame, &mut w)?;
        w.flush().map_err(|e| IoError::new(&path, "cannot write", e))?;
        self.index += 1;
        Ok(())
    }

    fn finish(self: Box<Self>) -> Result<(), OutputError> {
        if self.index == 0 {
            return Err(OutputError::NoFrames(self.folder.dest.clone()));
        }
        self.folder.commit()
    }
}

/// GIF delays for a frame rate: frame i is shown from round(100 i / fps) to
/// round(100 (i + 1) / fps) ticks, so the delays add up to the exact running time (to the
/// nearest tick) even when 100 / fps is not whole (30 fps gives 3, 3, 4, 3, 3, 4 ...).
#[derive(Clone, Debug)]
pub struct GifClock {
    fps: f64,
    index: u64,
}

impl GifClock {
    /// A clock at `fps` (checked by the caller).
    pub fn new(fps: f64) -> GifClock {
        GifClock { fps, index: 0 }
    }

    fn ticks_at(&self, i: u64) -> u64 {
        (i as f64 * GIF_TICKS_PER_SECOND / self.fps).round() as u64
    }

    /// Delay of the next frame in hundredths of a second.
    pub fn next_delay(&mut self) -> u16 {
        let d = self.ticks_at(self.index + 1).saturating_sub(self.ticks_at(self.index));
        self.index += 1;
        u16::try_from(d).unwrap_or(u16::MAX)
    }
}

/// Frames are quantised in parallel batches of this many.
const GIF_BATCH: usize = 8;

struct GifSink {
    path: PathBuf,
    encoder: Option<gif::Encoder<AtomicFile>>,
    clock: GifClock,
    pending: Vec<RgbImage>,
    size: Option<(u32, u32)>,
    index: usize,
}

impl GifSink {
    fn create(path: &Path, fps: f64) -> Result<GifSink, OutputError> {
        if fps > GIF_MAX_FPS {
            return Err(OutputError::GifRate { fps });
        }
        Ok(GifSink {
            path: path.to_path_buf(),
            encoder: None,
            clock: GifClock::new(fps),
            pending: Vec::new(),
            size: None,
            index: 0,
        })
    }

    fn gif_error(&self, source: gif::EncodingError) -> OutputError {
        OutputError::Gif { path: self.path.clone(), source }
    }

    fn flush_batch(&mut self) -> Result<(), OutputError> {
        if self.pending.is_empty() {
            return Ok(());
        }
        let frames: Vec<gif::Frame<'static>> = self
            .pending
            .par_iter()
            .map(|img| {
                gif::Frame::from_rgb_speed(img.width() as u16, img.height() as u16, img.as_raw(), GIF_QUANT_SPEED)
            })
            .collect();
        self.pending.clear();
        if self.encoder.is_none() {
            let Some((w, h)) = self.size else { return Ok(()) };
            let file = AtomicFile::create(&self.path)?;
            let mut enc = gif::Encoder::new(file, w as u16, h as u16, &[]).map_err(|e| self.gif_error(e))?;
            enc.set_repeat(gif::Repeat::Infinite).map_err(|e| self.gif_error(e))?;
            self.encoder = Some(enc);
        }
        for mut frame in frames {
            frame.delay = self.clock.next_delay();
            let result = match self.encoder.as_mut() {
                Some(enc) => enc.write_frame(&frame),
                None => Ok(()),
            };
            result.map_err(|e| self.gif_error(e))?;
        }
        Ok(())
    }
}

impl FrameSink for GifSink {
    fn push(&mut self, frame: &RgbImage) -> Result<(), OutputError> {
        check_frame(self.index, &mut self.size, frame)?;
        if frame.width() > u32::from(u16::MAX) || frame.height() > u32::from(u16::MAX) {
            return Err(OutputError::GifSize { width: frame.width(), height: frame.height() });
        }
        self.pending.push(frame.clone());
        self.index += 1;
        if self.pending.len() >= GIF_BATCH {
            self.flush_batch()?;
        }
        Ok(())
    }

    fn finish(mut self: Box<Self>) -> Result<(), OutputError> {
        self.flush_batch()?;
        let Some(enc) = self.encoder.take() else { return Err(OutputError::NoFrames(self.path.clone())) };
        let file = enc.into_inner().map_err(|e| self.gif_error(e))?;
        file.commit()?;
        Ok(())
    }
}

/// Whether a command can be started (it exists on PATH and runs `-version`).
pub fn tool_available(tool: &str) -> bool {
    Command::new(tool).arg("-version").stdout(Stdio::null()).stderr(Stdio::null()).status().is_ok_and(|s| s.success())
}

/// Pipes raw RGB frames into `ffmpeg`, which writes the MP4 to a temporary file.
struct Mp4Sink {
    dest: PathBuf,
    /// The locked temporary file (`crate::io::temp_file`) ffmpeg writes by its path.
    temp: Option<tempfile::NamedTempFile>,
    fps: f64,
    child: Option<Child>,
    stdin: Option<ChildStdin>,
    stderr: Option<std::thread::JoinHandle<String>>,
    size: Option<(u32, u32)>,
    index: usize,
}

impl Mp4Sink {
    fn new(dest: &Path, fps: f64) -> Result<Mp4Sink, OutputError> {
        if !tool_available(FFMPEG) {
            return Err(OutputError::ToolMissing { tool: FFMPEG, purpose: "MP4 output" });
        }
        let temp = crate::io::temp_file(dest)?;
        Ok(Mp4Sink {
            dest: dest.to_path_buf(),
            temp: Some(temp),
            fps,
            child: None,
            stdin: None,
            stderr: None,
            size: None,
            index: 0,
        })
    }

    fn spawn(&mut self, width: u32, height: u32) -> Result<(), OutputError> {
        let temp = self.temp.as_ref().map(|t| t.path().to_path_buf()).unwrap_or_default();
        let mut child = Command::new(FFMPEG)
            .args(["-hide_banner", "-loglevel", "error", "-nostdin", "-y"])
            .args(["-f", "rawvideo", "-pix_fmt", "rgb24", "-s", &format!("{width}x{height}")])
            .args(["-framerate", &format!("{}", self.fps), "-i", "pipe:0"])
            // yuv420p (what players expect) needs even sides.
            .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-pix_fmt", "yuv420p", "-movflags", "+faststart"])
            .args(["-f", "mp4"])
            .arg(&temp)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| match e.kind() {
                std::io::ErrorKind::NotFound => OutputError::ToolMissing { tool: FFMPEG, purpose: "MP4 output" },
                _ => IoError::new(Path::new(FFMPEG), "cannot start", e).into(),
            })?;
        self.stdin = child.stdin.take();
        if let Some(mut err) = child.stderr.take() {
            self.stderr = Some(std::thread::spawn(move || {
                let mut text = String::new();
                let _ = err.read_to_string(&mut text);
                text
            }));
        }
        self.child = Some(child);
        Ok(())
    }

    /// Wait for ffmpeg and turn a failure into an error carrying the end of its messages.
    fn wait(&mut self) -> Result<(), OutputError> {
        self.stdin.take();
        let status = match self.child.take() {
            Some(mut c) => c.wait().map_err(|e| IoError::new(Path::new(FFMPEG), "cannot wait for", e))?,
            None => return Ok(()),
        };
        let stderr = self.stderr.take().and_then(|h| h.join().ok()).unwrap_or_default();
        if status.success() {
            Ok(())
        } else {
            let tail: String =
                stderr.lines().rev().take(5).collect::<Vec<_>>().into_iter().rev().collect::<Vec<_>>().join(" | ");
            Err(OutputError::ToolFailed { tool: FFMPEG, status: status.to_string(), stderr: tail })
        }
    }
}

impl FrameSink for Mp4Sink {
    fn push(&mut self, frame: &RgbImage) -> Result<(), OutputError> {
        check_frame(self.index, &mut self.size, frame)?;
        if self.child.is_none() {
            self.spawn(frame.width(), frame.height())?;
        }
        let written = match self.stdin.as_mut() {
            Some(pipe) => pipe.write_all(frame.as_raw()),
            None => Ok(()),
        };
        if let Err(e) = written {
            // ffmpeg quit early: its own message says why.
            self.wait()?;
            return Err(IoError::new(Path::new(FFMPEG), "cannot send frames to", e).into());
        }
        self.index += 1;
        Ok(())
    }

    fn finish(mut self: Box<Self>) -> Result<(), OutputError> {
        if self.index == 0 {
            return Err(OutputError::NoFrames(self.dest.clone()));
        }
        self.wait()?;
        if let Some(temp) = self.temp.take() {
            temp.persist(&self.dest).map_err(|e| IoError::new(&self.dest, "cannot replace", e.error))?;
        }
        Ok(())
    }
}

impl Drop for Mp4Sink {
    fn drop(&mut self) {
        self.stdin.take();
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
        // An unfinished temporary file is removed when `temp` drops.
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gif_delays_accumulate_exactly() {
        let mut c = GifClock::new(25.0);
        assert!((0..100).all(|_| c.next_delay() == 4));
        let mut c = GifClock::new(30.0);
        let d: Vec<u16> = (0..30).map(|_| c.next_delay()).collect();
        assert_eq!(d.iter().map(|&x| u32::from(x)).sum::<u32>(), 100);
        assert!(d.iter().all(|&x| x == 3 || x == 4));
        let mut c = GifClock::new(29.97);
        let total: u64 = (0..2997).map(|_| u64::from(c.next_delay())).sum();
        assert_eq!(total, 10000);
        let mut c = GifClock::new(7.0);
        let total: u64 = (0..7).map(|_| u64::from(c.next_delay())).sum();
        assert_eq!(total, 100);
    }

    #[test]
    fn kinds_follow_the_name() {
        assert_eq!(OutputKind::from_path(Path::new("a.GIF")).unwrap(), OutputKind::Gif("a.GIF".into()));
        assert_eq!(OutputKind::from_path(Path::new("x/frames/")).unwrap(), OutputKind::PngFolder("x/frames/".into()));
        assert!(matches!(OutputKind::from_path(Path::new("a.avi")), Err(OutputError::UnknownFormat(_))));
        assert!(matches!(open_sink(&OutputKind::Gif("a.gif".into()), 60.0, 0), Err(OutputError::GifRate { .. })));
        assert!(matches!(open_sink(&OutputKind::Gif("a.gif".into()), f64::NAN, 0), Err(OutputError::BadFps(_))));
    }

    #[test]
    fn folder_output_is_atomic_and_replaces() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("frames");
        let img = RgbImage::new(4, 3);
        for count in [3usize, 2] {
            let mut sink = open_sink(&OutputKind::PngFolder(dest.clone()), 10.0, 0).unwrap();
            for _ in 0..count {
                sink.push(&img).unwrap();
            }
            assert!(!dest.exists() || fs::read_dir(&dest).unwrap().count() == 3, "visible before finish");
            sink.finish().unwrap();
            assert_eq!(fs::read_dir(&dest).unwrap().count(), count);
        }
        // An abandoned sink leaves nothing behind.
        let mut sink = open_sink(&OutputKind::PngFolder(dir.path().join("other")), 10.0, 0).unwrap();
        sink.push(&img).unwrap();
        drop(sink);
        let names: Vec<_> = fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, vec![std::ffi::OsString::from("frames")]);
        // Size changes are refused.
        let mut sink = open_sink(&OutputKind::PngFolder(dest.clone()), 10.0, 0).unwrap();
        sink.push(&img).unwrap();
        assert!(matches!(sink.push(&RgbImage::new(5, 3)), Err(OutputError::FrameSize { index: 1, .. })));
    }
}
