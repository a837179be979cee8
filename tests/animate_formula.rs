//! The seed's eq. 8-10 in their general form (0 on a border or inside an interval), end to
//! end: the compiled tables against the separate transcription of the formula
//! (`common/seed_formula.rs`) on random tables with 0 anywhere, and on the must-pass fixture
//! `tests/fixtures/vrml/zero_inside_segments.wrl` the engine, the glTF morph export and the
//! VRML interpolator export at random FAP values, positive and negative.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

#[path = "common/seed_formula.rs"]
mod seed_formula;

use std::path::{Path, PathBuf};

use fba::animate::deform::{validate, CompiledMesh, OutOfRange, SignConvention};
use fba::animate::{Engine, FapState};
use fba::export::gltf::{glb_bytes, GltfOptions};
use fba::export::vrml_anim::{animation_scene, VrmlAnimOptions};
use fba::face::{Avatar, FaceDefMesh, Pose, TimedPose};
use fba::fap::tables::{self, FapUnit, ANGLE_UNIT_RAD};
use fba::vrml::FieldValue;
use glam::{DVec3, Vec3};
use proptest::prelude::*;
use serde_json::Value;

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/vrml/zero_inside_segments.wrl")
}

/// Strictly increasing borders whose span holds 0, which may be a border or not: `below`
/// borders under 0, `above` over it, 0 itself a border when `zero_border`.
fn borders() -> impl Strategy<Value = Vec<i32>> {
    (0usize..4, 0usize..4, any::<bool>(), proptest::collection::vec(1i32..400, 8)).prop_filter_map(
        "a table needs two borders",
        |(below, above, zero_border, steps)| {
            let mut b = Vec::new();
            let mut x = 0;
            for s in steps.iter().take(below) {
                x -= s;
                b.insert(0, x);
            }
            if zero_border {
                b.push(0);
            }
            let mut x = 0;
            for s in steps.iter().skip(4).take(above) {
                x += s;
                b.push(x);
            }
            // Without 0 as a border, one side needs a border for 0 to be inside a span.
            (b.len() >= 2 && b.first() <= Some(&0) && b.last() >= Some(&0)).then_some(b)
        },
    )
}

fn table() -> impl Strategy<Value = (Vec<i32>, Vec<Vec3>)> {
    borders().prop_flat_map(|b| {
        let k = b.len() - 1;
        (Just(b), proptest::collection::vec((-2.0f32..2.0, -2.0f32..2.0, -2.0f32..2.0), k))
            .prop_map(|(b, d)| (b, d.into_iter().map(|(x, y, z)| Vec3::new(x, y, z)).collect()))
    })
}

fn compiled(b: &[i32], d: &[Vec3], u: f64, sign: SignConvention, range: OutOfRange) -> CompiledMesh {
    let mesh =
        FaceDefMesh { geometry: 0, interval_borders: b.to_vec(), coord_index: vec![0], displacements: d.to_vec() };
    assert_eq!(validate(&mesh, 1), Ok(()), "{b:?}");
    CompiledMesh::new(&mesh, u, sign, range)
}

fn eval(c: &CompiledMesh, f: f64) -> DVec3 {
    c.displacement(c.segment(f), 0).as_dvec3()
}

fn oracle(b: &[i32], d: &[Vec3], f: f64, u: f64, sign: SignConvention, range: OutOfRange) -> DVec3 {
    let d: Vec<DVec3> = d.iter().map(|v| v.as_dvec3()).collect();
    seed_formula::displacement(b, &d, f, u, sign == SignConvention::Magnitude, range == OutOfRange::Clamp)
        .expect("a table the formula defines")
}

/// The engine evaluates in f32 from per-border sums: its error is a few f32 epsilons of the
/// largest term it adds, |D| u (|F| + |I|) over the intervals, not of the (possibly much
/// smaller, after cancellation) result.
fn f32_tolerance(b: &[i32], d: &[Vec3], f: f64, u: f64) -> f64 {
    let dmax = d.iter().map(|v| f64::from(v.abs().max_element())).fold(0.0, f64::max);
    let bmax = b.iter().map(|&x| f64::from(x.abs())).fold(0.0, f64::max);
    8.0 * f64::from(f32::EPSILON) * (1e-3 + u * dmax * (f.abs() + bmax) * b.len() as f64)
}

