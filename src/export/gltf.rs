//! glTF 2.0 binary (`.glb`) export: the avatar's meshes with PBR materials, and the
//! animation as morph targets driven by an animation channel on `weights`.
//!
//! # Animation encoding (the choice)
//! Morph targets are **keyframe poses**, not per-FAP patterns: FaceDefMesh deformation is
//! piecewise linear in the FAP value and FaceDefTransform rotations are not linear at all, so
//! a per-FAP basis cannot reproduce the engine's poses, while a keyframe pose is exact.
//! Keyframes are picked greedily from the stream's frames (first and last, then whichever
//! frame the current keyframes reproduce worst under linear interpolation) until every
//! frame is within `tolerance` or `max_targets` keyframes are used; all frames are kept when
//! there are at most `max_targets`. Target k is the displacement of keyframe k from the
//! neutral pose, so at most two weights are non-zero at any time and the LINEAR weight
//! channel reproduces the linear blend of the two neighbouring keyframes.
//! Size is kept sane by sparse accessors: a target stores only the vertices that move.
//! Normals are the neutral ones (no NORMAL targets).
//!
//! Positions are baked in world space (the neutral pose), nodes have no transform; the
//! MPEG-4 face frame (+y up, +z toward the viewer, right-handed) is glTF's frame.

use std::collections::HashMap;
use std::path::Path;

use glam::{Vec2, Vec3};
use serde_json::{json, Value};

use super::{check_times, joint_frames, moving_meshes, ExportError};
use crate::face::{Avatar, Pose};

/// glTF component types and buffer targets (glTF 2.0 §5.1, §5.11).
pub(super) const FLOAT: u32 = 5126;
pub(super) const UNSIGNED_INT: u32 = 5125;
pub(super) const ARRAY_BUFFER: u32 = 34962;
pub(super) const ELEMENT_ARRAY_BUFFER: u32 = 34963;
pub(super) const TRIANGLES: u32 = 4;
const GLB_MAGIC: u32 = 0x4654_6C67;
const GLB_JSON: u32 = 0x4E4F_534A;
const GLB_BIN: u32 = 0x004E_4942;
/// Largest GLB we produce (the format's length field is 32-bit).
pub const MAX_GLB_BYTES: usize = u32::MAX as usize;

/// Export settings.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfOptions {
    /// Most keyframes (= morph targets per deformed mesh).
    pub max_targets: usize,
    /// Largest vertex error accepted between a frame and its keyframe interpolation, in
    /// scene units; `None` = 1/1000 of the neutral pose's bounding-box diagonal.
    pub tolerance: Option<f32>,
    /// Name of the animation.
    pub animation_name: String,
}

impl Default for GltfOptions {
    fn default() -> Self {
        GltfOptions { max_targets: 64, tolerance: None, animation_name: "fap".into() }
    }
}

/// An image to embed as a mesh's base colour texture.
#[derive(Clone, Debug, PartialEq)]
pub struct EmbeddedImage {
    /// File bytes.
    pub bytes: Vec<u8>,
    /// "image/png" or "image/jpeg".
    pub mime: &'static str,
}

impl EmbeddedImage {
    /// Read a PNG or JPEG file (type from its first bytes); None for other files.
    pub fn from_file(path: &Path) -> Result<Option<EmbeddedImage>, crate::io::IoError> {
        let bytes = crate::io::read_file(path)?;
        let mime = if bytes.starts_with(&[0x89, b'P', b'N', b'G']) {
            "image/png"
        } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
            "image/jpeg"
        } else {
            return Ok(None);
        };
        Ok(Some(EmbeddedImage { bytes, mime }))
    }
}

pub use crate::face::TimedPose;

/// Set `key` of a JSON object to `value` (every value this module sets keys on is built as an
/// object by `json!({...})`).
pub(super) fn set(v: &mut Value, key: &str, value: Value) {
    if let Some(obj) = v.as_object_mut() {
        obj.insert(key.to_string(), value);
    }
}

