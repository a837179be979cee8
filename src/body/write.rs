//! [`Body`] -> VRML97: the H-Anim 1.1 PROTO declarations (Humanoid, Joint, Segment, Site;
//! `bap-semantics.md` §6.1, with the 19774 skinning fields `Joint.skinCoordIndex` /
//! `skinCoordWeight` and `Humanoid.skin` added to the interfaces) and one Humanoid instance:
//! Joints DEF'd `hanim_<name>` nested under `humanoidBody`, each with its Segment, every Joint
//! listed again (USE) in `joints`, the skin Shapes named in `skinShapeNames`.

use std::sync::Arc;

use super::model::{Body, JointId};
use super::BodyError;
use crate::vrml::{FieldValue, Node, NodeRef, Scene, Statement};

/// The four PROTO declarations (VRML97 text).
pub const HANIM_PROTOS: &str = r#"#VRML V2.0 utf8
PROTO Joint [
  exposedField SFVec3f center 0 0 0
  exposedField MFNode children []
  exposedField MFFloat llimit []
  exposedField SFRotation limitOrientation 0 0 1 0
  exposedField SFString name ""
  exposedField SFRotation rotation 0 0 1 0
  exposedField SFVec3f scale 1 1 1
  exposedField SFRotation scaleOrientation 0 0 1 0
  exposedField MFFloat stiffness [0 0 0]
  exposedField SFVec3f translation 0 0 0
  exposedField MFFloat ulimit []
  exposedField MFInt32 skinCoordIndex []
  exposedField MFFloat skinCoordWeight []
] {
  Transform {
    children IS children
    translation IS translation
    rotation IS rotation
    scale IS scale
    scaleOrientation IS scaleOrientation
    center IS center
  }
}
PROTO Segment [
  field SFVec3f bboxCenter 0 0 0
  field SFVec3f bboxSize -1 -1 -1
  exposedField SFVec3f centerOfMass 0 0 0
  exposedField MFNode children []
  exposedField SFNode coord NULL
  exposedField MFNode displacers []
  exposedField SFFloat mass 0
  exposedField MFFloat momentsOfInertia [0 0 0 0 0 0 0 0 0]
  exposedField SFString name ""
  eventIn MFNode addChildren
  eventIn MFNode removeChildren
] {
  Group {
    addChildren IS addChildren
    bboxCenter IS bboxCenter
    bboxSize IS bboxSize
    children IS children
    removeChildren IS removeChildren
  }
}
PROTO Site [
  exposedField SFVec3f center 0 0 0
  exposedField MFNode children []
  exposedField SFString name ""
  exposedField SFRotation rotation 0 0 1 0
  exposedField SFVec3f scale 1 1 1
  exposedField SFRotation scaleOrientation 0 0 1 0
  exposedField SFVec3f translation 0 0 0
] {
  Transform {
    center IS center
    children IS children
    rotation IS rotation
    scale IS scale
    scaleOrientation IS scaleOrientation
    translation IS translation
  }
}
PROTO Humanoid [
  field SFVec3f bboxCenter 0 0 0
  field SFVec3f bboxSize -1 -1 -1
  exposedField SFVec3f center 0 0 0
  exposedField MFNode humanoidBody []
  exposedField MFString info []
  exposedField MFNode joints []
  exposedField SFString name ""
  exposedField SFRotation rotation 0 0 1 0
  exposedField SFVec3f scale 1 1 1
  exposedField SFRotation scaleOrientation 0 0 1 0
  exposedField MFNode segments []
  exposedField MFNode sites []
  exposedField SFVec3f translation 0 0 0
  exposedField SFString version "1.1"
  exposedField MFNode viewpoints []
  exposedField MFNode skin []
  exposedField MFString skinShapeNames []
] {
  Transform {
    bboxCenter IS bboxCenter
    bboxSize IS bboxSize
    center IS center
    rotation IS rotation
    scale IS scale
    scaleOrientation IS scaleOrientation
    translation IS translation
    children [
      Group { children IS viewpoints }
      Group { children IS humanoidBody }
    ]
  }
}
"#;

/// The PROTO declaration statements of [`HANIM_PROTOS`].
pub fn proto_statements() -> Result<Vec<Statement>, BodyError> {
    let scene = crate::vrml::parse(HANIM_PROTOS.as_bytes(), "H-Anim 1.1 PROTOs").map_err(|e| BodyError::Invalid {
        offset: None,
        node: "PROTO".into(),
        rule: e.to_string(),
    })?;
    Ok(scene.statements)
}

fn rotation(q: glam::Quat) -> [f32; 4] {
    let (axis, angle) = q.to_axis_angle();
    if angle == 0.0 || !axis.is_finite() {
        [0.0, 0.0, 1.0, 0.0]
    } else {
        [axis.x, axis.y, axis.z, angle]
    }
}

