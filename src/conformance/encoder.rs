//! The encoder check: feed each input to the user's encoder, decode the stream it wrote with
//! the strict decoder (every marker, stuffing bit, range and start code checked) and compare
//! the decoded values with the input, within the bound the stream itself signals: half the
//! quantiser step in force at that frame (`QP x fap_quant` for a low-level FAP, `fap_quant` for
//! viseme blends and expression intensities, `BQP x bap_pred_scale[bap_quant]` for a BAP; 0
//! with quantiser 0). Selects, flags, masks and frame numbers must be exact, and every input
//! frame must be coded. Frame numbers count from the first input frame (the stream's numbers
//! start at 0).

use std::collections::BTreeMap;
use std::path::Path;

use super::command::{self, Exit, Template};
use super::decoder::arg;
use super::diff::Difference;
use super::report::{EncoderMetrics, StreamResult, Verdict};
use super::suite::EncoderInput;
use super::RunOptions;
use crate::bap::tables::BqpTable;
use crate::bap::{BapFrame, BapSequence};
use crate::bitstream::paramset::{Baps, Faps, ParamSet};
use crate::bitstream::{decode, DecodeOutput, DecoderOptions};
use crate::fap::{FapFrame, FapSequence};

/// Run the encoder check over `inputs`.
pub fn check_encoder(inputs: &[EncoderInput], template: &Template, opts: &RunOptions) -> Vec<StreamResult> {
    super::parallel(inputs, opts.jobs, |i| check_input(i, template, opts))
}

/// The inputs, read.
struct Inputs {
    face: Option<FapSequence>,
    body: Option<BapSequence>,
}

fn read_inputs(input: &EncoderInput, opts: &RunOptions) -> Result<Inputs, Verdict> {
    let read = crate::fap::file::ReadOptions { limits: opts.limits, ..Default::default() };
    let unreadable = |p: &Path, e: String| Verdict::Unreadable { path: p.display().to_string(), error: e };
    let face = match &input.fap {
        Some(p) => {
            Some(crate::fap::file::read_fap_file_with(p, &read).map_err(|e| unreadable(p, e.to_string()))?.sequence)
        }
        None => None,
    };
    let body = match &input.bap {
        Some(p) => {
            Some(crate::bap::file::read_bap_file_with(p, &read).map_err(|e| unreadable(p, e.to_string()))?.sequence)
        }
        None => None,
    };
    Ok(Inputs { face, body })
}

/// Features of an input (what the encoder has to code).
fn input_features(inp: &Inputs) -> Vec<String> {
    let mut f = Vec::new();
    match (&inp.face, &inp.body) {
        (Some(_), Some(_)) => f.push("face+body".to_string()),
        (Some(_), None) => f.push("face".to_string()),
        (None, Some(_)) => f.push("body".to_string()),
        (None, None) => {}
    }
    if let Some(s) = &inp.face {
        if s.frames.iter().any(|fr| fr.mask.first() == Some(&true)) {
            f.push("visemes".into());
        }
        if s.frames.iter().any(|fr| fr.mask.get(1) == Some(&true)) {
            f.push("expressions".into());
        }
        if s.frames.windows(2).any(|w| matches!(w, [a, b] if b.number > a.number + 1)) {
            f.push("skipped_frames".into());
        }
        if s.frames.windows(2).any(|w| matches!(w, [a, b] if a.mask != b.mask)) {
            f.push("mask_changes".into());
        }
    }
    f
}

fn check_input(input: &EncoderInput, template: &Template, opts: &RunOptions) -> StreamResult {
    let inp = match read_inputs(input, opts) {
        Ok(i) => i,
        Err(v) => return StreamResult::new(&input.name, v, Vec::new(), 0.0, Vec::new()),
    };
    let features = input.features.clone().unwrap_or_else(|| input_features(&inp));
    let result =
        |v: Verdict, secs: f64, argv: Vec<String>| StreamResult::new(&input.name, v, features.clone(), secs, argv);
    let dir = opts.work_dir.join(&input.name);
    if let Err(e) = std::fs::create_dir_all(&dir) {
        let exit = Exit::SpawnFailed { error: format!("creating {}: {e}", dir.display()) };
        return result(Verdict::Command { exit, stderr_tail: String::new() }, 0.0, Vec::new());
    }
    let out = dir.join(format!("{}.fba", input.name));
    let abs = |p: &Path| arg(&p.canonicalize().unwrap_or_else(|_| p.to_path_buf()));
    let mut values: BTreeMap<&str, String> =
        [("out", arg(&out)), ("name", input.name.clone()), ("dir", arg(&dir))].into_iter().collect();
    if let Some(p) = &input.fap {
        values.insert("fap", abs(p));
    }
    if let Some(p) = &input.bap {
        values.insert("bap", abs(p));
    }
    if let Some(p) = input.fap.as_ref().or(input.bap.as_ref()) {
        values.insert("in", abs(p));
    }
    let argv = match template.expand(&values) {
        Ok(a) => a,
        Err(e) => {
            let exit = Exit::SpawnFailed { error: e.to_string() };
            return result(Verdict::Command { exit, stderr_tail: String::new() }, 0.0, Vec::new());
        }
    };
    let run = command::run(&argv, &dir, opts.timeout);
    if run.exit != Exit::Success {
        return result(Verdict::Command { exit: run.exit, stderr_tail: run.stderr_tail }, run.seconds, run.argv);
    }
    let bytes = match std::fs::read(&out) {
        Ok(b) => b,
        Err(_) => return result(Verdict::MissingOutput { path: out.display().to_string() }, run.seconds, run.argv),
    };
    let (verdict, metrics) = check_stream(&bytes, &inp);
    let mut r = result(verdict, run.seconds, run.argv);
    r.metrics = metrics;
    r
}

