//! Output safety of the CLI (issue 10): a command that fails on bad input leaves an existing
//! output byte for byte untouched and no temporary file in the output folder; a command
//! killed while writing leaves the existing output untouched.
//!
//! Commands covered (those on main when this was written): `vrml`, `encode`, `decode`,
//! `fap convert`. Each case is also run once with a good input to show that the command does
//! write there (so the "untouched" check is not vacuous).

use std::path::Path;
use std::process::{Command, Stdio};

const PRECIOUS: &[u8] = b"precious existing output\n";

fn fba() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fba"))
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

fn vector(rel: &str) -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)).unwrap()
}

/// One CLI case: input file name and bytes, output file name, arguments (with `{in}` and
/// `{out}` placeholders).
struct Case {
    what: &'static str,
    input_name: &'static str,
    args: &'static [&'static str],
    output_name: &'static str,
}

fn run_case(case: &Case, input: &[u8]) -> (bool, Vec<u8>, Vec<String>, String) {
    let dir = tempfile::tempdir().unwrap();
    let inp = dir.path().join(case.input_name);
    let out = dir.path().join(case.output_name);
    std::fs::write(&inp, input).unwrap();
    std::fs::write(&out, PRECIOUS).unwrap();
    let args: Vec<String> = case
        .args
        .iter()
        .map(|a| a.replace("{in}", &inp.to_string_lossy()).replace("{out}", &out.to_string_lossy()))
        .collect();
    let o = fba().args(&args).output().unwrap();
    let after = std::fs::read(&out).unwrap_or_default();
    (o.status.success(), after, files_in(dir.path()), String::from_utf8_lossy(&o.stderr).into_owned())
}

fn check(case: &Case, good: &[u8], bad: &[&[u8]]) {
    let (ok, after, files, err) = run_case(case, good);
    assert!(ok, "{}: good input failed: {err}", case.what);
    assert_ne!(after, PRECIOUS, "{}: good input did not replace the output", case.what);
    assert_eq!(files.len(), 2, "{}: leftovers after success: {files:?}", case.what);
    for (i, b) in bad.iter().enumerate() {
        let (ok, after, files, err) = run_case(case, b);
        assert!(!ok, "{}: bad input {i} accepted", case.what);
        assert_eq!(after, PRECIOUS, "{}: bad input {i} changed the existing output ({err})", case.what);
        assert_eq!(
            files,
            {
                let mut v = vec![case.input_name.to_string(), case.output_name.to_string()];
                v.sort();
                v
            },
            "{}: bad input {i} left files behind",
            case.what
        );
    }
}

fn small_fap() -> Vec<u8> {
    let mask: Vec<&str> = (0..68).map(|i| if i == 2 { "1" } else { "0" }).collect();
    format!("2.1 t 25 2\n{m}\n0 100\n{m}\n1 200\n", m = mask.join(" ")).into_bytes()
}

#[test]
fn vrml_keeps_output_on_bad_input() {
    let case =
        Case { what: "fba vrml", input_name: "in.wrl", args: &["vrml", "{in}", "-o", "{out}"], output_name: "out.wrl" };
    check(
        &case,
        b"#VRML V2.0 utf8\nGroup { }\n",
        &[b"#VRML V2.0 utf8\nGroup {", b"\xff\xfe", b"#VRML V2.0 utf8\nDEF A Group { children [ USE A ] }\n"],
    );
}

#[test]
fn encode_keeps_output_on_bad_input() {
    let case = Case {
        what: "fba encode",
        input_name: "in.fap",
        args: &["encode", "{in}", "-o", "{out}"],
        output_name: "out.fba",
    };
    let huge = {
        let mask: Vec<&str> = (0..68).map(|i| if i == 2 { "1" } else { "0" }).collect();
        format!("2.1 t 25 1\n{}\n0 2000000000\n", mask.join(" ")).into_bytes()
    };
    check(&case, &small_fap(), &[b"", b"2.1 t 25 1\n0 0 0\n", &huge]);
}

#[test]
fn decode_keeps_output_on_bad_input() {
    let case = Case {
        what: "fba decode",
        input_name: "in.fba",
        args: &["decode", "{in}", "-o", "{out}"],
        output_name: "out.fap",
    };
    check(&case, &vector("tests/vectors/fba/anger_q1_ip0.fba"), &[b"", b"not a stream", b"\x00\x00\x01"]);
}

#[test]
fn fap_convert_keeps_output_on_bad_input() {
    let case = Case {
        what: "fba fap convert",
        input_name: "in.fap",
        args: &["fap", "convert", "{in}", "-o", "{out}"],
        output_name: "out.fap",
    };
    check(&case, &small_fap(), &[b"", b"2.1 t 25 1\n1 1\n", b"\xff\xff\xff\xff"]);
}

