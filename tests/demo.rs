//! `fba demo` end to end on the bundled samples: every step runs and writes its files; the
//! glTF is clean in the Khronos validator and view3dscene reads the VRML.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

mod common;

use std::process::Command;

use fba::demo::{run, DemoOptions};

#[test]
fn demo_runs_the_whole_pipeline() {
    let dir = tempfile::tempdir().unwrap();
    let opts = DemoOptions {
        samples: std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("samples"),
        out_dir: dir.path().to_path_buf(),
        width: 96,
        height: 96,
        ramp_frames: 3,
        hold_frames: 1,
        fps: 25.0,
        ..DemoOptions::default()
    };
    let report = run(&opts, &mut |_, _| {}).unwrap();
    assert_eq!(report.steps.len(), 6);
    for step in &report.steps {
        for f in &step.files {
            assert!(f.bytes > 0, "{} is empty", f.path.display());
        }
    }
    for name in
        ["astronaut.fap", "expression.fba", "expression.gif", "mask_expression.gif", "expression.glb", "expression.wrl"]
    {
        assert!(dir.path().join(name).is_file(), "{name} missing");
    }
    let dec = fba::bitstream::decode(&std::fs::read(dir.path().join("expression.fba")).unwrap(), &Default::default());
    assert!(dec.error.is_none());
    assert_eq!(dec.sequence.frames.len(), 3 + 2 + 3);
    check_in_outside_tools(dir.path());
}

fn check_in_outside_tools(dir: &std::path::Path) {
    let node = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(".ci/node");
    let have_validator = common::require_tool(common::runs("node"), "node", "apt-get install nodejs npm")
        && common::require_tool(
            node.join("node_modules/gltf-validator").is_dir(),
            "gltf-validator",
            "npm ci --prefix .ci/node",
        );
    if have_validator {
        let out =
            Command::new("node").arg(node.join("validate-gltf.js")).arg(dir.join("expression.glb")).output().unwrap();
        let report = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "validator: {report} {}", String::from_utf8_lossy(&out.stderr));
        let issues: serde_json::Value = serde_json::from_str(report.trim()).unwrap();
        assert_eq!(issues["numErrors"].as_u64(), Some(0), "{report}");
        assert_eq!(issues["numWarnings"].as_u64(), Some(0), "{report}");
    }
    if common::require_tool(common::runs("tovrmlx3d"), "tovrmlx3d", "apt-get install view3dscene") {
        let out = Command::new("tovrmlx3d").arg(dir.join("expression.wrl")).output().unwrap();
        assert!(out.status.success(), "tovrmlx3d: {}", String::from_utf8_lossy(&out.stderr));
    }
}
