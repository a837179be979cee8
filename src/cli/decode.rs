//! `fba decode IN.fba [-o OUT.fap] [--bap OUT.bap] [--json FILE]`: argument conversion only; the work is
//! [`crate::bitstream::decode()`].

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::bitstream::{self, DecoderOptions, Rewind};

/// Arguments of `fba decode`.
#[derive(Debug, Args)]
pub struct DecodeArgs {
    /// Input `.fba` stream.
    pub input: PathBuf,
    /// Output `.fap` file; stdout when omitted (and --json does not take stdout).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Write the body part (BAPs) to this `.bap` file.
    #[arg(long)]
    pub bap: Option<PathBuf>,
    /// Write the decode report (frames with metadata, warnings, errors, resynchronisations) as
    /// JSON to FILE (`-`: stdout, in place of the `.fap` text).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Fail at the first error (no resynchronisation at the next plane start code + I frame)
    /// and reject what the visage decoder tolerates (wrong marker and stuffing bits).
    #[arg(long)]
    pub strict: bool,
    /// Corrected segment-end rewind for streams hit by VQ-14 (not visage behaviour).
    #[arg(long)]
    pub tolerant_rewind: bool,
    /// On a damaged stream, still write the frames that decoded (and exit 1). Without it a
    /// failing run writes nothing and leaves an existing output untouched.
    #[arg(long)]
    pub salvage: bool,
    /// Stop after this many frames.
    #[arg(long, default_value_t = 1_000_000)]
    pub max_frames: usize,
}

/// Run `fba decode`. Frames decoded before an error are still written; the exit status is 1.
pub fn run(a: DecodeArgs) -> Result<ExitCode, Box<dyn std::error::Error>> {
    let bytes = crate::io::read_file(&a.input)?;
    let opts = DecoderOptions {
        strict: a.strict,
        resync: !a.strict,
        rewind: if a.tolerant_rewind { Rewind::Tolerant } else { Rewind::Visage },
        max_frames: a.max_frames,
        ..DecoderOptions::default()
    };
    let mut out = bitstream::decode(&bytes, &opts);
    out.sequence.name = a.input.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    out.body.name.clone_from(&out.sequence.name);
    // Output safety (issue 10): a run with an error or a resynchronisation writes nothing
    // unless --salvage asks for the frames that did decode.
    let failed = out.error.is_some() || !out.resyncs.is_empty();
    let write = !failed || (a.salvage && !out.frames.is_empty());
    // The FAP (or JSON) and BAP outputs are written together: both or neither.
    let mut outputs = crate::io::OutputSet::new();
    if let Some(p) = a.bap.as_ref().filter(|_| write) {
        outputs.add(p, crate::bap::file::write_bap(&out.body).as_bytes())?;
    } else if a.bap.is_none() && !out.body.frames.is_empty() {
        eprintln!(
            "fba: warning: the stream has BAPs ({} frames); write them with --bap OUT.bap",
            out.body.frames.len()
        );
    }
    let has_faps = !out.sequence.frames.is_empty() || out.body.frames.is_empty();
    let mut stdout_report = None;
    if let Some(j) = a.json.as_ref().filter(|j| write || super::json::is_stdout(j)) {
        let v = serde_json::json!({
            "sequence": out.sequence,
            "body": out.body,
            "frames": out.frames,
            "warnings": out.warnings,
            "error": out.error.as_ref().map(|e| e.to_string()),
            "resyncs": out.resyncs,
        });
        stdout_report = super::json::add(&mut outputs, j, &serde_json::to_string_pretty(&v)?)?;
    }
    match &a.output {
        Some(_) if !write => {}
        Some(p) => outputs.add(p, crate::fap::file::write_fap(&out.sequence).as_bytes())?,
        None if has_faps && super::json::text_wanted(a.json.as_deref()) => {
            super::dump::print_stdout(&crate::fap::file::write_fap(&out.sequence))?
        }
        None => {}
    }
    outputs.commit()?;
    if let Some(r) = stdout_report {
        super::dump::print_stdout(&r)?;
    }
    for w in &out.warnings {
        eprintln!("fba: warning: {}: {w}", a.input.display());
    }
    for r in &out.resyncs {
        eprintln!(
            "fba: error: {}: {}; resynchronised at the plane start code at bit {}, at least {} frame(s) lost",
            a.input.display(),
            r.error,
            r.resumed_at,
            r.frames_lost
        );
    }
    if failed && !write && a.output.is_some() {
        eprintln!("fba: {} frames decoded; nothing written (--salvage writes them)", out.frames.len());
    }
    match out.error {
        None if !out.resyncs.is_empty() => Ok(ExitCode::from(1)),
        Some(e) => {
            eprintln!("fba: error: {}: {e} ({} frames decoded before it)", a.input.display(), out.frames.len());
            Ok(ExitCode::from(1))
        }
        None => Ok(ExitCode::SUCCESS),
    }
}
