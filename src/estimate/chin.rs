//! The chin's motion measured in the picture: where the lower contour of the chin (the lit
//! chin above the shaded neck or the background) lies along the face's vertical, in the
//! neutral picture and in the current one.
//!
//! The landmark model's chin (2.1) sits on smooth skin above the rendered contour (10 px at
//! 480 px on `samples/human.wrl`) and follows an opening jaw part of the way (6.2 of 8.6 px);
//! a patch around it is smooth shading, which matches about as well anywhere
//! (`docs/synthesis-eval.md`). The contour is an edge across the very direction in which
//! the jaw moves it: a luma profile down the chin's middle, averaged over a narrow band, has
//! its steepest fall there. The neutral profile around that fall, found again in the current
//! picture's profile (sampled through the map from the neutral face onto the current one),
//! gives the contour's motion along the face's vertical ([`super::contour`]).

use super::contour::ContourOptions;

/// Settings of the chin's measurement ([`super::refine::RefineOptions::chin`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChinOptions {
    /// The contour's search and match (the jaw opens down, closes a little up).
    pub contour: ContourOptions,
    /// Largest nod (the tracked nose points against the tracked eye corners, along the face's
    /// vertical, after the fitted map; fraction of the neutral inner-eye-corner distance) at
    /// which the contour is used: a head that pitches moves the chin against the face
    /// (`super::refine`).
    pub max_nod: f32,
}

impl ContourOptions {
    /// The chin's lower contour: looked for from 0.05 above to 0.35 below the landmark chin
    /// (which sits on smooth skin above it), moving 0.08 up to 0.3 down.
    pub const CHIN: ContourOptions = ContourOptions {
        above: 0.05,
        below: 0.35,
        half_band: 0.05,
        half_window: 0.1,
        up: 0.08,
        down: 0.3,
        min_correlation: 0.9,
        min_fall: 2.0,
        rise: false,
    };
}

impl Default for ChinOptions {
    fn default() -> Self {
        ChinOptions { contour: ContourOptions::CHIN, max_nod: 0.018 }
    }
}
