//! Mesh topology and extent: boundary loops, bounds, vertex lookup.

use std::collections::BTreeMap;

use glam::Vec3;

use crate::face::Geometry;

/// Boundary loops of a triangle mesh (edges used by one triangle), as vertex lists.
pub fn boundary_loops(g: &Geometry) -> Vec<Vec<u32>> {
    let mut count: BTreeMap<(u32, u32), u32> = BTreeMap::new();
    for t in &g.triangles {
        let &[t0, t1, t2] = t;
        for (a, b) in [(t0, t1), (t1, t2), (t2, t0)] {
            *count.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let mut adj: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
    for (&(a, b), &c) in &count {
        if c == 1 {
            adj.entry(a).or_default().push(b);
            adj.entry(b).or_default().push(a);
        }
    }
    let mut seen = std::collections::BTreeSet::new();
    let mut loops = Vec::new();
    for &start in adj.keys() {
        if seen.contains(&start) {
            continue;
        }
        let mut lp = vec![start];
        seen.insert(start);
        let mut cur = start;
        loop {
            let next = adj.get(&cur).and_then(|n| n.iter().find(|v| !seen.contains(v)).copied());
            let Some(n) = next else { break };
            seen.insert(n);
            lp.push(n);
            cur = n;
        }
        loops.push(lp);
    }
    loops
}

/// Bounding-box centre and half extent of some geometries.
pub(super) fn bounds(geos: &[&Geometry]) -> Option<(Vec3, Vec3)> {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for g in geos {
        for p in &g.positions {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
    }
    lo.x.is_finite().then(|| ((lo + hi) * 0.5, (hi - lo) * 0.5))
}

/// Position of vertex `v` of `geo`, or an error naming it.
pub(super) fn vertex(geo: &Geometry, v: u32) -> Result<Vec3, String> {
    geo.positions
        .get(v as usize)
        .copied()
        .ok_or_else(|| format!("vertex {v} outside mesh {} of {} vertices", geo.name, geo.positions.len()))
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn boundary_loop_of_a_quad_strip() {
        let g = Geometry {
            name: "q".into(),
            coord_def: None,
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            corner_uvs: None,
            normals: None,
            crease_angle: 0.0,
            solid: false,
            material: Default::default(),
        };
        let loops = boundary_loops(&g);
        assert_eq!(loops.len(), 1);
        assert_eq!(loops[0].len(), 4);
    }
}
