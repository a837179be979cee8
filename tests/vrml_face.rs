//! Scene -> Avatar loading (face nodes, validation) and Avatar -> VRML writing.

use std::path::Path;

use fba::face::load::{avatar_from_scene, LoadError};
use fba::face::write::{avatar_to_scene, avatar_to_vrml};
use fba::face::{Avatar, TransformDef};
use fba::fap::tables::fp;
use fba::vrml;

fn fixture(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/vrml").join(name)
}

fn load_text(text: &str) -> Result<Avatar, LoadError> {
    avatar_from_scene(&vrml::parse(text.as_bytes(), "t.wrl").unwrap())
}

#[test]
fn skeleton_loads_every_face_node() {
    let a = Avatar::load(&fixture("face_skeleton.wrl")).unwrap();
    assert_eq!(a.geometries.len(), 2);
    assert_eq!(a.instances.len(), 3, "EYEBALL is USEd under a second Transform");
    let skin = &a.geometries[0];
    assert_eq!(skin.name, "SKIN");
    assert_eq!(skin.coord_def.as_deref(), Some("SKIN_COORD"));
    assert_eq!(skin.positions.len(), 12);
    assert_eq!(skin.triangles.len(), 12, "6 quads -> 12 triangles");
    assert_eq!(skin.triangles[0], [0, 1, 5]);
    assert_eq!(skin.corner_uvs.as_ref().unwrap().len(), 12);
    assert_eq!(skin.crease_angle, 1.2);
    assert_eq!(skin.material.texture_url.as_deref(), Some("skin.png"));
    assert!(!a.geometries[1].solid);
    // Transforms: HEAD, LEYE, REYE.
    let names: Vec<_> = a.transforms.iter().map(|t| t.name.clone().unwrap()).collect();
    assert_eq!(names, ["HEAD", "LEYE", "REYE"]);
    assert_eq!(a.transforms[1].parent, Some(0));
    // Feature points and FAPU.
    assert_eq!(a.feature_points.iter().filter(|p| p.is_some()).count(), 84);
    assert_eq!(a.feature_points[fp(3, 5).slot().unwrap()], Some(glam::Vec3::new(0.3, 0.4, 0.5)));
    let fapu = a.fapu.unwrap();
    assert!((fapu.es - 0.6 / 1024.0).abs() < 1e-9, "{fapu:?}");
    // Tables.
    assert_eq!(a.tables.len(), 4);
    let t3 = &a.tables[0];
    assert_eq!((t3.fap_id, t3.meshes.len()), (3, 1));
    assert_eq!(t3.meshes[0].geometry, 0);
    assert_eq!(t3.meshes[0].coord_index, [1, 2]);
    assert_eq!(t3.meshes[0].displacements.len(), 2);
    assert_eq!(a.tables[1].meshes[0].interval_borders, [-1000, 0, 500, 1000]);
    let t23 = &a.tables[2];
    assert_eq!(t23.transforms[0].transform, 1);
    assert_eq!(t23.transforms[0].def, TransformDef::Rotation { axis: glam::Vec3::Y, angle_factor: 1.0 });
    assert_eq!((a.tables[3].fap_id, a.tables[3].high_level_select), (1, 4));
    let fit = a.fit.as_ref().unwrap();
    assert_eq!(fit.faps, [3, -1, 4, 5, -1]);
    assert_eq!(fit.numerator_coefs, [0.5, -0.25]);
}

#[test]
fn alias_spellings_and_ifs_target() {
    let a = Avatar::load(&fixture("face_aliases.wrl")).unwrap();
    assert_eq!(a.tables[0].meshes[0].geometry, 0, "FaceDefMesh may point at the IndexedFaceSet (FQ-4)");
    assert_eq!(a.fit.as_ref().unwrap().graph, [0, 1], "graph alias (FQ-5)");
    assert_eq!(a.feature_points.iter().filter(|p| p.is_some()).count(), 3);
    assert!(a.fapu.is_none());
}

#[test]
fn ccw_false_is_flipped_and_concave_polygons_clipped() {
    let text = "Shape { geometry IndexedFaceSet { ccw FALSE convex FALSE
        coord Coordinate { point [ 0 0 0, 2 0 0, 2 2 0, 1 1 0, 0 2 0 ] }
        coordIndex [ 0 4 3 2 1 -1 ] } }";
    let a = load_text(text).unwrap();
    let g = &a.geometries[0];
    assert_eq!(g.triangles.len(), 3);
    for t in &g.triangles {
        let p: Vec<glam::Vec3> = t.iter().map(|&i| g.positions[i as usize]).collect();
        let n = (p[1] - p[0]).cross(p[2] - p[0]);
        assert!(n.z > 0.0, "triangle {t:?} not CCW seen from +z");
        // No triangle may cover the notch point (1, 1.5).
        let c = (p[0] + p[1] + p[2]) / 3.0;
        assert!(!(c.x > 0.9 && c.x < 1.1 && c.y > 1.2), "{t:?}");
    }
}

