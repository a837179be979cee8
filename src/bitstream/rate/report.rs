//! What rate control chose and achieved, for `--stats` (text) and `--json`: frames sent and
//! skipped, I frames, quantisers, range codes, bits per frame and per group, achieved error.
//!
//! Bits per group come from the decoder's syntax trace: each symbol costs −log2 p under the
//! model the decoder used for it (a uniform one in I frames, the adaptive one in P frames),
//! plus 20 bits of range codes per masked FAP (or BAP) per I frame. They leave out headers,
//! group masks and the 2-bit segment flushes, so they sum to a little less than the stream.

use std::collections::HashMap;

use super::verify::Check;
use crate::bitstream::model::{AdaptiveModel, CumTable, FenwickModel};
use crate::bitstream::DecodeOutput;

/// One segment as chosen.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SegmentReport {
    /// First input frame index.
    pub start: usize,
    /// One past the last.
    pub end: usize,
    /// Starts with an I frame (else: a held continuation).
    pub intra: bool,
    /// fap_quant (face present).
    pub fap_quant: Option<u8>,
    /// bap_quant (body present).
    pub bap_quant: Option<u8>,
    /// Masked FAPs.
    pub masked_faps: usize,
    /// Masked BAPs.
    pub masked_baps: usize,
    /// Frames sent.
    pub sent: usize,
    /// "Lazy" or "Nearest".
    pub strategy: String,
}

/// Range codes of one face I frame.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct IntraCodes {
    /// Decoded frame index.
    pub frame: usize,
    /// fap_quant.
    pub fap_quant: u8,
    /// (FAP, [I max, I min, P max, P min]) for each masked FAP.
    pub codes: Vec<(u8, [u8; 4])>,
}

/// Everything `--stats` / `--json` print.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RateReport {
    /// What produced the stream ("rate control" or the baseline that was smaller).
    pub chosen: String,
    /// Input frames.
    pub input_frames: usize,
    /// Frames sent.
    pub sent_frames: usize,
    /// Frames skipped.
    pub skipped_frames: usize,
    /// I frames (decoded frame indices).
    pub intra_frames: Vec<usize>,
    /// Segment length the search kept (0 for a baseline).
    pub segment_length: usize,
    /// Segments.
    pub segments: Vec<SegmentReport>,
    /// Range codes of each face I frame.
    pub range_codes: Vec<IntraCodes>,
    /// Stream bits.
    pub bits: u64,
    /// Stream bytes.
    pub bytes: usize,
    /// Duration of the input in seconds (frames spanned / frame rate).
    pub seconds: f64,
    /// Average rate.
    pub kbit_per_s: f64,
    /// Bits per sent frame.
    pub frame_bits: Vec<u64>,
    /// Symbol and range-code bits per FAP group 1..=10 (module doc).
    pub fap_group_bits: Vec<f64>,
    /// The same per BAP group 1..=24 (empty without body).
    pub bap_group_bits: Vec<f64>,
    /// Achieved worst distance (low-level FAPs and BAPs).
    pub max_error: i64,
    /// Achieved worst distance of visemes blends / expression intensities.
    pub max_blend_error: i64,
    /// Where the worst distance is (input frame, parameter).
    pub worst_at: Option<(usize, String)>,
    /// Worst distance per FAP group (face) then per BAP group (body).
    pub group_error: Vec<Vec<i64>>,
    /// Bits of the baselines measured (label, bits, max error).
    pub baselines: Vec<(String, u64, i64)>,
    /// Encoder notes.
    pub warnings: Vec<String>,
}

fn param_number(param: &str, prefix: &str) -> Option<usize> {
    param.strip_prefix(prefix)?.split_whitespace().next()?.parse().ok()
}

/// Per-group symbol costs from a traced decode: (FAP groups, BAP groups).
pub fn group_bits(out: &DecodeOutput) -> (Vec<f64>, Vec<f64>) {
    let mut face = vec![0.0; crate::fap::tables::NUM_FAP_GROUPS];
    let mut body = vec![0.0; crate::bap::tables::NUM_BAP_GROUPS];
    let mut models: HashMap<String, FenwickModel> = HashMap::new();
    let fap_group = |n: usize| crate::fap::tables::FAPS.get(n.wrapping_sub(1)).map_or(1, |f| usize::from(f.group));
    let bap_group = |n: usize| crate::bap::tables::BAPS.get(n.wrapping_sub(1)).map_or(1, |b| usize::from(b.group));
    for t in &out.trace {
        if t.info.is_intra {
            models.clear();
        }
        if let Some(h) = &t.face_intra {
            for (i, &m) in h.mask().iter().enumerate().skip(2) {
                if let (true, Some(g)) = (m, face.get_mut(fap_group(i + 1) - 1)) {
                    *g += 20.0;
                }
            }
        }
        if let Some(h) = &t.body_intra {
            for (i, &m) in h.mask().iter().enumerate() {
                if let (true, Some(g)) = (m, body.get_mut(bap_group(i + 1) - 1)) {
                    *g += 20.0;
                }
            }
        }
        for s in t.segments.iter().flat_map(|s| &s.symbols) {
            let n = (s.alphabet as usize).max(1);
            let cost = if t.info.is_intra {
                (n as f64).log2()
            } else {
                let m = models.entry(s.param.clone()).or_insert_with(|| FenwickModel::uniform(n));
                let sym = (s.symbol as usize).min(n - 1);
                let (hi, lo) = m.interval(sym);
                let c = (f64::from(m.total()) / f64::from(lo.saturating_sub(hi).max(1))).log2();
                m.update(sym);
                c
            };
            let slot = if let Some(b) = param_number(&s.param, "BAP ") {
                body.get_mut(bap_group(b) - 1)
            } else {
                face.get_mut(param_number(&s.param, "FAP ").map_or(1, fap_group) - 1)
            };
            if let Some(g) = slot {
                *g += cost;
            }
        }
    }
    (face, body)
}

