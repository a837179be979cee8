//! [`FapState`]: the FAP values the engine poses, as reals.
//!
//! A decoded [`FapFrame`] carries integers in FAPU; between frames the [`clock`](super::clock)
//! interpolates, and FIT polynomials give fractional values, so the engine works on `f64`.
//! FAPs 1 and 2 become amplitudes per viseme / per expression ([`super::highlevel`]), which
//! interpolate and blend linearly like any other FAP.

use crate::fap::tables::{self, NUM_EXPRESSIONS, NUM_VISEMES};
use crate::fap::{FapFrame, NUM_FAPS};

use super::highlevel::{self, HighLevelMix, MAX_AMPLITUDE};

/// Where a FAP value comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Origin {
    /// Not set: the FAP is neutral (0).
    #[default]
    Unset,
    /// Sent in the frame (or held from an earlier frame by the player).
    Sent,
    /// Computed by the FIT.
    Fit,
    /// Copied from its left/right twin (visage `interpolateLR`).
    LrCopy,
    /// Expanded from a viseme / expression the stream defined ([`StreamMemory`]) or from
    /// the base face set by `init_face`.
    HighLevel,
}

impl Origin {
    /// Whether the FAP has a value.
    pub fn is_set(self) -> bool {
        self != Origin::Unset
    }
}

/// FAP values of one instant.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FapState {
    /// Value of FAP n at `values[n - 1]` in FAPU (entries 0 and 1 unused). 0 when unset.
    pub values: Vec<f64>,
    /// Origin of each value, parallel to `values`.
    pub origin: Vec<Origin>,
    /// Amplitude 0..=63 of each viseme (index = viseme number, §1.8): select1 gets
    /// viseme_blend, select2 gets 63 - viseme_blend. All 0 when FAP 1 is not sent.
    pub visemes: [f64; NUM_VISEMES],
    /// Amplitude 0..=63 of each expression (index = expression number, §1.9):
    /// expression_intensity1 / 2 on select1 / 2.
    pub expressions: [f64; NUM_EXPRESSIONS],
    /// Amplitude of each expression in the base face set by `init_face` ([`InitFace`]):
    /// applied under everything else, never yielding to low-level FAPs.
    #[serde(default)]
    pub base_expressions: [f64; NUM_EXPRESSIONS],
    /// FAP 1 was sent.
    pub viseme_sent: bool,
    /// FAP 2 was sent.
    pub expression_sent: bool,
    /// fap_mask_type-2 groups of the frame (bit g-1 for group g), see [`FapFrame`].
    pub interpolate_groups: u16,
}

impl Default for FapState {
    fn default() -> Self {
        FapState {
            values: vec![0.0; NUM_FAPS],
            origin: vec![Origin::Unset; NUM_FAPS],
            visemes: [0.0; NUM_VISEMES],
            expressions: [0.0; NUM_EXPRESSIONS],
            base_expressions: [0.0; NUM_EXPRESSIONS],
            viseme_sent: false,
            expression_sent: false,
            interpolate_groups: 0,
        }
    }
}

impl From<&FapFrame> for FapState {
    fn from(frame: &FapFrame) -> Self {
        let mut s = FapState::default();
        for n in 3..=NUM_FAPS as u8 {
            if let Some(v) = frame.get(n) {
                s.set(n, f64::from(v));
            }
        }
        if frame.mask[0] {
            s.viseme_sent = true;
            s.visemes = highlevel::viseme_amplitudes(&frame.viseme);
        }
        if frame.mask[1] {
            s.expression_sent = true;
            s.expressions = highlevel::expression_amplitudes(&frame.expression);
        }
        s.interpolate_groups = frame.interpolate_groups;
        s
    }
}

impl FapState {
    /// Value of FAP n (3..=68) if set.
    pub fn get(&self, fap: u8) -> Option<f64> {
        let i = usize::from(fap).checked_sub(1)?;
        if i < 2 || !self.origin.get(i)?.is_set() {
            return None;
        }
        self.values.get(i).copied()
    }

    /// Value of FAP n, 0 when unset.
    pub fn value(&self, fap: u8) -> f64 {
        self.get(fap).unwrap_or(0.0)
    }

    /// Origin of FAP n (`Unset` for numbers outside 3..=68).
    pub fn origin(&self, fap: u8) -> Origin {
        usize::from(fap).checked_sub(1).and_then(|i| self.origin.get(i).copied()).unwrap_or_default()
    }

