//! Resolve: the samples of each pixel box-filtered into the picture, each continuous
//! surface among them shaded once.

use super::*;

/// One distinct triangle (or the background) among the samples of a pixel, see
/// [`Renderer::resolve_mixed`].
#[derive(Clone, Copy, Debug)]
pub(super) struct Group {
    pub(super) id: u32,
    /// Samples it covers and the sum of their centres.
    pub(super) count: u32,
    pub(super) sum: (f32, f32),
    /// Rank (after sorting) of the leader of its continuous surface (`usize::MAX`: none yet).
    pub(super) leader: usize,
    /// As the leader: samples of the whole surface and the sum of their centres.
    pub(super) total: u32,
    pub(super) centre: (f32, f32),
}

impl Default for Group {
    fn default() -> Self {
        Group { id: EMPTY, count: 0, sum: (0.0, 0.0), leader: usize::MAX, total: 0, centre: (0.0, 0.0) }
    }
}

impl Renderer {
    /// Box-filter the samples into the picture. A pixel covered by one triangle, or by
    /// triangles of one continuous surface ([`RasterTri::continues`]), is shaded once; a pixel
    /// on a silhouette is shaded once per surface, at the centroid of that surface's samples,
    /// weighted by its sample count and mixed with the background.
    pub(super) fn resolve(&self, img: &mut RgbImage) {
        // The pixel loop is compiled for each factor, so the sample loops have fixed lengths
        // (the constructor keeps `supersample` in 1..=MAX_SUPERSAMPLE).
        match self.options.supersample {
            1 => self.resolve_n::<1>(img),
            2 => self.resolve_n::<2>(img),
            3 => self.resolve_n::<3>(img),
            _ => self.resolve_n::<4>(img),
        }
    }

    /// [`Self::resolve`] with `N` x `N` samples per pixel.
    fn resolve_n<const N: usize>(&self, img: &mut RgbImage) {
        let n = N;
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
        // Scratch of `resolve_mixed`, set up once per frame rather than once per pixel.
        let mut groups = [Group::default(); MAX_PIXEL_SAMPLES];
        let mut batch = Batch::default();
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
            for part in [left, right] {
                match self.background_row.get(..part.len()) {
                    Some(bg_row) => part.copy_from_slice(bg_row),
                    None => part.chunks_exact_mut(3).for_each(|out| out.copy_from_slice(&bg_px)),
                }
            }
            // Pixels shaded by one triangle wait in `batch` and are shaded four at a time.
            for (slot, px) in (lo..hi).enumerate() {
                // The pixel's n rows of n samples, straight from the buffer (a copy only for
                // the mixed pixels: `copy_from_slice` of n ids was a libc call per row).
                let base = py * n * sw + px * n;
                let first = self.buffers.ids.get(base).copied().unwrap_or(EMPTY);
                let uniform = (0..n).all(|sy| {
                    let row = base + sy * sw;
                    self.buffers.ids.get(row..row + n).is_some_and(|r| r.iter().all(|&i| i == first))
                });
                let lead = if uniform {
                    first
                } else {
                    // `ids` holds n x n: exactly n rows of n.
                    for (sy, dst) in ids.chunks_exact_mut(n).enumerate() {
                        let row = base + sy * sw;
                        for (sx, d) in dst.iter_mut().enumerate() {
                            *d = self.buffers.ids.get(row + sx).copied().unwrap_or(EMPTY);
                        }
                    }
                    self.continuous_pair(ids).unwrap_or(EMPTY)
                };
                if lead != EMPTY {
                    if batch.push(lead, (px * n) as f32 + half, (py * n) as f32 + half, slot) {
                        self.flush(&mut batch, middle);
                    }
                    continue;
                }
                let Some(out) = middle.get_mut(slot * 3..slot * 3 + 3) else { continue };
                if uniform {
                    out.copy_from_slice(&bg_px);
                } else {
                    let colour = self.resolve_mixed(ids, &centres, &mut groups, (px * n) as f32, (py * n) as f32, bg);
                    out.copy_from_slice(&quantise(colour));
                }
            }
            self.flush(&mut batch, middle);
        }
    }

    /// For a pixel whose samples (`ids`) all belong to two triangles of one continuous
    /// surface (the usual mixed pixel inside a mesh), the one covering more samples (the
    /// first in row-major order on a tie). [`Self::resolve_mixed`] shades such a pixel once,
    /// with that triangle at the centroid of all its samples (the pixel centre: the sums of
    /// sample centres are exact), weighted by the full count: the same colour, without its
    /// group table and sort.
    fn continuous_pair(&self, ids: &[u32]) -> Option<u32> {
        let first = *ids.first()?;
        let (mut other, mut n_first, mut n_other) = (EMPTY, 0u32, 0u32);
        for &i in ids {
            if i == first {
                n_first += 1;
            } else if i == EMPTY || (other != EMPTY && i != other) {
                return None;
            } else {
                other = i;
                n_other += 1;
            }
        }
        if first == EMPTY || other == EMPTY {
            return None;
        }
        let (a, b) = (self.buffers.tris.get(first as usize)?, self.buffers.tris.get(other as usize)?);
        a.continues(b).then_some(if n_other > n_first { other } else { first })
    }

    /// The colour of a pixel whose samples (`ids`, row-major, centred at `centres` from the
    /// pixel's corner at sample position `x0`, `y0`) hold more than one triangle or the
    /// background.
    fn resolve_mixed(
        &self,
        ids: &[u32],
        centres: &[(f32, f32); MAX_PIXEL_SAMPLES],
        groups: &mut [Group; MAX_PIXEL_SAMPLES],
        x0: f32,
        y0: f32,
        bg: Vec3A,
    ) -> Vec3A {
        // Distinct ids with their sample counts and sample-centre sums; at most one per sample,
        // and there are at most MAX_PIXEL_SAMPLES samples (the zip with `centres`). Only the
        // first `k` entries are this pixel's: each is reset when it is taken.
        let mut k = 0;
        for (&s, &(cx, cy)) in ids.iter().zip(centres) {
            let slot = match groups.iter().take(k).position(|g| g.id == s) {
                Some(slot) => slot,
                None => {
                    if let Some(g) = groups.get_mut(k) {
                        *g = Group { id: s, ..Group::default() };
                    }
                    k += 1;
                    k - 1
                }
            };
            // Always present: slot < k <= MAX_PIXEL_SAMPLES.
            let Some(g) = groups.get_mut(slot) else { break };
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
}
