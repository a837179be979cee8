//! The encoder parameter file (`.epf`): per-frame encoder settings.
//!
//! Format (`shared/spec/bitstream.md` §8.2): whitespace-separated tags with their arguments,
//! `#` comment lines. `FBM` starts a frame; every other tag modifies the current frame. The
//! reader works on the token stream (an argument list may continue on the next line), checks
//! every argument's range, and reports errors with line, column and tag.
//!
//! Semantics and policies:
//! - `ISI` persists until changed; the `TC` and `BTC` time codes persist (re-sent in every
//!   later I frame); every other per-frame setting is cleared at the next `FBM` (VQ-27).
//! - `FQU` / `BQU` apply to the range lines of their frame regardless of line order; a
//!   quantiser line after the range lines of the same frame gives a warning (VQ-18, VQ-34).
//!   Range values are kept as written; [`EpfFrame::fap_quant_in_force`] and
//!   [`EpfFrame::bap_quant_in_force`] give the quantiser they belong to (the frame's own, else
//!   the last one set by an earlier frame, else 1, the visage default), and
//!   [`bap_range_levels`] divides BAP ranges by `bap_pred_scale` as visage does.
//! - `GDR` (suggested_gender) and `CDM 0` are accepted, `CDM 1` (DCT) is refused as
//!   unsupported; [`EpfOptions::strict_visage`] rejects both tags as visage does (VQ-26).
//! - `BMT` mask type 2 is an error (VQ-9); `FMT` accepts types 0-3.
//! - `FIN`, `FPN`, `BIN`, `BPN` values must be ≤ 0, the max lines ≥ 0 (§4.4: a positive
//!   "min" makes the visage encoder write garbage codes).
//! - There are no BAP default ranges (VQ-34): [`EpfFile::check_bap_ranges`] finds I frames
//!   coding BAPs without any range signalled so far.
//! - `FRR <frame number>` in the \[VO\] documentation means `FFR` (VQ-26 erratum); the reader
//!   accepts only the three-argument `FRR` of the encoder.

use std::path::Path;

use crate::bap::frame::{BapFrame, BapSequence};
use crate::bap::tables::{BAP_GROUPS, BAP_PRED_SCALE, NUM_BAPS, NUM_BAP_GROUPS};
use crate::fap::frame::{FapFrame, FapSequence};
use crate::fap::tables::{GROUP_START, NUM_FAPS, NUM_FAP_GROUPS};
use crate::fap::text::{self, Ctx, LineStream, ReadOptions, Token, Warnings};
pub use crate::fap::text::{ParamFileError, ReadLimits, SyntaxError, Warning};

/// Error type of the EPF reader.
pub type EpfError = ParamFileError;

/// Number of values of a FAP range line (FAPs 3..=68).
pub const FAP_RANGE_VALUES: usize = NUM_FAPS - 2;

/// Frame-rate fields (`FRR` / `BRR`: rate, seconds in 1/16, frequency_offset).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct EpfFrameRate {
    /// Integer part 0..=255.
    pub rate: u8,
    /// Fraction in 1/16, 0..=15.
    pub seconds: u8,
    /// Multiply by 1000/1001.
    pub frequency_offset: bool,
}

/// A time code (`TC` / `BTC`: hours, minutes, marker, seconds).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct EpfTimeCode {
    /// 0..=31.
    pub hours: u8,
    /// 0..=63.
    pub minutes: u8,
    /// Marker bit value (VQ-3: visage writes it from this field).
    pub marker: bool,
    /// 0..=63.
    pub seconds: u8,
}

/// The four range lines of one part (FAP: 66 values for FAPs 3..=68; BAP: 296 values),
/// as written in the file (not divided by any quantiser).
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct EpfRanges {
    /// `FIX` / `BIX`.
    pub i_max: Option<Vec<i32>>,
    /// `FIN` / `BIN` (≤ 0).
    pub i_min: Option<Vec<i32>>,
    /// `FPX` / `BPX`.
    pub p_max: Option<Vec<i32>>,
    /// `FPN` / `BPN` (≤ 0).
    pub p_min: Option<Vec<i32>>,
}

impl EpfRanges {
    /// Whether any of the four lines is present.
    pub fn any(&self) -> bool {
        self.i_max.is_some() || self.i_min.is_some() || self.p_max.is_some() || self.p_min.is_some()
    }
}

/// One group's mask type and, for types 1 and 2, its mask bits (FAP groups: in FAP-number
/// order; BAP groups: in the group's list order, §1.6.1).
pub type GroupMask = (u8, Vec<bool>);

