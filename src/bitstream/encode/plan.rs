//! Planning: closed-loop quantisation of every frame against the previous reconstruction
//! (§3.3, §1.6.4), which does not depend on the range codes. The parameter loop is
//! `quantise_params`, one for FAPs 3..68 and BAPs; the face part adds FAPs 1 and 2.

use crate::bap::tables::BqpTable;
use crate::bap::{BapFrame, BapSequence};
use crate::bitstream::error::EncodeError;
use crate::bitstream::paramset::{Baps, Faps, ParamSet};
use crate::bitstream::quant;
use crate::bitstream::settings::EncoderSettings;
use crate::bitstream::state::{is_select, EXPRESSION_FIELDS, MAX_EXPRESSION, MAX_VISEME, VISEME_FIELDS};
use crate::bitstream::syntax::MaskType;
use crate::fap::tables::NUM_FAPS;
use crate::fap::{ExpressionParams, FapFrame, FapSequence, VisemeParams};

/// The planned parameters of one frame of a part.
#[derive(Clone, Debug)]
pub struct PlannedParams<P: ParamSet> {
    /// I frame.
    pub intra: bool,
    /// Group masks to signal (I frames).
    pub groups: P::Groups,
    /// The mask the groups give (`P::COUNT` entries).
    pub mask: Vec<bool>,
    /// Levels (values in I frames, differences in P frames), index order.
    pub levels: Vec<i32>,
}

/// One planned face frame.
#[derive(Clone, Debug)]
pub struct PlannedFrame {
    /// The low-level FAPs (and the mask of FAPs 1 and 2).
    pub params: PlannedParams<Faps>,
    /// Viseme sub-field levels (values in I, differences in P).
    pub viseme: [i32; 3],
    /// Expression sub-field levels.
    pub expression: [i32; 4],
    /// The reconstruction.
    pub rec: FapFrame,
}

/// One planned body frame.
#[derive(Clone, Debug)]
pub struct PlannedBody {
    /// The BAPs.
    pub params: PlannedParams<Baps>,
    /// The reconstruction.
    pub rec: BapFrame,
}

/// What range choice and its errors need of a planned frame of either part.
pub(crate) trait PlannedPart<P: ParamSet> {
    /// The planned parameters.
    fn params(&self) -> &PlannedParams<P>;
    /// The reconstructed values.
    fn rec_values(&self) -> &[i32];
}

impl PlannedPart<Faps> for PlannedFrame {
    fn params(&self) -> &PlannedParams<Faps> {
        &self.params
    }
    fn rec_values(&self) -> &[i32] {
        &self.rec.values
    }
}

impl PlannedPart<Baps> for PlannedBody {
    fn params(&self) -> &PlannedParams<Baps> {
        &self.params
    }
    fn rec_values(&self) -> &[i32] {
        &self.rec.values
    }
}

/// A frame's mask as `P::COUNT` entries (the group masks chosen from it give it back).
fn mask_of<P: ParamSet>(input: &[bool]) -> Vec<bool> {
    input.iter().copied().chain(std::iter::repeat(false)).take(P::COUNT).collect()
}

/// One frame of closed-loop quantisation of a parameter set: the level of every masked
/// parameter from `FIRST` on against the previous reconstruction `rec` (updated), into
/// `levels` and `rec_out`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn quantise_params<P: ParamSet>(
    k: usize,
    number: u32,
    intra: bool,
    quant: i32,
    table: BqpTable,
    mask: &[bool],
    values: &[i32],
    rec: &mut [i32],
    levels: &mut [i32],
    rec_out: &mut [i32],
) -> Result<(), EncodeError> {
    let outputs = rec.iter_mut().zip(levels.iter_mut().zip(rec_out.iter_mut()));
    for (i, ((&masked, &v), (rec_i, (level_i, out_i)))) in
        mask.iter().zip(values).zip(outputs).enumerate().skip(P::FIRST)
    {
        if !masked {
            continue;
        }
        let step = P::step(quant, table, i);
        let d = if intra { i64::from(v) } else { i64::from(v) - i64::from(*rec_i) };
        let bad = |value| EncodeError::InvalidValue {
            frame: k,
            number,
            param: P::label(i),
            value,
            min: i64::from(i32::MIN),
            max: i64::from(i32::MAX),
        };
        let level = quant::quantise(i32::try_from(d).map_err(|_| bad(d))?, step);
        let delta = i64::from(level) * i64::from(step.max(1));
        let r = if intra { delta } else { i64::from(*rec_i) + delta };
        *rec_i = i32::try_from(r).map_err(|_| bad(r))?;
        *level_i = level;
        *out_i = *rec_i;
    }
    Ok(())
}

