//! Scene tree -> typed [`Avatar`]: the Transform/Group/Shape hierarchy, IndexedFaceSets
//! triangulated, materials, and the MPEG-4 face nodes (Face, FDP, FaceDefTables,
//! FaceDefMesh, FaceDefTransform, FIT, FAP, Viseme, Expression) with their validation rules
//! (vrml-face-nodes.md §1, §7 item 3).
//!
//! Choices (documented per the spec's open points):
//! - A Shape `USE`d under another Transform is another [`MeshInstance`] of the same geometry;
//!   a Transform `USE`d twice is loaded once per occurrence (the hierarchy is a tree).
//! - `convex TRUE` (the VRML default) polygons are fan-triangulated, `convex FALSE` ones by ear
//!   clipping in the polygon's best-fit plane (up to [`MAX_EAR_CLIP_CORNERS`] corners). Polygons with fewer than 3 corners draw nothing
//!   and are skipped. `ccw FALSE` triangles are flipped so `Avatar` triangles are always CCW.
//! - Switch draws `choice[whichChoice]`, LOD its first level; Inline, Box, Sphere etc. are not
//!   meshes and are skipped (`skipped_shapes` in [`LoadReport`]).
//! - FDP featurePointsCoord: point k is feature point slot k (§4.1); fewer than 84 points
//!   leaves the rest absent; a point with a coordinate of magnitude >= [`ABSENT_POINT`] is the
//!   text stand-in for "+I" (absent, §1.2). More than 84 points is an error.
//! - FaceDefMesh `faceSceneGraphNode` may be a Shape or the IndexedFaceSet itself (FQ-4).
//! - `textureCoord` and `textureCoords` are both accepted (FQ-3); `graph` for `Graph` (FQ-5).
//! - Several Face nodes: their tables are merged, feature points come from the first FDP that
//!   has them.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use glam::{Quat, Vec2, Vec3};

use super::model::{
    Avatar, FaceDefMesh, FaceDefTable, FaceDefTransform, FitTable, Geometry, GeometryId, Material, MeshInstance,
    TransformDef, TransformId, TransformNode,
};
use crate::fap::{Fapu, NUM_FEATURE_POINTS};
use crate::vrml::{FieldValue, Node, NodeRef, ParseLimits, Scene, VrmlError};

/// A featurePointsCoord coordinate at least this large (in magnitude) marks an absent point
/// (the BIFS "+I"; VRML text has no infinity). The writer writes absent points as `1e30`.
pub const ABSENT_POINT: f32 = 1e30;

/// Nesting bound of the loader's walk (scene trees built in code are not depth-checked by the
/// parser).
pub const MAX_WALK_DEPTH: usize = 1024;

/// Why a scene could not be loaded as an avatar.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// Reading the file failed.
    #[error(transparent)]
    Io(#[from] crate::io::IoError),
    /// The file is not valid VRML.
    #[error(transparent)]
    Parse(#[from] VrmlError),
    /// The VRML is valid but a node breaks a rule: where (`file:line:column` of the value
    /// that breaks it when the text is known, else its byte offset), the node (DEF name or
    /// path) and the rule.
    #[error("{}{node}: {rule}", place(file, *offset, *line_col))]
    Invalid {
        /// File name (empty when loading from a tree).
        file: String,
        /// Byte offset of the offending value (or of its node) in the parsed text.
        offset: Option<usize>,
        /// 1-based line and column of `offset`, when the text was at hand.
        line_col: Option<(usize, usize)>,
        /// Which node.
        node: String,
        /// The rule broken.
        rule: String,
    },
}

/// `file:line:column: `, `file: byte N: `, `byte N: ` or `file: `, as much as is known.
fn place(file: &str, offset: Option<usize>, line_col: Option<(usize, usize)>) -> String {
    match (file.is_empty(), offset, line_col) {
        (false, _, Some((l, c))) => format!("{file}:{l}:{c}: "),
        (true, _, Some((l, c))) => format!("{l}:{c}: "),
        (false, Some(o), None) => format!("{file}: byte {o}: "),
        (true, Some(o), None) => format!("byte {o}: "),
        (false, None, None) => format!("{file}: "),
        (true, None, None) => String::new(),
    }
}

/// A rule broken by the value at byte `offset` (see [`offset_of`]).
fn invalid(offset: Option<usize>, node: impl Into<String>, rule: impl Into<String>) -> LoadError {
    LoadError::Invalid { file: String::new(), offset, line_col: None, node: node.into(), rule: rule.into() }
}

/// Where field `field` of `n` starts (its value), else where `n` starts.
fn offset_of(n: &Node, field: &str) -> Option<usize> {
    n.fields.iter().find(|f| f.name == field).and_then(|f| f.offset).or(n.offset)
}

/// Where `field` of `n` starts, trying alias spellings in order.
fn offset_of_any(n: &Node, fields: &[&str]) -> Option<usize> {
    fields.iter().find_map(|f| n.fields.iter().find(|x| x.name == *f).and_then(|x| x.offset)).or(n.offset)
}

impl LoadError {
    /// Name the file and turn the byte offset into line:column with the parsed `text`.
    pub fn in_file(self, name: &str, text: &[u8]) -> LoadError {
        match self {
            LoadError::Invalid { offset, node, rule, .. } => LoadError::Invalid {
                file: name.to_string(),
                offset,
                line_col: offset.map(|o| crate::vrml::line_col(text, o)),
                node,
                rule,
            },
            e => e,
        }
    }
}

/// What the loader skipped (for `fba inspect`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoadReport {
    /// Shapes whose geometry is not an IndexedFaceSet (Box, Sphere, IndexedLineSet, ...),
    /// by geometry type name.
    pub skipped_shapes: Vec<String>,
    /// Polygons with fewer than 3 corners.
    pub degenerate_polygons: usize,
    /// Names of the meshes of each instance, parallel to `Avatar::instances`.
    pub instance_names: Vec<String>,
    /// Lenient forms accepted (FQ-3, FQ-4, FQ-5): `fba vrml` writes them in the standard's form.
    pub lenient: Vec<super::canonical::Change>,
}