/// The GLB container (glTF 2.0 §4.4): the buffer views, accessors and buffer of `bin` added
/// to `root`, then the header, the JSON chunk (space-padded to 4 bytes) and the BIN chunk.
pub(super) fn glb(mut root: Value, mut bin: Bin) -> Result<Vec<u8>, ExportError> {
    bin.align();
    set(&mut root, "bufferViews", json!(bin.views));
    set(&mut root, "accessors", json!(bin.accessors));
    set(&mut root, "buffers", json!([{ "byteLength": bin.data.len() }]));
    let mut json_bytes = serde_json::to_vec(&root).map_err(ExportError::Json)?;
    while json_bytes.len() % 4 != 0 {
        json_bytes.push(b' ');
    }
    let total = 12 + 8 + json_bytes.len() + 8 + bin.data.len();
    if total > MAX_GLB_BYTES {
        return Err(ExportError::TooLarge { bytes: total as u64 });
    }
    let mut out = Vec::with_capacity(total);
    for word in [GLB_MAGIC, 2, total as u32, json_bytes.len() as u32, GLB_JSON] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    out.extend_from_slice(&json_bytes);
    out.extend_from_slice(&(bin.data.len() as u32).to_le_bytes());
    out.extend_from_slice(&GLB_BIN.to_le_bytes());
    out.extend_from_slice(&bin.data);
    Ok(out)
}

/// The binary buffer being filled.
#[derive(Default)]
pub(super) struct Bin {
    pub(super) data: Vec<u8>,
    pub(super) views: Vec<Value>,
    pub(super) accessors: Vec<Value>,
}

impl Bin {
    pub(super) fn align(&mut self) {
        while !self.data.len().is_multiple_of(4) {
            self.data.push(0);
        }
    }

    pub(super) fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        self.align();
        let offset = self.data.len();
        self.data.extend_from_slice(bytes);
        let mut v = json!({ "buffer": 0, "byteOffset": offset, "byteLength": bytes.len() });
        if let Some(t) = target {
            set(&mut v, "target", json!(t));
        }
        self.views.push(v);
        self.views.len() - 1
    }

    pub(super) fn accessor(&mut self, a: Value) -> usize {
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    pub(super) fn vec3s(&mut self, values: &[Vec3], target: Option<u32>) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_array()).flat_map(f32::to_le_bytes).collect();
        let view = self.view(&bytes, target);
        let (lo, hi) = min_max(values.iter().copied());
        self.accessor(json!({
            "bufferView": view, "componentType": FLOAT, "count": values.len(), "type": "VEC3",
            "min": lo.to_array(), "max": hi.to_array()
        }))
    }

    fn vec2s(&mut self, values: &[Vec2]) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_array()).flat_map(f32::to_le_bytes).collect();
        let view = self.view(&bytes, Some(ARRAY_BUFFER));
        self.accessor(json!({ "bufferView": view, "componentType": FLOAT, "count": values.len(), "type": "VEC2" }))
    }

    pub(super) fn scalars(&mut self, values: &[f32], with_bounds: bool) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes, None);
        let mut a = json!({ "bufferView": view, "componentType": FLOAT, "count": values.len(), "type": "SCALAR" });
        if with_bounds {
            let lo = values.iter().copied().fold(f32::INFINITY, f32::min);
            let hi = values.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            set(&mut a, "min", json!([lo]));
            set(&mut a, "max", json!([hi]));
        }
        self.accessor(a)
    }

    pub(super) fn indices(&mut self, values: &[u32]) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes, Some(ELEMENT_ARRAY_BUFFER));
        self.accessor(
            json!({ "bufferView": view, "componentType": UNSIGNED_INT, "count": values.len(), "type": "SCALAR" }),
        )
    }

    /// A morph target as a sparse accessor over `count` zero vectors.
    pub(super) fn sparse_delta(&mut self, count: usize, moved: &[(u32, Vec3)]) -> usize {
        let (mut lo, mut hi) = min_max(moved.iter().map(|m| m.1));
        if moved.len() < count {
            lo = lo.min(Vec3::ZERO);
            hi = hi.max(Vec3::ZERO);
        }
        let mut a = json!({
            "componentType": FLOAT, "count": count, "type": "VEC3", "min": lo.to_array(), "max": hi.to_array()
        });
        if !moved.is_empty() {
            let idx: Vec<u8> = moved.iter().flat_map(|m| m.0.to_le_bytes()).collect();
            let val: Vec<u8> = moved.iter().flat_map(|m| m.1.to_array()).flat_map(f32::to_le_bytes).collect();
            let iv = self.view(&idx, None);
            let vv = self.view(&val, None);
            let sparse = json!({
                "count": moved.len(),
                "indices": { "bufferView": iv, "componentType": UNSIGNED_INT },
                "values": { "bufferView": vv }
            });
            set(&mut a, "sparse", sparse);
        }
        self.accessor(a)
    }
}

