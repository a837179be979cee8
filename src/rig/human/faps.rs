//! Which face units drive which FAP, as data: one line per FAP.
//!
//! A unit FAP lists the face units (ARKit names, `faceunits/NAME.target`) on its positive and
//! its negative side, each with the zone of the face it acts on and a weight (scale). The sign
//! is the side: a term on the positive side must move the FAP's feature point along the FAP's
//! positive direction, which the builder checks. The nominal value V of a side is where the
//! table reproduces exactly the weighted units:
//! - `Measured`: V = (motion of the feature point along the FAP's direction) / FAPU, so the
//!   point moves V x FAPU at V as the standard asks;
//! - `EyeAngle`: V = the eyeball rotation the unit gives MakeHuman's eye helper / AU (the
//!   eyeballs themselves turn with a FaceDefTransform; the table moves the lids and lashes);
//! - `Fixed(v)`: for units that do not move the point along the FAP's direction.
//!
//! Weights 0.5 on the inner-lip FAPs (4-13) and their outer-lip twins (51-60): an encoder sends
//! both, and together they give the whole unit once.

/// Side of the face (the character's left is +x).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// +x.
    L,
    /// -x.
    R,
}

/// Part of the brow, for the inner / middle / outer partition.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BrowPart {
    /// Inner third (4.1 / 4.2).
    In,
    /// Middle (4.3 / 4.4).
    Mid,
    /// Outer (4.5 / 4.6).
    Out,
}

/// Where on the face a term acts; weights of complementary zones add up to 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Zone {
    /// Everywhere the unit moves.
    All,
    /// One side (midline vertices half each).
    Side(Side),
    /// Lip middle: 1 at x = 0 falling linearly to 0 at the x of 2.6 / 2.7.
    Mid,
    /// One side minus [`Zone::Mid`].
    Beside(Side),
    /// Above the mouth line (the mean height of 2.2 and 2.3).
    UpperLip,
    /// Below the mouth line.
    LowerLip,
    /// One side's brow part: linear partition of |x| at the x of 4.1, 4.3, 4.5.
    Brow(Side, BrowPart),
}

/// How a side's nominal FAP value is found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Nominal {
    /// Feature-point motion along the FAP direction / FAPU.
    Measured,
    /// Eye helper rotation / AU.
    EyeAngle,
    /// Given.
    Fixed(i32),
}

/// One face unit, its zone and weight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Term(pub &'static str, pub Zone, pub f32);

/// A FAP built from face units: (FAP, positive side, negative side, nominal).
pub type UnitFap = (u8, &'static [Term], &'static [Term], Nominal);

use BrowPart::{In, Mid as BMid, Out};
use Nominal::{EyeAngle, Fixed, Measured};
use Side::{L, R};
use Zone::{All, Beside, Brow, LowerLip, Mid, Side as S, UpperLip};