fn near(a: DVec3, b: DVec3, tol: f64) -> bool {
    (a - b).abs().max_element() <= tol
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn compiled_table_equals_the_seed_formula((b, d) in table(), f in -2500.0f64..2500.0, magnitude: bool, clamp: bool) {
        let sign = if magnitude { SignConvention::Magnitude } else { SignConvention::Integral };
        let range = if clamp { OutOfRange::Clamp } else { OutOfRange::Extend };
        let c = compiled(&b, &d, 0.01, sign, range);
        let want = oracle(&b, &d, f, 0.01, sign, range);
        let got = eval(&c, f);
        prop_assert!(near(got, want, f32_tolerance(&b, &d, f, 0.01)), "F = {f}: {got} vs {want}");
        prop_assert_eq!(eval(&c, 0.0), DVec3::ZERO);
    }

    #[test]
    fn continuous_at_every_border_and_linear_inside_each_interval((b, d) in table(), t in 0.0f64..1.0) {
        let c = compiled(&b, &d, 1.0, SignConvention::Integral, OutOfRange::Extend);
        for &x in &b {
            let x = f64::from(x);
            let (lo, hi) = (eval(&c, x - 1e-3), eval(&c, x + 1e-3));
            // The slopes are below 2 per unit, so 2e-3 apart the values differ by < 1.2e-2.
            prop_assert!((lo - hi).abs().max_element() < 1.2e-2, "jump at border {x}: {lo} vs {hi}");
        }
        for w in b.windows(2) {
            let (lo, hi) = (f64::from(w[0]), f64::from(w[1]));
            // Inside an interval holding 0 the straight line is still the integral's, since
            // the segment is split at 0 with the same slope on both parts.
            let mid = lo + t * (hi - lo);
            let line = eval(&c, lo) + (eval(&c, hi) - eval(&c, lo)) * t;
            let got = eval(&c, mid);
            prop_assert!(near(got, line, f32_tolerance(&b, &d, mid, 1.0)), "[{lo}, {hi}] at {mid}: {got} vs {line}");
        }
    }
}

fn unit_size(avatar: &Avatar, fap: u8) -> f64 {
    match tables::fap(fap).map(|i| i.unit) {
        None | Some(FapUnit::None) => 1.0,
        Some(u) => avatar.fapu.map_or(ANGLE_UNIT_RAD, |f| f.size(u)),
    }
}

/// Neutral positions plus every table's oracle displacement (superposition).
fn oracle_positions(avatar: &Avatar, state: &FapState) -> Vec<Vec3> {
    let geo = &avatar.geometries[0];
    let mut p: Vec<DVec3> = geo.positions.iter().map(|v| v.as_dvec3()).collect();
    for t in &avatar.tables {
        let f = state.value(t.fap_id);
        for m in &t.meshes {
            let k = m.interval_borders.len() - 1;
            for (slot, &v) in m.coord_index.iter().enumerate() {
                let d = &m.displacements[slot * k..(slot + 1) * k];
                p[v as usize] += oracle(
                    &m.interval_borders,
                    d,
                    f,
                    unit_size(avatar, t.fap_id),
                    SignConvention::Integral,
                    OutOfRange::Extend,
                );
            }
        }
    }
    p.into_iter().map(|v| v.as_vec3()).collect()
}

fn fixture_faps() -> Vec<u8> {
    vec![3, 5, 6, 7, 19, 31, 32]
}

