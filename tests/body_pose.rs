//! Body animation checked against the standard on the sample human (`samples/human.wrl`):
//! a BAP of pi/2 rad turns its joint's rigid part by 90 degrees about the axis the standard
//! gives it (`bap-semantics.md` §3, written out here, not taken from the code's table),
//! measured on the skinned vertices; a BAP left at 0 leaves its joint alone; the held body
//! streams of `tests/vectors/fba/bap/` play on the human.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::path::Path;
use std::sync::OnceLock;

use fba::animate::{BodyEngine, FapState, Options};
use fba::body::{body_from_scene, Body, Conventions};
use fba::face::{Avatar, Pose};
use glam::{Quat, Vec3};

const FILE: &str = "samples/human.wrl";
/// pi/2 in BAP units (1e-5 rad).
const QUARTER: i32 = 157_080;

fn human() -> &'static (Avatar, Body) {
    static H: OnceLock<(Avatar, Body)> = OnceLock::new();
    H.get_or_init(|| {
        let bytes = std::fs::read(FILE).unwrap();
        let scene = fba::vrml::parse(&bytes, FILE).unwrap();
        let avatar = fba::face::load::avatar_from_scene(&scene).unwrap();
        let body = body_from_scene(&scene).unwrap().expect("the human has a Humanoid");
        (avatar, body)
    })
}

fn pose(baps: &[(u16, i32)]) -> Pose {
    let (avatar, body) = human();
    let mut engine = BodyEngine::new(avatar, body.clone(), Conventions::default(), Options::default()).unwrap();
    let mut v = vec![0; 296];
    for &(n, x) in baps {
        v[usize::from(n) - 1] = x;
    }
    engine.update(&FapState::default(), &v).clone()
}

/// (instance, vertex) of the skin vertices that `joint` drives alone (weight 1).
fn rigid(joint: &str) -> Vec<(usize, usize)> {
    let (avatar, body) = human();
    let j = body.joint(joint).unwrap();
    // Concatenated skin index -> (geometry, vertex).
    let mut starts = Vec::new();
    let mut total = 0u32;
    for name in &body.skin {
        let g = avatar.geometries.iter().position(|g| &g.name == name).unwrap();
        starts.push((g, total));
        total += avatar.geometries[g].positions.len() as u32;
    }
    let mut count = std::collections::HashMap::new();
    for jt in &body.joints {
        for &i in &jt.skin_coord_index {
            *count.entry(i).or_insert(0) += 1;
        }
    }
    let jt = &body.joints[j];
    let mut out = Vec::new();
    for (&i, &w) in jt.skin_coord_index.iter().zip(&jt.skin_coord_weight) {
        if w < 0.9999 || count[&i] != 1 {
            continue;
        }
        let &(g, first) = starts.iter().rev().find(|(_, f)| *f <= i).unwrap();
        let inst = avatar.instances.iter().position(|x| x.geometry == g).unwrap();
        out.push((inst, (i - first) as usize));
    }
    assert!(out.len() >= 3, "{joint}: only {} rigid vertices", out.len());
    out
}

/// BAP `bap` at pi/2 turns the rigid vertices of `joint` by 90 degrees about `axis`
/// (right-hand rule) around the joint centre.
fn quarter_turn(bap: u16, joint: &str, axis: Vec3) {
    quarter_turn_of(bap, joint, joint, axis);
}

/// The same, measured on the rigid vertices of `part`, a joint at or below `joint` that the
/// BAP carries along rigidly (the spine's skin is blended, so its own vertices are not rigid).
fn quarter_turn_of(bap: u16, joint: &str, part: &str, axis: Vec3) {
    let (_, body) = human();
    let c = body.joints[body.joint(joint).unwrap()].center;
    let rest = pose(&[]);
    let moved = pose(&[(bap, QUARTER)]);
    let want = Quat::from_axis_angle(axis, std::f32::consts::FRAC_PI_2);
    let mut worst: f32 = 0.0;
    let mut angle_sum = 0.0;
    let vs = rigid(part);
    for &(i, v) in &vs {
        let a = rest.meshes[i].positions[v] - c;
        let b = moved.meshes[i].positions[v] - c;
        worst = worst.max((want * a - b).length());
        // The angle about the axis, from the projections on the plane normal to it.
        let (pa, pb) = (a - axis * a.dot(axis), b - axis * b.dot(axis));
        angle_sum += f64::from(pa.cross(pb).dot(axis).atan2(pa.dot(pb)).to_degrees());
    }
    let mean = angle_sum / vs.len() as f64;
    assert!(worst < 1e-4, "BAP {bap} on {joint}: a vertex is {worst} m off the quarter turn");
    assert!((mean - 90.0).abs() < 0.01, "BAP {bap} on {joint}: turned {mean} degrees about {axis}");
}

