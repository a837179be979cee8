//! `fba estimate`: photos to FAPs. Parses arguments and calls `crate::estimate`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;

use clap::Args;

use crate::bitstream::{EncoderSettings, RangeChoice};

use crate::estimate::faps::{FapOptions, FapSet, LipContours};
use crate::estimate::model::ModelPaths;
use crate::estimate::overlay;
use crate::estimate::register::Registration;
use crate::estimate::sequence::{self, LocatedPhoto, SequenceOptions};
use crate::estimate::{inputs, EstimateError, Estimator, EstimatorOptions, Method, PointsFile};

/// A frame's name and its located photo, or why it could not be located.
type LocatedFrame = (String, Result<LocatedPhoto, EstimateError>);

/// Arguments of `fba estimate`.
#[derive(Debug, Args)]
pub struct EstimateArgs {
    /// Photos (files, folders or globs such as 'shots/*.jpg'), in frame order.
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
    /// Frame rate of the output.
    #[arg(long, default_value_t = 25.0)]
    pub fps: f64,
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

fn overlay_path(dir: &Path, photo: &Path, index: usize) -> PathBuf {
    let stem = photo.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "photo".into());
    dir.join(format!("{index:04}_{stem}.png"))
}

/// Run `fba estimate`.
pub fn run(a: EstimateArgs) -> Result<ExitCode, Box<dyn std::error::Error>> {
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
        faps: FapOptions {
            set: a.faps,
            jaw_relative_lower_lip: !a.absolute_lower_lip,
            lips: a.lips,
            conjugate_gaze: !a.independent_eyes,
        },
        frame_rate: a.fps,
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
            let neutral = match &a.neutral {
                Some(n) => {
                    let (lp, loc, img) = sequence::locate_file(&est, n)?;
                    for m in &lp.points.messages {
                        eprintln!("{}: {m}", n.display());
                    }
                    if let Some(dir) = &a.overlay {
                        overlay::write_png(&overlay::draw(&img, &loc), &dir.join("neutral.png"))?;
                    }
                    Some(lp)
                }
                None => None,
            };
            let bar = (photos.len() > 1).then(|| indicatif::ProgressBar::new(photos.len() as u64));
            let overlay_errors = Mutex::new(Vec::new());
            let index_of = |p: &Path| photos.iter().position(|q| q == p).unwrap_or(0);
            let results = sequence::locate_files(&est, &photos, |p, r| {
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
        outputs.add(out, &output_bytes(out, &seq, &a)?)?;
    }
    outputs.commit()?;
    eprintln!("{} frames, {} FAPs used, {failed} photos failed", seq.frames.len(), seq.used_faps().len());
    Ok(if failed > 0 { ExitCode::from(2) } else { ExitCode::SUCCESS })
}

/// The bytes of the FAP output: a `.fba` stream or an ASCII `.fap` file, by extension.
fn output_bytes(
    out: &Path,
    seq: &crate::fap::FapSequence,
    a: &EstimateArgs,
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
        frame_rate: Some(a.fps),
        ranges,
        auto_widen: a.auto_widen,
        ..EncoderSettings::default()
    };
    let enc = crate::bitstream::encode(seq, &settings)?;
    for w in &enc.stats.warnings {
        eprintln!("fba: warning: {w}");
    }
    Ok(enc.bytes)
}
