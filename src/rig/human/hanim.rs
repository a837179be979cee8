//! The MakeHuman-to-H-Anim joint map of the sample human, one line per H-Anim joint (left-side
//! lines stand for their right-side twin too: `l_` -> `r_`, `.L` -> `.R`). Written down in
//! `docs/body.md`.
//!
//! Columns: H-Anim joint (1.1 names, `bap-semantics.md` §5.1), its H-Anim parent, its Segment,
//! where its centre is, and the MakeHuman bones (`rigs/rig.default.json`) whose skin weights it
//! takes. A MakeHuman bone not listed gives its weights to the joint of its nearest listed
//! ancestor (the face bones -> skullbase, the tongue -> temporomandibular, toe phalanges ->
//! l_metatarsal, breasts -> vt10). MakeHuman's spine has 8 bones where H-Anim has 24
//! vertebra joints: the bones sit on VO's "simple spine" joints (vl5 vl3 vl1 vt10 vt6 vc7 vc4
//! vc2, with vc7 for neck01 instead of vt1 so the clavicles stay off the neck); the other
//! vertebrae are joints without skin, between their mapped neighbours at the fraction their VO
//! Annex 5 heights give (§5.2), so their BAPs still bend everything above them.

/// Where a joint's centre is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Centre {
    /// The head of this MakeHuman bone.
    Bone(&'static str),
    /// Between two H-Anim joints of this table: `a + t (b - a)`.
    Between(&'static str, &'static str, f32),
}

/// One line of the map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointMap {
    /// H-Anim joint.
    pub joint: &'static str,
    /// H-Anim parent (None for HumanoidRoot).
    pub parent: Option<&'static str>,
    /// H-Anim segment carried by the joint.
    pub segment: &'static str,
    /// Centre.
    pub centre: Centre,
    /// MakeHuman bones whose weights the joint takes.
    pub bones: &'static [&'static str],
    /// A left-side line that also stands for its mirror.
    pub sided: bool,
}

const fn j(
    joint: &'static str,
    parent: &'static str,
    segment: &'static str,
    centre: Centre,
    bones: &'static [&'static str],
) -> JointMap {
    let sided = matches!(joint.as_bytes(), [b'l', b'_', ..]);
    JointMap { joint, parent: Some(parent), segment, centre, bones, sided }
}

use Centre::{Between as B, Bone};

