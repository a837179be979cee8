//! The mouth's extent along its axis, measured in the picture: how far the lip line (the dark
//! crease or opening between the lips) reaches from the mouth's centre on each side.
//!
//! A lip corner's patch is mostly the lip line, an edge along the very direction in which a
//! stretch or a squeeze moves the corner, and the corner's look changes as the lips thin or
//! bunch; neither Lucas-Kanade nor a patch search follows it well (with Lucas-Kanade corners
//! the mask's lip stretch / squeeze read a median gain of 0.21: `docs/synthesis-eval.md`).
//! The end of the lip line is seen
//! directly: along the mouth axis, the darkness of each cross-section (the skin at its ends
//! minus its darkest sample) stays high up to the corner and falls to the skin's level beyond.
//! Measured on the neutral picture and on the current one with the same centre and axis
//! (the registration maps one onto the other), the difference of the two extents is the
//! corner's motion along the mouth; the landmark model keeps the motion across it.

use glam::Vec2;

use super::refine::Grey;

/// Settings of [`extent`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MouthOptions {
    /// Half-height of a cross-section, as a fraction of the neutral mouth width.
    pub half_height: f32,
    /// How far out a corner is looked for, as a fraction of the neutral mouth width (from the
    /// centre).
    pub reach: f32,
    /// A cross-section belongs to the lip line while its darkness is at least this fraction of
    /// the line's darkness near the centre.
    pub threshold: f32,
}

impl Default for MouthOptions {
    fn default() -> Self {
        MouthOptions { half_height: 0.15, reach: 0.85, threshold: 0.4 }
    }
}

/// Darkness of the cross-section at `c` across `n`: the mean of its two ends minus its darkest
/// sample.
fn darkness(g: &Grey, c: Vec2, n: Vec2, half: f32) -> Option<f32> {
    let k = half.round().max(2.0) as i32;
    let mut lo = f32::INFINITY;
    for s in -k..=k {
        lo = lo.min(g.sample(c + n * s as f32)?);
    }
    let ends = 0.5 * (g.sample(c - n * k as f32)? + g.sample(c + n * k as f32)?);
    Some(ends - lo)
}

/// Distance from `centre` along unit `axis` (pixels) at which the lip line ends, for a mouth
/// of width `width` pixels. None when no line is seen near the centre, or it does not end
/// within the reach.
pub fn extent(g: &Grey, centre: Vec2, axis: Vec2, width: f32, opts: &MouthOptions) -> Option<f32> {
    let axis = axis.try_normalize()?;
    let n = axis.perp();
    let half = width * opts.half_height;
    let far = (width * opts.reach).ceil() as i32;
    let profile: Vec<f32> = (0..=far).map(|t| darkness(g, centre + axis * t as f32, n, half).unwrap_or(0.0)).collect();
    // The line's darkness near the centre: the median over the inner half of the half-mouth.
    let (a, b) = ((0.1 * width) as usize, (0.35 * width) as usize);
    let mut inner: Vec<f32> = profile.get(a..=b)?.to_vec();
    inner.sort_by(f32::total_cmp);
    let reference = *inner.get(inner.len() / 2)?;
    if !(reference > 8.0) {
        return None;
    }
    let thr = reference * opts.threshold;
    // The first place beyond the inner part where the line fades for two samples running.
    let start = b;
    let mut t = start;
    while t + 1 < profile.len() {
        let (p, q) = (*profile.get(t)?, *profile.get(t + 1)?);
        if p < thr && q < thr {
            // Interpolate the crossing between t - 1 and t.
            let prev = *profile.get(t.checked_sub(1)?)?;
            let frac = if prev > p { ((prev - thr) / (prev - p)).clamp(0.0, 1.0) } else { 0.0 };
            return Some(t as f32 - 1.0 + frac);
        }
        t += 1;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A skin-coloured picture with a dark horizontal line from x0 to x1 at y = 50.
    fn line(x0: f32, x1: f32) -> Grey {
        let img = image::RgbImage::from_fn(200, 100, |x, y| {
            let (x, y) = (x as f32, y as f32);
            let on = x >= x0 && x <= x1 && (y - 50.0).abs() <= 1.0;
            let v = if on { 60 } else { 200 };
            image::Rgb([v, v, v])
        });
        Grey::from_rgb(&img)
    }

    #[test]
    fn the_end_of_the_line_is_found_on_each_side() {
        let g = line(60.0, 140.0);
        let o = MouthOptions::default();
        let c = Vec2::new(100.0, 50.0);
        let r = extent(&g, c, Vec2::X, 80.0, &o).unwrap();
        let l = extent(&g, c, -Vec2::X, 80.0, &o).unwrap();
        assert!((r - 40.5).abs() < 1.0 && (l - 40.5).abs() < 1.0, "{l} {r}");
        // A stretched line: each end 10 px further out.
        let s = line(50.0, 150.0);
        let r2 = extent(&s, c, Vec2::X, 80.0, &o).unwrap();
        assert!((r2 - r - 10.0).abs() < 0.6, "{r} -> {r2}");
    }

    #[test]
    fn no_line_no_extent() {
        let g = line(300.0, 300.0);
        assert_eq!(extent(&g, Vec2::new(100.0, 50.0), Vec2::X, 80.0, &MouthOptions::default()), None);
    }
}
