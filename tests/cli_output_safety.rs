//! Output safety of the writing commands (issue 10): `play`, `estimate`, `export`, `rig`,
//! `deform`, `encode`, `decode`. For each, a run that fails (bad input, limit reached) leaves an
//! existing output byte for byte untouched and no other file in the output folder; a run with
//! good input replaces the output (so the "untouched" check is not vacuous). A long `fba play`
//! killed half-way (SIGKILL) leaves the existing output untouched; the temporary file it leaves
//! (KF-io-1) has the documented name and is removed by the next write to that output.
//!
//! The commands run from the built binary (`CARGO_BIN_EXE_fba`) in a fresh temporary folder.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

mod common;

const PRECIOUS: &[u8] = b"precious existing output\n";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

fn fap_text(frames: usize) -> String {
    let mask: Vec<&str> = (0..68).map(|i| if (2..5).contains(&i) { "1" } else { "0" }).collect();
    let mut s = format!("2.1 t 25 {frames}\n");
    for i in 0..frames {
        let v = |k: usize| ((i * (11 + 13 * k)) % 400) as i32 - 200;
        s.push_str(&format!("{}\n{i} {} {} {}\n", mask.join(" "), v(0), v(1), v(2)));
    }
    s
}

/// A folder with inputs; `out` holds [`PRECIOUS`] before every run.
struct Bench {
    dir: tempfile::TempDir,
    out: PathBuf,
}

impl Bench {
    fn new(out_name: &str, inputs: &[(&str, &[u8])]) -> Bench {
        let dir = tempfile::tempdir().unwrap();
        for (name, data) in inputs {
            std::fs::write(dir.path().join(name), data).unwrap();
        }
        let out = dir.path().join(out_name);
        Bench { dir, out }
    }

    fn path(&self, name: &str) -> String {
        self.dir.path().join(name).to_string_lossy().into_owned()
    }

    /// Run `fba` with `args` (`{out}` and `{NAME}` for files of the folder) over a precious
    /// output; returns success, the output bytes after and stderr.
    fn run(&self, args: &[&str]) -> (bool, Vec<u8>, String) {
        std::fs::write(&self.out, PRECIOUS).unwrap();
        let args: Vec<String> = args
            .iter()
            .map(|a| {
                if *a == "{out}" {
                    self.out.to_string_lossy().into_owned()
                } else if let Some(n) = a.strip_prefix('{').and_then(|a| a.strip_suffix('}')) {
                    self.path(n)
                } else {
                    a.to_string()
                }
            })
            .collect();
        let o = Command::new(env!("CARGO_BIN_EXE_fba")).args(&args).output().unwrap();
        (o.status.success(), std::fs::read(&self.out).unwrap_or_default(), String::from_utf8_lossy(&o.stderr).into())
    }

    /// The good run replaces the output; every bad run fails, keeps it and leaves nothing.
    fn check(&self, what: &str, good: Option<&[&str]>, bad: &[&[&str]]) {
        std::fs::write(&self.out, PRECIOUS).unwrap();
        let before = files_in(self.dir.path());
        if let Some(args) = good {
            let (ok, after, err) = self.run(args);
            assert!(ok, "{what}: good run failed: {err}");
            assert_ne!(after, PRECIOUS, "{what}: good run did not replace the output");
            assert_eq!(files_in(self.dir.path()), before, "{what}: good run left files: {err}");
        }
        for args in bad {
            let (ok, after, err) = self.run(args);
            assert!(!ok, "{what}: bad run {args:?} succeeded");
            assert!(err.contains("error"), "{what}: {args:?}: no error message: {err}");
            assert_eq!(after, PRECIOUS, "{what}: bad run {args:?} changed the output ({err})");
            assert_eq!(files_in(self.dir.path()), before, "{what}: bad run {args:?} left files ({err})");
        }
    }
}

fn avatar() -> Vec<u8> {
    std::fs::read(root().join("samples/avatar.wrl")).unwrap()
}

const BROKEN_WRL: &[u8] = b"#VRML V2.0 utf8\nTransform { children [ Shape {";
const BROKEN_FAP: &[u8] = b"2.1 t 25 1\n0 1 0\n0 5\n";

