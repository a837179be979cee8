//! Body export and the body in the sample file: the Humanoid written and read back
//! unchanged, the skinned glTF (joints named by H-Anim, the rotation channel of a joint equal
//! to the BAP's angle about the standard's axis, clean in the Khronos validator), the VRML
//! export with OrientationInterpolators read by `tovrmlx3d`, and `fba play` / `fba render`
//! with BAPs.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use fba::bap::{BapFrame, BapSequence};
use fba::body::{body_from_scene, Body};
use fba::face::Avatar;
use glam::{Quat, Vec3};
use serde_json::Value;

const FILE: &str = "samples/human.wrl";

fn human() -> &'static (Avatar, Body) {
    static H: OnceLock<(Avatar, Body)> = OnceLock::new();
    H.get_or_init(|| {
        let bytes = std::fs::read(FILE).unwrap();
        let scene = fba::vrml::parse(&bytes, FILE).unwrap();
        (fba::face::load::avatar_from_scene(&scene).unwrap(), body_from_scene(&scene).unwrap().unwrap())
    })
}

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_fba"))
}

/// BAP 32 (l_shoulder_flexion) ramping 0 -> pi/2 over `n` frames at 25 fps.
fn ramp(n: u32) -> BapSequence {
    let mut seq = BapSequence::new("ramp", 25.0);
    for k in 0..n {
        let mut f = BapFrame::new(k);
        f.set(32, (157_080.0 * f64::from(k) / f64::from(n - 1)).round() as i32);
        f.set(38, 50_000);
        seq.frames.push(f);
    }
    seq
}

fn parse_glb(bytes: &[u8]) -> (Value, Vec<u8>) {
    let word = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap()) as usize;
    assert_eq!(&bytes[0..4], b"glTF");
    let json_len = word(12);
    let json: Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    let at = 20 + json_len;
    (json, bytes[at + 8..at + 8 + word(at)].to_vec())
}

fn floats(json: &Value, bin: &[u8], accessor: usize) -> Vec<f32> {
    let a = &json["accessors"][accessor];
    let view = &json["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
    let start = view["byteOffset"].as_u64().unwrap() as usize;
    let len = view["byteLength"].as_u64().unwrap() as usize;
    bin[start..start + len].chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap())).collect()
}

#[test]
fn the_humanoid_reads_back_as_written() {
    let (_, body) = human();
    assert!(body.joints.len() > 80, "{} joints", body.joints.len());
    for name in [
        "HumanoidRoot",
        "sacroiliac",
        "l_hip",
        "l_knee",
        "l_ankle",
        "vl5",
        "vc7",
        "skullbase",
        "l_shoulder",
        "l_elbow",
        "l_wrist",
        "r_index3",
    ] {
        assert!(body.joint(name).is_some(), "{name} missing");
    }
    // Written again and parsed, the same body.
    let scene = fba::face::write::avatar_to_scene(&human().0);
    let scene = fba::body::write::with_humanoid(scene, body).unwrap();
    let text = fba::vrml::write(&scene);
    let back = body_from_scene(&fba::vrml::parse(text.as_bytes(), "again.wrl").unwrap()).unwrap().unwrap();
    assert_eq!(&back, body);
    // Every skin vertex has weights summing to 1 (rounded to 1e-4 per weight).
    let total: usize =
        body.skin.iter().map(|n| human().0.geometries.iter().find(|g| &g.name == n).unwrap().positions.len()).sum();
    let mut sum = vec![0.0f32; total];
    for j in &body.joints {
        for (&i, &w) in j.skin_coord_index.iter().zip(&j.skin_coord_weight) {
            sum[i as usize] += w;
        }
    }
    assert!(
        sum.iter().all(|s| (s - 1.0).abs() < 2e-3),
        "weights off 1: {:?}",
        sum.iter().find(|s| (*s - 1.0).abs() >= 2e-3)
    );
}

