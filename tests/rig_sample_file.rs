//! The committed sample avatar: reproducible, loadable by our loader and by view3dscene, and the
//! `fba rig` command on an OBJ head.

use std::path::Path;
use std::process::Command;

use fba::face::Avatar;
use fba::rig::io::{avatar_text, SAMPLE_NOTICE};
use fba::rig::sample::build_sample;

mod common;

#[test]
fn rebuilding_gives_the_committed_file() {
    let out = build_sample(Path::new("samples/avatar/sample.json")).unwrap();
    let text = avatar_text(&out.avatar, Some(SAMPLE_NOTICE));
    let committed = std::fs::read_to_string("samples/avatar.wrl").unwrap();
    assert!(
        text == committed,
        "samples/avatar.wrl is stale: run `fba sample-avatar samples/avatar/sample.json -o samples/avatar.wrl`"
    );
}

#[test]
fn committed_file_loads_back_with_its_tables() {
    let out = build_sample(Path::new("samples/avatar/sample.json")).unwrap();
    let loaded = Avatar::load(Path::new("samples/avatar.wrl")).unwrap();
    assert_eq!(loaded.geometries.len(), out.avatar.geometries.len());
    assert_eq!(loaded.tables.len(), out.avatar.tables.len());
    for (a, b) in loaded.tables.iter().zip(&out.avatar.tables) {
        assert_eq!((a.fap_id, a.high_level_select), (b.fap_id, b.high_level_select));
        assert_eq!(a.meshes.len(), b.meshes.len());
        for (ma, mb) in a.meshes.iter().zip(&b.meshes) {
            assert_eq!(ma.coord_index, mb.coord_index);
            assert_eq!(ma.interval_borders, mb.interval_borders);
            for (da, db) in ma.displacements.iter().zip(&mb.displacements) {
                assert!((*da - *db).length() <= 1e-6 * db.length().max(1.0));
            }
        }
        assert_eq!(a.transforms.len(), b.transforms.len());
    }
    let present = loaded.feature_points.iter().filter(|p| p.is_some()).count();
    assert_eq!(present, 73, "84 slots, ears and 11.5 absent");
    let fapu = loaded.fapu.unwrap();
    assert!((fapu.mns - out.report.fapu.mns).abs() < 1e-9);
}

#[test]
fn view3dscene_loads_the_sample() {
    if !common::require_tool(common::runs("tovrmlx3d"), "tovrmlx3d", "apt-get install view3dscene") {
        return;
    }
    let out = Command::new("tovrmlx3d").arg("samples/avatar.wrl").output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "tovrmlx3d failed: {err}");
    // The MPEG-4 Face node is unknown to a VRML97/X3D browser (a warning); nothing else may be.
    for line in err.lines().filter(|l| !l.trim().is_empty()) {
        assert!(line.contains("\"Face\""), "unexpected tovrmlx3d message: {line}");
    }
    assert!(!out.stdout.is_empty());
}

#[test]
fn fba_rig_on_an_obj_head() {
    let dir = tempfile::tempdir().unwrap();
    let (obj_bytes, points_bytes) = common::rig_inputs();
    let obj = dir.path().join("head.obj");
    std::fs::write(&obj, obj_bytes).unwrap();
    let pts = dir.path().join("points.json");
    std::fs::write(&pts, points_bytes).unwrap();
    let wrl = dir.path().join("avatar.wrl");
    let report = dir.path().join("report.json");
    let status = Command::new(env!("CARGO_BIN_EXE_fba"))
        .args(["rig", obj.to_str().unwrap(), "--points", pts.to_str().unwrap(), "-o"])
        .arg(&wrl)
        .arg("--report")
        .arg(&report)
        .status()
        .unwrap();
    assert!(status.success());
    let a = Avatar::load(&wrl).unwrap();
    let sample = Avatar::load(Path::new("samples/avatar.wrl")).unwrap();
    assert_eq!(a.tables.len(), sample.tables.len());
    let rep: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    let skipped: Vec<u64> = rep["faps"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["status"] == "skipped")
        .map(|r| r["fap"].as_u64().unwrap())
        .collect();
    assert_eq!(skipped, [65, 66, 67, 68]);

    // A bad points file fails with its line number and leaves no output.
    std::fs::write(&pts, "{\n \"points\": {\"2.1\": \"chin\"}\n}").unwrap();
    let bad = dir.path().join("bad.wrl");
    let out = Command::new(env!("CARGO_BIN_EXE_fba"))
        .args(["rig", obj.to_str().unwrap(), "--points", pts.to_str().unwrap(), "-o"])
        .arg(&bad)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("line"), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(!bad.exists());
}
