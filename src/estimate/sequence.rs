//! Photos to a [`FapSequence`]: locate every photo (in parallel), register each onto the
//! neutral face, and compute its FAPs. The neutral face is a photo (`--neutral`, the seed's
//! way), or, without one, the canonical face fitted to each photo (its rigid points, in the
//! photo's own pose), which the report says.

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::faps::{compute_frame, measure_fapu, FaceExtras, FapOptions};
use super::pipeline::{Estimator, Located};
use super::points::{FeaturePoints, PhotoPoints, PointsFile, FORMAT};
use super::refine::{refine_points, Pyramid, RefineOptions};
use super::register::{register, Registration};
use super::{read_photo, EstimateError};
use crate::fap::{FapFrame, FapSequence};

/// Options of [`build_sequence`].
#[derive(Clone, Debug)]
pub struct SequenceOptions {
    /// Registration onto the neutral frame.
    pub registration: Registration,
    /// FAP set and lip reference.
    pub faps: FapOptions,
    /// Frame rate written to the sequence.
    pub frame_rate: f64,
    /// Sequence name.
    pub name: String,
}

impl Default for SequenceOptions {
    fn default() -> Self {
        SequenceOptions {
            registration: Registration::Similarity,
            faps: FapOptions::default(),
            frame_rate: 25.0,
            name: "fba estimate".into(),
        }
    }
}

/// A located photo, as points plus the canonical neutral fitted to it.
#[derive(Clone, Debug)]
pub struct LocatedPhoto {
    /// Points, irises, head pose and messages.
    pub points: PhotoPoints,
    /// The canonical face fitted to this photo (mesh: 3D pose; else 2D similarity).
    pub canonical_neutral: Option<PhotoPoints>,
}

/// Convert a pipeline result.
pub fn photo_points(est: &Estimator, image: &str, img: &image::RgbImage, loc: &Located) -> LocatedPhoto {
    let points = PhotoPoints {
        image: image.to_string(),
        width: img.width(),
        height: img.height(),
        method: est.options.method.name().into(),
        points: loc.points.clone(),
        irises: loc.irises,
        head: loc.head,
        faces: loc.faces,
        messages: loc.messages.clone(),
        faps: Default::default(),
        neutral_fit: None,
    };
    let canonical_neutral = match &loc.mesh {
        Some(m) => est.canonical().neutral_for_mesh(m, loc.irises.as_ref()).map(|(p, _)| p),
        None => est.canonical().neutral_for_points(&loc.points, loc.irises.as_ref()),
    }
    .map(|p| PhotoPoints {
        image: image.to_string(),
        width: img.width(),
        height: img.height(),
        method: "canonical-fit".into(),
        points: p,
        ..PhotoPoints::default()
    });
    LocatedPhoto { points, canonical_neutral }
}

/// Locate one photo file.
pub fn locate_file(est: &Estimator, path: &Path) -> Result<(LocatedPhoto, Located, image::RgbImage), EstimateError> {
    let img = read_photo(path)?;
    let loc = est.locate(&img, None)?;
    let name = path.display().to_string();
    Ok((photo_points(est, &name, &img, &loc), loc, img))
}

/// Locate many photo files in parallel (rayon), in input order, refining each against the
/// neutral picture when a [`Refiner`] is given. `each` is called once per photo as it
/// finishes (progress bars, overlays).
pub fn locate_files<F>(
    est: &Estimator,
    paths: &[PathBuf],
    refiner: Option<&Refiner>,
    each: F,
) -> Vec<Result<LocatedPhoto, EstimateError>>
where
    F: Fn(&Path, &Result<(LocatedPhoto, Located, image::RgbImage), EstimateError>) + Sync,
{
    paths
        .par_iter()
        .map(|p| {
            let mut r = locate_file(est, p);
            if let (Ok((lp, _, img)), Some(refiner)) = (r.as_mut(), refiner) {
                refiner.refine(lp, img);
            }
            each(p, &r);
            r.map(|(lp, _, _)| lp)
        })
        .collect()
}

