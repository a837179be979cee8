//! The video path per 640x480 frame (issue 20: <= 15 ms on one core, tracked, end to end
//! including decoding; <= 0.7x the CPU of the same frames given as photos).
//! `cargo bench --bench video -- --warm-up-time 1 --measurement-time 5`.
//!
//! Set-up (not timed): [`FRAMES`] frames of `samples/human.wrl` along the `fba eval-video`
//! trajectories (every driven FAP moving at once), encoded by ffmpeg (H.264, crf 18, yuv420p).
//!
//! One criterion iteration is the whole clip (probe, ffmpeg decoding on the reader thread,
//! tracking, refinement, FAPs, smoothing); the figure reported is the clip's time divided by its
//! frames, so every `video_*` line reads "per frame":
//! - `*_process_cpu`: CPU time of the whole process and of the ffmpeg/ffprobe children it
//!   waited for (`getrusage` SELF + CHILDREN, user + system): both cores' work, decoding
//!   included. The "one core" budget is this figure.
//! - `*_wall`: wall time (the machine is shared: read it with the load).
//!
//! `photo_path_png_*`: the same decoded frames saved as PNGs and given to the photo path one
//! by one, what `fba estimate --neutral F0.png DIR/` does per photo: the PNG read and decoded,
//! detector, two mesh passes, irises, patch tracking against frame 0, FAPs; thread CPU time
//! (like for like with the video side, which decodes and refines too). `stage_*`: the parts
//! of one tracked frame, thread CPU time.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fba::estimate::mesh::roi_from_landmarks;
use fba::estimate::refine::RefineOptions;
use fba::estimate::sequence::{frame_faps, locate_file, photo_points, Refiner};
use fba::estimate::{Estimator, EstimatorOptions};
use fba::face::Avatar;
use fba::render::play::{render_frame, PlayOptions};
use fba::video::decode::{self, DecodeOptions, Item};
use fba::video::eval::{encode_clip, truth_frame};
use fba::video::probe::{self, Input};
use fba::video::run::{run, VideoOptions};

mod common;
use common::thread_cpu_time;

/// Frames of the clip.
const FRAMES: usize = 50;

/// User + system CPU time of this process (all threads) and of its waited-for children.
fn process_cpu_time() -> Duration {
    let get = |who| {
        // SAFETY: getrusage writes one rusage to a valid pointer.
        let mut ru: libc::rusage = unsafe { std::mem::zeroed() };
        if unsafe { libc::getrusage(who, &mut ru) } != 0 {
            return Duration::ZERO;
        }
        let tv = |t: libc::timeval| Duration::new(t.tv_sec as u64, (t.tv_usec as u32) * 1000);
        tv(ru.ru_utime) + tv(ru.ru_stime)
    };
    get(libc::RUSAGE_SELF) + get(libc::RUSAGE_CHILDREN)
}

fn make_clip(dir: &Path) -> PathBuf {
    let avatar = Avatar::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/samples/human.wrl"))).expect("avatar");
    let mut play = PlayOptions::default();
    play.render.width = 640;
    play.render.height = 480;
    let out = dir.join("human640.mp4");
    let frames = (0..FRAMES).map(|k| Ok(render_frame(&avatar, &truth_frame(k), &play).expect("render")));
    encode_clip(frames, &out, 25.0).expect("ffmpeg encodes the clip");
    out
}

fn decode_all(input: &Input) -> Vec<image::RgbImage> {
    let info = probe::probe(input, 25.0).expect("probe");
    decode::open(input, &info, DecodeOptions::default())
        .expect("decode")
        .filter_map(|i| match i.expect("frame") {
            Item::Frame { image, .. } => Some(image),
            _ => None,
        })
        .collect()
}

