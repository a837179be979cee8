//! The brows: MakeHuman has no brow mask, so the brow region is found from the feature points
//! and the brow face units. A skin face belongs to a brow when its centre lies in the band
//! around the curve through the brow points (4.1, 4.3, 4.5 on the left, 4.2, 4.4, 4.6 on the
//! right: a parabola y(x) in the front view, [`HALF_HEIGHT`] at the inner end tapering to the
//! outer end), on the front of the head near the points' depth, and every one of its vertices is
//! moved by the brow units (`browInnerUp`, `browOuterUp*`, `browDown*`) by at least
//! [`MIN_MOTION`] of their largest motion. The brow faces become their own tinted mesh, so the
//! unit tables (31-38), built per base vertex over every geometry, move it.

use std::collections::{BTreeMap, BTreeSet};

use glam::Vec3;

use super::obj::BaseMesh;
use super::points::{Locator, FEATURE_POINTS};
use super::target::Target;
use super::HumanError;

/// The face units that move the brows.
pub const BROW_UNITS: [&str; 5] =
    ["browInnerUp", "browOuterUpLeft", "browOuterUpRight", "browDownLeft", "browDownRight"];

/// Half height of the band at the inner end and at the outer end (base-mesh units, dm).
pub const HALF_HEIGHT: (f32, f32) = (0.055, 0.028);
/// How far the band runs past the inner and outer points, as a fraction of the brow length.
const OVERRUN: (f32, f32) = (0.08, 0.06);
/// Largest depth (z) difference from the brow curve (dm): keeps the back of the head out.
const DEPTH: f32 = 0.25;
/// A brow vertex moves at least this fraction of the largest brow-unit motion.
pub const MIN_MOTION: f32 = 0.12;

fn vertex_of(mesh: &BaseMesh, label: &str) -> Result<Vec3, HumanError> {
    let v = FEATURE_POINTS.iter().find_map(|(l, loc)| match loc {
        Locator::V(v) if *l == label => Some(*v),
        _ => None,
    });
    v.and_then(|v| mesh.positions.get(v as usize).copied())
        .ok_or_else(|| HumanError::Build(format!("brows: feature point {label} is not a base-mesh vertex")))
}

/// One side's brow curve: inner, top and outer points with x made positive.
struct Curve {
    p: [Vec3; 3],
}

impl Curve {
    /// Height y and depth z of the curve at |x| (Lagrange parabola / piecewise linear depth).
    fn at(&self, x: f32) -> (f32, f32) {
        let [a, b, c] = self.p;
        let l = |xi: f32, xj: f32, xk: f32| (x - xj) * (x - xk) / ((xi - xj) * (xi - xk));
        let y = a.y * l(a.x, b.x, c.x) + b.y * l(b.x, a.x, c.x) + c.y * l(c.x, a.x, b.x);
        let z = if x < b.x {
            a.z + (b.z - a.z) * (x - a.x) / (b.x - a.x)
        } else {
            b.z + (c.z - b.z) * (x - b.x) / (c.x - b.x)
        };
        (y, z)
    }

    /// Is `q` (x made positive) inside the band?
    fn contains(&self, q: Vec3) -> bool {
        let [a, _, c] = self.p;
        let len = c.x - a.x;
        let t = (q.x - a.x) / len;
        if !(-OVERRUN.0..=1.0 + OVERRUN.1).contains(&t) {
            return false;
        }
        let (y, z) = self.at(q.x);
        let h = HALF_HEIGHT.0 + (HALF_HEIGHT.1 - HALF_HEIGHT.0) * t.clamp(0.0, 1.0);
        // The ends are rounded: the band narrows over the overrun.
        let end = if t < 0.0 {
            1.0 - (t / OVERRUN.0).powi(2)
        } else if t > 1.0 {
            1.0 - ((t - 1.0) / OVERRUN.1).powi(2)
        } else {
            1.0
        };
        (q.y - y).abs() <= h * end.max(0.0).sqrt() && (q.z - z).abs() <= DEPTH
    }
}

/// The brow faces among `faces` (indices into `mesh.faces`).
pub fn brow_faces(
    mesh: &BaseMesh,
    units: &BTreeMap<String, Target>,
    faces: &[usize],
) -> Result<BTreeSet<usize>, HumanError> {
    let mut curves = Vec::new();
    for labels in [["4.1", "4.3", "4.5"], ["4.2", "4.4", "4.6"]] {
        let mut p = [Vec3::ZERO; 3];
        for (slot, label) in p.iter_mut().zip(labels) {
            let v = vertex_of(mesh, label)?;
            *slot = Vec3::new(v.x.abs(), v.y, v.z);
        }
        if !(p[0].x < p[1].x && p[1].x < p[2].x) {
            return Err(HumanError::Build(format!("brows: {labels:?} are not ordered inner to outer")));
        }
        curves.push(Curve { p });
    }
    let mut motion: BTreeMap<u32, f32> = BTreeMap::new();
    for name in BROW_UNITS {
        let t = units.get(name).ok_or_else(|| HumanError::Build(format!("face unit {name:?} was not loaded")))?;
        for &(v, d) in &t.offsets {
            let m = motion.entry(v).or_insert(0.0);
            *m = m.max(d.length());
        }
    }
    let most = motion.values().copied().fold(0.0, f32::max);
    if most <= 0.0 {
        return Err(HumanError::Build("brows: the brow units move nothing".into()));
    }
    let moved = |v: u32| motion.get(&v).copied().unwrap_or(0.0) >= MIN_MOTION * most;
    let mut out = BTreeSet::new();
    for &f in faces {
        let Some(face) = mesh.faces.get(f) else { continue };
        let pts: Vec<Vec3> = face.vertices.iter().filter_map(|&v| mesh.positions.get(v as usize).copied()).collect();
        if pts.is_empty() || !face.vertices.iter().all(|&v| moved(v)) {
            continue;
        }
        let c = pts.iter().copied().sum::<Vec3>() / pts.len() as f32;
        let curve = if c.x >= 0.0 { curves.first() } else { curves.get(1) };
        if curve.is_some_and(|k| k.contains(Vec3::new(c.x.abs(), c.y, c.z))) {
            out.insert(f);
        }
    }
    if out.is_empty() {
        return Err(HumanError::Build("brows: no skin face lies in the brow band".into()));
    }
    Ok(out)
}
