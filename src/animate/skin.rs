//! Linear blend skinning of posed meshes by joint matrices (`bap-semantics.md` §7):
//! p' = sum_j w_j M_j p, n' = normalise(sum_j w_j R_j n).
//!
//! Layout (bound once, [`SkinBinding::new`]): per mesh instance and vertex, a fixed row of 4
//! joint slots and 4 weights (struct of arrays: `joints`, `weights`, `count`), weights
//! normalised per vertex, the same joint listed twice merged. The fixed rows hold the weights
//! in 16-bit fixed point (units of 1/65535, summing to exactly 65535): 8 bytes a row instead
//! of 16, which keeps the body's memory within 2x the vertex data; the rounding moves a
//! blended vertex by at most 4 x 7.7e-6 of the distance between its joints' images (well
//! under a micrometre for a human). A vertex with more than 4 influences, or a negative
//! weight, keeps its exact f32 row in a separate list, in vertex order. A frame ([`SkinBinding::apply`]) writes the skinned pose straight from the
//! face pose (no copy first): an instance none of whose joints moved is copied, one whose
//! joints all moved is skinned without a per-vertex test, otherwise only the vertices with a
//! moved joint are skinned. A vertex of one joint takes that joint's matrix as it is (no
//! blend) and its normal is not renormalised (joint matrices are rigid).

use glam::{Affine3A, Mat3A, Vec3, Vec3A};

use super::AnimateError;
use crate::body::Body;
use crate::face::{Avatar, Pose, PosedMesh};

/// Joint slots of the fixed row.
pub const SLOTS: usize = 4;

/// `count` of a vertex whose row is in the long (exact f32) list.
const LONG: u8 = u8::MAX;

/// Weight 1 in the fixed rows' fixed point.
const WEIGHT_ONE: u16 = u16::MAX;

/// Normalised weights (each in 0..=1, summing to 1) in fixed point summing to exactly
/// [`WEIGHT_ONE`]: each rounded down, the remainder to the largest.
fn quantise(ws: &[f32]) -> Option<[u16; SLOTS]> {
    let mut q = [0u16; SLOTS];
    let mut total: u32 = 0;
    for (q, &w) in q.iter_mut().zip(ws) {
        if !(0.0..=1.0).contains(&w) {
            return None;
        }
        *q = (w * f32::from(WEIGHT_ONE)).floor() as u16;
        total += u32::from(*q);
    }
    let largest = (0..ws.len().min(SLOTS))
        .max_by(|&a, &b| ws.get(a).partial_cmp(&ws.get(b)).unwrap_or(std::cmp::Ordering::Equal))?;
    let rest = u32::from(WEIGHT_ONE).checked_sub(total)?;
    let slot = q.get_mut(largest)?;
    *slot = u16::try_from(u32::from(*slot) + rest).ok()?;
    Some(q)
}

/// A fixed-point weight as f32.
#[inline(always)]
fn weight(q: u16) -> f32 {
    f32::from(q) * (1.0 / f32::from(WEIGHT_ONE))
}

/// The (joint, weight) pairs of one vertex while binding.
type Influences = Vec<(u16, f32)>;

/// Per mesh instance: the joints and weights of each vertex (see the module doc).
#[derive(Clone, Debug, Default, PartialEq)]
struct InstanceSkin {
    /// Per vertex: its first (up to) 4 joints; unused slots 0.
    joints: Vec<[u16; SLOTS]>,
    /// Per vertex: their weights (normalised, 16-bit fixed point: [`WEIGHT_ONE`] = 1);
    /// unused slots 0.
    weights: Vec<[u16; SLOTS]>,
    /// Per vertex: how many influences (0: the vertex stays where the face puts it; 1-4: the
    /// fixed row; [`LONG`]: the row is in `over_*`).
    count: Vec<u8>,
    /// Vertices with a long row (more than 4 influences, or a negative weight), ascending, and their rows (`over_start` has one
    /// more entry than `over_vertex`).
    over_vertex: Vec<u32>,
    over_start: Vec<u32>,
    over_joint: Vec<u16>,
    over_weight: Vec<f32>,
    /// Joints this instance uses (ascending, deduplicated).
    used: Vec<u16>,
}