/// Decode strictly and compare with the inputs; the measurements when the stream decoded.
fn check_stream(bytes: &[u8], inp: &Inputs) -> (Verdict, Option<EncoderMetrics>) {
    let options = DecoderOptions { strict: true, resync: false, trace: true, ..DecoderOptions::default() };
    let out = decode(bytes, &options);
    if let Some(e) = &out.error {
        return (Verdict::Violation { bit: e.bit(), rule: e.to_string() }, None);
    }
    if out.end_bit.is_none() {
        let bit = bytes.len() as u64 * 8;
        return (Verdict::Violation { bit, rule: "the stream has no end code".into() }, None);
    }
    let steps = Steps::of(&out, options.bqp_table);
    let mut worst = Worst::default();
    let mut first: Option<(Difference, i64)> = None;
    if let Some(face) = &inp.face {
        let (input, decoded) = (&face.frames, &out.sequence.frames);
        compare_part(input, decoded, &steps.fap_quant, &out, steps.table, &mut worst, &mut first, fap_high_level);
    }
    if let Some(body) = &inp.body {
        let (input, decoded) = (&body.frames, &out.body.frames);
        compare_part(input, decoded, &steps.bap_quant, &out, steps.table, &mut worst, &mut first, |_, _, _, _| None);
    }
    let frames = inp.face.as_ref().map(|s| s.frames.len()).or(inp.body.as_ref().map(|s| s.frames.len())).unwrap_or(0);
    let rate = inp.face.as_ref().map(|s| s.frame_rate).or(inp.body.as_ref().map(|s| s.frame_rate)).unwrap_or(25.0);
    let seconds = if rate > 0.0 { frames as f64 / rate } else { 0.0 };
    let metrics = EncoderMetrics {
        bytes: bytes.len() as u64,
        frames,
        kbit_per_s: if seconds > 0.0 { bytes.len() as f64 * 8.0 / seconds / 1000.0 } else { 0.0 },
        max_error: worst.max,
        max_error_at: worst.at,
    };
    let verdict = match first {
        None => Verdict::Pass,
        Some((difference, bound)) if bound > 0 || difference.field == "value" => {
            Verdict::OutOfBound { difference, bound }
        }
        Some((difference, _)) => Verdict::Differs { difference },
    };
    (verdict, Some(metrics))
}

/// Quantiser in force per decoded frame of each part: (fap_quant per face frame, bap_quant per
/// body frame), from the I-frame headers of the trace.
struct Steps {
    fap_quant: Vec<i32>,
    bap_quant: Vec<i32>,
    table: BqpTable,
}

impl Steps {
    fn of(out: &DecodeOutput, table: BqpTable) -> Steps {
        let (mut fq, mut bq) = (1, 1);
        let (mut fap_quant, mut bap_quant) = (Vec::new(), Vec::new());
        for t in &out.trace {
            if let Some(h) = &t.face_intra {
                fq = i32::from(h.fap_quant);
            }
            if let Some(h) = &t.body_intra {
                bq = i32::from(h.bap_quant);
            }
            if t.header.object_mask & 1 != 0 {
                fap_quant.push(fq);
            }
            if t.header.object_mask & 2 != 0 {
                bap_quant.push(bq);
            }
        }
        Steps { fap_quant, bap_quant, table }
    }
}

#[derive(Default)]
struct Worst {
    max: i64,
    at: Option<(usize, String)>,
}

/// Record a difference; keep the first one beyond its bound.
#[allow(clippy::too_many_arguments)]
fn note(
    worst: &mut Worst,
    first: &mut Option<(Difference, i64)>,
    make: impl Fn() -> Difference,
    expected: i64,
    got: i64,
    bound: i64,
    magnitude: bool,
    label: impl Fn() -> String,
    frame: usize,
) {
    let err = (expected - got).abs();
    if magnitude && err > worst.max {
        worst.max = err;
        worst.at = Some((frame, label()));
    }
    if err > bound && first.is_none() {
        *first = Some((make(), bound));
    }
}

#[allow(clippy::too_many_arguments)]
fn diff(
    part: &'static str,
    frame: usize,
    number: u32,
    p: Option<u16>,
    field: &str,
    e: i64,
    g: i64,
    bit: Option<u64>,
) -> Difference {
    Difference {
        part,
        frame,
        frame_number: Some(number),
        parameter: p,
        field: field.into(),
        expected: e,
        got: g,
        bit_offset: bit,
    }
}

