//! The conformance kit end to end: `fba conformance decoder|encoder` run on `fba` itself (as
//! an external command) passes the bundled suite; a decoder wrong in one value of one frame of
//! one stream, an encoder that corrupts one bit, and commands that crash, hang or write nothing
//! are reported as such, stream by stream, in text, JSON and JUnit.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use fba::bitstream::{decode, DecoderOptions};

fn fba_bin() -> &'static str {
    env!("CARGO_BIN_EXE_fba")
}

fn suite() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vectors/suite")
}

fn kit(args: &[&str]) -> Output {
    Command::new(fba_bin()).args(args).env("FBA", fba_bin()).output().unwrap()
}

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// Streams of the bundled suite: the generated folder and the reference vectors it includes.
fn bundled_stream_count() -> usize {
    fba::conformance::load_streams(&suite()).unwrap().len()
}

/// A small suite of two generated streams (one face, one body), without manifest.
fn mini_suite(dir: &Path) -> PathBuf {
    let s = dir.join("mini");
    std::fs::create_dir_all(&s).unwrap();
    for f in ["face_q1_ip0.fba", "face_q1_ip0.recon.fap", "body_bq1.fba", "body_bq1.recon.bap"] {
        std::fs::copy(suite().join(f), s.join(f)).unwrap();
    }
    s
}

fn decode_cmd() -> String {
    format!("'{}' decode {{in}} -o {{fap}} --bap {{bap}}", fba_bin())
}

