//! Face detection with BlazeFace short range (MediaPipe `face_detection_short_range`):
//! SSD anchors, box and keypoint decoding, weighted non-maximum suppression.
//!
//! Constants are MediaPipe's (`face_detection_short_range.pbtxt`: `SsdAnchorsCalculator`,
//! `TensorsToDetectionsCalculator`), collected in [`BLAZEFACE`].

use glam::{Affine2, Vec2};
use image::RgbImage;

use super::geometry::{Point, Rect};
use super::model::{ModelPaths, Net, FACE_DETECTION_ONNX};
use super::EstimateError;

/// BlazeFace short-range configuration.
#[derive(Clone, Copy, Debug)]
pub struct BlazeFaceConfig {
    /// Input side (128).
    pub side: usize,
    /// Anchor strides per layer.
    pub strides: [usize; 4],
    /// Anchors per cell and layer (aspect ratio 1 plus the interpolated scale).
    pub anchors_per_layer: usize,
    /// Values per anchor in the regressor output (4 box + 6 x 2 keypoints).
    pub values_per_anchor: usize,
    /// Keypoints per detection.
    pub keypoints: usize,
    /// Score clipping before the sigmoid.
    pub score_clip: f32,
    /// Minimum score after the sigmoid.
    pub min_score: f32,
    /// IoU above which detections are merged.
    pub nms_iou: f32,
    /// Input value range.
    pub input_range: (f32, f32),
}

/// MediaPipe's values.
pub const BLAZEFACE: BlazeFaceConfig = BlazeFaceConfig {
    side: 128,
    strides: [8, 16, 16, 16],
    anchors_per_layer: 2,
    values_per_anchor: 16,
    keypoints: 6,
    score_clip: 100.0,
    min_score: 0.5,
    nms_iou: 0.3,
    input_range: (-1.0, 1.0),
};

/// Keypoint order of a BlazeFace detection (subject's right eye first: it is on the image's
/// left for a frontal face).
pub mod keypoint {
    /// Subject's right eye.
    pub const RIGHT_EYE: usize = 0;
    /// Subject's left eye.
    pub const LEFT_EYE: usize = 1;
    /// Nose tip.
    pub const NOSE: usize = 2;
    /// Mouth centre.
    pub const MOUTH: usize = 3;
    /// Right ear tragion.
    pub const RIGHT_EAR: usize = 4;
    /// Left ear tragion.
    pub const LEFT_EAR: usize = 5;
}

/// One detected face in image pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct Detection {
    /// Box.
    pub rect: Rect,
    /// The six keypoints ([`keypoint`]).
    pub keypoints: [Point; 6],
    /// Score 0..1.
    pub score: f32,
}

/// SSD anchor centres in normalised input coordinates (fixed anchor size 1x1).
pub fn anchors(cfg: &BlazeFaceConfig) -> Vec<Vec2> {
    let mut out = Vec::new();
    let mut layer = 0;
    while let Some(&stride) = cfg.strides.get(layer) {
        let mut same = 0;
        while cfg.strides.get(layer + same) == Some(&stride) {
            same += 1;
        }
        let n = cfg.side.div_ceil(stride);
        for y in 0..n {
            for x in 0..n {
                let c = Vec2::new((x as f32 + 0.5) / n as f32, (y as f32 + 0.5) / n as f32);
                for _ in 0..same * cfg.anchors_per_layer {
                    out.push(c);
                }
            }
        }
        layer += same;
    }
    out
}

/// The detector.
#[derive(Clone, Debug)]
pub struct FaceDetector {
    net: Net,
    anchors: Vec<Vec2>,
    cfg: BlazeFaceConfig,
}

impl FaceDetector {
    /// Load the built-in model or `paths.detector`.
    pub fn new(paths: &ModelPaths) -> Result<Self, EstimateError> {
        let cfg = BLAZEFACE;
        let net = Net::load("face_detection_short_range", FACE_DETECTION_ONNX, paths.detector.as_deref(), cfg.side)?;
        Ok(FaceDetector { net, anchors: anchors(&cfg), cfg })
    }

