//! Plain structs for the fixed-length syntax of the FBA stream (§1.1–§1.4, §4.2), with their
//! readers and writers side by side so the two directions cannot drift apart. Nothing here
//! knows about quantisation, prediction or the arithmetic coder.

use super::bits::{BitReader, BitWriter, EndOfData};
use crate::bap::tables::{BAP_GROUPS, NUM_BAPS, NUM_BAP_GROUPS};
use crate::fap::tables::{group_index_ranges, GROUP_START, NUM_FAPS, NUM_FAP_GROUPS};

/// `fba_object_start_code` (§1.1).
pub const FBA_OBJECT_START_CODE: u32 = 0x0000_01BA;
/// `fba_object_plane_start_code`.
pub const FBA_OBJECT_PLANE_START_CODE: u32 = 0x0000_01BB;
/// `visual_object_sequence_end_code`, the stream's end code.
pub const END_CODE: u32 = 0x0000_01B1;
/// Legacy object start code accepted by the visage decoder (VQ-1).
pub const LEGACY_OBJECT_START_CODE: u32 = 0x0000_0101;
/// Legacy plane start code accepted by the visage decoder (VQ-1).
pub const LEGACY_PLANE_START_CODE: u32 = 0x0000_0103;
/// `next_start_code()` stuffing when already byte-aligned (§1.2).
pub const STUFFING_BYTE: u32 = 0x7F;
/// fba_object_mask bit: FAPs present.
pub const FAP_PARAMSET_MASK: u8 = 1;
/// fba_object_mask bit: BAPs present.
pub const BAP_PARAMSET_MASK: u8 = 2;
/// coding_type: predictive (the only one implemented, §7).
pub const PREDICTIVE_CODING_TYPE: u8 = 0;
/// coding_type: DCT / segment coding (unsupported, VQ-23).
pub const DCT_CODING_TYPE: u8 = 1;
/// Nibble value that announces another skip nibble (§1.3 row 5a).
pub const SKIP_CONTINUE: u32 = 15;

/// Whether a 32-bit word is a plane start code the decoder accepts (VQ-1).
pub fn is_plane_start_code(word: u32) -> bool {
    word == FBA_OBJECT_PLANE_START_CODE || word == LEGACY_PLANE_START_CODE
}

/// Frame-rate fields (§1.3 rows 3a–3c).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct FrameRate {
    /// Integer part, 0–255.
    pub frame_rate: u8,
    /// Fraction in 1/16, 0–15.
    pub seconds: u8,
    /// Multiply by 1000/1001.
    pub frequency_offset: bool,
}

impl FrameRate {
    /// The rate these fields give: `frame_rate + seconds/16`, times 1000/1001 with
    /// frequency_offset. `visage_zero_offset` reproduces VQ-4 (rate 0 with the offset).
    pub fn rate(&self, visage_zero_offset: bool) -> f64 {
        let r = f64::from(self.frame_rate) + f64::from(self.seconds) / 16.0;
        match (self.frequency_offset, visage_zero_offset) {
            (false, _) => r,
            (true, false) => r * 1000.0 / 1001.0,
            (true, true) => 0.0,
        }
    }

    fn read(r: &mut BitReader<'_>) -> Result<Self, EndOfData> {
        Ok(FrameRate {
            frame_rate: r.read_bits(8)? as u8,
            seconds: r.read_bits(4)? as u8,
            frequency_offset: r.read_bit()?,
        })
    }

    fn write(&self, w: &mut BitWriter) {
        w.put_bits(u32::from(self.frame_rate), 8);
        w.put_bits(u32::from(self.seconds) & 0xF, 4);
        w.put_bit(self.frequency_offset);
    }
}

/// Time-code fields (§1.3 rows 4a–4d).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct TimeCode {
    /// 0–31.
    pub hours: u8,
    /// 0–63.
    pub minutes: u8,
    /// The marker bit (1 when written by this encoder, VQ-3).
    pub marker: bool,
    /// 0–63.
    pub seconds: u8,
}

impl TimeCode {
    /// The time in milliseconds.
    pub fn millis(&self) -> f64 {
        (f64::from(self.hours) * 3600.0 + f64::from(self.minutes) * 60.0 + f64::from(self.seconds)) * 1000.0
    }

