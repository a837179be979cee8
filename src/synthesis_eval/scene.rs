//! Pictures of a case: the avatar posed with the case's FAPs, rendered at the case's scale
//! and placed at its shift on a picture of the background colour.

use image::RgbImage;

use crate::face::Avatar;
use crate::fap::FapFrame;
use crate::render::play::{render_frame, PlayOptions};

use super::set::Case;
use super::SynthesisError;

/// The FAP frame a case sends.
pub fn case_frame(case: &Case) -> FapFrame {
    let mut f = FapFrame::new(0);
    for &(n, v) in &case.faps {
        f.set(n, v);
    }
    f
}

/// Where a case's face goes in the `side` x `side` picture: the side of the square it is
/// rendered into, and that square's top-left corner.
pub fn placement(case: &Case, side: u32) -> (u32, i64, i64) {
    let inner = ((side as f32 * case.scale).round() as u32).clamp(1, side);
    let free = f64::from(side - inner);
    let x = (free / 2.0 + f64::from(case.shift[0]) * f64::from(side)).round().clamp(0.0, free) as i64;
    let y = (free / 2.0 + f64::from(case.shift[1]) * f64::from(side)).round().clamp(0.0, free) as i64;
    (inner, x, y)
}

/// The render options of a case's inner square (its size set).
pub fn case_options(opts: &PlayOptions, inner: u32) -> PlayOptions {
    let mut o = opts.clone();
    o.render.width = inner;
    o.render.height = inner;
    o
}

/// Render `case` on `avatar` into a `side` x `side` picture.
pub fn render_case(avatar: &Avatar, case: &Case, side: u32, opts: &PlayOptions) -> Result<RgbImage, SynthesisError> {
    let (inner, x, y) = placement(case, side);
    let o = case_options(opts, inner);
    let face = render_frame(avatar, &case_frame(case), &o)?;
    if inner == side {
        return Ok(face);
    }
    // The renderer fills uncovered pixels with its background: the corner is one of them.
    let bg = face.get_pixel_checked(0, 0).copied().unwrap_or(image::Rgb([0, 0, 0]));
    let mut out = RgbImage::from_pixel(side, side, bg);
    image::imageops::replace(&mut out, &face, x, y);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::synthetic;

    #[test]
    fn a_scaled_case_is_placed_on_the_background() {
        let avatar = synthetic::avatar(&synthetic::Options::default());
        let opts = PlayOptions::default();
        let case = Case { name: "s".into(), faps: vec![(3, 300)], scale: 0.5, shift: [0.25, 0.0] };
        let img = render_case(&avatar, &case, 64, &opts).unwrap();
        assert_eq!(img.dimensions(), (64, 64));
        let bg = *img.get_pixel(0, 0);
        // The face sits in the right half: the left half is background only.
        assert!((0..32).all(|x| (0..64).all(|y| *img.get_pixel(x, y) == bg)));
        assert!((32..64).any(|x| (0..64).any(|y| *img.get_pixel(x, y) != bg)));
        assert_eq!(case_frame(&case).get(3), Some(300));
    }
}
