//! Scene tree -> [`Body`]: the first `Humanoid` (H-Anim 1.1 PROTO instance, or X3D
//! `HAnimHumanoid`) found anywhere in the scene; its joints from `humanoidBody` (1.1) or
//! `skeleton` (19774), Joint instances nested through `children`; the skin Shapes from `skin`
//! (USEs) or, as `fba` writes them, by DEF name from `skinShapeNames`.
//! Field values are read from the instance, the PROTO defaults (§6.1) where it gives none. A
//! Joint's name is its `name` field, else its DEF name without the `hanim_` prefix.

use glam::{Quat, Vec3};

use super::model::{Body, Joint, JointId};
use super::BodyError;
use crate::vrml::{FieldValue, Node, NodeRef, Scene};

/// Bound on the joint nesting depth (far above any skeleton: H-Anim has about 30 levels).
pub const MAX_JOINT_DEPTH: usize = 256;

fn is_humanoid(n: &Node) -> bool {
    matches!(n.type_name.as_str(), "Humanoid" | "HAnimHumanoid")
}

fn is_joint(n: &Node) -> bool {
    matches!(n.type_name.as_str(), "Joint" | "HAnimJoint")
}

/// The first Humanoid node of the scene (pre-order), if any.
pub fn find_humanoid(scene: &Scene) -> Option<NodeRef> {
    let mut seen = std::collections::HashSet::new();
    let mut stack: Vec<NodeRef> = scene.nodes().cloned().collect();
    stack.reverse();
    while let Some(n) = stack.pop() {
        if !seen.insert(std::sync::Arc::as_ptr(&n)) {
            continue;
        }
        if is_humanoid(&n) {
            return Some(n);
        }
        let mut kids: Vec<NodeRef> = n.children().cloned().collect();
        kids.reverse();
        stack.extend(kids);
    }
    None
}

fn vec3(n: &Node, name: &str, default: Vec3) -> Vec3 {
    match n.get(name) {
        Some(FieldValue::SFVec3f(v)) => Vec3::from_array(*v),
        _ => default,
    }
}

fn rotation(n: &Node, name: &str) -> Quat {
    match n.get(name) {
        Some(FieldValue::SFRotation([x, y, z, a])) => {
            let axis = Vec3::new(*x, *y, *z);
            if axis.length_squared() <= f32::EPSILON || !a.is_finite() {
                Quat::IDENTITY
            } else {
                Quat::from_axis_angle(axis.normalize(), *a)
            }
        }
        _ => Quat::IDENTITY,
    }
}

fn string(n: &Node, name: &str) -> Option<String> {
    match n.get(name) {
        Some(FieldValue::SFString(s)) if !s.is_empty() => Some(s.clone()),
        _ => None,
    }
}

fn invalid(n: &Node, rule: String) -> BodyError {
    BodyError::Invalid { offset: n.offset, node: n.def.clone().unwrap_or_else(|| n.type_name.clone()), rule }
}

/// The body of the scene's first Humanoid; `Ok(None)` when the scene has none.
pub fn body_from_scene(scene: &Scene) -> Result<Option<Body>, BodyError> {
    let Some(h) = find_humanoid(scene) else { return Ok(None) };
    let mut body = Body { name: string(&h, "name").unwrap_or_default(), joints: Vec::new(), skin: Vec::new() };
    let roots = h.get("humanoidBody").or_else(|| h.get("skeleton")).map(|v| v.nodes()).unwrap_or(&[]);
    let mut roots = roots.iter().filter(|r| is_joint(r));
    let Some(root) = roots.next() else {
        return Err(invalid(&h, "the Humanoid has no Joint in humanoidBody (or skeleton)".into()));
    };
    if let Some(extra) = roots.next() {
        return Err(invalid(extra, "a second root Joint: the skeleton must have one root".into()));
    }
    add_joint(&mut body, root, None, 0)?;
    for s in h.get("skin").map(|v| v.nodes()).unwrap_or(&[]) {
        match &s.def {
            Some(d) if s.type_name == "Shape" => body.skin.push(d.clone()),
            _ => return Err(invalid(s, "Humanoid.skin must list DEF'd Shapes (USE of the drawn meshes)".into())),
        }
    }
    if body.skin.is_empty() {
        if let Some(FieldValue::MFString(names)) = h.get("skinShapeNames") {
            body.skin = names.clone();
        }
    }
    body.validate().map_err(|rule| invalid(&h, rule))?;
    Ok(Some(body))
}

fn add_joint(body: &mut Body, n: &NodeRef, parent: Option<JointId>, depth: usize) -> Result<(), BodyError> {
    if depth > MAX_JOINT_DEPTH {
        return Err(invalid(n, format!("limit reached: joints nested deeper than {MAX_JOINT_DEPTH}")));
    }
    let name = string(n, "name")
        .or_else(|| n.def.as_ref().map(|d| d.strip_prefix("hanim_").unwrap_or(d).to_string()))
        .ok_or_else(|| invalid(n, "a Joint needs a name (its name field or a DEF name)".into()))?;
    let index: Vec<u32> = match n.get("skinCoordIndex") {
        Some(FieldValue::MFInt32(v)) => v
            .iter()
            .map(|&i| u32::try_from(i).map_err(|_| invalid(n, format!("skinCoordIndex {i} is negative"))))
            .collect::<Result<_, _>>()?,
        _ => Vec::new(),
    };
    let weight = match n.get("skinCoordWeight") {
        Some(FieldValue::MFFloat(v)) => v.clone(),
        _ => Vec::new(),
    };
    let id = body.joints.len();
    body.joints.push(Joint {
        name,
        parent,
        center: vec3(n, "center", Vec3::ZERO),
        translation: vec3(n, "translation", Vec3::ZERO),
        rotation: rotation(n, "rotation"),
        skin_coord_index: index,
        skin_coord_weight: weight,
        segment: None,
    });
    for c in n.get("children").map(|v| v.nodes()).unwrap_or(&[]) {
        if is_joint(c) {
            add_joint(body, c, Some(id), depth + 1)?;
        } else if matches!(c.type_name.as_str(), "Segment" | "HAnimSegment") {
            if let Some(j) = body.joints.get_mut(id).filter(|j| j.segment.is_none()) {
                j.segment = string(c, "name");
            }
        }
    }
    Ok(())
}