/// The settings of one EPF frame.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct EpfFrame {
    /// Line of the `FBM` tag.
    pub line: usize,
    /// `FBM`: 1 face, 2 body, 3 both (0 nothing).
    pub fba_object_mask: u8,
    /// `FFR`: frame number to take from the FAP file.
    pub fap_frame: Option<u32>,
    /// `BFR`: frame number to take from the BAP file.
    pub bap_frame: Option<u32>,
    /// `ISI` (persists).
    pub is_intra: bool,
    /// `FRR`.
    pub frame_rate: Option<EpfFrameRate>,
    /// `BRR`.
    pub bap_frame_rate: Option<EpfFrameRate>,
    /// `TC` (persists).
    pub time_code: Option<EpfTimeCode>,
    /// `BTC` (persists).
    pub bap_time_code: Option<EpfTimeCode>,
    /// `SKN`.
    pub skip: Option<u32>,
    /// `BSK`.
    pub bap_skip: Option<u32>,
    /// `FMT`: the 10 FAP groups.
    pub fap_mask_types: Option<[GroupMask; NUM_FAP_GROUPS]>,
    /// `BMT`: the 24 BAP groups.
    pub bap_mask_types: Option<[GroupMask; NUM_BAP_GROUPS]>,
    /// `FQU` given in this frame.
    pub fap_quant: Option<u8>,
    /// `BQU` given in this frame.
    pub bap_quant: Option<u8>,
    /// Quantiser the frame's FAP ranges belong to (see the module documentation).
    pub fap_quant_in_force: u8,
    /// Quantiser the frame's BAP ranges belong to.
    pub bap_quant_in_force: u8,
    /// `FIX` `FIN` `FPX` `FPN` (66 values each, FAPs 3..=68).
    pub fap_ranges: EpfRanges,
    /// `BIX` `BIN` `BPX` `BPN` (296 values each).
    pub bap_ranges: EpfRanges,
    /// `GDR` (suggested_gender).
    pub gender: Option<bool>,
}

impl EpfFrame {
    fn new(line: usize, fba_object_mask: u8, prev: Option<&EpfFrame>) -> Self {
        EpfFrame {
            line,
            fba_object_mask,
            fap_frame: None,
            bap_frame: None,
            is_intra: prev.is_some_and(|p| p.is_intra),
            frame_rate: None,
            bap_frame_rate: None,
            time_code: prev.and_then(|p| p.time_code),
            bap_time_code: prev.and_then(|p| p.bap_time_code),
            skip: None,
            bap_skip: None,
            fap_mask_types: None,
            bap_mask_types: None,
            fap_quant: None,
            bap_quant: None,
            fap_quant_in_force: prev.map_or(1, |p| p.fap_quant_in_force),
            bap_quant_in_force: prev.map_or(1, |p| p.bap_quant_in_force),
            fap_ranges: EpfRanges::default(),
            bap_ranges: EpfRanges::default(),
            gender: None,
        }
    }

    /// Whether the frame codes FAPs.
    pub fn has_faps(&self) -> bool {
        self.fba_object_mask & 1 != 0
    }

    /// Whether the frame codes BAPs.
    pub fn has_baps(&self) -> bool {
        self.fba_object_mask & 2 != 0
    }

    /// The FAP mask given by `FMT` (`mask[n - 1]` for FAP n) and the groups of type 2
    /// (bit g-1 for group g, as `FapFrame::interpolate_groups`).
    pub fn fap_mask(&self) -> Option<([bool; NUM_FAPS], u16)> {
        let types = self.fap_mask_types.as_ref()?;
        let mut mask = [false; NUM_FAPS];
        let mut interp = 0u16;
        for (g, (t, bits)) in types.iter().enumerate() {
            let (Some(&lo), Some(&hi)) = (GROUP_START.get(g), GROUP_START.get(g + 1)) else { continue };
            for (k, slot) in mask.iter_mut().enumerate().take(hi).skip(lo) {
                *slot = match t {
                    3 => true,
                    1 | 2 => bits.get(k - lo).copied().unwrap_or(false),
                    _ => false,
                };
            }
            if *t == 2 {
                interp |= 1 << g;
            }
        }
        Some((mask, interp))
    }

    /// The BAP mask given by `BMT` (`mask[n - 1]` for BAP n, 296 entries).
    pub fn bap_mask(&self) -> Option<Vec<bool>> {
        let types = self.bap_mask_types.as_ref()?;
        let mut mask = vec![false; NUM_BAPS];
        for ((t, bits), group) in types.iter().zip(BAP_GROUPS.iter()) {
            for (k, &b) in group.iter().enumerate() {
                let on = match t {
                    3 => true,
                    1 => bits.get(k).copied().unwrap_or(false),
                    _ => false,
                };
                if let Some(slot) = usize::from(b).checked_sub(1).and_then(|i| mask.get_mut(i)) {
                    *slot = on;
                }
            }
        }
        Some(mask)
    }
}

/// Divide BAP range values as the visage EPF reader does: by `bap_pred_scale[bap_quant]`
/// (1 when bap_quant = 0), truncating toward zero (§1.6.3, VQ-34).
pub fn bap_range_levels(values: &[i32], bap_quant: u8) -> Vec<i32> {
    let s = BAP_PRED_SCALE.get(usize::from(bap_quant)).copied().filter(|&s| s > 0).unwrap_or(1);
    values.iter().map(|v| v / s).collect()
}

