//! VRML97 export of a body animation that view3dscene plays: the H-Anim 1.1 Humanoid (the
//! PROTOs of [`crate::body::write`]) with the skin cut into rigid Segments (each triangle goes
//! to the joint with the largest summed weight of its corners; at the binding pose every Joint
//! is the identity, so the world coordinates are right under it), one `OrientationInterpolator`
//! per animated Joint routed to its `set_rotation`, a `PositionInterpolator` on the root when
//! BAPs 181-183 move it, and one looping `TimeSensor`. Face deformation is not carried (the
//! segments are rigid): use the glTF export for face + body.

use std::path::Path;

use glam::{Quat, Vec3};

use super::vrml_anim::material_node;
use super::{check_times, ExportError};
use crate::animate::SkinBinding;
use crate::body::{Body, SkeletonPose};
use crate::face::{Avatar, Pose, TimedPose};
use crate::vrml::{FieldValue, Node, NodeRef, Route, Scene, Statement};

/// Export settings.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyVrmlOptions {
    /// Repeat forever.
    pub looping: bool,
    /// WorldInfo title.
    pub title: String,
}

/// DEF name of the TimeSensor.
pub const BODY_CLOCK_DEF: &str = "FBA_BodyClock";

/// The dominant joint of each triangle of each instance: Shapes per joint.
fn segment_shapes(avatar: &Avatar, body: &Body, skin: &SkinBinding, neutral: &Pose) -> Vec<Vec<NodeRef>> {
    let mut out: Vec<Vec<NodeRef>> = vec![Vec::new(); body.joints.len()];
    for (m, pm) in neutral.meshes.iter().enumerate() {
        let Some(geo) = avatar.geometries.get(pm.geometry) else { continue };
        if skin.influences(m, 0).is_none() {
            continue;
        }
        let mut tris_of: Vec<Vec<[u32; 3]>> = vec![Vec::new(); body.joints.len()];
        let tris = avatar.world_triangles(m).map(|c| c.into_owned()).unwrap_or_default();
        for t in tris {
            let mut score: Vec<(u16, f32)> = Vec::new();
            for &v in &t {
                let (js, ws) = skin.influences(m, v as usize).unwrap_or_default();
                for (&j, &w) in js.iter().zip(&ws) {
                    match score.iter_mut().find(|(k, _)| *k == j) {
                        Some(s) => s.1 += w,
                        None => score.push((j, w)),
                    }
                }
            }
            let best =
                score.iter().max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0))).map_or(0, |s| usize::from(s.0));
            if let Some(list) = tris_of.get_mut(best) {
                list.push(t);
            }
        }
        for (j, tris) in tris_of.into_iter().enumerate() {
            if tris.is_empty() {
                continue;
            }
            // Renumber the used vertices.
            let mut map = std::collections::BTreeMap::new();
            for &v in tris.iter().flatten() {
                map.insert(v, 0u32);
            }
            for (k, slot) in map.values_mut().enumerate() {
                *slot = k as u32;
            }
            let points: Vec<[f32; 3]> = map
                .keys()
                .map(|&v| {
                    pm.positions.get(v as usize).copied().filter(|p| p.is_finite()).unwrap_or(Vec3::ZERO).to_array()
                })
                .collect();
            let index: Vec<i32> = tris
                .iter()
                .flat_map(|t| t.iter().map(|v| map.get(v).copied().unwrap_or(0) as i32).chain([-1]))
                .collect();
            let ifs = Node::new("IndexedFaceSet")
                .with(
                    "coord",
                    FieldValue::SFNode(Some(
                        Node::new("Coordinate").with("point", FieldValue::MFVec3f(points)).into_ref(),
                    )),
                )
                .with("coordIndex", FieldValue::MFInt32(index))
                .with("creaseAngle", FieldValue::SFFloat(geo.crease_angle))
                .with("solid", FieldValue::SFBool(geo.solid));
            let app = Node::new("Appearance")
                .with("material", FieldValue::SFNode(Some(material_node(&geo.material).into_ref())));
            let shape = Node::new("Shape")
                .with("appearance", FieldValue::SFNode(Some(app.into_ref())))
                .with("geometry", FieldValue::SFNode(Some(ifs.into_ref())));
            if let Some(list) = out.get_mut(j) {
                list.push(shape.into_ref());
            }
        }
    }
    out
}

fn sf_rotation(q: Quat) -> [f32; 4] {
    let (axis, angle) = q.normalize().to_axis_angle();
    if angle == 0.0 || !axis.is_finite() {
        [0.0, 0.0, 1.0, 0.0]
    } else {
        [axis.x, axis.y, axis.z, angle]
    }
}

