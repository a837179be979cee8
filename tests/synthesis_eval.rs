//! Floors on the closed-loop expression fidelity (`fba eval-synthesis`, issue 18) on the
//! sample avatar: the built-in set and the held-out set `tests/fixtures/synthesis/heldout.set`.
//! The floors are the levels reached on 20 Dec 2026 (`docs/synthesis-eval.md`); a change that
//! loses recovered FAPs or invents motion fails here.

use fba::estimate::{Estimator, EstimatorOptions};
use fba::face::Avatar;
use fba::synthesis_eval::{evaluate, set, EvalOptions, Report};

const MASK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/samples/avatar.wrl");
const HUMAN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/samples/human.wrl");
const HELDOUT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/synthesis/heldout.set");

fn run_on(path: &str, cases: &[set::Case], opts: &EvalOptions) -> Report {
    let avatar = Avatar::load(std::path::Path::new(path)).unwrap_or_else(|e| panic!("{path}: {e}"));
    let est = Estimator::new(EstimatorOptions::default()).unwrap_or_else(|e| panic!("models: {e}"));
    let r = evaluate(&est, &avatar, path, cases, opts, &mut |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    eprintln!("{}", r.text());
    r
}

fn run(cases: &[set::Case]) -> Report {
    run_on(MASK, cases, &EvalOptions::default())
}

fn heldout() -> Vec<set::Case> {
    set::read(std::path::Path::new(HELDOUT)).unwrap_or_else(|e| panic!("{e}"))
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
    let r = run(&heldout());
    assert_eq!(r.summary().driven, 24);
    // Before: 11 within, 33 spurious (gaze 28, eyelids 0 of 4 within).
    check(&r, 13, 10, &[("gaze", 4, 0), ("eyelids", 2, 7), ("head", 6, 1)]);
}

// The human sample (samples/human.wrl): drawn brows and lip line that patch tracking against
// the neutral render follows (`estimate::refine`). Without it (21 Dec 2026): built-in 15 of 55
// within, 31 spurious; held-out 14 of 24, 12 spurious.

#[test]
fn human_builtin_set_keeps_its_floor() {
    let r = run_on(HUMAN, &set::builtin(), &EvalOptions::default());
    // With the arms lowered to the standard's posture (22 Dec 2026) the shoulders in the
    // picture differ and the landmarks with them: 29 -> 34 within, 36 -> 41 spurious (the new
    // ones within 40 units of the dead band).
    check(&r, 34, 41, &[("brows raise", 10, 5), ("brows squeeze", 2, 0), ("eyelids", 6, 13)]);
}

#[test]
fn human_heldout_set_keeps_its_floor() {
    let r = run_on(HUMAN, &heldout(), &EvalOptions::default());
    check(&r, 17, 12, &[]);
}

/// The oracle (the avatar's own feature points, posed and projected) bounds what landmarks can
/// give: on the mask every expression group the points carry comes back within 0.7-1.4.
#[test]
fn oracle_points_recover_the_mask_expressions() {
    let opts = EvalOptions { points: fba::synthesis_eval::PointSource::Oracle, ..EvalOptions::default() };
    let r = run_on(MASK, &set::builtin(), &opts);
    for g in ["brows raise", "lip stretch/squeeze", "eyelids", "lip corner raise", "outer lips", "jaw"] {
        let row = r.groups().into_iter().find(|x| x.group == g).unwrap_or_else(|| panic!("group {g} missing"));
        assert_eq!(row.within, row.driven, "{g}: {} of {} within", row.within, row.driven);
    }
}