pub(super) fn min_max(values: impl Iterator<Item = Vec3>) -> (Vec3, Vec3) {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for v in values {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo.x > hi.x {
        (Vec3::ZERO, Vec3::ZERO)
    } else {
        (lo, hi)
    }
}

/// glTF vertices of one geometry: one per distinct (position index, corner UV) pair.
struct Unwrapped {
    source: Vec<u32>,
    uvs: Option<Vec<Vec2>>,
    indices: Vec<u32>,
}

fn unwrap_vertices(triangles: &[[u32; 3]], corner_uvs: Option<&Vec<[Vec2; 3]>>, vertex_count: usize) -> Unwrapped {
    let valid: Vec<&[u32; 3]> = triangles.iter().filter(|t| t.iter().all(|&i| (i as usize) < vertex_count)).collect();
    match corner_uvs.filter(|u| u.len() == triangles.len()) {
        None => Unwrapped {
            source: (0..vertex_count as u32).collect(),
            uvs: None,
            indices: valid.iter().flat_map(|t| t.iter().copied()).collect(),
        },
        Some(corners) => {
            let mut map: HashMap<(u32, u32, u32), u32> = HashMap::new();
            let mut source = Vec::new();
            let mut uvs = Vec::new();
            let mut indices = Vec::new();
            for (t, c) in triangles.iter().zip(corners) {
                if !t.iter().all(|&i| (i as usize) < vertex_count) {
                    continue;
                }
                for (&vertex, corner) in t.iter().zip(c) {
                    // glTF puts t = 0 at the top of the image, VRML at the bottom.
                    let uv = Vec2::new(corner.x, 1.0 - corner.y);
                    let key = (vertex, uv.x.to_bits(), uv.y.to_bits());
                    let next = source.len() as u32;
                    let id = *map.entry(key).or_insert_with(|| {
                        source.push(vertex);
                        uvs.push(if uv.is_finite() { uv } else { Vec2::ZERO });
                        next
                    });
                    indices.push(id);
                }
            }
            Unwrapped { source, uvs: Some(uvs), indices }
        }
    }
}

/// Keyframe indices (increasing, first and last included) so that linear interpolation
/// between them reproduces every frame within `tol` (or `max` keyframes are used).
pub(crate) fn select_keyframes(frames: &[Vec<Vec3>], tol: f32, max: usize) -> Vec<usize> {
    let n = frames.len();
    if n <= max.max(2) {
        return (0..n).collect();
    }
    // Frame indices below are keys or frames between keys, all in 0..n.
    let error = |a: usize, b: usize, f: usize| -> f32 {
        let (Some(pf), Some(pa), Some(pb)) = (frames.get(f), frames.get(a), frames.get(b)) else { return 0.0 };
        let t = (f - a) as f32 / (b - a) as f32;
        pf.iter()
            .zip(pa.iter().zip(pb))
            .map(|(p, (pa, pb))| (*p - pa.lerp(*pb, t)).length_squared())
            .fold(0.0, f32::max)
            .sqrt()
    };
    let mut keys = vec![0, n - 1];
    // Worst frame of each segment [keys[i], keys[i+1]].
    let worst = |a: usize, b: usize| -> (f32, usize) {
        (a + 1..b).map(|f| (error(a, b, f), f)).fold((0.0, a), |m, x| if x.0 > m.0 { x } else { m })
    };
    let mut seg_worst = vec![worst(0, n - 1)];
    while keys.len() < max.max(2) {
        let Some((s, &(err, f))) = seg_worst
            .iter()
            .enumerate()
            .max_by(|x, y| x.1 .0.partial_cmp(&y.1 .0).unwrap_or(std::cmp::Ordering::Equal))
        else {
            break;
        };
        if err <= tol {
            break;
        }
        keys.insert(s + 1, f);
        // Segment s was [keys[s], keys[s + 1]] before the insertion.
        let (Some(&a), Some(&b)) = (keys.get(s), keys.get(s + 2)) else { break };
        seg_worst.splice(s..s + 1, [worst(a, f), worst(f, b)]);
    }
    keys
}

/// Build the GLB bytes.
pub fn glb_bytes(
    avatar: &Avatar,
    neutral: &Pose,
    frames: &[TimedPose],
    images: &[Option<EmbeddedImage>],
    opts: &GltfOptions,
) -> Result<Vec<u8>, ExportError> {
    check_times(frames)?;
    let mut bin = Bin::default();
    let mut nodes = Vec::new();
    let mut meshes = Vec::new();
    let mut materials = Vec::new();
    let mut textures = Vec::new();
    let mut gl_images = Vec::new();
    let mut material_of_geometry: HashMap<usize, usize> = HashMap::new();

    // Which meshes move, and the keyframes (chosen on all of them jointly).
    let moving = moving_meshes(neutral, frames);
    let diag = crate::render::pose_bounds(neutral).map(|(lo, hi)| (hi - lo).length()).unwrap_or(1.0);
    let tol = opts.tolerance.unwrap_or(diag * 1e-3);
    let keys = if moving.is_empty() || frames.is_empty() {
        Vec::new()
    } else {
        select_keyframes(&joint_frames(neutral, frames, &moving), tol, opts.max_targets.max(1))
    };

    for (m, pm) in neutral.meshes.iter().enumerate() {
        let Some(geo) = avatar.geometries.get(pm.geometry) else { continue };
        let vcount = pm.positions.len().min(geo.positions.len());
        let has_image = images.get(pm.geometry).is_some_and(|i| i.is_some());
        let uw = unwrap_vertices(&geo.triangles, geo.corner_uvs.as_ref().filter(|_| has_image), vcount);
        if uw.indices.is_empty() {
            continue;
        }
        // Neutral position of unwrapped vertex source `s` (< vcount <= pm.positions.len()).
        let neutral_at = |s: u32| pm.positions.get(s as usize).copied().unwrap_or(Vec3::ZERO);
        let positions: Vec<Vec3> = uw.source.iter().map(|&s| finite(neutral_at(s))).collect();
        let normals: Vec<Vec3> = uw
            .source
            .iter()
            .map(|&s| pm.normals.get(s as usize).copied().and_then(Vec3::try_normalize).unwrap_or(Vec3::Z))
            .collect();
        let pos_acc = bin.vec3s(&positions, Some(ARRAY_BUFFER));
        let nrm_acc = bin.vec3s(&normals, Some(ARRAY_BUFFER));
        let mut attributes = json!({ "POSITION": pos_acc, "NORMAL": nrm_acc });
        if let Some(uvs) = &uw.uvs {
            set(&mut attributes, "TEXCOORD_0", json!(bin.vec2s(uvs)));
        }
        // Positions are written in world space under identity nodes, so glTF reads every
        // triangle as counter-clockwise; a mirroring instance transform (negative
        // determinant) turned the world-space winding around, which is undone here.
        let indices =
            if avatar.instance_is_mirrored(pm.instance) { reversed_winding(&uw.indices) } else { uw.indices.clone() };
        let idx_acc = bin.indices(&indices);
        let material = match material_of_geometry.get(&pm.geometry) {
            Some(&i) => i,
            None => {
                let image = images.get(pm.geometry).and_then(|i| i.as_ref());
                let tex = image.map(|img| {
                    let view = bin.view(&img.bytes, None);
                    gl_images.push(json!({ "bufferView": view, "mimeType": img.mime }));
                    textures.push(json!({ "sampler": 0, "source": gl_images.len() - 1 }));
                    textures.len() - 1
                });
                materials.push(material_json(&geo.material, geo.solid, &geo.name, tex));
                material_of_geometry.insert(pm.geometry, materials.len() - 1);
                materials.len() - 1
            }
        };
        let mut primitive =
            json!({ "attributes": attributes, "indices": idx_acc, "material": material, "mode": TRIANGLES });
        let mut mesh = json!({ "name": geo.name });
        if moving.contains(&m) && !keys.is_empty() {
            let frame =
                |k: usize| frames.get(k).and_then(|f| f.pose.meshes.get(m)).map_or(&[][..], |p| p.positions.as_slice());
            let delta = |cur: &[Vec3], gv: usize| {
                let s = *uw.source.get(gv)?;
                let base = neutral_at(s);
                Some(finite(cur.get(s as usize).copied().unwrap_or(base)) - finite(base))
            };
            let morph = MorphMesh { keys: &keys, count: positions.len(), eps: diag * 1e-7 };
            morph.add_targets(&mut bin, &mut primitive, &mut mesh, frame, delta);
        }
        set(&mut mesh, "primitives", json!([primitive]));
        meshes.push(mesh);
        nodes.push(json!({ "name": geo.name, "mesh": meshes.len() - 1 }));
    }

    let mut root = json!({
        "asset": { "version": "2.0", "generator": concat!("fba ", env!("CARGO_PKG_VERSION")) },
        "scene": 0,
        "scenes": [{ "nodes": (0..nodes.len()).collect::<Vec<_>>() }],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
    });
    if !textures.is_empty() {
        set(&mut root, "textures", json!(textures));
        set(&mut root, "images", json!(gl_images));
        // REPEAT (10497) in both directions, as VRML's repeatS/repeatT default.
        let sampler = json!([{ "magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497 }]);
        set(&mut root, "samplers", sampler);
    }
    let animated_nodes: Vec<usize> = root
        .get("meshes")
        .and_then(Value::as_array)
        .map(|ms| ms.iter().enumerate().filter(|(_, m)| m.get("weights").is_some()).map(|(i, _)| i).collect())
        .unwrap_or_default();
    if !animated_nodes.is_empty() && !keys.is_empty() {
        // Keys are frame indices (select_keyframes picks them in 0..frames.len()).
        let times: Vec<f32> = keys.iter().filter_map(|&k| frames.get(k)).map(|f| f.time).collect();
        let input = bin.scalars(&times, true);
        // Row k of the keys x keys identity: target k is fully on at key k. Flat index
        // k * n + k = k * (n + 1).
        let n = keys.len();
        let weights: Vec<f32> = (0..n * n).map(|i| if i % (n + 1) == 0 { 1.0 } else { 0.0 }).collect();
        let output = bin.scalars(&weights, false);
        let channels: Vec<Value> = animated_nodes
            .iter()
            .map(|&n| json!({ "sampler": 0, "target": { "node": n, "path": "weights" } }))
            .collect();
        let animations = json!([{
            "name": opts.animation_name,
            "samplers": [{ "input": input, "output": output, "interpolation": "LINEAR" }],
            "channels": channels
        }]);
        set(&mut root, "animations", animations);
    }
    glb(root, bin)
}

/// Write a GLB atomically.
pub fn write_glb(
    path: &Path,
    avatar: &Avatar,
    neutral: &Pose,
    frames: &[TimedPose],
    images: &[Option<EmbeddedImage>],
    opts: &GltfOptions,
) -> Result<(), ExportError> {
    let bytes = glb_bytes(avatar, neutral, frames, images, opts)?;
    crate::io::write_atomic(path, &bytes)?;
    Ok(())
}

/// The morph targets of one mesh: one per key frame, over `count` output vertices; a vertex
/// whose displacement is under `eps` on every axis is left out of its (sparse) target.
pub(super) struct MorphMesh<'k> {
    /// Frame indices of the key frames.
    pub keys: &'k [usize],
    /// Output vertices of the mesh.
    pub count: usize,
    /// Smallest displacement kept (model units).
    pub eps: f32,
}

impl MorphMesh<'_> {
    /// Add the targets to `primitive` and their zero `weights` and `targetNames` to `mesh`:
    /// `frame(k)` gives the posed positions of key frame `k`, `delta(positions, v)` the
    /// displacement of output vertex `v` in them.
    pub(super) fn add_targets<'a>(
        &self,
        bin: &mut Bin,
        primitive: &mut Value,
        mesh: &mut Value,
        frame: impl Fn(usize) -> &'a [Vec3],
        delta: impl Fn(&[Vec3], usize) -> Option<Vec3>,
    ) {
        let targets: Vec<Value> = self
            .keys
            .iter()
            .map(|&k| {
                let cur = frame(k);
                let moved: Vec<(u32, Vec3)> = (0..self.count)
                    .filter_map(|v| delta(cur, v).filter(|d| d.abs().max_element() > self.eps).map(|d| (v as u32, d)))
                    .collect();
                json!({ "POSITION": bin.sparse_delta(self.count, &moved) })
            })
            .collect();
        set(primitive, "targets", json!(targets));
        set(mesh, "weights", json!(vec![0.0; self.keys.len()]));
        let names: Vec<String> = self.keys.iter().map(|&k| format!("frame{k}")).collect();
        set(mesh, "extras", json!({ "targetNames": names }));
    }
}

/// Triangle list indices with every triangle's winding reversed (corners 1 and 2 swapped).
pub(super) fn reversed_winding(indices: &[u32]) -> Vec<u32> {
    indices.chunks_exact(3).flat_map(|t| if let [a, b, c] = t { [*a, *c, *b] } else { [0; 3] }).collect()
}

pub(super) fn finite(v: Vec3) -> Vec3 {
    if v.is_finite() {
        v
    } else {
        Vec3::ZERO
    }
}

/// VRML Material to glTF metallic-roughness: base colour = diffuse (alpha = 1 -
/// transparency), not metallic, roughness from shininess (`1 - shininess`, so VRML's
/// default 0.2 is a matte 0.8), emissive as is.
pub(super) fn material_json(m: &crate::face::Material, solid: bool, name: &str, texture: Option<usize>) -> Value {
    let unit = |v: f32| if v.is_finite() { v.clamp(0.0, 1.0) } else { 0.0 };
    let d = m.diffuse;
    let alpha = 1.0 - unit(m.transparency);
    let mut pbr = json!({
        "baseColorFactor": [unit(d.x), unit(d.y), unit(d.z), alpha],
        "metallicFactor": 0.0,
        "roughnessFactor": (1.0 - unit(m.shininess)).max(0.05),
    });
    if let Some(t) = texture {
        // VRML97: an RGB texture replaces the diffuse colour.
        set(&mut pbr, "baseColorFactor", json!([1.0, 1.0, 1.0, alpha]));
        set(&mut pbr, "baseColorTexture", json!({ "index": t }));
    }
    let e = m.emissive;
    let mut mat = json!({
        "name": name,
        "pbrMetallicRoughness": pbr,
        "emissiveFactor": [unit(e.x), unit(e.y), unit(e.z)],
        "doubleSided": !solid,
    });
    if alpha < 1.0 {
        set(&mut mat, "alphaMode", json!("BLEND"));
    }
    mat
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keyframes_are_exact_for_piecewise_linear_motion() {
        // One vertex moving linearly 0..10 then back: keys at 0, 10, 20 suffice.
        let frames: Vec<Vec<Vec3>> = (0..21).map(|i| vec![Vec3::X * (10 - (i - 10i32).abs()) as f32]).collect();
        assert_eq!(select_keyframes(&frames, 1e-4, 8), vec![0, 10, 20]);
        // A cap is respected.
        let wiggle: Vec<Vec<Vec3>> = (0..100).map(|i| vec![Vec3::Y * ((i as f32) * 0.7).sin()]).collect();
        let k = select_keyframes(&wiggle, 1e-6, 10);
        assert_eq!(k.len(), 10);
        assert!(k.windows(2).all(|w| w[0] < w[1]));
        // Few frames: all kept.
        assert_eq!(select_keyframes(&wiggle[..5], 1.0, 10), vec![0, 1, 2, 3, 4]);
    }

    #[test]
    fn unwrapping_splits_only_where_uvs_differ() {
        let tris = [[0u32, 1, 2], [0, 2, 3]];
        let uv = |x: f32, y: f32| Vec2::new(x, y);
        let corners = vec![[uv(0.0, 0.0), uv(1.0, 0.0), uv(1.0, 1.0)], [uv(0.0, 0.0), uv(1.0, 1.0), uv(0.5, 1.0)]];
        let u = unwrap_vertices(&tris, Some(&corners), 4);
        assert_eq!(u.source, vec![0, 1, 2, 3]);
        let corners2 = vec![[uv(0.0, 0.0), uv(1.0, 0.0), uv(1.0, 1.0)], [uv(0.9, 0.0), uv(1.0, 1.0), uv(0.5, 1.0)]];
        let u2 = unwrap_vertices(&tris, Some(&corners2), 4);
        assert_eq!(u2.source, vec![0, 1, 2, 0, 3]);
        assert_eq!(u2.indices, vec![0, 1, 2, 3, 2, 4]);
        // Out-of-range indices are dropped.
        let u3 = unwrap_vertices(&[[0, 1, 9]], None, 3);
        assert!(u3.indices.is_empty());
    }
}