#[test]
fn skinned_gltf_has_h_anim_joints_and_the_stream_s_angles() {
    let (avatar, body) = human();
    let dir = tempfile::tempdir().unwrap();
    let bap = dir.path().join("ramp.bap");
    fba::bap::file::write_bap_file(&bap, &ramp(11)).unwrap();
    let glb = dir.path().join("ramp.glb");
    let out = Command::new(bin()).args(["export", FILE]).arg(&bap).arg("-o").arg(&glb).arg("-q").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (json, data) = parse_glb(&std::fs::read(&glb).unwrap());
    let nodes = json["nodes"].as_array().unwrap();
    let shoulder = nodes.iter().position(|n| n["name"] == "l_shoulder").expect("a node named l_shoulder");
    assert_eq!(json["skins"][0]["joints"].as_array().unwrap().len(), body.joints.len());
    let anim = &json["animations"][0];
    let ch = anim["channels"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["target"]["node"].as_u64() == Some(shoulder as u64) && c["target"]["path"] == "rotation")
        .expect("a rotation channel on l_shoulder");
    let sampler = &anim["samplers"][ch["sampler"].as_u64().unwrap() as usize];
    let q = floats(&json, &data, sampler["output"].as_u64().unwrap() as usize);
    let last = Quat::from_xyzw(q[q.len() - 4], q[q.len() - 3], q[q.len() - 2], q[q.len() - 1]);
    // pi/2 about -X, the standard's axis of l_shoulder_flexion.
    let want = Quat::from_axis_angle(-Vec3::X, std::f32::consts::FRAC_PI_2);
    assert!(last.abs_diff_eq(want, 1e-5) || last.abs_diff_eq(-want, 1e-5), "{last} vs {want}");
    let first = Quat::from_xyzw(q[0], q[1], q[2], q[3]);
    assert!(first.abs_diff_eq(Quat::IDENTITY, 1e-6), "{first}");
    // Joints no BAP moves have no channel.
    let knee = nodes.iter().position(|n| n["name"] == "l_knee").unwrap();
    assert!(anim["channels"].as_array().unwrap().iter().all(|c| c["target"]["node"].as_u64() != Some(knee as u64)));
    let _ = avatar;
    validate(&glb);
}

fn validate(glb: &Path) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(".ci/node");
    if !common::require_tool(common::runs("node"), "node", "apt-get install nodejs npm") {
        return;
    }
    if !common::require_tool(
        dir.join("node_modules/gltf-validator").is_dir(),
        "gltf-validator",
        "npm ci --prefix .ci/node",
    ) {
        return;
    }
    let out = Command::new("node").arg(dir.join("validate-gltf.js")).arg(glb).output().unwrap();
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "validator: {report} {}", String::from_utf8_lossy(&out.stderr));
    let issues: Value = serde_json::from_str(report.trim()).unwrap();
    assert_eq!(issues["numErrors"].as_u64(), Some(0), "{report}");
    assert_eq!(issues["numWarnings"].as_u64(), Some(0), "{report}");
}

#[test]
fn vrml_export_has_interpolators_on_the_joints() {
    let dir = tempfile::tempdir().unwrap();
    let bap = dir.path().join("ramp.bap");
    fba::bap::file::write_bap_file(&bap, &ramp(6)).unwrap();
    let wrl = dir.path().join("ramp.wrl");
    let out = Command::new(bin()).args(["export", FILE]).arg(&bap).arg("-o").arg(&wrl).arg("-q").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&wrl).unwrap();
    assert!(text.contains("DEF hanim_l_shoulder_rot OrientationInterpolator"), "no interpolator");
    assert!(text.contains("TO hanim_l_shoulder.set_rotation"), "no route");
    let scene = fba::vrml::parse(text.as_bytes(), "ramp.wrl").unwrap();
    let body = body_from_scene(&scene).unwrap().unwrap();
    assert_eq!(body.joints.len(), human().1.joints.len());
    if common::require_tool(common::runs("tovrmlx3d"), "tovrmlx3d", "apt-get install view3dscene") {
        let out = Command::new("tovrmlx3d").arg(&wrl).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.trim().is_empty(), "tovrmlx3d: {err}");
    }
}