    /// All faces in `region` of the image (the whole image when `None`), best first.
    /// The region is letterboxed into the square input (aspect kept, black padding).
    pub fn detect(&self, img: &RgbImage, region: Option<Rect>) -> Result<Vec<Detection>, EstimateError> {
        let full = Rect { x0: 0.0, y0: 0.0, x1: img.width() as f32, y1: img.height() as f32 };
        let r = region.unwrap_or(full);
        let side = self.cfg.side as f32;
        let extent = r.width().max(r.height());
        if !(extent >= 1.0) {
            return Ok(Vec::new());
        }
        // input pixel -> image pixel: centre the region in the square.
        let s = extent / side;
        let origin = r.center() - Vec2::splat(extent / 2.0);
        let map = Affine2::from_scale_angle_translation(Vec2::splat(s), 0.0, origin);
        let (lo, hi) = self.cfg.input_range;
        let out = self.net.run_image(img, &map, (lo, hi), false)?;
        let n = self.anchors.len();
        let (mut regs, mut scores) = (None, None);
        for o in &out {
            if o.len() == n * self.cfg.values_per_anchor {
                regs = Some(o);
            } else if o.len() == n {
                scores = Some(o);
            }
        }
        let name = "face_detection_short_range";
        let regs =
            regs.ok_or(EstimateError::ModelOutput { name, got: out.first().map_or(0, Vec::len), expected: n * 16 })?;
        let scores =
            scores.ok_or(EstimateError::ModelOutput { name, got: out.get(1).map_or(0, Vec::len), expected: n })?;
        let mut dets = decode(&self.cfg, &self.anchors, regs, scores);
        let to_img = |p: Vec2| map.transform_point2(p * side);
        for d in &mut dets {
            let a = to_img(Vec2::new(d.rect.x0, d.rect.y0));
            let b = to_img(Vec2::new(d.rect.x1, d.rect.y1));
            d.rect = Rect { x0: a.x, y0: a.y, x1: b.x, y1: b.y };
            for k in &mut d.keypoints {
                *k = to_img(*k);
            }
        }
        Ok(dets)
    }
}

/// Decode raw outputs into detections in normalised input coordinates, sigmoid scores,
/// thresholded and merged by weighted non-maximum suppression.
pub fn decode(cfg: &BlazeFaceConfig, anchors: &[Vec2], regs: &[f32], scores: &[f32]) -> Vec<Detection> {
    let side = cfg.side as f32;
    let mut cands = Vec::new();
    for (i, a) in anchors.iter().enumerate() {
        let Some(&raw) = scores.get(i) else { break };
        let score = 1.0 / (1.0 + (-raw.clamp(-cfg.score_clip, cfg.score_clip)).exp());
        if !(score >= cfg.min_score) {
            continue;
        }
        let Some(r) = regs.get(i * cfg.values_per_anchor..(i + 1) * cfg.values_per_anchor) else { break };
        // Box centre offset and size, then six (x, y) keypoints.
        let &[dx, dy, w, h, ref kps @ ..] = r else { break };
        if kps.len() < 12 {
            break;
        }
        let c = *a + Vec2::new(dx, dy) / side;
        let half = Vec2::new(w, h) / side / 2.0;
        if !(c.is_finite() && half.is_finite() && half.x > 0.0 && half.y > 0.0) {
            continue;
        }
        let mut kp = [Vec2::ZERO; 6];
        for (p, xy) in kp.iter_mut().zip(kps.chunks_exact(2)) {
            if let &[x, y] = xy {
                *p = *a + Vec2::new(x, y) / side;
            }
        }
        cands.push(Detection {
            rect: Rect { x0: c.x - half.x, y0: c.y - half.y, x1: c.x + half.x, y1: c.y + half.y },
            keypoints: kp,
            score,
        });
    }
    weighted_nms(cands, cfg.nms_iou)
}

