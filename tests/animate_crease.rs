//! creaseAngle: per-corner normals from `Engine::corner_normals`.

use std::path::Path;

use fba::animate::{Engine, FapState};
use fba::face::{Avatar, FaceDefMesh, FaceDefTable, Geometry, Material, MeshInstance};
use fba::fap::{FapFrame, Fapu};
use glam::Vec3;

/// Two unit-area triangles folded 90 degrees along the x axis (the ridge v0-v1): A lies in
/// z = 0 facing +z, B in y = 0 facing -y. FAP 3 lifts v2 (A's apex) along +z.
fn roof(crease_angle: f32) -> Avatar {
    let g = Geometry {
        name: "roof".into(),
        coord_def: None,
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(0.5, 2.0, 0.0), Vec3::new(0.5, 0.0, -2.0)],
        triangles: vec![[0, 1, 2], [1, 0, 3]],
        corner_uvs: None,
        normals: None,
        crease_angle,
        solid: true,
        material: Material::default(),
    };
    let lift = FaceDefTable {
        fap_id: 3,
        high_level_select: 0,
        meshes: vec![FaceDefMesh {
            geometry: 0,
            interval_borders: vec![0, 1000],
            coord_index: vec![2],
            displacements: vec![Vec3::new(0.0, 0.0, 0.001)],
        }],
        transforms: vec![],
    };
    Avatar {
        geometries: vec![g],
        transforms: vec![],
        instances: vec![MeshInstance { geometry: 0, parent: None }],
        feature_points: vec![None; 84],
        tables: vec![lift],
        fit: None,
        fapu: Some(Fapu { irisd: 1.0, es: 1.0, ens: 1.0, mns: 1.0, mw: 1.0, au: 1e-5 }),
    }
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-5
}

fn corners(avatar: &Avatar, frame: &FapFrame) -> Vec<[Vec3; 3]> {
    let mut engine = Engine::new(avatar).unwrap();
    engine.pose(frame);
    let mut out = Vec::new();
    engine.corner_normals(0, &mut out).unwrap();
    out
}

#[test]
fn below_the_crease_angle_faces_are_faceted_above_smooth() {
    let up = Vec3::Z;
    let front = Vec3::NEG_Y;
    for angle in [0.0, 1.0, 1.5] {
        let c = corners(&roof(angle), &FapFrame::new(0));
        assert!(c[0].iter().all(|&n| close(n, up)), "crease {angle}: {:?}", c[0]);
        assert!(c[1].iter().all(|&n| close(n, front)), "crease {angle}: {:?}", c[1]);
    }
    let c = corners(&roof(2.0), &FapFrame::new(0));
    let ridge = (up + front).normalize();
    // Ridge corners (v0, v1 in both triangles) are smoothed; the apexes keep their face's.
    assert!(close(c[0][0], ridge) && close(c[0][1], ridge) && close(c[1][0], ridge) && close(c[1][1], ridge));
    assert!(close(c[0][2], up) && close(c[1][2], front));
    // The per-vertex pose normals are the smooth ones whatever the crease angle.
    let mut engine = Engine::new(&roof(0.0)).unwrap();
    let pose = engine.pose(&FapFrame::new(0));
    assert!(close(pose.meshes[0].normals[0], ridge));
}

#[test]
fn corner_normals_follow_the_deformation_with_the_neutral_classification() {
    let mut f = FapFrame::new(0);
    f.set(3, 1000); // v2 up by 1: A tilts towards -y
    let tilted = (Vec3::X).cross(Vec3::new(0.5, 2.0, 1.0)).normalize();
    let c = corners(&roof(0.5), &f);
    assert!(c[0].iter().all(|&n| close(n, tilted)), "{:?} vs {tilted}", c[0]);
    assert!(c[1].iter().all(|&n| close(n, Vec3::NEG_Y)));
    let smooth = corners(&roof(2.0), &f);
    // Area-weighted sum of the two current face normals at the ridge.
    let a = Vec3::X.cross(Vec3::new(0.5, 2.0, 1.0));
    let b = Vec3::NEG_X.cross(Vec3::new(-0.5, 0.0, -2.0));
    assert!(close(smooth[0][0], (a + b).normalize()), "{} vs {}", smooth[0][0], (a + b).normalize());
    assert!(Engine::new(&roof(0.5)).unwrap().corner_normals(3, &mut Vec::new()).is_err());
}

#[test]
fn sample_avatar_corner_normals_stay_within_the_crease_cone() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/avatar.wrl");
    let avatar = Avatar::load(&path).unwrap();
    let mut engine = Engine::new(&avatar).unwrap();
    let pose = engine.update(&FapState::default()).clone();
    let mut out = Vec::new();
    for (i, inst) in avatar.instances.iter().enumerate() {
        let g = &avatar.geometries[inst.geometry];
        engine.corner_normals(i, &mut out).unwrap();
        assert_eq!(out.len(), g.triangles.len());
        let pos = &pose.meshes[i].positions;
        let faces: Vec<Option<Vec3>> = g
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|k| pos[k as usize]);
                (b - a).cross(c - a).try_normalize()
            })
            .collect();
        let mut ring: Vec<Vec<usize>> = vec![Vec::new(); pos.len()];
        for (ti, t) in g.triangles.iter().enumerate() {
            for &c in t {
                ring[c as usize].push(ti);
            }
        }
        let mut smooth = 0;
        for (ti, (t, n)) in g.triangles.iter().zip(&out).enumerate() {
            let Some(face) = faces[ti] else { continue };
            for (k, corner) in n.iter().enumerate() {
                assert!((corner.length() - 1.0).abs() < 1e-4);
                // An average of unit normals within the crease angle of the face's stays
                // within it (the angle is below 90 degrees).
                assert!(corner.dot(face) >= (g.crease_angle + 1e-3).cos(), "instance {i}: {corner} vs {face}");
                // Every face around the vertex clearly within the crease angle: the corner
                // normal is the smooth vertex normal.
                let dots: Vec<Option<f32>> =
                    ring[t[k] as usize].iter().map(|&o| faces[o].map(|f| f.dot(face))).collect();
                if dots.iter().any(Option::is_none) {
                    continue;
                }
                let vertex = pose.meshes[i].normals[t[k] as usize];
                if dots.iter().flatten().all(|&d| d > (g.crease_angle - 0.01).cos()) {
                    assert!((*corner - vertex).length() < 1e-4, "instance {i}: smooth corner {corner} vs {vertex}");
                    smooth += 1;
                }
            }
        }
        assert!(smooth > 0, "instance {i}: no smooth corner checked");
    }
}