/// The unit FAPs. 23-26 also turn the eyeball Transform (see [`OTHER_FAPS`]).
#[rustfmt::skip]
pub const UNIT_FAPS: &[UnitFap] = &[
    (3,  &[Term("jawOpen", All, 1.0)], &[], Measured),
    (4,  &[Term("mouthRollUpper", Mid, 0.5)], &[Term("mouthShrugUpper", Mid, 0.5)], Measured),
    (5,  &[Term("mouthShrugLower", Mid, 0.5)], &[Term("mouthLowerDownLeft", Mid, 0.5), Term("mouthLowerDownRight", Mid, 0.5)], Measured),
    (6,  &[Term("mouthStretchLeft", All, 0.5)], &[Term("mouthFunnel", S(L), 0.5)], Measured),
    (7,  &[Term("mouthStretchRight", All, 0.5)], &[Term("mouthFunnel", S(R), 0.5)], Measured),
    (8,  &[Term("mouthRollUpper", Beside(L), 0.5)], &[Term("mouthUpperUpLeft", All, 0.5)], Measured),
    (9,  &[Term("mouthRollUpper", Beside(R), 0.5)], &[Term("mouthUpperUpRight", All, 0.5)], Measured),
    (10, &[Term("mouthShrugLower", Beside(L), 0.5)], &[Term("mouthLowerDownLeft", Beside(L), 0.5)], Measured),
    (11, &[Term("mouthShrugLower", Beside(R), 0.5)], &[Term("mouthLowerDownRight", Beside(R), 0.5)], Measured),
    (12, &[Term("mouthSmileLeft", All, 0.5)], &[Term("mouthFrownLeft", All, 0.5)], Measured),
    (13, &[Term("mouthSmileRight", All, 0.5)], &[Term("mouthFrownRight", All, 0.5)], Measured),
    (14, &[Term("jawForward", All, 1.0)], &[], Measured),
    (15, &[Term("jawRight", All, 1.0)], &[Term("jawLeft", All, 1.0)], Measured),
    (16, &[Term("mouthPucker", LowerLip, 1.0)], &[], Measured),
    (17, &[Term("mouthPucker", UpperLip, 1.0)], &[], Measured),
    (18, &[Term("mouthRollLower", All, 1.0)], &[], Measured),
    (19, &[Term("eyeBlinkLeft", All, 1.0)], &[Term("eyeWideLeft", All, 1.0)], Measured),
    (20, &[Term("eyeBlinkRight", All, 1.0)], &[Term("eyeWideRight", All, 1.0)], Measured),
    (21, &[Term("eyeSquintLeft", All, 1.0)], &[], Measured),
    (22, &[Term("eyeSquintRight", All, 1.0)], &[], Measured),
    (23, &[Term("eyeLookOutLeft", All, 1.0)], &[Term("eyeLookInLeft", All, 1.0)], EyeAngle),
    (24, &[Term("eyeLookInRight", All, 1.0)], &[Term("eyeLookOutRight", All, 1.0)], EyeAngle),
    (25, &[Term("eyeLookDownLeft", All, 1.0)], &[Term("eyeLookUpLeft", All, 1.0)], EyeAngle),
    (26, &[Term("eyeLookDownRight", All, 1.0)], &[Term("eyeLookUpRight", All, 1.0)], EyeAngle),
    (31, &[Term("browInnerUp", Brow(L, In), 1.0)], &[Term("browDownLeft", Brow(L, In), 1.0)], Measured),
    (32, &[Term("browInnerUp", Brow(R, In), 1.0)], &[Term("browDownRight", Brow(R, In), 1.0)], Measured),
    (33, &[Term("browInnerUp", Brow(L, BMid), 0.5), Term("browOuterUpLeft", Brow(L, BMid), 0.5)], &[Term("browDownLeft", Brow(L, BMid), 1.0)], Measured),
    (34, &[Term("browInnerUp", Brow(R, BMid), 0.5), Term("browOuterUpRight", Brow(R, BMid), 0.5)], &[Term("browDownRight", Brow(R, BMid), 1.0)], Measured),
    (35, &[Term("browOuterUpLeft", Brow(L, Out), 1.0)], &[Term("browDownLeft", Brow(L, Out), 1.0)], Measured),
    (36, &[Term("browOuterUpRight", Brow(R, Out), 1.0)], &[Term("browDownRight", Brow(R, Out), 1.0)], Measured),
    (37, &[Term("browDownLeft", All, 1.0)], &[], Measured),
    (38, &[Term("browDownRight", All, 1.0)], &[], Measured),
    (39, &[Term("cheekPuff", S(L), 1.0)], &[], Measured),
    (40, &[Term("cheekPuff", S(R), 1.0)], &[], Measured),
    (41, &[Term("cheekSquintLeft", All, 1.0)], &[], Measured),
    (42, &[Term("cheekSquintRight", All, 1.0)], &[], Measured),
    (45, &[Term("tongueOut", All, 1.0)], &[], Measured),
    (51, &[Term("mouthRollUpper", Mid, 0.5)], &[Term("mouthShrugUpper", Mid, 0.5)], Measured),
    (52, &[Term("mouthShrugLower", Mid, 0.5)], &[Term("mouthLowerDownLeft", Mid, 0.5), Term("mouthLowerDownRight", Mid, 0.5)], Measured),
    (53, &[Term("mouthStretchLeft", All, 0.5)], &[Term("mouthFunnel", S(L), 0.5)], Measured),
    (54, &[Term("mouthStretchRight", All, 0.5)], &[Term("mouthFunnel", S(R), 0.5)], Measured),
    (55, &[Term("mouthRollUpper", Beside(L), 0.5)], &[Term("mouthUpperUpLeft", All, 0.5)], Measured),
    (56, &[Term("mouthRollUpper", Beside(R), 0.5)], &[Term("mouthUpperUpRight", All, 0.5)], Measured),
    (57, &[Term("mouthShrugLower", Beside(L), 0.5)], &[Term("mouthLowerDownLeft", Beside(L), 0.5)], Measured),
    (58, &[Term("mouthShrugLower", Beside(R), 0.5)], &[Term("mouthLowerDownRight", Beside(R), 0.5)], Measured),
    (59, &[Term("mouthSmileLeft", All, 0.5)], &[Term("mouthFrownLeft", All, 0.5)], Measured),
    (60, &[Term("mouthSmileRight", All, 0.5)], &[Term("mouthFrownRight", All, 0.5)], Measured),
    (61, &[Term("noseSneerLeft", All, 1.0)], &[], Fixed(400)),
    (62, &[Term("noseSneerRight", All, 1.0)], &[], Fixed(400)),
    (63, &[Term("noseSneerLeft", All, 0.5), Term("noseSneerRight", All, 0.5)], &[], Fixed(400)),
];

