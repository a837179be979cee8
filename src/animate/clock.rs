//! The player clock: decoded frames on a timeline, sampled at any output rate.
//!
//! * Frame n of a sequence at `frame_rate` fps is shown at `number / frame_rate` seconds, so
//!   skipped frames (gaps in the numbers, e.g. a decoder that drops frames or a stream with
//!   frame skipping) keep their timing. A frame number that does not increase (hostile or
//!   concatenated input) is placed one frame period after the previous frame.
//! * Unsent FAPs keep their previous value ([`Hold::Previous`], the mask-type-1 rule,
//!   bitstream.md §1.4). In groups with fap_mask_type 2, and for FAPs never sent, the
//!   engine's completion (FIT, then left/right copy) runs first and the previous value is
//!   only the last resort. FAPs 1 / 2 not sent keep their previous visemes / expressions.
//! * Between two frames the values are interpolated ([`Interpolation::Linear`] by default,
//!   cubic Hermite with Catmull-Rom tangents on the real frame times as an option), so a
//!   25 fps stream plays smoothly at 60 fps. Viseme and expression amplitudes interpolate
//!   like FAPs, which blends the two visemes / expressions of neighbouring frames.
//! * [`FapState::blend`] is the weight-blend of two states (the seed's intermediate
//!   expressions between two key expressions).

use crate::fap::{FapSequence, NUM_FAPS};

use super::state::{FapState, Origin, StreamMemory};
use super::AnimateError;

/// Largest number of output samples one [`Timeline::sample_times`] call may produce.
pub const MAX_SAMPLES: u64 = 1 << 32;

/// How values between two decoded frames are computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Interpolation {
    /// The last decoded frame (no interpolation).
    Step,
    /// Linear between the two neighbouring frames. Default.
    #[default]
    Linear,
    /// Cubic Hermite through the four neighbouring frames (Catmull-Rom tangents using the
    /// real frame times; one-sided at the ends). May overshoot slightly.
    Cubic,
}

/// What an unsent FAP is in a frame after the first.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Hold {
    /// Keep the previous frame's value (module doc). Default.
    #[default]
    Previous,
    /// Neutral (0) unless completion computes it.
    Neutral,
}

/// Completed key states on a time axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Timeline {
    times: Vec<f64>,
    keys: Vec<FapState>,
}

impl Timeline {
    /// Build with [`Hold::Previous`]; `complete` fills unsent FAPs (normally
    /// [`Engine::complete`](super::Engine::complete); `|_| {}` for none).
    pub fn new(sequence: &FapSequence, complete: impl Fn(&mut FapState)) -> Result<Timeline, AnimateError> {
        Timeline::with_hold(sequence, Hold::Previous, complete)
    }

    /// Build with an explicit hold rule.
    pub fn with_hold(
        sequence: &FapSequence,
        hold: Hold,
        complete: impl Fn(&mut FapState),
    ) -> Result<Timeline, AnimateError> {
        Timeline::with_memory(sequence, hold, StreamMemory::default(), complete)
    }

    /// Build with an explicit hold rule and high-level memory (the stream's viseme /
    /// expression definitions and `init_face` base face, see [`StreamMemory`]), which the
    /// frames update in order.
    pub fn with_memory(
        sequence: &FapSequence,
        hold: Hold,
        mut memory: StreamMemory,
        complete: impl Fn(&mut FapState),
    ) -> Result<Timeline, AnimateError> {
        let rate = sequence.frame_rate;
        if !(rate.is_finite() && rate > 0.0) {
            return Err(AnimateError::BadSequence {
                name: sequence.name.clone(),
                rule: format!("frame rate {rate} must be a positive number"),
            });
        }
        let mut times: Vec<f64> = Vec::with_capacity(sequence.frames.len());
        let mut keys: Vec<FapState> = Vec::with_capacity(sequence.frames.len());
        for frame in &sequence.frames {
            let mut t = f64::from(frame.number) / rate;
            if let Some(&prev) = times.last() {
                if t <= prev {
                    t = prev + 1.0 / rate;
                }
            }
            let mut s = memory.state(frame);
            let prev = keys.last().filter(|_| hold == Hold::Previous);
            if let Some(p) = prev {
                for n in 3..=NUM_FAPS as u8 {
                    let interpolated = super::fit::in_mask_type_2_group(&s, n);
                    if s.get(n).is_none() && !interpolated && p.origin(n) == Origin::Sent {
                        s.set(n, p.value(n));
                    }
                }
                if !s.viseme_sent && p.viseme_sent {
                    s.viseme_sent = true;
                    s.visemes = p.visemes;
                }
                if !s.expression_sent && p.expression_sent {
                    s.expression_sent = true;
                    s.expressions = p.expressions;
                }
            }
            complete(&mut s);
            if let Some(p) = prev {
                for n in 3..=NUM_FAPS as u8 {
                    if s.get(n).is_none() {
                        if let Some(v) = p.get(n) {
                            s.set_with(n, v, p.origin(n));
                        }
                    }
                }
            }
            times.push(t);
            keys.push(s);
        }
        Ok(Timeline { times, keys })
    }

