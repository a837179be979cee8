//! Animation engine throughput: full 66-low-level-FAP frames.
//!
//! Two avatars:
//! * `sample`: `samples/avatar.wrl` (11 geometries, 6,102 vertices, 82 FaceDefTables; the
//!   head Transform rotates every vertex in world space when FAPs 48-50 are set), the
//!   figure the goal is stated for;
//! * `synthetic`: the rigged head of `fba::animate::fixture` (`FixtureSize::BENCH`, 6,004
//!   world vertices, every low-level FAP rigged on a 70 x 70 grid).
//!
//! * `human`: `samples/human.wrl` (the MakeHuman body with its face tables), face tables only:
//!   FAPs 48-50 (head rotation) are left at 0, since a body's head turns on the skeleton.
//!
//! Frames: `fixture::busy_frame(k)`, all 66 low-level FAPs set and changing every frame (63 for
//! the human: 48-50 at 0).
//!
//! Load-independent figure: `FBA_ANIMATE_DRIVER=<frames>` makes the bench binary pose that
//! many frames of the sample avatar (the human with `FBA_ANIMATE_HUMAN=1`; after one warm-up frame) and exit without criterion, for
//! `valgrind --tool=callgrind` (see BENCHMARKS.md, `## animate (engine)`).

use std::path::Path;

use criterion::{black_box, Criterion, Throughput};
use fba::animate::fixture::{self, FixtureSize};
use fba::animate::{Engine, FapState};
use fba::face::Avatar;

mod common;
use common::thread_cpu_time;

fn sample_avatar() -> Avatar {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/avatar.wrl");
    Avatar::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn describe(name: &str, avatar: &Avatar) {
    let vertices: usize = avatar.instances.iter().map(|i| avatar.geometries[i.geometry].positions.len()).sum();
    let entries: usize = avatar.tables.iter().flat_map(|t| t.meshes.iter()).map(|m| m.coord_index.len()).sum();
    eprintln!(
        "{name}: {vertices} world vertices, {} tables, {entries} FaceDefMesh vertex entries",
        avatar.tables.len()
    );
}

fn human_avatar() -> Avatar {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/human.wrl");
    Avatar::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `busy_frame(k)` with FAPs 48-50 (head pitch, yaw, roll) at 0.
fn face_frame(k: u32) -> fba::fap::FapFrame {
    let mut f = fixture::busy_frame(k);
    for n in 48..=50 {
        f.set(n, 0);
    }
    f
}

fn bench_avatar(c: &mut Criterion, name: &str, avatar: &Avatar, frame: fn(u32) -> fba::fap::FapFrame) {
    describe(name, avatar);
    let frames: Vec<_> = (0..64).map(frame).collect();
    let states: Vec<FapState> = frames.iter().map(FapState::from).collect();
    let mut group = c.benchmark_group(format!("animate_{name}"));
    group.throughput(Throughput::Elements(1));
    let mut engine = Engine::new(avatar).expect("avatar is valid");
    group.bench_function("update_66_faps_cpu", |b| {
        b.iter_custom(|iters| {
            let start = thread_cpu_time();
            for i in 0..iters {
                let s = &states[i as usize % states.len()];
                black_box(engine.update(s).meshes.len());
            }
            thread_cpu_time() - start
        })
    });
    let mut k = 0;
    group.bench_function("update_66_faps", |b| {
        b.iter(|| {
            k = (k + 1) % states.len();
            black_box(engine.update(&states[k]).meshes.len())
        })
    });
    group.bench_function("pose_owned_66_faps_cpu", |b| {
        b.iter_custom(|iters| {
            let start = thread_cpu_time();
            for i in 0..iters {
                black_box(engine.pose(&frames[i as usize % frames.len()]));
            }
            thread_cpu_time() - start
        })
    });
    group.bench_function("engine_new_cpu", |b| {
        b.iter_custom(|iters| {
            let start = thread_cpu_time();
            for _ in 0..iters {
                black_box(Engine::new(avatar).map(|e| e.options().sign).ok());
            }
            thread_cpu_time() - start
        })
    });
    group.finish();
}

/// `FBA_ANIMATE_DRIVER=<frames>`: pose that many frames of the sample avatar (of the human's
/// face with `FBA_ANIMATE_HUMAN=1`), no criterion.
fn driver(frames: u32) {
    let human = std::env::var_os("FBA_ANIMATE_HUMAN").is_some();
    let (avatar, frame): (Avatar, fn(u32) -> fba::fap::FapFrame) =
        if human { (human_avatar(), face_frame) } else { (sample_avatar(), fixture::busy_frame) };
    describe(if human { "human" } else { "sample" }, &avatar);
    let states: Vec<FapState> = (0..64).map(|k| FapState::from(&frame(k))).collect();
    let mut engine = Engine::new(&avatar).expect("avatar is valid");
    black_box(engine.update(&states[63]).meshes.len());
    let mut sum = 0.0f32;
    for i in 0..frames {
        let pose = engine.update(&states[i as usize % states.len()]);
        sum += pose.meshes.first().and_then(|m| m.positions.first()).map_or(0.0, |p| p.x);
    }
    eprintln!("posed {frames} frames (checksum {sum})");
}

fn main() {
    if let Some(n) = std::env::var("FBA_ANIMATE_DRIVER").ok().and_then(|v| v.parse().ok()) {
        driver(n);
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    bench_avatar(&mut c, "sample", &sample_avatar(), fixture::busy_frame);
    bench_avatar(&mut c, "synthetic", &fixture::synthetic_head(FixtureSize::BENCH), fixture::busy_frame);
    bench_avatar(&mut c, "human", &human_avatar(), face_frame);
    c.final_summary();
}
