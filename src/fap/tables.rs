//! The standard's FAP, group, viseme, expression and feature-point tables, as data.
//!
//! Sources: `shared/spec/bitstream.md` §3.1 (QP), §4.1 (groups), §4.3 (decoder default
//! ranges, visage numbers — VQ-15), §5 (visemes, expressions), §6.2 (the 68 FAPs);
//! `shared/spec/vrml-face-nodes.md` §1.7 (BIFS field names, FQ-6), §4.2 (feature points).
//! Everything downstream (codec, animation, rig, estimation) reads these tables; no other
//! module repeats a FAP number, unit or step size as a literal.

use std::fmt;

/// Number of FAPs (1..=68).
pub const NUM_FAPS: usize = 68;
/// Number of FAP groups.
pub const NUM_FAP_GROUPS: usize = 10;
/// Number of MPEG-4 feature points in groups 2..=11.
pub const NUM_FEATURE_POINTS: usize = 84;
/// Visemes 0..=14.
pub const NUM_VISEMES: usize = 15;
/// Expressions 0..=6 (0 = neutral).
pub const NUM_EXPRESSIONS: usize = 7;
/// One range code step (`RANGE_DELTA`, §4.2).
pub const RANGE_DELTA: i32 = 60;
/// 0-based index of the first FAP of each group, then the end (`mask_index`, §4.1).
pub const GROUP_START: [usize; NUM_FAP_GROUPS + 1] = [0, 2, 18, 30, 38, 42, 47, 50, 60, 64, 68];
/// Angle unit: 1e-5 rad.
pub const ANGLE_UNIT_RAD: f64 = 1e-5;

/// The FAP unit a FAP value is expressed in (§6.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum FapUnit {
    /// High-level FAPs 1 and 2 have no unit.
    None,
    /// Iris diameter / 1024.
    Irisd,
    /// Eye separation / 1024.
    Es,
    /// Eye-nose separation / 1024.
    Ens,
    /// Mouth-nose separation / 1024.
    Mns,
    /// Mouth width / 1024.
    Mw,
    /// Angle unit, 1e-5 rad.
    Au,
}

impl FapUnit {
    /// The spec's name of the unit.
    pub fn name(self) -> &'static str {
        match self {
            FapUnit::None => "-",
            FapUnit::Irisd => "IRISD",
            FapUnit::Es => "ES",
            FapUnit::Ens => "ENS",
            FapUnit::Mns => "MNS",
            FapUnit::Mw => "MW",
            FapUnit::Au => "AU",
        }
    }
}

/// Whether a FAP takes values of one sign only (U) or both (B).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Directionality {
    /// FAPs 1 and 2.
    HighLevel,
    /// Positive values only (open_jaw, thrust_jaw, lift_x_cheek, tongue_roll).
    Unidirectional,
    /// Both signs.
    Bidirectional,
}

/// Motion for positive values, in the face's own frame: left = +x (the face's left),
/// up = +y, forward = +z (toward the viewer).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Direction {
    /// No direction (high-level FAPs).
    None,
    /// -y.
    Down,
    /// +y.
    Up,
    /// +x, the face's left.
    Left,
    /// -x, the face's right.
    Right,
    /// +z.
    Forward,
    /// Pupil dilation (scale).
    Growing,
    /// Tongue roll: the tongue's borders rise.
    ConcaveUpward,
}

impl Direction {
    /// Unit vector of a translational direction in the face frame; `None` for the others.
    pub fn unit_vector(self) -> Option<[f32; 3]> {
        match self {
            Direction::Down => Some([0.0, -1.0, 0.0]),
            Direction::Up => Some([0.0, 1.0, 0.0]),
            Direction::Left => Some([1.0, 0.0, 0.0]),
            Direction::Right => Some([-1.0, 0.0, 0.0]),
            Direction::Forward => Some([0.0, 0.0, 1.0]),
            Direction::None | Direction::Growing | Direction::ConcaveUpward => None,
        }
    }
}

/// A feature point label `group.index`, e.g. 2.1 (bottom of the chin).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FeaturePointId {
    /// Group 2..=11.
    pub group: u8,
    /// 1-based index inside the group.
    pub index: u8,
}

/// Shorthand constructor used by the tables.
pub const fn fp(group: u8, index: u8) -> FeaturePointId {
    FeaturePointId { group, index }
}

/// Number of feature points in groups 2..=11 (vrml-face-nodes.md §4.1).
pub const FEATURE_POINT_GROUP_SIZES: [u8; 10] = [14, 14, 6, 4, 4, 1, 10, 15, 10, 6];

impl FeaturePointId {
    /// Position in `FDP.featurePointsCoord` (ascending label order, 0..84), or `None`
    /// when the label does not exist.
    pub fn slot(self) -> Option<usize> {
        let g = usize::from(self.group).checked_sub(2)?;
        let size = *FEATURE_POINT_GROUP_SIZES.get(g)?;
        if self.index == 0 || self.index > size {
            return None;
        }
        let offset: usize = FEATURE_POINT_GROUP_SIZES.iter().take(g).map(|&s| usize::from(s)).sum();
        Some(offset + usize::from(self.index) - 1)
    }

    /// The label at a `featurePointsCoord` slot.
    pub fn from_slot(slot: usize) -> Option<FeaturePointId> {
        FEATURE_POINTS.get(slot).map(|info| info.id)
    }