    /// Set FAP n (3..=68) as sent. Returns false (and does nothing) for other numbers or a
    /// value that is not finite.
    pub fn set(&mut self, fap: u8, value: f64) -> bool {
        self.set_with(fap, value, Origin::Sent)
    }

    /// Set FAP n with a given origin (see [`FapState::set`]). Also false if `values` or
    /// `origin` (public fields) are too short to hold FAP n.
    pub fn set_with(&mut self, fap: u8, value: f64, origin: Origin) -> bool {
        match usize::from(fap).checked_sub(1) {
            Some(i) if (2..NUM_FAPS).contains(&i) && value.is_finite() && origin.is_set() => {
                match (self.values.get_mut(i), self.origin.get_mut(i)) {
                    (Some(v), Some(o)) => {
                        *v = value;
                        *o = origin;
                        true
                    }
                    _ => false,
                }
            }
            _ => false,
        }
    }

    /// Whether FAP n was sent (not derived).
    pub fn is_sent(&self, fap: u8) -> bool {
        self.origin(fap) == Origin::Sent
    }

    /// Whether group g (1..=10) has fap_mask_type 2 in this frame.
    pub fn group_interpolates(&self, group: u8) -> bool {
        (1..=10).contains(&group) && self.interpolate_groups & (1 << (group - 1)) != 0
    }

    /// `(1 - w) a + w b` for every FAP, viseme and expression amplitude: the seed's
    /// intermediate expressions, and the linear interpolation of the clock. A FAP set in only
    /// one of the two blends with neutral (0); its origin is the set one's (a's first).
    /// `w` is not clamped, so w outside 0..1 extrapolates. Entries past the end of a
    /// shortened `values` / `origin` (public fields) of `a` or `b` stay unset in the result.
    pub fn blend(a: &FapState, b: &FapState, w: f64) -> FapState {
        let mut out = FapState::default();
        let inputs = a.values.iter().zip(&a.origin).zip(b.values.iter().zip(&b.origin));
        // Indices 2..NUM_FAPS (FAPs 3..=68): `out` has NUM_FAPS entries.
        for ((value, origin), ((&va, &oa), (&vb, &ob))) in
            out.values.iter_mut().zip(out.origin.iter_mut()).zip(inputs).skip(2)
        {
            if oa.is_set() || ob.is_set() {
                *value = (1.0 - w) * va + w * vb;
                *origin = if oa.is_set() { oa } else { ob };
            }
        }
        for (o, (x, y)) in out.visemes.iter_mut().zip(a.visemes.iter().zip(b.visemes.iter())) {
            *o = (1.0 - w) * x + w * y;
        }
        for (o, (x, y)) in out.expressions.iter_mut().zip(a.expressions.iter().zip(b.expressions.iter())) {
            *o = (1.0 - w) * x + w * y;
        }
        for (o, (x, y)) in out.base_expressions.iter_mut().zip(a.base_expressions.iter().zip(b.base_expressions.iter()))
        {
            *o = (1.0 - w) * x + w * y;
        }
        out.viseme_sent = a.viseme_sent || b.viseme_sent;
        out.expression_sent = a.expression_sent || b.expression_sent;
        out.interpolate_groups = if w < 0.5 { a.interpolate_groups } else { b.interpolate_groups };
        out
    }
}

/// What the `init_face` flag of FAP 2 does. The sources only say "the neutral face may be
/// (re)initialised from this frame" (vrml-face-nodes.md §1.9, *uncertain*; open point 1.9 of
/// §8.2: "implementer decides"). ISO/IEC 14496-2's wording, as far as secondary sources
/// quote it ("the neutral face may be modified ... before FAPs 3-68 are applied"), points
/// to the expression of the frame modifying the neutral face.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum InitFace {
    /// The expression of an `init_face` frame (both selects with their intensities, as
    /// FAP 2 gives them) becomes the *base face*: from that frame on it is applied under
    /// every frame's FAPs, adding to them (it never yields to low-level FAPs, since it
    /// stands for the neutral face they are applied to), until the next `init_face` frame
    /// replaces it; an `init_face` frame with zero intensities restores the neutral face.
    /// The frame's own FAP 2 is not applied a second time. Default.
    #[default]
    Base,
    /// Ignore the flag: FAP 2 acts as in any other frame.
    Ignore,
}

/// FAP groups whose FAPs a `viseme_def` frame records ("the low-level mouth FAPs",
/// vrml-face-nodes.md §1.8): 2 (jaw, chin, inner lips, lip corners), 6 (tongue) and 8
/// (outer lips).
pub const VISEME_DEF_GROUPS: [u8; 3] = [2, 6, 8];

