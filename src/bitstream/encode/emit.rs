//! Emission: the bits of a planned stream with its chosen range codes. The plane header and
//! timing, then per part its I-frame header, range blocks and segment; the parameter segment
//! and the range blocks are written once for FAPs and BAPs (`param_segment`,
//! `write_ranges`), the face part adds the FAP 1 and 2 segments (visemes, expressions).

use std::collections::BTreeSet;

use super::plan::{PlannedBody, PlannedFrame, PlannedParams};
use super::schedule::{Codes, Schedule};
use crate::bitstream::arith::{ArithEncoder, SegmentEnd};
use crate::bitstream::bits::BitWriter;
use crate::bitstream::error::EncodeError;
use crate::bitstream::model::{AdaptiveModel, CumTable, Uniform};
use crate::bitstream::paramset::{Baps, Faps, ParamSet, ParamState};
use crate::bitstream::settings::EncoderSettings;
use crate::bitstream::state::{BodyState, FaceState};
use crate::bitstream::syntax::{
    FrameRate, PlaneHeader, Timing, BAP_PARAMSET_MASK, END_CODE, FAP_PARAMSET_MASK, FBA_OBJECT_PLANE_START_CODE,
    FBA_OBJECT_START_CODE, STUFFING_BYTE,
};
use crate::fap::FapSequence;

/// Where a frame sits in the built stream.
pub(super) struct FramePos {
    /// First bit (of its plane start code when present).
    pub start: u64,
    /// Bit after it.
    pub end: u64,
    /// A plane start code precedes its header.
    pub start_code: bool,
}

/// A built stream with what the hazard checks need.
pub(super) struct Built {
    /// The bits.
    pub writer: BitWriter,
    /// Frame positions.
    pub frames: Vec<FramePos>,
    /// Every arithmetic segment's end: (frame, segment name, end).
    pub segments: Vec<(usize, &'static str, SegmentEnd)>,
    /// Stuffing bits the arithmetic coder inserted.
    pub stuffed: u64,
}

/// `next_start_code()` (§1.2): a 0 then 1s to the byte boundary, or 0x7F when aligned.
pub(crate) fn next_start_code(w: &mut BitWriter) {
    if w.is_aligned() {
        w.put_bits(STUFFING_BYTE, 8);
    } else {
        w.put_bit(false);
        while !w.is_aligned() {
            w.put_bit(true);
        }
    }
}

/// The symbol index of `sym` in `table`, or an error naming the parameter (`param` is only
/// formatted on failure: labels cost more than the coding itself).
pub(crate) fn symbol_check(
    sym: i64,
    table: &dyn CumTable,
    k: usize,
    param: impl FnOnce() -> String,
) -> Result<usize, EncodeError> {
    if (0..table.symbols() as i64).contains(&sym) {
        Ok(sym as usize)
    } else {
        Err(EncodeError::InvalidValue {
            frame: k,
            number: 0,
            param: format!("{} symbol", param()),
            value: sym,
            min: 0,
            max: table.symbols() as i64 - 1,
        })
    }
}

/// What [`emit`] writes.
pub(super) struct Parts<'a> {
    /// The face input (FAP 1/2 flags that are not coded symbols).
    pub face: &'a FapSequence,
    /// Planned face frames.
    pub plan: &'a [PlannedFrame],
    /// FAP range codes per I frame.
    pub codes: &'a [Option<Codes>],
    /// Planned body frames.
    pub bplan: &'a [PlannedBody],
    /// BAP range codes per I frame.
    pub bcodes: &'a [Option<Codes>],
}