#[test]
fn play_and_render_take_bap_streams() {
    let dir = tempfile::tempdir().unwrap();
    let stream = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vectors/fba/bap/wave_fq2_bq5_ip7.fba");
    let gif = dir.path().join("wave.gif");
    let out = Command::new(bin())
        .args(["play", FILE])
        .arg(&stream)
        .arg("-o")
        .arg(&gif)
        .args(["--size", "80x60", "--supersample", "1", "--fps", "5", "-q"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(std::fs::metadata(&gif).unwrap().len() > 100);
    let png = dir.path().join("arm.png");
    let out = Command::new(bin())
        .args(["render", FILE, "--bap", "l_shoulder_flexion=157080", "--size", "80x60", "--supersample", "1", "-o"])
        .arg(&png)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let img = image::open(&png).unwrap().to_rgb8();
    let rest = dir.path().join("rest.png");
    let out = Command::new(bin())
        .args(["render", FILE, "--framing", "body", "--size", "80x60", "--supersample", "1", "-o"])
        .arg(&rest)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_ne!(img, image::open(&rest).unwrap().to_rgb8(), "the raised arm changes the picture");
}

/// FAP 50 head_roll ramping 0 -> 20000 (0.2 rad) over `n` frames at 25 fps, nothing else.
fn head_roll(n: u32) -> fba::fap::FapSequence {
    let mut seq = fba::fap::FapSequence::new("roll", 25.0);
    for k in 0..n {
        let mut f = fba::fap::FapFrame::new(k);
        f.set(50, (20000 * k / (n - 1)) as i32);
        seq.frames.push(f);
    }
    seq
}

#[test]
fn face_stream_on_a_body_turns_the_head_on_the_neck_in_the_vrml_export() {
    let (avatar, body) = human();
    let seq = head_roll(5);
    let baps = BapSequence::new("none", 25.0);
    let stream = fba::render::play_body::BodyStream::face_only(body, &seq, &baps, Default::default());
    let frames =
        fba::render::play_body::body_frames(avatar, &stream, None, fba::animate::Interpolation::Linear, &mut |_, _| {})
            .unwrap();
    let poses = frames.into_skinned_poses();
    // The skinned poses are what the player draws: the body engine's own output, frame by frame.
    let mut engine =
        fba::animate::BodyEngine::new(avatar, body.clone(), Default::default(), fba::animate::Options::default())
            .unwrap();
    let clock = fba::render::play_body::BodyClock::new(&engine, &stream, None).unwrap();
    let mut values = Vec::new();
    for (t, timed) in clock.times().into_iter().zip(&poses) {
        let drawn = clock.pose(&mut engine, t, fba::animate::Interpolation::Linear, &mut values);
        assert_eq!(drawn, &timed.pose, "t = {t}");
    }
    assert_eq!(poses.len(), 5);
    let (first, last) = (&poses[0].pose, &poses[4].pose);
    let ys = first.meshes.iter().flat_map(|m| m.positions.iter().map(|p| p.y));
    let (lo, hi) = ys.fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), y| (a.min(y), b.max(y)));
    let (mut legs, mut crown) = (0.0f32, f32::INFINITY);
    for (a, b) in first.meshes.iter().zip(&last.meshes) {
        for (p, q) in a.positions.iter().zip(&b.positions) {
            let d = (*p - *q).length();
            if p.y < lo + 0.4 * (hi - lo) {
                legs = legs.max(d);
            }
            if p.y > hi - 0.03 * (hi - lo) {
                crown = crown.min(d);
            }
        }
    }
    // The legs stay (they did not when the face export's HEAD Transform turned the whole skin);
    // the crown, about 0.2 m above skullbase, moves by about 0.2 rad x that.
    assert!(legs < 1e-5, "the legs moved by {legs}");
    assert!(crown > 0.01, "the crown moved only {crown}");
    // The CLI writes that export, and view3dscene reads it.
    let dir = tempfile::tempdir().unwrap();
    let fap = dir.path().join("roll.fap");
    fba::fap::file::write_fap_file(&fap, &seq).unwrap();
    let wrl = dir.path().join("roll.wrl");
    let out = Command::new(bin()).args(["export", FILE]).arg(&fap).arg("-o").arg(&wrl).arg("-q").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    if common::require_tool(common::runs("tovrmlx3d"), "tovrmlx3d", "apt-get install view3dscene") {
        let out = Command::new("tovrmlx3d").arg(&wrl).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
}
