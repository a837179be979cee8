//! Local motion of the feature points between the neutral picture and the current one, by
//! patch tracking (pyramidal Lucas-Kanade), in place of the landmark model's positions where
//! the model cannot see the motion.
//!
//! A landmark network places each point from the whole face through a learned shape prior: on
//! a picture whose brows rose, or whose lip corners moved outward, it moves those points by a
//! fraction of the real motion (measured in `docs/synthesis-eval.md`: brows at a quarter, lip
//! stretch at a fifth, with the avatar's own points giving the full motion). The image itself
//! still shows the motion. For each point of [`TRACKED_POINTS`], the patch around the point
//! in the neutral picture is found again in the current picture: warped by the similarity
//! that maps the neutral face onto the current one (head roll, scale, position), started at
//! the landmark model's position, refined by inverse-compositional Lucas-Kanade over an image
//! pyramid, and kept only when the match is good (zero-mean normalised correlation of at least
//! [`RefineOptions::min_correlation`]) and tracking back lands on the neutral point again
//! (within [`RefineOptions::max_round_trip`] pixels). Otherwise the landmark stays.
//!
//! Tracking against the neutral picture (not frame to frame) does not drift.

use glam::{Affine2, Mat2, Vec2};
use image::RgbImage;

use super::brows::{BrowOptions, BROW_POINTS};
use super::canonical::RIGID_POINTS;
use super::chin::ChinOptions;
use super::contour::{contour_shift_with, ContourOptions, EdgeChoice};
use super::geometry::fit_similarity;
use super::lids::LidOptions;
use super::lips::LipOptions;
use super::mouth::{extent, MouthOptions};
use super::points::FeaturePoints;
use crate::fap::tables::{fp, FeaturePointId};

/// The points refined by tracking: the brows (4.1-4.6) and the lip corners (8.3, 8.4), where
/// the landmark model reads a fraction of the motion and the patch keeps its look. The mid-lip
/// points and the chin are not: when the mouth opens, the dark of the mouth enters their
/// patches, and tracking them was measured to lose more than it gains
/// (`docs/synthesis-eval.md`); the chin follows its lower contour instead
/// ([`RefineOptions::chin`]).
pub const TRACKED_POINTS: [FeaturePointId; 8] =
    [fp(4, 1), fp(4, 2), fp(4, 3), fp(4, 4), fp(4, 5), fp(4, 6), fp(8, 3), fp(8, 4)];

/// The points found by a correlation search (`search`) instead of Lucas-Kanade: the outer lip
/// corners. A corner's patch is mostly the lip line, an edge along the very direction in which
/// a stretch or a squeeze moves it, so Lucas-Kanade measures mostly its motion across the line
/// (with Lucas-Kanade corners the mask's lip stretch / squeeze read a median gain of 0.21:
/// `docs/synthesis-eval.md`); the corner's tip is seen only by comparing whole patches over
/// the range a corner can move.
pub const SEARCHED_POINTS: [FeaturePointId; 2] = [fp(8, 3), fp(8, 4)];

/// Settings of [`refine_points`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefineOptions {
    /// Patch half-size as a fraction of the neutral distance between the inner eye corners
    /// (3.11, 3.12), which no FAP moves.
    pub patch_over_eye_distance: f32,
    /// Pyramid levels (each halves the picture).
    pub levels: usize,
    /// Iterations per level.
    pub iterations: usize,
    /// Smallest zero-mean normalised correlation of the final match.
    pub min_correlation: f32,
    /// Largest distance (pixels) between the neutral point and where tracking back lands.
    pub max_round_trip: f32,
    /// How much better the match at the tracked position must correlate than at the
    /// landmark's position for the point to move.
    pub min_correlation_gain: f32,
    /// A patch whose weaker gradient direction carries less than this fraction of the
    /// stronger one's energy is an edge: only the motion across it is measured.
    pub min_eigen_ratio: f32,
    /// Lip corners ([`SEARCHED_POINTS`]) are found by an exhaustive correlation search over
    /// this fraction of the neutral mouth width (8.3 to 8.4) along the mouth, either side of
    /// where the corner would be without motion (0: track them like the brows).
    pub corner_search_over_mouth: f32,
    /// Move the lip corners along the mouth by the change of the lip line's extent
    /// ([`super::mouth`]); None: leave that to the patch.
    pub mouth_extent: Option<MouthOptions>,
    /// Move the chin (2.1) along the face's vertical by the motion of its lower contour
    /// ([`super::chin`]), unless the head nods ([`ChinOptions::max_nod`]); None: the
    /// landmark's chin.
    pub chin: Option<ChinOptions>,
    /// Move the outer mid lips (8.1, 8.2) along the face's vertical by the motion of the lips'
    /// outer contours ([`super::lips`]), unless the head nods; None: the landmarks' mid lips.
    pub lips: Option<LipOptions>,
    /// Move the lower lids (3.3, 3.4) along the face's vertical by the motion of their edges
    /// ([`super::lids`]); None: the located lids.
    pub lids: Option<LidOptions>,
    /// Move the brows (4.1-4.6) along the face's vertical by the motion of the brow ridge's
    /// shading ([`super::brows`]), unless the head nods: those that patch tracking left at
    /// their landmarks, and those it moved less far than the ridge in the same direction;
    /// None: the landmarks' or the patches' brows.
    pub brows: Option<BrowOptions>,
    /// Measure the chin's contour through a map fitted to the registration's rigid points
    /// tracked by patch (the landmarks of the eye corners and the nose move when the jaw
    /// opens); false: through the registration of the located points.
    pub chin_tracked_registration: bool,
    /// Smallest correlation of a tracked rigid point for that map: a lid that closes over an
    /// eye corner's patch (0.74-0.90 in the mask's blinks) pulls the corner down.
    pub rigid_min_correlation: f32,
    /// Head pitch needs the picture's evidence: where the tracked rigid points measured a nod
    /// ([`RefineReport::nod`]), the pose fit's pitch is kept only when that nod is at least
    /// this fraction of the inner-eye distance and points the same way; otherwise the pitch of
    /// the neutral is kept (head_pitch 0). The pose fit follows landmarks that a smile, a
    /// squeeze or a blink deform (3,500-5,700 AU of pitch the head never made), while the
    /// nose against the eye corners moves only when the head turns about its ear-to-ear axis.
    /// None: the pose fit's pitch as it is.
    pub pitch_min_nod: Option<f32>,
}

