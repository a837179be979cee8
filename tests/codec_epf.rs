//! `fba encode --epf`: an encoder parameter file that spells out what the automatic encoder
//! decides (I frames, masks, quantiser, code-31 ranges, frame rate, skips) reproduces every face
//! vector byte for byte, and EPF-only decisions (a quantiser change, explicit ranges, time codes)
//! reach the stream and decode back.

use std::fmt::Write as _;

use fba::bitstream::{decode, encode_epf, DecoderOptions, EncodeError, EncoderSettings};
use fba::fap::file::read_fap_file;
use fba::fap::tables::GROUP_START;
use fba::fap::{FapFrame, FapSequence};
use fba::stream::epf::parse_epf;

mod common;
use common::{face_vectors, vector_dir as dir};

/// `FMT` arguments for a frame's mask: per group 0 (empty), 3 (full), else 1/2 and the bits.
fn fmt_line(f: &FapFrame) -> String {
    let mut s = String::from("FMT");
    for g in 0..10 {
        let bits = &f.mask[GROUP_START[g]..GROUP_START[g + 1]];
        let n = bits.iter().filter(|&&b| b).count();
        if n == 0 {
            s.push_str(" 0");
        } else if n == bits.len() {
            s.push_str(" 3");
        } else {
            let t = if f.group_interpolates(g as u8 + 1) { 2 } else { 1 };
            write!(s, " {t}").unwrap();
            for &b in bits {
                write!(s, " {}", u8::from(b)).unwrap();
            }
        }
    }
    s
}

/// The EPF of the automatic encoder's decisions for `seq` with fap_quant `q` and intra period `ip`.
fn epf_for(seq: &FapSequence, q: u8, ip: usize) -> String {
    let mut s = String::from("# written by tests/codec_epf.rs\n");
    let range = |tag: &str, v: i32| format!("{tag}{}\n", format!(" {v}").repeat(66));
    let mut last_mask = None;
    for (k, f) in seq.frames.iter().enumerate() {
        let intra = k == 0 || last_mask != Some(f.mask) || (ip > 0 && k % ip == 0);
        last_mask = Some(f.mask);
        writeln!(s, "FBM 1\nFFR {}\nISI {}", f.number, u8::from(intra)).unwrap();
        if intra {
            writeln!(s, "FRR {} 0 0\n{}\nFQU {q}", seq.frame_rate as u32, fmt_line(f)).unwrap();
            for (tag, v) in [("FIX", 1860), ("FIN", -1860), ("FPX", 1860), ("FPN", -1860)] {
                s.push_str(&range(tag, v));
            }
        }
        if let Some(next) = seq.frames.get(k + 1) {
            let gap = next.number - f.number - 1;
            if gap > 0 {
                writeln!(s, "SKN {gap}").unwrap();
            }
        }
    }
    s
}

#[test]
fn an_epf_of_the_automatic_decisions_reproduces_every_face_vector() {
    let mut checked = 0;
    for (stem, input, q, ip) in face_vectors() {
        let seq = read_fap_file(dir().join(format!("fap/{input}.fap"))).unwrap().sequence;
        let text = epf_for(&seq, q, ip);
        let epf = parse_epf(text.as_bytes(), "generated.epf").unwrap_or_else(|e| panic!("{stem}: {e}"));
        // Settings that differ from the EPF's must not matter.
        let settings = EncoderSettings { fap_quant: 7, intra_period: 3, ..EncoderSettings::default() };
        let enc = encode_epf(&epf, Some(&seq), None, &settings).unwrap_or_else(|e| panic!("{stem}: {e}"));
        let want = std::fs::read(dir().join(format!("{stem}.fba"))).unwrap();
        assert!(
            enc.bytes == want,
            "{stem}: EPF encoding differs from the vector ({} vs {} bytes)",
            enc.bytes.len(),
            want.len()
        );
        checked += 1;
    }
    assert!(checked >= 10, "only {checked} vectors");
}

fn anger() -> FapSequence {
    read_fap_file(dir().join("fap/anger.fap")).unwrap().sequence
}