    fn read(r: &mut BitReader<'_>) -> Result<Self, EndOfData> {
        Ok(TimeCode {
            hours: r.read_bits(5)? as u8,
            minutes: r.read_bits(6)? as u8,
            marker: r.read_bit()?,
            seconds: r.read_bits(6)? as u8,
        })
    }

    fn write(&self, w: &mut BitWriter) {
        w.put_bits(u32::from(self.hours) & 0x1F, 5);
        w.put_bits(u32::from(self.minutes) & 0x3F, 6);
        w.put_bit(self.marker);
        w.put_bits(u32::from(self.seconds) & 0x3F, 6);
    }
}

/// One part's timing fields (face: rows 3–5; body-only: rows 6–8).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Timing {
    /// Present only in I frames when `is_frame_rate`.
    pub frame_rate: Option<FrameRate>,
    /// Present only in I frames when `is_time_code`. `None` in a P frame means "not sent".
    pub time_code: Option<TimeCode>,
    /// number_of_frames_to_skip when skip_frames = 1.
    pub skip: Option<u32>,
}

impl Timing {
    /// Read the fields; frame rate and time code only exist in I frames.
    pub fn read(r: &mut BitReader<'_>, intra: bool) -> Result<Self, EndOfData> {
        let mut t = Timing::default();
        if intra {
            if r.read_bit()? {
                t.frame_rate = Some(FrameRate::read(r)?);
            }
            if r.read_bit()? {
                t.time_code = Some(TimeCode::read(r)?);
            }
        }
        if r.read_bit()? {
            let mut total: u32 = 0;
            loop {
                let nibble = r.read_bits(4)?;
                total = total.saturating_add(nibble);
                if nibble != SKIP_CONTINUE {
                    break;
                }
            }
            t.skip = Some(total);
        }
        Ok(t)
    }

    /// Write the fields (the encoder writes 15 while >= 15 remain, then the rest).
    pub fn write(&self, w: &mut BitWriter, intra: bool) {
        if intra {
            w.put_bit(self.frame_rate.is_some());
            if let Some(fr) = &self.frame_rate {
                fr.write(w);
            }
            w.put_bit(self.time_code.is_some());
            if let Some(tc) = &self.time_code {
                tc.write(w);
            }
        }
        w.put_bit(self.skip.is_some());
        if let Some(mut n) = self.skip {
            while n >= SKIP_CONTINUE {
                w.put_bits(SKIP_CONTINUE, 4);
                n -= SKIP_CONTINUE;
            }
            w.put_bits(n, 4);
        }
    }
}

/// `fba_object_plane_header` (§1.3).
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct PlaneHeader {
    /// The plane start code found before the header (0x1BB or legacy 0x103), if any.
    pub start_code: Option<u32>,
    /// I frame.
    pub is_intra: bool,
    /// fba_object_mask: bit 1 FAPs, bit 2 BAPs.
    pub object_mask: u8,
    /// Face timing (present whenever FAPs are).
    pub face_timing: Option<Timing>,
    /// Body timing (present only when BAPs are and FAPs are not).
    pub body_timing: Option<Timing>,
}

impl PlaneHeader {
    /// Whether the frame carries FAPs.
    pub fn has_faps(&self) -> bool {
        self.object_mask & FAP_PARAMSET_MASK != 0
    }

    /// Whether the frame carries BAPs.
    pub fn has_baps(&self) -> bool {
        self.object_mask & BAP_PARAMSET_MASK != 0
    }

    /// The timing fields in force (face if present, else body).
    pub fn timing(&self) -> Option<&Timing> {
        self.face_timing.as_ref().or(self.body_timing.as_ref())
    }

    /// Read the header fields after any start code (the caller handles the peek).
    pub fn read(r: &mut BitReader<'_>) -> Result<Self, EndOfData> {
        let is_intra = r.read_bit()?;
        let object_mask = r.read_bits(2)? as u8;
        let mut h = PlaneHeader { start_code: None, is_intra, object_mask, face_timing: None, body_timing: None };
        if h.has_faps() {
            h.face_timing = Some(Timing::read(r, is_intra)?);
        } else if h.has_baps() {
            h.body_timing = Some(Timing::read(r, is_intra)?);
        }
        Ok(h)
    }

