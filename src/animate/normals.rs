//! Vertex normals of a deformed mesh, updated only around the vertices that moved.
//!
//! Normals are the area-weighted sums of the incident triangles' normals, as
//! [`crate::face::vertex_normals`] computes them (SIMD `Vec3A` arithmetic, so they agree to
//! rounding). Smooth normals per vertex, as [`crate::face::PosedMesh`] carries them; the VRML
//! creaseAngle needs one normal per triangle corner, which [`CreaseTable`] computes.
//!
//! Layout: the *region* ([`NormalCache::set_region`]) is the set of triangles with a corner
//! that can move; the others never change, so their contribution to each vertex is summed
//! once (`fixed`). A vertex normal is `fixed[v]` plus the region triangles around it in
//! ascending triangle order, on every path, so incremental updates, region passes and a
//! fresh cache give the same bits. An update either recomputes the region triangles around
//! the dirty vertices and the normals of their corners (the one-ring), or, when most of the
//! region moved, every region triangle (scattered to its corners) and region normal. The
//! region pass works on a compact copy of the region (its vertices renumbered 0..R, their
//! positions and sums in two parallel arrays), so each corner costs one bounds check.

use glam::{Vec3A, Vec4};

/// Cached triangle and vertex normals of one geometry.
#[derive(Clone, Debug)]
pub struct NormalCache {
    /// Region triangles (corner indices), ascending by triangle index.
    tris: Vec<[u32; 3]>,
    /// Face normal (unnormalised, twice the area) of each region triangle.
    face: Vec<Vec3A>,
    /// Vertex -> region triangles around it (CSR of indices into `tris`), ascending.
    offsets: Vec<u32>,
    incident: Vec<u32>,
    /// Sum of the face normals of the triangles outside the region, per vertex.
    fixed: Vec<Vec3A>,
    /// Corners of the region triangles, ascending: the normals the region can change.
    verts: Vec<u32>,
    /// Region triangles with corners as indices into `verts` (the region pass's layout).
    local_tris: Vec<[u32; 3]>,
    /// `fixed` of each region vertex, parallel to `verts`.
    local_fixed: Vec<Vec3A>,
    /// Region pass buffers, parallel to `verts`: position and normal sum of each region vertex.
    local_pos: Vec<Vec3A>,
    local_sum: Vec<Vec3A>,
    normals: Vec<Vec3A>,
    tri_stamp: Vec<u32>,
    vert_stamp: Vec<u32>,
    stamp: u32,
    /// Every triangle of the mesh (kept to rebuild the region).
    all: Vec<[u32; 3]>,
    /// Positions the cache was built on, for [`NormalCache::set_region`].
    neutral: Vec<Vec3A>,
}

impl NormalCache {
    /// Build the cache on the neutral positions, every vertex movable. Triangles must index
    /// `positions` (the engine validates; others are ignored).
    pub fn new(positions: &[Vec3A], triangles: &[[u32; 3]]) -> NormalCache {
        NormalCache::build_new(positions, triangles, None)
    }

    /// [`NormalCache::new`] followed by [`NormalCache::set_region`], in one build.
    pub fn with_region(positions: &[Vec3A], triangles: &[[u32; 3]], movable: &[u32]) -> NormalCache {
        NormalCache::build_new(positions, triangles, Some(movable))
    }

    fn build_new(positions: &[Vec3A], triangles: &[[u32; 3]], movable: Option<&[u32]>) -> NormalCache {
        let n = positions.len();
        let all: Vec<[u32; 3]> = triangles.iter().copied().filter(|t| t.iter().all(|&c| (c as usize) < n)).collect();
        let mut cache = NormalCache {
            tris: Vec::new(),
            face: Vec::new(),
            offsets: Vec::new(),
            incident: Vec::new(),
            fixed: Vec::new(),
            verts: Vec::new(),
            local_tris: Vec::new(),
            local_fixed: Vec::new(),
            local_pos: Vec::new(),
            local_sum: Vec::new(),
            normals: vec![Vec3A::Z; n],
            tri_stamp: Vec::new(),
            vert_stamp: vec![0; n],
            stamp: 0,
            all,
            neutral: positions.to_vec(),
        };
        match movable {
            Some(m) => cache.set_region(m),
            None => cache.build(|_| true),
        }
        cache
    }

