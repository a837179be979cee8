//! BAP values -> joint rotations -> joint transforms (`bap-semantics.md` §1, §2.2-2.5).
//!
//! Per joint, every BAP of the joint gives a rotation about its axis by value x 1e-5 rad;
//! they are composed in the chosen order onto the joint's rest orientation,
//! R = q_last ... q_first x R_rest (the first one applied first, about the parent's axes), and
//! the joint's local transform is T x C x R x C^-1 (VRML Transform with the joint's centre).
//! BAPs 181-183 translate the HumanoidRoot (mm -> m). A BAP whose joint the body lacks is
//! ignored (as in visage). Both uncertain points are switches ([`Conventions`]).

use glam::{Mat4, Quat, Vec3};

use super::axes::{bap_axis, Axis};
use super::model::{Body, JointId};
use crate::bap::tables::NUM_BAPS;

/// Rotation units of BAPs 1..=180, 184..=186: radians per unit.
pub const RADIANS_PER_UNIT: f32 = 1e-5;
/// Translation units of BAPs 181..=183: metres per unit (mm).
pub const METRES_PER_UNIT: f32 = 1e-3;

/// Which signed axes (§2.2, §2.3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum AxisConvention {
    /// visage|SDK `BAPRotationAxis` (the default; fits the standard's default ranges).
    #[default]
    Visage,
    /// Greta: plain +X/+Y/+Z slots (flexions and twists opposite, other hand axes).
    Greta,
}

/// In which order one joint's rotations are composed (§2.4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Order {
    /// visage player: increasing BAP number, the lowest applied first (the default).
    #[default]
    BapNumber,
    /// Greta: X slot first, then Y, then Z (R = Rz Ry Rx).
    XThenYThenZ,
}

/// The two switchable conventions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Conventions {
    /// Axes and signs.
    pub axes: AxisConvention,
    /// Composition order.
    pub order: Order,
}

/// One BAP acting on one joint.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Term {
    /// BAP number.
    bap: u16,
    /// Unit axis (rotation normal or translation direction).
    axis: Vec3,
}

/// The BAPs of a body compiled once: per joint, its rotation terms in application order,
/// and the root translations.
#[derive(Clone, Debug, PartialEq)]
pub struct BapMap {
    rotations: Vec<Vec<Term>>,
    root: Option<JointId>,
    moves: Vec<Term>,
    /// BAPs 1..=186 whose joint the body does not have.
    pub missing: Vec<u16>,
}

impl BapMap {
    /// Compile for `body` with `conv`.
    pub fn new(body: &Body, conv: Conventions) -> BapMap {
        let mut rotations: Vec<Vec<Term>> = vec![Vec::new(); body.joints.len()];
        let mut moves = Vec::new();
        let mut missing = Vec::new();
        let root = body.joint("HumanoidRoot");
        for n in 1..=186u16 {
            let Some(row) = bap_axis(n) else { continue };
            let axis = match conv.axes {
                AxisConvention::Visage => row.visage,
                AxisConvention::Greta => row.greta,
            };
            let (v, is_move) = axis.vector();
            let term = Term { bap: n, axis: Vec3::from_array(v) };
            match (body.joint(row.joint), is_move) {
                (Some(_), true) => moves.push(term),
                (Some(j), false) => {
                    if let Some(list) = rotations.get_mut(j) {
                        list.push(term);
                    }
                }
                (None, _) => missing.push(n),
            }
        }
        if conv.order == Order::XThenYThenZ {
            let slot = |t: &Term| {
                bap_axis(t.bap)
                    .map(|r| match conv.axes {
                        AxisConvention::Visage => r.visage,
                        AxisConvention::Greta => r.greta,
                    })
                    .map_or(3, Axis::slot)
            };
            for list in &mut rotations {
                list.sort_by_key(|t| (slot(t), t.bap));
            }
        }
        BapMap { rotations, root, moves, missing }
    }

    /// Whether BAP `n` moves a joint of the body.
    pub fn drives(&self, n: u16) -> bool {
        self.rotations.iter().flatten().chain(&self.moves).any(|t| t.bap == n)
    }

    /// The joint rotations (rest orientation included) and the root translation offset for
    /// BAP values `values` (`values[n - 1]` = BAP n; missing entries count as 0).
    pub fn local_rotations(&self, body: &Body, values: &[i32], out: &mut Vec<Quat>) -> Vec3 {
        out.clear();
        let value = |n: u16| values.get(usize::from(n) - 1).copied().unwrap_or(0);
        for (j, terms) in body.joints.iter().zip(&self.rotations) {
            let mut r = j.rotation;
            for t in terms {
                let v = value(t.bap);
                if v != 0 {
                    r = Quat::from_axis_angle(t.axis, v as f32 * RADIANS_PER_UNIT) * r;
                }
            }
            out.push(r.normalize());
        }
        self.moves.iter().map(|t| t.axis * (value(t.bap) as f32 * METRES_PER_UNIT)).sum()
    }

    /// The root joint, if the body has a HumanoidRoot.
    pub fn root(&self) -> Option<JointId> {
        self.root
    }
}

/// A posed skeleton: per joint its local rotation and its world transform relative to the
/// binding pose (the skinning matrix: identity where nothing moved).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SkeletonPose {
    /// Local rotations (rest orientation and BAPs), per joint.
    pub rotations: Vec<Quat>,
    /// Translation added to the root (BAPs 181-183), metres.
    pub root_offset: Vec3,
    /// World matrices, per joint.
    pub world: Vec<Mat4>,
}

