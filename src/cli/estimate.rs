//! `fba estimate`: photos to FAPs. Parses arguments and calls `crate::estimate`; a video
//! clip, a printf image pattern, or images with a video option (`--neutral-frame`, `--every`,
//! `--start`, `--duration`) go to `crate::video` instead.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;

use clap::Args;

use crate::bitstream::{EncoderSettings, RangeChoice};

use crate::estimate::faps::{FapOptions, FapSet, LipContours};
use crate::estimate::model::ModelPaths;
use crate::estimate::overlay;
use crate::estimate::refine::RefineOptions;
use crate::estimate::register::Registration;
use crate::estimate::sequence::{self, LocatedPhoto, SequenceOptions};
use crate::estimate::{inputs, EstimateError, Estimator, EstimatorOptions, Method, PointsFile};

/// A frame's name and its located photo, or why it could not be located.
type LocatedFrame = (String, Result<LocatedPhoto, EstimateError>);

/// Arguments of `fba estimate`.
#[derive(Debug, Args)]
pub struct EstimateArgs {
    /// Photos (files, folders or globs such as 'shots/*.jpg'), in frame order; or one video
    /// clip (.mp4 .mkv .webm .avi .mov) or image pattern (f%04d.png).
    pub photos: Vec<PathBuf>,
    /// Neutral-face photo (else the canonical face is fitted to each photo).
    #[arg(long)]
    pub neutral: Option<PathBuf>,
    /// Output: .fap (ASCII FAP file) or .fba (bitstream).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Write the report / points JSON (feed it back with --points after correcting it).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write one overlay PNG per photo into this folder.
    #[arg(long)]
    pub overlay: Option<PathBuf>,
    /// Locating method.
    #[arg(long, default_value = "mesh", value_parser = parse_method)]
    pub method: Method,
    /// Registration onto the neutral frame: seed (eq. 1-3), similarity, affine or none.
    #[arg(long, default_value = "similarity", value_parser = parse_registration)]
    pub register: Registration,
    /// FAP set: all (every FAP the points determine) or seed (Table I's 24).
    #[arg(long, default_value = "all", value_parser = parse_set)]
    pub faps: FapSet,
    /// Measure the lower lip absolutely rather than relative to the jaw.
    #[arg(long)]
    pub absolute_lower_lip: bool,
    /// Lip contours that get FAPs: both, inner (4-13) or outer (51-60); one contour for an
    /// avatar that moves the same vertices for both.
    #[arg(long, default_value = "both", value_parser = |s: &str| s.parse::<LipContours>())]
    pub lips: LipContours,
    /// Estimate each eyeball on its own (default: both get the mean angle, conjugate gaze).
    #[arg(long)]
    pub independent_eyes: bool,
    /// Leave the located points as the landmark model gives them (default: with a --neutral
    /// photo, brows and lip corners are refined by patch tracking against it, and the chin,
    /// the outer mid lips and the lower lids by their contours; `docs/synthesis-eval.md`).
    #[arg(long)]
    pub no_refine: bool,
    /// Use feature points from this JSON (the format --json writes) instead of locating.
    #[arg(long)]
    pub points: Option<PathBuf>,
    /// Fail the run if any photo fails (no face, unreadable...).
    #[arg(long)]
    pub strict: bool,
    /// Folder with replacement model files (face_detection_short_range.onnx,
    /// face_landmark.onnx, iris_landmark.onnx).
    #[arg(long)]
    pub models: Option<PathBuf>,
    /// Skip the iris model (pupils from the eye contour; no eyeball FAPs).
    #[arg(long)]
    pub no_iris: bool,
    /// Face Mesh passes: 1 (default) or 2 (MediaPipe's second pass on the first pass's box;
    /// measured no more accurate, BENCHMARKS.md "Estimation").
    #[arg(long, default_value_t = crate::estimate::mesh::DEFAULT_MESH_PASSES, value_parser = super::parse_mesh_passes)]
    pub mesh_passes: usize,
    /// Frame rate of the output (photos and image sequences: default 25; clips: the clip's).
    #[arg(long)]
    pub fps: Option<f64>,
    /// Video: the neutral face is this frame (default 0; or give --neutral PHOTO).
    #[arg(long)]
    pub neutral_frame: Option<u64>,
    /// Video: estimate every Nth frame (frame numbers keep the clip's timing).
    #[arg(long)]
    pub every: Option<u32>,
    /// Video: start at this time (seconds).
    #[arg(long)]
    pub start: Option<f64>,
    /// Video: decode this many seconds.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Video: no smoothing in time (the One Euro filter is on by default).
    #[arg(long)]
    pub no_smooth: bool,
    /// Video: run the detector on every frame instead of tracking.
    #[arg(long)]
    pub no_track: bool,
    /// Video: run the detector again after this many tracked frames (0 = only on lost track).
    #[arg(long, default_value_t = crate::video::track::TrackOptions::default().redetect_every)]
    pub redetect_every: u32,
    /// Video: when the iris model runs.
    #[command(flatten)]
    pub irises: IrisArgs,
    /// .fba: fap_quant 0-31 (0 = no quantisation).
    #[arg(long, default_value_t = 1)]
    pub quant: u8,
    /// .fba: I frame every P frames (0 = only at frame 0 and on mask changes).
    #[arg(long, default_value_t = 0)]
    pub intra_period: usize,
    /// .fba: range code 0-31 for every FAP, or "tight" for the smallest codes that fit.
    #[arg(long, default_value = "tight")]
    pub ranges: String,
    /// .fba: widen a range code when a value needs it instead of failing.
    #[arg(long)]
    pub auto_widen: bool,
}

