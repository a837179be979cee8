//! Gaze confidence: FAPs 23-26 only where two independent readings of the iris agree.
//!
//! The eyeball angles of [`super::faps::eyeball_angles`] take the iris centre against Face
//! Mesh's eye corners. On a 480 px render of the sample avatar that reading swings by up to
//! 20,000 AU for one eye whose gaze did not move (the corners shift by a pixel when the jaw,
//! the lips or the brows move, and the iris crop follows them), while a true 15,000 AU turn
//! reads about 13,000. The iris model also gives its own eye contour; the iris centre against
//! that contour's corners is steady (mostly under 3,500 AU on still eyes) but reads only about
//! half of a real turn, since the network pulls its corners along with the iris. So the
//! corner-based value is sent only when, for an axis, the contour-based reading of every eye
//! has the same sign as the corner-based ones and is beyond [`CONTOUR_FLOOR`]; otherwise the
//! eyes are sent as looking ahead (0). A lid lowered over the iris moves the visible iris's
//! centre down in both readings alike, so pitch is sent as 0 while either eye's lid aperture
//! is below [`MIN_APERTURE`] of its neutral one. Both readings measure the iris against the
//! current eye corners, and the lids and the brows carry the corners up and down (on the human
//! sample the brow squeeze lowers them 0.8-0.9 px, and the squeeze raises them); so pitch also
//! needs a third reading, the registered pupil against the neutral's eye corners
//! ([`fixed_pitch`]), to agree in sign and be beyond the floor for both eyes. Measured before /
//! after on the built-in `fba eval-synthesis` set: `docs/synthesis-eval.md`.

use glam::Vec2;

use super::iris::{Iris, Irises};
use super::points::FeaturePoints;
use crate::fap::tables::fp;

/// Smallest contour-based angle (radians, 2,000 AU) accepted as evidence of a turn.
pub const CONTOUR_FLOOR: f32 = 0.02;

/// Smallest lid aperture (upper to lower lid midpoint, against the neutral's) at which the
/// iris's vertical position is read.
pub const MIN_APERTURE: f32 = 0.7;

/// Lid aperture of eye `eye` (0 = subject's left) against the neutral's.
pub fn aperture_ratio(neutral: &FeaturePoints, current: &FeaturePoints, eye: usize) -> Option<f32> {
    let (u, l) = if eye == 0 { (fp(3, 1), fp(3, 3)) } else { (fp(3, 2), fp(3, 4)) };
    let n = neutral.get(u)?.distance(neutral.get(l)?);
    let c = current.get(u)?.distance(current.get(l)?);
    (n > 0.0).then(|| c / n)
}

/// Whether both eyes are open enough for their iris's vertical position to be read.
pub fn pitch_visible(neutral: &FeaturePoints, current: &FeaturePoints) -> bool {
    [0, 1].iter().all(|&e| aperture_ratio(neutral, current, e).is_none_or(|r| r >= MIN_APERTURE))
}

/// Offset of an iris centre from the midpoint of the corners of its own eye contour.
pub fn contour_offset(iris: &Iris) -> Option<Vec2> {
    let e = iris.eye?;
    Some(Vec2::from(iris.center) - (Vec2::from(e.outer) + Vec2::from(e.inner)) / 2.0)
}

/// Yaw and pitch (radians, FAP directions as in `eyeball_angles`) of eye `eye` from the iris
/// centre against its own contour's corners, current against neutral.
pub fn contour_angles(neutral: Option<&Irises>, current: Option<&Irises>, eye: usize) -> Option<[f32; 2]> {
    let cur = current?.get(eye).copied().flatten()?;
    let neu = neutral?.get(eye).copied().flatten()?;
    let r = cur.radius * super::faps::EYEBALL_OVER_IRIS_RADIUS;
    if r.is_nan() || r <= 0.0 {
        return None;
    }
    let (c, n) = (contour_offset(&cur)?, contour_offset(&neu)?);
    let angle = |v: f32| (v / r).clamp(-1.0, 1.0).asin();
    Some([angle(c.x) - angle(n.x), angle(c.y) - angle(n.y)])
}

