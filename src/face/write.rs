//! Typed [`Avatar`] -> VRML97 scene (and text): meshes as Shapes under their Transforms,
//! wrapped in `Face { fdp FDP { featurePointsCoord, faceSceneGraph, faceDefTables } fit FIT }`
//! when the avatar has feature points, tables or a FIT; a plain scene otherwise.
//!
//! Names: every Shape is DEF'd (geometry name, made a valid unique identifier), every
//! IndexedFaceSet Coordinate is DEF'd (`coord_def`, else `<shape>_coord`) so a deformed
//! Coordinate can be found by name, Transforms keep their names and a Transform driven by a
//! FaceDefTransform without one gets `T<id>`. FaceDefMesh points at the Shape (GPAC-valid,
//! FQ-4); the FDP field is written `textureCoord` (FQ-3), FIT fields `FAPs`/`Graph` (FQ-5).
//! Absent feature points are written as `1e30 1e30 1e30` (see [`super::load::ABSENT_POINT`]).

use std::collections::{HashMap, HashSet};

use super::model::{Avatar, Geometry, GeometryId, TransformDef, TransformId};
use crate::vrml::{FieldValue, Node, NodeRef, Scene};

/// Written for each component of an absent feature point.
pub const ABSENT_POINT_WRITTEN: f32 = 1e30;

/// Avatar as VRML97 text.
pub fn avatar_to_vrml(avatar: &Avatar) -> String {
    crate::vrml::write(&avatar_to_scene(avatar))
}

/// Make `name` a valid VRML identifier (VRML97 5.1).
pub fn sanitize_identifier(name: &str) -> String {
    let mut out: String =
        name.chars().map(|c| if c <= ' ' || "\"#',.[\\]{}".contains(c) || c == '\u{7f}' { '_' } else { c }).collect();
    match out.chars().next() {
        None => out.push('_'),
        Some(c) if c.is_ascii_digit() || c == '+' || c == '-' => out.insert(0, '_'),
        _ => {}
    }
    if matches!(
        out.as_str(),
        "DEF"
            | "USE"
            | "ROUTE"
            | "TO"
            | "PROTO"
            | "EXTERNPROTO"
            | "IS"
            | "NULL"
            | "TRUE"
            | "FALSE"
            | "field"
            | "exposedField"
            | "eventIn"
            | "eventOut"
    ) {
        out.push('_');
    }
    out
}

struct Names {
    used: HashSet<String>,
}

impl Names {
    fn unique(&mut self, wanted: &str) -> String {
        let base = sanitize_identifier(wanted);
        let mut name = base.clone();
        let mut k = 2;
        while !self.used.insert(name.clone()) {
            name = format!("{base}_{k}");
            k += 1;
        }
        name
    }
}

fn v3(v: glam::Vec3) -> [f32; 3] {
    v.to_array()
}

fn rotation(q: glam::Quat) -> [f32; 4] {
    let (axis, angle) = q.to_axis_angle();
    if angle == 0.0 || !axis.is_finite() {
        [0.0, 0.0, 1.0, 0.0]
    } else {
        [axis.x, axis.y, axis.z, angle]
    }
}

struct Builder<'a> {
    avatar: &'a Avatar,
    names: Names,
    shapes: HashMap<GeometryId, NodeRef>,
    transform_names: Vec<Option<String>>,
    transform_nodes: HashMap<TransformId, NodeRef>,
}