impl InstanceSkin {
    fn from_lists(lists: &[Influences]) -> Result<InstanceSkin, AnimateError> {
        let n = lists.len();
        let mut s = InstanceSkin {
            joints: Vec::with_capacity(n),
            weights: Vec::with_capacity(n),
            count: Vec::with_capacity(n),
            ..InstanceSkin::default()
        };
        let mut merged: Vec<(u16, f32)> = Vec::new();
        for (v, list) in lists.iter().enumerate() {
            merged.clear();
            for &(j, w) in list.iter().filter(|(_, w)| *w != 0.0) {
                match merged.iter_mut().find(|(k, _)| *k == j) {
                    Some(slot) => slot.1 += w,
                    None => merged.push((j, w)),
                }
            }
            let sum: f32 = merged.iter().map(|(_, w)| w).sum();
            if !(sum > 0.0 && sum.is_finite()) {
                merged.clear();
            }
            merged.retain(|(_, w)| *w != 0.0);
            let mut js = [0u16; SLOTS];
            let normalised: Vec<f32> = merged.iter().map(|&(_, w)| w / sum).collect();
            let fixed = if merged.len() <= SLOTS { quantise(&normalised) } else { None };
            let (c, ws) = if let Some(ws) = fixed.filter(|_| !merged.is_empty()) {
                for (&(j, _), js) in merged.iter().zip(js.iter_mut()) {
                    *js = j;
                }
                (merged.len() as u8, ws)
            } else if merged.is_empty() {
                (0, [0; SLOTS])
            } else {
                s.over_vertex.push(v as u32);
                s.over_start.push(s.over_joint.len() as u32);
                for (&(j, _), &w) in merged.iter().zip(&normalised) {
                    s.over_joint.push(j);
                    s.over_weight.push(w);
                }
                // Marks the row as a long one (even with 4 or fewer influences).
                (LONG, [0; SLOTS])
            };
            s.used.extend(merged.iter().map(|(j, _)| *j));
            s.joints.push(js);
            s.weights.push(ws);
            s.count.push(c);
        }
        s.over_start.push(s.over_joint.len() as u32);
        s.used.sort_unstable();
        s.used.dedup();
        for v in [&mut s.over_joint, &mut s.used] {
            v.shrink_to_fit();
        }
        s.over_vertex.shrink_to_fit();
        s.over_start.shrink_to_fit();
        s.over_weight.shrink_to_fit();
        Ok(s)
    }

    /// The influences of vertex `v`.
    fn row(&self, v: usize) -> Option<(Vec<u16>, Vec<f32>)> {
        let c = usize::from(*self.count.get(v)?);
        if c <= SLOTS {
            let ws = self.weights.get(v)?.get(..c)?.iter().map(|&q| weight(q)).collect();
            return Some((self.joints.get(v)?.get(..c)?.to_vec(), ws));
        }
        let k = self.over_vertex.binary_search(&(v as u32)).ok()?;
        let (a, b) = (*self.over_start.get(k)? as usize, *self.over_start.get(k + 1)? as usize);
        Some((self.over_joint.get(a..b)?.to_vec(), self.over_weight.get(a..b)?.to_vec()))
    }

    fn held_bytes(&self) -> usize {
        use std::mem::size_of;
        self.joints.capacity() * size_of::<[u16; SLOTS]>()
            + self.weights.capacity() * size_of::<[u16; SLOTS]>()
            + self.count.capacity()
            + (self.over_vertex.capacity() + self.over_start.capacity()) * size_of::<u32>()
            + (self.over_joint.capacity() + self.used.capacity()) * size_of::<u16>()
            + self.over_weight.capacity() * size_of::<f32>()
    }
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

/// Which joints moved, for [`SkinBinding::apply`].
#[derive(Clone, Copy, Debug)]
pub struct Motion<'a> {
    /// Per joint: its matrix differs from the identity (its vertices must be skinned).
    pub moved: &'a [bool],
}

impl SkinBinding {
    /// Bind `body.skin` (Shape names = geometry names) to `avatar`'s instances.
    pub fn new(avatar: &Avatar, body: &Body) -> Result<SkinBinding, AnimateError> {
        if body.joints.len() > usize::from(u16::MAX) {
            return Err(AnimateError::Limit(format!("{} joints (at most {})", body.joints.len(), u16::MAX)));
        }
        body.validate().map_err(|r| bad(&body.name, r))?;
        // Concatenated skin: (geometry, first index, count).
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
        let mut instances = Vec::with_capacity(avatar.instances.len());
        for inst in &avatar.instances {
            let lists = per_geom.get(inst.geometry).and_then(|x| x.as_ref());
            instances.push(lists.map(|l| InstanceSkin::from_lists(l)).transpose()?);
        }
        Ok(SkinBinding { instances, used_joints })
    }

