//! The body part of the encoder (§1.6): BAP group masks, closed-loop quantisation with
//! BQP × bap_pred_scale, range codes per I frame, and the BAP I-frame header and segment.
//! The decoder side lives in [`super::decode`]; both share [`super::state::BodyState`].

use super::arith::{ArithEncoder, SegmentEnd};
use super::bits::BitWriter;
use super::encode::{symbol_check, Schedule};
use super::error::EncodeError;
use super::model::{AdaptiveModel, Uniform};
use super::quant;
use super::settings::{EncoderSettings, MaskTypeChoice, RangeChoice};
use super::state::BodyState;
use super::syntax::{BapRangeBlock, BodyIntraHeader, GroupMask, MaskType, PREDICTIVE_CODING_TYPE};
use crate::bap::tables::{bap_label, BAPS, BAP_GROUPS, BAP_PRED_SCALE, NUM_BAPS, NUM_BAP_GROUPS};
use crate::bap::{BapFrame, BapSequence};

/// One planned body frame.
#[derive(Clone, Debug)]
pub struct PlannedBody {
    /// I frame.
    pub intra: bool,
    /// Group masks (type 3 full, 0 empty, else 1; never 2: VQ-9).
    pub groups: [GroupMask; NUM_BAP_GROUPS],
    /// Levels (values in I frames, differences in P frames), BAP-number order.
    pub levels: Vec<i32>,
    /// The reconstruction.
    pub rec: BapFrame,
}

/// Group masks of a 296-entry BAP mask, bits in list order.
pub fn group_masks(mask: &[bool], choice: MaskTypeChoice) -> [GroupMask; NUM_BAP_GROUPS] {
    let mut groups = [GroupMask::default(); NUM_BAP_GROUPS];
    for (gm, group) in groups.iter_mut().zip(BAP_GROUPS.iter()) {
        let bits = group
            .iter()
            .enumerate()
            .filter(|(_, &b)| mask.get(usize::from(b) - 1).copied().unwrap_or(false))
            .fold(0u32, |acc, (j, _)| acc | 1 << j);
        let count = bits.count_ones() as usize;
        let mask_type = match (choice, count) {
            (_, 0) => MaskType::None,
            (MaskTypeChoice::Compact, n) if n == group.len() => MaskType::All,
            _ => MaskType::Keep,
        };
        *gm = GroupMask { marker: true, mask_type, bits: if mask_type.has_bits() { bits } else { 0 } };
    }
    groups
}

fn step(settings: &EncoderSettings, bap_quant: u8, i: usize) -> i32 {
    let scale = BAP_PRED_SCALE.get(usize::from(bap_quant)).copied().unwrap_or(0);
    BAPS.get(i).map_or(0, |b| b.bqp(settings.bqp_table)) * scale
}

/// Closed-loop quantisation of every body frame (§1.6.4); `quants` holds the bap_quant in
/// force at each frame (the settings' value where it is shorter).
pub fn plan(
    seq: &BapSequence,
    settings: &EncoderSettings,
    intra_flags: &[bool],
    quants: &[u8],
) -> Result<Vec<PlannedBody>, EncodeError> {
    let mut bap_quant = settings.bap_quant;
    let mut rec = vec![0i32; NUM_BAPS];
    let mut out = Vec::with_capacity(seq.frames.len());
    for (k, f) in seq.frames.iter().enumerate() {
        if !f.is_well_formed() {
            return Err(EncodeError::Setting(format!("BAP frame {k} does not have {NUM_BAPS} entries")));
        }
        let intra = intra_flags.get(k).copied().unwrap_or(true);
        if intra {
            bap_quant = quants.get(k).copied().unwrap_or(settings.bap_quant);
        }
        let groups = group_masks(&f.mask, settings.mask_types);
        let mut p = PlannedBody { intra, groups, levels: vec![0; NUM_BAPS], rec: BapFrame::new(f.number) };
        p.rec.mask.clone_from(&f.mask);
        // All NUM_BAPS long (the frame is well formed; the others are built so).
        let inputs = f.mask.iter().zip(&f.values);
        let outputs = rec.iter_mut().zip(p.levels.iter_mut().zip(p.rec.values.iter_mut()));
        for (i, ((&masked, &value), (rec_i, (level_i, rec_value_i)))) in inputs.zip(outputs).enumerate() {
            if !masked {
                continue;
            }
            let st = step(settings, bap_quant, i);
            let d = if intra { i64::from(value) } else { i64::from(value) - i64::from(*rec_i) };
            let bad = || EncodeError::InvalidValue {
                frame: k,
                number: f.number,
                param: bap_label(i as u16 + 1),
                value: d,
                min: i64::from(i32::MIN),
                max: i64::from(i32::MAX),
            };
            let level = quant::quantise(i32::try_from(d).map_err(|_| bad())?, st);
            let delta = i64::from(level) * i64::from(st.max(1));
            let r = if intra { delta } else { i64::from(*rec_i) + delta };
            *rec_i = i32::try_from(r).map_err(|_| bad())?;
            *level_i = level;
            *rec_value_i = *rec_i;
        }
        out.push(p);
    }
    Ok(out)
}

