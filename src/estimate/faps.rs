//! FAP values from feature point displacements (seed §4.F, eq. 4-7), generalised to every FAP
//! the located points determine, with the standard's units and directions
//! (`crate::fap::tables::FAPS`).
//!
//! For a FAP that moves feature point P along a direction d (face frame: +x = the face's
//! left, +y up), the value is `((P' - P) · d) / FAPU`, where P is the neutral position and
//! P' the registered current one. Image y grows downward, so the face-frame displacement is
//! `(x' - x, -(y' - y))`. This is eq. 4 (MNS, vertical lip FAPs), eq. 5 (MW, lip stretch),
//! eq. 6 (IRISD, eyelids) and eq. 7 with the sign of each FAP's direction. Eq. 7 as printed
//! uses x and ES for all of FAPs 31-38; the standard measures 31-36 (raise eyebrow)
//! vertically in ENS, and only 37-38 (squeeze) horizontally in ES: we follow the standard.
//!
//! Beyond Table I: open_jaw (3, clamped to >= 0: it is unidirectional), shift_jaw (15),
//! depress_chin (18), the mid-lip FAPs 8-11 and 55-58, eyeballs (23-26, from the iris),
//! cheeks (39-42), nose (61-64), head rotation (48-50, from the fitted pose). FAPs that need
//! depth (14, 16, 17, 27, 28), the tongue (43-47), the ears (65-68) and pupil dilation
//! (29, 30: the iris model sees the iris, not the pupil) are not estimated.

use glam::Vec2;

use super::iris::Irises;
use super::points::FeaturePoints;
use crate::fap::tables::{fp, Direction, Directionality, FapUnit, FAPS};
use crate::fap::{FapFrame, Fapu, NUM_FEATURE_POINTS};

/// The 24 FAPs of the seed's Table I.
pub const SEED_TABLE_I: [u8; 24] =
    [4, 5, 6, 7, 12, 13, 19, 20, 21, 22, 31, 32, 33, 34, 35, 36, 37, 38, 51, 52, 53, 54, 59, 60];
/// Lower-lip, chin and tongue FAPs measured relative to the jaw (2.1) when open_jaw is
/// estimated (all vertical: only the jaw's opening, as open_jaw sends it, is subtracted). The
/// tongue lies on the jaw's floor and opens with it, as the lower lip does: raise_tongue_tip
/// (44) and raise_tongue (46) are its motion relative to the jaw.
pub const JAW_RELATIVE: [u8; 9] = [5, 10, 11, 18, 44, 46, 52, 57, 58];
/// Eyeball radius over iris radius (about 12 mm / 5.9 mm in adults) for FAPs 23-26.
pub const EYEBALL_OVER_IRIS_RADIUS: f32 = 2.0;

/// Which FAPs to produce.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FapSet {
    /// Only the 24 of the seed's Table I.
    Seed,
    /// Every FAP the points determine.
    All,
}

/// The inner-lip FAPs (contour 2.2-2.9): 4-13 except the jaw and the depth FAPs.
pub const INNER_LIP: [u8; 8] = [4, 5, 6, 7, 8, 9, 10, 11];
/// The inner-lip corner raises (2.4, 2.5).
pub const INNER_LIP_CORNERS: [u8; 2] = [12, 13];
/// The outer-lip FAPs (contour 8.1-8.10): 51-60.
pub const OUTER_LIP: [u8; 10] = [51, 52, 53, 54, 55, 56, 57, 58, 59, 60];

/// Which lip contours get FAPs.
///
/// The standard animates the inner (FAPs 4-13) and outer (51-60) lip contours separately, and
/// the estimator measures both. An avatar whose FaceDefTables move the same vertices for an
/// inner FAP and its outer twin adds the two, doubling the lip motion: `samples/avatar.wrl`
/// moves 117 common vertices at full weight for 6 and 53 (and 12 / 59), 52 for 4 / 51 and
/// 5 / 52. Such an avatar should get one contour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LipContours {
    /// Both contours (the standard's model).
    Both,
    /// Only the inner contour (4-13).
    Inner,
    /// Only the outer contour (51-60).
    Outer,
}