/// Patch tracking against a neutral picture ([`super::refine`]): its pyramid, its located
/// points, and how frames are registered onto it.
#[derive(Clone, Debug)]
pub struct Refiner {
    pyramid: Pyramid,
    points: FeaturePoints,
    neutral_head: Option<[f32; 3]>,
    registration: Registration,
    options: RefineOptions,
}

impl Refiner {
    /// Keep a located neutral picture.
    pub fn new(
        img: &image::RgbImage,
        neutral: &PhotoPoints,
        registration: Registration,
        options: RefineOptions,
    ) -> Refiner {
        Refiner {
            pyramid: Pyramid::new(img, options.levels),
            points: neutral.points.clone(),
            neutral_head: neutral.head,
            registration,
            options,
        }
    }

    /// Move the located points of `photo` that patch tracking finds better to their tracked
    /// positions, and say how many in its messages.
    pub fn refine(&self, photo: &mut LocatedPhoto, img: &image::RgbImage) {
        let Ok(map) = register(&self.points, &photo.points.points, self.registration) else { return };
        let pyramid = Pyramid::new(img, self.options.levels);
        let (points, report) =
            refine_points(&self.pyramid, &self.points, &pyramid, &photo.points.points, map, &self.options);
        photo.points.points = points;
        if let (Some(min), Some(nod)) = (self.options.pitch_min_nod, report.nod) {
            if let Some(note) = pitch_without_nod(&mut photo.points.head, self.neutral_head, nod, min) {
                photo.points.messages.push(note);
            }
        }
        photo.points.messages.push(format!(
            "patch tracking against the neutral picture moved {} of {} points",
            report.tracked.len(),
            report.tracked.len() + report.kept.len()
        ));
    }
}

/// Give `head` the neutral's pitch when the measured `nod` (a fraction of the inner-eye
/// distance, [`super::refine::RefineReport::nod`]) is under `min` or points against the pose
/// fit's pitch ([`RefineOptions::pitch_min_nod`]); the note says so.
fn pitch_without_nod(head: &mut Option<[f32; 3]>, neutral: Option<[f32; 3]>, nod: f32, min: f32) -> Option<String> {
    let (Some(h), Some(n)) = (head.as_mut(), neutral) else { return None };
    let pitch = h[0] - n[0];
    if nod.abs() >= min && nod * pitch > 0.0 || pitch == 0.0 {
        return None;
    }
    h[0] = n[0];
    Some(format!(
        "head pitch {:.0} AU not sent: the tracked nose moved {nod:+.4} of the eye distance against the eyes (at least {min} the same way needed)",
        pitch / 1e-5
    ))
}

/// Points with the canonical neutral computed without a mesh (for `--points` input).
pub fn from_points(est: &Estimator, mut p: PhotoPoints) -> LocatedPhoto {
    // Report-only fields are recomputed.
    p.messages.clear();
    p.faps.clear();
    if p.method.is_empty() {
        p.method = "manual".into();
    }
    let fitted = p.neutral_fit.clone().or_else(|| est.canonical().neutral_for_points(&p.points, p.irises.as_ref()));
    let canonical_neutral = fitted.map(|n| PhotoPoints {
        image: p.image.clone(),
        width: p.width,
        height: p.height,
        method: "canonical-fit".into(),
        points: n,
        ..PhotoPoints::default()
    });
    LocatedPhoto { points: p, canonical_neutral }
}

fn extras(p: &PhotoPoints) -> FaceExtras {
    FaceExtras { irises: p.irises, head: p.head }
}

/// One frame's FAPs against a neutral face.
pub fn frame_faps(
    number: u32,
    neutral: &PhotoPoints,
    frame: &PhotoPoints,
    opts: &SequenceOptions,
) -> Result<(FapFrame, crate::fap::Fapu, Vec<String>), EstimateError> {
    let fapu = measure_fapu(&neutral.points)?;
    let map = register(&neutral.points, &frame.points, opts.registration)?;
    let registered = frame.points.map(|p| map.transform_point2(p));
    let mut ex = extras(frame);
    if let Some(irises) = ex.irises.as_mut() {
        for ir in irises.iter_mut().flatten() {
            let c = map.transform_point2(glam::Vec2::from(ir.center));
            ir.center = c.to_array();
            ir.radius *= map.matrix2.determinant().abs().sqrt();
            ir.eye = ir.eye.map(|e| e.map(|p| map.transform_point2(p)));
        }
    }
    let (f, notes) = compute_frame(number, &neutral.points, &extras(neutral), &registered, &ex, &fapu, &opts.faps);
    Ok((f, fapu, notes))
}