#[test]
fn quantiser_time_code_and_explicit_ranges_reach_the_stream() {
    let seq = anger();
    let n = seq.frames.len().min(12);
    let mut text = String::new();
    for (k, f) in seq.frames.iter().take(n).enumerate() {
        let intra = k == 0 || k == 6;
        writeln!(text, "FBM 1\nFFR {}\nISI {}", f.number, u8::from(intra)).unwrap();
        if k == 0 {
            writeln!(text, "TC 1 2 1 3\nFRR 25 0 0\n{}\nFQU 1", fmt_line(f)).unwrap();
            for (tag, v) in [("FIX", 1860), ("FIN", -1860), ("FPX", 900), ("FPN", -900)] {
                writeln!(text, "{tag}{}", format!(" {v}").repeat(66)).unwrap();
            }
        }
        if k == 6 {
            // A new quantiser; the ranges in force are re-signalled.
            writeln!(text, "{}\nFQU 2", fmt_line(f)).unwrap();
        }
    }
    let epf = parse_epf(text.as_bytes(), "t.epf").unwrap();
    let sub = FapSequence { frames: seq.frames[..n].to_vec(), ..seq.clone() };
    let enc = encode_epf(&epf, Some(&sub), None, &EncoderSettings::default()).unwrap();
    let dec = decode(&enc.bytes, &DecoderOptions { trace: true, ..DecoderOptions::default() });
    assert!(dec.error.is_none(), "{:?}", dec.error);
    assert_eq!(dec.sequence.frames, enc.reconstruction.frames, "decoder == encoder reconstruction");
    let intra: Vec<bool> = dec.frames.iter().map(|f| f.is_intra).collect();
    assert!(intra[0] && intra[6] && !intra[1] && !intra[7], "{intra:?}");
    let tc = dec.trace[0].header.face_timing.and_then(|t| t.time_code).expect("time code sent");
    assert_eq!((tc.hours, tc.minutes, tc.seconds, tc.marker), (1, 2, 3, true));
    assert!(dec.trace[6].header.face_timing.and_then(|t| t.time_code).is_some(), "time code persists (VQ-27)");
    let quants: Vec<u8> = dec.trace.iter().filter_map(|t| t.face_intra.as_ref().map(|h| h.fap_quant)).collect();
    assert_eq!(quants, vec![1, 2]);
    // Step doubles after frame 6: reconstructed values there are multiples of 2 x QP.
    for f in &enc.reconstruction.frames[6..] {
        for (i, &v) in f.values.iter().enumerate().skip(2) {
            let qp = fba::fap::tables::FAPS[i].qp;
            assert_eq!(v % (2 * qp), 0, "FAP {} value {v} at quantiser 2", i + 1);
        }
    }
}

#[test]
fn a_value_outside_the_epf_range_is_refused_not_clipped() {
    let seq = anger();
    let f = &seq.frames[0];
    let text = format!(
        "FBM 1\nFFR {}\nISI 1\n{}\nFQU 1\nFIX{}\nFIN{}\nFPX{}\nFPN{}\n",
        f.number,
        fmt_line(f),
        " 0".repeat(66),
        " 0".repeat(66),
        " 0".repeat(66),
        " 0".repeat(66)
    );
    let epf = parse_epf(text.as_bytes(), "t.epf").unwrap();
    let sub = FapSequence { frames: vec![f.clone()], ..seq.clone() };
    assert!(f.values.iter().skip(2).zip(&f.mask[2..]).any(|(&v, &m)| m && v != 0), "frame 0 has a non-zero FAP");
    match encode_epf(&epf, Some(&sub), None, &EncoderSettings::default()) {
        Err(EncodeError::OutOfRange { code: 0, .. }) => {}
        other => panic!("expected OutOfRange with code 0, got {other:?}"),
    }
}

#[test]
fn a_p_frame_with_a_new_mask_and_a_missing_fap_file_are_errors() {
    let seq = anger();
    let (a, b) = (&seq.frames[0], &seq.frames[1]);
    let mut other = b.clone();
    other.mask[2] = !other.mask[2];
    let text = format!(
        "FBM 1\nFFR {}\nISI 1\n{}\nFBM 1\nFFR {}\nISI 0\n{}\n",
        a.number,
        fmt_line(a),
        b.number,
        fmt_line(&other)
    );
    let epf = parse_epf(text.as_bytes(), "t.epf").unwrap();
    let err = encode_epf(&epf, Some(&seq), None, &EncoderSettings::default()).unwrap_err().to_string();
    assert!(err.contains("must be an I frame"), "{err}");
    let err = encode_epf(&epf, None, None, &EncoderSettings::default()).unwrap_err().to_string();
    assert!(err.contains("no .fap file"), "{err}");
}

/// `BMT` arguments for a BAP mask: per group 0, 3, or 1 and the bits in list order.
fn bmt_line(mask: &[bool]) -> String {
    let mut s = String::from("BMT");
    for group in fba::bap::tables::BAP_GROUPS.iter() {
        let bits: Vec<bool> = group.iter().map(|&b| mask[usize::from(b) - 1]).collect();
        let n = bits.iter().filter(|&&b| b).count();
        if n == 0 {
            s.push_str(" 0");
        } else if n == bits.len() {
            s.push_str(" 3");
        } else {
            s.push_str(" 1");
            for b in bits {
                write!(s, " {}", u8::from(b)).unwrap();
            }
        }
    }
    s
}

