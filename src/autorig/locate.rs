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

/// An eyeball as drawn on the render: its pieces, centre and radius (the gaze is +z).
#[derive(Clone, Debug, PartialEq)]
pub struct PaintedEye {
    /// Geometry indices of its pieces.
    pub pieces: Vec<usize>,
    /// Centre.
    pub centre: Vec3,
    /// Radius.
    pub radius: f32,
}

/// Colour of the sclera and of the iris on the render.
const SCLERA: Vec3 = Vec3::new(0.92, 0.90, 0.88);
const IRIS: Vec3 = Vec3::new(0.20, 0.13, 0.10);
/// The iris: the cap of the eyeball within this many radii of the gaze axis.
const IRIS_RADIUS: f32 = 0.5;

fn flat(rgb: Vec3) -> Material {
    Material { diffuse: rgb, specular: Vec3::splat(0.05), shininess: 0.1, ..Material::default() }
}

/// The avatar drawn for the landmark pipeline: every mesh skin-toned, except the eyeballs
/// `eyes`: white, with a dark iris cap facing +z (each eye piece is drawn as two geometries,
/// so the avatar's geometry indices are not the input's: cast onto the input's geometries).
pub fn render_avatar(geometries: &[Geometry], eyes: &[PaintedEye]) -> Avatar {
    let mut out = Vec::with_capacity(geometries.len() + eyes.len());
    for (i, g) in geometries.iter().enumerate() {
        let mut g = g.clone();
        g.corner_uvs = None;
        match eyes.iter().find(|e| e.pieces.contains(&i)) {
            Some(eye) => {
                let iris_cos = (1.0 - IRIS_RADIUS * IRIS_RADIUS).sqrt();
                let in_iris = |t: &[u32; 3]| {
                    let c = t.iter().filter_map(|&v| g.positions.get(v as usize)).copied().sum::<Vec3>() / 3.0;
                    (c - eye.centre).try_normalize().is_some_and(|d| d.z > iris_cos)
                };
                let (iris, sclera): (Vec<[u32; 3]>, Vec<[u32; 3]>) = g.triangles.iter().partition(|t| in_iris(t));
                let mut dark = g.clone();
                dark.triangles = iris;
                dark.material = flat(IRIS);
                g.triangles = sclera;
                g.material = flat(SCLERA);
                out.push(dark);
                out.push(g);
            }
            None => {
                g.material = flat(SKIN);
                out.push(g);
            }
        }
    }
    let instances = (0..out.len()).map(|g| MeshInstance { geometry: g, parent: None }).collect();
    Avatar {
        geometries: out,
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

/// How the eyelid middles 3.1-3.4 are cast: onto the skin only, the ray stepped away from
/// the eye opening (up for the upper lid, down for the lower) until the skin it hits lies in
/// front of the eyeball's centre: the lid, not the socket behind the opening nor the eyeball.
#[derive(Clone, Copy, Debug)]
pub struct LidCast {
    /// The skin geometry.
    pub skin: usize,
    /// Left and right eyeball (centre, radius), if found.
    pub eyes: [Option<(Vec3, f32)>; 2],
}

/// Largest step (pixels) a lid point's ray is moved off the opening.
const LID_STEPS: usize = 40;
const LID_STEP_PX: f32 = 0.5;

fn lid_of(id: FeaturePointId) -> Option<(bool, usize)> {
    use crate::fap::tables::fp;
    [(fp(3, 1), true, 0), (fp(3, 2), true, 1), (fp(3, 3), false, 0), (fp(3, 4), false, 1)]
        .into_iter()
        .find(|(f, _, _)| *f == id)
        .map(|(_, up, side)| (up, side))
}

/// One pass: render `avatar`, locate, cast onto `geometries` (any mesh; the lid middles as
/// `lids` says when given).
pub fn pass(
    estimator: &Estimator,
    avatar: &Avatar,
    geometries: &[Geometry],
    camera: Camera,
    side: u32,
    lids: Option<&LidCast>,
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
        let lid = lids.and_then(|l| {
            let (up, s) = lid_of(id)?;
            let (c, _) = (*l.eyes.get(s)?)?;
            Some((l.skin, up, c))
        });
        let hit = match lid {
            Some((skin, up, centre)) => (0..=LID_STEPS).find_map(|k| {
                let dy = if up { -(k as f32) * LID_STEP_PX } else { k as f32 * LID_STEP_PX };
                pixel_ray(&camera, side, side, px + Vec2::new(0.0, dy))
                    .and_then(|ray| first_hit(&ray, geometries, |g| g == skin))
                    .filter(|h| h.point.z > centre.z)
            }),
            None => None,
        };
        // A point on an opening's rim (a lip corner) may fall in the gap: the nearest ray
        // within a few pixels that hits is taken.
        let hit = hit.or_else(|| {
            RING.iter().find_map(|&(dx, dy)| {
                pixel_ray(&camera, side, side, px + Vec2::new(dx, dy))
                    .and_then(|ray| first_hit(&ray, geometries, |_| true))
            })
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

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    #[test]
    fn an_eyeball_is_drawn_as_sclera_and_a_front_iris() {
        // Two triangles of one "eyeball" piece: one in front (+z), one on the side.
        let g = Geometry {
            name: "eye".into(),
            coord_def: None,
            positions: vec![
                Vec3::new(-0.1, -0.1, 1.0),
                Vec3::new(0.1, -0.1, 1.0),
                Vec3::new(0.0, 0.1, 1.0),
                Vec3::new(1.0, -0.1, -0.1),
                Vec3::new(1.0, -0.1, 0.1),
                Vec3::new(1.0, 0.1, 0.0),
            ],
            triangles: vec![[0, 1, 2], [3, 4, 5]],
            corner_uvs: None,
            normals: None,
            crease_angle: 0.0,
            solid: false,
            material: Material::default(),
        };
        let skin = Geometry { name: "skin".into(), ..g.clone() };
        let eye = PaintedEye { pieces: vec![1], centre: Vec3::ZERO, radius: 1.0 };
        let a = render_avatar(&[skin, g], &[eye]);
        assert_eq!(a.geometries.len(), 3);
        assert_eq!(a.geometries[0].material.diffuse, SKIN);
        assert_eq!((a.geometries[1].material.diffuse, a.geometries[1].triangles.clone()), (IRIS, vec![[0, 1, 2]]));
        assert_eq!((a.geometries[2].material.diffuse, a.geometries[2].triangles.clone()), (SCLERA, vec![[3, 4, 5]]));
        assert_eq!(a.instances.len(), 3);
        use crate::fap::tables::fp;
        assert_eq!(lid_of(fp(3, 1)), Some((true, 0)));
        assert_eq!(lid_of(fp(3, 4)), Some((false, 1)));
        assert_eq!(lid_of(fp(3, 5)), None);
    }
}