/// Reader options.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EpfOptions {
    /// Reject `GDR` and `CDM` as the visage encoder does (VQ-26).
    pub strict_visage: bool,
    /// Size bounds (`max_frames` counts `FBM` tags).
    pub limits: ReadLimits,
}

/// An EPF file as read.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct EpfFile {
    /// Frames in file order.
    pub frames: Vec<EpfFrame>,
    /// Recoverable oddities.
    pub warnings: Vec<Warning>,
}

/// Why EPF frames cannot be matched with the frames of a FAP or BAP file (VQ-25).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum EpfApplyError {
    /// `FFR` / `BFR` names a frame the file does not have at or after the reading position.
    #[error("EPF frame {index} (line {line}): the {kind} file has no frame {wanted} at or after the current position")]
    FrameNotFound {
        /// EPF frame index.
        index: usize,
        /// Line of its `FBM`.
        line: usize,
        /// "FAP" or "BAP".
        kind: &'static str,
        /// The requested frame number.
        wanted: u32,
    },
    /// The frame codes the part but gives no frame number (`FFR` / `BFR`).
    #[error("EPF frame {index} (line {line}): codes {kind}s but has no {tag}")]
    NoFrameNumber {
        /// EPF frame index.
        index: usize,
        /// Line of its `FBM`.
        line: usize,
        /// "FAP" or "BAP".
        kind: &'static str,
        /// `FFR` or `BFR`.
        tag: &'static str,
    },
    /// The frame codes the part but no mask (`FMT` / `BMT`) is in force yet.
    #[error("EPF frame {index} (line {line}): codes {kind}s but no {tag} mask has been given")]
    NoMask {
        /// EPF frame index.
        index: usize,
        /// Line of its `FBM`.
        line: usize,
        /// "FAP" or "BAP".
        kind: &'static str,
        /// `FMT` or `BMT`.
        tag: &'static str,
    },
}

impl EpfFile {
    /// The FAP frames an EPF run codes, one entry per EPF frame (`None` when the frame codes
    /// no FAPs), following the visage EPF front end (VQ-25): the FAP file is read forward up to
    /// the `FFR` frame number (frames in between are skipped); the mask in force (the last
    /// `FMT`) overrides the file's mask; FAPs the EPF masks but the file frame does not take
    /// the last value the file gave them (0 if none), as visage's value array does, with a
    /// warning. The frame number is the `FFR` number.
    pub fn fap_frames(&self, seq: &FapSequence) -> Result<(Vec<Option<FapFrame>>, Vec<Warning>), EpfApplyError> {
        let mut warnings = Warnings::default();
        let mut held = FapFrame::new(0);
        let mut cursor = 0usize;
        let mut mask: Option<([bool; NUM_FAPS], u16)> = None;
        let mut out = Vec::with_capacity(self.frames.len());
        for (index, f) in self.frames.iter().enumerate() {
            if let Some(m) = f.fap_mask() {
                mask = Some(m);
            }
            if !f.has_faps() {
                out.push(None);
                continue;
            }
            let line = f.line;
            let wanted = f.fap_frame.ok_or(EpfApplyError::NoFrameNumber { index, line, kind: "FAP", tag: "FFR" })?;
            let (m, interp) = mask.ok_or(EpfApplyError::NoMask { index, line, kind: "FAP", tag: "FMT" })?;
            let file_frame = loop {
                let Some(ff) = seq.frames.get(cursor) else {
                    return Err(EpfApplyError::FrameNotFound { index, line, kind: "FAP", wanted });
                };
                if ff.number > wanted {
                    return Err(EpfApplyError::FrameNotFound { index, line, kind: "FAP", wanted });
                }
                cursor += 1;
                for ((&on, &v), (hv, hm)) in
                    ff.mask.iter().zip(&ff.values).zip(held.values.iter_mut().zip(held.mask.iter_mut()))
                {
                    if on {
                        *hv = v;
                        *hm = true;
                    }
                }
                if ff.mask[0] {
                    held.viseme = ff.viseme;
                }
                if ff.mask[1] {
                    held.expression = ff.expression;
                }
                if ff.number == wanted {
                    break ff;
                }
            };
            if file_frame.mask != m {
                warnings.add("vq25", line, || {
                    format!(
                        "EPF frame {index}: the EPF mask differs from the FAP file's mask of frame {wanted} (VQ-25)"
                    )
                });
            }
            let mut fr = FapFrame::new(wanted);
            fr.mask = m;
            fr.interpolate_groups = interp;
            for ((&on, v), &h) in m.iter().zip(fr.values.iter_mut()).zip(&held.values) {
                if on {
                    *v = h;
                }
            }
            if m[0] {
                fr.viseme = held.viseme;
            }
            if m[1] {
                fr.expression = held.expression;
            }
            out.push(Some(fr));
        }
        Ok((out, warnings.finish()))
    }