#[test]
fn fba_decode_passes_the_bundled_suite() {
    let dir = tempfile::tempdir().unwrap();
    let (j, x) = (dir.path().join("r.json"), dir.path().join("r.xml"));
    let out = kit(&[
        "conformance",
        "decoder",
        "--run",
        &decode_cmd(),
        "--jobs",
        "2",
        "--json",
        j.to_str().unwrap(),
        "--junit",
        x.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{text}\n{}", String::from_utf8_lossy(&out.stderr));
    let n = bundled_stream_count();
    assert!(n >= 40, "{n} streams");
    assert!(text.contains(&format!("{n}/{n} passed")), "{text}");
    let v = json(&j);
    assert_eq!(v["pass"], true);
    let results = v["results"].as_array().unwrap();
    assert_eq!(results.len(), n);
    assert!(results.iter().all(|r| r["pass"] == true && r["name"].is_string()));
    // The reference vectors are part of the run.
    assert!(results.iter().any(|r| r["name"] == "anger_q1_ip0"));
    assert!(results.iter().any(|r| r["name"] == "talk_fq1_bq3_ip0"));
    let xml = std::fs::read_to_string(&x).unwrap();
    assert_eq!(xml.matches("<testcase ").count(), n);
    assert_eq!(xml.matches("<failure").count(), 0);
}

#[test]
fn a_decoder_wrong_in_one_value_is_named_with_frame_parameter_and_bit_offset() {
    let dir = tempfile::tempdir().unwrap();
    // Frame 4 of face_q1_ip0: line 1 + 2*4 + 2 = 11 is its value line; token 2 is FAP 3.
    let script = dir.path().join("wrong.sh");
    std::fs::write(
        &script,
        "\"$FBA\" decode \"$1\" -o \"$2\" --bap \"$3\" || exit $?\n\
         if [ \"$4\" = face_q1_ip0 ]; then awk 'NR==11{$2=$2+1} {print}' \"$2\" > \"$2.t\" && mv \"$2.t\" \"$2\"; fi\n",
    )
    .unwrap();
    let j = dir.path().join("r.json");
    let run = format!("sh '{}' {{in}} {{fap}} {{bap}} {{name}}", script.display());
    let out = kit(&["conformance", "decoder", "--run", &run, "--jobs", "2", "--json", j.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{text}");
    let v = json(&j);
    let failing: Vec<&serde_json::Value> =
        v["results"].as_array().unwrap().iter().filter(|r| r["pass"] == false).collect();
    assert_eq!(failing.len(), 1, "{text}");
    let r = failing[0];
    assert_eq!(
        (r["name"].as_str(), r["frame"].as_u64(), r["parameter"].as_u64()),
        (Some("face_q1_ip0"), Some(4), Some(3))
    );
    let d = &r["verdict"]["difference"];
    assert_eq!(d["got"].as_i64().unwrap() - d["expected"].as_i64().unwrap(), 1);
    // The bit offset is the frame's offset in the stream (what `fba dump` prints).
    let bytes = std::fs::read(suite().join("face_q1_ip0.fba")).unwrap();
    let info = decode(&bytes, &DecoderOptions::default()).frames;
    assert_eq!(d["bit_offset"].as_u64(), Some(info[4].bit_offset));
    assert!(text.contains("face_q1_ip0") && text.contains("FAP 3 value"), "{text}");
    assert!(text.contains("features of the failing streams"), "{text}");
    assert_eq!(v["counts"]["pass"].as_u64(), Some(bundled_stream_count() as u64 - 1));
}

#[test]
fn crashing_hanging_and_silent_commands_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let s = mini_suite(dir.path());
    let sd = s.to_str().unwrap();
    let j = dir.path().join("r.json");
    let x = dir.path().join("r.xml");
    let status = |run: &str, extra: &[&str]| {
        let mut args = vec!["conformance", "decoder", "--suite", sd, "--run", run, "--json", j.to_str().unwrap()];
        args.extend_from_slice(extra);
        let out = kit(&args);
        assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stdout));
        let v = json(&j);
        let r = v["results"].as_array().unwrap().clone();
        assert_eq!(r.len(), 2);
        (r, String::from_utf8_lossy(&out.stdout).into_owned())
    };
    let (r, text) = status("sh -c 'echo decoder exploded >&2; exit 3' {in}", &["--junit", x.to_str().unwrap()]);
    assert!(r.iter().all(|r| r["status"] == "exit" && r["verdict"]["exit"]["code"] == 3), "{r:?}");
    assert!(r[0]["verdict"]["stderr_tail"].as_str().unwrap().contains("decoder exploded"));
    assert!(text.contains("exited with status 3") && text.contains("| decoder exploded"), "{text}");
    let xml = std::fs::read_to_string(&x).unwrap();
    assert_eq!(xml.matches("<failure type=\"exit\"").count(), 2, "{xml}");
    let (r, _) = status("sh -c 'kill -SEGV $$'", &[]);
    assert!(r.iter().all(|r| r["status"] == "crash"), "{r:?}");
    let (r, _) = status("sleep 60", &["--timeout", "1", "--jobs", "2"]);
    assert!(r.iter().all(|r| r["status"] == "timeout"), "{r:?}");
    let (r, _) = status("true {in} {out}", &[]);
    assert!(r.iter().all(|r| r["status"] == "missing_output"), "{r:?}");
    let (r, _) = status("/nonexistent/decoder {in}", &[]);
    assert!(r.iter().all(|r| r["status"] == "not_started"), "{r:?}");
    // Garbage output.
    let (r, _) = status("sh -c 'echo garbage > \"$1\"; echo garbage > \"$2\"' sh {fap} {bap}", &[]);
    assert!(r.iter().all(|r| r["status"] == "unreadable"), "{r:?}");
}

#[test]
fn usage_and_suite_errors_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let code = |args: &[&str]| kit(args).status.code();
    assert_eq!(code(&["conformance", "decoder", "--run", "x {bogus}"]), Some(2));
    assert_eq!(code(&["conformance", "decoder", "--run", "x 'open"]), Some(2));
    assert_eq!(code(&["conformance", "decoder", "--run", "x", "--suite", "/nonexistent/suite"]), Some(2));
    assert_eq!(code(&["conformance", "decoder", "--run", "x", "--suite", dir.path().to_str().unwrap()]), Some(2));
    assert_eq!(code(&["conformance", "encoder", "--run", "x", "--timeout", "-1"]), Some(2));
    // A changed file of a suite with a manifest.
    let s = dir.path().join("s");
    std::fs::create_dir_all(&s).unwrap();
    for f in ["face_q1_ip0.fba", "face_q1_ip0.recon.fap"] {
        std::fs::copy(suite().join(f), s.join(f)).unwrap();
    }
    let m = serde_json::json!({ "streams": [ { "name": "face_q1_ip0", "sha256": { "face_q1_ip0.fba": "00" } } ] });
    std::fs::write(s.join("manifest.json"), m.to_string()).unwrap();
    assert_eq!(code(&["conformance", "decoder", "--run", "x", "--suite", s.to_str().unwrap()]), Some(2));
}

fn encode_cmd() -> String {
    format!("'{}' encode [ {{fap}} ] [ --bap {{bap}} ] -o {{out}}", fba_bin())
}