    /// Restrict the region to the triangles around `movable` (the vertices that can ever be
    /// dirty). Normals are recomputed on the neutral positions.
    pub fn set_region(&mut self, movable: &[u32]) {
        let mut mark = vec![false; self.normals.len()];
        for &v in movable {
            if let Some(m) = mark.get_mut(v as usize) {
                *m = true;
            }
        }
        self.build(|t| t.iter().any(|&c| mark.get(c as usize).copied().unwrap_or(false)));
    }

    fn build(&mut self, in_region: impl Fn(&[u32; 3]) -> bool) {
        let n = self.normals.len();
        let p = &self.neutral;
        self.fixed = vec![Vec3A::ZERO; n];
        self.tris.clear();
        for t in &self.all {
            if in_region(t) {
                self.tris.push(*t);
            } else {
                let f = face_normal(p, t);
                for &c in t {
                    if let Some(x) = self.fixed.get_mut(c as usize) {
                        *x += f;
                    }
                }
            }
        }
        self.face = self.tris.iter().map(|t| face_normal(p, t)).collect();
        let mut count = vec![0u32; n + 1];
        for t in &self.tris {
            for &c in t {
                if let Some(x) = count.get_mut(c as usize + 1) {
                    *x += 1;
                }
            }
        }
        // Prefix sums: count[v] becomes the start of vertex v's list.
        let mut running = 0u32;
        for c in count.iter_mut() {
            running += *c;
            *c = running;
        }
        let mut fill = count.clone();
        self.incident = vec![0; count.last().copied().unwrap_or(0) as usize];
        for (ti, t) in self.tris.iter().enumerate() {
            for &c in t {
                if let Some(slot) = fill.get_mut(c as usize) {
                    if let Some(e) = self.incident.get_mut(*slot as usize) {
                        *e = ti as u32;
                    }
                    *slot += 1;
                }
            }
        }
        self.offsets = count;
        self.verts = self
            .offsets
            .windows(2)
            .enumerate()
            .filter_map(|(v, w)| matches!(w, [a, b] if b > a).then_some(v as u32))
            .collect();
        let mut local = vec![u32::MAX; n];
        for (r, &v) in self.verts.iter().enumerate() {
            if let Some(l) = local.get_mut(v as usize) {
                *l = r as u32;
            }
        }
        self.local_tris =
            self.tris.iter().map(|t| t.map(|c| local.get(c as usize).copied().unwrap_or(u32::MAX))).collect();
        self.local_fixed =
            self.verts.iter().map(|&v| self.fixed.get(v as usize).copied().unwrap_or(Vec3A::ZERO)).collect();
        self.local_pos = vec![Vec3A::ZERO; self.verts.len()];
        self.local_sum = vec![Vec3A::ZERO; self.verts.len()];
        self.tri_stamp = vec![0; self.tris.len()];
        let normals: Vec<Vec3A> = (0..n).map(|v| self.vertex_normal(v)).collect();
        self.normals = normals;
    }

    /// Current unit normals.
    pub fn normals(&self) -> &[Vec3A] {
        &self.normals
    }

    #[inline]
    fn vertex_normal(&self, v: usize) -> Vec3A {
        unit(self.vertex_sum(v))
    }

