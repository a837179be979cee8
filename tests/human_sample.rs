//! The lifelike sample human `samples/human.wrl`: reproducible from `samples/makehuman/`, loadable
//! by our loader with its meshes, points and tables, animated by the engine as the face units
//! say (a table at its nominal value gives the unit's vertex positions), and readable by
//! view3dscene's `tovrmlx3d` when that is installed.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

mod common;

use std::path::Path;
use std::process::Command;
use std::sync::OnceLock;

use fba::animate::{Engine, FapState};
use fba::face::{Avatar, Pose};
use fba::fap::tables::{fap, fp};
use fba::rig::human::crosstalk::SAME_PLACE;
use fba::rig::human::target::read_target;
use fba::rig::human::{build_human, human_text, Human};
use glam::Vec3;

const ASSETS: &str = "samples/makehuman";
const FILE: &str = "samples/human.wrl";

fn human() -> &'static Human {
    static H: OnceLock<Human> = OnceLock::new();
    H.get_or_init(|| build_human(Path::new(ASSETS)).expect("the sample human builds"))
}

fn loaded() -> &'static Avatar {
    static A: OnceLock<Avatar> = OnceLock::new();
    A.get_or_init(|| Avatar::load(Path::new(FILE)).expect("samples/human.wrl loads"))
}

fn pose(avatar: &Avatar, faps: &[(u8, f64)]) -> Pose {
    let mut engine = Engine::new(avatar).unwrap();
    let mut state = FapState::default();
    for &(f, v) in faps {
        assert!(state.set(f, v));
    }
    engine.update(&state).clone()
}

fn geometry(avatar: &Avatar, name: &str) -> usize {
    avatar.geometries.iter().position(|g| g.name == name).unwrap_or_else(|| panic!("no mesh {name}"))
}

/// (instance, local vertex) of the first mesh with a vertex at `p`.
fn locate(a: &Avatar, p: Vec3) -> (usize, usize) {
    for (i, inst) in a.instances.iter().enumerate() {
        if let Some(k) = a.geometries[inst.geometry].positions.iter().position(|q| (*q - p).length() < 1e-6) {
            return (i, k);
        }
    }
    panic!("no vertex at {p}");
}

fn point(a: &Avatar, label: (u8, u8)) -> Vec3 {
    a.feature_points[fp(label.0, label.1).slot().unwrap()].unwrap()
}

#[test]
fn rebuilding_gives_the_committed_file() {
    let text = human_text(human());
    let committed = std::fs::read_to_string(FILE).unwrap();
    assert!(text == committed, "{FILE} is stale: run `fba sample-human` and commit the result");
}

#[test]
fn committed_file_has_the_meshes_points_and_tables() {
    let a = loaded();
    let names: Vec<&str> = a.geometries.iter().map(|g| g.name.as_str()).collect();
    for want in ["skin", "lips", "eyelids", "brows", "l_eye", "l_iris", "l_pupil", "r_eye", "r_iris", "r_pupil"] {
        assert!(names.contains(&want), "{want} missing from {names:?}");
    }
    for want in ["upper_teeth", "lower_teeth", "tongue", "upper_lashes", "lower_lashes"] {
        assert!(names.contains(&want), "{want} missing from {names:?}");
    }
    // The whole body: feet to the top of the head, about 1.69 m.
    let skin = &a.geometries[geometry(a, "skin")];
    let (lo, hi) = skin.positions.iter().fold((f32::MAX, f32::MIN), |(l, h), p| (l.min(p.y), h.max(p.y)));
    assert!((1.6..1.8).contains(&(hi - lo)), "body height {} m", hi - lo);
    let points = a.feature_points.iter().filter(|p| p.is_some()).count();
    assert_eq!(points, 83, "every point but 11.5 (hair thickness)");
    let low: Vec<u8> = a.tables.iter().filter(|t| t.fap_id > 2).map(|t| t.fap_id).collect();
    assert!(low.len() >= 60, "{} low-level tables", low.len());
    assert_eq!(a.tables.iter().filter(|t| t.fap_id == 1).count(), 14);
    assert_eq!(a.tables.iter().filter(|t| t.fap_id == 2).count(), 6);
    let fapu = a.fapu.unwrap();
    // MNS0 = 9.15.y - 2.2.y = 18 mm on this head; ES0 (pupil to pupil) = 56 mm.
    assert!((fapu.mns * 1024.0 - 0.0181).abs() < 0.001, "MNS0 {}", fapu.mns * 1024.0);
    assert!((fapu.es * 1024.0 - 0.0562).abs() < 0.002, "ES0 {}", fapu.es * 1024.0);
    // The loaded tables are the built ones.
    let built = &human().avatar;
    assert_eq!(a.tables.len(), built.tables.len());
    for (x, y) in a.tables.iter().zip(&built.tables) {
        assert_eq!((x.fap_id, x.high_level_select, x.meshes.len()), (y.fap_id, y.high_level_select, y.meshes.len()));
    }
}

