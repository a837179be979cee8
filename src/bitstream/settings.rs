//! Encoder settings and decoder options, including the compatibility switches of the quirk
//! register (§12). Defaults reproduce the reference vectors (`tests/vectors/fba/README.md`).

use super::arith::Rewind;
use crate::bap::tables::BqpTable;

/// How the encoder picks the 5-bit range codes of each I frame (§4.2, §4.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum RangeChoice {
    /// The same code for every masked FAP and all four blocks (31 = ±1860, the visage API
    /// default and the vectors' setting).
    Fixed(u8),
    /// The smallest code that covers the values of the I frame and the differences of the P
    /// frames up to the next I frame, per FAP and block.
    Tightest,
}

/// How group mask types are chosen (§1.4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum MaskTypeChoice {
    /// 3 for a complete group, 0 for an empty one, else 1 (or 2 for groups the frame marks
    /// "interpolate"): the vectors' choice.
    #[default]
    Compact,
    /// 1 (or 2) with explicit bits for every non-empty group.
    Explicit,
}

/// What the encoder does about segment ends and frame boundaries a visage decoder would
/// misread (VQ-14, VQ-28).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum HazardPolicy {
    /// Avoid them (plane start code before the frame, else an I frame instead of a P frame);
    /// report what cannot be avoided. Streams without hazards are unchanged.
    #[default]
    Avoid,
    /// Only report them in the statistics.
    Report,
    /// Refuse to produce the stream.
    Refuse,
}

/// Encoder parameters.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EncoderSettings {
    /// fap_quant 0–31 (0 = no quantisation).
    pub fap_quant: u8,
    /// bap_quant 0–31, index into bap_pred_scale (0 = no quantisation).
    pub bap_quant: u8,
    /// BQP table (VQ-10).
    pub bqp_table: BqpTable,
    /// An I frame every `intra_period` frames (frame index multiple of it); 0 = only at
    /// frame 0 and on mask changes.
    pub intra_period: usize,
    /// Frame rate to signal; `None` = the sequence's.
    pub frame_rate: Option<f64>,
    /// Send frequency_offset (×1000/1001). A visage decoder then derives rate 0 (VQ-4).
    pub frequency_offset: bool,
    /// Range codes.
    pub ranges: RangeChoice,
    /// With [`RangeChoice::Fixed`], widen a FAP's code when a value needs it instead of
    /// refusing the sequence.
    pub auto_widen: bool,
    /// When a P frame needs a difference that even the widest range code (31) cannot
    /// carry, code that frame as an I frame instead of refusing the sequence (reported in
    /// [`super::EncodeStats::forced_intra`] and a warning). Not applied to EPF-controlled
    /// runs, whose frame types are given.
    pub intra_fallback: bool,
    /// Mask types.
    pub mask_types: MaskTypeChoice,
    /// Signal gaps in frame numbers with skip_frames (frame k carries the gap to k+1).
    pub skips_from_numbers: bool,
    /// suggested_gender (VQ-7).
    pub gender: bool,
    /// Plane start code before every frame (VQ-1, opt-in).
    pub plane_start_codes: bool,
    /// VQ-14 / VQ-28 policy.
    pub hazards: HazardPolicy,
}

impl Default for EncoderSettings {
    fn default() -> Self {
        EncoderSettings {
            fap_quant: 1,
            bap_quant: 1,
            bqp_table: BqpTable::Experiment,
            intra_period: 0,
            frame_rate: None,
            frequency_offset: false,
            ranges: RangeChoice::Fixed(31),
            auto_widen: false,
            intra_fallback: true,
            mask_types: MaskTypeChoice::Compact,
            skips_from_numbers: true,
            gender: false,
            plane_start_codes: false,
            hazards: HazardPolicy::Avoid,
        }
    }
}

/// Decoder options.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DecoderOptions {
    /// Stop with [`super::DecodeError::FrameLimit`] after this many frames (bounded memory).
    pub max_frames: usize,
    /// Reject wrong marker bits and other leniencies of the visage decoder (VQ-2, VQ-6).
    pub strict: bool,
    /// Segment-end rewind (VQ-14).
    pub rewind: Rewind,
    /// Reproduce the visage rate 0 for frequency_offset = 1 (VQ-4).
    pub visage_zero_rate: bool,
    /// Record a syntax trace (for `fba dump`).
    pub trace: bool,
    /// BQP table (VQ-10).
    pub bqp_table: BqpTable,
    /// Body-only frame rate from the integer field alone, as visage (VQ-29).
    pub visage_body_rate: bool,
    /// After a damaged frame, look for the next plane start code followed by an I frame and
    /// go on from there (frames in between are lost and reported in
    /// [`super::DecodeOutput::resyncs`]). Off: stop at the first error (`fba decode --strict`).
    pub resync: bool,
}

impl Default for DecoderOptions {
    fn default() -> Self {
        DecoderOptions {
            max_frames: 1_000_000,
            strict: false,
            rewind: Rewind::Visage,
            visage_zero_rate: false,
            trace: false,
            bqp_table: BqpTable::Experiment,
            visage_body_rate: false,
            resync: true,
        }
    }
}

/// Per-frame coding decisions given from outside (an encoder parameter file, §8.2) instead of
/// being derived from [`EncoderSettings`]. Used by [`super::encode::encode_fba_controlled`];
/// an empty control list means "decide automatically".
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameControl {
    /// is_intra. A mask change in a frame that is not intra is refused (the mask can only
    /// change in an I frame); hazard avoidance may still turn a P frame into an I frame.
    pub intra: bool,
    /// fap_quant from this I frame on (ignored in P frames); `None` keeps the one in force.
    pub fap_quant: Option<u8>,
    /// bap_quant from this I frame on.
    pub bap_quant: Option<u8>,
    /// Range codes (I max, I min, P max, P min; index FAP - 1) to signal in this I frame;
    /// `None` lets [`EncoderSettings::ranges`] choose.
    pub fap_range_codes: Option<[[u8; crate::fap::tables::NUM_FAPS]; 4]>,
    /// BAP range codes per BAP (index BAP - 1): [I max, I min, P max, P min].
    pub bap_range_codes: Option<Vec<[u8; 4]>>,
    /// Timing fields of the frame (frame rate and time code are written only in I frames);
    /// `None` lets the encoder derive them (frame rate in every I frame, skips from numbers).
    pub timing: Option<super::syntax::Timing>,
}
