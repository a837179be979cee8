//! `--bitrate`: the smallest uniform error limit E whose rate-controlled stream fits a rate
//! B kbit/s with a buffer of B × W kbit, W the window in seconds: the average over the whole
//! input is at most B, and the bits of the frames presented within any W seconds (start code
//! counted in the first frame, end code in the last) at most B × W × 1000.
//!
//! Bits fall as E grows (a larger E allows everything a smaller one does), so E is found by
//! doubling then bisection; every probe is a full [`super::encode_max_error`].

use super::{encode_max_error, ErrorLimits, RateEncoded, RateError, RateRequest};
use crate::bap::BapSequence;
use crate::bitstream::EncoderSettings;
use crate::fap::FapSequence;

/// Largest E probed.
pub const MAX_E: i32 = 1 << 22;

/// A `--bitrate` request.
#[derive(Clone, Debug, PartialEq)]
pub struct BitrateRequest {
    /// Rate in kbit/s.
    pub kbit_per_s: f64,
    /// Window in seconds (buffer = rate × window).
    pub window_s: f64,
    /// Everything but the limits (search space; baselines are not used here).
    pub base: RateRequest,
}

/// The result.
#[derive(Clone, Debug)]
pub struct BitrateResult {
    /// The smallest E found to fit.
    pub max_error_limit: i32,
    /// Its stream.
    pub stream: RateEncoded,
    /// Buffer size in bits (rate × window).
    pub buffer_bits: u64,
    /// Largest bits in any window.
    pub peak_window_bits: u64,
    /// Every probe: (E, average kbit/s, peak window bits, fits).
    pub probes: Vec<(i32, f64, u64, bool)>,
}

/// Largest sum of bits of frames presented within `window_s` seconds of each other.
/// `times` (seconds) ascending, one per frame, `bits` per frame.
pub fn peak_window(times: &[f64], bits: &[u64], window_s: f64) -> u64 {
    let mut best = 0;
    let mut sum = 0u64;
    let mut j = 0;
    for (i, &t) in times.iter().enumerate() {
        while j < times.len() && times.get(j).is_some_and(|&u| u < t + window_s) {
            sum += bits.get(j).copied().unwrap_or(0);
            j += 1;
        }
        best = best.max(sum);
        sum -= bits.get(i).copied().unwrap_or(0).min(sum);
    }
    best
}

/// (average kbit/s, peak window bits) of a rate-controlled stream.
fn measure(s: &RateEncoded, fps: f64, window_s: f64) -> (f64, u64) {
    let stats = &s.encoded.stats;
    let mut bits = stats.frame_bits.clone();
    let framed: u64 = bits.iter().sum();
    if let Some(b) = bits.first_mut() {
        *b += 32;
    }
    if let Some(b) = bits.last_mut() {
        *b += stats.bits.saturating_sub(framed + 32);
    }
    let numbers: Vec<f64> = s.encoded.reconstruction.frames.iter().map(|f| f64::from(f.number) / fps).collect();
    let times = if numbers.len() == bits.len() {
        numbers
    } else {
        let body = s.encoded.body_reconstruction.as_ref();
        body.map(|b| b.frames.iter().map(|f| f64::from(f.number) / fps).collect()).unwrap_or_default()
    };
    (s.report.kbit_per_s, peak_window(&times, &bits, window_s))
}

/// The smallest E that fits.
pub fn encode_bitrate(
    face: Option<&FapSequence>,
    body: Option<&BapSequence>,
    settings: &EncoderSettings,
    req: &BitrateRequest,
) -> Result<BitrateResult, RateError> {
    if !(req.kbit_per_s.is_finite() && req.kbit_per_s > 0.0) {
        return Err(RateError::Impossible(format!("bit rate {} kbit/s is not positive", req.kbit_per_s)));
    }
    if !(req.window_s.is_finite() && req.window_s > 0.0) {
        return Err(RateError::Impossible(format!("window {} s is not positive", req.window_s)));
    }
    let fps = settings
        .frame_rate
        .unwrap_or_else(|| face.map_or_else(|| body.map_or(25.0, |b| b.frame_rate), |f| f.frame_rate));
    let buffer_bits = (req.kbit_per_s * req.window_s * 1000.0).floor() as u64;
    let mut probes = Vec::new();
    let mut probe = |e: i32| -> Result<(bool, RateEncoded), RateError> {
        let r = RateRequest { limits: ErrorLimits::uniform(e), baselines: Vec::new(), ..req.base.clone() };
        let s = encode_max_error(face, body, settings, &r)?;
        let (avg, peak) = measure(&s, fps, req.window_s);
        let fits = avg <= req.kbit_per_s && peak <= buffer_bits;
        probes.push((e, avg, peak, fits));
        Ok((fits, s))
    };
    let (fits0, s0) = probe(0)?;
    let mut best = (0, s0);
    if !fits0 {
        let mut lo = 0; // does not fit
        let mut hi = 1;
        loop {
            let (fits, s) = probe(hi)?;
            if fits {
                best = (hi, s);
                break;
            }
            lo = hi;
            if hi >= MAX_E {
                let (avg, peak) = measure(&s, fps, req.window_s);
                return Err(RateError::Impossible(format!(
                    "{} kbit/s with a {buffer_bits}-bit buffer ({} s) is below what the stream needs even when \
                     every value may be off by {MAX_E}: {avg:.3} kbit/s, {peak} bits in the fullest window \
                     (frame headers, the start and end codes)",
                    req.kbit_per_s, req.window_s
                )));
            }
            hi = (hi * 2).min(MAX_E);
        }
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            let (fits, s) = probe(mid)?;
            if fits {
                hi = mid;
                best = (mid, s);
            } else {
                lo = mid;
            }
        }
    }
    let (e, stream) = best;
    let (_, peak) = measure(&stream, fps, req.window_s);
    Ok(BitrateResult { max_error_limit: e, stream, buffer_bits, peak_window_bits: peak, probes })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_window_sums_frames_within_the_window() {
        let times = [0.0, 0.04, 0.08, 1.0, 1.04];
        let bits = [100, 10, 10, 50, 60];
        assert_eq!(peak_window(&times, &bits, 1.0), 120);
        assert_eq!(peak_window(&times, &bits, 0.05), 110);
        assert_eq!(peak_window(&times, &bits, 10.0), 230);
        assert_eq!(peak_window(&[], &[], 1.0), 0);
    }
}