    /// `fixed[v]` plus the region triangles around `v`, in ascending order.
    #[inline]
    fn vertex_sum(&self, v: usize) -> Vec3A {
        let mut acc = self.fixed.get(v).copied().unwrap_or(Vec3A::ZERO);
        if let (Some(&a), Some(&b)) = (self.offsets.get(v), self.offsets.get(v + 1)) {
            for &t in self.incident.get(a as usize..b as usize).unwrap_or(&[]) {
                acc += self.face.get(t as usize).copied().unwrap_or(Vec3A::ZERO);
            }
        }
        acc
    }

    fn next_stamp(&mut self) {
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.tri_stamp.fill(0);
            self.vert_stamp.fill(0);
            self.stamp = 1;
        }
    }

    /// Update after the vertices in `dirty` moved to `positions`; pushes every vertex whose
    /// normal was recomputed onto `changed`. Dirty vertices outside the region
    /// ([`NormalCache::set_region`]) do not change any normal.
    pub fn update(&mut self, positions: &[Vec3A], dirty: &[u32], changed: &mut Vec<u32>) {
        self.update_with(positions, dirty, changed, |_, _| {});
    }

    /// [`NormalCache::update`], also handing each recomputed normal to `sink(vertex, normal)`
    /// as it is stored (the engine writes them into the pose this way).
    pub fn update_with(
        &mut self,
        positions: &[Vec3A],
        dirty: &[u32],
        changed: &mut Vec<u32>,
        sink: impl FnMut(u32, Vec3A),
    ) {
        if self.update_lazy(positions, dirty, changed, sink) == Recomputed::Region {
            changed.extend_from_slice(&self.verts);
        }
    }

    /// The vertices of the region (the corners of the triangles that can move), ascending:
    /// the normals a [`Recomputed::Region`] update recomputed.
    pub fn region_vertices(&self) -> &[u32] {
        &self.verts
    }

    /// [`NormalCache::update_with`], except that an update that recomputed the whole region
    /// pushes nothing onto `changed` and returns [`Recomputed::Region`]: the recomputed
    /// vertices are then [`NormalCache::region_vertices`] (not copied each frame).
    pub fn update_lazy(
        &mut self,
        positions: &[Vec3A],
        dirty: &[u32],
        changed: &mut Vec<u32>,
        mut sink: impl FnMut(u32, Vec3A),
    ) -> Recomputed {
        if dirty.is_empty() {
            return Recomputed::Listed;
        }
        if dirty.len().saturating_mul(REGION_PASS_DENOMINATOR) > self.verts.len() {
            self.region_pass(positions, &mut sink);
            return Recomputed::Region;
        }
        self.next_stamp();
        let stamp = self.stamp;
        let start = changed.len();
        for &v in dirty {
            let v = v as usize;
            let (Some(&a), Some(&b)) = (self.offsets.get(v), self.offsets.get(v + 1)) else { continue };
            for &t in self.incident.get(a as usize..b as usize).unwrap_or(&[]) {
                let t = t as usize;
                let (Some(ts), Some(tri), Some(f)) =
                    (self.tri_stamp.get_mut(t), self.tris.get(t), self.face.get_mut(t))
                else {
                    continue;
                };
                if *ts == stamp {
                    continue;
                }
                *ts = stamp;
                *f = face_normal(positions, tri);
                for &c in tri {
                    if let Some(vs) = self.vert_stamp.get_mut(c as usize) {
                        if *vs != stamp {
                            *vs = stamp;
                            changed.push(c);
                        }
                    }
                }
            }
        }
        let recomputed = changed.get(start..).unwrap_or(&[]);
        let mut four = recomputed.chunks_exact(4);
        for v in &mut four {
            if let &[v0, v1, v2, v3] = v {
                let units = unit4([v0, v1, v2, v3].map(|v| self.vertex_sum(v as usize)));
                for (&v, u) in [v0, v1, v2, v3].iter().zip(units) {
                    if let Some(o) = self.normals.get_mut(v as usize) {
                        *o = u;
                        sink(v, u);
                    }
                }
            }
        }
        for &v in four.remainder() {
            let n = self.vertex_normal(v as usize);
            if let Some(o) = self.normals.get_mut(v as usize) {
                *o = n;
                sink(v, n);
            }
        }
        Recomputed::Listed
    }

    /// Every region triangle, scattered in ascending order onto `fixed`, then normalised:
    /// the same sums in the same order as [`NormalCache::vertex_normal`]. Works on the
    /// region's own compact vertex numbering (`work`), so each corner costs one bounds check.
    fn region_pass(&mut self, positions: &[Vec3A], sink: &mut impl FnMut(u32, Vec3A)) {
        let NormalCache { verts, local_tris, local_fixed, local_pos, local_sum, face, normals, .. } = self;
        for ((p, s), (&v, &f)) in
            local_pos.iter_mut().zip(local_sum.iter_mut()).zip(verts.iter().zip(local_fixed.iter()))
        {
            *p = positions.get(v as usize).copied().unwrap_or(Vec3A::ZERO);
            *s = f;
        }
        // Equal lengths, so one bounds check per corner covers the gather and the scatter.
        let len = local_pos.len().min(local_sum.len());
        let (Some(pos), Some(sum)) = (local_pos.get(..len), local_sum.get_mut(..len)) else {
            return;
        };
        let mut one = |t: &[u32; 3], f: &mut Vec3A| {
            let [a, b, c] = t.map(|c| c as usize);
            let (Some(&pa), Some(&pb), Some(&pc)) = (pos.get(a), pos.get(b), pos.get(c)) else {
                return;
            };
            let n = (pb - pa).cross(pc - pa);
            *f = n;
            for k in [a, b, c] {
                if let Some(s) = sum.get_mut(k) {
                    *s += n;
                }
            }
        };
        // Two triangles per step (in triangle order), for the loop overhead.
        let (mut t2, mut f2) = (local_tris.chunks_exact(2), face.chunks_exact_mut(2));
        for (t, f) in (&mut t2).zip(&mut f2) {
            if let ([t0, t1], [f0, f1]) = (t, f) {
                one(t0, f0);
                one(t1, f1);
            }
        }
        for (t, f) in t2.remainder().iter().zip(f2.into_remainder()) {
            one(t, f);
        }
        // Four normals per step: their square roots and divisions side by side.
        let (s4, v4) = (sum.chunks_exact(4), verts.chunks_exact(4));
        let (s_rest, v_rest) = (s4.remainder(), v4.remainder());
        for (s, v) in s4.zip(v4) {
            if let (&[s0, s1, s2, s3], &[v0, v1, v2, v3]) = (s, v) {
                let units = unit4([s0, s1, s2, s3]);
                for (&v, u) in [v0, v1, v2, v3].iter().zip(units) {
                    if let Some(o) = normals.get_mut(v as usize) {
                        *o = u;
                        sink(v, u);
                    }
                }
            }
        }
        for (s, &v) in s_rest.iter().zip(v_rest) {
            if let Some(o) = normals.get_mut(v as usize) {
                *o = unit(*s);
                sink(v, *o);
            }
        }
    }
}