/// A viseme or expression the stream defined: the low-level FAPs of the defining frame.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Definition {
    /// (FAP number, value in FAPU) of every FAP sent in the defining frame (mouth FAPs
    /// only for a viseme).
    pub faps: Vec<(u8, f64)>,
}

/// High-level FAP state carried across the frames of a stream: visemes and expressions the
/// stream defined (`viseme_def`, `expression_def`) and the base face (`init_face`).
///
/// * A frame with FAP 1 and `viseme_def` set records its sent mouth FAPs
///   ([`VISEME_DEF_GROUPS`]) as viseme `viseme_select1`; a frame with FAP 2 and
///   `expression_def` records all its sent low-level FAPs as expression
///   `expression_select1`. The defining frame shows its low-level FAPs as sent; its FAP 1
///   (or 2) only names the slot and is not applied on top. A later definition of the same
///   slot replaces the earlier one.
/// * A later frame selecting a defined viseme / expression with amplitude a (0..=63, see
///   [`highlevel`]) gets a / 63 times the recorded FAP values, in place of the avatar's
///   FaceDefTables for that viseme / expression (the stream's definition wins). They
///   combine with the frame's low-level FAPs like any FAP 1 / 2 ([`HighLevelMix`]): a FAP
///   sent in the frame keeps its own value under `LowLevelPriority`, the values add under
///   `Add`. Expanded values have [`Origin::HighLevel`].
/// * `init_face`: see [`InitFace`].
///
/// Selects outside 1..=14 (visemes) / 1..=6 (expressions) define nothing (0 is the neutral
/// face).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StreamMemory {
    mix: HighLevelMix,
    init_face: InitFace,
    visemes: Vec<Option<Definition>>,
    expressions: Vec<Option<Definition>>,
    base_expressions: [f64; NUM_EXPRESSIONS],
    base_faps: Vec<f64>,
}

impl Default for StreamMemory {
    fn default() -> Self {
        StreamMemory::new(HighLevelMix::default(), InitFace::default())
    }
}

impl StreamMemory {
    /// Empty memory (no definitions, neutral base face).
    pub fn new(mix: HighLevelMix, init_face: InitFace) -> StreamMemory {
        StreamMemory {
            mix,
            init_face,
            visemes: vec![None; NUM_VISEMES],
            expressions: vec![None; NUM_EXPRESSIONS],
            base_expressions: [0.0; NUM_EXPRESSIONS],
            base_faps: vec![0.0; NUM_FAPS],
        }
    }

    /// Forget every definition and the base face (a new stream).
    pub fn reset(&mut self) {
        *self = StreamMemory::new(self.mix, self.init_face);
    }

    /// The stream's definition of viseme `v`, if any.
    pub fn viseme(&self, v: usize) -> Option<&Definition> {
        self.visemes.get(v).and_then(Option::as_ref)
    }

    /// The stream's definition of expression `e`, if any.
    pub fn expression(&self, e: usize) -> Option<&Definition> {
        self.expressions.get(e).and_then(Option::as_ref)
    }

    /// The state of the next frame of the stream, updating the memory (type doc).
    pub fn state(&mut self, frame: &FapFrame) -> FapState {
        let mut s = FapState::from(frame);
        let sent = |n: u8| frame.get(n).map(|v| (n, f64::from(v)));
        if frame.mask[0] && frame.viseme.def {
            let faps = VISEME_DEF_GROUPS.iter().flat_map(|&g| tables::group_faps(g)).filter_map(sent).collect();
            if let Some(slot) =
                self.visemes.get_mut(usize::from(frame.viseme.select1)).filter(|_| frame.viseme.select1 > 0)
            {
                *slot = Some(Definition { faps });
            }
            s.visemes = [0.0; NUM_VISEMES];
        }
        if frame.mask[1] && frame.expression.def {
            let faps = (3..=NUM_FAPS as u8).filter_map(sent).collect();
            let e = usize::from(frame.expression.select1);
            if let Some(slot) = self.expressions.get_mut(e).filter(|_| e > 0) {
                *slot = Some(Definition { faps });
            }
            s.expressions = [0.0; NUM_EXPRESSIONS];
        }
        let mut from_visemes = [0.0; NUM_FAPS];
        expand(&self.visemes, &mut s.visemes, &mut from_visemes);
        let mut from_expressions = [0.0; NUM_FAPS];
        expand(&self.expressions, &mut s.expressions, &mut from_expressions);
        if self.init_face == InitFace::Base && frame.mask[1] && frame.expression.init_face {
            self.base_expressions = s.expressions;
            // Not `copy_from_slice`: a deserialised memory may hold a `base_faps` of another
            // length. The capacity is kept, so this does not allocate.
            self.base_faps.clear();
            self.base_faps.extend_from_slice(&from_expressions);
            s.expressions = [0.0; NUM_EXPRESSIONS];
            from_expressions = [0.0; NUM_FAPS];
        }
        for (i, (a, b)) in from_visemes.iter().zip(from_expressions.iter()).enumerate() {
            let add = a + b;
            if add == 0.0 || (self.mix == HighLevelMix::LowLevelPriority && s.origin.get(i) == Some(&Origin::Sent)) {
                continue;
            }
            s.add_high_level(i, add);
        }
        for (i, &b) in self.base_faps.iter().enumerate() {
            if b != 0.0 {
                s.add_high_level(i, b);
            }
        }
        s.base_expressions = self.base_expressions;
        s
    }
}

