//! A software rasteriser for posed avatars.
//!
//! Pipeline (one frame):
//! 1. vertices to clip space; triangles outside one frustum plane are rejected, triangles
//!    crossing the near plane or the guard band are clipped (Sutherland-Hodgman, with the
//!    intersection always computed from the inside vertex so neighbours get bit-identical
//!    new vertices);
//! 2. coverage and depth into a supersampled buffer (`supersample`² samples per pixel):
//!    vertices snapped to 1/256 sample, integer edge functions, top-left fill rule, so every
//!    sample centre on a shared edge belongs to exactly one of the two triangles (no cracks,
//!    no double hits) at any resolution;
//! 3. resolve: per pixel, each distinct triangle among its samples is shaded once at the
//!    centroid of the samples it covers (perspective-correct attributes), weighted by its
//!    sample count, and mixed with the background (box filter).
//!
//! Shading is the VRML97 lighting model (ISO/IEC 14772-1 §4.14.4) per pixel with directional
//! lights: `emissive + Σ I·(ambient·O_d·O_a + O_d·(N·L) + O_s·(N·H)^(128·shininess))`,
//! with an RGB ImageTexture replacing the diffuse colour. Colours are used as given
//! (no gamma conversion), as classic VRML browsers do. Transparency is ignored (opaque).
//!
//! Files, one sub-job each: this one holds the options and [`Renderer`] (set-up, camera,
//! the frame loop); `draw` turns a posed mesh into triangles (vertex stage, culling, the
//! deferred back faces); `crease` keeps the corner normals across creases between frames;
//! `clip` clips and projects them; `coverage` scan-converts them into
//! the sample buffer (top-left rule, tile occlusion); `resolve` box-filters the samples into
//! pixels; `shade` is the lighting model, `shade4` the same on four pixels at once.

use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3, Vec3A, Vec4};
use image::RgbImage;

use super::camera::{Camera, View};
use super::texture::Texture;
use super::{neutral_pose, RenderError};
use crate::animate::normals::{CreaseScratch, CreaseTable};
use crate::face::{Avatar, Material, Pose};

mod clip;
mod coverage;
mod crease;
mod draw;
mod resolve;
mod shade;
mod shade4;
#[cfg(test)]
mod tests;

use clip::*;
use coverage::*;
use crease::*;
use shade::*;
use shade4::*;

/// Largest picture side.
pub const MAX_SIDE: u32 = 8192;
/// Largest supersampling factor per axis.
pub const MAX_SUPERSAMPLE: u32 = 4;
/// Largest sample buffer (samples; 8 bytes each): 8192x8192 without supersampling,
/// 4096x4096 at 2x2.
pub const MAX_SAMPLES: u64 = 1 << 26;
/// Sub-sample precision of snapped vertex positions (bits).
const SUB_BITS: u32 = 8;
const SUB: i64 = 1 << SUB_BITS;
/// Guard band in NDC units: triangles inside ±GUARD are rasterised without x/y clipping
/// (the bounding box clamps them); beyond it they are clipped so fixed-point values stay small.
const GUARD: f32 = 4.0;
/// Largest polygon after clipping a triangle against 5 planes.
const MAX_CLIP_VERTS: usize = 8;
/// Triangle id of an empty sample.
const EMPTY: u32 = u32::MAX;

/// Check a picture size against the limits.
pub fn check_size(width: u32, height: u32) -> Result<(), RenderError> {
    if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
        return Err(RenderError::BadSize { width, height, max: MAX_SIDE });
    }
    Ok(())
}

/// A VRML DirectionalLight, with its direction given in camera space so the lighting follows
/// the view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectionalLight {
    /// Direction from the surface toward the light, camera space (+z toward the viewer).
    pub toward_light: Vec3,
    /// Light colour.
    pub colour: Vec3,
    /// `intensity` field.
    pub intensity: f32,
    /// `ambientIntensity` field.
    pub ambient_intensity: f32,
}

/// The lights of a render.
#[derive(Clone, Debug, PartialEq)]
pub struct Lighting {
    /// Directional lights.
    pub lights: Vec<DirectionalLight>,
}

