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
        for i in 0..NUM_BAPS {
            if !f.mask[i] {
                continue;
            }
            let st = step(settings, bap_quant, i);
            let d = if intra { i64::from(f.values[i]) } else { i64::from(f.values[i]) - i64::from(rec[i]) };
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
            let r = if intra { delta } else { i64::from(rec[i]) + delta };
            rec[i] = i32::try_from(r).map_err(|_| bad())?;
            p.levels[i] = level;
            p.rec.values[i] = rec[i];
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
        let end = (k + 1..plan.len()).find(|&j| plan[j].intra).unwrap_or(plan.len());
        let mut need = vec![[(0i32, k); 4]; NUM_BAPS];
        for (j, p) in plan.iter().enumerate().take(end).skip(k) {
            for i in 0..NUM_BAPS {
                if !p.rec.mask[i] {
                    continue;
                }
                let l = p.levels[i];
                let (bmax, bmin) = if p.intra { (0, 1) } else { (2, 3) };
                if l > need[i][bmax].0 {
                    need[i][bmax] = (l, j);
                }
                if -l > need[i][bmin].0 {
                    need[i][bmin] = (-l, j);
                }
            }
        }
        let mut codes = vec![[0u8; 4]; NUM_BAPS];
        for i in (0..NUM_BAPS).filter(|&i| plan[k].rec.mask[i]) {
            for b in 0..4 {
                let (mag, j) = need[i][b];
                let (choice, widen) = match given.and_then(|g| g.get(i)) {
                    Some(g) => (RangeChoice::Fixed(g[b]), false),
                    None => (settings.ranges, settings.auto_widen),
                };
                match quant::choose_code(choice, widen, mag, scaler) {
                    Ok(c) => codes[i][b] = c,
                    Err(c) => {
                        let lim = quant::range_limit(c, scaler);
                        let p = &plan[j];
                        let prev = if p.intra { 0 } else { plan[j - 1].rec.values[i] };
                        return Err(EncodeError::OutOfRange {
                            frame: j,
                            number: seq.frames[j].number,
                            param: bap_label(i as u16 + 1),
                            what: if p.intra { "value" } else { "difference" },
                            value: i64::from(seq.frames[j].values[i]) - i64::from(prev),
                            level: i64::from(p.levels[i]),
                            kind: if p.intra { "I" } else { "P" },
                            min: -i64::from(lim),
                            max: i64::from(lim),
                            code: c,
                        });
                    }
                };
            }
        }
        out[k] = Some(codes);
        k = end;
    }
    Ok(out)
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
            let block: Vec<u8> = codes.iter().map(|c| c[b]).collect();
            BapRangeBlock::write(w, &p.rec.mask, &block);
            let as_opt: Vec<Option<u8>> = block.iter().map(|&c| Some(c)).collect();
            body.apply_range_codes(b, &as_opt);
        }
        body.reset_models();
        body.seen_intra = true;
    }
    for i in body.coding_order() {
        let r = body.ranges[i];
        let label = || bap_label(i as u16 + 1);
        if p.intra {
            let t = Uniform::new(r.intra_symbols());
            let s = symbol_check(i64::from(p.levels[i]) - i64::from(r.i_min), &t, k, label)?;
            enc.encode(w, &t, s);
        } else {
            let m = body.inter[i].as_mut().ok_or_else(|| EncodeError::Setting("internal: missing BAP model".into()))?;
            let s = symbol_check(i64::from(p.levels[i]) - i64::from(r.p_min), m, k, label)?;
            enc.encode(w, m, s);
            m.update(s);
        }
    }
    segments.push((k, "bap", enc.flush(w)));
    Ok(())
}
