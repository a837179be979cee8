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
