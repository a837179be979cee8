//! Face and body inputs flattened to "slots" (one per coded value) grouped in "units" (what
//! a mask bit covers), with the quantiser step and error limit of each slot, and the way back
//! to [`FapFrame`] / [`BapFrame`] targets for the encoder.
//!
//! Face slots: 0..66 are FAPs 3..68, 66..69 the viseme fields (select1, select2, blend) and
//! 69..73 the expression fields (select1, intensity1, select2, intensity2); the unit of a slot
//! is its FAP index (FAP - 1). Body slots and units are the 296 BAP indices.

use super::limits::ErrorLimits;
use crate::bap::tables::{bap_label, BqpTable, BAPS, BAP_PRED_SCALE, NUM_BAPS};
use crate::bap::{BapFrame, BapSequence};
use crate::bitstream::quant;
use crate::fap::frame::fap_label;
use crate::fap::tables::{FAPS, NUM_FAPS};
use crate::fap::{ExpressionParams, FapFrame, FapSequence, VisemeParams};

/// Low-level face slots (FAPs 3..68).
pub const LOW_FACE_SLOTS: usize = NUM_FAPS - 2;
/// All face slots.
pub const FACE_SLOTS: usize = LOW_FACE_SLOTS + 7;

/// How a slot is quantised.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SlotKind {
    /// A low-level FAP or a BAP: step QP × quantiser, range-checked.
    Low,
    /// Viseme / expression select: never quantised, always exact.
    Select,
    /// Viseme blend / expression intensity: step fap_quant.
    Blend,
}

/// Face or body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PartKind {
    /// FAPs.
    Face,
    /// BAPs with a BQP table.
    Body(BqpTable),
}

/// One part's input frames as slots.
#[derive(Clone, Debug)]
pub struct PartInput {
    /// Face or body.
    pub kind: PartKind,
    /// Frame numbers.
    pub numbers: Vec<u32>,
    /// Input mask per frame and slot.
    pub mask: Vec<Vec<bool>>,
    /// Input values per frame and slot.
    pub values: Vec<Vec<i32>>,
    /// Raw bits of the face frames (viseme_def, init_face, expression_def).
    pub raw: Vec<[bool; 3]>,
    /// Limit per slot.
    pub limits: Vec<i32>,
    /// Number of units.
    pub units: usize,
}

impl PartInput {
    /// The face part of `seq`.
    pub fn face(seq: &FapSequence, limits: &ErrorLimits) -> Self {
        let mut p = PartInput {
            kind: PartKind::Face,
            numbers: Vec::with_capacity(seq.frames.len()),
            mask: Vec::with_capacity(seq.frames.len()),
            values: Vec::with_capacity(seq.frames.len()),
            raw: Vec::with_capacity(seq.frames.len()),
            limits: Vec::with_capacity(FACE_SLOTS),
            units: NUM_FAPS,
        };
        p.limits.extend(limits.fap.iter().skip(2));
        let (lv, le) = (limits.fap_limit(1), limits.fap_limit(2));
        p.limits.extend([0, 0, lv, 0, le, 0, le]);
        for f in &seq.frames {
            p.numbers.push(f.number);
            let mut m: Vec<bool> = f.mask.iter().skip(2).copied().collect();
            m.extend([f.mask[0]; 3]);
            m.extend([f.mask[1]; 4]);
            let mut v: Vec<i32> = f.values.iter().skip(2).copied().collect();
            let (vi, ex) = (f.viseme, f.expression);
            v.extend([vi.select1, vi.select2, vi.blend].map(i32::from));
            v.extend([ex.select1, ex.intensity1, ex.select2, ex.intensity2].map(i32::from));
            p.mask.push(m);
            p.values.push(v);
            p.raw.push([vi.def, ex.init_face, ex.def]);
        }
        p
    }

    /// The body part of `seq` (frames must have 296 entries; others count as empty).
    pub fn body(seq: &BapSequence, limits: &ErrorLimits, table: BqpTable) -> Self {
        let n = seq.frames.len();
        let mut p = PartInput {
            kind: PartKind::Body(table),
            numbers: seq.frames.iter().map(|f| f.number).collect(),
            mask: Vec::with_capacity(n),
            values: Vec::with_capacity(n),
            raw: vec![[false; 3]; n],
            limits: limits.bap.clone(),
            units: NUM_BAPS,
        };
        p.limits.resize(NUM_BAPS, 0);
        for f in &seq.frames {
            let ok = f.is_well_formed();
            p.mask.push(if ok { f.mask.clone() } else { vec![false; NUM_BAPS] });
            p.values.push(if ok { f.values.clone() } else { vec![0; NUM_BAPS] });
        }
        p
    }

    /// Frames.
    pub fn frames(&self) -> usize {
        self.values.len()
    }

    /// Slots.
    pub fn slots(&self) -> usize {
        match self.kind {
            PartKind::Face => FACE_SLOTS,
            PartKind::Body(_) => NUM_BAPS,
        }
    }

