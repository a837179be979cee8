//! Body animation on top of the face: [`BodyEngine`] poses the face with the FAP engine, poses
//! the H-Anim skeleton with the BAPs ([`crate::body::pose`]) and skins the face pose by the
//! joint transforms (linear blend skinning, `bap-semantics.md` §7):
//! p' = sum_j w_j M_j p, n' = normalise(sum_j w_j R_j n), with M_j the joint's world transform
//! relative to the binding pose (the skin's coordinates). The face deformation acts first, in
//! the face's own frame (the binding pose), and the skeleton then carries it: the head's
//! FaceDefTables move the head's vertices and the skullbase joint moves the head.
//!
//! Weights are normalised per vertex (a vertex no joint lists stays where the face pose puts
//! it). Only vertices with a joint that moved are recomputed; the others are copied.

use glam::{Affine3A, Mat3A, Mat4, Vec3, Vec3A};

use super::{AnimateError, Engine, FapState, Options};
use crate::body::{BapMap, Body, Conventions, SkeletonPose};
use crate::face::{Avatar, Pose, PosedMesh};

/// The (joint, weight) pairs of one vertex while binding.
type Influences = Vec<(u16, f32)>;

/// Per mesh instance: the joints and weights of each vertex (compressed rows).
#[derive(Clone, Debug, Default, PartialEq)]
struct InstanceSkin {
    /// Row starts, one per vertex plus the end.
    start: Vec<u32>,
    joint: Vec<u16>,
    weight: Vec<f32>,
}

/// The skin weights bound to an avatar's mesh instances.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SkinBinding {
    instances: Vec<Option<InstanceSkin>>,
    /// Joints that carry some skin.
    pub used_joints: Vec<bool>,
}

fn bad(joint: &str, rule: String) -> AnimateError {
    AnimateError::BadBody { joint: joint.to_string(), rule }
}

impl SkinBinding {
    /// Bind `body.skin` (Shape names = geometry names) to `avatar`'s instances.
    pub fn new(avatar: &Avatar, body: &Body) -> Result<SkinBinding, AnimateError> {
        if body.joints.len() > usize::from(u16::MAX) {
            return Err(AnimateError::Limit(format!("{} joints (at most {})", body.joints.len(), u16::MAX)));
        }
        body.validate().map_err(|r| bad(&body.name, r))?;
        // Concatenated skin: (geometry, first index).
        let mut parts: Vec<(usize, u32, u32)> = Vec::new();
        let mut total = 0u32;
        for name in &body.skin {
            let g = avatar
                .geometries
                .iter()
                .position(|g| &g.name == name)
                .ok_or_else(|| bad("Humanoid", format!("skin Shape {name:?} is not a mesh of the avatar")))?;
            let n = avatar.geometries.get(g).map_or(0, |g| g.positions.len()) as u32;
            parts.push((g, total, n));
            total = total.saturating_add(n);
        }
        // Per geometry, per vertex: (joint, weight).
        let mut per_geom: Vec<Option<Vec<Influences>>> = vec![None; avatar.geometries.len()];
        for &(g, _, n) in &parts {
            if let Some(slot) = per_geom.get_mut(g) {
                *slot = Some(vec![Vec::new(); n as usize]);
            }
        }
        let mut used_joints = vec![false; body.joints.len()];
        for (j, joint) in body.joints.iter().enumerate() {
            for (k, &i) in joint.skin_coord_index.iter().enumerate() {
                let w = joint.skin_coord_weight.get(k).copied().unwrap_or(1.0);
                let part = parts.iter().find(|(_, first, n)| i >= *first && i - *first < *n);
                let Some(&(g, first, _)) = part else {
                    return Err(bad(&joint.name, format!("skinCoordIndex {i} is beyond the skin's {total} points")));
                };
                if let Some(v) =
                    per_geom.get_mut(g).and_then(|x| x.as_mut()).and_then(|x| x.get_mut((i - first) as usize))
                {
                    v.push((j as u16, w));
                }
                if let Some(u) = used_joints.get_mut(j) {
                    *u = true;
                }
            }
        }
        let instances = avatar
            .instances
            .iter()
            .map(|inst| {
                per_geom.get(inst.geometry).and_then(|x| x.as_ref()).map(|verts| {
                    let mut s = InstanceSkin { start: Vec::with_capacity(verts.len() + 1), ..InstanceSkin::default() };
                    for list in verts {
                        s.start.push(s.joint.len() as u32);
                        let sum: f32 = list.iter().map(|(_, w)| w).sum();
                        if sum > 0.0 && sum.is_finite() {
                            for &(j, w) in list.iter().filter(|(_, w)| *w != 0.0) {
                                s.joint.push(j);
                                s.weight.push(w / sum);
                            }
                        }
                    }
                    s.start.push(s.joint.len() as u32);
                    s
                })
            })
            .collect();
        Ok(SkinBinding { instances, used_joints })
    }