/// Which vertices' normals an update recomputed ([`NormalCache::update_lazy`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Recomputed {
    /// Those it pushed onto `changed` (none if nothing was dirty).
    Listed,
    /// Every region vertex ([`NormalCache::region_vertices`]); nothing was pushed.
    Region,
}

/// A region larger than this many times the dirty set takes the one-ring walk.
const REGION_PASS_DENOMINATOR: usize = 3;

/// `v.try_normalize().unwrap_or(Vec3A::Z)`: the same arithmetic (dot product, `1 / sqrt`,
/// scale). The validity test `rcp.is_finite() && rcp > 0.0` is one integer comparison: the
/// positive, finite, non-zero floats are the bit patterns 1 ..= 0x7F7F_FFFF.
#[inline]
fn unit(v: Vec3A) -> Vec3A {
    let rcp = 1.0 / v.dot(v).sqrt();
    if rcp.to_bits().wrapping_sub(1) < 0x7F7F_FFFF {
        v * rcp
    } else {
        Vec3A::Z
    }
}

/// [`unit`] of four vectors at once, bit for bit: the lanes hold the four vectors' x, y and
/// z, so the squared lengths are summed in `dot`'s order ((x x + y y) + z z) and one square
/// root and one division serve all four. `rcp > 0 && rcp < inf` is `unit`'s validity test
/// (false for NaN).
#[inline]
fn unit4(v: [Vec3A; 4]) -> [Vec3A; 4] {
    let [a, b, c, d] = v;
    let x = Vec4::new(a.x, b.x, c.x, d.x);
    let y = Vec4::new(a.y, b.y, c.y, d.y);
    let z = Vec4::new(a.z, b.z, c.z, d.z);
    let rcp = Vec4::ONE / Vec4::from_array((x * x + y * y + z * z).to_array().map(f32::sqrt));
    let ok = (rcp.cmpgt(Vec4::ZERO) & rcp.cmplt(Vec4::INFINITY)).bitmask();
    let r = rcp.to_array();
    let mut out = [Vec3A::Z; 4];
    for (k, ((o, &src), &rk)) in out.iter_mut().zip(&v).zip(&r).enumerate() {
        if ok & (1 << k) != 0 {
            *o = src * rk;
        }
    }
    out
}

