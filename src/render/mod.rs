//! Headless rendering of a posed avatar: a software rasteriser ([`raster`]), automatic face
//! framing ([`camera`]), textures ([`texture`]), frame sinks for PNG / PNG folders / GIF /
//! MP4 ([`output`]) and the frame loop that ties them together ([`play`]).
//!
//! The library draws no progress bar: long operations take a [`play::Progress`] callback and
//! the command line decides how to show it.

pub mod camera;
pub mod font;
pub mod output;
pub mod play;
pub mod play_body;
pub mod raster;
#[cfg(any(test, feature = "testing"))]
pub mod synthetic;
pub mod texture;

pub use camera::{Camera, View};
pub use output::{FrameSink, OutputError, OutputKind};

pub use raster::{DirectionalLight, Lighting, RenderOptions, Renderer};
pub use texture::{Texture, TextureError};

use glam::Vec3;

use crate::face::{vertex_normals, Avatar, Pose, PosedMesh};

/// Errors of the renderer's configuration (sizes, sampling).
#[derive(Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum RenderError {
    /// The picture size is zero or above the limit.
    #[error("image size {width}x{height} is outside 1x1..={max}x{max}")]
    BadSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// Largest accepted side.
        max: u32,
    },
    /// Supersampling factor outside the supported range.
    #[error("supersampling factor {0} is outside 1..={max}", max = raster::MAX_SUPERSAMPLE)]
    BadSupersample(u32),
    /// Picture size times supersampling needs a sample buffer above the limit.
    #[error("{samples} samples (size x supersampling squared) is above the limit of {max}; lower the size or the supersampling")]
    TooManySamples {
        /// Samples the options need.
        samples: u64,
        /// Largest accepted.
        max: u64,
    },
    /// A "WxH" size string that does not parse.
    #[error("cannot read image size {0:?}: expected WIDTHxHEIGHT, e.g. 640x480")]
    BadSizeSyntax(String),
}

/// Parse "WIDTHxHEIGHT" (e.g. "640x480") into a checked size.
pub fn parse_size(text: &str) -> Result<(u32, u32), RenderError> {
    let bad = || RenderError::BadSizeSyntax(text.to_string());
    let (w, h) = text.trim().split_once(['x', 'X']).ok_or_else(bad)?;
    let width: u32 = w.trim().parse().map_err(|_| bad())?;
    let height: u32 = h.trim().parse().map_err(|_| bad())?;
    raster::check_size(width, height)?;
    Ok((width, height))
}

/// The avatar at rest: every instance's neutral positions through its world matrix, with
/// world-space normals (authored per-vertex normals through the normal matrix when the file
/// gave them, area-weighted normals of the world-space mesh otherwise).
///
/// A mirroring transform (negative determinant) reverses the winding of its triangles, so
/// computed normals are flipped back to point outwards.
pub fn neutral_pose(avatar: &Avatar) -> Pose {
    let mut meshes = Vec::with_capacity(avatar.instances.len());
    for (index, instance) in avatar.instances.iter().enumerate() {
        let Some(geometry) = avatar.geometries.get(instance.geometry) else {
            meshes.push(PosedMesh { instance: index, geometry: instance.geometry, positions: vec![], normals: vec![] });
            continue;
        };
        let world = avatar.world_matrix(instance.parent);
        let positions: Vec<Vec3> = geometry.positions.iter().map(|&p| world.transform_point3(p)).collect();
        let normals = match &geometry.normals {
            Some(authored) if authored.len() == positions.len() => {
                let normal_matrix = glam::Mat3::from_mat4(world).inverse().transpose();
                authored.iter().map(|&n| (normal_matrix * n).try_normalize().unwrap_or(Vec3::Z)).collect()
            }
            _ => {
                let mut n = vertex_normals(&positions, &geometry.triangles);
                if world.determinant() < 0.0 {
                    n.iter_mut().for_each(|v| *v = -*v);
                }
                n
            }
        };
        meshes.push(PosedMesh { instance: index, geometry: instance.geometry, positions, normals });
    }
    Pose { meshes }
}

/// Axis-aligned bounds of every finite vertex of a pose (None when it has none).
pub fn pose_bounds(pose: &Pose) -> Option<(Vec3, Vec3)> {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for p in pose.meshes.iter().flat_map(|m| m.positions.iter()).filter(|p| p.is_finite()) {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    (lo.x <= hi.x).then_some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};

    #[test]
    fn neutral_pose_applies_world_matrix_and_keeps_normals_outward() {
        let mut avatar = synthetic::avatar(&synthetic::Options::default());
        avatar.transforms[0].translation = Vec3::new(1.0, 2.0, 3.0);
        let pose = neutral_pose(&avatar);
        assert_eq!(pose.meshes.len(), avatar.instances.len());
        let head = &pose.meshes[0];
        let geo = &avatar.geometries[0];
        for (p, q) in head.positions.iter().zip(&geo.positions) {
            assert!((*p - (*q + Vec3::new(1.0, 2.0, 3.0))).length() < 1e-5);
        }
        // On a sphere the outward normal is the direction from the centre.
        let centre = Vec3::new(1.0, 2.0, 3.0);
        for (p, n) in head.positions.iter().zip(&head.normals) {
            assert!((*p - centre).normalize().dot(*n) > 0.95);
        }
        // Mirror the head: normals must still point out.
        avatar.transforms[0].scale = Vec3::new(-1.0, 1.0, 1.0);
        avatar.transforms[0].rotation = Quat::IDENTITY;
        let pose = neutral_pose(&avatar);
        for (p, n) in pose.meshes[0].positions.iter().zip(&pose.meshes[0].normals) {
            assert!((*p - centre).normalize().dot(*n) > 0.95);
        }
    }

    #[test]
    fn sizes_parse_and_are_checked() {
        assert_eq!(parse_size("640x480"), Ok((640, 480)));
        assert_eq!(parse_size(" 32X24 "), Ok((32, 24)));
        assert!(matches!(parse_size("640"), Err(RenderError::BadSizeSyntax(_))));
        assert!(matches!(parse_size("0x10"), Err(RenderError::BadSize { .. })));
        assert!(matches!(parse_size("100000x10"), Err(RenderError::BadSize { .. })));
    }
}
