//! Closed-loop expression fidelity (`fba eval-synthesis`, issue 18): render an avatar with
//! known FAPs ([`set`], [`scene`]), estimate the FAPs from each render against the neutral
//! render with the photo pipeline ([`run`]), and compare per FAP ([`report`]).
//!
//! This module sits above `render` and `estimate` and uses both.

pub mod oracle;
pub mod report;
pub mod run;
pub mod scene;
pub mod set;

pub use report::{Report, Summary};
pub use run::{evaluate, EvalOptions, PointSource};
pub use set::Case;

/// What can go wrong in an evaluation.
#[derive(Debug, thiserror::Error)]
pub enum SynthesisError {
    /// A set file breaks the format (`docs/synthesis-eval.md`).
    #[error("{file}:{line}: {rule}")]
    Set {
        /// The set file.
        file: String,
        /// Line (1-based; 0 = the whole file).
        line: usize,
        /// The rule broken.
        rule: String,
    },
    /// Rendering a case failed.
    #[error("rendering: {0}")]
    Render(#[from] crate::render::play::PlayError),
    /// The neutral render could not be located: nothing can be estimated.
    #[error("the neutral render: {0}")]
    Neutral(String),
    /// Reading or writing a file.
    #[error(transparent)]
    Io(#[from] crate::io::IoError),
}
