//! Vertex normals of a deformed mesh, updated only around the vertices that moved.
//!
//! Normals are the area-weighted sums of the incident triangles' normals, as
//! [`crate::face::vertex_normals`] computes them (same summation order; SIMD `Vec3A`
//! arithmetic, so they agree to rounding), and an incremental update gives the same bits as
//! a full recomputation. An update recomputes the normal of
//! every triangle touching a dirty vertex, then the normal of every corner of those
//! triangles (the one-ring), and nothing else. Smooth normals everywhere: the VRML
//! creaseAngle is not applied (the renderer may split creases itself).

use glam::Vec3A;

/// Cached triangle and vertex normals of one geometry.
#[derive(Clone, Debug)]
pub struct NormalCache {
    triangles: Vec<[u32; 3]>,
    /// Vertex -> incident triangles (CSR), in triangle order, one entry per corner.
    offsets: Vec<u32>,
    incident: Vec<u32>,
    face: Vec<Vec3A>,
    normals: Vec<Vec3A>,
    tri_stamp: Vec<u32>,
    vert_stamp: Vec<u32>,
    stamp: u32,
    /// Triangles with a corner that can move, ascending ([`NormalCache::set_region`]).
    region_tris: Vec<u32>,
    /// Corners of `region_tris`, ascending: the normals a moving region can change.
    region_verts: Vec<u32>,
}

impl NormalCache {
    /// Build the cache on the neutral positions. Triangles must index `positions`
    /// (the engine validates).
    pub fn new(positions: &[Vec3A], triangles: &[[u32; 3]]) -> NormalCache {
        let n = positions.len();
        let mut count = vec![0u32; n + 1];
        for t in triangles {
            for &c in t {
                if let Some(x) = count.get_mut(c as usize + 1) {
                    *x += 1;
                }
            }
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let offsets = count.clone();
        let mut fill = count;
        let mut incident = vec![0u32; offsets.get(n).copied().unwrap_or(0) as usize];
        for (ti, t) in triangles.iter().enumerate() {
            for &c in t {
                if let Some(slot) = fill.get_mut(c as usize) {
                    if let Some(e) = incident.get_mut(*slot as usize) {
                        *e = ti as u32;
                    }
                    *slot += 1;
                }
            }
        }
        let face = triangles.iter().map(|t| face_normal(positions, t)).collect();
        let mut cache = NormalCache {
            triangles: triangles.to_vec(),
            offsets,
            incident,
            face,
            normals: vec![Vec3A::Z; n],
            tri_stamp: vec![0; triangles.len()],
            vert_stamp: vec![0; n],
            stamp: 0,
            region_tris: (0..triangles.len() as u32).collect(),
            region_verts: (0..n as u32).collect(),
        };
        for v in 0..n {
            cache.normals[v] = cache.vertex_normal(v);
        }
        cache
    }

    /// Restrict the region pass to the triangles around `movable` (the vertices that can
    /// ever be dirty; by default every vertex can). Indices past the mesh are ignored.
    pub fn set_region(&mut self, movable: &[u32]) {
        self.next_stamp();
        let stamp = self.stamp;
        let mut tris = Vec::new();
        for &v in movable {
            let (Some(&a), Some(&b)) = (self.offsets.get(v as usize), self.offsets.get(v as usize + 1)) else {
                continue;
            };
            for &t in self.incident.get(a as usize..b as usize).unwrap_or(&[]) {
                if let Some(s) = self.tri_stamp.get_mut(t as usize) {
                    if *s != stamp {
                        *s = stamp;
                        tris.push(t);
                    }
                }
            }
        }
        tris.sort_unstable();
        let mut verts: Vec<u32> =
            tris.iter().filter_map(|&t| self.triangles.get(t as usize)).flat_map(|t| t.iter().copied()).collect();
        verts.sort_unstable();
        verts.dedup();
        self.region_tris = tris;
        self.region_verts = verts;
    }

    /// Current unit normals.
    pub fn normals(&self) -> &[Vec3A] {
        &self.normals
    }

    #[inline]
    fn vertex_normal(&self, v: usize) -> Vec3A {
        let (Some(&a), Some(&b)) = (self.offsets.get(v), self.offsets.get(v + 1)) else { return Vec3A::Z };
        let mut acc = Vec3A::ZERO;
        for &t in self.incident.get(a as usize..b as usize).unwrap_or(&[]) {
            acc += self.face.get(t as usize).copied().unwrap_or(Vec3A::ZERO);
        }
        acc.try_normalize().unwrap_or(Vec3A::Z)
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
    /// normal was recomputed onto `changed`. Dirty vertices must lie in the region
    /// ([`NormalCache::set_region`]).
    pub fn update(&mut self, positions: &[Vec3A], dirty: &[u32], changed: &mut Vec<u32>) {
        if dirty.is_empty() {
            return;
        }
        // Most of the region moved: one pass over the region's triangles and corners is
        // cheaper than the stamped one-ring walk, and gives the same values (every normal is
        // the sum of its incident face normals in triangle order either way).
        if dirty.len().saturating_mul(REGION_PASS_DENOMINATOR) > self.region_verts.len() {
            for &t in &self.region_tris {
                if let (Some(f), Some(tri)) = (self.face.get_mut(t as usize), self.triangles.get(t as usize)) {
                    *f = face_normal(positions, tri);
                }
            }
            for &v in &self.region_verts {
                let n = self.vertex_normal(v as usize);
                if let Some(o) = self.normals.get_mut(v as usize) {
                    *o = n;
                }
            }
            changed.extend_from_slice(&self.region_verts);
            return;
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
                    (self.tri_stamp.get_mut(t), self.triangles.get(t), self.face.get_mut(t))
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
        for i in start..changed.len() {
            let v = changed[i] as usize;
            let n = self.vertex_normal(v);
            if let Some(o) = self.normals.get_mut(v) {
                *o = n;
            }
        }
    }
}

/// A dirty set larger than 1 / this of the region's vertices takes the region pass.
const REGION_PASS_DENOMINATOR: usize = 3;

#[inline]
fn face_normal(p: &[Vec3A], t: &[u32; 3]) -> Vec3A {
    match (p.get(t[0] as usize), p.get(t[1] as usize), p.get(t[2] as usize)) {
        (Some(&a), Some(&b), Some(&c)) => (b - a).cross(c - a),
        _ => Vec3A::ZERO,
    }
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
}
