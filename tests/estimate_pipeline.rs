//! The locating pipeline and the FAP sequence on the shipped sample photo.

use std::sync::OnceLock;

use fba::estimate::feature_map::SEED_POINTS;
use fba::estimate::register::Registration;
use fba::estimate::sequence::{build_sequence, photo_points, LocatedPhoto, SequenceOptions};
use fba::estimate::{EstimateError, Estimator, EstimatorOptions};
use fba::fap::fp;
use glam::Vec2;
use image::RgbImage;

fn estimator() -> &'static Estimator {
    static E: OnceLock<Estimator> = OnceLock::new();
    E.get_or_init(|| Estimator::new(EstimatorOptions::default()).unwrap())
}

fn astronaut() -> RgbImage {
    image::open(concat!(env!("CARGO_MANIFEST_DIR"), "/samples/photos/astronaut.png")).unwrap().to_rgb8()
}

/// Rotate by `angle` about the image centre, then translate (bilinear, black outside).
fn warp(img: &RgbImage, angle: f32, shift: Vec2) -> RgbImage {
    let c = Vec2::new(img.width() as f32, img.height() as f32) / 2.0;
    let m = glam::Affine2::from_angle_translation(angle, c + shift) * glam::Affine2::from_translation(-c);
    let inv = m.inverse();
    let flat =
        fba::estimate::geometry::sample_rgb(img, &inv, img.width() as usize, img.height() as usize, 0.0, 255.0, false);
    RgbImage::from_fn(img.width(), img.height(), |x, y| {
        let i = ((y * img.width() + x) * 3) as usize;
        image::Rgb([flat[i] as u8, flat[i + 1] as u8, flat[i + 2] as u8])
    })
}

#[test]
fn astronaut_has_one_face_and_every_seed_point() {
    let img = astronaut();
    let loc = estimator().locate(&img, None).unwrap();
    assert_eq!(loc.faces, 1);
    for p in SEED_POINTS {
        assert!(loc.points.get(p).is_some(), "{p} missing");
    }
    let g = |a, b| loc.points.get(fp(a, b)).unwrap();
    // The subject's left is the image's right; the mouth is below the nose, the brows above the eyes.
    assert!(g(3, 5).x > g(3, 6).x + 40.0, "pupils {:?} {:?}", g(3, 5), g(3, 6));
    assert!(g(8, 3).x > g(8, 4).x);
    assert!(g(2, 2).y > g(9, 15).y && g(9, 15).y > g(3, 5).y && g(3, 5).y > g(4, 3).y);
    assert!(g(2, 1).y > g(8, 2).y);
    // The iris is about 1/5 of the eye separation in diameter.
    let irises = loc.irises.unwrap();
    let es = g(3, 5).distance(g(3, 6));
    for ir in irises.iter().flatten() {
        assert!((0.12..0.3).contains(&(2.0 * ir.radius / es)), "iris radius {} for ES {es}", ir.radius);
    }
    let head = loc.head.unwrap();
    assert!(head.iter().all(|a| a.abs() < 0.35), "frontal portrait: {head:?}");
}

#[test]
fn no_face_and_several_faces_are_reported() {
    let grey = RgbImage::from_pixel(320, 240, image::Rgb([128, 128, 128]));
    assert!(matches!(estimator().locate(&grey, None), Err(EstimateError::NoFace { .. })));

    // Two heads cut from the sample, 300 and 150 px wide, side by side. The detector is
    // BlazeFace short range on the whole photo letterboxed to 128 px: faces narrower than
    // about 1/8 of the photo's long side (16 input pixels) are below its range, so the
    // whole sample photo (face 92 px wide in 512) cannot serve as the small face of a
    // composite: resized to 200 px its face is 36 px of an 800 px canvas, 6 input pixels.
    // Measured: a 150 px head (63 px face) in a 490 px canvas is found, a 120 px one is not.
    let head = image::imageops::crop_imm(&astronaut(), 130, 10, 220, 260).to_image();
    let resize = |w: u32| image::imageops::resize(&head, w, w * 26 / 22, image::imageops::FilterType::Triangle);
    let (big, small) = (resize(300), resize(150));
    let mut two = RgbImage::from_pixel(490, big.height(), image::Rgb([30, 30, 30]));
    image::imageops::overlay(&mut two, &big, 0, 0);
    image::imageops::overlay(&mut two, &small, 320, 40);
    let loc = estimator().locate(&two, None).unwrap();
    assert_eq!(loc.faces, 2);
    assert!(loc.messages.iter().any(|m| m.contains("2 faces found; using the largest")), "{:?}", loc.messages);
    assert!(loc.points.get(fp(3, 5)).unwrap().x < 300.0, "the large face was chosen");
}

fn located(img: &RgbImage, name: &str) -> LocatedPhoto {
    let loc = estimator().locate(img, None).unwrap();
    photo_points(estimator(), name, img, &loc)
}

