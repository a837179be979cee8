//! Cross-talk removal: a face unit moves more than its FAP's feature point.
//!
//! In MPEG-4 a low-level FAP moves its feature point along its axis by value x FAPU, and the
//! feature points of the other FAPs stay put along their axes; that is what makes one FAP
//! stream look the same on every conforming avatar, and what lets an estimator read the FAPs
//! back. MakeHuman's face units are whole expressions: `jawOpen` lowers the lower lip and the
//! tongue and pulls the lip corners, `mouthFunnel` (lip squeeze) lowers the upper lip and
//! narrows the eyes, `browDown*` (brow squeeze) lowers the brows. Each guarded point (and axis)
//! has a target:
//!
//! - the FAP's own point (and axis): the unit's motion is kept (so the nominal value still
//!   gives V x FAPU, as measured on the uncorrected unit);
//! - for open_jaw, the lower lip, chin and tongue points of the FAPs that ride on the jaw
//!   ([`JAW_RIDERS`]): the chin's vertical motion (the lower lip and the tongue open with the
//!   jaw, as the estimator, `estimate::faps::JAW_RELATIVE`, measures them);
//! - every other FAP-read point (x / y axes: what a camera sees) and the registration points
//!   ([`REGISTRATION_POINTS`], both axes): zero.
//!
//! The unit's residual at each guard (its motion there minus the target) is subtracted with a
//! raised-cosine kernel ([`crate::rig::build::falloff`]) around the guard, the kernel weights
//! solved so that every guard gets its target (within [`RIDGE`]). Only the residual is taken
//! away: where the unit barely moves a guard (the eye corners in a blink) the field around it
//! keeps its shape. (Fading the field itself to the target near each guard, the first version,
//! flattened everything within the kernels: the blink's lid margin dipped at 3.1 alone and
//! stayed up towards the corners, and the closed loop read 0.5x of a blink.)
//!
//! Each kernel's radius is twice the distance to the nearest guard on the same axis and mesh
//! class, within [`MIN_RADIUS`]..=[`MAX_RADIUS`]: wide enough that neighbouring kernels
//! overlap and the correction varies smoothly between guards (at the distance to the nearest
//! guard itself the lips creased into a zig-zag between their points). Distances are taken on
//! the face with the jaw open ([`metric`]): the inner upper and lower lips touch at rest, and
//! their kernels must not pull against each other across the mouth. Kernels act within a class
//! of meshes (tongue points on the tongue, the others on skin, lips, lids, cavity and lashes);
//! the teeth are rigid with the jaw and are never corrected. Depth (z) is left as the unit has
//! it.

use std::collections::BTreeMap;

use glam::Vec3;

use crate::fap::tables::{fap, fp, Direction, FapUnit, FeaturePointId, FAPS};

use super::assemble::{Assembly, SCALE};
use super::obj::BaseMesh;
use super::points::Points;
use super::target::Target as Unit;

/// Largest kernel radius (metres).
pub const MAX_RADIUS: f32 = 0.02;
/// Smallest kernel radius (metres), for guards closer than half of it.
pub const MIN_RADIUS: f32 = 0.005;
/// Added to each kernel's weight at its own guard when solving for the weights: guards on
/// neighbouring vertices (2.4 / 8.3) give nearly equal rows, and this keeps their weights
/// bounded; a guard then gets its target within about 0.1 % of its residual.
pub const RIDGE: f64 = 1e-3;
/// Guards closer than this to the own point, on the same axis, cannot be told apart from it
/// (an inner and an outer lip corner on neighbouring vertices): they are left to the own point.
pub const SAME_PLACE: f32 = 0.0015;
/// Points the estimator registers the face on (eye corners, nose; `estimate::canonical::
/// RIGID_POINTS`): a table that moves them shifts every other reading.
pub const REGISTRATION_POINTS: [FeaturePointId; 8] =
    [fp(3, 7), fp(3, 8), fp(3, 11), fp(3, 12), fp(9, 15), fp(9, 3), fp(9, 4), fp(9, 5)];
/// FAPs whose feature points ride on the jaw (lower lip, chin and tongue, measured relative
/// to 2.1: `estimate::faps::JAW_RELATIVE`).
pub const JAW_RIDERS: [u8; 9] = [5, 10, 11, 18, 44, 46, 52, 57, 58];

/// Mesh class a kernel acts on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Class {
    /// Skin, lips, lids, mouth cavity, brows, lashes.
    Skin,
    /// The tongue.
    Tongue,
    /// Teeth (never corrected).
    Rigid,
}