    /// Key times in seconds.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Completed key states, parallel to [`Timeline::times`].
    pub fn keys(&self) -> &[FapState] {
        &self.keys
    }

    /// Time of the first frame (0 when empty).
    pub fn start(&self) -> f64 {
        self.times.first().copied().unwrap_or(0.0)
    }

    /// Time of the last frame (0 when empty).
    pub fn end(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }

    /// Key `i`: its time and state (`times` and `keys` are parallel).
    fn key(&self, i: usize) -> Option<(f64, &FapState)> {
        self.times.get(i).copied().zip(self.keys.get(i))
    }

    /// The state at time `t` (seconds); before the first / after the last frame, that frame.
    pub fn sample(&self, t: f64, interpolation: Interpolation) -> FapState {
        let Some((t_first, first)) = self.key(0) else {
            return FapState::default();
        };
        if t <= t_first {
            return first.clone();
        }
        // Index of the last key at or before t: below `times.len()`, so `key(i)` exists.
        let i = self.times.partition_point(|&k| k <= t).saturating_sub(1);
        let Some((t1, k1)) = self.key(i) else {
            return first.clone();
        };
        // After the last key, or no interpolation: key i itself.
        let Some((t2, k2)) = self.key(i + 1).filter(|_| interpolation != Interpolation::Step) else {
            return k1.clone();
        };
        let w = (t - t1) / (t2 - t1);
        match interpolation {
            Interpolation::Step | Interpolation::Linear => FapState::blend(k1, k2, w),
            Interpolation::Cubic => {
                // One-sided at the ends: the outer neighbours fall back to keys i / i + 1.
                let before = self.key(i.saturating_sub(1)).unwrap_or((t1, k1));
                let after = self.key(i + 2).unwrap_or((t2, k2));
                Timeline::cubic([before, (t1, k1), (t2, k2), after], w)
            }
        }
    }