    /// The BAP frames an EPF run codes, as [`EpfFile::fap_frames`] with `BFR` and `BMT`.
    pub fn bap_frames(&self, seq: &BapSequence) -> Result<(Vec<Option<BapFrame>>, Vec<Warning>), EpfApplyError> {
        let mut warnings = Warnings::default();
        let mut held = vec![0i32; NUM_BAPS];
        let mut cursor = 0usize;
        let mut mask: Option<Vec<bool>> = None;
        let mut out = Vec::with_capacity(self.frames.len());
        for (index, f) in self.frames.iter().enumerate() {
            if let Some(m) = f.bap_mask() {
                mask = Some(m);
            }
            if !f.has_baps() {
                out.push(None);
                continue;
            }
            let line = f.line;
            let wanted = f.bap_frame.ok_or(EpfApplyError::NoFrameNumber { index, line, kind: "BAP", tag: "BFR" })?;
            let m = mask.as_ref().ok_or(EpfApplyError::NoMask { index, line, kind: "BAP", tag: "BMT" })?;
            let file_frame = loop {
                let Some(ff) = seq.frames.get(cursor) else {
                    return Err(EpfApplyError::FrameNotFound { index, line, kind: "BAP", wanted });
                };
                if ff.number > wanted {
                    return Err(EpfApplyError::FrameNotFound { index, line, kind: "BAP", wanted });
                }
                cursor += 1;
                for ((h, &on), &v) in held.iter_mut().zip(&ff.mask).zip(&ff.values) {
                    if on {
                        *h = v;
                    }
                }
                if ff.number == wanted {
                    break ff;
                }
            };
            if &file_frame.mask != m {
                warnings.add("vq25b", line, || {
                    format!(
                        "EPF frame {index}: the EPF mask differs from the BAP file's mask of frame {wanted} (VQ-25)"
                    )
                });
            }
            let mut fr = BapFrame::new(wanted);
            for (i, &on) in m.iter().enumerate() {
                if on {
                    fr.set(i as u16 + 1, held.get(i).copied().unwrap_or(0));
                }
            }
            out.push(Some(fr));
        }
        Ok((out, warnings.finish()))
    }

    /// The first I frame that codes BAPs (by `BMT` mask or an earlier one in force) while
    /// some masked BAP has never had a full set of ranges (VQ-31/VQ-34): (frame index, BAP).
    pub fn check_bap_ranges(&self) -> Option<(usize, u16)> {
        let mut have = vec![false; NUM_BAPS];
        let mut mask: Option<Vec<bool>> = None;
        for (i, f) in self.frames.iter().enumerate() {
            let r = &f.bap_ranges;
            if r.i_max.is_some() && r.i_min.is_some() && r.p_max.is_some() && r.p_min.is_some() {
                have.iter_mut().for_each(|h| *h = true);
            }
            if let Some(m) = f.bap_mask() {
                mask = Some(m);
            }
            if f.has_baps() && f.is_intra {
                if let Some(m) = &mask {
                    if let Some(b) = m.iter().zip(&have).position(|(&m, &h)| m && !h) {
                        return Some((i, b as u16 + 1));
                    }
                }
            }
        }
        None
    }
}

/// All tags the reader knows.
const TAGS: [&str; 24] = [
    "FBM", "FFR", "BFR", "ISI", "FRR", "BRR", "TC", "BTC", "SKN", "BSK", "FMT", "BMT", "FQU", "BQU", "FIX", "FIN",
    "FPX", "FPN", "BIX", "BIN", "BPX", "BPN", "GDR", "CDM",
];

fn is_tag(t: &[u8]) -> bool {
    TAGS.iter().any(|k| k.as_bytes() == t)
}

struct Reader<'a> {
    ctx: Ctx<'a>,
    lines: LineStream<'a>,
    /// Current content line and next token in it.
    line: usize,
    tok: usize,
    opts: ReadOptions,
    warnings: Warnings,
}

