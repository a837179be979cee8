//! A video input to a [`FapSequence`]: decode (reader thread), track, register each frame onto
//! the neutral frame and compute its FAPs (the photo path's `frame_faps`), smooth in time.
//! Frame numbers count the input's frames from the start, so time codes stay right with
//! `--every N` (the numbers then skip); the rate is the clip's.

use std::path::PathBuf;
use std::time::Instant;

use super::decode::{self, DecodeOptions, Item};
use super::probe::{self, Input, VideoInfo};
use super::smooth::{FapSmoother, OneEuroParams};
use super::track::{Found, TrackOptions, Tracker};
use super::VideoError;
use crate::estimate::refine::RefineOptions;
use crate::estimate::sequence::{frame_faps, locate_file, photo_points, Refiner, SequenceOptions};
use crate::estimate::{Estimator, PhotoPoints};
use crate::fap::{FapFrame, FapSequence};

/// Where the neutral face comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum NeutralSource {
    /// Frame K of the decoded part (0 = the first).
    Frame(u64),
    /// A photo.
    Photo(PathBuf),
}

/// Options of [`run`].
#[derive(Clone, Debug)]
pub struct VideoOptions {
    /// Part of the input decoded.
    pub decode: DecodeOptions,
    /// Frame rate of image sequences, or a replacement for a clip's.
    pub rate: Option<f64>,
    /// The neutral face.
    pub neutral: NeutralSource,
    /// Tracking.
    pub track: TrackOptions,
    /// Smoothing (`None` = raw values).
    pub smooth: Option<OneEuroParams>,
    /// Registration, FAP set, sequence name (the frame rate is the clip's).
    pub sequence: SequenceOptions,
    /// Refinement of each frame's points against the neutral picture (`estimate::refine`:
    /// brows and lip corners by patch, the chin, outer mid lips and lower lids by their
    /// contours); None = the landmarks as located. Frames before a
    /// `--neutral-frame K` keep their landmarks (only their points wait for the neutral).
    pub refine: Option<RefineOptions>,
}

impl Default for VideoOptions {
    fn default() -> Self {
        VideoOptions {
            decode: DecodeOptions::default(),
            rate: None,
            neutral: NeutralSource::Frame(0),
            track: TrackOptions::default(),
            smooth: Some(OneEuroParams::default()),
            sequence: SequenceOptions { name: "fba estimate (video)".into(), ..SequenceOptions::default() },
            refine: Some(RefineOptions::default()),
        }
    }
}

/// What happened to one frame.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FrameReport {
    /// Frame number (index from the start).
    pub frame: u64,
    /// Time in seconds from the start.
    pub time: f64,
    /// How the face was found (`None` when it was not).
    pub found: Option<Found>,
    /// Face presence of the mesh, 0..1.
    pub confidence: f32,
    /// `ok`, `held` (the previous values repeated) or `missing` (no frame written: nothing to hold yet).
    pub status: &'static str,
    /// Why a frame failed, and notes.
    pub messages: Vec<String>,
}

/// The report of a run.
#[derive(Clone, Debug, serde::Serialize)]
pub struct VideoReport {
    /// The input.
    pub input: String,
    /// What the probe found.
    pub info: VideoInfo,
    /// Frame rate of the output.
    pub frame_rate: f64,
    /// The neutral face's source.
    pub neutral: String,
    /// Smoothing parameters (`None` = off).
    pub smoothing: Option<OneEuroParams>,
    /// Tracking options.
    pub tracking: TrackOptions,
    /// Frames estimated (after `--every`).
    pub frames_estimated: u64,
    /// Frames whose face came from tracking.
    pub tracked: u64,
    /// Frames whose face came from the detector.
    pub detected: u64,
    /// Frames the iris model ran on, for one eye or both (the others carried their irises
    /// over, `video::eyes`).
    pub iris_runs: u64,
    /// Eyes the iris model ran on, all frames together (at most 2 a frame).
    pub iris_eye_runs: u64,
    /// Frames that failed (held or missing).
    pub failed: u64,
    /// Wall-clock milliseconds per estimated frame, decoding included.
    pub ms_per_frame: f64,
    /// Per frame.
    pub frames: Vec<FrameReport>,
}

/// Decide what an argument list is: one clip, one printf pattern, or images.
pub fn input_of(args: &[PathBuf]) -> Result<Option<Input>, VideoError> {
    match args {
        [one] if probe::is_clip(one) => Ok(Some(Input::Clip(one.clone()))),
        [one] if probe::is_pattern(one) => Ok(Some(Input::Pattern(one.clone()))),
        _ if args.iter().any(|a| probe::is_clip(a) || probe::is_pattern(a)) => {
            Err(VideoError::Options("give one video clip or image pattern at a time".into()))
        }
        _ => Ok(None),
    }
}

