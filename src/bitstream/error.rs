//! Typed errors of the codec. Decoder errors carry the bit offset where the stream went
//! wrong and say who is at fault ([`ErrorKind`]); encoder errors name the frame, the
//! parameter, the value and the rule.

/// Who is at fault.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum ErrorKind {
    /// The stream (or the input sequence) breaks the syntax or its own signalled limits.
    BadInput,
    /// A valid feature this implementation does not support.
    Unsupported,
    /// A configured limit was reached.
    Limit,
}

/// Why decoding stopped. Every variant carries `bit`, the offset in the stream.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error, serde::Serialize)]
#[non_exhaustive]
pub enum DecodeError {
    /// The first 32 bits are not fba_object_start_code (or the legacy 0x101).
    #[error("bit {bit}: not an FBA stream: start code {found:#010x}, expected 0x000001ba")]
    BadStartCode {
        /// Offset.
        bit: u64,
        /// What was found.
        found: u32,
    },
    /// The data ended inside a syntax element or before the end code.
    #[error("bit {bit}: stream truncated while reading {what}")]
    Truncated {
        /// Offset of the first missing bit.
        bit: u64,
        /// The element being read.
        what: &'static str,
    },
    /// A `0` where the stuffing `1` after 22 zeros must be (§2.6; also VQ-14).
    #[error("bit {bit}: frame {frame}: marker bit stuffing error in the {segment} segment (a 0 after 22 zeros)")]
    Stuffing {
        /// Offset.
        bit: u64,
        /// Frame index.
        frame: usize,
        /// Segment name.
        segment: &'static str,
    },
    /// The arithmetic decoder's registers left their interval (corrupt data).
    #[error("bit {bit}: frame {frame}: arithmetic decoder lost synchronisation in the {segment} segment")]
    ArithDesync {
        /// Offset.
        bit: u64,
        /// Frame index.
        frame: usize,
        /// Segment name.
        segment: &'static str,
    },
    /// coding_type 1 (DCT / segment coding): no source describes it (§7, VQ-23).
    #[error("bit {bit}: frame {frame}: DCT coding_type is not supported (no known source describes it, spec §7)")]
    UnsupportedDct {
        /// Offset.
        bit: u64,
        /// Frame index.
        frame: usize,
    },
    /// bap_mask_type 2 is invalid (VQ-9; the visage decoder exits with "wrong BAP mask type").
    #[error("bit {bit}: frame {frame}: BAP group {group} has mask type 2, which is invalid for BAPs")]
    BadBapMaskType {
        /// Offset.
        bit: u64,
        /// Frame index.
        frame: usize,
        /// Group 1..=24.
        group: usize,
    },
    /// A masked BAP whose range was never signalled (VQ-31: visage would use uninitialised memory).
    #[error("bit {bit}: frame {frame}: {param} is masked but its range was never signalled")]
    UnsignalledBapRange {
        /// Offset.
        bit: u64,
        /// Frame index.
        frame: usize,
        /// BAP label.
        param: String,
    },
    /// A P frame for a part that has not had an I frame yet.
    #[error("bit {bit}: frame {frame}: P frame before any I frame")]
    PFrameBeforeIntra {
        /// Offset.
        bit: u64,
        /// Frame index.
        frame: usize,
    },
    /// A reconstructed value does not fit its field (or overflows).
    #[error("bit {bit}: frame {frame}: {param} reconstructs to {value}, outside {min}..={max}")]
    ValueOutOfRange {
        /// Offset.
        bit: u64,
        /// Frame index.
        frame: usize,
        /// Parameter label.
        param: String,
        /// The value.
        value: i64,
        /// Smallest allowed.
        min: i64,
        /// Largest allowed.
        max: i64,
    },
    /// A marker bit that must be 1 is 0 (strict mode only, VQ-6).
    #[error("bit {bit}: frame {frame}: {what} marker bit is 0 (strict mode)")]
    Marker {
        /// Offset.
        bit: u64,
        /// Frame index.
        frame: usize,
        /// Which marker.
        what: &'static str,
    },
    /// Frame limit of the decoder options reached.
    #[error("bit {bit}: frame limit of {limit} frames reached (raise it with DecoderOptions::max_frames or fba decode --max-frames)")]
    FrameLimit {
        /// Offset.
        bit: u64,
        /// The limit.
        limit: usize,
    },
}

impl DecodeError {
    /// Who is at fault.
    pub fn kind(&self) -> ErrorKind {
        match self {
            DecodeError::UnsupportedDct { .. } => ErrorKind::Unsupported,
            DecodeError::FrameLimit { .. } => ErrorKind::Limit,
            _ => ErrorKind::BadInput,
        }
    }

    /// The bit offset.
    pub fn bit(&self) -> u64 {
        match self {
            DecodeError::BadStartCode { bit, .. }
            | DecodeError::Truncated { bit, .. }
            | DecodeError::Stuffing { bit, .. }
            | DecodeError::ArithDesync { bit, .. }
            | DecodeError::UnsupportedDct { bit, .. }
            | DecodeError::BadBapMaskType { bit, .. }
            | DecodeError::UnsignalledBapRange { bit, .. }
            | DecodeError::PFrameBeforeIntra { bit, .. }
            | DecodeError::ValueOutOfRange { bit, .. }
            | DecodeError::Marker { bit, .. }
            | DecodeError::FrameLimit { bit, .. } => *bit,
        }
    }
}

/// Why the encoder refused a sequence.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EncodeError {
    /// A value (I frame) or difference (P frame) does not fit the signalled range.
    #[error(
        "frame {frame} (number {number}): {param} {what} {value} quantises to level {level}, outside the \
         {kind}-frame range {min}..={max} (range code {code}); {hint}"
    )]
    OutOfRange {
        /// Frame index in the sequence.
        frame: usize,
        /// Frame number.
        number: u32,
        /// Parameter label ("FAP 3 open_jaw").
        param: String,
        /// "value" or "difference".
        what: &'static str,
        /// The value or difference in FAPU.
        value: i64,
        /// Its quantised level.
        level: i64,
        /// "I" or "P".
        kind: &'static str,
        /// Smallest level.
        min: i64,
        /// Largest level.
        max: i64,
        /// Range code in force (31 = widest).
        code: u8,
        /// What would make it fit.
        hint: &'static str,
    },
    /// A field outside its domain (viseme > 14, expression > 6, ...).
    #[error("frame {frame} (number {number}): {param} = {value} is outside {min}..={max}")]
    InvalidValue {
        /// Frame index.
        frame: usize,
        /// Frame number.
        number: u32,
        /// Field label.
        param: String,
        /// Value.
        value: i64,
        /// Smallest allowed.
        min: i64,
        /// Largest allowed.
        max: i64,
    },
    /// A setting the syntax cannot carry.
    #[error("invalid encoder setting: {0}")]
    Setting(String),
    /// Frame numbers must increase.
    #[error("frame {frame}: frame number {number} does not follow {previous}")]
    FrameOrder {
        /// Frame index.
        frame: usize,
        /// Its number.
        number: u32,
        /// The previous number.
        previous: u32,
    },
    /// A visage decoder would misread the stream (VQ-14 / VQ-28) and the policy refuses it.
    #[error("frame {frame}: {hazard}")]
    Hazard {
        /// Frame index.
        frame: usize,
        /// Description.
        hazard: String,
    },
}

impl EncodeError {
    /// Who is at fault.
    pub fn kind(&self) -> ErrorKind {
        ErrorKind::BadInput
    }
}
