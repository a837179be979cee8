//! The MediaPipe canonical face (`models/canonical_face_model.obj`, Apache-2.0): head pose
//! from the mesh, and the neutral shape when no neutral photo is given.
//!
//! The canonical face is in centimetres, +y up, +z toward the viewer, vertex k = Face Mesh
//! landmark k. Its mouth and eyes are slightly open, so a neutral shape fitted from it has
//! open inner lips (about 0.55 cm between 2.2 and 2.3) and reads a closed mouth as a small
//! negative lip opening; `docs/estimate.md` and `BENCHMARKS.md` give the measured cost.

use std::collections::BTreeMap;

use glam::{Mat3, Vec2, Vec3};

use super::feature_map::{Source, FEATURE_MAP};
use super::geometry::{fit_similarity, fit_similarity_3d};
use super::iris::Irises;
use super::mesh::{MeshLandmarks, NUM_LANDMARKS};
use super::points::FeaturePoints;
use super::EstimateError;
use crate::fap::tables::{fp, FeaturePointId};

/// The OBJ as shipped.
pub static CANONICAL_OBJ: &str = include_str!("../../models/canonical_face_model.obj");

/// Landmarks that hardly move with expression: eye corners, nose bridge and base, forehead,
/// temples. The pose and the neutral fit use only these.
pub const RIGID_LANDMARKS: [usize; 22] =
    [33, 133, 362, 263, 1, 4, 5, 195, 197, 6, 168, 2, 98, 327, 10, 151, 9, 8, 234, 454, 127, 356];

/// Feature points that hardly move with expression (for 2D fits).
pub const RIGID_POINTS: [FeaturePointId; 8] =
    [fp(3, 7), fp(3, 8), fp(3, 11), fp(3, 12), fp(9, 15), fp(9, 3), fp(9, 4), fp(9, 5)];

/// The canonical face's vertices.
#[derive(Clone, Debug)]
pub struct CanonicalFace {
    /// 468 vertices in centimetres.
    pub vertices: Vec<Vec3>,
}

/// A fitted pose: camera-frame point = `scale * rotation * canonical + translation`, where
/// the camera frame is image x, minus image y, minus mesh z (pixels).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Rotation.
    pub rotation: Mat3,
    /// Pixels per centimetre.
    pub scale: f32,
    /// Translation in pixels.
    pub translation: Vec3,
}

impl CanonicalFace {
    /// Parse the shipped OBJ.
    pub fn builtin() -> Result<CanonicalFace, EstimateError> {
        Self::parse(CANONICAL_OBJ)
    }

    /// Parse the `v x y z` lines of an OBJ; exactly 468 are required.
    pub fn parse(text: &str) -> Result<CanonicalFace, EstimateError> {
        let mut vertices = Vec::with_capacity(NUM_LANDMARKS);
        for (n, line) in text.lines().enumerate() {
            let mut it = line.split_whitespace();
            if it.next() != Some("v") {
                continue;
            }
            let c: Vec<f32> = it.take(3).filter_map(|t| t.parse().ok()).collect();
            match c.as_slice() {
                &[x, y, z] if x.is_finite() && y.is_finite() && z.is_finite() => vertices.push(Vec3::new(x, y, z)),
                _ => return Err(EstimateError::Degenerate(format!("canonical face: line {}: bad vertex", n + 1))),
            }
            if vertices.len() > NUM_LANDMARKS {
                break;
            }
        }
        if vertices.len() != NUM_LANDMARKS {
            return Err(EstimateError::Degenerate(format!(
                "canonical face has {} vertices, expected {NUM_LANDMARKS}",
                vertices.len()
            )));
        }
        Ok(CanonicalFace { vertices })
    }

    /// Fit the rigid landmarks of a mesh: the head pose.
    pub fn fit_pose(&self, mesh: &MeshLandmarks) -> Option<Pose> {
        let (mut src, mut dst) = (Vec::new(), Vec::new());
        for &i in &RIGID_LANDMARKS {
            if let (Some(c), Some(p)) = (self.vertices.get(i), mesh.points.get(i)) {
                src.push(*c);
                dst.push(Vec3::new(p.x, -p.y, -p.z));
            }
        }
        let (rotation, scale, translation) = fit_similarity_3d(&src, &dst)?;
        Some(Pose { rotation, scale, translation })
    }

    /// Image position of vertex `i` under a pose.
    pub fn project(&self, pose: &Pose, i: usize) -> Option<Vec2> {
        let c = self.vertices.get(i)?;
        let p = pose.scale * (pose.rotation * *c) + pose.translation;
        Some(Vec2::new(p.x, -p.y))
    }