/// One animated field of a joint: an interpolator `name` of type `kind` driven by the body
/// clock and routed to the joint's `set_field`.
struct Target<'a> {
    name: String,
    joint: &'a str,
    kind: &'static str,
}

impl Target<'_> {
    fn animate(
        &self,
        keys: &[f32],
        values: FieldValue,
        set_field: &str,
        statements: &mut Vec<Statement>,
        routes: &mut Vec<Route>,
    ) {
        let name = &self.name;
        let node = Node::new(self.kind)
            .def(name.clone())
            .with("key", FieldValue::MFFloat(keys.to_vec()))
            .with("keyValue", values);
        statements.push(Statement::Node(node.into_ref()));
        routes.push(Route::new(BODY_CLOCK_DEF, "fraction_changed", name, "set_fraction"));
        routes.push(Route::new(name, "value_changed", &format!("hanim_{}", self.joint), set_field));
    }
}

/// The scene.
pub fn body_scene(
    avatar: &Avatar,
    body: &Body,
    skin: &SkinBinding,
    neutral: &Pose,
    frames: &[TimedPose],
    skeletons: &[SkeletonPose],
    opts: &BodyVrmlOptions,
) -> Result<Scene, ExportError> {
    check_times(frames)?;
    let segments = segment_shapes(avatar, body, skin, neutral);
    let humanoid = crate::body::write::humanoid_node_with(body, &segments, Vec::new());
    let mut statements = crate::body::write::proto_statements()?;
    statements.push(Statement::Node(
        Node::new("WorldInfo").with("title", FieldValue::SFString(opts.title.clone())).into_ref(),
    ));
    statements.push(Statement::Node(
        Node::new("NavigationInfo").with("type", FieldValue::MFString(vec!["EXAMINE".into(), "ANY".into()])).into_ref(),
    ));
    statements.push(Statement::Node(humanoid));
    let (t0, t1) = (frames.first().map_or(0.0, |f| f.time), frames.last().map_or(0.0, |f| f.time));
    let duration = f64::from(t1 - t0);
    if frames.len() > 1 && duration > 0.0 {
        let keys: Vec<f32> = frames.iter().map(|f| (f.time - t0) / (t1 - t0)).collect();
        let mut routes = Vec::new();
        for (j, joint) in body.joints.iter().enumerate() {
            let rot: Vec<Quat> =
                skeletons.iter().map(|s| s.rotations.get(j).copied().unwrap_or(Quat::IDENTITY)).collect();
            let first = rot.first().copied().unwrap_or(Quat::IDENTITY);
            if rot.iter().all(|q| q.abs_diff_eq(first, 1e-7)) {
                continue;
            }
            let values = FieldValue::MFRotation(rot.iter().map(|q| sf_rotation(*q)).collect());
            let name = format!("hanim_{}_rot", joint.name);
            let target = Target { name, joint: &joint.name, kind: "OrientationInterpolator" };
            target.animate(&keys, values, "set_rotation", &mut statements, &mut routes);
        }
        let offsets: Vec<Vec3> = skeletons.iter().map(|s| s.root_offset).collect();
        if let Some(root) = body.joints.first().filter(|_| offsets.iter().any(|o| *o != Vec3::ZERO)) {
            let vals: Vec<[f32; 3]> = offsets.iter().map(|o| (root.translation + *o).to_array()).collect();
            let name = "hanim_HumanoidRoot_pos".to_string();
            let target = Target { name, joint: &root.name, kind: "PositionInterpolator" };
            target.animate(&keys, FieldValue::MFVec3f(vals), "set_translation", &mut statements, &mut routes);
        }
        statements.push(Statement::Node(
            Node::new("TimeSensor")
                .def(BODY_CLOCK_DEF)
                .with("cycleInterval", FieldValue::SFTime(duration))
                .with("loop", FieldValue::SFBool(opts.looping))
                .into_ref(),
        ));
        statements.extend(routes.into_iter().map(Statement::Route));
    }
    let mut scene = Scene::new();
    scene.header = Some(crate::vrml::HEADER.to_string());
    scene.statements = statements;
    Ok(scene)
}

/// Write [`body_scene`] atomically.
#[allow(clippy::too_many_arguments)]
pub fn write_body_vrml(
    path: &Path,
    avatar: &Avatar,
    body: &Body,
    skin: &SkinBinding,
    neutral: &Pose,
    frames: &[TimedPose],
    skeletons: &[SkeletonPose],
    opts: &BodyVrmlOptions,
) -> Result<(), ExportError> {
    let scene = body_scene(avatar, body, skin, neutral, frames, skeletons, opts)?;
    crate::io::write_atomic(path, crate::vrml::write(&scene).as_bytes())?;
    Ok(())
}