#[test]
fn shoulder_flexion_turns_the_upper_arm_a_quarter_about_minus_x() {
    quarter_turn(32, "l_shoulder", -Vec3::X);
    quarter_turn(33, "r_shoulder", -Vec3::X);
}

#[test]
fn shoulder_abduct_turns_about_z() {
    quarter_turn(34, "l_shoulder", Vec3::Z);
}

#[test]
fn elbow_flexion_turns_the_forearm_about_minus_x() {
    quarter_turn(38, "l_elbow", -Vec3::X);
}

#[test]
fn knee_and_hip_flexion_turn_about_minus_x() {
    quarter_turn(10, "l_knee", -Vec3::X);
    quarter_turn(5, "r_hip", -Vec3::X);
}

#[test]
fn spine_and_neck_tilt_about_minus_x_and_torsion_about_y() {
    quarter_turn_of(110, "vl1", "skullbase", -Vec3::X);
    quarter_turn_of(89, "vt6", "l_elbow", -Vec3::X);
    quarter_turn_of(62, "vc4", "skullbase", -Vec3::X);
    quarter_turn(49, "skullbase", Vec3::Y);
}

#[test]
fn body_turn_is_about_plus_y() {
    quarter_turn_of(184, "HumanoidRoot", "l_knee", Vec3::Y);
    quarter_turn_of(184, "HumanoidRoot", "skullbase", Vec3::Y);
}

#[test]
fn a_bap_left_at_zero_leaves_its_joint_alone() {
    let rest = pose(&[]);
    let arm = pose(&[(32, QUARTER)]);
    // The other arm, the legs and the head do not move.
    for joint in ["r_shoulder", "r_elbow", "l_knee", "r_knee", "skullbase"] {
        for (i, v) in rigid(joint) {
            assert_eq!(rest.meshes[i].positions[v], arm.meshes[i].positions[v], "{joint} moved");
        }
    }
    // All BAPs at 0: the face pose as it is.
    let (avatar, _) = human();
    let mut face = fba::animate::Engine::new(avatar).unwrap();
    let plain = face.update(&FapState::default()).clone();
    for (a, b) in rest.meshes.iter().zip(&plain.meshes) {
        assert_eq!(a.positions, b.positions);
    }
}

/// The face and body pose for FAP values `faps` and BAP values `baps`.
fn pose_with(faps: &[(u8, f64)], baps: &[(u16, i32)]) -> Pose {
    let (avatar, body) = human();
    let mut engine = BodyEngine::new(avatar, body.clone(), Conventions::default(), Options::default()).unwrap();
    assert!(engine.head_on_skeleton(), "the human's head FAPs should turn skullbase");
    let mut state = FapState::default();
    for &(f, v) in faps {
        state.set(f, v);
    }
    let mut v = vec![0; 296];
    for &(n, x) in baps {
        v[usize::from(n) - 1] = x;
    }
    engine.update(&state, &v).clone()
}

/// FAPs 48-50 on a body turn skullbase, as BAPs 48-50 do: head pitch (rotationDef +x in the
/// file) is skullbase_tilt (-x) negated, yaw (+y) is skullbase_torsion (+y), roll (+z) is
/// skullbase_roll (+z). The body stays where it is; the eyes go with the head.
#[test]
fn head_faps_turn_skullbase_and_leave_the_body() {
    let (avatar, _) = human();
    let rest = pose_with(&[], &[]);
    for (fap, bap, sign) in [(48u8, 50u16, -1), (49, 49, 1), (50, 48, 1)] {
        let by_fap = pose_with(&[(fap, 20_000.0)], &[]);
        let by_bap = pose_with(&[], &[(bap, sign * 20_000)]);
        let mut head_moved: f32 = 0.0;
        for (i, v) in rigid("skullbase") {
            let (a, b) = (by_fap.meshes[i].positions[v], by_bap.meshes[i].positions[v]);
            assert!((a - b).length() < 1e-5, "FAP {fap} vs BAP {bap}: {a} against {b}");
            head_moved = head_moved.max((a - rest.meshes[i].positions[v]).length());
        }
        // 0.2 rad about a centre some 5-15 cm from the head's vertices.
        assert!(head_moved > 0.01, "FAP {fap}: the head moved only {head_moved} m");
        for joint in ["l_ankle", "r_elbow", "l_knee", "r_shoulder"] {
            for (i, v) in rigid(joint) {
                let d = (by_fap.meshes[i].positions[v] - rest.meshes[i].positions[v]).length();
                assert!(d < 1e-6, "FAP {fap} moved {joint} by {d} m");
            }
        }
        // The pupils go with the head (the eye Transforms sit inside the handed-off one).
        for name in ["l_pupil", "r_pupil"] {
            let i = avatar.instances.iter().position(|x| avatar.geometries[x.geometry].name == name).unwrap();
            let centre =
                |p: &Pose| p.meshes[i].positions.iter().copied().sum::<Vec3>() / p.meshes[i].positions.len() as f32;
            let d = (centre(&by_fap) - centre(&by_bap)).length();
            assert!(d < 1e-5, "FAP {fap}: {name} is {d} m from where BAP {bap} puts it");
        }
    }
}

