//! `fba eval-video`: the video closed loop (issue 20): render known FAP trajectories on an
//! avatar, encode them with ffmpeg (H.264, yuv420p), estimate them back with the video path.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use super::play::{load_avatar, load_textures};
use crate::estimate::{Estimator, EstimatorOptions};
use crate::video::eval::{evaluate, EvalOptions};

/// Arguments of `fba eval-video`.
#[derive(Debug, Args)]
pub struct EvalVideoArgs {
    /// Avatar (VRML97 with MPEG-4 face nodes).
    pub avatar: PathBuf,
    /// Frames rendered (25 fps).
    #[arg(long, default_value_t = 500)]
    pub frames: usize,
    /// Picture size WxH (even sides).
    #[arg(long, default_value = "640x480")]
    pub size: String,
    /// Keep the encoded clip here.
    #[arg(long)]
    pub clip: Option<PathBuf>,
    /// No smoothing in time.
    #[arg(long)]
    pub no_smooth: bool,
    /// Run the detector on every frame instead of tracking.
    #[arg(long)]
    pub no_track: bool,
    /// No refinement against the neutral frame (patch tracking of brows and lip corners;
    /// the chin, outer mid lips and lower lids by their contours).
    #[arg(long)]
    pub no_refine: bool,
    /// When the iris model runs.
    #[command(flatten)]
    pub irises: super::estimate::IrisArgs,
    /// Write the report as JSON to FILE (`-`: stdout, in place of the text).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

/// Run it.
pub fn run(a: EvalVideoArgs, limits: &super::limits::InputLimits) -> Result<ExitCode, Box<dyn std::error::Error>> {
    let (width, height) = crate::render::parse_size(&a.size)?;
    if width % 2 != 0 || height % 2 != 0 {
        return Err(format!("--size {width}x{height}: H.264 yuv420p needs even sides").into());
    }
    let avatar = load_avatar(&a.avatar, &limits.vrml)?;
    let mut opts = EvalOptions { frames: a.frames, width, height, clip: a.clip.clone(), ..EvalOptions::default() };
    opts.play.textures = load_textures(&avatar, &a.avatar);
    if a.no_smooth {
        opts.video.smooth = None;
    }
    opts.video.track.track = !a.no_track;
    opts.video.track.irises = a.irises.options();
    if a.no_refine {
        opts.video.refine = None;
    }
    let est = Estimator::new(EstimatorOptions::default())?;
    let bar = indicatif::ProgressBar::new(a.frames as u64);
    if let Ok(style) = indicatif::ProgressStyle::with_template("{msg:9} {bar:30} {pos}/{len}, {per_sec}") {
        bar.set_style(style);
    }
    let report = evaluate(&est, &avatar, &opts, &mut |stage, done, _| {
        bar.set_message(stage.to_string());
        bar.set_position(done);
    })?;
    bar.finish_and_clear();
    if super::json::text_wanted(a.json.as_deref()) {
        crate::cli::stdout::write_or_exit(&report.text());
    }
    if let Some(j) = &a.json {
        super::json::write(j, &serde_json::to_string_pretty(&report)?)?;
    }
    Ok(ExitCode::SUCCESS)
}