fn frame_error(k: usize, f: &FapFrame, param: &str, value: i64, min: i64, max: i64) -> EncodeError {
    EncodeError::InvalidValue { frame: k, number: f.number, param: param.to_string(), value, min, max }
}

/// FAP 1 or 2 (§5, §3.3): selects unquantised, blend/intensity with step fap_quant; the
/// levels of `vals` against `rec` (updated).
#[allow(clippy::too_many_arguments)]
fn high_level(
    k: usize,
    f: &FapFrame,
    fap: u8,
    intra: bool,
    q: i32,
    blend_max: i32,
    vals: &[i32],
    rec: &mut [i32],
    levels: &mut [i32],
) -> Result<(), EncodeError> {
    let names: &[&str] = if fap == 1 { &VISEME_FIELDS } else { &EXPRESSION_FIELDS };
    // vals, rec, levels and names all have one entry per sub-field.
    let fields = vals.iter().zip(rec.iter_mut()).zip(levels.iter_mut()).zip(names);
    for (j, (((&v, rec_j), level_j), &name)) in fields.enumerate() {
        let select = is_select(fap, j);
        let max = match (select, fap) {
            (true, 1) => MAX_VISEME,
            (true, _) => MAX_EXPRESSION,
            (false, _) => blend_max,
        };
        if select && !(0..=max).contains(&v) {
            return Err(frame_error(k, f, name, i64::from(v), 0, i64::from(max)));
        }
        let d = if intra { v } else { v - *rec_j };
        let level = if select { d } else { quant::quantise(d, q) };
        let ok = if intra { (0..=max).contains(&level) } else { (-max..=max).contains(&level) };
        if !ok {
            return Err(EncodeError::OutOfRange {
                frame: k,
                number: f.number,
                param: name.to_string(),
                what: if intra { "value" } else { "difference" },
                value: i64::from(d),
                level: i64::from(level),
                kind: if intra { "I" } else { "P" },
                min: if intra { 0 } else { -i64::from(max) },
                max: i64::from(max),
                code: 0,
                hint: "raise the quantiser",
            });
        }
        let delta = if select { level } else { quant::dequantise(level, q) };
        *rec_j = if intra { delta } else { *rec_j + delta };
        if !(0..=i32::from(u8::MAX)).contains(rec_j) {
            return Err(frame_error(k, f, name, i64::from(*rec_j), 0, 255));
        }
        *level_j = level;
    }
    Ok(())
}

