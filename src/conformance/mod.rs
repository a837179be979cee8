//! The conformance kit (`fba conformance decoder|encoder`, `fba vectors generate`): run a
//! user's decoder or encoder over a complete suite and say, per stream, where it departs from
//! the standard.
//!
//! Files, one sub-job each:
//! - [`suite`]: suite folders, the manifest (features, sha256, included folders);
//! - [`command`]: the command template (quoted words, placeholders, optional groups; no shell)
//!   and the child process runner with timeout and kill;
//! - [`decoder`]: the decoder check (expected output vs what the command wrote, [`diff`]);
//! - [`encoder`]: the encoder check (strict decoding, quantisation bound, bitrate);
//! - [`features`]: the syntax features a stream exercises, from its trace;
//! - [`report`]: verdicts, summary, feature coverage, JSON and JUnit XML;
//! - [`generate`] + [`cases`]: the reproducible generated suite; [`sha256`].

pub mod cases;
pub mod command;
pub mod decoder;
pub mod diff;
pub mod encoder;
pub mod features;
pub mod generate;
pub mod report;
pub mod sha256;
pub mod suite;

use std::path::PathBuf;
use std::time::Duration;

pub use command::{Exit, Template, TemplateError};
pub use decoder::check_decoder;
pub use diff::Difference;
pub use encoder::check_encoder;
pub use report::{Report, StreamResult, Verdict};
pub use suite::{bundled_suite_dir, load_inputs, load_streams, SuiteError};

/// How the user's command is run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOptions {
    /// Time limit of one run.
    pub timeout: Duration,
    /// Runs in parallel (at least 1).
    pub jobs: usize,
    /// Largest value difference accepted (decoder check).
    pub tolerance: u64,
    /// Working folder: one sub-folder per stream, where the outputs go.
    pub work_dir: PathBuf,
    /// Size bounds of the `.fap` / `.bap` files read (expected outputs and the command's).
    pub limits: crate::fap::text::ReadLimits,
}

/// `f` over `items` with `jobs` worker threads, results in item order.
fn parallel<T: Sync, R: Send>(items: &[T], jobs: usize, f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    use rayon::prelude::*;
    match rayon::ThreadPoolBuilder::new().num_threads(jobs.max(1)).build() {
        Ok(pool) => pool.install(|| items.par_iter().map(&f).collect()),
        Err(_) => items.iter().map(f).collect(),
    }
}
