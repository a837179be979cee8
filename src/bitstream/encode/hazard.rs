//! Hazard avoidance: the places in a built stream that a visage decoder would misread (VQ-14
//! look-ahead stuffing after a segment end, VQ-28 start-code emulation at a frame's peek), and
//! the one change that avoids each (a plane start code before a frame, else an I frame).

use std::collections::BTreeSet;

use super::emit::Built;
use crate::bitstream::arith::{REWIND_BITS, ZERO_RUN_LIMIT};
use crate::bitstream::bits::peek_position;
use crate::bitstream::syntax::{is_plane_start_code, END_CODE};

/// What a visage decoder would get wrong.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub enum HazardKind {
    /// VQ-14: the decoder's look-ahead beyond this segment's end meets the 22-zero rule.
    LookaheadStuffing {
        /// "viseme", "expression", "fap" or "bap".
        segment: &'static str,
    },
    /// VQ-28: the 32 bits at the peek before this frame read as a start or end code.
    StartCodeEmulation {
        /// The word seen.
        word: u32,
    },
}

/// One hazard found in the produced stream.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Hazard {
    /// Frame index.
    pub frame: usize,
    /// Bit position (segment end or peek position).
    pub bit: u64,
    /// What.
    pub kind: HazardKind,
}

impl std::fmt::Display for Hazard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.kind {
            HazardKind::LookaheadStuffing { segment } => write!(
                f,
                "bit {}: the {segment} segment of frame {} ends in zeros that a visage decoder's look-ahead \
                 takes for stuffing (VQ-14)",
                self.bit, self.frame
            ),
            HazardKind::StartCodeEmulation { word } => write!(
                f,
                "bit {}: the byte-aligned peek before frame {} reads {word:#010x}, a start/end code (VQ-28)",
                self.bit, self.frame
            ),
        }
    }
}

/// The hazards of §2.10 (VQ-14) and §1.2 (VQ-28) in a built stream, by frame and bit.
pub(super) fn find_hazards(b: &Built) -> Vec<Hazard> {
    let mut out = Vec::new();
    for &(frame, segment, end) in &b.segments {
        let mut zr = end.zerorun;
        for k in 0..REWIND_BITS {
            if zr == ZERO_RUN_LIMIT {
                out.push(Hazard { frame, bit: end.end, kind: HazardKind::LookaheadStuffing { segment } });
                break;
            }
            match b.writer.bit(end.end + k) {
                Some(true) => zr = 0,
                Some(false) => zr += 1,
                None => break,
            }
        }
    }
    for (k, f) in b.frames.iter().enumerate() {
        if f.start_code {
            continue;
        }
        let at = peek_position(f.start);
        if let Some(word) = b.writer.peek32(at) {
            if word == END_CODE || is_plane_start_code(word) {
                out.push(Hazard { frame: k, bit: at, kind: HazardKind::StartCodeEmulation { word } });
            }
        }
    }
    out.sort_by_key(|h| (h.frame, h.bit));
    out
}