#[test]
fn rigid_head_motion_gives_near_zero_faps() {
    let img = astronaut();
    let neutral = located(&img, "neutral");
    let moved = located(&warp(&img, 0.08, Vec2::new(12.0, -7.0)), "moved");
    for registration in [Registration::Seed, Registration::Similarity, Registration::Affine] {
        let opts = SequenceOptions { registration, ..SequenceOptions::default() };
        let (seq, report, failed) = build_sequence(Some(&neutral), vec![("moved".into(), Ok(moved.clone()))], &opts);
        assert_eq!(failed, 0);
        assert_eq!(report.neutral_source, "photo");
        let fapu = report.fapu.unwrap();
        let f = &seq.frames[0];
        // Translation and in-plane rotation move no FAP; head roll is the rotation itself.
        // What is left is the landmarks' repeatability on the resampled photo, so the bound is
        // in pixels: 1.5 px (the face is small: ES0 40 px, MNS0 14 px, so 1.5 px is 110 MNS
        // units but 38 ES units). Measured: at most 1.4 px (raise_b_midlip, affine).
        for n in f.masked().filter(|n| ![23, 24, 25, 26, 48, 49, 50].contains(n)) {
            let info = fba::fap::tables::fap(n).unwrap();
            let v = f.get(n).unwrap();
            let px = f64::from(v) * fapu.size(info.unit);
            assert!(px.abs() <= 1.5, "{registration:?}: {} = {v} ({px:.2} px)", info.name);
        }
        let roll = f.get(50).unwrap();
        // The image turned 0.08 rad clockwise on screen: the top of the head moved toward the
        // image's right, the subject's left, which is a negative head_roll (positive = right).
        assert!((roll + 8000).abs() < 1500, "head_roll {roll}");
    }
}

/// A PTS annotation (1-based, as 300-W writes them) made from the estimator's own points
/// reads back through `fba eval-landmarks FOLDER` at exactly the error the estimator makes
/// against it: the file format, the origin, the image lookup, the face box and the point
/// mapping agree end to end (an origin off by one pixel would move the figure by about 1/IOD).
#[test]
fn a_pts_folder_is_evaluated_end_to_end() {
    use fba::estimate::eval::DLIB_MAP;
    let img = astronaut();
    let annotated = estimator().locate(&img, None).unwrap().points;
    let det = estimator().locate(&img, None).unwrap().detection.unwrap().rect;
    // The shared points from the estimate; the jaw on the detector's box (so that the
    // annotation's bounding box is a face box), the other points at the nose tip.
    let nose = annotated.get(fp(9, 3)).unwrap();
    let mut parts = vec![nose; 68];
    for (k, p) in parts.iter_mut().enumerate().take(17) {
        let a = std::f32::consts::PI * k as f32 / 16.0;
        let (cx, cy) = ((det.x0 + det.x1) / 2.0, (det.y0 + det.y1) / 2.0);
        *p = Vec2::new(cx - a.cos() * det.width() / 2.0, cy + a.sin() * det.height() / 2.0);
    }
    for (id, idx) in DLIB_MAP {
        for &i in *idx {
            parts[i] = annotated.get(*id).unwrap();
        }
    }
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(concat!(env!("CARGO_MANIFEST_DIR"), "/samples/photos/astronaut.png"), dir.path().join("astro.png"))
        .unwrap();
    let body: String = parts.iter().map(|p| format!("{} {}\n", p.x + 1.0, p.y + 1.0)).collect();
    std::fs::write(dir.path().join("astro.pts"), format!("version: 1\nn_points:  68\n{{\n{body}}}\n")).unwrap();
    // What the evaluation must find: the estimate within the annotation's grown box.
    let lo = parts.iter().copied().reduce(Vec2::min).unwrap();
    let hi = parts.iter().copied().reduce(Vec2::max).unwrap();
    let rect = fba::estimate::Rect { x0: lo.x, y0: lo.y, x1: hi.x, y1: hi.y };
    let found = estimator().locate(&img, Some(rect.grown(0.6))).unwrap().points;
    let iod = parts[36].distance(parts[45]);
    let errors: Vec<f32> =
        DLIB_MAP.iter().map(|(id, _)| found.get(*id).unwrap().distance(annotated.get(*id).unwrap()) / iod).collect();
    let expected = errors.iter().sum::<f32>() / errors.len() as f32;
    assert!(expected < 0.02, "the estimate moved by {expected} IOD between two runs");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_fba"))
        .args(["eval-landmarks", "--json", "-"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let face = &report[0]["faces"][0];
    assert_eq!(face["detected"], true, "{face}");
    assert!(face["image"].as_str().unwrap().ends_with("astro.png"), "{face}");
    let nme = face["nme"].as_f64().unwrap() as f32;
    assert!((nme - expected).abs() < 1e-5, "NME {nme}, expected {expected}");
}
