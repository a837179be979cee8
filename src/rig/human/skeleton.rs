//! The sample human's H-Anim skeleton: joint centres from MakeHuman's default rig
//! (`rigs/rig.default.json`: a bone's head is the mean of a joint cube's vertices, one vertex
//! or the mean of listed vertices of `base.obj`), the joints and their parents from the map of
//! [`super::hanim`], and the skin weights of `rigs/weights.default.json` summed per H-Anim
//! joint onto every skin vertex that comes from `base.obj`. The generated eyeballs hang on
//! their eyeball joint with weight 1.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use glam::Vec3;
use serde::Deserialize;

use super::assemble::{Assembly, SCALE};
use super::hanim::expanded;
use super::obj::BaseMesh;
use super::HumanError;
use crate::body::{Body, Joint};

/// Weights below this (after summing per joint) are dropped and the rest renormalised.
pub const MIN_WEIGHT: f32 = 1e-3;

#[derive(Deserialize)]
struct End {
    strategy: String,
    #[serde(default)]
    cube_name: Option<String>,
    #[serde(default)]
    vertex_index: Option<usize>,
    #[serde(default)]
    vertex_indices: Option<Vec<usize>>,
}

#[derive(Deserialize)]
struct Bone {
    head: End,
    #[serde(default)]
    parent: String,
}

#[derive(Deserialize)]
struct Weights {
    weights: BTreeMap<String, Vec<(usize, f32)>>,
}