/// The whole stream: object start code, every frame, end code.
pub(super) fn emit<M: AdaptiveModel>(
    parts: &Parts<'_>,
    settings: &EncoderSettings,
    intra: &[bool],
    rate: FrameRate,
    skips: &[u32],
    start_codes: &BTreeSet<usize>,
    sched: &Schedule,
) -> Result<Built, EncodeError> {
    let mut e = Emitter::<M> {
        w: BitWriter::new(),
        enc: ArithEncoder::new(),
        segments: Vec::new(),
        face: FaceState::default(),
        body: BodyState::new(settings.bqp_table),
    };
    e.w.put_bits(FBA_OBJECT_START_CODE, 32);
    let mut frames = Vec::with_capacity(intra.len());
    for (k, &is_intra) in intra.iter().enumerate() {
        let start = e.w.len();
        let fp = parts.plan.get(k);
        let bp = parts.bplan.get(k);
        let sc = settings.plane_start_codes || start_codes.contains(&k);
        if sc {
            next_start_code(&mut e.w);
            e.w.put_bits(FBA_OBJECT_PLANE_START_CODE, 32);
        }
        let skip = skips.get(k).copied().unwrap_or(0);
        let timing = match sched.timing.get(k).copied().flatten() {
            Some(t) => Timing {
                frame_rate: t.frame_rate.filter(|_| is_intra),
                time_code: t.time_code.filter(|_| is_intra),
                ..t
            },
            None => Timing { frame_rate: is_intra.then_some(rate), time_code: None, skip: (skip > 0).then_some(skip) },
        };
        let object_mask =
            if fp.is_some() { FAP_PARAMSET_MASK } else { 0 } | if bp.is_some() { BAP_PARAMSET_MASK } else { 0 };
        let header = PlaneHeader {
            start_code: None,
            is_intra,
            object_mask,
            face_timing: fp.is_some().then_some(timing),
            body_timing: (fp.is_none() && bp.is_some()).then_some(timing),
        };
        header.write(&mut e.w);
        if let Some(p) = fp {
            let q = sched.fap_quant.get(k).copied().unwrap_or(settings.fap_quant);
            e.face_part(parts, settings, k, p, q)?;
        }
        if let Some(p) = bp {
            let q = sched.bap_quant.get(k).copied().unwrap_or(settings.bap_quant);
            e.body_part(parts.bcodes, settings, k, p, q)?;
        }
        frames.push(FramePos { start, end: e.w.len(), start_code: sc });
    }
    next_start_code(&mut e.w);
    e.w.put_bits(END_CODE, 32);
    Ok(Built { writer: e.w, frames, segments: e.segments, stuffed: e.enc.stuffed })
}

/// The writer, the arithmetic coder and both parts' coding state.
struct Emitter<M> {
    w: BitWriter,
    enc: ArithEncoder,
    segments: Vec<(usize, &'static str, SegmentEnd)>,
    face: FaceState<M>,
    body: BodyState<M>,
}

fn intra_codes(codes: &[Option<Codes>], k: usize) -> Result<&Codes, EncodeError> {
    codes
        .get(k)
        .and_then(Option::as_ref)
        .ok_or_else(|| EncodeError::Setting(format!("internal: no ranges for I frame {k}")))
}

impl<M: AdaptiveModel> Emitter<M> {
    /// The face part of frame k: I-frame header and range blocks, the FAP 1 and 2 segments
    /// with their flags, the low-level segment.
    fn face_part(
        &mut self,
        parts: &Parts<'_>,
        settings: &EncoderSettings,
        k: usize,
        p: &PlannedFrame,
        fap_quant: u8,
    ) -> Result<(), EncodeError> {
        if p.params.intra {
            let codes = intra_codes(parts.codes, k)?;
            Faps::write_intra_header(&mut self.w, fap_quant, &p.params.groups, settings.gender);
            self.face.begin_intra(i32::from(fap_quant), &p.rec.mask, p.rec.interpolate_groups);
            write_ranges(&mut self.w, &mut self.face.params, &p.params.mask, codes);
            self.face.reset_models();
            self.face.params.seen_intra = true;
        }
        let f = parts.face.frames.get(k).ok_or_else(|| EncodeError::Setting(format!("internal: no face frame {k}")))?;
        // Mask entries 0 and 1 are FAPs 1 and 2.
        for (fap, name, masked) in [(1u8, "viseme", p.rec.mask[0]), (2u8, "expression", p.rec.mask[1])] {
            if !masked {
                continue;
            }
            let levels: &[i32] = if fap == 1 { &p.viseme } else { &p.expression };
            for (j, &level) in levels.iter().enumerate() {
                let (n_intra, _, offset) = self.face.high_level(fap, j);
                if p.params.intra {
                    let t = Uniform::new(n_intra);
                    let s = symbol_check(i64::from(level), &t, k, || name.to_string())?;
                    self.enc.encode(&mut self.w, &t, s);
                } else {
                    let models = if fap == 1 { &mut self.face.viseme_inter } else { &mut self.face.expression_inter };
                    let m = models
                        .get_mut(j)
                        .ok_or_else(|| EncodeError::Setting("internal: missing high-level model".into()))?;
                    let s = symbol_check(i64::from(level + offset), m, k, || name.to_string())?;
                    self.enc.encode(&mut self.w, m, s);
                    m.update(s);
                }
            }
            self.segments.push((k, name, self.enc.flush(&mut self.w)));
            if fap == 1 {
                self.w.put_bit(f.viseme.def);
            } else {
                self.w.put_bit(f.expression.init_face);
                self.w.put_bit(f.expression.def);
            }
        }
        let end = param_segment(&mut self.w, &mut self.enc, &mut self.face.params, k, &p.params)?;
        self.segments.push((k, Faps::SEGMENT, end));
        Ok(())
    }

