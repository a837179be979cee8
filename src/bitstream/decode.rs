//! The decoder: plane headers, I-frame face headers, the three arithmetic segments and the
//! reconstruction (§1–§5), following the visage decoder's behaviour (§0.5 rule 1).
//!
//! [`decode`] never panics and always terminates: every frame consumes at least three bits,
//! reads past the end are errors, and the number of frames is capped by
//! [`DecoderOptions::max_frames`]. It returns every frame decoded before the first error.

use super::arith::{ArithDecoder, ArithError};
use super::bits::{peek_position, BitReader, EndOfData};
use super::error::{DecodeError, ErrorKind};
use super::model::{AdaptiveModel, CumTable, FenwickModel};
use super::paramset::{Baps, ParamSet, ParamState};
use super::settings::DecoderOptions;
use super::state::{BodyState, FaceState, EXPRESSION_FIELDS, MAX_EXPRESSION, MAX_VISEME, VISEME_FIELDS};
use super::syntax::{
    is_plane_start_code, BodyIntraHeader, FaceIntraHeader, MaskType, PlaneHeader, TimeCode, DCT_CODING_TYPE, END_CODE,
    FBA_OBJECT_START_CODE, LEGACY_OBJECT_START_CODE, RANGE_BLOCK_NAMES, STUFFING_BYTE,
};
use crate::bap::{BapFrame, BapSequence};
use crate::fap::{ExpressionParams, FapFrame, FapSequence, VisemeParams};

/// Frame rate before any header sets one (VQ-5).
pub const DEFAULT_FRAME_RATE: f64 = 30.0;

/// Per-frame metadata.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FrameInfo {
    /// Index in decoding order.
    pub index: usize,
    /// Frame number: decoded index counting skipped frames.
    pub number: u32,
    /// Bit offset of the frame (of its plane start code when present).
    pub bit_offset: u64,
    /// Length in bits (up to the next frame or the end-code stuffing).
    pub bit_len: u64,
    /// A plane start code preceded the header.
    pub start_code: bool,
    /// I frame.
    pub is_intra: bool,
    /// fba_object_mask.
    pub object_mask: u8,
    /// Presentation time in ms (`None` while the frame rate is 0).
    pub pts_ms: Option<f64>,
    /// Frames skipped after this one.
    pub skip: u32,
}

/// One decoded symbol, for the trace.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SymbolTrace {
    /// Parameter ("FAP 3 open_jaw", "viseme_blend").
    pub param: String,
    /// Symbol index.
    pub symbol: u32,
    /// Alphabet size.
    pub alphabet: u32,
    /// Level (low-level FAPs, blend, intensity) or value/difference (selects).
    pub level: i64,
    /// Reconstructed value.
    pub value: i64,
}

/// One arithmetic segment, for the trace.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SegmentTrace {
    /// "viseme", "expression", "fap".
    pub name: &'static str,
    /// First bit.
    pub start_bit: u64,
    /// Bit after the segment (after the rewind).
    pub end_bit: u64,
    /// Symbols in order.
    pub symbols: Vec<SymbolTrace>,
}

/// Ranges in force after an I frame, for the trace: (FAP, I min, I max, P min, P max) in levels.
pub type RangeTrace = (u8, i32, i32, i32, i32);

/// The syntax trace of one frame.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FrameTrace {
    /// Metadata.
    pub info: FrameInfo,
    /// The plane header.
    pub header: PlaneHeader,
    /// The face I-frame header.
    pub face_intra: Option<FaceIntraHeader>,
    /// The body I-frame header.
    pub body_intra: Option<BodyIntraHeader>,
    /// BAP ranges in force (body I frames): (BAP, I min, I max, P min, P max).
    pub bap_ranges: Vec<(u16, i32, i32, i32, i32)>,
    /// The reconstructed BAP frame.
    pub body: Option<BapFrame>,
    /// Ranges in force (I frames).
    pub ranges: Vec<RangeTrace>,
    /// Segments.
    pub segments: Vec<SegmentTrace>,
    /// Raw bits between segments (name, value).
    pub raw_bits: Vec<(&'static str, bool)>,
    /// The reconstructed frame.
    pub frame: FapFrame,
}

