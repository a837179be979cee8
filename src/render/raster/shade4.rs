//! The lighting of [`Renderer::shade`] on four pixels at once (one per SIMD lane).
//!
//! Every lane performs exactly the IEEE operations of the one-pixel path, in the same order
//! (products, sums left to right, `1 / sqrt`, the same comparisons and fallbacks), so the
//! colours are bit-identical; the four square roots and divisions of each step share one
//! instruction and their latencies overlap. Texture and specular-lobe look-ups stay per lane.

use glam::BVec4A;

use super::*;

/// Three coordinates of four points, one point per lane.
#[derive(Clone, Copy, Debug)]
struct V3x4 {
    x: Vec4,
    y: Vec4,
    z: Vec4,
}

impl V3x4 {
    fn splat(v: Vec3A) -> Self {
        V3x4 { x: Vec4::splat(v.x), y: Vec4::splat(v.y), z: Vec4::splat(v.z) }
    }

    /// Lane `i` holds `v[i]`.
    #[inline]
    fn gather(v: [Vec3A; 4]) -> Self {
        let [a, b, c, d] = v.map(widen);
        let m = Mat4::from_cols(a, b, c, d).transpose();
        V3x4 { x: m.x_axis, y: m.y_axis, z: m.z_axis }
    }

    /// The four points.
    #[inline]
    fn scatter(self) -> [Vec3A; 4] {
        let m = Mat4::from_cols(self.x, self.y, self.z, Vec4::ZERO).transpose();
        [m.x_axis, m.y_axis, m.z_axis, m.w_axis].map(Vec3A::from_vec4)
    }