#[test]
fn fixture_puts_zero_inside_segments_and_loads() {
    let avatar = Avatar::load(&fixture()).expect("the must-pass fixture loads");
    let faps: Vec<u8> = avatar.tables.iter().map(|t| t.fap_id).collect();
    assert_eq!(faps, fixture_faps());
    let inside = avatar
        .tables
        .iter()
        .filter(|t| t.meshes.iter().any(|m| m.interval_borders.windows(2).any(|w| w[0] < 0 && w[1] > 0)))
        .count();
    assert_eq!(inside, 6, "all tables but the control put 0 strictly inside an interval");
}

/// Random FAP values (positive and negative, some beyond the outer borders) per frame.
fn random_states(seed: u64, n: usize) -> Vec<FapState> {
    let mut x = seed;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x % 2801) as f64 - 1400.0
    };
    (0..n)
        .map(|_| {
            let mut s = FapState::default();
            for fap in fixture_faps() {
                s.set(fap, next().round());
            }
            s
        })
        .collect()
}

fn max_error(a: &[Vec3], b: &[Vec3]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (*x - *y).abs().max_element()).fold(0.0, f32::max)
}

#[test]
fn engine_matches_the_seed_formula_on_the_fixture() {
    let avatar = Avatar::load(&fixture()).unwrap();
    let mut engine = Engine::new(&avatar).unwrap();
    let mut moved = 0.0f32;
    for (i, state) in random_states(0x2545_F491_4F6C_DD1D, 64).iter().enumerate() {
        let pose = engine.update(state).clone();
        let want = oracle_positions(&avatar, state);
        let e = max_error(&pose.meshes[0].positions, &want);
        assert!(e <= 1e-6, "frame {i}: engine and eq. 8-10 differ by {e}");
        moved = moved.max(max_error(&pose.meshes[0].positions, &avatar.geometries[0].positions));
    }
    // Guard against a vacuous pass: the values move the skin by a visible amount.
    assert!(moved > 0.01, "largest motion {moved}");
}

/// Engine poses of random frames at 25 fps.
fn timed(avatar: &Avatar, states: &[FapState]) -> (Pose, Vec<TimedPose>) {
    let mut engine = Engine::new(avatar).unwrap();
    let neutral = engine.update(&FapState::default()).clone();
    let frames = states
        .iter()
        .enumerate()
        .map(|(i, s)| TimedPose { time: i as f32 / 25.0, pose: engine.update(s).clone() })
        .collect();
    (neutral, frames)
}

/// Reads accessor `i` of a GLB as vec3s or scalars (dense, or sparse over zeros).
fn accessor(json: &Value, bin: &[u8], i: usize) -> Vec<f32> {
    let a = &json["accessors"][i];
    let width = if a["type"] == "VEC3" { 3 } else { 1 };
    let count = a["count"].as_u64().unwrap() as usize;
    let floats = |view: usize, offset: usize, n: usize| -> Vec<f32> {
        let v = &json["bufferViews"][view];
        let start = v["byteOffset"].as_u64().unwrap_or(0) as usize + offset;
        (0..n).map(|k| f32::from_le_bytes(bin[start + 4 * k..start + 4 * k + 4].try_into().unwrap())).collect()
    };
    let mut out = match a.get("bufferView") {
        Some(v) => floats(v.as_u64().unwrap() as usize, a["byteOffset"].as_u64().unwrap_or(0) as usize, count * width),
        None => vec![0.0; count * width],
    };
    if let Some(s) = a.get("sparse") {
        let n = s["count"].as_u64().unwrap() as usize;
        let iv = &json["bufferViews"][s["indices"]["bufferView"].as_u64().unwrap() as usize];
        let istart =
            iv["byteOffset"].as_u64().unwrap_or(0) as usize + s["indices"]["byteOffset"].as_u64().unwrap_or(0) as usize;
        assert_eq!(s["indices"]["componentType"], 5125, "u32 sparse indices");
        let values = floats(
            s["values"]["bufferView"].as_u64().unwrap() as usize,
            s["values"]["byteOffset"].as_u64().unwrap_or(0) as usize,
            n * width,
        );
        for k in 0..n {
            let idx = u32::from_le_bytes(bin[istart + 4 * k..istart + 4 * k + 4].try_into().unwrap()) as usize;
            out[idx * width..(idx + 1) * width].copy_from_slice(&values[k * width..(k + 1) * width]);
        }
    }
    out
}