/// One guarded (point, axis).
#[derive(Clone, Debug, PartialEq)]
pub struct Guard {
    /// The feature point.
    pub point: FeaturePointId,
    /// Its base-mesh vertex.
    pub vertex: u32,
    /// Position (metres).
    pub pos: Vec3,
    /// 0 = x, 1 = y.
    pub axis: usize,
    /// The FAPs that read it on this axis (empty: a registration point only).
    pub faps: Vec<u8>,
    /// Mesh class of the vertex.
    pub class: Class,
}

/// Target of a guard in one table.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Target {
    Keep,
    Value(f32),
}

fn axis_of(d: Direction) -> Option<usize> {
    match d {
        Direction::Left | Direction::Right => Some(0),
        Direction::Up | Direction::Down => Some(1),
        _ => None,
    }
}

/// Mesh class of every base vertex that a geometry uses.
pub fn classes(asm: &Assembly) -> BTreeMap<u32, Class> {
    let mut out = BTreeMap::new();
    for (geo, src) in asm.geometries.iter().zip(&asm.sources) {
        let class = match geo.name.as_str() {
            "tongue" => Class::Tongue,
            "upper_teeth" | "lower_teeth" => Class::Rigid,
            _ => Class::Skin,
        };
        for b in src.iter().flatten() {
            out.insert(*b, class);
        }
    }
    out
}

/// Every (point, axis) some FAP reads in the picture plane, and the registration points.
pub fn guards(points: &Points, classes: &BTreeMap<u32, Class>) -> Vec<Guard> {
    let mut out: Vec<Guard> = Vec::new();
    let mut add = |point: FeaturePointId, axis: usize, fap_id: Option<u8>| {
        let (Some(vertex), Some(pos)) = (points.vertex(point), points.get(point)) else { return };
        let class = classes.get(&vertex).copied().unwrap_or(Class::Rigid);
        if class == Class::Rigid {
            return;
        }
        if let Some(g) = out.iter_mut().find(|g| g.point == point && g.axis == axis) {
            g.faps.extend(fap_id);
        } else {
            out.push(Guard { point, vertex, pos, axis, faps: fap_id.into_iter().collect(), class });
        }
    };
    for info in FAPS.iter() {
        if matches!(info.unit, FapUnit::Au | FapUnit::None) {
            continue;
        }
        if let (Some(p), Some(axis)) = (info.feature_point, axis_of(info.positive_direction)) {
            add(p, axis, Some(info.number));
        }
    }
    for p in REGISTRATION_POINTS {
        add(p, 0, None);
        add(p, 1, None);
    }
    out
}

/// Positions (metres) of the base vertices that geometries use, on the face with the jaw open
/// (the `jawOpen` unit of `units` added to the rest positions of `mesh`; at rest when that unit
/// is absent): where the kernels measure distances.
pub fn metric(classes: &BTreeMap<u32, Class>, mesh: &BaseMesh, units: &BTreeMap<String, Unit>) -> BTreeMap<u32, Vec3> {
    let mut out: BTreeMap<u32, Vec3> =
        classes.keys().map(|&v| (v, mesh.positions.get(v as usize).copied().unwrap_or(Vec3::ZERO) * SCALE)).collect();
    for &(v, d) in units.get("jawOpen").map_or(&[][..], |t| t.offsets.as_slice()) {
        if let Some(p) = out.get_mut(&v) {
            *p += d * SCALE;
        }
    }
    out
}