/// Apply FAP `fap_id` at its nominal value and compare every moved vertex with the face unit,
/// away from the feature points other FAPs read (within
/// [`fba::rig::human::crosstalk::MAX_RADIUS`] of them, measured on the face with the jaw open
/// as the builder measures it, the cross-talk is faded out; the test below checks those).
fn reproduces(fap_id: u8, unit: &str, weight: f32) {
    let h = human();
    let nominal = h.nominal(fap_id).unwrap().positive.unwrap();
    let a = &h.avatar;
    // Positions on the face with the jaw open (`crosstalk::metric`).
    let jaw = read_target(&Path::new(ASSETS).join("faceunits/jawOpen.target"), 19158).unwrap();
    let mut open_by: std::collections::HashMap<u32, Vec3> = std::collections::HashMap::new();
    for &(v, d) in &jaw.offsets {
        *open_by.entry(v).or_default() += d * 0.1;
    }
    let open =
        |g: usize, k: usize, p: Vec3| p + h.sources[g][k].and_then(|v| open_by.get(&v).copied()).unwrap_or_default();
    let guarded: Vec<Vec3> = read_points(a)
        .iter()
        .map(|r| {
            let (i, k) = locate(a, point(a, r.1));
            let g = a.instances[i].geometry;
            open(g, k, a.geometries[g].positions[k])
        })
        .collect();
    let radius = fba::rig::human::crosstalk::MAX_RADIUS;
    let posed = pose(a, &[(fap_id, f64::from(nominal))]);
    let rest = pose(a, &[]);
    let target = read_target(&Path::new(ASSETS).join(format!("faceunits/{unit}.target")), 19158).unwrap();
    let mut compared = 0;
    let mut largest = 0f32;
    for (g, src) in h.sources.iter().enumerate() {
        let inst = a.instances.iter().position(|i| i.geometry == g).unwrap();
        for (k, s) in src.iter().enumerate() {
            let Some(v) = s else { continue };
            let p = open(g, k, a.geometries[g].positions[k]);
            if guarded.iter().any(|q| q.distance(p) < radius) {
                continue;
            }
            let want = target.at(*v) * 0.1 * weight;
            let got = posed.meshes[inst].positions[k] - rest.meshes[inst].positions[k];
            assert!(
                (got - want).length() <= 1.1e-5 + 1e-4 * want.length(),
                "FAP {fap_id} {unit}: vertex {v}: {got} vs {want}"
            );
            if want.length() > 0.0 {
                compared += 1;
                largest = largest.max(want.length());
            }
        }
    }
    assert!(compared > 50 && largest > 1e-3, "FAP {fap_id}: {compared} vertices, largest {largest} m");
}

#[test]
fn tables_reproduce_the_face_units_at_their_nominal_values() {
    reproduces(3, "jawOpen", 1.0);
    reproduces(19, "eyeBlinkLeft", 1.0);
    reproduces(12, "mouthSmileLeft", 0.5);
    reproduces(45, "tongueOut", 1.0);
    reproduces(14, "jawForward", 1.0);
}

#[test]
fn measured_nominals_move_the_feature_point_by_the_standard_amount() {
    // At its nominal value V a FAP moves its feature point V x FAPU along its direction.
    let h = human();
    let a = &h.avatar;
    let fapu = a.fapu.unwrap();
    for (fap_id, label) in [(3u8, (2, 1)), (19, (3, 1)), (31, (4, 1)), (12, (2, 4)), (5, (2, 3))] {
        let info = fap(fap_id).unwrap();
        let v = f64::from(h.nominal(fap_id).unwrap().positive.unwrap());
        let (inst, k) = locate(a, point(a, label));
        let moved = pose(a, &[(fap_id, v)]).meshes[inst].positions[k] - pose(a, &[]).meshes[inst].positions[k];
        let dir = Vec3::from_array(info.positive_direction.unit_vector().unwrap());
        let want = v * fapu.size(info.unit);
        let got = f64::from(moved.dot(dir));
        assert!((got - want).abs() < 0.01 * want, "FAP {fap_id} at {v}: point {label:?} moved {got} m, want {want}");
    }
}

