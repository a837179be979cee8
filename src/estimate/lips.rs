//! The mid lips' motion measured in the picture: where the outer contours of the upper and
//! the lower lip (8.1, 8.2) lie along the face's vertical at the mouth's middle, in the
//! neutral picture and in the current one ([`super::contour`]).
//!
//! The landmark model's mid-lip points hardly move when only a mid lip does: on
//! `samples/human.wrl` at 480 px, lower_t_midlip_o 150 (the upper lip's contour 4 px down)
//! read -1 and raise_b_midlip_o -150 (the lower lip's 4 px down) read -42
//! (`docs/synthesis-eval.md`). Down the mouth's middle the skin above the upper lip falls to
//! the darker lip, and the lower lip falls to its shaded lower edge: each is a luma fall a
//! few pixels from its landmark, followed like the chin's lower contour.

use super::contour::ContourOptions;

/// Settings of the mid-lip measurement ([`super::refine::RefineOptions::lips`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LipOptions {
    /// The upper lip's contour around 8.1 (top mid lip, outer).
    pub upper: ContourOptions,
    /// The lower lip's contour around 8.2 (bottom mid lip, outer); it opens with the jaw.
    pub lower: ContourOptions,
    /// Largest nod at which the contours are used (as [`super::chin::ChinOptions::max_nod`]).
    pub max_nod: f32,
}

impl ContourOptions {
    /// The upper lip's outer contour: looked for within 0.1 of the mouth width above and below
    /// 8.1 (beyond that below lies the mouth line), moving up to 0.1 up or down. Further down
    /// the window reaches the mouth line, which a squeeze's puckered upper lip matches (on
    /// the human, squeeze read lower_t_midlip_o 333 with 0.15).
    pub const UPPER_LIP: ContourOptions = ContourOptions {
        above: 0.1,
        below: 0.1,
        half_band: 0.05,
        half_window: 0.1,
        up: 0.1,
        down: 0.1,
        min_correlation: 0.9,
        min_fall: 2.0,
        rise: false,
    };
    /// The lower lip's outer contour: looked for from 0.05 above to 0.12 below 8.2, moving 0.15
    /// up to 0.35 down (the jaw opens it as far as the chin).
    pub const LOWER_LIP: ContourOptions = ContourOptions {
        above: 0.05,
        below: 0.12,
        half_band: 0.05,
        half_window: 0.1,
        up: 0.15,
        down: 0.35,
        min_correlation: 0.9,
        min_fall: 2.0,
        rise: false,
    };
}

impl Default for LipOptions {
    fn default() -> Self {
        LipOptions { upper: ContourOptions::UPPER_LIP, lower: ContourOptions::LOWER_LIP, max_nod: 0.018 }
    }
}