impl<'a> Reader<'a> {
    /// The next token of the stream (lines are read on demand and dropped once passed).
    fn next(&mut self) -> Result<Option<Token<'a>>, EpfError> {
        loop {
            let Some(l) = self.lines.get(self.line)? else { return Ok(None) };
            if let Some(t) = l.tokens.get(self.tok).copied() {
                self.tok += 1;
                return Ok(Some(t));
            }
            self.line += 1;
            self.tok = 0;
            self.lines.release(self.line);
        }
    }

    /// The argument `k` (1-based) of tag `tag`, an integer in `lo..=hi`.
    fn arg(&mut self, tag: &Token<'_>, what: &str, k: usize, n: usize, lo: i64, hi: i64) -> Result<i64, EpfError> {
        let tag_s = tag.show();
        let Some(t) = self.next()? else {
            return Err(self.ctx.at(
                tag,
                None,
                format!("{tag_s}: expected {n} arguments, found {} (end of file)", k - 1),
            ));
        };
        if is_tag(t.text) {
            return Err(self.ctx.at(
                &t,
                None,
                format!("{tag_s} (line {}): expected {n} arguments, found {}", tag.line, k - 1),
            ));
        }
        text::parse_int(&self.ctx, &t, None, &format!("{tag_s} {what}"), lo, hi, &self.opts, &mut self.warnings)
    }

    fn values(
        &mut self,
        tag: &Token<'_>,
        n: usize,
        lo: i64,
        hi: i64,
        label: impl Fn(usize) -> String,
    ) -> Result<Vec<i32>, EpfError> {
        let mut v = Vec::with_capacity(n);
        for k in 1..=n {
            v.push(self.arg(tag, &label(k), k, n, lo, hi)? as i32);
        }
        Ok(v)
    }

    fn frame_rate(&mut self, tag: &Token<'_>) -> Result<EpfFrameRate, EpfError> {
        Ok(EpfFrameRate {
            rate: self.arg(tag, "frame_rate", 1, 3, 0, 255)? as u8,
            seconds: self.arg(tag, "seconds", 2, 3, 0, 15)? as u8,
            frequency_offset: self.arg(tag, "frequency_offset", 3, 3, 0, 1)? == 1,
        })
    }

    fn time_code(&mut self, tag: &Token<'_>) -> Result<EpfTimeCode, EpfError> {
        Ok(EpfTimeCode {
            hours: self.arg(tag, "hours", 1, 4, 0, 31)? as u8,
            minutes: self.arg(tag, "minutes", 2, 4, 0, 63)? as u8,
            marker: self.arg(tag, "marker", 3, 4, 0, 1)? == 1,
            seconds: self.arg(tag, "seconds", 4, 4, 0, 63)? as u8,
        })
    }

    /// `FMT` / `BMT`: per group a type, then its bits for the types that carry them.
    fn mask_types(&mut self, tag: &Token<'_>, sizes: &[usize], bap: bool) -> Result<Vec<GroupMask>, EpfError> {
        let mut out = Vec::with_capacity(sizes.len());
        let tag_s = tag.show();
        for (g, &size) in sizes.iter().enumerate() {
            let Some(t) = self.next()? else {
                return Err(self.ctx.at(
                    tag,
                    None,
                    format!("{tag_s}: group {} mask type missing (end of file)", g + 1),
                ));
            };
            if is_tag(t.text) {
                return Err(self.ctx.at(
                    &t,
                    None,
                    format!("{tag_s} (line {}): group {} mask type missing", tag.line, g + 1),
                ));
            }
            let ty = text::parse_int(
                &self.ctx,
                &t,
                None,
                &format!("{tag_s} group {} mask type", g + 1),
                0,
                3,
                &self.opts,
                &mut self.warnings,
            )? as u8;
            if bap && ty == 2 {
                return Err(self.ctx.at(
                    &t,
                    None,
                    format!("{tag_s}: group {}: BAP mask type 2 is invalid (VQ-9)", g + 1),
                ));
            }
            let mut bits = Vec::new();
            if ty == 1 || ty == 2 {
                for k in 0..size {
                    let Some(b) = self.next()? else {
                        return Err(self.ctx.at(
                            tag,
                            None,
                            format!("{tag_s}: group {} has {k} of its {size} mask bits (end of file)", g + 1),
                        ));
                    };
                    match b.text {
                        b"0" => bits.push(false),
                        b"1" => bits.push(true),
                        _ => {
                            return Err(self.ctx.at(
                                &b,
                                None,
                                format!("{tag_s}: group {} mask bit {} of {size} must be 0 or 1", g + 1, k + 1),
                            ))
                        }
                    }
                }
            }
            out.push((ty, bits));
        }
        Ok(out)
    }
}

/// Parse an EPF file held in memory.
pub fn parse_epf(text: &[u8], source: &str) -> Result<EpfFile, EpfError> {
    parse_epf_with(text, source, &EpfOptions::default())
}

