//! `fba eval-synthesis`: closed-loop expression fidelity on an avatar (issue 18).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use super::play::{load_avatar, load_textures};
use crate::estimate::faps::LipContours;
use crate::estimate::{Estimator, EstimatorOptions};
use crate::synthesis_eval::{evaluate, set, EvalOptions};

/// Arguments of `fba eval-synthesis`.
#[derive(Debug, Args)]
pub struct EvalSynthesisArgs {
    /// Avatar (VRML97 with MPEG-4 face nodes).
    pub avatar: PathBuf,
    /// Expression set file (`docs/synthesis-eval.md`); default: the built-in set.
    #[arg(long)]
    pub set: Option<PathBuf>,
    /// Write the full report as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Picture side in pixels (square pictures).
    #[arg(long, default_value_t = 480, value_parser = clap::value_parser!(u32).range(64..=2048))]
    pub side: u32,
    /// Lip contours estimated: outer (default; right for avatars whose inner and outer lip
    /// FAPs move the same vertices), inner or both.
    #[arg(long, default_value = "outer", value_parser = |s: &str| s.parse::<LipContours>())]
    pub lips: LipContours,
}

/// Run it.
pub fn run(a: EvalSynthesisArgs) -> Result<ExitCode, Box<dyn std::error::Error>> {
    let cases = match &a.set {
        Some(p) => set::read(p)?,
        None => set::builtin(),
    };
    let avatar = load_avatar(&a.avatar)?;
    let mut opts = EvalOptions { side: a.side, ..EvalOptions::default() };
    opts.play.textures = load_textures(&avatar, &a.avatar);
    opts.sequence.faps.lips = a.lips;
    let est = Estimator::new(EstimatorOptions::default())?;
    let name = a.avatar.display().to_string();
    let report = evaluate(&est, &avatar, &name, &cases, &opts, &mut |_, _| {})?;
    crate::cli::stdout::write_or_exit(&report.text());
    if let Some(j) = &a.json {
        let text = serde_json::to_string_pretty(&report)?;
        crate::io::write_atomic(j, text.as_bytes())?;
    }
    Ok(ExitCode::SUCCESS)
}
