//! The closed loop: render the neutral face and every case, locate the feature points on each
//! picture, estimate the case's FAPs against the neutral render, compare.

use crate::estimate::faps::{FapOptions, LipContours};
use crate::estimate::points::PhotoPoints;
use crate::estimate::refine::RefineOptions;
use crate::estimate::sequence::{build_sequence, photo_points, LocatedPhoto, Refiner, SequenceOptions};
use crate::estimate::Estimator;
use crate::face::Avatar;
use crate::render::play::PlayOptions;

use super::oracle::Oracle;
use super::report::{compare_case, CaseReport, Report};
use super::scene::render_case;
use super::set::Case;
use super::SynthesisError;

/// Options of [`evaluate`].
#[derive(Clone, Debug)]
pub struct EvalOptions {
    /// Picture side (square pictures).
    pub side: u32,
    /// Rendering (size is overridden per case).
    pub play: PlayOptions,
    /// Estimation. The default measures only the outer lip contour: an avatar whose tables
    /// move the same lip vertices for an inner FAP and its outer twin (the sample avatar)
    /// would otherwise get the lip motion twice ([`LipContours`]).
    pub sequence: SequenceOptions,
    /// Where the feature points come from.
    pub points: PointSource,
    /// Patch tracking of the landmarks against the neutral render (None: landmarks as
    /// located), as `fba estimate` does with a neutral photo.
    pub refine: Option<RefineOptions>,
}

/// Where the feature points of each picture come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PointSource {
    /// Located on the render by the photo pipeline (the closed loop).
    #[default]
    Landmarks,
    /// The avatar's own feature points, posed and projected ([`super::oracle`]): what perfect
    /// landmarks would give.
    Oracle,
}

impl std::str::FromStr for PointSource {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "landmarks" => Ok(PointSource::Landmarks),
            "oracle" => Ok(PointSource::Oracle),
            _ => Err(format!("unknown point source '{s}' (landmarks, oracle)")),
        }
    }
}

impl Default for EvalOptions {
    fn default() -> Self {
        EvalOptions {
            side: 480,
            play: PlayOptions::default(),
            sequence: SequenceOptions {
                faps: FapOptions { lips: LipContours::Outer, ..FapOptions::default() },
                ..SequenceOptions::default()
            },
            points: PointSource::Landmarks,
            refine: Some(RefineOptions::default()),
        }
    }
}

fn locate(est: &Estimator, img: &image::RgbImage, name: &str) -> Result<LocatedPhoto, String> {
    let loc = est.locate(img, None).map_err(|e| e.to_string())?;
    Ok(photo_points(est, name, img, &loc))
}

/// Evaluate `cases` on `avatar` (`avatar_name` for the report). Only the neutral render
/// failing is an error; a case that cannot be located is reported as failed.
pub fn evaluate(
    est: &Estimator,
    avatar: &Avatar,
    avatar_name: &str,
    cases: &[Case],
    opts: &EvalOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Report, SynthesisError> {
    let neutral_case = Case { name: "neutral".into(), faps: Vec::new(), scale: 1.0, shift: [0.0, 0.0] };
    if opts.points == PointSource::Oracle {
        return evaluate_oracle(avatar, avatar_name, cases, &neutral_case, opts, progress);
    }
    let neutral_img = render_case(avatar, &neutral_case, opts.side, &opts.play)?;
    let neutral = locate(est, &neutral_img, "neutral").map_err(SynthesisError::Neutral)?;
    let refiner = opts.refine.map(|r| Refiner::new(&neutral_img, &neutral.points, opts.sequence.registration, r));
    let mut out = Vec::with_capacity(cases.len());
    for (i, case) in cases.iter().enumerate() {
        let img = render_case(avatar, case, opts.side, &opts.play)?;
        out.push(estimate_case(est, &neutral, refiner.as_ref(), case, &img, &opts.sequence));
        progress(i + 1, cases.len());
    }
    Ok(Report { avatar: avatar_name.into(), side: opts.side, cases: out })
}

fn oracle_photo(points: crate::estimate::points::FeaturePoints, name: &str, side: u32) -> LocatedPhoto {
    let points = PhotoPoints {
        image: name.into(),
        width: side,
        height: side,
        method: "oracle".into(),
        points,
        ..PhotoPoints::default()
    };
    LocatedPhoto { points, canonical_neutral: None }
}

fn evaluate_oracle(
    avatar: &Avatar,
    avatar_name: &str,
    cases: &[Case],
    neutral_case: &Case,
    opts: &EvalOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Report, SynthesisError> {
    let oracle = Oracle::new(avatar);
    let at = |case: &Case| oracle.case_points(avatar, case, opts.side, &opts.play);
    let neutral = oracle_photo(at(neutral_case)?, "neutral", opts.side);
    let mut out = Vec::with_capacity(cases.len());
    for (i, case) in cases.iter().enumerate() {
        let photo = oracle_photo(at(case)?, &case.name, opts.side);
        let (seq, report, _) = build_sequence(Some(&neutral), vec![(case.name.clone(), Ok(photo))], &opts.sequence);
        out.push(match seq.frames.first() {
            Some(f) => compare_case(case, Ok(f)),
            None => compare_case(case, Err(report.frames.first().map(|p| p.messages.join("; ")).unwrap_or_default())),
        });
        progress(i + 1, cases.len());
    }
    Ok(Report { avatar: format!("{avatar_name} (oracle points)"), side: opts.side, cases: out })
}

/// Estimate one rendered case against the located neutral render.
pub fn estimate_case(
    est: &Estimator,
    neutral: &LocatedPhoto,
    refiner: Option<&Refiner>,
    case: &Case,
    img: &image::RgbImage,
    opts: &SequenceOptions,
) -> CaseReport {
    let mut located = locate(est, img, &case.name);
    if let (Ok(photo), Some(r)) = (located.as_mut(), refiner) {
        r.refine(photo, img);
    }
    let failure = located.as_ref().err().cloned();
    let frames = vec![(case.name.clone(), located.map_err(crate::estimate::EstimateError::Degenerate))];
    let (seq, report, _) = build_sequence(Some(neutral), frames, opts);
    match (failure, seq.frames.first()) {
        (Some(e), _) => compare_case(case, Err(e)),
        (None, Some(f)) => compare_case(case, Ok(f)),
        (None, None) => {
            let why = report.frames.first().map(|p| p.messages.join("; ")).unwrap_or_default();
            compare_case(case, Err(why))
        }
    }
}