#[inline]
fn face_normal(p: &[Vec3A], t: &[u32; 3]) -> Vec3A {
    match (p.get(t[0] as usize), p.get(t[1] as usize), p.get(t[2] as usize)) {
        (Some(&a), Some(&b), Some(&c)) => (b - a).cross(c - a),
        _ => Vec3A::ZERO,
    }
}

/// Per-corner normals with the IndexedFaceSet `creaseAngle` applied (VRML97 §6.23: faces
/// meeting at an angle below the crease angle are smooth-shaded across their edge, others
/// show a crease; 0, the default, is faceted).
///
/// The normal of corner (t, k) at vertex v is the normalised area-weighted sum of the
/// triangles around v whose face normal is within `creaseAngle` of t's (t itself always
/// counts, so a crease angle of 0 gives t's face normal). **Choice:** which faces are
/// smoothed together is decided once, on the neutral mesh, and kept while the face deforms,
/// so the shading does not jump when a deformation carries two faces across the threshold
/// (a browser recomputing from scratch each frame would reclassify); the sums use the
/// current face normals. Corners with the same set of triangles share one *slot*: a vertex
/// inside a smooth region has one slot, whose normal is the smooth vertex normal (to
/// rounding) when every face around it is smoothed.
#[derive(Clone, Debug, PartialEq)]
pub struct CreaseTable {
    /// Slot of each corner: `3 t + k`.
    corner_slot: Vec<u32>,
    /// Slot -> triangles (CSR), ascending.
    offsets: Vec<u32>,
    tris: Vec<u32>,
}

