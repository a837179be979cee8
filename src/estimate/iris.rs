//! Iris landmarks: a 64x64 crop around each eye (MediaPipe `iris_landmark_left_and_right`:
//! ROI from the two eye corners, scale 2.3; the model expects the image-left eye, so the
//! other eye's crop is mirrored), giving the iris centre (pupils 3.5 / 3.6) and radius.

use glam::Vec2;
use image::RgbImage;

use super::geometry::{line_angle, sample_rgb, Roi};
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

/// One eye's iris in image pixels.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Iris {
    /// Centre.
    pub center: [f32; 2],
    /// Mean distance of the 4 boundary points from the centre.
    pub radius: f32,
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
        let out = self.net.run(sample_rgb(img, &map, IRIS_SIDE, IRIS_SIDE, 0.0, 1.0, mirror))?;
        let iris = out.iter().find(|o| o.len() == IRIS_POINTS * 3).ok_or(EstimateError::ModelOutput {
            name: "iris_landmark",
            got: out.first().map_or(0, Vec::len),
            expected: IRIS_POINTS * 3,
        })?;
        let pts: Vec<Vec2> = iris
            .chunks_exact(3)
            .filter_map(|c| match *c {
                [cx, cy, _] => {
                    let x = if mirror { side - cx } else { cx };
                    Some(map.transform_point2(Vec2::new(x, cy)))
                }
                _ => None, // chunks_exact(3): never
            })
            .collect();
        let Some((&c, rim)) = pts.split_first() else { return Ok(None) };
        let radius = rim.iter().map(|p| p.distance(c)).sum::<f32>() / rim.len().max(1) as f32;
        Ok((c.is_finite() && radius.is_finite() && radius > 0.0).then_some(Iris { center: c.to_array(), radius }))
    }

    /// Both irises from the mesh's eye corners.
    pub fn run(&self, img: &RgbImage, m: &MeshLandmarks) -> Result<Irises, EstimateError> {
        let eye = |(i, j): (usize, usize), mirror: bool| -> Result<Option<Iris>, EstimateError> {
            match (m.xy(i), m.xy(j)) {
                (Some(a), Some(b)) => self.run_eye(img, a, b, mirror),
                _ => Ok(None),
            }
        };
        Ok([eye(LEFT_EYE_CORNERS, true)?, eye(RIGHT_EYE_CORNERS, false)?])
    }
}
