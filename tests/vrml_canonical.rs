//! The canonical writer: every sample and fixture avatar, written by `fba vrml` (the tree
//! rewritten, `fba::face::canonical`) and by the avatar writer (`fba::face::write`), uses
//! only the standard's field names, keeps `highLevelSelect` in 1..64, points every
//! FaceDefMesh at a Shape, and parses back to the same avatar, value for value.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::path::PathBuf;
use std::process::Command;

use fba::face::canonical::canonical_scene;
use fba::face::load::avatar_from_scene;
use fba::face::write::avatar_to_vrml;
use fba::face::Avatar;
use fba::vrml::{FieldValue, Node, NodeRef, Scene};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every avatar file the repository ships: samples and face fixtures.
fn avatars() -> Vec<PathBuf> {
    let f = root().join("tests/fixtures/vrml");
    vec![
        root().join("samples/avatar.wrl"),
        root().join("samples/human.wrl"),
        f.join("face_skeleton.wrl"),
        f.join("face_aliases.wrl"),
        f.join("zero_inside_segments.wrl"),
    ]
}

fn walk<'a>(n: &'a NodeRef, out: &mut Vec<&'a NodeRef>) {
    out.push(n);
    for c in n.children() {
        walk(c, out);
    }
}

fn all_nodes(scene: &Scene) -> Vec<&NodeRef> {
    let mut out = Vec::new();
    for n in scene.nodes() {
        walk(n, &mut out);
    }
    out
}

/// The canonical-form rules; returns the broken ones.
fn violations(scene: &Scene) -> Vec<String> {
    let mut bad = Vec::new();
    let field_names = |n: &Node| n.fields.iter().map(|f| f.name.clone()).collect::<Vec<_>>();
    for n in all_nodes(scene) {
        match n.type_name.as_str() {
            "FDP" if n.get("textureCoords").is_some() => bad.push("FDP.textureCoords".into()),
            "FIT" if n.get("graph").is_some() => bad.push("FIT.graph".into()),
            "FaceDefTables" => {
                if let Some(FieldValue::SFInt32(v)) = n.get("highLevelSelect") {
                    if !(1..=64).contains(v) {
                        bad.push(format!("highLevelSelect {v} in {:?}", field_names(n)));
                    }
                }
            }
            "FaceDefMesh" => match n.get("faceSceneGraphNode") {
                Some(FieldValue::SFNode(Some(t))) if t.type_name == "Shape" => {}
                other => bad.push(format!("FaceDefMesh target {:?}", other.map(|v| format!("{v:?}").len()))),
            },
            _ => {}
        }
    }
    bad
}

/// The avatar without the names a writer chooses (geometry and Coordinate DEF names).
fn unnamed(a: &Avatar) -> Avatar {
    let mut a = a.clone();
    for g in &mut a.geometries {
        g.name.clear();
        g.coord_def = None;
    }
    a
}

fn parse(text: &[u8], name: &str) -> Scene {
    fba::vrml::parse(text, name).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn tree_rewrite_is_canonical_and_keeps_the_avatar() {
    for path in avatars() {
        let name = path.display().to_string();
        let scene = parse(&std::fs::read(&path).unwrap(), &name);
        let before = avatar_from_scene(&scene).unwrap();
        let (canon, _changes) = canonical_scene(&scene);
        let text = fba::vrml::write(&canon);
        let back = parse(text.as_bytes(), &name);
        assert_eq!(violations(&back), Vec::<String>::new(), "{name}");
        // A Shape that a FaceDefMesh now USEs got a DEF name, which names its geometry.
        assert_eq!(unnamed(&avatar_from_scene(&back).unwrap()), unnamed(&before), "{name}: another avatar");
    }
}

#[test]
fn avatar_writer_is_canonical_and_round_trips() {
    for path in avatars() {
        let name = path.display().to_string();
        let avatar = avatar_from_scene(&parse(&std::fs::read(&path).unwrap(), &name)).unwrap();
        let text = avatar_to_vrml(&avatar);
        let back = parse(text.as_bytes(), &name);
        assert_eq!(violations(&back), Vec::<String>::new(), "{name}");
        let once = avatar_from_scene(&back).unwrap();
        // The writer names what it writes (Shapes, and Coordinates so a ROUTE can reach
        // them); apart from those names the avatar is the same, and a second pass is exact.
        assert_eq!(unnamed(&once), unnamed(&avatar), "{name}");
        let twice = avatar_from_scene(&parse(avatar_to_vrml(&once).as_bytes(), &name)).unwrap();
        assert_eq!(twice, once, "{name}: writing is not a fixpoint");
    }
}

#[test]
fn lenient_spellings_are_rewritten_and_reported() {
    let path = root().join("tests/fixtures/vrml/face_aliases.wrl");
    let scene = parse(&std::fs::read(&path).unwrap(), "face_aliases.wrl");
    assert!(!violations(&scene).is_empty(), "the fixture has the lenient forms");
    let (canon, changes) = canonical_scene(&scene);
    let said: Vec<String> = changes.iter().map(ToString::to_string).collect();
    assert_eq!(said.len(), 3, "{said:?}");
    assert!(said.iter().any(|c| c.contains("textureCoords written as textureCoord")), "{said:?}");
    assert!(said.iter().any(|c| c.contains("graph written as Graph")), "{said:?}");
    assert!(said.iter().any(|c| c.contains("faceSceneGraphNode LIPS points at its Shape LIPS_Shape")), "{said:?}");
    assert!(violations(&canon).is_empty());
    let text = fba::vrml::write(&canon);
    assert!(text.contains("DEF LIPS_Shape Shape"), "{text}");
    assert!(text.contains("faceSceneGraphNode USE LIPS_Shape"), "{text}");
}

#[test]
fn low_level_high_level_select_out_of_range_is_dropped() {
    let text = b"#VRML V2.0 utf8
Face { fdp FDP { faceSceneGraph [ DEF S Shape { geometry IndexedFaceSet {
  coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 ] } } ]
  faceDefTables [ FaceDefTables { fapID 3 highLevelSelect 0 faceDefMesh FaceDefMesh {
    faceSceneGraphNode USE S intervalBorders [ 0 10 ] coordIndex [ 0 ] displacements [ 0 1 0 ] } } ] } }";
    let scene = parse(text, "hls.wrl");
    let (canon, changes) = canonical_scene(&scene);
    assert_eq!(changes.len(), 1, "{changes:?}");
    assert!(violations(&canon).is_empty());
    assert_eq!(avatar_from_scene(&canon).unwrap(), avatar_from_scene(&scene).unwrap());
}

#[test]
fn fba_vrml_writes_the_canonical_form() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("canon.wrl");
    let res = Command::new(env!("CARGO_BIN_EXE_fba"))
        .arg("vrml")
        .arg(root().join("tests/fixtures/vrml/face_aliases.wrl"))
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(res.status.success(), "{}", String::from_utf8_lossy(&res.stderr));
    let err = String::from_utf8_lossy(&res.stderr);
    assert_eq!(err.matches("fba: note:").count(), 3, "{err}");
    let back = parse(&std::fs::read(&out).unwrap(), "canon.wrl");
    assert!(violations(&back).is_empty());
}

#[test]
fn loader_reports_the_lenient_forms_it_accepts() {
    for path in avatars() {
        let (_, report) = fba::face::load::load_file(&path).unwrap();
        let want = if path.ends_with("face_aliases.wrl") { 3 } else { 0 };
        assert_eq!(report.lenient.len(), want, "{}: {:?}", path.display(), report.lenient);
    }
}