fn asset(path: &Path, message: String) -> HumanError {
    HumanError::Asset { path: path.to_path_buf(), line: 0, message }
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, HumanError> {
    let bytes = crate::io::read_file(path)?;
    serde_json::from_slice(&bytes).map_err(|e| HumanError::Asset {
        path: path.to_path_buf(),
        line: e.line(),
        message: e.to_string(),
    })
}

/// A bone end in metres.
fn end_position(mesh: &BaseMesh, end: &End) -> Option<Vec3> {
    let p = match end.strategy.as_str() {
        "CUBE" => mesh.group_centre(end.cube_name.as_deref()?)?,
        "VERTEX" => *mesh.positions.get(end.vertex_index?)?,
        "MEAN" => {
            let ids = end.vertex_indices.as_ref()?;
            let pts: Vec<Vec3> = ids.iter().filter_map(|&v| mesh.positions.get(v).copied()).collect();
            if pts.len() != ids.len() || pts.is_empty() {
                return None;
            }
            pts.iter().copied().sum::<Vec3>() / pts.len() as f32
        }
        _ => return None,
    };
    Some(p * SCALE)
}

/// Build the body. `asm` gives the skin geometries (in avatar order) and which base vertex each
/// local vertex comes from.
pub fn build_body(dir: &Path, mesh: &BaseMesh, asm: &Assembly) -> Result<Body, HumanError> {
    let rig_path = dir.join("rigs/rig.default.json");
    let bones: BTreeMap<String, Bone> = read_json(&rig_path)?;
    let map = expanded();
    let index: HashMap<&str, usize> = map.iter().enumerate().map(|(k, m)| (m.joint.as_str(), k)).collect();

    // Centres: bone heads first, then the in-between joints.
    let mut centres: Vec<Option<Vec3>> = vec![None; map.len()];
    for (k, m) in map.iter().enumerate() {
        if let Ok(b) = &m.centre {
            let bone = bones.get(b).ok_or_else(|| asset(&rig_path, format!("no bone {b:?} (joint {})", m.joint)))?;
            let p = end_position(mesh, &bone.head)
                .ok_or_else(|| asset(&rig_path, format!("bone {b:?}: head cannot be placed on base.obj")))?;
            if let Some(c) = centres.get_mut(k) {
                *c = Some(micro(p));
            }
        }
    }
    for (k, m) in map.iter().enumerate() {
        if let Err((a, b, t)) = &m.centre {
            let at = |n: &str| index.get(n).and_then(|&i| centres.get(i).copied().flatten());
            let (Some(pa), Some(pb)) = (at(a), at(b)) else {
                return Err(HumanError::Build(format!("joint {}: {a} or {b} has no bone centre", m.joint)));
            };
            if let Some(c) = centres.get_mut(k) {
                *c = Some(micro(pa + (pb - pa) * *t));
            }
        }
    }

    // Bone -> joint: listed bones, else the nearest listed ancestor's joint.
    let mut listed: HashMap<&str, usize> = HashMap::new();
    for (k, m) in map.iter().enumerate() {
        for b in &m.bones {
            listed.insert(b.as_str(), k);
        }
    }
    let joint_of = |bone: &str| -> Option<usize> {
        let mut cur = bone;
        for _ in 0..=bones.len() {
            if let Some(&k) = listed.get(cur) {
                return Some(k);
            }
            cur = bones.get(cur).map(|b| b.parent.as_str()).filter(|p| !p.is_empty())?;
        }
        None
    };

    let weights_path = dir.join("rigs/weights.default.json");
    let w: Weights = read_json(&weights_path)?;
    // Per base vertex: (joint, weight) summed per joint.
    let mut per_vertex: Vec<BTreeMap<usize, f32>> = vec![BTreeMap::new(); mesh.positions.len()];
    for (bone, list) in &w.weights {
        let j = joint_of(bone).ok_or_else(|| asset(&weights_path, format!("bone {bone:?} maps to no joint")))?;
        for &(v, x) in list {
            let slot = per_vertex.get_mut(v).ok_or_else(|| asset(&weights_path, format!("vertex {v} out of range")))?;
            *slot.entry(j).or_insert(0.0) += x;
        }
    }

    let mut joints: Vec<Joint> = map
        .iter()
        .zip(&centres)
        .map(|(m, c)| {
            let mut jt = Joint::new(
                m.joint.clone(),
                m.parent.as_ref().and_then(|p| index.get(p.as_str()).copied()),
                c.unwrap_or(Vec3::ZERO),
            );
            jt.segment = Some(m.segment.clone());
            jt
        })
        .collect();
    let eye_joint = |side: &str| index.get(format!("{side}_eyeball_joint").as_str()).copied();
    let eyes = [eye_joint("l"), eye_joint("r")];
    let mut offset = 0u32;
    let mut skin = Vec::new();
    for (g, (geom, sources)) in asm.geometries.iter().zip(&asm.sources).enumerate() {
        skin.push(geom.name.clone());
        let eye = asm.eyes.iter().zip(eyes).find(|(e, _)| e.geometries.contains(&g)).and_then(|(_, j)| j);
        for (k, src) in sources.iter().enumerate() {
            let v = offset + k as u32;
            let influences: Vec<(usize, f32)> = match (src, eye) {
                (_, Some(j)) => vec![(j, 1.0)],
                (Some(b), None) => normalised(per_vertex.get(*b as usize)),
                (None, None) => Vec::new(),
            };
            for (j, x) in influences {
                if let Some(jt) = joints.get_mut(j) {
                    jt.skin_coord_index.push(v);
                    jt.skin_coord_weight.push(x);
                }
            }
        }
        offset += geom.positions.len() as u32;
    }
    let body = preorder(Body { name: "MakeHuman hm08".into(), joints, skin });
    body.validate().map_err(HumanError::Build)?;
    Ok(body)
}

/// Drop weights under [`MIN_WEIGHT`], renormalise, round to 1e-4.
fn normalised(w: Option<&BTreeMap<usize, f32>>) -> Vec<(usize, f32)> {
    let Some(w) = w else { return Vec::new() };
    let kept: Vec<(usize, f32)> = w.iter().filter(|(_, x)| **x >= MIN_WEIGHT).map(|(j, x)| (*j, *x)).collect();
    let sum: f32 = kept.iter().map(|(_, x)| x).sum();
    if sum <= 0.0 {
        return Vec::new();
    }
    kept.into_iter().map(|(j, x)| (j, (x / sum * 1e4).round() / 1e4)).filter(|(_, x)| *x > 0.0).collect()
}

fn micro(v: Vec3) -> Vec3 {
    (v * 1e6).round() / 1e6
}

/// The joints in depth-first pre-order (children in table order): the order the VRML
/// loader reads them back in.
fn preorder(body: Body) -> Body {
    let mut order = Vec::with_capacity(body.joints.len());
    let mut stack = vec![0usize];
    while let Some(j) = stack.pop() {
        order.push(j);
        let kids: Vec<usize> = body.children(j).collect();
        stack.extend(kids.into_iter().rev());
    }
    let mut new_id = vec![usize::MAX; body.joints.len()];
    for (n, &old) in order.iter().enumerate() {
        if let Some(slot) = new_id.get_mut(old) {
            *slot = n;
        }
    }
    let joints = order
        .iter()
        .filter_map(|&old| body.joints.get(old).cloned())
        .map(|mut j| {
            j.parent = j.parent.and_then(|p| new_id.get(p).copied());
            j
        })
        .collect();
    Body { joints, ..body }
}
