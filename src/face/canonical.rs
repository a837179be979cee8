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
    match n.type_name.as_str() {
        "FDP" if n.get("textureCoords").is_some() => {
            out.push(note("textureCoords is spelled textureCoord (FQ-3)".into()))
        }
        "FIT" if n.get("graph").is_some() => out.push(note("graph is spelled Graph (FQ-5)".into())),
        "FaceDefMesh" => {
            if let Some(FieldValue::SFNode(Some(t))) = n.get("faceSceneGraphNode") {
                if t.type_name == "IndexedFaceSet" {
                    out.push(note(format!(
                        "faceSceneGraphNode {} is an IndexedFaceSet; the node table allows its Shape (FQ-4)",
                        label(t)
                    )));
                }
            }
        }
        "FaceDefTables" => {
            let low_level = matches!(n.get("fapID"), Some(FieldValue::SFInt32(id)) if *id > 2);
            if let Some(FieldValue::SFInt32(v)) = n.get("highLevelSelect") {
                if low_level && !(1..=64).contains(v) {
                    out.push(note(format!("highLevelSelect {v} outside 1..64 (unused by a low-level table)")));
                }
            }
        }
        _ => {}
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
        if n.type_name == "FaceDefMesh" {
            if let Some(FieldValue::SFNode(Some(target))) = n.get("faceSceneGraphNode") {
                if let Some(shape) = self.shape_of.get(&Arc::as_ptr(target)).cloned() {
                    self.shape_name(&shape, target);
                }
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
            let renamed = match (n.type_name.as_str(), f.name.as_str()) {
                ("FDP", "textureCoords") => Some("textureCoord"),
                ("FIT", "graph") => Some("Graph"),
                _ => None,
            };
            if let Some(to) = renamed {
                self.changes.push(Change { node: label(n), what: format!("field {} written as {to}", f.name) });
                f.name = to.to_string();
            }
            if n.type_name == "FaceDefMesh" && f.name == "faceSceneGraphNode" {
                if let FieldValue::SFNode(Some(target)) = &f.value {
                    if target.type_name == "IndexedFaceSet" {
                        if let Some(shape) = self.shape_of.get(&Arc::as_ptr(target)).cloned() {
                            let name = self.shape_name(&shape, target);
                            self.changes.push(Change {
                                node: label(n),
                                what: format!(
                                    "faceSceneGraphNode {} points at its Shape {name} (the node table allows a Shape, FQ-4)",
                                    label(target)
                                ),
                            });
                            f.value = FieldValue::SFNode(Some(shape));
                        }
                    }
                }
            }
            if n.type_name == "FaceDefTables" && f.name == "highLevelSelect" {
                let low_level = matches!(n.get("fapID"), Some(FieldValue::SFInt32(id)) if *id > 2);
                if let FieldValue::SFInt32(v) = f.value {
                    if low_level && !(1..=64).contains(&v) {
                        self.changes.push(Change {
                            node: label(n),
                            what: format!("highLevelSelect {v} left out (range 1..64; only FAPs 1 and 2 use it)"),
                        });
                        f.name.clear();
                    }
                }
            }
        }
        out.fields.retain(|f| !f.name.is_empty());
        for f in &mut out.fields {
            f.value = self.value(&f.value, depth);
        }
        if let Some(name) = self.needs_def.get(&key) {
            out.def = Some(name.clone());
        }
        let rebuilt = Arc::new(out);
        self.done.insert(key, rebuilt.clone());
        rebuilt
    }

    fn value(&mut self, v: &FieldValue, depth: usize) -> FieldValue {
        match v {
            FieldValue::SFNode(Some(n)) => FieldValue::SFNode(Some(self.node(n, depth + 1))),
            FieldValue::MFNode(ns) => FieldValue::MFNode(ns.iter().map(|n| self.node(n, depth + 1)).collect()),
            other => other.clone(),
        }
    }
}