    /// Parse `"2.1"`.
    pub fn parse(text: &str) -> Option<FeaturePointId> {
        let (g, i) = text.trim().split_once('.')?;
        let id = FeaturePointId { group: g.parse().ok()?, index: i.parse().ok()? };
        id.slot().map(|_| id)
    }
}

impl fmt::Display for FeaturePointId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}.{}", self.group, self.index)
    }
}

impl serde::Serialize for FeaturePointId {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> serde::Deserialize<'de> for FeaturePointId {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        FeaturePointId::parse(&text)
            .ok_or_else(|| serde::de::Error::custom(format!("'{text}' is not an MPEG-4 feature point (2.1 .. 11.6)")))
    }
}

/// One row of the FAP table (§6.2), with its coding constants.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FapInfo {
    /// FAP number 1..=68.
    pub number: u8,
    /// ISO/IEC 14496-2 name (used in tables and FAP files).
    pub name: &'static str,
    /// Field name in the BIFS `FAP` node (differs for FAPs 6, 7, 10, 11, 53, 54: FQ-6).
    pub bifs_name: &'static str,
    /// FAPU the value is measured in.
    pub unit: FapUnit,
    /// U or B.
    pub directionality: Directionality,
    /// Motion for positive values.
    pub positive_direction: Direction,
    /// FAP group 1..=10.
    pub group: u8,
    /// Feature point the FAP moves (None for eyeball/head rotations and FAPs 1-2).
    pub feature_point: Option<FeaturePointId>,
    /// Second feature point (tongue_roll moves 6.3 and 6.4).
    pub second_feature_point: Option<FeaturePointId>,
    /// Quantiser step QP (§3.1).
    pub qp: i32,
    /// Decoder default I-frame range magnitude before rounding to 60 (§4.3).
    pub default_i_range: i32,
    /// Decoder default P-frame range magnitude before rounding to 60 (§4.3).
    pub default_p_range: i32,
}

