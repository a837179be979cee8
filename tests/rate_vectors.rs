//! Rate control on the Xface animations (issue 21): bits and achieved max error at several E,
//! against the default encoder and `--ranges tight`, every stream decoded strictly and checked
//! on held values. The figures are printed (`--nocapture`) and bounded: the goals of the issue
//! are asserted where they are met today.

use fba::bitstream::rate::{encode_max_error, ErrorLimits, RateRequest};
use fba::bitstream::{decode, encode, DecoderOptions, EncoderSettings, RangeChoice};
use fba::fap::file::read_fap_file;

mod common;

const XFACE: [&str; 8] = ["anger", "beg", "disgust", "fear", "happy-for", "hate", "joy", "pride"];

fn tight() -> EncoderSettings {
    EncoderSettings { ranges: RangeChoice::Tightest, ..EncoderSettings::default() }
}

#[test]
fn xface_animations_at_several_limits() {
    let dir = common::vector_dir().join("fap");
    let mut ratios = Vec::new();
    for name in XFACE {
        let seq = read_fap_file(dir.join(format!("{name}.fap"))).unwrap().sequence;
        let default = encode(&seq, &EncoderSettings::default()).unwrap();
        let ranges_tight = encode(&seq, &tight()).unwrap();
        let secs = seq.frames.len() as f64 / seq.frame_rate;
        // The default settings' own worst error on held values.
        let part = fba::bitstream::rate::parts::PartInput::face(&seq, &ErrorLimits::uniform(0));
        let dout = fba::bitstream::rate::verify::decode_strict(&default.bytes).unwrap();
        let e_default = fba::bitstream::rate::verify::check(&[&part], &dout).max_error() as i32;
        for e in [e_default, 10, 50, 100, 340] {
            let req = RateRequest { baselines: Vec::new(), ..RateRequest::uniform(e, &EncoderSettings::default()) };
            let got = encode_max_error(Some(&seq), None, &tight(), &req).unwrap();
            let out = decode(&got.encoded.bytes, &DecoderOptions { strict: true, ..DecoderOptions::default() });
            assert!(out.error.is_none(), "{name} E {e}: {:?}", out.error);
            assert_eq!(out.sequence.frames, got.encoded.reconstruction.frames, "{name} E {e}");
            assert!(got.report.max_error <= i64::from(e), "{name} E {e}: {}", got.report.max_error);
            let kbps = got.encoded.stats.bits as f64 / secs / 1000.0;
            println!(
                "{name:9} E {e:4}: {:6} bits {kbps:6.2} kbit/s (default {} = {:.2} kbit/s, tight {}), max error {}, \
                 {} of {} frames sent, {} I",
                got.encoded.stats.bits,
                default.stats.bits,
                default.stats.bits as f64 / secs / 1000.0,
                ranges_tight.stats.bits,
                got.report.max_error,
                got.report.sent_frames,
                got.report.input_frames,
                got.report.intra_frames.len()
            );
            if e == e_default {
                ratios.push(got.encoded.stats.bits as f64 / default.stats.bits as f64);
                assert!(got.encoded.stats.bits <= ranges_tight.stats.bits, "{name}: not below --ranges tight");
            }
            if e == 340 {
                assert!(kbps <= 2.0, "{name}: {kbps} kbit/s at E 340");
            }
        }
    }
    ratios.sort_by(f64::total_cmp);
    let median = (ratios[3] + ratios[4]) / 2.0;
    println!("median bits / default bits at the default's max error: {median:.3} ({ratios:?})");
    assert!(median <= 1.0 / 3.0, "median ratio {median}");
}

fn fba() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_fba"))
}

#[test]
fn cli_writes_reports_and_refuses_impossible_requests() {
    let dir = tempfile::tempdir().unwrap();
    let input = common::vector_dir().join("fap/anger.fap");
    let out = dir.path().join("anger.fba");
    let run =
        fba().arg("encode").arg(&input).args(["--max-error", "100", "--json", "-", "-o"]).arg(&out).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let report: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(report["input_frames"], 108);
    assert!(report["max_error"].as_i64().unwrap() <= 100);
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(report["bytes"].as_u64(), Some(bytes.len() as u64));
    let sent = report["sent_frames"].as_u64().unwrap();
    assert_eq!(sent + report["skipped_frames"].as_u64().unwrap(), 108);
    assert_eq!(report["frame_bits"].as_array().unwrap().len() as u64, sent);

    // E = 0 needs fap_quant 0, which cannot carry the synthetic eyeball yaw -4480.
    let synth = common::vector_dir().join("fap/synth_ve_q1_ip0.fap");
    let missing = dir.path().join("never.fba");
    let run = fba().arg("encode").arg(&synth).args(["--max-error", "0", "-o"]).arg(&missing).output().unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    assert!(err.contains("impossible request") && err.contains("beyond ±1860 at quantiser 0"), "{err}");
    assert!(!missing.exists(), "no output for a refused request");

    // A fixed quantiser too coarse for the limit: head_pitch (QP 170) at fap_quant 2 is off by
    // up to 170.
    let run = fba().arg("encode").arg(&input).args(["--max-error", "100", "--quant", "2"]).output().unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success() && err.contains("quantiser 2 (--quant / --bap-quant) is too coarse"), "{err}");
    let run =
        fba().arg("encode").arg(&input).args(["--max-error", "100", "--quant", "1", "--json", "-"]).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let report: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert!(report["segments"].as_array().unwrap().iter().all(|s| s["fap_quant"] == 1 || s["intra"] == false));

    // A rate below the header cost.
    let run = fba().arg("encode").arg(&input).args(["--bitrate", "0.01"]).output().unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success() && err.contains("is below what the stream needs"), "{err}");

    // A bad limits file names itself and the line.
    let lim = dir.path().join("bad.lim");
    std::fs::write(&lim, "default 100\ngroup 11 5\n").unwrap();
    let run = fba().arg("encode").arg(&input).arg("--error-file").arg(&lim).output().unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success() && err.contains("bad.lim:2: FAP group 11 is not in 1..=10"), "{err}");

    // Per-group limits: the jaw group tight, the rest loose.
    std::fs::write(&lim, "default 340\ngroup 2 20\n").unwrap();
    let run = fba().arg("encode").arg(&input).arg("--error-file").arg(&lim).args(["--json", "-"]).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let report: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let group2 = report["group_error"][0][1].as_i64().unwrap();
    assert!(group2 <= 20, "group 2 error {group2}");
}