/// A frame's FAPs against the neutral points.
fn faps_of(number: u32, neutral: &PhotoPoints, frame: &PhotoPoints, o: &SequenceOptions) -> Result<FapFrame, String> {
    frame_faps(number, neutral, frame, o).map(|(f, _, _)| f).map_err(|e| e.to_string())
}

/// Run the video path. `progress(done, total)` is called after each frame.
pub fn run(
    est: &Estimator,
    input: &Input,
    opts: &VideoOptions,
    progress: &mut dyn FnMut(u64, Option<u64>),
) -> Result<(FapSequence, VideoReport), VideoError> {
    let path = input.path();
    let (info, decoder) = decode::open_probed(input, opts.rate.unwrap_or(25.0), opts.decode)?;
    let rate = match input {
        Input::Clip(_) => opts.rate.unwrap_or(info.frame_rate),
        _ => info.frame_rate,
    };
    let every = opts.decode.every.max(1);
    let total = info.frames.map(|n| {
        let n = opts.decode.duration.map_or(n, |d| n.min((d * rate).round() as u64));
        let n = n.saturating_sub(opts.decode.start.map_or(0, |s| (s * rate).round() as u64));
        n.div_ceil(u64::from(every))
    });
    let mut refiner: Option<Refiner> = None;
    let mut neutral: Option<PhotoPoints> = match &opts.neutral {
        NeutralSource::Photo(p) => {
            let (lp, _, img) = locate_file(est, p)
                .map_err(|e| VideoError::Neutral { source_name: p.display().to_string(), reason: e.to_string() })?;
            refiner = opts.refine.map(|r| Refiner::new(&img, &lp.points, opts.sequence.registration, r));
            Some(lp.points)
        }
        NeutralSource::Frame(_) => None,
    };
    let neutral_name = match &opts.neutral {
        NeutralSource::Photo(p) => p.display().to_string(),
        NeutralSource::Frame(k) => format!("frame {k} of {}", path.display()),
    };
    let mut seq_opts = opts.sequence.clone();
    seq_opts.frame_rate = rate;
    let mut seq = FapSequence::new(seq_opts.name.clone(), rate);
    let mut report = VideoReport {
        input: path.display().to_string(),
        info: info.clone(),
        frame_rate: rate,
        neutral: neutral_name.clone(),
        smoothing: opts.smooth,
        tracking: opts.track,
        frames_estimated: 0,
        tracked: 0,
        detected: 0,
        iris_runs: 0,
        iris_eye_runs: 0,
        failed: 0,
        ms_per_frame: 0.0,
        frames: Vec::new(),
    };
    let mut tracker = Tracker::new(opts.track);
    let mut smoother = opts.smooth.map(FapSmoother::new);
    // Points of frames before the neutral frame wait for it (points only, no pictures).
    let mut pending: Vec<(usize, PhotoPoints)> = Vec::new();
    let mut last_index: Option<u64> = None;
    let mut decoded_frames = None;
    let started = Instant::now();
    for item in decoder {
        let (index, located) = match item? {
            Item::End { frames } => {
                decoded_frames = Some(frames);
                break;
            }
            Item::Frame { index, image } => {
                let name = format!("{}#{index}", path.display());
                let r = tracker.step(est, &image).map(|t| {
                    let mut lp = photo_points(est, &name, &image, &t.located);
                    if opts.neutral == NeutralSource::Frame(index) && refiner.is_none() {
                        refiner = opts.refine.map(|r| Refiner::new(&image, &lp.points, opts.sequence.registration, r));
                    } else if let Some(r) = &refiner {
                        r.refine(&mut lp, &image);
                    }
                    (lp.points, t)
                });
                (index, r.map_err(|e| e.to_string()))
            }
            Item::Failed { index, reason } => (index, Err(reason)),
        };
        report.frames_estimated += 1;
        let mut fr = FrameReport {
            frame: index,
            time: index as f64 / rate,
            found: None,
            confidence: 0.0,
            status: "ok",
            messages: Vec::new(),
        };
        let number = u32::try_from(index).map_err(|_| VideoError::Options("more than 2^32 frames".into()))?;
        let points = match located {
            Ok((p, t)) => {
                fr.found = Some(t.found);
                report.iris_runs += u64::from(t.iris_ran);
                report.iris_eye_runs += u64::from(t.iris_eyes);
                fr.confidence = t.confidence;
                match t.found {
                    Found::Tracked => report.tracked += 1,
                    Found::Detected => report.detected += 1,
                }
                fr.messages.extend(t.located.messages);
                if neutral.is_none() && opts.neutral == NeutralSource::Frame(index) {
                    neutral = Some(p.clone());
                }
                Some(p)
            }
            Err(e) => {
                tracker.reset();
                fr.messages.push(e);
                None
            }
        };
        let k = report.frames.len();
        report.frames.push(fr);
        match (points, &neutral) {
            (Some(p), None) => pending.push((k, p)),
            (p, Some(n)) => {
                for (k, q) in std::mem::take(&mut pending) {
                    let f = report.frames.get(k).map_or(0, |f| f.frame as u32);
                    emit(
                        &mut seq,
                        &mut report,
                        k,
                        f,
                        faps_of(f, n, &q, &seq_opts),
                        &mut smoother,
                        &mut last_index,
                        rate,
                    );
                }
                let r =
                    p.ok_or_else(|| report.frames.get(k).and_then(|f| f.messages.last().cloned()).unwrap_or_default());
                let r = r.and_then(|p| faps_of(number, n, &p, &seq_opts));
                emit(&mut seq, &mut report, k, number, r, &mut smoother, &mut last_index, rate);
            }
            (None, None) => {
                if let Some(f) = report.frames.get_mut(k) {
                    f.status = "missing";
                }
                report.failed += 1;
            }
        }
        progress(report.frames_estimated, total);
    }
    report.ms_per_frame = started.elapsed().as_secs_f64() * 1000.0 / report.frames_estimated.max(1) as f64;
    let Some(_) = neutral else {
        let reason = match opts.neutral {
            NeutralSource::Frame(k) if report.frames.iter().all(|f| f.frame != k) => {
                format!("the input has no frame {k} (with --every {every})")
            }
            _ => "the face was not found".to_string(),
        };
        return Err(VideoError::Neutral { source_name: neutral_name, reason });
    };
    check_complete(input, &info, opts, decoded_frames)?;
    if seq.frames.is_empty() {
        return Err(VideoError::NoFaps { path, frames: report.frames_estimated });
    }
    Ok((seq, report))
}

