//! `fba fap info` and `fba fap convert`: argument handling only; the work is in `crate::fap`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand};

use crate::fap::file::{read_fap_file_with, write_fap_file_with, write_warnings, Dialect, WriteOptions};
use crate::fap::ops::{resample, Interpolation};
use crate::fap::stats::summarize;

/// Append a line to the output buffer.
macro_rules! outln {
    ($out:expr, $($arg:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($out, $($arg)*);
    }};
}

/// Print the buffer; a closed pipe (`| head`) is not an error.
fn flush_out(out: &str) {
    use std::io::Write as _;
    let _ = std::io::stdout().lock().write_all(out.as_bytes());
}

/// `fba fap ...`
#[derive(Debug, Args)]
pub struct FapArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: FapCommand,
}

/// `fba fap` subcommands.
#[derive(Debug, Subcommand)]
pub enum FapCommand {
    /// Frames, rate, FAPs used and their value ranges.
    Info {
        /// The `.fap` file.
        file: PathBuf,
        /// Write the report as JSON to FILE (`-`: stdout, in place of the text).
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
    },
    /// Convert a `.fap` file (any dialect) to a standard one, optionally at another rate.
    Convert {
        /// Input `.fap` (standard or Greta dialect).
        input: PathBuf,
        /// Output `.fap`.
        #[arg(short, long)]
        output: PathBuf,
        /// Resample to this frame rate.
        #[arg(long)]
        fps: Option<f64>,
        /// Cubic instead of linear interpolation when resampling.
        #[arg(long)]
        cubic: bool,
        /// Write the Greta 69-column dialect instead of the standard one.
        #[arg(long)]
        greta: bool,
    },
}

/// Run `fba fap`.
pub fn run(args: FapArgs, limits: &super::limits::InputLimits) -> Result<ExitCode, Box<dyn std::error::Error>> {
    let mut out = String::new();
    match args.command {
        FapCommand::Info { file, json } => {
            let f = read_fap_file_with(&file, &limits.read_options())?;
            for w in &f.warnings {
                eprintln!("fba: warning: {}: {w}", file.display());
            }
            let s = summarize(&f.sequence);
            if let Some(j) = &json {
                let v = serde_json::json!({
                    "file": file.display().to_string(),
                    "version": f.version,
                    "dialect": f.dialect,
                    "declared_frames": f.declared_frames,
                    "summary": s,
                });
                super::json::write(j, &serde_json::to_string_pretty(&v)?)?;
                if !super::json::text_wanted(Some(j)) {
                    return Ok(ExitCode::SUCCESS);
                }
            }
            outln!(out, "file      {}", file.display());
            outln!(out, "name      {}", s.name);
            outln!(out, "version   {} ({:?})", f.version, f.dialect);
            outln!(out, "rate      {} fps", s.frame_rate);
            let span = match (s.first_number, s.last_number) {
                (Some(a), Some(b)) => format!(", numbers {a}..{b}, {} skipped", s.skipped_numbers),
                _ => String::new(),
            };
            outln!(out, "frames    {} (header {}){span}", s.frames, f.declared_frames);
            outln!(out, "masks     {} changes, at most {} FAPs per frame", s.mask_changes, s.max_masked);
            outln!(out, "FAPs used {}", s.used.len());
            for u in &s.used {
                outln!(out, "  {:>2} {:<24} {:>5} frames  {:>7} .. {}", u.number, u.name, u.frames, u.min, u.max);
            }
            flush_out(&out);
            Ok(ExitCode::SUCCESS)
        }
        FapCommand::Convert { input, output, fps, cubic, greta } => {
            let f = read_fap_file_with(&input, &limits.read_options())?;
            for w in &f.warnings {
                eprintln!("fba: warning: {}: {w}", input.display());
            }
            let mut seq = f.sequence;
            if let Some(rate) = fps {
                let how = if cubic { Interpolation::Cubic } else { Interpolation::Linear };
                seq = resample(&seq, rate, how)?;
            }
            let opts = WriteOptions {
                dialect: if greta { Dialect::Greta69 } else { Dialect::Standard68 },
                ..Default::default()
            };
            for w in write_warnings(&seq, &opts) {
                eprintln!("fba: warning: {}: {w}", output.display());
            }
            write_fap_file_with(&output, &seq, &opts)?;
            eprintln!("{}: {} frames at {} fps", output.display(), seq.frames.len(), seq.frame_rate);
            Ok(ExitCode::SUCCESS)
        }
    }
}