    /// Write the header fields (not the start code).
    pub fn write(&self, w: &mut BitWriter) {
        w.put_bit(self.is_intra);
        w.put_bits(u32::from(self.object_mask & 3), 2);
        if self.has_faps() {
            self.face_timing.unwrap_or_default().write(w, self.is_intra);
        } else if self.has_baps() {
            self.body_timing.unwrap_or_default().write(w, self.is_intra);
        }
    }
}

/// fap_mask_type (§1.4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum MaskType {
    /// 0: no FAP of the group.
    #[default]
    None,
    /// 1: mask follows; unmasked FAPs keep their value.
    Keep,
    /// 2: mask follows; unmasked FAPs are interpolated by the decoder.
    Interpolate,
    /// 3: every FAP of the group.
    All,
}

impl MaskType {
    /// From the 2-bit code.
    pub fn from_code(code: u32) -> Self {
        match code & 3 {
            0 => MaskType::None,
            1 => MaskType::Keep,
            2 => MaskType::Interpolate,
            _ => MaskType::All,
        }
    }

    /// The 2-bit code.
    pub fn code(self) -> u32 {
        match self {
            MaskType::None => 0,
            MaskType::Keep => 1,
            MaskType::Interpolate => 2,
            MaskType::All => 3,
        }
    }

    /// Whether a mask bit per FAP follows.
    pub fn has_bits(self) -> bool {
        matches!(self, MaskType::Keep | MaskType::Interpolate)
    }
}

/// One group's mask in an I frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct GroupMask {
    /// The marker bit as read (the encoder writes 1; VQ-6).
    pub marker: bool,
    /// fap_mask_type.
    pub mask_type: MaskType,
    /// Bit k = k-th FAP of the group (only for types 1 and 2).
    pub bits: u32,
}

/// The four range blocks in stream order (§1.4 row 5).
pub const RANGE_BLOCK_NAMES: [&str; 4] = ["i_max", "i_min", "p_max", "p_min"];

/// One new-range block: a 5-bit code per masked FAP 3..68 (§4.2).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct RangeBlock {
    /// `codes[n - 1]` for FAP n; `None` where not sent.
    pub codes: Vec<Option<u8>>,
    /// Whether all 18 marker bits read as 1.
    pub markers_ok: bool,
}

impl RangeBlock {
    /// Read a block for the given mask.
    pub fn read(r: &mut BitReader<'_>, mask: &[bool; NUM_FAPS]) -> Result<Self, EndOfData> {
        let mut codes = vec![None; NUM_FAPS];
        let mut markers_ok = true;
        for ((i, code), &masked) in codes.iter_mut().enumerate().zip(mask).skip(GROUP_START[1]) {
            if range_marker_before(i) {
                markers_ok &= r.read_bit()?;
            }
            if masked {
                *code = Some(r.read_bits(5)? as u8);
            }
        }
        Ok(RangeBlock { codes, markers_ok })
    }

    /// Write a block: markers at their fixed positions, a code for each masked FAP
    /// (`codes[i]`, 0 if missing).
    pub fn write(w: &mut BitWriter, mask: &[bool], codes: &[u8]) {
        for (i, (&masked, &code)) in mask.iter().zip(codes).enumerate().take(NUM_FAPS).skip(GROUP_START[1]) {
            if range_marker_before(i) {
                w.put_bit(true);
            }
            if masked {
                w.put_bits(u32::from(code) & 0x1F, 5);
            }
        }
    }
}

/// Whether a range block has a marker bit before FAP index `i` (0-based, >= 2): every
/// fourth FAP of a group counting from its first (§4.2).
pub fn range_marker_before(i: usize) -> bool {
    let start = GROUP_START.iter().rev().find(|&&s| s <= i).copied().unwrap_or(0);
    (i - start).is_multiple_of(4)
}