fn parse_method(s: &str) -> Result<Method, String> {
    s.parse()
}
fn parse_registration(s: &str) -> Result<Registration, String> {
    s.parse()
}
fn parse_set(s: &str) -> Result<FapSet, String> {
    match s {
        "all" => Ok(FapSet::All),
        "seed" => Ok(FapSet::Seed),
        _ => Err(format!("unknown FAP set '{s}' (all, seed)")),
    }
}

/// The FAP options the flags give, for photos and clips alike.
fn fap_options(a: &EstimateArgs) -> FapOptions {
    FapOptions {
        set: a.faps,
        jaw_relative_lower_lip: !a.absolute_lower_lip,
        lips: a.lips,
        conjugate_gaze: !a.independent_eyes,
    }
}

fn overlay_path(dir: &Path, photo: &Path, index: usize) -> PathBuf {
    let stem = photo.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "photo".into());
    dir.join(format!("{index:04}_{stem}.png"))
}

/// Run `fba estimate`.
pub fn run(a: EstimateArgs) -> Result<ExitCode, Box<dyn std::error::Error>> {
    if let Some(input) = video_input(&a)? {
        return run_video(&a, input);
    }
    if let Some(out) = &a.output {
        match out.extension().and_then(|e| e.to_str()) {
            Some("fap") | Some("fba") => {}
            _ => return Err(format!("{}: output must end in .fap or .fba", out.display()).into()),
        }
    }
    if a.output.is_none() && a.json.is_none() && a.overlay.is_none() {
        return Err("nothing to write: give -o OUT.fap|OUT.fba, --json or --overlay".into());
    }
    let models = a.models.as_deref().map(ModelPaths::in_dir).unwrap_or_default();
    let est = Estimator::new(EstimatorOptions {
        method: a.method,
        iris: !a.no_iris,
        mesh_passes: a.mesh_passes,
        models,
        ..EstimatorOptions::default()
    })?;
    let opts = SequenceOptions {
        registration: a.register,
        faps: fap_options(&a),
        frame_rate: a.fps.unwrap_or(25.0),
        ..SequenceOptions::default()
    };
    if let Some(dir) = &a.overlay {
        std::fs::create_dir_all(dir).map_err(|e| crate::io::IoError::new(dir, "cannot create folder", e))?;
    }

    // Neutral and frames: from a points file, or located.
    let (neutral, frames): (Option<LocatedPhoto>, Vec<LocatedFrame>) = match &a.points {
        Some(pf) => {
            let f = PointsFile::read(pf)?;
            let neutral = match (&a.neutral, f.neutral) {
                (Some(n), _) => Some(sequence::locate_file(&est, n)?.0),
                (None, Some(n)) => Some(sequence::from_points(&est, n)),
                (None, None) => None,
            };
            let frames = f.frames.into_iter().map(|p| (p.image.clone(), Ok(sequence::from_points(&est, p)))).collect();
            (neutral, frames)
        }
        None => {
            let photos = inputs::expand(&a.photos)?;
            if photos.is_empty() {
                return Err("no photos given".into());
            }
            let (neutral, refiner) = match &a.neutral {
                Some(n) => {
                    let (lp, loc, img) = sequence::locate_file(&est, n)?;
                    for m in &lp.points.messages {
                        eprintln!("{}: {m}", n.display());
                    }
                    if let Some(dir) = &a.overlay {
                        overlay::write_png(&overlay::draw(&img, &loc), &dir.join("neutral.png"))?;
                    }
                    let refiner = (!a.no_refine)
                        .then(|| sequence::Refiner::new(&img, &lp.points, opts.registration, RefineOptions::default()));
                    (Some(lp), refiner)
                }
                None => (None, None),
            };
            let bar = (photos.len() > 1).then(|| indicatif::ProgressBar::new(photos.len() as u64));
            let overlay_errors = Mutex::new(Vec::new());
            let index_of = |p: &Path| photos.iter().position(|q| q == p).unwrap_or(0);
            let results = sequence::locate_files(&est, &photos, refiner.as_ref(), |p, r| {
                match r {
                    Ok((lp, loc, img)) => {
                        for m in &lp.points.messages {
                            eprintln!("{}: {m}", p.display());
                        }
                        if let Some(dir) = &a.overlay {
                            if let Err(e) =
                                overlay::write_png(&overlay::draw(img, loc), &overlay_path(dir, p, index_of(p)))
                            {
                                if let Ok(mut v) = overlay_errors.lock() {
                                    v.push(e.to_string());
                                }
                            }
                        }
                    }
                    Err(e) => eprintln!("{}: error: {e}", p.display()),
                }
                if let Some(b) = &bar {
                    b.inc(1);
                }
            });
            if let Some(b) = bar {
                b.finish_and_clear();
            }
            for e in overlay_errors.into_inner().unwrap_or_default() {
                eprintln!("overlay: {e}");
            }
            let frames = photos.iter().map(|p| p.display().to_string()).zip(results).collect();
            (neutral, frames)
        }
    };

    let (seq, report, failed) = sequence::build_sequence(neutral.as_ref(), frames, &opts);
    if neutral.is_none() {
        eprintln!(
            "note: no --neutral photo: the neutral face was estimated by fitting the canonical face to each photo"
        );
    }
    for f in &report.frames {
        for m in f.messages.iter().filter(|m| m.starts_with("no FAPs")) {
            eprintln!("{}: {m}", f.image);
        }
    }
    if a.strict && failed > 0 {
        return Err(format!("{failed} of {} photos failed (--strict); nothing written", report.frames.len()).into());
    }
    if seq.frames.is_empty() {
        return Err("no photo produced FAPs; nothing written".into());
    }
    // The report and the FAP output are written together: both or neither.
    let mut outputs = crate::io::OutputSet::new();
    if let Some(j) = &a.json {
        outputs.add(j, report.to_json().as_bytes())?;
    }
    if let Some(out) = &a.output {
        outputs.add(out, &output_bytes(out, &seq, &a, false)?)?;
    }
    outputs.commit()?;
    eprintln!("{} frames, {} FAPs used, {failed} photos failed", seq.frames.len(), seq.used_faps().len());
    Ok(if failed > 0 { ExitCode::from(2) } else { ExitCode::SUCCESS })
}

