//! The closed loop of `fba eval-video`: render an avatar along known FAP trajectories (jaw,
//! lip corners, blinks, brows, head roll and yaw), encode the frames with ffmpeg (H.264,
//! yuv420p), run the video path on the clip, and compare each driven FAP's estimate with
//! its truth: correlation, gain (least-squares slope) and drift (the residual's mean over
//! the last 50 frames minus the first 50).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use image::RgbImage;

use super::probe::Input;
use super::run::{run, VideoOptions, VideoReport};
use super::{tail, VideoError, FFMPEG};
use crate::estimate::Estimator;
use crate::face::Avatar;
use crate::fap::{FapFrame, FapSequence};
use crate::render::play::{render_frame, PlayOptions};

/// The FAPs the built-in trajectories drive.
pub const DRIVEN: [u8; 15] = [3, 19, 20, 21, 22, 31, 32, 33, 34, 35, 36, 49, 50, 53, 54];

/// Frames the drift is measured over at each end.
pub const DRIFT_WINDOW: usize = 50;

/// The built-in trajectory of FAP `n` at frame `k` (25 fps periods; frame 0 is neutral).
pub fn trajectory(n: u8, k: usize) -> Option<i32> {
    let t = k as f64;
    let raised = |period: f64, amp: f64| amp * (1.0 - (2.0 * std::f64::consts::PI * t / period).cos()) / 2.0;
    let swing = |period: f64, amp: f64| amp * (2.0 * std::f64::consts::PI * t / period).sin();
    // A blink: closed for 3 frames with a frame half-way on each side, every 60 frames.
    let blink = |amp: f64| match k % 60 {
        30 | 34 => amp / 2.0,
        31..=33 => amp,
        _ => 0.0,
    };
    let v = match n {
        3 => raised(50.0, 400.0),
        19 | 20 => blink(700.0),
        21 | 22 => blink(300.0),
        31..=36 => raised(90.0, 200.0),
        49 => swing(130.0, 8000.0),
        50 => swing(110.0, 8000.0),
        53 | 54 => raised(70.0, 200.0),
        _ => return None,
    };
    Some(v.round() as i32)
}

/// The frame sent at `k`.
pub fn truth_frame(k: usize) -> FapFrame {
    let mut f = FapFrame::new(k as u32);
    for n in DRIVEN {
        if let Some(v) = trajectory(n, k) {
            f.set(n, v);
        }
    }
    f
}

/// Encode pictures as H.264 yuv420p at `fps` into `dest` (sides must be even).
pub fn encode_clip<I>(frames: I, dest: &Path, fps: f64) -> Result<(), VideoError>
where
    I: IntoIterator<Item = Result<RgbImage, VideoError>>,
{
    let mut frames = frames.into_iter().peekable();
    let (w, h) = match frames.peek() {
        Some(Ok(f)) => f.dimensions(),
        Some(Err(_)) => (0, 0),
        None => return Err(VideoError::Options("no frames to encode".into())),
    };
    let mut child = Command::new(FFMPEG)
        .args(["-hide_banner", "-nostdin", "-v", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24"])
        .args(["-s", &format!("{w}x{h}"), "-framerate", &format!("{fps}"), "-i", "pipe:0"])
        .args(["-c:v", "libx264", "-preset", "veryfast", "-crf", "18", "-pix_fmt", "yuv420p"])
        .arg(dest)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| VideoError::ToolMissing { tool: FFMPEG, path: dest.to_path_buf(), reason: e.to_string() })?;
    let mut result = Ok(());
    if let Some(mut pipe) = child.stdin.take() {
        for f in frames {
            match f {
                Ok(img) => {
                    if let Err(e) = pipe.write_all(img.as_raw()) {
                        result =
                            Err(VideoError::Io(crate::io::IoError::new(Path::new(FFMPEG), "cannot send frames to", e)));
                        break;
                    }
                }
                Err(e) => {
                    result = Err(e);
                    break;
                }
            }
        }
    }
    let out = child
        .wait_with_output()
        .map_err(|e| VideoError::Io(crate::io::IoError::new(Path::new(FFMPEG), "cannot wait for", e)))?;
    result?;
    if !out.status.success() {
        return Err(VideoError::DecodeFailed {
            path: dest.to_path_buf(),
            frames: 0,
            status: out.status.to_string(),
            stderr: tail(&String::from_utf8_lossy(&out.stderr), 3),
        });
    }
    Ok(())
}

/// Options of [`evaluate`].
#[derive(Clone, Debug)]
pub struct EvalOptions {
    /// Frames rendered.
    pub frames: usize,
    /// Picture size.
    pub width: u32,
    /// Picture size.
    pub height: u32,
    /// Frame rate.
    pub fps: f64,
    /// Rendering (the size is overridden).
    pub play: PlayOptions,
    /// The video path.
    pub video: VideoOptions,
    /// Where the clip is written (kept); `None` = a temporary file, removed.
    pub clip: Option<PathBuf>,
}

impl Default for EvalOptions {
    fn default() -> Self {
        let mut video = VideoOptions::default();
        // The sample avatar moves the same lip vertices for inner and outer lip FAPs.
        video.sequence.faps.lips = crate::estimate::faps::LipContours::Outer;
        EvalOptions { frames: 500, width: 640, height: 480, fps: 25.0, play: PlayOptions::default(), video, clip: None }
    }
}

/// One driven FAP.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FapRow {
    /// FAP number.
    pub fap: u8,
    /// Its name.
    pub name: String,
    /// Largest |truth|.
    pub peak: i32,
    /// Pearson correlation of estimate and truth.
    pub correlation: f64,
    /// Least-squares slope of estimate on truth.
    pub gain: f64,
    /// Residual mean over the last [`DRIFT_WINDOW`] frames minus the first, FAP units.
    pub drift: f64,
    /// Drift as a fraction of the peak.
    pub drift_fraction: f64,
}