    /// The joints and weights of vertex `v` of mesh instance `instance` (None when the
    /// instance is not skinned or `v` is out of range). Weights are normalised; a joint
    /// appears once.
    pub fn influences(&self, instance: usize, v: usize) -> Option<(Vec<u16>, Vec<f32>)> {
        self.instances.get(instance)?.as_ref()?.row(v)
    }

    /// Bytes the binding holds on the heap (its buffers' capacities).
    pub fn held_bytes(&self) -> usize {
        self.instances.capacity() * std::mem::size_of::<Option<InstanceSkin>>()
            + self.instances.iter().flatten().map(InstanceSkin::held_bytes).sum::<usize>()
            + self.used_joints.capacity()
    }

    /// Skin `face` by the joint matrices `joints` (world transform relative to the binding
    /// pose, per joint) into `out` (made the same instances and sizes as `face`), recomputing
    /// only what `motion` says moved. No allocation once `out` has its sizes.
    pub fn apply(&self, face: &Pose, joints: &[Affine3A], motion: Motion<'_>, out: &mut Pose) {
        out.meshes.truncate(face.meshes.len());
        while out.meshes.len() < face.meshes.len() {
            out.meshes.push(PosedMesh { instance: 0, geometry: 0, positions: Vec::new(), normals: Vec::new() });
        }
        let moved = |j: u16| motion.moved.get(usize::from(j)).copied().unwrap_or(false);
        for (k, (src, dst)) in face.meshes.iter().zip(out.meshes.iter_mut()).enumerate() {
            dst.instance = src.instance;
            dst.geometry = src.geometry;
            let skin = self.instances.get(k).and_then(Option::as_ref);
            let any = skin.is_some_and(|s| s.used.iter().any(|&j| moved(j)));
            // Same lengths as the face pose, one normal per position (the fast loop walks
            // both together).
            let shaped = dst.positions.len() == src.positions.len()
                && dst.normals.len() == src.normals.len()
                && src.normals.len() == src.positions.len();
            match skin {
                Some(s) if any && shaped && s.count.len() == src.positions.len() => {
                    if s.used.iter().all(|&j| moved(j)) {
                        skin_all(s, joints, src, dst);
                    } else {
                        skin_moved(s, joints, &moved, src, dst);
                    }
                }
                Some(s) if any => {
                    copy_into(src, dst);
                    skin_moved(s, joints, &moved, src, dst);
                }
                _ => copy_into(src, dst),
            }
        }
    }
}

fn copy_into(src: &PosedMesh, dst: &mut PosedMesh) {
    dst.positions.clear();
    dst.positions.extend_from_slice(&src.positions);
    dst.normals.clear();
    dst.normals.extend_from_slice(&src.normals);
}

/// The matrix of one joint.
#[inline(always)]
fn joint(joints: &[Affine3A], j: u16) -> Affine3A {
    joints.get(usize::from(j)).copied().unwrap_or(Affine3A::IDENTITY)
}

/// The blended matrix of a fixed row of `c` (2..=4) influences.
#[inline(always)]
fn blend_row(joints: &[Affine3A], js: &[u16; SLOTS], ws: &[u16; SLOTS], c: usize) -> Affine3A {
    let [j0, j1, j2, j3] = *js;
    let [w0, w1, w2, w3] = ws.map(weight);
    let (a, b) = (joint(joints, j0), joint(joints, j1));
    let mut x = a.matrix3.x_axis * w0 + b.matrix3.x_axis * w1;
    let mut y = a.matrix3.y_axis * w0 + b.matrix3.y_axis * w1;
    let mut z = a.matrix3.z_axis * w0 + b.matrix3.z_axis * w1;
    let mut t = a.translation * w0 + b.translation * w1;
    if c > 2 {
        let d = joint(joints, j2);
        x += d.matrix3.x_axis * w2;
        y += d.matrix3.y_axis * w2;
        z += d.matrix3.z_axis * w2;
        t += d.translation * w2;
    }
    if c > 3 {
        let d = joint(joints, j3);
        x += d.matrix3.x_axis * w3;
        y += d.matrix3.y_axis * w3;
        z += d.matrix3.z_axis * w3;
        t += d.translation * w3;
    }
    Affine3A { matrix3: Mat3A::from_cols(x, y, z), translation: t }
}