#[rustfmt::skip]
/// The map, parents before children.
pub static JOINT_MAP: &[JointMap] = &[
    JointMap { joint: "HumanoidRoot", parent: None, segment: "sacrum", centre: Bone("root"), bones: &["root"], sided: false },
    j("sacroiliac", "HumanoidRoot", "pelvis", Bone("pelvis.L"), &["pelvis.L", "pelvis.R"]),
    j("l_hip", "sacroiliac", "l_thigh", Bone("upperleg01.L"), &["upperleg01.L", "upperleg02.L"]),
    j("l_knee", "l_hip", "l_calf", Bone("lowerleg01.L"), &["lowerleg01.L", "lowerleg02.L"]),
    j("l_ankle", "l_knee", "l_hindfoot", Bone("foot.L"), &["foot.L"]),
    j("l_metatarsal", "l_ankle", "l_forefoot", Bone("toe3-1.L"), &["toe1-1.L", "toe2-1.L", "toe3-1.L", "toe4-1.L", "toe5-1.L"]),
    j("vl5", "HumanoidRoot", "l5", Bone("spine05"), &["spine05"]),
    j("vl4", "vl5", "l4", B("vl5", "vl3", 0.504), &[]),
    j("vl3", "vl4", "l3", Bone("spine04"), &["spine04"]),
    j("vl2", "vl3", "l2", B("vl3", "vl1", 0.425), &[]),
    j("vl1", "vl2", "l1", Bone("spine03"), &["spine03"]),
    j("vt12", "vl1", "t12", B("vl1", "vt10", 0.391), &[]),
    j("vt11", "vt12", "t11", B("vl1", "vt10", 0.808), &[]),
    j("vt10", "vt11", "t10", Bone("spine02"), &["spine02"]),
    j("vt9", "vt10", "t9", B("vt10", "vt6", 0.272), &[]),
    j("vt8", "vt9", "t8", B("vt10", "vt6", 0.524), &[]),
    j("vt7", "vt8", "t7", B("vt10", "vt6", 0.763), &[]),
    j("vt6", "vt7", "t6", Bone("spine01"), &["spine01"]),
    j("vt5", "vt6", "t5", B("vt6", "vc7", 0.186), &[]),
    j("vt4", "vt5", "t4", B("vt6", "vc7", 0.358), &[]),
    j("vt3", "vt4", "t3", B("vt6", "vc7", 0.566), &[]),
    j("vt2", "vt3", "t2", B("vt6", "vc7", 0.707), &[]),
    j("vt1", "vt2", "t1", B("vt6", "vc7", 0.857), &[]),
    j("vc7", "vt1", "c7", Bone("neck01"), &["neck01"]),
    j("vc6", "vc7", "c6", B("vc7", "vc4", 0.425), &[]),
    j("vc5", "vc6", "c5", B("vc7", "vc4", 0.732), &[]),
    j("vc4", "vc5", "c4", Bone("neck02"), &["neck02"]),
    j("vc3", "vc4", "c3", B("vc4", "vc2", 0.519), &[]),
    j("vc2", "vc3", "c2", Bone("neck03"), &["neck03"]),
    j("vc1", "vc2", "c1", B("vc2", "skullbase", 0.824), &[]),
    j("skullbase", "vc1", "skull", Bone("head"), &["head"]),
    j("temporomandibular", "skullbase", "jaw", Bone("jaw"), &["jaw"]),
    j("l_eyeball_joint", "skullbase", "l_eyeball", Bone("eye.L"), &["eye.L"]),
    j("l_sternoclavicular", "vt1", "l_clavicle", Bone("clavicle.L"), &["clavicle.L"]),
    j("l_acromioclavicular", "l_sternoclavicular", "l_scapula", Bone("shoulder01.L"), &["shoulder01.L"]),
    j("l_shoulder", "l_acromioclavicular", "l_upperarm", Bone("upperarm01.L"), &["upperarm01.L", "upperarm02.L"]),
    j("l_elbow", "l_shoulder", "l_forearm", Bone("lowerarm01.L"), &["lowerarm01.L", "lowerarm02.L"]),
    j("l_wrist", "l_elbow", "l_hand", Bone("wrist.L"), &["wrist.L"]),
    j("l_thumb1", "l_wrist", "l_thumb_metacarpal", Bone("finger1-1.L"), &["finger1-1.L"]),
    j("l_thumb2", "l_thumb1", "l_thumb_proximal", Bone("finger1-2.L"), &["finger1-2.L"]),
    j("l_thumb3", "l_thumb2", "l_thumb_distal", Bone("finger1-3.L"), &["finger1-3.L"]),
    j("l_index0", "l_wrist", "l_index_metacarpal", Bone("metacarpal1.L"), &["metacarpal1.L"]),
    j("l_index1", "l_index0", "l_index_proximal", Bone("finger2-1.L"), &["finger2-1.L"]),
    j("l_index2", "l_index1", "l_index_middle", Bone("finger2-2.L"), &["finger2-2.L"]),
    j("l_index3", "l_index2", "l_index_distal", Bone("finger2-3.L"), &["finger2-3.L"]),
    j("l_middle0", "l_wrist", "l_middle_metacarpal", Bone("metacarpal2.L"), &["metacarpal2.L"]),
    j("l_middle1", "l_middle0", "l_middle_proximal", Bone("finger3-1.L"), &["finger3-1.L"]),
    j("l_middle2", "l_middle1", "l_middle_middle", Bone("finger3-2.L"), &["finger3-2.L"]),
    j("l_middle3", "l_middle2", "l_middle_distal", Bone("finger3-3.L"), &["finger3-3.L"]),
    j("l_ring0", "l_wrist", "l_ring_metacarpal", Bone("metacarpal3.L"), &["metacarpal3.L"]),
    j("l_ring1", "l_ring0", "l_ring_proximal", Bone("finger4-1.L"), &["finger4-1.L"]),
    j("l_ring2", "l_ring1", "l_ring_middle", Bone("finger4-2.L"), &["finger4-2.L"]),
    j("l_ring3", "l_ring2", "l_ring_distal", Bone("finger4-3.L"), &["finger4-3.L"]),
    j("l_pinky0", "l_wrist", "l_pinky_metacarpal", Bone("metacarpal4.L"), &["metacarpal4.L"]),
    j("l_pinky1", "l_pinky0", "l_pinky_proximal", Bone("finger5-1.L"), &["finger5-1.L"]),
    j("l_pinky2", "l_pinky1", "l_pinky_middle", Bone("finger5-2.L"), &["finger5-2.L"]),
    j("l_pinky3", "l_pinky2", "l_pinky_distal", Bone("finger5-3.L"), &["finger5-3.L"]),
];

