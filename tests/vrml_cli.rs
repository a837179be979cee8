//! `fba inspect` and `fba vrml` end to end, and a cross-check of our written files with Castle
//! Game Engine's `tovrmlx3d` (Debian package `view3dscene`) when it is installed.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use fba::face::load::avatar_from_scene;
use fba::face::Avatar;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/vrml").join(name)
}

fn fba() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fba"))
}

#[test]
fn inspect_json_lists_instances_feature_points_and_faps() {
    let out = fba().args(["inspect", "--json", "-"]).arg(fixture("face_skeleton.wrl")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let meshes = v["meshes"].as_array().unwrap();
    assert_eq!(meshes.len(), 3);
    assert_eq!(meshes[0]["name"], "SKIN");
    assert_eq!(meshes[0]["vertices"], 12);
    assert_eq!(meshes[0]["triangles"], 12);
    assert_eq!(meshes[0]["bounds"]["min"][0].as_f64().unwrap() as f32, -0.6);
    // The USEd eyeball under REYE is a second instance with its own world bounds.
    assert_eq!(meshes[1]["name"], "EYEBALL");
    assert_eq!(meshes[2]["name"], "EYEBALL");
    assert!(meshes[2]["bounds"]["min"][0].as_f64().unwrap() < 0.0);
    assert_eq!(v["feature_points"].as_array().unwrap().len(), 84);
    let faps = v["faps"].as_array().unwrap();
    assert_eq!(faps[0]["fap"], 3);
    assert_eq!(faps[0]["meshes"][0], "SKIN");
    assert_eq!(faps[2]["transforms"][0], "LEYE");
}

#[test]
fn inspect_counts_proto_instances() {
    let out = fba().args(["inspect", "--json", "-"]).arg(fixture("syntax_tour.wrl")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // TABLE holds TOP, two Leg PROTO instances and TOP again; TABLE is USEd once more.
    assert_eq!(v["meshes"].as_array().unwrap().len(), 8);
    let text = fba().arg("inspect").arg(fixture("syntax_tour.wrl")).output().unwrap();
    assert!(String::from_utf8_lossy(&text.stdout).contains("8 mesh instance(s)"));
}

#[test]
fn inspect_reports_parse_errors_with_location() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.wrl");
    std::fs::write(&p, "#VRML V2.0 utf8\nGroup { children [ Shape { } ]\n").unwrap();
    let out = fba().arg("inspect").arg(&p).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.wrl:3:1: syntax error: expected a field name or '}' closing the node, found end of file"),
        "{err}"
    );
}

#[test]
fn vrml_rewrite_keeps_names_and_geometry() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["max_style.wrl", "face_skeleton.wrl", "syntax_tour.wrl"] {
        let out = dir.path().join(name);
        let st = fba().arg("vrml").arg(fixture(name)).arg("-o").arg(&out).status().unwrap();
        assert!(st.success());
        let a = Avatar::load(&fixture(name)).unwrap();
        let b = Avatar::load(&out).unwrap();
        assert_eq!(a, b, "{name}");
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(text.starts_with("#VRML V2.0 utf8"));
        if name == "max_style.wrl" {
            assert!(text.contains("DEF Box01-COORD Coordinate") && text.contains("USE Box01"));
        }
    }
    // A failed parse leaves an existing output untouched.
    let out = dir.path().join("keep.wrl");
    std::fs::write(&out, "old").unwrap();
    let bad = dir.path().join("bad.wrl");
    std::fs::write(&bad, "Group {").unwrap();
    assert!(!fba().arg("vrml").arg(&bad).arg("-o").arg(&out).status().unwrap().success());
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old");
}