/// One parameter's fields: (name, expected, got, largest difference accepted, whether the
/// difference counts as a value error).
type Field = (&'static str, i64, i64, i64, bool);

/// A frame of either part, as the comparison reads it; the quantiser steps come from the
/// part's [`ParamSet`].
trait PartFrame {
    /// The part's parameter set.
    type Set: ParamSet;
    /// "FAP" or "BAP" in the differences.
    const PART: &'static str;
    /// The part's bit in a decoded frame's object mask.
    const OBJECT_BIT: u8;
    fn number(&self) -> u32;
    fn mask(&self) -> &[bool];
    fn value(&self, i: usize) -> i64;
}

/// `PartFrame` for a frame type with public `number`, `mask` and `values`.
macro_rules! part_frame {
    ($frame:ty, $set:ty, $part:literal, $bit:literal) => {
        impl PartFrame for $frame {
            type Set = $set;
            const PART: &'static str = $part;
            const OBJECT_BIT: u8 = $bit;
            fn number(&self) -> u32 {
                self.number
            }
            fn mask(&self) -> &[bool] {
                &self.mask
            }
            fn value(&self, i: usize) -> i64 {
                self.values.get(i).copied().unwrap_or(0).into()
            }
        }
    };
}

part_frame!(FapFrame, Faps, "FAP", 1);
part_frame!(BapFrame, Baps, "BAP", 2);

/// Half a quantiser step: the largest error a correct encoder makes.
fn half(step: i32) -> i64 {
    i64::from(step.max(0) / 2)
}

/// Compare the input frames of one part with the decoded ones: frames matched by number from
/// the first, masks equal, every value within half its step. `special(input, decoded, i, q)`
/// gives the fields of a parameter that is not a plain value (FAPs 1 and 2).
#[allow(clippy::too_many_arguments)]
fn compare_part<F: PartFrame>(
    input: &[F],
    decoded: &[F],
    quants: &[i32],
    out: &DecodeOutput,
    table: BqpTable,
    worst: &mut Worst,
    first: &mut Option<(Difference, i64)>,
    special: impl Fn(&F, &F, usize, i32) -> Option<Vec<Field>>,
) {
    let part = F::PART;
    let by_number: BTreeMap<u32, usize> = decoded.iter().enumerate().map(|(i, f)| (f.number(), i)).collect();
    let offsets: Vec<u64> =
        out.frames.iter().filter(|f| f.object_mask & F::OBJECT_BIT != 0).map(|f| f.bit_offset).collect();
    let base = input.first().map_or(0, |f| f.number());
    for (k, f) in input.iter().enumerate() {
        let Some((&di, dec)) =
            by_number.get(&f.number().saturating_sub(base)).and_then(|i| Some((i, decoded.get(*i)?)))
        else {
            if first.is_none() {
                *first = Some((diff(part, k, f.number(), None, "frame not coded", 1, 0, None), 0));
            }
            continue;
        };
        let q = quants.get(di).copied().unwrap_or(1);
        let bit = offsets.get(di).copied();
        for (i, (&me, &md)) in f.mask().iter().zip(dec.mask().iter()).enumerate() {
            let p = i as u16 + 1;
            if me != md {
                if first.is_none() {
                    *first = Some((diff(part, k, f.number(), Some(p), "mask", i64::from(me), i64::from(md), bit), 0));
                }
                continue;
            }
            if !me {
                continue;
            }
            let fields = special(f, dec, i, q)
                .unwrap_or_else(|| vec![("value", f.value(i), dec.value(i), half(F::Set::step(q, table, i)), true)]);
            for (field, e, g, bound, magnitude) in fields {
                let make = || diff(part, k, f.number(), Some(p), field, e, g, bit);
                note(worst, first, make, e, g, bound, magnitude, || format!("{part} {p}"), k);
            }
        }
    }
}

/// FAPs 1 (viseme) and 2 (expression): their fields, the blend and intensities within half a step.
fn fap_high_level(f: &FapFrame, dec: &FapFrame, i: usize, q: i32) -> Option<Vec<Field>> {
    match i {
        0 => Some(vec![
            ("viseme_select1", f.viseme.select1.into(), dec.viseme.select1.into(), 0, false),
            ("viseme_select2", f.viseme.select2.into(), dec.viseme.select2.into(), 0, false),
            ("viseme_blend", f.viseme.blend.into(), dec.viseme.blend.into(), half(q), false),
            ("viseme_def", f.viseme.def.into(), dec.viseme.def.into(), 0, false),
        ]),
        1 => {
            let (a, b) = (&f.expression, &dec.expression);
            Some(vec![
                ("expression_select1", a.select1.into(), b.select1.into(), 0, false),
                ("expression_intensity1", a.intensity1.into(), b.intensity1.into(), half(q), false),
                ("expression_select2", a.select2.into(), b.select2.into(), 0, false),
                ("expression_intensity2", a.intensity2.into(), b.intensity2.into(), half(q), false),
                ("expression_init_face", a.init_face.into(), b.init_face.into(), 0, false),
                ("expression_def", a.def.into(), b.def.into(), 0, false),
            ])
        }
        _ => None,
    }
}
