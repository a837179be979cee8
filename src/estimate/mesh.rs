//! Face Mesh: the rotated 192x192 face crop, the 468 landmarks mapped back to image pixels,
//! and a second pass re-centred on the first pass's landmarks (MediaPipe's tracking ROI).

use glam::{Vec2, Vec3};
use image::RgbImage;

use super::detect::{keypoint, Detection};
use super::geometry::{line_angle, Roi};
use super::model::{ModelPaths, Net, FACE_LANDMARK_ONNX};
use super::EstimateError;

/// Number of Face Mesh landmarks.
pub const NUM_LANDMARKS: usize = 468;
/// Model input side.
pub const MESH_SIDE: usize = 192;
/// ROI scale around a detection box (MediaPipe `face_detection_front_detection_to_roi`).
pub const DETECTION_ROI_SCALE: f32 = 1.5;
/// ROI scale around the landmarks (MediaPipe `face_landmark_landmarks_to_roi`).
pub const LANDMARK_ROI_SCALE: f32 = 1.5;
/// Landmarks whose line sets the ROI rotation in the second pass (eye outer corners).
pub const ROTATION_LANDMARKS: (usize, usize) = (33, 263);
/// Minimum face-presence score (sigmoid of the model's flag) to accept a mesh.
pub const MIN_PRESENCE: f32 = 0.5;

/// 468 landmarks in image pixels; `z` is depth in the same pixel scale (smaller = nearer
/// the camera, MediaPipe's convention).
#[derive(Clone, Debug, PartialEq)]
pub struct MeshLandmarks {
    /// The landmarks.
    pub points: Vec<Vec3>,
    /// Face presence 0..1.
    pub presence: f32,
    /// The ROI the landmarks were computed in.
    pub roi: Roi,
}

impl MeshLandmarks {
    /// Landmark `i` in image pixels (x, y).
    pub fn xy(&self, i: usize) -> Option<Vec2> {
        self.points.get(i).map(|p| p.truncate())
    }
}

/// Face Mesh passes by default: two, MediaPipe's way (the second pass runs again on the box of
/// the first pass's landmarks, which re-aligns the crop with the face's rotation). On upright
/// faces one pass is as good (mean NME on the 43 dlib faces 0.0479 vs 0.0478, BENCHMARKS.md
/// "Estimation") and saves about 9 of 39 ms per photo in release; but on a rotated and shifted
/// photo (`tests/estimate_pipeline.rs`, rigid motion) one pass left up to 2.9 px of spurious
/// lip-corner motion where two leave at most 1.4 px, and that error becomes FAPs. Accuracy wins;
/// `--mesh-passes 1` is the fast option.
pub const DEFAULT_MESH_PASSES: usize = 2;

/// The Face Mesh model.
#[derive(Clone, Debug)]
pub struct FaceMesh {
    net: Net,
    /// Number of passes (1 = ROI from the detection only; 2 = re-run on the landmark ROI).
    pub passes: usize,
}

impl FaceMesh {
    /// Load the built-in model or `paths.mesh`.
    pub fn new(paths: &ModelPaths) -> Result<Self, EstimateError> {
        Ok(FaceMesh {
            net: Net::load("face_landmark", FACE_LANDMARK_ONNX, paths.mesh.as_deref(), MESH_SIDE)?,
            passes: DEFAULT_MESH_PASSES,
        })
    }

    /// ROI from a detection: rotation from the eye keypoints, square of 1.5x the box.
    pub fn roi_from_detection(d: &Detection) -> Roi {
        let angle = line_angle(d.keypoints[keypoint::RIGHT_EYE], d.keypoints[keypoint::LEFT_EYE]);
        Roi { center: d.rect.center(), size: d.rect.width().max(d.rect.height()) * DETECTION_ROI_SCALE, angle }
    }

    /// Run on one ROI.
    pub fn run_roi(&self, img: &RgbImage, roi: Roi) -> Result<MeshLandmarks, EstimateError> {
        let side = MESH_SIDE as f32;
        let map = roi.to_image(side);
        let out = self.net.run_image(img, &map, (0.0, 1.0), false)?;
        let name = "face_landmark";
        let lm = out.iter().find(|o| o.len() == NUM_LANDMARKS * 3).ok_or(EstimateError::ModelOutput {
            name,
            got: out.first().map_or(0, Vec::len),
            expected: NUM_LANDMARKS * 3,
        })?;
        let presence =
            out.iter().find(|o| o.len() == 1).and_then(|o| o.first()).map_or(1.0, |&l| 1.0 / (1.0 + (-l).exp()));
        let zscale = roi.size / side;
        let points = lm
            .chunks_exact(3)
            .filter_map(|c| match *c {
                [x, y, z] => {
                    let p = map.transform_point2(Vec2::new(x, y));
                    Some(Vec3::new(p.x, p.y, z * zscale))
                }
                _ => None, // chunks_exact(3): never
            })
            .collect();
        Ok(MeshLandmarks { points, presence, roi })
    }

    /// Landmarks for a detected face (`passes` passes).
    pub fn run(&self, img: &RgbImage, d: &Detection) -> Result<MeshLandmarks, EstimateError> {
        let mut m = self.run_roi(img, Self::roi_from_detection(d))?;
        for _ in 1..self.passes {
            let Some(roi) = roi_from_landmarks(&m) else { break };
            m = self.run_roi(img, roi)?;
        }
        Ok(m)
    }
}

/// The tracking ROI of a set of landmarks.
pub fn roi_from_landmarks(m: &MeshLandmarks) -> Option<Roi> {
    let (a, b) = (m.xy(ROTATION_LANDMARKS.0)?, m.xy(ROTATION_LANDMARKS.1)?);
    let pts: Vec<Vec2> = m.points.iter().map(|p| p.truncate()).collect();
    Roi::around(&pts, line_angle(a, b), LANDMARK_ROI_SCALE)
}
