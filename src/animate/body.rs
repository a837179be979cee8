//! Body animation on top of the face: [`BodyEngine`] poses the face with the FAP engine, poses
//! the H-Anim skeleton with the BAPs ([`crate::body::pose`]) and skins the face pose by the
//! joint transforms (linear blend skinning, `bap-semantics.md` §7):
//! p' = sum_j w_j M_j p, n' = normalise(sum_j w_j R_j n), with M_j the joint's world transform
//! relative to the binding pose (the skin's coordinates). The face deformation acts first, in
//! the face's own frame (the binding pose), and the skeleton then carries it: the head's
//! FaceDefTables move the head's vertices and the skullbase joint moves the head.
//!
//! Weights are normalised per vertex (a vertex no joint lists stays where the face pose puts
//! it). Only vertices with a joint that moved are recomputed; the others are copied. The
//! skinning itself, its data layout and what it skips: [`super::skin`].

use glam::{Affine3A, Mat4};

use super::skin::{Motion, SkinBinding};
use super::{AnimateError, Engine, FapState, Options};
use crate::body::{BapMap, Body, Conventions, SkeletonPose};
use crate::face::{Avatar, Pose};

/// Face and body: one engine, frame by frame, deterministic.
pub struct BodyEngine {
    face: Engine,
    body: Body,
    map: BapMap,
    skin: SkinBinding,
    skeleton: SkeletonPose,
    /// Per joint: its skinning matrix of this frame, and whether it is not the identity.
    affine: Vec<Affine3A>,
    moved: Vec<bool>,
    pose: Pose,
}

impl BodyEngine {
    /// Prepare `avatar` (face tables) with `body` (skeleton and skin).
    pub fn new(avatar: &Avatar, body: Body, conv: Conventions, options: Options) -> Result<BodyEngine, AnimateError> {
        let face = Engine::with_options(avatar, options)?;
        let skin = SkinBinding::new(avatar, &body)?;
        let map = BapMap::new(&body, conv);
        Ok(BodyEngine {
            face,
            body,
            map,
            skin,
            skeleton: SkeletonPose::default(),
            affine: Vec::new(),
            moved: Vec::new(),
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
        self.skeleton.compute(&self.body, &self.map, baps);
        (self.face.update(fap), &self.skeleton)
    }

    /// Pose FAP state `fap` (as given, see [`Engine::update`]) and BAP values `baps`
    /// (`baps[n - 1]` = BAP n, 1e-5 rad / mm).
    pub fn update(&mut self, fap: &FapState, baps: &[i32]) -> &Pose {
        self.skeleton.compute(&self.body, &self.map, baps);
        self.moved.clear();
        self.moved.extend(self.skeleton.world.iter().map(|m| !m.abs_diff_eq(Mat4::IDENTITY, 1e-7)));
        self.affine.clear();
        self.affine.extend(self.skeleton.world.iter().map(|m| Affine3A::from_mat4(*m)));
        let face = self.face.update(fap);
        self.skin.apply(face, &self.affine, Motion { moved: &self.moved }, &mut self.pose);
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
            + self.affine.capacity() * size_of::<Affine3A>()
            + self.moved.capacity()
            + self.skeleton.rotations.capacity() * size_of::<glam::Quat>()
            + self.skeleton.world.capacity() * size_of::<Mat4>()
    }
}
