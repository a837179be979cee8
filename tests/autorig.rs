//! `fba rig` without `--points` on heads it has never seen: heads cut from the MakeHuman mesh
//! (`samples/makehuman/3dobjs/base.obj`, y > 5.7 dm, the head and neck: skin, eye helpers, teeth, tongue), turned
//! (up to 12 degrees), scaled, moved and renumbered at random (seeded), written as OBJ with
//! named meshes or as one unnamed mesh. Checked: the located points lie near the known ones
//! (`rig::human::points::FEATURE_POINTS`), open_jaw moves the chin down, close_t_l_eyelid moves
//! the character's left upper lid down (and not the right one), and what is not a head is
//! refused. `cargo test --release --test autorig -- --ignored --nocapture` prints the figures
//! of more heads (BENCHMARKS.md).
#![cfg(feature = "onnx")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::collections::BTreeMap;
use std::path::Path;

use fba::animate::{Engine, FapState};
use fba::autorig::{auto_rig, AutoRig, AutorigError};
use fba::estimate::EstimatorOptions;
use fba::face::Avatar;
use fba::fap::tables::FeaturePointId;
use fba::rig::human::obj::{read_base_obj, BaseMesh};
use fba::rig::human::points::{Locator, FEATURE_POINTS};
use fba::rig::points::PointRef;
use glam::{Quat, Vec3};

/// Keep what lies above this height (dm): the chin (2.1) is at 6.2, the top of the skull at 8.5.
const CUT_Y: f32 = 5.7;

const GROUPS: [&str; 6] =
    ["body", "helper-l-eye", "helper-r-eye", "helper-upper-teeth", "helper-lower-teeth", "helper-tongue"];

/// A small deterministic generator (xorshift).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, a: f32, b: f32) -> f32 {
        a + (b - a) * self.next()
    }
}

/// A cut head: OBJ text, and where each base vertex went (transformed position).
struct Head {
    obj: String,
    known: BTreeMap<u32, Vec3>,
    /// Scale applied to the base mesh (dm -> file units).
    scale: f32,
}

fn base() -> &'static BaseMesh {
    static B: std::sync::OnceLock<BaseMesh> = std::sync::OnceLock::new();
    B.get_or_init(|| read_base_obj(Path::new("samples/makehuman/3dobjs/base.obj")).unwrap())
}

fn cut(seed: u64, named: bool) -> Head {
    let mesh = base();
    let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let axis = Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)).normalize();
    let q = Quat::from_axis_angle(axis, rng.range(3.0, 12.0).to_radians());
    let scale = 10f32.powf(rng.range(-1.5, 1.5));
    let shift = Vec3::new(rng.range(-50.0, 50.0), rng.range(-50.0, 50.0), rng.range(-50.0, 50.0));
    let xf = |p: Vec3| q * (p - Vec3::new(0.0, 7.4, 0.9)) * scale + shift;
    let mut objects: Vec<(&str, Vec<usize>)> = Vec::new();
    for g in GROUPS {
        let gi = mesh.group(g).unwrap();
        let faces: Vec<usize> = mesh
            .faces
            .iter()
            .enumerate()
            .filter(|(_, f)| f.group == gi && f.vertices.iter().all(|&v| mesh.positions[v as usize].y > CUT_Y))
            .map(|(k, _)| k)
            .collect();
        objects.push((g, faces));
    }
    // Used vertices, renumbered in a random order.
    let mut used: Vec<u32> =
        objects.iter().flat_map(|(_, fs)| fs.iter().flat_map(|&f| mesh.faces[f].vertices.clone())).collect();
    used.sort_unstable();
    used.dedup();
    for i in (1..used.len()).rev() {
        let j = (rng.next() * (i + 1) as f32) as usize % (i + 1);
        used.swap(i, j);
    }
    let index: BTreeMap<u32, usize> = used.iter().enumerate().map(|(k, &v)| (v, k + 1)).collect();
    let mut obj = String::new();
    let mut known = BTreeMap::new();
    for &v in &used {
        let p = xf(mesh.positions[v as usize]);
        known.insert(v, p);
        obj.push_str(&format!("v {} {} {}\n", p.x, p.y, p.z));
    }
    for (name, faces) in &objects {
        if named {
            obj.push_str(&format!("o {name}\n"));
        }
        for &f in faces {
            let ids: Vec<String> = mesh.faces[f].vertices.iter().map(|v| index[v].to_string()).collect();
            obj.push_str(&format!("f {}\n", ids.join(" ")));
        }
    }
    Head { obj, known, scale }
}