impl CreaseTable {
    /// Classify the corners of `triangles` on the neutral `positions` with `crease_angle`
    /// radians. Triangles must index `positions` (others get an empty slot).
    pub fn new(positions: &[Vec3A], triangles: &[[u32; 3]], crease_angle: f32) -> CreaseTable {
        let n = positions.len();
        let face: Vec<Vec3A> = triangles.iter().map(|t| face_normal(positions, t)).collect();
        let unit_face: Vec<Option<Vec3A>> = face.iter().map(|f| f.try_normalize()).collect();
        let mut around: Vec<Vec<u32>> = vec![Vec::new(); n];
        for (ti, t) in triangles.iter().enumerate() {
            for &c in t {
                if let Some(a) = around.get_mut(c as usize) {
                    if a.last() != Some(&(ti as u32)) {
                        a.push(ti as u32);
                    }
                }
            }
        }
        let cos_limit = if crease_angle.is_finite() { crease_angle.max(0.0).cos() } else { -1.0 };
        let smooth_everything = crease_angle >= std::f32::consts::PI;
        let mut corner_slot = vec![0u32; triangles.len() * 3];
        let mut offsets = vec![0u32];
        let mut tris: Vec<u32> = Vec::new();
        // Slots of the vertex being classified: (start, end) ranges into `tris`.
        let mut slots_of_vertex: Vec<Vec<u32>> = vec![Vec::new(); n];
        let mut set = Vec::new();
        for (ti, t) in triangles.iter().enumerate() {
            for (k, &c) in t.iter().enumerate() {
                let Some(ring) = around.get(c as usize) else { continue };
                set.clear();
                let own = unit_face.get(ti).copied().flatten();
                for &o in ring {
                    let smooth = smooth_everything
                        || o as usize == ti
                        || match (own, unit_face.get(o as usize).copied().flatten()) {
                            (Some(a), Some(b)) => a.dot(b) > cos_limit,
                            // A degenerate face has no direction: smooth it with everything.
                            _ => true,
                        };
                    if smooth {
                        set.push(o);
                    }
                }
                let known = slots_of_vertex.get(c as usize).and_then(|slots| {
                    slots.iter().copied().find(|&sl| {
                        let (a, b) = (offsets.get(sl as usize), offsets.get(sl as usize + 1));
                        let (Some(&a), Some(&b)) = (a, b) else { return false };
                        tris.get(a as usize..b as usize) == Some(&set[..])
                    })
                });
                let slot = match known {
                    Some(sl) => sl,
                    None => {
                        let sl = (offsets.len() - 1) as u32;
                        tris.extend_from_slice(&set);
                        offsets.push(tris.len() as u32);
                        if let Some(v) = slots_of_vertex.get_mut(c as usize) {
                            v.push(sl);
                        }
                        sl
                    }
                };
                if let Some(cs) = corner_slot.get_mut(ti * 3 + k) {
                    *cs = slot;
                }
            }
        }
        CreaseTable { corner_slot, offsets, tris }
    }

    /// Number of distinct corner normals.
    pub fn slot_count(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Slot of corner `k` of triangle `t`.
    pub fn slot(&self, t: usize, k: usize) -> Option<usize> {
        self.corner_slot.get(t * 3 + k).map(|&s| s as usize)
    }

    /// Unit normal of every slot given the current face normals (`face[t]`, unnormalised,
    /// in triangle order), into `out`.
    pub fn slot_normals(&self, face: &[Vec3A], out: &mut Vec<Vec3A>) {
        out.clear();
        out.extend(self.offsets.windows(2).map(|w| {
            let mut acc = Vec3A::ZERO;
            let range = match w {
                [a, b] => *a as usize..*b as usize,
                _ => 0..0,
            };
            for &t in self.tris.get(range).unwrap_or(&[]) {
                acc += face.get(t as usize).copied().unwrap_or(Vec3A::ZERO);
            }
            unit(acc)
        }));
    }

    /// Per-corner unit normals of the mesh at `positions` (`3 t + k`), into `out`, through
    /// `map` (e.g. to world space).
    pub fn corner_normals(
        &self,
        positions: &[Vec3A],
        triangles: &[[u32; 3]],
        scratch: &mut CreaseScratch,
        mut map: impl FnMut(Vec3A) -> glam::Vec3,
        out: &mut Vec<[glam::Vec3; 3]>,
    ) {
        scratch.face.clear();
        scratch.face.extend(triangles.iter().map(|t| face_normal(positions, t)));
        self.slot_normals(&scratch.face, &mut scratch.slots);
        scratch.mapped.clear();
        scratch.mapped.extend(scratch.slots.iter().map(|&n| map(n)));
        out.clear();
        out.extend(self.corner_slot.chunks_exact(3).map(|c| {
            let get = |s: u32| scratch.mapped.get(s as usize).copied().unwrap_or(glam::Vec3::Z);
            match c {
                [a, b, c] => [get(*a), get(*b), get(*c)],
                _ => [glam::Vec3::Z; 3],
            }
        }));
    }
}

/// Reusable buffers of [`CreaseTable::corner_normals`].
#[derive(Clone, Debug, Default)]
pub struct CreaseScratch {
    face: Vec<Vec3A>,
    slots: Vec<Vec3A>,
    mapped: Vec<glam::Vec3>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::vertex_normals;
    use glam::Vec3;

