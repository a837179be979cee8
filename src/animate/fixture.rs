//! A synthetic rigged head for tests, benches and examples (until a sample avatar exists):
//! a curved grid face, two eyeballs (one geometry instanced twice) on eye Transforms inside a
//! head Transform, the FAPU feature points, and a FaceDefTables entry for every low-level
//! FAP plus one viseme and one expression table.
//!
//! The rig is mirror-symmetric about x = 0 (left/right FAP twins get mirrored anchors,
//! directions and weights) so symmetry tests can use it. It is not meant to look good.

use glam::{Quat, Vec2, Vec3};

use crate::face::{
    Avatar, FaceDefMesh, FaceDefTable, FaceDefTransform, Geometry, Material, MeshInstance, TransformDef, TransformNode,
};
use crate::fap::tables::{self, fp, mirror_fap, Directionality, FeaturePointId, LEFT_RIGHT_PAIRS};
use crate::fap::{FapFrame, Fapu, NUM_FAPS, NUM_FEATURE_POINTS};

/// Transform indices of the fixture.
pub const HEAD: usize = 0;
/// Left eye Transform (the face's left, +x).
pub const LEFT_EYE: usize = 1;
/// Right eye Transform.
pub const RIGHT_EYE: usize = 2;
/// Geometry index of the face grid.
pub const FACE: usize = 0;
/// Geometry index of the eyeball.
pub const EYEBALL: usize = 1;
/// Radius of a FaceDefMesh influence region.
pub const INFLUENCE_RADIUS: f32 = 0.25;
/// Viseme given a table (10 "aa").
pub const VISEME_AA: u8 = 10;
/// Expression given a table (1 joy).
pub const EXPRESSION_JOY: u8 = 1;

/// Size parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FixtureSize {
    /// Face grid vertices per side (odd keeps a centre column).
    pub grid: usize,
    /// Eyeball segments around (rings = segments - 2).
    pub eye_segments: usize,
}

impl FixtureSize {
    /// About 6,000 world vertices: a 70 x 70 face and two 552-vertex eyeballs.
    pub const BENCH: FixtureSize = FixtureSize { grid: 70, eye_segments: 24 };
    /// A small head for unit tests (21 x 21 face, 8-segment eyes).
    pub const SMALL: FixtureSize = FixtureSize { grid: 21, eye_segments: 8 };
}

fn face_z(x: f32, y: f32) -> f32 {
    0.6 * (1.0 - 0.5 * x * x - 0.3 * y * y)
}

fn grid(n: usize) -> Geometry {
    let n = n.max(2);
    let mut positions = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            let x = -1.0 + 2.0 * i as f32 / (n - 1) as f32;
            let y = -1.2 + 2.4 * j as f32 / (n - 1) as f32;
            positions.push(Vec3::new(x, y, face_z(x, y)));
        }
    }
    let mut triangles = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let a = (j * n + i) as u32;
            let (b, c, d) = (a + 1, a + n as u32 + 1, a + n as u32);
            // Split along the diagonal that keeps the grid mirror-symmetric about x = 0.
            if i < (n - 1) / 2 {
                triangles.extend([[a, b, c], [a, c, d]]);
            } else {
                triangles.extend([[a, b, d], [b, c, d]]);
            }
        }
    }
    Geometry {
        name: "FACE".into(),
        coord_def: Some("FACE_COORD".into()),
        positions,
        triangles,
        corner_uvs: None,
        normals: None,
        crease_angle: 0.5,
        solid: true,
        material: Material::default(),
    }
}

fn sphere(segments: usize, radius: f32) -> Geometry {
    let seg = segments.max(4);
    let rings = seg - 2;
    let mut positions = Vec::new();
    for r in 0..=rings {
        let phi = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..seg {
            let th = std::f32::consts::TAU * s as f32 / seg as f32;
            positions.push(Vec3::new(phi.sin() * th.sin(), phi.cos(), phi.sin() * th.cos()) * radius);
        }
    }
    let mut triangles = Vec::new();
    for r in 0..rings {
        for s in 0..seg {
            let a = (r * seg + s) as u32;
            let b = (r * seg + (s + 1) % seg) as u32;
            let (c, d) = (b + seg as u32, a + seg as u32);
            triangles.extend([[a, d, c], [a, c, b]]);
        }
    }
    Geometry {
        name: "EYEBALL".into(),
        coord_def: Some("EYEBALL_COORD".into()),
        positions,
        triangles,
        corner_uvs: None,
        normals: None,
        crease_angle: 1.0,
        solid: true,
        material: Material::default(),
    }
}

