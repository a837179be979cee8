//! `fba compare A B`: compare two `.fap` or two `.bap` files. Exit status 0 when they agree
//! within the tolerance, 1 when they do not, 2 on error.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;

use crate::bap::file::read_bap_file_with;
use crate::fap::file::read_fap_file_with;
use crate::stream::compare::{compare_baps, compare_faps, Comparison};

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

/// `fba compare` arguments.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// First file (`.fap` or `.bap`).
    pub a: PathBuf,
    /// Second file (same kind).
    pub b: PathBuf,
    /// Largest absolute value difference accepted.
    #[arg(long, default_value_t = 0)]
    pub tolerance: u64,
    /// Write the report as JSON to FILE (`-`: stdout, in place of the text).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

fn is_bap(p: &Path) -> bool {
    p.extension().is_some_and(|e| e.eq_ignore_ascii_case("bap"))
}

fn load(args: &CompareArgs, limits: &super::limits::InputLimits) -> Result<Comparison, Box<dyn std::error::Error>> {
    let o = limits.read_options();
    match (is_bap(&args.a), is_bap(&args.b)) {
        (true, true) => {
            Ok(compare_baps(&read_bap_file_with(&args.a, &o)?.sequence, &read_bap_file_with(&args.b, &o)?.sequence))
        }
        (false, false) => {
            Ok(compare_faps(&read_fap_file_with(&args.a, &o)?.sequence, &read_fap_file_with(&args.b, &o)?.sequence))
        }
        _ => Err("cannot compare a .bap file with a .fap file".into()),
    }
}

/// Run `fba compare`.
pub fn run(args: CompareArgs, limits: &super::limits::InputLimits) -> Result<ExitCode, Box<dyn std::error::Error>> {
    let c = match load(&args, limits) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("fba: error: {e}");
            return Ok(ExitCode::from(2));
        }
    };
    let ok = c.within(args.tolerance);
    let mut out = String::new();
    if let Some(j) = &args.json {
        let v = serde_json::json!({ "within_tolerance": ok, "tolerance": args.tolerance, "comparison": c });
        super::json::write(j, &serde_json::to_string_pretty(&v)?)?;
    }
    if super::json::text_wanted(args.json.as_deref()) {
        outln!(out, "{} {} vs {}", c.kind, args.a.display(), args.b.display());
        outln!(out, "frames        {} vs {}", c.frames.0, c.frames.1);
        outln!(out, "frame rates   {} vs {}", c.frame_rates.0, c.frame_rates.1);
        outln!(out, "number diffs  {}", c.frame_number_mismatches);
        match c.first_mask_mismatch {
            Some((f, p)) => {
                outln!(out, "mask diffs    {} frames, first at frame {f} ({} {p})", c.mask_mismatch_frames, c.kind)
            }
            None => outln!(out, "mask diffs    0"),
        }
        outln!(out, "max |diff|    {}", c.max_abs_diff);
        match c.first_differing_frame {
            Some(f) => outln!(out, "first diff    frame {f}"),
            None => outln!(out, "first diff    none"),
        }
        for p in c.worst(10) {
            outln!(
                out,
                "  {} {:>3}: max {:>6} mean {:>9.3} over {} frames, {} mask mismatches",
                c.kind,
                p.number,
                p.max_abs_diff,
                p.mean_abs_diff,
                p.compared,
                p.mask_mismatches
            );
        }
        outln!(out, "{}", if ok { "within tolerance" } else { "NOT within tolerance" });
    }
    flush_out(&out);
    Ok(if ok { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