#[test]
fn validation_errors() {
    let base = |mesh: &str| {
        format!(
            "Face {{ fdp FDP {{ faceSceneGraph [ DEF S Shape {{ geometry IndexedFaceSet {{
             coord Coordinate {{ point [ 0 0 0, 1 0 0, 0 1 0 ] }} coordIndex [ 0 1 2 ] }} }} DEF T Transform {{ }} ]
             faceDefTables [ FaceDefTables {{ fapID 3 {mesh} }} ] }} }}"
        )
    };
    let cases = [
        ("faceDefMesh FaceDefMesh { faceSceneGraphNode USE S intervalBorders [ 0 10 ] coordIndex [ 0 ] displacements [ ] }", "expected 1 intervals x 1 coordIndex = 1"),
        ("faceDefMesh FaceDefMesh { faceSceneGraphNode USE S intervalBorders [ 10 0 ] coordIndex [ 0 ] displacements [ 0 0 0 ] }", "increase strictly"),
        ("faceDefMesh FaceDefMesh { faceSceneGraphNode USE S intervalBorders [ 1 10 ] coordIndex [ 0 ] displacements [ 0 0 0 ] }", "[1 .. 10] do not span 0"),
        ("faceDefMesh FaceDefMesh { faceSceneGraphNode USE S intervalBorders [ -10 -1 ] coordIndex [ 0 ] displacements [ 0 0 0 ] }", "[-10 .. -1] do not span 0"),
        ("faceDefMesh FaceDefMesh { faceSceneGraphNode USE S intervalBorders [ 0 10 ] coordIndex [ 3 ] displacements [ 0 0 0 ] }", "coordIndex 3 outside the 3 points"),
        ("faceDefMesh FaceDefMesh { faceSceneGraphNode USE T intervalBorders [ 0 10 ] coordIndex [ 0 ] displacements [ 0 0 0 ] }", "must be a Shape or an IndexedFaceSet"),
        ("faceDefTransform FaceDefTransform { faceSceneGraphNode USE S fieldId 1 }", "must be a Transform"),
        ("faceDefTransform FaceDefTransform { faceSceneGraphNode USE T fieldId 7 }", "fieldId 7"),
    ];
    for (mesh, want) in cases {
        let e = load_text(&base(mesh)).unwrap_err().to_string();
        assert!(e.contains(want), "{mesh}: {e}");
        assert!(e.contains("fapID 3"), "{e}");
    }
    assert!(load_text(&base(
        "faceDefTransform FaceDefTransform { faceSceneGraphNode USE T fieldId 3 translationDef 0 1 0 }"
    ))
    .is_ok());
    let e = load_text("Face { fdp FDP { faceDefTables [ FaceDefTables { fapID 69 } ] } }").unwrap_err();
    assert!(e.to_string().contains("fapID must be 1..=68"), "{e}");
    let e =
        load_text("Shape { geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0 ] } coordIndex [ 0 0 5 ] } }")
            .unwrap_err();
    assert!(e.to_string().contains("coordIndex 5 outside 0..1"), "{e}");
    let e = load_text("Face { fap FAP { viseme Viseme { viseme_blend 64 } } }").unwrap_err();
    assert!(e.to_string().contains("viseme_blend"), "{e}");
}

#[test]
fn load_error_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.wrl");
    std::fs::write(&p, "Shape { geometry IndexedFaceSet { coordIndex [ 0 1 2 ] } }").unwrap();
    let e = Avatar::load(&p).unwrap_err().to_string();
    // file:line:column of the offending value (the coordIndex list), then the node and rule.
    assert!(e.starts_with(&format!("{}:1:46: IndexedFaceSet of mesh0: coordIndex 0 outside 0..0", p.display())), "{e}");
    let e = Avatar::load(&dir.path().join("missing.wrl")).unwrap_err();
    assert!(matches!(e, LoadError::Io(_)));
}