impl Avatar {
    /// Read and load a `.wrl` file with the default parser limits.
    pub fn load(path: &Path) -> Result<Avatar, LoadError> {
        Avatar::load_with(path, &ParseLimits::default())
    }

    /// Read and load a `.wrl` file within `limits`.
    pub fn load_with(path: &Path, limits: &ParseLimits) -> Result<Avatar, LoadError> {
        load_file_with(path, limits).map(|(a, _)| a)
    }
}

/// Read, parse and load a file with the default parser limits, with the loader's report.
pub fn load_file(path: &Path) -> Result<(Avatar, LoadReport), LoadError> {
    load_file_with(path, &ParseLimits::default())
}

/// Read, parse (within `limits`) and load a file, with the loader's report.
pub fn load_file_with(path: &Path, limits: &ParseLimits) -> Result<(Avatar, LoadReport), LoadError> {
    let bytes = crate::io::read_file(path)?;
    let name = path.display().to_string();
    let scene = crate::vrml::parse_with_limits(&bytes, &name, *limits)?;
    avatar_from_scene_with_report(&scene).map_err(|e| e.in_file(&name, &bytes))
}

/// Build the typed avatar from a parsed scene.
pub fn avatar_from_scene(scene: &Scene) -> Result<Avatar, LoadError> {
    avatar_from_scene_with_report(scene).map(|(a, _)| a)
}

/// Same, with what was skipped.
pub fn avatar_from_scene_with_report(scene: &Scene) -> Result<(Avatar, LoadReport), LoadError> {
    let mut l = Loader::default();
    for n in scene.nodes() {
        l.walk(n, None, 0)?;
    }
    l.report.lenient = super::canonical::lenient_forms(scene);
    l.finish()
}

#[derive(Default)]
struct Loader {
    geometries: Vec<Geometry>,
    transforms: Vec<TransformNode>,
    instances: Vec<MeshInstance>,
    report: LoadReport,
    /// Shape or IndexedFaceSet node -> geometry.
    geometry_of: HashMap<*const Node, GeometryId>,
    /// Transform node -> its first loaded occurrence.
    transform_of: HashMap<*const Node, TransformId>,
    /// Face nodes in scene order.
    faces: Vec<NodeRef>,
}

fn ptr(n: &NodeRef) -> *const Node {
    Arc::as_ptr(n)
}

fn name_of(n: &Node) -> String {
    match &n.def {
        Some(d) => d.clone(),
        None => n.type_name.clone(),
    }
}

fn get_f32(n: &Node, name: &str, default: f32) -> f32 {
    match n.get(name) {
        Some(FieldValue::SFFloat(v)) => *v,
        _ => default,
    }
}

fn get_bool(n: &Node, name: &str, default: bool) -> bool {
    match n.get(name) {
        Some(FieldValue::SFBool(v)) => *v,
        _ => default,
    }
}

fn get_i32(n: &Node, name: &str, default: i32) -> i32 {
    match n.get(name) {
        Some(FieldValue::SFInt32(v)) => *v,
        _ => default,
    }
}

