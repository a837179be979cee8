//! A perspective camera framed automatically on the face.
//!
//! Framing uses the FDP feature points when enough of them are present (they mark the face
//! itself, so hair, shoulders or a stray background mesh do not shrink the head), otherwise
//! the bounds of the posed meshes. The camera distance is solved exactly so that every corner
//! of the (padded) framing box projects inside the picture.

use glam::{Mat4, Quat, Vec3};

use crate::face::{Avatar, Pose};

/// Vertical field of view: a portrait lens (little perspective distortion of the face).
pub const DEFAULT_FOV_Y_DEG: f32 = 25.0;
/// Padding of the framing box (fraction of its size added on every side).
pub const FRAME_MARGIN: f32 = 0.12;
/// Turn of the three-quarter view about the vertical axis, toward the face's left (+x).
pub const THREE_QUARTER_DEG: f32 = 35.0;
/// Fewest feature points for FDP-based framing; with fewer, the mesh bounds are used.
pub const MIN_FRAMING_POINTS: usize = 4;

/// Predefined viewpoints.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum View {
    /// Looking at the face along -z (the MPEG-4 gaze direction reversed).
    #[default]
    Front,
    /// Turned [`THREE_QUARTER_DEG`] about the vertical axis.
    ThreeQuarter,
}

impl std::str::FromStr for View {
    type Err = String;
    fn from_str(s: &str) -> Result<View, String> {
        match s {
            "front" => Ok(View::Front),
            "three-quarter" | "3/4" => Ok(View::ThreeQuarter),
            _ => Err(format!("unknown view {s:?}: expected front or three-quarter")),
        }
    }
}

/// A pinhole camera (right-handed, looking along -z of its own frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub eye: Vec3,
    /// Point looked at.
    pub target: Vec3,
    /// Up direction.
    pub up: Vec3,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    /// Near plane distance (> 0).
    pub near: f32,
    /// Far plane distance (> near).
    pub far: f32,
}

impl Camera {
    /// World to camera.
    pub fn view_matrix(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye, self.target, self.up)
    }

    /// Camera to clip space, depth 0 at `near` and 1 at `far`.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        Mat4::perspective_rh(self.fov_y, aspect, self.near, self.far)
    }

    /// Frame a box for a viewing direction (unit vector from the target toward the eye) so
    /// that all of it is visible at the given aspect ratio. `scene` bounds set near/far.
    pub fn framing(lo: Vec3, hi: Vec3, toward_eye: Vec3, up: Vec3, aspect: f32, scene: (Vec3, Vec3)) -> Camera {
        let fov_y = DEFAULT_FOV_Y_DEG.to_radians();
        let pad = (hi - lo) * FRAME_MARGIN;
        let (lo, hi) = (lo - pad, hi + pad);
        let centre = (lo + hi) * 0.5;
        let back = toward_eye.try_normalize().unwrap_or(Vec3::Z);
        let right = up.cross(back).try_normalize().unwrap_or(Vec3::X);
        let true_up = back.cross(right);
        let ty = (fov_y * 0.5).tan();
        let tx = ty * aspect.max(1e-3);
        let mut dist: f32 = 0.0;
        for i in 0..8 {
            let corner = Vec3::new(
                if i & 1 != 0 { hi.x } else { lo.x },
                if i & 2 != 0 { hi.y } else { lo.y },
                if i & 4 != 0 { hi.z } else { lo.z },
            ) - centre;
            let (x, y, z) = (corner.dot(right), corner.dot(true_up), corner.dot(back));
            dist = dist.max(x.abs() / tx + z).max(y.abs() / ty + z);
        }
        let (slo, shi) = scene;
        let scene_radius = ((shi - slo).length() * 0.5).max((hi - lo).length() * 0.5).max(1e-6);
        let dist = if dist.is_finite() && dist > 0.0 { dist } else { scene_radius * 3.0 };
        let scene_centre_dist = ((slo + shi) * 0.5 - (centre + back * dist)).length();
        let far = (scene_centre_dist + scene_radius) * 1.5;
        let near = (dist - (hi - lo).length()).max(far * 1e-4).max(1e-6);
        Camera { eye: centre + back * dist, target: centre, up: true_up, fov_y, near, far: far.max(near * 2.0) }
    }

    /// The automatic camera for a view of an avatar in a pose.
    pub fn frame_face(avatar: &Avatar, pose: &Pose, view: View, aspect: f32) -> Camera {
        let scene = super::pose_bounds(pose).unwrap_or((Vec3::splat(-1.0), Vec3::splat(1.0)));
        let (lo, hi) = face_bounds(avatar).unwrap_or(scene);
        let toward_eye = match view {
            View::Front => Vec3::Z,
            View::ThreeQuarter => Quat::from_rotation_y(THREE_QUARTER_DEG.to_radians()) * Vec3::Z,
        };
        Camera::framing(lo, hi, toward_eye, Vec3::Y, aspect, scene)
    }
}

/// What the automatic camera frames.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Framing {
    /// The face (FDP feature points), as for face-only streams.
    #[default]
    Face,
    /// The whole body: the bounds of the given poses.
    Body,
}

