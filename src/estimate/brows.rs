//! The brows' motion measured in the picture where patch tracking cannot follow them: the
//! shading of the brow ridge along the face's vertical through each brow point (4.1-4.6), in
//! the neutral picture and in the current one ([`super::contour`]).
//!
//! A face without a drawn brow (`samples/avatar.wrl`, the mask) shows a raised brow only as
//! shading: down the face through an inner brow at 480 px, the lit ridge falls from 219 to 100
//! into the eye socket over about 30 px; raise_l_i_eyebrow 200 moves the top of that fall
//! about 15 px up while its foot (the socket above the lid) stays. Face Mesh's brow landmarks
//! move a quarter of that, and a patch around them is smooth shading, which matches about as
//! well anywhere (`super::refine` keeps the landmark: no evidence of motion). Over a window
//! long enough to hold both the ridge's top and the socket (0.3 of the mouth width either side
//! of the fall), the neutral profile's best match in the current one follows the ridge.
//!
//! Used for the brows that patch tracking left at their landmarks, and to carry a tracked brow
//! further the way its patch moved it (`super::refine`): on a face with drawn brows
//! (`samples/human.wrl`) tracking sees the brow itself but stops short (raised brows read 0.55-0.88
//! with tracking alone), and on the human's outer brows the ridge reads nothing while the
//! patch follows the brow; on the mask's shading a patch that is accepted stops short too.

use super::contour::ContourOptions;
use crate::fap::tables::{fp, FeaturePointId};

/// Settings of the brows' measurement ([`super::refine::RefineOptions::brows`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrowOptions {
    /// The brow ridge's shading around each of 4.1-4.6.
    pub ridge: ContourOptions,
    /// Largest nod at which the shading is used (as [`super::chin::ChinOptions::max_nod`]):
    /// the brow ridge stands out of the face, so a pitching head moves its shading.
    pub max_nod: f32,
}

/// The brow points: inner (4.1, 4.2), middle (4.3, 4.4) and outer (4.5, 4.6).
pub const BROW_POINTS: [FeaturePointId; 6] = [fp(4, 1), fp(4, 2), fp(4, 3), fp(4, 4), fp(4, 5), fp(4, 6)];

impl ContourOptions {
    /// The brow ridge's shading: the steepest fall within 0.3 of the mouth width above and
    /// below the brow point, matched over 0.3 either side of it (a shorter window holds only
    /// the fall, a ramp that correlates 0.95 or more at every shift), moving up to 0.3 up
    /// (a brow raise of 250 units moved the mask's inner brows 19-20 px, 0.24 of its mouth
    /// width) and 0.15 down. The outer brows' ridge falls by about 1 per pixel, hence the low
    /// `min_fall`.
    pub const BROW_RIDGE: ContourOptions = ContourOptions {
        above: 0.3,
        below: 0.3,
        half_band: 0.05,
        half_window: 0.3,
        up: 0.3,
        down: 0.15,
        min_correlation: 0.85,
        min_fall: 0.5,
        rise: false,
    };
}

impl Default for BrowOptions {
    fn default() -> Self {
        BrowOptions { ridge: ContourOptions::BROW_RIDGE, max_nod: 0.018 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimate::contour::contour_shift;
    use crate::estimate::refine::Grey;
    use glam::{Affine2, Vec2};

    /// A lit ridge (220) falling linearly from `top` to the socket (100) at y = 130, which
    /// rises again to the lid (160) from y = 145: the mask's brow, raised by lowering `top`.
    fn ridge(top: f32) -> Grey {
        let img = image::RgbImage::from_fn(200, 260, |_, y| {
            let y = y as f32;
            let v = if y < top {
                220.0
            } else if y < 130.0 {
                220.0 - 120.0 * (y - top) / (130.0 - top)
            } else if y < 145.0 {
                100.0
            } else {
                (100.0 + 4.0 * (y - 145.0)).min(160.0)
            };
            image::Rgb([v as u8; 3])
        });
        Grey::from_rgb(&img)
    }

    #[test]
    fn a_raised_ridge_is_followed() {
        // The ridge's top 15 px higher, its foot where it was; the brow point sits mid-fall.
        let (a, b) = (ridge(100.0), ridge(85.0));
        let o = ContourOptions::BROW_RIDGE;
        let anchor = Vec2::new(100.0, 115.0);
        let (s, c) = contour_shift(&a, &b, anchor, Vec2::Y, 80.0, Affine2::IDENTITY, &o).unwrap();
        assert!((-16.5..=-13.5).contains(&s) && c >= o.min_correlation, "{s} {c}");
        // The same picture: no motion.
        let (s, _) = contour_shift(&a, &a, anchor, Vec2::Y, 80.0, Affine2::IDENTITY, &o).unwrap();
        assert!(s.abs() < 0.3, "{s}");
    }
}