fn get_vec3(n: &Node, name: &str, default: Vec3) -> Vec3 {
    match n.get(name) {
        Some(FieldValue::SFVec3f(v) | FieldValue::SFColor(v)) => Vec3::from_array(*v),
        _ => default,
    }
}

fn get_ints<'a>(n: &'a Node, name: &str) -> &'a [i32] {
    match n.get(name) {
        Some(FieldValue::MFInt32(v)) => v,
        _ => &[],
    }
}

fn get_node<'a>(n: &'a Node, names: &[&str]) -> Option<&'a NodeRef> {
    match n.get_any(names) {
        Some((_, FieldValue::SFNode(Some(c)))) => Some(c),
        _ => None,
    }
}

fn get_nodes<'a>(n: &'a Node, name: &str) -> &'a [NodeRef] {
    n.get(name).map(|v| v.nodes()).unwrap_or(&[])
}

/// VRML SFRotation (axis, angle) as a quaternion; a zero axis is the identity.
pub fn rotation_quat(r: [f32; 4]) -> Quat {
    let axis = Vec3::new(r[0], r[1], r[2]);
    if axis.length_squared() <= f32::EPSILON || !r[3].is_finite() {
        return Quat::IDENTITY;
    }
    Quat::from_axis_angle(axis.normalize(), r[3])
}

fn get_rotation(n: &Node, name: &str) -> Quat {
    match n.get(name) {
        Some(FieldValue::SFRotation(r)) => rotation_quat(*r),
        _ => Quat::IDENTITY,
    }
}

impl Loader {
    fn walk(&mut self, node: &NodeRef, parent: Option<TransformId>, depth: usize) -> Result<(), LoadError> {
        if depth > MAX_WALK_DEPTH {
            return Err(invalid(
                node.offset,
                name_of(node),
                format!("limit reached: scene nesting deeper than {MAX_WALK_DEPTH}"),
            ));
        }
        let n = node.effective();
        match n.type_name.as_str() {
            "Transform" => {
                let id = self.transforms.len();
                self.transforms.push(TransformNode {
                    name: node.def.clone().or_else(|| n.def.clone()),
                    parent,
                    translation: get_vec3(n, "translation", Vec3::ZERO),
                    rotation: get_rotation(n, "rotation"),
                    scale: get_vec3(n, "scale", Vec3::ONE),
                    scale_orientation: get_rotation(n, "scaleOrientation"),
                    center: get_vec3(n, "center", Vec3::ZERO),
                });
                self.transform_of.entry(ptr(node)).or_insert(id);
                for c in get_nodes(n, "children") {
                    self.walk(c, Some(id), depth + 1)?;
                }
            }
            "Group" | "Anchor" | "Billboard" | "Collision" => {
                for c in get_nodes(n, "children") {
                    self.walk(c, parent, depth + 1)?;
                }
            }
            "Switch" => {
                let which = get_i32(n, "whichChoice", -1);
                if let Some(c) = usize::try_from(which).ok().and_then(|w| get_nodes(n, "choice").get(w)) {
                    self.walk(c, parent, depth + 1)?;
                }
            }
            "LOD" => {
                if let Some(c) = get_nodes(n, "level").first() {
                    self.walk(c, parent, depth + 1)?;
                }
            }
            "Shape" => {
                if let Some(g) = self.shape_geometry(node)? {
                    // `g` comes from `shape_geometry`, which only hands out pushed ids.
                    let name = self.geometries.get(g).map(|m| m.name.clone()).unwrap_or_default();
                    self.instances.push(MeshInstance { geometry: g, parent });
                    self.report.instance_names.push(name);
                }
            }
            "Face" => {
                self.faces.push(node.clone());
                if let Some(fdp) = get_node(n, &["fdp"]) {
                    for c in get_nodes(fdp.effective(), "faceSceneGraph") {
                        self.walk(c, parent, depth + 1)?;
                    }
                }
            }
            _ => {
                // Unknown grouping nodes: draw their `children` if they have that field.
                for c in get_nodes(n, "children") {
                    self.walk(c, parent, depth + 1)?;
                }
            }
        }
        Ok(())
    }