/// Avatar as a scene tree. Mesh instances, FaceDefMeshes and FaceDefTransforms that refer to a
/// geometry or transform the avatar does not have are left out.
pub fn avatar_to_scene(avatar: &Avatar) -> Scene {
    let mut b = Builder {
        avatar,
        names: Names { used: HashSet::new() },
        shapes: HashMap::new(),
        transform_names: Vec::new(),
        transform_nodes: HashMap::new(),
    };
    // Reserve Transform names first (authored ones win), then generated ones for targets.
    let targets: HashSet<TransformId> =
        avatar.tables.iter().flat_map(|t| t.transforms.iter().map(|d| d.transform)).collect();
    b.transform_names = avatar
        .transforms
        .iter()
        .enumerate()
        .map(|(id, t)| match &t.name {
            Some(n) => Some(b.names.unique(n)),
            None if targets.contains(&id) => Some(b.names.unique(&format!("T{id}"))),
            None => None,
        })
        .collect();
    let roots = b.children_of(None);
    let mut scene = Scene::new();
    let has_face =
        avatar.feature_points.iter().any(|p| p.is_some()) || !avatar.tables.is_empty() || avatar.fit.is_some();
    if !has_face {
        for r in roots {
            scene = scene.with_node_ref(r);
        }
        return scene;
    }
    let mut fdp = Node::new("FDP");
    if avatar.feature_points.iter().any(|p| p.is_some()) {
        let pts: Vec<[f32; 3]> =
            avatar.feature_points.iter().map(|p| p.map(v3).unwrap_or([ABSENT_POINT_WRITTEN; 3])).collect();
        fdp.set(
            "featurePointsCoord",
            FieldValue::SFNode(Some(Node::new("Coordinate").with("point", FieldValue::MFVec3f(pts)).into_ref())),
        );
    }
    // faceSceneGraph precedes faceDefTables so the tables can USE its nodes.
    fdp.set("faceSceneGraph", FieldValue::MFNode(roots));
    let tables: Vec<NodeRef> = avatar.tables.iter().map(|t| b.table(t)).collect();
    if !tables.is_empty() {
        fdp.set("faceDefTables", FieldValue::MFNode(tables));
    }
    let mut face = Node::new("Face").with("fdp", FieldValue::SFNode(Some(fdp.into_ref())));
    if let Some(fit) = &avatar.fit {
        let ints = |v: &Vec<i32>| FieldValue::MFInt32(v.clone());
        let node = Node::new("FIT")
            .with("FAPs", ints(&fit.faps))
            .with("Graph", ints(&fit.graph))
            .with("numeratorExp", ints(&fit.numerator_exp))
            .with("denominatorExp", ints(&fit.denominator_exp))
            .with("numeratorImpulse", ints(&fit.numerator_impulse))
            .with("numeratorTerms", ints(&fit.numerator_terms))
            .with("denominatorTerms", ints(&fit.denominator_terms))
            .with("numeratorCoefs", FieldValue::MFFloat(fit.numerator_coefs.clone()))
            .with("denominatorCoefs", FieldValue::MFFloat(fit.denominator_coefs.clone()));
        face.set("fit", FieldValue::SFNode(Some(node.into_ref())));
    }
    scene.with_node(face)
}