/// Pitch (radians, down positive) of eye `eye` from its registered pupil (3.5 / 3.6, the iris
/// centre) against the neutral's eye corners, current against neutral: unlike
/// [`super::faps::eyeball_angles`] and [`contour_angles`] it does not move with the current
/// eye corners, which the lids carry up and down. `None` without a measured iris.
pub fn fixed_pitch(
    neutral: &FeaturePoints,
    current: &FeaturePoints,
    irises: Option<&Irises>,
    eye: usize,
) -> Option<f32> {
    let iris = irises?.get(eye).copied().flatten()?;
    let r = iris.radius * super::faps::EYEBALL_OVER_IRIS_RADIUS;
    if r.is_nan() || r <= 0.0 {
        return None;
    }
    let (outer, inner, pupil) =
        if eye == 0 { (fp(3, 7), fp(3, 11), fp(3, 5)) } else { (fp(3, 8), fp(3, 12), fp(3, 6)) };
    let mid = (neutral.get(outer)? + neutral.get(inner)?) / 2.0;
    let (c, n) = (current.get(pupil)? - mid, neutral.get(pupil)? - mid);
    let angle = |v: f32| (v / r).clamp(-1.0, 1.0).asin();
    Some(angle(c.y) - angle(n.y))
}

fn supports(p: f32, c: f32) -> bool {
    c.abs() >= CONTOUR_FLOOR && p.signum() == c.signum()
}

