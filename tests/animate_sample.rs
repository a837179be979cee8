//! The engine's fast path against a straightforward reference evaluation on the sample avatar
//! (`samples/avatar.wrl`): per vertex, the seed's formula case by case
//! (`common/seed_formula.rs`, f64) summed over every table, the low-level priority
//! rule over FAPs 1 / 2, area-weighted normals of the deformed mesh from scratch, and the
//! Transform hierarchy composed node by node. One engine poses a run of random frames in
//! sequence (so the incremental paths: dirty vertices, one-ring normals, unchanged world
//! matrices, are exercised), each compared with the reference at 1e-4.

use std::path::Path;

#[path = "common/seed_formula.rs"]
mod seed_formula;

use fba::animate::{Engine, FapState};
use fba::face::{vertex_normals, Avatar, TransformDef};
use fba::fap::tables::{self, Directionality, FapUnit, ANGLE_UNIT_RAD};
use fba::fap::{ExpressionParams, FapFrame, VisemeParams, NUM_FAPS};
use glam::{DVec3, Mat4, Quat, Vec3};

fn sample() -> Avatar {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/avatar.wrl");
    Avatar::load(&path).expect("the sample avatar loads")
}

/// A small deterministic generator (xorshift64*), so failures reproduce.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// A random frame: each low-level FAP set with probability 0.8 to a value within its
/// usual range (angles +-0.3 rad, displacements +-900 units, unidirectional ones
/// non-negative); FAPs 1 and 2 sent in about a third of the frames each.
fn random_frame(rng: &mut Rng, number: u32) -> FapFrame {
    let mut f = FapFrame::new(number);
    for n in 3..=NUM_FAPS as u8 {
        if rng.unit() < 0.2 {
            continue;
        }
        let info = tables::fap(n).expect("FAP exists");
        let s = 2.0 * rng.unit() - 1.0;
        let v = match info.unit {
            FapUnit::Au => 30_000.0 * s,
            _ if info.directionality == Directionality::Unidirectional => 900.0 * s.abs(),
            _ => 900.0 * s,
        };
        f.set(n, v.round() as i32);
    }
    if rng.unit() < 0.35 {
        f.mask[0] = true;
        f.viseme = VisemeParams {
            select1: rng.below(15) as u8,
            select2: rng.below(15) as u8,
            blend: rng.below(64) as u8,
            def: false,
        };
    }
    if rng.unit() < 0.35 {
        f.mask[1] = true;
        f.expression = ExpressionParams {
            select1: rng.below(7) as u8,
            intensity1: rng.below(64) as u8,
            select2: rng.below(7) as u8,
            intensity2: rng.below(64) as u8,
            ..Default::default()
        };
    }
    f
}

fn unit_size(avatar: &Avatar, fap: u8) -> f64 {
    match tables::fap(fap).map(|i| i.unit) {
        None | Some(FapUnit::None) => 1.0,
        Some(u) => avatar.fapu.map_or(ANGLE_UNIT_RAD, |f| f.size(u)),
    }
}

/// Value driving a table: the low-level FAP, or the amplitude of its viseme / expression.
fn table_value(state: &FapState, fap: u8, select: u8) -> f64 {
    match fap {
        1 => state.visemes[usize::from(select)],
        2 => state.expressions[usize::from(select)],
        _ => state.value(fap),
    }
}