impl Builder<'_> {
    /// Children of a transform (or the roots): instances and child transforms merged in the
    /// order the loader's pre-order walk would meet them, so ids survive a round trip.
    /// An instance of a geometry that does not exist is left out.
    fn children_of(&mut self, parent: Option<TransformId>) -> Vec<NodeRef> {
        let a = self.avatar;
        // (instance index, its geometry)
        let insts: Vec<(usize, GeometryId)> = a
            .instances
            .iter()
            .enumerate()
            .filter(|(_, inst)| inst.parent == parent)
            .map(|(i, inst)| (i, inst.geometry))
            .collect();
        let kids: Vec<TransformId> =
            a.transforms.iter().enumerate().filter(|(_, t)| t.parent == parent).map(|(t, _)| t).collect();
        // Key of a child transform: the first instance in its subtree, else the next sibling's.
        let mut keys = vec![usize::MAX; kids.len()];
        let mut next_key = usize::MAX;
        for (key, &kid) in keys.iter_mut().zip(&kids).rev() {
            next_key = self.first_instance(kid).unwrap_or(next_key);
            *key = next_key;
        }
        let mut insts = insts.into_iter().peekable();
        let mut kids = kids.into_iter().zip(keys).peekable();
        let mut out = Vec::new();
        loop {
            let take_transform = match (kids.peek(), insts.peek()) {
                (None, None) => break,
                (Some(_), None) => true,
                (None, Some(_)) => false,
                (Some(&(_, key)), Some(&(inst, _))) => key <= inst,
            };
            if take_transform {
                if let Some(node) = kids.next().and_then(|(kid, _)| self.transform(kid)) {
                    out.push(node);
                }
            } else if let Some(node) = insts.next().and_then(|(_, g)| self.shape(g)) {
                out.push(node);
            }
        }
        out
    }

    fn first_instance(&self, t: TransformId) -> Option<usize> {
        let a = self.avatar;
        a.instances.iter().enumerate().filter(|(_, inst)| self.is_under(inst.parent, t)).map(|(k, _)| k).next()
    }

    fn is_under(&self, mut cur: Option<TransformId>, t: TransformId) -> bool {
        let mut guard = 0;
        while let Some(c) = cur {
            if c == t {
                return true;
            }
            cur = self.avatar.transforms.get(c).and_then(|n| n.parent);
            guard += 1;
            if guard > self.avatar.transforms.len() {
                return false;
            }
        }
        false
    }

    /// `None` when transform `id` does not exist.
    fn transform(&mut self, id: TransformId) -> Option<NodeRef> {
        let t = self.avatar.transforms.get(id)?;
        let mut n = Node::new("Transform");
        if let Some(name) = self.transform_names.get(id).cloned().flatten() {
            n.def = Some(name);
        }
        if t.translation != glam::Vec3::ZERO {
            n.set("translation", FieldValue::SFVec3f(v3(t.translation)));
        }
        if t.rotation != glam::Quat::IDENTITY {
            n.set("rotation", FieldValue::SFRotation(rotation(t.rotation)));
        }
        if t.scale != glam::Vec3::ONE {
            n.set("scale", FieldValue::SFVec3f(v3(t.scale)));
        }
        if t.scale_orientation != glam::Quat::IDENTITY {
            n.set("scaleOrientation", FieldValue::SFRotation(rotation(t.scale_orientation)));
        }
        if t.center != glam::Vec3::ZERO {
            n.set("center", FieldValue::SFVec3f(v3(t.center)));
        }
        let children = self.children_of(Some(id));
        n.set("children", FieldValue::MFNode(children));
        let r = n.into_ref();
        self.transform_nodes.entry(id).or_insert_with(|| r.clone());
        Some(r)
    }

    /// `None` when geometry `g` does not exist.
    fn shape(&mut self, g: GeometryId) -> Option<NodeRef> {
        if let Some(s) = self.shapes.get(&g) {
            return Some(s.clone());
        }
        let geom = self.avatar.geometries.get(g)?;
        let name = self.names.unique(if geom.name.is_empty() { "mesh" } else { &geom.name });
        let coord_name = self.names.unique(geom.coord_def.as_deref().unwrap_or(&format!("{name}_coord")));
        let s = Node::new("Shape")
            .def(name)
            .with("appearance", FieldValue::SFNode(Some(appearance(geom))))
            .with("geometry", FieldValue::SFNode(Some(ifs(geom, coord_name))))
            .into_ref();
        self.shapes.insert(g, s.clone());
        Some(s)
    }

    fn table(&mut self, t: &super::model::FaceDefTable) -> NodeRef {
        let mut n = Node::new("FaceDefTables").with("fapID", FieldValue::SFInt32(i32::from(t.fap_id)));
        // highLevelSelect (range 1..64) only selects a viseme or expression of FAP 1 / 2; a
        // low-level table leaves it at its default, which a quantised BIFS encoder keeps.
        if t.fap_id <= 2 {
            n.set("highLevelSelect", FieldValue::SFInt32(i32::from(t.high_level_select)));
        }
        let meshes: Vec<NodeRef> = t
            .meshes
            .iter()
            .filter_map(|m| {
                let shape = self.shape(m.geometry)?;
                let node = Node::new("FaceDefMesh")
                    .with("faceSceneGraphNode", FieldValue::SFNode(Some(shape)))
                    .with("intervalBorders", FieldValue::MFInt32(m.interval_borders.clone()))
                    .with("coordIndex", FieldValue::MFInt32(m.coord_index.iter().map(|&c| c as i32).collect()))
                    .with("displacements", FieldValue::MFVec3f(m.displacements.iter().map(|d| v3(*d)).collect()))
                    .into_ref();
                Some(node)
            })
            .collect();
        if !meshes.is_empty() {
            n.set("faceDefMesh", FieldValue::MFNode(meshes));
        }
        let mut transforms = Vec::new();
        for d in &t.transforms {
            let target = match self.transform_nodes.get(&d.transform) {
                Some(r) => r.clone(),
                None => match self.transform(d.transform) {
                    Some(r) => r,
                    None => continue,
                },
            };
            let mut node = Node::new("FaceDefTransform").with("faceSceneGraphNode", FieldValue::SFNode(Some(target)));
            match d.def {
                TransformDef::Rotation { axis, angle_factor } => {
                    node.set("fieldId", FieldValue::SFInt32(1));
                    node.set("rotationDef", FieldValue::SFRotation([axis.x, axis.y, axis.z, angle_factor]));
                }
                TransformDef::Scale(s) => {
                    node.set("fieldId", FieldValue::SFInt32(2));
                    node.set("scaleDef", FieldValue::SFVec3f(v3(s)));
                }
                TransformDef::Translation(v) => {
                    node.set("fieldId", FieldValue::SFInt32(3));
                    node.set("translationDef", FieldValue::SFVec3f(v3(v)));
                }
            }
            transforms.push(node.into_ref());
        }
        if !transforms.is_empty() {
            n.set("faceDefTransform", FieldValue::MFNode(transforms));
        }
        n.into_ref()
    }
}