fn rig_head(head: &Head) -> Result<AutoRig, AutorigError> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("head.obj");
    std::fs::write(&path, &head.obj).unwrap();
    if let Ok(d) = std::env::var("FBA_AUTORIG_DUMP") {
        std::fs::write(Path::new(&d).join("head.obj"), &head.obj).unwrap();
    }
    let geos = fba::rig::io::load_head(&path).unwrap();
    auto_rig(geos, None, &EstimatorOptions::default())
}

/// Known positions of the vertex points in the output frame.
fn known_points(head: &Head, auto: &AutoRig) -> BTreeMap<String, Vec3> {
    let (q, c) = (auto.located.rotation, auto.located.centre);
    FEATURE_POINTS
        .iter()
        .filter_map(|(label, loc)| match loc {
            Locator::V(v) => head.known.get(v).map(|p| (label.to_string(), c + q * (*p - c))),
            _ => None,
        })
        .collect()
}

struct Figures {
    /// Mean and largest located-point error, millimetres on the real head (base mesh 1 dm = 100 mm).
    mean_mm: f32,
    max_mm: f32,
    worst: String,
    compared: usize,
    /// The same over the points the landmark map gives exactly (`feature_map` entries not
    /// marked approximate: the cheeks, jaw corners, chin sides, lid folds and nose sides are
    /// approximate, and the MakeHuman rig's own choices differ there).
    exact_mean_mm: f32,
    exact_max_mm: f32,
    exact_worst: String,
    jaw_drop_mm: f32,
    /// Roles found (`--points` names).
    roles: Vec<String>,
    left_lid_mm: f32,
    right_lid_mm: f32,
}

fn pose_offset(avatar: &Avatar, skin: &str, fap: u8, value: f64, at: Vec3) -> Vec3 {
    // The skin vertex nearest `at` (the known point is a skin vertex: distance ~0), in the
    // neutral and the posed mesh.
    let (inst, k, d) = avatar
        .instances
        .iter()
        .enumerate()
        .filter(|(_, inst)| avatar.geometries[inst.geometry].name == skin)
        .flat_map(|(i, inst)| {
            avatar.geometries[inst.geometry].positions.iter().enumerate().map(move |(k, p)| (i, k, p.distance(at)))
        })
        .min_by(|a, b| a.2.total_cmp(&b.2))
        .unwrap();
    assert!(d < 1e-3 * at.length().max(1.0), "no skin vertex at {at}: nearest {d} away");
    let mut engine = Engine::new(avatar).unwrap();
    let rest = engine.update(&FapState::default()).meshes[inst].positions[k];
    let mut state = FapState::default();
    assert!(state.set(fap, value));
    let moved = engine.update(&state).meshes[inst].positions[k];
    moved - rest
}

