//! A contour across the face's vertical, followed from the neutral picture to the current
//! one: a luma profile down the face through a landmark, averaged over a narrow band across,
//! has its steepest fall at the contour (the chin's lower contour above the shaded neck, the
//! lip / skin boundary above and below the mouth's middle); the neutral profile's window
//! around that fall, found again by normalised correlation in the current picture's profile
//! (sampled through the map from the neutral face onto the current one), gives the contour's
//! motion along the face's vertical. Used by [`super::chin`] and [`super::lips`].

use glam::{Affine2, Vec2};

use super::refine::Grey;

/// Settings of [`contour_shift`], as fractions of the neutral mouth width (lip corner to lip
/// corner), so that they do not depend on the picture's resolution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContourOptions {
    /// The contour is looked for from this far above the landmark...
    pub above: f32,
    /// ... to this far below it.
    pub below: f32,
    /// Half-width of the band across the face over which a profile sample is averaged.
    pub half_band: f32,
    /// Half-length of the neutral profile's window around the contour that is matched.
    pub half_window: f32,
    /// How far the contour may move up...
    pub up: f32,
    /// ... and down.
    pub down: f32,
    /// Smallest zero-mean normalised correlation of the match.
    pub min_correlation: f32,
    /// Smallest luma fall per pixel (0..255) across the neutral contour: a feature without a
    /// visible contour gets no measurement.
    pub min_fall: f32,
    /// Look for the steepest rise (darker above, bright below: the lower lid's skin under the
    /// eye) instead of the steepest fall; [`ContourOptions::min_fall`] then bounds the rise.
    pub rise: bool,
}

/// A luma profile along `down` from `start`, `n` samples 1 px (neutral frame) apart, each the
/// mean over `±half_band` px across, sampled in `g` through `map` (neutral frame -> picture).
fn profile(g: &Grey, map: Affine2, start: Vec2, down: Vec2, n: usize, half_band: f32) -> Option<Vec<f32>> {
    let across = down.perp();
    let k = half_band.round().max(1.0) as i32;
    (0..n)
        .map(|t| {
            let c = start + down * t as f32;
            let mut s = 0.0;
            for j in -k..=k {
                s += g.sample(map.transform_point2(c + across * j as f32))?;
            }
            Some(s / (2 * k + 1) as f32)
        })
        .collect()
}

/// Zero-mean normalised correlation of two equal-length slices.
fn ncc(a: &[f32], b: &[f32]) -> Option<f32> {
    let n = a.len().min(b.len());
    if n < 3 {
        return None;
    }
    let (ma, mb) = (a.iter().take(n).sum::<f32>() / n as f32, b.iter().take(n).sum::<f32>() / n as f32);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b).take(n) {
        let (x, y) = (x - ma, y - mb);
        sab += x * y;
        saa += x * x;
        sbb += y * y;
    }
    let d = (saa * sbb).sqrt();
    (d > 1e-3).then(|| sab / d)
}

/// Which slope extremum of the neutral profile is the contour, and which part of the profile
/// around it is matched ([`contour_shift_with`]); lengths are fractions of the neutral mouth
/// width, as in [`ContourOptions`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgeChoice {
    /// The contour is the first local extremum of the slope, from the top of the range, that
    /// reaches this fraction of the steepest slope in the range (1 or more: the steepest).
    pub first_of: f32,
    /// The matched window reaches this far above the contour...
    pub before: f32,
    /// ... and this far below it.
    pub after: f32,
}

impl EdgeChoice {
    /// The steepest slope, matched over [`ContourOptions::half_window`] either side
    /// ([`contour_shift`]).
    pub fn steepest(opts: &ContourOptions) -> EdgeChoice {
        EdgeChoice { first_of: 1.0, before: opts.half_window, after: opts.half_window }
    }
}