impl SkeletonPose {
    /// Pose `body` for BAP values `values` (296 entries, 1e-5 rad / mm).
    pub fn compute(&mut self, body: &Body, map: &BapMap, values: &[i32]) {
        self.compute_with(body, map, values, None);
    }

    /// [`SkeletonPose::compute`] with `extra` = (joint, rotation) composed onto that joint's
    /// local rotation, outermost (in its parent's frame): the head FAPs 48-50 on skullbase.
    pub fn compute_with(&mut self, body: &Body, map: &BapMap, values: &[i32], extra: Option<(JointId, Quat)>) {
        self.root_offset = map.local_rotations(body, values, &mut self.rotations);
        if let Some((j, q)) = extra {
            if let Some(r) = self.rotations.get_mut(j) {
                *r = (q * *r).normalize();
            }
        }
        self.world.clear();
        for (k, j) in body.joints.iter().enumerate() {
            let r = self.rotations.get(k).copied().unwrap_or(Quat::IDENTITY);
            let mut t = j.translation;
            if Some(k) == map.root() {
                t += self.root_offset;
            }
            let local = Mat4::from_translation(t + j.center) * Mat4::from_quat(r) * Mat4::from_translation(-j.center);
            let parent = j.parent.and_then(|p| self.world.get(p)).copied().unwrap_or(Mat4::IDENTITY);
            self.world.push(parent * local);
        }
    }
}

/// BAP values of a frame as a dense array (unmasked = 0).
pub fn dense_values(frame: &crate::bap::BapFrame) -> Vec<i32> {
    let mut v = vec![0; NUM_BAPS];
    for n in frame.masked() {
        if let (Some(slot), Some(x)) = (v.get_mut(usize::from(n) - 1), frame.get(n)) {
            *slot = x;
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::model::Joint;

    fn arm() -> Body {
        Body {
            name: "arm".into(),
            joints: vec![
                Joint::new("HumanoidRoot", None, Vec3::ZERO),
                Joint::new("l_shoulder", Some(0), Vec3::new(0.2, 1.4, 0.0)),
                Joint::new("l_elbow", Some(1), Vec3::new(0.2, 1.1, 0.0)),
            ],
            skin: Vec::new(),
        }
    }

    fn values(pairs: &[(u16, i32)]) -> Vec<i32> {
        let mut v = vec![0; NUM_BAPS];
        for &(n, x) in pairs {
            v[usize::from(n) - 1] = x;
        }
        v
    }

    #[test]
    fn shoulder_flexion_swings_the_arm_forward() {
        let body = arm();
        let map = BapMap::new(&body, Conventions::default());
        let mut pose = SkeletonPose::default();
        // pi/2 in 1e-5 rad.
        pose.compute(&body, &map, &values(&[(32, 157_080)]));
        let elbow = pose.world[1].transform_point3(body.joints[2].center);
        // The elbow, 0.3 m below the shoulder, ends 0.3 m in front of it (+z).
        assert!((elbow - Vec3::new(0.2, 1.4, 0.3)).length() < 1e-4, "{elbow}");
        // Greta's sign is the opposite motion.
        let g = BapMap::new(&body, Conventions { axes: AxisConvention::Greta, order: Order::BapNumber });
        pose.compute(&body, &g, &values(&[(32, 157_080)]));
        let elbow = pose.world[1].transform_point3(body.joints[2].center);
        assert!((elbow - Vec3::new(0.2, 1.4, -0.3)).length() < 1e-4, "{elbow}");
    }

    #[test]
    fn zero_baps_leave_the_joints_alone_and_translations_are_mm() {
        let body = arm();
        let map = BapMap::new(&body, Conventions::default());
        let mut pose = SkeletonPose::default();
        pose.compute(&body, &map, &values(&[]));
        assert!(pose.world.iter().all(|m| m.abs_diff_eq(Mat4::IDENTITY, 1e-6)));
        pose.compute(&body, &map, &values(&[(181, 250), (182, -100)]));
        let p = pose.world[2].transform_point3(Vec3::ZERO);
        assert!((p - Vec3::new(-0.1, 0.25, 0.0)).length() < 1e-6, "{p}");
        assert!(map.missing.contains(&4) && !map.missing.contains(&32) && map.drives(38));
    }

    #[test]
    fn orders_differ_only_when_two_axes_act() {
        let body = arm();
        let a = BapMap::new(&body, Conventions::default());
        let b = BapMap::new(&body, Conventions { axes: AxisConvention::Visage, order: Order::XThenYThenZ });
        let (mut pa, mut pb) = (SkeletonPose::default(), SkeletonPose::default());
        // Flexion (X) and twisting (Y): BAP order 32 then 36, slot order X then Y: the same.
        let v = values(&[(32, 50_000), (36, 40_000)]);
        pa.compute(&body, &a, &v);
        pb.compute(&body, &b, &v);
        assert!(pa.rotations[1].abs_diff_eq(pb.rotations[1], 1e-6));
        // Abduct (Z, BAP 34) before twisting (Y, BAP 36) by number; after it by slot.
        let v = values(&[(34, 50_000), (36, 40_000)]);
        pa.compute(&body, &a, &v);
        pb.compute(&body, &b, &v);
        assert!(!pa.rotations[1].abs_diff_eq(pb.rotations[1], 1e-3));
    }
}
