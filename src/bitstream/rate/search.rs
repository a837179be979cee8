//! The search: for each candidate segment length, segment by segment, every quantiser and
//! strategy is planned and encoded on its own, and the one with the fewest real bits is kept
//! (the held values it leaves are where the next segment starts). The segment lengths are
//! then compared on the whole stream, again by its real bit count.

use super::assemble::encode_segments;
use super::parts::PartInput;
use super::track::{continuation, max_quant, plan_segment, segment_units, Segment, Strategy, TrackError};
use crate::bitstream::syntax::FrameRate;
use crate::bitstream::{EncodeError, Encoded, EncoderSettings};

/// Search space.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchSpace {
    /// Largest distance between I frames (`--seek-interval`); `None`: unbounded.
    pub seek_interval: Option<usize>,
    /// Quantiser of each part when fixed by the user (`--quant`, `--bap-quant`).
    pub fixed_quant: Vec<Option<u8>>,
    /// Segment lengths to try (empty: automatic).
    pub segment_lengths: Vec<usize>,
    /// Strategies to try.
    pub strategies: Vec<Strategy>,
}

impl Default for SearchSpace {
    fn default() -> Self {
        SearchSpace {
            seek_interval: None,
            fixed_quant: Vec::new(),
            segment_lengths: Vec::new(),
            strategies: vec![Strategy::Lazy, Strategy::Nearest],
        }
    }
}

/// Why the search failed.
#[derive(Debug)]
pub enum SearchError {
    /// No quantiser can carry the values within the limits.
    Impossible(String),
    /// The encoder refused a plan.
    Encode(EncodeError),
}

impl From<EncodeError> for SearchError {
    fn from(e: EncodeError) -> Self {
        SearchError::Encode(e)
    }
}

/// The quantisers tried below `qmax`: it, three quarters, half, a quarter, 1.
pub fn quant_candidates(qmax: u8) -> Vec<u8> {
    if qmax == 0 {
        return vec![0];
    }
    let mut c = vec![qmax, qmax * 3 / 4, qmax / 2, qmax / 4, 1];
    c.retain(|&q| q >= 1);
    c.dedup();
    c
}

/// The segment lengths tried for `n` frames.
pub fn segment_lengths(space: &SearchSpace, n: usize) -> Vec<usize> {
    if n == 0 {
        return vec![1];
    }
    let cap = space.seek_interval.unwrap_or(n).clamp(1, n.max(1));
    let mut out: Vec<usize> = if space.segment_lengths.is_empty() {
        [n, 400, 200, 100, 50].iter().map(|&l| l.min(cap)).collect()
    } else {
        space.segment_lengths.iter().map(|&l| l.clamp(1, cap)).collect()
    };
    out.sort_unstable_by(|a, b| b.cmp(a));
    out.dedup();
    out
}

/// A finished plan with its stream.
pub struct Found {
    /// Segments.
    pub segments: Vec<Segment>,
    /// The stream.
    pub encoded: Encoded,
    /// Input frame index of each sent frame.
    pub sent: Vec<usize>,
    /// Segment length used.
    pub segment_length: usize,
}