/// The blended matrix of a long row (more than 4 influences).
fn blend_list(joints: &[Affine3A], js: &[u16], ws: &[f32]) -> Affine3A {
    let mut m3 = Mat3A::ZERO;
    let mut t = Vec3A::ZERO;
    for (&j, &w) in js.iter().zip(ws) {
        let a = joint(joints, j);
        m3 += a.matrix3 * w;
        t += a.translation * w;
    }
    Affine3A { matrix3: m3, translation: t }
}

/// Vertex `(p, n)` by the matrix of its row; `rigid` rows (one joint) keep the normal's length.
#[inline(always)]
fn skin_vertex(m: &Affine3A, rigid: bool, p: &mut Vec3, n: Option<&mut Vec3>, sp: Vec3, sn: Option<Vec3>) {
    *p = Vec3::from(m.transform_point3a(Vec3A::from(sp)));
    if let (Some(n), Some(sn)) = (n, sn) {
        let r = m.matrix3 * Vec3A::from(sn);
        *n = Vec3::from(if rigid { r } else { r.normalize_or_zero() });
    }
}

/// The matrix of vertex `v`'s row (`over` walks the long rows in vertex order).
#[inline(always)]
fn row_matrix(
    s: &InstanceSkin,
    joints: &[Affine3A],
    (js, ws, c): (&[u16; SLOTS], &[u16; SLOTS], usize),
    over: &mut usize,
) -> Affine3A {
    if c == 1 {
        let [j0, ..] = *js;
        return joint(joints, j0);
    }
    if c <= SLOTS {
        return blend_row(joints, js, ws, c);
    }
    let (a, b) = (
        s.over_start.get(*over).copied().unwrap_or(0) as usize,
        s.over_start.get(*over + 1).copied().unwrap_or(0) as usize,
    );
    *over += 1;
    blend_list(joints, s.over_joint.get(a..b).unwrap_or(&[]), s.over_weight.get(a..b).unwrap_or(&[]))
}

/// Every vertex of an instance whose joints all moved (`dst` has `src`'s sizes, as many
/// normals as positions).
fn skin_all(s: &InstanceSkin, joints: &[Affine3A], src: &PosedMesh, dst: &mut PosedMesh) {
    let mut over = 0;
    let rows = s.joints.iter().zip(&s.weights).zip(&s.count);
    let verts = dst.positions.iter_mut().zip(dst.normals.iter_mut()).zip(src.positions.iter().zip(&src.normals));
    for (((js, ws), &c), ((p, n), (&sp, &sn))) in rows.zip(verts) {
        let c = usize::from(c);
        if c == 0 {
            *p = sp;
            *n = sn;
            continue;
        }
        let m = row_matrix(s, joints, (js, ws, c), &mut over);
        *p = Vec3::from(m.transform_point3a(Vec3A::from(sp)));
        let r = m.matrix3 * Vec3A::from(sn);
        *n = Vec3::from(if c == 1 { r } else { r.normalize_or_zero() });
    }
}

