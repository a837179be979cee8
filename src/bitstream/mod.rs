//! The MPEG-4 FBA elementary stream, face part (FAPs), bit-exact with the visage|SDK decoder
//! as `shared/spec/bitstream.md` describes it.
//!
//! Layers, bottom up (each file one job):
//! - [`bits`]: bit reader/writer on `bitvec` (positions in bits, byte-aligned peeks);
//! - [`arith`]: the adaptive 16-bit arithmetic coder with stuffing, flush and rewind;
//! - [`model`]: frequency models (fast Fenwick model, linear reference, uniform intra);
//! - [`syntax`]: plain structs of the fixed-length syntax with their readers and writers;
//! - [`quant`]: quantiser, range codes, viseme/expression alphabet bound;
//! - [`paramset`]: what FAPs 3..68 and BAPs share ([`paramset::ParamSet`]) and the coding
//!   state of either set ([`paramset::ParamState`]);
//! - [`state`]: the face part's state (FAPs 1 and 2 on top of its parameter set);
//! - [`mod@encode`] / [`mod@decode`]: the two directions; [`dump`]: the syntax trace as text/JSON.
//!
//! ```
//! use fba::bitstream::{decode, encode, DecoderOptions, EncoderSettings};
//! use fba::fap::{FapFrame, FapSequence};
//! let mut seq = FapSequence::new("demo", 25.0);
//! for n in 0..3 {
//!     let mut f = FapFrame::new(n);
//!     f.set(3, 250 + 6 * n as i32);
//!     seq.frames.push(f);
//! }
//! let enc = encode(&seq, &EncoderSettings::default()).unwrap();
//! let dec = decode(&enc.bytes, &DecoderOptions::default());
//! assert!(dec.error.is_none());
//! assert_eq!(dec.sequence.frames, enc.reconstruction.frames);
//! ```

pub mod arith;
pub mod bits;
pub mod decode;
pub mod dump;
pub mod encode;
pub mod epf;
pub mod error;
pub mod model;
pub mod paramset;
pub mod quant;
pub mod rate;
pub mod settings;
pub mod state;
pub mod syntax;