impl std::str::FromStr for Framing {
    type Err = String;
    fn from_str(s: &str) -> Result<Framing, String> {
        match s {
            "face" => Ok(Framing::Face),
            "body" => Ok(Framing::Body),
            _ => Err(format!("unknown framing {s:?}: expected face or body")),
        }
    }
}

impl Camera {
    /// The automatic camera framing the whole body over `poses` (the union of their bounds,
    /// so a body that moves stays in the picture).
    pub fn frame_body(poses: &[&Pose], view: View, aspect: f32) -> Camera {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for (a, b) in poses.iter().filter_map(|p| super::pose_bounds(p)) {
            lo = lo.min(a);
            hi = hi.max(b);
        }
        let scene = if lo.x <= hi.x { (lo, hi) } else { (Vec3::splat(-1.0), Vec3::splat(1.0)) };
        let toward_eye = match view {
            View::Front => Vec3::Z,
            View::ThreeQuarter => Quat::from_rotation_y(THREE_QUARTER_DEG.to_radians()) * Vec3::Z,
        };
        Camera::framing(scene.0, scene.1, toward_eye, Vec3::Y, aspect, scene)
    }
}

/// Bounds of the FDP feature points, when at least [`MIN_FRAMING_POINTS`] are present and
/// they span both width and height.
pub fn face_bounds(avatar: &Avatar) -> Option<(Vec3, Vec3)> {
    let points: Vec<Vec3> = avatar.feature_points.iter().flatten().copied().filter(|p| p.is_finite()).collect();
    if points.len() < MIN_FRAMING_POINTS {
        return None;
    }
    let lo = points.iter().fold(Vec3::splat(f32::INFINITY), |a, &p| a.min(p));
    let hi = points.iter().fold(Vec3::splat(f32::NEG_INFINITY), |a, &p| a.max(p));
    let size = hi - lo;
    let scale = size.max_element();
    (size.x > 0.05 * scale && size.y > 0.05 * scale).then_some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::{neutral_pose, synthetic};

    fn project(cam: &Camera, aspect: f32, p: Vec3) -> Vec3 {
        (cam.projection(aspect) * cam.view_matrix()).project_point3(p)
    }

    #[test]
    fn framing_keeps_every_corner_inside() {
        let (lo, hi) = (Vec3::new(-1.0, -2.0, -0.5), Vec3::new(1.0, 1.5, 0.7));
        for aspect in [0.5f32, 1.0, 4.0 / 3.0, 3.0] {
            for dir in [Vec3::Z, Vec3::new(0.6, 0.2, 0.8)] {
                let cam = Camera::framing(lo, hi, dir, Vec3::Y, aspect, (lo, hi));
                let mut extreme: f32 = 0.0;
                for i in 0..8 {
                    let c = Vec3::new(
                        if i & 1 != 0 { hi.x } else { lo.x },
                        if i & 2 != 0 { hi.y } else { lo.y },
                        if i & 4 != 0 { hi.z } else { lo.z },
                    );
                    let p = project(&cam, aspect, c);
                    assert!(p.x.abs() <= 1.0 && p.y.abs() <= 1.0, "corner {c} at {p} (aspect {aspect})");
                    assert!(p.z > 0.0 && p.z < 1.0);
                    extreme = extreme.max(p.x.abs()).max(p.y.abs());
                }
                assert!(extreme > 0.6, "framing too loose: {extreme}");
            }
        }
    }

    #[test]
    fn face_framing_uses_feature_points_and_falls_back_to_bounds() {
        let mut avatar = synthetic::avatar(&synthetic::Options::default());
        let pose = neutral_pose(&avatar);
        assert!(face_bounds(&avatar).is_some());
        let cam = Camera::frame_face(&avatar, &pose, View::Front, 1.0);
        assert!(cam.eye.z > 1.0 && cam.eye.x.abs() < 1e-4);
        avatar.feature_points.iter_mut().for_each(|p| *p = None);
        assert!(face_bounds(&avatar).is_none());
        let cam2 = Camera::frame_face(&avatar, &pose, View::ThreeQuarter, 1.0);
        assert!(cam2.eye.x > 0.5, "three-quarter camera sits to the face's left: {}", cam2.eye);
        assert_eq!("three-quarter".parse::<View>(), Ok(View::ThreeQuarter));
        assert!("side".parse::<View>().is_err());
    }

    #[test]
    fn body_framing_holds_every_pose() {
        let avatar = synthetic::avatar(&synthetic::Options::default());
        let pose = neutral_pose(&avatar);
        let mut moved = pose.clone();
        moved.meshes.iter_mut().flat_map(|m| m.positions.iter_mut()).for_each(|p| *p += Vec3::new(3.0, 0.0, 0.0));
        let cam = Camera::frame_body(&[&pose, &moved], View::Front, 1.0);
        for p in pose.meshes.iter().chain(&moved.meshes).flat_map(|m| m.positions.iter()) {
            let q = project(&cam, 1.0, *p);
            assert!(q.x.abs() <= 1.0 && q.y.abs() <= 1.0, "{p} at {q}");
        }
        assert_eq!("body".parse::<Framing>(), Ok(Framing::Body));
        assert!("feet".parse::<Framing>().is_err());
    }
}
