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
//! the field blends smoothly in between. Kernels act within a class of meshes (tongue points
//! on the tongue, the others on skin, lips, lids, cavity and lashes); the teeth are rigid with
//! the jaw and are never corrected. Depth (z) is left as the unit has it.

use std::collections::BTreeMap;

use glam::Vec3;

use crate::fap::tables::{fap, fp, Direction, FapUnit, FeaturePointId, FAPS};

use super::assemble::Assembly;
use super::points::Points;

/// Largest kernel radius (metres).
pub const MAX_RADIUS: f32 = 0.02;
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

/// The field of FAP `fap_id` (base vertex -> metres) with its cross-talk faded out.
pub fn correct(
    fap_id: u8,
    field: &BTreeMap<u32, Vec3>,
    guards: &[Guard],
    classes: &BTreeMap<u32, Class>,
    positions: impl Fn(u32) -> Vec3,
) -> BTreeMap<u32, Vec3> {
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
                .map(|(h, _)| h.pos.distance(g.pos))
                .fold(MAX_RADIUS, f32::min)
        })
        .collect();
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
            for ((g, t), r) in active.iter().zip(&radii) {
                if g.axis != axis || g.class != class || *r <= 0.0 {
                    continue;
                }
                let w = crate::rig::build::falloff(p.distance(g.pos) / r);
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