    fn grid(n: usize) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let mut p = Vec::new();
        for j in 0..n {
            for i in 0..n {
                p.push(Vec3::new(i as f32, j as f32, ((i * 7 + j * 3) % 5) as f32 * 0.1));
            }
        }
        let mut t = Vec::new();
        for j in 0..n - 1 {
            for i in 0..n - 1 {
                let a = (j * n + i) as u32;
                t.push([a, a + 1, a + n as u32 + 1]);
                t.push([a, a + n as u32 + 1, a + n as u32]);
            }
        }
        (p, t)
    }

    #[test]
    fn unit_is_try_normalize_bit_for_bit() {
        let tiny = f32::from_bits(1);
        let cases = [
            Vec3A::ZERO,
            Vec3A::new(-0.0, 0.0, -0.0),
            Vec3A::X,
            Vec3A::new(1.0, -2.0, 3.5),
            Vec3A::new(tiny, 0.0, 0.0),
            Vec3A::new(1e-20, 1e-20, 0.0),
            Vec3A::new(1e-38, 0.0, 0.0),
            Vec3A::new(3e38, 3e38, 0.0),
            Vec3A::new(1e19, 0.0, 0.0),
            Vec3A::new(f32::INFINITY, 0.0, 0.0),
            Vec3A::new(f32::NAN, 1.0, 0.0),
            Vec3A::new(f32::MAX, 0.0, 0.0),
        ];
        for v in cases {
            let want = v.try_normalize().unwrap_or(Vec3A::Z);
            assert_eq!(unit(v).to_array().map(f32::to_bits), want.to_array().map(f32::to_bits), "{v}");
        }
        // The four-lane form gives the same bits in every lane, whatever its neighbours.
        for (i, &v) in cases.iter().enumerate() {
            for k in 0..4 {
                let mut four = [cases[(i + 5) % cases.len()], Vec3A::NEG_Y, cases[(i + 7) % cases.len()], Vec3A::ONE];
                four[k] = v;
                let got = unit4(four);
                for (g, &w) in got.iter().zip(&four) {
                    assert_eq!(g.to_array().map(f32::to_bits), unit(w).to_array().map(f32::to_bits), "{w} in lane {k}");
                }
            }
        }
    }

    #[test]
    fn incremental_equals_full_recomputation() {
        let (mut p, t) = grid(8);
        let a = |p: &[Vec3]| p.iter().map(|&v| Vec3A::from(v)).collect::<Vec<_>>();
        let same = |c: &NormalCache, p: &[Vec3]| {
            c.normals().iter().zip(vertex_normals(p, &t)).all(|(x, y)| (Vec3::from(*x) - y).abs().max_element() < 1e-6)
        };
        let mut cache = NormalCache::new(&a(&p), &t);
        assert!(same(&cache, &p));
        for step in 0..5 {
            let moved = [9u32 + step, 27, 40 + step];
            for &m in &moved {
                p[m as usize] += Vec3::new(0.1, -0.2, 0.3 * step as f32);
            }
            let mut changed = Vec::new();
            cache.update(&a(&p), &moved, &mut changed);
            assert!(same(&cache, &p), "step {step}");
            let fresh = NormalCache::new(&a(&p), &t);
            assert_eq!(cache.normals(), fresh.normals(), "incremental = full, bit for bit");
            assert!(changed.len() < p.len() / 2, "only the one-ring is touched");
        }
        // A large dirty set takes the full pass, same result.
        for v in p.iter_mut() {
            v.z += 0.05 * v.x;
        }
        let all: Vec<u32> = (0..p.len() as u32).collect();
        let mut changed = Vec::new();
        cache.update(&a(&p), &all, &mut changed);
        assert_eq!(changed.len(), p.len());
        assert_eq!(cache.normals(), NormalCache::new(&a(&p), &t).normals());
    }