#[test]
fn fba_encode_passes_the_encoder_check_with_bitrate_and_error() {
    let dir = tempfile::tempdir().unwrap();
    let j = dir.path().join("r.json");
    let out = kit(&["conformance", "encoder", "--run", &encode_cmd(), "--jobs", "2", "--json", j.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{text}\n{}", String::from_utf8_lossy(&out.stderr));
    let v = json(&j);
    let results = v["results"].as_array().unwrap();
    let n = fba::conformance::load_inputs(&suite()).unwrap().len();
    assert_eq!(results.len(), n);
    assert!(n >= 40, "{n}");
    for r in results {
        let m = &r["metrics"];
        assert!(m["bytes"].as_u64().unwrap() > 9 && m["kbit_per_s"].as_f64().unwrap() > 0.0, "{r}");
    }
    // `fba encode` quantises with fap_quant 1: errors within half a step, none for values that
    // are multiples of the step (the range-limit case).
    let get = |name: &str| results.iter().find(|r| r["name"] == name).unwrap();
    assert_eq!(get("face_range_limits")["metrics"]["max_error"], 0);
    assert!(get("face_q1_ip0")["metrics"]["max_error"].as_i64().unwrap() > 0);
    assert!(text.contains("kbit/s"), "{text}");
}

#[test]
fn an_encoder_that_corrupts_a_bit_is_caught_at_its_offset() {
    let dir = tempfile::tempdir().unwrap();
    let inputs = dir.path().join("in");
    std::fs::create_dir_all(&inputs).unwrap();
    for f in ["face_q1_ip0.fap", "face_q2_ip5.fap", "body_bq1.bap"] {
        std::fs::copy(suite().join(f), inputs.join(f)).unwrap();
    }
    // Bit 56 of a face stream is the marker bit of the first group mask (32 start code,
    // 19 plane header, 5 fap_quant): the strict decoder must reject it there.
    let script = dir.path().join("corrupt.sh");
    std::fs::write(
        &script,
        "out=\"$1\"; name=\"$2\"; shift 2\n\
         \"$FBA\" encode \"$@\" -o \"$out\" || exit $?\n\
         if [ \"$name\" = face_q2_ip5 ]; then python3 -c 'import sys; p=sys.argv[1]; b=bytearray(open(p,\"rb\").read()); b[7]^=0x80; open(p,\"wb\").write(b)' \"$out\"; fi\n",
    )
    .unwrap();
    let j = dir.path().join("r.json");
    let x = dir.path().join("r.xml");
    let run = format!("sh '{}' {{out}} {{name}} [ {{fap}} ] [ --bap {{bap}} ]", script.display());
    let out = kit(&[
        "conformance",
        "encoder",
        "--inputs",
        inputs.to_str().unwrap(),
        "--run",
        &run,
        "--json",
        j.to_str().unwrap(),
        "--junit",
        x.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{text}");
    let v = json(&j);
    let r = v["results"].as_array().unwrap();
    assert_eq!(r.len(), 3);
    let bad: Vec<_> = r.iter().filter(|r| r["pass"] == false).collect();
    assert_eq!(bad.len(), 1, "{text}");
    assert_eq!(bad[0]["name"], "face_q2_ip5");
    assert_eq!(bad[0]["status"], "violation");
    // The strict decoder locates header errors at the start of the element that holds them:
    // the face I-frame header (fap_quant and the group masks) starts at bit 51.
    assert_eq!(bad[0]["verdict"]["bit"], 51, "{}", bad[0]);
    assert!(bad[0]["verdict"]["rule"].as_str().unwrap().contains("marker"), "{}", bad[0]);
    assert!(std::fs::read_to_string(&x).unwrap().contains("<failure type=\"violation\""));
}

#[test]
fn an_encoder_beyond_the_quantisation_bound_is_caught() {
    // An "encoder" that writes the stream of a different input: values differ far beyond
    // half a quantiser step.
    let dir = tempfile::tempdir().unwrap();
    let inputs = dir.path().join("in");
    std::fs::create_dir_all(&inputs).unwrap();
    std::fs::copy(suite().join("face_q1_ip0.fap"), inputs.join("face_q1_ip0.fap")).unwrap();
    let other = suite().join("face_q1_ip0.fap");
    let text = std::fs::read_to_string(&other).unwrap();
    // Shift every value of frame 2's value line (line 7) by 10 FAPU.
    let lines: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 6 {
                let mut t: Vec<String> = l.split_whitespace().map(String::from).collect();
                for v in t.iter_mut().skip(1) {
                    *v = (v.parse::<i64>().unwrap() + 10).to_string();
                }
                t.join(" ")
            } else {
                l.to_string()
            }
        })
        .collect();
    let shifted = dir.path().join("shifted.fap");
    std::fs::write(&shifted, lines.join("\n") + "\n").unwrap();
    let run = format!("'{}' encode '{}' -o {{out}}", fba_bin(), shifted.display());
    let j = dir.path().join("r.json");
    let out = kit(&[
        "conformance",
        "encoder",
        "--inputs",
        inputs.to_str().unwrap(),
        "--run",
        &run,
        "--json",
        j.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stdout));
    let v = json(&j);
    let r = &v["results"][0];
    assert_eq!(r["status"], "out_of_bound", "{r}");
    assert_eq!(r["frame"], 2);
    assert_eq!(r["parameter"], 3);
    // 10 FAPU off, give or take half a step (FAP 3 has QP 4): beyond the bound of 2.
    let d = &r["verdict"]["difference"];
    assert!((d["got"].as_i64().unwrap() - d["expected"].as_i64().unwrap()).abs() >= 8, "{r}");
    assert_eq!(r["verdict"]["bound"], 2);
    assert!(r["metrics"]["max_error"].as_i64().unwrap() >= 8);
}
