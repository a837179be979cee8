//! Photo to FAPs: the seed paper's pipeline (`shared/seed/`, §3-4, eq. 1-7, Table I), made
//! automatic.
//!
//! ```text
//! photo --detect (BlazeFace)--> face box + 6 keypoints
//!       --mesh (Face Mesh)----> 468 landmarks (+ head pose)
//!       --iris----------------> pupils 3.5/3.6, iris radius
//!       --seed (optional)-----> brow / eye / mouth contours refine the points (paper §3.E)
//!       --feature_map---------> MPEG-4 feature points (image pixels)
//!       --register (eq. 1-3)--> points in the neutral frame
//!       --faps (eq. 4-7)------> FapFrame
//! ```
//!
//! Every stage is usable alone: [`detect::FaceDetector`], [`mesh::FaceMesh`],
//! [`iris::IrisModel`], [`seed::locate_regions`], [`register::register`],
//! [`faps::compute_frame`]. [`Estimator`] chains them; [`points::PointsFile`] is the JSON
//! form of located points (written by the tool, accepted back with `--points`).

pub mod annotations;
pub mod brows;
pub mod canonical;
pub mod chin;
pub mod contour;
pub mod detect;
pub mod eval;
pub mod faps;
pub mod feature_map;
pub mod gaze;
pub mod geometry;
pub mod inputs;
pub mod iris;
pub mod lids;
pub mod lips;
pub mod mesh;
pub mod model;
pub mod mouth;
pub mod overlay;
pub mod pipeline;
pub mod points;
pub mod refine;
pub mod register;
pub mod seed;
pub mod sequence;

pub use geometry::{Point, Rect};
pub use pipeline::{Estimator, EstimatorOptions, Located, Method};
pub use points::{FeaturePoints, PhotoPoints, PointsFile};

use std::path::PathBuf;

/// Everything that can go wrong while estimating, split by who is at fault.
#[derive(Debug, thiserror::Error)]
pub enum EstimateError {
    /// A photo could not be read or decoded (bad input).
    #[error("{path}: cannot read photo: {reason}")]
    Photo {
        /// The photo.
        path: PathBuf,
        /// Decoder or OS message.
        reason: String,
    },
    /// No face was found (bad input for this photo).
    #[error("no face found{}", region_note(.region))]
    NoFace {
        /// The search region, when the search was restricted.
        region: Option<Rect>,
    },
    /// A model file could not be loaded or run (installation problem).
    #[error("model {name}: {reason}")]
    Model {
        /// Which model.
        name: &'static str,
        /// tract's message.
        reason: String,
    },
    /// A model output did not have the expected size (wrong model file).
    #[error("model {name}: output has {got} values, expected {expected}")]
    ModelOutput {
        /// Which model.
        name: &'static str,
        /// Values received.
        got: usize,
        /// Values expected.
        expected: usize,
    },
    /// A feature point needed by a computation is missing.
    #[error("feature point {point} is missing ({needed_for})")]
    MissingPoint {
        /// The point.
        point: crate::fap::FeaturePointId,
        /// What needed it.
        needed_for: &'static str,
    },
    /// A geometric computation is degenerate (coincident reference points, zero unit ...).
    #[error("degenerate geometry: {0}")]
    Degenerate(String),
    /// The FAP units could not be measured on the neutral face.
    #[error("neutral face: {0}")]
    Fapu(#[from] crate::fap::FapuError),
    /// A points file is malformed.
    #[error("{path}: {reason}")]
    PointsFile {
        /// The file.
        path: PathBuf,
        /// What is wrong (serde's message carries line and column).
        reason: String,
    },
    /// An I/O failure.
    #[error(transparent)]
    Io(#[from] crate::io::IoError),
}

fn region_note(region: &Option<Rect>) -> String {
    match region {
        Some(r) => format!(" in region x {:.0}..{:.0}, y {:.0}..{:.0}", r.x0, r.x1, r.y0, r.y1),
        None => String::new(),
    }
}

/// Decode a photo from a file into RGB8, naming the file on error.
pub fn read_photo(path: &std::path::Path) -> Result<image::RgbImage, EstimateError> {
    let bytes = crate::io::read_file(path)?;
    let img = image::load_from_memory(&bytes)
        .map_err(|e| EstimateError::Photo { path: path.to_path_buf(), reason: e.to_string() })?;
    Ok(img.to_rgb8())
}
