//! The standard's default posture for the sample human: arms hanging at the sides.
//!
//! MPEG-4 BAP 0 is the H-Anim default pose: standing, arms straight down beside the body
//! (`bap-semantics.md` §2). MakeHuman models its mesh in an A-pose, the arms about 50 degrees
//! below the horizontal, with the elbows bent about 45 degrees so that the hands are held in
//! front of the body. So the builder straightens each elbow (the forearm turned about the elbow
//! joint onto the upper arm's line) and lowers each arm about the humanoid's front axis (+z)
//! through the shoulder joint, both by linear blend skinning with MakeHuman's own weights, until
//! the shoulder-to-wrist line hangs [`ARM_HANG_DEGREES`] out from straight down, and binds the
//! skin there: the posed mesh becomes the binding mesh, every joint below the shoulder moves with
//! it, and every joint rotation stays zero (19774 "BASIC"). The rest of the body, and so the
//! face, its feature points and tables, is untouched (its vertices have no arm weight).

use glam::{Affine3A, Quat, Vec2, Vec3};

use super::HumanError;
use crate::body::{Body, JointId};
use crate::face::Geometry;

/// The angle between the shoulder-to-wrist line and straight down, in the frontal plane, after
/// the arms are lowered: enough for the hands to clear the thighs.
pub const ARM_HANG_DEGREES: f32 = 9.0;

/// The rotations that straighten and lower one arm, and the joints they turn.
#[derive(Clone, Copy, Debug)]
pub struct ArmLowering {
    /// Shoulder joint.
    pub shoulder: JointId,
    /// The turn about the shoulder centre (about +z), applied after the elbow's.
    pub turn: Quat,
    /// The angle turned at the shoulder, in degrees (positive: counter-clockwise seen from the
    /// front).
    pub degrees: f32,
    /// Elbow joint.
    pub elbow: JointId,
    /// The turn about the elbow centre that lays the forearm on the upper arm's line.
    pub straighten: Quat,
    /// The angle of that turn, in degrees (the elbow's bend in MakeHuman's pose).
    pub straighten_degrees: f32,
}

/// The straightening and lowering of the arm whose shoulder, elbow and wrist joints are named.
fn lowering(body: &Body, [shoulder, elbow, wrist]: [&str; 3], outward: f32) -> Result<ArmLowering, HumanError> {
    let find = |name: &str| body.joint(name).ok_or_else(|| HumanError::Build(format!("no joint {name} to lower")));
    let (s, e, w) = (find(shoulder)?, find(elbow)?, find(wrist)?);
    let centre = |j: JointId| body.joints.get(j).map(|jt| jt.center).unwrap_or(Vec3::ZERO);
    let (upper, fore) = (centre(e) - centre(s), centre(w) - centre(e));
    if upper.length() < 1e-3 || fore.length() < 1e-3 {
        return Err(HumanError::Build(format!("{shoulder}, {elbow} and {wrist} do not make an arm")));
    }
    let straighten = Quat::from_rotation_arc(fore.normalize(), upper.normalize());
    // Straightened, the shoulder-to-wrist line is the upper arm's.
    let now = Vec2::new(upper.x, upper.y);
    if now.length() < 1e-3 {
        return Err(HumanError::Build(format!("{shoulder} and {elbow} coincide in the frontal plane")));
    }
    let hang = ARM_HANG_DEGREES.to_radians();
    let target = Vec2::new(outward * hang.sin(), -hang.cos());
    let angle = now.angle_to(target);
    Ok(ArmLowering {
        shoulder: s,
        turn: Quat::from_rotation_z(angle),
        degrees: angle.to_degrees(),
        elbow: e,
        straighten,
        straighten_degrees: straighten.angle_between(Quat::IDENTITY).to_degrees(),
    })
}

/// A turn by `q` about the point `c`.
fn turn_about(c: Vec3, q: Quat) -> Affine3A {
    Affine3A::from_translation(c) * Affine3A::from_quat(q) * Affine3A::from_translation(-c)
}