#[test]
fn play_keeps_output_on_error() {
    let fap = fap_text(3);
    let b = Bench::new(
        "out.gif",
        &[("a.wrl", &avatar()), ("s.fap", fap.as_bytes()), ("bad.fap", BROKEN_FAP), ("bad.wrl", BROKEN_WRL)],
    );
    let opts = ["--size", "64x48", "--supersample", "1", "-q", "-o", "{out}"];
    let with = |a: &[&'static str]| -> Vec<&'static str> { [&["play"], a, &opts[..]].concat() };
    b.check(
        "play",
        Some(&with(&["{a.wrl}", "{s.fap}"])),
        &[
            &with(&["{a.wrl}", "{bad.fap}"]),
            &with(&["{bad.wrl}", "{s.fap}"]),
            &with(&["{a.wrl}", "{missing.fap}"]),
            // A limit error (3 frames, 2 allowed) is an error like any other.
            &[&with(&["{a.wrl}", "{s.fap}"])[..], &["--max-param-frames", "2"]].concat(),
        ],
    );
}

#[test]
fn export_keeps_output_on_error() {
    let fap = fap_text(3);
    let b = Bench::new(
        "out.glb",
        &[("a.wrl", &avatar()), ("s.fap", fap.as_bytes()), ("bad.fap", BROKEN_FAP), ("bad.wrl", BROKEN_WRL)],
    );
    b.check(
        "export",
        Some(&["export", "{a.wrl}", "{s.fap}", "-q", "-o", "{out}"]),
        &[
            &["export", "{a.wrl}", "{bad.fap}", "-q", "-o", "{out}"],
            &["export", "{bad.wrl}", "{s.fap}", "-q", "-o", "{out}"],
            &["export", "{a.wrl}", "{s.fap}", "-q", "-o", "{out}", "--max-param-line", "100"],
        ],
    );
}

#[test]
fn deform_keeps_output_on_error() {
    let fap = fap_text(3);
    let b = Bench::new(
        "out.obj",
        &[("a.wrl", &avatar()), ("s.fap", fap.as_bytes()), ("bad.fap", BROKEN_FAP), ("bad.wrl", BROKEN_WRL)],
    );
    b.check(
        "deform",
        Some(&["deform", "{a.wrl}", "--fap", "3=200", "-o", "{out}"]),
        &[
            &["deform", "{bad.wrl}", "--fap", "3=200", "-o", "{out}"],
            &["deform", "{a.wrl}", "--frame", "{bad.fap}:0", "-o", "{out}"],
            &["deform", "{a.wrl}", "--frame", "{s.fap}:9", "-o", "{out}"],
        ],
    );
}

#[test]
fn rig_keeps_output_on_error() {
    let (obj, points) = common::rig_inputs();
    let b = Bench::new(
        "out.wrl",
        &[
            ("head.obj", &obj),
            ("points.json", &points),
            ("bad.json", b"{\n \"points\": {\"2.1\": \"chin\"}\n}"),
            ("bad.obj", b"v 1 2\nf 1 2 3\n"),
        ],
    );
    b.check(
        "rig",
        Some(&["rig", "{head.obj}", "--points", "{points.json}", "-o", "{out}"]),
        &[
            &["rig", "{head.obj}", "--points", "{bad.json}", "-o", "{out}"],
            &["rig", "{bad.obj}", "--points", "{points.json}", "-o", "{out}"],
        ],
    );
}

#[test]
fn encode_and_decode_keep_output_on_error() {
    let fap = fap_text(3);
    let stream = std::fs::read(root().join("tests/vectors/fba/anger_q1_ip0.fba")).unwrap();
    let b = Bench::new(
        "out.fba",
        &[("s.fap", fap.as_bytes()), ("bad.fap", BROKEN_FAP), ("in.fba", &stream), ("bad.fba", b"\x00\x00\x01\xb0xx")],
    );
    b.check(
        "encode",
        Some(&["encode", "{s.fap}", "-o", "{out}"]),
        &[&["encode", "{bad.fap}", "-o", "{out}"], &["encode", "{s.fap}", "-o", "{out}", "--max-param-frames", "1"]],
    );
    let b = Bench::new("out.fap", &[("in.fba", &stream), ("bad.fba", b"\x00\x00\x01\xb0xx"), ("empty.fba", b"")]);
    b.check(
        "decode",
        Some(&["decode", "{in.fba}", "-o", "{out}"]),
        &[&["decode", "{bad.fba}", "-o", "{out}"], &["decode", "{empty.fba}", "-o", "{out}"]],
    );
}

/// A failing `fba decode` leaves an existing output untouched; `--salvage` writes the frames
/// decoded before the error as a whole, valid `.fap` (and still exits 1).
#[test]
fn decode_failure_keeps_output_and_salvage_writes_a_whole_file() {
    let stream = std::fs::read(root().join("tests/vectors/fba/anger_q1_ip0.fba")).unwrap();
    let b = Bench::new("out.fap", &[("in.fba", &stream)]);
    let (ok, after, err) = b.run(&["decode", "{in.fba}", "-o", "{out}", "--max-frames", "2"]);
    assert!(!ok && err.contains("frame limit of 2") && err.contains("--salvage"), "{err}");
    assert_eq!(after, PRECIOUS, "existing output untouched");
    let (ok, after, err) = b.run(&["decode", "{in.fba}", "-o", "{out}", "--max-frames", "2", "--salvage"]);
    assert!(!ok && err.contains("frame limit of 2"), "{err}");
    let f = fba::fap::parse_fap(&after, "out.fap").unwrap();
    assert_eq!(f.sequence.frames.len(), 2);
    assert_eq!(files_in(b.dir.path()), vec!["in.fba".to_string(), "out.fap".to_string()]);
}

/// `estimate` refuses before writing: unreadable photos with `--strict`, a bad points file.
/// (Without the `onnx` feature the model set-up fails first, which must not write either.)
#[test]
fn estimate_keeps_output_on_error() {
    let b = Bench::new("out.fap", &[("not-a-photo.png", b"GIF89a? no"), ("bad.json", b"{ \"frames\": [ 1, 2 ")]);
    b.check(
        "estimate",
        None,
        &[
            &["estimate", "{not-a-photo.png}", "--strict", "-o", "{out}"],
            &["estimate", "--points", "{bad.json}", "-o", "{out}"],
            &["estimate", "{missing.png}", "--strict", "-o", "{out}"],
        ],
    );
}

/// Start a long `fba play` to GIF over an existing output, SIGKILL it once its temporary
/// file exists, and check the output is untouched; then a second (short) run over the same
/// output removes the dead run's temporary file and replaces the output.
#[test]
fn killed_play_leaves_the_existing_output_untouched() {
    let long = fap_text(3000);
    let short = fap_text(2);
    let b =
        Bench::new("out.gif", &[("a.wrl", &avatar()), ("long.fap", long.as_bytes()), ("short.fap", short.as_bytes())]);
    std::fs::write(&b.out, PRECIOUS).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_fba"))
        .args(["play", &b.path("a.wrl"), &b.path("long.fap"), "--size", "96x72", "--supersample", "1", "-q", "-o"])
        .arg(&b.out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let temps =
        || -> Vec<String> { files_in(b.dir.path()).into_iter().filter(|f| fba::io::is_temp_of(&b.out, f)).collect() };
    let start = std::time::Instant::now();
    let mut exited = None;
    while temps().is_empty() {
        exited = child.try_wait().unwrap();
        if exited.is_some() || start.elapsed() > std::time::Duration::from_secs(120) {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    assert!(exited.is_none(), "play ended ({exited:?}) before its temporary file appeared");
    let seen = temps();
    assert_eq!(seen.len(), 1, "no single temporary file after 120 s: {seen:?}");
    let temp = b.dir.path().join(&seen[0]);
    // Let it write a few batches of frames into the temporary file, then kill it.
    std::thread::sleep(std::time::Duration::from_millis(300));
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert!(!status.success(), "play finished before the kill: make the input longer");
    assert_eq!(std::fs::read(&b.out).unwrap(), PRECIOUS, "killed play changed the existing output");
    // KF-io-1: the temporary file stays (no destructor runs on SIGKILL), under its documented
    // name `.NAME.XXXXXX.fba-tmp`.
    assert!(temp.exists(), "{:?}", files_in(b.dir.path()));
    assert!(seen[0].starts_with(".out.gif.") && seen[0].ends_with(".fba-tmp"), "{}", seen[0]);
    // The next write to the same output cleans it up.
    let (ok, after, err) = b.run(&["play", "{a.wrl}", "{short.fap}", "--size", "32x24", "-q", "-o", "{out}"]);
    assert!(ok, "{err}");
    assert!(after.starts_with(b"GIF89a"), "output not replaced by a GIF");
    assert!(!temp.exists(), "stale temporary file of the killed run kept");
    assert!(temps().is_empty(), "{:?}", files_in(b.dir.path()));
}

/// A command with two outputs writes both or neither: `fba decode -o OUT.fap --bap B.bap`
/// whose BAP output cannot be created leaves the existing FAP output untouched.
#[test]
fn decode_writes_both_outputs_or_neither() {
    let stream = std::fs::read(root().join("tests/vectors/fba/anger_q1_ip0.fba")).unwrap();
    let b = Bench::new("out.fap", &[("in.fba", &stream)]);
    let missing = b.path("no/such/folder/out.bap");
    b.check(
        "decode with --bap",
        Some(&["decode", "{in.fba}", "-o", "{out}"]),
        &[
            &["decode", "{in.fba}", "-o", "{out}", "--bap", &missing],
            &["decode", "{in.fba}", "-o", "{out}", "--bap", "{out}"],
        ],
    );
    // Both writable: both written.
    let bap = b.path("out.bap");
    let (ok, after, err) = b.run(&["decode", "{in.fba}", "-o", "{out}", "--bap", &bap]);
    assert!(ok, "{err}");
    assert_ne!(after, PRECIOUS);
    assert!(Path::new(&bap).is_file());
}