struct Built {
    joints: Vec<NodeRef>,
    segments: Vec<NodeRef>,
}

/// Joint `j` and its subtree; pushes every built Joint and Segment into `out`. `segment_children[j]`
/// goes into joint j's Segment.
fn joint_node(
    body: &Body,
    j: JointId,
    out: &mut Built,
    segment_children: &[Vec<NodeRef>],
    depth: usize,
) -> Option<NodeRef> {
    let joint = body.joints.get(j)?;
    if depth > super::load::MAX_JOINT_DEPTH {
        return None;
    }
    let mut n = Node::new("Joint").def(format!("hanim_{}", joint.name));
    n.set("name", FieldValue::SFString(joint.name.clone()));
    n.set("center", FieldValue::SFVec3f(joint.center.to_array()));
    if joint.translation != glam::Vec3::ZERO {
        n.set("translation", FieldValue::SFVec3f(joint.translation.to_array()));
    }
    if joint.rotation != glam::Quat::IDENTITY {
        n.set("rotation", FieldValue::SFRotation(rotation(joint.rotation)));
    }
    if !joint.skin_coord_index.is_empty() {
        let idx = joint.skin_coord_index.iter().map(|&i| i32::try_from(i).unwrap_or(i32::MAX)).collect();
        n.set("skinCoordIndex", FieldValue::MFInt32(idx));
        n.set("skinCoordWeight", FieldValue::MFFloat(joint.skin_coord_weight.clone()));
    }
    let mut children = Vec::new();
    if let Some(s) = &joint.segment {
        let mut seg = Node::new("Segment").def(format!("hanim_{s}")).with("name", FieldValue::SFString(s.clone()));
        if let Some(kids) = segment_children.get(j).filter(|k| !k.is_empty()) {
            seg.set("children", FieldValue::MFNode(kids.clone()));
        }
        let seg = seg.into_ref();
        out.segments.push(seg.clone());
        children.push(seg);
    }
    // Pushed before the children so `joints` lists them in pre-order.
    let slot = out.joints.len();
    out.joints.push(Arc::new(Node::new("Joint")));
    for c in body.children(j) {
        if let Some(node) = joint_node(body, c, out, segment_children, depth + 1) {
            children.push(node);
        }
    }
    n.set("children", FieldValue::MFNode(children));
    let r = n.into_ref();
    if let Some(s) = out.joints.get_mut(slot) {
        *s = r.clone();
    }
    Some(r)
}

/// The Humanoid instance for `body`; its skin USEs the Shapes of `scene` named in
/// `body.skin` (they must be DEF'd there, before the Humanoid is written).
///
/// The skin is written as `skinShapeNames` (the Shapes' DEF names), not as `skin [ USE ... ]`:
/// the Shapes live in the MPEG-4 Face node, which VRML97 / X3D browsers skip, so a USE of
/// them would break the file for those browsers (Castle stops reading at it).
pub fn humanoid_node(body: &Body, scene: &Scene) -> Result<NodeRef, BodyError> {
    if let Some(name) = body.skin.iter().find(|n| scene.find_def(n).is_none()) {
        return Err(BodyError::Invalid {
            offset: None,
            node: "Humanoid".into(),
            rule: format!("skin Shape {name:?} is not in the scene"),
        });
    }
    Ok(humanoid_node_with(body, &[], Vec::new()))
}

/// The Humanoid instance with `segment_children[j]` in joint j's Segment and `skin` as its
/// skin field.
pub fn humanoid_node_with(body: &Body, segment_children: &[Vec<NodeRef>], skin: Vec<NodeRef>) -> NodeRef {
    let mut built = Built { joints: Vec::new(), segments: Vec::new() };
    let root = if body.joints.is_empty() { None } else { joint_node(body, 0, &mut built, segment_children, 0) };
    let mut h = Node::new("Humanoid").def("hanim_Humanoid");
    h.set("name", FieldValue::SFString(body.name.clone()));
    h.set("version", FieldValue::SFString("1.1".into()));
    h.set("humanoidBody", FieldValue::MFNode(root.into_iter().collect()));
    h.set("joints", FieldValue::MFNode(built.joints));
    if !built.segments.is_empty() {
        h.set("segments", FieldValue::MFNode(built.segments));
    }
    if !skin.is_empty() {
        h.set("skin", FieldValue::MFNode(skin));
    }
    if !body.skin.is_empty() {
        h.set("skinShapeNames", FieldValue::MFString(body.skin.clone()));
    }
    h.into_ref()
}

/// `scene` with the PROTO declarations first and the Humanoid last.
pub fn with_humanoid(mut scene: Scene, body: &Body) -> Result<Scene, BodyError> {
    let h = humanoid_node(body, &scene)?;
    let mut statements = proto_statements()?;
    statements.append(&mut scene.statements);
    statements.push(Statement::Node(h));
    scene.statements = statements;
    Ok(scene)
}