/// [`RefineOptions::pitch_min_nod`]'s default. On the synthesis renders (480 px, both
/// avatars) a head pitch of 5,000-8,000 AU shows a nod of 0.0175-0.027 (about 3.5e-6 per AU,
/// so the 3,000 AU dead band is about 0.011), expressions without head motion 0.006 or less,
/// yawed heads up to 0.013 (`docs/synthesis-eval.md`, session 13).
pub const PITCH_MIN_NOD: f32 = 0.008;

impl Default for RefineOptions {
    fn default() -> Self {
        RefineOptions {
            patch_over_eye_distance: 0.2,
            levels: 3,
            iterations: 30,
            min_correlation: 0.8,
            max_round_trip: 1.0,
            min_correlation_gain: 0.02,
            min_eigen_ratio: 0.15,
            corner_search_over_mouth: 0.3,
            mouth_extent: Some(MouthOptions::default()),
            chin: Some(ChinOptions::default()),
            lips: Some(LipOptions::default()),
            lids: Some(LidOptions::default()),
            brows: Some(BrowOptions::default()),
            chin_tracked_registration: true,
            rigid_min_correlation: 0.95,
            pitch_min_nod: Some(PITCH_MIN_NOD),
        }
    }
}

/// What refining did, per point.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RefineReport {
    /// Points replaced by their tracked position.
    pub tracked: Vec<FeaturePointId>,
    /// Points left at the landmark position, with why.
    pub kept: Vec<(FeaturePointId, String)>,
    /// The nod the tracked rigid points show (`tracked_forward`): how far the nose points sit
    /// below the map fitted to all of them against the eye corners, as a fraction of the
    /// neutral inner-eye distance (positive: the nose went down). None when it was not
    /// measured (no contour pass, fewer than three rigid points tracked, or no nose point).
    pub nod: Option<f32>,
}

impl RefineReport {
    /// Note `id` as left where it was, unless an earlier pass already tracked it or said why
    /// it was kept.
    fn keep(&mut self, id: FeaturePointId, why: String) {
        if !self.tracked.contains(&id) && self.kept.iter().all(|(k, _)| *k != id) {
            self.kept.push((id, why));
        }
    }
}

/// A grey picture, one f32 per pixel (0..255).
#[derive(Clone, Debug)]
pub struct Grey {
    width: usize,
    height: usize,
    data: Vec<f32>,
}

impl Grey {
    /// Luma of an RGB picture (BT.601 weights).
    pub fn from_rgb(img: &RgbImage) -> Grey {
        let data =
            img.pixels().map(|p| 0.299 * f32::from(p[0]) + 0.587 * f32::from(p[1]) + 0.114 * f32::from(p[2])).collect();
        Grey { width: img.width() as usize, height: img.height() as usize, data }
    }

    fn at(&self, x: usize, y: usize) -> f32 {
        self.data.get(y * self.width + x).copied().unwrap_or(0.0)
    }

    /// Bilinear sample at pixel-centre coordinates (pixel (i, j) has its centre at (i, j));
    /// None outside the picture.
    pub(crate) fn sample(&self, p: Vec2) -> Option<f32> {
        if !(p.x >= 0.0 && p.y >= 0.0 && p.x <= (self.width - 1) as f32 && p.y <= (self.height - 1) as f32) {
            return None;
        }
        // Non-negative here, so truncation is the floor (`f32::floor` is a libm call on the
        // baseline x86-64 target: 6 % of a tracked video's instructions).
        let (x0, y0) = (p.x as usize, p.y as usize);
        let (x1, y1) = ((x0 + 1).min(self.width - 1), (y0 + 1).min(self.height - 1));
        let (fx, fy) = (p.x - x0 as f32, p.y - y0 as f32);
        let top = self.at(x0, y0) * (1.0 - fx) + self.at(x1, y0) * fx;
        let bottom = self.at(x0, y1) * (1.0 - fx) + self.at(x1, y1) * fx;
        Some(top * (1.0 - fy) + bottom * fy)
    }

    /// Half the size (2x2 means), or None when too small to halve.
    fn halve(&self) -> Option<Grey> {
        let (w, h) = (self.width / 2, self.height / 2);
        if w < 8 || h < 8 {
            return None;
        }
        let mut data = Vec::with_capacity(w * h);
        for y in 0..h {
            for x in 0..w {
                let s = self.at(2 * x, 2 * y)
                    + self.at(2 * x + 1, 2 * y)
                    + self.at(2 * x, 2 * y + 1)
                    + self.at(2 * x + 1, 2 * y + 1);
                data.push(s * 0.25);
            }
        }
        Some(Grey { width: w, height: h, data })
    }
}

/// An image pyramid: level 0 is the picture.
#[derive(Clone, Debug)]
pub struct Pyramid(Vec<Grey>);

impl Pyramid {
    /// Build up to `levels` levels.
    pub fn new(img: &RgbImage, levels: usize) -> Pyramid {
        let mut v = vec![Grey::from_rgb(img)];
        while v.len() < levels.max(1) {
            match v.last().and_then(Grey::halve) {
                Some(g) => v.push(g),
                None => break,
            }
        }
        Pyramid(v)
    }

    /// The number of levels.
    pub fn levels(&self) -> usize {
        self.0.len()
    }
}

/// Pixel-centre coordinates at a pyramid level, from level-0 pixel coordinates whose pixel
/// (i, j) covers [i, i+1) x [j, j+1) (the feature points' convention).
fn to_level(p: Vec2, level: usize) -> Vec2 {
    p / (1u32 << level) as f32 - Vec2::splat(0.5)
}

fn from_level(p: Vec2, level: usize) -> Vec2 {
    (p + Vec2::splat(0.5)) * (1u32 << level) as f32
}

/// The solve of a Lucas-Kanade step for a patch's structure tensor `h`: the full inverse
/// when the patch constrains both directions, else a projection on its one strong direction
/// (a brow or a lip line is an edge: motion along it cannot be seen, and solving for it would
/// let the point slide along the edge). Returns the solve and the strong direction when only
/// one is usable.
fn step_solver(h: Mat2, min_ratio: f32) -> Option<(Mat2, Option<Vec2>)> {
    let (a, b, d) = (h.x_axis.x, h.x_axis.y, h.y_axis.y);
    let mean = 0.5 * (a + d);
    let spread = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    let (big, small) = (mean + spread, mean - spread);
    if !(big > 1e-6) {
        return None;
    }
    if small >= min_ratio * big {
        return Some((h.inverse(), None));
    }
    // Eigenvector of the large eigenvalue.
    let v = if b.abs() > 1e-9 {
        Vec2::new(big - d, b)
    } else if a >= d {
        Vec2::X
    } else {
        Vec2::Y
    };
    let e = v.try_normalize()?;
    // delta = e (e . g) / big
    let m = Mat2::from_cols(e * e.x, e * e.y) / big;
    Some((m, Some(e)))
}