impl Default for Lighting {
    /// A key light from the upper left (carrying the ambient term) and a dimmer fill from
    /// the right.
    fn default() -> Self {
        Lighting {
            lights: vec![
                DirectionalLight {
                    toward_light: Vec3::new(-0.45, 0.55, 0.7),
                    colour: Vec3::ONE,
                    intensity: 0.85,
                    ambient_intensity: 1.0,
                },
                DirectionalLight {
                    toward_light: Vec3::new(0.65, -0.05, 0.75),
                    colour: Vec3::new(0.9, 0.95, 1.0),
                    intensity: 0.35,
                    ambient_intensity: 0.0,
                },
            ],
        }
    }
}

/// What to draw and how.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Picture width in pixels.
    pub width: u32,
    /// Picture height in pixels.
    pub height: u32,
    /// Samples per pixel along each axis (1 = no anti-aliasing; 2 = 4 samples ...).
    pub supersample: u32,
    /// Background colour 0..1.
    pub background: Vec3,
    /// Lights.
    pub lighting: Lighting,
    /// Viewpoint of the automatic camera.
    pub view: View,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 640,
            height: 480,
            supersample: 2,
            background: Vec3::new(0.16, 0.18, 0.22),
            lighting: Lighting::default(),
            view: View::Front,
        }
    }
}

/// Mesh vertex index of a corner that clipping created.
const NO_VERTEX: u32 = u32::MAX;
/// Marks a vertex inside every plane whose perspective division failed (w = 0).
const CODE_UNPROJECTABLE: u8 = 0x80;
/// Side of the square sample tiles of the coarse depth test (samples).
const TILE: usize = 8;
/// Specular terms below this (0..1 colour units, a quarter of an 8-bit step) are skipped:
/// see [`Renderer::set_camera`].
const SPECULAR_EPSILON: f32 = 1.0 / 1024.0;
/// Most samples per pixel.
const MAX_PIXEL_SAMPLES: usize = (MAX_SUPERSAMPLE * MAX_SUPERSAMPLE) as usize;

/// Draws poses of one avatar. Keeps its buffers between frames.
pub struct Renderer {
    options: RenderOptions,
    camera: Camera,
    view_proj: Mat4,
    materials: Vec<ShadeMaterial>,
    geometries: Vec<GeometryInfo>,
    textures: Vec<Option<Arc<Texture>>>,
    mirrored: Vec<bool>,
    lights: Vec<WorldLight>,
    /// The camera's eye point (world space), for the view vector.
    eye: Vec3A,
    /// Sum of the lights' ambient colours.
    ambient_light: Vec3A,
    /// Per material and light (`material * lights + light`): the N·H below which the
    /// specular term is under [`SPECULAR_EPSILON`].
    specular_cutoff: Vec<f32>,
    buffers: Buffers,
    scratch: VertexScratch,
    /// Back faces of two-sided meshes, drawn after every front face (see `render_into`).
    deferred: Vec<Deferred>,
    /// One picture row of background pixels, copied where no triangle reached.
    background_row: Vec<u8>,
}

/// A back-facing, unclipped triangle of a two-sided mesh waiting for the second pass.
#[derive(Clone, Copy, Debug)]
struct Deferred {
    screen: [ScreenVert; 3],
    area: i64,
    mesh: u32,
    triangle: u32,
    /// Corner normals as drawn (per vertex, or per corner across creases).
    normals: [Vec3A; 3],
}

/// Per-vertex work of one mesh, reused between meshes and frames.
#[derive(Debug, Default)]
struct VertexScratch {
    clip: Vec<Vec4>,
    codes: Vec<u8>,
    /// Per vertex, the sides of the viewport it lies beyond ([`viewport_code`]).
    off_screen: Vec<u8>,
    screen: Vec<ScreenVert>,
    /// World positions in SIMD layout, for the crease normals.
    world: Vec<Vec3A>,
    crease: CreaseScratch,
    /// Per mesh of the pose (by index), its corner normals when its geometry has creases.
    creases: Vec<CreaseCache>,
}

