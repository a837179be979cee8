//! The canonical form of a scene's MPEG-4 face nodes, as `fba vrml` writes it: what the
//! loader accepts leniently is written back with the standard's names and node types, so
//! MPEG-4 scene encoders that check the node tables read the file.
//!
//! - FDP `textureCoords` becomes `textureCoord` (FQ-3), FIT `graph` becomes `Graph` (FQ-5);
//! - a FaceDefMesh whose `faceSceneGraphNode` is an IndexedFaceSet points at the Shape that
//!   holds it (FQ-4: the node table allows a Shape there, not a geometry); the Shape gets a
//!   DEF name if it had none, so the table can USE it;
//! - a low-level FaceDefTables (fapID 3..68) loses a `highLevelSelect` outside 1..64: the
//!   field selects a viseme or expression of FAPs 1 / 2 only.
//!
//! Sharing is kept: a node used twice is rebuilt once, so `DEF` / `USE` stay as they were.
//! Every change is reported as a [`Change`] naming the node and the rule.

use std::collections::{HashMap, HashSet};
use std::sync::Arc;

use crate::vrml::{FieldValue, Node, NodeRef, Scene, Statement};

/// One rewrite, for the user: which node, what was changed and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Change {
    /// The node's DEF name or type.
    pub node: String,
    /// What was written instead of what was read.
    pub what: String,
}

impl std::fmt::Display for Change {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.node, self.what)
    }
}

/// The scene with its face nodes in canonical form, and the changes made.
pub fn canonical_scene(scene: &Scene) -> (Scene, Vec<Change>) {
    let mut c = Canonicalizer::default();
    let mut seen = HashSet::new();
    for n in scene.nodes() {
        c.index_shapes(n, 0, &mut seen);
    }
    let mut seen = HashSet::new();
    for n in scene.nodes() {
        c.index_targets(n, 0, &mut seen);
    }
    let statements = scene
        .statements
        .iter()
        .map(|s| match s {
            Statement::Node(n) => Statement::Node(c.node(n, 0)),
            other => other.clone(),
        })
        .collect();
    (Scene { header: scene.header.clone(), statements }, c.changes)
}

/// The standard name of a field that the loader also accepts under a lenient spelling
/// (FQ-3, FQ-5).
fn standard_field_name(node_type: &str, field: &str) -> Option<&'static str> {
    match (node_type, field) {
        ("FDP", "textureCoords") => Some("textureCoord"),
        ("FIT", "graph") => Some("Graph"),
        _ => None,
    }
}

/// A low-level FaceDefTables' `highLevelSelect` outside 1..64 (it selects for FAPs 1 / 2 only).
fn stray_high_level_select(n: &Node) -> Option<i32> {
    let low_level = matches!(n.get("fapID"), Some(FieldValue::SFInt32(id)) if *id > 2);
    match n.get("highLevelSelect") {
        Some(FieldValue::SFInt32(v)) if low_level && !(1..=64).contains(v) => Some(*v),
        _ => None,
    }
}

/// A FaceDefMesh target that is an IndexedFaceSet rather than its Shape (FQ-4).
fn geometry_target(n: &Node) -> Option<&NodeRef> {
    match n.get("faceSceneGraphNode") {
        Some(FieldValue::SFNode(Some(t))) if n.type_name == "FaceDefMesh" && t.type_name == "IndexedFaceSet" => Some(t),
        _ => None,
    }
}

/// The lenient forms a scene uses, as [`canonical_scene`] would report them, without
/// rebuilding the tree (for the loader's warnings).
pub fn lenient_forms(scene: &Scene) -> Vec<Change> {
    let mut out = Vec::new();
    let mut seen = HashSet::new();
    for n in scene.nodes() {
        scan(n, 0, &mut seen, &mut out);
    }
    out
}

fn scan(n: &NodeRef, depth: usize, seen: &mut HashSet<*const Node>, out: &mut Vec<Change>) {
    if depth > MAX_DEPTH || !seen.insert(Arc::as_ptr(n)) {
        return;
    }
    let note = |what: String| Change { node: label(n), what };
    for f in &n.fields {
        if let Some(to) = standard_field_name(&n.type_name, &f.name) {
            out.push(note(format!("{} is spelled {to}", f.name)));
        }
    }
    if let Some(t) = geometry_target(n) {
        out.push(note(format!(
            "faceSceneGraphNode {} is an IndexedFaceSet; the node table allows its Shape (FQ-4)",
            label(t)
        )));
    }
    if let Some(v) = stray_high_level_select(n) {
        out.push(note(format!("highLevelSelect {v} outside 1..64 (unused by a low-level table)")));
    }
    for c in n.children() {
        scan(c, depth + 1, seen, out);
    }
}

/// Deeper than the parser's default limit: a tree this deep is returned as it is.
const MAX_DEPTH: usize = 1024;