    /// Geometry of a Shape (created on first use), `None` when it is not an IndexedFaceSet.
    fn shape_geometry(&mut self, shape: &NodeRef) -> Result<Option<GeometryId>, LoadError> {
        if let Some(&g) = self.geometry_of.get(&ptr(shape)) {
            return Ok(Some(g));
        }
        let s = shape.effective();
        let Some(geom) = get_node(s, &["geometry"]) else {
            self.report.skipped_shapes.push("(no geometry)".into());
            return Ok(None);
        };
        if geom.effective().type_name != "IndexedFaceSet" {
            self.report.skipped_shapes.push(geom.effective().type_name.clone());
            return Ok(None);
        }
        let name = shape.def.clone().or_else(|| s.def.clone()).or_else(|| geom.def.clone());
        let material = appearance(get_node(s, &["appearance"]));
        let g = self.ifs_geometry(geom, name, material)?;
        self.geometry_of.insert(ptr(shape), g);
        Ok(Some(g))
    }

    fn ifs_geometry(
        &mut self,
        ifs: &NodeRef,
        name: Option<String>,
        material: Material,
    ) -> Result<GeometryId, LoadError> {
        if let Some(&g) = self.geometry_of.get(&ptr(ifs)) {
            return Ok(g);
        }
        let name = name.unwrap_or_else(|| format!("mesh{}", self.geometries.len()));
        let geometry = indexed_face_set(ifs.effective(), name, material, &mut self.report)?;
        let id = self.geometries.len();
        self.geometries.push(geometry);
        self.geometry_of.insert(ptr(ifs), id);
        Ok(id)
    }

    /// FaceDefMesh / FaceDefTransform target -> geometry (FQ-4: Shape or IndexedFaceSet).
    fn mesh_target(&mut self, target: &NodeRef, at: Option<usize>, what: &str) -> Result<GeometryId, LoadError> {
        let t = target.effective();
        match t.type_name.as_str() {
            "Shape" => self.shape_geometry(target)?.ok_or_else(|| {
                invalid(
                    at,
                    what,
                    format!("faceSceneGraphNode {} is a Shape without an IndexedFaceSet", name_of(target)),
                )
            }),
            "IndexedFaceSet" => {
                let name = target.def.clone().or_else(|| t.def.clone());
                self.ifs_geometry(target, name, Material::default())
            }
            other => Err(invalid(
                at,
                what,
                format!("faceSceneGraphNode must be a Shape or an IndexedFaceSet (FQ-4), found {other}"),
            )),
        }
    }

    fn finish(mut self) -> Result<(Avatar, LoadReport), LoadError> {
        let mut feature_points: Vec<Option<Vec3>> = vec![None; NUM_FEATURE_POINTS];
        let mut have_points = false;
        let mut tables = Vec::new();
        let mut fit = None;
        let faces = std::mem::take(&mut self.faces);
        for face in &faces {
            let f = face.effective();
            if let Some(fdp) = get_node(f, &["fdp"]) {
                let fdp = fdp.effective();
                let points = fdp_points(fdp)?;
                if !have_points {
                    if let Some(p) = points {
                        feature_points = p;
                        have_points = true;
                    }
                }
                for (k, t) in get_nodes(fdp, "faceDefTables").iter().enumerate() {
                    tables.push(self.table(t, k)?);
                }
            }
            if let Some(fit_node) = get_node(f, &["fit"]) {
                if fit.is_none() {
                    fit = Some(fit_table(fit_node.effective())?);
                }
            }
            if let Some(fap) = get_node(f, &["fap"]) {
                check_fap_node(fap.effective())?;
            }
        }
        let mut avatar = Avatar {
            geometries: self.geometries,
            transforms: self.transforms,
            instances: self.instances,
            feature_points,
            tables,
            fit,
            fapu: None,
        };
        avatar.fapu = Fapu::from_feature_points(&avatar.feature_point_array()).ok();
        Ok((avatar, self.report))
    }

    fn table(&mut self, node: &NodeRef, k: usize) -> Result<FaceDefTable, LoadError> {
        let t = node.effective();
        if t.type_name != "FaceDefTables" {
            return Err(invalid(
                node.offset,
                format!("FDP.faceDefTables[{k}]"),
                format!("expected FaceDefTables, found {}", t.type_name),
            ));
        }
        let fap_id = get_i32(t, "fapID", 1);
        let what = format!("FaceDefTables[{k}] (fapID {fap_id})");
        let fap_id = u8::try_from(fap_id)
            .ok()
            .filter(|f| (1..=68).contains(f))
            .ok_or_else(|| invalid(offset_of(t, "fapID"), &what, "fapID must be 1..=68 (§1.3)"))?;
        let hls = get_i32(t, "highLevelSelect", 1);
        let high_level_select = u8::try_from(hls).ok().filter(|h| *h <= 64).ok_or_else(|| {
            invalid(offset_of(t, "highLevelSelect"), &what, format!("highLevelSelect {hls} outside 0..=64 (§1.3)"))
        })?;
        // Only FAPs 1 and 2 select with it; a low-level table's value has no meaning and is
        // kept as the field's default, so reading and writing agree (the writer omits it).
        let high_level_select = if fap_id <= 2 { high_level_select } else { 1 };
        let mut meshes = Vec::new();
        for (m, mesh) in get_nodes(t, "faceDefMesh").iter().enumerate() {
            meshes.push(self.def_mesh(mesh, &format!("{what} faceDefMesh[{m}]"))?);
        }
        let mut transforms = Vec::new();
        for (m, tr) in get_nodes(t, "faceDefTransform").iter().enumerate() {
            transforms.push(self.def_transform(tr, &format!("{what} faceDefTransform[{m}]"))?);
        }
        Ok(FaceDefTable { fap_id, high_level_select, meshes, transforms })
    }