pub use arith::Rewind;
pub use decode::{decode, decode_with, DecodeOutput, FrameInfo, FrameTrace, Resync};
pub use encode::{
    encode, encode_fba, encode_fba_controlled, encode_fba_with, encode_with, EncodeStats, Encoded, Hazard, HazardKind,
};
pub use epf::encode_epf;
pub use error::{DecodeError, EncodeError, ErrorKind};
pub use settings::{DecoderOptions, EncoderSettings, FrameControl, HazardPolicy, MaskTypeChoice, RangeChoice};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fap::{FapFrame, FapSequence};

    /// §11 worked example (face): frame rate 25, code 31 everywhere, fap_quant 1, only FAP 3
    /// masked; open_jaw 250 (I) then 262 (P).
    #[test]
    fn worked_example_face() {
        let expected: [u8; 33] = [
            0x00, 0x00, 0x01, 0xba, 0xb1, 0x90, 0x01, 0x96, 0x00, 0x02, 0x49, 0x24, 0x90, 0xff, 0xff, 0xff, 0xff, 0xff,
            0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x7b, 0xa9, 0x3f, 0xe5, 0x00, 0x00, 0x01, 0xb1,
        ];
        let mut seq = FapSequence::new("worked", 25.0);
        for (n, v) in [(0, 250), (1, 262)] {
            let mut f = FapFrame::new(n);
            f.set(3, v);
            seq.frames.push(f);
        }
        let enc = encode(&seq, &EncoderSettings::default()).unwrap();
        assert_eq!(enc.bytes, expected);
        assert_eq!(enc.stats.intra_frames, 1);
        let out = decode(&expected, &DecoderOptions::default());
        assert_eq!(out.error, None);
        let values: Vec<Option<i32>> = out.sequence.frames.iter().map(|f| f.get(3)).collect();
        assert_eq!(values, vec![Some(252), Some(264)]);
        let pts: Vec<Option<f64>> = out.frames.iter().map(|f| f.pts_ms).collect();
        assert_eq!(pts, vec![Some(0.0), Some(40.0)]);
        assert_eq!(out.sequence.frames, enc.reconstruction.frames);
    }

    #[test]
    fn empty_sequence_is_start_stuffing_end() {
        let enc = encode(&FapSequence::new("empty", 25.0), &EncoderSettings::default()).unwrap();
        assert_eq!(enc.bytes, [0, 0, 1, 0xba, 0x7f, 0, 0, 1, 0xb1]);
        let out = decode(&enc.bytes, &DecoderOptions::default());
        assert_eq!(out.error, None);
        assert!(out.sequence.frames.is_empty());
    }

    #[test]
    fn out_of_range_values_are_refused_or_widened() {
        let mut seq = FapSequence::new("wide", 25.0);
        let mut f = FapFrame::new(0);
        f.set(3, 4 * 700); // level 700 at fap_quant 1
        seq.frames.push(f);
        let narrow = EncoderSettings { ranges: RangeChoice::Fixed(10), ..EncoderSettings::default() };
        match encode(&seq, &narrow) {
            Err(EncodeError::OutOfRange { frame: 0, level: 700, max: 600, code: 10, ref param, .. }) => {
                assert_eq!(param, "FAP 3 open_jaw")
            }
            other => panic!("{other:?}"),
        }
        let widen = EncoderSettings { auto_widen: true, ..narrow.clone() };
        let enc = encode(&seq, &widen).unwrap();
        let out = decode(&enc.bytes, &DecoderOptions { trace: true, ..DecoderOptions::default() });
        assert_eq!(out.sequence.frames[0].get(3), Some(2800));
        // I max widened to code 12 (720 levels); the other blocks keep code 10.
        assert_eq!(out.trace[0].ranges[0], (3, -600, 720, -600, 600));
        // Beyond code 31 nothing helps.
        seq.frames[0].set(3, 4 * 1861);
        assert!(matches!(encode(&seq, &widen), Err(EncodeError::OutOfRange { .. })));
    }

    /// A P-frame difference past the widest range code: refused with a hint when the fallback
    /// is off, coded as an I frame (reported) when it is on, and decoded exactly.
    #[test]
    fn p_difference_past_code_31_falls_back_to_an_intra_frame() {
        let mut seq = FapSequence::new("jump", 25.0);
        for (n, v) in [(0, 2 * 1800), (1, -2 * 1800), (2, -2 * 1790)] {
            let mut f = FapFrame::new(n);
            f.set(6, v); // stretch_l_cornerlip, bidirectional
            seq.frames.push(f);
        }
        let strict = EncoderSettings { intra_fallback: false, ..EncoderSettings::default() };
        match encode(&seq, &strict) {
            Err(e @ EncodeError::OutOfRange { frame: 1, kind: "P", code: 31, .. }) => {
                assert!(e.to_string().contains("as an I frame (intra fallback)"), "{e}")
            }
            other => panic!("{other:?}"),
        }
        let enc = encode(&seq, &EncoderSettings::default()).unwrap();
        assert_eq!(enc.stats.forced_intra, vec![1]);
        assert_eq!(enc.stats.intra_frames, 2);
        assert!(
            enc.stats.warnings.iter().any(|w| w.starts_with("frame 1 coded as an I frame")),
            "{:?}",
            enc.stats.warnings
        );
        let out = decode(&enc.bytes, &DecoderOptions::default());
        assert_eq!(out.error, None);
        assert_eq!(out.sequence.frames, enc.reconstruction.frames);
        assert_eq!(out.sequence.frames[1].get(6), Some(-2 * 1800));
    }

    fn worked_stream() -> Vec<u8> {
        let mut seq = FapSequence::new("worked", 25.0);
        for (n, v) in [(0, 250), (1, 262)] {
            let mut f = FapFrame::new(n);
            f.set(3, v);
            seq.frames.push(f);
        }
        encode(&seq, &EncoderSettings::default()).unwrap().bytes
    }

    #[test]
    fn dct_coding_type_is_rejected_as_unsupported() {
        let mut bytes = worked_stream();
        // Bit 103: coding_type (32 start code, 19 header, 5 quant, 3 + 19 + 24 group masks, gender).
        bytes[103 / 8] ^= 0x80 >> (103 % 8);
        let out = decode(&bytes, &DecoderOptions::default());
        assert!(matches!(out.error, Some(DecodeError::UnsupportedDct { bit: 103, frame: 0 })), "{:?}", out.error);
        assert_eq!(out.error.map(|e| e.kind()), Some(ErrorKind::Unsupported));
    }

    #[test]
    fn plane_start_codes_and_legacy_codes_are_accepted() {
        let plain = decode(&worked_stream(), &DecoderOptions::default());
        let mut seq = FapSequence::new("worked", 25.0);
        for (n, v) in [(0, 250), (1, 262)] {
            let mut f = FapFrame::new(n);
            f.set(3, v);
            seq.frames.push(f);
        }
        let with = encode(&seq, &EncoderSettings { plane_start_codes: true, ..Default::default() }).unwrap();
        let out = decode(&with.bytes, &DecoderOptions::default());
        assert_eq!(out.error, None);
        assert_eq!(out.sequence.frames, plain.sequence.frames);
        assert!(out.frames.iter().all(|f| f.start_code));
        // Legacy object (0x101) and plane (0x103) start codes.
        let mut legacy = with.bytes.clone();
        legacy[3] = 0x01;
        legacy[8] = 0x03;
        let out = decode(&legacy, &DecoderOptions::default());
        assert_eq!(out.error, None);
        assert_eq!(out.sequence.frames, plain.sequence.frames);
    }

    #[test]
    fn wrong_marker_bits_warn_by_default_and_fail_in_strict_mode() {
        let mut bytes = worked_stream();
        bytes[56 / 8] ^= 0x80; // group 1 marker bit: bit 56, the first of byte 7
        let lenient = decode(&bytes, &DecoderOptions::default());
        assert_eq!(lenient.error, None);
        assert_eq!(lenient.warnings.len(), 1);
        let strict = decode(&bytes, &DecoderOptions { strict: true, ..Default::default() });
        assert!(matches!(strict.error, Some(DecodeError::Marker { frame: 0, .. })));
    }

    #[test]
    fn skips_and_time_codes_set_numbers_and_pts() {
        let mut seq = FapSequence::new("gaps", 25.0);
        for n in [0u32, 1, 17, 18, 60] {
            let mut f = FapFrame::new(n);
            f.set(48, 1000);
            seq.frames.push(f);
        }
        let enc = encode(&seq, &EncoderSettings::default()).unwrap();
        let out = decode(&enc.bytes, &DecoderOptions::default());
        assert_eq!(out.error, None);
        let numbers: Vec<u32> = out.sequence.frames.iter().map(|f| f.number).collect();
        assert_eq!(numbers, vec![0, 1, 17, 18, 60]);
        let pts: Vec<f64> = out.frames.iter().map(|f| f.pts_ms.unwrap_or(-1.0)).collect();
        assert_eq!(pts, vec![0.0, 40.0, 680.0, 720.0, 2400.0]);
        assert_eq!(out.frames[1].skip, 15);
        assert_eq!(out.sequence.frames, enc.reconstruction.frames);
    }

    /// §11 worked example (body only): bap_quant 1, only BAP 4 l_hip_flexion masked;
    /// 17000 (I) then 17350 (P) reconstruct as 17000 and 17340, PTS 0 and 40.
    #[test]
    fn worked_example_body() {
        use crate::bap::{BapFrame, BapSequence};
        let mut expected =
            vec![0x00, 0x00, 0x01, 0xba, 0xd1, 0x90, 0x01, 0x96, 0x24, 0x92, 0x49, 0x24, 0x92, 0x49, 0x24, 0x92, 0x43];
        expected.extend([0xff; 44]);
        expected.extend([0xde, 0x46, 0x8f, 0xfb, 0x7f, 0x00, 0x00, 0x01, 0xb1]);
        assert_eq!(expected.len(), 70);
        let mut body = BapSequence::new("worked", 25.0);
        for (n, v) in [(0, 17000), (1, 17350)] {
            let mut f = BapFrame::new(n);
            f.set(4, v);
            body.frames.push(f);
        }
        let enc = encode_fba(None, Some(&body), &EncoderSettings::default()).unwrap();
        assert_eq!(enc.bytes, expected);
        let out = decode(&expected, &DecoderOptions::default());
        assert_eq!(out.error, None);
        assert!(out.sequence.frames.is_empty());
        let values: Vec<Option<i32>> = out.body.frames.iter().map(|f| f.get(4)).collect();
        assert_eq!(values, vec![Some(17000), Some(17340)]);
        let pts: Vec<Option<f64>> = out.frames.iter().map(|f| f.pts_ms).collect();
        assert_eq!(pts, vec![Some(0.0), Some(40.0)]);
        assert_eq!(Some(out.body.frames), enc.body_reconstruction.map(|b| b.frames));
    }
}
