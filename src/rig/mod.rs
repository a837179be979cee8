//! `fba rig`: FaceDefTables for any head from its MPEG-4 feature points.
//!
//! Input: the neutral head as geometries (skin plus optional eye, teeth, tongue and mouth
//! meshes) and a [`points::PointsFile`]. Output: an [`crate::face::Avatar`] with a head Transform centred at
//! 7.1, one Transform per eyeball centred at its centre, the 84 feature points, and one
//! FaceDefTable per rigged FAP, plus a [`report::RigReport`].
//!
//! Semantics (vrml-face-nodes.md §3.1): a FaceDefMesh displacement is the slope dP/dF on its
//! interval, in the mesh's local units per FAP unit; the engine multiplies by the FAPU size.
//! Every translational FAP therefore gets slope = its unit direction at its feature point
//! (weight 1), so F units move the point by F x FAPU along the standard direction (§4.4).
//! Rotational FAPs (eyelids over the eyeball, the jaw) sample the rotation at several interval
//! borders chosen so that the feature point's component along the standard direction is
//! exactly F x FAPU at every border (and, being linear in between, at every F).

pub mod build;
pub mod highlevel;
pub mod human;
pub mod io;
pub mod motion;
pub mod points;
pub mod regions;
pub mod report;
pub mod sample;

pub use build::{rig, RigOutput};
pub use points::{parse_points, PartRole, PointsFile, RigSetup};
pub use regions::{FaceFrame, Region};
pub use report::RigReport;

/// Rig failure.
#[derive(Debug, thiserror::Error)]
pub enum RigError {
    /// The points JSON is malformed.
    #[error("points file, line {line}: {message}")]
    Points {
        /// 1-based line.
        line: usize,
        /// What serde said.
        message: String,
    },
    /// The points or meshes do not allow rigging (missing required point, unknown mesh...).
    #[error("cannot rig: {0}")]
    Setup(String),
    /// An input mesh could not be read.
    #[error(transparent)]
    Obj(#[from] crate::face::obj::ObjError),
    /// A VRML head could not be loaded.
    #[error(transparent)]
    Load(#[from] crate::face::load::LoadError),
    /// A file could not be read or written.
    #[error(transparent)]
    Io(#[from] crate::io::IoError),
}