    fn def_mesh(&mut self, node: &NodeRef, what: &str) -> Result<FaceDefMesh, LoadError> {
        let m = node.effective();
        if m.type_name != "FaceDefMesh" {
            return Err(invalid(m.offset, what, format!("expected FaceDefMesh, found {}", m.type_name)));
        }
        let target_at = offset_of(m, "faceSceneGraphNode");
        let target = get_node(m, &["faceSceneGraphNode"])
            .ok_or_else(|| invalid(target_at, what, "faceSceneGraphNode is NULL"))?;
        let geometry = self.mesh_target(target, target_at, what)?;
        let interval_borders = get_ints(m, "intervalBorders").to_vec();
        super::model::check_interval_borders(&interval_borders)
            .map_err(|r| invalid(offset_of(m, "intervalBorders"), what, r))?;
        let n_vertices = self.geometries.get(geometry).map(|g| g.positions.len()).unwrap_or(0);
        let mut coord_index = Vec::new();
        for &c in get_ints(m, "coordIndex") {
            match u32::try_from(c).ok().filter(|&c| (c as usize) < n_vertices) {
                Some(c) => coord_index.push(c),
                None => {
                    return Err(invalid(
                        offset_of(m, "coordIndex"),
                        what,
                        format!("coordIndex {c} outside the {n_vertices} points of {}", name_of(target)),
                    ))
                }
            }
        }
        let displacements: Vec<Vec3> = match m.get("displacements") {
            Some(FieldValue::MFVec3f(v)) => v.iter().map(|d| Vec3::from_array(*d)).collect(),
            _ => Vec::new(),
        };
        let k = interval_borders.len() - 1;
        let want = k.saturating_mul(coord_index.len());
        if displacements.len() != want {
            return Err(invalid(
                offset_of(m, "displacements"),
                what,
                format!(
                    "displacements has {} vectors, expected {k} intervals x {} coordIndex = {want} (§1.4)",
                    displacements.len(),
                    coord_index.len()
                ),
            ));
        }
        Ok(FaceDefMesh { geometry, interval_borders, coord_index, displacements })
    }

    fn def_transform(&mut self, node: &NodeRef, what: &str) -> Result<FaceDefTransform, LoadError> {
        let t = node.effective();
        if t.type_name != "FaceDefTransform" {
            return Err(invalid(t.offset, what, format!("expected FaceDefTransform, found {}", t.type_name)));
        }
        let target_at = offset_of(t, "faceSceneGraphNode");
        let target = get_node(t, &["faceSceneGraphNode"])
            .ok_or_else(|| invalid(target_at, what, "faceSceneGraphNode is NULL"))?;
        if target.effective().type_name != "Transform" {
            return Err(invalid(
                target_at,
                what,
                format!("faceSceneGraphNode must be a Transform, found {}", target.effective().type_name),
            ));
        }
        let transform = *self.transform_of.get(&ptr(target)).ok_or_else(|| {
            invalid(
                target_at,
                what,
                format!("Transform {} is not part of the rendered face scene graph", name_of(target)),
            )
        })?;
        let def = match get_i32(t, "fieldId", 1) {
            1 => {
                let r = match t.get("rotationDef") {
                    Some(FieldValue::SFRotation(r)) => *r,
                    _ => [0.0, 0.0, 1.0, 0.0],
                };
                let axis = Vec3::new(r[0], r[1], r[2]);
                if axis.length_squared() <= f32::EPSILON {
                    return Err(invalid(offset_of(t, "rotationDef"), what, "rotationDef has a zero axis"));
                }
                TransformDef::Rotation { axis: axis.normalize(), angle_factor: r[3] }
            }
            2 => TransformDef::Scale(get_vec3(t, "scaleDef", Vec3::ONE)),
            3 => TransformDef::Translation(get_vec3(t, "translationDef", Vec3::ZERO)),
            other => {
                return Err(invalid(
                    offset_of(t, "fieldId"),
                    what,
                    format!("fieldId {other}: 1 rotation, 2 scale, 3 translation (§1.5)"),
                ));
            }
        };
        Ok(FaceDefTransform { transform, def })
    }
}

