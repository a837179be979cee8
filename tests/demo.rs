//! `fba demo` end to end on the bundled samples: every step runs and writes its files.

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
}