/// (instances, total vertices, total triangles) as our loader sees a file.
fn counts(text: &[u8]) -> (usize, usize, usize) {
    let scene = fba::vrml::parse(text, "counts").unwrap_or_else(|e| panic!("{e}"));
    let a = avatar_from_scene(&scene).unwrap();
    let v = a.instances.iter().map(|i| a.geometries[i.geometry].positions.len()).sum();
    let t = a.instances.iter().map(|i| a.geometries[i.geometry].triangles.len()).sum();
    (a.instances.len(), v, t)
}

#[test]
fn tovrmlx3d_reads_the_same_geometry() {
    if !common::require_tool(common::runs("tovrmlx3d"), "tovrmlx3d", "apt-get install view3dscene") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for name in ["max_style.wrl", "syntax_tour.wrl", "face_skeleton.wrl"] {
        // Castle does not know the MPEG-4 Face nodes: cross-check the meshes as a plain scene.
        let mut a = Avatar::load(&fixture(name)).unwrap();
        a.tables.clear();
        a.fit = None;
        a.feature_points.iter_mut().for_each(|p| *p = None);
        let ours = fba::face::write::avatar_to_vrml(&a);
        let p = dir.path().join(name);
        std::fs::write(&p, &ours).unwrap();
        let out = Command::new("tovrmlx3d").arg(&p).output().unwrap();
        assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
        assert!(!String::from_utf8_lossy(&out.stderr).contains("Error"), "{}", String::from_utf8_lossy(&out.stderr));
        assert_eq!(counts(&out.stdout), counts(ours.as_bytes()), "{name}");
        // And the generic rewrite of the original file too.
        let generic = fba::vrml::write(&fba::vrml::parse(&std::fs::read(fixture(name)).unwrap(), name).unwrap());
        if name != "face_skeleton.wrl" {
            let g = dir.path().join(format!("generic_{name}"));
            std::fs::write(&g, &generic).unwrap();
            let out = Command::new("tovrmlx3d").arg(&g).output().unwrap();
            assert!(out.status.success());
            assert_eq!(counts(&out.stdout), counts(generic.as_bytes()), "generic {name}");
        }
    }
}

/// The global `--max-vrml-*` flags reach every VRML reader (here `fba inspect`, which loads an
/// avatar) and the limit error names the flag that raises it.
#[test]
fn vrml_limit_flags_apply_to_every_command() {
    let dir = tempfile::tempdir().unwrap();
    let deep = dir.path().join("deep.wrl");
    let mut text = String::from("#VRML V2.0 utf8\n");
    text.push_str(&"Group { children [ ".repeat(12));
    text.push_str(&"] } ".repeat(12));
    std::fs::write(&deep, text).unwrap();
    let out = fba().args(["inspect", deep.to_str().unwrap(), "--max-vrml-depth", "8"]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("deep.wrl") && err.contains("nesting depth 8") && err.contains("--max-vrml-depth"), "{err}");
    // The CLI passes the same limits to the avatar readers of the other commands.
    let posed = dir.path().join("posed.obj");
    for cmd in [
        vec!["deform", deep.to_str().unwrap(), "--fap", "3=100", "-o", posed.to_str().unwrap()],
        vec!["rig", deep.to_str().unwrap(), "-o", posed.to_str().unwrap()],
    ] {
        let out = fba().args(&cmd).args(["--max-vrml-depth", "8"]).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains("nesting depth 8"), "{cmd:?}: {err}");
        assert!(!posed.exists());
    }
    // Raised, the same file parses (it has no face, which inspect reports without failing
    // on the depth).
    let out = fba().args(["--max-vrml-depth", "50", "inspect", deep.to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("nesting depth"), "{err}");
    // `fba vrml --max-depth` still works and wins over the global flag.
    let rewritten = dir.path().join("out.wrl");
    let out = fba()
        .args([
            "--max-vrml-depth",
            "50",
            "vrml",
            deep.to_str().unwrap(),
            "-o",
            rewritten.to_str().unwrap(),
            "--max-depth",
            "4",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("nesting depth 4"));
    assert!(!rewritten.exists());
}
