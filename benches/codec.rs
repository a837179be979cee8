//! Decode and encode throughput (frames/s) on the face test vectors, with the fast Fenwick
//! model and with the linear reference model (the visage design: linear search and O(n)
//! update). Both produce identical output (asserted before timing).
//!
//! The body vectors (`bap/`) are measured the same way (`codec/body/...`).
//!
//! `cargo bench --bench codec`

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use fba::bap::file::read_bap_file;
use fba::bitstream::model::{FenwickModel, LinearModel};
use fba::bitstream::{decode_with, encode_fba_with, encode_with, DecoderOptions, EncoderSettings};
use fba::fap::file::read_fap_file;

const VECTORS: [(&str, &str, u8, usize); 4] = [
    ("anger_q1_ip0", "anger", 1, 0),
    ("fear_q2_ip10", "fear", 2, 10),
    ("synth_ve_q1_ip0", "synth_ve_q1_ip0", 1, 0),
    ("synth_ve_q1_ip7", "synth_ve_q1_ip7", 1, 7),
];

fn dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vectors/fba")
}

fn bench(c: &mut Criterion) {
    let opts = DecoderOptions::default();
    for (stem, input, q, ip) in VECTORS {
        let bytes = std::fs::read(dir().join(format!("{stem}.fba"))).expect("vector");
        let seq = read_fap_file(dir().join(format!("fap/{input}.fap"))).expect("input").sequence;
        let settings = EncoderSettings { fap_quant: q, intra_period: ip, ..EncoderSettings::default() };
        let fast = decode_with::<FenwickModel>(&bytes, &opts);
        let slow = decode_with::<LinearModel>(&bytes, &opts);
        assert!(fast.error.is_none() && fast.sequence == slow.sequence, "{stem}: outputs differ");
        let e1 = encode_with::<FenwickModel>(&seq, &settings).expect("encode");
        let e2 = encode_with::<LinearModel>(&seq, &settings).expect("encode");
        assert!(e1.bytes == bytes && e2.bytes == bytes, "{stem}: encodings differ");

        let mut g = c.benchmark_group(format!("codec/{stem}"));
        g.throughput(Throughput::Elements(fast.frames.len() as u64));
        g.bench_function("decode/fenwick", |b| b.iter(|| decode_with::<FenwickModel>(black_box(&bytes), &opts)));
        g.bench_function("decode/linear", |b| b.iter(|| decode_with::<LinearModel>(black_box(&bytes), &opts)));
        g.bench_function("encode/fenwick", |b| b.iter(|| encode_with::<FenwickModel>(black_box(&seq), &settings)));
        g.bench_function("encode/linear", |b| b.iter(|| encode_with::<LinearModel>(black_box(&seq), &settings)));
        g.finish();
    }
}

/// (stream stem, input stem, fap_quant if the stream has FAPs, bap_quant, intra period).
const BODY_VECTORS: [(&str, &str, Option<u8>, u8, usize); 4] = [
    ("gait_bq1_ip0", "gait", None, 1, 0),
    ("allbaps_bq2_ip10", "allbaps", None, 2, 10),
    ("talk_fq1_bq3_ip0", "talk", Some(1), 3, 0),
    ("wave_fq2_bq5_ip7", "wave", Some(2), 5, 7),
];

fn bench_body(c: &mut Criterion) {
    let opts = DecoderOptions::default();
    let bdir = dir().join("bap");
    for (stem, input, fq, bq, ip) in BODY_VECTORS {
        let bytes = std::fs::read(bdir.join(format!("{stem}.fba"))).expect("vector");
        let body = read_bap_file(bdir.join(format!("{input}.bap"))).expect("input").sequence;
        let face = fq.map(|_| read_fap_file(bdir.join(format!("{input}.fap"))).expect("input").sequence);
        let settings = EncoderSettings {
            fap_quant: fq.unwrap_or(1),
            bap_quant: bq,
            intra_period: ip,
            ..EncoderSettings::default()
        };
        let fast = decode_with::<FenwickModel>(&bytes, &opts);
        let slow = decode_with::<LinearModel>(&bytes, &opts);
        assert!(fast.error.is_none() && fast.body == slow.body && fast.sequence == slow.sequence, "{stem}");
        let enc = |b: &[u8]| b == bytes.as_slice();
        let e1 = encode_fba_with::<FenwickModel>(face.as_ref(), Some(&body), &settings).expect("encode");
        let e2 = encode_fba_with::<LinearModel>(face.as_ref(), Some(&body), &settings).expect("encode");
        assert!(enc(&e1.bytes) && enc(&e2.bytes), "{stem}: encodings differ");

        let mut g = c.benchmark_group(format!("codec/body/{stem}"));
        g.throughput(Throughput::Elements(fast.frames.len() as u64));
        g.bench_function("decode/fenwick", |b| b.iter(|| decode_with::<FenwickModel>(black_box(&bytes), &opts)));
        g.bench_function("decode/linear", |b| b.iter(|| decode_with::<LinearModel>(black_box(&bytes), &opts)));
        g.bench_function("encode/fenwick", |b| {
            b.iter(|| encode_fba_with::<FenwickModel>(face.as_ref(), Some(black_box(&body)), &settings))
        });
        g.bench_function("encode/linear", |b| {
            b.iter(|| encode_fba_with::<LinearModel>(face.as_ref(), Some(black_box(&body)), &settings))
        });
        g.finish();
    }
}

criterion_group!(benches, bench, bench_body);
criterion_main!(benches);