/// Straighten and lower both arms of `body` and its skin `geometries` (in the order of `body.skin`, the
/// concatenation its `skinCoordIndex` reads). Returns the two lowerings (left, right).
pub fn lower_arms(geometries: &mut [Geometry], body: &mut Body) -> Result<[ArmLowering; 2], HumanError> {
    // +x is the character's left: the left arm hangs out to +x, the right to -x.
    let arms = [
        lowering(body, ["l_shoulder", "l_elbow", "l_wrist"], 1.0)?,
        lowering(body, ["r_shoulder", "r_elbow", "r_wrist"], -1.0)?,
    ];
    // The world transform of every joint: the shoulder's turn for the shoulder and everything
    // below it, after the elbow's for the elbow and everything below it; the identity elsewhere.
    let mut world = vec![Affine3A::IDENTITY; body.joints.len()];
    let centre = |j: JointId| body.joints.get(j).map(|jt| jt.center).unwrap_or(Vec3::ZERO);
    for arm in &arms {
        let at_shoulder = turn_about(centre(arm.shoulder), arm.turn);
        let at_elbow = at_shoulder * turn_about(centre(arm.elbow), arm.straighten);
        for (j, slot) in world.iter_mut().enumerate() {
            if body.is_under(j, arm.elbow) {
                *slot = at_elbow;
            } else if body.is_under(j, arm.shoulder) {
                *slot = at_shoulder;
            }
        }
    }
    // Skin: p' = p + sum_j w_j (M_j p - p), over the joints that move (the weights sum to 1).
    let mut starts = Vec::with_capacity(geometries.len());
    let mut total = 0usize;
    for g in geometries.iter() {
        starts.push(total);
        total += g.positions.len();
    }
    let original: Vec<Vec3> = geometries.iter().flat_map(|g| g.positions.iter().copied()).collect();
    let mut moved = original.clone();
    for (joint, m) in body.joints.iter().zip(&world) {
        if *m == Affine3A::IDENTITY {
            continue;
        }
        for (&v, &w) in joint.skin_coord_index.iter().zip(&joint.skin_coord_weight) {
            if let (Some(p), Some(out)) = (original.get(v as usize), moved.get_mut(v as usize)) {
                *out += w * (m.transform_point3(*p) - *p);
            }
        }
    }
    for (g, &start) in geometries.iter_mut().zip(&starts) {
        if let Some(src) = moved.get(start..start + g.positions.len()) {
            g.positions.copy_from_slice(src);
        }
        // Normals written with the mesh would no longer match it.
        g.normals = None;
    }
    for (joint, m) in body.joints.iter_mut().zip(&world) {
        joint.center = m.transform_point3(joint.center);
    }
    Ok(arms)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::Joint;

    /// A shoulder at the origin, the elbow 45 degrees down to the left, the forearm bent
    /// forward; one skin vertex on the wrist (all forearm), one half upper arm and half torso,
    /// one on the torso.
    #[test]
    fn the_arm_straightens_hangs_at_the_stated_angle_and_blends_by_weight() {
        let elbow = Vec3::new(0.3, -0.3, 0.0);
        let wrist = elbow + Vec3::new(0.05, -0.1, 0.2);
        let mut joints = vec![
            Joint::new("HumanoidRoot", None, Vec3::new(0.0, -1.0, 0.0)),
            Joint::new("l_shoulder", Some(0), Vec3::ZERO),
            Joint::new("l_elbow", Some(1), elbow),
            Joint::new("l_wrist", Some(2), wrist),
            Joint::new("r_shoulder", Some(0), Vec3::new(-0.4, 0.0, 0.0)),
            Joint::new("r_elbow", Some(4), Vec3::new(-0.7, -0.3, 0.0)),
            Joint::new("r_wrist", Some(5), Vec3::new(-0.7, -0.4, 0.2)),
        ];
        joints[0].skin_coord_index = vec![1, 2];
        joints[0].skin_coord_weight = vec![0.5, 1.0];
        joints[1].skin_coord_index = vec![1];
        joints[1].skin_coord_weight = vec![0.5];
        joints[3].skin_coord_index = vec![0];
        joints[3].skin_coord_weight = vec![1.0];
        let mut body = Body { name: "t".into(), joints, skin: vec!["skin".into()] };
        let mut geo = vec![Geometry {
            name: "skin".into(),
            coord_def: None,
            positions: vec![wrist, elbow * 0.5, Vec3::new(0.0, -0.5, 0.0)],
            triangles: vec![[0, 1, 2]],
            corner_uvs: None,
            normals: None,
            crease_angle: 0.0,
            solid: false,
            material: Default::default(),
        }];
        let reach = elbow.length() + (wrist - elbow).length();
        let [left, right] = lower_arms(&mut geo, &mut body).unwrap();
        let hang = |v: Vec3| (v.x.atan2(-v.y)).to_degrees();
        let (e, w) = (body.joints[2].center, body.joints[3].center);
        assert!((hang(w) - ARM_HANG_DEGREES).abs() < 1e-3, "left wrist hangs {}", hang(w));
        assert!((hang(e) - ARM_HANG_DEGREES).abs() < 1e-3, "left elbow hangs {}", hang(e));
        assert!((w.length() - reach).abs() < 1e-5, "the straight arm reaches {} of {reach}", w.length());
        assert!(w.z.abs() < 1e-5 && (e.length() - elbow.length()).abs() < 1e-6, "{e} {w}");
        let bend = (wrist - elbow).angle_between(elbow).to_degrees();
        assert!((left.straighten_degrees - bend).abs() < 1e-2, "{} vs {bend}", left.straighten_degrees);
        assert!((left.degrees - (ARM_HANG_DEGREES - 45.0)).abs() < 1e-3, "{}", left.degrees);
        let rw = body.joints[6].center - body.joints[4].center;
        assert!((hang(rw) + ARM_HANG_DEGREES).abs() < 1e-3, "right wrist hangs {}", hang(rw));
        assert!(rw.z.abs() < 1e-5, "the right arm straightens too: {rw}");
        assert!(right.degrees > 0.0, "the right arm turns the other way: {}", right.degrees);
        let p = &geo[0].positions;
        assert!((p[0] - w).length() < 1e-5, "the all-forearm vertex follows the wrist: {} vs {w}", p[0]);
        let half = (elbow * 0.5 + left.turn * (elbow * 0.5)) * 0.5;
        assert!((p[1] - half).length() < 1e-6, "the half-weighted vertex blends: {:?} vs {half:?}", p[1]);
        assert_eq!(p[2], Vec3::new(0.0, -0.5, 0.0), "the torso stays");
        assert_eq!(body.joints[4].center, Vec3::new(-0.4, 0.0, 0.0), "a shoulder stays where it is");
    }

    #[test]
    fn a_body_without_arms_is_refused() {
        let mut body =
            Body { name: "t".into(), joints: vec![Joint::new("HumanoidRoot", None, Vec3::ZERO)], skin: vec![] };
        let err = lower_arms(&mut [], &mut body).unwrap_err().to_string();
        assert!(err.contains("l_shoulder"), "{err}");
    }
}
