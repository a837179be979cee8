//! Face + body throughput on the sample human (`samples/human.wrl`: 15 meshes, 15,446
//! vertices, H-Anim skeleton with skin weights): one [`BodyEngine::update`] = FaceDefTables of
//! the frame's FAPs, the skeleton posed from 186 BAPs, linear blend skinning of every vertex
//! whose joints moved (with normals). Frames: every low-level FAP set and changing
//! (`fixture::busy_frame`), and every rotational BAP of the arms, legs, spine and root at a
//! different angle each frame (the whole body moves). Thread CPU time, so the figure does not
//! depend on the machine's other load.

use std::path::Path;

use criterion::{black_box, Criterion, Throughput};
use fba::animate::fixture;
use fba::animate::{BodyEngine, FapState, Options};
use fba::body::{body_from_scene, Conventions};

mod common;
use common::thread_cpu_time;

fn main() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/human.wrl");
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let scene = fba::vrml::parse(&bytes, "human.wrl").unwrap_or_else(|e| panic!("{e}"));
    let avatar = fba::face::load::avatar_from_scene(&scene).unwrap_or_else(|e| panic!("{e}"));
    let body = body_from_scene(&scene).ok().flatten().unwrap_or_else(|| panic!("no Humanoid"));
    let vertices: usize = avatar.instances.iter().map(|i| avatar.geometries[i.geometry].positions.len()).sum();
    eprintln!("human: {vertices} world vertices, {} joints", body.joints.len());
    let faps: Vec<FapState> = (0..64).map(|k| FapState::from(&fixture::busy_frame(k))).collect();
    let baps: Vec<Vec<i32>> =
        (0..64)
            .map(|k| {
                (1..=296)
                    .map(|n: i32| {
                        if n <= 186 && n != 181 && n != 182 && n != 183 {
                            ((n * 37 + k * 101) % 4000) - 2000
                        } else {
                            0
                        }
                    })
                    .collect()
            })
            .collect();
    let mut engine = BodyEngine::new(&avatar, body, Conventions::default(), Options::default()).expect("valid");
    let mut c = Criterion::default().configure_from_args();
    let mut group = c.benchmark_group("body_human");
    group.throughput(Throughput::Elements(1));
    group.bench_function("update_faps_and_baps_cpu", |b| {
        b.iter_custom(|iters| {
            let start = thread_cpu_time();
            for i in 0..iters {
                let k = i as usize % faps.len();
                black_box(engine.update(&faps[k], &baps[k]).meshes.len());
            }
            thread_cpu_time() - start
        })
    });
    group.bench_function("update_baps_only_cpu", |b| {
        let rest = FapState::default();
        b.iter_custom(|iters| {
            let start = thread_cpu_time();
            for i in 0..iters {
                black_box(engine.update(&rest, &baps[i as usize % baps.len()]).meshes.len());
            }
            thread_cpu_time() - start
        })
    });
    group.finish();
    c.final_summary();
}