    /// The joints and weights of vertex `v` of mesh instance `instance` (None when the
    /// instance is not skinned or `v` is out of range).
    pub fn influences(&self, instance: usize, v: usize) -> Option<(&[u16], &[f32])> {
        let s = self.instances.get(instance)?.as_ref()?;
        let (a, b) = (*s.start.get(v)? as usize, *s.start.get(v + 1)? as usize);
        Some((s.joint.get(a..b)?, s.weight.get(a..b)?))
    }

    /// Skin `face` by the joint matrices `world` into `out` (same instances and sizes).
    /// `moved[j]` says whether joint j's matrix differs from the identity.
    pub fn apply(&self, face: &Pose, world: &[Mat4], moved: &[bool], out: &mut Pose) {
        let affine: Vec<Affine3A> = world.iter().map(|m| Affine3A::from_mat4(*m)).collect();
        out.meshes.resize_with(face.meshes.len(), || PosedMesh {
            instance: 0,
            geometry: 0,
            positions: Vec::new(),
            normals: Vec::new(),
        });
        for (k, (src, dst)) in face.meshes.iter().zip(out.meshes.iter_mut()).enumerate() {
            dst.instance = src.instance;
            dst.geometry = src.geometry;
            dst.positions.clear();
            dst.positions.extend_from_slice(&src.positions);
            dst.normals.clear();
            dst.normals.extend_from_slice(&src.normals);
            let Some(Some(skin)) = self.instances.get(k) else { continue };
            for (v, row) in skin.start.windows(2).enumerate() {
                let [a, b] = [row.first().copied().unwrap_or(0) as usize, row.get(1).copied().unwrap_or(0) as usize];
                let joints = skin.joint.get(a..b).unwrap_or(&[]);
                if !joints.iter().any(|&j| moved.get(usize::from(j)).copied().unwrap_or(false)) {
                    continue;
                }
                let weights = skin.weight.get(a..b).unwrap_or(&[]);
                let m = blend(&affine, joints, weights);
                if let Some(p) = dst.positions.get_mut(v) {
                    *p = Vec3::from(m.transform_point3a(Vec3A::from(*p)));
                }
                if let Some(n) = dst.normals.get_mut(v) {
                    *n = Vec3::from(m.matrix3 * Vec3A::from(*n)).normalize_or_zero();
                }
            }
        }
    }
}

/// Weighted sum of joint matrices.
#[inline]
fn blend(affine: &[Affine3A], joints: &[u16], weights: &[f32]) -> Affine3A {
    if let ([j], [_]) = (joints, weights) {
        return affine.get(usize::from(*j)).copied().unwrap_or(Affine3A::IDENTITY);
    }
    let mut m3 = Mat3A::ZERO;
    let mut t = Vec3A::ZERO;
    for (&j, &w) in joints.iter().zip(weights) {
        if let Some(a) = affine.get(usize::from(j)) {
            m3 += a.matrix3 * w;
            t += a.translation * w;
        }
    }
    Affine3A { matrix3: m3, translation: t }
}

/// Face and body: one engine, frame by frame, deterministic.
pub struct BodyEngine {
    face: Engine,
    body: Body,
    map: BapMap,
    skin: SkinBinding,
    skeleton: SkeletonPose,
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
        let face = self.face.update(fap);
        self.skin.apply(face, &self.skeleton.world, &self.moved, &mut self.pose);
        &self.pose
    }
}