/// One avoidance step for a hazard; returns whether anything changed. A start-code emulation
/// gets a plane start code before its frame; a look-ahead hazard at a frame's end gets one
/// before the next frame, else (mid-frame, or the last frame) its P frame becomes an I frame.
pub(super) fn avoid(
    h: &Hazard,
    b: &Built,
    intra: &[bool],
    forced: &mut BTreeSet<usize>,
    start_codes: &mut BTreeSet<usize>,
) -> bool {
    match h.kind {
        HazardKind::StartCodeEmulation { .. } => start_codes.insert(h.frame),
        HazardKind::LookaheadStuffing { .. } => {
            let at_frame_end = b.frames.get(h.frame).is_some_and(|f| f.end == h.bit);
            let next = h.frame + 1;
            if at_frame_end && next < intra.len() && !start_codes.contains(&next) {
                return start_codes.insert(next);
            }
            let p_frame = intra.get(h.frame).is_some_and(|&i| !i);
            p_frame && forced.insert(h.frame)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::emit::FramePos;
    use super::*;
    use crate::bitstream::arith::SegmentEnd;
    use crate::bitstream::bits::BitWriter;

    /// A built stream of `bits` with frames at the given (start, end) and one segment end.
    fn built(bits: &[(u32, u32)], frames: &[(u64, u64)], segment: Option<(usize, SegmentEnd)>) -> Built {
        let mut writer = BitWriter::new();
        for &(v, n) in bits {
            writer.put_bits(v, n);
        }
        Built {
            writer,
            frames: frames.iter().map(|&(start, end)| FramePos { start, end, start_code: false }).collect(),
            segments: segment.map(|(f, e)| (f, "fap", e)).into_iter().collect(),
            stuffed: 0,
        }
    }

    #[test]
    fn start_code_emulation_at_a_frame_peek_is_found_and_gets_a_start_code() {
        // Frame 1 starts at bit 40 (aligned): the peek is one byte further, at 48, and reads
        // the end code.
        let b = built(&[(0xFFFF_FFFF, 32), (0xFFFF, 16), (END_CODE, 32)], &[(0, 40), (40, 80)], None);
        let h = find_hazards(&b);
        assert_eq!(h, vec![Hazard { frame: 1, bit: 48, kind: HazardKind::StartCodeEmulation { word: END_CODE } }]);
        let (mut forced, mut sc) = (BTreeSet::new(), BTreeSet::new());
        assert!(avoid(&h[0], &b, &[true, false], &mut forced, &mut sc));
        assert_eq!((forced.len(), sc.into_iter().collect::<Vec<_>>()), (0, vec![1]));
    }

    #[test]
    fn lookahead_hazard_needs_the_zero_run_limit() {
        // A segment ending after ZERO_RUN_LIMIT - 3 zeros, followed by three more zeros: hazard.
        let end = SegmentEnd { end: 32, zerorun: ZERO_RUN_LIMIT - 3 };
        let b = built(&[(0xFFFF_FFFF, 32), (0, 3), (0xFFFF_FFFF, 32)], &[(0, 32), (32, 67)], Some((0, end)));
        let h = find_hazards(&b);
        assert_eq!(h, vec![Hazard { frame: 0, bit: 32, kind: HazardKind::LookaheadStuffing { segment: "fap" } }]);
        // Avoided by a start code before the next frame (the segment ends its frame).
        let (mut forced, mut sc) = (BTreeSet::new(), BTreeSet::new());
        assert!(avoid(&h[0], &b, &[true, false], &mut forced, &mut sc));
        assert!(sc.contains(&1) && forced.is_empty());
        // A one inside the look-ahead clears the run: no hazard.
        let b = built(&[(0xFFFF_FFFF, 32), (0b001, 3), (0xFFFF_FFFF, 32)], &[(0, 32), (32, 67)], Some((0, end)));
        assert!(find_hazards(&b).is_empty());
    }

    #[test]
    fn a_mid_frame_lookahead_hazard_makes_a_p_frame_intra_and_leaves_an_i_frame() {
        let end = SegmentEnd { end: 16, zerorun: ZERO_RUN_LIMIT };
        let b = built(&[(0xFFFF_FFFF, 32)], &[(0, 32)], Some((0, end)));
        let h = find_hazards(&b);
        assert_eq!(h.len(), 1);
        let (mut forced, mut sc) = (BTreeSet::new(), BTreeSet::new());
        assert!(avoid(&h[0], &b, &[false], &mut forced, &mut sc));
        assert!(forced.contains(&0) && sc.is_empty());
        // Nothing to change for an I frame (it stays reported), nor twice for the same frame.
        assert!(!avoid(&h[0], &b, &[true], &mut BTreeSet::new(), &mut BTreeSet::new()));
        assert!(!avoid(&h[0], &b, &[false], &mut forced, &mut sc));
    }
}