impl LipContours {
    /// Whether FAP `n` is produced.
    pub fn keeps(self, n: u8) -> bool {
        let inner = INNER_LIP.contains(&n) || INNER_LIP_CORNERS.contains(&n);
        match self {
            LipContours::Both => true,
            LipContours::Inner => !OUTER_LIP.contains(&n),
            LipContours::Outer => !inner,
        }
    }
}

impl std::str::FromStr for LipContours {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "both" => Ok(LipContours::Both),
            "inner" => Ok(LipContours::Inner),
            "outer" => Ok(LipContours::Outer),
            _ => Err(format!("unknown lip contours '{s}' (both, inner, outer)")),
        }
    }
}

/// Options for [`compute_frame`].
#[derive(Clone, Copy, Debug)]
pub struct FapOptions {
    /// FAP set.
    pub set: FapSet,
    /// Measure the lower lip relative to the jaw ([`JAW_RELATIVE`]) when FAP 3 is produced.
    pub jaw_relative_lower_lip: bool,
    /// Lip contours that get FAPs.
    pub lips: LipContours,
    /// Give both eyes the mean of their two yaw and pitch angles (conjugate gaze: for a target
    /// more than a metre away the eyes turn together within a degree). The iris centre is the
    /// noisiest measurement on small faces: on the 512 px astronaut sample (iris radius 4 px,
    /// so 1 px of iris is 7 degrees) one eye's angle moves by up to 13,000 AU under a pure
    /// rigid warp of the photo, and the two eyes of the unwarped photo differ by 10,000 AU.
    pub conjugate_gaze: bool,
}

impl Default for FapOptions {
    fn default() -> Self {
        FapOptions { set: FapSet::All, jaw_relative_lower_lip: true, lips: LipContours::Both, conjugate_gaze: true }
    }
}

/// Extra measurements of a face beyond its feature points.
#[derive(Clone, Copy, Debug, Default)]
pub struct FaceExtras {
    /// Irises (subject's left, right).
    pub irises: Option<Irises>,
    /// Head pitch, yaw, roll (radians, FAP 48-50 directions).
    pub head: Option<[f32; 3]>,
}

/// FAPU measured on neutral points in image pixels.
pub fn measure_fapu(neutral: &FeaturePoints) -> Result<Fapu, crate::fap::FapuError> {
    let mut arr = [None; NUM_FEATURE_POINTS];
    for (id, p) in neutral.iter() {
        if let Some(slot) = id.slot().and_then(|s| arr.get_mut(s)) {
            *slot = Some([p.x, -p.y, 0.0]);
        }
    }
    Fapu::from_feature_points(&arr)
}

fn face_vector(d: Direction) -> Option<Vec2> {
    match d {
        Direction::Up => Some(Vec2::new(0.0, 1.0)),
        Direction::Down => Some(Vec2::new(0.0, -1.0)),
        Direction::Left => Some(Vec2::new(1.0, 0.0)),
        Direction::Right => Some(Vec2::new(-1.0, 0.0)),
        _ => None,
    }
}

fn to_fapu(value: f64) -> Option<i32> {
    (value.is_finite() && value.abs() < 1e7).then(|| value.round() as i32)
}

/// Offset of the pupil (3.5 / 3.6) from the midpoint of its eye's corners, in pixels
/// (`eye` 0 = subject's left).
pub fn pupil_offset(points: &FeaturePoints, eye: usize) -> Option<Vec2> {
    let (outer, inner, pupil) =
        if eye == 0 { (fp(3, 7), fp(3, 11), fp(3, 5)) } else { (fp(3, 8), fp(3, 12), fp(3, 6)) };
    Some(points.get(pupil)? - (points.get(outer)? + points.get(inner)?) / 2.0)
}