/// The vertices of an instance with a moved joint; the others are copied (`dst` has `src`'s
/// sizes, or had `src` copied into it).
fn skin_moved(
    s: &InstanceSkin,
    joints: &[Affine3A],
    moved: &dyn Fn(u16) -> bool,
    src: &PosedMesh,
    dst: &mut PosedMesh,
) {
    let mut over = 0;
    for (v, ((js, ws), &c)) in s.joints.iter().zip(&s.weights).zip(&s.count).enumerate() {
        let c = usize::from(c);
        let row_moved = if c <= SLOTS {
            js.iter().take(c).any(|&j| moved(j))
        } else {
            let (a, b) = (
                s.over_start.get(over).copied().unwrap_or(0) as usize,
                s.over_start.get(over + 1).copied().unwrap_or(0) as usize,
            );
            s.over_joint.get(a..b).unwrap_or(&[]).iter().any(|&j| moved(j))
        };
        let (Some(p), Some(&sp)) = (dst.positions.get_mut(v), src.positions.get(v)) else { break };
        let sn = src.normals.get(v).copied();
        let n = dst.normals.get_mut(v);
        if !row_moved {
            *p = sp;
            if let (Some(n), Some(sn)) = (n, sn) {
                *n = sn;
            }
            if c > SLOTS {
                over += 1;
            }
            continue;
        }
        let m = row_matrix(s, joints, (js, ws, c), &mut over);
        skin_vertex(&m, c == 1, p, n, sp, sn);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::Joint;
    use crate::face::{Geometry, Material, MeshInstance};
    use glam::{Mat4, Quat};

    /// splitmix64 in [0, 1).
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f32 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
        }
        fn signed(&mut self) -> f32 {
            self.next() * 2.0 - 1.0
        }
    }

    fn geometry(name: &str, n: usize) -> Geometry {
        Geometry {
            name: name.into(),
            coord_def: None,
            positions: vec![Vec3::ZERO; n],
            triangles: Vec::new(),
            corner_uvs: None,
            normals: None,
            crease_angle: 0.0,
            solid: true,
            material: Material::default(),
        }
    }

    /// Three skinned meshes and one that is not, 9 joints, rows of 0 to 8 influences with
    /// repeated joints and zero weights.
    fn rig(rng: &mut Rng) -> (Avatar, Body) {
        let sizes = [40usize, 25, 30, 7];
        let avatar = Avatar {
            geometries: sizes.iter().enumerate().map(|(k, &n)| geometry(&format!("g{k}"), n)).collect(),
            instances: (0..sizes.len()).map(|g| MeshInstance { geometry: g, parent: None }).collect(),
            transforms: Vec::new(),
            feature_points: Vec::new(),
            tables: Vec::new(),
            fit: None,
            fapu: None,
        };
        let mut joints: Vec<Joint> = (0..9)
            .map(|k| {
                let c = Vec3::new(rng.signed(), rng.signed(), rng.signed());
                Joint::new(format!("j{k}"), if k == 0 { None } else { Some(k / 2) }, c)
            })
            .collect();
        let skinned: usize = sizes.iter().take(3).sum();
        for i in 0..skinned as u32 {
            let c = i % 9;
            for _ in 0..c {
                let j = (rng.next() * 9.0) as usize % 9;
                let w = if rng.next() < 0.1 { 0.0 } else { rng.next() + 0.05 };
                joints[j].skin_coord_index.push(i);
                joints[j].skin_coord_weight.push(w);
            }
        }
        let body = Body { name: "b".into(), joints, skin: vec!["g0".into(), "g1".into(), "g2".into()] };
        (avatar, body)
    }

    fn random_face(avatar: &Avatar, rng: &mut Rng) -> Pose {
        Pose {
            meshes: avatar
                .instances
                .iter()
                .enumerate()
                .map(|(k, i)| {
                    let n = avatar.geometries[i.geometry].positions.len();
                    let positions = (0..n).map(|_| Vec3::new(rng.signed(), rng.signed(), rng.signed())).collect();
                    let normals =
                        (0..n).map(|_| Vec3::new(rng.signed(), rng.signed(), rng.signed() + 2.0).normalize()).collect();
                    PosedMesh { instance: k, geometry: i.geometry, positions, normals }
                })
                .collect(),
        }
    }

    /// Rigid joint matrices; joints in `still` are the identity.
    fn random_joints(n: usize, still: &[usize], rng: &mut Rng) -> Vec<Mat4> {
        (0..n)
            .map(|k| {
                if still.contains(&k) {
                    return Mat4::IDENTITY;
                }
                let axis = Vec3::new(rng.signed(), rng.signed(), rng.signed() + 0.1).normalize();
                let q = Quat::from_axis_angle(axis, rng.signed() * 3.0);
                Mat4::from_rotation_translation(q, Vec3::new(rng.signed(), rng.signed(), rng.signed()))
            })
            .collect()
    }

    /// The straightforward reference: per concatenated skin vertex, sum w M over the body's
    /// joint lists, divide by the summed weight; no joint moved: the face vertex as it is.
    fn reference(avatar: &Avatar, body: &Body, face: &Pose, world: &[Mat4]) -> Pose {
        let mut out = face.clone();
        let mut base = 0usize;
        for name in &body.skin {
            let g = avatar.geometries.iter().position(|g| &g.name == name).unwrap();
            let n = avatar.geometries[g].positions.len();
            let inst = avatar.instances.iter().position(|i| i.geometry == g).unwrap();
            for v in 0..n {
                let mut m = Mat4::ZERO;
                let mut total = 0.0f32;
                let mut moved = false;
                for (j, joint) in body.joints.iter().enumerate() {
                    for (&i, &w) in joint.skin_coord_index.iter().zip(&joint.skin_coord_weight) {
                        if i as usize == base + v && w != 0.0 {
                            m += world[j] * w;
                            total += w;
                            moved |= world[j] != Mat4::IDENTITY;
                        }
                    }
                }
                if total <= 0.0 || !moved {
                    continue;
                }
                let m = m * (1.0 / total);
                let mesh = &mut out.meshes[inst];
                mesh.positions[v] = m.transform_point3(face.meshes[inst].positions[v]);
                mesh.normals[v] = m.transform_vector3(face.meshes[inst].normals[v]).normalize();
            }
            base += n;
        }
        out
    }

    fn close(a: &Pose, b: &Pose) -> f32 {
        let mut worst = 0.0f32;
        for (x, y) in a.meshes.iter().zip(&b.meshes) {
            assert_eq!((x.positions.len(), x.normals.len()), (y.positions.len(), y.normals.len()));
            for (p, q) in x.positions.iter().zip(&y.positions).chain(x.normals.iter().zip(&y.normals)) {
                worst = worst.max((*p - *q).abs().max_element());
            }
        }
        worst
    }

    #[test]
    fn fixed_point_weights_sum_to_one_and_stay_within_a_step() {
        for ws in [vec![1.0f32], vec![0.5, 0.5], vec![0.7, 0.2, 0.1], vec![0.25; 4], vec![0.999_99, 0.000_01]] {
            let q = quantise(&ws).unwrap();
            assert_eq!(q.iter().map(|&x| u32::from(x)).sum::<u32>(), u32::from(WEIGHT_ONE), "{ws:?}");
            for (&x, &w) in q.iter().zip(&ws) {
                assert!((weight(x) - w).abs() <= 4.0 / 65535.0, "{ws:?}: {x}");
            }
        }
        // A negative weight cannot be held in the fixed rows: such a vertex keeps an f32 row.
        assert!(quantise(&[1.2, -0.2]).is_none());
    }

    #[test]
    fn skinning_matches_the_reference_on_random_poses() {
        let mut rng = Rng(19);
        let (avatar, body) = rig(&mut rng);
        let skin = SkinBinding::new(&avatar, &body).unwrap();
        // Rows longer than 4 exist, and the merged rows are what the body lists.
        assert!((0..40).any(|v| skin.influences(0, v).unwrap().0.len() > SLOTS));
        assert!(skin.influences(3, 0).is_none());
        let mut out = Pose::default();
        // All joints moving, some still (partial path), none moving; a face pose that changes.
        for (round, still) in [vec![], vec![0usize, 3, 8], vec![1, 2, 4, 5, 6, 7], (0..9).collect()].iter().enumerate()
        {
            for _ in 0..3 {
                let face = random_face(&avatar, &mut rng);
                let world = random_joints(body.joints.len(), still, &mut rng);
                let affine: Vec<Affine3A> = world.iter().map(|m| Affine3A::from_mat4(*m)).collect();
                let moved: Vec<bool> = world.iter().map(|m| *m != Mat4::IDENTITY).collect();
                skin.apply(&face, &affine, Motion { moved: &moved }, &mut out);
                let want = reference(&avatar, &body, &face, &world);
                let err = close(&out, &want);
                // The fixed-point weights (1/65535 steps, 4 of them) move a vertex by at most
                // 4/65535 of the distance between its joints' images of it (bounded by twice
                // the largest image), plus f32 rounding.
                let reach = face
                    .meshes
                    .iter()
                    .flat_map(|m| &m.positions)
                    .flat_map(|&p| world.iter().map(move |w| w.transform_point3(p).length()))
                    .fold(1.0f32, f32::max);
                let bound = 4.0 / 65535.0 * 2.0 * reach + 2e-5;
                assert!(err < bound, "round {round}: off by {err} (bound {bound})");
                if round == 3 {
                    assert_eq!(out, face, "nothing moved: the face pose as it is");
                }
            }
        }
    }

    #[test]
    fn influences_are_normalised_and_merged() {
        let mut rng = Rng(7);
        let (avatar, body) = rig(&mut rng);
        let skin = SkinBinding::new(&avatar, &body).unwrap();
        for inst in 0..3 {
            for v in 0..avatar.geometries[inst].positions.len() {
                let (js, ws) = skin.influences(inst, v).unwrap();
                assert_eq!(js.len(), ws.len());
                let mut seen = js.to_vec();
                seen.sort_unstable();
                seen.dedup();
                assert_eq!(seen.len(), js.len(), "a joint appears once");
                if !ws.is_empty() {
                    assert!((ws.iter().sum::<f32>() - 1.0).abs() < 1e-5);
                }
            }
        }
        assert!(skin.held_bytes() >= 95 * (8 + 8 + 1));
    }
}
