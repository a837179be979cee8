//! The syntax features a stream exercises, read from its syntax trace (our decoder, trace on),
//! so that a failing stream says "fails on skipped frames" and not only its name.
//!
//! Feature names: `face`, `body`, `face+body`, `fap_quant=Q`, `bap_quant=Q`,
//! `fap_mask_type=T`, `bap_mask_type=T`, `ranges=31` (every code 31) or `ranges=varied`,
//! `ranges_absent` (an I frame without some range block), `p_frames`, `i_frames>1`,
//! `skipped_frames`, `time_code`, `frame_rate=R`, `frequency_offset`, `plane_start_codes`,
//! `visemes`, `expressions`, `interpolate_groups`, `range_limit_values` (a symbol at either end
//! of its alphabet), `gender`.

use std::collections::BTreeSet;

use crate::bitstream::syntax::MaskType;
use crate::bitstream::{decode, DecodeOutput, DecoderOptions};

/// The features of a stream (sorted, each once). A stream our decoder rejects gets
/// `undecodable` besides what it read before the error.
pub fn stream_features(bytes: &[u8]) -> Vec<String> {
    let out = decode(bytes, &DecoderOptions { trace: true, resync: false, ..DecoderOptions::default() });
    features_of(&out).into_iter().collect()
}

fn mask_code(t: MaskType) -> u32 {
    t.code()
}

/// The features of a decoded stream with its trace.
pub fn features_of(out: &DecodeOutput) -> BTreeSet<String> {
    let mut f = BTreeSet::new();
    let (face, body) = (!out.sequence.frames.is_empty(), !out.body.frames.is_empty());
    match (face, body) {
        (true, true) => {
            f.insert("face+body".to_string());
        }
        (true, false) => {
            f.insert("face".to_string());
        }
        (false, true) => {
            f.insert("body".to_string());
        }
        (false, false) => {}
    }
    if out.error.is_some() {
        f.insert("undecodable".into());
    }
    let intra = out.frames.iter().filter(|i| i.is_intra).count();
    if intra > 1 {
        f.insert("i_frames>1".into());
    }
    if out.frames.iter().any(|i| !i.is_intra) {
        f.insert("p_frames".into());
    }
    if out.frames.iter().any(|i| i.skip > 0) {
        f.insert("skipped_frames".into());
    }
    if out.frames.iter().any(|i| i.start_code) {
        f.insert("plane_start_codes".into());
    }
    let mut codes = BTreeSet::new();
    for t in &out.trace {
        for timing in [t.header.face_timing, t.header.body_timing].into_iter().flatten() {
            if let Some(r) = timing.frame_rate {
                f.insert(format!("frame_rate={}", r.rate(false)));
                if r.frequency_offset {
                    f.insert("frequency_offset".into());
                }
            }
            if timing.time_code.is_some() {
                f.insert("time_code".into());
            }
        }
        if let Some(h) = &t.face_intra {
            f.insert(format!("fap_quant={}", h.fap_quant));
            for g in &h.groups {
                f.insert(format!("fap_mask_type={}", mask_code(g.mask_type)));
            }
            if h.range_flags.iter().any(|x| !x) {
                f.insert("ranges_absent".into());
            }
            if h.gender {
                f.insert("gender".into());
            }
            for block in h.ranges.iter().flatten() {
                codes.extend(block.codes.iter().flatten().copied());
            }
        }
        if let Some(h) = &t.body_intra {
            f.insert(format!("bap_quant={}", h.bap_quant));
            for g in &h.groups {
                f.insert(format!("bap_mask_type={}", mask_code(g.mask_type)));
            }
            if h.range_flags.iter().any(|x| !x) {
                f.insert("ranges_absent".into());
            }
            if h.gender {
                f.insert("gender".into());
            }
            for block in h.ranges.iter().flatten() {
                codes.extend(block.codes.iter().flatten().copied());
            }
        }
        for seg in &t.segments {
            if seg.symbols.iter().any(|s| s.alphabet > 2 && (s.symbol == 0 || s.symbol + 1 == s.alphabet)) {
                f.insert("range_limit_values".into());
            }
        }
    }
    match codes.len() {
        0 => {}
        1 if codes.contains(&31) => {
            f.insert("ranges=31".into());
        }
        _ => {
            f.insert("ranges=varied".into());
        }
    }
    let frames = &out.sequence.frames;
    if frames.iter().any(|fr| fr.mask.first() == Some(&true)) {
        f.insert("visemes".into());
    }
    if frames.iter().any(|fr| fr.mask.get(1) == Some(&true)) {
        f.insert("expressions".into());
    }
    if frames.iter().any(|fr| fr.interpolate_groups != 0) {
        f.insert("interpolate_groups".into());
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_vector_features() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vectors/fba");
        let f = stream_features(&std::fs::read(root.join("anger_q2_ip10.fba")).unwrap());
        for want in ["face", "fap_quant=2", "p_frames", "i_frames>1", "ranges=31", "frame_rate=25"] {
            assert!(f.iter().any(|x| x == want), "{want} not in {f:?}");
        }
        assert!(!f.iter().any(|x| x == "body" || x == "skipped_frames" || x == "undecodable"), "{f:?}");
        let f = stream_features(&std::fs::read(root.join("bap/talk_fq1_bq3_ip0.fba")).unwrap());
        for want in ["face+body", "bap_quant=3", "visemes", "expressions", "bap_mask_type=3"] {
            assert!(f.iter().any(|x| x == want), "{want} not in {f:?}");
        }
        assert_eq!(stream_features(b"nonsense"), vec!["undecodable".to_string()]);
    }
}