/// What the renderer keeps of each geometry.
#[derive(Clone, Debug)]
struct GeometryInfo {
    triangles: Vec<[u32; 3]>,
    corner_uvs: Option<Vec<[Vec2; 3]>>,
    solid: bool,
    /// VRML97 `creaseAngle`: which corners share a normal, for geometries whose normals are
    /// computed and that have at least one edge sharper than the angle (`None`: the pose's
    /// per-vertex normals are the VRML normals).
    crease: Option<CreaseTable>,
}

/// The crease classification of a geometry, when it matters: normals computed (VRML97 ignores
/// `creaseAngle` for authored normals) and some vertex split into more than one normal.
fn crease_table(g: &crate::face::Geometry) -> Option<CreaseTable> {
    if g.normals.is_some() || !(g.crease_angle < std::f32::consts::PI) {
        return None;
    }
    let neutral: Vec<Vec3A> = g.positions.iter().map(|&p| Vec3A::from(p)).collect();
    let table = CreaseTable::new(&neutral, &g.triangles, g.crease_angle);
    let mut used = vec![false; neutral.len()];
    for &c in g.triangles.iter().flatten() {
        if let Some(u) = used.get_mut(c as usize) {
            *u = true;
        }
    }
    let vertices = used.iter().filter(|&&u| u).count();
    (table.slot_count() > vertices).then_some(table)
}

impl Renderer {
    /// A renderer whose camera is framed on the avatar's neutral pose (see [`Camera::frame_face`]).
    pub fn new(avatar: &Avatar, options: RenderOptions) -> Result<Renderer, RenderError> {
        let aspect = options.width as f32 / options.height.max(1) as f32;
        let camera = Camera::frame_face(avatar, &neutral_pose(avatar), options.view, aspect);
        Renderer::with_camera(avatar, options, camera)
    }

    /// A renderer with an explicit camera.
    pub fn with_camera(avatar: &Avatar, options: RenderOptions, camera: Camera) -> Result<Renderer, RenderError> {
        check_size(options.width, options.height)?;
        if options.supersample == 0 || options.supersample > MAX_SUPERSAMPLE {
            return Err(RenderError::BadSupersample(options.supersample));
        }
        let samples = u64::from(options.width * options.supersample) * u64::from(options.height * options.supersample);
        if samples > MAX_SAMPLES {
            return Err(RenderError::TooManySamples { samples, max: MAX_SAMPLES });
        }
        let materials = avatar.geometries.iter().map(|g| ShadeMaterial::new(&g.material)).collect();
        let geometries = avatar
            .geometries
            .iter()
            .map(|g| GeometryInfo {
                triangles: g.triangles.clone(),
                corner_uvs: g.corner_uvs.clone().filter(|uv| uv.len() == g.triangles.len()),
                solid: g.solid,
                crease: crease_table(g),
            })
            .collect();
        let mirrored = (0..avatar.instances.len()).map(|i| avatar.instance_is_mirrored(i)).collect();
        let mut r = Renderer {
            options,
            camera,
            view_proj: Mat4::IDENTITY,
            materials,
            geometries,
            textures: vec![None; avatar.geometries.len()],
            mirrored,
            lights: Vec::new(),
            eye: Vec3A::ZERO,
            ambient_light: Vec3A::ZERO,
            specular_cutoff: Vec::new(),
            buffers: Buffers::default(),
            scratch: VertexScratch::default(),
            deferred: Vec::new(),
            background_row: Vec::new(),
        };
        let bg = quantise(Vec3A::from(r.options.background.clamp(Vec3::ZERO, Vec3::ONE)));
        r.background_row = bg.repeat(r.options.width as usize);
        r.set_camera(camera);
        Ok(r)
    }

