//! The face tracker: the Face Mesh ROI of frame n+1 is the one frame n's landmarks give
//! ([`roi_from_landmarks`], MediaPipe's tracking loop); the detector runs only on the first
//! frame, when the tracked mesh's confidence falls, when the ROI leaves the picture, or every
//! [`TrackOptions::redetect_every`] frames.

use image::RgbImage;

use crate::estimate::geometry::Roi;
use crate::estimate::mesh::{roi_from_landmarks, MeshLandmarks};
use crate::estimate::{EstimateError, Estimator, Located};

/// Options of the [`Tracker`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TrackOptions {
    /// Track at all (else every frame is detected, the photo path).
    pub track: bool,
    /// Run the detector again after this many tracked frames (0 = only when tracking fails).
    pub redetect_every: u32,
    /// Face presence under which a tracked mesh is dropped and the frame is detected.
    pub min_confidence: f32,
    /// Run the iris model (pupils, eyelids from its eye contour; the blink FAPs need it).
    pub iris: bool,
}

impl Default for TrackOptions {
    fn default() -> Self {
        TrackOptions { track: true, redetect_every: 100, min_confidence: 0.8, iris: true }
    }
}

/// How a frame's face was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Found {
    /// From the previous frame's landmarks.
    Tracked,
    /// By the detector (first frame, lost track, or the periodic check).
    Detected,
}

/// The tracker's state between frames.
#[derive(Clone, Debug)]
pub struct Tracker {
    options: TrackOptions,
    previous: Option<MeshLandmarks>,
    since_detection: u32,
}

/// One frame's result.
#[derive(Clone, Debug)]
pub struct Tracked {
    /// What was located.
    pub located: Located,
    /// How.
    pub found: Found,
    /// Face presence of the mesh (0..1).
    pub confidence: f32,
}

fn inside(roi: &Roi, img: &RgbImage) -> bool {
    let (w, h) = (img.width() as f32, img.height() as f32);
    let c = roi.center;
    c.x >= 0.0 && c.y >= 0.0 && c.x < w && c.y < h && roi.size > 16.0 && roi.size < 4.0 * w.max(h)
}

impl Tracker {
    /// A tracker with no face yet.
    pub fn new(options: TrackOptions) -> Self {
        Tracker { options, previous: None, since_detection: 0 }
    }

    /// Forget the face (the next frame is detected).
    pub fn reset(&mut self) {
        self.previous = None;
    }

    /// Locate the face in the next frame.
    pub fn step(&mut self, est: &Estimator, img: &RgbImage) -> Result<Tracked, EstimateError> {
        let o = self.options;
        let due = o.redetect_every > 0 && self.since_detection >= o.redetect_every;
        let roi = self.previous.as_ref().filter(|_| o.track && !due).and_then(roi_from_landmarks);
        if let Some(roi) = roi.filter(|r| inside(r, img)) {
            if let Ok(located) = est.locate_roi(img, roi, o.iris) {
                let confidence = located.mesh.as_ref().map_or(0.0, |m| m.presence);
                if confidence >= o.min_confidence {
                    self.previous = located.mesh.clone();
                    self.since_detection += 1;
                    return Ok(Tracked { located, found: Found::Tracked, confidence });
                }
            }
        }
        self.previous = None;
        let located = est.locate(img, None)?;
        let confidence = located.mesh.as_ref().map_or(0.0, |m| m.presence);
        self.previous = located.mesh.clone();
        self.since_detection = 0;
        Ok(Tracked { located, found: Found::Detected, confidence })
    }
}