/// Closed-loop quantisation of every face frame with the fap_quant in force at each frame
/// (`quants`; it changes only in I frames).
pub(super) fn plan_face(
    seq: &FapSequence,
    settings: &EncoderSettings,
    intra_flags: &[bool],
    quants: &[u8],
) -> Result<Vec<PlannedFrame>, EncodeError> {
    let mut q = i32::from(settings.fap_quant);
    let mut blend_max = quant::DEFAULT_BLEND_MAX;
    let mut out: Vec<PlannedFrame> = Vec::with_capacity(seq.frames.len());
    let mut rec_vals = [0i32; NUM_FAPS];
    let mut vis_rec = [0i32; 3];
    let mut exp_rec = [0i32; 4];
    for (k, f) in seq.frames.iter().enumerate() {
        let groups = Faps::group_masks(&f.mask, f.interpolate_groups, settings.mask_types);
        let intra = intra_flags.get(k).copied().unwrap_or(true);
        if intra {
            q = i32::from(quants.get(k).copied().unwrap_or(settings.fap_quant));
        }
        if intra && q >= 1 {
            blend_max = quant::blend_max(q);
        }
        let mask = mask_of::<Faps>(&f.mask);
        let mut rec = FapFrame::new(k as u32);
        for (m, &v) in rec.mask.iter_mut().zip(&mask) {
            *m = v;
        }
        rec.interpolate_groups = groups
            .iter()
            .enumerate()
            .filter(|(_, g)| g.mask_type == MaskType::Interpolate)
            .fold(0, |acc, (i, _)| acc | 1 << i);
        let mut p = PlannedFrame {
            params: PlannedParams { intra, groups, mask, levels: vec![0; NUM_FAPS] },
            viseme: [0; 3],
            expression: [0; 4],
            rec,
        };
        if p.rec.mask[0] {
            let v = f.viseme;
            let vals = [i32::from(v.select1), i32::from(v.select2), i32::from(v.blend)];
            high_level(k, f, 1, intra, q, blend_max, &vals, &mut vis_rec, &mut p.viseme)?;
            let [select1, select2, blend] = vis_rec.map(|x| x as u8);
            p.rec.viseme = VisemeParams { select1, select2, blend, def: v.def };
        }
        if p.rec.mask[1] {
            let e = f.expression;
            let vals = [i32::from(e.select1), i32::from(e.intensity1), i32::from(e.select2), i32::from(e.intensity2)];
            high_level(k, f, 2, intra, q, blend_max, &vals, &mut exp_rec, &mut p.expression)?;
            let [select1, intensity1, select2, intensity2] = exp_rec.map(|x| x as u8);
            p.rec.expression =
                ExpressionParams { select1, intensity1, select2, intensity2, init_face: e.init_face, def: e.def };
        }
        let levels = &mut p.params.levels;
        let table = settings.bqp_table;
        quantise_params::<Faps>(
            k,
            f.number,
            intra,
            q,
            table,
            &p.params.mask,
            &f.values,
            &mut rec_vals,
            levels,
            &mut p.rec.values,
        )?;
        out.push(p);
    }
    Ok(out)
}

