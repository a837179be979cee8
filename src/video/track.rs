//! The face tracker: the Face Mesh ROI of frame n+1 is the one frame n's landmarks give
//! ([`roi_from_landmarks`], MediaPipe's tracking loop); the detector runs only on the first
//! frame, when the tracked mesh's confidence falls, when the ROI leaves the picture, or every
//! [`TrackOptions::redetect_every`] frames.

use image::RgbImage;

use super::eyes::{IrisCache, IrisOptions, Reuse};
use crate::estimate::geometry::Roi;
use crate::estimate::iris::Irises;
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
    /// The iris model ran on this frame, on one eye or both (else its irises were carried
    /// over, or it is off).
    pub iris_ran: bool,
    /// Eyes the iris model ran on (0, 1 or 2).
    pub iris_eyes: u32,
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
                    let (located, iris_eyes) = if iris { self.add_irises(est, img, located)? } else { (located, 0) };
                    self.previous = located.mesh.clone();
                    self.since_detection += 1;
                    let iris_ran = iris_eyes > 0;
                    return Ok(Tracked { located, found: Found::Tracked, confidence, iris_ran, iris_eyes });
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
        let iris_eyes = if iris_ran { 2 } else { 0 };
        Ok(Tracked { located, found: Found::Detected, confidence, iris_ran, iris_eyes })
    }

    /// The irises of a tracked frame, eye by eye: carried over from the last frame the model
    /// ran on for that eye while the eye looks the same ([`super::eyes`]), else the model's;
    /// and how many eyes the model ran on.
    fn add_irises(
        &mut self,
        est: &Estimator,
        img: &RgbImage,
        mut located: Located,
    ) -> Result<(Located, u32), EstimateError> {
        let Some(mesh) = located.mesh.clone() else { return Ok((located, 0)) };
        let o = self.options.irises;
        let decisions = match self.irises.as_mut().filter(|_| o.reuse) {
            Some(cache) => cache.reuse(img, &mesh, &o),
            None => [Reuse::Run(f32::INFINITY), Reuse::Run(f32::INFINITY)],
        };
        let mut irises: Irises = [None, None];
        let mut ran = 0;
        for (k, (slot, decision)) in irises.iter_mut().zip(&decisions).enumerate() {
            let eye = EYES.get(k).copied().unwrap_or_default();
            match *decision {
                Reuse::Carried(iris, change) => {
                    *slot = iris;
                    located
                        .messages
                        .push(format!("{eye} iris carried over (eye patch changed by {change:.2} of its contrast)"));
                }
                Reuse::Run(change) => {
                    if change.is_finite() {
                        located
                            .messages
                            .push(format!("{eye} iris model: the eye patch changed by {change:.2} of its contrast"));
                    }
                    *slot = est.iris_model().run_one(img, &mesh, k)?;
                    ran += 1;
                }
            }
        }
        let settled = |d: &Reuse| d.change() < o.max_change;
        match self.irises.as_mut().filter(|_| o.reuse) {
            Some(cache) => {
                for (k, (d, iris)) in decisions.iter().zip(irises).enumerate() {
                    if matches!(d, Reuse::Run(_)) {
                        cache.update(k, img, &mesh, iris, settled(d));
                    }
                }
            }
            None => self.irises = IrisCache::new(img, &mesh, irises, decisions.iter().all(settled)),
        }
        Ok((est.with_irises(located, irises), ran))
    }
}

/// The eyes in the [`Irises`] order, as messages name them.
const EYES: [&str; 2] = ["left", "right"];
