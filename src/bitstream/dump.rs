//! `fba dump`: the decoder's syntax trace as text or JSON, for conformance work: per frame
//! its bit offset, every header field, the masks, the ranges, every symbol and the
//! reconstructed values.

use std::fmt::Write as _;

use super::decode::{DecodeOutput, FrameTrace};
use super::syntax::{MaskType, RANGE_BLOCK_NAMES};
use crate::fap::frame::fap_label;

/// The trace as JSON (frames, warnings, end code position, error).
pub fn to_json(out: &DecodeOutput) -> serde_json::Value {
    serde_json::json!({
        "frames": out.trace,
        "warnings": out.warnings,
        "end_bit": out.end_bit,
        "error": out.error.as_ref().map(|e| e.to_string()),
    })
}

/// The trace as text.
pub fn to_text(out: &DecodeOutput) -> String {
    let mut s = String::new();
    for t in &out.trace {
        frame_text(&mut s, t);
    }
    for w in &out.warnings {
        let _ = writeln!(s, "warning: {w}");
    }
    match (&out.error, out.end_bit) {
        (Some(e), _) => {
            let _ = writeln!(s, "error: {e}");
        }
        (None, Some(b)) => {
            let _ = writeln!(s, "end code at bit {b}");
        }
        (None, None) => {}
    }
    s
}

fn frame_text(s: &mut String, t: &FrameTrace) {
    let i = &t.info;
    let pts = i.pts_ms.map_or("-".to_string(), |p| format!("{p:.3}"));
    let _ = writeln!(
        s,
        "frame {} number {} bit {} len {} {} object_mask {} pts_ms {}{}",
        i.index,
        i.number,
        i.bit_offset,
        i.bit_len,
        if i.is_intra { "I" } else { "P" },
        i.object_mask,
        pts,
        if i.start_code { " (plane start code)" } else { "" }
    );
    if let Some(tm) = t.header.timing() {
        if let Some(fr) = tm.frame_rate {
            let _ = writeln!(
                s,
                "  frame_rate {} seconds {} frequency_offset {}",
                fr.frame_rate,
                fr.seconds,
                u8::from(fr.frequency_offset)
            );
        }
        if let Some(tc) = tm.time_code {
            let _ = writeln!(
                s,
                "  time_code {:02}:{:02}:{:02} marker {}",
                tc.hours,
                tc.minutes,
                tc.seconds,
                u8::from(tc.marker)
            );
        }
        if let Some(n) = tm.skip {
            let _ = writeln!(s, "  skip_frames {n}");
        }
    }
    if let Some(h) = &t.face_intra {
        let _ = writeln!(
            s,
            "  fap_quant {} gender {} coding_type {} range_flags {}",
            h.fap_quant,
            u8::from(h.gender),
            h.coding_type,
            h.range_flags.iter().map(|&f| if f { '1' } else { '0' }).collect::<String>()
        );
        for (g, gm) in h.groups.iter().enumerate() {
            let bits = if matches!(gm.mask_type, MaskType::Keep | MaskType::Interpolate) {
                format!(" bits {:b}", gm.bits)
            } else {
                String::new()
            };
            let _ = writeln!(
                s,
                "  group {} marker {} mask_type {}{}",
                g + 1,
                u8::from(gm.marker),
                gm.mask_type.code(),
                bits
            );
        }
        for (b, block_name) in h.ranges.iter().zip(RANGE_BLOCK_NAMES) {
            if let Some(b) = b {
                let codes: Vec<String> =
                    b.codes.iter().enumerate().filter_map(|(i, c)| c.map(|c| format!("{}:{}", i + 1, c))).collect();
                let _ = writeln!(s, "  {} codes {}", block_name, codes.join(" "));
            }
        }
        for &(fap, imin, imax, pmin, pmax) in &t.ranges {
            let _ = writeln!(s, "  range {} I {imin}..={imax} P {pmin}..={pmax}", fap_label(fap));
        }
    }
    if let Some(h) = &t.body_intra {
        let _ = writeln!(
            s,
            "  bap_quant {} gender {} coding_type {} range_flags {}",
            h.bap_quant,
            u8::from(h.gender),
            h.coding_type,
            h.range_flags.iter().map(|&f| if f { '1' } else { '0' }).collect::<String>()
        );
        for (g, gm) in h.groups.iter().enumerate() {
            let bits = if gm.mask_type.has_bits() { format!(" bits {:b}", gm.bits) } else { String::new() };
            let _ = writeln!(
                s,
                "  bap group {} marker {} mask_type {}{}",
                g + 1,
                u8::from(gm.marker),
                gm.mask_type.code(),
                bits
            );
        }
        for (b, block_name) in h.ranges.iter().zip(RANGE_BLOCK_NAMES) {
            if let Some(b) = b {
                let codes: Vec<String> =
                    b.codes.iter().enumerate().filter_map(|(i, c)| c.map(|c| format!("{}:{}", i + 1, c))).collect();
                let _ = writeln!(s, "  bap {} codes {}", block_name, codes.join(" "));
            }
        }
        for &(bap, imin, imax, pmin, pmax) in &t.bap_ranges {
            let _ = writeln!(s, "  range {} I {imin}..={imax} P {pmin}..={pmax}", crate::bap::tables::bap_label(bap));
        }
    }
    for seg in &t.segments {
        let _ = writeln!(s, "  segment {} bits {}..{}", seg.name, seg.start_bit, seg.end_bit);
        for sym in &seg.symbols {
            let _ = writeln!(
                s,
                "    {} symbol {}/{} level {} value {}",
                sym.param, sym.symbol, sym.alphabet, sym.level, sym.value
            );
        }
    }
    for (name, v) in &t.raw_bits {
        let _ = writeln!(s, "  {name} {}", u8::from(*v));
    }
}