/// Eyeball yaw (toward the face's left) and pitch (down) in radians of the current frame
/// against the neutral, from the pupils' offsets against their eye corners: `asin(offset /
/// R)` with R the eyeball radius ([`EYEBALL_OVER_IRIS_RADIUS`] times the current iris
/// radius). The neutral's own offset is subtracted: the eye corners are not level with nor
/// centred on the iris of an eye looking ahead (a canonical-fit neutral puts its pupil at the
/// centre of the canonical eye contour, which is where the iris of the canonical face, looking
/// ahead, would be). `None` without a measured iris in the current frame (a pupil taken from
/// the eye contour does not follow the gaze). [`super::gaze::gate`] decides which of these
/// angles are sent.
pub fn eyeball_angles(
    neutral: &FeaturePoints,
    current: &FeaturePoints,
    irises: Option<&Irises>,
    eye: usize,
) -> Option<[f32; 2]> {
    let iris = irises?.get(eye).copied().flatten()?;
    let r = iris.radius * EYEBALL_OVER_IRIS_RADIUS;
    if r.is_nan() || r <= 0.0 {
        return None;
    }
    let cur = pupil_offset(current, eye)?;
    let neu = pupil_offset(neutral, eye)?;
    let angle = |v: f32| (v / r).clamp(-1.0, 1.0).asin();
    Some([angle(cur.x) - angle(neu.x), angle(cur.y) - angle(neu.y)])
}