/// Track the patch of `from` around `p` (level-0 coordinates) into `to`, warped by `linear`
/// (the 2x2 part of the map from `from` to `to`), starting at `start`. Returns the tracked
/// position, the final correlation, and the one direction (template frame) along which the
/// patch constrains the motion when it is an edge.
fn track(
    from: &Pyramid,
    to: &Pyramid,
    p: Vec2,
    start: Vec2,
    linear: Mat2,
    radius: f32,
    opts: &RefineOptions,
) -> Option<(Vec2, f32, Option<Vec2>)> {
    let levels = from.levels().min(to.levels());
    let mut c = start;
    let mut edge = None;
    for level in (0..levels).rev() {
        let (f, t) = (from.0.get(level)?, to.0.get(level)?);
        let r = (radius / (1u32 << level) as f32).max(3.0).round() as i32;
        let p_l = to_level(p, level);
        // Template and its gradient (central differences) in template coordinates.
        let mut tpl = Vec::with_capacity(((2 * r + 1) * (2 * r + 1)) as usize);
        let mut h = Mat2::ZERO;
        for dy in -r..=r {
            for dx in -r..=r {
                let o = Vec2::new(dx as f32, dy as f32);
                let q = p_l + o;
                let v = f.sample(q)?;
                let gx = (f.sample(q + Vec2::X)? - f.sample(q - Vec2::X)?) * 0.5;
                let gy = (f.sample(q + Vec2::Y)? - f.sample(q - Vec2::Y)?) * 0.5;
                h += Mat2::from_cols(Vec2::new(gx * gx, gx * gy), Vec2::new(gx * gy, gy * gy));
                tpl.push((o, v, Vec2::new(gx, gy)));
            }
        }
        let (solve, strong) = step_solver(h, opts.min_eigen_ratio)?;
        edge = strong;
        let mut c_l = to_level(c, level);
        for _ in 0..opts.iterations {
            let mut b = Vec2::ZERO;
            for &(o, v, g) in &tpl {
                let e = t.sample(c_l + linear * o)? - v;
                b += g * e;
            }
            let delta = solve * b;
            // Compose with the inverse of the template-frame step.
            c_l -= linear * delta;
            if !c_l.is_finite() {
                return None;
            }
            if delta.length_squared() < 1e-4 {
                break;
            }
        }
        c = from_level(c_l, level);
    }
    let corr =
        correlation(from.0.first()?, to.0.first()?, to_level(p, 0), to_level(c, 0), linear, radius.round() as i32)?;
    Some((c, corr, edge))
}

/// [`correlation`] on the pyramids' full-size levels, -1 where the patch leaves a picture.
fn full_size_correlation(a: &Pyramid, b: &Pyramid, p: Vec2, q: Vec2, linear: Mat2, radius: f32) -> f32 {
    let (Some(a0), Some(b0)) = (a.0.first(), b.0.first()) else { return -1.0 };
    correlation(a0, b0, to_level(p, 0), to_level(q, 0), linear, radius.round() as i32).unwrap_or(-1.0)
}

/// Zero-mean normalised correlation of the patch at `p` in `a` and its warp at `q` in `b`.
fn correlation(a: &Grey, b: &Grey, p: Vec2, q: Vec2, linear: Mat2, r: i32) -> Option<f32> {
    Patch::new(a, p, r)?.correlate(b, q, linear, &mut Vec::new())
}

/// The fixed side of [`correlation`], sampled once for the many positions a search tries: the
/// patch's samples less their mean, and their sum of squares.
struct Patch {
    r: i32,
    centred: Vec<f32>,
    sxx: f32,
}

impl Patch {
    /// The patch of radius `r` at `p` in `a` (None where it leaves the picture).
    fn new(a: &Grey, p: Vec2, r: i32) -> Option<Patch> {
        let mut xs = Vec::new();
        for dy in -r..=r {
            for dx in -r..=r {
                xs.push(a.sample(p + Vec2::new(dx as f32, dy as f32))?);
            }
        }
        let mx = xs.iter().sum::<f32>() / xs.len() as f32;
        let mut sxx = 0.0;
        for x in &mut xs {
            *x -= mx;
            sxx += *x * *x;
        }
        Some(Patch { r, centred: xs, sxx })
    }

    /// Its correlation with its warp by `linear` at `q` in `b` (`ys`: scratch).
    fn correlate(&self, b: &Grey, q: Vec2, linear: Mat2, ys: &mut Vec<f32>) -> Option<f32> {
        ys.clear();
        for dy in -self.r..=self.r {
            for dx in -self.r..=self.r {
                ys.push(b.sample(q + linear * Vec2::new(dx as f32, dy as f32))?);
            }
        }
        let my = ys.iter().sum::<f32>() / ys.len() as f32;
        let (mut sxy, mut syy) = (0.0, 0.0);
        for (x, y) in self.centred.iter().zip(ys.iter()) {
            sxy += x * (y - my);
            syy += (y - my) * (y - my);
        }
        let d = (self.sxx * syy).sqrt();
        (d > 1e-3).then(|| sxy / d)
    }
}