fn appearance(g: &Geometry) -> NodeRef {
    let m = &g.material;
    let mat = Node::new("Material")
        .with("diffuseColor", FieldValue::SFColor(v3(m.diffuse)))
        .with("specularColor", FieldValue::SFColor(v3(m.specular)))
        .with("emissiveColor", FieldValue::SFColor(v3(m.emissive)))
        .with("ambientIntensity", FieldValue::SFFloat(m.ambient_intensity))
        .with("shininess", FieldValue::SFFloat(m.shininess))
        .with("transparency", FieldValue::SFFloat(m.transparency));
    let mut app = Node::new("Appearance").with("material", FieldValue::SFNode(Some(mat.into_ref())));
    if let Some(url) = &m.texture_url {
        let tex = Node::new("ImageTexture").with("url", FieldValue::MFString(vec![url.clone()]));
        app.set("texture", FieldValue::SFNode(Some(tex.into_ref())));
    }
    app.into_ref()
}

fn ifs(g: &Geometry, coord_name: String) -> NodeRef {
    let coord = Node::new("Coordinate")
        .def(coord_name)
        .with("point", FieldValue::MFVec3f(g.positions.iter().map(|p| v3(*p)).collect()));
    let mut index = Vec::with_capacity(g.triangles.len() * 4);
    for t in &g.triangles {
        index.extend(t.iter().map(|&i| i as i32));
        index.push(-1);
    }
    let mut n = Node::new("IndexedFaceSet").with("coord", FieldValue::SFNode(Some(coord.into_ref())));
    n.set("coordIndex", FieldValue::MFInt32(index));
    if let Some(uvs) = &g.corner_uvs {
        let mut points: Vec<[f32; 2]> = Vec::new();
        let mut seen: HashMap<[u32; 2], i32> = HashMap::new();
        let mut tindex = Vec::with_capacity(uvs.len() * 4);
        for tri in uvs {
            for uv in tri {
                let key = [uv.x.to_bits(), uv.y.to_bits()];
                let k = *seen.entry(key).or_insert_with(|| {
                    points.push(uv.to_array());
                    (points.len() - 1) as i32
                });
                tindex.push(k);
            }
            tindex.push(-1);
        }
        n.set(
            "texCoord",
            FieldValue::SFNode(Some(
                Node::new("TextureCoordinate").with("point", FieldValue::MFVec2f(points)).into_ref(),
            )),
        );
        n.set("texCoordIndex", FieldValue::MFInt32(tindex));
    }
    if let Some(normals) = &g.normals {
        let node = Node::new("Normal").with("vector", FieldValue::MFVec3f(normals.iter().map(|v| v3(*v)).collect()));
        n.set("normal", FieldValue::SFNode(Some(node.into_ref())));
    }
    n.set("creaseAngle", FieldValue::SFFloat(g.crease_angle));
    n.set("solid", FieldValue::SFBool(g.solid));
    n.into_ref()
}
