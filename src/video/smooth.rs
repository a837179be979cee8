//! Smoothing in time without lag on real motion: the One Euro filter (Casiez, Roussel,
//! Vogel, CHI 2012). A low-pass filter whose cutoff rises with the (filtered) speed of the
//! signal: still values are smoothed hard (jitter goes), fast motion (a blink, a jaw opening)
//! passes almost unfiltered.
//!
//! [`FapSmoother`] runs one filter per FAP on values scaled by [`fap_scale`], so the same
//! parameters serve FAPs in length units and the rotations in 1e-5 rad.

use crate::fap::tables::{fap, FapUnit};
use crate::fap::{FapFrame, NUM_FAPS};

/// Parameters of the One Euro filter.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct OneEuroParams {
    /// Cutoff (Hz) at rest.
    pub min_cutoff: f64,
    /// Cutoff increase per unit/s of speed.
    pub beta: f64,
    /// Cutoff (Hz) of the speed estimate.
    pub d_cutoff: f64,
}

impl Default for OneEuroParams {
    /// Chosen on the `fba eval-video` clips (BENCHMARKS.md "Video"): values scaled by
    /// [`fap_scale`], so a jaw opening of 400 units in 0.2 s moves at 20 units/s.
    fn default() -> Self {
        OneEuroParams { min_cutoff: 1.5, beta: 0.3, d_cutoff: 1.0 }
    }
}

fn alpha(cutoff: f64, dt: f64) -> f64 {
    let tau = 1.0 / (2.0 * std::f64::consts::PI * cutoff);
    1.0 / (1.0 + tau / dt)
}

/// One Euro filter of one signal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OneEuro {
    params: OneEuroParams,
    last: Option<(f64, f64)>,
}

impl OneEuro {
    /// A filter with no history.
    pub fn new(params: OneEuroParams) -> Self {
        OneEuro { params, last: None }
    }

    /// Filter `x`, `dt` seconds after the previous sample (the first sample passes through).
    pub fn filter(&mut self, x: f64, dt: f64) -> f64 {
        let p = self.params;
        let Some((prev, dprev)) = self.last.filter(|_| dt > 0.0 && dt.is_finite()) else {
            self.last = Some((x, 0.0));
            return x;
        };
        let dx = (x - prev) / dt;
        let d = dprev + alpha(p.d_cutoff, dt) * (dx - dprev);
        let cutoff = p.min_cutoff + p.beta * d.abs();
        let y = prev + alpha(cutoff, dt) * (x - prev);
        self.last = Some((y, d));
        y
    }

    /// Forget the history (the next sample passes through).
    pub fn reset(&mut self) {
        self.last = None;
    }
}

/// The scale a FAP's values are divided by before filtering: 1000 for rotations
/// (1e-5 rad units, 1000 = 0.57 degrees), 100 for length units.
pub fn fap_scale(n: u8) -> f64 {
    match fap(n).map(|f| f.unit) {
        Some(FapUnit::Au) => 1000.0,
        _ => 100.0,
    }
}

/// One filter per FAP; a FAP absent from a frame resets its filter.
#[derive(Clone, Debug)]
pub struct FapSmoother {
    filters: Vec<OneEuro>,
}

impl FapSmoother {
    /// Filters with no history.
    pub fn new(params: OneEuroParams) -> Self {
        FapSmoother { filters: vec![OneEuro::new(params); NUM_FAPS] }
    }

    /// Smooth `frame`'s values in place, `dt` seconds after the previous frame.
    pub fn apply(&mut self, frame: &mut FapFrame, dt: f64) {
        for (i, f) in self.filters.iter_mut().enumerate() {
            let n = (i + 1) as u8;
            match frame.get(n) {
                Some(v) => {
                    let s = fap_scale(n);
                    let y = f.filter(f64::from(v) / s, dt) * s;
                    frame.set(n, y.round() as i32);
                }
                None => f.reset(),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.04;

    /// A deterministic pseudo-random jitter in -a..a.
    fn jitter(k: usize, a: f64) -> f64 {
        let x = ((k as u64).wrapping_mul(2_654_435_761) % 1000) as f64 / 1000.0;
        (2.0 * x - 1.0) * a
    }

    #[test]
    fn first_sample_passes_and_constants_stay() {
        let mut f = OneEuro::new(OneEuroParams::default());
        assert_eq!(f.filter(3.0, DT), 3.0);
        for _ in 0..50 {
            assert!((f.filter(3.0, DT) - 3.0).abs() < 1e-12);
        }
        f.reset();
        assert_eq!(f.filter(-7.0, DT), -7.0);
    }

    #[test]
    fn jitter_is_reduced() {
        let mut f = OneEuro::new(OneEuroParams::default());
        let (mut raw, mut out) = (0.0, 0.0);
        for k in 0..200 {
            let x = 1.0 + jitter(k, 0.1);
            let y = f.filter(x, DT);
            if k > 20 {
                raw += (x - 1.0).powi(2);
                out += (y - 1.0).powi(2);
            }
        }
        assert!(out < raw * 0.25, "jitter energy {out} vs raw {raw}");
    }

    #[test]
    fn a_fast_step_survives_with_little_lag() {
        // A blink-like pulse: 0, then 7 units for 4 frames, then 0.
        let mut f = OneEuro::new(OneEuroParams::default());
        let xs: Vec<f64> = (0..30).map(|k| if (10..14).contains(&k) { 7.0 } else { 0.0 }).collect();
        let ys: Vec<f64> = xs.iter().map(|&x| f.filter(x, DT)).collect();
        let peak = ys.iter().copied().fold(0.0, f64::max);
        assert!(peak > 0.8 * 7.0, "peak {peak} of 7");
        // Without the speed term the same pulse is flattened: the adaptive cutoff is what keeps it.
        let mut slow = OneEuro::new(OneEuroParams { beta: 0.0, ..OneEuroParams::default() });
        let slow_peak = xs.iter().map(|&x| slow.filter(x, DT)).fold(0.0, f64::max);
        assert!(slow_peak < 0.8 * 7.0, "beta 0 peak {slow_peak}");
        // And it settles back.
        assert!(ys.last().is_some_and(|y| y.abs() < 0.5), "{ys:?}");
    }

    #[test]
    fn fap_frames_are_smoothed_per_fap_and_absent_faps_reset() {
        let mut s = FapSmoother::new(OneEuroParams::default());
        let mut a = FapFrame::new(0);
        a.set(3, 100);
        a.set(48, 1000);
        s.apply(&mut a, DT);
        assert_eq!((a.get(3), a.get(48)), (Some(100), Some(1000)));
        let mut b = FapFrame::new(1);
        b.set(3, 110);
        s.apply(&mut b, DT);
        let v = b.get(3).unwrap();
        assert!((100..110).contains(&v), "{v}");
        assert_eq!(b.get(48), None);
        let mut c = FapFrame::new(2);
        c.set(48, 5000);
        s.apply(&mut c, DT);
        assert_eq!(c.get(48), Some(5000), "48 was reset by its absence");
    }
}