    #[inline]
    fn add(self, o: Self) -> Self {
        V3x4 { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }

    #[inline]
    fn sub(self, o: Self) -> Self {
        V3x4 { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }

    /// Component by component.
    #[inline]
    fn mul(self, o: Self) -> Self {
        V3x4 { x: self.x * o.x, y: self.y * o.y, z: self.z * o.z }
    }

    /// Every component times the lane's `s`.
    #[inline]
    fn scale(self, s: Vec4) -> Self {
        V3x4 { x: self.x * s, y: self.y * s, z: self.z * s }
    }

    /// `(x·x' + y·y') + z·z'`, the order of `Vec3A::dot`.
    #[inline]
    fn dot(self, o: Self) -> Vec4 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    #[inline]
    fn neg(self) -> Self {
        V3x4 { x: -self.x, y: -self.y, z: -self.z }
    }

    #[inline]
    fn select(mask: BVec4A, a: Self, b: Self) -> Self {
        V3x4 { x: Vec4::select(mask, a.x, b.x), y: Vec4::select(mask, a.y, b.y), z: Vec4::select(mask, a.z, b.z) }
    }

    /// [`normalize_or`] per lane.
    #[inline]
    fn normalize_or(self, fallback: Self) -> Self {
        let l2 = self.dot(self);
        let r = Vec4::ONE / sqrt4(l2);
        let ok = l2.cmpgt(Vec4::ZERO) & r.cmpgt(Vec4::ZERO);
        V3x4::select(ok, self.scale(r), fallback)
    }
}

/// `v` in a `Vec4` (`w` unspecified): the same register on SSE2.
#[inline]
fn widen(v: Vec3A) -> Vec4 {
    #[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
    {
        Vec4::from(std::arch::x86_64::__m128::from(v))
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
    {
        v.extend(0.0)
    }
}

/// Square root per lane (`f32::sqrt` on each: glam has no vector square root, and the
/// SSE intrinsic needs `unsafe`, which the crate forbids).
#[inline]
fn sqrt4(v: Vec4) -> Vec4 {
    Vec4::from(v.to_array().map(f32::sqrt))
}

/// Lane `i` holds `f(items[i])`.
#[inline]
fn lanes<T>(items: &[&T; 4], f: impl Fn(&T) -> f32) -> Vec4 {
    Vec4::new(f(items[0]), f(items[1]), f(items[2]), f(items[3]))
}

/// Lane `i` holds `f(items[i])`.
#[inline]
fn mask<T>(items: &[&T; 4], f: impl Fn(&T) -> bool) -> BVec4A {
    BVec4A::new(f(items[0]), f(items[1]), f(items[2]), f(items[3]))
}

/// Up to four pixels waiting for [`Renderer::shade4`]: triangle, sample-space point and the
/// pixel's place in the row being resolved.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Batch {
    ids: [u32; 4],
    xs: [f32; 4],
    ys: [f32; 4],
    slots: [usize; 4],
    len: usize,
}

impl Batch {
    /// Add a pixel; returns whether the batch is full.
    #[inline]
    pub(super) fn push(&mut self, id: u32, x: f32, y: f32, slot: usize) -> bool {
        if let (Some(i), Some(px), Some(py), Some(s)) = (
            self.ids.get_mut(self.len),
            self.xs.get_mut(self.len),
            self.ys.get_mut(self.len),
            self.slots.get_mut(self.len),
        ) {
            (*i, *px, *py, *s) = (id, x, y, slot);
            self.len += 1;
        }
        self.len == 4
    }
}

impl Renderer {
    /// Shade the pixels of `batch` and write them at their slots (3 bytes each) of `row`;
    /// empties the batch.
    pub(super) fn flush(&self, batch: &mut Batch, row: &mut [u8]) {
        let len = batch.len;
        if len == 0 {
            return;
        }
        batch.len = 0;
        // Unused lanes repeat the first pixel; their colours are dropped.
        let (mut ids, mut xs, mut ys) = (batch.ids, batch.xs, batch.ys);
        for ((id, x), y) in ids.iter_mut().zip(&mut xs).zip(&mut ys).skip(len) {
            (*id, *x, *y) = (batch.ids[0], batch.xs[0], batch.ys[0]);
        }
        let colours = self.shade4(ids, xs, ys);
        for (colour, &slot) in colours.iter().zip(&batch.slots).take(len) {
            if let Some(out) = row.get_mut(slot * 3..slot * 3 + 3) {
                out.copy_from_slice(&quantise(*colour));
            }
        }
    }

    /// [`Self::shade_id`] lane by lane.
    fn shade_lanes(&self, ids: [u32; 4], xs: [f32; 4], ys: [f32; 4]) -> [Vec3A; 4] {
        let mut out = [Vec3A::ZERO; 4];
        for (o, ((&id, &x), &y)) in out.iter_mut().zip(ids.iter().zip(&xs).zip(&ys)) {
            *o = self.shade_id(id, x, y);
        }
        out
    }

    /// [`Self::shade_id`] of four (triangle, point) pairs, bit for bit.
    pub(super) fn shade4(&self, ids: [u32; 4], xs: [f32; 4], ys: [f32; 4]) -> [Vec3A; 4] {
        let tris = ids.map(|id| self.buffers.tris.get(id as usize));
        let (Some(t0), Some(t1), Some(t2), Some(t3)) = (tris[0], tris[1], tris[2], tris[3]) else {
            return self.shade_lanes(ids, xs, ys);
        };
        let mats = [t0, t1, t2, t3].map(|t| self.materials.get(t.meta.geometry as usize));
        let (Some(m0), Some(m1), Some(m2), Some(m3)) = (mats[0], mats[1], mats[2], mats[3]) else {
            return self.shade_lanes(ids, xs, ys);
        };
        let t = [t0, t1, t2, t3];
        let m = [m0, m1, m2, m3];
        let dx = Vec4::from(xs) - lanes(&t, |t| t.x0);
        let dy = Vec4::from(ys) - lanes(&t, |t| t.y0);
        let l1 = lanes(&t, |t| t.l1[0]) * dx + lanes(&t, |t| t.l1[1]) * dy;
        let l2 = lanes(&t, |t| t.l2[0]) * dx + lanes(&t, |t| t.l2[1]) * dy;
        let q0 = (Vec4::ONE - l1 - l2) * lanes(&t, |t| t.inv_w[0]);
        let q1 = l1 * lanes(&t, |t| t.inv_w[1]);
        let q2 = l2 * lanes(&t, |t| t.inv_w[2]);
        let s = q0 + q1 + q2;
        let r = Vec4::ONE / s;
        let ok = s.cmpgt(Vec4::ZERO) & r.cmpgt(Vec4::ZERO);
        let third = Vec4::splat(1.0 / 3.0);
        let b = [Vec4::select(ok, q0 * r, third), Vec4::select(ok, q1 * r, third), Vec4::select(ok, q2 * r, third)];
        let corner =
            |k: usize, f: fn(&Corner) -> Vec3A| V3x4::gather(t.map(|t| t.corners.get(k).map_or(Vec3A::ZERO, f)));
        let p = corner(0, |c| c.pos)
            .scale(b[0])
            .add(corner(1, |c| c.pos).scale(b[1]))
            .add(corner(2, |c| c.pos).scale(b[2]));
        let z = V3x4::splat(Vec3A::Z);
        let nsum = corner(0, |c| c.nrm)
            .scale(b[0])
            .add(corner(1, |c| c.nrm).scale(b[1]))
            .add(corner(2, |c| c.nrm).scale(b[2]));
        let mut nrm = nsum.normalize_or(z);
        let v = V3x4::splat(self.eye).sub(p).normalize_or(z);
        let flip = mask(&t, |t| t.meta.two_sided) & nrm.dot(v).cmplt(Vec4::ZERO);
        nrm = V3x4::select(flip, nrm.neg(), nrm);
        let (b0, b1, b2) = (b[0].to_array(), b[1].to_array(), b[2].to_array());
        let mut diffuse = [Vec3A::ZERO; 4];
        for ((d, (t, m)), ((b0, b1), b2)) in diffuse.iter_mut().zip(t.iter().zip(&m)).zip(b0.iter().zip(&b1).zip(&b2)) {
            *d = match self.textures.get(t.meta.geometry as usize) {
                Some(Some(tex)) => {
                    let [c0, c1, c2] = &t.corners;
                    tex.sample(c0.uv * *b0 + c1.uv * *b1 + c2.uv * *b2).into()
                }
                _ => m.diffuse,
            };
        }
        let diffuse = V3x4::gather(diffuse);
        let emissive = V3x4::gather(m.map(|m| m.emissive));
        let mut c = emissive.add(V3x4::splat(self.ambient_light).mul(diffuse).scale(lanes(&m, |m| m.ambient)));
        let has_specular = mask(&m, |m| m.has_specular);
        let specular = V3x4::gather(m.map(|m| m.specular));
        let nl = self.lights.len();
        for (k, light) in self.lights.iter().enumerate() {
            let l = V3x4::splat(light.l);
            let ndl = nrm.dot(l);
            let lit = ndl.cmpgt(Vec4::ZERO);
            if !lit.any() {
                continue;
            }
            let ld = V3x4::splat(light.diffuse);
            c = V3x4::select(lit, c.add(ld.mul(diffuse).scale(ndl)), c);
            let shiny = lit & has_specular;
            if !shiny.any() {
                continue;
            }
            let h = l.add(v).normalize_or(nrm);
            let ndh = nrm.dot(h);
            let cutoff =
                lanes(&t, |t| self.specular_cutoff.get(t.meta.geometry as usize * nl + k).copied().unwrap_or(0.0));
            // Skipped where it would not reach a quarter of an 8-bit step.
            let bright = shiny & ndh.cmpgt(Vec4::ZERO) & ndh.cmpge(cutoff);
            let bits = bright.bitmask();
            if bits == 0 {
                continue;
            }
            let mut lobe = [0.0f32; 4];
            for (i, ((l, m), x)) in lobe.iter_mut().zip(&m).zip(ndh.to_array()).enumerate() {
                if bits & (1 << i) != 0 {
                    *l = m.lobe.eval(x);
                }
            }
            let lobe = Vec4::from(lobe);
            c = V3x4::select(bright, c.add(ld.mul(specular).scale(lobe)), c);
        }
        c.scatter()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::{neutral_pose, synthetic};

    /// Four lanes give the one-pixel colours bit for bit: mixed triangles, materials, a
    /// texture, two-sided faces, points inside and outside the triangles, and a missing id.
    #[test]
    fn four_lanes_match_one_pixel_bit_for_bit() {
        let avatar = synthetic::avatar(&synthetic::Options { head_uvs: true, ..Default::default() });
        let pose = neutral_pose(&avatar);
        let opts = RenderOptions { width: 80, height: 60, ..RenderOptions::default() };
        let mut r = Renderer::new(&avatar, opts).expect("renderer");
        let img = image::RgbImage::from_fn(16, 8, |x, y| image::Rgb([(x * 15) as u8, (y * 30) as u8, 200]));
        let tex = Arc::new(Texture::from_rgb8(&img).expect("texture"));
        let head = avatar.geometries.iter().position(|g| g.name == "Head").expect("head");
        r.set_texture(head, tex);
        r.render(&pose);
        let count = r.buffers.tris.len();
        assert!(count > 100, "{count} triangles");
        assert!(r.buffers.tris.iter().any(|t| t.meta.geometry as usize == head));
        let mut rand = super::super::tests::xorshift(0x5eed_4a11);
        let (mut compared, mut textured) = (0usize, 0usize);
        for _ in 0..4000 {
            let ids: [u32; 4] = std::array::from_fn(|_| rand(count as i64 + 2) as u32);
            // Within 4 samples of the triangle's first corner.
            let near = |id: u32, f: fn(&RasterTri) -> f32, d: i64| {
                r.buffers.tris.get(id as usize).map_or(3.0, f) + (d - 400) as f32 / 100.0
            };
            let xs: [f32; 4] = std::array::from_fn(|i| near(ids[i], |t| t.x0, rand(800)));
            let ys: [f32; 4] = std::array::from_fn(|i| near(ids[i], |t| t.y0, rand(800)));
            let four = r.shade4(ids, xs, ys);
            for i in 0..4 {
                let one = r.shade_id(ids[i], xs[i], ys[i]);
                assert_eq!(four[i].to_array().map(f32::to_bits), one.to_array().map(f32::to_bits), "lane {i}");
                compared += 1;
                textured +=
                    usize::from(r.buffers.tris.get(ids[i] as usize).is_some_and(|t| t.meta.geometry as usize == head));
            }
        }
        assert!(textured > 100, "{textured} of {compared} on the textured head");
    }
}