/// Meshes a geometric motion acts on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// The skin geometries (skin, lips, eyelids, mouth cavity).
    Skin,
    /// The tongue.
    Tongue,
}

/// FAPs with no face unit: transforms and geometric motions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// Rotation of an eyeball Transform about +x (pitch) or +y (yaw), factor 1.
    EyeRotation(Side, [f32; 3]),
    /// Translation of an eyeball Transform along +z (thrust).
    EyeThrust(Side),
    /// The pupil's rim moves radially: the diameter grows by F x IRISD.
    Pupil(Side),
    /// Rotation of the HEAD Transform (centre 7.1) about an axis, factor 1.
    Head([f32; 3]),
    /// Translation along the FAP direction, 1 at feature point `fp` falling (cosine) to 0 at
    /// `radius` metres; with `Some(side)` only that side beyond the ear root (10.1 / 10.2).
    Falloff {
        /// The part of the human whose vertices move.
        part: Part,
        /// The feature point at the centre of the falloff.
        fp: &'static str,
        /// Radius in metres where the motion reaches 0.
        radius: f32,
        /// Only this side beyond the ear root, for the ear FAPs.
        ear: Option<Side>,
    },
}

/// (FAP, motion). 23-26 here are the eyeball turns; their lid motion is in [`UNIT_FAPS`].
#[rustfmt::skip]
pub const OTHER_FAPS: &[(u8, Motion)] = &[
    (23, Motion::EyeRotation(L, [0.0, 1.0, 0.0])),
    (24, Motion::EyeRotation(R, [0.0, 1.0, 0.0])),
    (25, Motion::EyeRotation(L, [1.0, 0.0, 0.0])),
    (26, Motion::EyeRotation(R, [1.0, 0.0, 0.0])),
    (27, Motion::EyeThrust(L)),
    (28, Motion::EyeThrust(R)),
    (29, Motion::Pupil(L)),
    (30, Motion::Pupil(R)),
    (43, Motion::Falloff { part: Part::Tongue, fp: "6.1", radius: 0.035, ear: None }),
    (44, Motion::Falloff { part: Part::Tongue, fp: "6.1", radius: 0.035, ear: None }),
    (46, Motion::Falloff { part: Part::Tongue, fp: "6.2", radius: 0.03, ear: None }),
    (48, Motion::Head([1.0, 0.0, 0.0])),
    (49, Motion::Head([0.0, 1.0, 0.0])),
    (50, Motion::Head([0.0, 0.0, 1.0])),
    (64, Motion::Falloff { part: Part::Skin, fp: "9.3", radius: 0.02, ear: None }),
    (65, Motion::Falloff { part: Part::Skin, fp: "10.3", radius: 0.045, ear: Some(L) }),
    (66, Motion::Falloff { part: Part::Skin, fp: "10.4", radius: 0.045, ear: Some(R) }),
    (67, Motion::Falloff { part: Part::Skin, fp: "10.3", radius: 0.045, ear: Some(L) }),
    (68, Motion::Falloff { part: Part::Skin, fp: "10.4", radius: 0.045, ear: Some(R) }),
];

/// Every face unit the tables read.
pub fn units_used() -> Vec<&'static str> {
    let mut names: Vec<&'static str> =
        UNIT_FAPS.iter().flat_map(|(_, p, n, _)| p.iter().chain(n.iter()).map(|t| t.0)).collect();
    names.sort_unstable();
    names.dedup();
    names
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_fap_once_and_enough_of_them() {
        let mut unit: Vec<u8> = UNIT_FAPS.iter().map(|f| f.0).collect();
        let before = unit.len();
        unit.dedup();
        assert_eq!(unit.len(), before, "a FAP listed twice in UNIT_FAPS");
        let mut all: Vec<u8> = unit.iter().copied().chain(OTHER_FAPS.iter().map(|f| f.0)).collect();
        all.sort_unstable();
        all.dedup();
        assert!(all.len() >= 60, "{} low-level FAPs", all.len());
        assert!(all.iter().all(|f| (3..=68).contains(f)));
        // FAPs 23-26 are in both lists (lids from units, eyeballs by transforms); others once.
        let both: Vec<u8> = unit.iter().copied().filter(|f| OTHER_FAPS.iter().any(|o| o.0 == *f)).collect();
        assert_eq!(both, [23, 24, 25, 26]);
        assert!(units_used().len() >= 40);
    }
}