    #[test]
    fn region_paths_agree_bit_for_bit() {
        let (mut p, t) = grid(9);
        let a = |p: &[Vec3]| p.iter().map(|&v| Vec3A::from(v)).collect::<Vec<_>>();
        let movable: Vec<u32> = vec![10, 11, 12, 19, 20, 21, 40];
        let mut cache = NormalCache::new(&a(&p), &t);
        cache.set_region(&movable);
        let fresh_like = |p: &[Vec3]| {
            let mut c = NormalCache::new(&a(p), &t);
            c.set_region(&movable);
            c
        };
        for step in 0..4 {
            // One vertex (one-ring walk), then all movable ones (region pass).
            let moved: Vec<u32> = if step % 2 == 0 { vec![movable[step]] } else { movable.clone() };
            for &m in &moved {
                p[m as usize] += Vec3::new(0.05, 0.1 * step as f32, -0.2);
            }
            let mut changed = Vec::new();
            cache.update(&a(&p), &moved, &mut changed);
            // A cache built on these positions with the same region: same bits. (Its fixed
            // part comes from the neutral positions here since outside triangles never move.)
            let mut rebuilt = fresh_like(&p);
            rebuilt.set_region(&movable);
            assert_eq!(cache.normals(), rebuilt.normals(), "step {step}");
            for (x, y) in cache.normals().iter().zip(vertex_normals(&p, &t)) {
                assert!((Vec3::from(*x) - y).abs().max_element() < 1e-5, "step {step}");
            }
        }
    }

    /// `update_lazy` recomputes what `update` does and names the same vertices: a one-ring
    /// update lists them, a region pass returns `Region` with the region's vertices.
    #[test]
    fn lazy_update_names_the_same_vertices() {
        let (mut p, t) = grid(9);
        let a = |p: &[Vec3]| p.iter().map(|&v| Vec3A::from(v)).collect::<Vec<_>>();
        // Every vertex movable: moving them all takes the region pass, one the one-ring walk.
        let movable: Vec<u32> = (0..p.len() as u32).collect();
        let mut eager = NormalCache::with_region(&a(&p), &t, &movable);
        let mut lazy = eager.clone();
        let mut regions = 0;
        for step in 0..4 {
            let moved: Vec<u32> = if step % 2 == 0 { vec![movable[step]] } else { movable.clone() };
            for &m in &moved {
                p[m as usize] += Vec3::new(0.05, 0.1 * step as f32, -0.2);
            }
            let (mut want, mut got, mut sunk) = (Vec::new(), Vec::new(), Vec::new());
            eager.update(&a(&p), &moved, &mut want);
            let r = lazy.update_lazy(&a(&p), &moved, &mut got, |v, _| sunk.push(v));
            if r == Recomputed::Region {
                assert!(got.is_empty(), "step {step}");
                got.extend_from_slice(lazy.region_vertices());
                regions += 1;
            }
            assert!(!want.is_empty(), "step {step}");
            assert_eq!(got, want, "step {step}");
            assert_eq!(sunk.len(), want.len(), "step {step}");
            assert_eq!(lazy.normals(), eager.normals(), "step {step}");
        }
        assert_eq!(regions, 2, "the all-movable steps take the region pass");
        assert_eq!(lazy.update_lazy(&a(&p), &[], &mut Vec::new(), |_, _| {}), Recomputed::Listed);
    }
}