/// Everything [`decode`] produces.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DecodeOutput {
    /// Decoded frames of the face part (frames that carry FAPs).
    pub sequence: FapSequence,
    /// Decoded frames of the body part (frames that carry BAPs).
    pub body: BapSequence,
    /// Metadata per frame.
    pub frames: Vec<FrameInfo>,
    /// Syntax trace (when [`DecoderOptions::trace`]).
    pub trace: Vec<FrameTrace>,
    /// Non-fatal findings (wrong marker bits, stuffing values...).
    pub warnings: Vec<String>,
    /// Bit offset of the end code, when reached.
    pub end_bit: Option<u64>,
    /// Why decoding stopped early.
    pub error: Option<DecodeError>,
    /// Damaged stretches the decoder skipped to resynchronise ([`DecoderOptions::resync`]).
    pub resyncs: Vec<Resync>,
}

/// One resynchronisation: the error that damaged a frame and where decoding went on.
///
/// The stream has no frame boundaries outside its arithmetic data, so the only safe place to
/// resume is a byte-aligned plane start code (§1.2) whose frame is intra: a P frame there would
/// predict from values that were lost, a silent wrong answer. Face and body state both wait for
/// their next I frame. Frame numbers after the gap count `frames_lost` frames as skipped.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Resync {
    /// The error in the damaged frame.
    pub error: DecodeError,
    /// Bit offset of the plane start code where decoding resumed.
    pub resumed_at: u64,
    /// Frames lost, at least: the damaged one plus every plane start code skipped over (exact
    /// when every frame has a start code, as `fba encode --plane-start-codes` writes).
    pub frames_lost: usize,
}

/// Decode a stream with the fast model.
pub fn decode(bytes: &[u8], options: &DecoderOptions) -> DecodeOutput {
    decode_with::<FenwickModel>(bytes, options)
}

/// Decode a stream with a chosen model implementation (the bench and the tests compare
/// [`super::model::LinearModel`] with the default).
pub fn decode_with<M: AdaptiveModel>(bytes: &[u8], options: &DecoderOptions) -> DecodeOutput {
    let mut d = Decoder::<M>::new(bytes, options);
    let error = d.run().err();
    DecodeOutput {
        sequence: FapSequence {
            name: String::new(),
            frame_rate: d.first_rate.unwrap_or(DEFAULT_FRAME_RATE),
            frames: d.out_frames,
        },
        body: BapSequence {
            name: String::new(),
            frame_rate: d.first_rate.unwrap_or(DEFAULT_FRAME_RATE),
            frames: d.out_body,
        },
        frames: d.infos,
        trace: d.trace,
        warnings: d.warnings,
        end_bit: d.end_bit,
        error,
        resyncs: d.resyncs,
    }
}

struct Decoder<'a, 'o, M> {
    r: BitReader<'a>,
    opts: &'o DecoderOptions,
    face: FaceState<M>,
    body: BodyState<M>,
    out_body: Vec<BapFrame>,
    frames_seen: usize,
    rate: f64,
    first_rate: Option<f64>,
    next_pts: f64,
    next_number: u64,
    time_code: Option<TimeCode>,
    out_frames: Vec<FapFrame>,
    infos: Vec<FrameInfo>,
    trace: Vec<FrameTrace>,
    warnings: Vec<String>,
    end_bit: Option<u64>,
    resyncs: Vec<Resync>,
}

fn truncated(what: &'static str) -> impl Fn(EndOfData) -> DecodeError {
    move |e| DecodeError::Truncated { bit: e.pos, what }
}

