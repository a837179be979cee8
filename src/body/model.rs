//! The typed H-Anim body: joints (hierarchy, centres, rest orientation) and the skin weights
//! (H-Anim 1.1 Joint PROTOs carrying the ISO 19774 `skinCoordIndex` / `skinCoordWeight`).
//!
//! Frame: the humanoid frame of `bap-semantics.md` §2.1 (+x the figure's left, +y up, +z its
//! front), metres. The skin is given at the binding pose, where every joint rotation and
//! translation is zero (19774 "BASIC"), so every joint frame is parallel to the humanoid frame
//! and a joint's `center` is in humanoid coordinates.
//!
//! The skin is a list of Shapes (`Humanoid.skin`); a Joint's `skinCoordIndex` indexes the
//! concatenation of their Coordinate points, in list order (the skin of the sample human is
//! split into several Shapes by material, so one Coordinate would not do).

use glam::{Quat, Vec3};

/// Index into [`Body::joints`].
pub type JointId = usize;

/// One H-Anim Joint.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Joint {
    /// H-Anim name (`l_elbow`).
    pub name: String,
    /// Enclosing joint (None for HumanoidRoot).
    pub parent: Option<JointId>,
    /// Centre of rotation, humanoid frame at the binding pose.
    pub center: Vec3,
    /// `translation` field: the rest translation (zero at the binding pose).
    pub translation: Vec3,
    /// `rotation` field: the rest orientation onto which BAP rotations are composed.
    pub rotation: Quat,
    /// Skin vertices this joint drives (indices into the concatenated skin).
    pub skin_coord_index: Vec<u32>,
    /// Their weights, parallel to `skin_coord_index`.
    pub skin_coord_weight: Vec<f32>,
    /// Name of the Segment the joint carries (`l_upperarm`), if any.
    pub segment: Option<String>,
}

impl Joint {
    /// A joint at `center` with no skin.
    pub fn new(name: impl Into<String>, parent: Option<JointId>, center: Vec3) -> Joint {
        Joint {
            name: name.into(),
            parent,
            center,
            translation: Vec3::ZERO,
            rotation: Quat::IDENTITY,
            skin_coord_index: Vec::new(),
            skin_coord_weight: Vec::new(),
            segment: None,
        }
    }
}

/// An H-Anim humanoid.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Body {
    /// `Humanoid.name`.
    pub name: String,
    /// Joints, every parent before its children (index 0 is the root).
    pub joints: Vec<Joint>,
    /// DEF names of the skin Shapes, in the order their points are concatenated.
    pub skin: Vec<String>,
}

impl Body {
    /// The joint named `name`.
    pub fn joint(&self, name: &str) -> Option<JointId> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The children of joint `j` in order.
    pub fn children(&self, j: JointId) -> impl Iterator<Item = JointId> + '_ {
        self.joints.iter().enumerate().filter(move |(_, c)| c.parent == Some(j)).map(|(k, _)| k)
    }

    /// Whether `j` is `ancestor` or lies below it.
    pub fn is_under(&self, mut j: JointId, ancestor: JointId) -> bool {
        for _ in 0..=self.joints.len() {
            if j == ancestor {
                return true;
            }
            match self.joints.get(j).and_then(|n| n.parent) {
                Some(p) => j = p,
                None => return false,
            }
        }
        false
    }

    /// Check the invariants the engine relies on: parents before children, unique names,
    /// index and weight lists of equal length, finite weights.
    pub fn validate(&self) -> Result<(), String> {
        let mut names = std::collections::HashSet::new();
        for (k, j) in self.joints.iter().enumerate() {
            if !names.insert(j.name.as_str()) {
                return Err(format!("joint name {:?} appears twice", j.name));
            }
            if let Some(p) = j.parent {
                if p >= k {
                    return Err(format!("joint {:?}: its parent must come before it", j.name));
                }
            } else if k != 0 {
                return Err(format!("joint {:?}: only the first joint may be a root", j.name));
            }
            if !j.skin_coord_weight.is_empty() && j.skin_coord_weight.len() != j.skin_coord_index.len() {
                return Err(format!(
                    "joint {:?}: {} skinCoordIndex values but {} skinCoordWeight values",
                    j.name,
                    j.skin_coord_index.len(),
                    j.skin_coord_weight.len()
                ));
            }
            if let Some(w) = j.skin_coord_weight.iter().find(|w| !w.is_finite()) {
                return Err(format!("joint {:?}: skinCoordWeight {w} is not finite", j.name));
            }
            if !(j.center.is_finite() && j.translation.is_finite() && j.rotation.is_finite()) {
                return Err(format!("joint {:?}: centre, translation or rotation is not finite", j.name));
            }
        }
        Ok(())
    }
}
