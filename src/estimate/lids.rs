//! The lids' motion measured in the picture: where each lid's edge lies along the face's
//! vertical at the eye's middle (3.1-3.4), in the neutral picture and in the current one
//! ([`super::contour`]).
//!
//! The lids come from the iris model's eye contour (`super::pipeline`), which follows a
//! blink only part of the way (on `samples/human.wrl` at 480 px, close_b 300 read 0.32 and
//! 0.12; on `samples/avatar.wrl` close_t 700 read 0.64 on one eye) and moves by 1-3 px on
//! still eyes when the brows, the mouth or the head move (spurious lid FAPs of 124-274 units;
//! `docs/synthesis-eval.md`). Read through the registration of the located points, a still
//! lid also moves with the landmarks of the eye corners, which follow the brows (the mask's
//! brows_raised case: both lids of one eye 2.4 px down). The skin under the eye is brighter
//! than the iris and the lid line above it (a luma rise), the upper lid's skin or lashes
//! give way to the eye below them (a fall): each edge is followed like the chin's lower
//! contour, through the map fitted to the patch-tracked rigid points.
//!
//! An edge is matched first over a window either side of it (the eye's content must then be
//! unchanged: a still lid, which reads no motion); for the lower lid, when that fails (a
//! blink covers the iris above it), over a window that reaches mostly into the skin under
//! the eye, which moves with the lid, and only a pixel or two into the eye. A lid whose edge
//! is not matched keeps the located point.

use super::contour::{ContourOptions, EdgeChoice};

/// One lid's edge: where it is looked for, and the windows matched in turn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LidEdge {
    /// Where the edge is looked for and how far it may move.
    pub contour: ContourOptions,
    /// The window tried first ([`EdgeChoice::steepest`]: either side of the steepest slope).
    pub whole: EdgeChoice,
    /// The window tried when the first does not match (None: none).
    pub skin_side: Option<EdgeChoice>,
}

impl LidEdge {
    /// The windows in the order they are tried.
    pub fn edges(&self) -> Vec<EdgeChoice> {
        std::iter::once(self.whole).chain(self.skin_side).collect()
    }
}

/// Settings of the lids' measurement ([`super::refine::RefineOptions::lids`]).
/// `LidOptions { lower: LidEdge { skin_side: None, ..LidEdge::LOWER }, upper: None }` is the
/// measurement of session 12 (the lower lids over the whole window only).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LidOptions {
    /// The lower lid's edge around 3.3 and 3.4.
    pub lower: LidEdge,
    /// The upper lid's edge around 3.1 and 3.2 (None: the located upper lids).
    pub upper: Option<LidEdge>,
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

    /// The upper lid's edge: a fall (the lid's skin or lashes above the darker eye) from 0.12
    /// of the mouth width above to 0.05 below the lid point (the iris model puts the human's
    /// 5-6 px below its lash line), moving up to 0.06 up (wide eyes: 250 units is 2.7-3.5 px
    /// at 480 px) and 0.15 down (a blink: 700 units is 7.5-9.8 px).
    pub const UPPER_LID: ContourOptions = ContourOptions {
        above: 0.12,
        below: 0.05,
        half_band: 0.05,
        half_window: 0.06,
        up: 0.06,
        down: 0.15,
        min_correlation: 0.9,
        min_fall: 2.0,
        rise: false,
    };
}

impl LidEdge {
    /// The lower lid: the whole window, then 0.02 of the mouth width above the edge (into the
    /// eye) and 0.06 below (the skin). On the mask's blink the whole window correlates 0.86-0.87
    /// (the iris above the edge is covered by the closed lids), the skin side matches.
    pub const LOWER: LidEdge = LidEdge {
        contour: ContourOptions::LOWER_LID,
        whole: EdgeChoice { first_of: 1.0, before: 0.06, after: 0.06 },
        skin_side: Some(EdgeChoice { first_of: 1.0, before: 0.02, after: 0.06 }),
    };

    /// The upper lid: the whole window only. A still lid then reads no motion whatever the
    /// brows or the registration do (on the mask the iris model's upper lids moved 1.3 px
    /// either way when the brows rose, and the located eye corners took both lids of one eye
    /// 2.4 px down); a lid that moved over the eye is not matched and keeps the located
    /// point. The skin side (0.04 above, 0.02 below, the first fall from above that reaches
    /// half the steepest) followed the mask's blink and wide eyes on one eye and the human's
    /// half blink, but matched other edges on turned heads and small faces (mask held-out:
    /// 9 -> 13 spurious FAPs), so it is not tried (`docs/synthesis-eval.md`).
    pub const UPPER: LidEdge = LidEdge {
        contour: ContourOptions::UPPER_LID,
        whole: EdgeChoice { first_of: 1.0, before: 0.06, after: 0.06 },
        skin_side: None,
    };
}

