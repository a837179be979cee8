//! Clipping against the near plane and the guard band (Sutherland-Hodgman, intersections
//! computed from the inside vertex) and projection onto the snapped sample grid.

use super::*;

/// One vertex during clipping.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct ClipVert {
    pub(super) clip: Vec4,
    pub(super) pos: Vec3A,
    pub(super) nrm: Vec3A,
    pub(super) uv: Vec2,
}

impl ClipVert {
    pub(super) fn lerp(a: &ClipVert, b: &ClipVert, t: f32) -> ClipVert {
        ClipVert {
            clip: a.clip.lerp(b.clip, t),
            pos: a.pos.lerp(b.pos, t),
            nrm: a.nrm.lerp(b.nrm, t),
            uv: a.uv.lerp(b.uv, t),
        }
    }
}

/// Signed distances to the clip planes (inside >= 0): near, and the guard band.
pub(super) fn plane_distance(c: Vec4, plane: usize) -> f32 {
    match plane {
        0 => c.z,
        1 => GUARD * c.w - c.x,
        2 => GUARD * c.w + c.x,
        3 => GUARD * c.w - c.y,
        _ => GUARD * c.w + c.y,
    }
}
pub(super) const NUM_PLANES: usize = 5;

pub(super) fn outcode(c: Vec4) -> u8 {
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

/// The sides of the viewport (not the guard band) a clip-space point lies beyond: bit 0
/// `x > w`, 1 `x < -w`, 2 `y > w`, 3 `y < -w` (0 for NaN). A triangle whose three corners
/// share a bit lies in that half-space of clip space as a whole (its points are convex
/// combinations of the corners', whatever the sign of `w`), so it covers no sample centre:
/// those are at least half a sample inside the picture, far more than the rounding of the
/// projection.
#[inline]
pub(super) fn viewport_code(c: Vec4) -> u8 {
    u8::from(c.x > c.w) | u8::from(c.x < -c.w) << 1 | u8::from(c.y > c.w) << 2 | u8::from(c.y < -c.w) << 3
}

/// A vertex on the sample grid: snapped position (1/`SUB` sample, y down), depth, 1/w.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct ScreenVert {
    pub(super) x: i64,
    pub(super) y: i64,
    pub(super) z: f32,
    pub(super) inv_w: f32,
}

/// Perspective division and viewport transform onto the `sw` x `sh` sample grid, snapped to
/// 1/`SUB` sample. Shared vertices (projected once per mesh) and the corners of clipped
/// triangles go through this one function, so a vertex lands on the same fixed-point position
/// whichever triangle uses it.
#[inline]
pub(super) fn project(c: Vec4, sw: f32, sh: f32) -> Option<ScreenVert> {
    // Also rejects NaN.
    if c.w.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let iw = 1.0 / c.w;
    let fx = (c.x * iw * 0.5 + 0.5) * sw;
    let fy = (0.5 - c.y * iw * 0.5) * sh;
    Some(ScreenVert { x: round_to_i64(fx * SUB as f32), y: round_to_i64(fy * SUB as f32), z: c.z * iw, inv_w: iw })
}

/// `v.round() as i64` (half away from zero, saturating, NaN to 0) without the libm call
/// `f32::round` is on baseline x86-64 (no SSE4.1): the truncation and the fraction left are
/// exact (below 2^23 the fraction is representable; above it every float is an integer).
#[inline]
pub(super) fn round_to_i64(v: f32) -> i64 {
    let i = v as i64;
    let frac = v - i as f32;
    if frac >= 0.5 {
        i.saturating_add(1)
    } else if frac <= -0.5 {
        i.saturating_sub(1)
    } else {
        i
    }
}

/// Project the three corners of a clipped piece (None when one is not in front of the eye).
pub(super) fn project_all(v: &[ClipVert; 3], sw: f32, sh: f32) -> Option<[ScreenVert; 3]> {
    Some([project(v[0].clip, sw, sh)?, project(v[1].clip, sw, sh)?, project(v[2].clip, sw, sh)?])
}

/// Clip a triangle against the near plane and the guard band. Returns the vertex count.
pub(super) fn clip_polygon(tri: &[ClipVert; 3], out: &mut [ClipVert; MAX_CLIP_VERTS]) -> usize {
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