/// The face part of an I frame up to the range blocks (§1.4 rows 1–6).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct FaceIntraHeader {
    /// fap_quant 0–31.
    pub fap_quant: u8,
    /// The ten group masks.
    pub groups: [GroupMask; NUM_FAP_GROUPS],
    /// suggested_gender.
    pub gender: bool,
    /// coding_type (1 bit, VQ-8).
    pub coding_type: u8,
    /// is_i_new_max, is_i_new_min, is_p_new_max, is_p_new_min.
    pub range_flags: [bool; 4],
    /// The blocks whose flag is set, in that order.
    pub ranges: [Option<RangeBlock>; 4],
}

impl FaceIntraHeader {
    /// The FAP mask these group masks give.
    pub fn mask(&self) -> [bool; NUM_FAPS] {
        let mut mask = [false; NUM_FAPS];
        for (gm, range) in self.groups.iter().zip(group_index_ranges()) {
            for (k, m) in mask.get_mut(range).unwrap_or_default().iter_mut().enumerate() {
                *m = match gm.mask_type {
                    MaskType::None => false,
                    MaskType::All => true,
                    MaskType::Keep | MaskType::Interpolate => gm.bits >> k & 1 == 1,
                };
            }
        }
        mask
    }

    /// Groups with mask type 2, bit g-1 for group g.
    pub fn interpolate_groups(&self) -> u16 {
        self.groups
            .iter()
            .enumerate()
            .filter(|(_, g)| g.mask_type == MaskType::Interpolate)
            .fold(0, |acc, (i, _)| acc | 1 << i)
    }

    /// Read up to (not including) the range blocks; `ranges` is filled by
    /// [`FaceIntraHeader::read_ranges`] (the decoder loads default ranges in between).
    pub fn read(r: &mut BitReader<'_>) -> Result<Self, EndOfData> {
        let fap_quant = r.read_bits(5)? as u8;
        let mut groups = [GroupMask::default(); NUM_FAP_GROUPS];
        for (gm, range) in groups.iter_mut().zip(group_index_ranges()) {
            gm.marker = r.read_bit()?;
            gm.mask_type = MaskType::from_code(r.read_bits(2)?);
            if gm.mask_type.has_bits() {
                for k in 0..range.len() {
                    if r.read_bit()? {
                        gm.bits |= 1 << k;
                    }
                }
            }
        }
        let gender = r.read_bit()?;
        let coding_type = u8::from(r.read_bit()?);
        let mut range_flags = [false; 4];
        if coding_type == PREDICTIVE_CODING_TYPE {
            for f in &mut range_flags {
                *f = r.read_bit()?;
            }
        }
        Ok(FaceIntraHeader { fap_quant, groups, gender, coding_type, range_flags, ranges: [None, None, None, None] })
    }

    /// Read the range blocks whose flags are set.
    pub fn read_ranges(&mut self, r: &mut BitReader<'_>) -> Result<(), EndOfData> {
        let mask = self.mask();
        for (slot, flag) in self.ranges.iter_mut().zip(self.range_flags) {
            if flag {
                *slot = Some(RangeBlock::read(r, &mask)?);
            }
        }
        Ok(())
    }

