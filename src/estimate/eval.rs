//! Landmark accuracy against 68-point annotations (iBUG 300-W scheme; dlib XML or PTS files,
//! [`super::annotations`]): the normalised mean error (NME) of the located feature points over
//! the points both schemes share, divided by the inter-ocular distance (outer eye corners,
//! 36-45, as in 300-W).
//!
//! Shared points ([`DLIB_MAP`]): chin 8 = 2.1; brows 17/19/21 = 4.6/4.4/4.2 and
//! 22/24/26 = 4.1/4.3/4.5 (dlib's brow points lie on the brow's upper edge); eye corners
//! 36/39/42/45 = 3.8/3.12/3.11/3.7, eyelid centres as the mean of the two lid points
//! (37+38 = 3.2, 40+41 = 3.4, 43+44 = 3.1, 46+47 = 3.3); nose tip 30 = 9.3, base 33 = 9.15,
//! alar bases 31/35 = 9.4/9.5; outer lips 48/54/51/57 = 8.4/8.3/8.1/8.2, Cupid's bow
//! 50/52 = 8.9/8.10; inner lips 60/64/62/66 = 2.5/2.4/2.2/2.3.

use glam::Vec2;

use super::annotations::AnnotatedFace;
use super::detect::Detection;
use super::geometry::Rect;
use super::pipeline::Estimator;
use super::points::FeaturePoints;
use crate::fap::tables::{fp, FeaturePointId};

/// MPEG-4 point = mean of these dlib (0-based) landmarks.
pub static DLIB_MAP: &[(FeaturePointId, &[usize])] = &[
    (fp(2, 1), &[8]),
    (fp(4, 6), &[17]),
    (fp(4, 4), &[19]),
    (fp(4, 2), &[21]),
    (fp(4, 1), &[22]),
    (fp(4, 3), &[24]),
    (fp(4, 5), &[26]),
    (fp(3, 8), &[36]),
    (fp(3, 12), &[39]),
    (fp(3, 11), &[42]),
    (fp(3, 7), &[45]),
    (fp(3, 2), &[37, 38]),
    (fp(3, 4), &[40, 41]),
    (fp(3, 1), &[43, 44]),
    (fp(3, 3), &[46, 47]),
    (fp(9, 3), &[30]),
    (fp(9, 15), &[33]),
    (fp(9, 4), &[31]),
    (fp(9, 5), &[35]),
    (fp(8, 4), &[48]),
    (fp(8, 3), &[54]),
    (fp(8, 1), &[51]),
    (fp(8, 2), &[57]),
    (fp(8, 9), &[50]),
    (fp(8, 10), &[52]),
    (fp(2, 5), &[60]),
    (fp(2, 4), &[64]),
    (fp(2, 2), &[62]),
    (fp(2, 3), &[66]),
];

/// The annotated face's MPEG-4 points per [`DLIB_MAP`].
pub fn dlib_points(face: &AnnotatedFace) -> FeaturePoints {
    let mut out = FeaturePoints::default();
    for (id, idx) in DLIB_MAP {
        let pts: Option<Vec<Vec2>> = idx.iter().map(|&i| face.parts.get(i).copied().flatten()).collect();
        if let Some(p) = pts.filter(|p| !p.is_empty()) {
            out.set(*id, p.iter().copied().sum::<Vec2>() / p.len() as f32);
        }
    }
    out
}

/// Inter-ocular distance (outer eye corners 36-45).
pub fn interocular(face: &AnnotatedFace) -> Option<f32> {
    let (a, b) = (face.parts.get(36).copied().flatten()?, face.parts.get(45).copied().flatten()?);
    Some(a.distance(b)).filter(|d| *d > 0.0)
}

/// The result for one face.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FaceResult {
    /// Image file.
    pub image: String,
    /// Face index in its set.
    pub index: usize,
    /// Whether the detector found the face (else the dlib box seeded the mesh).
    pub detected: bool,
    /// NME over the shared points (None when the face failed).
    pub nme: Option<f32>,
    /// Error per point / IOD.
    pub per_point: Vec<(FeaturePointId, f32)>,
    /// Failure, if any.
    pub error: Option<String>,
}

/// The whole evaluation.
#[derive(Clone, Debug, serde::Serialize)]
pub struct EvalReport {
    /// Method name.
    pub method: String,
    /// Per face.
    pub faces: Vec<FaceResult>,
    /// Mean NME over the evaluated faces.
    pub mean_nme: Option<f32>,
    /// Median NME.
    pub median_nme: Option<f32>,
    /// Mean error per point / IOD.
    pub per_point: Vec<(FeaturePointId, f32)>,
}

