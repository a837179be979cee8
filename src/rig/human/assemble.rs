//! Mesh assembly: the base mesh's groups become the avatar's geometries (metres), the skin split
//! by the region masks into skin, lips, eyelids and mouth cavity, and new eyeballs (sclera,
//! iris, pupil) generated where MakeHuman's low-poly eye helpers sit.

use std::collections::BTreeMap;

use glam::{Quat, Vec2, Vec3};

use crate::face::{Geometry, Material};
use crate::rig::sample::geometry;

use super::obj::BaseMesh;
use super::settings::{EyeSettings, Mask};
use super::HumanError;

/// Decimetres (the base mesh) to metres.
pub const SCALE: f32 = 0.1;

/// The masks that tint parts of the skin, in priority order.
pub struct SkinMasks {
    /// Lips.
    pub lips: Mask,
    /// Eyelids.
    pub eyelids: Mask,
    /// Inside of the mouth.
    pub mouth: Mask,
    /// The brow faces (indices into the base mesh's faces, [`super::brows`]), after the eyelids.
    pub brows: std::collections::BTreeSet<usize>,
}

/// A generated eyeball.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Eyeball {
    /// Centre (the eye joint), metres.
    pub centre: Vec3,
    /// Radius, metres.
    pub radius: f32,
    /// Gaze direction at rest (towards the helper's front pole), unit length.
    pub gaze: Vec3,
    /// Geometries: sclera, iris, pupil.
    pub geometries: [usize; 3],
}

impl Eyeball {
    /// Front pole (the pupil centre).
    pub fn pupil(&self) -> Vec3 {
        self.centre + self.gaze * self.radius * PUPIL_LIFT
    }
}

/// Radial lift of the iris and pupil caps over the sclera (so they draw on top).
const IRIS_LIFT: f32 = 1.004;
const PUPIL_LIFT: f32 = 1.008;

/// The assembled meshes.
pub struct Assembly {
    /// Geometries in scene order.
    pub geometries: Vec<Geometry>,
    /// Per geometry, the base-mesh vertex of each local vertex (None for generated ones).
    pub sources: Vec<Vec<Option<u32>>>,
    /// Left and right eyeballs.
    pub eyes: [Eyeball; 2],
    /// Which geometries are the upper and lower eyelashes.
    pub lashes: [usize; 2],
}

/// A material from a colour, through the sample mask's builder (`rig::sample`).
fn material(rgb: Vec3, shininess: f32, specular: f32) -> Material {
    crate::rig::sample::material(rgb.to_array(), shininess, specular)
}

/// Faces (indices into `mesh.faces`) to a geometry: used vertices renumbered in ascending
/// base order, polygons fanned into triangles.
fn from_faces(mesh: &BaseMesh, faces: &[usize], name: &str, mat: Material) -> (Geometry, Vec<Option<u32>>) {
    let mut local: BTreeMap<u32, u32> = BTreeMap::new();
    for &f in faces {
        if let Some(face) = mesh.faces.get(f) {
            for &v in &face.vertices {
                local.insert(v, 0);
            }
        }
    }
    for (k, slot) in local.values_mut().enumerate() {
        *slot = k as u32;
    }
    let positions: Vec<Vec3> =
        local.keys().map(|&v| mesh.positions.get(v as usize).copied().unwrap_or(Vec3::ZERO) * SCALE).collect();
    let mut tris = Vec::new();
    for &f in faces {
        let Some(face) = mesh.faces.get(f) else { continue };
        let ids: Vec<u32> = face.vertices.iter().filter_map(|v| local.get(v).copied()).collect();
        if let Some((&a, rest)) = ids.split_first() {
            for pair in rest.windows(2) {
                if let [b, c] = *pair {
                    tris.push([a, b, c]);
                }
            }
        }
    }
    let sources = local.keys().map(|&v| Some(v)).collect();
    (geometry(name, positions, tris, mat), sources)
}

