//! VRML97 export of an animation that any VRML97 browser plays: plain Shapes (no MPEG-4
//! Face node), one `CoordinateInterpolator` per deformed mesh, one `TimeSensor`, ROUTEs.
//!
//! * Geometry is baked in world space (the neutral pose), one Shape per mesh instance, its
//!   Coordinate DEF'd `<shape>_Coord`; normals are left to the browser (`creaseAngle` kept),
//!   since they change with the deformation.
//! * Keyframes are chosen as for glTF (see [`super::gltf`]): at most `max_keys` poses, each
//!   a full `keyValue` block, keys at the stream's frame times scaled to 0..1.
//! * `TimeSensor { cycleInterval <duration> loop TRUE }` plays at load and repeats. With
//!   `looping = false` it plays once per click: a `TouchSensor` in the Group with the shapes
//!   routes `touchTime` to the clock's `set_startTime` (a non-looping TimeSensor with
//!   `startTime 0` would have finished before the world loads).
//! * Texture URLs are written as the avatar gave them (relative to the source file).

use std::collections::HashSet;
use std::path::Path;

use glam::Vec3;

use super::gltf::select_keyframes;
use super::{check_times, joint_frames, moving_meshes, ExportError};
use crate::face::TimedPose;
use crate::face::{Avatar, Material, Pose};
use crate::vrml::{FieldValue, Node, NodeRef, Route, Scene, Statement};

/// Export settings.
#[derive(Clone, Debug, PartialEq)]
pub struct VrmlAnimOptions {
    /// Repeat forever (TRUE) or play once per click.
    pub looping: bool,
    /// Most keyframes.
    pub max_keys: usize,
    /// Vertex tolerance for keyframe reduction, scene units (None = 1/1000 of the diagonal).
    pub tolerance: Option<f32>,
    /// WorldInfo title.
    pub title: String,
}

impl Default for VrmlAnimOptions {
    fn default() -> Self {
        VrmlAnimOptions { looping: true, max_keys: 256, tolerance: None, title: "fba animation".into() }
    }
}

/// DEF name of the TimeSensor.
pub const CLOCK_DEF: &str = "FBA_Clock";
/// DEF name of the TouchSensor (non-looping export).
pub const TOUCH_DEF: &str = "FBA_Touch";

/// A valid, unique VRML97 identifier from any name (VRML97 §5.1: no leading digit or sign,
/// no spaces, quotes, `#`, `,`, `.`, brackets, braces or backslash).
fn identifier(name: &str, used: &mut HashSet<String>) -> String {
    let mut s: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '_' || (!c.is_ascii() && !c.is_whitespace()) { c } else { '_' })
        .collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert(0, 'N');
    }
    let mut candidate = s.clone();
    let mut k = 2;
    while used.contains(&candidate) {
        candidate = format!("{s}_{k}");
        k += 1;
    }
    used.insert(candidate.clone());
    candidate
}

fn arr(v: Vec3) -> [f32; 3] {
    if v.is_finite() {
        v.to_array()
    } else {
        [0.0; 3]
    }
}

pub(super) fn material_node(m: &Material) -> Node {
    Node::new("Material")
        .with("diffuseColor", FieldValue::SFColor(arr(m.diffuse)))
        .with("specularColor", FieldValue::SFColor(arr(m.specular)))
        .with("emissiveColor", FieldValue::SFColor(arr(m.emissive)))
        .with("ambientIntensity", FieldValue::SFFloat(m.ambient_intensity))
        .with("shininess", FieldValue::SFFloat(m.shininess))
        .with("transparency", FieldValue::SFFloat(m.transparency))
}