/// The FAPs of one frame: `current` already registered onto the neutral frame.
/// Returns the frame and notes (clamped values...).
pub fn compute_frame(
    number: u32,
    neutral: &FeaturePoints,
    neutral_extras: &FaceExtras,
    current: &FeaturePoints,
    current_extras: &FaceExtras,
    fapu: &Fapu,
    opts: &FapOptions,
) -> (FapFrame, Vec<String>) {
    let mut frame = FapFrame::new(number);
    let mut notes = Vec::new();
    let wanted = |n: u8| (opts.set == FapSet::All || SEED_TABLE_I.contains(&n)) && opts.lips.keeps(n);
    let disp = |id| -> Option<Vec2> {
        let (a, b) = (neutral.get(id)?, current.get(id)?);
        Some(Vec2::new(b.x - a.x, -(b.y - a.y)))
    };
    // The lower lip rides on the jaw as the avatar will move it: by open_jaw as sent, that is
    // vertically and only downward (FAP 3 is unidirectional and clamped below). Subtracting the
    // raw chin displacement instead would turn a chin above the neutral one (a shorter chin
    // than the canonical face's, or landmark noise) into a lowered lower lip.
    let jaw = if opts.jaw_relative_lower_lip && wanted(3) {
        disp(fp(2, 1)).map(|d| Vec2::new(0.0, d.y.min(0.0)))
    } else {
        None
    };
    for info in FAPS.iter() {
        let n = info.number;
        if !wanted(n) {
            continue;
        }
        let (Some(p), Some(dir)) = (info.feature_point, face_vector(info.positive_direction)) else { continue };
        if info.unit == FapUnit::Au || info.unit == FapUnit::None {
            continue;
        }
        let Some(mut d) = disp(p) else { continue };
        if JAW_RELATIVE.contains(&n) {
            if let Some(j) = jaw {
                d -= j;
            }
        }
        let Some(mut v) = to_fapu(f64::from(d.dot(dir)) / fapu.size(info.unit)) else { continue };
        if info.directionality == Directionality::Unidirectional && v < 0 {
            notes.push(format!("{} = {v} clamped to 0 (unidirectional)", info.name));
            v = 0;
        }
        frame.set(n, v);
    }
    // Eyeballs 23-26 (AU).
    if wanted(23) {
        let eyes = [0, 1].map(|eye| eyeball_angles(neutral, current, current_extras.irises.as_ref(), eye));
        let contour = [0, 1].map(|eye| {
            super::gaze::contour_angles(neutral_extras.irises.as_ref(), current_extras.irises.as_ref(), eye)
        });
        let fixed = [0, 1].map(|eye| super::gaze::fixed_pitch(neutral, current, current_extras.irises.as_ref(), eye));
        let mut eyes = super::gaze::gate(eyes, contour, fixed, opts.conjugate_gaze);
        if !super::gaze::pitch_visible(neutral, current) {
            eyes.iter_mut().flatten().for_each(|a| a[1] = 0.0);
        }
        for (eye, (yaw_fap, pitch_fap)) in [(23u8, 25u8), (24, 26)].into_iter().enumerate() {
            let Some([yaw, pitch]) = eyes.get(eye).copied().flatten() else { continue };
            if let Some(v) = to_fapu(f64::from(yaw) / fapu.au) {
                frame.set(yaw_fap, v);
            }
            if let Some(v) = to_fapu(f64::from(pitch) / fapu.au) {
                frame.set(pitch_fap, v);
            }
        }
    }
    // Head 48-50 (AU).
    if let Some(h) = current_extras.head.filter(|_| wanted(48)) {
        let h0 = neutral_extras.head.unwrap_or([0.0; 3]);
        for ((n, hk), h0k) in [48u8, 49, 50].into_iter().zip(h).zip(h0) {
            if let Some(v) = to_fapu(f64::from(hk - h0k) / fapu.au) {
                frame.set(n, v);
            }
        }
    }
    (frame, notes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimate::canonical::CanonicalFace;
    use crate::estimate::canonical::Pose;
    use glam::{Mat3, Vec3};

    fn neutral() -> FeaturePoints {
        let c = CanonicalFace::builtin().unwrap();
        // 20 px per cm, frontal, image y = -canonical y.
        c.feature_points(&Pose { rotation: Mat3::IDENTITY, scale: 20.0, translation: Vec3::new(300.0, -300.0, 0.0) })
    }

    #[test]
    fn signs_follow_the_standard() {
        let n = neutral();
        let fapu = measure_fapu(&n).unwrap();
        let mut cur = n.clone();
        // Inner upper lip 2.2 moves down 3 px in the image, left outer lip corner 8.3 moves
        // toward the image's right (the face's left) by 2 px, left inner brow 4.1 moves up.
        cur.set(fp(2, 2), n.get(fp(2, 2)).unwrap() + Vec2::new(0.0, 3.0));
        cur.set(fp(8, 3), n.get(fp(8, 3)).unwrap() + Vec2::new(2.0, 0.0));
        cur.set(fp(4, 1), n.get(fp(4, 1)).unwrap() + Vec2::new(0.0, -4.0));
        let (f, _) =
            compute_frame(0, &n, &FaceExtras::default(), &cur, &FaceExtras::default(), &fapu, &FapOptions::default());
        assert_eq!(f.get(4), Some((3.0 / fapu.mns).round() as i32), "lower_t_midlip positive = down");
        assert!(f.get(4).unwrap() > 0);
        assert_eq!(f.get(53), Some((2.0 / fapu.mw).round() as i32), "stretch_l_cornerlip_o positive = left");
        assert_eq!(f.get(31), Some((4.0 / fapu.ens).round() as i32), "raise_l_i_eyebrow positive = up");
        assert_eq!(f.get(32), Some(0));
        // No tongue, ears or depth FAPs.
        for n in [14, 16, 17, 43, 44, 45, 46, 47, 65, 66, 67, 68] {
            assert_eq!(f.get(n), None, "FAP {n}");
        }
        let (s, _) = compute_frame(
            0,
            &n,
            &FaceExtras::default(),
            &cur,
            &FaceExtras::default(),
            &fapu,
            &FapOptions { set: FapSet::Seed, ..FapOptions::default() },
        );
        assert_eq!(s.masked().collect::<Vec<_>>(), SEED_TABLE_I.to_vec());
        for (lips, gone, kept) in
            [(LipContours::Inner, &OUTER_LIP[..], &INNER_LIP[..]), (LipContours::Outer, &INNER_LIP[..], &OUTER_LIP[..])]
        {
            let (f, _) = compute_frame(
                0,
                &n,
                &FaceExtras::default(),
                &cur,
                &FaceExtras::default(),
                &fapu,
                &FapOptions { lips, ..FapOptions::default() },
            );
            assert!(gone.iter().all(|&k| f.get(k).is_none()), "{lips:?}");
            assert!(kept.iter().all(|&k| f.get(k).is_some()), "{lips:?}");
            assert!(f.get(3).is_some() && f.get(31).is_some(), "{lips:?} keeps the jaw and the brows");
        }
    }

    #[test]
    fn jaw_relative_lower_lip_and_unidirectional_jaw() {
        let n = neutral();
        let fapu = measure_fapu(&n).unwrap();
        let mut cur = n.clone();
        for id in [fp(2, 1), fp(2, 3)] {
            cur.set(id, n.get(id).unwrap() + Vec2::new(0.0, 10.0));
        }
        let (f, _) =
            compute_frame(0, &n, &FaceExtras::default(), &cur, &FaceExtras::default(), &fapu, &FapOptions::default());
        assert_eq!(f.get(3), Some((10.0 / fapu.mns).round() as i32));
        assert_eq!(f.get(5), Some(0), "the lower lip rode on the jaw");
        let mut up = n.clone();
        up.set(fp(2, 1), n.get(fp(2, 1)).unwrap() + Vec2::new(0.0, -5.0));
        let (f, notes) =
            compute_frame(0, &n, &FaceExtras::default(), &up, &FaceExtras::default(), &fapu, &FapOptions::default());
        assert_eq!(f.get(3), Some(0));
        assert!(notes.iter().any(|s| s.contains("open_jaw")));
        assert_eq!(f.get(5), Some(0), "a chin above neutral, clamped to a closed jaw, does not move the lower lip");
    }

    #[test]
    fn head_angles_become_faps_48_50() {
        let n = neutral();
        let fapu = measure_fapu(&n).unwrap();
        let cur = FaceExtras { irises: None, head: Some([0.01, -0.02, 0.0]) };
        let (f, _) = compute_frame(0, &n, &FaceExtras::default(), &n, &cur, &fapu, &FapOptions::default());
        assert_eq!((f.get(48), f.get(49), f.get(50)), (Some(1000), Some(-2000), Some(0)));
    }

    #[test]
    fn eyeballs_are_measured_against_the_neutral_gaze() {
        use crate::estimate::iris::Iris;
        let n = neutral();
        let fapu = measure_fapu(&n).unwrap();
        // The current frame's pupils sit where the neutral's do: looking ahead, whatever the
        // pupils' offset from the eye corners.
        let iris = |p: Vec2| Some(Iris { center: p.to_array(), radius: 10.0, eye: None });
        let irises = [iris(n.get(fp(3, 5)).unwrap()), iris(n.get(fp(3, 6)).unwrap())];
        let ex = FaceExtras { irises: Some(irises), head: None };
        let (f, _) = compute_frame(0, &n, &FaceExtras::default(), &n, &ex, &fapu, &FapOptions::default());
        assert_eq!([23, 24, 25, 26].map(|k| f.get(k)), [Some(0); 4]);
        // The subject's left pupil moves 2 px toward the image's right (the face's left) and
        // 1 px down: yaw_l positive, pitch_l positive (down), asin(offset / 20 px).
        let mut cur = n.clone();
        cur.set(fp(3, 5), n.get(fp(3, 5)).unwrap() + Vec2::new(2.0, 1.0));
        let one_eye = FapOptions { conjugate_gaze: false, ..FapOptions::default() };
        let (f, _) = compute_frame(0, &n, &FaceExtras::default(), &cur, &ex, &fapu, &one_eye);
        let o = pupil_offset(&n, 0).unwrap();
        let asin = |v: f32| f64::from((v / 20.0).asin());
        let expect = |a: f32, d: f32| ((asin(a + d) - asin(a)) / fapu.au).round() as i32;
        assert!((f.get(23).unwrap() - expect(o.x, 2.0)).abs() <= 1, "{:?}", f.get(23));
        assert!((f.get(25).unwrap() - expect(o.y, 1.0)).abs() <= 1, "{:?}", f.get(25));
        assert_eq!(f.get(24), Some(0));
        // Conjugate gaze (the default): both eyes get the mean.
        let (g, _) = compute_frame(0, &n, &FaceExtras::default(), &cur, &ex, &fapu, &FapOptions::default());
        let mean = (f.get(23).unwrap() + f.get(24).unwrap()) as f64 / 2.0;
        assert!((f64::from(g.get(23).unwrap()) - mean).abs() <= 1.0 && g.get(23) == g.get(24), "{g:?}");
        // Without a measured iris there are no eyeball FAPs.
        let (f, _) =
            compute_frame(0, &n, &FaceExtras::default(), &cur, &FaceExtras::default(), &fapu, &FapOptions::default());
        assert_eq!(f.get(23), None);
    }
}
