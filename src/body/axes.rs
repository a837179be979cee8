//! BAPs 1..=186 to joints: the joint each BAP drives and its rotation normal (or translation
//! axis) in the two conventions of `shared/spec/bap-semantics.md` §2-3: visage (VH signed axes,
//! the default) and Greta (plain X/Y/Z slots). One line per BAP, generated from the spec's §3
//! table (columns "joint", "VH axis", "axis").

/// A rotation normal (right-hand rule) or a translation direction, in the joint's frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// Rotation about +X.
    PosX,
    /// Rotation about -X.
    NegX,
    /// Rotation about +Y.
    PosY,
    /// Rotation about -Y.
    NegY,
    /// Rotation about +Z.
    PosZ,
    /// Rotation about -Z.
    NegZ,
    /// Translation along +X (mm).
    MoveX,
    /// Translation along +Y (mm).
    MoveY,
    /// Translation along +Z (mm).
    MoveZ,
}

impl Axis {
    /// The unit vector, and whether it is a translation.
    pub fn vector(self) -> ([f32; 3], bool) {
        match self {
            Axis::PosX => ([1.0, 0.0, 0.0], false),
            Axis::NegX => ([-1.0, 0.0, 0.0], false),
            Axis::PosY => ([0.0, 1.0, 0.0], false),
            Axis::NegY => ([0.0, -1.0, 0.0], false),
            Axis::PosZ => ([0.0, 0.0, 1.0], false),
            Axis::NegZ => ([0.0, 0.0, -1.0], false),
            Axis::MoveX => ([1.0, 0.0, 0.0], true),
            Axis::MoveY => ([0.0, 1.0, 0.0], true),
            Axis::MoveZ => ([0.0, 0.0, 1.0], true),
        }
    }

    /// The slot 0/1/2 (X/Y/Z) the axis lies on.
    pub fn slot(self) -> usize {
        match self {
            Axis::PosX | Axis::NegX | Axis::MoveX => 0,
            Axis::PosY | Axis::NegY | Axis::MoveY => 1,
            Axis::PosZ | Axis::NegZ | Axis::MoveZ => 2,
        }
    }
}

/// One row: BAP number, H-Anim joint, axis in each convention.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BapAxis {
    /// BAP 1..=186.
    pub bap: u16,
    /// H-Anim 1.1 joint name.
    pub joint: &'static str,
    /// visage|SDK `BAPRotationAxis` (VH): signed normal.
    pub visage: Axis,
    /// Greta `JointType` slot: +X/+Y/+Z.
    pub greta: Axis,
}

/// Look BAP `n` up (1..=186; extension BAPs have no joint).
pub fn bap_axis(n: u16) -> Option<&'static BapAxis> {
    BAP_AXES.get(usize::from(n).checked_sub(1)?)
}