/// Range codes of the face I frames of a traced decode.
pub fn range_codes(out: &DecodeOutput) -> Vec<IntraCodes> {
    let mut v = Vec::new();
    for (k, t) in out.trace.iter().enumerate() {
        let Some(h) = &t.face_intra else { continue };
        let mut codes = Vec::new();
        for (i, &m) in h.mask().iter().enumerate().skip(2) {
            if !m {
                continue;
            }
            let mut c = [0u8; 4];
            for (slot, block) in c.iter_mut().zip(&h.ranges) {
                *slot = block.as_ref().and_then(|b| b.codes.get(i).copied().flatten()).unwrap_or(0);
            }
            codes.push((i as u8 + 1, c));
        }
        v.push(IntraCodes { frame: k, fap_quant: h.fap_quant, codes });
    }
    v
}

/// Fill the achieved error from a check.
pub fn apply_check(r: &mut RateReport, c: &Check) {
    r.max_error = c.max_error();
    r.max_blend_error = c.parts.iter().map(|w| w.max_blend_error).max().unwrap_or(0);
    r.worst_at = c.parts.iter().max_by_key(|w| w.max_error.max(w.max_blend_error)).and_then(|w| w.at.clone());
    r.group_error = c.parts.iter().map(|w| w.per_group.clone()).collect();
}

impl RateReport {
    /// The `--stats` text.
    pub fn text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(s, "chosen: {}", self.chosen);
        let _ = writeln!(
            s,
            "frames: {} in, {} sent, {} skipped; {} I frames at {:?}; segment length {}",
            self.input_frames,
            self.sent_frames,
            self.skipped_frames,
            self.intra_frames.len(),
            self.intra_frames,
            self.segment_length
        );
        let _ = writeln!(
            s,
            "bits: {} ({} bytes), {:.1} bits/sent frame, {:.3} kbit/s over {:.2} s",
            self.bits,
            self.bytes,
            self.bits as f64 / self.sent_frames.max(1) as f64,
            self.kbit_per_s,
            self.seconds
        );
        let _ = writeln!(
            s,
            "achieved max error: {} (FAP/BAP units), {} (viseme blend / expression intensity), worst at {:?}",
            self.max_error, self.max_blend_error, self.worst_at
        );
        for seg in &self.segments {
            let _ = writeln!(
                s,
                "  frames {}..{}: {} fap_quant {:?} bap_quant {:?}, {} FAPs {} BAPs masked, {} sent, {}",
                seg.start,
                seg.end,
                if seg.intra { "I" } else { "held" },
                seg.fap_quant,
                seg.bap_quant,
                seg.masked_faps,
                seg.masked_baps,
                seg.sent,
                seg.strategy
            );
        }
        for ic in &self.range_codes {
            let all: Vec<u8> = ic.codes.iter().flat_map(|(_, c)| c.iter().copied()).collect();
            let (lo, hi) = (all.iter().min().copied().unwrap_or(0), all.iter().max().copied().unwrap_or(0));
            let mean = all.iter().map(|&c| f64::from(c)).sum::<f64>() / all.len().max(1) as f64;
            let _ = writeln!(
                s,
                "  I frame {}: fap_quant {}, {} FAPs, range codes {lo}..{hi} (mean {mean:.1})",
                ic.frame,
                ic.fap_quant,
                ic.codes.len()
            );
        }
        let g: Vec<String> = self.fap_group_bits.iter().map(|b| format!("{b:.0}")).collect();
        let _ = writeln!(s, "symbol+range bits per FAP group 1..10: {}", g.join(" "));
        if !self.bap_group_bits.is_empty() {
            let g: Vec<String> = self.bap_group_bits.iter().map(|b| format!("{b:.0}")).collect();
            let _ = writeln!(s, "symbol+range bits per BAP group 1..24: {}", g.join(" "));
        }
        for (label, bits, err) in &self.baselines {
            let _ = writeln!(s, "baseline {label}: {bits} bits, max error {err}");
        }
        s
    }
}