/// A clip that delivers clearly fewer frames than its header says was cut short. The count
/// read from ffmpeg's log is the container's duration times the rate, which overstates the
/// video when another stream (audio) runs longer; so a clip that looks short is probed with
/// ffprobe, whose per-stream count decides (one extra run, only on such clips).
fn check_complete(
    input: &Input,
    info: &VideoInfo,
    opts: &VideoOptions,
    decoded: Option<u64>,
) -> Result<(), VideoError> {
    let whole = opts.decode.start.is_none() && opts.decode.duration.is_none();
    let short = |expected: u64, got: u64| got + (expected / 50).max(2) < expected;
    let (true, Some(estimate), Some(got)) = (whole, info.frames, decoded) else { return Ok(()) };
    if !short(estimate, got) {
        return Ok(());
    }
    let expected = match input {
        Input::Clip(_) => probe::probe(input, info.frame_rate)?.frames,
        _ => Some(estimate),
    };
    match expected {
        Some(expected) if short(expected, got) => Err(VideoError::Unreadable {
            path: input.path(),
            reason: format!("truncated: {got} of the {expected} frames its header announces could be decoded"),
        }),
        _ => Ok(()),
    }
}

/// Push a frame's FAPs (smoothed), or hold the previous values when it failed.
#[allow(clippy::too_many_arguments)]
fn emit(
    seq: &mut FapSequence,
    report: &mut VideoReport,
    k: usize,
    number: u32,
    r: Result<FapFrame, String>,
    smoother: &mut Option<FapSmoother>,
    last_index: &mut Option<u64>,
    rate: f64,
) {
    match r {
        Ok(mut f) => {
            let dt = last_index.map_or(0.0, |l| (u64::from(number).saturating_sub(l)) as f64 / rate);
            if let Some(s) = smoother.as_mut() {
                s.apply(&mut f, dt);
            }
            *last_index = Some(u64::from(number));
            seq.frames.push(f);
        }
        Err(e) => {
            report.failed += 1;
            let held = seq.frames.last().cloned();
            if let Some(fr) = report.frames.get_mut(k) {
                if !fr.messages.contains(&e) {
                    fr.messages.push(format!("no FAPs: {e}"));
                }
                fr.status = if held.is_some() { "held" } else { "missing" };
            }
            if let Some(mut h) = held {
                h.number = number;
                seq.frames.push(h);
            }
        }
    }
}