/// Anchor of a mesh FAP on the face (x >= 0 for left FAPs, mirrored for right ones).
pub fn anchor(fap: u8) -> Vec3 {
    let group = tables::group_of(fap).unwrap_or(2);
    let y = match group {
        2 => -0.5,
        3 => 0.3,
        4 => 0.55,
        5 => -0.1,
        6 => -0.6,
        8 => -0.55,
        9 => -0.05,
        10 => 0.2,
        _ => 0.0,
    };
    let pair = LEFT_RIGHT_PAIRS.iter().enumerate().find(|(_, &(l, r))| l == fap || r == fap);
    let x = match pair {
        Some((k, &(left, _))) => {
            let x = if group == 10 { 0.9 } else { 0.12 + 0.07 * (k % 8) as f32 };
            if left == fap {
                x
            } else {
                -x
            }
        }
        None => 0.0,
    };
    // Centre FAPs of one group spread vertically so they do not all share one anchor.
    let dy = if pair.is_none() { 0.04 * (fap % 5) as f32 } else { 0.0 };
    Vec3::new(x, y + dy, face_z(x, y + dy))
}

fn direction(fap: u8) -> Vec3 {
    tables::fap(fap).and_then(|f| f.positive_direction.unit_vector()).map(Vec3::from).unwrap_or(Vec3::Z)
}

/// Mesh table of FAP `fap` on a face grid.
fn mesh_table(face: &Geometry, fap: u8) -> FaceDefMesh {
    let centre = anchor(fap);
    let dir = direction(fap);
    let uni = tables::fap(fap).is_some_and(|f| f.directionality == Directionality::Unidirectional);
    let (borders, factors): (Vec<i32>, Vec<f32>) = if uni {
        (vec![0, 512, 1024], vec![1.0, 0.6])
    } else {
        (vec![-1024, -300, 0, 400, 1024], vec![0.8, 1.0, 1.0, 0.7])
    };
    let mut coord_index = Vec::new();
    let mut displacements = Vec::new();
    for (i, p) in face.positions.iter().enumerate() {
        let d = (Vec2::new(p.x, p.y) - Vec2::new(centre.x, centre.y)).length();
        if d < INFLUENCE_RADIUS {
            let w = (1.0 - (d / INFLUENCE_RADIUS).powi(2)).powi(2);
            coord_index.push(i as u32);
            displacements.extend(factors.iter().map(|&f| dir * w * f));
        }
    }
    FaceDefMesh { geometry: FACE, interval_borders: borders, coord_index, displacements }
}

/// Feature points the FAPU are measured from, plus every FAP's anchor at its feature point.
fn feature_points() -> Vec<Option<Vec3>> {
    let mut p = vec![None; NUM_FEATURE_POINTS];
    let mut put = |id: FeaturePointId, v: Vec3| {
        if let Some(slot) = id.slot().and_then(|s| p.get_mut(s)) {
            *slot = Some(v);
        }
    };
    for n in 3..=NUM_FAPS as u8 {
        if let Some(f) = tables::fap(n).and_then(|i| i.feature_point) {
            put(f, anchor(n));
        }
    }
    for (id, x, y) in [
        (fp(3, 1), 0.35, 0.36),
        (fp(3, 3), 0.35, 0.24),
        (fp(3, 2), -0.35, 0.36),
        (fp(3, 4), -0.35, 0.24),
        (fp(3, 5), 0.35, 0.3),
        (fp(3, 6), -0.35, 0.3),
        (fp(9, 15), 0.0, -0.15),
        (fp(2, 2), 0.0, -0.45),
        (fp(8, 3), 0.3, -0.5),
        (fp(8, 4), -0.3, -0.5),
    ] {
        put(id, Vec3::new(x, y, face_z(x, y)));
    }
    p
}