/// Find the neutral patch of `from` around `p` (level-0 coordinates) in `to` by exhaustive
/// zero-mean normalised correlation: the patch warped by `forward` (neutral to current), its
/// centre moved over `±reach.x` x `±reach.y` neutral-frame pixels from where `forward` puts
/// `p` (no motion), on the half-size level in 2 px steps, then on the picture in 1 px steps
/// around the best, with a parabola through the neighbours for the sub-pixel peak. Returns the
/// position in `to` and its correlation.
fn search(from: &Pyramid, to: &Pyramid, p: Vec2, forward: Affine2, radius: f32, reach: Vec2) -> Option<(Vec2, f32)> {
    let linear = forward.matrix2;
    let home = forward.transform_point2(p);
    // Coarse: the half-size level when there is one.
    let coarse = usize::from(from.levels().min(to.levels()) > 1);
    let step = (1u32 << coarse) as f32;
    let r_coarse = ((radius / step).round() as i32).max(3);
    let r = (radius.round() as i32).max(3);
    // The neutral patch of each level, sampled once.
    let patch = |level: usize, r: i32| from.0.get(level).and_then(|f| Patch::new(f, to_level(p, level), r));
    let (coarse_patch, fine_patch) = (patch(coarse, r_coarse), patch(0, r));
    let mut ys = Vec::new();
    let mut at = |level: usize, o: Vec2| -> Option<f32> {
        let patch = if level == 0 { fine_patch.as_ref() } else { coarse_patch.as_ref() }?;
        patch.correlate(to.0.get(level)?, to_level(home + linear * o, level), linear, &mut ys)
    };
    let (nx, ny) = ((reach.x / step).ceil() as i32, (reach.y / step).ceil() as i32);
    let mut best: Option<(Vec2, f32)> = None;
    for j in -ny..=ny {
        for i in -nx..=nx {
            let o = Vec2::new(i as f32, j as f32) * step;
            if let Some(c) = at(coarse, o) {
                if best.is_none_or(|(_, b)| c > b) {
                    best = Some((o, c));
                }
            }
        }
    }
    let (mut o, _) = best?;
    // Fine: 1 px steps on the picture around the coarse peak.
    let mut fine: Option<(Vec2, f32)> = None;
    let span = step as i32;
    for j in -span..=span {
        for i in -span..=span {
            let q = o + Vec2::new(i as f32, j as f32);
            if let Some(c) = at(0, q) {
                if fine.is_none_or(|(_, b)| c > b) {
                    fine = Some((q, c));
                }
            }
        }
    }
    let (q, c) = fine?;
    o = q;
    // Sub-pixel: a parabola through the peak and its neighbours, per axis.
    let mut sub = o;
    for axis in [Vec2::X, Vec2::Y] {
        if let (Some(a), Some(b)) = (at(0, o - axis), at(0, o + axis)) {
            let d = a - 2.0 * c + b;
            if d < -1e-6 {
                sub += axis * (0.5 * (a - b) / d).clamp(-0.5, 0.5);
            }
        }
    }
    Some((home + linear * sub, c))
}

/// What the passes after the per-point tracking share: the two pictures, their points, the
/// map from the neutral picture onto the current one and its linear part, the patch radius.
struct Scene<'a> {
    neutral_pyramid: &'a Pyramid,
    neutral: &'a FeaturePoints,
    current_pyramid: &'a Pyramid,
    current: &'a FeaturePoints,
    forward: Affine2,
    linear: Mat2,
    radius: f32,
    opts: &'a RefineOptions,
}

/// Refine `current`'s [`TRACKED_POINTS`] by tracking their neutral patches. `to_neutral` maps
/// the current picture's points onto the neutral ones (the registration); its inverse warps
/// the patches.
pub fn refine_points(
    neutral_pyramid: &Pyramid,
    neutral: &FeaturePoints,
    current_pyramid: &Pyramid,
    current: &FeaturePoints,
    to_neutral: Affine2,
    opts: &RefineOptions,
) -> (FeaturePoints, RefineReport) {
    let mut out = current.clone();
    let mut report = RefineReport::default();
    let eyes = match (neutral.get(fp(3, 11)), neutral.get(fp(3, 12))) {
        (Some(a), Some(b)) => a.distance(b),
        _ => return (out, report),
    };
    let forward = to_neutral.inverse();
    if !forward.matrix2.is_finite() || forward.matrix2.determinant().abs() < 1e-6 {
        return (out, report);
    }
    let linear = forward.matrix2;
    let radius = (eyes * opts.patch_over_eye_distance).clamp(3.0, 24.0);
    let mouth = match (neutral.get(fp(8, 3)), neutral.get(fp(8, 4))) {
        (Some(a), Some(b)) => a.distance(b),
        _ => 0.0,
    };
    for id in TRACKED_POINTS {
        let (Some(p), Some(start)) = (neutral.get(id), current.get(id)) else { continue };
        if SEARCHED_POINTS.contains(&id) && opts.corner_search_over_mouth > 0.0 && mouth > 0.0 {
            let reach = Vec2::new(1.0, 0.5) * (mouth * opts.corner_search_over_mouth);
            match search(neutral_pyramid, current_pyramid, p, forward, radius, reach) {
                Some((q, corr)) if corr >= opts.min_correlation => {
                    let at_start = full_size_correlation(neutral_pyramid, current_pyramid, p, start, linear, radius);
                    if q.distance(start) > 0.5 && corr - at_start < opts.min_correlation_gain {
                        report.kept.push((
                            id,
                            format!("correlation {corr:.2} not clearly above the landmark's {at_start:.2}"),
                        ));
                    } else {
                        out.set(id, q);
                        report.tracked.push(id);
                    }
                }
                Some((_, corr)) => {
                    report.kept.push((id, format!("correlation {corr:.2} < {:.2}", opts.min_correlation)))
                }
                None => report.kept.push((id, "patch outside the picture or without texture".into())),
            }
            continue;
        }
        let Some((q, corr, edge)) = track(neutral_pyramid, current_pyramid, p, start, linear, radius, opts) else {
            report.kept.push((id, "patch outside the picture or without texture".into()));
            continue;
        };
        if corr < opts.min_correlation {
            report.kept.push((id, format!("correlation {corr:.2} < {:.2}", opts.min_correlation)));
            continue;
        }
        // Moving the point must be supported by the picture: the match at the tracked place
        // must be clearly better than at the landmark's (smooth shading matches about as well
        // anywhere, and is no evidence of motion).
        if q.distance(start) > 0.5 {
            let at_start = full_size_correlation(neutral_pyramid, current_pyramid, p, start, linear, radius);
            if corr - at_start < opts.min_correlation_gain {
                report.kept.push((id, format!("correlation {corr:.2} not clearly above the landmark's {at_start:.2}")));
                continue;
            }
        }
        let back = track(current_pyramid, neutral_pyramid, q, p, linear.inverse(), radius, opts);
        // On an edge only the motion across it is measured: the round trip is checked, and
        // the point moved, along that direction alone (the landmark keeps the other).
        let across = edge.map(|e| (linear * Mat2::from_cols(e, e.perp())).x_axis.normalize_or_zero());
        match back {
            Some((b, _, _)) => {
                let miss = match edge {
                    Some(e) => (b - p).dot(e).abs(),
                    None => b.distance(p),
                };
                if miss > opts.max_round_trip {
                    report.kept.push((id, format!("round trip {miss:.2} px")));
                    continue;
                }
                let moved = match across {
                    Some(n) => start + n * (q - start).dot(n),
                    None => q,
                };
                out.set(id, moved);
                report.tracked.push(id);
            }
            None => report.kept.push((id, "tracking back failed".into())),
        }
    }
    let scene = Scene { neutral_pyramid, neutral, current_pyramid, current, forward, linear, radius, opts };
    if let Some(m) = &opts.mouth_extent {
        along_mouth(&scene, m, &mut out, &mut report);
    }
    if opts.chin.is_some() || opts.lips.is_some() || opts.lids.is_some() || opts.brows.is_some() {
        contours(&scene, &mut out, &mut report);
    }
    (out, report)
}

