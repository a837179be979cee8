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

use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3, Vec3A, Vec4};
use image::RgbImage;

use super::camera::{Camera, View};
use super::texture::Texture;
use super::{neutral_pose, RenderError};
use crate::animate::normals::{CreaseScratch, CreaseTable};
use crate::face::{Avatar, Material, Pose};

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

/// A VRML Material prepared for shading.
#[derive(Clone, Debug)]
struct ShadeMaterial {
    diffuse: Vec3A,
    specular: Vec3A,
    emissive: Vec3A,
    ambient: f32,
    exponent: f32,
    has_specular: bool,
    /// `x^exponent` over the only arguments the shader evaluates it at.
    lobe: SpecularLobe,
}

/// `x^e` tabulated on `[start, 1]` with linear interpolation, for the specular lobe.
///
/// The shader only evaluates `(N·H)^e` where the product with the light and material colours
/// reaches [`SPECULAR_EPSILON`] (`N·H >= (ε / s)^(1/e)`, `s <= ` the material's largest specular
/// channel since light colours are at most 1), so `start = (ε / s_max)^(1/e)` covers every call.
/// Linear interpolation errs by at most `h² max|f''| / 8` with `h = (1 - start) / N`; since
/// `1 - start <= ln(1/ε) / e` and `f'' <= e²`, that is `(ln(1/ε) / N)² / 8`, about 6e-6 with
/// `N =` [`LOBE_SEGMENTS`] for any exponent: far below an 8-bit step (4e-3). `powf` was 4 % of a
/// frame's instructions.
#[derive(Clone, Debug)]
struct SpecularLobe {
    start: f32,
    /// Segments per unit of `x`.
    scale: f32,
    exponent: f32,
    values: Vec<f32>,
}

/// Segments of [`SpecularLobe`].
const LOBE_SEGMENTS: usize = 1024;