/// UV sphere around `axis` (poles on it), `lat` rings and `lon` segments, outward triangles.
fn sphere(c: Vec3, r: f32, axis: Vec3, lat: u32, lon: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let q = Quat::from_rotation_arc(Vec3::Z, axis);
    let mut p = vec![c + q * Vec3::Z * r];
    for i in 1..lat {
        let th = std::f32::consts::PI * i as f32 / lat as f32;
        for j in 0..lon {
            let ph = std::f32::consts::TAU * j as f32 / lon as f32;
            p.push(c + q * (r * Vec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos())));
        }
    }
    p.push(c - q * Vec3::Z * r);
    (p, crate::rig::sample::uv_sphere_triangles(lat, lon))
}

/// Spherical cap (centre c, radius r) around `axis`, angular radius `ang`, outward triangles.
fn cap(c: Vec3, r: f32, axis: Vec3, ang: f32, rings: u32, lon: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let q = Quat::from_rotation_arc(Vec3::Z, axis);
    let mut p = vec![c + q * Vec3::Z * r];
    for i in 1..=rings {
        let th = ang * i as f32 / rings as f32;
        for j in 0..lon {
            let ph = std::f32::consts::TAU * j as f32 / lon as f32;
            p.push(c + q * (r * Vec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos())));
        }
    }
    let ring = |i: u32, j: u32| 1 + i * lon + (j % lon);
    let mut t = Vec::new();
    for j in 0..lon {
        t.push([0, ring(0, j), ring(0, j + 1)]);
    }
    for i in 0..rings - 1 {
        for j in 0..lon {
            t.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
            t.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
        }
    }
    (p, t)
}

fn uv_centre(mesh: &BaseMesh, face: &super::obj::BaseFace) -> Option<Vec2> {
    let uvs = face.uvs.as_ref()?;
    let sum: Vec2 = uvs.iter().filter_map(|&t| mesh.uvs.get(t as usize)).copied().sum();
    Some(sum / uvs.len().max(1) as f32)
}

fn group_faces(mesh: &BaseMesh, name: &str) -> Result<Vec<usize>, HumanError> {
    let g = mesh.group(name).ok_or_else(|| HumanError::Build(format!("base mesh has no group {name:?}")))?;
    Ok(mesh.faces.iter().enumerate().filter(|(_, f)| f.group == g).map(|(k, _)| k).collect())
}

/// The skin faces (group `body`).
pub fn body_faces(mesh: &BaseMesh) -> Result<Vec<usize>, HumanError> {
    group_faces(mesh, "body")
}