fn measure(head: &Head, auto: &AutoRig) -> Figures {
    let known = known_points(head, auto);
    let mm = 100.0 / head.scale;
    let mut errs = Vec::new();
    for (label, p) in &auto.located.points.points {
        if let (Some(Some(PointRef::Coords(c))), Some(k)) = (Some(p), known.get(label)) {
            // Points of the landmark map only (not the generated 7.1 / 6.1).
            if FeaturePointId::parse(label).is_some() && !["7.1", "6.1"].contains(&label.as_str()) {
                errs.push((Vec3::from_array(*c).distance(*k) * mm, label.clone()));
            }
        }
    }
    if std::env::var("FBA_AUTORIG_VERBOSE").is_ok() {
        let mut sorted = errs.clone();
        sorted.sort_by(|a, b| b.0.total_cmp(&a.0));
        for (e, l) in sorted.iter().take(12) {
            let got = match auto.located.points.points.get(l) {
                Some(Some(PointRef::Coords(c))) => Vec3::from_array(*c),
                _ => Vec3::ZERO,
            };
            let d = (got - known[l]) * mm;
            println!("  {l}: {e:.1} mm (dx {:.1} dy {:.1} dz {:.1})", d.x, d.y, d.z);
        }
        for f in &auto.rig.report.faps {
            if [19, 20, 21, 22, 3].contains(&f.fap) {
                println!(
                    "  FAP {} {:?} {} anchor {:?} meshes {:?}",
                    f.fap,
                    f.status,
                    f.note,
                    f.anchor,
                    f.meshes.iter().map(|m| (m.mesh.clone(), m.vertices)).collect::<Vec<_>>()
                );
            }
        }
        let a = &auto.rig.avatar;
        let skin = auto.located.points.skin.clone().unwrap();
        for f in auto.rig.report.faps.iter().filter(|f| f.fap == 19) {
            let an = f.anchor.as_ref().unwrap();
            let p = a.geometries[an.geometry].positions[an.vertex as usize];
            let off = pose_offset(a, &skin, 19, 512.0, p);
            println!(
                "  FAP 19 anchor at {:?} (known 3.1 {:?}, {:.1} mm away) moves {:?} mm",
                p,
                known["3.1"],
                p.distance(known["3.1"]) * mm,
                off * mm
            );
            let got = match auto.located.points.points.get("3.1") {
                Some(Some(PointRef::Coords(c))) => Vec3::from_array(*c),
                _ => Vec3::ZERO,
            };
            println!("  located 3.1 {:?}: {:?} mm from known", got, (got - known["3.1"]) * mm);
        }
        println!("  fapu {:?} regions {:?}", auto.rig.report.fapu, auto.rig.report.skin_regions);
        let line = 0.5 * (known["2.2"].y + known["2.3"].y);
        for g in &a.geometries {
            let lo = g.positions.iter().fold(Vec3::splat(f32::MAX), |l, p| l.min(*p));
            let hi = g.positions.iter().fold(Vec3::splat(f32::MIN), |l, p| l.max(*p));
            let c = (lo + hi) * 0.5;
            let gap = g.positions.iter().map(|q| q.distance(c)).fold(f32::MAX, f32::min) / (hi - lo).length();
            println!(
                "  {}: {} verts, box y {:.1}..{:.1} mm about the lip line, centre z {:.1} mm behind 2.2, gap {gap:.2}",
                g.name,
                g.positions.len(),
                (lo.y - line) * mm,
                (hi.y - line) * mm,
                (known["2.2"].z - c.z) * mm
            );
        }
        println!("  roles {:?}", auto.located.points.parts);
        println!("  messages {:?}", auto.located.messages);
    }
    let exact: Vec<(f32, String)> = errs
        .iter()
        .filter(|(_, l)| {
            FeaturePointId::parse(l).and_then(fba::estimate::feature_map::entry).is_some_and(|e| !e.approximate)
        })
        .cloned()
        .collect();
    let exact_mean_mm = exact.iter().map(|e| e.0).sum::<f32>() / exact.len().max(1) as f32;
    let (exact_max_mm, exact_worst) =
        exact.iter().cloned().max_by(|a, b| a.0.total_cmp(&b.0)).unwrap_or((0.0, String::new()));
    let compared = errs.len();
    let mean_mm = errs.iter().map(|e| e.0).sum::<f32>() / compared.max(1) as f32;
    let (max_mm, worst) = errs.iter().cloned().max_by(|a, b| a.0.total_cmp(&b.0)).unwrap_or((0.0, String::new()));
    let a = &auto.rig.avatar;
    let skin = auto.located.points.skin.clone().unwrap();
    let jaw = pose_offset(a, &skin, 3, 512.0, known["2.1"]);
    let left = pose_offset(a, &skin, 19, 512.0, known["3.1"]);
    let right = pose_offset(a, &skin, 19, 512.0, known["3.2"]);
    Figures {
        mean_mm,
        max_mm,
        worst,
        compared,
        exact_mean_mm,
        exact_max_mm,
        exact_worst,
        jaw_drop_mm: -jaw.y * mm,
        roles: auto
            .located
            .points
            .parts
            .keys()
            .filter_map(|r| serde_json::to_value(r).ok().and_then(|v| v.as_str().map(str::to_string)))
            .collect(),
        left_lid_mm: -left.y * mm,
        right_lid_mm: right.length() * mm,
    }
}

fn check(seed: u64, named: bool) -> Figures {
    let head = cut(seed, named);
    let auto = rig_head(&head).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
    let f = measure(&head, &auto);
    println!(
        "seed {seed} named {named}: turn {:.1} deg, {} points, error mean {:.2} mm max {:.2} mm ({}), exact points mean {:.2} mm max {:.2} mm ({}), jaw 512 drops the chin {:.1} mm, close_t_l_eyelid 512 lowers 3.1 {:.1} mm, 3.2 moves {:.2} mm",
        auto.located.turn_deg, f.compared, f.mean_mm, f.max_mm, f.worst, f.exact_mean_mm, f.exact_max_mm, f.exact_worst, f.jaw_drop_mm, f.left_lid_mm, f.right_lid_mm
    );
    f
}