impl SpecularLobe {
    fn new(exponent: f32, largest_specular: f32) -> Self {
        let start = if largest_specular > SPECULAR_EPSILON {
            (SPECULAR_EPSILON / largest_specular).powf(1.0 / exponent).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let width = 1.0 - start;
        let scale = if width > 0.0 { LOBE_SEGMENTS as f32 / width } else { 0.0 };
        let values =
            (0..=LOBE_SEGMENTS).map(|i| (start + width * i as f32 / LOBE_SEGMENTS as f32).powf(exponent)).collect();
        SpecularLobe { start, scale, exponent, values }
    }

    /// `x^exponent` for `x` in `[0, 1]` (tabulated from `start` on, exact below it).
    #[inline]
    fn eval(&self, x: f32) -> f32 {
        let t = (x - self.start) * self.scale;
        if !(t >= 0.0) {
            return x.max(0.0).powf(self.exponent);
        }
        let t = t.min(LOBE_SEGMENTS as f32);
        let i = (t as usize).min(LOBE_SEGMENTS - 1);
        let f = t - i as f32;
        match (self.values.get(i), self.values.get(i + 1)) {
            (Some(&a), Some(&b)) => a + (b - a) * f,
            _ => x.powf(self.exponent),
        }
    }
}

impl ShadeMaterial {
    fn new(m: &Material) -> Self {
        let clamp = |v: Vec3| if v.is_finite() { v.clamp(Vec3::ZERO, Vec3::ONE) } else { Vec3::ZERO };
        let unit = |v: f32| if v.is_finite() { v.clamp(0.0, 1.0) } else { 0.0 };
        let specular = clamp(m.specular);
        // VRML: exponent = 128 x shininess; at least 1 so shininess 0 is a broad lobe rather
        // than a constant.
        let exponent = (unit(m.shininess) * 128.0).max(1.0);
        ShadeMaterial {
            diffuse: clamp(m.diffuse).into(),
            specular: specular.into(),
            emissive: clamp(m.emissive).into(),
            ambient: unit(m.ambient_intensity),
            exponent,
            has_specular: specular.max_element() > 0.0,
            lobe: SpecularLobe::new(exponent, specular.max_element()),
        }
    }
}

/// A light prepared for shading (world-space direction).
#[derive(Clone, Copy, Debug)]
struct WorldLight {
    l: Vec3A,
    diffuse: Vec3A,
    ambient: Vec3A,
}

/// One vertex during clipping.
#[derive(Clone, Copy, Debug, Default)]
struct ClipVert {
    clip: Vec4,
    pos: Vec3A,
    nrm: Vec3A,
    uv: Vec2,
}

impl ClipVert {
    fn lerp(a: &ClipVert, b: &ClipVert, t: f32) -> ClipVert {
        ClipVert {
            clip: a.clip.lerp(b.clip, t),
            pos: a.pos.lerp(b.pos, t),
            nrm: a.nrm.lerp(b.nrm, t),
            uv: a.uv.lerp(b.uv, t),
        }
    }
}

/// Signed distances to the clip planes (inside >= 0): near, and the guard band.
fn plane_distance(c: Vec4, plane: usize) -> f32 {
    match plane {
        0 => c.z,
        1 => GUARD * c.w - c.x,
        2 => GUARD * c.w + c.x,
        3 => GUARD * c.w - c.y,
        _ => GUARD * c.w + c.y,
    }
}
const NUM_PLANES: usize = 5;

fn outcode(c: Vec4) -> u8 {
    if !c.is_finite() {
        return 0xff;
    }
    let mut code = 0;
    for p in 0..NUM_PLANES {
        if plane_distance(c, p) < 0.0 {
            code |= 1 << p;
        }
    }
    code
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

/// A vertex on the sample grid: snapped position (1/`SUB` sample, y down), depth, 1/w.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct ScreenVert {
    x: i64,
    y: i64,
    z: f32,
    inv_w: f32,
}

/// Perspective division and viewport transform onto the `sw` x `sh` sample grid, snapped to
/// 1/`SUB` sample. Shared vertices (projected once per mesh) and the corners of clipped
/// triangles go through this one function, so a vertex lands on the same fixed-point position
/// whichever triangle uses it.
#[inline]
fn project(c: Vec4, sw: f32, sh: f32) -> Option<ScreenVert> {
    // Also rejects NaN.
    if c.w.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let iw = 1.0 / c.w;
    let fx = (c.x * iw * 0.5 + 0.5) * sw;
    let fy = (0.5 - c.y * iw * 0.5) * sh;
    Some(ScreenVert {
        x: (fx * SUB as f32).round() as i64,
        y: (fy * SUB as f32).round() as i64,
        z: c.z * iw,
        inv_w: iw,
    })
}

/// What shading needs of one triangle corner.
#[derive(Clone, Copy, Debug, Default)]
struct Corner {
    pos: Vec3A,
    nrm: Vec3A,
    uv: Vec2,
    /// Mesh vertex index, or [`NO_VERTEX`].
    vert: u32,
}

/// Which surface a triangle belongs to.
#[derive(Clone, Copy, Debug)]
struct TriMeta {
    geometry: u32,
    /// Index of the mesh in the pose.
    mesh: u32,
    /// Index of the source triangle in its geometry (shared by the pieces of a clipped one).
    source: u32,
    two_sided: bool,
}

/// A triangle that reached the sample buffer, with what shading needs.
#[derive(Clone, Copy, Debug)]
struct RasterTri {
    /// Corner 0 in sample units.
    x0: f32,
    y0: f32,
    /// Screen-space barycentric weights of corners 1 and 2 as gradients from corner 0:
    /// `l = g[0]·(x - x0) + g[1]·(y - y0)`.
    l1: [f32; 2],
    l2: [f32; 2],
    inv_w: [f32; 3],
    corners: [Corner; 3],
    meta: TriMeta,
}

impl RasterTri {
    /// Whether `other` continues the same smooth surface: same mesh and a shared vertex with
    /// the same texture coordinate (or a piece of the same clipped triangle). Such triangles
    /// interpolate the same normals across their shared edge, so one shading sample serves
    /// a pixel they split.
    fn continues(&self, other: &RasterTri) -> bool {
        if self.meta.mesh != other.meta.mesh {
            return false;
        }
        if self.meta.source == other.meta.source {
            return true;
        }
        self.corners
            .iter()
            .any(|a| a.vert != NO_VERTEX && other.corners.iter().any(|b| b.vert == a.vert && b.uv == a.uv))
    }
}

/// Edge function of edge a->b at p (fixed point, y down): positive on the inside of a
/// triangle whose vertices run clockwise as displayed. A front face (counter-clockwise seen
/// from outside, VRML97) runs counter-clockwise on screen too, so its orient is negative.
#[inline]
fn orient(ax: i64, ay: i64, bx: i64, by: i64, px: i64, py: i64) -> i64 {
    (bx - ax) * (py - ay) - (by - ay) * (px - ax)
}

/// Top-left rule for a positively oriented triangle (y down): a top edge is horizontal and
/// runs in +x; a left edge runs upwards (-y).
#[inline]
fn is_top_left(ax: i64, ay: i64, bx: i64, by: i64) -> bool {
    (ay == by && bx > ax) || by < ay
}

/// The supersampled coverage/depth buffer and the frame's triangles.
///
/// Each sample row remembers the span of columns triangles touched this frame, so the next
/// frame clears only those and the resolve fills the rest of the picture with the background
/// without reading the buffer.
#[derive(Debug, Default)]
struct Buffers {
    sw: usize,
    sh: usize,
    depth: Vec<f32>,
    ids: Vec<u32>,
    /// Per sample row: columns `span_lo..span_hi` may hold triangle samples (empty when
    /// `span_lo >= span_hi`); everything else is at its cleared value.
    span_lo: Vec<u32>,
    span_hi: Vec<u32>,
    tris: Vec<RasterTri>,
    /// Farthest depth of each `TILE` x `TILE` tile (infinite where a sample is empty), as
    /// of the last [`Buffers::build_tile_max`].
    tile_max: Vec<f32>,
    tiles_w: usize,
}

impl Buffers {
    fn reset(&mut self, sw: usize, sh: usize) {
        let n = sw * sh;
        if self.sw != sw || self.sh != sh || self.depth.len() != n || self.ids.len() != n || self.span_lo.len() != sh {
            self.sw = sw;
            self.sh = sh;
            self.depth.clear();
            self.depth.resize(n, f32::INFINITY);
            self.ids.clear();
            self.ids.resize(n, EMPTY);
            self.span_lo.clear();
            self.span_lo.resize(sh, u32::MAX);
            self.span_hi.clear();
            self.span_hi.resize(sh, 0);
        } else {
            for (row, (lo, hi)) in self.span_lo.iter_mut().zip(self.span_hi.iter_mut()).enumerate() {
                if *lo < *hi {
                    let range = row * sw + *lo as usize..row * sw + (*hi as usize).min(sw);
                    if let Some(d) = self.depth.get_mut(range.clone()) {
                        d.fill(f32::INFINITY);
                    }
                    if let Some(i) = self.ids.get_mut(range) {
                        i.fill(EMPTY);
                    }
                }
                *lo = u32::MAX;
                *hi = 0;
            }
        }
        self.tris.clear();
    }

    /// Compute every tile's farthest depth from the buffer as it is now.
    fn build_tile_max(&mut self) {
        let (sw, sh) = (self.sw, self.sh);
        let (tw, th) = (sw.div_ceil(TILE), sh.div_ceil(TILE));
        self.tiles_w = tw;
        self.tile_max.clear();
        self.tile_max.resize(tw * th, f32::INFINITY);
        for ty in 0..th {
            let rows = ty * TILE..((ty + 1) * TILE).min(sh);
            // Columns covered by every row of the tile row: outside them some sample is empty.
            let (mut lo, mut hi) = (0usize, sw);
            for r in rows.clone() {
                let (a, b) =
                    (self.span_lo.get(r).copied().unwrap_or(u32::MAX), self.span_hi.get(r).copied().unwrap_or(0));
                lo = lo.max(a as usize);
                hi = hi.min(b as usize);
            }
            if lo >= hi {
                continue;
            }
            for tx in lo / TILE..hi.min(sw).div_ceil(TILE) {
                let cols = tx * TILE..((tx + 1) * TILE).min(sw);
                if cols.start < lo || cols.end > hi {
                    continue;
                }
                let mut far = f32::NEG_INFINITY;
                for r in rows.clone() {
                    if let Some(d) = self.depth.get(r * sw + cols.start..r * sw + cols.end) {
                        far = d.iter().fold(far, |m, &v| if v > m { v } else { m });
                    }
                }
                if let Some(t) = self.tile_max.get_mut(ty * tw + tx) {
                    *t = far;
                }
            }
        }
    }

