//! Cross-talk removal: a face unit moves more than its FAP's feature point.
//!
//! In MPEG-4 a low-level FAP moves its feature point along its axis by value x FAPU, and the
//! feature points of the other FAPs stay put along their axes; that is what makes one FAP
//! stream look the same on every conforming avatar, and what lets an estimator read the FAPs
//! back. MakeHuman's face units are whole expressions: `jawOpen` lowers the lower lip and the
//! tongue and pulls the lip corners, `mouthFunnel` (lip squeeze) lowers the upper lip and
//! narrows the eyes, `browDown*` (brow squeeze) lowers the brows. The cheap fix, subtracting
//! the motion at the other points, would leave holes around them; instead, near each guarded
//! point the field's component along that point's axis is faded to its target with a
//! cosine-squared kernel ([`crate::rig::build::falloff`]):
//!
//! - the FAP's own point (and axis): the unit's motion is kept (so the nominal value still
//!   gives V x FAPU, as measured on the uncorrected unit);
//! - for open_jaw, the lower lip and chin points of the FAPs that ride on the jaw
//!   ([`JAW_RIDERS`]): the chin's vertical motion (the lower lip opens with the jaw, as the
//!   estimator, `estimate::faps::JAW_RELATIVE`, measures it);
//! - every other FAP-read point (x / y axes: what a camera sees) and the registration points
//!   ([`REGISTRATION_POINTS`], both axes): zero.
//!
//! Each kernel's radius is [`MAX_RADIUS`], or less: the distance to the nearest guarded point
//! on the same axis with another target, so every guarded point gets its target exactly and
//! the field blends smoothly in between; but not less than [`MIN_RADIUS`] (closer guards
//! share the blend rather than crease the skin). Distances are taken on the face with the jaw
//! open ([`metric`]): the inner upper and lower lips touch at rest, and a kernel must not
//! reach across the mouth. Kernels act within a class of meshes (tongue points
//! on the tongue, the others on skin, lips, lids, cavity and lashes); the teeth are rigid with
//! the jaw and are never corrected. Depth (z) is left as the unit has it.

use std::collections::BTreeMap;

use glam::Vec3;

use crate::fap::tables::{fap, fp, Direction, FapUnit, FeaturePointId, FAPS};

use super::assemble::{Assembly, SCALE};
use super::obj::BaseMesh;
use super::points::Points;
use super::target::Target as Unit;

/// Largest kernel radius (metres).
pub const MAX_RADIUS: f32 = 0.02;
/// Smallest kernel radius (metres): guards with other targets closer than this share their
/// kernels (a blend, not a crease).
pub const MIN_RADIUS: f32 = 0.005;
/// Guards closer than this to the own point, on the same axis, cannot be told apart from it
/// (an inner and an outer lip corner on neighbouring vertices): they are left to the own point.
pub const SAME_PLACE: f32 = 0.0015;
/// Points the estimator registers the face on (eye corners, nose; `estimate::canonical::
/// RIGID_POINTS`): a table that moves them shifts every other reading.
pub const REGISTRATION_POINTS: [FeaturePointId; 8] =
    [fp(3, 7), fp(3, 8), fp(3, 11), fp(3, 12), fp(9, 15), fp(9, 3), fp(9, 4), fp(9, 5)];
/// FAPs whose feature points ride on the jaw (lower lip and chin, measured relative to 2.1).
pub const JAW_RIDERS: [u8; 7] = [5, 10, 11, 18, 52, 57, 58];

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