/// Build the sequence and the report. `neutral`: a located neutral photo, or `None` for the
/// canonical fit. A frame's number is its photo's position; photos that failed keep their
/// message in the report and produce no FAP frame (the numbers then skip them); the returned
/// count says how many failed.
pub fn build_sequence(
    neutral: Option<&LocatedPhoto>,
    frames: Vec<(String, Result<LocatedPhoto, EstimateError>)>,
    opts: &SequenceOptions,
) -> (FapSequence, PointsFile, usize) {
    let mut seq = FapSequence::new(opts.name.clone(), opts.frame_rate);
    let mut report = PointsFile {
        format: FORMAT.into(),
        version: 1,
        neutral: neutral.map(|n| n.points.clone()),
        neutral_source: if neutral.is_some() { "photo".into() } else { "canonical-fit".into() },
        fapu: None,
        frames: Vec::new(),
    };
    let mut failed = 0;
    for (i, (name, r)) in frames.into_iter().enumerate() {
        let number = i as u32;
        match r {
            Err(e) => {
                failed += 1;
                report.frames.push(PhotoPoints {
                    image: name,
                    method: "failed".into(),
                    messages: vec![e.to_string()],
                    ..PhotoPoints::default()
                });
            }
            Ok(lp) => {
                let mut p = lp.points;
                let neutral_points = match neutral {
                    Some(n) => Some(&n.points),
                    None => lp.canonical_neutral.as_ref(),
                };
                let result = match neutral_points {
                    Some(n) => frame_faps(number, n, &p, opts),
                    None => Err(EstimateError::Degenerate("the canonical face could not be fitted".into())),
                };
                match result {
                    Ok((f, fapu, notes)) => {
                        if neutral.is_none() {
                            p.neutral_fit = lp.canonical_neutral.as_ref().map(|n| n.points.clone());
                            p.messages
                                .push("neutral face estimated by fitting the canonical face (no --neutral)".into());
                        }
                        if report.fapu.is_none() || neutral.is_none() {
                            report.fapu = Some(fapu);
                        }
                        p.messages.extend(notes);
                        p.faps = f
                            .masked()
                            .filter_map(|n| Some((crate::fap::tables::fap(n)?.name.to_string(), f.get(n)?)))
                            .collect();
                        seq.frames.push(f);
                    }
                    Err(e) => {
                        failed += 1;
                        p.messages.push(format!("no FAPs: {e}"));
                    }
                }
                report.frames.push(p);
            }
        }
    }
    (seq, report, failed)
}

#[cfg(test)]
mod tests {
    use super::pitch_without_nod;

    #[test]
    fn pitch_is_kept_only_with_a_nod_the_same_way() {
        let neutral = Some([0.10, 0.2, 0.3]);
        // Pitched down by 0.08 rad with the nose 0.02 of the eye distance down: kept.
        let mut h = Some([0.18, 0.25, 0.3]);
        assert_eq!(pitch_without_nod(&mut h, neutral, 0.02, 0.008), None);
        assert_eq!(h, Some([0.18, 0.25, 0.3]));
        // The same pitch with no nod, or a nod the other way: the neutral's pitch, yaw kept.
        for nod in [0.001, -0.02] {
            let mut h = Some([0.18, 0.25, 0.3]);
            let note = pitch_without_nod(&mut h, neutral, nod, 0.008).unwrap();
            assert!(note.starts_with("head pitch 8000 AU not sent"), "{note}");
            assert_eq!(h, Some([0.10, 0.25, 0.3]));
        }
        // Nothing to compare without a neutral pose.
        let mut h = Some([0.18, 0.25, 0.3]);
        assert_eq!(pitch_without_nod(&mut h, None, 0.0, 0.008), None);
    }
}
