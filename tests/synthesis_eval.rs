//! Floors on the closed-loop expression fidelity (`fba eval-synthesis`, issue 18) on the
//! sample avatar: the built-in set and the held-out set `tests/fixtures/synthesis/heldout.set`.
//! The floors are the levels reached on 20 Dec 2026 (`docs/synthesis-eval.md`); a change that
//! loses recovered FAPs or invents motion fails here.

use fba::estimate::{Estimator, EstimatorOptions};
use fba::face::Avatar;
use fba::synthesis_eval::{evaluate, set, EvalOptions, Report};

fn run(cases: &[set::Case]) -> Report {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/samples/avatar.wrl");
    let avatar = Avatar::load(std::path::Path::new(path)).unwrap_or_else(|e| panic!("{path}: {e}"));
    let est = Estimator::new(EstimatorOptions::default()).unwrap_or_else(|e| panic!("models: {e}"));
    let r = evaluate(&est, &avatar, "samples/avatar.wrl", cases, &EvalOptions::default(), &mut |_, _| {})
        .unwrap_or_else(|e| panic!("{e}"));
    eprintln!("{}", r.text());
    r
}

/// (group, fewest driven FAPs within the gain range, most spurious FAPs).
type GroupFloor = (&'static str, usize, usize);

fn check(r: &Report, within: usize, spurious: usize, groups: &[GroupFloor]) {
    let s = r.summary();
    assert_eq!(s.failed_cases, 0, "every case is located");
    assert!(s.within >= within, "{} of {} driven FAPs within gain 0.7-1.4, floor {within}", s.within, s.driven);
    assert!(s.spurious <= spurious, "{} spurious FAPs, at most {spurious}", s.spurious);
    let rows = r.groups();
    for &(g, w, sp) in groups {
        let row = rows.iter().find(|x| x.group == g).unwrap_or_else(|| panic!("group {g} missing"));
        assert!(row.within >= w, "{g}: {} of {} within, floor {w}", row.within, row.driven);
        assert!(row.spurious <= sp, "{g}: {} spurious, at most {sp}", row.spurious);
    }
}

#[test]
fn builtin_set_keeps_its_floor() {
    let r = run(&set::builtin());
    assert_eq!(r.summary().driven, 55);
    // Before issue 18's fixes: 16 within, 68 spurious (gaze 48, eyelids 0 of 8 within).
    check(&r, 18, 27, &[("gaze", 4, 0), ("eyelids", 4, 9), ("head", 5, 5), ("lip corner raise", 5, 2)]);
}

#[test]
fn heldout_set_keeps_its_floor() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/synthesis/heldout.set");
    let cases = set::read(std::path::Path::new(path)).unwrap_or_else(|e| panic!("{e}"));
    let r = run(&cases);
    assert_eq!(r.summary().driven, 24);
    // Before: 11 within, 33 spurious (gaze 28, eyelids 0 of 4 within).
    check(&r, 13, 10, &[("gaze", 4, 0), ("eyelids", 2, 7), ("head", 6, 1)]);
}
