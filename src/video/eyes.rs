//! The iris model only where it pays (issue 20): on a tracked frame whose eyes look as they
//! did when the iris model last ran, the irises of that frame are carried over, moved with
//! the eye corners; the model runs again when an eye patch changed (a blink, a glance), after
//! [`IrisOptions::max_age`] frames, or when the face was detected afresh; and after a change it
//! runs again until two consecutive runs find the eyes alike (a closing lid is not carried
//! half-way: the closed frames get the model's own lids).
//!
//! The test is a small grey patch over each eye in the eye's own frame (its corners), with its
//! mean removed: head motion moves the frame, not the patch; a lid or an iris that moves
//! changes it.

use glam::Vec2;
use image::RgbImage;

use crate::estimate::iris::{Iris, Irises, LEFT_EYE_CORNERS, RIGHT_EYE_CORNERS};
use crate::estimate::mesh::MeshLandmarks;

/// Patch samples along the eye (corner to corner).
const ALONG: usize = 12;
/// Patch samples across the eye.
const ACROSS: usize = 6;
/// Half-width of the patch, in corner distances (the corners are at +-0.5).
const HALF_ALONG: f32 = 0.6;
/// Half-height of the patch, in corner distances.
const HALF_ACROSS: f32 = 0.3;

/// When the iris model runs on tracked frames.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct IrisOptions {
    /// Carry irises over at all (false: the iris model on every frame).
    pub reuse: bool,
    /// Change of an eye patch ([`change`]: relative to its contrast) from which the iris model
    /// runs again.
    pub max_change: f32,
    /// Frames an iris result is carried at most.
    pub max_age: u32,
}

impl Default for IrisOptions {
    fn default() -> Self {
        IrisOptions { reuse: true, max_change: 0.3, max_age: 8 }
    }
}

/// Face Mesh upper and lower lid midpoints (subject's left, right), in the [`Irises`] order.
pub const MESH_LIDS: [(usize, usize); 2] = [(386, 374), (159, 145)];

/// The mesh's lid midpoints, in the [`Irises`] order.
fn mesh_lids(mesh: &MeshLandmarks) -> Option<[(Vec2, Vec2); 2]> {
    let pair = |(i, j): (usize, usize)| Some((mesh.xy(i)?, mesh.xy(j)?));
    Some([pair(MESH_LIDS[0])?, pair(MESH_LIDS[1])?])
}

/// The eye corners (subject's left, right) of a mesh, in the [`Irises`] order.
pub fn corners(mesh: &MeshLandmarks) -> Option<[(Vec2, Vec2); 2]> {
    let pair = |(i, j): (usize, usize)| Some((mesh.xy(i)?, mesh.xy(j)?));
    Some([pair(LEFT_EYE_CORNERS)?, pair(RIGHT_EYE_CORNERS)?])
}

fn grey(img: &RgbImage, p: Vec2) -> f32 {
    let (w, h) = (img.width() as i64, img.height() as i64);
    let at = |x: i64, y: i64| {
        let p = img.get_pixel(x.clamp(0, w - 1) as u32, y.clamp(0, h - 1) as u32).0;
        0.299 * f32::from(p[0]) + 0.587 * f32::from(p[1]) + 0.114 * f32::from(p[2])
    };
    let (x0, y0) = (p.x.floor(), p.y.floor());
    let (fx, fy) = (p.x - x0, p.y - y0);
    let (x, y) = (x0 as i64, y0 as i64);
    let top = at(x, y) * (1.0 - fx) + at(x + 1, y) * fx;
    let bottom = at(x, y + 1) * (1.0 - fx) + at(x + 1, y + 1) * fx;
    top * (1.0 - fy) + bottom * fy
}

/// The grey patch over the eye with corners `a`, `b`, mean removed.
pub fn patch(img: &RgbImage, (a, b): (Vec2, Vec2)) -> Vec<f32> {
    let (mid, u) = ((a + b) / 2.0, b - a);
    let v = u.perp();
    let mut out = Vec::with_capacity(ALONG * ACROSS);
    for j in 0..ACROSS {
        let t = (j as f32 + 0.5) / ACROSS as f32 * 2.0 - 1.0;
        for i in 0..ALONG {
            let s = (i as f32 + 0.5) / ALONG as f32 * 2.0 - 1.0;
            out.push(grey(img, mid + u * (s * HALF_ALONG) + v * (t * HALF_ACROSS)));
        }
    }
    let mean = out.iter().sum::<f32>() / out.len().max(1) as f32;
    out.iter_mut().for_each(|g| *g -= mean);
    out
}

