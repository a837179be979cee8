//! The animation engine: a [`crate::face::Pose`] from FAP frames.
//!
//! Pipeline of one frame (vrml-face-nodes.md §3.1: "FIT first, then all FaceDefMesh
//! displacements, then FaceDefTransform updates"):
//!
//! 1. [`FapState`]: the frame's FAP values as reals (so that the [`clock`] can interpolate
//!    between decoded frames), visemes and expressions as per-viseme / per-expression
//!    amplitudes ([`highlevel`]); [`StreamMemory`] carries `viseme_def` / `expression_def`
//!    definitions and the `init_face` base face from frame to frame.
//! 2. Completion of FAPs that were not sent: FIT ([`fit`]), else visage's left/right copy.
//! 3. FaceDefMesh displacements in each mesh's local frame ([`deform`]), superposed.
//! 4. FaceDefTransform updates of the Transform hierarchy ([`transform`]).
//! 5. World-space vertices and normals per mesh instance ([`engine`], normals updated only
//!    around the vertices that moved, [`normals`]); per-corner normals with the
//!    creaseAngle applied on request ([`Engine::corner_normals`]).
//!
//! Every choice the spec leaves open is an [`Options`] field with its default documented.

pub mod body;
pub mod clock;
pub mod deform;
pub mod engine;
pub mod fit;
#[cfg(any(test, feature = "testing"))]
pub mod fixture;
#[doc(hidden)]
pub mod highlevel;
pub mod normals;
pub mod skin;
pub mod state;
pub mod transform;

pub use body::{skin_pose, BodyEngine, SkinScratch};
pub use clock::{Interpolation, Timeline};
pub use deform::{OutOfRange, SignConvention};
pub use engine::{deform_avatar, Engine};
pub use fit::{Fit, FitError};
pub use highlevel::HighLevelMix;
pub use skin::SkinBinding;
pub use state::{Definition, FapState, InitFace, StreamMemory};
pub use transform::{ScaleReading, TransformMode};

use crate::face::{Avatar, Pose};
use crate::fap::FapFrame;

/// When visage's left/right copy (`FAPs::interpolateLR`, bitstream.md §1.8, VQ-11) fills an
/// unsent FAP from its twin.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum LrCopy {
    /// Never.
    Off,
    /// Only for FAPs of groups whose fap_mask_type is 2 ("the decoder interpolates",
    /// bitstream.md §1.4) and that the FIT did not compute. Default.
    #[default]
    MaskType2,
    /// For every unsent FAP the FIT did not compute (visage-identical output).
    Always,
}

/// Which unsent FAPs the FIT computes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum FitScope {
    /// Every FAP not sent in the frame (vrml-face-nodes.md §1.1: "missing FAPs are computed
    /// from sent FAPs"). Default.
    #[default]
    AllUnsent,
    /// Only FAPs of groups with fap_mask_type 2.
    MaskType2Only,
    /// Ignore the avatar's FIT.
    Off,
}

/// Every switchable choice of the engine. `Options::default()` is the project's reading of
/// the standard.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Options {
    /// FaceDefMesh sign convention on the negative side (§3.1).
    pub sign: SignConvention,
    /// FAP values outside the interval borders (§3.1).
    pub out_of_range: OutOfRange,
    /// FaceDefTransform value replaces or composes with the authored field (§1.5).
    pub transform_mode: TransformMode,
    /// scaleDef as an offset from 1 or as a factor (§1.5).
    pub scale_reading: ScaleReading,
    /// How FAPs 1 / 2 combine with low-level FAPs of the same frame (§3.2).
    pub high_level: HighLevelMix,
    /// FIT completion scope (§1.6, §3.3).
    pub fit_scope: FitScope,
    /// Left/right copy fallback (bitstream.md §1.8).
    pub lr_copy: LrCopy,
    /// What FAP 2's `init_face` flag does (vrml-face-nodes.md §1.9, open point 1.9).
    #[serde(default)]
    pub init_face: InitFace,
}

/// Why an avatar cannot be animated or a sequence played. Every variant names the table /
/// node concerned; all are faults of the input avatar or sequence except where said.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnimateError {
    /// A table needs a FAP unit the avatar's feature points do not define.
    #[error(
        "FaceDefTables #{table} ({fap}): needs the {unit} unit but the avatar has no FAPU (feature points missing)"
    )]
    MissingFapu {
        /// Index in `Avatar::tables`.
        table: usize,
        /// FAP label.
        fap: String,
        /// Unit name.
        unit: &'static str,
    },
    /// A FaceDefTables entry breaks a rule of vrml-face-nodes.md §1.3-§1.5.
    #[error("FaceDefTables #{table} (fapID {fap_id}){part}: {rule}")]
    BadTable {
        /// Index in `Avatar::tables`.
        table: usize,
        /// Its fapID.
        fap_id: u8,
        /// Which FaceDefMesh / FaceDefTransform (" faceDefMesh #2"), or empty.
        part: String,
        /// The rule broken.
        rule: String,
    },
    /// A mesh instance refers to a geometry or transform that does not exist.
    #[error("mesh instance #{instance}: {rule}")]
    BadInstance {
        /// Index in `Avatar::instances`.
        instance: usize,
        /// The rule broken.
        rule: String,
    },
    /// A geometry is inconsistent (bad triangle indices).
    #[error("geometry #{geometry}: {rule}")]
    BadGeometry {
        /// Index in `Avatar::geometries`.
        geometry: usize,
        /// The rule broken.
        rule: String,
    },
    /// The Transform hierarchy has a cycle or a dangling parent.
    #[error("Transform #{transform}: {rule}")]
    BadTransform {
        /// Index in `Avatar::transforms`.
        transform: usize,
        /// The rule broken.
        rule: String,
    },
    /// The FIT is malformed.
    #[error(transparent)]
    Fit(#[from] FitError),
    /// A sequence cannot be timed.
    #[error("sequence {name:?}: {rule}")]
    BadSequence {
        /// Sequence name.
        name: String,
        /// The rule broken.
        rule: String,
    },
    /// An engine was asked to work on an avatar it was not prepared from (caller's fault).
    #[error("{0}")]
    Mismatch(String),
    /// A size limit of the engine was reached (not a fault of the standard's data model).
    #[error("limit reached: {0}")]
    Limit(String),
    /// The H-Anim body does not fit the avatar (a skin Shape it lacks, an index beyond the
    /// skin) or breaks a rule of its own.
    #[error("H-Anim joint {joint}: {rule}")]
    BadBody {
        /// Joint (or Humanoid) concerned.
        joint: String,
        /// The rule broken.
        rule: String,
    },
}

impl Avatar {
    /// Pose the avatar for one frame with the default [`Options`]. Prepares an [`Engine`]
    /// each call: keep an `Engine` to pose many frames.
    pub fn pose(&self, frame: &FapFrame) -> Result<Pose, AnimateError> {
        let mut engine = Engine::new(self)?;
        Ok(engine.pose(frame))
    }
}