    /// Whether a triangle lies behind every sample of every tile its bounding box touches
    /// (so rasterising it could not change a sample). Exact: depth is affine over the
    /// triangle, so no sample of it is nearer than its nearest corner.
    fn occluded(&self, s: &[ScreenVert; 3]) -> bool {
        let near = s[0].z.min(s[1].z).min(s[2].z);
        if !near.is_finite() || self.tiles_w == 0 {
            return false;
        }
        let half = SUB / 2;
        let first = |lo: i64| -((-(lo - half)).div_euclid(SUB));
        let last = |hi: i64| (hi - half).div_euclid(SUB);
        let x0 = first(s[0].x.min(s[1].x).min(s[2].x)).max(0);
        let x1 = last(s[0].x.max(s[1].x).max(s[2].x)).min(self.sw as i64 - 1);
        let y0 = first(s[0].y.min(s[1].y).min(s[2].y)).max(0);
        let y1 = last(s[0].y.max(s[1].y).max(s[2].y)).min(self.sh as i64 - 1);
        if x0 > x1 || y0 > y1 {
            return true;
        }
        let t = TILE as i64;
        (y0 / t..=y1 / t).all(|ty| {
            (x0 / t..=x1 / t)
                .all(|tx| self.tile_max.get(ty as usize * self.tiles_w + tx as usize).is_some_and(|&far| far < near))
        })
    }

    /// Record a triangle (snapped corners, signed doubled area `area`, nonzero) and
    /// scan-convert it. Returns whether any sample centre lay inside it.
    fn push_triangle(&mut self, s: [ScreenVert; 3], area: i64, corners: [Corner; 3], meta: TriMeta) -> bool {
        let Ok(id) = u32::try_from(self.tris.len()) else { return false };
        if id == EMPTY || area == 0 {
            return false;
        }
        // Rasterise with positive orientation.
        let ([s0, s1, s2], [c0, c1, c2]) = (s, corners);
        let (s, corners) = if area < 0 { ([s0, s2, s1], [c0, c2, c1]) } else { ([s0, s1, s2], [c0, c1, c2]) };
        let (x, y) = (s.map(|v| v.x), s.map(|v| v.y));
        let inv = SUB as f64 / area.unsigned_abs() as f64;
        let grad = |d: i64| (d as f64 * inv) as f32;
        self.tris.push(RasterTri {
            x0: x[0] as f32 / SUB as f32,
            y0: y[0] as f32 / SUB as f32,
            l1: [grad(y[2] - y[0]), grad(x[0] - x[2])],
            l2: [grad(y[0] - y[1]), grad(x[1] - x[0])],
            inv_w: s.map(|v| v.inv_w),
            corners,
            meta,
        });
        let covered = self.rasterize(x, y, s.map(|v| v.z), id);
        if !covered {
            self.tris.pop();
        }
        covered
    }