/// World-space (positions, normals) per instance, computed from scratch.
fn reference(avatar: &Avatar, state: &FapState) -> Vec<(Vec<Vec3>, Vec<Vec3>)> {
    let mut disp: Vec<Vec<DVec3>> = avatar.geometries.iter().map(|g| vec![DVec3::ZERO; g.positions.len()]).collect();
    // Vertices moved by a sent, non-zero low-level FAP ignore FAPs 1 / 2 (HighLevelMix default).
    let mut priority: Vec<Vec<bool>> = avatar.geometries.iter().map(|g| vec![false; g.positions.len()]).collect();
    for t in avatar.tables.iter().filter(|t| t.fap_id >= 3) {
        if state.is_sent(t.fap_id) && state.value(t.fap_id) != 0.0 {
            for m in &t.meshes {
                for &v in &m.coord_index {
                    priority[m.geometry][v as usize] = true;
                }
            }
        }
    }
    for t in &avatar.tables {
        let f = table_value(state, t.fap_id, t.high_level_select);
        if f == 0.0 {
            continue;
        }
        let u = unit_size(avatar, t.fap_id);
        for m in &t.meshes {
            let k = m.interval_borders.len() - 1;
            for (slot, &v) in m.coord_index.iter().enumerate() {
                if t.fap_id <= 2 && priority[m.geometry][v as usize] {
                    continue;
                }
                let d: Vec<DVec3> = m.displacements[slot * k..(slot + 1) * k].iter().map(|v| v.as_dvec3()).collect();
                let x = seed_formula::displacement(&m.interval_borders, &d, f, u, false, false).expect("valid table");
                disp[m.geometry][v as usize] += x;
            }
        }
    }
    // Driven Transform fields, composed with the authored ones (TransformMode::Compose).
    let mut rotation: Vec<Option<Quat>> = vec![None; avatar.transforms.len()];
    let mut translation = vec![Vec3::ZERO; avatar.transforms.len()];
    for t in &avatar.tables {
        assert!(t.fap_id >= 3 || t.transforms.is_empty(), "the reference does not rig FAPs 1 / 2 transforms");
        let Some(f) = state.get(t.fap_id) else { continue };
        if f == 0.0 {
            continue;
        }
        let amount = f * unit_size(avatar, t.fap_id);
        for x in &t.transforms {
            match x.def {
                TransformDef::Rotation { axis, angle_factor } => {
                    let q = Quat::from_axis_angle(axis.normalize(), (f64::from(angle_factor) * amount) as f32);
                    let r = &mut rotation[x.transform];
                    *r = Some(r.map_or(q, |r| r * q));
                }
                TransformDef::Translation(v) => translation[x.transform] += (v.as_dvec3() * amount).as_vec3(),
                TransformDef::Scale(_) => panic!("the sample avatar has no scaleDef"),
            }
        }
    }
    let locals: Vec<Mat4> = avatar
        .transforms
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let mut n = n.clone();
            if let Some(r) = rotation[i] {
                n.rotation = (r * n.rotation).normalize();
            }
            n.translation += translation[i];
            n.local_matrix()
        })
        .collect();
    let world = |mut t: Option<usize>| {
        let mut m = Mat4::IDENTITY;
        while let Some(i) = t {
            m = locals[i] * m;
            t = avatar.transforms[i].parent;
        }
        m
    };
    avatar
        .instances
        .iter()
        .map(|inst| {
            let g = &avatar.geometries[inst.geometry];
            let local: Vec<Vec3> =
                g.positions.iter().zip(&disp[inst.geometry]).map(|(&p, &d)| (p.as_dvec3() + d).as_vec3()).collect();
            let normals = vertex_normals(&local, &g.triangles);
            let m = world(inst.parent);
            let nm = glam::Mat3::from_mat4(m).inverse().transpose();
            (
                local.iter().map(|&p| m.transform_point3(p)).collect(),
                normals.iter().map(|&n| (nm * n).normalize()).collect(),
            )
        })
        .collect()
}

fn max_error(a: &[Vec3], b: &[Vec3]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (*x - *y).abs().max_element()).fold(0.0, f32::max)
}

#[test]
fn fast_path_matches_reference_on_random_frames() {
    let avatar = sample();
    assert!(avatar.geometries.iter().map(|g| g.positions.len()).sum::<usize>() > 6000);
    let mut engine = Engine::new(&avatar).expect("the sample avatar is valid");
    let mut rng = Rng(0x5EED_F00D_1234_5678);
    // Random frames, a repeated frame (nothing changes), a neutral frame (everything
    // returns), and a frame with only a few FAPs (the one-ring path).
    let mut frames: Vec<FapFrame> = (0..5).map(|k| random_frame(&mut rng, k)).collect();
    frames.push(frames[4].clone());
    frames.push(FapFrame::new(6));
    let mut few = FapFrame::new(7);
    few.set(31, 400);
    few.set(19, -200);
    frames.push(few);
    frames.push(random_frame(&mut rng, 8));
    for (k, frame) in frames.iter().enumerate() {
        let state = FapState::from(frame);
        let want = reference(&avatar, &state);
        let got = engine.update(&state);
        assert_eq!(got.meshes.len(), want.len());
        for (i, (mesh, (pos, nrm))) in got.meshes.iter().zip(&want).enumerate() {
            let ep = max_error(&mesh.positions, pos);
            let en = max_error(&mesh.normals, nrm);
            assert!(ep <= 1e-4, "frame {k}, instance {i}: positions differ by {ep}");
            assert!(en <= 1e-4, "frame {k}, instance {i}: normals differ by {en}");
        }
    }
}

#[test]
fn sample_frames_move_what_they_should() {
    // Guards the comparison above against a vacuous pass: the random frames really move
    // the face (and the head rotation moves every vertex).
    let avatar = sample();
    let mut engine = Engine::new(&avatar).expect("valid");
    let neutral = engine.update(&FapState::default()).clone();
    let mut rng = Rng(7);
    let moved = engine.update(&FapState::from(&random_frame(&mut rng, 0))).clone();
    for (a, b) in neutral.meshes.iter().zip(&moved.meshes) {
        assert!(max_error(&a.positions, &b.positions) > 1e-3, "instance {} did not move", a.instance);
    }
}
