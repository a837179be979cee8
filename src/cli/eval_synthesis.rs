//! `fba eval-synthesis`: closed-loop expression fidelity on an avatar (issue 18).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use super::play::{load_avatar, load_textures};
use crate::estimate::faps::LipContours;
use crate::estimate::{Estimator, EstimatorOptions};
use crate::synthesis_eval::{evaluate, set, EvalOptions, PointSource};

/// Arguments of `fba eval-synthesis`.
#[derive(Debug, Args)]
pub struct EvalSynthesisArgs {
    /// Avatar (VRML97 with MPEG-4 face nodes).
    pub avatar: PathBuf,
    /// Expression set file (`docs/synthesis-eval.md`); default: the built-in set.
    #[arg(long)]
    pub set: Option<PathBuf>,
    /// Write the report as JSON to FILE (`-`: stdout, in place of the text).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Picture size WxH: square, 64x64 to 2048x2048.
    #[arg(long, default_value = "480x480", value_parser = parse_square_size)]
    pub size: u32,
    /// Lip contours estimated: outer (default; right for avatars whose inner and outer lip
    /// FAPs move the same vertices), inner or both.
    #[arg(long, default_value = "outer", value_parser = |s: &str| s.parse::<LipContours>())]
    pub lips: LipContours,
    /// Feature points from: landmarks (located on each render: the closed loop) or oracle
    /// (the avatar's own feature points, posed and projected: what perfect landmarks give).
    #[arg(long, default_value = "landmarks", value_parser = |s: &str| s.parse::<PointSource>())]
    pub points: PointSource,
    /// Leave the landmarks as located (no patch tracking against the neutral render).
    #[arg(long)]
    pub no_refine: bool,
}

/// Run it.
pub fn run(a: EvalSynthesisArgs, limits: &super::limits::InputLimits) -> Result<ExitCode, Box<dyn std::error::Error>> {
    let cases = match &a.set {
        Some(p) => set::read(p)?,
        None => set::builtin(),
    };
    let avatar = load_avatar(&a.avatar, &limits.vrml)?;
    let mut opts = EvalOptions { side: a.size, points: a.points, ..EvalOptions::default() };
    opts.play.textures = load_textures(&avatar, &a.avatar);
    opts.sequence.faps.lips = a.lips;
    if a.no_refine {
        opts.refine = None;
    }
    let est = Estimator::new(EstimatorOptions::default())?;
    let name = a.avatar.display().to_string();
    let report = evaluate(&est, &avatar, &name, &cases, &opts, &mut |_, _| {})?;
    if super::json::text_wanted(a.json.as_deref()) {
        crate::cli::stdout::write_or_exit(&report.text());
    }
    if let Some(j) = &a.json {
        let text = serde_json::to_string_pretty(&report)?;
        super::json::write(j, &text)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// `--size WxH` of the rendered cases: square, as the evaluation's cases are framed in a square.
fn parse_square_size(text: &str) -> Result<u32, String> {
    let (w, h) = crate::render::parse_size(text).map_err(|e| e.to_string())?;
    if w != h {
        return Err(format!("{w}x{h} is not square: the cases are rendered in a square picture"));
    }
    if !(64..=2048).contains(&w) {
        return Err(format!("{w}x{h}: give 64x64 to 2048x2048"));
    }
    Ok(w)
}

#[cfg(test)]
mod tests {
    use super::parse_square_size;

    #[test]
    fn size_is_square_wxh_in_range() {
        assert_eq!(parse_square_size("480x480"), Ok(480));
        assert!(parse_square_size("640x480").unwrap_err().contains("not square"));
        assert!(parse_square_size("32x32").unwrap_err().contains("64x64"));
        assert!(parse_square_size("480").is_err());
    }
}