    /// The mapped feature points in the canonical frame (centimetres), as the mesh map
    /// defines them (pupils: the mean of the eye contour, since the canonical face has no
    /// iris).
    pub fn feature_points_3d(&self) -> BTreeMap<FeaturePointId, Vec3> {
        let mut out = BTreeMap::new();
        for e in FEATURE_MAP {
            let idx = match e.source {
                Source::Mesh(i) | Source::Iris(_, i) => i,
            };
            let pts: Option<Vec<Vec3>> = idx.iter().map(|&k| self.vertices.get(usize::from(k)).copied()).collect();
            if let Some(pts) = pts.filter(|p| !p.is_empty()) {
                out.insert(e.point, pts.iter().copied().sum::<Vec3>() / pts.len() as f32);
            }
        }
        out
    }

    /// The standard's neutral face made from the canonical face (centimetres): see
    /// [`NeutralShape`].
    pub fn neutral_points_3d(&self, shape: &NeutralShape) -> BTreeMap<FeaturePointId, Vec3> {
        let mut p = self.feature_points_3d();
        if shape.close_lips {
            for (upper, lower) in LIP_PAIRS {
                let (Some(&u), Some(&l)) = (upper.first().and_then(|i| p.get(i)), lower.first().and_then(|i| p.get(i)))
                else {
                    continue;
                };
                // Half the gap, along the face's vertical axis; the lips keep their thickness.
                let half = (u.y - l.y) / 2.0;
                if !(half > 0.0) {
                    continue;
                }
                for id in upper {
                    if let Some(v) = p.get_mut(id) {
                        v.y -= half;
                    }
                }
                for id in lower {
                    if let Some(v) = p.get_mut(id) {
                        v.y += half;
                    }
                }
            }
        }
        for (radius, &(pupil, upper, lower)) in shape.iris_radius_cm.iter().zip(&EYE_LIDS) {
            let Some(r) = radius.filter(|r| r.is_finite() && *r > 0.0) else { continue };
            let Some(&c) = p.get(&pupil) else { continue };
            for (ids, y) in [(upper, c.y + r), (lower, c.y - r)] {
                let Some(dy) = p.get(&ids[0]).map(|v| y - v.y) else { continue };
                for id in ids {
                    if let Some(v) = p.get_mut(&id) {
                        v.y += dy;
                    }
                }
            }
        }
        p
    }

    /// The mapped feature points of the canonical face under `pose` (pupils: the mean of
    /// the eye contour, since the canonical face has no iris).
    pub fn feature_points(&self, pose: &Pose) -> FeaturePoints {
        project_points(&self.feature_points_3d(), pose)
    }

    /// The neutral shape for a photo located with the mesh: the standard's neutral face
    /// ([`NeutralShape::standard`], eyelids tangent to the photo's own irises when they were
    /// measured) in the photo's own pose.
    pub fn neutral_for_mesh(&self, mesh: &MeshLandmarks, irises: Option<&Irises>) -> Option<(FeaturePoints, Pose)> {
        let pose = self.fit_pose(mesh)?;
        let shape = NeutralShape::standard(irises, pose.scale);
        Some((project_points(&self.neutral_points_3d(&shape), &pose), pose))
    }

    /// The neutral shape for points without a mesh (seed or manual): the standard's neutral
    /// face ([`NeutralShape::standard`]) projected onto the rigid points by the scaled
    /// orthographic camera fitted to them ([`fit_scaled_orthographic`]), so that it follows a
    /// turned head; with fewer than 4 rigid points, or points no rigid head explains (the
    /// fitted camera is far from a scaled rotation), the frontal face mapped by a 2D
    /// similarity.
    pub fn neutral_for_points(&self, points: &FeaturePoints, irises: Option<&Irises>) -> Option<FeaturePoints> {
        let canon3 = self.feature_points_3d();
        let (mut src3, mut src2, mut dst) = (Vec::new(), Vec::new(), Vec::new());
        for id in RIGID_POINTS {
            if let (Some(c), Some(p)) = (canon3.get(&id), points.get(id)) {
                src3.push(*c);
                src2.push(Vec2::new(c.x, -c.y));
                dst.push(p);
            }
        }
        if let Some(cam) = fit_scaled_orthographic(&src3, &dst) {
            let shape = NeutralShape::standard(irises, cam.scale);
            let n = self.neutral_points_3d(&shape);
            let mut out = FeaturePoints::default();
            for (id, v) in &n {
                out.set(*id, cam.project(*v));
            }
            return Some(out);
        }
        let m = fit_similarity(&src2, &dst)?;
        let scale = m.matrix2.determinant().abs().sqrt();
        let n = self.neutral_points_3d(&NeutralShape::standard(irises, scale));
        let mut out = FeaturePoints::default();
        for (id, v) in &n {
            out.set(*id, m.transform_point2(Vec2::new(v.x, -v.y)));
        }
        Some(out)
    }
}

