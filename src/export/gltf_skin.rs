//! Skinned glTF 2.0 binary: the avatar's meshes bound to an H-Anim skeleton.
//!
//! - One node per H-Anim joint, named with its H-Anim name, in the joint hierarchy: its
//!   translation is its centre minus its parent's (plus the rest translation), its rotation
//!   the joint's local rotation. Then node world x T(-centre) (the inverse bind matrix) is the
//!   H-Anim joint transform relative to the binding pose (`body::pose`), so glTF skinning
//!   reproduces the engine's.
//! - Every mesh of `Humanoid.skin` gets JOINTS_0 / WEIGHTS_0 (the 4 largest weights of each
//!   vertex, renormalised) and the skin; other meshes are static.
//! - Animation: one rotation channel per joint whose rotation changes, a translation channel
//!   for the root when BAPs 181-183 move it, and the face as keyframe morph targets on the
//!   skinned meshes (the face pose before skinning, as the engine deforms it, see
//!   [`super::gltf`]), driven by a weights channel.

use glam::{Mat4, Quat, Vec3};
use serde_json::{json, Value};

use super::gltf::{
    finite, material_json, reversed_winding, select_keyframes, set, Bin, GltfOptions, MorphMesh, ARRAY_BUFFER, FLOAT,
    TRIANGLES,
};
use super::{check_times, joint_frames, moving_meshes, ExportError};
use crate::animate::SkinBinding;
use crate::body::{Body, SkeletonPose};
use crate::face::{Avatar, Pose, TimedPose};

const UNSIGNED_SHORT: u32 = 5123;

/// The 4 largest influences of a vertex, weights summing to 1 (unused slots joint 0, weight 0).
fn top4(joints: &[u16], weights: &[f32]) -> ([u16; 4], [f32; 4]) {
    let mut pairs: Vec<(u16, f32)> =
        joints.iter().copied().zip(weights.iter().copied()).filter(|(_, w)| *w > 0.0).collect();
    pairs.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    pairs.truncate(4);
    let sum: f32 = pairs.iter().map(|p| p.1).sum();
    let mut j = [0u16; 4];
    let mut w = [0f32; 4];
    if sum <= 0.0 {
        return (j, w);
    }
    let mut acc = 0.0;
    let n = pairs.len();
    for (k, (pj, pw)) in pairs.into_iter().enumerate() {
        if let (Some(sj), Some(sw)) = (j.get_mut(k), w.get_mut(k)) {
            *sj = pj;
            // The last weight takes what rounding left, so the sum is 1 in f32.
            *sw = if k + 1 == n { 1.0 - acc } else { pw / sum };
            acc += *sw;
        }
    }
    (j, w)
}