/// The result of [`evaluate`].
#[derive(Clone, Debug, serde::Serialize)]
pub struct EvalReport {
    /// The driven FAPs.
    pub rows: Vec<FapRow>,
    /// The video path's own report (timing, tracking).
    pub video: VideoReport,
}

impl EvalReport {
    /// A text table.
    pub fn text(&self) -> String {
        let mut s = String::from("FAP name                       peak   corr   gain   drift\n");
        for r in &self.rows {
            s.push_str(&format!(
                "{:>3} {:<26} {:>6} {:>6.3} {:>6.2} {:>7.1}\n",
                r.fap, r.name, r.peak, r.correlation, r.gain, r.drift
            ));
        }
        let v = &self.video;
        s.push_str(&format!(
            "{} frames, {} tracked, {} detected, {} failed, iris model on {} ({} eyes), {:.1} ms per frame (decode + estimate)\n",
            v.frames_estimated, v.tracked, v.detected, v.failed, v.iris_runs, v.iris_eye_runs, v.ms_per_frame
        ));
        s
    }
}

/// Correlation, gain and drift of `est` against `truth` (same length).
pub fn compare(truth: &[f64], est: &[f64]) -> (f64, f64, f64) {
    let n = truth.len().min(est.len()) as f64;
    if n < 2.0 {
        return (0.0, 0.0, 0.0);
    }
    let (mt, me) = (truth.iter().sum::<f64>() / n, est.iter().sum::<f64>() / n);
    let (mut stt, mut see, mut ste) = (0.0, 0.0, 0.0);
    for (t, e) in truth.iter().zip(est) {
        stt += (t - mt) * (t - mt);
        see += (e - me) * (e - me);
        ste += (t - mt) * (e - me);
    }
    let corr = if stt > 0.0 && see > 0.0 { ste / (stt * see).sqrt() } else { 0.0 };
    let gain = if stt > 0.0 { ste / stt } else { 0.0 };
    let resid: Vec<f64> = truth.iter().zip(est).map(|(t, e)| e - me - gain * (t - mt)).collect();
    let w = DRIFT_WINDOW.min(resid.len() / 2).max(1);
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len().max(1) as f64;
    let drift = mean(resid.get(resid.len() - w..).unwrap_or_default()) - mean(resid.get(..w).unwrap_or_default());
    (corr, gain, drift)
}

/// Render, encode, estimate, compare.
pub fn evaluate(
    est: &Estimator,
    avatar: &Avatar,
    opts: &EvalOptions,
    progress: &mut dyn FnMut(&str, u64, Option<u64>),
) -> Result<EvalReport, VideoError> {
    let temp = std::env::temp_dir().join(format!("fba-eval-video-{}.mp4", std::process::id()));
    let clip = opts.clip.clone().unwrap_or_else(|| temp.clone());
    let mut play = opts.play.clone();
    play.render.width = opts.width;
    play.render.height = opts.height;
    let frames = (0..opts.frames).map(|k| {
        progress("render", k as u64 + 1, Some(opts.frames as u64));
        render_frame(avatar, &truth_frame(k), &play).map_err(|e| VideoError::Options(format!("rendering: {e}")))
    });
    encode_clip(frames, &clip, opts.fps)?;
    let result = run(est, &Input::Clip(clip.clone()), &opts.video, &mut |d, t| progress("estimate", d, t));
    if opts.clip.is_none() {
        let _ = std::fs::remove_file(&temp);
    }
    let (seq, video) = result?;
    Ok(EvalReport { rows: rows(&seq, opts.frames), video })
}

/// The comparison rows of an estimated sequence against the built-in trajectories.
pub fn rows(seq: &FapSequence, frames: usize) -> Vec<FapRow> {
    let mut out = Vec::new();
    for n in DRIVEN {
        let mut truth = Vec::new();
        let mut est = Vec::new();
        for f in seq.frames.iter().filter(|f| (f.number as usize) < frames) {
            if let Some(t) = trajectory(n, f.number as usize) {
                truth.push(f64::from(t));
                est.push(f64::from(f.get(n).unwrap_or(0)));
            }
        }
        let (correlation, gain, drift) = compare(&truth, &est);
        let peak = truth.iter().fold(0.0f64, |m, t| m.max(t.abs())) as i32;
        out.push(FapRow {
            fap: n,
            name: crate::fap::tables::fap(n).map_or_else(String::new, |f| f.name.to_string()),
            peak,
            correlation,
            gain,
            drift,
            drift_fraction: if peak > 0 { drift.abs() / f64::from(peak) } else { 0.0 },
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_zero_is_neutral_and_every_driven_fap_moves() {
        assert!(DRIVEN.iter().all(|&n| trajectory(n, 0) == Some(0)));
        for n in DRIVEN {
            assert!((0..200).any(|k| trajectory(n, k).is_some_and(|v| v != 0)), "FAP {n} never moves");
        }
    }

    #[test]
    fn compare_finds_gain_and_drift() {
        let truth: Vec<f64> = (0..200).map(|k| (k as f64 * 0.1).sin() * 100.0).collect();
        let est: Vec<f64> = truth.iter().map(|t| 0.8 * t + 5.0).collect();
        let (c, g, d) = compare(&truth, &est);
        assert!((c - 1.0).abs() < 1e-9 && (g - 0.8).abs() < 1e-9 && d.abs() < 1e-9, "{c} {g} {d}");
        let drifting: Vec<f64> = truth.iter().enumerate().map(|(k, t)| t + k as f64 * 0.1).collect();
        let (_, _, d) = compare(&truth, &drifting);
        assert!(d > 10.0, "drift {d}");
    }
}