/// Project canonical-frame points under a pose into image pixels.
pub fn project_points(points: &BTreeMap<FeaturePointId, Vec3>, pose: &Pose) -> FeaturePoints {
    let mut out = FeaturePoints::default();
    for (id, c) in points {
        let p = pose.scale * (pose.rotation * *c) + pose.translation;
        out.set(*id, Vec2::new(p.x, -p.y));
    }
    out
}

/// Upper and lower lip points closed together by [`NeutralShape::close_lips`]: the first of
/// each list is the inner-lip point whose gap is closed; the others move with it.
const LIP_PAIRS: [(&[FeaturePointId], &[FeaturePointId]); 3] = [
    (&[fp(2, 2), fp(8, 1), fp(8, 9), fp(8, 10)], &[fp(2, 3), fp(8, 2)]),
    (&[fp(2, 6), fp(8, 5)], &[fp(2, 8), fp(8, 7)]),
    (&[fp(2, 7), fp(8, 6)], &[fp(2, 9), fp(8, 8)]),
];

/// Per eye (subject's left, right): pupil, upper lid points (inner, outer), lower lid points.
const EYE_LIDS: [(FeaturePointId, [FeaturePointId; 2], [FeaturePointId; 2]); 2] =
    [(fp(3, 5), [fp(3, 1), fp(3, 13)], [fp(3, 3), fp(3, 9)]), (fp(3, 6), [fp(3, 2), fp(3, 14)], [fp(3, 4), fp(3, 10)])];

/// Iris radius of the neutral face when the iris was not measured: half the mean horizontal
/// visible iris diameter of adults (11.7 mm).
pub const MEAN_IRIS_RADIUS_CM: f32 = 0.585;

/// How the canonical face is made into the standard's neutral face (vrml-face-nodes.md §4.3,
/// \[V\] p.7: "eyelids tangent to the iris ... lips closed and horizontal").
///
/// The MediaPipe canonical face is not neutral in that sense: its inner lips are parted by
/// 0.55 cm at the midline (0.47 cm at 2.6-2.9) and its eyelids are 0.67 cm apart, about 60 %
/// of an iris diameter. Used as is, every closed-mouth photo reads as a raised lower lip and a
/// lowered upper lip, and every open eye as eyelids opened wider than neutral, all in units
/// (MNS, IRISD) that the same error also distorts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NeutralShape {
    /// Close the parted lips: each upper/lower inner-lip pair moves half its gap toward the
    /// other, the outer lip points with it (the lips keep their thickness; the corners and the
    /// chin do not move: the standard's neutral has the teeth touching, and the canonical face's
    /// lips are parted, not its jaw dropped).
    pub close_lips: bool,
    /// Put the eyelids (3.1/3.13 and 3.3/3.9 for the subject's left eye, 3.2/3.14 and
    /// 3.4/3.10 for the right) tangent to an iris of this radius (cm) centred on the pupil;
    /// None keeps the canonical eyelids.
    pub iris_radius_cm: [Option<f32>; 2],
}

impl NeutralShape {
    /// The canonical face as shipped.
    pub const CANONICAL: NeutralShape = NeutralShape { close_lips: false, iris_radius_cm: [None, None] };

    /// The standard's neutral face: lips closed, eyelids tangent to the measured irises
    /// (`irises` in pixels, `px_per_cm` the fitted scale), else to an iris of
    /// [`MEAN_IRIS_RADIUS_CM`].
    pub fn standard(irises: Option<&Irises>, px_per_cm: f32) -> NeutralShape {
        let radius = |eye: usize| -> Option<f32> {
            let measured = irises
                .and_then(|ir| ir.get(eye).copied().flatten())
                .map(|ir| ir.radius / px_per_cm)
                .filter(|r| r.is_finite() && *r > 0.0);
            Some(measured.unwrap_or(MEAN_IRIS_RADIUS_CM))
        };
        NeutralShape { close_lips: true, iris_radius_cm: [radius(0), radius(1)] }
    }
}