/// How far (neutral-frame pixels, + down the face) a contour moved from the neutral picture
/// `gn` to the current one `gc`, and the match's correlation. The contour is the steepest
/// fall (bright above, darker below; or rise, [`ContourOptions::rise`]) of the neutral profile within
/// [`ContourOptions::above`] / [`ContourOptions::below`] of `anchor` (the neutral landmark),
/// `down` the neutral face's downward unit vector, `width` the neutral mouth width,
/// `forward` the map from the neutral picture onto the current one. None when the neutral
/// picture shows no contour or the match is poor.
pub fn contour_shift(
    gn: &Grey,
    gc: &Grey,
    anchor: Vec2,
    down: Vec2,
    width: f32,
    forward: Affine2,
    opts: &ContourOptions,
) -> Option<(f32, f32)> {
    contour_shift_with(gn, gc, anchor, down, width, forward, opts, &EdgeChoice::steepest(opts))
}

/// [`contour_shift`] with the contour and the matched window chosen by `edge`
/// ([`ContourOptions::half_window`] is then not used): a lid's edge is matched mostly on its
/// skin side, which moves with the lid, and little on the eye's side, whose content changes
/// with gaze and blinks.
#[allow(clippy::too_many_arguments)]
pub fn contour_shift_with(
    gn: &Grey,
    gc: &Grey,
    anchor: Vec2,
    down: Vec2,
    width: f32,
    forward: Affine2,
    opts: &ContourOptions,
    edge: &EdgeChoice,
) -> Option<(f32, f32)> {
    let down = down.try_normalize()?;
    if !(width > 4.0) {
        return None;
    }
    let px = |f: f32| (f * width).round().max(1.0) as usize;
    let (above, below) = (px(opts.above), px(opts.below));
    let (before, after) = (px(edge.before), px(edge.after));
    let (up, dn) = (px(opts.up), px(opts.down));
    let half_band = opts.half_band * width;
    // The neutral profile and its contour (the steepest fall or rise, or the first one from
    // the top that comes near it).
    let top = anchor - down * above as f32;
    let neutral = profile(gn, Affine2::IDENTITY, top, down, above + below + 1, half_band)?;
    let sign = if opts.rise { -1.0 } else { 1.0 };
    let slopes: Vec<f32> = (1..neutral.len().saturating_sub(1))
        .map(|t| Some(0.5 * (neutral.get(t - 1)? - neutral.get(t + 1)?) * sign))
        .collect::<Option<_>>()?;
    let fall = slopes.iter().copied().fold(0.0f32, f32::max);
    if fall < opts.min_fall {
        return None;
    }
    let floor = fall * edge.first_of.min(1.0);
    let next = |i: usize| slopes.get(i + 1).copied().unwrap_or(f32::NEG_INFINITY);
    let edge_at = 1 + slopes.iter().enumerate().position(|(i, &f)| f >= floor && f >= next(i))?;
    // The window around it, in the neutral picture and in the current one over the shifts.
    let len = before + after + 1;
    let w0 = top + down * (edge_at as f32 - before as f32);
    let window = profile(gn, Affine2::IDENTITY, w0, down, len, half_band)?;
    let from = w0 - down * up as f32;
    let current = profile(gc, forward, from, down, len + up + dn, half_band)?;
    let scores: Vec<Option<f32>> =
        (0..=up + dn).map(|s| current.get(s..s + len).and_then(|c| ncc(&window, c))).collect();
    let (best, c) =
        scores.iter().enumerate().filter_map(|(i, c)| Some((i, (*c)?))).max_by(|a, b| a.1.total_cmp(&b.1))?;
    // A best match at either end of the range is no peak: the contour left the range, or
    // another edge (the mouth line below a puckered upper lip) is being matched as it enters.
    if c < opts.min_correlation || best == 0 || best == up + dn {
        return None;
    }
    let mut shift = best as f32 - up as f32;
    if let (Some(Some(a)), Some(Some(b))) =
        (best.checked_sub(1).map(|i| scores.get(i).copied().flatten()), scores.get(best + 1))
    {
        let d = a - 2.0 * c + b;
        if d < -1e-6 {
            shift += (0.5 * (a - b) / d).clamp(-0.5, 0.5);
        }
    }
    Some((shift, c))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lit chin (bright, with a soft shading ramp) above a darker neck, the contour at
    /// `edge` px.
    fn chin(edge: f32) -> Grey {
        let img = image::RgbImage::from_fn(200, 200, |_, y| {
            let y = y as f32;
            let v = if y < edge { 200.0 - 0.5 * (edge - y).min(40.0) } else { 120.0 + 0.3 * (y - edge).min(30.0) };
            let v = v as u8;
            image::Rgb([v, v, v])
        });
        Grey::from_rgb(&img)
    }

    #[test]
    fn a_lowered_contour_is_measured() {
        let (a, b) = (chin(110.0), chin(117.5));
        let (s, c) =
            contour_shift(&a, &b, Vec2::new(100.0, 100.0), Vec2::Y, 80.0, Affine2::IDENTITY, &ContourOptions::CHIN)
                .unwrap();
        assert!((s - 7.5).abs() < 0.6 && c > 0.95, "{s} {c}");
        // The same picture: no motion.
        let (s, _) =
            contour_shift(&a, &a, Vec2::new(100.0, 100.0), Vec2::Y, 80.0, Affine2::IDENTITY, &ContourOptions::CHIN)
                .unwrap();
        assert!(s.abs() < 0.3, "{s}");
    }

    #[test]
    fn the_map_moves_the_profile() {
        // The whole face 5 px lower in the current picture, the map says so: no chin motion.
        let (a, b) = (chin(110.0), chin(115.0));
        let forward = Affine2::from_translation(Vec2::new(0.0, 5.0));
        let (s, _) =
            contour_shift(&a, &b, Vec2::new(100.0, 100.0), Vec2::Y, 80.0, forward, &ContourOptions::CHIN).unwrap();
        assert!(s.abs() < 0.3, "{s}");
    }

    #[test]
    fn no_contour_no_measurement() {
        let flat = Grey::from_rgb(&image::RgbImage::from_pixel(200, 200, image::Rgb([150, 150, 150])));
        let r = contour_shift(
            &flat,
            &flat,
            Vec2::new(100.0, 100.0),
            Vec2::Y,
            80.0,
            Affine2::IDENTITY,
            &ContourOptions::CHIN,
        );
        assert_eq!(r, None);
    }

    #[test]
    fn a_match_at_the_end_of_the_range_is_no_peak() {
        // CHIN lets the contour move 0.3 x 80 = 24 px down: at 20 px it is measured, at 25 px
        // the best match is the range's last shift (1 px short), which is refused.
        let a = chin(110.0);
        let at = |edge: f32| {
            contour_shift(
                &a,
                &chin(edge),
                Vec2::new(100.0, 100.0),
                Vec2::Y,
                80.0,
                Affine2::IDENTITY,
                &ContourOptions::CHIN,
            )
        };
        let (s, _) = at(130.0).unwrap();
        assert!((s - 20.0).abs() < 0.6, "{s}");
        assert_eq!(at(135.0), None);
    }

    #[test]
    fn a_rise_is_followed_when_asked() {
        // Darker above, bright below (a lower lid's skin under the eye), the edge 4 px higher.
        let lid = |edge: f32| {
            let g = chin(edge);
            let img = image::RgbImage::from_fn(200, 200, |x, y| {
                let v = 255.0 - g.sample(Vec2::new(x as f32, y as f32)).unwrap_or(0.0);
                image::Rgb([v as u8; 3])
            });
            Grey::from_rgb(&img)
        };
        let rise = ContourOptions { rise: true, ..ContourOptions::CHIN };
        let (s, c) =
            contour_shift(&lid(110.0), &lid(106.0), Vec2::new(100.0, 105.0), Vec2::Y, 80.0, Affine2::IDENTITY, &rise)
                .unwrap();
        assert!((s + 4.0).abs() < 0.6 && c > 0.95, "{s} {c}");
        // Looked for as a fall, the same edge is not there (the ramps fall by 0.3 a pixel).
        let fall = ContourOptions { rise: false, ..rise };
        let r =
            contour_shift(&lid(110.0), &lid(106.0), Vec2::new(100.0, 105.0), Vec2::Y, 80.0, Affine2::IDENTITY, &fall);
        assert_eq!(r, None);
    }
}