    /// The unit (mask index) of a slot.
    pub fn unit(&self, slot: usize) -> usize {
        match self.kind {
            PartKind::Face if slot < LOW_FACE_SLOTS => slot + 2,
            PartKind::Face if slot < LOW_FACE_SLOTS + 3 => 0,
            PartKind::Face => 1,
            PartKind::Body(_) => slot,
        }
    }

    /// The slot of low-level FAP `fap` (3..=68).
    pub fn slot_of_fap(&self, fap: u8) -> Option<usize> {
        (self.kind == PartKind::Face && (3..=68).contains(&fap)).then(|| usize::from(fap) - 3)
    }

    /// How a slot is quantised.
    pub fn kind(&self, slot: usize) -> SlotKind {
        match self.kind {
            PartKind::Face if slot < LOW_FACE_SLOTS => SlotKind::Low,
            PartKind::Face => match slot - LOW_FACE_SLOTS {
                0 | 1 | 3 | 5 => SlotKind::Select,
                _ => SlotKind::Blend,
            },
            PartKind::Body(_) => SlotKind::Low,
        }
    }

    /// The error limit of a slot (0 for selects: exact).
    pub fn limit(&self, slot: usize) -> i32 {
        self.limits.get(slot).copied().unwrap_or(0)
    }

    /// Quantiser step of a slot at quantiser `q` (0 = none).
    pub fn step(&self, slot: usize, q: u8) -> i32 {
        match (self.kind, self.kind(slot)) {
            (_, SlotKind::Select) => 0,
            (PartKind::Face, SlotKind::Blend) => i32::from(q),
            (PartKind::Face, _) => FAPS.get(slot + 2).map_or(0, |f| f.qp) * i32::from(q),
            (PartKind::Body(t), _) => {
                let scale = BAP_PRED_SCALE.get(usize::from(q)).copied().unwrap_or(0);
                BAPS.get(slot).map_or(0, |b| b.bqp(t)) * scale
            }
        }
    }

    /// The range divisor of quantiser `q` (§4.2, §1.6.3).
    pub fn range_scaler(&self, q: u8) -> i32 {
        match self.kind {
            PartKind::Face => quant::range_scaler(i32::from(q)),
            PartKind::Body(_) => {
                let s = BAP_PRED_SCALE.get(usize::from(q)).copied().unwrap_or(1);
                if s == 0 {
                    1
                } else {
                    s
                }
            }
        }
    }

    /// A label for messages.
    pub fn label(&self, slot: usize) -> String {
        match self.kind {
            PartKind::Face if slot < LOW_FACE_SLOTS => fap_label(slot as u8 + 3),
            PartKind::Face => {
                let names = ["viseme_select1", "viseme_select2", "viseme_blend", "expression_select1"];
                let more = ["expression_intensity1", "expression_select2", "expression_intensity2"];
                names.iter().chain(&more).nth(slot - LOW_FACE_SLOTS).copied().unwrap_or("?").to_string()
            }
            PartKind::Body(_) => bap_label(slot as u16 + 1),
        }
    }

    /// The face frame to encode for input frame `f` with unit mask `units` and reconstruction
    /// `rec` (slots).
    pub fn face_frame(&self, f: usize, number: u32, units: &[bool], rec: &[i32]) -> FapFrame {
        let mut out = FapFrame::new(number);
        for (m, &u) in out.mask.iter_mut().zip(units) {
            *m = u;
        }
        for (i, (v, &m)) in out.values.iter_mut().zip(units.iter()).enumerate().skip(2) {
            if m {
                *v = rec.get(i - 2).copied().unwrap_or(0);
            }
        }
        let r = |k: usize| rec.get(LOW_FACE_SLOTS + k).map_or(0, |&v| v.clamp(0, 255) as u8);
        let raw = self.raw.get(f).copied().unwrap_or_default();
        if out.mask[0] {
            out.viseme = VisemeParams { select1: r(0), select2: r(1), blend: r(2), def: raw[0] };
        }
        if out.mask[1] {
            out.expression = ExpressionParams {
                select1: r(3),
                intensity1: r(4),
                select2: r(5),
                intensity2: r(6),
                init_face: raw[1],
                def: raw[2],
            };
        }
        out
    }

    /// The body frame to encode (as [`Self::face_frame`]).
    pub fn body_frame(&self, number: u32, units: &[bool], rec: &[i32]) -> BapFrame {
        let mut out = BapFrame::new(number);
        for ((m, v), (&u, &r)) in out.mask.iter_mut().zip(out.values.iter_mut()).zip(units.iter().zip(rec)) {
            *m = u;
            if u {
                *v = r;
            }
        }
        out
    }

    /// The slots of a decoded face frame (for the held-value check).
    pub fn face_slots(f: &FapFrame) -> (Vec<bool>, Vec<i32>) {
        let tmp = FapSequence { name: String::new(), frame_rate: 25.0, frames: vec![f.clone()] };
        let p = PartInput::face(&tmp, &ErrorLimits::uniform(0));
        (p.mask.into_iter().next().unwrap_or_default(), p.values.into_iter().next().unwrap_or_default())
    }
}