#[test]
fn an_epf_reproduces_every_body_vector() {
    use fba::bap::file::read_bap_file;
    let bdir = dir().join("bap");
    let mut checked = 0;
    for e in std::fs::read_dir(&bdir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().and_then(|x| x.to_str()) != Some("fba") {
            continue;
        }
        let stem = p.file_stem().unwrap().to_str().unwrap().to_string();
        let name = stem.split('_').next().unwrap();
        let field = |prefix: &str| -> Option<usize> {
            stem.split('_').find_map(|t| t.strip_prefix(prefix).and_then(|v| v.parse().ok()))
        };
        let (fq, bq, ip) = (field("fq"), field("bq").unwrap(), field("ip").unwrap());
        let body = read_bap_file(bdir.join(format!("{name}.bap"))).unwrap().sequence;
        let face = fq.map(|_| read_fap_file(bdir.join(format!("{name}.fap"))).unwrap().sequence);
        let mut text = String::new();
        let (mut last_f, mut last_b) = (None, None);
        for (k, bf) in body.frames.iter().enumerate() {
            let ff = face.as_ref().map(|s| &s.frames[k]);
            let intra =
                k == 0 || ff.map(|f| f.mask) != last_f || Some(bf.mask.clone()) != last_b || (ip > 0 && k % ip == 0);
            last_f = ff.map(|f| f.mask);
            last_b = Some(bf.mask.clone());
            let fbm = if ff.is_some() { 3 } else { 2 };
            writeln!(text, "FBM {fbm}\nBFR {}\nISI {}", bf.number, u8::from(intra)).unwrap();
            if let Some(f) = ff {
                writeln!(text, "FFR {}", f.number).unwrap();
            }
            if intra {
                if let Some(f) = ff {
                    writeln!(text, "FRR 25 0 0\n{}\nFQU {}", fmt_line(f), fq.unwrap()).unwrap();
                    for (tag, v) in [("FIX", 1860), ("FIN", -1860), ("FPX", 1860), ("FPN", -1860)] {
                        writeln!(text, "{tag}{}", format!(" {v}").repeat(66)).unwrap();
                    }
                } else {
                    writeln!(text, "BRR 25 0 0").unwrap();
                }
                writeln!(text, "{}\nBQU {bq}", bmt_line(&bf.mask)).unwrap();
                for (tag, v) in [("BIX", 1860), ("BIN", -1860), ("BPX", 1860), ("BPN", -1860)] {
                    writeln!(text, "{tag}{}", format!(" {v}").repeat(296)).unwrap();
                }
            }
        }
        let epf = parse_epf(text.as_bytes(), "generated.epf").unwrap_or_else(|e| panic!("{stem}: {e}"));
        let enc = encode_epf(&epf, face.as_ref(), Some(&body), &EncoderSettings::default())
            .unwrap_or_else(|e| panic!("{stem}: {e}"));
        let want = std::fs::read(&p).unwrap();
        assert!(enc.bytes == want, "{stem}: EPF encoding differs ({} vs {} bytes)", enc.bytes.len(), want.len());
        checked += 1;
    }
    assert_eq!(checked, 4);
}

#[test]
fn a_masked_bap_without_any_range_is_refused() {
    use fba::bap::file::read_bap_file;
    let body = read_bap_file(dir().join("bap/gait.bap")).unwrap().sequence;
    let f = &body.frames[0];
    let text = format!("FBM 2\nBFR {}\nISI 1\n{}\nBQU 1\n", f.number, bmt_line(&f.mask));
    let epf = parse_epf(text.as_bytes(), "t.epf").unwrap();
    let err = encode_epf(&epf, None, Some(&body), &EncoderSettings::default()).unwrap_err().to_string();
    assert!(err.contains("no BIX/BIN/BPX/BPN range") && err.contains("line 1"), "{err}");
}

#[test]
fn the_cli_takes_an_epf() {
    let seq = anger();
    let tmp = tempfile::tempdir().unwrap();
    let epf = tmp.path().join("run.epf");
    std::fs::write(&epf, epf_for(&seq, 2, 10)).unwrap();
    let out = tmp.path().join("out.fba");
    let encode = || {
        std::process::Command::new(env!("CARGO_BIN_EXE_fba"))
            .arg("encode")
            .arg(dir().join("fap/anger.fap"))
            .arg("--epf")
            .arg(&epf)
            .arg("-o")
            .arg(&out)
            .output()
            .unwrap()
    };
    let o = encode();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read(&out).unwrap() == std::fs::read(dir().join("anger_q2_ip10.fba")).unwrap());
    // A broken EPF names the file and the line, and writes nothing.
    std::fs::write(&epf, "FBM 1\nFFR 0\nISI 1\nFQU 99\n").unwrap();
    std::fs::remove_file(&out).unwrap();
    let o = encode();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("run.epf") && err.contains('4'), "{err}");
    assert!(!out.exists());
}
