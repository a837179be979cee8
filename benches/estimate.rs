//! One 640x480 photo end to end (detect, 2 mesh passes (the default), 2 irises, FAPs against the canonical
//! neutral), and each stage alone. `cargo bench --bench estimate`.
//!
//! Every figure is the CPU time of the calling thread (`CLOCK_THREAD_CPUTIME_ID`): the project
//! machine is shared by several builds, so wall time mostly measures the wait for a core. The
//! estimator runs on one thread (tract runs each network single-threaded; rayon only spreads
//! photos of a batch).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fba::estimate::iris::IrisModel;
use fba::estimate::lids::{LidEdge, LidOptions};
use fba::estimate::mesh::FaceMesh;
use fba::estimate::model::ModelPaths;
use fba::estimate::refine::RefineOptions;
use fba::estimate::sequence::{frame_faps, photo_points, Refiner, SequenceOptions};
use fba::estimate::{Estimator, EstimatorOptions, Method};

mod common;
use common::thread_cpu_time;

/// Criterion's `iter_custom` on thread CPU time.
fn cpu<O>(c: &mut Criterion, name: &str, mut f: impl FnMut() -> O) {
    c.bench_function(name, |b| {
        b.iter_custom(|iters| {
            let start = thread_cpu_time();
            for _ in 0..iters {
                black_box(f());
            }
            thread_cpu_time() - start
        })
    });
}

fn photo_640x480() -> image::RgbImage {
    let src = image::open(concat!(env!("CARGO_MANIFEST_DIR"), "/samples/photos/astronaut.png"))
        .expect("sample photo")
        .to_rgb8();
    let face = image::imageops::resize(&src, 480, 480, image::imageops::FilterType::Triangle);
    let mut img = image::RgbImage::from_pixel(640, 480, image::Rgb([90, 90, 90]));
    image::imageops::overlay(&mut img, &face, 80, 0);
    img
}

fn bench(c: &mut Criterion) {
    let img = photo_640x480();
    let opts = SequenceOptions::default();
    for method in [Method::Mesh, Method::Seed, Method::Hybrid] {
        let est = Estimator::new(EstimatorOptions { method, ..EstimatorOptions::default() }).expect("models");
        cpu(c, &format!("estimate_640x480_{}_cpu", method.name()), || {
            let loc = est.locate(&img, None).expect("face");
            let lp = photo_points(&est, "bench", &img, &loc);
            let n = lp.canonical_neutral.expect("canonical fit");
            frame_faps(0, &n, &lp.points, &opts).expect("faps")
        });
    }
    let est2 = Estimator::new(EstimatorOptions { mesh_passes: 1, ..EstimatorOptions::default() }).expect("models");
    cpu(c, "estimate_640x480_mesh_1pass_cpu", || {
        let loc = est2.locate(&img, None).expect("face");
        let lp = photo_points(&est2, "bench", &img, &loc);
        let n = lp.canonical_neutral.expect("canonical fit");
        frame_faps(0, &n, &lp.points, &opts).expect("faps")
    });
    let est = Estimator::new(EstimatorOptions { iris: false, mesh_passes: 1, ..EstimatorOptions::default() })
        .expect("models");
    cpu(c, "estimate_640x480_mesh_1pass_no_iris_cpu", || est.locate(&img, None).expect("face"));
    // Stages.
    cpu(c, "stage_detect_640x480_cpu", || est.detect(&img, None).expect("face"));
    let (det, _, _) = est.detect(&img, None).expect("face");
    let mut mesh = FaceMesh::new(&ModelPaths::default()).expect("mesh model");
    mesh.passes = 1;
    cpu(c, "stage_mesh_1pass_cpu", || mesh.run(&img, &det).expect("mesh"));
    let landmarks = mesh.run(&img, &det).expect("mesh");
    let iris = IrisModel::new(&ModelPaths::default()).expect("iris model");
    cpu(c, "stage_iris_both_eyes_cpu", || iris.run(&img, &landmarks).expect("iris"));
    // Patch tracking against a neutral photo (`fba estimate --neutral`): the current photo is
    // the neutral one moved by (3, -2) px; the pyramid of the current photo is built per call.
    let est = Estimator::new(EstimatorOptions::default()).expect("models");
    let neutral = photo_points(&est, "neutral", &img, &est.locate(&img, None).expect("face"));
    let moved =
        image::RgbImage::from_fn(640, 480, |x, y| *img.get_pixel(x.saturating_sub(3).min(639), (y + 2).min(479)));
    let current = photo_points(&est, "moved", &moved, &est.locate(&moved, None).expect("face"));
    let refiner = Refiner::new(&img, &neutral.points, opts.registration, RefineOptions::default());
    cpu(c, "stage_refine_640x480_cpu", || {
        let mut p = current.clone();
        refiner.refine(&mut p, &moved);
        p
    });
    // A/B: the lip corners tracked by Lucas-Kanade like the brows (before 22 Dec 2026: no
    // correlation search, no lip-line extent).
    let lk_only = RefineOptions { corner_search_over_mouth: 0.0, mouth_extent: None, ..RefineOptions::default() };
    let refiner_lk = Refiner::new(&img, &neutral.points, opts.registration, lk_only);
    cpu(c, "stage_refine_640x480_lk_corners_cpu", || {
        let mut p = current.clone();
        refiner_lk.refine(&mut p, &moved);
        p
    });
    // A/B: the lids as in session 12 (the lower lids over their whole window only, the upper
    // lids as located; `estimate::lids`).
    let lids12 = LidOptions { lower: LidEdge { skin_side: None, ..LidEdge::LOWER }, upper: None };
    let refiner_lids = Refiner::new(
        &img,
        &neutral.points,
        opts.registration,
        RefineOptions { lids: Some(lids12), ..RefineOptions::default() },
    );
    cpu(c, "stage_refine_640x480_session12_lids_cpu", || {
        let mut p = current.clone();
        refiner_lids.refine(&mut p, &moved);
        p
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