/// The video input the arguments name, if any: one clip or pattern, or images with a video
/// option.
fn video_input(a: &EstimateArgs) -> Result<Option<crate::video::probe::Input>, Box<dyn std::error::Error>> {
    if a.points.is_some() {
        return Ok(None);
    }
    if let Some(i) = crate::video::run::input_of(&a.photos)? {
        return Ok(Some(i));
    }
    let video_flag = a.neutral_frame.is_some() || a.every.is_some() || a.start.is_some() || a.duration.is_some();
    if !video_flag {
        return Ok(None);
    }
    let images = inputs::expand(&a.photos)?;
    if images.is_empty() {
        return Err("no images given".into());
    }
    Ok(Some(crate::video::probe::Input::Images(images)))
}

/// The bytes of the FAP output: a `.fba` stream or an ASCII `.fap` file, by extension.
/// `skips`: frame-number gaps become skip_frames (video with `--every`).
pub(super) fn output_bytes(
    out: &Path,
    seq: &crate::fap::FapSequence,
    a: &EstimateArgs,
    skips: bool,
) -> Result<Vec<u8>, Box<dyn std::error::Error>> {
    if out.extension().and_then(|e| e.to_str()) != Some("fba") {
        return Ok(crate::fap::file::write_fap(seq).into_bytes());
    }
    let ranges = match a.ranges.as_str() {
        "tight" => RangeChoice::Tightest,
        c => RangeChoice::Fixed(c.parse().map_err(|_| format!("--ranges: '{c}' is neither 0..=31 nor 'tight'"))?),
    };
    let settings = EncoderSettings {
        fap_quant: a.quant,
        intra_period: a.intra_period,
        frame_rate: Some(seq.frame_rate),
        ranges,
        auto_widen: a.auto_widen,
        skips_from_numbers: skips,
        ..EncoderSettings::default()
    };
    let enc = crate::bitstream::encode(seq, &settings)?;
    for w in &enc.stats.warnings {
        eprintln!("fba: warning: {w}");
    }
    Ok(enc.bytes)
}