fn arith_error(frame: usize, segment: &'static str) -> impl Fn(ArithError) -> DecodeError {
    move |e| match e {
        ArithError::EndOfData(bit) => DecodeError::Truncated { bit, what: segment_what(segment) },
        ArithError::Stuffing(bit) => DecodeError::Stuffing { bit, frame, segment },
        ArithError::Desync(bit) => DecodeError::ArithDesync { bit, frame, segment },
    }
}

fn segment_what(segment: &'static str) -> &'static str {
    match segment {
        "viseme" => "the viseme segment",
        "expression" => "the expression segment",
        "bap" => "the BAP segment",
        _ => "the FAP segment",
    }
}

impl<'a, 'o, M: AdaptiveModel> Decoder<'a, 'o, M> {
    fn new(bytes: &'a [u8], opts: &'o DecoderOptions) -> Self {
        Decoder {
            r: BitReader::new(bytes),
            opts,
            face: FaceState::default(),
            body: BodyState::new(opts.bqp_table),
            out_body: Vec::new(),
            frames_seen: 0,
            rate: DEFAULT_FRAME_RATE,
            first_rate: None,
            next_pts: 0.0,
            next_number: 0,
            time_code: None,
            out_frames: Vec::new(),
            infos: Vec::new(),
            trace: Vec::new(),
            warnings: Vec::new(),
            end_bit: None,
            resyncs: Vec::new(),
        }
    }

    fn run(&mut self) -> Result<(), DecodeError> {
        let code = self.r.read_bits(32).map_err(truncated("fba_object_start_code"))?;
        if code != FBA_OBJECT_START_CODE && code != LEGACY_OBJECT_START_CODE {
            return Err(DecodeError::BadStartCode { bit: 0, found: code });
        }
        loop {
            let pos = self.r.pos();
            let peek = peek_position(pos);
            let word = self.r.peek32(peek);
            if word.is_none() {
                // No room for a frame and the end code: the stream is cut (or lacks its end).
                return Err(DecodeError::Truncated { bit: self.r.len(), what: "the end code" });
            }
            if word == Some(END_CODE) {
                self.check_stuffing(pos, peek)?;
                self.end_bit = Some(peek);
                if let Some(last) = self.infos.last_mut() {
                    last.bit_len = pos - last.bit_offset;
                }
                return Ok(());
            }
            if self.frames_seen >= self.opts.max_frames {
                return Err(DecodeError::FrameLimit { bit: pos, limit: self.opts.max_frames });
            }
            match self.frame(pos) {
                Ok(()) => {}
                Err(e) if self.opts.resync && e.kind() == ErrorKind::BadInput => self.resync(pos, e)?,
                Err(e) => return Err(e),
            }
        }
    }

    /// After `error` in the frame at `pos`: find the next byte-aligned plane start code whose
    /// frame is intra and position the reader so that the main loop decodes it. No such place
    /// before the end code: the error stands.
    fn resync(&mut self, pos: u64, error: DecodeError) -> Result<(), DecodeError> {
        let mut byte = error.bit().max(pos + 1).div_ceil(8);
        let mut skipped_start_codes = 0usize;
        loop {
            let at = byte.saturating_mul(8);
            let Some(word) = self.r.peek32(at) else { return Err(error) };
            if word == END_CODE {
                // Nothing resumed before the end: the error stands (how many frames were lost is
                // unknown without start codes).
                return Err(error);
            }
            if is_plane_start_code(word) {
                let mut probe = self.r.clone();
                probe.seek(at + 32);
                if PlaneHeader::read(&mut probe).is_ok_and(|h| h.is_intra && (h.has_faps() || h.has_baps())) {
                    let frames_lost = 1 + skipped_start_codes;
                    self.resyncs.push(Resync { error, resumed_at: at, frames_lost });
                    self.face.params.seen_intra = false;
                    self.body.seen_intra = false;
                    self.next_number = self.next_number.saturating_add(frames_lost as u64);
                    // The main loop peeks one byte past an aligned position (§1.2).
                    self.r.seek(at - 8);
                    return Ok(());
                }
                skipped_start_codes += 1;
                byte += 4;
                continue;
            }
            byte += 1;
        }
    }

    /// VQ-2: the visage decoder does not check the stuffing; strict mode does.
    fn check_stuffing(&mut self, from: u64, to: u64) -> Result<(), DecodeError> {
        let mut r = self.r.clone();
        r.seek(from);
        let n = (to - from) as u32;
        let bits = r.read_bits(n).map_err(truncated("next_start_code stuffing"))?;
        let expected = if n == 8 { STUFFING_BYTE } else { (1 << (n - 1)) - 1 };
        if bits != expected {
            let msg = format!(
                "bit {from}: stuffing before the end code is {bits:0n$b}, expected {expected:0n$b}",
                n = n as usize
            );
            if self.opts.strict {
                return Err(DecodeError::Marker {
                    bit: from,
                    frame: self.out_frames.len(),
                    what: "next_start_code stuffing",
                });
            }
            self.warnings.push(msg);
        }
        Ok(())
    }

    fn frame(&mut self, pos: u64) -> Result<(), DecodeError> {
        let index = self.frames_seen;
        let peek = peek_position(pos);
        let mut start_code = None;
        if let Some(code) = self.r.peek32(peek).filter(|&c| is_plane_start_code(c)) {
            self.r.seek(peek + 32);
            start_code = Some(code);
        }
        let mut header = PlaneHeader::read(&mut self.r).map_err(truncated("fba_object_plane_header"))?;
        header.start_code = start_code;
        let mut tr = FrameTraceBuilder::new(self.opts.trace);
        let mut frame = FapFrame::new(0);
        if header.has_faps() {
            self.face_part(index, header.is_intra, &mut frame, &mut tr)?;
        }
        let mut body = BapFrame::new(0);
        if header.has_baps() {
            self.body_part(index, header.is_intra, &mut body, &mut tr)?;
        }

        // Timing (§1.3, VQ-4, VQ-5).
        let timing = header.timing().copied().unwrap_or_default();
        if header.is_intra && (header.has_faps() || header.has_baps()) {
            if let Some(fr) = timing.frame_rate {
                self.rate = if header.has_faps() || !self.opts.visage_body_rate {
                    fr.rate(self.opts.visage_zero_rate)
                } else {
                    f64::from(fr.frame_rate) // VQ-29
                };
                self.first_rate.get_or_insert(self.rate);
            }
            self.time_code = timing.time_code;
        }
        let pts = match self.time_code {
            Some(tc) => Some(tc.millis()),
            None => (self.rate > 0.0).then_some(self.next_pts),
        };
        let skip = timing.skip.unwrap_or(0);
        if self.rate > 0.0 {
            self.next_pts += (f64::from(skip) + 1.0) * 1000.0 / self.rate;
        }
        let number = u32::try_from(self.next_number).unwrap_or(u32::MAX);
        self.next_number = self.next_number.saturating_add(u64::from(skip) + 1);
        frame.number = number;
        body.number = number;

        if let Some(prev) = self.infos.last_mut() {
            prev.bit_len = pos - prev.bit_offset;
        }
        let info = FrameInfo {
            index,
            number,
            bit_offset: pos,
            bit_len: self.r.pos() - pos,
            start_code: start_code.is_some(),
            is_intra: header.is_intra,
            object_mask: header.object_mask,
            pts_ms: pts,
            skip,
        };
        let has = (header.has_faps(), header.has_baps());
        if let Some(t) = tr.finish(info.clone(), header, has.0.then_some(&frame), has.1.then_some(&body)) {
            self.trace.push(t);
        }
        self.infos.push(info);
        self.frames_seen += 1;
        if has.0 {
            self.out_frames.push(frame);
        }
        if has.1 {
            self.out_body.push(body);
        }
        Ok(())
    }

    fn face_part(
        &mut self,
        index: usize,
        intra: bool,
        frame: &mut FapFrame,
        tr: &mut FrameTraceBuilder,
    ) -> Result<(), DecodeError> {
        if intra {
            let at = self.r.pos();
            let mut h = FaceIntraHeader::read(&mut self.r).map_err(truncated("the face I-frame header"))?;
            if let Some(g) = h.groups.iter().position(|g| !g.marker) {
                if self.opts.strict {
                    return Err(DecodeError::Marker { bit: at, frame: index, what: "group mask" });
                }
                self.warnings.push(format!("frame {index}: group {} marker bit is 0 (VQ-6, ignored)", g + 1));
            }
            if h.coding_type == DCT_CODING_TYPE {
                return Err(DecodeError::UnsupportedDct { bit: self.r.pos() - 1, frame: index });
            }
            self.face.begin_intra(i32::from(h.fap_quant), &h.mask(), h.interpolate_groups());
            h.read_ranges(&mut self.r).map_err(truncated("the new-range blocks"))?;
            let blocks = h.ranges.each_ref().map(|b| b.as_ref().map(|b| (b.codes.as_slice(), b.markers_ok)));
            apply_range_blocks(&mut self.face.params, blocks, self.opts, &mut self.warnings, index, at)?;
            self.face.reset_models();
            self.face.params.seen_intra = true;
            if tr.on {
                tr.ranges = self
                    .face
                    .params
                    .masked_ranges()
                    .map(|(i, r)| (i as u8 + 1, r.i_min, r.i_max, r.p_min, r.p_max))
                    .collect();
            }
            tr.face_intra = Some(h);
        } else if !self.face.params.seen_intra {
            return Err(DecodeError::PFrameBeforeIntra { bit: self.r.pos(), frame: index });
        }

        for (m, &v) in frame.mask.iter_mut().zip(&self.face.params.mask) {
            *m = v;
        }
        frame.interpolate_groups = self.face.interpolate_groups;
        if frame.mask[0] {
            let vals = self.high_level_segment(index, intra, 1, tr)?;
            let def = self.r.read_bit().map_err(truncated("viseme_def"))?;
            tr.raw("viseme_def", def);
            frame.viseme = VisemeParams {
                select1: self.field_u8(index, VISEME_FIELDS[0], vals[0], MAX_VISEME)?,
                select2: self.field_u8(index, VISEME_FIELDS[1], vals[1], MAX_VISEME)?,
                blend: self.field_u8(index, VISEME_FIELDS[2], vals[2], i32::from(u8::MAX))?,
                def,
            };
        }
        if frame.mask[1] {
            let vals = self.high_level_segment(index, intra, 2, tr)?;
            let init_face = self.r.read_bit().map_err(truncated("init_face"))?;
            let def = self.r.read_bit().map_err(truncated("expression_def"))?;
            tr.raw("init_face", init_face);
            tr.raw("expression_def", def);
            frame.expression = ExpressionParams {
                select1: self.field_u8(index, EXPRESSION_FIELDS[0], vals[0], MAX_EXPRESSION)?,
                intensity1: self.field_u8(index, EXPRESSION_FIELDS[1], vals[1], i32::from(u8::MAX))?,
                select2: self.field_u8(index, EXPRESSION_FIELDS[2], vals[2], MAX_EXPRESSION)?,
                intensity2: self.field_u8(index, EXPRESSION_FIELDS[3], vals[3], i32::from(u8::MAX))?,
                init_face,
                def,
            };
        }
        param_segment(&mut self.r, self.opts, &mut self.face.params, index, intra, &mut frame.values, tr)
    }

    /// A viseme/expression field must fit a `u8`; strict mode also enforces the select
    /// domain (0–14, 0–6).
    fn field_u8(&self, frame: usize, param: &str, value: i32, domain_max: i32) -> Result<u8, DecodeError> {
        let max = if self.opts.strict { domain_max } else { i32::from(u8::MAX) };
        if (0..=max).contains(&value) {
            Ok(value as u8)
        } else {
            Err(DecodeError::ValueOutOfRange {
                bit: self.r.pos(),
                frame,
                param: param.to_string(),
                value: i64::from(value),
                min: 0,
                max: i64::from(max),
            })
        }
    }

    /// Segment A (fap 1) or B (fap 2): returns the reconstructed sub-fields.
    fn high_level_segment(
        &mut self,
        index: usize,
        intra: bool,
        fap: u8,
        tr: &mut FrameTraceBuilder,
    ) -> Result<[i32; 4], DecodeError> {
        let (name, fields): (&'static str, &[&str]) =
            if fap == 1 { ("viseme", &VISEME_FIELDS) } else { ("expression", &EXPRESSION_FIELDS) };
        let err = arith_error(index, name);
        let start = self.r.pos();
        let mut dec = ArithDecoder::start(&mut self.r, self.opts.rewind).map_err(&err)?;
        let step = self.face.high_level_step();
        // One value per field (3 for visemes, 4 for expressions).
        let mut out = [0i32; 4];
        let mut symbols = Vec::new();
        for ((k, field), slot) in fields.iter().enumerate().zip(out.iter_mut()) {
            let (n_intra, _, offset) = self.face.high_level(fap, k);
            let select = super::state::is_select(fap, k);
            let prev = if fap == 1 { self.face.viseme_rec.get(k) } else { self.face.expression_rec.get(k) };
            let prev = prev.copied().unwrap_or(0);
            let (sym, alphabet) = if intra {
                let t = super::model::Uniform::new(n_intra);
                (dec.decode(&mut self.r, &t).map_err(&err)?, n_intra)
            } else {
                let models = if fap == 1 { &mut self.face.viseme_inter } else { &mut self.face.expression_inter };
                let m =
                    models.get_mut(k).ok_or(DecodeError::ArithDesync { bit: start, frame: index, segment: name })?;
                let s = dec.decode(&mut self.r, m).map_err(&err)?;
                let n = m.symbols();
                m.update(s);
                (s, n)
            };
            let level = if intra { sym as i32 } else { sym as i32 - offset };
            let delta = if select { level } else { super::quant::dequantise(level, step) };
            let value = if intra { delta } else { prev.saturating_add(delta) };
            let rec = if fap == 1 { self.face.viseme_rec.get_mut(k) } else { self.face.expression_rec.get_mut(k) };
            if let Some(rec) = rec {
                *rec = value;
            }
            if tr.on {
                symbols.push(SymbolTrace {
                    param: field.to_string(),
                    symbol: sym as u32,
                    alphabet: alphabet as u32,
                    level: i64::from(level),
                    value: i64::from(value),
                });
            }
            *slot = value;
        }
        dec.finish(&mut self.r).map_err(&err)?;
        tr.segment(name, start, self.r.pos(), symbols);
        Ok(out)
    }

    /// The body part (§1.6): I-frame header with range blocks, then the BAP segment.
    fn body_part(
        &mut self,
        index: usize,
        intra: bool,
        frame: &mut BapFrame,
        tr: &mut FrameTraceBuilder,
    ) -> Result<(), DecodeError> {
        if intra {
            let at = self.r.pos();
            let mut h = BodyIntraHeader::read(&mut self.r).map_err(truncated("the body I-frame header"))?;
            if let Some(g) = h.groups.iter().position(|g| g.mask_type == MaskType::Interpolate) {
                return Err(DecodeError::BadBapMaskType { bit: at, frame: index, group: g + 1 });
            }
            if let Some(g) = h.groups.iter().position(|g| !g.marker) {
                if self.opts.strict {
                    return Err(DecodeError::Marker { bit: at, frame: index, what: "BAP group mask" });
                }
                self.warnings.push(format!("frame {index}: BAP group {} marker bit is 0 (ignored)", g + 1));
            }
            if h.coding_type == DCT_CODING_TYPE {
                return Err(DecodeError::UnsupportedDct { bit: self.r.pos() - 5, frame: index });
            }
            self.body.begin_intra(i32::from(h.bap_quant), &h.mask());
            h.read_ranges(&mut self.r).map_err(truncated("the BAP range blocks"))?;
            let blocks = h.ranges.each_ref().map(|b| b.as_ref().map(|b| (b.codes.as_slice(), b.markers_ok)));
            apply_range_blocks(&mut self.body, blocks, self.opts, &mut self.warnings, index, at)?;
            if let Some(b) = self.body.unsignalled() {
                return Err(DecodeError::UnsignalledBapRange {
                    bit: self.r.pos(),
                    frame: index,
                    param: Baps::label(b),
                });
            }
            self.body.reset_models();
            self.body.seen_intra = true;
            if tr.on {
                tr.bap_ranges = self
                    .body
                    .masked_ranges()
                    .map(|(i, r)| (i as u16 + 1, r.i_min, r.i_max, r.p_min, r.p_max))
                    .collect();
            }
            tr.body_intra = Some(h);
        } else if !self.body.seen_intra {
            return Err(DecodeError::PFrameBeforeIntra { bit: self.r.pos(), frame: index });
        }
        frame.mask.clone_from(&self.body.mask);
        param_segment(&mut self.r, self.opts, &mut self.body, index, intra, &mut frame.values, tr)
    }
}

/// One range block as read: its codes (`None` where a parameter has no code) and whether its
/// marker bits were right; `None` when the I frame did not send the block.
type ReadRangeBlock<'a> = Option<(&'a [Option<u8>], bool)>;

/// The range blocks of a part's I frame applied to its state, marker bits checked (a wrong
/// marker is a warning, an error in strict mode).
fn apply_range_blocks<P: ParamSet, M: AdaptiveModel>(
    state: &mut ParamState<P, M>,
    blocks: [ReadRangeBlock<'_>; 4],
    opts: &DecoderOptions,
    warnings: &mut Vec<String>,
    index: usize,
    at: u64,
) -> Result<(), DecodeError> {
    for (k, (block, block_name)) in blocks.into_iter().zip(RANGE_BLOCK_NAMES).enumerate() {
        let Some((codes, markers_ok)) = block else { continue };
        if !markers_ok {
            if opts.strict {
                let what = if P::PREFIX.is_empty() { "range block" } else { "BAP range block" };
                return Err(DecodeError::Marker { bit: at, frame: index, what });
            }
            warnings.push(format!("frame {index}: {}{block_name} range block marker bit is 0 (ignored)", P::PREFIX));
        }
        state.apply_range_codes(k, codes);
    }
    Ok(())
}

/// The segment of a parameter set (segment C of the face part, the BAP segment): every masked
/// parameter in coding order, reconstructed into `values` and the state.
fn param_segment<P: ParamSet, M: AdaptiveModel>(
    r: &mut BitReader<'_>,
    opts: &DecoderOptions,
    state: &mut ParamState<P, M>,
    index: usize,
    intra: bool,
    values: &mut [i32],
    tr: &mut FrameTraceBuilder,
) -> Result<(), DecodeError> {
    let err = arith_error(index, P::SEGMENT);
    let start = r.pos();
    let mut dec = ArithDecoder::start(r, opts.rewind).map_err(&err)?;
    let mut symbols = Vec::new();
    let ParamState { order, steps, ranges, inter, rec, .. } = state;
    for &i in order.iter() {
        // The order only holds indices of the P::COUNT-entry state.
        let (Some(&range), Some(&step), Some(previous)) = (ranges.get(i), steps.get(i), rec.get_mut(i)) else {
            return Err(DecodeError::ArithDesync { bit: start, frame: index, segment: P::SEGMENT });
        };
        let p = Param { index, segment: P::SEGMENT, start, label: || P::label(i) };
        let model = inter.get_mut(i).and_then(Option::as_mut);
        let (value, sym) = decode_parameter(&mut dec, r, intra, range, step, *previous, model, &p)?;
        *previous = value;
        if let Some(v) = values.get_mut(i) {
            *v = value;
        }
        if tr.on {
            symbols.push(sym(P::label(i)));
        }
    }
    dec.finish(r).map_err(&err)?;
    tr.segment(P::SEGMENT, start, r.pos(), symbols);
    Ok(())
}

/// Where a parameter's symbol sits, for errors and the trace.
struct Param<L> {
    index: usize,
    segment: &'static str,
    start: u64,
    label: L,
}

/// One low-level FAP or BAP of a segment (§3.3, §1.6.4): its symbol from the uniform I-range
/// table (intra) or the adaptive P-range model (then updated), and the reconstruction from the
/// previous value. Returns the value and a trace builder for the symbol.
#[allow(clippy::too_many_arguments)]
fn decode_parameter<M: AdaptiveModel, L: Fn() -> String>(
    dec: &mut ArithDecoder,
    r: &mut BitReader<'_>,
    intra: bool,
    range: super::state::Ranges,
    step: i32,
    previous: i32,
    inter: Option<&mut M>,
    p: &Param<L>,
) -> Result<(i32, impl FnOnce(String) -> SymbolTrace), DecodeError> {
    let err = arith_error(p.index, p.segment);
    let (sym, alphabet, level) = if intra {
        let t = super::model::Uniform::new(range.intra_symbols());
        let s = dec.decode(r, &t).map_err(&err)?;
        (s, t.symbols(), s as i32 + range.i_min)
    } else {
        let m = inter.ok_or(DecodeError::ArithDesync { bit: p.start, frame: p.index, segment: p.segment })?;
        let s = dec.decode(r, m).map_err(&err)?;
        let n = m.symbols();
        m.update(s);
        (s, n, s as i32 + range.p_min)
    };
    let delta = i64::from(level) * i64::from(if step == 0 { 1 } else { step });
    let wide = if intra { delta } else { i64::from(previous) + delta };
    let value = i32::try_from(wide).map_err(|_| DecodeError::ValueOutOfRange {
        bit: r.pos(),
        frame: p.index,
        param: (p.label)(),
        value: wide,
        min: i64::from(i32::MIN),
        max: i64::from(i32::MAX),
    })?;
    let trace = move |param| SymbolTrace {
        param,
        symbol: sym as u32,
        alphabet: alphabet as u32,
        level: i64::from(level),
        value: i64::from(value),
    };
    Ok((value, trace))
}

/// Collects the trace of one frame when tracing is on.
struct FrameTraceBuilder {
    on: bool,
    face_intra: Option<FaceIntraHeader>,
    body_intra: Option<BodyIntraHeader>,
    ranges: Vec<RangeTrace>,
    bap_ranges: Vec<(u16, i32, i32, i32, i32)>,
    segments: Vec<SegmentTrace>,
    raw_bits: Vec<(&'static str, bool)>,
}

impl FrameTraceBuilder {
    fn new(on: bool) -> Self {
        FrameTraceBuilder {
            on,
            face_intra: None,
            body_intra: None,
            ranges: Vec::new(),
            bap_ranges: Vec::new(),
            segments: Vec::new(),
            raw_bits: Vec::new(),
        }
    }

    fn raw(&mut self, name: &'static str, value: bool) {
        if self.on {
            self.raw_bits.push((name, value));
        }
    }

    fn segment(&mut self, name: &'static str, start_bit: u64, end_bit: u64, symbols: Vec<SymbolTrace>) {
        if self.on {
            self.segments.push(SegmentTrace { name, start_bit, end_bit, symbols });
        }
    }

    fn finish(
        self,
        info: FrameInfo,
        header: PlaneHeader,
        frame: Option<&FapFrame>,
        body: Option<&BapFrame>,
    ) -> Option<FrameTrace> {
        self.on.then(|| FrameTrace {
            info,
            header,
            face_intra: self.face_intra,
            body_intra: self.body_intra,
            ranges: self.ranges,
            bap_ranges: self.bap_ranges,
            segments: self.segments,
            raw_bits: self.raw_bits,
            frame: frame.cloned().unwrap_or_default(),
            body: body.cloned(),
        })
    }
}