/// The field of FAP `fap_id` (base vertex -> metres) with its cross-talk on the other guards
/// taken out (the module's doc says how); `metric` from [`metric`].
pub fn correct(
    fap_id: u8,
    field: &BTreeMap<u32, Vec3>,
    guards: &[Guard],
    classes: &BTreeMap<u32, Class>,
    metric: &BTreeMap<u32, Vec3>,
) -> BTreeMap<u32, Vec3> {
    let positions = |v: u32| metric.get(&v).copied().unwrap_or(Vec3::ZERO);
    let info = fap(fap_id);
    let own = info.and_then(|i| Some((i.feature_point?, axis_of(i.positive_direction)?)));
    let own_pos = own.and_then(|(p, a)| guards.iter().find(|g| g.point == p && g.axis == a)).map(|g| g.pos);
    let chin_y = if fap_id == 3 {
        guards.iter().find(|g| g.point == fp(2, 1)).and_then(|g| field.get(&g.vertex)).map_or(0.0, |d| d.y)
    } else {
        0.0
    };
    // (guard, target), the guards that stay in this table.
    let mut active: Vec<(&Guard, Target)> = Vec::new();
    for g in guards {
        let is_own = own.is_some_and(|(p, a)| g.point == p && g.axis == a);
        if !is_own && own_pos.is_some_and(|o| g.axis == own.map_or(9, |x| x.1) && o.distance(g.pos) < SAME_PLACE) {
            continue;
        }
        let target = if is_own {
            Target::Keep
        } else if fap_id == 3 && g.axis == 1 && g.faps.iter().any(|f| JAW_RIDERS.contains(f)) {
            Target::Value(chin_y)
        } else {
            Target::Value(0.0)
        };
        active.push((g, target));
    }
    // Each guard's kernel reaches twice as far as the nearest other guard on its axis and class
    // (at least MIN_RADIUS, at most MAX_RADIUS); its residual is what the unit moves it beyond
    // its target.
    let peers = |g: &Guard, h: &Guard| g.axis == h.axis && g.class == h.class;
    let centres: Vec<Vec3> = active.iter().map(|(g, _)| positions(g.vertex)).collect();
    let kernels: Vec<Kernel> = active
        .iter()
        .zip(&centres)
        .enumerate()
        .map(|(i, ((g, _), &c))| {
            let radius = active
                .iter()
                .zip(&centres)
                .enumerate()
                .filter(|(j, ((h, _), _))| *j != i && peers(g, h))
                .map(|(_, (_, d))| 2.0 * d.distance(c))
                .fold(MAX_RADIUS, f32::min)
                .max(MIN_RADIUS);
            Kernel { guard: g, centre: c, radius }
        })
        .collect();
    let residuals: Vec<f64> = active
        .iter()
        .map(|(g, t)| match t {
            Target::Keep => 0.0,
            Target::Value(x) => f64::from(field.get(&g.vertex).copied().unwrap_or(Vec3::ZERO)[g.axis] - x),
        })
        .collect();
    // Kernel weights that give every guard its residual (the kernels overlap): one row per
    // guard, the residual last.
    let rows: Vec<Vec<f64>> = kernels
        .iter()
        .zip(&residuals)
        .map(|(k, &res)| {
            kernels
                .iter()
                .map(|h| {
                    if std::ptr::eq(k, h) {
                        1.0 + RIDGE
                    } else if peers(k.guard, h.guard) {
                        f64::from(h.at(k.centre))
                    } else {
                        0.0
                    }
                })
                .chain([res])
                .collect()
        })
        .collect();
    let weights = solve(rows).unwrap_or(residuals);
    let mut out = BTreeMap::new();
    for (&v, &d) in field {
        let class = classes.get(&v).copied().unwrap_or(Class::Rigid);
        if class == Class::Rigid {
            out.insert(v, d);
            continue;
        }
        let p = positions(v);
        let mut moved = d;
        for (k, w) in kernels.iter().zip(&weights) {
            if k.guard.class == class {
                moved[k.guard.axis] -= (w * f64::from(k.at(p))) as f32;
            }
        }
        out.insert(v, moved);
    }
    out
}

/// A guard's correction kernel.
struct Kernel<'a> {
    guard: &'a Guard,
    centre: Vec3,
    radius: f32,
}

impl Kernel<'_> {
    fn at(&self, p: Vec3) -> f32 {
        crate::rig::build::falloff(p.distance(self.centre) / self.radius)
    }
}

/// Solution of the linear system whose rows are `[a_0 .. a_n-1, b]` (Gaussian elimination with
/// partial pivoting; None when it is singular).
fn solve(mut rows: Vec<Vec<f64>>) -> Option<Vec<f64>> {
    let n = rows.len();
    let at = |row: &[f64], k: usize| row.get(k).copied().unwrap_or(0.0);
    for col in 0..n {
        let (pivot, _) =
            rows.iter().enumerate().skip(col).max_by(|(_, a), (_, b)| at(a, col).abs().total_cmp(&at(b, col).abs()))?;
        rows.swap(col, pivot);
        let (done, rest) = rows.split_at_mut(col + 1);
        let top = done.last()?;
        let p = at(top, col);
        if p.abs() < 1e-9 {
            return None;
        }
        for row in rest {
            let f = at(row, col) / p;
            if f != 0.0 {
                for (x, y) in row.iter_mut().zip(top).skip(col) {
                    *x -= f * y;
                }
            }
        }
    }
    let mut x = vec![0.0; n];
    for (r, row) in rows.iter().enumerate().rev() {
        let s: f64 = row.iter().zip(&x).skip(r + 1).map(|(a, b)| a * b).sum();
        *x.get_mut(r)? = (at(row, n) - s) / at(row, r);
    }
    Some(x)
}

