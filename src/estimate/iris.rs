//! Iris landmarks: a 64x64 crop around each eye (MediaPipe `iris_landmark_left_and_right`:
//! ROI from the two eye corners, scale 2.3; the model expects the image-left eye, so the
//! other eye's crop is mirrored), giving the iris centre (pupils 3.5 / 3.6) and radius.

use glam::Vec2;
use image::RgbImage;

use super::geometry::{line_angle, Roi};
use super::mesh::MeshLandmarks;
use super::model::{ModelPaths, Net, IRIS_LANDMARK_ONNX};
use super::EstimateError;

/// Model input side.
pub const IRIS_SIDE: usize = 64;
/// ROI scale around the eye corners.
pub const EYE_ROI_SCALE: f32 = 2.3;
/// Face Mesh corners of the subject's right eye (image left): outer, inner.
pub const RIGHT_EYE_CORNERS: (usize, usize) = (33, 133);
/// Face Mesh corners of the subject's left eye (image right): inner, outer.
pub const LEFT_EYE_CORNERS: (usize, usize) = (362, 263);
/// Iris points in the model output (centre first, then 4 on the boundary).
pub const IRIS_POINTS: usize = 5;
/// Eye contour points in the model output.
pub const EYE_CONTOUR_POINTS: usize = 71;
/// The eye contour output's upper lid midpoint, lower lid midpoint, outer and inner corner
/// (its first 16 points follow Face Mesh's eye ring 33, 7, 163, 144, 145, 153, 154, 155, 133,
/// 246, 161, 160, 159, 158, 157, 173, as MediaPipe's `update_face_landmarks_calculator` maps
/// them: 12 is 159, 4 is 145, 0 is 33, 8 is 133; the mirrored crop of the other eye keeps
/// the same roles).
pub const EYE_CONTOUR_ROLES: [usize; 4] = [12, 4, 0, 8];

/// The iris model's eye contour points of one eye, image pixels.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EyeContour {
    /// Upper lid midpoint (3.1 / 3.2).
    pub upper: [f32; 2],
    /// Lower lid midpoint (3.3 / 3.4).
    pub lower: [f32; 2],
    /// Outer corner (3.7 / 3.8).
    pub outer: [f32; 2],
    /// Inner corner (3.11 / 3.12).
    pub inner: [f32; 2],
}

impl EyeContour {
    /// Every point through `f`.
    pub fn map(&self, f: impl Fn(Vec2) -> Vec2) -> EyeContour {
        let g = |p: [f32; 2]| f(Vec2::from(p)).to_array();
        EyeContour { upper: g(self.upper), lower: g(self.lower), outer: g(self.outer), inner: g(self.inner) }
    }
}

/// One eye's iris in image pixels.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Iris {
    /// Centre.
    pub center: [f32; 2],
    /// Mean distance of the 4 boundary points from the centre.
    pub radius: f32,
    /// The model's eye contour (lids and corners), when it gave one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eye: Option<EyeContour>,
}

/// Both irises: index 0 = subject's left (feature point 3.5), 1 = subject's right (3.6).
pub type Irises = [Option<Iris>; 2];

/// The iris model.
#[derive(Clone, Debug)]
pub struct IrisModel {
    net: Net,
}

impl IrisModel {
    /// Load the built-in model or `paths.iris`.
    pub fn new(paths: &ModelPaths) -> Result<Self, EstimateError> {
        Ok(IrisModel { net: Net::load("iris_landmark", IRIS_LANDMARK_ONNX, paths.iris.as_deref(), IRIS_SIDE)? })
    }

    /// Iris of one eye given its two corners in image order (left-to-right in the image);
    /// `mirror` for the subject's left eye.
    pub fn run_eye(&self, img: &RgbImage, a: Vec2, b: Vec2, mirror: bool) -> Result<Option<Iris>, EstimateError> {
        let Some(roi) = Roi::around(&[a, b], line_angle(a, b), EYE_ROI_SCALE) else { return Ok(None) };
        let side = IRIS_SIDE as f32;
        let map = roi.to_image(side);
        let out = self.net.run_image(img, &map, (0.0, 1.0), mirror)?;
        let iris = out.iter().find(|o| o.len() == IRIS_POINTS * 3).ok_or(EstimateError::ModelOutput {
            name: "iris_landmark",
            got: out.first().map_or(0, Vec::len),
            expected: IRIS_POINTS * 3,
        })?;
        let to_image = |c: &[f32]| -> Option<Vec2> {
            match *c {
                [cx, cy, _] => {
                    let x = if mirror { side - cx } else { cx };
                    Some(map.transform_point2(Vec2::new(x, cy)))
                }
                _ => None, // chunks_exact(3): never
            }
        };
        let pts: Vec<Vec2> = iris.chunks_exact(3).filter_map(to_image).collect();
        let Some((&c, rim)) = pts.split_first() else { return Ok(None) };
        let radius = rim.iter().map(|p| p.distance(c)).sum::<f32>() / rim.len().max(1) as f32;
        let eye = out.iter().find(|o| o.len() == EYE_CONTOUR_POINTS * 3).and_then(|contour| {
            let point = |k: usize| {
                contour.chunks_exact(3).nth(k).and_then(to_image).filter(|p| p.is_finite()).map(|p| p.to_array())
            };
            let [u, l, o, i] = EYE_CONTOUR_ROLES;
            Some(EyeContour { upper: point(u)?, lower: point(l)?, outer: point(o)?, inner: point(i)? })
        });
        Ok((c.is_finite() && radius.is_finite() && radius > 0.0).then_some(Iris { center: c.to_array(), radius, eye }))
    }

    /// Both irises from the mesh's eye corners.
    pub fn run(&self, img: &RgbImage, m: &MeshLandmarks) -> Result<Irises, EstimateError> {
        Ok([self.run_one(img, m, 0)?, self.run_one(img, m, 1)?])
    }

    /// The iris of one eye from the mesh's eye corners: `k` in the [`Irises`] order (0 the
    /// subject's left, 1 the right; any other `k` has none).
    pub fn run_one(&self, img: &RgbImage, m: &MeshLandmarks, k: usize) -> Result<Option<Iris>, EstimateError> {
        let ((i, j), mirror) = match k {
            0 => (LEFT_EYE_CORNERS, true),
            1 => (RIGHT_EYE_CORNERS, false),
            _ => return Ok(None),
        };
        match (m.xy(i), m.xy(j)) {
            (Some(a), Some(b)) => self.run_eye(img, a, b, mirror),
            _ => Ok(None),
        }
    }
}