/// Mean absolute difference of two patches relative to the first one's contrast (its mean
/// absolute deviation, at least [`MIN_CONTRAST`] grey levels): a lid over the iris changes a
/// patch by about its contrast, noise and shading by a fraction of it. Infinite when the
/// patches do not match in size.
pub fn change(p: &[f32], q: &[f32]) -> f32 {
    if p.len() != q.len() || p.is_empty() {
        return f32::INFINITY;
    }
    let n = p.len() as f32;
    let contrast = (p.iter().map(|a| a.abs()).sum::<f32>() / n).max(MIN_CONTRAST);
    p.iter().zip(q).map(|(a, b)| (a - b).abs()).sum::<f32>() / n / contrast
}

/// The least contrast [`change`] divides by (a flat patch: noise is not a change).
pub const MIN_CONTRAST: f32 = 4.0;

/// An iris moved with its eye from corners `from` to corners `to` (the similarity that maps
/// one corner pair onto the other).
pub fn carry(iris: &Iris, from: (Vec2, Vec2), to: (Vec2, Vec2)) -> Option<Iris> {
    carry_with_lids(iris, from, to, None)
}

/// [`carry`], and the lids moved further by what the mesh's lid points moved beyond the
/// similarity (`lids`: the mesh's upper and lower lid then and now): the perspective of a
/// turning head, which the corners alone do not give.
pub fn carry_with_lids(
    iris: &Iris,
    from: (Vec2, Vec2),
    to: (Vec2, Vec2),
    lids: Option<((Vec2, Vec2), (Vec2, Vec2))>,
) -> Option<Iris> {
    let d0 = from.1 - from.0;
    let d1 = to.1 - to.0;
    let n = d0.length_squared();
    if n <= f32::EPSILON {
        return None;
    }
    // The complex ratio d1 / d0: rotation and scale.
    let s = Vec2::new(d1.x * d0.x + d1.y * d0.y, d1.y * d0.x - d1.x * d0.y) / n;
    let map = |p: Vec2| {
        let q = p - from.0;
        to.0 + Vec2::new(s.x * q.x - s.y * q.y, s.x * q.y + s.y * q.x)
    };
    let eye = iris.eye.map(|e| {
        let mut e = e.map(map);
        if let Some(((up0, low0), (up1, low1))) = lids {
            let (du, dl) = (up1 - map(up0), low1 - map(low0));
            e.upper = (Vec2::from(e.upper) + du).to_array();
            e.lower = (Vec2::from(e.lower) + dl).to_array();
        }
        e
    });
    Some(Iris { center: map(Vec2::from(iris.center)).to_array(), radius: iris.radius * s.length(), eye })
}

/// One eye as the iris model last saw it: its iris, corners, patch and mesh lids.
#[derive(Clone, Debug)]
struct EyeCache {
    iris: Option<Iris>,
    corners: (Vec2, Vec2),
    patch: Vec<f32>,
    lids: Option<(Vec2, Vec2)>,
    age: u32,
    settled: bool,
}

/// Each eye's iris from the frame the iris model last ran on for that eye, with its eye
/// corners and patch. The eyes are decided one by one: a blink of one eye, or one eye's
/// patch crossing the threshold, runs the model on that eye only.
#[derive(Clone, Debug)]
pub struct IrisCache {
    eyes: [EyeCache; 2],
}

/// What [`IrisCache::reuse`] decided for one eye.
#[derive(Clone, Debug, PartialEq)]
pub enum Reuse {
    /// The carried iris, and the eye patch's change.
    Carried(Option<Iris>, f32),
    /// Run the model on this eye: the patch's change (infinite when the eye is not found).
    Run(f32),
}

impl Reuse {
    /// The eye patch's change.
    pub fn change(&self) -> f32 {
        match self {
            Reuse::Carried(_, c) | Reuse::Run(c) => *c,
        }
    }
}

impl IrisCache {
    /// Keep the irises the model found in `img` for `mesh`; `settled`: the eyes looked as on
    /// the model's previous run (else the next frame runs the model too).
    pub fn new(img: &RgbImage, mesh: &MeshLandmarks, irises: Irises, settled: bool) -> Option<IrisCache> {
        let [c0, c1] = corners(mesh)?;
        let (l0, l1) = match mesh_lids(mesh) {
            Some([l, r]) => (Some(l), Some(r)),
            None => (None, None),
        };
        let eye =
            |c: (Vec2, Vec2), lids, iris| EyeCache { iris, corners: c, patch: patch(img, c), lids, age: 0, settled };
        let [i0, i1] = irises;
        let (a, b) = (eye(c0, l0, i0), eye(c1, l1, i1));
        Some(IrisCache { eyes: [a, b] })
    }