fn appearance(app: Option<&NodeRef>) -> Material {
    let mut m = Material::default();
    let Some(app) = app else { return m };
    let a = app.effective();
    if let Some(mat) = get_node(a, &["material"]) {
        let mat = mat.effective();
        m.diffuse = get_vec3(mat, "diffuseColor", m.diffuse);
        m.specular = get_vec3(mat, "specularColor", m.specular);
        m.emissive = get_vec3(mat, "emissiveColor", m.emissive);
        m.ambient_intensity = get_f32(mat, "ambientIntensity", m.ambient_intensity);
        m.shininess = get_f32(mat, "shininess", m.shininess);
        m.transparency = get_f32(mat, "transparency", m.transparency);
    }
    if let Some(tex) = get_node(a, &["texture"]) {
        let tex = tex.effective();
        if tex.type_name == "ImageTexture" {
            if let Some(FieldValue::MFString(urls)) = tex.get("url") {
                m.texture_url = urls.first().cloned();
            }
        }
    }
    m
}

/// Split an index list at -1 (a last polygon without -1 counts).
fn polygons(index: &[i32]) -> impl Iterator<Item = &[i32]> {
    index.split(|&i| i == -1).enumerate().filter_map(move |(k, p)| {
        // `split` yields an empty tail after a final -1.
        if p.is_empty() && k > 0 {
            None
        } else {
            Some(p)
        }
    })
}

fn indexed_face_set(
    n: &Node,
    name: String,
    material: Material,
    report: &mut LoadReport,
) -> Result<Geometry, LoadError> {
    let what = format!("IndexedFaceSet of {name}");
    let coord = get_node(n, &["coord"]);
    let positions: Vec<Vec3> = match coord.map(|c| c.effective()).and_then(|c| c.get("point")) {
        Some(FieldValue::MFVec3f(p)) => p.iter().map(|v| Vec3::from_array(*v)).collect(),
        _ => Vec::new(),
    };
    let coord_def = coord.and_then(|c| c.def.clone().or_else(|| c.effective().def.clone()));
    let coord_index = get_ints(n, "coordIndex");
    let uvs: Option<Vec<Vec2>> = match get_node(n, &["texCoord"]).map(|c| c.effective()).and_then(|c| c.get("point")) {
        Some(FieldValue::MFVec2f(p)) => Some(p.iter().map(|v| Vec2::from_array(*v)).collect()),
        _ => None,
    };
    let tex_index = get_ints(n, "texCoordIndex");
    let tex_index = if tex_index.is_empty() { coord_index } else { tex_index };
    if uvs.is_some() && tex_index.len() != coord_index.len() {
        return Err(invalid(
            offset_of(n, "texCoordIndex"),
            &what,
            format!("texCoordIndex has {} entries, coordIndex {}", tex_index.len(), coord_index.len()),
        ));
    }
    let ccw = get_bool(n, "ccw", true);
    let convex = get_bool(n, "convex", true);
    let nv = positions.len();
    let check = |i: i32, len: usize, list: &str| -> Result<u32, LoadError> {
        u32::try_from(i)
            .ok()
            .filter(|&v| (v as usize) < len)
            .ok_or_else(|| invalid(offset_of(n, list), &what, format!("{list} {i} outside 0..{len}")))
    };
    let mut triangles = Vec::new();
    let mut corner_uvs: Vec<[Vec2; 3]> = Vec::new();
    let mut offset = 0usize;
    let mut tri_buf = Vec::new();
    for poly in polygons(coord_index) {
        let start = offset;
        offset += poly.len() + 1;
        let mut idx = Vec::with_capacity(poly.len());
        for &i in poly {
            idx.push(check(i, nv, "coordIndex")?);
        }
        if idx.len() < 3 {
            report.degenerate_polygons += usize::from(!idx.is_empty());
            continue;
        }
        tri_buf.clear();
        if convex || idx.len() == 3 {
            for k in 1..idx.len() - 1 {
                tri_buf.push([0, k, k + 1]);
            }
        } else {
            // Every entry of `idx` passed `check` against `positions.len()`.
            let pts: Vec<Vec3> = idx.iter().filter_map(|&i| positions.get(i as usize).copied()).collect();
            ear_clip(&pts, &mut tri_buf);
        }
        for t in &tri_buf {
            let [t0, t1, t2] = *t;
            let t = if ccw { [t0, t1, t2] } else { [t0, t2, t1] };
            let vertex = |k: usize| {
                idx.get(k).copied().ok_or_else(|| {
                    invalid(
                        offset_of(n, "coordIndex"),
                        &what,
                        format!("triangulation corner {k} outside a polygon of {} corners", idx.len()),
                    )
                })
            };
            triangles.push([vertex(t[0])?, vertex(t[1])?, vertex(t[2])?]);
            if let Some(uv) = &uvs {
                let mut c = [Vec2::ZERO; 3];
                for (slot, &corner) in c.iter_mut().zip(t.iter()) {
                    let ti = *tex_index.get(start + corner).unwrap_or(&-1);
                    *slot = *usize::try_from(ti).ok().and_then(|i| uv.get(i)).ok_or_else(|| {
                        invalid(
                            offset_of_any(n, &["texCoordIndex", "coordIndex"]),
                            &what,
                            format!("texCoordIndex {ti} outside 0..{}", uv.len()),
                        )
                    })?;
                }
                corner_uvs.push(c);
            }
        }
    }
    let normals = match get_node(n, &["normal"]).map(|c| c.effective()).and_then(|c| c.get("vector")) {
        Some(FieldValue::MFVec3f(v)) if get_bool(n, "normalPerVertex", true) && v.len() == nv => {
            let ni = get_ints(n, "normalIndex");
            (ni.is_empty() || ni == coord_index).then(|| v.iter().map(|x| Vec3::from_array(*x)).collect())
        }
        _ => None,
    };
    Ok(Geometry {
        name,
        coord_def,
        positions,
        triangles,
        corner_uvs: uvs.map(|_| corner_uvs),
        normals,
        crease_angle: get_f32(n, "creaseAngle", 0.0),
        solid: get_bool(n, "solid", true),
        material,
    })
}