    /// Scan-convert one triangle (vertices already snapped, positively oriented). Returns
    /// whether any sample centre lay inside it (whatever the depth test said).
    fn rasterize(&mut self, x: [i64; 3], y: [i64; 3], z: [f32; 3], id: u32) -> bool {
        let area = orient(x[0], y[0], x[1], y[1], x[2], y[2]);
        if area <= 0 {
            return false;
        }
        let half = SUB / 2;
        let min_x = x[0].min(x[1]).min(x[2]);
        let max_x = x[0].max(x[1]).max(x[2]);
        let min_y = y[0].min(y[1]).min(y[2]);
        let max_y = y[0].max(y[1]).max(y[2]);
        // Sample i has its centre at i*SUB + SUB/2.
        let first = |lo: i64| -((-(lo - half)).div_euclid(SUB));
        let last = |hi: i64| (hi - half).div_euclid(SUB);
        let x0 = first(min_x).max(0);
        let x1 = last(max_x).min(self.sw as i64 - 1);
        let y0 = first(min_y).max(0);
        let y1 = last(max_y).min(self.sh as i64 - 1);
        if x0 > x1 || y0 > y1 {
            return false;
        }
        let px = x0 * SUB + half;
        let py = y0 * SUB + half;
        // Edge a->b: its function at the first sample (top-left biased) and its steps.
        let edge = |(ax, ay): (i64, i64), (bx, by): (i64, i64)| {
            let bias = if is_top_left(ax, ay, bx, by) { 0 } else { -1 };
            (orient(ax, ay, bx, by, px, py) + bias, -(by - ay) * SUB, (bx - ax) * SUB)
        };
        // Edges opposite each vertex: e0 = v1->v2, e1 = v2->v0, e2 = v0->v1.
        let (v0, v1, v2) = ((x[0], y[0]), (x[1], y[1]), (x[2], y[2]));
        let edges = [edge(v1, v2), edge(v2, v0), edge(v0, v1)];
        let mut row = edges.map(|e| e.0);
        let step_x = edges.map(|e| e.1);
        let step_y = edges.map(|e| e.2);
        // Depth is affine in screen space: z = z0 + l1 (z1 - z0) + l2 (z2 - z0).
        let inv_area = 1.0 / area as f64;
        let (dz1, dz2) = (f64::from(z[1] - z[0]), f64::from(z[2] - z[0]));
        let w1 = orient(x[2], y[2], x[0], y[0], px, py) as f64;
        let w2 = orient(x[0], y[0], x[1], y[1], px, py) as f64;
        let mut z_row = f64::from(z[0]) + (w1 * dz1 + w2 * dz2) * inv_area;
        let dzdx = ((step_x[1] as f64) * dz1 + (step_x[2] as f64) * dz2) * inv_area;
        let dzdy = ((step_y[1] as f64) * dz1 + (step_y[2] as f64) * dz2) * inv_area;
        let (lo, hi) = (x0 as usize, x1 as usize + 1);
        let sw = self.sw;
        let mut covered = false;
        for sy in y0 as usize..=y1 as usize {
            let range = sy * sw + lo..sy * sw + hi;
            let (Some(depth), Some(ids)) = (self.depth.get_mut(range.clone()), self.ids.get_mut(range)) else {
                break;
            };
            let [mut w0, mut w1, mut w2] = row;
            let mut zf = z_row;
            let mut inside_row = false;
            for (d, slot) in depth.iter_mut().zip(ids.iter_mut()) {
                if (w0 | w1 | w2) >= 0 {
                    inside_row = true;
                    let zs = zf as f32;
                    if zs < *d {
                        *d = zs;
                        *slot = id;
                    }
                } else if inside_row {
                    // Convex: once out again, the rest of the row is outside.
                    break;
                }
                w0 += step_x[0];
                w1 += step_x[1];
                w2 += step_x[2];
                zf += dzdx;
            }
            if inside_row {
                covered = true;
                if let (Some(a), Some(b)) = (self.span_lo.get_mut(sy), self.span_hi.get_mut(sy)) {
                    *a = (*a).min(lo as u32);
                    *b = (*b).max(hi as u32);
                }
            }
            row[0] += step_y[0];
            row[1] += step_y[1];
            row[2] += step_y[2];
            z_row += dzdy;
        }
        covered
    }
}

/// One distinct triangle (or the background) among the samples of a pixel, see
/// [`Renderer::resolve_mixed`].
#[derive(Clone, Copy, Debug)]
struct Group {
    id: u32,
    /// Samples it covers and the sum of their centres.
    count: u32,
    sum: (f32, f32),
    /// Rank (after sorting) of the leader of its continuous surface (`usize::MAX`: none yet).
    leader: usize,
    /// As the leader: samples of the whole surface and the sum of their centres.
    total: u32,
    centre: (f32, f32),
}

impl Default for Group {
    fn default() -> Self {
        Group { id: EMPTY, count: 0, sum: (0.0, 0.0), leader: usize::MAX, total: 0, centre: (0.0, 0.0) }
    }
}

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
    screen: Vec<ScreenVert>,
    /// World positions in SIMD layout, for the crease normals.
    world: Vec<Vec3A>,
    crease: CreaseScratch,
    /// Per-corner normals of the mesh being drawn when its geometry has creases.
    corner_normals: Vec<[Vec3; 3]>,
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
        };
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

    fn draw_mesh(&mut self, index: usize, mesh: &crate::face::PosedMesh) {
        let Some(info) = self.geometries.get(mesh.geometry) else { return };
        let Ok(mesh_id) = u32::try_from(index) else { return };
        let mirrored = self.mirrored.get(mesh.instance).copied().unwrap_or(false);
        let has_texture = self.textures.get(mesh.geometry).is_some_and(|t| t.is_some());
        let uvs = info.corner_uvs.as_ref().filter(|_| has_texture);
        let (sw, sh) = (self.buffers.sw as f32, self.buffers.sh as f32);

        // Vertex stage: clip coordinates, outcodes, and the snapped screen position of every
        // vertex inside all planes, once per vertex.
        let scratch = &mut self.scratch;
        let vp = self.view_proj;
        scratch.clip.clear();
        scratch.codes.clear();
        scratch.screen.clear();
        for &p in &mesh.positions {
            let c = vp * p.extend(1.0);
            let mut code = outcode(c);
            let screen = if code == 0 {
                project(c, sw, sh).unwrap_or_else(|| {
                    code = CODE_UNPROJECTABLE;
                    ScreenVert::default()
                })
            } else {
                ScreenVert::default()
            };
            scratch.clip.push(c);
            scratch.codes.push(code);
            scratch.screen.push(screen);
        }
        // Normals across creases: one per corner from the current world positions (a mirroring
        // instance transform turns the world winding around, hence the sign).
        scratch.corner_normals.clear();
        if let Some(table) = &info.crease {
            scratch.world.clear();
            scratch.world.extend(mesh.positions.iter().map(|&p| Vec3A::from(p)));
            let sign = if mirrored { -1.0 } else { 1.0 };
            table.corner_normals(
                &scratch.world,
                &info.triangles,
                &mut scratch.crease,
                |n| Vec3::from(n) * sign,
                &mut scratch.corner_normals,
            );
        }
        let corner_normals = &scratch.corner_normals;
        // The corners of triangle `t`, with its per-corner normals across creases.
        let corners_of = |t: usize, &[v0, v1, v2]: &[u32; 3], [u0, u1, u2]: [Vec2; 3]| {
            let [c0, c1, c2] = [mesh_corner(mesh, v0, u0), mesh_corner(mesh, v1, u1), mesh_corner(mesh, v2, u2)];
            match corner_normals.get(t) {
                Some(&[n0, n1, n2]) => [
                    Corner { nrm: Vec3A::from(n0), ..c0 },
                    Corner { nrm: Vec3A::from(n1), ..c1 },
                    Corner { nrm: Vec3A::from(n2), ..c2 },
                ],
                None => [c0, c1, c2],
            }
        };

        let meta_of = |t: usize| TriMeta {
            geometry: mesh.geometry as u32,
            mesh: mesh_id,
            source: t as u32,
            two_sided: !info.solid,
        };
        for (t, tri) in info.triangles.iter().enumerate() {
            let idx = tri.map(|i| i as usize);
            let (Some(&k0), Some(&k1), Some(&k2)) =
                (scratch.codes.get(idx[0]), scratch.codes.get(idx[1]), scratch.codes.get(idx[2]))
            else {
                continue;
            };
            if k0 & k1 & k2 != 0 {
                continue;
            }
            let corner_uv = uvs.and_then(|u| u.get(t)).copied().unwrap_or([Vec2::ZERO; 3]);
            if (k0 | k1 | k2) == 0 {
                // The common case: no clipping, corners already projected.
                let (Some(&s0), Some(&s1), Some(&s2)) =
                    (scratch.screen.get(idx[0]), scratch.screen.get(idx[1]), scratch.screen.get(idx[2]))
                else {
                    continue;
                };
                let area = orient(s0.x, s0.y, s1.x, s1.y, s2.x, s2.y);
                if area == 0 {
                    continue;
                }
                if (area < 0) == mirrored {
                    // Back face: culled, or drawn in the second pass.
                    if !info.solid {
                        let normals = corners_of(t, tri, corner_uv).map(|c| c.nrm);
                        self.deferred.push(Deferred {
                            screen: [s0, s1, s2],
                            area,
                            mesh: mesh_id,
                            triangle: t as u32,
                            normals,
                        });
                    }
                    continue;
                }
                let corners = corners_of(t, tri, corner_uv);
                self.buffers.push_triangle([s0, s1, s2], area, corners, meta_of(t));
            } else {
                let (Some(&c0), Some(&c1), Some(&c2)) =
                    (scratch.clip.get(idx[0]), scratch.clip.get(idx[1]), scratch.clip.get(idx[2]))
                else {
                    continue;
                };
                let vert = |c: Corner, clip: Vec4| ClipVert { clip, pos: c.pos, nrm: c.nrm, uv: c.uv };
                let [a0, a1, a2] = corners_of(t, tri, corner_uv);
                let verts = [vert(a0, c0), vert(a1, c1), vert(a2, c2)];
                let mut poly = [ClipVert::default(); MAX_CLIP_VERTS];
                let count = clip_polygon(&verts, &mut poly);
                // A fan around the first vertex (nothing when fewer than 3 are left).
                let Some((&first, rest)) = poly.get(..count).and_then(|p| p.split_first()) else { continue };
                for pair in rest.windows(2) {
                    // Always two: `windows(2)`.
                    let &[second, third] = pair else { continue };
                    let piece = [first, second, third];
                    let Some(s) = project_all(&piece, sw, sh) else { continue };
                    let area = orient(s[0].x, s[0].y, s[1].x, s[1].y, s[2].x, s[2].y);
                    if area == 0 || ((area < 0) == mirrored && info.solid) {
                        continue;
                    }
                    let corners = piece.map(|v| Corner { pos: v.pos, nrm: v.nrm, uv: v.uv, vert: NO_VERTEX });
                    self.buffers.push_triangle(s, area, corners, meta_of(t));
                }
            }
        }
    }

    /// Box-filter the samples into the picture. A pixel covered by one triangle, or by
    /// triangles of one continuous surface ([`RasterTri::continues`]), is shaded once; a pixel
    /// on a silhouette is shaded once per surface, at the centroid of that surface's samples,
    /// weighted by its sample count and mixed with the background.
    fn resolve(&self, img: &mut RgbImage) {
        let n = self.options.supersample as usize;
        let nn = n * n;
        let sw = self.buffers.sw;
        let bg = Vec3A::from(self.options.background.clamp(Vec3::ZERO, Vec3::ONE));
        let bg_px = quantise(bg);
        let width = self.options.width as usize;
        let half = n as f32 * 0.5;
        let mut id_buf = [EMPTY; MAX_PIXEL_SAMPLES];
        // The samples of one pixel, row-major. Never empty and at most MAX_PIXEL_SAMPLES: the
        // constructor keeps `supersample` in 1..=MAX_SUPERSAMPLE.
        let Some(ids) = id_buf.get_mut(..nn).filter(|ids| !ids.is_empty()) else { return };
        // Sample centres inside a pixel, row-major (computed once: an integer division per
        // sample of every silhouette pixel was measurable).
        let mut centres = [(0f32, 0f32); MAX_PIXEL_SAMPLES];
        for (j, c) in centres.iter_mut().enumerate().take(nn) {
            *c = ((j % n) as f32 + 0.5, (j / n) as f32 + 0.5);
        }
        for (py, row) in img.chunks_exact_mut(width * 3).enumerate() {
            // Pixels this row's samples may cover; the rest is background.
            let (mut lo, mut hi) = (width, 0usize);
            for sy in py * n..py * n + n {
                if let (Some(&a), Some(&b)) = (self.buffers.span_lo.get(sy), self.buffers.span_hi.get(sy)) {
                    if a < b {
                        lo = lo.min(a as usize / n);
                        hi = hi.max((b as usize).div_ceil(n));
                    }
                }
            }
            let hi = hi.min(width);
            let lo = lo.min(hi);
            let (left, rest) = row.split_at_mut(lo * 3);
            let (middle, right) = rest.split_at_mut((hi - lo) * 3);
            for out in left.chunks_exact_mut(3).chain(right.chunks_exact_mut(3)) {
                out.copy_from_slice(&bg_px);
            }
            for (px, out) in (lo..hi).zip(middle.chunks_exact_mut(3)) {
                // `ids` holds n x n: exactly n rows of n.
                for (sy, dst) in ids.chunks_exact_mut(n).enumerate() {
                    let base = (py * n + sy) * sw + px * n;
                    match self.buffers.ids.get(base..base + n) {
                        Some(src) => dst.copy_from_slice(src),
                        None => dst.fill(EMPTY),
                    }
                }
                // Never empty (checked above).
                let Some((&first, rest)) = ids.split_first() else { continue };
                let colour = if rest.iter().all(|&i| i == first) {
                    if first == EMPTY {
                        out.copy_from_slice(&bg_px);
                        continue;
                    }
                    self.shade_id(first, (px * n) as f32 + half, (py * n) as f32 + half)
                } else {
                    self.resolve_mixed(ids, &centres, (px * n) as f32, (py * n) as f32, bg)
                };
                out.copy_from_slice(&quantise(colour));
            }
        }
    }

    /// The colour of a pixel whose samples (`ids`, row-major, centred at `centres` from the
    /// pixel's corner at sample position `x0`, `y0`) hold more than one triangle or the
    /// background.
    fn resolve_mixed(
        &self,
        ids: &[u32],
        centres: &[(f32, f32); MAX_PIXEL_SAMPLES],
        x0: f32,
        y0: f32,
        bg: Vec3A,
    ) -> Vec3A {
        // Distinct ids with their sample counts and sample-centre sums; at most one per sample,
        // and there are at most MAX_PIXEL_SAMPLES samples (the zip with `centres`).
        let mut groups = [Group::default(); MAX_PIXEL_SAMPLES];
        let mut k = 0;
        for (&s, &(cx, cy)) in ids.iter().zip(centres) {
            let slot = match groups.iter().take(k).position(|g| g.id == s) {
                Some(slot) => slot,
                None => {
                    k += 1;
                    k - 1
                }
            };
            // Always present: slot < k <= MAX_PIXEL_SAMPLES.
            let Some(g) = groups.get_mut(slot) else { break };
            g.id = s;
            g.count += 1;
            g.sum.0 += cx;
            g.sum.1 += cy;
        }
        let Some(groups) = groups.get_mut(..k) else { return bg };
        // Largest first, so a surface is shaded with the triangle covering most of it (stable:
        // equal counts keep the order of first appearance).
        groups.sort_by_key(|g| std::cmp::Reverse(g.count));
        // Group the triangles into continuous surfaces; each group keeps its leader's rank.
        let mut acc = Vec3A::ZERO;
        for rank in 0..groups.len() {
            // Always present: rank < groups.len().
            let Some((before, rest)) = groups.split_at_mut_checked(rank) else { break };
            let Some((a, _)) = rest.split_first_mut() else { break };
            if a.id == EMPTY {
                acc += bg * a.count as f32;
                continue;
            }
            let tri_a = self.buffers.tris.get(a.id as usize);
            let joined = before.iter().find(|b| {
                b.id != EMPTY
                    && match (tri_a, self.buffers.tris.get(b.id as usize)) {
                        (Some(ta), Some(tb)) => ta.continues(tb),
                        _ => false,
                    }
            });
            let l = joined.map_or(rank, |b| b.leader);
            a.leader = l;
            let (count, sum) = (a.count, a.sum);
            // A joined group's leader ranks before it.
            let leader = if l == rank { Some(a) } else { before.get_mut(l) };
            if let Some(g) = leader {
                g.total += count;
                g.centre.0 += sum.0;
                g.centre.1 += sum.1;
            }
        }
        for (rank, g) in groups.iter().enumerate() {
            if g.leader == rank && g.total > 0 {
                let c = g.total as f32;
                acc += self.shade_id(g.id, x0 + g.centre.0 / c, y0 + g.centre.1 / c) * c;
            }
        }
        acc / ids.len().max(1) as f32
    }

    fn shade_id(&self, id: u32, x: f32, y: f32) -> Vec3A {
        match self.buffers.tris.get(id as usize) {
            Some(t) => self.shade(t, x, y),
            None => self.options.background.into(),
        }
    }

    /// VRML97 lighting at sample-space point (x, y) of a triangle (perspective-correct
    /// attributes; the point may lie a little outside the triangle, see [`Self::resolve`]).
    fn shade(&self, t: &RasterTri, x: f32, y: f32) -> Vec3A {
        let (dx, dy) = (x - t.x0, y - t.y0);
        let l1 = t.l1[0] * dx + t.l1[1] * dy;
        let l2 = t.l2[0] * dx + t.l2[1] * dy;
        let q = [(1.0 - l1 - l2) * t.inv_w[0], l1 * t.inv_w[1], l2 * t.inv_w[2]];
        let s = q[0] + q[1] + q[2];
        let b = if s > 0.0 && s.is_finite() {
            let r = 1.0 / s;
            [q[0] * r, q[1] * r, q[2] * r]
        } else {
            [1.0 / 3.0; 3]
        };
        let [c0, c1, c2] = &t.corners;
        let p = c0.pos * b[0] + c1.pos * b[1] + c2.pos * b[2];
        let mut nrm = normalize_or(c0.nrm * b[0] + c1.nrm * b[1] + c2.nrm * b[2], Vec3A::Z);
        let v = normalize_or(self.eye - p, Vec3A::Z);
        if t.meta.two_sided && nrm.dot(v) < 0.0 {
            nrm = -nrm;
        }
        let Some(m) = self.materials.get(t.meta.geometry as usize) else { return Vec3A::ZERO };
        let diffuse = match self.textures.get(t.meta.geometry as usize) {
            Some(Some(tex)) => tex.sample(c0.uv * b[0] + c1.uv * b[1] + c2.uv * b[2]).into(),
            _ => m.diffuse,
        };
        let mut c = m.emissive + self.ambient_light * diffuse * m.ambient;
        let cutoffs = self.specular_cutoff.get(t.meta.geometry as usize * self.lights.len()..).unwrap_or(&[]);
        for (k, light) in self.lights.iter().enumerate() {
            let ndl = nrm.dot(light.l);
            if ndl > 0.0 {
                c += light.diffuse * diffuse * ndl;
                if m.has_specular {
                    let h = normalize_or(light.l + v, nrm);
                    let ndh = nrm.dot(h);
                    // Skipped where it would not reach a quarter of an 8-bit step.
                    if ndh > 0.0 && ndh >= cutoffs.get(k).copied().unwrap_or(0.0) {
                        c += light.diffuse * m.specular * m.lobe.eval(ndh);
                    }
                }
            }
        }
        c
    }
}