/// A detection standing in for a missed face: the dlib box, eyes level.
pub fn detection_from_box(r: &Rect) -> Detection {
    let (w, h) = (r.width(), r.height());
    let at = |fx: f32, fy: f32| Vec2::new(r.x0 + fx * w, r.y0 + fy * h);
    Detection {
        rect: *r,
        keypoints: [at(0.3, 0.35), at(0.7, 0.35), at(0.5, 0.6), at(0.5, 0.78), at(0.0, 0.4), at(1.0, 0.4)],
        score: 0.0,
    }
}

/// Evaluate `est` on annotated faces (images already resolved).
pub fn evaluate(est: &Estimator, faces: &[AnnotatedFace]) -> EvalReport {
    let mut results = Vec::new();
    let mut cache: Option<(&std::path::Path, image::RgbImage)> = None;
    for (index, face) in faces.iter().enumerate() {
        let mut res = FaceResult {
            image: face.image.display().to_string(),
            index,
            detected: false,
            nme: None,
            per_point: Vec::new(),
            error: None,
        };
        let img = match &cache {
            Some((path, img)) if *path == face.image.as_path() => img.clone(),
            _ => match super::read_photo(&face.image) {
                Ok(img) => {
                    cache = Some((&face.image, img.clone()));
                    img
                }
                Err(e) => {
                    res.error = Some(e.to_string());
                    results.push(res);
                    continue;
                }
            },
        };
        let Some(iod) = interocular(face) else {
            res.error = Some("no outer eye corners in the annotation".into());
            results.push(res);
            continue;
        };
        let region = face.rect.grown(0.6);
        let det = est.detect(&img, Some(region)).ok().map(|(d, _, _)| d).filter(|d| d.rect.iou(&face.rect) > 0.2);
        res.detected = det.is_some();
        let det = det.unwrap_or_else(|| detection_from_box(&face.rect));
        match est.locate_detection(&img, det, 1, Vec::new()) {
            Ok(loc) => {
                let truth = dlib_points(face);
                let mut sum = 0.0;
                for (id, t) in truth.iter() {
                    if let Some(p) = loc.points.get(id) {
                        let e = p.distance(t) / iod;
                        sum += e;
                        res.per_point.push((id, e));
                    }
                }
                res.nme = (!res.per_point.is_empty()).then(|| sum / res.per_point.len() as f32);
            }
            Err(e) => res.error = Some(e.to_string()),
        }
        results.push(res);
    }
    let mut nmes: Vec<f32> = results.iter().filter_map(|r| r.nme).collect();
    nmes.sort_by(f32::total_cmp);
    let mean_nme = (!nmes.is_empty()).then(|| nmes.iter().sum::<f32>() / nmes.len() as f32);
    let median_nme = nmes.get(nmes.len() / 2).copied();
    let mut per_point = Vec::new();
    for (id, _) in DLIB_MAP {
        let e: Vec<f32> =
            results.iter().flat_map(|r| r.per_point.iter().filter(|(i, _)| i == id).map(|(_, e)| *e)).collect();
        if !e.is_empty() {
            per_point.push((*id, e.iter().sum::<f32>() / e.len() as f32));
        }
    }
    EvalReport { method: est.options.method.name().into(), faces: results, mean_nme, median_nme, per_point }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_dlib_parts_to_feature_points() {
        let mut parts = vec![None; 68];
        parts[36] = Some(Vec2::new(25.0, 20.0));
        parts[45] = Some(Vec2::new(45.0, 20.0));
        parts[8] = Some(Vec2::new(35.0, 48.0));
        parts[37] = Some(Vec2::new(28.0, 18.0));
        parts[38] = Some(Vec2::new(32.0, 18.0));
        let face =
            AnnotatedFace { image: "a.jpg".into(), rect: Rect { x0: 20.0, y0: 10.0, x1: 50.0, y1: 50.0 }, parts };
        assert_eq!(interocular(&face), Some(20.0));
        let p = dlib_points(&face);
        assert_eq!(p.get(fp(2, 1)), Some(Vec2::new(35.0, 48.0)));
        assert_eq!(p.get(fp(3, 8)), Some(Vec2::new(25.0, 20.0)));
        // A lid centre is the mean of its two lid points; a point with a part missing is left out.
        assert_eq!(p.get(fp(3, 2)), Some(Vec2::new(30.0, 18.0)));
        assert_eq!(p.get(fp(3, 4)), None);
    }
}
