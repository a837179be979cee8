//! Body animation on top of the face: [`BodyEngine`] poses the face with the FAP engine, poses
//! the H-Anim skeleton with the BAPs ([`crate::body::pose`]) and skins the face pose by the
//! joint transforms (linear blend skinning, `bap-semantics.md` §7):
//! p' = sum_j w_j M_j p, n' = normalise(sum_j w_j R_j n), with M_j the joint's world transform
//! relative to the binding pose (the skin's coordinates). The face deformation acts first, in
//! the face's own frame (the binding pose), and the skeleton then carries it: the head's
//! FaceDefTables move the head's vertices and the skullbase joint moves the head.
//!
//! Head rotation: FAPs 48-50 (head pitch, yaw, roll) turn the head. In a face they drive a
//! FaceDefTransform on the Transform that holds the head; when that Transform also holds the
//! skinned body (the human sample: one skin for head and body), turning it would swing the
//! whole body about the head. So when the body has a `skullbase` joint, such a Transform is
//! handed off ([`Engine::with_handed_off`]): the face engine leaves it at rest, and the
//! rotation its head FAPs give (the same axes, angles and order as the file's FaceDefTransforms)
//! is composed onto skullbase's rotation, outermost (in the neck's frame, so the head turns
//! relative to the top of the spine), after the skullbase BAPs 48-50. The skinning then moves
//! the head and blends the neck. A Transform driven by other FAPs or by a translation or
//! scale, or a body without skullbase, keeps the face engine's behaviour.
//!
//! Weights are normalised per vertex (a vertex no joint lists stays where the face pose puts
//! it). Only vertices with a joint that moved are recomputed; the others are copied. The
//! skinning itself, its data layout and what it skips: [`super::skin`].

use glam::{Affine3A, Mat4};

use super::skin::{Motion, SkinBinding};
use super::transform::combined_rotation;
use super::{AnimateError, Engine, FapState, Options};
use crate::body::{BapMap, Body, Conventions, JointId, SkeletonPose};
use crate::face::{Avatar, Pose, TransformDef};

/// Head pitch, yaw and roll: the FAPs whose Transform a body hands to skullbase.
const HEAD_FAPS: std::ops::RangeInclusive<u8> = 48..=50;

/// The joint the head FAPs turn on a body.
const HEAD_JOINT: &str = "skullbase";

/// Face and body: one engine, frame by frame, deterministic.
pub struct BodyEngine {
    face: Engine,
    body: Body,
    map: BapMap,
    skin: SkinBinding,
    skeleton: SkeletonPose,
    /// skullbase, when the face engine handed it the head FAPs' Transform.
    head: Option<JointId>,
    /// Per joint: its skinning matrix of this frame, and whether it is not the identity.
    scratch: SkinScratch,
    pose: Pose,
}

impl BodyEngine {
    /// Prepare `avatar` (face tables) with `body` (skeleton and skin).
    pub fn new(avatar: &Avatar, body: Body, conv: Conventions, options: Options) -> Result<BodyEngine, AnimateError> {
        let skin = SkinBinding::new(avatar, &body)?;
        let joint = body.joint(HEAD_JOINT);
        let handed = joint.map(|_| head_transforms(avatar, &body)).unwrap_or_default();
        let face = Engine::with_handed_off(avatar, options, &handed)?;
        let map = BapMap::new(&body, conv);
        Ok(BodyEngine {
            face,
            body,
            map,
            skin,
            skeleton: SkeletonPose::default(),
            head: joint.filter(|_| !handed.is_empty()),
            scratch: SkinScratch::default(),
            pose: Pose::default(),
        })
    }

    /// The face engine (for FAP timelines and completion).
    pub fn face(&self) -> &Engine {
        &self.face
    }

    /// The body.
    pub fn body(&self) -> &Body {
        &self.body
    }

    /// The BAP map (which BAPs the body lacks).
    pub fn bap_map(&self) -> &BapMap {
        &self.map
    }

    /// The skeleton of the last update.
    pub fn skeleton(&self) -> &SkeletonPose {
        &self.skeleton
    }

    /// The skin binding.
    pub fn skin(&self) -> &SkinBinding {
        &self.skin
    }

    /// The face pose (before skinning) and the skeleton, without skinning: what a skinned
    /// exporter needs.
    pub fn update_parts(&mut self, fap: &FapState, baps: &[i32]) -> (&Pose, &SkeletonPose) {
        self.face.update(fap);
        self.pose_skeleton(baps);
        (self.face.last_pose(), &self.skeleton)
    }

