//! `fba vectors generate --out DIR [--seed S]`: argument conversion only; the work is
//! [`crate::conformance::generate`].

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand};

/// `fba vectors` arguments.
#[derive(Debug, Args)]
pub struct VectorsArgs {
    /// What to do.
    #[command(subcommand)]
    pub action: VectorsAction,
}

/// `fba vectors` actions.
#[derive(Debug, Subcommand)]
pub enum VectorsAction {
    /// Write the reproducible conformance suite (streams, expected outputs, inputs, manifest).
    Generate(GenerateArgs),
}

/// `fba vectors generate`.
#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of the random walks (the bundled suite uses 1).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// A further suite folder to record in the manifest, relative to --out (repeatable; the
    /// bundled suite includes ../fba, ../fba/bap and ../fba/fap, the reference vectors).
    #[arg(long)]
    pub include: Vec<String>,
    /// Add the long stream that makes the adaptive models rescale (13,000 frames, ~2 MB).
    #[arg(long)]
    pub long: bool,
}

/// Run `fba vectors`.
pub fn run(a: VectorsArgs) -> Result<ExitCode, Box<dyn std::error::Error>> {
    match a.action {
        VectorsAction::Generate(g) => {
            let files = crate::conformance::generate::generate(&g.out, g.seed, &g.include, g.long)?;
            let bytes: usize = files.iter().map(|(_, n)| n).sum();
            let streams = files.iter().filter(|(n, _)| n.ends_with(".fba")).count();
            sayln!("{} files ({streams} streams, {bytes} bytes) in {}", files.len(), g.out.display());
            Ok(ExitCode::SUCCESS)
        }
    }
}