fn assert_same_avatar(a: &Avatar, b: &Avatar) {
    assert_eq!(a.geometries.len(), b.geometries.len());
    for (x, y) in a.geometries.iter().zip(&b.geometries) {
        assert_eq!(x.name, y.name);
        assert_eq!(x.positions, y.positions);
        assert_eq!(x.triangles, y.triangles);
        assert_eq!(x.corner_uvs, y.corner_uvs);
        assert_eq!(x.normals, y.normals);
        assert_eq!(x.material, y.material);
        assert_eq!((x.solid, x.crease_angle), (y.solid, y.crease_angle));
    }
    assert_eq!(a.instances, b.instances);
    assert_eq!(a.transforms.len(), b.transforms.len());
    for (x, y) in a.transforms.iter().zip(&b.transforms) {
        assert_eq!(x.parent, y.parent);
        assert!(x.local_matrix().abs_diff_eq(y.local_matrix(), 1e-5));
    }
    assert_eq!(a.feature_points, b.feature_points);
    assert_eq!(a.tables, b.tables);
    assert_eq!(a.fit, b.fit);
    assert_eq!(a.fapu, b.fapu);
}

#[test]
fn avatar_write_round_trips() {
    for name in ["face_skeleton.wrl", "face_aliases.wrl", "max_style.wrl", "syntax_tour.wrl"] {
        let a = Avatar::load(&fixture(name)).unwrap();
        let text = avatar_to_vrml(&a);
        let b = avatar_from_scene(&vrml::parse(text.as_bytes(), name).unwrap())
            .unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
        assert_same_avatar(&a, &b);
        // Second generation is textually stable.
        assert_eq!(avatar_to_vrml(&b), text, "{name}");
    }
}

#[test]
fn written_face_is_gpac_shaped() {
    let a = Avatar::load(&fixture("face_skeleton.wrl")).unwrap();
    let scene = avatar_to_scene(&a);
    let text = vrml::write(&scene);
    assert!(text.contains("faceSceneGraphNode USE SKIN"), "FaceDefMesh targets the Shape (FQ-4)");
    assert!(text.contains("faceSceneGraphNode USE LEYE"));
    assert!(text.contains("DEF SKIN_COORD Coordinate"));
    assert!(text.contains("FAPs") && text.contains("Graph"));
    assert!(!text.contains("0x"), "decimal SFInt32 only (FQ-7)");
    // The deformed Coordinate can be found by name.
    assert!(scene.find_def("SKIN_COORD").is_some());
}

#[test]
fn huge_concave_polygon_is_bounded() {
    // A 20,000-corner star with convex FALSE: fan fallback, no O(n^3) stall.
    let n = 20_000;
    let mut pts = String::new();
    for k in 0..n {
        let a = k as f32 / n as f32 * std::f32::consts::TAU;
        let r = if k % 2 == 0 { 1.0 } else { 0.5 };
        pts.push_str(&format!("{} {} 0, ", r * a.cos(), r * a.sin()));
    }
    let idx: String = (0..n).map(|k| format!("{k} ")).collect();
    let text = format!("Shape {{ geometry IndexedFaceSet {{ convex FALSE coord Coordinate {{ point [ {pts} ] }} coordIndex [ {idx} ] }} }}");
    let a = load_text(&text).unwrap();
    assert_eq!(a.geometries[0].triangles.len(), n - 2);
}

#[test]
fn dangling_references_are_left_out_when_writing() {
    // A hand-built avatar whose instance, FaceDefMesh and FaceDefTransform point past its
    // geometries and transforms: the writer leaves those out instead of panicking.
    let mut a = Avatar::load(&fixture("face_skeleton.wrl")).unwrap();
    let (ng, nt) = (a.geometries.len(), a.transforms.len());
    let instances = a.instances.len();
    a.instances.push(fba::face::MeshInstance { geometry: ng + 5, parent: None });
    let table = a.tables.iter_mut().find(|t| !t.meshes.is_empty()).unwrap();
    let mut mesh = table.meshes[0].clone();
    mesh.geometry = ng + 1;
    let meshes = table.meshes.len();
    table.meshes.push(mesh);
    let fap = table.fap_id;
    table.transforms.push(fba::face::FaceDefTransform { transform: nt + 3, def: TransformDef::Scale(glam::Vec3::ONE) });
    let transforms = table.transforms.len() - 1;
    let text = avatar_to_vrml(&a);
    let b = avatar_from_scene(&vrml::parse(text.as_bytes(), "dangling.wrl").unwrap()).unwrap();
    assert_eq!(b.geometries.len(), ng);
    assert_eq!(b.instances.len(), instances);
    let t = b.tables.iter().find(|t| t.fap_id == fap).unwrap();
    assert_eq!(t.meshes.len(), meshes);
    assert_eq!(t.transforms.len(), transforms);
}

#[test]
fn synthetic_benchmark_file_loads_as_an_avatar() {
    let text = fba::vrml::synth::ifs_heavy(1);
    let scene = fba::vrml::parse(&text, "synth").unwrap();
    let a = fba::face::load::avatar_from_scene(&scene).unwrap();
    assert_eq!(a.geometries[0].positions.len(), 10_000);
    assert_eq!(a.geometries[0].triangles.len(), 2 * 99 * 99);
}
