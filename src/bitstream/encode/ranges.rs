//! Range choice (§4.2, §4.4): the four 5-bit range codes (I max, I min, P max, P min) of every
//! masked parameter of each I frame, from the extreme levels of its group of pictures, given
//! codes, [`RangeChoice`] and auto-widening. One implementation for FAPs and BAPs.

use super::plan::PlannedPart;
use super::schedule::Codes;
use crate::bap::BapSequence;
use crate::bitstream::error::EncodeError;
use crate::bitstream::paramset::ParamSet;
use crate::bitstream::quant::{self, MAX_RANGE_CODE};
use crate::bitstream::settings::{EncoderSettings, RangeChoice};
use crate::fap::FapSequence;

/// The input frames of a part, for the errors: (frame number, values) of frame `j`.
pub(crate) trait Inputs {
    /// Frame `j`'s number and values.
    fn input(&self, j: usize) -> Option<(u32, &[i32])>;
}

impl Inputs for FapSequence {
    fn input(&self, j: usize) -> Option<(u32, &[i32])> {
        self.frames.get(j).map(|f| (f.number, f.values.as_slice()))
    }
}

impl Inputs for BapSequence {
    fn input(&self, j: usize) -> Option<(u32, &[i32])> {
        self.frames.get(j).map(|f| (f.number, f.values.as_slice()))
    }
}

/// Range codes of each I frame of a part (`None` for P frames): `quants[k]` is the quantiser
/// in force at frame k (`default_quant` where missing), `given[k]` the codes given for I frame
/// k. A given code is used as [`RangeChoice::Fixed`] without widening: values it cannot carry
/// are refused. The first parameter found out of range, block by block, is the error.
pub(crate) fn choose_ranges<P: ParamSet, T: PlannedPart<P>>(
    inputs: &impl Inputs,
    plan: &[T],
    quants: &[u8],
    default_quant: u8,
    given: &[Option<Codes>],
    settings: &EncoderSettings,
) -> Result<Vec<Option<Codes>>, EncodeError> {
    let mut out = vec![None; plan.len()];
    let mut k = 0;
    while k < plan.len() {
        let scaler = P::range_scaler(i32::from(quants.get(k).copied().unwrap_or(default_quant)));
        let given_k = given.get(k).and_then(Option::as_ref);
        let end = plan.iter().enumerate().skip(k + 1).find(|(_, p)| p.params().intra).map_or(plan.len(), |(j, _)| j);
        // Per parameter: the largest (magnitude, frame) of I max, I min, P max, P min.
        let mut need = vec![[(0i32, k); 4]; P::COUNT];
        for (j, p) in plan.iter().enumerate().take(end).skip(k) {
            let pp = p.params();
            for ((need_i, &masked), &l) in need.iter_mut().zip(&pp.mask).zip(&pp.levels).skip(P::FIRST) {
                if !masked {
                    continue;
                }
                let [i_max, i_min, p_max, p_min] = need_i;
                let (bmax, bmin) = if pp.intra { (i_max, i_min) } else { (p_max, p_min) };
                if l > bmax.0 {
                    *bmax = (l, j);
                }
                if -l > bmin.0 {
                    *bmin = (-l, j);
                }
            }
        }
        let Some(first) = plan.get(k) else { break };
        let mut codes = vec![[0u8; 4]; P::COUNT];
        for b in 0..4 {
            let cells = codes.iter_mut().zip(&need).zip(&first.params().mask).enumerate().skip(P::FIRST);
            for (i, ((codes_i, need_i), &masked)) in cells {
                let (true, Some(code), Some(&(mag, j))) = (masked, codes_i.get_mut(b), need_i.get(b)) else { continue };
                let (choice, widen) = match given_k.and_then(|g| g.get(i)).and_then(|g| g.get(b)) {
                    Some(&g) => (RangeChoice::Fixed(g), false),
                    None => (settings.ranges, settings.auto_widen),
                };
                match quant::choose_code(choice, widen, mag, scaler) {
                    Ok(c) => *code = c,
                    Err(c) => return Err(out_of_range::<P, T>(inputs, plan, j, i, c, scaler)),
                }
            }
        }
        if let Some(slot) = out.get_mut(k) {
            *slot = Some(codes);
        }
        k = end;
    }
    Ok(out)
}

/// The error for parameter index `i` of frame `j` needing more than range code `c` allows.
fn out_of_range<P: ParamSet, T: PlannedPart<P>>(
    inputs: &impl Inputs,
    plan: &[T],
    j: usize,
    i: usize,
    c: u8,
    scaler: i32,
) -> EncodeError {
    let (Some(p), Some((number, values))) = (plan.get(j), inputs.input(j)) else {
        return EncodeError::Setting(format!("internal: {}frame {j} is not planned", P::PREFIX));
    };
    // The previous reconstruction for a P frame (none before frame 0).
    let prev = j.checked_sub(1).and_then(|q| plan.get(q)).and_then(|q| q.rec_values().get(i)).copied();
    let wanted = ParamWanted {
        frame: j,
        number,
        intra: p.params().intra,
        value: values.get(i).copied().unwrap_or(0),
        prev: prev.unwrap_or(0),
        level: p.params().levels.get(i).copied().unwrap_or(0),
    };
    wanted.out_of_range(P::label(i), c, scaler)
}

/// What a frame wanted to code for one parameter, for [`EncodeError::OutOfRange`].
struct ParamWanted {
    /// Frame index.
    frame: usize,
    /// Frame number.
    number: u32,
    /// I frame (values) or P frame (differences to `prev`).
    intra: bool,
    /// The value asked for.
    value: i32,
    /// The previous reconstruction (used only for a P frame).
    prev: i32,
    /// The quantised level.
    level: i32,
}

