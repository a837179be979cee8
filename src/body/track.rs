//! A BAP sequence as a function of time: every decoded frame's values with the BAPs it did not
//! send held from the frame before (a BAP once sent keeps its value, as FAPs do), keyed at
//! `frame.number / frame_rate` seconds (kept increasing), sampled with linear interpolation
//! between neighbouring keys (or the previous key).

use super::BodyError;
use crate::bap::tables::NUM_BAPS;
use crate::bap::BapSequence;

/// Most output samples `BapTrack::sample_times` hands out.
pub const MAX_SAMPLES: u64 = 10_000_000;

/// Keys of a BAP sequence.
#[derive(Clone, Debug, PartialEq)]
pub struct BapTrack {
    times: Vec<f64>,
    /// `NUM_BAPS` values per key, key-major.
    values: Vec<i32>,
}

impl BapTrack {
    /// The keys of `seq`.
    pub fn new(seq: &BapSequence) -> Result<BapTrack, BodyError> {
        let rate = seq.frame_rate;
        if !(rate.is_finite() && rate > 0.0) {
            return Err(BodyError::Invalid {
                offset: None,
                node: format!("BAP sequence {:?}", seq.name),
                rule: format!("frame rate {rate} must be a positive number"),
            });
        }
        let mut times: Vec<f64> = Vec::with_capacity(seq.frames.len());
        let mut values: Vec<i32> = Vec::with_capacity(seq.frames.len() * NUM_BAPS);
        let mut held = vec![0i32; NUM_BAPS];
        for f in &seq.frames {
            let mut t = f64::from(f.number) / rate;
            if let Some(&prev) = times.last() {
                if t <= prev {
                    t = prev + 1.0 / rate;
                }
            }
            for n in f.masked() {
                if let (Some(slot), Some(v)) = (held.get_mut(usize::from(n) - 1), f.get(n)) {
                    *slot = v;
                }
            }
            times.push(t);
            values.extend_from_slice(&held);
        }
        Ok(BapTrack { times, values })
    }

    /// Key times, seconds.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// First and last key time (0, 0 when empty).
    pub fn span(&self) -> (f64, f64) {
        (self.times.first().copied().unwrap_or(0.0), self.times.last().copied().unwrap_or(0.0))
    }

    fn key(&self, k: usize) -> &[i32] {
        self.values.get(k * NUM_BAPS..(k + 1) * NUM_BAPS).unwrap_or(&[])
    }

    /// Values at `t` seconds into `out` (`NUM_BAPS` entries): held before the first and after
    /// the last key, linear (rounded to the unit) or the previous key in between.
    pub fn sample(&self, t: f64, linear: bool, out: &mut Vec<i32>) {
        out.clear();
        out.resize(NUM_BAPS, 0);
        if self.times.is_empty() {
            return;
        }
        let next = self.times.partition_point(|&x| x <= t);
        let (a, b, w) = match next {
            0 => (0, 0, 0.0),
            n if n >= self.times.len() => (n - 1, n - 1, 0.0),
            n => {
                let (ta, tb) =
                    (self.times.get(n - 1).copied().unwrap_or(0.0), self.times.get(n).copied().unwrap_or(0.0));
                (n - 1, n, if linear && tb > ta { (t - ta) / (tb - ta) } else { 0.0 })
            }
        };
        let (ka, kb) = (self.key(a), self.key(b));
        for ((o, &x), &y) in out.iter_mut().zip(ka).zip(kb) {
            *o = if w == 0.0 { x } else { (f64::from(x) + (f64::from(y) - f64::from(x)) * w).round() as i32 };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bap::BapFrame;

    #[test]
    fn unsent_baps_hold_and_samples_interpolate() {
        let mut seq = BapSequence::new("t", 10.0);
        let mut f0 = BapFrame::new(0);
        f0.set(4, 1000);
        f0.set(5, 7);
        let mut f1 = BapFrame::new(1);
        f1.set(4, 3000);
        seq.frames = vec![f0, f1];
        let track = BapTrack::new(&seq).unwrap();
        let mut v = Vec::new();
        track.sample(0.05, true, &mut v);
        assert_eq!((v[3], v[4]), (2000, 7));
        track.sample(0.05, false, &mut v);
        assert_eq!(v[3], 1000);
        track.sample(5.0, true, &mut v);
        assert_eq!((v[3], v[4]), (3000, 7));
        assert_eq!(track.span(), (0.0, 0.1));
        assert!(BapTrack::new(&BapSequence::new("bad", 0.0)).is_err());
    }
}