/// Build the scene.
pub fn animation_scene(
    avatar: &Avatar,
    neutral: &Pose,
    frames: &[TimedPose],
    opts: &VrmlAnimOptions,
) -> Result<Scene, ExportError> {
    check_times(frames)?;
    let mut used: HashSet<String> = [CLOCK_DEF.to_string(), TOUCH_DEF.to_string()].into_iter().collect();
    let duration = match (frames.first(), frames.last()) {
        (Some(a), Some(b)) if b.time > a.time => f64::from(b.time - a.time),
        _ => 0.0,
    };
    let moving = if duration > 0.0 { moving_meshes(neutral, frames) } else { Vec::new() };
    let diag = crate::render::pose_bounds(neutral).map(|(lo, hi)| (hi - lo).length()).unwrap_or(1.0);
    let joint: Vec<Vec<Vec3>> = if moving.is_empty() { Vec::new() } else { joint_frames(neutral, frames, &moving) };
    let keys = if joint.is_empty() {
        Vec::new()
    } else {
        select_keyframes(&joint, opts.tolerance.unwrap_or(diag * 1e-3), opts.max_keys.max(2))
    };
    let t0 = frames.first().map(|f| f.time).unwrap_or(0.0);
    // Keys are frame indices (select_keyframes picks them in 0..frames.len()).
    let key_fractions: Vec<f32> = keys
        .iter()
        .filter_map(|&k| frames.get(k))
        .map(|f| ((f64::from(f.time - t0)) / duration.max(f64::MIN_POSITIVE)) as f32)
        .collect();

    let mut shapes: Vec<NodeRef> = Vec::new();
    let mut animation: Vec<Statement> = Vec::new();
    let mut routes: Vec<Route> = Vec::new();
    for (m, pm) in neutral.meshes.iter().enumerate() {
        let Some(geo) = avatar.geometries.get(pm.geometry) else { continue };
        let n = pm.positions.len();
        let tris: Vec<(usize, &[u32; 3])> =
            geo.triangles.iter().enumerate().filter(|(_, t)| t.iter().all(|&i| (i as usize) < n)).collect();
        if tris.is_empty() {
            continue;
        }
        let name = identifier(&geo.name, &mut used);
        let coord_name = identifier(&format!("{name}_Coord"), &mut used);
        let coord_index: Vec<i32> =
            tris.iter().flat_map(|(_, t)| [t[0] as i32, t[1] as i32, t[2] as i32, -1]).collect();
        let coord = Node::new("Coordinate")
            .def(coord_name.clone())
            .with("point", FieldValue::MFVec3f(pm.positions.iter().map(|&p| arr(p)).collect()));
        let mut ifs = Node::new("IndexedFaceSet");
        if avatar.instance_is_mirrored(pm.instance) {
            // Baked in world space, where a mirroring instance transform made the
            // geometry's counter-clockwise triangles clockwise.
            ifs.set("ccw", FieldValue::SFBool(false));
        }
        let mut ifs = ifs
            .with("solid", FieldValue::SFBool(geo.solid))
            .with("creaseAngle", FieldValue::SFFloat(geo.crease_angle))
            .with("coord", FieldValue::SFNode(Some(coord.into_ref())))
            .with("coordIndex", FieldValue::MFInt32(coord_index));
        let mut appearance =
            Node::new("Appearance").with("material", FieldValue::SFNode(Some(material_node(&geo.material).into_ref())));
        if let (Some(url), Some(uvs)) =
            (&geo.material.texture_url, geo.corner_uvs.as_ref().filter(|u| u.len() == geo.triangles.len()))
        {
            let points: Vec<[f32; 2]> = tris
                .iter()
                .filter_map(|(i, _)| uvs.get(*i))
                .flat_map(|c| c.map(|u| if u.is_finite() { u.to_array() } else { [0.0; 2] }))
                .collect();
            let index: Vec<i32> = (0..tris.len() as i32).flat_map(|i| [3 * i, 3 * i + 1, 3 * i + 2, -1]).collect();
            ifs.set(
                "texCoord",
                FieldValue::SFNode(Some(
                    Node::new("TextureCoordinate").with("point", FieldValue::MFVec2f(points)).into_ref(),
                )),
            );
            ifs.set("texCoordIndex", FieldValue::MFInt32(index));
            appearance.set(
                "texture",
                FieldValue::SFNode(Some(
                    Node::new("ImageTexture").with("url", FieldValue::MFString(vec![url.clone()])).into_ref(),
                )),
            );
        }
        let shape = Node::new("Shape")
            .def(name.clone())
            .with("appearance", FieldValue::SFNode(Some(appearance.into_ref())))
            .with("geometry", FieldValue::SFNode(Some(ifs.into_ref())));
        shapes.push(shape.into_ref());
        if moving.contains(&m) && !keys.is_empty() {
            let interp_name = identifier(&format!("{name}_Interp"), &mut used);
            let mut key_value = Vec::with_capacity(keys.len() * n);
            for &k in &keys {
                let cur =
                    frames.get(k).and_then(|f| f.pose.meshes.get(m)).map(|p| p.positions.as_slice()).unwrap_or(&[]);
                key_value.extend(pm.positions.iter().enumerate().map(|(v, &p)| arr(cur.get(v).copied().unwrap_or(p))));
            }
            let interp = Node::new("CoordinateInterpolator")
                .def(interp_name.clone())
                .with("key", FieldValue::MFFloat(key_fractions.clone()))
                .with("keyValue", FieldValue::MFVec3f(key_value));
            animation.push(Statement::Node(interp.into_ref()));
            routes.push(Route::new(CLOCK_DEF, "fraction_changed", &interp_name, "set_fraction"));
            routes.push(Route::new(&interp_name, "value_changed", &coord_name, "set_point"));
        }
    }

    let mut scene = Scene::new().with_node(
        Node::new("WorldInfo")
            .with("title", FieldValue::SFString(opts.title.clone()))
            .with("info", FieldValue::MFString(vec![format!("written by fba {}", env!("CARGO_PKG_VERSION"))])),
    );
    let view = crate::render::Camera::frame_face(avatar, neutral, crate::render::View::Front, 4.0 / 3.0);
    scene = scene
        .with_node(Node::new("NavigationInfo").with("type", FieldValue::MFString(vec!["EXAMINE".into(), "ANY".into()])))
        .with_node(
            Node::new("Viewpoint")
                .with("position", FieldValue::SFVec3f(arr(view.eye)))
                .with("fieldOfView", FieldValue::SFFloat(view.fov_y))
                .with("description", FieldValue::SFString("front".into())),
        );
    let mut children = shapes;
    let animated = !animation.is_empty();
    if animated && !opts.looping {
        children.insert(0, Node::new("TouchSensor").def(TOUCH_DEF).into_ref());
    }
    scene = scene.with_node(Node::new("Group").with("children", FieldValue::MFNode(children)));
    if animated {
        scene = scene.with_node(
            Node::new("TimeSensor")
                .def(CLOCK_DEF)
                .with("cycleInterval", FieldValue::SFTime(duration))
                .with("loop", FieldValue::SFBool(opts.looping)),
        );
        scene.statements.extend(animation);
        if !opts.looping {
            scene = scene.with_route(TOUCH_DEF, "touchTime", CLOCK_DEF, "set_startTime");
        }
        scene.statements.extend(routes.into_iter().map(Statement::Route));
    }
    Ok(scene)
}

/// Write the animation as a `.wrl`, atomically.
pub fn write_vrml_animation(
    path: &Path,
    avatar: &Avatar,
    neutral: &Pose,
    frames: &[TimedPose],
    opts: &VrmlAnimOptions,
) -> Result<(), ExportError> {
    let scene = animation_scene(avatar, neutral, frames, opts)?;
    crate::io::write_atomic(path, crate::vrml::write(&scene).as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identifiers_are_valid_and_unique() {
        let mut used = HashSet::new();
        assert_eq!(identifier("Head", &mut used), "Head");
        assert_eq!(identifier("Head", &mut used), "Head_2");
        assert_eq!(identifier("3d face.obj", &mut used), "N3d_face_obj");
        assert_eq!(identifier("", &mut used), "N");
    }
}
