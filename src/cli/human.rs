//! `fba sample-human`: argument parsing only; the work is in [`crate::rig::human`].

use std::path::PathBuf;

use clap::Args;

use crate::rig::human::{build_human, human_text};

/// Arguments of `fba sample-human`.
#[derive(Debug, Args)]
pub struct SampleHumanArgs {
    /// Folder of the MakeHuman assets.
    #[arg(long, default_value = "samples/makehuman")]
    pub assets: PathBuf,
    /// Output VRML97 avatar (written atomically).
    #[arg(short, long, default_value = "samples/human.wrl")]
    pub output: PathBuf,
}

/// Run `fba sample-human`.
pub fn run(args: &SampleHumanArgs) -> Result<(), Box<dyn std::error::Error>> {
    let human = build_human(&args.assets)?;
    let text = human_text(&human);
    crate::io::write_atomic(&args.output, text.as_bytes())?;
    let a = &human.avatar;
    let vertices: usize = a.geometries.iter().map(|g| g.positions.len()).sum();
    let points = a.feature_points.iter().filter(|p| p.is_some()).count();
    let low = a.tables.iter().filter(|t| t.fap_id > 2).count();
    eprintln!(
        "fba sample-human: {} meshes, {vertices} vertices, {points} feature points, {low} low-level tables, {} viseme/expression tables, {} bytes",
        a.geometries.len(),
        a.tables.len() - low,
        text.len()
    );
    Ok(())
}
