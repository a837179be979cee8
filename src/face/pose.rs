//! A posed avatar: world-space vertex buffers, what the renderer and exporters consume.

use glam::Vec3;

use super::model::GeometryId;

/// World-space vertices and normals of one mesh instance.
#[derive(Clone, Debug, PartialEq)]
pub struct PosedMesh {
    /// Index into `Avatar::instances`.
    pub instance: usize,
    /// Geometry drawn (for triangles, UVs and material).
    pub geometry: GeometryId,
    /// World-space positions, parallel to the geometry's positions.
    pub positions: Vec<Vec3>,
    /// World-space unit normals, parallel to `positions`.
    pub normals: Vec<Vec3>,
}

/// All mesh instances of an avatar in one pose.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Pose {
    /// One entry per `Avatar::instances` entry, same order.
    pub meshes: Vec<PosedMesh>,
}

/// Area-weighted vertex normals of a triangle mesh (zero-area triangles ignored;
/// isolated vertices get +z).
pub fn vertex_normals(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let mut acc = vec![Vec3::ZERO; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| i as usize);
        let (Some(&pa), Some(&pb), Some(&pc)) = (positions.get(a), positions.get(b), positions.get(c)) else {
            continue;
        };
        let n = (pb - pa).cross(pc - pa);
        for i in [a, b, c] {
            if let Some(s) = acc.get_mut(i) {
                *s += n;
            }
        }
    }
    acc.into_iter().map(|n| n.try_normalize().unwrap_or(Vec3::Z)).collect()
}

/// One animation frame: its time in seconds and the pose (what the player renders and the
/// exporters bake; it lives here, below both).
#[derive(Clone, Debug)]
pub struct TimedPose {
    /// Seconds from the start.
    pub time: f32,
    /// Pose (same instances as the neutral pose).
    pub pose: Pose,
}
