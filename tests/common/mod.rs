//! Shared by several integration tests (`mod common;`): the reference face vectors and the
//! inputs of `fba rig` made from the sample generator. Each test crate uses part of it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// The reference streams, `tests/vectors/fba/`.
pub fn vector_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vectors/fba")
}

/// Every face vector as (stream stem, input stem, fap_quant, intra period), parsed from
/// `NAME_qQ_ipP.fba`; the input is `fap/STEM.fap` when it exists, else `fap/NAME.fap`. Sorted;
/// at least the 10 face vectors.
pub fn face_vectors() -> Vec<(String, String, u8, usize)> {
    let dir = vector_dir();
    let mut out = Vec::new();
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().and_then(|x| x.to_str()) != Some("fba") {
            continue;
        }
        let stem = p.file_stem().unwrap().to_str().unwrap().to_string();
        let parts: Vec<&str> = stem.rsplitn(3, '_').collect();
        let ip: usize = parts[0].strip_prefix("ip").unwrap().parse().unwrap();
        let q: u8 = parts[1].strip_prefix('q').unwrap().parse().unwrap();
        let name = parts[2].to_string();
        let input = if dir.join(format!("fap/{stem}.fap")).exists() { stem.clone() } else { name };
        out.push((stem, input, q, ip));
    }
    out.sort();
    assert!(out.len() >= 10, "expected the 10 face vectors, found {}", out.len());
    out
}

/// A head OBJ and its points JSON for `fba rig`, made from the sample generator input
/// (`samples/avatar/sample.json`): the same references the sample builder produced (skin
/// vertices, mesh vertices and coordinates).
pub fn rig_inputs() -> (Vec<u8>, Vec<u8>) {
    use fba::face::obj::{write_obj, ObjMesh};
    let head = fba::rig::sample::build_head(&Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/avatar/sample.json"))
        .unwrap();
    let meshes: Vec<ObjMesh<'_>> = head.geometries.iter().map(ObjMesh::from).collect();
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("head.obj");
    write_obj(&obj, &meshes).unwrap();
    let mut points = serde_json::Map::new();
    for (label, p) in &head.points.points {
        let v = match p {
            None => serde_json::Value::Null,
            Some(fba::rig::points::PointRef::SkinVertex(v)) => (*v).into(),
            Some(fba::rig::points::PointRef::MeshVertex { mesh, vertex }) => {
                serde_json::json!({ "mesh": mesh, "vertex": vertex })
            }
            Some(fba::rig::points::PointRef::Coords(c)) => serde_json::json!(c),
        };
        points.insert(label.clone(), v);
    }
    let doc = serde_json::json!({
        "skin": "head",
        "parts": {
            "left_eye": ["l_eye", "l_iris", "l_pupil"], "right_eye": ["r_eye", "r_iris", "r_pupil"],
            "upper_teeth": "upper_teeth", "lower_teeth": "lower_teeth", "tongue": "tongue", "mouth": "mouth"
        },
        "points": points,
    });
    (std::fs::read(&obj).unwrap(), serde_json::to_vec_pretty(&doc).unwrap())
}

/// Every file of fuzz target `target`'s committed corpus: `fuzz/corpus/TARGET/` and its
/// `regressions/` (minimised crashers), sorted by path.
pub fn corpus_files(target: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus").join(target);
    let mut out = Vec::new();
    for folder in [dir.clone(), dir.join("regressions")] {
        let Ok(entries) = std::fs::read_dir(&folder) else { continue };
        out.extend(entries.map(|e| e.unwrap().path()).filter(|p| p.is_file()));
    }
    out.sort();
    out
}

/// Whether a test may use an external tool the README promises (`.ci/run` installs it). A
/// missing tool fails the test, so a broken install step cannot pass CI as "skipped";
/// `FBA_ALLOW_MISSING_TOOLS=1` turns that into a skip with a message, for machines that do
/// not have the tool (CI never sets it).
pub fn require_tool(present: bool, tool: &str, install: &str) -> bool {
    if present {
        return true;
    }
    if std::env::var_os("FBA_ALLOW_MISSING_TOOLS").is_some_and(|v| v == "1") {
        eprintln!("SKIPPED: {tool} is not installed ({install}); FBA_ALLOW_MISSING_TOOLS=1");
        return false;
    }
    panic!("{tool} is not installed: {install} (`.ci/run` does it); set FBA_ALLOW_MISSING_TOOLS=1 to skip on a machine without it")
}

/// Whether `program --version` runs.
pub fn runs(program: &str) -> bool {
    std::process::Command::new(program).arg("--version").output().is_ok_and(|o| o.status.success())
}
