//! Exports of a mesh under a mirroring Transform (`scale -1 1 1`). Every exporter bakes
//! world-space positions, where a mirror turns the geometry's counter-clockwise triangles
//! clockwise; the glTF, the VRML animation and the posed OBJ must each turn them back, so that
//! every triangle of a closed convex solid faces away from its centre, as in the original.

use std::path::Path;

use fba::export::gltf::{glb_bytes, GltfOptions, TimedPose};
use fba::export::vrml_anim::{write_vrml_animation, VrmlAnimOptions};
use fba::face::Avatar;
use fba::render::neutral_pose;
use glam::Vec3;
use serde_json::Value;

/// A tetrahedron with outward counter-clockwise faces, shown once as is and once mirrored
/// (moved aside so the two do not overlap).
const TWO_TETRAHEDRA: &str = r#"#VRML V2.0 utf8
DEF Plain Transform { translation -2 0 0 children [
  Shape { geometry IndexedFaceSet {
    coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0, 0 0 1 ] }
    coordIndex [ 0 2 1 -1, 0 1 3 -1, 0 3 2 -1, 1 2 3 -1 ]
  } }
] }
DEF Mirrored Transform { translation 2 0 0 scale -1 1 1 children [
  Shape { geometry IndexedFaceSet {
    coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0, 0 0 1 ] }
    coordIndex [ 0 2 1 -1, 0 1 3 -1, 0 3 2 -1, 1 2 3 -1 ]
  } }
] }
"#;

fn avatar(dir: &Path) -> Avatar {
    let path = dir.join("two.wrl");
    std::fs::write(&path, TWO_TETRAHEDRA).unwrap();
    Avatar::load(&path).unwrap()
}

/// How many triangles face away from the centre of their convex solid (world space).
fn outward(positions: &[Vec3], triangles: &[[u32; 3]]) -> usize {
    let centre = positions.iter().copied().sum::<Vec3>() / positions.len() as f32;
    triangles
        .iter()
        .filter(|t| {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            (b - a).cross(c - a).dot((a + b + c) / 3.0 - centre) > 0.0
        })
        .count()
}

#[test]
fn the_avatar_knows_which_instance_is_mirrored() {
    let dir = tempfile::tempdir().unwrap();
    let avatar = avatar(dir.path());
    assert_eq!(avatar.instances.len(), 2);
    assert!(!avatar.instance_is_mirrored(0));
    assert!(avatar.instance_is_mirrored(1));
    assert!(!avatar.instance_is_mirrored(2), "an instance that does not exist is not mirrored");
    // The premise: in world space the mirrored copy's geometry triangles all face inwards.
    let pose = neutral_pose(&avatar);
    let tris = &avatar.geometries[pose.meshes[1].geometry].triangles;
    assert_eq!(outward(&pose.meshes[1].positions, tris), 0);
    assert_eq!(outward(&pose.meshes[0].positions, &avatar.geometries[pose.meshes[0].geometry].triangles), 4);
}

fn accessor_bytes<'a>(json: &Value, bin: &'a [u8], accessor: u64) -> &'a [u8] {
    let acc = &json["accessors"][accessor as usize];
    let view = &json["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
    let start = view["byteOffset"].as_u64().unwrap_or(0) as usize + acc["byteOffset"].as_u64().unwrap_or(0) as usize;
    &bin[start..start + view["byteLength"].as_u64().unwrap() as usize]
}

fn floats(bytes: &[u8]) -> Vec<f32> {
    bytes.chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().unwrap())).collect()
}