fn parse_glb(bytes: &[u8]) -> (Value, Vec<u8>) {
    let word = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap()) as usize;
    let json_len = word(12);
    let json: Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    let bin_at = 20 + json_len;
    (json, bytes[bin_at + 8..bin_at + 8 + word(bin_at)].to_vec())
}

/// Positions of the skin at every key of the glTF: base + sum of weight x target.
fn glb_positions(bytes: &[u8]) -> Vec<Vec<Vec3>> {
    let (json, bin) = parse_glb(bytes);
    let prim = &json["meshes"][0]["primitives"][0];
    let base = accessor(&json, &bin, prim["attributes"]["POSITION"].as_u64().unwrap() as usize);
    let targets: Vec<Vec<f32>> = prim["targets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| accessor(&json, &bin, t["POSITION"].as_u64().unwrap() as usize))
        .collect();
    let sampler = &json["animations"][0]["samplers"][0];
    let keys = accessor(&json, &bin, sampler["input"].as_u64().unwrap() as usize).len();
    let weights = accessor(&json, &bin, sampler["output"].as_u64().unwrap() as usize);
    (0..keys)
        .map(|k| {
            (0..base.len() / 3)
                .map(|v| {
                    let mut p = Vec3::from_slice(&base[3 * v..3 * v + 3]);
                    for (t, target) in targets.iter().enumerate() {
                        p += weights[k * targets.len() + t] * Vec3::from_slice(&target[3 * v..3 * v + 3]);
                    }
                    p
                })
                .collect()
        })
        .collect()
}

#[test]
fn engine_gltf_morphs_and_vrml_interpolators_agree_at_random_values() {
    let avatar = Avatar::load(&fixture()).unwrap();
    let states = random_states(0x9E37_79B9_7F4A_7C15, 12);
    let (neutral, frames) = timed(&avatar, &states);
    // Exact keyframes: every frame is a key (tolerance 0, enough keys).
    let glb = glb_bytes(
        &avatar,
        &neutral,
        &frames,
        &[],
        &GltfOptions { max_targets: 64, tolerance: Some(0.0), ..GltfOptions::default() },
    )
    .unwrap();
    let from_glb = glb_positions(&glb);
    assert_eq!(from_glb.len(), frames.len());
    let opts = VrmlAnimOptions { max_keys: 64, tolerance: Some(0.0), ..VrmlAnimOptions::default() };
    let scene = animation_scene(&avatar, &neutral, &frames, &opts).unwrap();
    // Written and parsed back, as a viewer would read it.
    let text = fba::vrml::write(&scene);
    let scene = fba::vrml::parse(text.as_bytes(), "anim.wrl").unwrap();
    let interp =
        scene.find_def("SKIN_Interp").or_else(|| scene.find_def("Skin_Interp")).expect("an interpolator for the skin");
    let Some(FieldValue::MFVec3f(values)) = interp.get("keyValue") else { panic!("no keyValue") };
    let n = avatar.geometries[0].positions.len();
    assert_eq!(values.len(), frames.len() * n);
    for (i, (frame, state)) in frames.iter().zip(&states).enumerate() {
        let engine = &frame.pose.meshes[0].positions;
        let want = oracle_positions(&avatar, state);
        assert!(max_error(engine, &want) <= 1e-6, "frame {i}: engine vs eq. 8-10");
        let e = max_error(&from_glb[i], engine);
        assert!(e <= 1e-6, "frame {i}: glTF morph vs engine {e}");
        let vrml: Vec<Vec3> = values[i * n..(i + 1) * n].iter().map(|p| Vec3::from_array(*p)).collect();
        let e = max_error(&vrml, engine);
        // The VRML writer prints floats with enough digits to round trip an f32.
        assert!(e <= 1e-6, "frame {i}: VRML interpolator vs engine {e}");
    }
}
