//! The MPEG-4 feature points of the MakeHuman head, as data: one line per point, each a vertex
//! of `base.obj` (0-based), a joint cube's centre or the front of a generated eyeball.
//!
//! How the vertices were chosen (once, by inspecting the mesh; the right side is the left
//! side's partner in MakeHuman's `hm08.mirror`): the midline profile (x = 0) gives the chin,
//! lips, nose and skull points; the eyelid margins are the rows of the lids nearest the opening
//! (`eyeBlinkLeft` moves the upper row most); the lip contours are the lowest upper-lip and the
//! highest lower-lip vertices per column (`jawOpen` tells the lips apart), the corners where the
//! contours meet; the brow points are the strongest movers of `browInnerUp`, `browDownLeft` and
//! `browOuterUpLeft`; the others are the front-most surface vertex at a chosen height. The tongue
//! and teeth points are vertices of their meshes (tip, top, borders, front edges).

use glam::Vec3;

use crate::fap::tables::FeaturePointId;
use crate::fap::NUM_FEATURE_POINTS;

use super::obj::BaseMesh;
use super::HumanError;

/// Where a feature point is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Locator {
    /// A vertex of `base.obj` (0-based).
    V(u32),
    /// The centre of a joint cube group.
    Joint(&'static str),
    /// The front pole (pupil centre) of the generated left (true) or right eyeball.
    Pupil(bool),
    /// Not determined by the mesh.
    Absent,
}

use Locator::{Absent, Joint, Pupil, V};

/// (label, locator), in `featurePointsCoord` order.
#[rustfmt::skip]
pub const FEATURE_POINTS: [(&str, Locator); NUM_FEATURE_POINTS] = [
    ("2.1", V(5225)),   // bottom of the chin: lowest front point of the midline chin
    ("2.2", V(474)),    // inner upper lip, middle: front of the upper lip's contact row
    ("2.3", V(493)),    // inner lower lip, middle
    ("2.4", V(7190)),   // left inner lip corner: where the inner contours meet
    ("2.5", V(430)),    // right inner lip corner
    ("2.6", V(7226)),   // inner upper lip, left, midway to the corner
    ("2.7", V(470)),    // inner upper lip, right
    ("2.8", V(7265)),   // inner lower lip, left
    ("2.9", V(518)),    // inner lower lip, right
    ("2.10", V(5162)),  // chin boss: most forward point of the chin
    ("2.11", V(11825)), // chin, left corner
    ("2.12", V(5215)),  // chin, right corner
    ("2.13", V(7594)),  // left corner of the jaw bone (gonion)
    ("2.14", V(892)),   // right corner of the jaw bone
    ("3.1", V(6785)),   // left upper eyelid margin, middle
    ("3.2", V(1)),      // right upper eyelid margin, middle
    ("3.3", V(6828)),   // left lower eyelid margin, middle
    ("3.4", V(44)),     // right lower eyelid margin, middle
    ("3.5", Pupil(true)),  // left pupil: front pole of the left eyeball
    ("3.6", Pupil(false)), // right pupil
    ("3.7", V(6805)),   // left eye, outer corner
    ("3.8", V(21)),     // right eye, outer corner
    ("3.9", V(6826)),   // left lower eyelid, below the margin
    ("3.10", V(42)),    // right lower eyelid, below the margin
    ("3.11", V(6844)),  // left eye, inner corner
    ("3.12", V(60)),    // right eye, inner corner
    ("3.13", V(7800)),  // left upper eyelid, above the margin (fold)
    ("3.14", V(1108)),  // right upper eyelid, above the margin
    ("4.1", V(6983)),   // left brow, inner end (strongest browInnerUp mover)
    ("4.2", V(208)),    // right brow, inner end
    ("4.3", V(6996)),   // left brow, top (strongest browDownLeft mover)
    ("4.4", V(222)),    // right brow, top
    ("4.5", V(6982)),   // left brow, outer end (strongest browOuterUpLeft mover)
    ("4.6", V(207)),    // right brow, outer end
    ("5.1", V(11896)),  // left cheek (strongest cheekPuff mover)
    ("5.2", V(5290)),   // right cheek
    ("5.3", V(7610)),   // left cheek bone
    ("5.4", V(908)),    // right cheek bone
    ("6.1", V(13381)),  // tongue tip
    ("6.2", V(13399)),  // tongue, top of the body on the midline
    ("6.3", V(13519)),  // tongue, left border
    ("6.4", V(13419)),  // tongue, right border
    ("7.1", Joint("joint-head")), // head rotation centre: the head joint
    ("8.1", V(362)),    // outer upper lip, middle (vermilion border on the profile)
    ("8.2", V(492)),    // outer lower lip, middle
    ("8.3", V(7187)),   // left outer lip corner
    ("8.4", V(427)),    // right outer lip corner
    ("8.5", V(7212)),   // outer upper lip, left, midway to the corner
    ("8.6", V(452)),    // outer upper lip, right
    ("8.7", V(7239)),   // outer lower lip, left
    ("8.8", V(484)),    // outer lower lip, right
    ("8.9", V(460)),    // right peak of the upper lip (cupid's bow)
    ("8.10", V(7219)),  // left peak of the upper lip
    ("9.1", V(11673)),  // left nostril border (outside of the wing)
    ("9.2", V(5056)),   // right nostril border
    ("9.3", V(297)),    // nose tip: most forward midline point
    ("9.4", V(346)),    // bottom right edge of the nose
    ("9.5", V(7107)),   // bottom left edge of the nose
    ("9.6", V(122)),    // right upper edge of the nose bone
    ("9.7", V(6906)),   // left upper edge of the nose bone
    ("9.8", V(15061)),  // top of the upper teeth, front middle
    ("9.9", V(15012)),  // bottom of the lower teeth, front middle
    ("9.10", V(15079)), // bottom of the upper teeth, front middle
    ("9.11", V(15010)), // top of the lower teeth, front middle
    ("9.12", V(164)),   // middle of the nose bone's lower edge, midline
    ("9.13", V(6940)),  // left lower edge of the nose bone
    ("9.14", V(162)),   // right lower edge of the nose bone
    ("9.15", V(343)),   // bottom middle of the nose (subnasale)
    ("10.1", V(12336)), // left ear: upper contact point with the head
    ("10.2", V(5739)),  // right ear: upper contact point
    ("10.3", V(12018)), // left ear: back of the auricle (outermost)
    ("10.4", V(5419)),  // right ear: back of the auricle
    ("10.5", V(12012)), // left ear: top
    ("10.6", V(5413)),  // right ear: top
    ("10.7", V(12057)), // left ear: lower contact point with the head
    ("10.8", V(5458)),  // right ear: lower contact point
    ("10.9", V(12049)), // left ear: bottom of the lobe
    ("10.10", V(5450)), // right ear: bottom of the lobe
    ("11.1", V(251)),   // hair line, middle (no hair: the forehead at 2/5 of brow-to-top)
    ("11.2", V(239)),   // hair line, right
    ("11.3", V(7010)),  // hair line, left
    ("11.4", V(881)),   // top of the skull
    ("11.5", Absent),   // hair thickness over 11.4: the sample has no hair
    ("11.6", V(5389)),  // back of the skull: rearmost midline point
];