/// Corner `vert` of a posed mesh (missing or non-finite data replaced).
#[inline]
fn mesh_corner(mesh: &crate::face::PosedMesh, vert: u32, uv: Vec2) -> Corner {
    let i = vert as usize;
    Corner {
        pos: mesh.positions.get(i).copied().unwrap_or(Vec3::ZERO).into(),
        nrm: mesh.normals.get(i).copied().filter(|n| n.is_finite()).unwrap_or(Vec3::Z).into(),
        uv,
        vert,
    }
}

/// `v / |v|`, or `fallback` for a zero or non-finite vector.
#[inline]
fn normalize_or(v: Vec3A, fallback: Vec3A) -> Vec3A {
    let l2 = v.dot(v);
    if l2 > 0.0 && l2.is_finite() {
        v * (1.0 / l2.sqrt())
    } else {
        fallback
    }
}

/// 0..1 to 0..255, rounded.
#[inline]
fn quantise(v: Vec3A) -> [u8; 3] {
    // Lane-wise max/min: a NaN channel becomes 0, as `f32::clamp` then `as u8` would give.
    let q = v.clamp(Vec3A::ZERO, Vec3A::ONE) * 255.0 + 0.5;
    [q.x as u8, q.y as u8, q.z as u8]
}

/// Project the three corners of a clipped piece (None when one is not in front of the eye).
fn project_all(v: &[ClipVert; 3], sw: f32, sh: f32) -> Option<[ScreenVert; 3]> {
    Some([project(v[0].clip, sw, sh)?, project(v[1].clip, sw, sh)?, project(v[2].clip, sw, sh)?])
}