/// Codes (I max, I min, P max, P min) per BAP for every body I frame.
pub(crate) fn choose_ranges(
    seq: &BapSequence,
    plan: &[PlannedBody],
    settings: &EncoderSettings,
    sched: &Schedule,
) -> Result<Vec<Option<Vec<[u8; 4]>>>, EncodeError> {
    let mut out = vec![None; plan.len()];
    let mut k = 0;
    while k < plan.len() {
        let bap_quant = sched.bap_quant.get(k).copied().unwrap_or(settings.bap_quant);
        let pred = BAP_PRED_SCALE.get(usize::from(bap_quant)).copied().unwrap_or(1);
        let scaler = if pred == 0 { 1 } else { pred };
        let given = sched.bap_codes.get(k).and_then(|c| c.as_ref());
        let end = plan.iter().enumerate().skip(k + 1).find(|(_, p)| p.intra).map_or(plan.len(), |(j, _)| j);
        // Per BAP: the largest (magnitude, frame) of I max, I min, P max, P min.
        let mut need = vec![[(0i32, k); 4]; NUM_BAPS];
        for (j, p) in plan.iter().enumerate().take(end).skip(k) {
            for (need_i, (&masked, &l)) in need.iter_mut().zip(p.rec.mask.iter().zip(&p.levels)) {
                if !masked {
                    continue;
                }
                let [i_max, i_min, p_max, p_min] = need_i;
                let (bmax, bmin) = if p.intra { (i_max, i_min) } else { (p_max, p_min) };
                if l > bmax.0 {
                    *bmax = (l, j);
                }
                if -l > bmin.0 {
                    *bmin = (-l, j);
                }
            }
        }
        let Some(first) = plan.get(k) else { break };
        let mut codes = vec![[0u8; 4]; NUM_BAPS];
        for (i, ((need_i, codes_i), &masked)) in need.iter().zip(codes.iter_mut()).zip(&first.rec.mask).enumerate() {
            if !masked {
                continue;
            }
            let given_i: [Option<u8>; 4] = given.and_then(|g| g.get(i)).map_or([None; 4], |g| g.map(Some));
            for ((&(mag, j), code), given_b) in need_i.iter().zip(codes_i.iter_mut()).zip(given_i) {
                let (choice, widen) = match given_b {
                    Some(g) => (RangeChoice::Fixed(g), false),
                    None => (settings.ranges, settings.auto_widen),
                };
                match quant::choose_code(choice, widen, mag, scaler) {
                    Ok(c) => *code = c,
                    Err(c) => return Err(out_of_range(seq, plan, j, i, c, scaler)),
                };
            }
        }
        if let Some(slot) = out.get_mut(k) {
            *slot = Some(codes);
        }
        k = end;
    }
    Ok(out)
}

/// The error for BAP index `i` of frame `j` needing more than range code `c` allows.
fn out_of_range(seq: &BapSequence, plan: &[PlannedBody], j: usize, i: usize, c: u8, scaler: i32) -> EncodeError {
    let (Some(p), Some(f)) = (plan.get(j), seq.frames.get(j)) else {
        return EncodeError::Setting(format!("internal: BAP frame {j} is not planned"));
    };
    // The previous reconstruction for a P frame (none before frame 0).
    let prev = j.checked_sub(1).and_then(|q| plan.get(q)).and_then(|q| q.rec.values.get(i)).copied();
    let wanted = super::encode::ParamWanted {
        frame: j,
        number: f.number,
        intra: p.intra,
        value: f.values.get(i).copied().unwrap_or(0),
        prev: prev.unwrap_or(0),
        level: p.levels.get(i).copied().unwrap_or(0),
    };
    wanted.out_of_range(bap_label(i as u16 + 1), c, scaler)
}

/// The body part of frame k: I-frame header with all four range blocks (VQ-31), then the
/// BAP segment.
#[allow(clippy::too_many_arguments)]
pub fn emit<M: AdaptiveModel>(
    w: &mut BitWriter,
    enc: &mut ArithEncoder,
    body: &mut BodyState<M>,
    segments: &mut Vec<(usize, &'static str, SegmentEnd)>,
    codes: &[Option<Vec<[u8; 4]>>],
    settings: &EncoderSettings,
    k: usize,
    p: &PlannedBody,
    bap_quant: u8,
) -> Result<(), EncodeError> {
    if p.intra {
        let codes = codes
            .get(k)
            .and_then(|c| c.as_ref())
            .ok_or_else(|| EncodeError::Setting(format!("internal: no BAP ranges for I frame {k}")))?;
        let h = BodyIntraHeader {
            bap_quant,
            groups: p.groups,
            gender: settings.gender,
            coding_type: PREDICTIVE_CODING_TYPE,
            range_flags: [true; 4],
            ranges: [None, None, None, None],
        };
        h.write(w);
        body.bap_quant = i32::from(bap_quant);
        body.mask.clone_from(&p.rec.mask);
        for b in 0..4 {
            // b < 4, the length of each code array.
            let block: Vec<u8> = codes.iter().filter_map(|c| c.get(b).copied()).collect();
            BapRangeBlock::write(w, &p.rec.mask, &block);
            let as_opt: Vec<Option<u8>> = block.iter().map(|&c| Some(c)).collect();
            body.apply_range_codes(b, &as_opt);
        }
        body.reset_models();
        body.seen_intra = true;
    }
    for i in body.coding_order() {
        // coding_order only yields indices of the NUM_BAPS-entry state and plan.
        let (Some(&r), Some(&level)) = (body.ranges.get(i), p.levels.get(i)) else {
            return Err(EncodeError::Setting(format!("internal: BAP index {i} outside the body state")));
        };
        let label = || bap_label(i as u16 + 1);
        if p.intra {
            let t = Uniform::new(r.intra_symbols());
            let s = symbol_check(i64::from(level) - i64::from(r.i_min), &t, k, label)?;
            enc.encode(w, &t, s);
        } else {
            let m = body
                .inter
                .get_mut(i)
                .and_then(Option::as_mut)
                .ok_or_else(|| EncodeError::Setting("internal: missing BAP model".into()))?;
            let s = symbol_check(i64::from(level) - i64::from(r.p_min), m, k, label)?;
            enc.encode(w, m, s);
            m.update(s);
        }
    }
    segments.push((k, "bap", enc.flush(w)));
    Ok(())
}