/// Assemble every mesh of the sample.
pub fn assemble(mesh: &BaseMesh, masks: &SkinMasks, eye: &EyeSettings) -> Result<Assembly, HumanError> {
    let mut geometries = Vec::new();
    let mut sources = Vec::new();
    let mut push = |(g, s): (Geometry, Vec<Option<u32>>)| {
        geometries.push(g);
        sources.push(s);
        geometries.len() - 1
    };

    // Skin, split by the masks (priority: lips, eyelids, brows, mouth cavity).
    let body = body_faces(mesh)?;
    let mut classes: [Vec<usize>; 5] = Default::default();
    for &f in &body {
        let uv = mesh.faces.get(f).and_then(|face| uv_centre(mesh, face));
        let class = match uv {
            Some(uv) if masks.lips.contains(uv) => 1,
            Some(uv) if masks.eyelids.contains(uv) => 2,
            _ if masks.brows.contains(&f) => 4,
            Some(uv) if masks.mouth.contains(uv) => 3,
            _ => 0,
        };
        if let Some(c) = classes.get_mut(class) {
            c.push(f);
        }
    }
    let [skin, lips, lids, mouth, brows] = classes;
    push(from_faces(mesh, &skin, "skin", material(Vec3::new(0.86, 0.66, 0.55), 0.12, 0.12)));
    push(from_faces(mesh, &lips, "lips", material(Vec3::new(0.74, 0.42, 0.42), 0.25, 0.2)));
    push(from_faces(mesh, &lids, "eyelids", material(Vec3::new(0.80, 0.58, 0.50), 0.12, 0.1)));
    push(from_faces(mesh, &mouth, "mouth", material(Vec3::new(0.36, 0.10, 0.11), 0.1, 0.05)));
    push(from_faces(mesh, &brows, "brows", material(Vec3::new(0.30, 0.21, 0.16), 0.08, 0.05)));

    let teeth = material(Vec3::new(0.95, 0.94, 0.88), 0.5, 0.4);
    push(from_faces(mesh, &group_faces(mesh, "helper-upper-teeth")?, "upper_teeth", teeth.clone()));
    push(from_faces(mesh, &group_faces(mesh, "helper-lower-teeth")?, "lower_teeth", teeth));
    push(from_faces(
        mesh,
        &group_faces(mesh, "helper-tongue")?,
        "tongue",
        material(Vec3::new(0.75, 0.33, 0.35), 0.4, 0.3),
    ));
    let lash = material(Vec3::new(0.22, 0.17, 0.14), 0.2, 0.1);
    let mut upper = group_faces(mesh, "helper-l-eyelashes-2")?;
    upper.extend(group_faces(mesh, "helper-r-eyelashes-2")?);
    let mut lower = group_faces(mesh, "helper-l-eyelashes-1")?;
    lower.extend(group_faces(mesh, "helper-r-eyelashes-1")?);
    upper.sort_unstable();
    lower.sort_unstable();
    let upper_lashes = push(from_faces(mesh, &upper, "upper_lashes", lash.clone()));
    let lower_lashes = push(from_faces(mesh, &lower, "lower_lashes", lash));

    // Eyeballs at the eye joints, as large as the helpers, looking where their front poles are.
    let mut eyes = Vec::new();
    for (side, joint, helper) in [("l", "joint-l-eye", "helper-l-eye"), ("r", "joint-r-eye", "helper-r-eye")] {
        let centre =
            mesh.group_centre(joint).ok_or_else(|| HumanError::Build(format!("base mesh has no group {joint:?}")))?
                * SCALE;
        let verts = mesh.group_vertices(helper);
        let pts: Vec<Vec3> = verts.iter().filter_map(|&v| mesh.positions.get(v as usize)).map(|p| *p * SCALE).collect();
        let front = pts
            .iter()
            .copied()
            .max_by(|a, b| a.z.total_cmp(&b.z))
            .ok_or_else(|| HumanError::Build(format!("base mesh group {helper:?} is empty")))?;
        let radius = pts.iter().map(|p| p.distance(centre)).fold(0.0, f32::max);
        let gaze = (front - centre).normalize_or_zero();
        if radius <= 0.0 || gaze == Vec3::ZERO {
            return Err(HumanError::Build(format!("{helper}: degenerate eyeball")));
        }
        let (sp, st) = sphere(centre, radius, gaze, 16, 28);
        let sclera = push((
            geometry(&format!("{side}_eye"), sp, st, material(EyeSettings::rgb(eye.eye_white) * 0.93, 0.7, 0.5)),
            Vec::new(),
        ));
        let iris_ang = eye.iris_to_eye.asin();
        let (ip, it) = cap(centre, radius * IRIS_LIFT, gaze, iris_ang, 4, 28);
        let iris_rgb = EyeSettings::rgb(eye.iris_major).lerp(EyeSettings::rgb(eye.iris_minor), 0.35);
        let iris = push((geometry(&format!("{side}_iris"), ip, it, material(iris_rgb, 0.7, 0.5)), Vec::new()));
        let pupil_ang = (eye.iris_to_eye * eye.pupil_size).asin();
        let (pp, pt) = cap(centre, radius * PUPIL_LIFT, gaze, pupil_ang, 3, 28);
        let pupil = push((
            geometry(&format!("{side}_pupil"), pp, pt, material(EyeSettings::rgb(eye.pupil), 0.8, 0.6)),
            Vec::new(),
        ));
        eyes.push(Eyeball { centre, radius, gaze, geometries: [sclera, iris, pupil] });
    }
    // Generated geometries have no base vertices: one `None` per local vertex.
    for (g, s) in geometries.iter().zip(sources.iter_mut()) {
        if s.is_empty() {
            *s = vec![None; g.positions.len()];
        }
    }
    let [left, right] = <[Eyeball; 2]>::try_from(eyes).map_err(|_| HumanError::Build("two eyes expected".into()))?;
    Ok(Assembly { geometries, sources, eyes: [left, right], lashes: [upper_lashes, lower_lashes] })
}