/// [`parse_epf`] with options.
pub fn parse_epf_with(text: &[u8], source: &str, opts: &EpfOptions) -> Result<EpfFile, EpfError> {
    let mut r = Reader {
        ctx: Ctx { source },
        lines: LineStream::new(text, source, &opts.limits),
        line: 0,
        tok: 0,
        opts: ReadOptions { limits: opts.limits, ..ReadOptions::default() },
        warnings: Warnings::default(),
    };
    let fap_sizes: Vec<usize> =
        GROUP_START.windows(2).map(|w| w.get(1).zip(w.first()).map_or(0, |(b, a)| b - a)).collect();
    let bap_sizes: Vec<usize> = BAP_GROUPS.iter().map(|g| g.len()).collect();
    let mut frames: Vec<EpfFrame> = Vec::new();
    // Per frame: whether a range line was read before the quantiser line (VQ-18 / VQ-34).
    let mut fap_range_seen = false;
    let mut bap_range_seen = false;
    while let Some(tag) = r.next()? {
        let name = tag.text;
        if name == b"FBM" {
            if frames.len() >= opts.limits.max_frames {
                return Err(r.lines.limit(tag.line, "frames", opts.limits.max_frames as u64, text::HINT_FRAMES));
            }
            let mask = r.arg(&tag, "fba_object_mask", 1, 1, 0, 3)? as u8;
            let f = EpfFrame::new(tag.line, mask, frames.last());
            frames.push(f);
            fap_range_seen = false;
            bap_range_seen = false;
            continue;
        }
        if !is_tag(name) {
            return Err(r.ctx.at(&tag, None, "unknown EPF tag (or an extra argument of the previous tag)"));
        }
        let Some(idx) = frames.len().checked_sub(1) else {
            return Err(r.ctx.at(&tag, None, "tag before the first FBM"));
        };
        let tag_s = tag.show();
        macro_rules! cur {
            () => {
                frames.get_mut(idx).ok_or_else(|| r.ctx.at(&tag, None, "internal: no current frame"))?
            };
        }
        match name {
            b"FFR" => {
                let v = r.arg(&tag, "frame number", 1, 1, 0, i64::from(u32::MAX))? as u32;
                cur!().fap_frame = Some(v);
            }
            b"BFR" => {
                let v = r.arg(&tag, "frame number", 1, 1, 0, i64::from(u32::MAX))? as u32;
                cur!().bap_frame = Some(v);
            }
            b"ISI" => {
                let v = r.arg(&tag, "is_intra", 1, 1, 0, 1)? == 1;
                cur!().is_intra = v;
            }
            b"FRR" => {
                let v = r.frame_rate(&tag)?;
                cur!().frame_rate = Some(v);
            }
            b"BRR" => {
                let v = r.frame_rate(&tag)?;
                cur!().bap_frame_rate = Some(v);
            }
            b"TC" => {
                let v = r.time_code(&tag)?;
                cur!().time_code = Some(v);
            }
            b"BTC" => {
                let v = r.time_code(&tag)?;
                cur!().bap_time_code = Some(v);
            }
            b"SKN" | b"BSK" => {
                let v = r.arg(&tag, "frames to skip", 1, 1, 0, i64::from(u32::MAX))? as u32;
                if name == b"SKN" {
                    cur!().skip = Some(v);
                } else {
                    cur!().bap_skip = Some(v);
                }
            }
            b"FMT" => {
                let v = r.mask_types(&tag, &fap_sizes, false)?;
                let v: [GroupMask; NUM_FAP_GROUPS] =
                    v.try_into().map_err(|_| r.ctx.at(&tag, None, "internal: FAP group count"))?;
                cur!().fap_mask_types = Some(v);
            }
            b"BMT" => {
                let v = r.mask_types(&tag, &bap_sizes, true)?;
                let v: [GroupMask; NUM_BAP_GROUPS] =
                    v.try_into().map_err(|_| r.ctx.at(&tag, None, "internal: BAP group count"))?;
                cur!().bap_mask_types = Some(v);
            }
            b"FQU" | b"BQU" => {
                let q = r.arg(&tag, "quantiser", 1, 1, 0, 31)? as u8;
                let face = name == b"FQU";
                if (face && fap_range_seen) || (!face && bap_range_seen) {
                    let q_name = tag_s.clone();
                    r.warnings.add(if face { "vq18" } else { "vq34" }, tag.line, || {
                        format!(
                            "{q_name} after range lines of the same frame: applied to them anyway (visage would not, {})",
                            if face { "VQ-18" } else { "VQ-34" }
                        )
                    });
                }
                let f = cur!();
                if face {
                    f.fap_quant = Some(q);
                    f.fap_quant_in_force = q;
                } else {
                    f.bap_quant = Some(q);
                    f.bap_quant_in_force = q;
                }
            }
            b"FIX" | b"FIN" | b"FPX" | b"FPN" | b"BIX" | b"BIN" | b"BPX" | b"BPN" => {
                let bap = name.first() == Some(&b'B');
                let is_min = name.get(2) == Some(&b'N');
                let (lo, hi) = if is_min { (i64::from(i32::MIN), 0) } else { (0, i64::from(i32::MAX)) };
                let n = if bap { NUM_BAPS } else { FAP_RANGE_VALUES };
                let v = r.values(&tag, n, lo, hi, |k| {
                    if bap {
                        format!("value for BAP {k}")
                    } else {
                        format!("value for FAP {}", k + 2)
                    }
                })?;
                let f = cur!();
                let ranges = if bap { &mut f.bap_ranges } else { &mut f.fap_ranges };
                let slot = match name.get(1..) {
                    Some(b"IX") => &mut ranges.i_max,
                    Some(b"IN") => &mut ranges.i_min,
                    Some(b"PX") => &mut ranges.p_max,
                    _ => &mut ranges.p_min,
                };
                *slot = Some(v);
                if bap {
                    bap_range_seen = true;
                } else {
                    fap_range_seen = true;
                }
            }
            b"GDR" | b"CDM" => {
                if opts.strict_visage {
                    return Err(r
                        .ctx
                        .unsupported(&tag, format!("{tag_s} is rejected by the visage encoder (VQ-26, strict mode)")));
                }
                let v = r.arg(&tag, if name == b"GDR" { "gender" } else { "coding type" }, 1, 1, 0, 1)?;
                if name == b"GDR" {
                    cur!().gender = Some(v == 1);
                } else if v == 1 {
                    return Err(r.ctx.unsupported(&tag, "CDM 1: DCT coding is not supported (§7, VQ-23)"));
                }
            }
            _ => {
                return Err(r.ctx.unsupported(&tag, format!("{tag_s} is not an EPF tag of the visage encoder")));
            }
        }
    }
    let mut warnings = r.warnings;
    for (i, f) in frames.iter().enumerate() {
        if !f.is_intra
            && (f.fap_ranges.any()
                || f.bap_ranges.any()
                || f.fap_mask_types.is_some()
                || f.bap_mask_types.is_some()
                || f.frame_rate.is_some())
        {
            warnings.add("p-only", f.line, || {
                format!("frame {i}: masks, ranges and frame rates given in a P frame have no effect")
            });
        }
        if f.has_faps() && f.fap_frame.is_none() {
            warnings.add("no-ffr", f.line, || format!("frame {i}: codes FAPs but has no FFR"));
        }
        if f.has_baps() && f.bap_frame.is_none() {
            warnings.add("no-bfr", f.line, || format!("frame {i}: codes BAPs but has no BFR"));
        }
    }
    Ok(EpfFile { frames, warnings: warnings.finish() })
}