    /// The body part of frame k: I-frame header with all four range blocks (VQ-31), then the
    /// BAP segment.
    fn body_part(
        &mut self,
        codes: &[Option<Codes>],
        settings: &EncoderSettings,
        k: usize,
        p: &PlannedBody,
        bap_quant: u8,
    ) -> Result<(), EncodeError> {
        if p.params.intra {
            let codes = intra_codes(codes, k)?;
            Baps::write_intra_header(&mut self.w, bap_quant, &p.params.groups, settings.gender);
            self.body.begin_intra(i32::from(bap_quant), &p.params.mask);
            write_ranges(&mut self.w, &mut self.body, &p.params.mask, codes);
            self.body.reset_models();
            self.body.seen_intra = true;
        }
        let end = param_segment(&mut self.w, &mut self.enc, &mut self.body, k, &p.params)?;
        self.segments.push((k, Baps::SEGMENT, end));
        Ok(())
    }
}

/// The four range blocks of an I frame (I max, I min, P max, P min), applied to the state
/// as the decoder applies them.
pub(super) fn write_ranges<P: ParamSet, M: AdaptiveModel>(
    w: &mut BitWriter,
    state: &mut ParamState<P, M>,
    mask: &[bool],
    codes: &Codes,
) {
    for b in 0..4 {
        let block: Vec<u8> = codes.iter().map(|c| c.get(b).copied().unwrap_or(0)).collect();
        P::write_range_block(w, mask, &block);
        let signalled: Vec<Option<u8>> = block.iter().map(|&c| Some(c)).collect();
        state.apply_range_codes(b, &signalled);
    }
}

/// The segment of a parameter set: every masked parameter in coding order, its level as a
/// symbol of the uniform I-range table (intra) or of its adaptive P-range model (then
/// updated). Returns the segment's end for the hazard checks.
pub(super) fn param_segment<P: ParamSet, M: AdaptiveModel>(
    w: &mut BitWriter,
    enc: &mut ArithEncoder,
    state: &mut ParamState<P, M>,
    k: usize,
    p: &PlannedParams<P>,
) -> Result<SegmentEnd, EncodeError> {
    let ParamState { order, ranges, inter, .. } = state;
    for &i in order.iter() {
        // The order only holds indices of the P::COUNT-entry state and plan.
        let (Some(&r), Some(&level)) = (ranges.get(i), p.levels.get(i)) else {
            return Err(EncodeError::Setting(format!("internal: {}index {i} outside the state", P::PREFIX)));
        };
        if p.intra {
            let t = Uniform::new(r.intra_symbols());
            let s = symbol_check(i64::from(level) - i64::from(r.i_min), &t, k, || P::label(i))?;
            enc.encode(w, &t, s);
        } else {
            let m = inter
                .get_mut(i)
                .and_then(Option::as_mut)
                .ok_or_else(|| EncodeError::Setting(format!("internal: missing {}model", P::PREFIX)))?;
            let s = symbol_check(i64::from(level) - i64::from(r.p_min), m, k, || P::label(i))?;
            enc.encode(w, m, s);
            m.update(s);
        }
    }
    Ok(enc.flush(w))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bitstream::bits::BitReader;
    use crate::bitstream::model::FenwickModel;
    use crate::bitstream::syntax::BapRangeBlock;

    #[test]
    fn next_start_code_stuffs_to_the_byte_boundary() {
        let mut w = BitWriter::new();
        next_start_code(&mut w);
        assert_eq!(w.clone().into_bytes(), [0x7F]);
        w.put_bits(0b101, 3);
        next_start_code(&mut w);
        assert_eq!(w.into_bytes(), [0x7F, 0b1010_1111]);
    }

    #[test]
    fn symbols_outside_the_table_are_errors_naming_the_parameter() {
        let t = Uniform::new(5);
        assert_eq!(symbol_check(4, &t, 0, || unreachable!()).unwrap(), 4);
        match symbol_check(5, &t, 3, || "FAP 3 open_jaw".into()) {
            Err(EncodeError::InvalidValue { frame: 3, param, value: 5, max: 4, .. }) => {
                assert_eq!(param, "FAP 3 open_jaw symbol")
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn body_range_blocks_are_read_back_as_written() {
        let mut state = BodyState::<FenwickModel>::new(Default::default());
        let mut mask = vec![false; Baps::COUNT];
        mask[3] = true;
        mask[200] = true;
        state.begin_intra(1, &mask);
        let mut codes = vec![[0u8; 4]; Baps::COUNT];
        codes[3] = [31, 30, 2, 1];
        codes[200] = [5, 6, 7, 8];
        let mut w = BitWriter::new();
        write_ranges(&mut w, &mut state, &mask, &codes);
        let bytes = w.into_bytes();
        let mut r = BitReader::new(&bytes);
        for (c3, c200) in codes[3].into_iter().zip(codes[200]) {
            let block = BapRangeBlock::read(&mut r, &mask).unwrap();
            assert!(block.markers_ok);
            assert_eq!((block.codes[3], block.codes[200], block.codes[4]), (Some(c3), Some(c200), None));
        }
        assert_eq!(state.unsignalled(), None);
        assert_eq!(state.ranges[3].i_max, 1860);
        assert_eq!(state.ranges[200].p_min, -8 * 60);
    }

    #[test]
    fn a_p_segment_refuses_a_level_outside_its_model() {
        let mut state = BodyState::<FenwickModel>::new(Default::default());
        let mut mask = vec![false; Baps::COUNT];
        mask[3] = true;
        state.begin_intra(1, &mask);
        let mut codes = vec![[0u8; 4]; Baps::COUNT];
        codes[3] = [1, 1, 1, 1]; // +-60 levels
        write_ranges(&mut BitWriter::new(), &mut state, &mask, &codes);
        state.reset_models();
        let groups = Baps::group_masks(&mask, 0, Default::default());
        let mut levels = vec![0; Baps::COUNT];
        levels[3] = 60;
        let p = PlannedParams::<Baps> { intra: false, groups, mask: mask.clone(), levels: levels.clone() };
        let (mut w, mut enc) = (BitWriter::new(), ArithEncoder::new());
        assert!(param_segment(&mut w, &mut enc, &mut state, 1, &p).is_ok());
        levels[3] = 61;
        let p = PlannedParams::<Baps> { levels, ..p };
        match param_segment(&mut w, &mut enc, &mut state, 2, &p) {
            Err(EncodeError::InvalidValue { frame: 2, value: 121, max: 120, .. }) => {}
            other => panic!("{other:?}"),
        }
    }
}