/// The resolved points: position (metres) and the base-mesh vertex where there is one.
#[derive(Clone, Debug)]
pub struct Points {
    /// Positions in `featurePointsCoord` order (None = absent).
    pub positions: Vec<Option<Vec3>>,
    /// The base-mesh vertex of each point, when it is one.
    pub vertices: Vec<Option<u32>>,
}

impl Points {
    /// Position of point `id`.
    pub fn get(&self, id: FeaturePointId) -> Option<Vec3> {
        id.slot().and_then(|s| self.positions.get(s).copied().flatten())
    }

    /// Base-mesh vertex of point `id`.
    pub fn vertex(&self, id: FeaturePointId) -> Option<u32> {
        id.slot().and_then(|s| self.vertices.get(s).copied().flatten())
    }
}

/// Resolve the table on the mesh; `scale` turns file units into metres, `pupils` are the
/// generated eyeballs' front poles (left, right) in metres.
pub fn resolve(mesh: &BaseMesh, scale: f32, pupils: [Vec3; 2]) -> Result<Points, HumanError> {
    let mut positions = Vec::with_capacity(NUM_FEATURE_POINTS);
    let mut vertices = Vec::with_capacity(NUM_FEATURE_POINTS);
    for (label, loc) in FEATURE_POINTS {
        let (p, v) = match loc {
            V(i) => {
                let p = mesh.positions.get(i as usize).ok_or_else(|| {
                    HumanError::Build(format!(
                        "feature point {label}: vertex {i} outside the base mesh's {} vertices",
                        mesh.positions.len()
                    ))
                })?;
                (Some(*p * scale), Some(i))
            }
            Joint(name) => {
                let c = mesh
                    .group_centre(name)
                    .ok_or_else(|| HumanError::Build(format!("feature point {label}: no group {name:?}")))?;
                (Some(c * scale), None)
            }
            Pupil(left) => (Some(if left { pupils[0] } else { pupils[1] }), None),
            Absent => (None, None),
        };
        positions.push(p);
        vertices.push(v);
    }
    Ok(Points { positions, vertices })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn labels_are_in_slot_order() {
        for (slot, (label, _)) in FEATURE_POINTS.iter().enumerate() {
            let id = FeaturePointId::parse(label).unwrap();
            assert_eq!(id.slot(), Some(slot), "{label}");
        }
    }
}