#[test]
fn gltf_triangles_of_a_mirrored_instance_face_outwards() {
    let dir = tempfile::tempdir().unwrap();
    let avatar = avatar(dir.path());
    let neutral = neutral_pose(&avatar);
    let frames = vec![TimedPose { time: 0.0, pose: neutral.clone() }];
    let bytes = glb_bytes(&avatar, &neutral, &frames, &[], &GltfOptions::default()).unwrap();
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let json: Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    let bin = &bytes[20 + json_len + 8..];
    let meshes = json["meshes"].as_array().unwrap();
    assert_eq!(meshes.len(), 2);
    for mesh in meshes {
        let prim = &mesh["primitives"][0];
        let pos: Vec<Vec3> = floats(accessor_bytes(&json, bin, prim["attributes"]["POSITION"].as_u64().unwrap()))
            .chunks_exact(3)
            .map(Vec3::from_slice)
            .collect();
        let idx: Vec<u32> = accessor_bytes(&json, bin, prim["indices"].as_u64().unwrap())
            .chunks_exact(4)
            .map(|b| u32::from_le_bytes(b.try_into().unwrap()))
            .collect();
        let tris: Vec<[u32; 3]> = idx.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
        assert_eq!(tris.len(), 4);
        assert_eq!(outward(&pos, &tris), 4, "{}: every glTF triangle must face outwards", mesh["name"]);
    }
}

#[test]
fn vrml_animation_of_a_mirrored_instance_loads_back_facing_outwards() {
    let dir = tempfile::tempdir().unwrap();
    let avatar = avatar(dir.path());
    let neutral = neutral_pose(&avatar);
    let frames = vec![TimedPose { time: 0.0, pose: neutral.clone() }, TimedPose { time: 1.0, pose: neutral.clone() }];
    let path = dir.path().join("anim.wrl");
    write_vrml_animation(&path, &avatar, &neutral, &frames, &VrmlAnimOptions::default()).unwrap();
    // Loading applies `ccw FALSE` (the loader keeps every triangle counter-clockwise); the
    // baked file has no mirroring transform left.
    let back = Avatar::load(&path).unwrap();
    assert_eq!(back.instances.len(), 2);
    for (i, instance) in back.instances.iter().enumerate() {
        assert!(!back.instance_is_mirrored(i));
        let g = &back.geometries[instance.geometry];
        assert_eq!(outward(&g.positions, &g.triangles), 4, "mesh {i} of the baked animation");
    }
}

#[test]
fn posed_obj_of_a_mirrored_instance_faces_outwards() {
    let dir = tempfile::tempdir().unwrap();
    avatar(dir.path());
    let out = dir.path().join("posed.obj");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_fba"))
        .args(["deform", dir.path().join("two.wrl").to_str().unwrap(), "--fap", "3=100", "-o", out.to_str().unwrap()])
        .status()
        .unwrap();
    assert!(status.success());
    let text = std::fs::read_to_string(&out).unwrap();
    // Both objects share one `v` numbering in the file; split the faces per object.
    let mut positions = Vec::new();
    let mut objects: Vec<Vec<[u32; 3]>> = Vec::new();
    for line in text.lines() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("o") => objects.push(Vec::new()),
            Some("v") => positions.push(Vec3::from_slice(&words.map(|w| w.parse().unwrap()).collect::<Vec<f32>>())),
            Some("f") => {
                let c: Vec<u32> = words.map(|w| w.split('/').next().unwrap().parse::<u32>().unwrap() - 1).collect();
                objects.last_mut().unwrap().push([c[0], c[1], c[2]]);
            }
            _ => {}
        }
    }
    assert_eq!(objects.len(), 2);
    for (i, tris) in objects.iter().enumerate() {
        let lo = *tris.iter().flatten().min().unwrap();
        let own: Vec<Vec3> = positions[lo as usize..lo as usize + 4].to_vec();
        let local: Vec<[u32; 3]> = tris.iter().map(|t| t.map(|c| c - lo)).collect();
        assert_eq!(outward(&own, &local), 4, "object {i} of the OBJ");
    }
}

#[test]
fn engine_normals_of_a_mirrored_instance_point_outwards() {
    let dir = tempfile::tempdir().unwrap();
    let avatar = avatar(dir.path());
    let mut engine = fba::animate::Engine::new(&avatar).unwrap();
    let pose = engine.pose(&fba::fap::FapFrame::new(0));
    for mesh in &pose.meshes {
        let centre = mesh.positions.iter().copied().sum::<Vec3>() / mesh.positions.len() as f32;
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            assert!(n.dot(*p - centre) > 0.0, "instance {}: normal {n} at {p} points inwards", mesh.instance);
        }
    }
}
