//! The FAP model: the standard's tables, FAPU, frames and sequences, and the ASCII
//! `.fap` / `.epf` files.

pub mod fapu;
pub mod file;
pub mod frame;
pub mod ops;
pub mod stats;
pub mod tables;
pub mod text;

pub use fapu::{Fapu, FapuError};
pub use file::{parse_fap, read_fap_file, write_fap, write_fap_file, Dialect, FapFile, FapFileError};
pub use frame::{ExpressionParams, FapFrame, FapSequence, VisemeParams};
pub use tables::{fp, FapInfo, FapUnit, FeaturePointId, FAPS, FEATURE_POINTS, NUM_FAPS, NUM_FEATURE_POINTS};