    /// Write everything up to the range blocks (the blocks: [`RangeBlock::write`]).
    pub fn write(&self, w: &mut BitWriter) {
        w.put_bits(u32::from(self.fap_quant) & 0x1F, 5);
        for (gm, range) in self.groups.iter().zip(group_index_ranges()) {
            w.put_bit(true);
            w.put_bits(gm.mask_type.code(), 2);
            if gm.mask_type.has_bits() {
                for k in 0..range.len() {
                    w.put_bit(gm.bits >> k & 1 == 1);
                }
            }
        }
        w.put_bit(self.gender);
        w.put_bit(self.coding_type != 0);
        if self.coding_type == PREDICTIVE_CODING_TYPE {
            for &f in &self.range_flags {
                w.put_bit(f);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eighteen_range_markers_at_fixed_positions() {
        let at: Vec<usize> = (2..NUM_FAPS).filter(|&i| range_marker_before(i)).map(|i| i + 1).collect();
        assert_eq!(at, vec![3, 7, 11, 15, 19, 23, 27, 31, 35, 39, 43, 47, 48, 51, 55, 59, 61, 65]);
    }

    #[test]
    fn header_round_trip_with_skip_nibbles() {
        for skip in [0u32, 1, 14, 15, 16, 30, 44, 45] {
            let h = PlaneHeader {
                start_code: None,
                is_intra: true,
                object_mask: 1,
                face_timing: Some(Timing {
                    frame_rate: Some(FrameRate { frame_rate: 25, seconds: 8, frequency_offset: false }),
                    time_code: Some(TimeCode { hours: 1, minutes: 2, marker: true, seconds: 3 }),
                    skip: Some(skip),
                }),
                body_timing: None,
            };
            let mut w = BitWriter::new();
            h.write(&mut w);
            let expected_nibbles = u64::from(skip / 15 + 1);
            assert_eq!(w.len(), 3 + 1 + 13 + 1 + 18 + 1 + 4 * expected_nibbles);
            let bytes = w.into_bytes();
            let mut r = BitReader::new(&bytes);
            assert_eq!(PlaneHeader::read(&mut r).unwrap(), h);
        }
    }

    #[test]
    fn group_masks_round_trip() {
        let mut mask = [false; NUM_FAPS];
        mask[2] = true;
        mask[5] = true;
        for m in &mut mask[GROUP_START[6]..GROUP_START[7]] {
            *m = true;
        }
        let mut groups = [GroupMask::default(); NUM_FAP_GROUPS];
        groups[1] = GroupMask { marker: true, mask_type: MaskType::Keep, bits: 0b1001 };
        groups[6] = GroupMask { marker: true, mask_type: MaskType::All, bits: 0 };
        for g in groups.iter_mut() {
            g.marker = true;
        }
        let h = FaceIntraHeader {
            fap_quant: 2,
            groups,
            gender: false,
            coding_type: 0,
            range_flags: [true, false, true, false],
            ranges: [None, None, None, None],
        };
        assert_eq!(h.mask(), mask);
        let mut w = BitWriter::new();
        h.write(&mut w);
        let codes = [31u8; NUM_FAPS];
        RangeBlock::write(&mut w, &mask, &codes);
        RangeBlock::write(&mut w, &mask, &codes);
        let bytes = w.into_bytes();
        let mut r = BitReader::new(&bytes);
        let mut back = FaceIntraHeader::read(&mut r).unwrap();
        back.read_ranges(&mut r).unwrap();
        assert_eq!(back.groups, h.groups);
        assert_eq!(back.mask(), mask);
        let block = back.ranges[0].clone().unwrap();
        assert!(block.markers_ok);
        assert_eq!(block.codes.iter().filter(|c| c.is_some()).count(), 5);
        assert!(back.ranges[1].is_none());
        assert!(back.ranges[2].is_some());
    }
}

/// One BAP range block (§1.6.3): groups in order, each group's BAPs in list order, a marker
/// before every fourth position of a group (83 per block), a 5-bit code per masked BAP.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct BapRangeBlock {
    /// `codes[n - 1]` for BAP n; `None` where not sent.
    pub codes: Vec<Option<u8>>,
    /// Whether all 83 marker bits read as 1.
    pub markers_ok: bool,
}

impl BapRangeBlock {
    /// Read a block for the given 296-entry mask.
    pub fn read(r: &mut BitReader<'_>, mask: &[bool]) -> Result<Self, EndOfData> {
        let mut codes = vec![None; NUM_BAPS];
        let mut markers_ok = true;
        for group in BAP_GROUPS.iter() {
            for (j, &b) in group.iter().enumerate() {
                if j % 4 == 0 {
                    markers_ok &= r.read_bit()?;
                }
                let i = usize::from(b) - 1;
                if mask.get(i).copied().unwrap_or(false) {
                    let code = Some(r.read_bits(5)? as u8);
                    if let Some(slot) = codes.get_mut(i) {
                        *slot = code;
                    }
                }
            }
        }
        Ok(BapRangeBlock { codes, markers_ok })
    }

    /// Write a block (`codes[n - 1]` for each masked BAP n).
    pub fn write(w: &mut BitWriter, mask: &[bool], codes: &[u8]) {
        for group in BAP_GROUPS.iter() {
            for (j, &b) in group.iter().enumerate() {
                if j % 4 == 0 {
                    w.put_bit(true);
                }
                let i = usize::from(b) - 1;
                if mask.get(i).copied().unwrap_or(false) {
                    w.put_bits(u32::from(codes.get(i).copied().unwrap_or(0)) & 0x1F, 5);
                }
            }
        }
    }
}

/// The body part of an I frame up to the BAP segment (§1.6 rows 1–6).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct BodyIntraHeader {
    /// bap_quant 0–31.
    pub bap_quant: u8,
    /// The 24 group masks (bits in list order; type 2 is invalid, VQ-9).
    pub groups: [GroupMask; NUM_BAP_GROUPS],
    /// suggested_gender.
    pub gender: bool,
    /// coding_type (VQ-30: one per part).
    pub coding_type: u8,
    /// The four new-range flags.
    pub range_flags: [bool; 4],
    /// Blocks whose flag is set.
    pub ranges: [Option<BapRangeBlock>; 4],
}

impl BodyIntraHeader {
    /// The 296-entry BAP mask.
    pub fn mask(&self) -> Vec<bool> {
        let mut mask = vec![false; NUM_BAPS];
        for (gm, group) in self.groups.iter().zip(BAP_GROUPS.iter()) {
            for (j, &b) in group.iter().enumerate() {
                let Some(m) = mask.get_mut(usize::from(b) - 1) else { continue };
                *m = match gm.mask_type {
                    MaskType::None => false,
                    MaskType::All => true,
                    MaskType::Keep | MaskType::Interpolate => gm.bits >> j & 1 == 1,
                };
            }
        }
        mask
    }

