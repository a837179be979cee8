//! Geometric registration of a frame's feature points onto the neutral frame (seed §3.D).
//!
//! [`Registration::Seed`] is eq. 1-3: the translation is the mean displacement of two
//! reference points (eq. 1, 2) and the rotation angle comes from the nostrils (eq. 3).
//! The paper does not name its two reference points; we use the inner eye corners 3.11 and
//! 3.12, which no FAP moves ([`SEED_REFERENCE_POINTS`]). Eq. 3 is printed as
//! `θ(n) = arccos[(y_r(n) - y_l(n)) / (y_r(0) - y_l(0))]`; with `y` it is 0/0 for a level
//! face and is not 0 at n = 0 unless the nostrils are tilted, so it cannot be meant
//! literally. We read it as the angle between the nostril line of frame n and that of the
//! neutral frame, `arccos[(d(n) · d(0)) / (|d(n)| |d(0)|)]` with `d = P_r - P_l`, which is 0
//! at n = 0, and is the paper's ratio of horizontal separations when the neutral nostrils are
//! level and the head keeps its distance. It is computed as `atan2(d(0) × d(n), d(0) · d(n))`,
//! which has the sign that arccos cannot give and keeps its precision for small angles (an
//! arccos of a ratio near 1 loses it: 0.2 px of landmark noise on 25 px nostrils moves the
//! arccos of the horizontal ratio by up to 0.07 rad at θ = 0.08, and a neutral head roll α
//! turns it into `arccos[cos(α + θ) / cos α]`, e.g. 0.15 rad for θ = 0.08, α = 0.1). The
//! frame is rotated by -θ about its reference midpoint, then translated.
//!
//! [`Registration::Similarity`] and [`Registration::Affine`] fit the rigid points (eye
//! corners, nose base) by least squares and also remove scale (the head moving toward the
//! camera), which eq. 1-3 cannot.

use glam::{Affine2, Mat2, Vec2};

use super::canonical::RIGID_POINTS;
use super::geometry::{fit_affine, fit_similarity};
use super::points::FeaturePoints;
use super::EstimateError;
use crate::fap::tables::{fp, FeaturePointId};

/// The two reference points of eq. 1-2.
pub const SEED_REFERENCE_POINTS: [FeaturePointId; 2] = [fp(3, 11), fp(3, 12)];
/// The nostrils of eq. 3 (left 9.1, right 9.2).
pub const SEED_NOSTRILS: [FeaturePointId; 2] = [fp(9, 1), fp(9, 2)];

/// How a frame is registered onto the neutral frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Registration {
    /// No registration.
    None,
    /// The seed's eq. 1-3 (translation + rotation).
    Seed,
    /// Least-squares similarity on the rigid points.
    Similarity,
    /// Least-squares affine map on the rigid points.
    Affine,
}

impl std::str::FromStr for Registration {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "none" => Ok(Registration::None),
            "seed" => Ok(Registration::Seed),
            "similarity" => Ok(Registration::Similarity),
            "affine" => Ok(Registration::Affine),
            _ => Err(format!("unknown registration '{s}' (none, seed, similarity, affine)")),
        }
    }
}

fn need(p: &FeaturePoints, id: FeaturePointId, why: &'static str) -> Result<Vec2, EstimateError> {
    p.get(id).ok_or(EstimateError::MissingPoint { point: id, needed_for: why })
}

/// The seed's Δx, Δy (eq. 1, 2) and θ (eq. 3, read as documented above), in pixels and
/// radians (image frame: positive θ turns +x toward +y).
pub fn seed_parameters(neutral: &FeaturePoints, frame: &FeaturePoints) -> Result<(Vec2, f32), EstimateError> {
    const WHY: &str = "registration eq. 1-3";
    let mut delta = Vec2::ZERO;
    for id in SEED_REFERENCE_POINTS {
        delta += need(neutral, id, WHY)? - need(frame, id, WHY)?;
    }
    delta /= 2.0;
    let (l0, r0) = (need(neutral, SEED_NOSTRILS[0], WHY)?, need(neutral, SEED_NOSTRILS[1], WHY)?);
    let (ln, rn) = (need(frame, SEED_NOSTRILS[0], WHY)?, need(frame, SEED_NOSTRILS[1], WHY)?);
    let (d0, dn) = (r0 - l0, rn - ln);
    if d0.length() < 1e-3 || dn.length() < 1e-3 {
        return Err(EstimateError::Degenerate("eq. 3: the nostrils coincide".into()));
    }
    let theta = d0.perp_dot(dn).atan2(d0.dot(dn));
    Ok((delta, theta))
}

