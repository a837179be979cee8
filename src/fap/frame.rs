//! `FapFrame` and `FapSequence`: the FAP values of one frame and of an animation, the type
//! shared by the codec, the file readers, the animation engine and the photo estimator.

use super::tables::{self, NUM_FAPS};

/// FAP 1: two visemes and their blend (§5).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct VisemeParams {
    /// First viseme, 0..=14.
    pub select1: u8,
    /// Second viseme, 0..=14.
    pub select2: u8,
    /// Blend 0..=63: 63 = only viseme 1, 0 = only viseme 2.
    pub blend: u8,
    /// The frame's low-level mouth FAPs define `select1`.
    pub def: bool,
}

/// FAP 2: two expressions with their intensities (§5).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct ExpressionParams {
    /// First expression, 0..=6.
    pub select1: u8,
    /// Its intensity, 0..=63.
    pub intensity1: u8,
    /// Second expression, 0..=6.
    pub select2: u8,
    /// Its intensity, 0..=63.
    pub intensity2: u8,
    /// Re-initialise the neutral face from this frame.
    pub init_face: bool,
    /// The frame's FAPs define `select1`.
    pub def: bool,
}

/// The FAPs of one frame.
///
/// `mask[n - 1]` says whether FAP n is present; `values[n - 1]` is its value in FAPU for
/// n = 3..=68 (entries 0 and 1 are unused: FAPs 1 and 2 live in `viseme` / `expression`).
/// Values of unmasked FAPs carry no meaning and are kept 0 by every producer.
#[derive(Clone, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct FapFrame {
    /// Frame number (from the file or stream; need not be contiguous).
    pub number: u32,
    /// Which FAPs are present.
    #[serde(with = "serde_mask")]
    pub mask: [bool; NUM_FAPS],
    /// Values in FAPU (low-level FAPs 3..=68).
    #[serde(with = "serde_values")]
    pub values: [i32; NUM_FAPS],
    /// FAP 1 fields (meaningful when `mask[0]`).
    pub viseme: VisemeParams,
    /// FAP 2 fields (meaningful when `mask[1]`).
    pub expression: ExpressionParams,
    /// Groups (bit g-1 for group g) whose unmasked FAPs the decoder should interpolate
    /// (fap_mask_type 2, §1.4) instead of keeping their previous value.
    pub interpolate_groups: u16,
}

impl Default for FapFrame {
    fn default() -> Self {
        FapFrame {
            number: 0,
            mask: [false; NUM_FAPS],
            values: [0; NUM_FAPS],
            viseme: VisemeParams::default(),
            expression: ExpressionParams::default(),
            interpolate_groups: 0,
        }
    }
}

impl FapFrame {
    /// An empty frame with the given number.
    pub fn new(number: u32) -> Self {
        FapFrame { number, ..FapFrame::default() }
    }

    /// Value of FAP n (3..=68) when masked.
    pub fn get(&self, fap: u8) -> Option<i32> {
        let i = usize::from(fap).checked_sub(1)?;
        if i < 2 || !*self.mask.get(i)? {
            return None;
        }
        self.values.get(i).copied()
    }

    /// Set FAP n (3..=68) and mask it. Returns false for numbers outside 3..=68.
    pub fn set(&mut self, fap: u8, value: i32) -> bool {
        match usize::from(fap).checked_sub(1) {
            Some(i) if i >= 2 => match (self.mask.get_mut(i), self.values.get_mut(i)) {
                (Some(m), Some(v)) => {
                    *m = true;
                    *v = value;
                    true
                }
                _ => false,
            },
            _ => false,
        }
    }

    /// Remove FAP n from the frame (its value becomes 0).
    pub fn clear(&mut self, fap: u8) {
        if let Some(i) = usize::from(fap).checked_sub(1) {
            if let (Some(m), Some(v)) = (self.mask.get_mut(i), self.values.get_mut(i)) {
                *m = false;
                *v = 0;
            }
        }
    }

    /// Masked FAP numbers in increasing order.
    pub fn masked(&self) -> impl Iterator<Item = u8> + '_ {
        self.mask.iter().enumerate().filter(|(_, &m)| m).map(|(i, _)| i as u8 + 1)
    }

    /// Number of masked FAPs (FAPs 1 and 2 count one each).
    pub fn masked_count(&self) -> usize {
        self.mask.iter().filter(|&&m| m).count()
    }

    /// Whether FAP n's group has fap_mask_type 2 ("interpolate unmasked").
    pub fn group_interpolates(&self, group: u8) -> bool {
        (1..=10).contains(&group) && self.interpolate_groups & (1 << (group - 1)) != 0
    }
}

/// A FAP animation: frames at a frame rate.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FapSequence {
    /// Name from the file header (may contain spaces).
    pub name: String,
    /// Frames per second.
    pub frame_rate: f64,
    /// Frames in stream order.
    pub frames: Vec<FapFrame>,
}

impl FapSequence {
    /// An empty sequence.
    pub fn new(name: impl Into<String>, frame_rate: f64) -> Self {
        FapSequence { name: name.into(), frame_rate, frames: Vec::new() }
    }

    /// Union of the FAPs masked in any frame.
    pub fn used_faps(&self) -> Vec<u8> {
        (1..=NUM_FAPS as u8)
            .filter(|&n| self.frames.iter().any(|f| f.mask.get(usize::from(n) - 1).copied().unwrap_or(false)))
            .collect()
    }
}

/// Name of FAP n for messages ("FAP 3 open_jaw").
pub fn fap_label(fap: u8) -> String {
    match tables::fap(fap) {
        Some(info) => format!("FAP {} {}", info.number, info.name),
        None => format!("FAP {fap}"),
    }
}

mod serde_values {
    use super::NUM_FAPS;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &[i32; NUM_FAPS], s: S) -> Result<S::Ok, S::Error> {
        v.as_slice().serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[i32; NUM_FAPS], D::Error> {
        let v = Vec::<i32>::deserialize(d)?;
        v.try_into()
            .map_err(|v: Vec<i32>| serde::de::Error::custom(format!("expected {NUM_FAPS} FAP values, got {}", v.len())))
    }
}

mod serde_mask {
    use super::NUM_FAPS;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &[bool; NUM_FAPS], s: S) -> Result<S::Ok, S::Error> {
        v.as_slice().serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[bool; NUM_FAPS], D::Error> {
        let v = Vec::<bool>::deserialize(d)?;
        v.try_into().map_err(|v: Vec<bool>| {
            serde::de::Error::custom(format!("expected {NUM_FAPS} mask entries, got {}", v.len()))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_get_clear() {
        let mut f = FapFrame::new(3);
        assert!(f.set(3, 250));
        assert!(!f.set(2, 1));
        assert!(!f.set(69, 1));
        assert_eq!(f.get(3), Some(250));
        assert_eq!(f.get(4), None);
        assert_eq!(f.masked().collect::<Vec<_>>(), vec![3]);
        f.clear(3);
        assert_eq!(f.get(3), None);
        assert_eq!(f.masked_count(), 0);
    }
}