/// A skinned GLB of `avatar` on `body`: `neutral` is the binding pose (the face at rest),
/// `faces[k]` the face pose of frame k before skinning, `skeletons[k]` its skeleton.
#[allow(clippy::too_many_arguments)]
pub fn skinned_glb_bytes(
    avatar: &Avatar,
    body: &Body,
    skin: &SkinBinding,
    neutral: &Pose,
    faces: &[TimedPose],
    skeletons: &[SkeletonPose],
    opts: &GltfOptions,
) -> Result<Vec<u8>, ExportError> {
    check_times(faces)?;
    let mut bin = Bin::default();
    let mut nodes: Vec<Value> = Vec::new();
    let mut meshes = Vec::new();
    let mut materials = Vec::new();

    // Joint nodes first: node j = joint j.
    let rest_rotation = |j: usize| skeletons.first().and_then(|s| s.rotations.get(j)).copied();
    for (j, joint) in body.joints.iter().enumerate() {
        let parent_centre = joint.parent.and_then(|p| body.joints.get(p)).map_or(Vec3::ZERO, |p| p.center);
        let mut t = joint.center - parent_centre + joint.translation;
        if j == 0 {
            t += skeletons.first().map_or(Vec3::ZERO, |s| s.root_offset);
        }
        let r = rest_rotation(j).unwrap_or(joint.rotation).normalize();
        let children: Vec<usize> = body.children(j).collect();
        let mut node = json!({ "name": joint.name, "translation": finite(t).to_array(), "rotation": r.to_array() });
        if !children.is_empty() {
            set(&mut node, "children", json!(children));
        }
        nodes.push(node);
    }
    let ibm: Vec<f32> = body.joints.iter().flat_map(|j| Mat4::from_translation(-j.center).to_cols_array()).collect();
    let ibm_view = bin.view(&ibm.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>(), None);
    let ibm_acc = bin.accessor(
        json!({ "bufferView": ibm_view, "componentType": FLOAT, "count": body.joints.len(), "type": "MAT4" }),
    );

    // Face keyframes (morph targets), on the face poses.
    let moving = moving_meshes(neutral, faces);
    let diag = crate::render::pose_bounds(neutral).map(|(lo, hi)| (hi - lo).length()).unwrap_or(1.0);
    let tol = opts.tolerance.unwrap_or(diag * 1e-3);
    let keys = if moving.is_empty() || faces.is_empty() {
        Vec::new()
    } else {
        select_keyframes(&joint_frames(neutral, faces, &moving), tol, opts.max_targets.max(1))
    };

    let mut mesh_nodes = Vec::new();
    let mut morphed = Vec::new();
    for (m, pm) in neutral.meshes.iter().enumerate() {
        let Some(geo) = avatar.geometries.get(pm.geometry) else { continue };
        let vcount = pm.positions.len().min(geo.positions.len());
        let indices: Vec<u32> = geo
            .triangles
            .iter()
            .filter(|t| t.iter().all(|&i| (i as usize) < vcount))
            .flat_map(|t| t.iter().copied())
            .collect();
        if indices.is_empty() {
            continue;
        }
        let positions: Vec<Vec3> = pm.positions.iter().take(vcount).map(|p| finite(*p)).collect();
        let normals: Vec<Vec3> = pm.normals.iter().take(vcount).map(|n| n.try_normalize().unwrap_or(Vec3::Z)).collect();
        let mut attributes = json!({
            "POSITION": bin.vec3s(&positions, Some(ARRAY_BUFFER)),
            "NORMAL": bin.vec3s(&normals, Some(ARRAY_BUFFER)),
        });
        let skinned = skin.influences(m, 0).is_some();
        if skinned {
            let mut jb: Vec<u8> = Vec::with_capacity(vcount * 8);
            let mut wb: Vec<u8> = Vec::with_capacity(vcount * 16);
            for v in 0..vcount {
                let (js, ws) = skin.influences(m, v).unwrap_or_default();
                let (j4, w4) = top4(&js, &ws);
                // A vertex no joint drives follows the root with weight 1.
                let (j4, w4) = if w4.iter().sum::<f32>() > 0.0 { (j4, w4) } else { ([0; 4], [1.0, 0.0, 0.0, 0.0]) };
                jb.extend(j4.iter().flat_map(|x| x.to_le_bytes()));
                wb.extend(w4.iter().flat_map(|x| x.to_le_bytes()));
            }
            let jv = bin.view(&jb, Some(ARRAY_BUFFER));
            let ja = bin.accessor(
                json!({ "bufferView": jv, "componentType": UNSIGNED_SHORT, "count": vcount, "type": "VEC4" }),
            );
            let wv = bin.view(&wb, Some(ARRAY_BUFFER));
            let wa = bin.accessor(json!({ "bufferView": wv, "componentType": FLOAT, "count": vcount, "type": "VEC4" }));
            set(&mut attributes, "JOINTS_0", json!(ja));
            set(&mut attributes, "WEIGHTS_0", json!(wa));
        }
        let indices = if avatar.instance_is_mirrored(pm.instance) { reversed_winding(&indices) } else { indices };
        let idx = bin.indices(&indices);
        materials.push(material_json(&geo.material, geo.solid, &geo.name, None));
        let mut primitive =
            json!({ "attributes": attributes, "indices": idx, "material": materials.len() - 1, "mode": TRIANGLES });
        let mut mesh = json!({ "name": geo.name });
        if moving.contains(&m) && !keys.is_empty() {
            let frame =
                |k: usize| faces.get(k).and_then(|f| f.pose.meshes.get(m)).map_or(&[][..], |p| p.positions.as_slice());
            let delta = |cur: &[Vec3], v: usize| {
                let base = *positions.get(v)?;
                Some(finite(cur.get(v).copied().unwrap_or(base)) - base)
            };
            let morph = MorphMesh { keys: &keys, count: positions.len(), eps: diag * 1e-7 };
            morph.add_targets(&mut bin, &mut primitive, &mut mesh, frame, delta);
        }
        set(&mut mesh, "primitives", json!([primitive]));
        meshes.push(mesh);
        let mut node = json!({ "name": geo.name, "mesh": meshes.len() - 1 });
        if skinned {
            set(&mut node, "skin", json!(0));
        }
        if moving.contains(&m) && !keys.is_empty() {
            morphed.push(nodes.len());
        }
        mesh_nodes.push(nodes.len());
        nodes.push(node);
    }

    let mut scene_nodes = vec![0usize];
    scene_nodes.extend(&mesh_nodes);
    let mut root = json!({
        "asset": { "version": "2.0", "generator": concat!("fba ", env!("CARGO_PKG_VERSION")) },
        "scene": 0,
        "scenes": [{ "nodes": scene_nodes }],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "skins": [{ "name": body.name, "inverseBindMatrices": ibm_acc, "joints": (0..body.joints.len()).collect::<Vec<_>>(), "skeleton": 0 }],
    });

    // Animation.
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    if faces.len() > 1 {
        let times: Vec<f32> = faces.iter().map(|f| f.time).collect();
        let input = bin.scalars(&times, true);
        for j in 0..body.joints.len() {
            let rot: Vec<Quat> =
                skeletons.iter().map(|s| s.rotations.get(j).copied().unwrap_or(Quat::IDENTITY).normalize()).collect();
            let first = rot.first().copied().unwrap_or(Quat::IDENTITY);
            if rot.iter().all(|q| q.abs_diff_eq(first, 1e-7)) {
                continue;
            }
            // Keep neighbouring quaternions in one hemisphere so LINEAR (slerp) takes the short way.
            let mut prev = first;
            let flat: Vec<f32> = rot
                .iter()
                .flat_map(|&q| {
                    let q = if q.dot(prev) < 0.0 { -q } else { q };
                    prev = q;
                    q.to_array()
                })
                .collect();
            let view = bin.view(&flat.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>(), None);
            let output =
                bin.accessor(json!({ "bufferView": view, "componentType": FLOAT, "count": rot.len(), "type": "VEC4" }));
            samplers.push(json!({ "input": input, "output": output, "interpolation": "LINEAR" }));
            channels.push(json!({ "sampler": samplers.len() - 1, "target": { "node": j, "path": "rotation" } }));
        }
        let offsets: Vec<Vec3> = skeletons.iter().map(|s| s.root_offset).collect();
        if offsets.iter().any(|o| *o != offsets.first().copied().unwrap_or(Vec3::ZERO)) {
            let base = body.joints.first().map_or(Vec3::ZERO, |r| r.center + r.translation);
            let t: Vec<Vec3> = offsets.iter().map(|o| finite(base + *o)).collect();
            let output = bin.vec3s(&t, None);
            samplers.push(json!({ "input": input, "output": output, "interpolation": "LINEAR" }));
            channels.push(json!({ "sampler": samplers.len() - 1, "target": { "node": 0, "path": "translation" } }));
        }
        if !keys.is_empty() && !morphed.is_empty() {
            let ktimes: Vec<f32> = keys.iter().filter_map(|&k| faces.get(k)).map(|f| f.time).collect();
            let kin = bin.scalars(&ktimes, true);
            let n = keys.len();
            let weights: Vec<f32> = (0..n * n).map(|i| if i % (n + 1) == 0 { 1.0 } else { 0.0 }).collect();
            let output = bin.scalars(&weights, false);
            samplers.push(json!({ "input": kin, "output": output, "interpolation": "LINEAR" }));
            for &node in &morphed {
                channels.push(json!({ "sampler": samplers.len() - 1, "target": { "node": node, "path": "weights" } }));
            }
        }
    }
    if !channels.is_empty() {
        set(
            &mut root,
            "animations",
            json!([{ "name": opts.animation_name, "samplers": samplers, "channels": channels }]),
        );
    }
    super::gltf::glb(root, bin)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn top4_keeps_the_largest_and_sums_to_one() {
        let (j, w) = top4(&[3, 1, 4, 1, 5], &[0.1, 0.2, 0.3, 0.15, 0.25]);
        assert_eq!(j, [4, 5, 1, 1]);
        assert_eq!(w.iter().sum::<f32>(), 1.0);
        assert!(w[0] > w[1] && w[1] > w[2]);
        let (_, w) = top4(&[], &[]);
        assert_eq!(w, [0.0; 4]);
    }
}