/// The field of FAP `fap_id` (base vertex -> metres) with its cross-talk faded out; `metric`
/// from [`metric`].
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
    let radii: Vec<f32> = active
        .iter()
        .map(|(g, t)| {
            active
                .iter()
                .filter(|(h, u)| h.axis == g.axis && h.class == g.class && u != t)
                .map(|(h, _)| positions(h.vertex).distance(positions(g.vertex)))
                .fold(MAX_RADIUS, f32::min)
                .max(MIN_RADIUS)
        })
        .collect();
    let centres: Vec<Vec3> = active.iter().map(|(g, _)| positions(g.vertex)).collect();
    let mut out = BTreeMap::new();
    for (&v, &d) in field {
        let class = classes.get(&v).copied().unwrap_or(Class::Rigid);
        if class == Class::Rigid {
            out.insert(v, d);
            continue;
        }
        let p = positions(v);
        let mut moved = d;
        for axis in 0..2 {
            let raw = d[axis];
            let (mut sum, mut acc) = (0.0f32, 0.0f32);
            for (((g, t), r), c) in active.iter().zip(&radii).zip(&centres) {
                if g.axis != axis || g.class != class {
                    continue;
                }
                let w = crate::rig::build::falloff(p.distance(*c) / r);
                if w > 0.0 {
                    sum += w;
                    acc += w * match t {
                        Target::Keep => raw,
                        Target::Value(x) => *x,
                    };
                }
            }
            if sum > 0.0 {
                let norm = sum.max(1.0);
                moved[axis] = raw * (1.0 - sum / norm) + acc / norm;
            }
        }
        out.insert(v, moved);
    }
    out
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
        assert_eq!(out[&0], d, "own point: the unit's motion");
        assert_eq!(out[&1], Vec3::new(d.x, 0.0, d.z), "4.3 held vertically, x and z as the unit has them");
        assert_eq!(out[&2], d, "beyond every kernel");
        assert!(out[&3].y > 0.0 && out[&3].y < d.y, "blend between the two: {}", out[&3].y);
        assert_eq!(out[&4], d, "a rigid vertex is never corrected");
    }

    #[test]
    fn guards_closer_than_the_smallest_radius_share_a_blend() {
        let (a, b) = (Vec3::new(0.02, 0.05, 0.0), Vec3::new(0.022, 0.05, 0.0));
        let guards = [guard(fp(4, 1), 0, a, 1, &[31]), guard(fp(4, 3), 1, b, 1, &[33])];
        let metric = BTreeMap::from([(0, a), (1, b)]);
        let d = Vec3::new(0.0, 0.004, 0.0);
        let out = correct(31, &BTreeMap::from([(0, d), (1, d)]), &guards, &skin(2), &metric);
        // Each kernel has radius MIN_RADIUS (5 mm), not 2 mm: at 4.3 the own kernel still weighs
        // falloff(0.4) = 0.65, so 4.3 keeps 0.65 / 1.65 of the motion and 4.1 1 / 1.65.
        let w = crate::rig::build::falloff(0.002 / MIN_RADIUS);
        assert!((out[&1].y - d.y * w / (1.0 + w)).abs() < 1e-7, "4.3: {}", out[&1].y);
        assert!((out[&0].y - d.y / (1.0 + w)).abs() < 1e-7, "4.1: {}", out[&0].y);
    }

    /// open_jaw: the inner lips touch at rest; measured on the open face, the upper lip's
    /// kernel does not reach the lower lip, so each gets its target exactly.
    #[test]
    fn distances_on_the_open_jaw_keep_the_lips_apart() {
        let rest = [Vec3::new(0.0, -0.04, 0.08), Vec3::new(0.0, -0.02, 0.09), Vec3::new(0.0, -0.0205, 0.09)];
        let field = BTreeMap::from([
            (0, Vec3::new(0.0, -0.01, 0.0)),
            (1, Vec3::new(0.0, -0.001, 0.0)),
            (2, Vec3::new(0.0, -0.008, 0.0)),
        ]);
        let guards = [
            guard(fp(2, 1), 0, rest[0], 1, &[3, 18]),
            guard(fp(2, 2), 1, rest[1], 1, &[4]),
            guard(fp(2, 3), 2, rest[2], 1, &[5]),
        ];
        let at_rest: BTreeMap<u32, Vec3> = (0..3).map(|v| (v, rest[v as usize])).collect();
        let open: BTreeMap<u32, Vec3> = (0..3).map(|v| (v, rest[v as usize] + field[&v])).collect();
        let out = correct(3, &field, &guards, &skin(3), &open);
        assert_eq!(out[&0].y, -0.01, "chin keeps the jaw's motion");
        assert_eq!(out[&1].y, 0.0, "upper lip held");
        assert_eq!(out[&2].y, -0.01, "lower lip rides the chin");
        let blended = correct(3, &field, &guards, &skin(3), &at_rest);
        assert!(blended[&1].y < -1e-3 && blended[&2].y > -9e-3, "at rest the lips' kernels overlap: {blended:?}");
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