/// A scaled orthographic camera: image pixel = `scale * (rows of R) * canonical + t`, where
/// the rows are the first two rows of a rotation taking the canonical frame (+y up) to the
/// image (+y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrthoCamera {
    /// Unit row for image x.
    pub row_x: Vec3,
    /// Unit row for image y (orthogonal to `row_x`).
    pub row_y: Vec3,
    /// Pixels per centimetre.
    pub scale: f32,
    /// Image position of the canonical origin.
    pub translation: Vec2,
}

impl OrthoCamera {
    /// Image position of a canonical point.
    pub fn project(&self, p: Vec3) -> Vec2 {
        self.scale * Vec2::new(self.row_x.dot(p), self.row_y.dot(p)) + self.translation
    }
}

/// Fit a scaled orthographic camera to 3D-2D correspondences: the least-squares affine
/// camera (2x3 + translation), made a scaled rotation by averaging the row lengths and
/// orthogonalising the rows symmetrically. `None` with fewer than 4 points, coplanar points,
/// or an affine camera whose rows differ in length by more than 25 % or are more than
/// ~11 degrees from orthogonal (no rigid head explains the points).
pub fn fit_scaled_orthographic(src: &[Vec3], dst: &[Vec2]) -> Option<OrthoCamera> {
    let n = src.len().min(dst.len());
    if n < 4 {
        return None;
    }
    let cs = src.iter().take(n).copied().sum::<Vec3>() / n as f32;
    let cd = dst.iter().take(n).copied().sum::<Vec2>() / n as f32;
    // A = (sum d s^T) (sum s s^T)^-1
    let (mut sss, mut ax, mut ay) = (Mat3::ZERO, Vec3::ZERO, Vec3::ZERO);
    for (s, d) in src.iter().zip(dst).take(n) {
        let (s, d) = (*s - cs, *d - cd);
        sss += Mat3::from_cols(s * s.x, s * s.y, s * s.z);
        ax += s * d.x;
        ay += s * d.y;
    }
    let scale_sq = sss.to_cols_array().iter().map(|v| v.abs()).fold(0.0f32, f32::max);
    if !(scale_sq > 0.0) || sss.determinant().abs() < 1e-6 * scale_sq.powi(3) {
        return None;
    }
    let inv = sss.inverse();
    let (a1, a2) = (inv * ax, inv * ay);
    let (l1, l2) = (a1.length(), a2.length());
    if !(l1 > 0.0 && l2 > 0.0) || (l1 / l2 - 1.0).abs() > 0.25 {
        return None;
    }
    let (u1, u2) = (a1 / l1, a2 / l2);
    if u1.dot(u2).abs() > 0.2 {
        return None;
    }
    // Symmetric orthogonalisation: rotate both rows apart about their bisector.
    let (b, c) = ((u1 + u2).normalize_or_zero(), (u1 - u2).normalize_or_zero());
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let (row_x, row_y) = (h * (b + c), h * (b - c));
    let scale = (l1 + l2) / 2.0;
    let translation = cd - scale * Vec2::new(row_x.dot(cs), row_y.dot(cs));
    let cam = OrthoCamera { row_x, row_y, scale, translation };
    (row_x.is_finite() && row_y.is_finite() && scale.is_finite() && translation.is_finite()).then_some(cam)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic "mesh": the canonical face seen at 10 px/cm, turned 0.2 rad to its left.
    fn turned(c: &CanonicalFace, r: Mat3) -> MeshLandmarks {
        let points = c.vertices.iter().map(|v| {
            let p = 10.0 * (r * *v) + Vec3::new(200.0, -150.0, 0.0);
            Vec3::new(p.x, -p.y, -p.z)
        });
        MeshLandmarks {
            points: points.collect(),
            presence: 1.0,
            roi: crate::estimate::geometry::Roi { center: Vec2::ZERO, size: 1.0, angle: 0.0 },
        }
    }

    #[test]
    fn builtin_parses_and_fits_itself() {
        let c = CanonicalFace::builtin().unwrap();
        assert_eq!(c.vertices.len(), NUM_LANDMARKS);
        let r = Mat3::from_rotation_y(0.2);
        let mesh = turned(&c, r);
        let pose = c.fit_pose(&mesh).unwrap();
        assert!((pose.scale - 10.0).abs() < 1e-3);
        let [pitch, yaw, roll] = crate::estimate::geometry::head_angles(&pose.rotation);
        assert!((yaw - 0.2).abs() < 1e-4 && pitch.abs() < 1e-4 && roll.abs() < 1e-4);
        let fps = c.feature_points(&pose);
        assert!(fps.len() >= 50);
        // Without a mesh the neutral follows the turned head through the orthographic camera
        // fitted to the rigid points: it is the standard neutral face in the true pose. (A 2D
        // similarity cannot: the nose is 3 cm in front of the eye corners, which a 0.2 rad
        // turn shifts by 6 px against them; the similarity spread that as 3.7 px at 3.7.)
        let n = c.neutral_for_points(&fps, None).unwrap();
        let truth = project_points(&c.neutral_points_3d(&NeutralShape::standard(None, 10.0)), &pose);
        assert_eq!(n.len(), truth.len());
        for (id, p) in truth.iter() {
            assert!((n.get(id).unwrap() - p).length() < 0.05, "{id}: {:?} vs {p}", n.get(id));
        }
        // The mesh path gives the same neutral.
        let (m, _) = c.neutral_for_mesh(&mesh, None).unwrap();
        for (id, p) in truth.iter() {
            assert!((m.get(id).unwrap() - p).length() < 0.05, "{id}");
        }
        assert!(CanonicalFace::parse("v 1 2 3\n").is_err());
    }

    #[test]
    fn neutral_shape_closes_the_lips_and_fits_the_eyelids_to_the_iris() {
        let c = CanonicalFace::builtin().unwrap();
        let raw = c.feature_points_3d();
        assert!(raw[&fp(2, 2)].y - raw[&fp(2, 3)].y > 0.5, "the canonical lips are parted");
        let n = c.neutral_points_3d(&NeutralShape::standard(None, 1.0));
        for (u, l) in [(fp(2, 2), fp(2, 3)), (fp(2, 6), fp(2, 8)), (fp(2, 7), fp(2, 9))] {
            assert!((n[&u].y - n[&l].y).abs() < 1e-5, "{u} {l}");
        }
        // Lip thickness, corners and chin are kept.
        let thick = |p: &BTreeMap<FeaturePointId, Vec3>| p[&fp(8, 1)].y - p[&fp(2, 2)].y;
        assert!((thick(&n) - thick(&raw)).abs() < 1e-5);
        for id in [fp(2, 4), fp(8, 3), fp(2, 1), fp(9, 15)] {
            assert_eq!(n[&id], raw[&id], "{id}");
        }
        for (pupil, up, low) in [(fp(3, 5), fp(3, 1), fp(3, 3)), (fp(3, 6), fp(3, 2), fp(3, 4))] {
            assert!((n[&up].y - n[&pupil].y - MEAN_IRIS_RADIUS_CM).abs() < 1e-5);
            assert!((n[&pupil].y - n[&low].y - MEAN_IRIS_RADIUS_CM).abs() < 1e-5);
        }
        // A measured iris (pixels at 20 px/cm) sets the eyelids instead.
        let iris = crate::estimate::iris::Iris { center: [0.0, 0.0], radius: 10.0, eye: None };
        let m = c.neutral_points_3d(&NeutralShape::standard(Some(&[Some(iris), None]), 20.0));
        assert!((m[&fp(3, 1)].y - m[&fp(3, 3)].y - 1.0).abs() < 1e-5);
        assert!((m[&fp(3, 2)].y - m[&fp(3, 4)].y - 2.0 * MEAN_IRIS_RADIUS_CM).abs() < 1e-5);
        assert_eq!(c.neutral_points_3d(&NeutralShape::CANONICAL), raw);
    }

    #[test]
    fn few_rigid_points_fall_back_to_a_similarity() {
        let c = CanonicalFace::builtin().unwrap();
        let frontal = Pose { rotation: Mat3::IDENTITY, scale: 10.0, translation: Vec3::new(100.0, -100.0, 0.0) };
        let fps = c.feature_points(&frontal);
        let mut three = FeaturePoints::default();
        for id in [fp(3, 7), fp(3, 8), fp(9, 15)] {
            three.set(id, fps.get(id).unwrap());
        }
        assert!(fit_scaled_orthographic(&[Vec3::X, Vec3::Y, Vec3::Z], &[Vec2::X, Vec2::Y, Vec2::ONE]).is_none());
        let n = c.neutral_for_points(&three, None).unwrap();
        let truth = project_points(&c.neutral_points_3d(&NeutralShape::standard(None, 10.0)), &frontal);
        for id in [fp(3, 7), fp(2, 2), fp(4, 1)] {
            assert!((n.get(id).unwrap() - truth.get(id).unwrap()).length() < 0.05, "{id}");
        }
    }
}