#[rustfmt::skip]
/// BAPs 1..=186; `BAP_AXES[n - 1]` is BAP n.
pub static BAP_AXES: [BapAxis; 186] = [
    BapAxis { bap: 1, joint: "sacroiliac", visage: Axis::NegX, greta: Axis::PosX }, // sacroiliac_tilt
    BapAxis { bap: 2, joint: "sacroiliac", visage: Axis::PosY, greta: Axis::PosY }, // sacroiliac_torsion
    BapAxis { bap: 3, joint: "sacroiliac", visage: Axis::PosZ, greta: Axis::PosZ }, // sacroiliac_roll
    BapAxis { bap: 4, joint: "l_hip", visage: Axis::NegX, greta: Axis::PosX }, // l_hip_flexion
    BapAxis { bap: 5, joint: "r_hip", visage: Axis::NegX, greta: Axis::PosX }, // r_hip_flexion
    BapAxis { bap: 6, joint: "l_hip", visage: Axis::PosZ, greta: Axis::PosZ }, // l_hip_abduct
    BapAxis { bap: 7, joint: "r_hip", visage: Axis::PosZ, greta: Axis::PosZ }, // r_hip_abduct
    BapAxis { bap: 8, joint: "l_hip", visage: Axis::NegY, greta: Axis::PosY }, // l_hip_twisting
    BapAxis { bap: 9, joint: "r_hip", visage: Axis::NegY, greta: Axis::PosY }, // r_hip_twisting
    BapAxis { bap: 10, joint: "l_knee", visage: Axis::NegX, greta: Axis::PosX }, // l_knee_flexion
    BapAxis { bap: 11, joint: "r_knee", visage: Axis::NegX, greta: Axis::PosX }, // r_knee_flexion
    BapAxis { bap: 12, joint: "l_knee", visage: Axis::NegY, greta: Axis::PosY }, // l_knee_twisting
    BapAxis { bap: 13, joint: "r_knee", visage: Axis::NegY, greta: Axis::PosY }, // r_knee_twisting
    BapAxis { bap: 14, joint: "l_ankle", visage: Axis::NegX, greta: Axis::PosX }, // l_ankle_flexion
    BapAxis { bap: 15, joint: "r_ankle", visage: Axis::NegX, greta: Axis::PosX }, // r_ankle_flexion
    BapAxis { bap: 16, joint: "l_ankle", visage: Axis::NegY, greta: Axis::PosY }, // l_ankle_twisting
    BapAxis { bap: 17, joint: "r_ankle", visage: Axis::NegY, greta: Axis::PosY }, // r_ankle_twisting
    BapAxis { bap: 18, joint: "l_subtalar", visage: Axis::PosZ, greta: Axis::PosZ }, // l_subtalar_flexion
    BapAxis { bap: 19, joint: "r_subtalar", visage: Axis::PosZ, greta: Axis::PosZ }, // r_subtalar_flexion
    BapAxis { bap: 20, joint: "l_midtarsal", visage: Axis::PosZ, greta: Axis::PosZ }, // l_midtarsal_twisting
    BapAxis { bap: 21, joint: "r_midtarsal", visage: Axis::PosZ, greta: Axis::PosZ }, // r_midtarsal_twisting
    BapAxis { bap: 22, joint: "l_metatarsal", visage: Axis::NegX, greta: Axis::PosX }, // l_metatarsal_flexion
    BapAxis { bap: 23, joint: "r_metatarsal", visage: Axis::NegX, greta: Axis::PosX }, // r_metatarsal_flexion
    BapAxis { bap: 24, joint: "l_sternoclavicular", visage: Axis::PosZ, greta: Axis::PosZ }, // l_sternoclavicular_abduct
    BapAxis { bap: 25, joint: "r_sternoclavicular", visage: Axis::PosZ, greta: Axis::PosZ }, // r_sternoclavicular_abduct
    BapAxis { bap: 26, joint: "l_sternoclavicular", visage: Axis::PosY, greta: Axis::PosY }, // l_sternoclavicular_rotate
    BapAxis { bap: 27, joint: "r_sternoclavicular", visage: Axis::PosY, greta: Axis::PosY }, // r_sternoclavicular_rotate
    BapAxis { bap: 28, joint: "l_acromioclavicular", visage: Axis::PosZ, greta: Axis::PosZ }, // l_acromioclavicular_abduct
    BapAxis { bap: 29, joint: "r_acromioclavicular", visage: Axis::PosZ, greta: Axis::PosZ }, // r_acromioclavicular_abduct
    BapAxis { bap: 30, joint: "l_acromioclavicular", visage: Axis::PosY, greta: Axis::PosY }, // l_acromioclavicular_rotate
    BapAxis { bap: 31, joint: "r_acromioclavicular", visage: Axis::PosY, greta: Axis::PosY }, // r_acromioclavicular_rotate
    BapAxis { bap: 32, joint: "l_shoulder", visage: Axis::NegX, greta: Axis::PosX }, // l_shoulder_flexion
    BapAxis { bap: 33, joint: "r_shoulder", visage: Axis::NegX, greta: Axis::PosX }, // r_shoulder_flexion
    BapAxis { bap: 34, joint: "l_shoulder", visage: Axis::PosZ, greta: Axis::PosZ }, // l_shoulder_abduct
    BapAxis { bap: 35, joint: "r_shoulder", visage: Axis::PosZ, greta: Axis::PosZ }, // r_shoulder_abduct
    BapAxis { bap: 36, joint: "l_shoulder", visage: Axis::NegY, greta: Axis::PosY }, // l_shoulder_twisting
    BapAxis { bap: 37, joint: "r_shoulder", visage: Axis::NegY, greta: Axis::PosY }, // r_shoulder_twisting
    BapAxis { bap: 38, joint: "l_elbow", visage: Axis::NegX, greta: Axis::PosX }, // l_elbow_flexion
    BapAxis { bap: 39, joint: "r_elbow", visage: Axis::NegX, greta: Axis::PosX }, // r_elbow_flexion
    BapAxis { bap: 40, joint: "l_elbow", visage: Axis::NegY, greta: Axis::PosY }, // l_elbow_twisting
    BapAxis { bap: 41, joint: "r_elbow", visage: Axis::NegY, greta: Axis::PosY }, // r_elbow_twisting
    BapAxis { bap: 42, joint: "l_wrist", visage: Axis::NegZ, greta: Axis::PosZ }, // l_wrist_flexion
    BapAxis { bap: 43, joint: "r_wrist", visage: Axis::NegZ, greta: Axis::PosZ }, // r_wrist_flexion
    BapAxis { bap: 44, joint: "l_wrist", visage: Axis::NegX, greta: Axis::PosX }, // l_wrist_pivot
    BapAxis { bap: 45, joint: "r_wrist", visage: Axis::NegX, greta: Axis::PosX }, // r_wrist_pivot
    BapAxis { bap: 46, joint: "l_wrist", visage: Axis::NegY, greta: Axis::PosY }, // l_wrist_twisting
    BapAxis { bap: 47, joint: "r_wrist", visage: Axis::NegY, greta: Axis::PosY }, // r_wrist_twisting
    BapAxis { bap: 48, joint: "skullbase", visage: Axis::PosZ, greta: Axis::PosZ }, // skullbase_roll
    BapAxis { bap: 49, joint: "skullbase", visage: Axis::PosY, greta: Axis::PosY }, // skullbase_torsion
    BapAxis { bap: 50, joint: "skullbase", visage: Axis::NegX, greta: Axis::PosX }, // skullbase_tilt
    BapAxis { bap: 51, joint: "vc1", visage: Axis::PosZ, greta: Axis::PosZ }, // vc1_roll
    BapAxis { bap: 52, joint: "vc1", visage: Axis::PosY, greta: Axis::PosY }, // vc1_torsion
    BapAxis { bap: 53, joint: "vc1", visage: Axis::NegX, greta: Axis::PosX }, // vc1_tilt
    BapAxis { bap: 54, joint: "vc2", visage: Axis::PosZ, greta: Axis::PosZ }, // vc2_roll
    BapAxis { bap: 55, joint: "vc2", visage: Axis::PosY, greta: Axis::PosY }, // vc2_torsion
    BapAxis { bap: 56, joint: "vc2", visage: Axis::NegX, greta: Axis::PosX }, // vc2_tilt
    BapAxis { bap: 57, joint: "vc3", visage: Axis::PosZ, greta: Axis::PosZ }, // vc3_roll
    BapAxis { bap: 58, joint: "vc3", visage: Axis::PosY, greta: Axis::PosY }, // vc3_torsion
    BapAxis { bap: 59, joint: "vc3", visage: Axis::NegX, greta: Axis::PosX }, // vc3_tilt
    BapAxis { bap: 60, joint: "vc4", visage: Axis::PosZ, greta: Axis::PosZ }, // vc4_roll
    BapAxis { bap: 61, joint: "vc4", visage: Axis::PosY, greta: Axis::PosY }, // vc4_torsion
    BapAxis { bap: 62, joint: "vc4", visage: Axis::NegX, greta: Axis::PosX }, // vc4_tilt
    BapAxis { bap: 63, joint: "vc5", visage: Axis::PosZ, greta: Axis::PosZ }, // vc5_roll
    BapAxis { bap: 64, joint: "vc5", visage: Axis::PosY, greta: Axis::PosY }, // vc5_torsion
    BapAxis { bap: 65, joint: "vc5", visage: Axis::NegX, greta: Axis::PosX }, // vc5_tilt
    BapAxis { bap: 66, joint: "vc6", visage: Axis::PosZ, greta: Axis::PosZ }, // vc6_roll
    BapAxis { bap: 67, joint: "vc6", visage: Axis::PosY, greta: Axis::PosY }, // vc6_torsion
    BapAxis { bap: 68, joint: "vc6", visage: Axis::NegX, greta: Axis::PosX }, // vc6_tilt
    BapAxis { bap: 69, joint: "vc7", visage: Axis::PosZ, greta: Axis::PosZ }, // vc7_roll
    BapAxis { bap: 70, joint: "vc7", visage: Axis::PosY, greta: Axis::PosY }, // vc7_torsion
    BapAxis { bap: 71, joint: "vc7", visage: Axis::NegX, greta: Axis::PosX }, // vc7_tilt
    BapAxis { bap: 72, joint: "vt1", visage: Axis::PosZ, greta: Axis::PosZ }, // vt1_roll
    BapAxis { bap: 73, joint: "vt1", visage: Axis::PosY, greta: Axis::PosY }, // vt1_torsion
    BapAxis { bap: 74, joint: "vt1", visage: Axis::NegX, greta: Axis::PosX }, // vt1_tilt
    BapAxis { bap: 75, joint: "vt2", visage: Axis::PosZ, greta: Axis::PosZ }, // vt2_roll
    BapAxis { bap: 76, joint: "vt2", visage: Axis::PosY, greta: Axis::PosY }, // vt2_torsion
    BapAxis { bap: 77, joint: "vt2", visage: Axis::NegX, greta: Axis::PosX }, // vt2_tilt
    BapAxis { bap: 78, joint: "vt3", visage: Axis::PosZ, greta: Axis::PosZ }, // vt3_roll
    BapAxis { bap: 79, joint: "vt3", visage: Axis::PosY, greta: Axis::PosY }, // vt3_torsion
    BapAxis { bap: 80, joint: "vt3", visage: Axis::NegX, greta: Axis::PosX }, // vt3_tilt
    BapAxis { bap: 81, joint: "vt4", visage: Axis::PosZ, greta: Axis::PosZ }, // vt4_roll
    BapAxis { bap: 82, joint: "vt4", visage: Axis::PosY, greta: Axis::PosY }, // vt4_torsion
    BapAxis { bap: 83, joint: "vt4", visage: Axis::NegX, greta: Axis::PosX }, // vt4_tilt
    BapAxis { bap: 84, joint: "vt5", visage: Axis::PosZ, greta: Axis::PosZ }, // vt5_roll
    BapAxis { bap: 85, joint: "vt5", visage: Axis::PosY, greta: Axis::PosY }, // vt5_torsion
    BapAxis { bap: 86, joint: "vt5", visage: Axis::NegX, greta: Axis::PosX }, // vt5_tilt
    BapAxis { bap: 87, joint: "vt6", visage: Axis::PosZ, greta: Axis::PosZ }, // vt6_roll
    BapAxis { bap: 88, joint: "vt6", visage: Axis::PosY, greta: Axis::PosY }, // vt6_torsion
    BapAxis { bap: 89, joint: "vt6", visage: Axis::NegX, greta: Axis::PosX }, // vt6_tilt
    BapAxis { bap: 90, joint: "vt7", visage: Axis::PosZ, greta: Axis::PosZ }, // vt7_roll
    BapAxis { bap: 91, joint: "vt7", visage: Axis::PosY, greta: Axis::PosY }, // vt7_torsion
    BapAxis { bap: 92, joint: "vt7", visage: Axis::NegX, greta: Axis::PosX }, // vt7_tilt
    BapAxis { bap: 93, joint: "vt8", visage: Axis::PosZ, greta: Axis::PosZ }, // vt8_roll
    BapAxis { bap: 94, joint: "vt8", visage: Axis::PosY, greta: Axis::PosY }, // vt8_torsion
    BapAxis { bap: 95, joint: "vt8", visage: Axis::NegX, greta: Axis::PosX }, // vt8_tilt
    BapAxis { bap: 96, joint: "vt9", visage: Axis::PosZ, greta: Axis::PosZ }, // vt9_roll
    BapAxis { bap: 97, joint: "vt9", visage: Axis::PosY, greta: Axis::PosY }, // vt9_torsion
    BapAxis { bap: 98, joint: "vt9", visage: Axis::NegX, greta: Axis::PosX }, // vt9_tilt
    BapAxis { bap: 99, joint: "vt10", visage: Axis::PosZ, greta: Axis::PosZ }, // vt10_roll
    BapAxis { bap: 100, joint: "vt10", visage: Axis::PosY, greta: Axis::PosY }, // vt10_torsion
    BapAxis { bap: 101, joint: "vt10", visage: Axis::NegX, greta: Axis::PosX }, // vt10_tilt
    BapAxis { bap: 102, joint: "vt11", visage: Axis::PosZ, greta: Axis::PosZ }, // vt11_roll
    BapAxis { bap: 103, joint: "vt11", visage: Axis::PosY, greta: Axis::PosY }, // vt11_torsion
    BapAxis { bap: 104, joint: "vt11", visage: Axis::NegX, greta: Axis::PosX }, // vt11_tilt
    BapAxis { bap: 105, joint: "vt12", visage: Axis::PosZ, greta: Axis::PosZ }, // vt12_roll
    BapAxis { bap: 106, joint: "vt12", visage: Axis::PosY, greta: Axis::PosY }, // vt12_torsion
    BapAxis { bap: 107, joint: "vt12", visage: Axis::NegX, greta: Axis::PosX }, // vt12_tilt
    BapAxis { bap: 108, joint: "vl1", visage: Axis::PosZ, greta: Axis::PosZ }, // vl1_roll
    BapAxis { bap: 109, joint: "vl1", visage: Axis::PosY, greta: Axis::PosY }, // vl1_torsion
    BapAxis { bap: 110, joint: "vl1", visage: Axis::NegX, greta: Axis::PosX }, // vl1_tilt
    BapAxis { bap: 111, joint: "vl2", visage: Axis::PosZ, greta: Axis::PosZ }, // vl2_roll
    BapAxis { bap: 112, joint: "vl2", visage: Axis::PosY, greta: Axis::PosY }, // vl2_torsion
    BapAxis { bap: 113, joint: "vl2", visage: Axis::NegX, greta: Axis::PosX }, // vl2_tilt
    BapAxis { bap: 114, joint: "vl3", visage: Axis::PosZ, greta: Axis::PosZ }, // vl3_roll
    BapAxis { bap: 115, joint: "vl3", visage: Axis::PosY, greta: Axis::PosY }, // vl3_torsion
    BapAxis { bap: 116, joint: "vl3", visage: Axis::NegX, greta: Axis::PosX }, // vl3_tilt
    BapAxis { bap: 117, joint: "vl4", visage: Axis::PosZ, greta: Axis::PosZ }, // vl4_roll
    BapAxis { bap: 118, joint: "vl4", visage: Axis::PosY, greta: Axis::PosY }, // vl4_torsion
    BapAxis { bap: 119, joint: "vl4", visage: Axis::NegX, greta: Axis::PosX }, // vl4_tilt
    BapAxis { bap: 120, joint: "vl5", visage: Axis::PosZ, greta: Axis::PosZ }, // vl5_roll
    BapAxis { bap: 121, joint: "vl5", visage: Axis::PosY, greta: Axis::PosY }, // vl5_torsion
    BapAxis { bap: 122, joint: "vl5", visage: Axis::NegX, greta: Axis::PosX }, // vl5_tilt
    BapAxis { bap: 123, joint: "l_pinky0", visage: Axis::NegX, greta: Axis::PosZ }, // l_pinky0_flexion
    BapAxis { bap: 124, joint: "r_pinky0", visage: Axis::NegX, greta: Axis::PosZ }, // r_pinky0_flexion
    BapAxis { bap: 125, joint: "l_pinky1", visage: Axis::NegX, greta: Axis::PosZ }, // l_pinky1_flexion
    BapAxis { bap: 126, joint: "r_pinky1", visage: Axis::NegX, greta: Axis::PosZ }, // r_pinky1_flexion
    BapAxis { bap: 127, joint: "l_pinky1", visage: Axis::PosZ, greta: Axis::PosX }, // l_pinky1_pivot
    BapAxis { bap: 128, joint: "r_pinky1", visage: Axis::PosZ, greta: Axis::PosX }, // r_pinky1_pivot
    BapAxis { bap: 129, joint: "l_pinky1", visage: Axis::NegY, greta: Axis::PosY }, // l_pinky1_twisting
    BapAxis { bap: 130, joint: "r_pinky1", visage: Axis::NegY, greta: Axis::PosY }, // r_pinky1_twisting
    BapAxis { bap: 131, joint: "l_pinky2", visage: Axis::NegX, greta: Axis::PosZ }, // l_pinky2_flexion
    BapAxis { bap: 132, joint: "r_pinky2", visage: Axis::NegX, greta: Axis::PosZ }, // r_pinky2_flexion
    BapAxis { bap: 133, joint: "l_pinky3", visage: Axis::NegX, greta: Axis::PosZ }, // l_pinky3_flexion
    BapAxis { bap: 134, joint: "r_pinky3", visage: Axis::NegX, greta: Axis::PosZ }, // r_pinky3_flexion
    BapAxis { bap: 135, joint: "l_ring0", visage: Axis::NegX, greta: Axis::PosZ }, // l_ring0_flexion
    BapAxis { bap: 136, joint: "r_ring0", visage: Axis::NegX, greta: Axis::PosZ }, // r_ring0_flexion
    BapAxis { bap: 137, joint: "l_ring1", visage: Axis::NegX, greta: Axis::PosZ }, // l_ring1_flexion
    BapAxis { bap: 138, joint: "r_ring1", visage: Axis::NegX, greta: Axis::PosZ }, // r_ring1_flexion
    BapAxis { bap: 139, joint: "l_ring1", visage: Axis::PosZ, greta: Axis::PosX }, // l_ring1_pivot
    BapAxis { bap: 140, joint: "r_ring1", visage: Axis::PosZ, greta: Axis::PosX }, // r_ring1_pivot
    BapAxis { bap: 141, joint: "l_ring1", visage: Axis::NegY, greta: Axis::PosY }, // l_ring1_twisting
    BapAxis { bap: 142, joint: "r_ring1", visage: Axis::NegY, greta: Axis::PosY }, // r_ring1_twisting
    BapAxis { bap: 143, joint: "l_ring2", visage: Axis::NegX, greta: Axis::PosZ }, // l_ring2_flexion
    BapAxis { bap: 144, joint: "r_ring2", visage: Axis::NegX, greta: Axis::PosZ }, // r_ring2_flexion
    BapAxis { bap: 145, joint: "l_ring3", visage: Axis::NegX, greta: Axis::PosZ }, // l_ring3_flexion
    BapAxis { bap: 146, joint: "r_ring3", visage: Axis::NegX, greta: Axis::PosZ }, // r_ring3_flexion
    BapAxis { bap: 147, joint: "l_middle0", visage: Axis::NegX, greta: Axis::PosZ }, // l_middle0_flexion
    BapAxis { bap: 148, joint: "r_middle0", visage: Axis::NegX, greta: Axis::PosZ }, // r_middle0_flexion
    BapAxis { bap: 149, joint: "l_middle1", visage: Axis::NegX, greta: Axis::PosZ }, // l_middle1_flexion
    BapAxis { bap: 150, joint: "r_middle1", visage: Axis::NegX, greta: Axis::PosZ }, // r_middle1_flexion
    BapAxis { bap: 151, joint: "l_middle1", visage: Axis::PosZ, greta: Axis::PosX }, // l_middle1_pivot
    BapAxis { bap: 152, joint: "r_middle1", visage: Axis::PosZ, greta: Axis::PosX }, // r_middle1_pivot
    BapAxis { bap: 153, joint: "l_middle1", visage: Axis::NegY, greta: Axis::PosY }, // l_middle1_twisting
    BapAxis { bap: 154, joint: "r_middle1", visage: Axis::NegY, greta: Axis::PosY }, // r_middle1_twisting
    BapAxis { bap: 155, joint: "l_middle2", visage: Axis::NegX, greta: Axis::PosZ }, // l_middle2_flexion
    BapAxis { bap: 156, joint: "r_middle2", visage: Axis::NegX, greta: Axis::PosZ }, // r_middle2_flexion
    BapAxis { bap: 157, joint: "l_middle3", visage: Axis::NegX, greta: Axis::PosZ }, // l_middle3_flexion
    BapAxis { bap: 158, joint: "r_middle3", visage: Axis::NegX, greta: Axis::PosZ }, // r_middle3_flexion
    BapAxis { bap: 159, joint: "l_index0", visage: Axis::NegX, greta: Axis::PosZ }, // l_index0_flexion
    BapAxis { bap: 160, joint: "r_index0", visage: Axis::NegX, greta: Axis::PosZ }, // r_index0_flexion
    BapAxis { bap: 161, joint: "l_index1", visage: Axis::NegX, greta: Axis::PosZ }, // l_index1_flexion
    BapAxis { bap: 162, joint: "r_index1", visage: Axis::NegX, greta: Axis::PosZ }, // r_index1_flexion
    BapAxis { bap: 163, joint: "l_index1", visage: Axis::PosZ, greta: Axis::PosX }, // l_index1_pivot
    BapAxis { bap: 164, joint: "r_index1", visage: Axis::PosZ, greta: Axis::PosX }, // r_index1_pivot
    BapAxis { bap: 165, joint: "l_index1", visage: Axis::NegY, greta: Axis::PosY }, // l_index1_twisting
    BapAxis { bap: 166, joint: "r_index1", visage: Axis::NegY, greta: Axis::PosY }, // r_index1_twisting
    BapAxis { bap: 167, joint: "l_index2", visage: Axis::NegX, greta: Axis::PosZ }, // l_index2_flexion
    BapAxis { bap: 168, joint: "r_index2", visage: Axis::NegX, greta: Axis::PosZ }, // r_index2_flexion
    BapAxis { bap: 169, joint: "l_index3", visage: Axis::NegX, greta: Axis::PosZ }, // l_index3_flexion
    BapAxis { bap: 170, joint: "r_index3", visage: Axis::NegX, greta: Axis::PosZ }, // r_index3_flexion
    BapAxis { bap: 171, joint: "l_thumb1", visage: Axis::NegX, greta: Axis::PosX }, // l_thumb1_flexion
    BapAxis { bap: 172, joint: "r_thumb1", visage: Axis::NegX, greta: Axis::PosX }, // r_thumb1_flexion
    BapAxis { bap: 173, joint: "l_thumb1", visage: Axis::PosZ, greta: Axis::PosY }, // l_thumb1_pivot
    BapAxis { bap: 174, joint: "r_thumb1", visage: Axis::PosZ, greta: Axis::PosY }, // r_thumb1_pivot
    BapAxis { bap: 175, joint: "l_thumb1", visage: Axis::NegY, greta: Axis::PosZ }, // l_thumb1_twisting
    BapAxis { bap: 176, joint: "r_thumb1", visage: Axis::NegY, greta: Axis::PosZ }, // r_thumb1_twisting
    BapAxis { bap: 177, joint: "l_thumb2", visage: Axis::NegX, greta: Axis::PosX }, // l_thumb2_flexion
    BapAxis { bap: 178, joint: "r_thumb2", visage: Axis::NegX, greta: Axis::PosX }, // r_thumb2_flexion
    BapAxis { bap: 179, joint: "l_thumb3", visage: Axis::NegX, greta: Axis::PosX }, // l_thumb3_flexion
    BapAxis { bap: 180, joint: "r_thumb3", visage: Axis::NegX, greta: Axis::PosX }, // r_thumb3_flexion
    BapAxis { bap: 181, joint: "HumanoidRoot", visage: Axis::MoveY, greta: Axis::MoveY }, // HumanoidRoot_tr_vertical
    BapAxis { bap: 182, joint: "HumanoidRoot", visage: Axis::MoveX, greta: Axis::MoveX }, // HumanoidRoot_tr_lateral
    BapAxis { bap: 183, joint: "HumanoidRoot", visage: Axis::MoveZ, greta: Axis::MoveZ }, // HumanoidRoot_tr_frontal
    BapAxis { bap: 184, joint: "HumanoidRoot", visage: Axis::PosY, greta: Axis::PosY }, // HumanoidRoot_rt_body_turn
    BapAxis { bap: 185, joint: "HumanoidRoot", visage: Axis::PosZ, greta: Axis::PosZ }, // HumanoidRoot_rt_body_roll
    BapAxis { bap: 186, joint: "HumanoidRoot", visage: Axis::PosX, greta: Axis::PosX }, // HumanoidRoot_rt_body_tilt
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_follow_the_bap_table() {
        for (k, row) in BAP_AXES.iter().enumerate() {
            assert_eq!(usize::from(row.bap), k + 1);
            let info = crate::bap::tables::bap(row.bap).map(|b| b.name).unwrap_or_default();
            // BAP names start with their joint's name.
            assert!(info.starts_with(row.joint), "BAP {} {info} on {}", row.bap, row.joint);
            assert_eq!(row.visage.vector().1, row.greta.vector().1, "BAP {}", row.bap);
        }
        assert_eq!(bap_axis(32).map(|r| (r.joint, r.visage)), Some(("l_shoulder", Axis::NegX)));
        assert!(bap_axis(0).is_none() && bap_axis(187).is_none());
    }
}