/// Read an EPF file from disk.
pub fn read_epf_file(path: impl AsRef<Path>) -> Result<EpfFile, EpfError> {
    read_epf_file_with(path, &EpfOptions::default())
}

/// [`read_epf_file`] with explicit options (including the size limits).
pub fn read_epf_file_with(path: impl AsRef<Path>, opts: &EpfOptions) -> Result<EpfFile, EpfError> {
    let path = path.as_ref();
    let bytes = text::read_limited(path, &opts.limits)?;
    parse_epf_with(&bytes, &path.display().to_string(), opts)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rep(v: i32, n: usize) -> String {
        vec![v.to_string(); n].join(" ")
    }

    fn spec_example() -> String {
        let fmt = format!("FMT 1 1 0 1 1 {} {}", rep(0, 15), rep(0, 8));
        format!(
            "# example EPF\nFBM 1\nFFR 0\nISI 1\nFRR 25 0 0\n{fmt}\nFQU 1\nFIX {}\nFIN {}\nFPX {}\nFPN {}\nFBM 1\nFFR 1\nISI 0\n",
            rep(1860, 66),
            rep(-1860, 66),
            rep(600, 66),
            rep(-600, 66)
        )
    }

    #[test]
    fn spec_example_reads() {
        let f = parse_epf(spec_example().as_bytes(), "e.epf").unwrap();
        assert!(f.warnings.is_empty(), "{:?}", f.warnings);
        assert_eq!(f.frames.len(), 2);
        let a = &f.frames[0];
        assert!(a.is_intra && a.has_faps() && !a.has_baps());
        assert_eq!(a.frame_rate, Some(EpfFrameRate { rate: 25, seconds: 0, frequency_offset: false }));
        let (mask, interp) = a.fap_mask().unwrap();
        assert!(mask[0] && !mask[1] && mask[2] && !mask[3]);
        assert_eq!(mask.iter().filter(|&&m| m).count(), 2);
        assert_eq!(interp, 0);
        assert_eq!(a.fap_ranges.p_min.as_ref().map(|v| (v.len(), v[0])), Some((66, -600)));
        let b = &f.frames[1];
        assert!(!b.is_intra && b.fap_mask_types.is_none() && !b.fap_ranges.any());
        assert_eq!((b.fap_frame, b.fap_quant, b.fap_quant_in_force), (Some(1), None, 1));
    }

    #[test]
    fn persistence_follows_vq27() {
        let src = "FBM 1\nFFR 0\nISI 1\nTC 1 2 1 3\nSKN 4\nFBM 1\nFFR 1\nFBM 1\nFFR 2\nISI 0\n";
        let f = parse_epf(src.as_bytes(), "e").unwrap();
        assert!(f.frames[1].is_intra);
        assert!(!f.frames[2].is_intra);
        assert_eq!(f.frames[2].time_code, Some(EpfTimeCode { hours: 1, minutes: 2, marker: true, seconds: 3 }));
        assert_eq!((f.frames[0].skip, f.frames[1].skip), (Some(4), None));
    }

    #[test]
    fn quantiser_after_ranges_applies_with_a_warning() {
        let src = format!("FBM 2\nBFR 0\nISI 1\nBIX {}\nBQU 5\nBMT {}\n", rep(170, 296), rep(3, 24));
        let f = parse_epf(src.as_bytes(), "e").unwrap();
        assert_eq!(f.warnings.len(), 1, "{:?}", f.warnings);
        let fr = &f.frames[0];
        assert_eq!(fr.bap_quant_in_force, 5);
        assert_eq!(bap_range_levels(fr.bap_ranges.i_max.as_ref().unwrap(), 5)[0], 170 / 7);
        assert_eq!(bap_range_levels(&[-170], 0), vec![-170]);
        assert!(fr.bap_mask().unwrap().iter().all(|&m| m));
        assert_eq!(f.check_bap_ranges(), Some((0, 1)));
    }

    #[test]
    fn errors_name_line_and_tag() {
        let src = format!("FBM 1\nFIX {}\nFIN 0\n", rep(10, 65));
        let e = parse_epf(src.as_bytes(), "e.epf").unwrap_err().to_string();
        assert!(e.contains("e.epf:3:1") && e.contains("FIX (line 2): expected 66 arguments, found 65"), "{e}");
        let e = parse_epf(b"FFR 0\n", "e").unwrap_err().to_string();
        assert!(e.contains("before the first FBM"), "{e}");
        let e = parse_epf(b"FBM 4\n", "e").unwrap_err().to_string();
        assert!(e.contains("out of range"), "{e}");
        let e = parse_epf(format!("FBM 1\nFIN {}\n", rep(5, 66)).as_bytes(), "e").unwrap_err().to_string();
        assert!(e.contains("FIN value for FAP 3") && e.contains("out of range"), "{e}");
        let e = parse_epf(format!("FBM 2\nBMT 2 {}\n", rep(0, 23)).as_bytes(), "e").unwrap_err().to_string();
        assert!(e.contains("mask type 2 is invalid"), "{e}");
        let e = parse_epf(b"FBM 1\nXYZ 3\n", "e").unwrap_err().to_string();
        assert!(e.contains("unknown EPF tag"), "{e}");
        assert!(matches!(parse_epf(b"FBM 1\nCDM 1\n", "e"), Err(ParamFileError::Unsupported(_))));
        let f = parse_epf(b"FBM 1\nFFR 0\nGDR 1\nCDM 0\n", "e").unwrap();
        assert_eq!(f.frames[0].gender, Some(true));
        let strict = EpfOptions { strict_visage: true, ..Default::default() };
        assert!(parse_epf_with(b"FBM 1\nGDR 1\n", "e", &strict).is_err());
        let e = parse_epf(b"FBM 1\nFMT 1 1 2\n", "e").unwrap_err().to_string();
        assert!(e.contains("group 1 mask bit 2 of 2 must be 0 or 1"), "{e}");
    }

    #[test]
    fn frames_are_taken_from_the_fap_file_with_the_epf_mask() {
        let mut seq = FapSequence::new("x", 25.0);
        for n in 0..4u32 {
            let mut f = FapFrame::new(n);
            f.set(3, 100 + n as i32);
            if n == 0 {
                f.set(4, 7);
            }
            seq.frames.push(f);
        }
        // Frame 0 codes FAPs 3 and 4 (group 2 bits 1 1 0 ...), frame 1 skips to file frame 2.
        let fmt = format!("FMT 0 1 1 1 {} {}", rep(0, 14), rep(0, 8));
        let src = format!("FBM 1\nFFR 0\nISI 1\n{fmt}\nFBM 1\nFFR 2\nISI 0\nFBM 1\nFFR 1\n");
        let epf = parse_epf(src.as_bytes(), "e").unwrap();
        let e = epf.fap_frames(&seq).unwrap_err();
        assert!(matches!(e, EpfApplyError::FrameNotFound { index: 2, wanted: 1, .. }), "{e}");
        let src = format!("FBM 1\nFFR 0\nISI 1\n{fmt}\nFBM 1\nFFR 2\nISI 0\nFBM 2\nBFR 0\n");
        let epf = parse_epf(src.as_bytes(), "e").unwrap();
        let (frames, w) = epf.fap_frames(&seq).unwrap();
        assert_eq!(frames.len(), 3);
        assert!(frames[2].is_none());
        let f1 = frames[1].as_ref().unwrap();
        assert_eq!((f1.number, f1.get(3), f1.get(4)), (2, Some(102), Some(7)));
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(matches!(epf.bap_frames(&BapSequence::new("b", 25.0)), Err(EpfApplyError::NoMask { .. })));
    }

    #[test]
    fn fmt_type_2_sets_interpolate_groups() {
        let src = format!("FBM 1\nFFR 0\nISI 1\nFMT 0 2 {} 3 {}\n", rep(1, 16), rep(0, 7));
        let f = parse_epf(src.as_bytes(), "e").unwrap();
        let (mask, interp) = f.frames[0].fap_mask().unwrap();
        assert_eq!(interp, 0b10);
        assert_eq!(mask.iter().filter(|&&m| m).count(), 16 + 12);
    }
}
