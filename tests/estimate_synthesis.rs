//! Analysis by synthesis: render the sample avatar with known FAPs, estimate the FAPs from the
//! renders against the neutral render, and compare.

use fba::estimate::faps::{FapOptions, LipContours};
use fba::estimate::sequence::{build_sequence, photo_points, LocatedPhoto, SequenceOptions};
use fba::estimate::{Estimator, EstimatorOptions};
use fba::face::Avatar;
use fba::fap::FapFrame;
use fba::render::play::{render_frame, PlayOptions};

fn located(est: &Estimator, img: &image::RgbImage, name: &str) -> LocatedPhoto {
    let loc = est.locate(img, None).unwrap_or_else(|e| panic!("{name}: {e}"));
    photo_points(est, name, img, &loc)
}

/// FAPs sent (number, value) and the bounds of the recovered fraction.
type Case = (&'static [(u8, i32)], f64, f64);

#[test]
fn known_faps_are_recovered_from_renders() {
    let avatar =
        Avatar::load(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/samples/avatar.wrl"))).unwrap();
    let mut play = PlayOptions::default();
    play.render.width = 480;
    play.render.height = 480;
    let est = Estimator::new(EstimatorOptions::default()).unwrap();
    let neutral = located(&est, &render_frame(&avatar, &FapFrame::new(0), &play).unwrap(), "neutral");
    // Each case drives a few FAPs, (FAP, value), and bounds the recovered fraction
    // estimated / sent. The bounds are the measured gains (debug build, 15 Dec 2026; listed in
    // BENCHMARKS.md "Estimation") with margin. The estimator under-reads most FAPs on this
    // avatar: Face Mesh pulls landmarks on an untextured, unlashed render toward its prior, and
    // the avatar's tables move the region around a feature point with weights below 1, while the
    // mesh's landmark sits off the avatar's feature point vertex.
    let cases: &[Case] = &[
        (&[(3, 400)], 0.4, 1.0),                                                         // measured 0.64
        (&[(59, 200), (60, 200)], 0.5, 1.1),                                             // 0.77
        (&[(53, 200), (54, 200)], 0.05, 0.5),                                            // 0.16-0.21
        (&[(31, 200), (32, 200), (33, 200), (34, 200), (35, 200), (36, 200)], 0.1, 0.6), // 0.26-0.33
        (&[(23, 15000), (24, 15000)], 0.7, 1.2),                                         // 0.92
        (&[(50, 8000)], 0.85, 1.15),                                                     // 1.04
    ];
    // Not recoverable from these renders (measured, not asserted): close_t_l/r_eyelid 300 read
    // -22 / -45 (the avatar's skin-coloured lids over a white eyeball, without lashes or a lid
    // crease, do not move Face Mesh's eyelid landmarks), lower_t_midlip_o -200 reads 0. The
    // eyeballs are noisy on renders: FAPs 23-26 reach 11,000-17,000 AU in cases that do not
    // drive them.
    let opts = SequenceOptions {
        faps: FapOptions { lips: LipContours::Outer, ..FapOptions::default() },
        ..SequenceOptions::default()
    };
    let mut worst: Vec<(u8, i32, i32, f64, f64)> = Vec::new();
    for (k, (case, lo, hi)) in cases.iter().enumerate() {
        let mut f = FapFrame::new(0);
        for &(n, v) in case.iter() {
            f.set(n, v);
        }
        let img = render_frame(&avatar, &f, &play).unwrap();
        let cur = located(&est, &img, "case");
        let (seq, _, failed) = build_sequence(Some(&neutral), vec![("case".into(), Ok(cur))], &opts);
        assert_eq!(failed, 0);
        let e = &seq.frames[0];
        for &(n, v) in case.iter() {
            let got = e.get(n).unwrap_or(i32::MIN);
            eprintln!("case {k}: FAP {n} {}: sent {v}, estimated {got}", fba::fap::tables::fap(n).unwrap().name);
            worst.push((n, v, got, *lo, *hi));
        }
        let others: Vec<String> = e
            .masked()
            .filter(|n| !case.iter().any(|c| c.0 == *n))
            .filter_map(|n| Some((n, e.get(n)?)))
            .filter(|(_, v)| v.abs() > 60)
            .map(|(n, v)| format!("{n}={v}"))
            .collect();
        eprintln!("case {k}: other FAPs above 60: {}", others.join(" "));
    }
    for (n, v, got, lo, hi) in worst {
        assert!(got != i32::MIN, "FAP {n} not estimated");
        let gain = f64::from(got) / f64::from(v);
        assert!((lo..=hi).contains(&gain), "FAP {n}: sent {v}, estimated {got} (gain {gain:.2}, expected {lo}..{hi})");
    }
}