/// The map taking frame pixels to neutral-frame pixels.
pub fn register(neutral: &FeaturePoints, frame: &FeaturePoints, how: Registration) -> Result<Affine2, EstimateError> {
    match how {
        Registration::None => Ok(Affine2::IDENTITY),
        Registration::Seed => {
            let (delta, theta) = seed_parameters(neutral, frame)?;
            let c = (need(frame, SEED_REFERENCE_POINTS[0], "")? + need(frame, SEED_REFERENCE_POINTS[1], "")?) / 2.0;
            // p -> R(-θ)(p - c) + c + Δ
            let r = Mat2::from_angle(-theta);
            Ok(Affine2::from_mat2_translation(r, c + delta - r * c))
        }
        Registration::Similarity | Registration::Affine => {
            let (mut src, mut dst) = (Vec::new(), Vec::new());
            for id in RIGID_POINTS {
                if let (Some(f), Some(n)) = (frame.get(id), neutral.get(id)) {
                    src.push(f);
                    dst.push(n);
                }
            }
            let fit = if how == Registration::Similarity { fit_similarity(&src, &dst) } else { fit_affine(&src, &dst) };
            fit.ok_or_else(|| {
                EstimateError::Degenerate(format!(
                    "registration: {} usable rigid points (3.7, 3.8, 3.11, 3.12, 9.x)",
                    src.len()
                ))
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn face() -> FeaturePoints {
        let mut p = FeaturePoints::default();
        for (id, x, y) in [
            (fp(3, 11), 90.0, 100.0),
            (fp(3, 12), 60.0, 100.0),
            (fp(3, 7), 120.0, 100.0),
            (fp(3, 8), 30.0, 100.0),
            (fp(9, 1), 85.0, 140.0),
            (fp(9, 2), 65.0, 140.0),
            (fp(9, 15), 75.0, 145.0),
            (fp(2, 2), 75.0, 170.0),
        ] {
            p.set(id, Vec2::new(x, y));
        }
        p
    }

    #[test]
    fn every_method_undoes_a_rigid_motion() {
        let n = face();
        let motion = Affine2::from_angle_translation(0.1, Vec2::new(7.0, -4.0));
        let f = n.map(|p| motion.transform_point2(p));
        for how in [Registration::Seed, Registration::Similarity, Registration::Affine] {
            let m = register(&n, &f, how).unwrap();
            for (id, p) in f.iter() {
                let back = m.transform_point2(p);
                assert!((back - n.get(id).unwrap()).length() < 0.05, "{how:?} {id}: {back} vs {:?}", n.get(id));
            }
        }
        let (delta, theta) = seed_parameters(&n, &n).unwrap();
        assert_eq!((delta, theta), (Vec2::ZERO, 0.0));
    }

    #[test]
    fn seed_angle_is_exact_for_a_tilted_neutral_and_small_turns() {
        // A neutral photo with the head rolled by 0.1 rad: the ratio of horizontal nostril
        // separations would read arccos[cos(0.18) / cos(0.1)] = 0.150 rad for a 0.08 turn.
        let tilt = Affine2::from_angle(0.1);
        let n = face().map(|p| tilt.transform_point2(p));
        for turn in [0.08f32, -0.08, 0.005, -0.3] {
            let motion = Affine2::from_angle_translation(turn, Vec2::new(12.0, -7.0));
            let f = n.map(|p| motion.transform_point2(p));
            let (_, theta) = seed_parameters(&n, &f).unwrap();
            assert!((theta - turn).abs() < 1e-5, "turn {turn}: θ = {theta}");
        }
    }

    #[test]
    fn missing_reference_points_are_named() {
        let mut f = face();
        f.0.remove(&fp(9, 2));
        let e = register(&face(), &f, Registration::Seed).unwrap_err();
        assert!(e.to_string().contains("9.2"), "{e}");
    }
}