    /// Read up to the range blocks (filled by [`BodyIntraHeader::read_ranges`]).
    pub fn read(r: &mut BitReader<'_>) -> Result<Self, EndOfData> {
        let bap_quant = r.read_bits(5)? as u8;
        let mut groups = [GroupMask::default(); NUM_BAP_GROUPS];
        for (gm, group) in groups.iter_mut().zip(BAP_GROUPS.iter()) {
            gm.marker = r.read_bit()?;
            gm.mask_type = MaskType::from_code(r.read_bits(2)?);
            if gm.mask_type == MaskType::Keep {
                for j in 0..group.len() {
                    if r.read_bit()? {
                        gm.bits |= 1 << j;
                    }
                }
            }
            if gm.mask_type == MaskType::Interpolate {
                // Invalid for BAPs; the caller reports it. Stop reading this header.
                break;
            }
        }
        let mut h = BodyIntraHeader {
            bap_quant,
            groups,
            gender: false,
            coding_type: 0,
            range_flags: [false; 4],
            ranges: [None, None, None, None],
        };
        if h.groups.iter().any(|g| g.mask_type == MaskType::Interpolate) {
            return Ok(h);
        }
        h.gender = r.read_bit()?;
        h.coding_type = u8::from(r.read_bit()?);
        if h.coding_type == PREDICTIVE_CODING_TYPE {
            for f in &mut h.range_flags {
                *f = r.read_bit()?;
            }
        }
        Ok(h)
    }

    /// Read the blocks whose flags are set.
    pub fn read_ranges(&mut self, r: &mut BitReader<'_>) -> Result<(), EndOfData> {
        let mask = self.mask();
        for (slot, flag) in self.ranges.iter_mut().zip(self.range_flags) {
            if flag {
                *slot = Some(BapRangeBlock::read(r, &mask)?);
            }
        }
        Ok(())
    }

    /// Write up to the range blocks.
    pub fn write(&self, w: &mut BitWriter) {
        w.put_bits(u32::from(self.bap_quant) & 0x1F, 5);
        for (gm, group) in self.groups.iter().zip(BAP_GROUPS.iter()) {
            w.put_bit(true);
            w.put_bits(gm.mask_type.code(), 2);
            if gm.mask_type.has_bits() {
                for j in 0..group.len() {
                    w.put_bit(gm.bits >> j & 1 == 1);
                }
            }
        }
        w.put_bit(self.gender);
        w.put_bit(self.coding_type != 0);
        if self.coding_type == PREDICTIVE_CODING_TYPE {
            for &f in &self.range_flags {
                w.put_bit(f);
            }
        }
    }
}