/// The map from the neutral picture onto the current one fitted to the registration's rigid
/// points ([`RIGID_POINTS`]) tracked by patch from their landmarks, those whose match is good
/// and constrains both directions (None with fewer than three), and the nod it leaves: how far
/// (pixels, neutral frame, along `down`) the tracked nose points sit below the fitted map
/// against the tracked eye corners (None without both). A head that pitches moves the nose,
/// which stands out of the face, against the eyes, and the chin against both, which no 2D
/// map removes.
fn tracked_forward(scene: &Scene, down: Vec2) -> Option<(Affine2, Option<f32>)> {
    let Scene { neutral_pyramid, neutral, current_pyramid, current, linear, radius, opts, .. } = *scene;
    let (mut src, mut dst, mut nose) = (Vec::new(), Vec::new(), Vec::new());
    for id in RIGID_POINTS {
        let (Some(p), Some(start)) = (neutral.get(id), current.get(id)) else { continue };
        let Some((q, corr, None)) = track(neutral_pyramid, current_pyramid, p, start, linear, radius, opts) else {
            continue;
        };
        if corr >= opts.rigid_min_correlation {
            src.push(p);
            dst.push(q);
            nose.push(id.group == 9);
        }
    }
    if src.len() < 3 {
        return None;
    }
    let m = fit_similarity(&src, &dst)?;
    let back = m.inverse();
    let (mut sum, mut count) = ([0.0f32; 2], [0usize; 2]);
    for ((a, b), is_nose) in src.iter().zip(&dst).zip(&nose) {
        let k = usize::from(*is_nose);
        if let (Some(s), Some(c)) = (sum.get_mut(k), count.get_mut(k)) {
            *s += (back.transform_point2(*b) - *a).dot(down);
            *c += 1;
        }
    }
    let nod = (count[0] > 0 && count[1] > 0).then(|| sum[1] / count[1] as f32 - sum[0] / count[0] as f32);
    Some((m, nod))
}

/// Move the chin (2.1), the outer mid lips (8.1, 8.2), the lids (3.1-3.4) and the brows
/// that tracking left (4.1-4.6) of `out` along the face's vertical
/// to where their contours moved ([`super::contour::contour_shift_with`], measured through the map
/// fitted to the tracked rigid points, or `forward` without it), keeping their registered
/// positions across. `forward` is the registration's own map (neutral onto current), through
/// which the FAPs will read the points: each is placed so that it reads its contour's motion.
/// While the tracked points show a nod beyond a feature's `max_nod`, its landmark stays.
fn contours(scene: &Scene, out: &mut FeaturePoints, report: &mut RefineReport) {
    let Scene { neutral_pyramid, neutral, current_pyramid, forward, opts: refine, .. } = *scene;
    let (Some(l), Some(r)) = (neutral.get(fp(3, 7)), neutral.get(fp(3, 8))) else { return };
    let (Some(gn), Some(gc)) = (neutral_pyramid.0.first(), current_pyramid.0.first()) else { return };
    let Some(eyes) = (l - r).try_normalize() else { return };
    // Down the face: the eye line turned a quarter (+y down in the picture).
    let down = eyes.perp();
    let down = if down.y < 0.0 { -down } else { down };
    let (Some(a), Some(b)) = (neutral.get(fp(8, 3)), neutral.get(fp(8, 4))) else { return };
    let mouth = a.distance(b);
    // (point, contour, edges tried in order, largest nod, whether the contour may only carry
    // the point further the way it already moved).
    let mut features: Vec<(FeaturePointId, ContourOptions, Vec<EdgeChoice>, f32, bool)> = Vec::new();
    if let Some(c) = &refine.chin {
        features.push((fp(2, 1), c.contour, vec![EdgeChoice::steepest(&c.contour)], c.max_nod, false));
    }
    if let Some(m) = &refine.lips {
        features.push((fp(8, 1), m.upper, vec![EdgeChoice::steepest(&m.upper)], m.max_nod, false));
        features.push((fp(8, 2), m.lower, vec![EdgeChoice::steepest(&m.lower)], m.max_nod, false));
    }
    // The lids lie at the eye corners' depth: a nod moves them with the corners.
    if let Some(m) = &refine.lids {
        let upper = m.upper.iter().flat_map(|u| [(fp(3, 1), u), (fp(3, 2), u)]);
        for (id, lid) in [(fp(3, 3), &m.lower), (fp(3, 4), &m.lower)].into_iter().chain(upper) {
            features.push((id, lid.contour, lid.edges(), f32::INFINITY, false));
        }
    }
    // The brows that tracking left at their landmarks (smooth shading, or a patch that did not
    // track back) follow the ridge; those it moved, only further the way it moved them (a
    // drawn brow's patch can stop short on the mask's shading; the human's outer brows'
    // ridge reads nothing where the patch follows the brow).
    if let Some(b) = &refine.brows {
        for id in BROW_POINTS {
            features.push((id, b.ridge, vec![EdgeChoice::steepest(&b.ridge)], b.max_nod, report.tracked.contains(&id)));
        }
    }
    let (mut through, mut nod) = (forward, None);
    if refine.chin_tracked_registration {
        let tracked = tracked_forward(scene, down);
        if let Some((m, n)) = tracked {
            let eyes = neutral.get(fp(3, 11)).zip(neutral.get(fp(3, 12))).map(|(a, b)| a.distance(b));
            nod = n.zip(eyes);
            report.nod = nod.and_then(|(n, e)| (e > 0.0).then_some(n / e));
            through = m;
        }
    }
    let back = forward.inverse();
    for (id, contour, edges, max_nod, further_only) in features {
        let (Some(p), Some(q)) = (neutral.get(id), out.get(id)) else { continue };
        if let Some((n, eyes)) = nod {
            if n.abs() > max_nod * eyes {
                report.keep(id, format!("the head nods ({n:.2} px): the contour moves against the face"));
                continue;
            }
        }
        let Some((shift, _)) =
            edges.iter().find_map(|e| contour_shift_with(gn, gc, p, down, mouth, through, &contour, e))
        else {
            report.keep(id, "contour not seen or not matched".into());
            continue;
        };
        let moved = back.transform_point2(q) - p;
        if further_only {
            let seen = moved.dot(down);
            if !(seen * shift > 0.0 && shift.abs() > seen.abs()) {
                continue;
            }
        }
        let across = moved.dot(down.perp());
        let target = p + down * shift + down.perp() * across;
        out.set(id, forward.transform_point2(target));
        report.kept.retain(|(k, _)| *k != id);
        if !report.tracked.contains(&id) {
            report.tracked.push(id);
        }
    }
}

