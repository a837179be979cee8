//! The oracle: the avatar's own feature points, posed and projected by the renderer's camera,
//! in place of the landmarks located on the picture. Estimating FAPs from these points measures
//! what the FAP formula and the registration give with perfect landmarks, so a loss in the
//! closed loop can be put where it belongs: on the landmark model (the oracle is right, the
//! photo path is not) or on the avatar's tables and the FAP geometry (both are wrong).
//!
//! Each FDP feature point is bound to the nearest vertex of any mesh at rest; the point then
//! moves with that vertex. Only points (no iris, no fitted head pose) are produced, so the
//! eyeball and head rotation FAPs are not estimated by the oracle.

use glam::{Vec3, Vec4Swizzles};

use crate::animate::Engine;
use crate::estimate::points::FeaturePoints;
use crate::face::{Avatar, Pose};
use crate::fap::FeaturePointId;
use crate::render::Camera;

use super::scene::{case_frame, placement};
use super::set::Case;
use super::SynthesisError;
use crate::render::play::PlayOptions;

/// A feature point bound to a vertex: (label, pose mesh, vertex).
type Binding = (FeaturePointId, usize, usize);

/// Feature points located on an avatar's posed vertices.
pub struct Oracle {
    bindings: Vec<Binding>,
}

impl Oracle {
    /// Bind every FDP feature point of `avatar` to its nearest vertex at rest.
    pub fn new(avatar: &Avatar) -> Oracle {
        let rest = crate::render::neutral_pose(avatar);
        let bindings = avatar
            .feature_points
            .iter()
            .enumerate()
            .filter_map(|(slot, p)| Some((FeaturePointId::from_slot(slot)?, (*p)?)))
            .filter_map(|(id, p)| nearest_vertex(&rest, p).map(|(m, v)| (id, m, v)))
            .collect();
        Oracle { bindings }
    }

    /// How many feature points are bound.
    pub fn len(&self) -> usize {
        self.bindings.len()
    }

    /// Whether none is.
    pub fn is_empty(&self) -> bool {
        self.bindings.is_empty()
    }

    /// The points of `case` in the `side` x `side` picture that `scene::render_case` draws.
    pub fn case_points(
        &self,
        avatar: &Avatar,
        case: &Case,
        side: u32,
        opts: &PlayOptions,
    ) -> Result<FeaturePoints, SynthesisError> {
        let (inner, x, y) = placement(case, side);
        let mut engine = Engine::new(avatar).map_err(crate::render::play::PlayError::from)?;
        let pose = engine.pose(&case_frame(case));
        // The camera `Renderer::new` frames for the case's square picture.
        let cam = Camera::frame_face(avatar, &crate::render::neutral_pose(avatar), opts.render.view, 1.0);
        let view_proj = cam.projection(1.0) * cam.view_matrix();
        let offset = glam::Vec2::new(x as f32, y as f32);
        let mut out = FeaturePoints::default();
        for &(id, m, v) in &self.bindings {
            let Some(world) = pose.meshes.get(m).and_then(|pm| pm.positions.get(v)) else { continue };
            let c = view_proj * world.extend(1.0);
            if c.w <= 0.0 {
                continue;
            }
            let ndc = c.xy() / c.w;
            let px = glam::Vec2::new((ndc.x * 0.5 + 0.5) * inner as f32, (0.5 - ndc.y * 0.5) * inner as f32);
            out.set(id, px + offset);
        }
        Ok(out)
    }
}

fn nearest_vertex(pose: &Pose, p: Vec3) -> Option<(usize, usize)> {
    let mut best: Option<(f32, usize, usize)> = None;
    for (m, mesh) in pose.meshes.iter().enumerate() {
        for (v, q) in mesh.positions.iter().enumerate() {
            let d = q.distance_squared(p);
            if best.is_none_or(|(bd, _, _)| d < bd) {
                best = Some((d, m, v));
            }
        }
    }
    best.map(|(_, m, v)| (m, v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_jaw_point_moves_down_with_open_jaw() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/samples/avatar.wrl");
        let avatar = Avatar::load(std::path::Path::new(path)).unwrap();
        let oracle = Oracle::new(&avatar);
        assert!(oracle.len() > 10, "{} points bound", oracle.len());
        let opts = PlayOptions::default();
        let neutral = Case { name: "n".into(), faps: vec![], scale: 1.0, shift: [0.0, 0.0] };
        let jaw = Case { name: "j".into(), faps: vec![(3, 600)], scale: 1.0, shift: [0.0, 0.0] };
        let a = oracle.case_points(&avatar, &neutral, 128, &opts).unwrap();
        let b = oracle.case_points(&avatar, &jaw, 128, &opts).unwrap();
        let chin = crate::fap::fp(2, 1);
        let (pa, pb) = (a.get(chin).unwrap(), b.get(chin).unwrap());
        assert!(pb.y > pa.y + 1.0, "chin {pa} -> {pb}: image y grows downward");
        // A point the jaw does not move stays put.
        let nose = crate::fap::fp(9, 3);
        if let (Some(na), Some(nb)) = (a.get(nose), b.get(nose)) {
            assert!(na.distance(nb) < 0.5, "nose {na} -> {nb}");
        }
    }
}