/// The angles to send per eye from the corner-based readings `points` and the contour-based
/// `contour`; pitch is also checked against the `fixed` readings ([`fixed_pitch`]) where both
/// eyes have one. Without contour readings (irises from a points file), `points` as they are
/// (their mean for both eyes under `conjugate`).
pub fn gate(
    points: [Option<[f32; 2]>; 2],
    contour: [Option<[f32; 2]>; 2],
    fixed: [Option<f32>; 2],
    conjugate: bool,
) -> [Option<[f32; 2]>; 2] {
    let fixed_ok = |k: usize, a: f32, b: f32| match fixed {
        [Some(f0), Some(f1)] if k == 1 => supports(a, f0) && supports(b, f1),
        _ => true,
    };
    match (points, contour) {
        ([Some(p0), Some(p1)], [Some(c0), Some(c1)]) if conjugate => {
            let axis = |k: usize| -> f32 {
                let (a, b, c, d) = (p0.get(k), p1.get(k), c0.get(k), c1.get(k));
                match (a, b, c, d) {
                    (Some(&a), Some(&b), Some(&c), Some(&d))
                        if supports(a, c) && supports(b, d) && supports(a, b) && fixed_ok(k, a, b) =>
                    {
                        (a + b) / 2.0
                    }
                    _ => 0.0,
                }
            };
            let m = [axis(0), axis(1)];
            [Some(m), Some(m)]
        }
        ([Some(l), Some(r)], [None, None]) if conjugate => {
            let m = [(l[0] + r[0]) / 2.0, (l[1] + r[1]) / 2.0];
            [Some(m), Some(m)]
        }
        _ => {
            let one = |p: Option<[f32; 2]>, c: Option<[f32; 2]>, f: Option<f32>| -> Option<[f32; 2]> {
                let p = p?;
                match c {
                    Some(c) => Some([0, 1].map(|k| match (p.get(k), c.get(k)) {
                        (Some(&a), Some(&b)) if supports(a, b) && (k == 0 || f.is_none_or(|f| supports(a, f))) => a,
                        _ => 0.0,
                    })),
                    None => Some(p),
                }
            };
            let [p0, p1] = points;
            let [c0, c1] = contour;
            let [f0, f1] = fixed;
            [one(p0, c0, f0), one(p1, c1, f1)]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_turn_needs_both_readings_of_both_eyes() {
        let turn = [Some([0.13, -0.06]), Some([0.12, 0.07])];
        let contour = [Some([0.07, -0.02]), Some([0.073, 0.014])];
        // Yaw: all four agree and the contour is beyond the floor; pitch: the eyes disagree.
        let g = gate(turn, contour, [None, None], true);
        assert!((g[0].unwrap()[0] - 0.125).abs() < 1e-6 && g[0].unwrap()[1] == 0.0, "{g:?}");
        assert_eq!(g[0], g[1]);
        // A contour reading below the floor, or of the other sign, does not support a turn.
        let weak = [Some([0.01, 0.0]), Some([0.073, 0.0])];
        assert_eq!(gate(turn, weak, [None, None], true)[0].unwrap()[0], 0.0);
        let against = [Some([-0.05, 0.0]), Some([0.073, 0.0])];
        assert_eq!(gate(turn, against, [None, None], true)[0].unwrap()[0], 0.0);
        // One eye at a time.
        let g = gate(turn, against, [None, None], false);
        assert_eq!(g[0].unwrap()[0], 0.0);
        assert!((g[1].unwrap()[0] - 0.12).abs() < 1e-6);
        // Without contours: the old conjugate mean.
        let g = gate(turn, [None, None], [None, None], true);
        assert!((g[0].unwrap()[0] - 0.125).abs() < 1e-6 && (g[0].unwrap()[1] - 0.005).abs() < 1e-6);
    }

    #[test]
    fn pitch_also_needs_the_pupil_against_the_neutral_corners() {
        // Both eyes read 0.04 rad down against their current corners and contours.
        let down = [Some([0.0, 0.04]), Some([0.0, 0.05])];
        let contour = [Some([0.0, 0.03]), Some([0.0, 0.03])];
        let g = gate(down, contour, [Some(0.03), Some(0.06)], true);
        assert!((g[0].unwrap()[1] - 0.045).abs() < 1e-6, "{g:?}");
        // The corners moved, not the pupils: against the neutral's corners one eye stays put.
        assert_eq!(gate(down, contour, [Some(0.03), Some(0.005)], true)[0].unwrap()[1], 0.0);
        assert_eq!(gate(down, contour, [Some(-0.03), Some(0.06)], true)[1].unwrap()[1], 0.0);
        // Without both fixed readings the two others decide, as before.
        assert!(gate(down, contour, [Some(0.005), None], true)[0].unwrap()[1] > 0.0);
        // One eye at a time: each eye's own fixed reading.
        let g = gate(down, contour, [Some(0.03), Some(0.005)], false);
        assert_eq!((g[0].unwrap()[1], g[1].unwrap()[1]), (0.04, 0.0));
        // Yaw is not checked against it.
        let aside = [Some([0.1, 0.0]), Some([0.12, 0.0])];
        let c = [Some([0.05, 0.0]), Some([0.06, 0.0])];
        assert!((gate(aside, c, [Some(0.0), Some(0.0)], true)[0].unwrap()[0] - 0.11).abs() < 1e-6);
    }

    #[test]
    fn fixed_pitch_ignores_the_current_corners() {
        let mut n = FeaturePoints::default();
        for (id, x, y) in [(fp(3, 7), 20.0, 10.0), (fp(3, 11), 0.0, 10.0), (fp(3, 5), 10.0, 11.0)] {
            n.set(id, Vec2::new(x, y));
        }
        let iris = Iris { center: [10.0, 12.0], radius: 5.0, eye: None };
        let irises = [Some(iris), None];
        let mut c = n.clone();
        c.set(fp(3, 5), Vec2::new(10.0, 12.0));
        // The current corners drop with the pupil: the corner reading sees nothing, this one
        // sees the pupil's 1 px down on an eyeball of radius 10 px.
        c.set(fp(3, 7), Vec2::new(20.0, 11.0));
        c.set(fp(3, 11), Vec2::new(0.0, 11.0));
        let f = fixed_pitch(&n, &c, Some(&irises), 0).unwrap();
        assert!((f - ((0.2f32).asin() - (0.1f32).asin())).abs() < 1e-6, "{f}");
        assert_eq!(fixed_pitch(&n, &c, Some(&irises), 1), None);
        assert_eq!(fixed_pitch(&n, &c, None, 0), None);
    }

    #[test]
    fn pitch_is_hidden_by_lowered_lids() {
        let mut n = FeaturePoints::default();
        for (id, y) in [(fp(3, 1), 10.0), (fp(3, 3), 20.0), (fp(3, 2), 10.0), (fp(3, 4), 20.0)] {
            n.set(id, Vec2::new(0.0, y));
        }
        assert!(pitch_visible(&n, &n));
        let mut c = n.clone();
        c.set(fp(3, 2), Vec2::new(0.0, 14.0));
        assert!((aperture_ratio(&n, &c, 1).unwrap() - 0.6).abs() < 1e-6);
        assert!(!pitch_visible(&n, &c));
        c.0.remove(&fp(3, 2));
        assert!(pitch_visible(&n, &c), "no lid points: nothing says the iris is hidden");
    }

    #[test]
    fn contour_offsets_use_the_contour_corners() {
        use crate::estimate::iris::EyeContour;
        let eye = EyeContour { upper: [10.0, 5.0], lower: [10.0, 15.0], outer: [0.0, 10.0], inner: [20.0, 10.0] };
        let iris = Iris { center: [12.0, 9.0], radius: 5.0, eye: Some(eye) };
        assert_eq!(contour_offset(&iris), Some(Vec2::new(2.0, -1.0)));
        assert_eq!(contour_offset(&Iris { eye: None, ..iris }), None);
        let neutral = [Some(Iris { center: [10.0, 10.0], ..iris }), None];
        let cur = [Some(iris), None];
        let a = contour_angles(Some(&neutral), Some(&cur), 0).unwrap();
        assert!((a[0] - (0.2f32).asin()).abs() < 1e-6 && (a[1] - (-0.1f32).asin()).abs() < 1e-6);
        assert_eq!(contour_angles(Some(&neutral), Some(&cur), 1), None);
    }
}