    /// Whether the head FAPs turn skullbase (see the module doc) rather than a Transform.
    pub fn head_on_skeleton(&self) -> bool {
        self.head.is_some()
    }

    /// The skeleton for `baps` and the head FAPs of the face engine's last update.
    fn pose_skeleton(&mut self, baps: &[i32]) {
        let head = self.head.and_then(|j| combined_rotation(self.face.handed_off_drives()).map(|q| (j, q)));
        self.skeleton.compute_with(&self.body, &self.map, baps, head);
    }

    /// Pose FAP state `fap` (as given, see [`Engine::update`]) and BAP values `baps`
    /// (`baps[n - 1]` = BAP n, 1e-5 rad / mm).
    pub fn update(&mut self, fap: &FapState, baps: &[i32]) -> &Pose {
        self.face.update(fap);
        self.pose_skeleton(baps);
        skin_pose(&self.skin, self.face.last_pose(), &self.skeleton, &mut self.scratch, &mut self.pose);
        &self.pose
    }

    /// Bytes this engine holds on the heap for the body, beyond the face engine: the skin
    /// binding, the skeleton's buffers and the skinned pose (buffer capacities).
    pub fn body_held_bytes(&self) -> usize {
        use std::mem::size_of;
        let pose: usize = self.pose.meshes.capacity() * size_of::<crate::face::PosedMesh>()
            + self
                .pose
                .meshes
                .iter()
                .map(|m| (m.positions.capacity() + m.normals.capacity()) * size_of::<glam::Vec3>())
                .sum::<usize>();
        self.skin.held_bytes()
            + pose
            + self.scratch.held_bytes()
            + self.skeleton.rotations.capacity() * size_of::<glam::Quat>()
            + self.skeleton.world.capacity() * size_of::<Mat4>()
    }
}

/// Buffers reused by [`skin_pose`] from call to call.
#[derive(Clone, Debug, Default)]
pub struct SkinScratch {
    affine: Vec<Affine3A>,
    moved: Vec<bool>,
}

impl SkinScratch {
    /// Bytes the buffers hold.
    pub fn held_bytes(&self) -> usize {
        self.affine.capacity() * std::mem::size_of::<Affine3A>() + self.moved.capacity()
    }
}

/// Skin `face` (a pose of the face engine, before skinning) by `skeleton` into `out`: what
/// [`BodyEngine::update`] does after posing, for callers that kept the two parts
/// ([`BodyEngine::update_parts`]). Joints whose world matrix is the identity (to 1e-7) count
/// as not moved.
pub fn skin_pose(skin: &SkinBinding, face: &Pose, skeleton: &SkeletonPose, scratch: &mut SkinScratch, out: &mut Pose) {
    let SkinScratch { affine, moved } = scratch;
    moved.clear();
    moved.extend(skeleton.world.iter().map(|m| !m.abs_diff_eq(Mat4::IDENTITY, 1e-7)));
    affine.clear();
    affine.extend(skeleton.world.iter().map(|m| Affine3A::from_mat4(*m)));
    skin.apply(face, affine, Motion { moved }, out);
}

/// The Transforms to hand to skullbase: driven only by rotations of the head FAPs, and holding
/// (directly or through child Transforms) a mesh of the skin.
fn head_transforms(avatar: &Avatar, body: &Body) -> Vec<usize> {
    let skinned = |geometry: usize| avatar.geometries.get(geometry).is_some_and(|g| body.skin.contains(&g.name));
    let holds_skin = |t: usize| {
        avatar.instances.iter().filter(|i| skinned(i.geometry)).any(|i| {
            let mut cur = i.parent;
            let mut steps = 0;
            while let Some(p) = cur {
                if p == t {
                    return true;
                }
                steps += 1;
                if steps > avatar.transforms.len() {
                    return false;
                }
                cur = avatar.transforms.get(p).and_then(|n| n.parent);
            }
            false
        })
    };
    (0..avatar.transforms.len())
        .filter(|&t| {
            let mut drivers = avatar
                .tables
                .iter()
                .flat_map(|tb| tb.transforms.iter().map(move |x| (tb.fap_id, x)))
                .filter(|(_, x)| x.transform == t)
                .peekable();
            drivers.peek().is_some()
                && drivers.all(|(id, x)| HEAD_FAPS.contains(&id) && matches!(x.def, TransformDef::Rotation { .. }))
        })
        .filter(|&t| holds_skin(t))
        .collect()
}