/// Motion of each guard in a field, in the units of the first FAP reading it (registration
/// points: ES), per FAPU: (guard index, value). For measuring and testing.
pub fn readings(field: &BTreeMap<u32, Vec3>, guards: &[Guard], fapu: &crate::fap::Fapu) -> Vec<f64> {
    guards
        .iter()
        .map(|g| {
            let unit = g.faps.first().and_then(|f| fap(*f)).map_or(FapUnit::Es, |i| i.unit);
            let d = field.get(&g.vertex).copied().unwrap_or(Vec3::ZERO);
            f64::from(d[g.axis]) / fapu.size(unit)
        })
        .collect()
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    fn guard(point: FeaturePointId, vertex: u32, pos: Vec3, axis: usize, faps: &[u8]) -> Guard {
        Guard { point, vertex, pos, axis, faps: faps.to_vec(), class: Class::Skin }
    }

    fn skin(n: u32) -> BTreeMap<u32, Class> {
        (0..n).map(|v| (v, Class::Skin)).collect()
    }

    #[test]
    fn the_own_point_keeps_its_motion_and_the_others_get_their_targets() {
        // raise_l_i_eyebrow (31, 4.1 up); 4.3 (read by 33) 15.8 mm away on the same axis.
        let pos = [
            Vec3::new(0.02, 0.05, 0.0),
            Vec3::new(0.035, 0.055, 0.0),
            Vec3::new(0.2, 0.0, 0.0),
            Vec3::new(0.0275, 0.0525, 0.0),
            Vec3::new(0.036, 0.055, 0.0),
        ];
        let guards = [guard(fp(4, 1), 0, pos[0], 1, &[31]), guard(fp(4, 3), 1, pos[1], 1, &[33])];
        let mut classes = skin(4);
        classes.insert(4, Class::Rigid);
        let metric: BTreeMap<u32, Vec3> = (0..5).map(|v| (v, pos[v as usize])).collect();
        let d = Vec3::new(0.001, 0.004, 0.0005);
        let field: BTreeMap<u32, Vec3> = (0..5).map(|v| (v, d)).collect();
        let out = correct(31, &field, &guards, &classes, &metric);
        let within = |got: f32, want: f32| (got - want).abs() < 0.002 * d.y;
        assert!(within(out[&0].y, d.y) && out[&0].x == d.x && out[&0].z == d.z, "own point: {}", out[&0]);
        assert!(within(out[&1].y, 0.0) && out[&1].x == d.x && out[&1].z == d.z, "4.3 held vertically: {}", out[&1]);
        assert_eq!(out[&2], d, "beyond every kernel");
        assert!(out[&3].y > 0.1 * d.y && out[&3].y < 0.9 * d.y, "between the two: {}", out[&3].y);
        assert_eq!(out[&4], d, "a rigid vertex is never corrected");
    }

    #[test]
    fn only_the_residual_is_taken_away() {
        // A blink: the lid (3.1, own) moves 8 mm, the eye corner (3.7) 0.2 mm, a lid vertex
        // between them 6 mm: the corner is brought to 0 and the lid vertex keeps almost all of
        // its motion (fading the field to 0 near the corner took most of it).
        let (lid, corner, between) =
            (Vec3::new(0.032, 0.0, 0.0), Vec3::new(0.048, -0.003, 0.0), Vec3::new(0.042, -0.001, 0.0));
        let guards = [guard(fp(3, 1), 0, lid, 1, &[19]), guard(fp(3, 7), 1, corner, 1, &[])];
        let metric = BTreeMap::from([(0, lid), (1, corner), (2, between)]);
        let field = BTreeMap::from([
            (0, Vec3::new(0.0, -0.008, 0.0)),
            (1, Vec3::new(0.0, -0.0002, 0.0)),
            (2, Vec3::new(0.0, -0.006, 0.0)),
        ]);
        let out = correct(19, &field, &guards, &skin(3), &metric);
        assert!((out[&0].y + 0.008).abs() < 1e-6, "lid: {}", out[&0].y);
        assert!(out[&1].y.abs() < 1e-6, "corner: {}", out[&1].y);
        assert!(out[&2].y < -0.0058 && out[&2].y > -0.006, "between: {}", out[&2].y);
    }

    #[test]
    fn guards_closer_than_the_smallest_radius_still_get_their_targets() {
        // 4.1 and 4.3 2 mm apart: both kernels have radius MIN_RADIUS (5 mm) and overlap; the
        // solved weights still give each its target.
        let (a, b, probe, far) = (
            Vec3::new(0.02, 0.05, 0.0),
            Vec3::new(0.022, 0.05, 0.0),
            Vec3::new(0.025, 0.05, 0.0),
            Vec3::new(0.04, 0.05, 0.0),
        );
        let guards = [guard(fp(4, 1), 0, a, 1, &[31]), guard(fp(4, 3), 1, b, 1, &[33])];
        let metric = BTreeMap::from([(0, a), (1, b), (2, probe), (3, far)]);
        let d = Vec3::new(0.0, 0.004, 0.0);
        let field: BTreeMap<u32, Vec3> = (0..4).map(|v| (v, d)).collect();
        let out = correct(31, &field, &guards, &skin(4), &metric);
        assert!((out[&0].y - d.y).abs() < 0.005 * d.y, "4.1: {}", out[&0].y);
        assert!(out[&1].y.abs() < 0.005 * d.y, "4.3: {}", out[&1].y);
        // 3 mm beyond 4.3: inside its 5 mm kernel, between the target and the unit's motion.
        assert!(out[&2].y > 0.0 && out[&2].y < 0.9 * d.y, "probe: {}", out[&2].y);
        assert_eq!(out[&3], d, "beyond both kernels");
    }

    /// open_jaw: the inner lips touch at rest; measured on the open face, the upper and lower
    /// lips' kernels do not pull against each other across the mouth.
    #[test]
    fn distances_on_the_open_jaw_keep_the_lips_apart() {
        let rest = [
            Vec3::new(0.0, -0.04, 0.08),
            Vec3::new(0.0, -0.02, 0.09),
            Vec3::new(0.0, -0.0205, 0.09),
            Vec3::new(0.0, -0.0185, 0.09),
        ];
        // Chin, upper lip (2.2), lower lip (2.3), a skin vertex 1.5 mm above the upper lip.
        let field = BTreeMap::from([
            (0, Vec3::new(0.0, -0.01, 0.0)),
            (1, Vec3::new(0.0, -0.001, 0.0)),
            (2, Vec3::new(0.0, -0.008, 0.0)),
            (3, Vec3::new(0.0, -0.001, 0.0)),
        ]);
        let guards = [
            guard(fp(2, 1), 0, rest[0], 1, &[3, 18]),
            guard(fp(2, 2), 1, rest[1], 1, &[4]),
            guard(fp(2, 3), 2, rest[2], 1, &[5]),
        ];
        let at_rest: BTreeMap<u32, Vec3> = (0..4).map(|v| (v, rest[v as usize])).collect();
        let open: BTreeMap<u32, Vec3> = (0..4).map(|v| (v, rest[v as usize] + field[&v])).collect();
        let out = correct(3, &field, &guards, &skin(4), &open);
        assert!((out[&0].y + 0.01).abs() < 1e-8, "chin keeps the jaw's motion: {}", out[&0].y);
        assert!(out[&1].y.abs() < 1e-5, "upper lip held: {}", out[&1].y);
        assert!((out[&2].y + 0.01).abs() < 1e-5, "lower lip rides the chin: {}", out[&2].y);
        assert!(out[&3].y.abs() < 0.001, "skin above the lip moves less than the unit: {}", out[&3].y);
        // At rest the lips are 0.5 mm apart: their kernels pull against each other, and the
        // skin above the lip bulges the wrong way by millimetres.
        let blended = correct(3, &field, &guards, &skin(4), &at_rest);
        assert!(blended[&3].y > 0.005, "at rest: {blended:?}");
    }

    #[test]
    fn the_metric_is_the_face_with_the_jaw_open() {
        let mesh = BaseMesh {
            positions: vec![Vec3::new(1.0, 2.0, 3.0), Vec3::new(0.0, -0.3, 0.9), Vec3::ONE],
            ..BaseMesh::default()
        };
        let jaw = Unit { offsets: vec![(1, Vec3::new(0.0, -0.1, 0.02)), (2, Vec3::ONE)] };
        let units = BTreeMap::from([("jawOpen".to_string(), jaw)]);
        let m = metric(&skin(2), &mesh, &units);
        assert_eq!(m.len(), 2, "only vertices a geometry uses");
        assert_eq!(m[&0], Vec3::new(1.0, 2.0, 3.0) * SCALE);
        assert!((m[&1] - Vec3::new(0.0, -0.04, 0.092)).length() < 1e-7, "{}", m[&1]);
        assert_eq!(metric(&skin(2), &mesh, &BTreeMap::new())[&1], Vec3::new(0.0, -0.3, 0.9) * SCALE);
    }
}