    /// Per eye ([`Irises`] order), its iris for `mesh` in `img` carried over, or why the model
    /// must run on it.
    pub fn reuse(&mut self, img: &RgbImage, mesh: &MeshLandmarks, o: &IrisOptions) -> [Reuse; 2] {
        let Some(now) = corners(mesh) else { return [Reuse::Run(f32::INFINITY), Reuse::Run(f32::INFINITY)] };
        let lids_now: [Option<(Vec2, Vec2)>; 2] = match mesh_lids(mesh) {
            Some([a, b]) => [Some(a), Some(b)],
            None => [None, None],
        };
        let mut out = [Reuse::Run(f32::INFINITY), Reuse::Run(f32::INFINITY)];
        for ((slot, eye), (to, lid_now)) in out.iter_mut().zip(&mut self.eyes).zip(now.into_iter().zip(lids_now)) {
            let c = change(&eye.patch, &patch(img, to));
            let c = if c.is_nan() { f32::INFINITY } else { c };
            *slot = if c >= o.max_change || !eye.settled || eye.age >= o.max_age {
                Reuse::Run(c)
            } else {
                eye.age += 1;
                let lids = eye.lids.zip(lid_now);
                Reuse::Carried(eye.iris.and_then(|i| carry_with_lids(&i, eye.corners, to, lids)), c)
            };
        }
        out
    }

