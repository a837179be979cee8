//! The face tracker: the Face Mesh ROI of frame n+1 is the one frame n's landmarks give
//! ([`roi_from_landmarks`], MediaPipe's tracking loop); the detector runs only on the first
//! frame, when the tracked mesh's confidence falls, when the ROI leaves the picture, or every
//! [`TrackOptions::redetect_every`] frames.

use image::RgbImage;

use super::eyes::{IrisCache, IrisOptions, Reuse};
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
    /// On tracked frames, carry the irises over while the eyes look unchanged.
    pub irises: IrisOptions,
}

impl Default for TrackOptions {
    fn default() -> Self {
        TrackOptions {
            track: true,
            redetect_every: 100,
            min_confidence: 0.8,
            iris: true,
            irises: IrisOptions::default(),
        }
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
    irises: Option<IrisCache>,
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
    /// The iris model ran on this frame (else its irises were carried over, or it is off).
    pub iris_ran: bool,
}

fn inside(roi: &Roi, img: &RgbImage) -> bool {
    let (w, h) = (img.width() as f32, img.height() as f32);
    let c = roi.center;
    c.x >= 0.0 && c.y >= 0.0 && c.x < w && c.y < h && roi.size > 16.0 && roi.size < 4.0 * w.max(h)
}

impl Tracker {
    /// A tracker with no face yet.
    pub fn new(options: TrackOptions) -> Self {
        Tracker { options, previous: None, since_detection: 0, irises: None }
    }

    /// Forget the face (the next frame is detected).
    pub fn reset(&mut self) {
        self.previous = None;
        self.irises = None;
    }

    /// Locate the face in the next frame.
    pub fn step(&mut self, est: &Estimator, img: &RgbImage) -> Result<Tracked, EstimateError> {
        let o = self.options;
        let iris = o.iris && est.options.iris;
        let due = o.redetect_every > 0 && self.since_detection >= o.redetect_every;
        let roi = self.previous.as_ref().filter(|_| o.track && !due).and_then(roi_from_landmarks);
        if let Some(roi) = roi.filter(|r| inside(r, img)) {
            if let Ok(located) = est.locate_roi(img, roi, false) {
                let confidence = located.mesh.as_ref().map_or(0.0, |m| m.presence);
                if confidence >= o.min_confidence {
                    let (located, iris_ran) = if iris { self.add_irises(est, img, located)? } else { (located, false) };
                    self.previous = located.mesh.clone();
                    self.since_detection += 1;
                    return Ok(Tracked { located, found: Found::Tracked, confidence, iris_ran });
                }
            }
        }
        self.previous = None;
        let located = est.locate(img, None)?;
        let confidence = located.mesh.as_ref().map_or(0.0, |m| m.presence);
        self.previous = located.mesh.clone();
        self.since_detection = 0;
        self.irises = match (&located.mesh, located.irises) {
            (Some(m), Some(i)) => IrisCache::new(img, m, i, false),
            _ => None,
        };
        let iris_ran = located.irises.is_some();
        Ok(Tracked { located, found: Found::Detected, confidence, iris_ran })
    }

    /// The irises of a tracked frame: carried over from the last frame the model ran on
    /// while its eyes look the same ([`super::eyes`]), else the model's.
    fn add_irises(
        &mut self,
        est: &Estimator,
        img: &RgbImage,
        mut located: Located,
    ) -> Result<(Located, bool), EstimateError> {
        let Some(mesh) = located.mesh.clone() else { return Ok((located, false)) };
        let o = self.options.irises;
        let decision = match self.irises.as_mut().filter(|_| o.reuse) {
            Some(cache) => cache.reuse(img, &mesh, &o),
            None => Reuse::Run(f32::INFINITY),
        };
        match decision {
            Reuse::Carried(irises, change) => {
                located
                    .messages
                    .push(format!("irises carried over (eye patches changed by {change:.2} of their contrast)"));
                Ok((est.with_irises(located, irises), false))
            }
            Reuse::Run(change) => {
                if change.is_finite() {
                    located.messages.push(format!("iris model: an eye patch changed by {change:.2} of its contrast"));
                }
                let irises = est.iris_model().run(img, &mesh)?;
                self.irises = IrisCache::new(img, &mesh, irises, change < o.max_change);
                Ok((est.with_irises(located, irises), true))
            }
        }
    }
}