/// Closed-loop quantisation of every body frame; `quants` holds the bap_quant in force at
/// each frame (the settings' value where it is shorter).
pub(super) fn plan_body(
    seq: &BapSequence,
    settings: &EncoderSettings,
    intra_flags: &[bool],
    quants: &[u8],
) -> Result<Vec<PlannedBody>, EncodeError> {
    let mut bap_quant = settings.bap_quant;
    let mut rec = vec![0i32; Baps::COUNT];
    let mut out = Vec::with_capacity(seq.frames.len());
    for (k, f) in seq.frames.iter().enumerate() {
        if !f.is_well_formed() {
            return Err(EncodeError::Setting(format!("BAP frame {k} does not have {} entries", Baps::COUNT)));
        }
        let intra = intra_flags.get(k).copied().unwrap_or(true);
        if intra {
            bap_quant = quants.get(k).copied().unwrap_or(settings.bap_quant);
        }
        let groups = Baps::group_masks(&f.mask, 0, settings.mask_types);
        let mask = mask_of::<Baps>(&f.mask);
        let mut p = PlannedBody {
            params: PlannedParams { intra, groups, mask, levels: vec![0; Baps::COUNT] },
            rec: BapFrame::new(f.number),
        };
        p.rec.mask.clone_from(&p.params.mask);
        let (q, table) = (i32::from(bap_quant), settings.bqp_table);
        let levels = &mut p.params.levels;
        quantise_params::<Baps>(
            k,
            f.number,
            intra,
            q,
            table,
            &p.params.mask,
            &f.values,
            &mut rec,
            levels,
            &mut p.rec.values,
        )?;
        out.push(p);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bitstream::settings::EncoderSettings;
    use crate::fap::tables::FAPS;

    fn face(values: &[i32]) -> FapSequence {
        let mut s = FapSequence::new("t", 25.0);
        for (n, &v) in values.iter().enumerate() {
            let mut f = FapFrame::new(n as u32);
            f.set(3, v);
            s.frames.push(f);
        }
        s
    }

    #[test]
    fn closed_loop_quantisation_predicts_from_the_reconstruction() {
        // open_jaw, QP 4 at fap_quant 1: 250 -> level 63 (252); 262 - 252 = 10 -> level 3
        // (264); 258 - 264 = -6 -> level -2 (256).
        assert_eq!(FAPS[2].qp, 4);
        let s = face(&[250, 262, 258]);
        let plan = plan_face(&s, &EncoderSettings::default(), &[true, false, false], &[1, 1, 1]).unwrap();
        let levels: Vec<i32> = plan.iter().map(|p| p.params.levels[2]).collect();
        let recs: Vec<i32> = plan.iter().map(|p| p.rec.values[2]).collect();
        assert_eq!(levels, [63, 3, -2]);
        assert_eq!(recs, [252, 264, 256]);
        // At fap_quant 3 (step 12): 250 -> 21 (252), 10 -> 1 (264), -6 -> 0 (dead zone).
        let plan = plan_face(&s, &EncoderSettings::default(), &[true, false, false], &[3, 3, 3]).unwrap();
        assert_eq!(plan.iter().map(|p| p.params.levels[2]).collect::<Vec<_>>(), [21, 1, 0]);
    }

    #[test]
    fn selects_are_checked_and_blends_quantised() {
        let mut s = FapSequence::new("t", 25.0);
        let mut f = FapFrame::new(0);
        f.mask[0] = true;
        f.viseme = VisemeParams { select1: 3, select2: 7, blend: 40, def: false };
        s.frames.push(f.clone());
        let q2 = plan_face(&s, &EncoderSettings::default(), &[true], &[2]).unwrap();
        assert_eq!(q2[0].viseme, [3, 7, 20]);
        assert_eq!(q2[0].rec.viseme.blend, 40);
        s.frames[0].viseme.select2 = 15; // past viseme 14
        match plan_face(&s, &EncoderSettings::default(), &[true], &[1]) {
            Err(EncodeError::InvalidValue { param, value: 15, max: 14, .. }) => assert_eq!(param, "viseme_select2"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn body_levels_use_bqp_times_pred_scale() {
        let mut s = BapSequence::new("b", 25.0);
        for (n, v) in [(0, 17000), (1, 17350)] {
            let mut f = BapFrame::new(n);
            f.set(4, v);
            s.frames.push(f);
        }
        let d = EncoderSettings::default();
        let plan = plan_body(&s, &d, &[true, false], &[1, 1]).unwrap();
        let step = Baps::step(1, d.bqp_table, 3);
        assert_eq!(plan[0].params.levels[3], quant::quantise(17000, step));
        assert_eq!(plan[1].rec.values[3], 17340); // the worked example's reconstruction
        assert!(plan[0].params.mask[3] && !plan[0].params.mask[4]);
        let mut bad = s.clone();
        bad.frames[1].values.pop();
        assert!(matches!(plan_body(&bad, &d, &[true, false], &[1, 1]), Err(EncodeError::Setting(_))));
    }

    #[test]
    fn unrepresentable_differences_are_errors_not_wraps() {
        let mut rec = vec![i32::MIN; NUM_FAPS];
        let mut levels = vec![0; NUM_FAPS];
        let mut out = vec![0; NUM_FAPS];
        let mut mask = vec![false; NUM_FAPS];
        mask[2] = true;
        let values = [i32::MAX; NUM_FAPS];
        let r = quantise_params::<Faps>(
            5,
            9,
            false,
            1,
            BqpTable::Experiment,
            &mask,
            &values,
            &mut rec,
            &mut levels,
            &mut out,
        );
        match r {
            Err(EncodeError::InvalidValue { frame: 5, number: 9, param, .. }) => assert_eq!(param, "FAP 3 open_jaw"),
            other => panic!("{other:?}"),
        }
    }
}
