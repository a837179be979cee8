//! Shading: the VRML97 lighting model per pixel with directional lights, the tabulated
//! specular lobe, materials and lights prepared for it.

use super::*;

/// A VRML Material prepared for shading.
#[derive(Clone, Debug)]
pub(super) struct ShadeMaterial {
    pub(super) diffuse: Vec3A,
    pub(super) specular: Vec3A,
    pub(super) emissive: Vec3A,
    pub(super) ambient: f32,
    pub(super) exponent: f32,
    pub(super) has_specular: bool,
    /// `x^exponent` over the only arguments the shader evaluates it at.
    pub(super) lobe: SpecularLobe,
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
pub(super) struct SpecularLobe {
    pub(super) start: f32,
    /// Segments per unit of `x`.
    pub(super) scale: f32,
    pub(super) exponent: f32,
    pub(super) values: Vec<f32>,
}

/// Segments of [`SpecularLobe`].
pub(super) const LOBE_SEGMENTS: usize = 1024;

impl SpecularLobe {
    pub(super) fn new(exponent: f32, largest_specular: f32) -> Self {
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
    pub(super) fn eval(&self, x: f32) -> f32 {
        let t = (x - self.start) * self.scale;
        if !(t >= 0.0) {
            return x.max(0.0).powf(self.exponent);
        }
        let t = t.min(LOBE_SEGMENTS as f32);
        // `t` is in 0..=LOBE_SEGMENTS here: the i32 conversion is the cheaper one.
        let i = (t as i32 as usize).min(LOBE_SEGMENTS - 1);
        let f = t - i as f32;
        match (self.values.get(i), self.values.get(i + 1)) {
            (Some(&a), Some(&b)) => a + (b - a) * f,
            _ => x.powf(self.exponent),
        }
    }
}

impl ShadeMaterial {
    pub(super) fn new(m: &Material) -> Self {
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
pub(super) struct WorldLight {
    pub(super) l: Vec3A,
    pub(super) diffuse: Vec3A,
    pub(super) ambient: Vec3A,
}

impl Renderer {
    pub(super) fn shade_id(&self, id: u32, x: f32, y: f32) -> Vec3A {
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
        // `s` positive and finite <=> `s > 0` and `1 / s > 0` (NaN fails both, infinity the
        // second): two compares, where `is_finite` compiled to integer bit tests.
        let r = 1.0 / s;
        let b = if s > 0.0 && r > 0.0 { [q[0] * r, q[1] * r, q[2] * r] } else { [1.0 / 3.0; 3] };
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
pub(super) fn mesh_corner(mesh: &crate::face::PosedMesh, vert: u32, uv: Vec2) -> Corner {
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
pub(super) fn normalize_or(v: Vec3A, fallback: Vec3A) -> Vec3A {
    let l2 = v.dot(v);
    // `l2` positive and finite <=> `l2 > 0` and `1 / √l2 > 0` (see `shade`).
    let r = 1.0 / l2.sqrt();
    if l2 > 0.0 && r > 0.0 {
        v * r
    } else {
        fallback
    }
}

/// 0..1 to 0..255, rounded.
#[inline]
pub(super) fn quantise(v: Vec3A) -> [u8; 3] {
    // Lane-wise max/min: a NaN channel becomes 0, as `f32::clamp` then `as u8` would give.
    let q = v.clamp(Vec3A::ZERO, Vec3A::ONE) * 255.0 + 0.5;
    [q.x as u8, q.y as u8, q.z as u8]
}