/// The synthetic head at `size`.
pub fn synthetic_head(size: FixtureSize) -> Avatar {
    let face = grid(size.grid);
    let eye = sphere(size.eye_segments, 0.12);
    let head = TransformNode { name: Some("HEAD".into()), center: Vec3::new(0.0, -1.0, 0.0), ..Default::default() };
    let eye_node = |name: &str, x: f32| TransformNode {
        name: Some(name.into()),
        parent: Some(HEAD),
        translation: Vec3::new(x, 0.3, 0.5),
        rotation: Quat::IDENTITY,
        ..Default::default()
    };
    let transforms = vec![head, eye_node("LEFT_EYE", 0.35), eye_node("RIGHT_EYE", -0.35)];
    let mut tables_out = Vec::new();
    let rot = |t: usize, axis: Vec3| FaceDefTransform {
        transform: t,
        def: TransformDef::Rotation { axis, angle_factor: 1.0 },
    };
    for n in 3..=NUM_FAPS as u8 {
        let transforms: Vec<FaceDefTransform> = match n {
            23 => vec![rot(LEFT_EYE, Vec3::Y)],
            24 => vec![rot(RIGHT_EYE, Vec3::Y)],
            25 => vec![rot(LEFT_EYE, Vec3::X)],
            26 => vec![rot(RIGHT_EYE, Vec3::X)],
            27 => vec![FaceDefTransform { transform: LEFT_EYE, def: TransformDef::Translation(Vec3::Z) }],
            28 => vec![FaceDefTransform { transform: RIGHT_EYE, def: TransformDef::Translation(Vec3::Z) }],
            29 => vec![FaceDefTransform { transform: LEFT_EYE, def: TransformDef::Scale(Vec3::ONE) }],
            30 => vec![FaceDefTransform { transform: RIGHT_EYE, def: TransformDef::Scale(Vec3::ONE) }],
            48 => vec![rot(HEAD, Vec3::X)],
            49 => vec![rot(HEAD, Vec3::Y)],
            50 => vec![rot(HEAD, Vec3::Z)],
            _ => Vec::new(),
        };
        let meshes = if transforms.is_empty() { vec![mesh_table(&face, n)] } else { Vec::new() };
        tables_out.push(FaceDefTable { fap_id: n, high_level_select: 1, meshes, transforms });
    }
    // Viseme "aa": the jaw region drops; expression joy: both mouth corners rise.
    let mut aa = mesh_table(&face, 3);
    aa.interval_borders = vec![0, 63];
    aa.displacements = aa
        .coord_index
        .iter()
        // `mesh_table` indexes the face's own vertices; a missing one would count as x = 0.
        .map(|&i| Vec3::new(0.0, -0.004, 0.0) * (1.0 + face.positions.get(i as usize).map_or(0.0, |p| p.x.abs())))
        .collect();
    tables_out.push(FaceDefTable { fap_id: 1, high_level_select: VISEME_AA, meshes: vec![aa], transforms: Vec::new() });
    let mut joy = mesh_table(&face, 12);
    let joy_r = mesh_table(&face, 13);
    joy.interval_borders = vec![0, 63];
    joy.coord_index.extend_from_slice(&joy_r.coord_index);
    joy.displacements = joy.coord_index.iter().map(|_| Vec3::new(0.0, 0.003, 0.0)).collect();
    tables_out.push(FaceDefTable {
        fap_id: 2,
        high_level_select: EXPRESSION_JOY,
        meshes: vec![joy],
        transforms: Vec::new(),
    });
    let feature_points = feature_points();
    let mut fp_arr = [None; NUM_FEATURE_POINTS];
    for (slot, p) in fp_arr.iter_mut().zip(&feature_points) {
        *slot = p.map(|v| v.to_array());
    }
    let fapu = Fapu::from_feature_points(&fp_arr).ok();
    Avatar {
        geometries: vec![face, eye],
        transforms,
        instances: vec![
            MeshInstance { geometry: FACE, parent: Some(HEAD) },
            MeshInstance { geometry: EYEBALL, parent: Some(LEFT_EYE) },
            MeshInstance { geometry: EYEBALL, parent: Some(RIGHT_EYE) },
        ],
        feature_points,
        tables: tables_out,
        fit: None,
        fapu,
    }
}

/// A frame with all 66 low-level FAPs set, varying smoothly with `k` (angles within
/// +-0.25 rad, displacements within +-600 FAPU, unidirectional FAPs non-negative).
pub fn busy_frame(k: u32) -> FapFrame {
    let mut f = FapFrame::new(k);
    for n in 3..=NUM_FAPS as u8 {
        let Some(info) = tables::fap(n) else { continue };
        let phase = (k as f64) * 0.07 + f64::from(n) * 0.61;
        let s = phase.sin();
        let v = match info.unit {
            tables::FapUnit::Au => 25_000.0 * s,
            _ if info.directionality == Directionality::Unidirectional => 300.0 * (s + 1.0),
            _ => 600.0 * s,
        };
        f.set(n, v.round() as i32);
    }
    f
}

/// The mirror image of a frame about the face's x = 0 plane: each left/right FAP's value moves
/// to its twin, and a value is negated when the FAP's motion is along x and its twin's is
/// the same way (centre FAPs such as shift_jaw or head_yaw are their own twins; the eyeball
/// yaws 23 / 24 both turn "left"), which is exactly when mirroring reverses it.
pub fn mirror_frame(f: &FapFrame) -> FapFrame {
    let mut out = FapFrame::new(f.number);
    for n in 3..=NUM_FAPS as u8 {
        let Some(v) = f.get(n) else { continue };
        let m = mirror_fap(n).unwrap_or(n);
        let dir = |k: u8| tables::fap(k).map(|i| i.positive_direction);
        let x_motion = matches!(dir(n), Some(tables::Direction::Left | tables::Direction::Right));
        out.set(m, if x_motion && dir(n) == dir(m) { -v } else { v });
    }
    out.mask[0] = f.mask[0];
    out.viseme = f.viseme;
    out.mask[1] = f.mask[1];
    out.expression = f.expression;
    out
}