#[derive(Default)]
struct Canonicalizer {
    /// IndexedFaceSet -> the Shape whose geometry it is (the first one found).
    shape_of: HashMap<*const Node, NodeRef>,
    /// DEF names in use, to name a Shape that needs one.
    names: HashSet<String>,
    /// Shapes that a FaceDefMesh will USE, with the DEF name they get.
    needs_def: HashMap<*const Node, String>,
    /// Rebuilt nodes, so shared nodes stay shared.
    done: HashMap<*const Node, NodeRef>,
    changes: Vec<Change>,
}

fn label(n: &Node) -> String {
    n.def.clone().unwrap_or_else(|| n.type_name.clone())
}

impl Canonicalizer {
    /// Pass 1: DEF names, and the Shape of every IndexedFaceSet.
    fn index_shapes(&mut self, n: &NodeRef, depth: usize, seen: &mut HashSet<*const Node>) {
        if depth > MAX_DEPTH || !seen.insert(Arc::as_ptr(n)) {
            return;
        }
        if let Some(d) = &n.def {
            self.names.insert(d.clone());
        }
        if n.type_name == "Shape" {
            if let Some(FieldValue::SFNode(Some(g))) = n.get("geometry") {
                self.shape_of.entry(Arc::as_ptr(g)).or_insert_with(|| n.clone());
            }
        }
        for child in n.children() {
            self.index_shapes(child, depth + 1, seen);
        }
    }

    /// Pass 2: the Shapes that FaceDefMesh targets will point at get their DEF names now, so
    /// that a Shape rebuilt before its table is already named.
    fn index_targets(&mut self, n: &NodeRef, depth: usize, seen: &mut HashSet<*const Node>) {
        if depth > MAX_DEPTH || !seen.insert(Arc::as_ptr(n)) {
            return;
        }
        if let Some(target) = geometry_target(n) {
            if let Some(shape) = self.shape_of.get(&Arc::as_ptr(target)).cloned() {
                self.shape_name(&shape, target);
            }
        }
        for child in n.children() {
            self.index_targets(child, depth + 1, seen);
        }
    }

    fn shape_name(&mut self, shape: &NodeRef, ifs: &Node) -> String {
        if let Some(d) = &shape.def {
            return d.clone();
        }
        if let Some(d) = self.needs_def.get(&Arc::as_ptr(shape)) {
            return d.clone();
        }
        let base = ifs.def.as_deref().map_or_else(|| "FaceShape".to_string(), |d| format!("{d}_Shape"));
        let mut name = base.clone();
        let mut k = 2;
        while self.names.contains(&name) {
            name = format!("{base}_{k}");
            k += 1;
        }
        self.names.insert(name.clone());
        self.needs_def.insert(Arc::as_ptr(shape), name.clone());
        name
    }

    fn node(&mut self, n: &NodeRef, depth: usize) -> NodeRef {
        let key = Arc::as_ptr(n);
        if let Some(d) = self.done.get(&key) {
            return d.clone();
        }
        if depth > MAX_DEPTH {
            return n.clone();
        }
        let mut out: Node = (**n).clone();
        for f in &mut out.fields {
            if let Some(to) = standard_field_name(&n.type_name, &f.name) {
                self.changes.push(Change { node: label(n), what: format!("field {} written as {to}", f.name) });
                f.name = to.to_string();
            }
        }
        if let Some(target) = geometry_target(n) {
            if let Some(shape) = self.shape_of.get(&Arc::as_ptr(target)).cloned() {
                let name = self.shape_name(&shape, target);
                self.changes.push(Change {
                    node: label(n),
                    what: format!(
                        "faceSceneGraphNode {} points at its Shape {name} (the node table allows a Shape, FQ-4)",
                        label(target)
                    ),
                });
                out.set("faceSceneGraphNode", FieldValue::SFNode(Some(shape)));
            }
        }
        if let Some(v) = stray_high_level_select(n) {
            self.changes.push(Change {
                node: label(n),
                what: format!("highLevelSelect {v} left out (range 1..64; only FAPs 1 and 2 use it)"),
            });
            out.fields.retain(|f| f.name != "highLevelSelect");
        }
        // Child nodes are rebuilt in place; other values were cloned once with the node.
        for f in &mut out.fields {
            match &mut f.value {
                FieldValue::SFNode(Some(c)) => *c = self.node(c, depth + 1),
                FieldValue::MFNode(cs) => {
                    for c in cs.iter_mut() {
                        *c = self.node(c, depth + 1);
                    }
                }
                _ => {}
            }
        }
        if let Some(name) = self.needs_def.get(&key) {
            out.def = Some(name.clone());
        }
        let rebuilt = Arc::new(out);
        self.done.insert(key, rebuilt.clone());
        rebuilt
    }
}
