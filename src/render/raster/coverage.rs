//! Coverage and depth: triangles snapped to 1/256 sample, integer edge functions with the
//! top-left fill rule, the supersampled buffer with its touched spans and the coarse tile
//! depth test.

use super::*;

/// What shading needs of one triangle corner.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Corner {
    pub(super) pos: Vec3A,
    pub(super) nrm: Vec3A,
    pub(super) uv: Vec2,
    /// Mesh vertex index, or [`NO_VERTEX`].
    pub(super) vert: u32,
}

/// Which surface a triangle belongs to.
#[derive(Clone, Copy, Debug)]
pub(super) struct TriMeta {
    pub(super) geometry: u32,
    /// Index of the mesh in the pose.
    pub(super) mesh: u32,
    /// Index of the source triangle in its geometry (shared by the pieces of a clipped one).
    pub(super) source: u32,
    pub(super) two_sided: bool,
}

/// A triangle that reached the sample buffer, with what shading needs.
#[derive(Clone, Copy, Debug)]
pub(super) struct RasterTri {
    /// Corner 0 in sample units.
    pub(super) x0: f32,
    pub(super) y0: f32,
    /// Screen-space barycentric weights of corners 1 and 2 as gradients from corner 0:
    /// `l = g[0]·(x - x0) + g[1]·(y - y0)`.
    pub(super) l1: [f32; 2],
    pub(super) l2: [f32; 2],
    pub(super) inv_w: [f32; 3],
    pub(super) corners: [Corner; 3],
    pub(super) meta: TriMeta,
}

