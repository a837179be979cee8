//! The rig's input description (`--points POINTS.json`): feature points and mesh roles.
//!
//! ```json
//! {
//!   "skin": "head",
//!   "parts": { "left_eye": ["l_eye", "l_iris", "l_pupil"], "lower_teeth": ["lower_teeth"] },
//!   "points": { "2.1": 152, "3.5": { "mesh": "l_pupil", "vertex": 0 }, "7.1": [0.0, -4.0, -5.5] }
//! }
//! ```
//! - `skin` (optional): name of the face/head mesh; default: the mesh with the most vertices.
//! - `parts` (optional): meshes by role, see [`PartRole`]; each value is a list of mesh names
//!   (or one name).
//! - `points`: MPEG-4 feature points by label. A number is a vertex index of the skin mesh; an
//!   object `{"mesh", "vertex"}` a vertex of a named mesh; an array `[x, y, z]` coordinates in
//!   the face frame; `null` (or leaving the label out) marks the point absent (written as "+I"
//!   in `featurePointsCoord`, vrml-face-nodes.md §1.2).

use std::collections::BTreeMap;

use glam::Vec3;
use serde::Deserialize;

use crate::face::Geometry;
use crate::fap::{FeaturePointId, NUM_FEATURE_POINTS};

use super::RigError;

/// What a non-skin mesh is, for the rig.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PartRole {
    /// Left eyeball meshes (sclera, iris, pupil): rotated by FAPs 23/25, moved by 27.
    LeftEye,
    /// Right eyeball meshes: FAPs 24/26/28.
    RightEye,
    /// Upper teeth: fixed to the skull.
    UpperTeeth,
    /// Lower teeth: follow the jaw (FAPs 3, 14, 15).
    LowerTeeth,
    /// Tongue: FAPs 43-47, and the jaw.
    Tongue,
    /// Mouth cavity / throat: its lower half follows the jaw.
    Mouth,
}

/// One point as written in the JSON.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum PointRef {
    /// Vertex of the skin mesh.
    SkinVertex(u32),
    /// Vertex of a named mesh.
    MeshVertex {
        /// Mesh name.
        mesh: String,
        /// Vertex index.
        vertex: u32,
    },
    /// Explicit coordinates.
    Coords([f32; 3]),
}

/// The JSON document.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointsFile {
    /// Skin mesh name.
    #[serde(default)]
    pub skin: Option<String>,
    /// Parts by role.
    #[serde(default)]
    pub parts: BTreeMap<PartRole, OneOrMany>,
    /// Points by label.
    pub points: BTreeMap<String, Option<PointRef>>,
    /// Free-form comment (ignored).
    #[serde(default, rename = "comment")]
    pub _comment: Option<serde_json::Value>,
}

/// A name or a list of names.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum OneOrMany {
    /// One mesh.
    One(String),
    /// Several meshes.
    Many(Vec<String>),
}

impl OneOrMany {
    fn names(&self) -> Vec<&str> {
        match self {
            OneOrMany::One(s) => vec![s.as_str()],
            OneOrMany::Many(v) => v.iter().map(String::as_str).collect(),
        }
    }
}

/// A resolved feature point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResolvedPoint {
    /// Position in the face frame.
    pub position: Vec3,
    /// The vertex it was given as, if any: (geometry, vertex).
    pub vertex: Option<(usize, u32)>,
}

/// Meshes by role and the 84 points, resolved against the geometries.
#[derive(Clone, Debug)]
pub struct RigSetup {
    /// Index of the skin geometry.
    pub skin: usize,
    /// Geometries per part role.
    pub parts: BTreeMap<PartRole, Vec<usize>>,
    /// The 84 points in featurePointsCoord order.
    pub points: [Option<ResolvedPoint>; NUM_FEATURE_POINTS],
}

impl RigSetup {
    /// A point by label.
    pub fn get(&self, id: FeaturePointId) -> Option<ResolvedPoint> {
        id.slot().and_then(|s| self.points.get(s).copied().flatten())
    }

    /// A point's position by label.
    pub fn pos(&self, id: FeaturePointId) -> Option<Vec3> {
        self.get(id).map(|p| p.position)
    }

    /// Geometries of a role (empty when absent).
    pub fn part(&self, role: PartRole) -> &[usize] {
        self.parts.get(&role).map(Vec::as_slice).unwrap_or(&[])
    }
}

/// Parse the JSON text.
pub fn parse_points(text: &str) -> Result<PointsFile, RigError> {
    serde_json::from_str(text).map_err(|e| RigError::Points { line: e.line(), message: e.to_string() })
}