    /// The model ran on eye `k` ([`Irises`] order) of `img` for `mesh` and found `iris`;
    /// `settled` as in [`IrisCache::new`], for this eye.
    pub fn update(&mut self, k: usize, img: &RgbImage, mesh: &MeshLandmarks, iris: Option<Iris>, settled: bool) {
        let (Some(now), Some(eye)) = (corners(mesh), self.eyes.get_mut(k)) else { return };
        let Some(&c) = now.get(k) else { return };
        *eye = EyeCache {
            iris,
            corners: c,
            patch: patch(img, c),
            lids: mesh_lids(mesh).and_then(|l| l.get(k).copied()),
            age: 0,
            settled,
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimate::iris::EyeContour;

    #[test]
    fn carry_follows_the_corners() {
        let iris = Iris {
            center: [15.0, 10.0],
            radius: 2.0,
            eye: Some(EyeContour { upper: [15.0, 8.0], lower: [15.0, 12.0], outer: [10.0, 10.0], inner: [20.0, 10.0] }),
        };
        let from = (Vec2::new(10.0, 10.0), Vec2::new(20.0, 10.0));
        // Moved by (5, 3), turned 90 degrees, twice as large.
        let to = (Vec2::new(15.0, 13.0), Vec2::new(15.0, 33.0));
        let c = carry(&iris, from, to).unwrap();
        let near = |a: [f32; 2], b: [f32; 2]| (Vec2::from(a) - Vec2::from(b)).length() < 1e-4;
        assert!(near(c.center, [15.0, 23.0]), "{:?}", c.center);
        assert!((c.radius - 4.0).abs() < 1e-4);
        let e = c.eye.unwrap();
        assert!(near(e.upper, [19.0, 23.0]) && near(e.inner, [15.0, 33.0]), "{e:?}");
    }

    fn eye_picture(shift: f32, closed: bool) -> RgbImage {
        RgbImage::from_fn(80, 60, |x, y| {
            let (dx, dy) = (x as f32 - 40.0 - shift, y as f32 - 30.0);
            let dark = if closed { dy.abs() < 1.5 && dx.abs() < 12.0 } else { dx * dx + dy * dy < 25.0 };
            let g = if dark { 30 } else { 200 - (y as u8) };
            image::Rgb([g, g, g])
        })
    }

    /// A mesh with only the eye corners and lids of one eye pair set (at the picture's eye).
    fn mesh() -> MeshLandmarks {
        let mut points = vec![glam::Vec3::ZERO; crate::estimate::mesh::NUM_LANDMARKS];
        for (i, x, y) in [(362, 25.0, 30.0), (263, 55.0, 30.0), (33, 25.0, 30.0), (133, 55.0, 30.0)] {
            points[i] = glam::Vec3::new(x, y, 0.0);
        }
        for (i, y) in [(386, 27.0), (374, 33.0), (159, 27.0), (145, 33.0)] {
            points[i] = glam::Vec3::new(40.0, y, 0.0);
        }
        let roi = crate::estimate::geometry::Roi { center: Vec2::new(40.0, 30.0), size: 60.0, angle: 0.0 };
        MeshLandmarks { points, presence: 1.0, roi }
    }

    #[test]
    fn the_cache_carries_settled_unchanged_eyes_and_runs_on_a_change_or_when_old() {
        let iris = Iris { center: [40.0, 30.0], radius: 5.0, eye: None };
        let (open, closed, m) = (eye_picture(0.0, false), eye_picture(0.0, true), mesh());
        let o = IrisOptions { reuse: true, max_change: 0.3, max_age: 2 };
        let run = |r: &Reuse, small: bool| matches!(r, Reuse::Run(x) if (*x < 0.01) == small);
        // Not settled (just detected, or right after a change): the model runs again.
        let mut c = IrisCache::new(&open, &m, [Some(iris), None], false).unwrap();
        assert!(c.reuse(&open, &m, &o).iter().all(|r| run(r, true)));
        let mut c = IrisCache::new(&open, &m, [Some(iris), None], true).unwrap();
        match c.reuse(&open, &m, &o) {
            [Reuse::Carried(Some(i), _), Reuse::Carried(None, _)] => assert_eq!(i.center, iris.center),
            other => panic!("{other:?}"),
        }
        assert!(c.reuse(&closed, &m, &o).iter().all(|r| run(r, false)));
        assert!(c.reuse(&open, &m, &o).iter().all(|r| matches!(r, Reuse::Carried(..))));
        // max_age 2: the third carried frame runs the model.
        assert!(c.reuse(&open, &m, &o).iter().all(|r| matches!(r, Reuse::Run(_))));
    }

    /// Only the eye whose patch changed runs the model; the other keeps its carried iris.
    #[test]
    fn each_eye_is_decided_alone() {
        let iris = Iris { center: [40.0, 30.0], radius: 5.0, eye: None };
        let (open, closed) = (eye_picture(0.0, false), eye_picture(0.0, true));
        // Eye 0 over the picture's eye, eye 1 over a flat corner of it.
        let mut m = mesh();
        for (i, x, y) in [(33, 2.0, 4.0), (133, 14.0, 4.0)] {
            m.points[i] = glam::Vec3::new(x, y, 0.0);
        }
        let o = IrisOptions { reuse: true, max_change: 0.3, max_age: 8 };
        let mut c = IrisCache::new(&open, &m, [Some(iris), Some(iris)], true).unwrap();
        let r = c.reuse(&closed, &m, &o);
        assert!(matches!(r[0], Reuse::Run(x) if x > 0.5), "{r:?}");
        assert!(matches!(r[1], Reuse::Carried(Some(_), x) if x < 0.05), "{r:?}");
        // The model's new result for eye 0, not settled: eye 0 runs again, eye 1 is carried.
        let moved = Iris { center: [41.0, 30.0], ..iris };
        c.update(0, &closed, &m, Some(moved), false);
        let r = c.reuse(&closed, &m, &o);
        assert!(matches!(r[0], Reuse::Run(x) if x < 0.01), "{r:?}");
        assert!(matches!(r[1], Reuse::Carried(..)), "{r:?}");
        c.update(0, &closed, &m, Some(moved), true);
        match c.reuse(&closed, &m, &o) {
            [Reuse::Carried(Some(a), _), Reuse::Carried(Some(b), _)] => {
                assert_eq!((a.center, b.center), (moved.center, iris.center))
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_moved_eye_looks_the_same_a_closed_one_does_not() {
        let corners = |shift: f32| (Vec2::new(25.0 + shift, 30.0), Vec2::new(55.0 + shift, 30.0));
        let open = patch(&eye_picture(0.0, false), corners(0.0));
        let moved = patch(&eye_picture(3.0, false), corners(3.0));
        let closed = patch(&eye_picture(0.0, true), corners(0.0));
        assert!(change(&open, &moved) < 0.05, "{}", change(&open, &moved));
        assert!(change(&open, &closed) > 0.5, "{}", change(&open, &closed));
        assert_eq!(change(&open, &[]), f32::INFINITY);
    }
}