    /// Replace the camera (and re-derive the world-space light directions).
    pub fn set_camera(&mut self, camera: Camera) {
        self.camera = camera;
        let aspect = self.options.width as f32 / self.options.height as f32;
        let view = camera.view_matrix();
        self.view_proj = camera.projection(aspect) * view;
        self.eye = camera.eye.into();
        let cam_to_world = view.inverse();
        self.lights = self
            .options
            .lighting
            .lights
            .iter()
            .filter(|l| l.toward_light.is_finite() && l.colour.is_finite())
            .map(|l| {
                let dir = cam_to_world.transform_vector3(l.toward_light).try_normalize().unwrap_or(Vec3::Z);
                let c = l.colour.clamp(Vec3::ZERO, Vec3::ONE);
                WorldLight {
                    l: dir.into(),
                    diffuse: (c * l.intensity.clamp(0.0, 1.0)).into(),
                    ambient: (c * l.ambient_intensity.clamp(0.0, 1.0)).into(),
                }
            })
            .collect();
        self.ambient_light = self.lights.iter().map(|l| l.ambient).sum();
        // (N·H)^e · s < ε  <=>  N·H < (ε / s)^(1/e), s the largest channel of the light's
        // diffuse colour times the material's specular colour.
        self.specular_cutoff = self
            .materials
            .iter()
            .flat_map(|m| {
                self.lights.iter().map(move |l| {
                    let s = (l.diffuse * m.specular).max_element();
                    if s > SPECULAR_EPSILON {
                        (SPECULAR_EPSILON / s).powf(1.0 / m.exponent)
                    } else {
                        f32::INFINITY
                    }
                })
            })
            .collect();
    }

    /// The camera in use.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The options in use.
    pub fn options(&self) -> &RenderOptions {
        &self.options
    }

    /// Attach a texture to a geometry (used where that geometry has texture coordinates).
    pub fn set_texture(&mut self, geometry: usize, texture: Arc<Texture>) {
        if let Some(slot) = self.textures.get_mut(geometry) {
            *slot = Some(texture);
        }
    }

    /// Draw a pose into a new picture.
    pub fn render(&mut self, pose: &Pose) -> RgbImage {
        let mut img = RgbImage::new(self.options.width, self.options.height);
        self.render_into(pose, &mut img);
        img
    }

    /// Draw a pose into `img` (resized to the configured size when it differs). Allocates
    /// nothing once the buffers have grown to the avatar's size.
    pub fn render_into(&mut self, pose: &Pose, img: &mut RgbImage) {
        let (w, h) = (self.options.width, self.options.height);
        if img.dimensions() != (w, h) {
            *img = RgbImage::new(w, h);
        }
        let n = self.options.supersample as usize;
        self.buffers.reset(w as usize * n, h as usize * n);
        self.deferred.clear();
        for (index, mesh) in pose.meshes.iter().enumerate() {
            self.draw_mesh(index, mesh);
        }
        // Back faces of two-sided meshes are mostly hidden behind front faces (the inside of
        // a head, the far side of an eyeball): after the front faces, a coarse per-tile depth
        // test rejects those that cannot change a sample. The z-buffer makes the drawing
        // order irrelevant (up to exact depth ties).
        if !self.deferred.is_empty() {
            self.buffers.build_tile_max();
            let deferred = std::mem::take(&mut self.deferred);
            for d in &deferred {
                if self.buffers.occluded(&d.screen) {
                    continue;
                }
                let Some(mesh) = pose.meshes.get(d.mesh as usize) else { continue };
                let Some(info) = self.geometries.get(mesh.geometry) else { continue };
                let Some(tri) = info.triangles.get(d.triangle as usize) else { continue };
                let has_texture = self.textures.get(mesh.geometry).is_some_and(|t| t.is_some());
                let uvs = info.corner_uvs.as_ref().filter(|_| has_texture);
                let corner_uv = uvs.and_then(|u| u.get(d.triangle as usize)).copied().unwrap_or([Vec2::ZERO; 3]);
                let ([n0, n1, n2], [v0, v1, v2], [u0, u1, u2]) = (d.normals, *tri, corner_uv);
                let corner = |nrm, vert, uv| Corner { nrm, ..mesh_corner(mesh, vert, uv) };
                let corners = [corner(n0, v0, u0), corner(n1, v1, u1), corner(n2, v2, u2)];
                let meta =
                    TriMeta { geometry: mesh.geometry as u32, mesh: d.mesh, source: d.triangle, two_sided: true };
                self.buffers.push_triangle(d.screen, d.area, corners, meta);
            }
            self.deferred = deferred;
        }
        self.resolve(img);
    }
}