/// One iteration = the whole clip; the duration returned is per frame.
fn per_frame(c: &mut Criterion, name: &str, clock: fn() -> Duration, mut f: impl FnMut() -> usize) {
    let mut g = c.benchmark_group("video");
    // One iteration is a whole clip: the same number of clips in every sample (criterion's
    // linear sampling would run 55 clips at the least).
    g.sampling_mode(criterion::SamplingMode::Flat);
    g.bench_function(name, |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                let start = clock();
                let n = black_box(f());
                total += (clock() - start) / n.max(1) as u32;
            }
            total
        })
    });
    g.finish();
}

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

fn wall_clock() -> Duration {
    static START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
    START.get_or_init(Instant::now).elapsed()
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let clip = make_clip(dir.path());
    let input = Input::Clip(clip);
    let est = Estimator::new(EstimatorOptions::default()).expect("models");
    let mut opts = VideoOptions::default();
    opts.sequence.faps.lips = fba::estimate::faps::LipContours::Outer;
    let video = |o: &VideoOptions| {
        let (seq, report) = run(&est, &input, o, &mut |_, _| {}).expect("video path");
        assert_eq!(report.failed, 0);
        black_box(seq);
        report.frames_estimated as usize
    };
    per_frame(c, "video_tracked_640x480_per_frame_process_cpu", process_cpu_time, || video(&opts));
    per_frame(c, "video_tracked_640x480_per_frame_wall", wall_clock, || video(&opts));
    let mut every_iris = opts.clone();
    every_iris.track.irises.reuse = false;
    per_frame(c, "video_tracked_iris_every_frame_640x480_per_frame_process_cpu", process_cpu_time, || {
        video(&every_iris)
    });
    // Decoding as the video path does it: probed from ffmpeg's own log, no ffprobe run.
    per_frame(c, "video_decode_only_640x480_per_frame_process_cpu", process_cpu_time, || {
        decode::open_probed(&input, 25.0, DecodeOptions::default()).expect("decode").1.count()
    });

    // The same frames as photos, as `fba estimate --neutral F0.png DIR/` takes them: each PNG
    // read and decoded, detector, two mesh passes, irises, patch tracking against frame 0,
    // FAPs (one thread; the CLI spreads the photos over the cores, the CPU is the same).
    let frames = decode_all(&input);
    let pngs: Vec<PathBuf> = frames
        .iter()
        .enumerate()
        .map(|(k, img)| {
            let p = dir.path().join(format!("f{k:03}.png"));
            img.save(&p).expect("png");
            p
        })
        .collect();
    let seq_opts = opts.sequence.clone();
    let first = frames.first().expect("frames");
    let neutral = photo_points(&est, "f0", first, &est.locate(first, None).expect("face")).points;
    let refiner = Refiner::new(first, &neutral, seq_opts.registration, RefineOptions::default());
    per_frame(c, "photo_path_png_same_frames_640x480_per_frame_cpu", thread_cpu_time, || {
        for (k, png) in pngs.iter().enumerate() {
            let (mut lp, _, img) = locate_file(&est, png).expect("face");
            refiner.refine(&mut lp, &img);
            black_box(frame_faps(k as u32, &neutral, &lp.points, &seq_opts).expect("faps"));
        }
        pngs.len()
    });

    // The parts of one tracked frame (frame 10 tracked from frame 9's landmarks).
    let (prev, img) = (&frames[9], &frames[10]);
    let prev_mesh = est.locate(prev, None).expect("face").mesh.expect("mesh");
    let roi = roi_from_landmarks(&prev_mesh).expect("roi");
    cpu(c, "stage_tracked_mesh_pass_cpu", || est.locate_roi(img, roi, false).expect("mesh"));
    let located = est.locate_roi(img, roi, true).expect("mesh");
    let mesh = located.mesh.clone().expect("mesh");
    cpu(c, "stage_tracked_iris_both_eyes_cpu", || est.iris_model().run(img, &mesh).expect("iris"));
    let lp = photo_points(&est, "f10", img, &located);
    cpu(c, "stage_tracked_refine_cpu", || {
        let mut p = lp.clone();
        refiner.refine(&mut p, img);
        p
    });
    cpu(c, "stage_tracked_faps_cpu", || frame_faps(10, &neutral, &lp.points, &seq_opts).expect("faps"));
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
