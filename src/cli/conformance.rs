//! `fba conformance decoder|encoder --run 'CMD {in} {out}'`: argument conversion and output
//! only; the work is [`crate::conformance`]. Exit 0 when every stream passes, 1 when any
//! fails, 2 on a usage or suite error.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use clap::{Args, Subcommand};

use crate::conformance::{self, Report, RunOptions, Template};

/// `fba conformance` arguments.
#[derive(Debug, Args)]
pub struct ConformanceArgs {
    /// Which side to test.
    #[command(subcommand)]
    pub side: Side,
}

/// The two checks.
#[derive(Debug, Subcommand)]
pub enum Side {
    /// Run a decoder over every stream of a suite and compare its output with the expected one.
    Decoder(DecoderArgs),
    /// Run an encoder over every input, decode its streams strictly, check the values.
    Encoder(EncoderArgs),
}

/// Options of both checks.
#[derive(Debug, Args)]
pub struct Common {
    /// The command, e.g. 'mydec {in} {out}' (no shell; placeholders {in} {out} {fap} {bap}
    /// {name} {dir}; words between a bare `[` and `]` are dropped when a placeholder in them has
    /// no value).
    #[arg(long)]
    pub run: String,
    /// Seconds one run may take before it is killed.
    #[arg(long, default_value_t = 60.0)]
    pub timeout: f64,
    /// Runs in parallel.
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Write the report as JSON to FILE (`-`: stdout, in place of the text).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Write the report as JUnit XML to this file.
    #[arg(long)]
    pub junit: Option<PathBuf>,
    /// Working folder (kept); default a temporary folder removed at the end.
    #[arg(long)]
    pub work: Option<PathBuf>,
}

/// `fba conformance decoder`.
#[derive(Debug, Args)]
pub struct DecoderArgs {
    /// Common options.
    #[command(flatten)]
    pub common: Common,
    /// Suite folder (default: the bundled suite, tests/vectors/suite).
    #[arg(long)]
    pub suite: Option<PathBuf>,
    /// Largest value difference accepted.
    #[arg(long, default_value_t = 0)]
    pub tolerance: u64,
}

/// `fba conformance encoder`.
#[derive(Debug, Args)]
pub struct EncoderArgs {
    /// Common options.
    #[command(flatten)]
    pub common: Common,
    /// Folder of NAME.fap / NAME.bap inputs (default: the bundled suite's inputs).
    #[arg(long)]
    pub inputs: Option<PathBuf>,
}

fn usage_error(e: impl std::fmt::Display) -> ExitCode {
    eprintln!("fba: error: {e}");
    ExitCode::from(2)
}

fn suite_dir(given: Option<PathBuf>) -> Result<PathBuf, String> {
    match given {
        Some(p) => Ok(p),
        None => {
            let p = conformance::bundled_suite_dir();
            if p.is_dir() {
                Ok(p)
            } else {
                Err(format!(
                    "the bundled suite is not at {} (a binary without its source tree): make one with `fba vectors \
                     generate --out DIR` and pass --suite DIR",
                    p.display()
                ))
            }
        }
    }
}

/// The working folder and whether to remove it at the end.
fn work_dir(given: &Option<PathBuf>) -> (PathBuf, bool) {
    match given {
        Some(p) => (p.clone(), false),
        None => {
            let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
            (std::env::temp_dir().join(format!("fba-conformance-{}-{nanos}", std::process::id())), true)
        }
    }
}

fn options(c: &Common, tolerance: u64, limits: &super::limits::InputLimits) -> Result<(RunOptions, bool), String> {
    if !(c.timeout > 0.0 && c.timeout.is_finite()) {
        return Err(format!("--timeout {} must be a positive number of seconds", c.timeout));
    }
    let (work_dir, remove) = work_dir(&c.work);
    std::fs::create_dir_all(&work_dir).map_err(|e| format!("creating {}: {e}", work_dir.display()))?;
    let opts = RunOptions {
        timeout: Duration::from_secs_f64(c.timeout),
        jobs: c.jobs.max(1),
        tolerance,
        work_dir,
        limits: limits.params,
    };
    Ok((opts, remove))
}

fn finish(
    report: &Report,
    c: &Common,
    opts: &RunOptions,
    remove: bool,
) -> Result<ExitCode, Box<dyn std::error::Error>> {
    // The JSON and JUnit reports are written together: both or neither.
    let mut outputs = crate::io::OutputSet::new();
    let mut stdout_report = None;
    if let Some(p) = &c.json {
        stdout_report = super::json::add(&mut outputs, p, &serde_json::to_string_pretty(&report.to_json())?)?;
    }
    if let Some(p) = &c.junit {
        outputs.add(p, report.to_junit().as_bytes())?;
    }
    outputs.commit()?;
    if remove {
        let _ = std::fs::remove_dir_all(&opts.work_dir);
    } else {
        eprintln!("fba: outputs kept in {}", opts.work_dir.display());
    }
    match stdout_report {
        Some(json) => super::stdout::write_or_exit(&json),
        None => super::stdout::write_or_exit(&report.to_text()),
    }
    Ok(if report.all_pass() { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

fn display(p: &Path) -> String {
    p.display().to_string()
}

/// Run `fba conformance`.
pub fn run(a: ConformanceArgs, limits: &super::limits::InputLimits) -> Result<ExitCode, Box<dyn std::error::Error>> {
    match a.side {
        Side::Decoder(d) => {
            let template = match Template::parse(&d.common.run) {
                Ok(t) => t,
                Err(e) => return Ok(usage_error(e)),
            };
            let dir = match suite_dir(d.suite) {
                Ok(p) => p,
                Err(e) => return Ok(usage_error(e)),
            };
            let streams = match conformance::load_streams(&dir) {
                Ok(s) => s,
                Err(e) => return Ok(usage_error(e)),
            };
            let (opts, remove) = match options(&d.common, d.tolerance, limits) {
                Ok(o) => o,
                Err(e) => return Ok(usage_error(e)),
            };
            let results = conformance::check_decoder(&streams, &template, &opts);
            let report = Report { kind: "decoder", suite: display(&dir), command: d.common.run.clone(), results };
            finish(&report, &d.common, &opts, remove)
        }
        Side::Encoder(e) => {
            let template = match Template::parse(&e.common.run) {
                Ok(t) => t,
                Err(err) => return Ok(usage_error(err)),
            };
            let dir = match suite_dir(e.inputs) {
                Ok(p) => p,
                Err(err) => return Ok(usage_error(err)),
            };
            let inputs = match conformance::load_inputs(&dir) {
                Ok(s) => s,
                Err(err) => return Ok(usage_error(err)),
            };
            let (opts, remove) = match options(&e.common, 0, limits) {
                Ok(o) => o,
                Err(err) => return Ok(usage_error(err)),
            };
            let results = conformance::check_encoder(&inputs, &template, &opts);
            let report = Report { kind: "encoder", suite: display(&dir), command: e.common.run.clone(), results };
            finish(&report, &e.common, &opts, remove)
        }
    }
}