impl RasterTri {
    /// Whether `other` continues the same smooth surface: same mesh and a shared vertex with
    /// the same texture coordinate (or a piece of the same clipped triangle). Such triangles
    /// interpolate the same normals across their shared edge, so one shading sample serves
    /// a pixel they split.
    pub(super) fn continues(&self, other: &RasterTri) -> bool {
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
pub(super) fn orient(ax: i64, ay: i64, bx: i64, by: i64, px: i64, py: i64) -> i64 {
    (bx - ax) * (py - ay) - (by - ay) * (px - ax)
}

/// Top-left rule for a positively oriented triangle (y down): a top edge is horizontal and
/// runs in +x; a left edge runs upwards (-y).
#[inline]
pub(super) fn is_top_left(ax: i64, ay: i64, bx: i64, by: i64) -> bool {
    (ay == by && bx > ax) || by < ay
}

/// The supersampled coverage/depth buffer and the frame's triangles.
///
/// Each sample row remembers the span of columns triangles touched this frame, so the next
/// frame clears only those and the resolve fills the rest of the picture with the background
/// without reading the buffer.
#[derive(Debug, Default)]
pub(super) struct Buffers {
    pub(super) sw: usize,
    pub(super) sh: usize,
    pub(super) depth: Vec<f32>,
    pub(super) ids: Vec<u32>,
    /// Per sample row: columns `span_lo..span_hi` may hold triangle samples (empty when
    /// `span_lo >= span_hi`); everything else is at its cleared value.
    pub(super) span_lo: Vec<u32>,
    pub(super) span_hi: Vec<u32>,
    pub(super) tris: Vec<RasterTri>,
    /// Farthest depth of each `TILE` x `TILE` tile (infinite where a sample is empty), as
    /// of the last [`Buffers::build_tile_max`].
    pub(super) tile_max: Vec<f32>,
    pub(super) tiles_w: usize,
}

impl Buffers {
    pub(super) fn reset(&mut self, sw: usize, sh: usize) {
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
    pub(super) fn build_tile_max(&mut self) {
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
                // Column by column first (independent lanes, which the compiler vectorises),
                // then across: the same maximum (NaN skipped, ±0 equal for the test).
                let mut lanes = [f32::NEG_INFINITY; TILE];
                for r in rows.clone() {
                    if let Some(d) = self.depth.get(r * sw + cols.start..r * sw + cols.end) {
                        for (m, &v) in lanes.iter_mut().zip(d) {
                            *m = if v > *m { v } else { *m };
                        }
                    }
                }
                let far = lanes.iter().fold(f32::NEG_INFINITY, |m, &v| if v > m { v } else { m });
                if let Some(t) = self.tile_max.get_mut(ty * tw + tx) {
                    *t = far;
                }
            }
        }
    }

    /// Whether a triangle lies behind every sample of every tile its bounding box touches
    /// (so rasterising it could not change a sample). Exact: depth is affine over the
    /// triangle, so no sample of it is nearer than its nearest corner.
    pub(super) fn occluded(&self, s: &[ScreenVert; 3]) -> bool {
        let near = s[0].z.min(s[1].z).min(s[2].z);
        if !near.is_finite() || self.tiles_w == 0 {
            return false;
        }
        let Some((x0, x1, y0, y1)) = self.sample_bounds(s.map(|v| v.x), s.map(|v| v.y)) else { return true };
        let t = TILE as i64;
        (y0 / t..=y1 / t).all(|ty| {
            (x0 / t..=x1 / t)
                .all(|tx| self.tile_max.get(ty as usize * self.tiles_w + tx as usize).is_some_and(|&far| far < near))
        })
    }

    /// Record a triangle (snapped corners, signed doubled area `area`, nonzero) and
    /// scan-convert it. Returns whether any sample centre lay inside it.
    pub(super) fn push_triangle(&mut self, s: [ScreenVert; 3], area: i64, corners: [Corner; 3], meta: TriMeta) -> bool {
        let Ok(id) = u32::try_from(self.tris.len()) else { return false };
        if id == EMPTY || area == 0 {
            return false;
        }
        // Rasterise with positive orientation.
        let ([s0, s1, s2], [c0, c1, c2]) = (s, corners);
        let (s, corners) = if area < 0 { ([s0, s2, s1], [c0, c2, c1]) } else { ([s0, s1, s2], [c0, c1, c2]) };
        let (x, y) = (s.map(|v| v.x), s.map(|v| v.y));
        // No sample centre in the bounding box (a sub-sample triangle, or one off the
        // buffer): nothing to record.
        if self.sample_bounds(x, y).is_none() {
            return false;
        }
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

    /// The first and last sample column and row whose centres the bounding box of the
    /// snapped vertices `x`, `y` holds, clamped to the buffer (`None`: no sample).
    #[inline]
    pub(super) fn sample_bounds(&self, x: [i64; 3], y: [i64; 3]) -> Option<(i64, i64, i64, i64)> {
        let half = SUB / 2;
        // Sample i has its centre at i*SUB + SUB/2.
        let first = |lo: i64| -((-(lo - half)).div_euclid(SUB));
        let last = |hi: i64| (hi - half).div_euclid(SUB);
        let x0 = first(x[0].min(x[1]).min(x[2])).max(0);
        let x1 = last(x[0].max(x[1]).max(x[2])).min(self.sw as i64 - 1);
        let y0 = first(y[0].min(y[1]).min(y[2])).max(0);
        let y1 = last(y[0].max(y[1]).max(y[2])).min(self.sh as i64 - 1);
        (x0 <= x1 && y0 <= y1).then_some((x0, x1, y0, y1))
    }

    /// Scan-convert one triangle (vertices already snapped, positively oriented). Returns
    /// whether any sample centre lay inside it (whatever the depth test said).
    pub(super) fn rasterize(&mut self, x: [i64; 3], y: [i64; 3], z: [f32; 3], id: u32) -> bool {
        let area = orient(x[0], y[0], x[1], y[1], x[2], y[2]);
        if area <= 0 {
            return false;
        }
        let half = SUB / 2;
        let Some((x0, x1, y0, y1)) = self.sample_bounds(x, y) else { return false };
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
        let row = edges.map(|e| e.0);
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
        let sw = self.sw;
        // Written out: through `array::map` the constructor was not inlined.
        let mut walks = [
            EdgeWalk::new(row[0], step_x[0], step_y[0]),
            EdgeWalk::new(row[1], step_x[1], step_y[1]),
            EdgeWalk::new(row[2], step_x[2], step_y[2]),
        ];
        let last_col = x1 - x0;
        let mut covered = false;
        for sy in y0 as usize..=y1 as usize {
            let (mut k_lo, mut k_hi) = (0i64, last_col);
            for w in &walks {
                match w.kind {
                    EdgeKind::Rising => k_lo = k_lo.max(w.q),
                    EdgeKind::Falling => k_hi = k_hi.min(w.q),
                    EdgeKind::Flat if w.q < 0 => k_hi = -1,
                    EdgeKind::Flat => {}
                }
            }
            for w in &mut walks {
                w.step();
            }
            if k_lo > k_hi {
                z_row += dzdy;
                continue;
            }
            // Depth at the first covered sample (the same affine function as everywhere).
            let mut zf = z_row + k_lo as f64 * dzdx;
            z_row += dzdy;
            let (lo, hi) = ((x0 + k_lo) as usize, (x0 + k_hi) as usize + 1);
            let range = sy * sw + lo..sy * sw + hi;
            let (Some(depth), Some(ids)) = (self.depth.get_mut(range.clone()), self.ids.get_mut(range)) else {
                break;
            };
            for (d, slot) in depth.iter_mut().zip(ids.iter_mut()) {
                let zs = zf as f32;
                if zs < *d {
                    *d = zs;
                    *slot = id;
                }
                zf += dzdx;
            }
            covered = true;
            if let (Some(a), Some(b)) = (self.span_lo.get_mut(sy), self.span_hi.get_mut(sy)) {
                *a = (*a).min(lo as u32);
                *b = (*b).max(hi as u32);
            }
        }
        covered
    }
}

/// How an edge function `r + k·s` (k the sample in the row) bounds a row's inside run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum EdgeKind {
    /// `s > 0`: inside from some k on.
    Rising,
    /// `s < 0`: inside up to some k.
    Falling,
    /// `s = 0`: the whole row is inside or outside.
    Flat,
}

/// Where one edge's function `r + k·s` changes sign along each sample row of a triangle,
/// stepped from row to row exactly in integers (a Bresenham-style quotient and remainder:
/// no division per row, no rounding).
///
/// `q` is the bound of the row: for a rising edge the first inside k (`ceil(-r / s)`), for a
/// falling one the last (`floor(r / -s)`), for a flat edge `r` itself (inside when `>= 0`).
#[derive(Clone, Copy, Debug)]
pub(super) struct EdgeWalk {
    pub(super) kind: EdgeKind,
    pub(super) q: i64,
    /// The remainder, in `0..den`: rising `rem = r + q·s`, falling `rem = r - q·|s|`.
    rem: i64,
    /// `|s|`.
    den: i64,
    /// The change of `q` and `rem` per row, from the row step `t` of the edge function, and
    /// of `q` when `rem` wraps.
    dq: i64,
    dr: i64,
    carry: i64,
}

impl EdgeWalk {
    /// The edge `r + k·s` on the first row, `t` its change per row.
    #[inline(always)]
    pub(super) fn new(r: i64, s: i64, t: i64) -> Self {
        match s.signum() {
            1 => {
                let ((q, rem), (dq, dr)) = (div_rem_floor(r, s), div_rem_floor(t, s));
                EdgeWalk { kind: EdgeKind::Rising, q: -q, rem, den: s, dq: -dq, dr, carry: -1 }
            }
            -1 => {
                let ((q, rem), (dq, dr)) = (div_rem_floor(r, -s), div_rem_floor(t, -s));
                EdgeWalk { kind: EdgeKind::Falling, q, rem, den: -s, dq, dr, carry: 1 }
            }
            _ => EdgeWalk { kind: EdgeKind::Flat, q: r, rem: 0, den: 1, dq: t, dr: 0, carry: 0 },
        }
    }

    /// Move to the next row.
    #[inline]
    pub(super) fn step(&mut self) {
        // With t = d·den + dr (0 <= dr < den): r' = r + t moves the crossing by d samples
        // (against the edge's direction when rising), plus one more when the remainder wraps.
        self.q += self.dq;
        self.rem += self.dr;
        if self.rem >= self.den {
            self.rem -= self.den;
            self.q += self.carry;
        }
    }
}

/// `(a.div_euclid(b), a.rem_euclid(b))` for `b > 0`, with one hardware division (the two
/// std calls were two).
#[inline]
pub(super) fn div_rem_floor(a: i64, b: i64) -> (i64, i64) {
    let (q, r) = (a / b, a % b);
    if r < 0 {
        (q - 1, r + b)
    } else {
        (q, r)
    }
}