impl Default for LidOptions {
    fn default() -> Self {
        LidOptions { lower: LidEdge::LOWER, upper: Some(LidEdge::UPPER) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimate::contour::contour_shift_with;
    use crate::estimate::refine::Grey;
    use glam::{Affine2, Vec2};

    /// An eye's middle down the face: lid skin (about 180) down to the upper lid's edge at
    /// `upper`, then the eye (an iris of 120, with a pupil of 20 at 102-106 whose edges are
    /// steeper than the lid's) down to the lower lid's edge at `lower`, then the skin under the
    /// eye (200, darkening away from it). Lids closer than 3.5 px leave a dark line (60).
    fn eye(upper: f32, lower: f32, pupil: bool) -> Grey {
        let img = image::RgbImage::from_fn(200, 200, |_, y| {
            let y = y as f32;
            let v = if y < upper {
                180.0 - 0.3 * (upper - y).min(20.0)
            } else if lower - upper < 3.5 && y < lower {
                60.0
            } else if y < lower {
                if pupil && (102.0..106.0).contains(&y) {
                    20.0
                } else {
                    120.0
                }
            } else {
                200.0 - 0.5 * (y - lower).min(20.0)
            };
            image::Rgb([v as u8; 3])
        });
        Grey::from_rgb(&img)
    }

    /// The shift of `lid`'s edge from `a` to `b` at the eye's middle, the lid point at `anchor`
    /// (mouth width 80 px: the upper lid is looked for 10 px above to 4 px below it).
    fn shift(lid: &LidEdge, a: &Grey, b: &Grey, anchor: f32) -> Option<f32> {
        let p = Vec2::new(100.0, anchor);
        lid.edges()
            .iter()
            .find_map(|e| contour_shift_with(a, b, p, Vec2::Y, 80.0, Affine2::IDENTITY, &lid.contour, e))
            .map(|(s, _)| s)
    }

    #[test]
    fn still_lids_read_no_motion() {
        let n = eye(96.0, 114.0, true);
        let up = shift(&LidEdge::UPPER, &n, &n, 98.0).unwrap();
        let low = shift(&LidEdge::LOWER, &n, &n, 113.0).unwrap();
        assert!(up.abs() < 0.3 && low.abs() < 0.3, "{up} {low}");
    }

    #[test]
    fn a_blink_moves_the_lower_lid_on_the_skin_side() {
        // The upper lid comes down 8 px, the lower up 7 px: they meet, the iris is gone.
        let (n, c) = (eye(96.0, 114.0, true), eye(104.0, 107.0, true));
        let low = shift(&LidEdge::LOWER, &n, &c, 113.0).unwrap();
        assert!((low + 7.0).abs() < 0.7, "{low}");
        // Over the whole window only (session 12), the closed eye is not matched...
        let whole = LidEdge { skin_side: None, ..LidEdge::LOWER };
        assert_eq!(shift(&whole, &n, &c, 113.0), None);
        // ... nor is the upper lid, which keeps the located point.
        assert_eq!(shift(&LidEdge::UPPER, &n, &c, 98.0), None);
    }

    #[test]
    fn wide_eyes_raise_the_upper_lid() {
        // Without a pupil the lid's fall is the steepest: the whole window follows it.
        let (n, c) = (eye(96.0, 114.0, false), eye(93.0, 114.0, false));
        let up = shift(&LidEdge::UPPER, &n, &c, 98.0).unwrap();
        assert!((up + 3.0).abs() < 0.7, "{up}");
    }

    #[test]
    fn the_first_fall_from_above_is_the_lid_not_the_pupil() {
        // With a pupil, its edge is the steepest fall: the skin side with `first_of` 0.5
        // follows the lid (3 px up), the steepest fall the pupil (still).
        let (n, c) = (eye(96.0, 114.0, true), eye(93.0, 114.0, true));
        let skin = |first_of| LidEdge {
            whole: EdgeChoice { first_of, before: 0.04, after: 0.02 },
            skin_side: None,
            ..LidEdge::UPPER
        };
        let lid = shift(&skin(0.5), &n, &c, 98.0).unwrap();
        assert!((lid + 3.0).abs() < 0.7, "{lid}");
        let pupil = shift(&skin(1.0), &n, &c, 98.0).unwrap();
        assert!(pupil.abs() < 0.3, "{pupil}");
    }
}
