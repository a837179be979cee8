//! The body of MPEG-4 Body Animation: an H-Anim skeleton ([`Body`]: joints, centres, rest
//! orientations, skin weights), read from and written to VRML97 H-Anim 1.1 PROTO instances,
//! and BAP values turned into joint rotations and transforms ([`pose`]).
//!
//! `shared/spec/bap-semantics.md` is the reference: §2 (frame, signs, composition order),
//! §3 (the BAP table, [`axes`]), §5 (hierarchy), §6.1 (PROTO interfaces), §7 (skinning).
//! The skinning of meshes by these transforms is the engine's (`animate::body`).

pub mod axes;
pub mod load;
pub mod model;
pub mod pose;
pub mod track;
pub mod write;

pub use load::body_from_scene;
pub use model::{Body, Joint, JointId};
pub use pose::{BapMap, Conventions, SkeletonPose};
pub use track::BapTrack;

/// Why a body could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum BodyError {
    /// A Humanoid, Joint or skin entry breaks a rule: the node (DEF name or type), the byte
    /// offset of the node in the parsed text when known, the rule.
    #[error("{}{node}: {rule}", offset.map(|o| format!("byte {o}: ")).unwrap_or_default())]
    Invalid {
        /// Byte offset of the node.
        offset: Option<usize>,
        /// Which node.
        node: String,
        /// The rule broken.
        rule: String,
    },
}
