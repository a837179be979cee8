//! One 640x480 frame of the sample avatar (`samples/avatar.wrl`: 6,102 vertices in 11 meshes)
//! on one core (the renderer is single-threaded), neutral pose, front view.
//!
//! The `*_cpu` variants time the bench thread's CPU (`CLOCK_THREAD_CPUTIME_ID`): the project
//! machine is shared, so wall time mostly measures the wait for a core. Image encoding is not
//! part of the frame (the picture buffer is reused, as `fba play` does).
//!
//! The human (`samples/human.wrl`, the MakeHuman body with its face tables) is rendered with
//! the camera `fba render` uses by default (`Renderer::new`: framed on the face), neutral
//! (`human_ss*`) and as in playback, a new face pose every frame (`human_playback_ss2`).
//!
//! The synthetic face (`render::synthetic`, 90 segments, 5,864 vertices) is kept as a second
//! subject: it fills more of the picture than the sample avatar.

use std::path::Path;
use std::time::Instant;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fba::animate::{fixture, Engine};
use fba::face::{Avatar, Pose};
use fba::render::{neutral_pose, synthetic, RenderOptions, Renderer};

mod common;
use common::thread_cpu_time;

fn bench_subject(c: &mut Criterion, name: &str, avatar: &Avatar, pose: &Pose) {
    let mut group = c.benchmark_group("render_640x480");
    for ss in [1u32, 2] {
        let opts = RenderOptions { supersample: ss, ..RenderOptions::default() };
        let mut r = Renderer::new(avatar, opts).expect("renderer");
        let mut img = image::RgbImage::new(640, 480);
        group.bench_function(format!("{name}_ss{ss}_cpu"), |b| {
            b.iter_custom(|iters| {
                let start = thread_cpu_time();
                for _ in 0..iters {
                    r.render_into(black_box(pose), &mut img);
                }
                thread_cpu_time().saturating_sub(start)
            })
        });
        group.bench_function(format!("{name}_ss{ss}_wall"), |b| {
            b.iter_custom(|iters| {
                let start = Instant::now();
                for _ in 0..iters {
                    r.render_into(black_box(pose), &mut img);
                }
                start.elapsed()
            })
        });
    }
    group.finish();
}

/// The human as `fba play` draws it: a different pose every frame (every low-level face FAP
/// changing, `fixture::busy_frame` with the head still), so nothing cached on the pose's
/// positions (the crease normals) carries over. Poses are computed before timing.
fn bench_playback(c: &mut Criterion, avatar: &Avatar) {
    let mut engine = Engine::new(avatar).expect("human is valid");
    let poses: Vec<Pose> = (0..8)
        .map(|k| {
            let mut f = fixture::busy_frame(k);
            for n in 48..=50 {
                f.set(n, 0);
            }
            engine.pose(&f)
        })
        .collect();
    let mut group = c.benchmark_group("render_640x480");
    let mut r = Renderer::new(avatar, RenderOptions::default()).expect("renderer");
    let mut img = image::RgbImage::new(640, 480);
    group.bench_function("human_playback_ss2_cpu", |b| {
        b.iter_custom(|iters| {
            let start = thread_cpu_time();
            for i in 0..iters {
                r.render_into(black_box(&poses[i as usize % poses.len()]), &mut img);
            }
            thread_cpu_time().saturating_sub(start)
        })
    });
    group.finish();
}

fn bench_render(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/avatar.wrl");
    let avatar = Avatar::load(&path).expect("samples/avatar.wrl loads");
    let vertices: usize = avatar.instances.iter().map(|i| avatar.geometries[i.geometry].positions.len()).sum();
    eprintln!("sample avatar: {vertices} vertices, {} meshes", avatar.instances.len());
    let pose = neutral_pose(&avatar);
    bench_subject(c, "sample_avatar", &avatar, &pose);

    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/human.wrl");
    let avatar = Avatar::load(&path).expect("samples/human.wrl loads");
    let vertices: usize = avatar.instances.iter().map(|i| avatar.geometries[i.geometry].positions.len()).sum();
    eprintln!("human: {vertices} vertices, {} meshes", avatar.instances.len());
    let pose = neutral_pose(&avatar);
    bench_subject(c, "human", &avatar, &pose);
    bench_playback(c, &avatar);

    let avatar = synthetic::avatar(&synthetic::Options { segments: 90, ..Default::default() });
    let pose = neutral_pose(&avatar);
    bench_subject(c, "synthetic", &avatar, &pose);
}

criterion_group!(benches, bench_render);
criterion_main!(benches);
