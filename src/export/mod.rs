//! Files other tools can load: glTF 2.0 binary with morph-target animation ([`gltf`]) and
//! VRML97 with CoordinateInterpolators ([`vrml_anim`]).

pub mod gltf;
pub mod gltf_skin;
pub mod vrml_anim;
pub mod vrml_body;

use glam::Vec3;

use crate::face::Pose;
use crate::face::TimedPose;
use crate::io::IoError;

/// Why an export failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExportError {
    /// File system failure.
    #[error(transparent)]
    Io(#[from] IoError),
    /// JSON serialisation failed (not expected for our own values).
    #[error("cannot serialise glTF JSON: {0}")]
    Json(#[source] serde_json::Error),
    /// Frame times must increase strictly.
    #[error("frame {index}: animation times must increase strictly")]
    BadTimes {
        /// Frame index.
        index: usize,
    },
    /// The output would exceed the format's size limit.
    #[error("output of {bytes} bytes exceeds the format's 4 GiB limit; export fewer frames (--max-targets) or a shorter stream")]
    TooLarge {
        /// Size it would have.
        bytes: u64,
    },
    /// The H-Anim body could not be written.
    #[error(transparent)]
    Body(#[from] crate::body::BodyError),
    /// The output name says no format we export.
    #[error("{0}: unknown export format: use .glb or .wrl")]
    UnknownFormat(std::path::PathBuf),
}

/// `BadTimes` at the first frame whose time does not exceed its predecessor's.
fn check_times(frames: &[TimedPose]) -> Result<(), ExportError> {
    for (i, (a, b)) in frames.iter().zip(frames.iter().skip(1)).enumerate() {
        if !(b.time > a.time) {
            return Err(ExportError::BadTimes { index: i + 1 });
        }
    }
    Ok(())
}

/// Indices of the neutral pose's meshes that some frame moves.
fn moving_meshes(neutral: &Pose, frames: &[TimedPose]) -> Vec<usize> {
    neutral
        .meshes
        .iter()
        .enumerate()
        .filter(|(m, nm)| frames.iter().any(|f| f.pose.meshes.get(*m).is_some_and(|pm| pm.positions != nm.positions)))
        .map(|(m, _)| m)
        .collect()
}

/// Per frame: the positions of the `moving` meshes, one after the other, with the neutral
/// position wherever the frame has none.
fn joint_frames(neutral: &Pose, frames: &[TimedPose], moving: &[usize]) -> Vec<Vec<Vec3>> {
    frames
        .iter()
        .map(|f| {
            moving
                .iter()
                .flat_map(|&m| {
                    let base = neutral.meshes.get(m).map(|nm| nm.positions.as_slice()).unwrap_or(&[]);
                    let cur = f.pose.meshes.get(m).map(|pm| pm.positions.as_slice()).unwrap_or(&[]);
                    base.iter().enumerate().map(move |(v, &b)| cur.get(v).copied().unwrap_or(b))
                })
                .collect()
        })
        .collect()
}