/// MediaPipe's "weighted" suppression: each kept detection is the score-weighted mean of
/// the candidates overlapping the best one by more than `iou`.
pub fn weighted_nms(mut cands: Vec<Detection>, iou: f32) -> Vec<Detection> {
    cands.sort_by(|a, b| b.score.total_cmp(&a.score));
    let mut out = Vec::new();
    while let Some(best) = cands.first().cloned() {
        let (group, rest): (Vec<_>, Vec<_>) = cands.into_iter().partition(|c| c.rect.iou(&best.rect) > iou);
        cands = rest;
        let group = if group.is_empty() { vec![best.clone()] } else { group };
        let w: f32 = group.iter().map(|d| d.score).sum();
        let mut m = Detection {
            rect: Rect { x0: 0.0, y0: 0.0, x1: 0.0, y1: 0.0 },
            keypoints: [Vec2::ZERO; 6],
            score: best.score,
        };
        for d in &group {
            let f = d.score / w;
            m.rect.x0 += d.rect.x0 * f;
            m.rect.y0 += d.rect.y0 * f;
            m.rect.x1 += d.rect.x1 * f;
            m.rect.y1 += d.rect.y1 * f;
            for (a, b) in m.keypoints.iter_mut().zip(&d.keypoints) {
                *a += *b * f;
            }
        }
        out.push(m);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn anchor_count_matches_model() {
        let a = anchors(&BLAZEFACE);
        assert_eq!(a.len(), 896);
        assert_eq!(a[0], Vec2::new(0.5 / 16.0, 0.5 / 16.0));
        assert_eq!(a[512], Vec2::new(0.5 / 8.0, 0.5 / 8.0));
    }

    #[test]
    fn nms_merges_overlaps_and_keeps_separate_faces() {
        let d = |x: f32, s: f32| Detection {
            rect: Rect { x0: x, y0: 0.0, x1: x + 10.0, y1: 10.0 },
            keypoints: [Vec2::new(x, 0.0); 6],
            score: s,
        };
        let out = weighted_nms(vec![d(0.0, 0.9), d(1.0, 0.9), d(50.0, 0.6)], 0.3);
        assert_eq!(out.len(), 2);
        assert!((out[0].rect.x0 - 0.5).abs() < 1e-5);
        assert_eq!(out[1].rect.x0, 50.0);
    }

    #[test]
    fn decode_ignores_low_scores_and_short_outputs() {
        let a = anchors(&BLAZEFACE);
        let regs = vec![0.0f32; 896 * 16];
        let mut scores = vec![-10.0f32; 896];
        assert!(decode(&BLAZEFACE, &a, &regs, &scores).is_empty());
        scores[3] = 5.0;
        // zero-size box is rejected rather than producing a degenerate face
        assert!(decode(&BLAZEFACE, &a, &regs, &scores).is_empty());
        assert!(decode(&BLAZEFACE, &a, &regs[..10], &scores).is_empty());
    }

    #[test]
    fn decode_with_too_few_values_per_anchor_finds_nothing() {
        // A valid box but only 8 values per anchor: no room for the six keypoints.
        let cfg = BlazeFaceConfig { values_per_anchor: 8, ..BLAZEFACE };
        let a = anchors(&cfg);
        let mut regs = vec![0.0f32; a.len() * 8];
        regs[2] = 20.0;
        regs[3] = 20.0;
        let mut scores = vec![-10.0f32; a.len()];
        scores[0] = 5.0;
        assert!(decode(&cfg, &a, &regs, &scores).is_empty());
        // The same box with room for its keypoints is found.
        let mut regs16 = vec![0.0f32; a.len() * 16];
        regs16[2] = 20.0;
        regs16[3] = 20.0;
        assert_eq!(decode(&BLAZEFACE, &anchors(&BLAZEFACE), &regs16, &scores).len(), 1);
    }
}