/// Clip a triangle against the near plane and the guard band. Returns the vertex count.
fn clip_polygon(tri: &[ClipVert; 3], out: &mut [ClipVert; MAX_CLIP_VERTS]) -> usize {
    let mut a = [ClipVert::default(); MAX_CLIP_VERTS];
    let mut na = 3;
    a[..3].copy_from_slice(tri);
    let mut b = [ClipVert::default(); MAX_CLIP_VERTS];
    for plane in 0..NUM_PLANES {
        let mut nb = 0;
        // Appends to `b`, dropping what does not fit.
        let mut push = |v: ClipVert| {
            if let Some(slot) = b.get_mut(nb) {
                *slot = v;
                nb += 1;
            }
        };
        let poly = a.get(..na).unwrap_or(&[]);
        // Each vertex with its successor (the last with the first).
        for (&cur, &next) in poly.iter().zip(poly.iter().cycle().skip(1)) {
            let dc = plane_distance(cur.clip, plane);
            let dn = plane_distance(next.clip, plane);
            if dc >= 0.0 {
                push(cur);
                if dn < 0.0 {
                    push(ClipVert::lerp(&cur, &next, dc / (dc - dn)));
                }
            } else if dn >= 0.0 {
                // From the inside vertex, as the neighbour sharing this edge computes it.
                push(ClipVert::lerp(&next, &cur, dn / (dn - dc)));
            }
        }
        a = b;
        na = nb;
        if na < 3 {
            return 0;
        }
    }
    for (o, v) in out.iter_mut().zip(&a).take(na) {
        *o = *v;
    }
    na
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `creaseAngle`: the synthetic head's mouth box (crease 0, 8 shared corners) splits into
    /// one normal per triangle corner; the smooth sphere (crease 1 rad) and any geometry with
    /// authored normals keep the pose's per-vertex normals.
    #[test]
    fn crease_tables_only_where_an_edge_is_sharp() {
        let avatar = crate::render::synthetic::avatar(&crate::render::synthetic::Options::default());
        let by_name = |n: &str| avatar.geometries.iter().find(|g| g.name == n).expect("geometry");
        let mouth = by_name("Mouth");
        let table = crease_table(mouth).expect("the box has sharp edges");
        // creaseAngle 0 facets everything (even the two coplanar triangles of a box face
        // are not "less than 0" apart): one normal per corner of the 12 triangles.
        assert_eq!(mouth.triangles.len(), 12);
        assert_eq!(table.slot_count(), 36);
        assert!(crease_table(by_name("Head")).is_none());
        let mut authored = mouth.clone();
        authored.normals = Some(vec![Vec3::Z; authored.positions.len()]);
        assert!(crease_table(&authored).is_none());
        let mut smooth = mouth.clone();
        smooth.crease_angle = std::f32::consts::PI;
        assert!(crease_table(&smooth).is_none());
    }

    /// The tabulated lobe matches `powf` to well under an 8-bit step wherever the shader
    /// uses it, and below its start it is `powf` itself.
    #[test]
    fn specular_lobe_matches_powf() {
        let mut worst = 0.0f32;
        for exponent in [1.0f32, 2.0, 5.0, 12.8, 25.6, 64.0, 100.0, 128.0] {
            for spec in [0.002f32, 0.05, 0.5, 1.0] {
                let lobe = SpecularLobe::new(exponent, spec);
                for k in 0..=20_000 {
                    let x = k as f32 / 20_000.0;
                    let err = (lobe.eval(x) - x.powf(exponent)).abs();
                    if x >= lobe.start {
                        worst = worst.max(err);
                    } else {
                        assert_eq!(err, 0.0, "below the table, e {exponent}, x {x}");
                    }
                }
                assert!((lobe.eval(1.0) - 1.0).abs() < 1e-6);
            }
        }
        assert!(worst < 1e-5, "worst interpolation error {worst}");
    }

    /// Count how many triangles cover each sample centre of a small buffer.
    fn coverage(tris: &[[(i64, i64); 3]], w: usize, h: usize) -> Vec<u32> {
        let mut counts = vec![0u32; w * h];
        for (k, t) in tris.iter().enumerate() {
            let mut b = Buffers::default();
            b.reset(w, h);
            let (mut x, mut y) = (t.map(|p| p.0), t.map(|p| p.1));
            if orient(x[0], y[0], x[1], y[1], x[2], y[2]) < 0 {
                x.swap(1, 2);
                y.swap(1, 2);
            }
            b.rasterize(x, y, [0.5; 3], k as u32);
            for (c, id) in counts.iter_mut().zip(&b.ids) {
                if *id != EMPTY {
                    *c += 1;
                }
            }
        }
        counts
    }

    #[test]
    fn top_left_rule_covers_shared_edges_exactly_once() {
        // A 4x4-sample square split into triangles whose edges pass exactly through sample
        // centres (horizontal, vertical and diagonal), as a fan around the centre.
        let s = SUB;
        let h = SUB / 2;
        let c = (2 * s, 2 * s);
        let corners = [(h, h), (4 * s - h, h), (4 * s - h, 4 * s - h), (h, 4 * s - h)];
        let mids = [(2 * s, h), (4 * s - h, 2 * s), (2 * s, 4 * s - h), (h, 2 * s)];
        let ring = [corners[0], mids[0], corners[1], mids[1], corners[2], mids[2], corners[3], mids[3]];
        let tris: Vec<_> = (0..8).map(|i| [c, ring[i], ring[(i + 1) % 8]]).collect();
        let counts = coverage(&tris, 4, 4);
        // The square's own boundary follows the same rule (top and left edges in, the others
        // out), so the outer ring is partly covered; the interior sample centres exactly once.
        for yy in 0..4 {
            for xx in 0..4 {
                let v = counts[yy * 4 + xx];
                assert!(v <= 1, "sample ({xx},{yy}) covered {v} times");
            }
        }
        for (xx, yy) in [(1, 1), (2, 1), (1, 2), (2, 2)] {
            assert_eq!(counts[yy * 4 + xx], 1, "interior sample ({xx},{yy})");
        }
    }

    #[test]
    fn random_fans_have_no_cracks_or_overlaps() {
        // Fans of triangles around random centres, vertices at arbitrary sub-sample positions.
        let mut seed = 0x1234_5678u64;
        let mut rnd = |m: i64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % m as u64) as i64
        };
        for _ in 0..50 {
            let (w, h) = (24usize, 24usize);
            let c = (8 * SUB + rnd(8 * SUB), 8 * SUB + rnd(8 * SUB));
            let k = 8 + rnd(9) as usize;
            let ring: Vec<(i64, i64)> = (0..k)
                .map(|i| {
                    let a = std::f64::consts::TAU * (i as f64 + rnd(100) as f64 / 200.0) / k as f64;
                    let r = (6 + rnd(5)) as f64 * SUB as f64;
                    (c.0 + (r * a.cos()) as i64, c.1 + (r * a.sin()) as i64)
                })
                .collect();
            let tris: Vec<_> = (0..k).map(|i| [c, ring[i], ring[(i + 1) % k]]).collect();
            let counts = coverage(&tris, w, h);
            // Every sample strictly inside the inscribed disc is covered exactly once.
            for yy in 0..h {
                for xx in 0..w {
                    let px = xx as i64 * SUB + SUB / 2 - c.0;
                    let py = yy as i64 * SUB + SUB / 2 - c.1;
                    let v = counts[yy * w + xx];
                    assert!(v <= 1, "double hit at ({xx},{yy})");
                    let d2 = (px * px + py * py) as f64;
                    if d2 < (4.0 * SUB as f64).powi(2) {
                        assert_eq!(v, 1, "crack at ({xx},{yy})");
                    }
                }
            }
        }
    }

    #[test]
    fn tile_occlusion_never_rejects_a_triangle_that_would_change_a_sample() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut rnd = |m: i64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % m as u64) as i64
        };
        let (w, h) = (37usize, 29usize);
        let mut rejected = 0;
        for round in 0..40 {
            let mut b = Buffers::default();
            b.reset(w, h);
            // An occluder layer of random triangles at random depths.
            for k in 0..12 {
                let v = |r: &mut dyn FnMut(i64) -> i64| (r(w as i64 * SUB), r(h as i64 * SUB));
                let (p0, p1, p2) = (v(&mut rnd), v(&mut rnd), v(&mut rnd));
                let (mut x, mut y) = ([p0.0, p1.0, p2.0], [p0.1, p1.1, p2.1]);
                if orient(x[0], y[0], x[1], y[1], x[2], y[2]) < 0 {
                    x.swap(1, 2);
                    y.swap(1, 2);
                }
                let z = [0, 1, 2].map(|_| rnd(1000) as f32 / 1000.0);
                b.rasterize(x, y, z, k);
            }
            b.build_tile_max();
            for k in 0..30 {
                let c = (rnd(w as i64 * SUB), rnd(h as i64 * SUB));
                let r = 1 + rnd(12 * SUB);
                let mut x = [c.0, c.0 + r, c.0 - rnd(r + 1)];
                let mut y = [c.1, c.1 + rnd(r + 1), c.1 + r];
                if orient(x[0], y[0], x[1], y[1], x[2], y[2]) < 0 {
                    x.swap(1, 2);
                    y.swap(1, 2);
                }
                let z = [0, 1, 2].map(|_| 0.5 + rnd(500) as f32 / 1000.0);
                let s = [0, 1, 2].map(|i| ScreenVert { x: x[i], y: y[i], z: z[i], inv_w: 1.0 });
                if b.occluded(&s) {
                    rejected += 1;
                    let before = b.ids.clone();
                    b.rasterize(x, y, z, 1000 + round * 100 + k);
                    assert_eq!(before, b.ids, "an occluded triangle changed a sample");
                }
            }
        }
        assert!(rejected > 0, "the test never exercised a rejection");
    }

    #[test]
    fn clearing_only_touched_spans_restores_an_empty_buffer() {
        let mut b = Buffers::default();
        b.reset(20, 10);
        b.rasterize([2 * SUB, 15 * SUB, 4 * SUB], [SUB, 3 * SUB, 9 * SUB], [0.5; 3], 0);
        assert!(b.ids.contains(&0));
        b.reset(20, 10);
        assert!(b.ids.iter().all(|&i| i == EMPTY));
        assert!(b.depth.iter().all(|&d| d == f32::INFINITY));
        assert!(b.span_lo.iter().zip(&b.span_hi).all(|(lo, hi)| lo >= hi));
    }

    #[test]
    fn clipping_at_the_near_plane_is_consistent_for_neighbours() {
        let v = |x: f32, y: f32, z: f32, w: f32| ClipVert { clip: Vec4::new(x, y, z, w), ..ClipVert::default() };
        let a = v(0.0, 0.0, -1.0, 0.5);
        let b = v(1.0, 0.0, 1.0, 2.0);
        let c1 = v(0.0, 1.0, 1.0, 2.0);
        let c2 = v(0.0, -1.0, 1.0, 2.0);
        let mut p1 = [ClipVert::default(); MAX_CLIP_VERTS];
        let mut p2 = [ClipVert::default(); MAX_CLIP_VERTS];
        let n1 = clip_polygon(&[a, b, c1], &mut p1);
        let n2 = clip_polygon(&[b, a, c2], &mut p2);
        assert_eq!((n1, n2), (4, 4));
        let on_ab = |p: &[ClipVert]| p.iter().find(|q| q.clip.y == 0.0 && q.clip.z == 0.0).map(|q| q.clip);
        let (e1, e2) = (on_ab(&p1[..n1]), on_ab(&p2[..n2]));
        assert!(e1.is_some());
        assert_eq!(e1, e2, "shared edge clipped to different points");
        for p in &p1[..n1] {
            assert!(p.clip.z >= 0.0);
        }
        // Entirely behind: nothing.
        assert_eq!(clip_polygon(&[v(0.0, 0.0, -1.0, 1.0), v(1.0, 0.0, -1.0, 1.0), v(0.0, 1.0, -2.0, 1.0)], &mut p1), 0);
    }

    #[test]
    fn bad_options_are_rejected() {
        let avatar = crate::render::synthetic::avatar(&Default::default());
        let o = RenderOptions { width: 0, ..RenderOptions::default() };
        assert!(matches!(Renderer::new(&avatar, o), Err(RenderError::BadSize { .. })));
        let o = RenderOptions { supersample: 9, ..RenderOptions::default() };
        assert_eq!(Renderer::new(&avatar, o).err(), Some(RenderError::BadSupersample(9)));
    }

    #[test]
    fn hostile_poses_do_not_panic() {
        let avatar = crate::render::synthetic::avatar(&Default::default());
        let opts = RenderOptions { width: 32, height: 24, ..RenderOptions::default() };
        let mut r = Renderer::new(&avatar, opts).unwrap();
        let mut pose = crate::render::neutral_pose(&avatar);
        pose.meshes[0].positions[3] = Vec3::NAN;
        pose.meshes[0].positions[4] = Vec3::splat(1e30);
        pose.meshes[1].positions.truncate(5);
        pose.meshes[2].normals.clear();
        pose.meshes.push(crate::face::PosedMesh { instance: 99, geometry: 99, positions: vec![], normals: vec![] });
        let img = r.render(&pose);
        assert_eq!(img.dimensions(), (32, 24));
    }
}
