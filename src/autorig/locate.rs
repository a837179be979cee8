//! Feature points of a head mesh from its own front render: render (skin-toned, eyes dark),
//! run the photo landmark pipeline ([`crate::estimate::Estimator`]), cast each 2D point back
//! onto the surface ([`super::cast`]).

use std::collections::BTreeMap;

use glam::{Vec2, Vec3};
use image::RgbImage;

use crate::estimate::Estimator;
use crate::face::{Avatar, Geometry, Material, MeshInstance};
use crate::fap::FeaturePointId;
use crate::render::{Camera, RenderOptions, Renderer};

use super::cast::{first_hit, pixel_ray};
use super::AutorigError;

/// Skin tone of the render the landmarks are found on.
const SKIN: Vec3 = Vec3::new(0.80, 0.62, 0.52);

/// Pixel offsets tried in turn when a point's own ray hits nothing (nearest first).
const RING: [(f32, f32); 17] = [
    (0.0, 0.0),
    (1.5, 0.0),
    (-1.5, 0.0),
    (0.0, 1.5),
    (0.0, -1.5),
    (3.0, 0.0),
    (-3.0, 0.0),
    (0.0, 3.0),
    (0.0, -3.0),
    (2.5, 2.5),
    (-2.5, 2.5),
    (2.5, -2.5),
    (-2.5, -2.5),
    (5.0, 0.0),
    (-5.0, 0.0),
    (0.0, 5.0),
    (0.0, -5.0),
];

/// One located point: its picture position and the surface point its ray hit first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CastPoint {
    /// Pixel position in the render.
    pub pixel: Vec2,
    /// Surface point (face frame).
    pub position: Vec3,
    /// Geometry hit.
    pub geometry: usize,
}

/// A render and what was found on it.
#[derive(Clone, Debug)]
pub struct Pass {
    /// The camera.
    pub camera: Camera,
    /// The picture.
    pub image: RgbImage,
    /// The points cast onto the meshes.
    pub points: BTreeMap<FeaturePointId, CastPoint>,
    /// Points the landmark pipeline gave whose ray hit nothing.
    pub missed: Vec<FeaturePointId>,
    /// The estimator's notes.
    pub messages: Vec<String>,
}

/// The avatar drawn for the landmark pipeline: every mesh skin-toned except `dark` ones.
pub fn render_avatar(geometries: &[Geometry], dark: &[usize]) -> Avatar {
    let mut geometries = geometries.to_vec();
    for (i, g) in geometries.iter_mut().enumerate() {
        let rgb = if dark.contains(&i) { Vec3::splat(0.12) } else { SKIN };
        g.material = Material { diffuse: rgb, specular: Vec3::splat(0.05), shininess: 0.1, ..Material::default() };
        g.corner_uvs = None;
    }
    let instances = (0..geometries.len()).map(|g| MeshInstance { geometry: g, parent: None }).collect();
    Avatar {
        geometries,
        transforms: Vec::new(),
        instances,
        feature_points: vec![None; crate::fap::NUM_FEATURE_POINTS],
        tables: Vec::new(),
        fit: None,
        fapu: None,
    }
}

/// Render `avatar` from the front with a camera framed on the box `lo`..`hi`.
pub fn front_camera(lo: Vec3, hi: Vec3, scene: (Vec3, Vec3)) -> Camera {
    Camera::framing(lo, hi, Vec3::Z, Vec3::Y, 1.0, scene)
}

/// One pass: render, locate, cast. Points cast on the meshes `targets` accepts; the pupils
/// 3.5 / 3.6 on any mesh.
pub fn pass(
    estimator: &Estimator,
    avatar: &Avatar,
    camera: Camera,
    side: u32,
    targets: &dyn Fn(usize) -> bool,
) -> Result<Pass, AutorigError> {
    let options = RenderOptions { width: side, height: side, supersample: 2, ..RenderOptions::default() };
    let mut renderer =
        Renderer::with_camera(avatar, options, camera).map_err(|e| AutorigError::Render(e.to_string()))?;
    let image = renderer.render(&crate::render::neutral_pose(avatar));
    let located = estimator.locate(&image, None).map_err(|e| match e {
        crate::estimate::EstimateError::NoFace { .. } => AutorigError::NotAHead(
            "the landmark pipeline finds no face on the front render (is it a head, +y up, facing +z?)".into(),
        ),
        other => AutorigError::Landmarks(other.to_string()),
    })?;
    let mut points = BTreeMap::new();
    let mut missed = Vec::new();
    for (id, px) in located.points.iter() {
        let pupil = id == crate::fap::tables::fp(3, 5) || id == crate::fap::tables::fp(3, 6);
        // A point on an opening's rim (a lip corner) may fall in the gap: the nearest ray
        // within a few pixels that hits is taken.
        let hit = RING.iter().find_map(|&(dx, dy)| {
            pixel_ray(&camera, side, side, px + Vec2::new(dx, dy))
                .and_then(|ray| first_hit(&ray, &avatar.geometries, |g| pupil || targets(g)))
        });
        match hit {
            Some(h) => {
                points.insert(id, CastPoint { pixel: px, position: h.point, geometry: h.geometry });
            }
            None => missed.push(id),
        }
    }
    Ok(Pass { camera, image, points, missed, messages: located.messages })
}