/// Add a / 63 times each defined slot's FAP values to `out` and clear the slot's amplitude
/// (its tables are replaced by the definition).
fn expand(defs: &[Option<Definition>], amplitudes: &mut [f64], out: &mut [f64; NUM_FAPS]) {
    for (d, a) in defs.iter().zip(amplitudes.iter_mut()) {
        let Some(d) = d else { continue };
        if *a != 0.0 {
            let w = *a / MAX_AMPLITUDE;
            for &(n, v) in &d.faps {
                if let Some(o) = usize::from(n).checked_sub(1).and_then(|i| out.get_mut(i)) {
                    *o += w * v;
                }
            }
        }
        *a = 0.0;
    }
}

impl FapState {
    /// Add `v` to the value at index `i` (FAP i + 1); an unset FAP becomes `v` with
    /// [`Origin::HighLevel`]. Nothing for an index that `values` / `origin` do not hold.
    fn add_high_level(&mut self, i: usize, v: f64) {
        if !(2..NUM_FAPS).contains(&i) || !v.is_finite() {
            return;
        }
        let (Some(value), Some(origin)) = (self.values.get_mut(i), self.origin.get_mut(i)) else {
            return;
        };
        if origin.is_set() {
            *value += v;
        } else {
            *value = v;
            *origin = Origin::HighLevel;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fap::{ExpressionParams, VisemeParams};

    #[test]
    fn from_frame_and_blend() {
        let mut f = FapFrame::new(0);
        f.set(3, 400);
        f.mask[0] = true;
        f.viseme = VisemeParams { select1: 1, select2: 10, blend: 63, def: false };
        f.mask[1] = true;
        f.expression =
            ExpressionParams { select1: 1, intensity1: 40, select2: 6, intensity2: 20, ..Default::default() };
        let a = FapState::from(&f);
        assert_eq!(a.get(3), Some(400.0));
        assert_eq!(a.get(4), None);
        assert_eq!(a.visemes[1], 63.0);
        assert_eq!(a.visemes[10], 0.0);
        assert_eq!(a.expressions[1], 40.0);
        assert_eq!(a.expressions[6], 20.0);
        let mut b = FapState::default();
        b.set(5, -100.0);
        let m = FapState::blend(&a, &b, 0.25);
        assert_eq!(m.get(3), Some(300.0));
        assert_eq!(m.get(5), Some(-25.0));
        assert_eq!(m.expressions[1], 30.0);
        assert!(!b.set(2, 1.0) && !b.set(69, 1.0) && !b.set(3, f64::NAN));
    }

    #[test]
    fn short_value_vectors_are_left_alone() {
        // `values` and `origin` are public: a caller may shorten them.
        let mut a = FapState::default();
        a.values.truncate(10);
        a.origin.truncate(10);
        assert!(a.set(5, 100.0));
        assert!(!a.set(20, 1.0), "FAP 20 has no entry");
        let mut b = FapState::default();
        b.set(5, 200.0);
        b.set(20, 2.0);
        let m = FapState::blend(&a, &b, 0.5);
        assert_eq!(m.get(5), Some(150.0));
        assert_eq!(m.get(20), None, "a has no entry for FAP 20");
        a.add_high_level(30, 1.0);
        assert_eq!(a.values.len(), 10);
        // A memory whose base face has another length (as deserialised) takes a new one.
        let mut memory = StreamMemory::default();
        memory.base_faps.truncate(3);
        let mut f = FapFrame::new(0);
        f.mask[1] = true;
        f.expression = ExpressionParams { select1: 1, intensity1: 63, init_face: true, ..Default::default() };
        memory.state(&f);
        assert_eq!(memory.base_faps.len(), NUM_FAPS);
    }
}