#[test]
fn the_loaded_file_animates() {
    let a = loaded();
    let (inst, k) = locate(a, point(a, (2, 1)));
    let open = pose(a, &[(3, 1000.0)]);
    let rest = pose(a, &[]);
    let drop = rest.meshes[inst].positions[k].y - open.meshes[inst].positions[k].y;
    assert!(drop > 0.01, "open_jaw 1000 lowers the chin by {drop} m");

    // A blink: the upper lid (FAP 19 at 3/4 of its nominal value) and the lower lid (21) by the
    // rest of the gap bring the left lid margins together (each table moves its own lid only).
    let (ti, top) = locate(a, point(a, (3, 1)));
    let (bi, bottom) = locate(a, point(a, (3, 3)));
    let v = f64::from(human().nominal(19).unwrap().positive.unwrap());
    let gap_rest = rest.meshes[ti].positions[top].y - rest.meshes[bi].positions[bottom].y;
    let irisd = a.fapu.unwrap().irisd;
    let upper = 0.75 * v;
    let lower = f64::from(gap_rest) / irisd - upper;
    assert!(lower > 0.0, "the upper lid alone at {upper} passes the lower lid");
    let blink = pose(a, &[(19, upper), (21, lower)]);
    let gap = blink.meshes[ti].positions[top].y - blink.meshes[bi].positions[bottom].y;
    assert!(gap_rest > 0.008 && gap < 0.0005, "lid gap {gap_rest} m open, {gap} m blinking");
}

#[test]
fn the_brows_are_their_own_mesh_and_the_brow_faps_move_them() {
    let a = loaded();
    let g = geometry(a, "brows");
    let brows = &a.geometries[g];
    // Two bands (one per side) above the eyes, below the forehead.
    let (l, r) = (point(a, (4, 1)), point(a, (4, 2)));
    let upper_lid = point(a, (3, 1)).y;
    // Two bands of whole skin faces (38 vertices today, 19 a side): a floor against a band
    // that lost most of its faces, not a count to match.
    assert!(brows.positions.len() >= 30, "{} brow vertices", brows.positions.len());
    assert!(brows.positions.iter().any(|p| p.x > l.x) && brows.positions.iter().any(|p| p.x < r.x));
    assert!(brows.positions.iter().all(|p| p.y > upper_lid && p.y < l.y + 0.015), "the brows sit over the eyes");
    let inst = a.instances.iter().position(|i| i.geometry == g).unwrap();
    let rest = pose(a, &[]);
    for (fap_id, x_sign) in [(31u8, 1.0f32), (32, -1.0), (35, 1.0), (36, -1.0)] {
        let t = a.tables.iter().find(|t| t.fap_id == fap_id).unwrap();
        assert!(t.meshes.iter().any(|m| m.geometry == g), "FAP {fap_id}'s table has no brow vertex");
        let v = f64::from(human().nominal(fap_id).unwrap().positive.unwrap());
        let posed = pose(a, &[(fap_id, v)]);
        let rise = brows
            .positions
            .iter()
            .enumerate()
            .filter(|(_, p)| p.x * x_sign > 0.0)
            .map(|(k, _)| posed.meshes[inst].positions[k].y - rest.meshes[inst].positions[k].y)
            .fold(0.0f32, f32::max);
        assert!(rise > 0.002, "FAP {fap_id} at {v} raises its brow by {rise} m");
        let other = brows
            .positions
            .iter()
            .enumerate()
            .filter(|(_, p)| p.x * x_sign < -0.01)
            .map(|(k, _)| (posed.meshes[inst].positions[k] - rest.meshes[inst].positions[k]).length())
            .fold(0.0f32, f32::max);
        assert!(other < 1e-4, "FAP {fap_id} moves the other brow {other} m");
    }
}

#[test]
fn view3dscene_reads_the_human() {
    if !common::require_tool(common::runs("tovrmlx3d"), "tovrmlx3d", "apt-get install view3dscene") {
        return;
    }
    let out = Command::new("tovrmlx3d").arg(FILE).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "tovrmlx3d failed: {err}");
    for line in err.lines().filter(|l| !l.trim().is_empty()) {
        assert!(line.contains("\"Face\""), "unexpected tovrmlx3d message: {line}");
    }
    assert!(!out.stdout.is_empty());
}

