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
    // Before issue 18's fixes: 16 within, 68 spurious (gaze 48, eyelids 0 of 8 within); the lip
    // corners by correlation search (22 Dec 2026): 18 -> 22 within, stretch / squeeze 0 -> 4.
    // The chin by its lower contour (`estimate::chin`): 22 -> 25 within, 27 -> 24 spurious, the
    // jaw 0 -> 2 of 2 within. The mid lips and the lower lids by their contours
    // (`estimate::lips`, `estimate::lids`, 22 Dec 2026, session 12): 24 -> 19 spurious (the jaw
    // cases' raise_b_midlip_o gone), raise_bottom_lip 0.72 -> 0.85. The upper lids by their
    // edges and the lower lids' skin side (`estimate::lids`, session 13): 25 -> 26 within,
    // 19 -> 17 spurious (eyelids 4 -> 5 within, 7 -> 5 spurious; the blink's close_b_r 0.31 ->
    // 0.82). Head pitch only with the tracked points' nod (`RefineOptions::pitch_min_nod`,
    // session 13): 17 -> 14 spurious (head 5 -> 2: corners_up, smile_brows, smile_yawed). The
    // brows by the brow ridge's shading (`estimate::brows`, session 13): 26 -> 40 within, brows
    // raise 0 -> 14 of 16 (median gain 0.26 -> 1.09).
    check(
        &r,
        40,
        14,
        &[
            ("brows raise", 14, 0),
            ("gaze", 4, 0),
            ("eyelids", 5, 5),
            ("head", 5, 2),
            ("lip corner raise", 5, 2),
            ("lip stretch/squeeze", 4, 0),
            ("jaw", 2, 3),
            ("outer lips", 1, 2),
        ],
    );
}

#[test]
fn heldout_set_keeps_its_floor() {
    let r = run(&heldout());
    assert_eq!(r.summary().driven, 24);
    // Before: 11 within, 33 spurious (gaze 28, eyelids 0 of 4 within); 13 -> 15 within with the
    // lip corners by correlation search (22 Dec 2026); 10 -> 9 spurious with the upper lids by
    // their edges (session 13), 9 -> 8 with head pitch only where the tracked points nod; 15 ->
    // 18 within with the brows by the brow ridge's shading (`estimate::brows`, session 13:
    // brows_yawed 0.10-0.24 -> 0.73-1.09).
    check(&r, 18, 8, &[("brows raise", 3, 0), ("gaze", 4, 0), ("eyelids", 2, 6), ("head", 6, 0)]);
}

// The human sample (samples/human.wrl): drawn brows and lip line that patch tracking against
// the neutral render follows (`estimate::refine`). Without it (21 Dec 2026): built-in 15 of 55
// within, 31 spurious; held-out 14 of 24, 12 spurious.

#[test]
fn human_builtin_set_keeps_its_floor() {
    let r = run_on(HUMAN, &set::builtin(), &EvalOptions::default());
    // 22 Dec 2026: the arms lowered to the standard's posture (the shoulders in the picture
    // differ), the tables' cross-talk taken out (`rig::human::crosstalk`) and the lip corners
    // found by correlation search: 29 -> 32 within, 36 -> 17 spurious. The chin by its lower
    // contour (`estimate::chin`): open_jaw 0.39 -> 0.52 and 17 -> 18 spurious, the one more being
    // smile_brows' raise_b_lip_rm_o at 123 (dead band 120): the landmarks' lower lip reads 3 px
    // up there, and the chin, now read 0.09 px down instead of 4.4 px up (oracle 0.02), adds
    // its 3 units to the lip measured relative to it. The mid lips and the lower lids by their
    // contours (`estimate::lips`, `estimate::lids`, session 12): 32 -> 36 within, 18 -> 12
    // spurious (outer lips 0 -> 2 of 2, eyelids 5 -> 7 of 8 within and 7 -> 1 spurious). Pitch
    // checked against the registered pupil and the neutral's eye corners (`estimate::gaze`,
    // session 13): 12 -> 8 spurious (squeeze's and brows_squeeze's eyeball pitch). The upper
    // lids by their edges (session 13): eyelids 1 -> 2 spurious: look_down's upper lids read
    // 190 / 198 where the iris model's read 174 on one eye; the human's rig does lower its
    // lids by 98 units when it looks down (the oracle), the edge reads about twice that. The
    // brow ridge's shading (`estimate::brows`, session 13) where tracking leaves a brow (the
    // small rolled face's inner brows, 0.01 -> 0.9) or stops short: 36 -> 43 within, brows
    // raise 9 -> 16 of 16.
    check(
        &r,
        43,
        9,
        &[
            ("brows raise", 16, 0),
            ("brows squeeze", 2, 0),
            ("eyelids", 7, 2),
            ("lip stretch/squeeze", 6, 0),
            ("outer lips", 2, 1),
        ],
    );
}

#[test]
fn human_heldout_set_keeps_its_floor() {
    let r = run_on(HUMAN, &heldout(), &EvalOptions::default());
    // 12 -> 10 spurious with the lower lids by their edges (`estimate::lids`, session 12); 10 -> 6
    // with the upper lids by theirs (session 13), 6 -> 5 with head pitch only where the tracked
    // points nod (look_up_yawed's).
    check(&r, 18, 5, &[("brows raise", 3, 0), ("head", 6, 0)]);
}

/// The expression groups the oracle's points carry (it has no iris and no head pose).
const ORACLE_GROUPS: [&str; 7] =
    ["brows raise", "brows squeeze", "lip stretch/squeeze", "eyelids", "lip corner raise", "outer lips", "jaw"];

fn oracle_recovers(path: &str, groups: &[&str]) -> Report {
    let opts = EvalOptions { points: fba::synthesis_eval::PointSource::Oracle, ..EvalOptions::default() };
    let r = run_on(path, &set::builtin(), &opts);
    for &g in groups {
        let row = r.groups().into_iter().find(|x| x.group == g).unwrap_or_else(|| panic!("group {g} missing"));
        assert_eq!(row.within, row.driven, "{path}, {g}: {} of {} within", row.within, row.driven);
    }
    r
}

/// The oracle (the avatar's own feature points, posed and projected) bounds what landmarks can
/// give: on the mask every expression group the points carry but the brow squeeze comes back
/// within 0.7-1.4.
#[test]
fn oracle_points_recover_the_mask_expressions() {
    let groups: Vec<&str> = ORACLE_GROUPS.into_iter().filter(|&g| g != "brows squeeze").collect();
    oracle_recovers(MASK, &groups);
}

/// On the human every group the points carry comes back, and its tables move no other FAP's
/// point (`rig::human::crosstalk`): the spurious FAPs left are those of the cases with a head
/// pose, which the oracle does not undo (ears, tongue, chin; 54 before the cross-talk was
/// taken out, 22 Dec 2026).
#[test]
fn oracle_points_recover_the_human_expressions() {
    let r = oracle_recovers(HUMAN, &ORACLE_GROUPS);
    let s = r.summary();
    assert!(s.spurious <= 9, "{} spurious FAPs with the human's own points, at most 9", s.spurious);
}
