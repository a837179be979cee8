//! The lower lids' motion measured in the picture: where the lower lid's edge (the skin under
//! the eye against the darker iris and lid line above it) lies along the face's vertical at
//! the eye's middle (3.3, 3.4), in the neutral picture and in the current one
//! ([`super::contour`]).
//!
//! The lower lids come from the iris model's eye contour (`super::pipeline`), which follows a
//! blink's lower lid only part of the way (on `samples/human.wrl` at 480 px, close_b 300 read
//! 0.32 and 0.12) and moves by 2-3 px on still eyes when the brows, the mouth or the head move
//! (spurious close_b FAPs of 124-212 units; `docs/synthesis-eval.md`). The skin under the
//! eye is brighter than the iris and the lid line above it: a luma rise a few pixels from the
//! point, followed like the chin's lower contour.

use super::contour::ContourOptions;

/// Settings of the lower lids' measurement ([`super::refine::RefineOptions::lids`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LidOptions {
    /// The lower lid's edge around 3.3 and 3.4.
    pub lower: ContourOptions,
}

impl ContourOptions {
    /// The lower lid's edge: the steepest rise from 0.05 of the mouth width above to 0.12 below
    /// the lid point (the iris model puts it up to 6 px above the rendered edge), moving up to
    /// 0.1 up (a blink raises the lower lid) and 0.06 down. The matched window is 0.06 either
    /// side of the edge, not the chin's 0.1: a wider one reaches the iris, which gaze moves (on
    /// the mask, whose iris meets the lower lid, look_down then read the lower lids 2 px up).
    pub const LOWER_LID: ContourOptions = ContourOptions {
        above: 0.05,
        below: 0.12,
        half_band: 0.05,
        half_window: 0.06,
        up: 0.1,
        down: 0.06,
        min_correlation: 0.9,
        min_fall: 2.0,
        rise: true,
    };
}

impl Default for LidOptions {
    fn default() -> Self {
        LidOptions { lower: ContourOptions::LOWER_LID }
    }
}