/// Stated bounds (millimetres on the real-size head): measured on seeds 1, 2, 10-17
/// (2026-12-22: mean 6.40-6.88, largest 28.2-29.4 at 5.1 / 5.2; exact points mean 4.60-5.16,
/// largest 12.1-13.3 at 2.1; lid 4.3-6.3 mm, chin 7.5-7.7 mm) plus a margin.
const MEAN_MM: f32 = 7.5;
const MAX_MM: f32 = 31.0;
const EXACT_MEAN_MM: f32 = 5.8;
const EXACT_MAX_MM: f32 = 14.5;
/// close_t_l_eyelid 512 (half closed) lowers the left upper lid middle at least this much,
/// and moves the right one less than [`RIGHT_LID_MM`].
const LEFT_LID_MM: f32 = 3.5;
const RIGHT_LID_MM: f32 = 0.2;
const JAW_MM: f32 = 6.0;

fn assert_figures(f: &Figures) {
    assert!(f.compared >= 55, "{} points compared", f.compared);
    assert!(f.mean_mm < MEAN_MM, "mean error {} mm", f.mean_mm);
    assert!(f.max_mm < MAX_MM, "largest error {} mm at {}", f.max_mm, f.worst);
    assert!(f.exact_mean_mm < EXACT_MEAN_MM, "exact points: mean error {} mm", f.exact_mean_mm);
    assert!(f.exact_max_mm < EXACT_MAX_MM, "exact points: largest error {} mm at {}", f.exact_max_mm, f.exact_worst);
    assert!(f.jaw_drop_mm > JAW_MM, "open_jaw drops the chin {} mm", f.jaw_drop_mm);
    assert!(f.left_lid_mm > LEFT_LID_MM, "close_t_l_eyelid lowers the left upper lid {} mm", f.left_lid_mm);
    assert!(f.right_lid_mm < RIGHT_LID_MM, "the right lid moves {} mm", f.right_lid_mm);
    for role in ["left_eye", "right_eye", "upper_teeth", "lower_teeth", "tongue"] {
        assert!(f.roles.iter().any(|r| r == role), "no {role} found: {:?}", f.roles);
    }
}

#[test]
fn a_named_head_turned_scaled_and_renumbered_is_rigged() {
    assert_figures(&check(1, true));
}

#[test]
fn one_unnamed_mesh_is_split_and_rigged() {
    assert_figures(&check(2, false));
}

#[test]
fn what_is_not_a_head_is_refused() {
    // A sphere: no face on its render.
    let mut obj = String::new();
    let (lat, lon) = (12, 24);
    for i in 0..=lat {
        for j in 0..lon {
            let (th, ph) =
                (std::f32::consts::PI * i as f32 / lat as f32, std::f32::consts::TAU * j as f32 / lon as f32);
            obj.push_str(&format!("v {} {} {}\n", th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin()));
        }
    }
    for i in 0..lat {
        for j in 0..lon {
            let v = |a: usize, b: usize| a * lon + (b % lon) + 1;
            obj.push_str(&format!("f {} {} {} {}\n", v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)));
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ball.obj");
    std::fs::write(&path, obj).unwrap();
    let geos = fba::rig::io::load_head(&path).unwrap();
    let err = auto_rig(geos, None, &EstimatorOptions::default()).err().expect("a sphere is refused");
    assert!(matches!(err, AutorigError::NotAHead(_)), "{err}");
    assert!(err.to_string().contains("not a head"), "{err}");
}

#[test]
#[ignore = "the benchmark figures: eight heads"]
fn figures_of_eight_heads() {
    let all: Vec<Figures> = (10..18).map(|s| check(s, s % 2 == 0)).collect();
    let mean = all.iter().map(|f| f.mean_mm).sum::<f32>() / all.len() as f32;
    let max = all.iter().map(|f| f.max_mm).fold(0.0, f32::max);
    println!("8 heads: mean error {mean:.2} mm, largest {max:.2} mm");
    for f in &all {
        assert_figures(f);
    }
}