/// Every (FAP, point, axis) a camera reads in the picture plane: the FAPs with a feature point
/// and an x / y direction (not angles), and the estimator's registration points (eye corners,
/// nose) on both axes, in ES.
fn read_points(a: &Avatar) -> Vec<(u8, (u8, u8), usize, f64)> {
    let fapu = a.fapu.unwrap();
    let mut out = Vec::new();
    for info in fba::fap::tables::FAPS.iter() {
        let Some(p) = info.feature_point else { continue };
        let axis = match info.positive_direction.unit_vector() {
            Some([x, _, 0.0]) if x != 0.0 => 0,
            Some([0.0, y, 0.0]) if y != 0.0 => 1,
            _ => continue,
        };
        if matches!(info.unit, fba::fap::FapUnit::Au | fba::fap::FapUnit::None) {
            continue;
        }
        if a.feature_points[p.slot().unwrap()].is_some() {
            let label = (p.group, p.index);
            // Point and axis as the FAP reads them: value x FAPU along its direction.
            let sign = f64::from(info.positive_direction.unit_vector().unwrap()[axis]);
            out.push((info.number, label, axis, sign / fapu.size(info.unit)));
        }
    }
    for label in [(3, 7), (3, 8), (3, 11), (3, 12), (9, 15), (9, 3), (9, 4), (9, 5)] {
        for axis in 0..2 {
            out.push((0, label, axis, 1.0 / fapu.es));
        }
    }
    out
}

/// Cross-talk bound: at a FAP value S, another FAP's reading at its point is at most
/// `CROSS_TALK` x |S| (so the evaluation's largest sends, 400 units, stay at 40, a third of
/// the estimator's dead band of 120), and the own point moves S x FAPU within 3 %.
const CROSS_TALK: f64 = 0.1;
/// FAPs read relative to the chin's vertical motion (`estimate::faps::JAW_RELATIVE`): the
/// lower lip, the chin and the tongue.
const JAW_RIDERS: [u8; 9] = [5, 10, 11, 18, 44, 46, 52, 57, 58];

#[test]
fn unit_tables_move_their_own_point_and_not_the_others() {
    let h = human();
    let a = &h.avatar;
    let reads = read_points(a);
    let rest = pose(a, &[]);
    let at = |p: &Pose, label: (u8, u8)| {
        let (i, k) = locate(a, point(a, label));
        p.meshes[i].positions[k]
    };
    let mut failures = Vec::new();
    for (fap_id, _, _, how) in fba::rig::human::faps::UNIT_FAPS {
        // The eyeball FAPs' lids follow the gaze; the nose FAPs have a given nominal value.
        if matches!(how, fba::rig::human::faps::Nominal::EyeAngle | fba::rig::human::faps::Nominal::Fixed(_)) {
            continue;
        }
        let n = h.nominal(*fap_id).unwrap();
        for s in [n.positive.map(f64::from), n.negative.map(|v| -f64::from(v))].into_iter().flatten() {
            let posed = pose(a, &[(*fap_id, s)]);
            let jaw = *fap_id == 3;
            let chin_drop = f64::from((at(&posed, (2, 1)) - at(&rest, (2, 1))).y);
            for &(reader, label, axis, per) in &reads {
                let mut d = f64::from((at(&posed, label) - at(&rest, label))[axis]);
                if reader == *fap_id {
                    let value = d * per;
                    if (value / s - 1.0).abs() > 0.03 {
                        failures.push(format!("FAP {fap_id} at {s}: own point {label:?} reads {value:.0}"));
                    }
                    continue;
                }
                // The own point on the own axis (open_jaw and depress_chin share 2.1), or a
                // point on the neighbouring vertex (the inner and outer lip corners 2.4 / 8.3):
                // one vertex cannot be told apart from the next.
                if reads
                    .iter()
                    .any(|r| r.0 == *fap_id && r.2 == axis && point(a, r.1).distance(point(a, label)) < SAME_PLACE)
                {
                    continue;
                }
                // The lower lip and the tongue ride on the jaw: measured relative to the chin.
                if jaw && axis == 1 && JAW_RIDERS.contains(&reader) {
                    d -= chin_drop;
                }
                let value = d * per;
                if value.abs() > CROSS_TALK * s.abs() {
                    failures.push(format!(
                        "FAP {fap_id} at {s}: moves {label:?} axis {axis} by {value:.0} units of FAP {reader}"
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{} problems:\n{}", failures.len(), failures.join("\n"));
}