/// `l_x` -> `r_x`, `x.L` -> `x.R` (other names unchanged).
pub fn mirror(name: &str) -> String {
    if let Some(rest) = name.strip_prefix("l_") {
        format!("r_{rest}")
    } else if let Some(rest) = name.strip_suffix(".L") {
        format!("{rest}.R")
    } else {
        name.to_string()
    }
}

/// One expanded line (owned names).
#[derive(Clone, Debug, PartialEq)]
pub struct Mapped {
    /// H-Anim joint.
    pub joint: String,
    /// H-Anim parent.
    pub parent: Option<String>,
    /// Segment.
    pub segment: String,
    /// Centre: a bone, or (a, b, t).
    pub centre: Result<String, (String, String, f32)>,
    /// Bones.
    pub bones: Vec<String>,
}

/// The map with the right-side lines added after their left twins' subtrees (parents stay
/// before children).
pub fn expanded() -> Vec<Mapped> {
    let conv = |m: &JointMap, f: &dyn Fn(&str) -> String| Mapped {
        joint: f(m.joint),
        parent: m.parent.map(f),
        segment: f(m.segment),
        centre: match m.centre {
            Centre::Bone(b) => Ok(f(b)),
            Centre::Between(a, b, t) => Err((f(a), f(b), t)),
        },
        bones: m.bones.iter().map(|b| f(b)).collect(),
    };
    let same = |s: &str| s.to_string();
    let mut out: Vec<Mapped> = JOINT_MAP.iter().map(|m| conv(m, &same)).collect();
    out.extend(JOINT_MAP.iter().filter(|m| m.sided).map(|m| conv(m, &mirror)));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_joint_is_an_h_anim_joint_with_its_parent_first() {
        let map = expanded();
        for (k, m) in map.iter().enumerate() {
            if let Some(p) = &m.parent {
                assert!(map.iter().take(k).any(|q| &q.joint == p), "{}: parent {p} not before it", m.joint);
            }
            // Every joint that a BAP names exists in the standard's table; the others are
            // the skullbase children of §5.1.
            let bap_joint = crate::body::axes::BAP_AXES.iter().any(|r| r.joint == m.joint);
            assert!(bap_joint || m.joint.ends_with("eyeball_joint") || m.joint == "temporomandibular", "{}", m.joint);
        }
        let names: std::collections::HashSet<&str> = map.iter().map(|m| m.joint.as_str()).collect();
        assert_eq!(names.len(), map.len(), "a joint appears twice");
        assert!(names.contains("r_pinky3") && names.contains("vt7"));
    }
}