const LONG_FRAMES: u32 = 50_000;

/// Start a long `fba encode` over an existing output and SIGKILL it as soon as its temporary
/// file appears (or when it ends). Returns the output bytes after the kill, the folder listing
/// and whether the temporary file was seen.
fn kill_encode_midway() -> (Vec<u8>, Vec<String>, bool) {
    let dir = tempfile::tempdir().unwrap();
    let inp = dir.path().join("long.fap");
    let out = dir.path().join("long.fba");
    let mut text = format!("2.1 long 25 {LONG_FRAMES}\n");
    let mask: String = (0..68).map(|i| if (2..20).contains(&i) { "1" } else { "0" }).collect::<Vec<_>>().join(" ");
    for n in 0..LONG_FRAMES {
        text.push_str(&mask);
        text.push('\n');
        text.push_str(&n.to_string());
        for k in 0..18u32 {
            text.push_str(&format!(" {}", ((n * 7 + k * 13) % 400) as i32 - 200));
        }
        text.push('\n');
    }
    std::fs::write(&inp, &text).unwrap();
    std::fs::write(&out, PRECIOUS).unwrap();
    let mut child = fba()
        .args(["encode", &inp.to_string_lossy(), "-o", &out.to_string_lossy()])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let temp_seen = wait_for_temp(dir.path(), &mut child);
    let _ = child.kill();
    let _ = child.wait();
    let after = std::fs::read(&out).unwrap();
    (after, files_in(dir.path()), temp_seen)
}

fn wait_for_temp(dir: &Path, child: &mut std::process::Child) -> bool {
    // Polls the folder until the temporary file shows up or the child exits.
    loop {
        if files_in(dir).iter().any(|f| f.ends_with(fba::io::TEMP_SUFFIX)) {
            return true;
        }
        if child.try_wait().ok().flatten().is_some() {
            return false;
        }
        std::thread::sleep(std::time::Duration::from_micros(200));
    }
}

/// A long `fba encode` killed while writing: the existing output is either untouched or (if
/// the kill came after the rename) the complete new stream; never a partial file under the
/// output name.
#[test]
fn killed_encode_leaves_output_whole() {
    let (after, files, temp_seen) = kill_encode_midway();
    if after != PRECIOUS {
        assert!(after.starts_with(&[0, 0, 1, 0xba]), "partial or foreign output after kill");
        let full = fba::bitstream::decode(&after, &fba::bitstream::DecoderOptions::default());
        assert!(
            full.error.is_none() && full.sequence.frames.len() == LONG_FRAMES as usize,
            "output replaced by an incomplete stream"
        );
    }
    eprintln!("temporary file seen before the kill: {temp_seen}; files after: {files:?}");
}

/// KF-io-1 (tests/malformed/KNOWN_FAILURES.md): a SIGKILL between the creation of the
/// temporary file and the rename leaves `.NAME.XXXXXX.fba-tmp` behind (no destructor runs, the
/// lock its writer held is gone with the process); the next write to the same output removes it.
#[test]
fn killed_encode_temp_file_is_removed_by_the_next_write() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("long.fba");
    let inp = dir.path().join("in.fap");
    std::fs::write(&inp, small_fap()).unwrap();
    // What a killed writer leaves: its temporary file, which no process holds locked.
    let dead = dir.path().join(".long.fba.k1ll3d.fba-tmp");
    assert!(fba::io::is_temp_of(&out, ".long.fba.k1ll3d.fba-tmp"));
    std::fs::write(&dead, b"partial stream").unwrap();
    std::fs::write(&out, PRECIOUS).unwrap();
    let o = fba().args(["encode", &inp.to_string_lossy(), "-o", &out.to_string_lossy()]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let files = files_in(dir.path());
    assert_eq!(files, vec!["in.fap".to_string(), "long.fba".to_string()], "stale temporary file kept");
}

/// The cleanup of KF-io-1 keeps the temporary file of a writer that is still running: this
/// test process holds one (locked) while `fba encode` writes the same output.
#[test]
fn temp_file_of_a_live_writer_survives_another_write() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("long.fba");
    let inp = dir.path().join("in.fap");
    std::fs::write(&inp, small_fap()).unwrap();
    let mut live = fba::io::AtomicFile::create(&out).unwrap();
    std::io::Write::write_all(&mut live, b"in progress").unwrap();
    let o = fba().args(["encode", &inp.to_string_lossy(), "-o", &out.to_string_lossy()]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(live.temp_path().exists(), "temporary file of a live writer removed: {:?}", files_in(dir.path()));
    assert!(std::fs::read(&out).unwrap().starts_with(&[0, 0, 1, 0xba]), "output not written");
    drop(live);
    assert_eq!(files_in(dir.path()), vec!["in.fap".to_string(), "long.fba".to_string()]);
}