/// Polygons with more corners than this are fan-triangulated even when `convex FALSE`: ear
/// clipping is O(n^3) in the worst case and the input is untrusted.
pub const MAX_EAR_CLIP_CORNERS: usize = 512;

/// Ear clipping of a simple polygon in its Newell-normal plane; falls back to a fan for what
/// remains when no ear is found (self-intersecting input) and for polygons of more than
/// [`MAX_EAR_CLIP_CORNERS`] corners. Output: corner index triples.
pub fn ear_clip(pts: &[Vec3], out: &mut Vec<[usize; 3]>) {
    let n = pts.len();
    if n > MAX_EAR_CLIP_CORNERS {
        for k in 1..n.saturating_sub(1) {
            out.push([0, k, k + 1]);
        }
        return;
    }
    let mut normal = Vec3::ZERO;
    for (&a, &b) in pts.iter().zip(pts.iter().cycle().skip(1)) {
        normal += Vec3::new((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
    }
    let (u, v) = if normal.length_squared() > 0.0 {
        let nn = normal.normalize();
        let u = nn.any_orthonormal_vector();
        (u, nn.cross(u))
    } else {
        (Vec3::X, Vec3::Y)
    };
    let cross = |a: Vec2, b: Vec2, c: Vec2| (b - a).perp_dot(c - a);
    // Remaining corners: (corner index, position in the polygon plane).
    let mut rem: Vec<(usize, Vec2)> = pts.iter().map(|p| Vec2::new(p.dot(u), p.dot(v))).enumerate().collect();
    let mut guard = 0;
    let mut ring = Vec::with_capacity(n + 2);
    while rem.len() > 3 && guard < n * n {
        guard += 1;
        // `ring` is `rem` with its last corner in front and its first at the back, so window k
        // is (previous, k-th, next) corner of `rem`.
        ring.clear();
        ring.extend(rem.last().into_iter().chain(rem.iter()).chain(rem.first()).copied());
        let mut clipped = false;
        for (k, w) in ring.windows(3).enumerate() {
            let &[(ia, a), (ib, b), (ic, c)] = w else { continue };
            if cross(a, b, c) <= 0.0 {
                continue; // reflex or degenerate corner
            }
            let inside = rem.iter().any(|&(j, p)| {
                j != ia && j != ib && j != ic && cross(a, b, p) >= 0.0 && cross(b, c, p) >= 0.0 && cross(c, a, p) >= 0.0
            });
            if !inside {
                out.push([ia, ib, ic]);
                rem.remove(k);
                clipped = true;
                break;
            }
        }
        if !clipped {
            break;
        }
    }
    if let Some((&(first, _), rest)) = rem.split_first() {
        for w in rest.windows(2) {
            if let &[(b, _), (c, _)] = w {
                out.push([first, b, c]);
            }
        }
    }
}

fn fdp_points(fdp: &Node) -> Result<Option<Vec<Option<Vec3>>>, LoadError> {
    let Some(c) = get_node(fdp, &["featurePointsCoord"]) else { return Ok(None) };
    let pts = match c.effective().get("point") {
        Some(FieldValue::MFVec3f(p)) => p.clone(),
        _ => Vec::new(),
    };
    if pts.len() > NUM_FEATURE_POINTS {
        return Err(invalid(
            offset_of(c.effective(), "point"),
            "FDP.featurePointsCoord",
            format!("{} points; the MPEG-4 feature point list has {NUM_FEATURE_POINTS} (§4.1)", pts.len()),
        ));
    }
    if let Some((name, FieldValue::SFNode(Some(tc)))) = fdp.get_any(&["textureCoord", "textureCoords"]) {
        let n = match tc.effective().get("point") {
            Some(FieldValue::MFVec2f(p)) => p.len(),
            _ => 0,
        };
        if n != pts.len() {
            return Err(invalid(
                offset_of(tc.effective(), "point"),
                format!("FDP.{name}"),
                format!("{n} texture coordinates for {} feature points (one per point, §1.2)", pts.len()),
            ));
        }
    }
    let mut out = vec![None; NUM_FEATURE_POINTS];
    for (slot, p) in out.iter_mut().zip(pts) {
        if p.iter().all(|c| c.abs() < ABSENT_POINT) {
            *slot = Some(Vec3::from_array(p));
        }
    }
    Ok(Some(out))
}

fn fit_table(n: &Node) -> Result<FitTable, LoadError> {
    if n.type_name != "FIT" {
        return Err(invalid(n.offset, "Face.fit", format!("expected FIT, found {}", n.type_name)));
    }
    let ints = |names: &[&str]| -> Vec<i32> {
        match n.get_any(names) {
            Some((_, FieldValue::MFInt32(v))) => v.clone(),
            _ => Vec::new(),
        }
    };
    let floats = |name: &str| -> Vec<f32> {
        match n.get(name) {
            Some(FieldValue::MFFloat(v)) => v.clone(),
            _ => Vec::new(),
        }
    };
    let faps = ints(&["FAPs"]);
    if let Some(bad) = faps.iter().find(|&&f| !(-1..=68).contains(&f)) {
        return Err(invalid(offset_of(n, "FAPs"), "FIT.FAPs", format!("{bad} outside -1..=68 (§1.6)")));
    }
    Ok(FitTable {
        faps,
        graph: ints(&["Graph", "graph"]),
        numerator_exp: ints(&["numeratorExp"]),
        denominator_exp: ints(&["denominatorExp"]),
        numerator_impulse: ints(&["numeratorImpulse"]),
        numerator_terms: ints(&["numeratorTerms"]),
        denominator_terms: ints(&["denominatorTerms"]),
        numerator_coefs: floats("numeratorCoefs"),
        denominator_coefs: floats("denominatorCoefs"),
    })
}

/// FAP, Viseme and Expression nodes: type and range checks (§1.7-1.9).
fn check_fap_node(n: &Node) -> Result<(), LoadError> {
    if n.type_name != "FAP" {
        return Err(invalid(n.offset, "Face.fap", format!("expected FAP, found {}", n.type_name)));
    }
    let range = |node: &Node, field: &str, max: i32| -> Result<(), LoadError> {
        let v = get_i32(node, field, 0);
        if (0..=max).contains(&v) {
            Ok(())
        } else {
            Err(invalid(
                offset_of(node, field),
                format!("{}.{field}", node.type_name),
                format!("{v} outside 0..={max}"),
            ))
        }
    };
    if let Some(v) = get_node(n, &["viseme"]) {
        let v = v.effective();
        for (f, max) in [("viseme_select1", 31), ("viseme_select2", 31), ("viseme_blend", 63)] {
            range(v, f, max)?;
        }
    }
    if let Some(e) = get_node(n, &["expression"]) {
        let e = e.effective();
        for (f, max) in [
            ("expression_select1", 31),
            ("expression_intensity1", 63),
            ("expression_select2", 31),
            ("expression_intensity2", 63),
        ] {
            range(e, f, max)?;
        }
    }
    Ok(())
}
