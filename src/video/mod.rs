//! Video in, FAP stream out (issue 20): a clip or an image sequence becomes a smooth
//! [`FapSequence`](crate::fap::FapSequence) at the clip's frame rate.
//!
//! ```text
//! clip --probe (ffmpeg's own log: header)--> size, rate, frame count
//!      --decode (ffmpeg rawvideo rgb24 on a pipe, reader thread, bounded queue)--> frames
//!      --track (detector on the first frame / on low confidence / every so often;
//!               else the face box from the previous frame's landmarks)--> feature points
//!      --register onto the neutral frame + FAPs (the photo path's estimate::sequence::frame_faps)
//!      --smooth (One Euro filter per FAP)--> FapSequence
//! ```
//!
//! Decoding runs on its own thread while the caller's thread estimates (the second core);
//! the queue between them holds at most [`decode::QUEUE_FRAMES`] frames, so memory stays
//! bounded by a few frames whatever the clip length. [`eval`] is the closed loop of
//! `fba eval-video`: render known FAP trajectories, encode them with ffmpeg, estimate back.

pub mod decode;
pub mod eval;
pub mod eyes;
pub mod header;
pub mod probe;
pub mod run;
pub mod smooth;
pub mod track;

use std::path::PathBuf;

/// The decoding tool.
pub const FFMPEG: &str = "ffmpeg";
/// The probing tool.
pub const FFPROBE: &str = "ffprobe";

/// What can go wrong with a video input.
#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    /// ffmpeg or ffprobe is not installed.
    #[error("{tool} is not installed or cannot be started (needed to read {path}): {reason}")]
    ToolMissing {
        /// The tool.
        tool: &'static str,
        /// The input that needed it.
        path: PathBuf,
        /// The OS message.
        reason: String,
    },
    /// The input cannot be read as a video (missing, not a video, truncated header ...).
    #[error("{path}: cannot read as video: {reason}")]
    Unreadable {
        /// The input.
        path: PathBuf,
        /// ffprobe's or ffmpeg's message.
        reason: String,
    },
    /// The input has no video stream.
    #[error("{path}: no video stream")]
    NoVideo {
        /// The input.
        path: PathBuf,
    },
    /// The data ended in the middle of a frame.
    #[error("{path}: truncated: frame {frame} has {got} of {expected} bytes")]
    Truncated {
        /// The input.
        path: PathBuf,
        /// The frame (0-based, in decoding order).
        frame: u64,
        /// Bytes received.
        got: usize,
        /// Bytes of a full frame.
        expected: usize,
    },
    /// A frame's size differs from the first frame's.
    #[error("{path}: frame {frame} is {got_w}x{got_h}, the sequence is {w}x{h}")]
    SizeChange {
        /// The input (for an image sequence, the image).
        path: PathBuf,
        /// The frame (0-based).
        frame: u64,
        /// Width found.
        got_w: u32,
        /// Height found.
        got_h: u32,
        /// The sequence's width.
        w: u32,
        /// The sequence's height.
        h: u32,
    },
    /// ffmpeg failed while decoding.
    #[error("{path}: ffmpeg failed after {frames} frames ({status}): {stderr}")]
    DecodeFailed {
        /// The input.
        path: PathBuf,
        /// Frames delivered before the failure.
        frames: u64,
        /// Exit status.
        status: String,
        /// The end of ffmpeg's messages.
        stderr: String,
    },
    /// The options cannot be applied to this input.
    #[error("{0}")]
    Options(String),
    /// The neutral frame or photo could not be located.
    #[error("neutral face ({source_name}): {reason}")]
    Neutral {
        /// Where the neutral face came from (frame K of the clip, or the photo).
        source_name: String,
        /// Why.
        reason: String,
    },
    /// No frame produced FAPs.
    #[error("{path}: no frame produced FAPs ({frames} frames read)")]
    NoFaps {
        /// The input.
        path: PathBuf,
        /// Frames read.
        frames: u64,
    },
    /// Estimation failed as a whole (models).
    #[error(transparent)]
    Estimate(#[from] crate::estimate::EstimateError),
    /// Reading or writing a file.
    #[error(transparent)]
    Io(#[from] crate::io::IoError),
}

/// The last lines of a tool's messages, on one line.
pub(crate) fn tail(text: &str, lines: usize) -> String {
    let v: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    v.get(v.len().saturating_sub(lines)..).unwrap_or_default().join(" | ")
}