/// Resolve names and vertex references against the geometries.
pub fn resolve(file: &PointsFile, geometries: &[Geometry]) -> Result<RigSetup, RigError> {
    let find = |name: &str| -> Result<usize, RigError> {
        geometries
            .iter()
            .position(|g| g.name == name)
            .ok_or_else(|| RigError::Setup(format!("no mesh named '{name}' in the head")))
    };
    let skin = match &file.skin {
        Some(name) => find(name)?,
        None => geometries
            .iter()
            .enumerate()
            .max_by_key(|(_, g)| g.positions.len())
            .map(|(i, _)| i)
            .ok_or_else(|| RigError::Setup("the head has no mesh".into()))?,
    };
    let mut parts = BTreeMap::new();
    for (role, names) in &file.parts {
        let ids = names.names().into_iter().map(find).collect::<Result<Vec<_>, _>>()?;
        if ids.contains(&skin) {
            return Err(RigError::Setup(format!("the skin mesh cannot also be part {role:?}")));
        }
        parts.insert(*role, ids);
    }
    let mut points = [None; NUM_FEATURE_POINTS];
    for (label, r) in &file.points {
        let id = FeaturePointId::parse(label)
            .ok_or_else(|| RigError::Setup(format!("'{label}' is not an MPEG-4 feature point (2.1 .. 11.6)")))?;
        let Some(r) = r else { continue };
        let vertex = |g: usize, v: u32| -> Result<ResolvedPoint, RigError> {
            let geo =
                geometries.get(g).ok_or_else(|| RigError::Setup(format!("point {label}: mesh {g} does not exist")))?;
            let p = geo.positions.get(v as usize).copied().ok_or_else(|| {
                RigError::Setup(format!("point {label}: vertex {v} out of range of mesh '{}'", geo.name))
            })?;
            Ok(ResolvedPoint { position: p, vertex: Some((g, v)) })
        };
        let resolved = match r {
            PointRef::SkinVertex(v) => vertex(skin, *v)?,
            PointRef::MeshVertex { mesh, vertex: v } => vertex(find(mesh)?, *v)?,
            PointRef::Coords(c) => {
                if c.iter().any(|x| !x.is_finite()) {
                    return Err(RigError::Setup(format!("point {label}: coordinates not finite")));
                }
                ResolvedPoint { position: Vec3::from_array(*c), vertex: None }
            }
        };
        if let Some(slot) = id.slot().and_then(|s| points.get_mut(s)) {
            *slot = Some(resolved);
        }
    }
    Ok(RigSetup { skin, parts, points })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fap::tables::fp;

    fn geo(name: &str, n: usize) -> Geometry {
        Geometry {
            name: name.into(),
            coord_def: None,
            positions: (0..n).map(|i| Vec3::splat(i as f32)).collect(),
            triangles: vec![],
            corner_uvs: None,
            normals: None,
            crease_angle: 0.0,
            solid: false,
            material: Default::default(),
        }
    }

    #[test]
    fn three_point_forms_resolve() {
        let f = parse_points(
            r#"{"parts": {"tongue": "t"}, "points": {"2.1": 3, "6.1": {"mesh": "t", "vertex": 1}, "7.1": [1, 2, 3], "10.1": null}}"#,
        )
        .unwrap();
        let s = resolve(&f, &[geo("skin", 5), geo("t", 2)]).unwrap();
        assert_eq!(s.skin, 0);
        assert_eq!(s.pos(fp(2, 1)), Some(Vec3::splat(3.0)));
        assert_eq!(s.get(fp(6, 1)).unwrap().vertex, Some((1, 1)));
        assert_eq!(s.pos(fp(7, 1)), Some(Vec3::new(1.0, 2.0, 3.0)));
        assert_eq!(s.pos(fp(10, 1)), None);
        assert_eq!(s.part(PartRole::Tongue), &[1]);
    }

    #[test]
    fn bad_inputs_are_named() {
        let e = resolve(&parse_points(r#"{"points": {"2.1": 9}}"#).unwrap(), &[geo("s", 2)]).unwrap_err();
        assert!(e.to_string().contains("vertex 9 out of range"), "{e}");
        let e = resolve(&parse_points(r#"{"points": {"12.1": 0}}"#).unwrap(), &[geo("s", 2)]).unwrap_err();
        assert!(e.to_string().contains("12.1"), "{e}");
        let e = parse_points("{\n\"points\": {\"2.1\": \"x\"}}").unwrap_err();
        assert!(matches!(e, RigError::Points { line: 2, .. }), "{e}");
    }
}
