//! `fba dump IN.fba [--json FILE]`: the decoder's syntax trace ([`crate::bitstream::dump`]).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::bitstream::{self, DecoderOptions};

/// Arguments of `fba dump`.
#[derive(Debug, Args)]
pub struct DumpArgs {
    /// Input `.fba` stream.
    pub input: PathBuf,
    /// Write the report as JSON to FILE (`-`: stdout, in place of the text).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

/// Run `fba dump`; exit status 1 when the stream has an error (the trace up to it is printed).
pub fn run(a: DumpArgs) -> Result<ExitCode, Box<dyn std::error::Error>> {
    let bytes = crate::io::read_file(&a.input)?;
    let out = bitstream::decode(&bytes, &DecoderOptions { trace: true, ..DecoderOptions::default() });
    if let Some(j) = &a.json {
        super::json::write(j, &serde_json::to_string_pretty(&bitstream::dump::to_json(&out))?)?;
    }
    if super::json::text_wanted(a.json.as_deref()) {
        print_stdout(&bitstream::dump::to_text(&out))?;
    }
    Ok(if out.error.is_some() { ExitCode::from(1) } else { ExitCode::SUCCESS })
}

/// Write to stdout; a closed pipe (`fba dump x | head`) is not an error.
pub fn print_stdout(text: &str) -> std::io::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other,
    }
}