    fn cubic(keys: [(f64, &FapState); 4], w: f64) -> FapState {
        let [(t0, k0), (t1, k1), (t2, k2), (t3, k3)] = keys;
        let h = t2 - t1;
        // Hermite basis.
        let (w2, w3) = (w * w, w * w * w);
        let h00 = 2.0 * w3 - 3.0 * w2 + 1.0;
        let h10 = w3 - 2.0 * w2 + w;
        let h01 = -2.0 * w3 + 3.0 * w2;
        let h11 = w3 - w2;
        let tangent = |a: f64, b: f64, ta: f64, tb: f64| if tb > ta { (b - a) / (tb - ta) * h } else { 0.0 };
        let curve = |[p0, p1, p2, p3]: [f64; 4]| {
            let m1 = tangent(p0, p2, t0, t2);
            let m2 = tangent(p1, p3, t1, t3);
            h00 * p1 + h10 * m1 + h01 * p2 + h11 * m2
        };
        // The four keys' entries side by side (as far as all four have them).
        fn rows<'a>(k: [&'a [f64]; 4]) -> impl Iterator<Item = [f64; 4]> + 'a {
            let [a, b, c, d] = k;
            a.iter().zip(b).zip(c.iter().zip(d)).map(|((&a, &b), (&c, &d))| [a, b, c, d])
        }
        let mut out = FapState::blend(k1, k2, w);
        // FAPs 3..=68 (indices 2..NUM_FAPS; `out` has NUM_FAPS entries).
        let values = rows([&k0.values, &k1.values, &k2.values, &k3.values]);
        for ((v, o), p) in out.values.iter_mut().zip(&out.origin).zip(values).skip(2) {
            if o.is_set() {
                *v = curve(p);
            }
        }
        for (v, p) in out.visemes.iter_mut().zip(rows([&k0.visemes, &k1.visemes, &k2.visemes, &k3.visemes])) {
            *v = curve(p);
        }
        let expressions = rows([&k0.expressions, &k1.expressions, &k2.expressions, &k3.expressions]);
        for (v, p) in out.expressions.iter_mut().zip(expressions) {
            *v = curve(p);
        }
        out
    }

    /// Output instants from the first to the last frame at `fps` (a lazy iterator).
    pub fn sample_times(&self, fps: f64) -> Result<impl Iterator<Item = f64> + Clone + 'static, AnimateError> {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(AnimateError::BadSequence {
                name: String::new(),
                rule: format!("output rate {fps} must be positive"),
            });
        }
        let (start, end) = (self.start(), self.end());
        let count = if self.keys.is_empty() { 0.0 } else { ((end - start) * fps + 1e-9).floor() + 1.0 };
        if count > MAX_SAMPLES as f64 {
            return Err(AnimateError::Limit(format!("{count} output frames at {fps} fps exceed {MAX_SAMPLES}")));
        }
        let count = count as u64;
        Ok((0..count).map(move |i| start + i as f64 / fps))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fap::FapFrame;

    fn seq(frames: &[(u32, &[(u8, i32)])]) -> FapSequence {
        let mut s = FapSequence::new("t", 25.0);
        for &(n, vals) in frames {
            let mut f = FapFrame::new(n);
            for &(fap, v) in vals {
                f.set(fap, v);
            }
            s.frames.push(f);
        }
        s
    }

    #[test]
    fn frame_numbers_skips_and_hold() {
        let s = seq(&[(0, &[(3, 100), (4, 10)]), (2, &[(3, 300)]), (2, &[(3, 400)])]);
        let tl = Timeline::new(&s, |_| {}).unwrap();
        assert_eq!(tl.times(), &[0.0, 0.08, 0.12]);
        // FAP 4 held from frame 0.
        assert_eq!(tl.keys()[1].get(4), Some(10.0));
        let neutral = Timeline::with_hold(&s, Hold::Neutral, |_| {}).unwrap();
        assert_eq!(neutral.keys()[1].get(4), None);
    }

    #[test]
    fn linear_and_cubic_sampling() {
        let s = seq(&[(0, &[(3, 0)]), (1, &[(3, 100)]), (2, &[(3, 200)]), (3, &[(3, 300)])]);
        let tl = Timeline::new(&s, |_| {}).unwrap();
        let at = |t: f64, i| tl.sample(t, i).value(3);
        assert!((at(0.02, Interpolation::Linear) - 50.0).abs() < 1e-9);
        assert_eq!(at(0.02, Interpolation::Step), 0.0);
        // On a straight line the cubic is exact too.
        assert!((at(0.05, Interpolation::Cubic) - 125.0).abs() < 1e-9);
        assert_eq!(at(-1.0, Interpolation::Linear), 0.0);
        assert_eq!(at(9.0, Interpolation::Linear), 300.0);
        // 25 fps -> 60 fps over 0.12 s: 0, 1/60, ..., 7/60 (= 0.1167).
        let times: Vec<f64> = tl.sample_times(60.0).unwrap().collect();
        assert_eq!(times.len(), 8);
        assert!(tl.sample_times(0.0).is_err());
        assert!(Timeline::new(&FapSequence::new("x", f64::NAN), |_| {}).is_err());
    }

    #[test]
    fn cubic_is_smooth_through_a_peak() {
        let s = seq(&[(0, &[(3, 0)]), (1, &[(3, 100)]), (2, &[(3, 0)])]);
        let tl = Timeline::new(&s, |_| {}).unwrap();
        // Catmull-Rom tangent at the peak is 0: just after it the value is just below 100.
        let near = tl.sample(0.041, Interpolation::Cubic).value(3);
        assert!(near < 100.0 && near > 99.0, "{near}");
        let lin = tl.sample(0.041, Interpolation::Linear).value(3);
        assert!(near > lin);
    }

    #[test]
    fn completion_that_shortens_the_values_does_not_panic() {
        let s = seq(&[(0, &[(3, 0), (10, 5)]), (1, &[(3, 100)]), (2, &[(3, 200)]), (3, &[(3, 300)])]);
        let tl = Timeline::new(&s, |s| {
            s.values.truncate(4);
            s.origin.truncate(4);
        })
        .unwrap();
        for interpolation in [Interpolation::Step, Interpolation::Linear, Interpolation::Cubic] {
            let state = tl.sample(0.05, interpolation);
            assert_eq!(state.get(10), None, "{interpolation:?}");
            assert!(state.get(3).is_some(), "{interpolation:?}");
        }
        assert!((tl.sample(0.05, Interpolation::Cubic).value(3) - 125.0).abs() < 1e-9);
    }
}