#[test]
fn the_held_body_streams_play_on_the_human() {
    let (avatar, body) = human();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vectors/fba/bap");
    let mut played = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().and_then(|x| x.to_str()) != Some("fba") {
            continue;
        }
        let out = fba::bitstream::decode(&std::fs::read(&p).unwrap(), &fba::bitstream::DecoderOptions::default());
        assert!(out.error.is_none(), "{}: {:?}", p.display(), out.error);
        assert!(!out.body.frames.is_empty(), "{}", p.display());
        let mut engine = BodyEngine::new(avatar, body.clone(), Conventions::default(), Options::default()).unwrap();
        let track = fba::body::BapTrack::new(&out.body).unwrap();
        let mut values = Vec::new();
        let mut moved_any = false;
        let rest = pose(&[]);
        for &t in track.times() {
            track.sample(t, true, &mut values);
            let p = engine.update(&FapState::default(), &values);
            assert!(p.meshes.iter().flat_map(|m| &m.positions).all(|v| v.is_finite()), "{}", p.meshes.len());
            moved_any |= p.meshes[0].positions != rest.meshes[0].positions;
        }
        assert!(moved_any, "{}: the body never moved", p.display());
        played += 1;
    }
    assert_eq!(played, 4, "the four body vectors");
}

/// Memory of the body part of the engine on the human: the skin binding, the skeleton's
/// buffers and the skinned pose, after a frame that moves every joint, against the avatar's
/// vertex data (positions + normals, 24 bytes a vertex). The skinned pose is that much by
/// itself; the binding is a fixed row of 4 joints (u16) + 4 weights (f32) + a count (u8).
#[test]
fn body_memory_against_the_vertex_data() {
    let (avatar, body) = human();
    let mut engine = BodyEngine::new(avatar, body.clone(), Conventions::default(), Options::default()).unwrap();
    let values: Vec<i32> = (1..=296).map(|n: i32| if n <= 180 { (n * 37 % 4000) - 2000 } else { 0 }).collect();
    engine.update(&FapState::default(), &values);
    let vertices: usize = avatar.instances.iter().map(|i| avatar.geometries[i.geometry].positions.len()).sum();
    let vertex_data = vertices * 2 * std::mem::size_of::<Vec3>();
    let held = engine.body_held_bytes();
    let skin = engine.skin().held_bytes();
    let ratio = held as f64 / vertex_data as f64;
    let mut rows = [0usize; 10];
    for (i, inst) in avatar.instances.iter().enumerate() {
        for v in 0..avatar.geometries[inst.geometry].positions.len() {
            let n = engine.skin().influences(i, v).map_or(0, |(j, _)| j.len());
            rows[n.min(9)] += 1;
        }
    }
    eprintln!("vertices by influence count 0..=9+: {rows:?}");
    eprintln!(
        "human: {vertices} vertices, vertex data {vertex_data} B; body part of the engine {held} B = {ratio:.3}x \
         ({:.1} B/vertex; skin binding {skin} B = {:.1} B/vertex)",
        held as f64 / vertices as f64,
        skin as f64 / vertices as f64
    );
    // The skinned pose (1x) + the binding: 25 B a vertex, and a vertex of k > 4 influences
    // 8 + 6k more (9 % of the human's vertices): 1.21x measured; + joints and headers: 2.25x.
    assert!(skin as f64 / vertices as f64 <= 29.5, "{skin}");
    assert!(ratio < 2.3, "{ratio}");
}