/// Smallest motion along the mouth (pixels) of a lip corner, as located or tracked, whose
/// direction the lip line's extent must follow ([`along_mouth`]).
const MIN_EVIDENCE_PX: f32 = 0.5;

/// Move the lip corners of `out` along the mouth by the change of the lip line's extent from
/// the neutral picture to the current one ([`super::mouth::extent`]), keeping their position
/// across the mouth. A side whose line is not seen in both pictures, or whose extent moves the
/// corner against the direction in which it was located or tracked, is left as it is.
fn along_mouth(scene: &Scene, opts: &MouthOptions, out: &mut FeaturePoints, report: &mut RefineReport) {
    let Scene { neutral_pyramid, neutral, current_pyramid, forward, .. } = *scene;
    let (Some(l), Some(r)) = (neutral.get(fp(8, 3)), neutral.get(fp(8, 4))) else { return };
    let (Some(gn), Some(gc)) = (neutral_pyramid.0.first(), current_pyramid.0.first()) else { return };
    let width = l.distance(r);
    let Some(axis) = (l - r).try_normalize() else { return };
    let centre = (l + r) / 2.0;
    let scale = forward.matrix2.determinant().abs().sqrt();
    let (centre_c, Some(axis_c)) = (forward.transform_point2(centre), (forward.matrix2 * axis).try_normalize()) else {
        return;
    };
    for (id, sign) in [(fp(8, 3), 1.0f32), (fp(8, 4), -1.0)] {
        let (Some(p), Some(q)) = (neutral.get(id), out.get(id)) else { continue };
        let a = extent(gn, centre, axis * sign, width, opts);
        let b = extent(gc, centre_c, axis_c * sign, width * scale, opts);
        let (Some(a), Some(b)) = (a, b) else {
            report.kept.push((id, "lip line not seen along the mouth".into()));
            continue;
        };
        let u = axis_c * sign;
        let home = forward.transform_point2(p);
        // The extent misreads when the lips bunch or the mouth turns away (on the human a
        // squeeze's corner read 15 px outward, a yawed stretch's 19 px inward): it may only
        // carry the corner further the way the landmark or the patch already moved it.
        let (seen, line) = ((q - home).dot(u), b - a * scale);
        if seen.abs() >= MIN_EVIDENCE_PX && seen * line < 0.0 {
            report.kept.push((id, format!("lip line's extent {line:.1} px against the points' {seen:.1} px")));
            continue;
        }
        let target = home + u * line;
        out.set(id, q + u * (target - q).dot(u));
        if !report.tracked.contains(&id) {
            report.tracked.push(id);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A picture of smooth blobs (texture everywhere), shifted by `d`.
    fn blobs(w: u32, h: u32, d: Vec2) -> RgbImage {
        RgbImage::from_fn(w, h, |x, y| {
            let (x, y) = (x as f32 - d.x, y as f32 - d.y);
            let v = 128.0 + 60.0 * (x * 0.21).sin() * (y * 0.17).cos() + 40.0 * ((x + y) * 0.09).sin();
            let v = v.clamp(0.0, 255.0) as u8;
            image::Rgb([v, v, v])
        })
    }

    /// The eye corners (y = 30) and the lip corners (at `mouth_y`) of the contour tests'
    /// pictures, followed by `more`.
    fn with_rigid(mouth_y: f32, more: &[(FeaturePointId, Vec2)]) -> Vec<(FeaturePointId, Vec2)> {
        let mut list = vec![
            (fp(3, 7), Vec2::new(140.0, 30.0)),
            (fp(3, 8), Vec2::new(60.0, 30.0)),
            (fp(3, 11), Vec2::new(115.0, 30.0)),
            (fp(3, 12), Vec2::new(85.0, 30.0)),
            (fp(8, 3), Vec2::new(140.0, mouth_y)),
            (fp(8, 4), Vec2::new(60.0, mouth_y)),
        ];
        list.extend_from_slice(more);
        list
    }

    fn points(list: &[(FeaturePointId, Vec2)]) -> FeaturePoints {
        let mut p = FeaturePoints::default();
        for &(id, v) in list {
            p.set(id, v);
        }
        p
    }

    #[test]
    fn a_shifted_patch_is_found_from_a_wrong_start() {
        let d = Vec2::new(4.3, -6.6);
        let (a, b) = (Pyramid::new(&blobs(200, 200, Vec2::ZERO), 3), Pyramid::new(&blobs(200, 200, d), 3));
        let brow = Vec2::new(100.0, 80.0);
        let neutral =
            points(&[(fp(3, 11), Vec2::new(80.0, 100.0)), (fp(3, 12), Vec2::new(120.0, 100.0)), (fp(4, 1), brow)]);
        // The landmark model saw a quarter of the motion.
        let current = points(&[(fp(4, 1), brow + d * 0.25)]);
        let (out, report) = refine_points(&a, &neutral, &b, &current, Affine2::IDENTITY, &RefineOptions::default());
        assert_eq!(report.tracked, vec![fp(4, 1)], "{report:?}");
        let got = out.get(fp(4, 1)).unwrap();
        assert!(got.distance(brow + d) < 0.1, "{got} vs {}", brow + d);
    }

    /// Skin with a dark mouth line from x0 to x1 at y = 120 and textured blobs above (the
    /// eyes' region, for the patch size).
    fn mouth(x0: f32, x1: f32) -> RgbImage {
        RgbImage::from_fn(240, 200, |x, y| {
            let (xf, yf) = (x as f32, y as f32);
            let v = if xf >= x0 && xf <= x1 && (yf - 120.0).abs() <= 1.5 { 50 } else { 190 };
            image::Rgb([v, v, v])
        })
    }

    #[test]
    fn stretched_lip_corners_follow_the_lip_line() {
        let (a, b) = (Pyramid::new(&mouth(80.0, 160.0), 3), Pyramid::new(&mouth(70.0, 170.0), 3));
        let neutral = points(&[
            (fp(3, 11), Vec2::new(100.0, 60.0)),
            (fp(3, 12), Vec2::new(140.0, 60.0)),
            (fp(8, 3), Vec2::new(160.0, 120.0)),
            (fp(8, 4), Vec2::new(80.0, 120.0)),
        ]);
        // The landmark model saw a fifth of the 10 px stretch, and put the corners 1 px low.
        let current = points(&[(fp(8, 3), Vec2::new(162.0, 121.0)), (fp(8, 4), Vec2::new(78.0, 121.0))]);
        let (out, report) = refine_points(&a, &neutral, &b, &current, Affine2::IDENTITY, &RefineOptions::default());
        let (l, r) = (out.get(fp(8, 3)).unwrap(), out.get(fp(8, 4)).unwrap());
        assert!((l.x - 170.0).abs() < 1.0 && (r.x - 70.0).abs() < 1.0, "{l} {r} {report:?}");
        // Across the mouth the landmark (or the patch) decides, not the line's extent.
        assert!((l.y - 120.0).abs() <= 1.01 && (r.y - 120.0).abs() <= 1.01, "{l} {r}");
        // The same picture: nothing moves.
        let (same, _) = refine_points(&a, &neutral, &a, &neutral, Affine2::IDENTITY, &RefineOptions::default());
        for id in [fp(8, 3), fp(8, 4)] {
            assert!(same.get(id).unwrap().distance(neutral.get(id).unwrap()) < 0.3, "{id}");
        }
    }

    #[test]
    fn the_extent_does_not_turn_a_corner_around() {
        let (a, b) = (Pyramid::new(&mouth(80.0, 160.0), 3), Pyramid::new(&mouth(70.0, 170.0), 3));
        let (l, r) = (fp(8, 3), fp(8, 4));
        let neutral = points(&[(l, Vec2::new(160.0, 120.0)), (r, Vec2::new(80.0, 120.0))]);
        let run = |lx: f32| {
            let mut out = points(&[(l, Vec2::new(lx, 120.0)), (r, Vec2::new(78.0, 120.0))]);
            let mut report = RefineReport::default();
            let opts = RefineOptions::default();
            let scene = Scene {
                neutral_pyramid: &a,
                neutral: &neutral,
                current_pyramid: &b,
                current: &neutral,
                forward: Affine2::IDENTITY,
                linear: Mat2::IDENTITY,
                radius: 8.0,
                opts: &opts,
            };
            along_mouth(&scene, &MouthOptions::default(), &mut out, &mut report);
            (out.get(l).unwrap().x, out.get(r).unwrap().x, report)
        };
        // The line reads 10 px outward on each side; the left corner was located 3 px inward:
        // it stays, the right one (located 2 px outward) follows the line.
        let (lx, rx, report) = run(157.0);
        assert_eq!(lx, 157.0, "{report:?}");
        assert!((rx - 70.0).abs() < 1.0, "{rx}");
        assert!(report.kept.iter().any(|(id, why)| *id == l && why.contains("against")), "{report:?}");
        // Located 2 px outward, or not moved at all: the line carries it.
        for start in [162.0, 160.2] {
            let (lx, _, _) = run(start);
            assert!((lx - 170.0).abs() < 1.0, "{start} -> {lx}");
        }
    }

    /// A lit chin above a darker neck, its contour at `edge` px.
    fn chin_picture(edge: f32) -> RgbImage {
        RgbImage::from_fn(200, 200, |_, y| {
            let y = y as f32;
            let v = if y < edge { 200.0 - 0.5 * (edge - y).min(40.0) } else { 120.0 + 0.3 * (y - edge).min(30.0) };
            image::Rgb([v as u8; 3])
        })
    }

    #[test]
    fn the_chin_follows_its_contour() {
        let (a, b) = (Pyramid::new(&chin_picture(110.0), 3), Pyramid::new(&chin_picture(117.5), 3));
        let chin = fp(2, 1);
        let neutral = points(&with_rigid(70.0, &[(chin, Vec2::new(100.0, 100.0))]));
        // The landmark model saw 2 of the contour's 7.5 px.
        let mut current = neutral.clone();
        current.set(chin, Vec2::new(100.5, 102.0));
        let opts = RefineOptions {
            chin: Some(ChinOptions::default()),
            lips: None,
            lids: None,
            chin_tracked_registration: false,
            mouth_extent: None,
            ..RefineOptions::default()
        };
        let (out, report) = refine_points(&a, &neutral, &b, &current, Affine2::IDENTITY, &opts);
        let got = out.get(chin).unwrap();
        assert!((got.y - 107.5).abs() < 0.6 && (got.x - 100.5).abs() < 0.01, "{got} {report:?}");
        // Without the option the landmark stays.
        let off = RefineOptions { chin: None, ..opts };
        let (out, _) = refine_points(&a, &neutral, &b, &current, Affine2::IDENTITY, &off);
        assert_eq!(out.get(chin), Some(Vec2::new(100.5, 102.0)));
    }

    /// Skin (200) above the upper lip (100, from `top` to the mouth line at 120-122), the lower
    /// lip (140) below it to `bottom`, a shaded edge (90, 4 px) under it, skin below.
    fn lips_picture(top: f32, bottom: f32) -> RgbImage {
        RgbImage::from_fn(200, 200, |_, y| {
            let y = y as f32;
            let v = match y {
                y if y < top => 200,
                y if y < 120.0 => 100,
                y if y < 122.0 => 40,
                y if y < bottom => 140,
                y if y < bottom + 4.0 => 90,
                _ => 200,
            };
            image::Rgb([v; 3])
        })
    }

    #[test]
    fn the_mid_lips_follow_their_contours() {
        // The upper lip's contour 4 px lower, the lower lip's 3 px lower.
        let (a, b) = (Pyramid::new(&lips_picture(104.0, 136.0), 3), Pyramid::new(&lips_picture(108.0, 139.0), 3));
        let (top, bottom) = (fp(8, 1), fp(8, 2));
        let neutral = points(&with_rigid(121.0, &[(top, Vec2::new(100.0, 105.0)), (bottom, Vec2::new(100.0, 133.0))]));
        // The landmark model saw neither move.
        let mut current = neutral.clone();
        current.set(top, Vec2::new(100.4, 105.0));
        let opts = RefineOptions {
            chin: None,
            lips: Some(LipOptions::default()),
            lids: None,
            chin_tracked_registration: false,
            mouth_extent: None,
            corner_search_over_mouth: 0.0,
            ..RefineOptions::default()
        };
        let (out, report) = refine_points(&a, &neutral, &b, &current, Affine2::IDENTITY, &opts);
        let (t, m) = (out.get(top).unwrap(), out.get(bottom).unwrap());
        assert!((t.y - 109.0).abs() < 0.6 && (t.x - 100.4).abs() < 0.01, "{t} {report:?}");
        assert!((m.y - 136.0).abs() < 0.6 && (m.x - 100.0).abs() < 0.01, "{m} {report:?}");
        // Without the option the landmarks stay.
        let (out, _) =
            refine_points(&a, &neutral, &b, &current, Affine2::IDENTITY, &RefineOptions { lips: None, ..opts });
        assert_eq!(out.get(top), Some(Vec2::new(100.4, 105.0)));
        assert_eq!(out.get(bottom), Some(Vec2::new(100.0, 133.0)));
    }

    /// A lit ridge from `top` falling linearly to the eye socket at y = 130 (the mask's brow,
    /// no drawn brow), the socket rising to the lid from 145.
    fn ridge(top: f32) -> RgbImage {
        RgbImage::from_fn(200, 200, |_, y| {
            let y = y as f32;
            let v = match y {
                y if y < top => 220.0,
                y if y < 130.0 => 220.0 - 120.0 * (y - top) / (130.0 - top),
                y if y < 145.0 => 100.0,
                y => (100.0 + 4.0 * (y - 145.0)).min(160.0),
            };
            image::Rgb([v as u8; 3])
        })
    }

    #[test]
    fn a_brow_that_tracking_leaves_follows_the_ridge() {
        // Raised: the ridge's top 15 px higher.
        let (a, b) = (Pyramid::new(&ridge(100.0), 3), Pyramid::new(&ridge(85.0), 3));
        let brow = fp(4, 1);
        let neutral = points(&with_rigid(170.0, &[(brow, Vec2::new(100.0, 115.0))]));
        // The landmark model saw nothing, and no tracked patch is accepted (no correlation
        // reaches 1.01): the ridge decides.
        let opts = RefineOptions {
            min_correlation: 1.01,
            chin: None,
            lips: None,
            lids: None,
            chin_tracked_registration: false,
            mouth_extent: None,
            corner_search_over_mouth: 0.0,
            ..RefineOptions::default()
        };
        let (out, report) = refine_points(&a, &neutral, &b, &neutral, Affine2::IDENTITY, &opts);
        let got = out.get(brow).unwrap();
        assert!((got.y - 100.0).abs() < 1.5 && (got.x - 100.0).abs() < 0.01, "{got} {report:?}");
        assert!(report.tracked.contains(&brow) && report.kept.iter().all(|(id, _)| *id != brow), "{report:?}");
        // Without the option the landmark stays.
        let (out, _) =
            refine_points(&a, &neutral, &b, &neutral, Affine2::IDENTITY, &RefineOptions { brows: None, ..opts });
        assert_eq!(out.get(brow), Some(Vec2::new(100.0, 115.0)));
    }

    #[test]
    fn the_ridge_only_carries_a_tracked_brow_further() {
        // The ridge reads the brow 15 px up (to y = 100); tracking had moved it first.
        let (a, b) = (Pyramid::new(&ridge(100.0), 3), Pyramid::new(&ridge(85.0), 3));
        let brow = fp(4, 1);
        let neutral = points(&with_rigid(170.0, &[(brow, Vec2::new(100.0, 115.0))]));
        let opts = RefineOptions {
            chin: None,
            lips: None,
            lids: None,
            chin_tracked_registration: false,
            ..RefineOptions::default()
        };
        let run = |tracked_y: f32| {
            let mut out = neutral.clone();
            out.set(brow, Vec2::new(100.0, tracked_y));
            let mut report = RefineReport { tracked: vec![brow], ..RefineReport::default() };
            let scene = Scene {
                neutral_pyramid: &a,
                neutral: &neutral,
                current_pyramid: &b,
                current: &neutral,
                forward: Affine2::IDENTITY,
                linear: Mat2::IDENTITY,
                radius: 8.0,
                opts: &opts,
            };
            contours(&scene, &mut out, &mut report);
            assert_eq!((report.tracked.as_slice(), report.kept.len()), ([brow].as_slice(), 0), "{report:?}");
            out.get(brow).unwrap().y
        };
        // Tracked 5 px up: the ridge carries it on.
        let y = run(110.0);
        assert!((y - 100.0).abs() < 1.5, "{y}");
        // Tracked 20 px up (further than the ridge) or 3 px down (against it): it stays.
        assert_eq!(run(95.0), 95.0);
        assert_eq!(run(118.0), 118.0);
    }

    #[test]
    fn a_flat_patch_keeps_the_landmark() {
        let flat = RgbImage::from_pixel(120, 120, image::Rgb([90, 90, 90]));
        let (a, b) = (Pyramid::new(&flat, 3), Pyramid::new(&flat, 3));
        let neutral = points(&[
            (fp(3, 11), Vec2::new(40.0, 60.0)),
            (fp(3, 12), Vec2::new(80.0, 60.0)),
            (fp(4, 1), Vec2::new(60.0, 40.0)),
        ]);
        let current = points(&[(fp(4, 1), Vec2::new(61.0, 41.0))]);
        let (out, report) = refine_points(&a, &neutral, &b, &current, Affine2::IDENTITY, &RefineOptions::default());
        assert!(report.tracked.is_empty());
        assert_eq!(out.get(fp(4, 1)), Some(Vec2::new(61.0, 41.0)));
    }

    #[test]
    fn a_rotated_and_scaled_face_is_tracked_through_the_warp() {
        // Current = neutral rotated by 0.1 rad and scaled 1.1 about (100, 100), then the brow
        // patch moved by a further (0, -5) in the current picture.
        let centre = Vec2::new(100.0, 100.0);
        let m = Mat2::from_angle(0.1) * 1.1;
        let to_current = Affine2::from_mat2_translation(m, centre - m * centre);
        let extra = Vec2::new(0.0, -5.0);
        let src = blobs(200, 200, Vec2::ZERO);
        let cur = RgbImage::from_fn(200, 200, |x, y| {
            let q = to_current.inverse().transform_point2(Vec2::new(x as f32, y as f32) - extra);
            let g = Grey::from_rgb(&src);
            let v = g.sample(q).unwrap_or(0.0) as u8;
            image::Rgb([v, v, v])
        });
        let brow = Vec2::new(100.0, 80.0);
        let neutral =
            points(&[(fp(3, 11), Vec2::new(80.0, 100.0)), (fp(3, 12), Vec2::new(120.0, 100.0)), (fp(4, 1), brow)]);
        let truth = to_current.transform_point2(brow) + extra;
        let current = points(&[(fp(4, 1), to_current.transform_point2(brow))]);
        let (out, report) = refine_points(
            &Pyramid::new(&src, 3),
            &neutral,
            &Pyramid::new(&cur, 3),
            &current,
            to_current.inverse(),
            &RefineOptions::default(),
        );
        assert_eq!(report.tracked.len(), 1, "{report:?}");
        assert!(out.get(fp(4, 1)).unwrap().distance(truth) < 0.3);
    }
}
