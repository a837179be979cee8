//! Decode or encode one test vector N times with a chosen model, for instruction counts that
//! do not depend on the machine's load:
//!
//! `valgrind --tool=callgrind target/release/examples/codec_count decode fenwick anger_q1_ip0 3`
//!
//! (`BENCHMARKS.md`, codec section, has the figures.)

use std::path::Path;

use fba::bitstream::model::{FenwickModel, LinearModel};
use fba::bitstream::{decode_with, encode_with, DecoderOptions, EncoderSettings};
use fba::fap::file::read_fap_file;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [op, model, stem, times] = args.as_slice() else {
        return Err("usage: codec_count decode|encode fenwick|linear VECTOR_STEM TIMES".into());
    };
    let times: usize = times.parse()?;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vectors/fba");
    let opts = DecoderOptions::default();
    if dir.join(format!("bap/{stem}.fba")).exists() {
        return body(&dir.join("bap"), op, model, stem, times);
    }
    let bytes = std::fs::read(dir.join(format!("{stem}.fba")))?;
    let parts: Vec<&str> = stem.rsplitn(3, '_').collect();
    let ip: usize = parts.first().and_then(|p| p.strip_prefix("ip")).ok_or("stem NAME_qQ_ipP")?.parse()?;
    let q: u8 = parts.get(1).and_then(|p| p.strip_prefix('q')).ok_or("stem NAME_qQ_ipP")?.parse()?;
    let name = parts.get(2).ok_or("stem NAME_qQ_ipP")?;
    let input = if dir.join(format!("fap/{stem}.fap")).exists() { stem.clone() } else { name.to_string() };
    let seq = read_fap_file(dir.join(format!("fap/{input}.fap")))?.sequence;
    let settings = EncoderSettings { fap_quant: q, intra_period: ip, ..EncoderSettings::default() };
    let mut frames = 0;
    for _ in 0..times {
        frames += match (op.as_str(), model.as_str()) {
            ("decode", "fenwick") => decode_with::<FenwickModel>(&bytes, &opts).frames.len(),
            ("decode", "linear") => decode_with::<LinearModel>(&bytes, &opts).frames.len(),
            ("encode", "fenwick") => encode_with::<FenwickModel>(&seq, &settings)?.stats.frames,
            ("encode", "linear") => encode_with::<LinearModel>(&seq, &settings)?.stats.frames,
            _ => return Err(format!("unknown {op} / {model}").into()),
        };
    }
    println!("{frames} frames");
    Ok(())
}

/// The same for a body vector `NAME[_fqF]_bqB_ipP` in `bap/`.
fn body(dir: &Path, op: &str, model: &str, stem: &str, times: usize) -> Result<(), Box<dyn std::error::Error>> {
    use fba::bap::file::read_bap_file;
    use fba::bitstream::encode_fba_with;
    let bytes = std::fs::read(dir.join(format!("{stem}.fba")))?;
    let field =
        |prefix: &str| stem.split('_').find_map(|t| t.strip_prefix(prefix).and_then(|v| v.parse::<usize>().ok()));
    let name = stem.split('_').next().unwrap_or_default();
    let body = read_bap_file(dir.join(format!("{name}.bap")))?.sequence;
    let fq = field("fq");
    let face = match fq {
        Some(_) => Some(read_fap_file(dir.join(format!("{name}.fap")))?.sequence),
        None => None,
    };
    let settings = EncoderSettings {
        fap_quant: fq.unwrap_or(1) as u8,
        bap_quant: field("bq").ok_or("no bq")? as u8,
        intra_period: field("ip").ok_or("no ip")?,
        ..EncoderSettings::default()
    };
    let opts = DecoderOptions::default();
    let mut frames = 0;
    for _ in 0..times {
        frames += match (op, model) {
            ("decode", "fenwick") => decode_with::<FenwickModel>(&bytes, &opts).frames.len(),
            ("decode", "linear") => decode_with::<LinearModel>(&bytes, &opts).frames.len(),
            ("encode", "fenwick") => {
                encode_fba_with::<FenwickModel>(face.as_ref(), Some(&body), &settings)?.stats.frames
            }
            ("encode", "linear") => encode_fba_with::<LinearModel>(face.as_ref(), Some(&body), &settings)?.stats.frames,
            _ => return Err(format!("unknown {op} / {model}").into()),
        };
    }
    println!("{frames} frames");
    Ok(())
}