/// `fba estimate` on a video input: `crate::video::run`, then the outputs together.
fn run_video(a: &EstimateArgs, input: crate::video::probe::Input) -> Result<ExitCode, Box<dyn std::error::Error>> {
    use crate::video::run::{NeutralSource, VideoOptions};
    let Some(out) = &a.output else {
        return Err("video input: give -o OUT.fap|OUT.fba".into());
    };
    if !matches!(out.extension().and_then(|e| e.to_str()), Some("fap") | Some("fba")) {
        return Err(format!("{}: output must end in .fap or .fba", out.display()).into());
    }
    if a.overlay.is_some() || a.method != Method::Mesh {
        return Err("video input: --overlay and --method seed|hybrid are for photos".into());
    }
    let neutral = match (&a.neutral, a.neutral_frame) {
        (Some(_), Some(_)) => return Err("give --neutral PHOTO or --neutral-frame K, not both".into()),
        (Some(p), None) => NeutralSource::Photo(p.clone()),
        (None, k) => NeutralSource::Frame(k.unwrap_or(0)),
    };
    let models = a.models.as_deref().map(ModelPaths::in_dir).unwrap_or_default();
    let est = Estimator::new(EstimatorOptions {
        iris: !a.no_iris,
        mesh_passes: a.mesh_passes,
        models,
        ..EstimatorOptions::default()
    })?;
    let defaults = VideoOptions::default();
    let opts = VideoOptions {
        decode: crate::video::decode::DecodeOptions {
            start: a.start,
            duration: a.duration,
            every: a.every.unwrap_or(1),
        },
        rate: a.fps,
        neutral,
        track: crate::video::track::TrackOptions {
            track: !a.no_track,
            redetect_every: a.redetect_every,
            iris: !a.no_iris,
            irises: a.irises.options(),
            ..defaults.track
        },
        smooth: if a.no_smooth { None } else { defaults.smooth },
        refine: if a.no_refine { None } else { defaults.refine },
        sequence: SequenceOptions { registration: a.register, faps: fap_options(a), ..defaults.sequence },
    };
    let mut bar: Option<indicatif::ProgressBar> = None;
    let mut progress = |done: u64, total: Option<u64>| {
        let b = bar.get_or_insert_with(|| {
            let b = indicatif::ProgressBar::new(total.unwrap_or(0));
            let template = "{bar:30} {pos}/{len} frames, {per_sec}, eta {eta}";
            if let Ok(style) = indicatif::ProgressStyle::with_template(template) {
                b.set_style(style);
            }
            b
        });
        b.set_position(done);
    };
    let result = crate::video::run::run(&est, &input, &opts, &mut progress);
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let (seq, report) = result?;
    for f in report.frames.iter().filter(|f| f.status != "ok") {
        eprintln!("{} frame {}: {} ({})", report.input, f.frame, f.status, f.messages.join("; "));
    }
    if a.strict && report.failed > 0 {
        return Err(format!(
            "{} of {} frames failed (--strict); nothing written",
            report.failed, report.frames_estimated
        )
        .into());
    }
    let mut outputs = crate::io::OutputSet::new();
    let json = serde_json::to_string_pretty(&report)?;
    let stdout_json = match &a.json {
        Some(j) => super::json::add(&mut outputs, j, &json)?,
        None => None,
    };
    outputs.add(out, &output_bytes(out, &seq, a, a.every.unwrap_or(1) > 1)?)?;
    outputs.commit()?;
    if let Some(j) = stdout_json {
        crate::cli::stdout::write_or_exit(&j);
    }
    eprintln!(
        "{}: {} frames at {} fps ({} tracked, {} detected, {} failed), {:.1} ms per frame",
        report.input,
        seq.frames.len(),
        report.frame_rate,
        report.tracked,
        report.detected,
        report.failed,
        report.ms_per_frame
    );
    Ok(if report.failed > 0 { ExitCode::from(2) } else { ExitCode::SUCCESS })
}

/// When the video path runs the iris model (`fba estimate CLIP`, `fba eval-video`).
#[derive(Args, Debug, Clone)]
pub struct IrisArgs {
    /// Video: run the iris model on every tracked frame (by default a tracked frame whose eye
    /// patches look unchanged carries the last irises over, moved with the eye corners).
    #[arg(long)]
    pub iris_every_frame: bool,
    /// Video: eye patch change (relative to its contrast) from which a tracked frame runs the
    /// iris model again.
    #[arg(long, default_value_t = crate::video::eyes::IrisOptions::default().max_change)]
    pub iris_max_change: f32,
    /// Video: frames an iris result is carried over at most.
    #[arg(long, default_value_t = crate::video::eyes::IrisOptions::default().max_age)]
    pub iris_max_age: u32,
}

impl IrisArgs {
    /// The options these flags give.
    pub fn options(&self) -> crate::video::eyes::IrisOptions {
        crate::video::eyes::IrisOptions {
            reuse: !self.iris_every_frame,
            max_change: self.iris_max_change,
            max_age: self.iris_max_age,
        }
    }
}
