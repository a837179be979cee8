//! glTF export: structure checks on the GLB, and the Khronos glTF validator (npm package
//! `gltf-validator`, installed by `npm ci --prefix .ci/node`) run through node when both are
//! there; a missing one fails the test unless `FBA_ALLOW_MISSING_TOOLS=1`.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use fba::export::gltf::{glb_bytes, write_glb, EmbeddedImage, GltfOptions, TimedPose};
use fba::face::{vertex_normals, Avatar};
use fba::render::{neutral_pose, synthetic};
use serde_json::Value;

/// The synthetic face with the mouth opening and closing over `n` frames at 25 fps.
fn talking(avatar: &Avatar, n: usize) -> Vec<TimedPose> {
    let neutral = neutral_pose(avatar);
    (0..n)
        .map(|i| {
            let mut pose = neutral.clone();
            let open = (i as f32 / n as f32 * std::f32::consts::TAU).sin().abs() * 0.2;
            let mouth = &mut pose.meshes[3];
            let cy = mouth.positions.iter().map(|p| p.y).sum::<f32>() / mouth.positions.len() as f32;
            for p in mouth.positions.iter_mut().filter(|p| p.y < cy) {
                p.y -= open;
            }
            mouth.normals = vertex_normals(&mouth.positions, &avatar.geometries[3].triangles);
            TimedPose { time: i as f32 / 25.0, pose }
        })
        .collect()
}

fn parse_glb(bytes: &[u8]) -> (Value, Vec<u8>) {
    let word = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap()) as usize;
    assert_eq!(&bytes[0..4], b"glTF");
    assert_eq!(word(4), 2);
    assert_eq!(word(8), bytes.len());
    let json_len = word(12);
    assert_eq!(&bytes[16..20], b"JSON");
    assert_eq!(json_len % 4, 0);
    let json: Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    let bin_at = 20 + json_len;
    let bin_len = word(bin_at);
    assert_eq!(&bytes[bin_at + 4..bin_at + 8], b"BIN\0");
    (json, bytes[bin_at + 8..bin_at + 8 + bin_len].to_vec())
}

#[test]
fn glb_structure_morph_targets_and_animation() {
    let avatar = synthetic::avatar(&synthetic::Options::default());
    let neutral = neutral_pose(&avatar);
    let frames = talking(&avatar, 50);
    let opts = GltfOptions { max_targets: 12, ..GltfOptions::default() };
    let bytes = glb_bytes(&avatar, &neutral, &frames, &[], &opts).unwrap();
    let (json, bin) = parse_glb(&bytes);
    assert_eq!(json["buffers"][0]["byteLength"].as_u64().unwrap() as usize, bin.len());
    let meshes = json["meshes"].as_array().unwrap();
    assert_eq!(meshes.len(), 4);
    // Only the mouth moves, so only it has targets; the keyframe count respects the cap.
    let with_targets: Vec<_> = meshes.iter().filter(|m| m["primitives"][0].get("targets").is_some()).collect();
    assert_eq!(with_targets.len(), 1);
    let targets = with_targets[0]["primitives"][0]["targets"].as_array().unwrap();
    assert!(targets.len() >= 3 && targets.len() <= 12, "{} targets", targets.len());
    let anim = &json["animations"][0];
    let input = &json["accessors"][anim["samplers"][0]["input"].as_u64().unwrap() as usize];
    let output = &json["accessors"][anim["samplers"][0]["output"].as_u64().unwrap() as usize];
    assert_eq!(input["count"].as_u64().unwrap() as usize, targets.len());
    assert_eq!(output["count"].as_u64().unwrap() as usize, targets.len() * targets.len());
    assert_eq!(input["min"][0].as_f64().unwrap(), 0.0);
    assert!((input["max"][0].as_f64().unwrap() - 49.0 / 25.0).abs() < 1e-6);
    // Sparse targets store only the mouth's lower vertices (4 of 8).
    let t0 = &json["accessors"][targets[1]["POSITION"].as_u64().unwrap() as usize];
    assert_eq!(t0["sparse"]["count"].as_u64(), Some(4));
    // The whole thing stays small: far below one dense copy per frame.
    assert!(bytes.len() < 200_000, "{} bytes", bytes.len());
}

#[test]
fn rejects_non_increasing_times() {
    let avatar = synthetic::avatar(&synthetic::Options::default());
    let neutral = neutral_pose(&avatar);
    let mut frames = talking(&avatar, 3);
    frames[2].time = frames[1].time;
    assert!(glb_bytes(&avatar, &neutral, &frames, &[], &GltfOptions::default()).is_err());
}

fn validator_script() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(".ci/node");
    if !common::require_tool(common::runs("node"), "node", "apt-get install nodejs npm") {
        return None;
    }
    let installed = dir.join("node_modules/gltf-validator").is_dir();
    if !common::require_tool(installed, "gltf-validator", "npm ci --prefix .ci/node") {
        return None;
    }
    Some(dir.join("validate-gltf.js"))
}

fn validate(script: &Path, glb: &Path) {
    let out = Command::new("node").arg(script).arg(glb).output().unwrap();
    let report = String::from_utf8_lossy(&out.stdout);
    eprintln!("{}: {report}", glb.display());
    assert!(
        out.status.success(),
        "glTF validator found errors in {}: {report} {}",
        glb.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let issues: Value = serde_json::from_str(report.trim()).unwrap();
    assert_eq!(issues["numErrors"].as_u64(), Some(0));
}

#[test]
fn khronos_validator_accepts_our_glb() {
    let Some(script) = validator_script() else { return };
    let dir = tempfile::tempdir().unwrap();
    let avatar = synthetic::avatar(&synthetic::Options::default());
    let neutral = neutral_pose(&avatar);

    // Animated, untextured.
    let path = dir.path().join("talking.glb");
    write_glb(&path, &avatar, &neutral, &talking(&avatar, 40), &[], &GltfOptions::default()).unwrap();
    validate(&script, &path);

    // Textured head (embedded PNG, unwrapped per-corner UVs), static.
    let tex = synthetic::Options { head_uvs: true, ..Default::default() };
    let avatar = synthetic::avatar(&tex);
    let neutral = neutral_pose(&avatar);
    let png = dir.path().join("skin.png");
    image::RgbImage::from_fn(16, 16, |x, y| image::Rgb([(x * 16) as u8, (y * 16) as u8, 128])).save(&png).unwrap();
    let images = vec![EmbeddedImage::from_file(&png).unwrap(), None, None, None];
    let path = dir.path().join("textured.glb");
    write_glb(&path, &avatar, &neutral, &talking(&avatar, 5), &images, &GltfOptions::default()).unwrap();
    validate(&script, &path);

    // No animation at all.
    let path = dir.path().join("still.glb");
    write_glb(&path, &avatar, &neutral, &[], &images, &GltfOptions::default()).unwrap();
    validate(&script, &path);
}
