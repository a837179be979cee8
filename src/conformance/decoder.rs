//! The decoder check: run the user's decoder on every stream of a suite and compare what it
//! wrote with the expected output (frame count, frame numbers, masks, every value).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::command::{self, Exit, Template};
use super::diff::{first_bap_difference, first_fap_difference, Difference};
use super::features::features_of;
use super::report::{StreamResult, Verdict};
use super::suite::SuiteStream;
use super::RunOptions;
use crate::bap::file::read_bap_file_with;
use crate::bitstream::{decode, DecodeOutput, DecoderOptions};
use crate::fap::file::{read_fap_file_with, ReadOptions};

/// Run the decoder check over `streams` (in parallel with `opts.jobs` workers).
pub fn check_decoder(streams: &[SuiteStream], template: &Template, opts: &RunOptions) -> Vec<StreamResult> {
    super::parallel(streams, opts.jobs, |s| check_stream(s, template, opts))
}

/// Bit offset of the `index`-th frame of a part (`mask` 1 = FAPs, 2 = BAPs).
fn bit_offset(ours: &DecodeOutput, mask: u8, index: usize) -> Option<u64> {
    ours.frames.iter().filter(|f| f.object_mask & mask != 0).nth(index).map(|f| f.bit_offset)
}

/// A path as a command argument.
pub(crate) fn arg(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

fn check_stream(s: &SuiteStream, template: &Template, opts: &RunOptions) -> StreamResult {
    let bytes = std::fs::read(&s.fba).unwrap_or_default();
    let ours = decode(&bytes, &DecoderOptions { trace: true, resync: false, ..DecoderOptions::default() });
    let features = s.features.clone().unwrap_or_else(|| features_of(&ours).into_iter().collect());
    let fail = |v: Verdict, secs: f64, argv: Vec<String>| StreamResult::new(&s.name, v, features.clone(), secs, argv);
    let dir = opts.work_dir.join(&s.name);
    if let Err(e) = std::fs::create_dir_all(&dir) {
        let exit = Exit::SpawnFailed { error: format!("creating {}: {e}", dir.display()) };
        return fail(Verdict::Command { exit, stderr_tail: String::new() }, 0.0, Vec::new());
    }
    let fap_out = dir.join(format!("{}.fap", s.name));
    let bap_out = dir.join(format!("{}.bap", s.name));
    let fba = s.fba.canonicalize().unwrap_or_else(|_| s.fba.clone());
    let out = if s.expected_fap.is_some() { &fap_out } else { &bap_out };
    let values: BTreeMap<&str, String> = [
        ("in", arg(&fba)),
        ("out", arg(out)),
        ("fap", arg(&fap_out)),
        ("bap", arg(&bap_out)),
        ("name", s.name.clone()),
        ("dir", arg(&dir)),
    ]
    .into_iter()
    .collect();
    let argv = match template.expand(&values) {
        Ok(a) => a,
        Err(e) => {
            let exit = Exit::SpawnFailed { error: e.to_string() };
            return fail(Verdict::Command { exit, stderr_tail: String::new() }, 0.0, Vec::new());
        }
    };
    let run = command::run(&argv, &dir, opts.timeout);
    let verdict = match run.exit {
        Exit::Success => compare_outputs(s, &fap_out, &bap_out, &ours, opts),
        exit => Verdict::Command { exit, stderr_tail: run.stderr_tail.clone() },
    };
    fail(verdict, run.seconds, run.argv)
}

/// Compare each expected part with the file the decoder wrote.
fn compare_outputs(s: &SuiteStream, fap_out: &Path, bap_out: &Path, ours: &DecodeOutput, opts: &RunOptions) -> Verdict {
    let tol = opts.tolerance;
    let read = ReadOptions { limits: opts.limits, ..ReadOptions::default() };
    let missing = |p: &Path| Verdict::MissingOutput { path: p.display().to_string() };
    let unreadable = |p: &Path, e: String| Verdict::Unreadable { path: p.display().to_string(), error: e };
    let with_offset = |mut d: Difference, mask: u8| {
        d.bit_offset = bit_offset(ours, mask, d.frame);
        Verdict::Differs { difference: d }
    };
    if let Some(expected) = &s.expected_fap {
        if !fap_out.exists() {
            return missing(fap_out);
        }
        let e = match read_fap_file_with(expected, &read) {
            Ok(f) => f.sequence,
            Err(err) => return unreadable(expected, format!("(expected output) {err}")),
        };
        let g = match read_fap_file_with(fap_out, &read) {
            Ok(f) => f.sequence,
            Err(err) => return unreadable(fap_out, err.to_string()),
        };
        if let Some(d) = first_fap_difference(&e, &g, tol) {
            return with_offset(d, 1);
        }
    }
    if let Some(expected) = &s.expected_bap {
        if !bap_out.exists() {
            return missing(bap_out);
        }
        let e = match read_bap_file_with(expected, &read) {
            Ok(f) => f.sequence,
            Err(err) => return unreadable(expected, format!("(expected output) {err}")),
        };
        let g = match read_bap_file_with(bap_out, &read) {
            Ok(f) => f.sequence,
            Err(err) => return unreadable(bap_out, err.to_string()),
        };
        if let Some(d) = first_bap_difference(&e, &g, tol) {
            return with_offset(d, 2);
        }
    }
    Verdict::Pass
}

/// Where the decoder's outputs of a stream go (for documentation and tests).
pub fn output_paths(work_dir: &Path, name: &str) -> (PathBuf, PathBuf) {
    let dir = work_dir.join(name);
    (dir.join(format!("{name}.fap")), dir.join(format!("{name}.bap")))
}