/// Plan the whole input with segments of at most `len` frames.
pub fn plan_with_length(
    parts: &[&PartInput],
    len: usize,
    space: &SearchSpace,
    settings: &EncoderSettings,
    rate: FrameRate,
) -> Result<Vec<Segment>, SearchError> {
    let n = parts.iter().map(|p| p.frames()).max().unwrap_or(0);
    let last = n.saturating_sub(1);
    let mut held: Vec<Vec<i32>> = parts.iter().map(|p| vec![0; p.slots()]).collect();
    let mut segments: Vec<Segment> = Vec::new();
    let mut s = 0;
    while s < n {
        let mut e = (s + len.max(1)).min(n);
        let units: Vec<Vec<bool>> = parts.iter().zip(&held).map(|(p, h)| segment_units(p, h, s, e)).collect();
        if let (true, Some(prev)) = (units.iter().all(|u| !u.contains(&true)), segments.last()) {
            let c = continuation(prev, &held, s, e, last);
            segments.push(c);
            s = e;
            continue;
        }
        for (k, (p, u)) in parts.iter().zip(&units).enumerate() {
            let (Some(q), m) = (space.fixed_quant.get(k).copied().flatten(), max_quant(p, u)) else { continue };
            if q > m {
                return Err(SearchError::Impossible(format!(
                    "quantiser {q} (--quant / --bap-quant) is too coarse for the limits in frames {s}..{e}: \
                     at most {m} keeps half a step within every limit"
                )));
            }
        }
        let qmax: Vec<u8> = parts
            .iter()
            .zip(&units)
            .enumerate()
            .map(|(k, (p, u))| space.fixed_quant.get(k).copied().flatten().unwrap_or_else(|| max_quant(p, u)))
            .collect();
        let cands: Vec<Vec<u8>> = qmax
            .iter()
            .enumerate()
            .map(
                |(k, &q)| {
                    if space.fixed_quant.get(k).copied().flatten().is_some() {
                        vec![q]
                    } else {
                        quant_candidates(q)
                    }
                },
            )
            .collect();
        let best = 'segment: loop {
            let mut best: Option<(u64, Segment)> = None;
            let mut why = String::new();
            // Part by part: the others at their coarsest candidate.
            let mut chosen: Vec<u8> = cands.iter().map(|c| c.first().copied().unwrap_or(0)).collect();
            for k in 0..parts.len() {
                let Some(list) = cands.get(k) else { continue };
                let mut part_best: Option<(u64, u8)> = None;
                // Coarse to fine per strategy, stopping once a finer quantiser costs more.
                for &strategy in &space.strategies {
                    let mut previous: Option<u64> = None;
                    for &q in list {
                        let mut quants = chosen.clone();
                        if let Some(slot) = quants.get_mut(k) {
                            *slot = q;
                        }
                        match plan_segment(parts, &held, s, e, &quants, strategy, last) {
                            Ok(seg) => {
                                let bits = match encode_segments(parts, std::slice::from_ref(&seg), settings, rate) {
                                    Ok((enc, _)) => enc.stats.bits,
                                    Err(err) => {
                                        why = err.to_string();
                                        continue;
                                    }
                                };
                                if best.as_ref().is_none_or(|(b, _)| bits < *b) {
                                    best = Some((bits, seg));
                                }
                                if part_best.is_none_or(|(b, _)| bits < b) {
                                    part_best = Some((bits, q));
                                }
                                if previous.is_some_and(|p| bits > p) {
                                    break;
                                }
                                previous = Some(bits);
                            }
                            Err(TrackError::Split(f)) if f > s => {
                                e = f;
                                continue 'segment;
                            }
                            Err(TrackError::Split(_)) => {}
                            Err(TrackError::Infeasible(m)) => why = m,
                        }
                    }
                }
                if let (Some((_, q)), Some(slot)) = (part_best, chosen.get_mut(k)) {
                    *slot = q;
                }
            }
            match best {
                Some((_, seg)) => break seg,
                None => {
                    return Err(SearchError::Impossible(format!(
                        "frames {s}..{e}: no quantiser carries the values within the limits ({why})"
                    )))
                }
            }
        };
        held = best.parts.iter().map(|p| p.rec_end.clone()).collect();
        s = best.end;
        segments.push(best);
    }
    Ok(segments)
}

/// Try every segment length; keep the smallest stream.
pub fn search(
    parts: &[&PartInput],
    space: &SearchSpace,
    settings: &EncoderSettings,
    rate: FrameRate,
) -> Result<Found, SearchError> {
    let n = parts.iter().map(|p| p.frames()).max().unwrap_or(0);
    let mut best: Option<Found> = None;
    let mut failure = None;
    for len in segment_lengths(space, n) {
        // A length whose I frames land where no quantiser carries the values may still lose
        // to one whose I frames do not.
        let segments = match plan_with_length(parts, len, space, settings, rate) {
            Ok(s) => s,
            Err(e) => {
                failure = Some(e);
                continue;
            }
        };
        let (encoded, sent) = encode_segments(parts, &segments, settings, rate)?;
        // Shorter segments only pay while they keep paying.
        if best.as_ref().is_some_and(|b| encoded.stats.bits > b.encoded.stats.bits) {
            break;
        }
        if best.as_ref().is_none_or(|b| encoded.stats.bits < b.encoded.stats.bits) {
            best = Some(Found { segments, encoded, sent, segment_length: len });
        }
    }
    match (best, failure) {
        (Some(b), _) => Ok(b),
        (None, Some(e)) => Err(e),
        (None, None) => Err(SearchError::Impossible("no frame to encode".into())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn candidates_and_lengths() {
        assert_eq!(quant_candidates(0), vec![0]);
        assert_eq!(quant_candidates(1), vec![1]);
        assert_eq!(quant_candidates(8), vec![8, 6, 4, 2, 1]);
        assert_eq!(quant_candidates(31), vec![31, 23, 15, 7, 1]);
        let space = SearchSpace { seek_interval: Some(150), ..SearchSpace::default() };
        assert_eq!(segment_lengths(&space, 1000), vec![150, 100, 50]);
        assert_eq!(segment_lengths(&SearchSpace::default(), 108), vec![108, 100, 50]);
        assert_eq!(segment_lengths(&SearchSpace::default(), 0), vec![1]);
    }
}