impl ParamWanted {
    /// The error for needing more than range code `c` (at `scaler`) allows.
    fn out_of_range(&self, param: String, c: u8, scaler: i32) -> EncodeError {
        let lim = quant::range_limit(c, scaler);
        let prev = if self.intra { 0 } else { self.prev };
        EncodeError::OutOfRange {
            frame: self.frame,
            number: self.number,
            param,
            what: if self.intra { "value" } else { "difference" },
            value: i64::from(self.value) - i64::from(prev),
            level: i64::from(self.level),
            kind: if self.intra { "I" } else { "P" },
            min: -i64::from(lim),
            max: i64::from(lim),
            code: c,
            hint: match (c >= MAX_RANGE_CODE, self.intra) {
                (false, _) => "widen the range (auto-widen) or raise the quantiser",
                (true, true) => "raise the quantiser",
                (true, false) => {
                    "raise the quantiser, or let the encoder code this frame as an I frame (intra fallback)"
                }
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::plan::plan_face;
    use super::*;
    use crate::bitstream::paramset::Faps;
    use crate::fap::FapFrame;

    /// FAPs 3 (open_jaw, QP 4) and 6 (stretch_l_cornerlip, QP 2) over frames.
    fn seq(values: &[(i32, i32)]) -> FapSequence {
        let mut s = FapSequence::new("t", 25.0);
        for (n, &(a, b)) in values.iter().enumerate() {
            let mut f = FapFrame::new(n as u32);
            f.set(3, a);
            f.set(6, b);
            s.frames.push(f);
        }
        s
    }

    fn choose(s: &FapSequence, intra: &[bool], settings: &EncoderSettings) -> Result<Vec<Option<Codes>>, EncodeError> {
        let q = vec![settings.fap_quant; intra.len()];
        let plan = plan_face(s, settings, intra, &q).unwrap();
        choose_ranges::<Faps, _>(s, &plan, &q, settings.fap_quant, &vec![None; intra.len()], settings)
    }

    #[test]
    fn tightest_codes_cover_the_i_values_and_the_p_differences_of_each_gop() {
        // open_jaw levels: 25 (I), +10, -20 (P); I frame 3: 150, then +1.
        let s = seq(&[(100, 0), (140, 0), (60, 0), (600, 0), (604, -2)]);
        let tight = EncoderSettings { ranges: RangeChoice::Tightest, ..EncoderSettings::default() };
        let codes = choose(&s, &[true, false, false, true, false], &tight).unwrap();
        assert!(codes[1].is_none() && codes[2].is_none() && codes[4].is_none());
        // I max 25 -> code 1 (limit 60), I min 0 -> 0, P max 10 -> 1, P min 20 -> 1.
        assert_eq!(codes[0].as_ref().map(|c| c[2]), Some([1, 0, 1, 1]));
        // The second GOP: I max 150 -> code 3 (180); FAP 6 P min 1 level -> code 1.
        assert_eq!(codes[3].as_ref().map(|c| c[2]), Some([3, 0, 1, 0]));
        assert_eq!(codes[3].as_ref().map(|c| c[5]), Some([0, 0, 0, 1]));
        // Unmasked parameters get no code.
        assert_eq!(codes[0].as_ref().map(|c| c[3]), Some([0; 4]));
    }

    #[test]
    fn fixed_codes_are_kept_widened_or_refused() {
        let s = seq(&[(4 * 700, 0)]);
        let fixed = EncoderSettings { ranges: RangeChoice::Fixed(10), ..EncoderSettings::default() };
        match choose(&s, &[true], &fixed) {
            Err(EncodeError::OutOfRange { frame: 0, level: 700, max: 600, code: 10, kind: "I", .. }) => {}
            other => panic!("{other:?}"),
        }
        let widen = EncoderSettings { auto_widen: true, ..fixed.clone() };
        assert_eq!(choose(&s, &[true], &widen).unwrap()[0].as_ref().map(|c| c[2]), Some([12, 10, 10, 10]));
        // The default code 31 everywhere the value fits.
        let d = EncoderSettings::default();
        assert_eq!(choose(&s, &[true], &d).unwrap()[0].as_ref().map(|c| c[2]), Some([31; 4]));
    }

    #[test]
    fn the_error_names_the_p_frame_and_its_difference() {
        let s = seq(&[(0, 2 * 1800), (0, -2 * 1800)]);
        match choose(&s, &[true, false], &EncoderSettings::default()) {
            Err(EncodeError::OutOfRange { frame: 1, kind: "P", code: 31, value, level: -3600, ref param, .. }) => {
                assert_eq!(value, -7200);
                assert_eq!(param, "FAP 6 stretch_l_cornerlip");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn given_codes_win_and_are_not_widened() {
        let s = seq(&[(100, 0), (140, 0)]);
        let d = EncoderSettings { auto_widen: true, ..EncoderSettings::default() };
        let plan = plan_face(&s, &d, &[true, false], &[1, 1]).unwrap();
        let mut given = vec![[31u8; 4]; crate::fap::tables::NUM_FAPS];
        given[2] = [1, 1, 1, 1];
        let codes = choose_ranges::<Faps, _>(&s, &plan, &[1, 1], 1, &[Some(given.clone()), None], &d).unwrap();
        assert_eq!(codes[0].as_ref().map(|c| c[2]), Some([1, 1, 1, 1]));
        given[2] = [0, 1, 1, 1]; // I max 0 cannot carry level 25
        let r = choose_ranges::<Faps, _>(&s, &plan, &[1, 1], 1, &[Some(given), None], &d);
        assert!(matches!(r, Err(EncodeError::OutOfRange { code: 0, level: 25, .. })), "{r:?}");
    }
}