/// The 68 FAPs; `FAPS[n - 1]` is FAP n.
pub static FAPS: [FapInfo; NUM_FAPS] = [
    FapInfo {
        number: 1,
        name: "viseme",
        bifs_name: "viseme",
        unit: FapUnit::None,
        directionality: Directionality::HighLevel,
        positive_direction: Direction::None,
        group: 1,
        feature_point: None,
        second_feature_point: None,
        qp: 1,
        default_i_range: 0,
        default_p_range: 0,
    },
    FapInfo {
        number: 2,
        name: "expression",
        bifs_name: "expression",
        unit: FapUnit::None,
        directionality: Directionality::HighLevel,
        positive_direction: Direction::None,
        group: 1,
        feature_point: None,
        second_feature_point: None,
        qp: 1,
        default_i_range: 0,
        default_p_range: 0,
    },
    FapInfo {
        number: 3,
        name: "open_jaw",
        bifs_name: "open_jaw",
        unit: FapUnit::Mns,
        directionality: Directionality::Unidirectional,
        positive_direction: Direction::Down,
        group: 2,
        feature_point: Some(fp(2, 1)),
        second_feature_point: None,
        qp: 4,
        default_i_range: 1080,
        default_p_range: 360,
    },
    FapInfo {
        number: 4,
        name: "lower_t_midlip",
        bifs_name: "lower_t_midlip",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Down,
        group: 2,
        feature_point: Some(fp(2, 2)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 600,
        default_p_range: 180,
    },
    FapInfo {
        number: 5,
        name: "raise_b_midlip",
        bifs_name: "raise_b_midlip",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 2,
        feature_point: Some(fp(2, 3)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 1860,
        default_p_range: 600,
    },
    FapInfo {
        number: 6,
        name: "stretch_l_cornerlip",
        bifs_name: "stretch_l_corner",
        unit: FapUnit::Mw,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Left,
        group: 2,
        feature_point: Some(fp(2, 4)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 600,
        default_p_range: 180,
    },
    FapInfo {
        number: 7,
        name: "stretch_r_cornerlip",
        bifs_name: "stretch_r_corner",
        unit: FapUnit::Mw,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Right,
        group: 2,
        feature_point: Some(fp(2, 5)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 600,
        default_p_range: 180,
    },
    FapInfo {
        number: 8,
        name: "lower_t_lip_lm",
        bifs_name: "lower_t_lip_lm",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Down,
        group: 2,
        feature_point: Some(fp(2, 6)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 600,
        default_p_range: 180,
    },
    FapInfo {
        number: 9,
        name: "lower_t_lip_rm",
        bifs_name: "lower_t_lip_rm",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Down,
        group: 2,
        feature_point: Some(fp(2, 7)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 600,
        default_p_range: 180,
    },
    FapInfo {
        number: 10,
        name: "raise_b_lip_lm",
        bifs_name: "lower_b_lip_lm",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 2,
        feature_point: Some(fp(2, 8)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 1860,
        default_p_range: 600,
    },
    FapInfo {
        number: 11,
        name: "raise_b_lip_rm",
        bifs_name: "lower_b_lip_rm",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 2,
        feature_point: Some(fp(2, 9)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 1860,
        default_p_range: 600,
    },
    FapInfo {
        number: 12,
        name: "raise_l_cornerlip",
        bifs_name: "raise_l_cornerlip",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 2,
        feature_point: Some(fp(2, 4)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 600,
        default_p_range: 180,
    },
    FapInfo {
        number: 13,
        name: "raise_r_cornerlip",
        bifs_name: "raise_r_cornerlip",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 2,
        feature_point: Some(fp(2, 5)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 600,
        default_p_range: 180,
    },
    FapInfo {
        number: 14,
        name: "thrust_jaw",
        bifs_name: "thrust_jaw",
        unit: FapUnit::Mns,
        directionality: Directionality::Unidirectional,
        positive_direction: Direction::Forward,
        group: 2,
        feature_point: Some(fp(2, 1)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 600,
        default_p_range: 180,
    },
    FapInfo {
        number: 15,
        name: "shift_jaw",
        bifs_name: "shift_jaw",
        unit: FapUnit::Mw,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Right,
        group: 2,
        feature_point: Some(fp(2, 1)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 1080,
        default_p_range: 360,
    },
    FapInfo {
        number: 16,
        name: "push_b_lip",
        bifs_name: "push_b_lip",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Forward,
        group: 2,
        feature_point: Some(fp(2, 3)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 1080,
        default_p_range: 360,
    },
    FapInfo {
        number: 17,
        name: "push_t_lip",
        bifs_name: "push_t_lip",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Forward,
        group: 2,
        feature_point: Some(fp(2, 2)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 1080,
        default_p_range: 360,
    },
    FapInfo {
        number: 18,
        name: "depress_chin",
        bifs_name: "depress_chin",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 2,
        feature_point: Some(fp(2, 10)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 420,
        default_p_range: 180,
    },
    FapInfo {
        number: 19,
        name: "close_t_l_eyelid",
        bifs_name: "close_t_l_eyelid",
        unit: FapUnit::Irisd,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Down,
        group: 3,
        feature_point: Some(fp(3, 1)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 1080,
        default_p_range: 600,
    },
    FapInfo {
        number: 20,
        name: "close_t_r_eyelid",
        bifs_name: "close_t_r_eyelid",
        unit: FapUnit::Irisd,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Down,
        group: 3,
        feature_point: Some(fp(3, 2)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 1080,
        default_p_range: 600,
    },
    FapInfo {
        number: 21,
        name: "close_b_l_eyelid",
        bifs_name: "close_b_l_eyelid",
        unit: FapUnit::Irisd,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 3,
        feature_point: Some(fp(3, 3)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 600,
        default_p_range: 240,
    },
    FapInfo {
        number: 22,
        name: "close_b_r_eyelid",
        bifs_name: "close_b_r_eyelid",
        unit: FapUnit::Irisd,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 3,
        feature_point: Some(fp(3, 4)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 600,
        default_p_range: 240,
    },
    FapInfo {
        number: 23,
        name: "yaw_l_eyeball",
        bifs_name: "yaw_l_eyeball",
        unit: FapUnit::Au,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Left,
        group: 3,
        feature_point: None,
        second_feature_point: None,
        qp: 128,
        default_i_range: 1200,
        default_p_range: 420,
    },
    FapInfo {
        number: 24,
        name: "yaw_r_eyeball",
        bifs_name: "yaw_r_eyeball",
        unit: FapUnit::Au,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Left,
        group: 3,
        feature_point: None,
        second_feature_point: None,
        qp: 128,
        default_i_range: 1200,
        default_p_range: 420,
    },
    FapInfo {
        number: 25,
        name: "pitch_l_eyeball",
        bifs_name: "pitch_l_eyeball",
        unit: FapUnit::Au,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Down,
        group: 3,
        feature_point: None,
        second_feature_point: None,
        qp: 128,
        default_i_range: 900,
        default_p_range: 300,
    },
    FapInfo {
        number: 26,
        name: "pitch_r_eyeball",
        bifs_name: "pitch_r_eyeball",
        unit: FapUnit::Au,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Down,
        group: 3,
        feature_point: None,
        second_feature_point: None,
        qp: 128,
        default_i_range: 900,
        default_p_range: 300,
    },
    FapInfo {
        number: 27,
        name: "thrust_l_eyeball",
        bifs_name: "thrust_l_eyeball",
        unit: FapUnit::Es,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Forward,
        group: 3,
        feature_point: None,
        second_feature_point: None,
        qp: 1,
        default_i_range: 600,
        default_p_range: 180,
    },
    FapInfo {
        number: 28,
        name: "thrust_r_eyeball",
        bifs_name: "thrust_r_eyeball",
        unit: FapUnit::Es,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Forward,
        group: 3,
        feature_point: None,
        second_feature_point: None,
        qp: 1,
        default_i_range: 600,
        default_p_range: 180,
    },
    FapInfo {
        number: 29,
        name: "dilate_l_pupil",
        bifs_name: "dilate_l_pupil",
        unit: FapUnit::Irisd,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Growing,
        group: 3,
        feature_point: Some(fp(3, 5)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 420,
        default_p_range: 120,
    },
    FapInfo {
        number: 30,
        name: "dilate_r_pupil",
        bifs_name: "dilate_r_pupil",
        unit: FapUnit::Irisd,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Growing,
        group: 3,
        feature_point: Some(fp(3, 6)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 420,
        default_p_range: 120,
    },
    FapInfo {
        number: 31,
        name: "raise_l_i_eyebrow",
        bifs_name: "raise_l_i_eyebrow",
        unit: FapUnit::Ens,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 4,
        feature_point: Some(fp(4, 1)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 900,
        default_p_range: 360,
    },
    FapInfo {
        number: 32,
        name: "raise_r_i_eyebrow",
        bifs_name: "raise_r_i_eyebrow",
        unit: FapUnit::Ens,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 4,
        feature_point: Some(fp(4, 2)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 900,
        default_p_range: 360,
    },
    FapInfo {
        number: 33,
        name: "raise_l_m_eyebrow",
        bifs_name: "raise_l_m_eyebrow",
        unit: FapUnit::Ens,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 4,
        feature_point: Some(fp(4, 3)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 900,
        default_p_range: 360,
    },
    FapInfo {
        number: 34,
        name: "raise_r_m_eyebrow",
        bifs_name: "raise_r_m_eyebrow",
        unit: FapUnit::Ens,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 4,
        feature_point: Some(fp(4, 4)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 900,
        default_p_range: 360,
    },
    FapInfo {
        number: 35,
        name: "raise_l_o_eyebrow",
        bifs_name: "raise_l_o_eyebrow",
        unit: FapUnit::Ens,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 4,
        feature_point: Some(fp(4, 5)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 900,
        default_p_range: 360,
    },
    FapInfo {
        number: 36,
        name: "raise_r_o_eyebrow",
        bifs_name: "raise_r_o_eyebrow",
        unit: FapUnit::Ens,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 4,
        feature_point: Some(fp(4, 6)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 900,
        default_p_range: 360,
    },
    FapInfo {
        number: 37,
        name: "squeeze_l_eyebrow",
        bifs_name: "squeeze_l_eyebrow",
        unit: FapUnit::Es,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Right,
        group: 4,
        feature_point: Some(fp(4, 1)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 900,
        default_p_range: 300,
    },
    FapInfo {
        number: 38,
        name: "squeeze_r_eyebrow",
        bifs_name: "squeeze_r_eyebrow",
        unit: FapUnit::Es,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Left,
        group: 4,
        feature_point: Some(fp(4, 2)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 900,
        default_p_range: 300,
    },
    FapInfo {
        number: 39,
        name: "puff_l_cheek",
        bifs_name: "puff_l_cheek",
        unit: FapUnit::Es,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Left,
        group: 5,
        feature_point: Some(fp(5, 1)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 900,
        default_p_range: 300,
    },
    FapInfo {
        number: 40,
        name: "puff_r_cheek",
        bifs_name: "puff_r_cheek",
        unit: FapUnit::Es,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Right,
        group: 5,
        feature_point: Some(fp(5, 2)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 900,
        default_p_range: 300,
    },
    FapInfo {
        number: 41,
        name: "lift_l_cheek",
        bifs_name: "lift_l_cheek",
        unit: FapUnit::Ens,
        directionality: Directionality::Unidirectional,
        positive_direction: Direction::Up,
        group: 5,
        feature_point: Some(fp(5, 3)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 600,
        default_p_range: 180,
    },
    FapInfo {
        number: 42,
        name: "lift_r_cheek",
        bifs_name: "lift_r_cheek",
        unit: FapUnit::Ens,
        directionality: Directionality::Unidirectional,
        positive_direction: Direction::Up,
        group: 5,
        feature_point: Some(fp(5, 4)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 600,
        default_p_range: 180,
    },
    FapInfo {
        number: 43,
        name: "shift_tongue_tip",
        bifs_name: "shift_tongue_tip",
        unit: FapUnit::Mw,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Right,
        group: 6,
        feature_point: Some(fp(6, 1)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 1080,
        default_p_range: 420,
    },
    FapInfo {
        number: 44,
        name: "raise_tongue_tip",
        bifs_name: "raise_tongue_tip",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 6,
        feature_point: Some(fp(6, 1)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 1080,
        default_p_range: 420,
    },
    FapInfo {
        number: 45,
        name: "thrust_tongue_tip",
        bifs_name: "thrust_tongue_tip",
        unit: FapUnit::Mw,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Forward,
        group: 6,
        feature_point: Some(fp(6, 1)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 1080,
        default_p_range: 420,
    },
    FapInfo {
        number: 46,
        name: "raise_tongue",
        bifs_name: "raise_tongue",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 6,
        feature_point: Some(fp(6, 2)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 1080,
        default_p_range: 420,
    },
    FapInfo {
        number: 47,
        name: "tongue_roll",
        bifs_name: "tongue_roll",
        unit: FapUnit::Au,
        directionality: Directionality::Unidirectional,
        positive_direction: Direction::ConcaveUpward,
        group: 6,
        feature_point: Some(fp(6, 3)),
        second_feature_point: Some(fp(6, 4)),
        qp: 512,
        default_i_range: 1080,
        default_p_range: 420,
    },
    FapInfo {
        number: 48,
        name: "head_pitch",
        bifs_name: "head_pitch",
        unit: FapUnit::Au,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Down,
        group: 7,
        feature_point: None,
        second_feature_point: None,
        qp: 170,
        default_i_range: 1860,
        default_p_range: 600,
    },
    FapInfo {
        number: 49,
        name: "head_yaw",
        bifs_name: "head_yaw",
        unit: FapUnit::Au,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Left,
        group: 7,
        feature_point: None,
        second_feature_point: None,
        qp: 170,
        default_i_range: 1860,
        default_p_range: 600,
    },
    FapInfo {
        number: 50,
        name: "head_roll",
        bifs_name: "head_roll",
        unit: FapUnit::Au,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Right,
        group: 7,
        feature_point: None,
        second_feature_point: None,
        qp: 170,
        default_i_range: 1860,
        default_p_range: 600,
    },
    FapInfo {
        number: 51,
        name: "lower_t_midlip_o",
        bifs_name: "lower_t_midlip_o",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Down,
        group: 8,
        feature_point: Some(fp(8, 1)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 600,
        default_p_range: 180,
    },
    FapInfo {
        number: 52,
        name: "raise_b_midlip_o",
        bifs_name: "raise_b_midlip_o",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 8,
        feature_point: Some(fp(8, 2)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 1860,
        default_p_range: 600,
    },
    FapInfo {
        number: 53,
        name: "stretch_l_cornerlip_o",
        bifs_name: "stretch_l_cornerlip",
        unit: FapUnit::Mw,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Left,
        group: 8,
        feature_point: Some(fp(8, 3)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 600,
        default_p_range: 180,
    },
    FapInfo {
        number: 54,
        name: "stretch_r_cornerlip_o",
        bifs_name: "stretch_r_cornerlip",
        unit: FapUnit::Mw,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Right,
        group: 8,
        feature_point: Some(fp(8, 4)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 600,
        default_p_range: 180,
    },
    FapInfo {
        number: 55,
        name: "lower_t_lip_lm_o",
        bifs_name: "lower_t_lip_lm_o",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Down,
        group: 8,
        feature_point: Some(fp(8, 5)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 600,
        default_p_range: 180,
    },
    FapInfo {
        number: 56,
        name: "lower_t_lip_rm_o",
        bifs_name: "lower_t_lip_rm_o",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Down,
        group: 8,
        feature_point: Some(fp(8, 6)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 600,
        default_p_range: 180,
    },
    FapInfo {
        number: 57,
        name: "raise_b_lip_lm_o",
        bifs_name: "raise_b_lip_lm_o",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 8,
        feature_point: Some(fp(8, 7)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 1860,
        default_p_range: 600,
    },
    FapInfo {
        number: 58,
        name: "raise_b_lip_rm_o",
        bifs_name: "raise_b_lip_rm_o",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 8,
        feature_point: Some(fp(8, 8)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 1860,
        default_p_range: 600,
    },
    FapInfo {
        number: 59,
        name: "raise_l_cornerlip_o",
        bifs_name: "raise_l_cornerlip_o",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 8,
        feature_point: Some(fp(8, 3)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 600,
        default_p_range: 180,
    },
    FapInfo {
        number: 60,
        name: "raise_r_cornerlip_o",
        bifs_name: "raise_r_cornerlip_o",
        unit: FapUnit::Mns,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 8,
        feature_point: Some(fp(8, 4)),
        second_feature_point: None,
        qp: 2,
        default_i_range: 600,
        default_p_range: 180,
    },
    FapInfo {
        number: 61,
        name: "stretch_l_nose",
        bifs_name: "stretch_l_nose",
        unit: FapUnit::Ens,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Left,
        group: 9,
        feature_point: Some(fp(9, 1)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 540,
        default_p_range: 120,
    },
    FapInfo {
        number: 62,
        name: "stretch_r_nose",
        bifs_name: "stretch_r_nose",
        unit: FapUnit::Ens,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Right,
        group: 9,
        feature_point: Some(fp(9, 2)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 540,
        default_p_range: 120,
    },
    FapInfo {
        number: 63,
        name: "raise_nose",
        bifs_name: "raise_nose",
        unit: FapUnit::Ens,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 9,
        feature_point: Some(fp(9, 3)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 680,
        default_p_range: 180,
    },
    FapInfo {
        number: 64,
        name: "bend_nose",
        bifs_name: "bend_nose",
        unit: FapUnit::Ens,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Right,
        group: 9,
        feature_point: Some(fp(9, 3)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 900,
        default_p_range: 180,
    },
    FapInfo {
        number: 65,
        name: "raise_l_ear",
        bifs_name: "raise_l_ear",
        unit: FapUnit::Ens,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 10,
        feature_point: Some(fp(10, 1)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 900,
        default_p_range: 240,
    },
    FapInfo {
        number: 66,
        name: "raise_r_ear",
        bifs_name: "raise_r_ear",
        unit: FapUnit::Ens,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Up,
        group: 10,
        feature_point: Some(fp(10, 2)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 900,
        default_p_range: 240,
    },
    FapInfo {
        number: 67,
        name: "pull_l_ear",
        bifs_name: "pull_l_ear",
        unit: FapUnit::Ens,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Left,
        group: 10,
        feature_point: Some(fp(10, 3)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 900,
        default_p_range: 300,
    },
    FapInfo {
        number: 68,
        name: "pull_r_ear",
        bifs_name: "pull_r_ear",
        unit: FapUnit::Ens,
        directionality: Directionality::Bidirectional,
        positive_direction: Direction::Right,
        group: 10,
        feature_point: Some(fp(10, 4)),
        second_feature_point: None,
        qp: 1,
        default_i_range: 900,
        default_p_range: 300,
    },
];

/// Look a FAP up by number (1..=68).
pub fn fap(number: u8) -> Option<&'static FapInfo> {
    FAPS.get(usize::from(number).checked_sub(1)?)
}

/// Look a FAP up by its 14496-2 name; also accepts the visage misspelling
/// `thrust_r_eyebal` (VQ-22).
pub fn fap_by_name(name: &str) -> Option<&'static FapInfo> {
    let name = if name == "thrust_r_eyebal" { "thrust_r_eyeball" } else { name };
    FAPS.iter().find(|f| f.name == name)
}

/// Look a FAP up by its BIFS FAP-node field name (FQ-6: never by the 14496-2 name).
pub fn fap_by_bifs_name(name: &str) -> Option<&'static FapInfo> {
    FAPS.iter().find(|f| f.bifs_name == name)
}

/// The group (1..=10) a FAP belongs to.
pub fn group_of(number: u8) -> Option<u8> {
    fap(number).map(|f| f.group)
}

/// 0-based FAP index range of each group, in group order (consecutive [`GROUP_START`] pairs).
pub fn group_index_ranges() -> impl Iterator<Item = std::ops::Range<usize>> + Clone {
    GROUP_START.iter().zip(GROUP_START.iter().skip(1)).map(|(&start, &end)| start..end)
}

/// FAP numbers of group g (1..=10), in order.
pub fn group_faps(group: u8) -> std::ops::RangeInclusive<u8> {
    let g = usize::from(group).clamp(1, NUM_FAP_GROUPS);
    let start = |k: usize| GROUP_START.get(k).map_or(0, |&s| s as u8);
    (start(g - 1) + 1)..=start(g)
}

/// Left/right FAP pairs (left, right) that visage's `interpolateLR` copies (§1.8).
pub const LEFT_RIGHT_PAIRS: [(u8, u8); 23] = [
    (6, 7),
    (8, 9),
    (10, 11),
    (12, 13),
    (19, 20),
    (21, 22),
    (23, 24),
    (25, 26),
    (27, 28),
    (29, 30),
    (31, 32),
    (33, 34),
    (35, 36),
    (37, 38),
    (39, 40),
    (41, 42),
    (53, 54),
    (55, 56),
    (57, 58),
    (59, 60),
    (61, 62),
    (65, 66),
    (67, 68),
];

/// The FAP mirrored left/right, if it has a twin.
pub fn mirror_fap(number: u8) -> Option<u8> {
    LEFT_RIGHT_PAIRS.iter().find_map(|&(l, r)| {
        if l == number {
            Some(r)
        } else if r == number {
            Some(l)
        } else {
            None
        }
    })
}

/// One MPEG-4 feature point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FeaturePointInfo {
    /// Label.
    pub id: FeaturePointId,
    /// Location on the face (paraphrase of 14496-2 Annex C).
    pub description: &'static str,
}

/// The 84 feature points in `featurePointsCoord` order.
pub static FEATURE_POINTS: [FeaturePointInfo; NUM_FEATURE_POINTS] = [
    FeaturePointInfo { id: fp(2, 1), description: "bottom of the chin" },
    FeaturePointInfo { id: fp(2, 2), description: "middle of inner upper lip contour" },
    FeaturePointInfo { id: fp(2, 3), description: "middle of inner lower lip contour" },
    FeaturePointInfo { id: fp(2, 4), description: "left corner of inner lip contour" },
    FeaturePointInfo { id: fp(2, 5), description: "right corner of inner lip contour" },
    FeaturePointInfo { id: fp(2, 6), description: "midpoint 2.2–2.4, inner upper lip" },
    FeaturePointInfo { id: fp(2, 7), description: "midpoint 2.2–2.5, inner upper lip" },
    FeaturePointInfo { id: fp(2, 8), description: "midpoint 2.3–2.4, inner lower lip" },
    FeaturePointInfo { id: fp(2, 9), description: "midpoint 2.3–2.5, inner lower lip" },
    FeaturePointInfo { id: fp(2, 10), description: "chin boss" },
    FeaturePointInfo { id: fp(2, 11), description: "chin left corner" },
    FeaturePointInfo { id: fp(2, 12), description: "chin right corner" },
    FeaturePointInfo { id: fp(2, 13), description: "left corner of jaw bone" },
    FeaturePointInfo { id: fp(2, 14), description: "right corner of jaw bone" },
    FeaturePointInfo { id: fp(3, 1), description: "centre of upper inner left eyelid" },
    FeaturePointInfo { id: fp(3, 2), description: "centre of upper inner right eyelid" },
    FeaturePointInfo { id: fp(3, 3), description: "centre of lower inner left eyelid" },
    FeaturePointInfo { id: fp(3, 4), description: "centre of lower inner right eyelid" },
    FeaturePointInfo { id: fp(3, 5), description: "centre of left pupil" },
    FeaturePointInfo { id: fp(3, 6), description: "centre of right pupil" },
    FeaturePointInfo { id: fp(3, 7), description: "outer corner of left eye" },
    FeaturePointInfo { id: fp(3, 8), description: "outer corner of right eye" },
    FeaturePointInfo { id: fp(3, 9), description: "centre of lower outer left eyelid" },
    FeaturePointInfo { id: fp(3, 10), description: "centre of lower outer right eyelid" },
    FeaturePointInfo { id: fp(3, 11), description: "inner corner of left eye" },
    FeaturePointInfo { id: fp(3, 12), description: "inner corner of right eye" },
    FeaturePointInfo { id: fp(3, 13), description: "centre of upper outer left eyelid" },
    FeaturePointInfo { id: fp(3, 14), description: "centre of upper outer right eyelid" },
    FeaturePointInfo { id: fp(4, 1), description: "inner corner of left eyebrow" },
    FeaturePointInfo { id: fp(4, 2), description: "inner corner of right eyebrow" },
    FeaturePointInfo { id: fp(4, 3), description: "uppermost point of left eyebrow" },
    FeaturePointInfo { id: fp(4, 4), description: "uppermost point of right eyebrow" },
    FeaturePointInfo { id: fp(4, 5), description: "outer corner of left eyebrow" },
    FeaturePointInfo { id: fp(4, 6), description: "outer corner of right eyebrow" },
    FeaturePointInfo { id: fp(5, 1), description: "centre of left cheek" },
    FeaturePointInfo { id: fp(5, 2), description: "centre of right cheek" },
    FeaturePointInfo { id: fp(5, 3), description: "left cheek bone" },
    FeaturePointInfo { id: fp(5, 4), description: "right cheek bone" },
    FeaturePointInfo { id: fp(6, 1), description: "tip of tongue" },
    FeaturePointInfo { id: fp(6, 2), description: "centre of tongue body" },
    FeaturePointInfo { id: fp(6, 3), description: "left border of tongue" },
    FeaturePointInfo { id: fp(6, 4), description: "right border of tongue" },
    FeaturePointInfo { id: fp(7, 1), description: "top of spine (centre of head rotation)" },
    FeaturePointInfo { id: fp(8, 1), description: "middle of outer upper lip contour" },
    FeaturePointInfo { id: fp(8, 2), description: "middle of outer lower lip contour" },
    FeaturePointInfo { id: fp(8, 3), description: "left corner of outer lip contour" },
    FeaturePointInfo { id: fp(8, 4), description: "right corner of outer lip contour" },
    FeaturePointInfo { id: fp(8, 5), description: "midpoint 8.3–8.1, outer upper lip" },
    FeaturePointInfo { id: fp(8, 6), description: "midpoint 8.4–8.1, outer upper lip" },
    FeaturePointInfo { id: fp(8, 7), description: "midpoint 8.3–8.2, outer lower lip" },
    FeaturePointInfo { id: fp(8, 8), description: "midpoint 8.4–8.2, outer lower lip" },
    FeaturePointInfo { id: fp(8, 9), description: "right high point of Cupid's bow" },
    FeaturePointInfo { id: fp(8, 10), description: "left high point of Cupid's bow" },
    FeaturePointInfo { id: fp(9, 1), description: "left nostril border" },
    FeaturePointInfo { id: fp(9, 2), description: "right nostril border" },
    FeaturePointInfo { id: fp(9, 3), description: "nose tip" },
    FeaturePointInfo { id: fp(9, 4), description: "bottom right edge of nose" },
    FeaturePointInfo { id: fp(9, 5), description: "bottom left edge of nose" },
    FeaturePointInfo { id: fp(9, 6), description: "right upper edge of nose bone" },
    FeaturePointInfo { id: fp(9, 7), description: "left upper edge of nose bone" },
    FeaturePointInfo { id: fp(9, 8), description: "top of upper teeth" },
    FeaturePointInfo { id: fp(9, 9), description: "bottom of lower teeth" },
    FeaturePointInfo { id: fp(9, 10), description: "bottom of upper teeth" },
    FeaturePointInfo {
        id: fp(9, 11),
        description: "top of lower teeth (tongue tip 6.1 rests here in the neutral face [V])",
    },
    FeaturePointInfo { id: fp(9, 12), description: "middle lower edge of nose bone (nose bump)" },
    FeaturePointInfo { id: fp(9, 13), description: "left lower edge of nose bone" },
    FeaturePointInfo { id: fp(9, 14), description: "right lower edge of nose bone" },
    FeaturePointInfo { id: fp(9, 15), description: "bottom middle edge of nose" },
    FeaturePointInfo { id: fp(10, 1), description: "top of left ear *(uncertain wording)*" },
    FeaturePointInfo { id: fp(10, 2), description: "top of right ear *(uncertain)*" },
    FeaturePointInfo { id: fp(10, 3), description: "back of left ear *(uncertain)*" },
    FeaturePointInfo { id: fp(10, 4), description: "back of right ear *(uncertain)*" },
    FeaturePointInfo { id: fp(10, 5), description: "bottom of left ear lobe *(uncertain)*" },
    FeaturePointInfo { id: fp(10, 6), description: "bottom of right ear lobe *(uncertain)*" },
    FeaturePointInfo { id: fp(10, 7), description: "lower contact point between left lobe and face" },
    FeaturePointInfo { id: fp(10, 8), description: "lower contact point between right lobe and face" },
    FeaturePointInfo { id: fp(10, 9), description: "upper contact point between left ear and face" },
    FeaturePointInfo { id: fp(10, 10), description: "upper contact point between right ear and face" },
    FeaturePointInfo { id: fp(11, 1), description: "middle border between hair and forehead" },
    FeaturePointInfo { id: fp(11, 2), description: "right border between hair and forehead" },
    FeaturePointInfo { id: fp(11, 3), description: "left border between hair and forehead" },
    FeaturePointInfo { id: fp(11, 4), description: "top of skull" },
    FeaturePointInfo { id: fp(11, 5), description: "hair thickness over 11.4" },
    FeaturePointInfo { id: fp(11, 6), description: "back of skull" },
];

/// The mirror image of a feature point (left <-> right), if it has one.
///
/// Left/right points alternate in the standard numbering except for a few groups; the
/// pairs below are read off the descriptions in `FEATURE_POINTS`.
pub fn mirror_feature_point(id: FeaturePointId) -> Option<FeaturePointId> {
    const PAIRS: [(FeaturePointId, FeaturePointId); 36] = [
        (fp(2, 4), fp(2, 5)),
        (fp(2, 6), fp(2, 7)),
        (fp(2, 8), fp(2, 9)),
        (fp(2, 11), fp(2, 12)),
        (fp(2, 13), fp(2, 14)),
        (fp(3, 1), fp(3, 2)),
        (fp(3, 3), fp(3, 4)),
        (fp(3, 5), fp(3, 6)),
        (fp(3, 7), fp(3, 8)),
        (fp(3, 9), fp(3, 10)),
        (fp(3, 11), fp(3, 12)),
        (fp(3, 13), fp(3, 14)),
        (fp(4, 1), fp(4, 2)),
        (fp(4, 3), fp(4, 4)),
        (fp(4, 5), fp(4, 6)),
        (fp(5, 1), fp(5, 2)),
        (fp(5, 3), fp(5, 4)),
        (fp(6, 3), fp(6, 4)),
        (fp(8, 3), fp(8, 4)),
        (fp(8, 5), fp(8, 6)),
        (fp(8, 7), fp(8, 8)),
        (fp(8, 9), fp(8, 10)),
        (fp(9, 1), fp(9, 2)),
        (fp(9, 4), fp(9, 5)),
        (fp(9, 6), fp(9, 7)),
        (fp(9, 13), fp(9, 14)),
        (fp(10, 1), fp(10, 2)),
        (fp(10, 3), fp(10, 4)),
        (fp(10, 5), fp(10, 6)),
        (fp(10, 7), fp(10, 8)),
        (fp(10, 9), fp(10, 10)),
        (fp(11, 2), fp(11, 3)),
        (fp(2, 2), fp(2, 2)),
        (fp(2, 3), fp(2, 3)),
        (fp(8, 1), fp(8, 1)),
        (fp(8, 2), fp(8, 2)),
    ];
    PAIRS.iter().find_map(|&(a, b)| {
        if a == id {
            Some(b)
        } else if b == id {
            Some(a)
        } else {
            None
        }
    })
}

/// Viseme names 0..=14 (§5).
pub const VISEME_NAMES: [&str; NUM_VISEMES] =
    ["sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS", "nn", "RR", "aa", "E", "ih", "oh", "ou"];
/// Example phonemes of each viseme (§5).
pub const VISEME_PHONEMES: [&str; NUM_VISEMES] =
    ["none", "p b m", "f v", "T D", "t d", "k g", "tS dZ S", "s z", "n l", "r", "A:", "e", "I", "Q", "U"];
/// Expression names 0..=6 (§5).
pub const EXPRESSION_NAMES: [&str; NUM_EXPRESSIONS] =
    ["neutral", "joy", "sadness", "anger", "fear", "disgust", "surprise"];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_rows_are_in_order_and_consistent() {
        for (i, f) in FAPS.iter().enumerate() {
            assert_eq!(usize::from(f.number), i + 1);
            let g = usize::from(f.group);
            assert!(i >= GROUP_START[g - 1] && i < GROUP_START[g], "FAP {} group {}", f.number, g);
            assert!(f.qp >= 1);
        }
        assert_eq!(fap(3).map(|f| f.qp), Some(4));
        assert_eq!(fap(48).map(|f| f.qp), Some(170));
        assert_eq!(fap(47).map(|f| f.qp), Some(512));
        assert_eq!(fap(63).map(|f| f.default_i_range), Some(680));
        assert_eq!(fap_by_name("thrust_r_eyebal").map(|f| f.number), Some(28));
        assert_eq!(fap_by_bifs_name("stretch_l_cornerlip").map(|f| f.number), Some(53));
        assert_eq!(fap_by_name("stretch_l_cornerlip").map(|f| f.number), Some(6));
    }

    #[test]
    fn feature_point_slots_round_trip() {
        for (slot, info) in FEATURE_POINTS.iter().enumerate() {
            assert_eq!(info.id.slot(), Some(slot), "{}", info.id);
            assert_eq!(FeaturePointId::parse(&info.id.to_string()), Some(info.id));
        }
        assert_eq!(fp(2, 1).slot(), Some(0));
        assert_eq!(fp(3, 1).slot(), Some(14));
        assert_eq!(fp(9, 15).slot(), Some(67));
        assert_eq!(fp(11, 6).slot(), Some(83));
        assert_eq!(fp(2, 15).slot(), None);
        assert_eq!(fp(1, 1).slot(), None);
    }

    #[test]
    fn every_fap_feature_point_exists_and_mirrors_are_symmetric() {
        for f in FAPS.iter() {
            if let Some(p) = f.feature_point {
                assert!(p.slot().is_some(), "FAP {} point {}", f.number, p);
            }
        }
        for &(l, r) in LEFT_RIGHT_PAIRS.iter() {
            assert_eq!(mirror_fap(l), Some(r));
            assert_eq!(fap(l).map(|f| f.unit), fap(r).map(|f| f.unit));
        }
        for info in FEATURE_POINTS.iter() {
            if let Some(m) = mirror_feature_point(info.id) {
                assert_eq!(mirror_feature_point(m), Some(info.id));
            }
        }
    }
}
