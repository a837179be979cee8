//! Quantiser (§3.2), range codes (§4.2) and the viseme/expression alphabet bound M (§2.8).
//! Pure integer maths, shared by encoder and decoder.

use crate::fap::tables::RANGE_DELTA;

/// Largest 5-bit range code.
pub const MAX_RANGE_CODE: u8 = 31;
/// Viseme/expression alphabet bound before any I frame with fap_quant >= 1 (VQ-32).
pub const DEFAULT_BLEND_MAX: i32 = 63;

/// Quantise `x` with step `step` (\[VE\] `quant`): dead zone `|x| <= floor(step/2)`, exact
/// half steps beyond it round away from zero; step 0 means no quantisation.
pub fn quantise(x: i32, step: i32) -> i32 {
    if step <= 0 {
        return x;
    }
    let a = i64::from(x).abs();
    let h = i64::from(step / 2);
    let level = if a <= h { 0 } else { (a + h) / i64::from(step) };
    let level = level as i32;
    if x < 0 {
        -level
    } else {
        level
    }
}

/// Dequantise: `level * step`, or the level itself for step 0. Saturates instead of
/// overflowing (callers range-check levels first).
pub fn dequantise(level: i32, step: i32) -> i32 {
    if step <= 0 {
        level
    } else {
        level.saturating_mul(step)
    }
}

/// Range divisor for a quantiser: the quantiser itself, 1 for quantiser 0 (\[VD\]).
pub fn range_scaler(quant: i32) -> i32 {
    if quant <= 0 {
        1
    } else {
        quant
    }
}

/// Largest level a 5-bit range code allows with divisor `scaler`:
/// `floor(code * RANGE_DELTA / scaler)`; the minimum is its negation (§4.2).
pub fn range_limit(code: u8, scaler: i32) -> i32 {
    i32::from(code) * RANGE_DELTA / scaler.max(1)
}

/// The smallest code whose limit covers `level_magnitude` levels with `scaler`, or `None`
/// when even code 31 does not.
pub fn code_for_levels(level_magnitude: i32, scaler: i32) -> Option<u8> {
    (0..=MAX_RANGE_CODE).find(|&c| range_limit(c, scaler) >= level_magnitude)
}

/// The range code to signal for a parameter whose extreme level has magnitude `mag` under
/// `choice` (`widen`: a fixed code may grow to the tightest that fits): `Ok(code)`, or
/// `Err(code)` with the code whose limit the level exceeds (31 when nothing fits).
pub(crate) fn choose_code(choice: super::settings::RangeChoice, widen: bool, mag: i32, scaler: i32) -> Result<u8, u8> {
    use super::settings::RangeChoice;
    match (choice, code_for_levels(mag, scaler)) {
        (RangeChoice::Fixed(c), Some(t)) if t <= c => Ok(c),
        (RangeChoice::Fixed(_), Some(t)) if widen => Ok(t),
        (RangeChoice::Tightest, Some(t)) => Ok(t),
        (RangeChoice::Fixed(c), _) if !widen => Err(c),
        _ => Err(MAX_RANGE_CODE),
    }
}

/// The visage encoder's code for a range value in QP units (§4.2): `ceil(|v| / 60)`.
pub fn code_for_value(value: i32) -> i32 {
    (value.unsigned_abs() as i32 + RANGE_DELTA - 1) / RANGE_DELTA
}

/// M = floor((63 + floor(q/2)) / q) for q >= 1 (§2.8).
pub fn blend_max(fap_quant: i32) -> i32 {
    (DEFAULT_BLEND_MAX + fap_quant / 2) / fap_quant.max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiser_examples_of_the_spec() {
        assert_eq!(quantise(1, 2), 0);
        assert_eq!(quantise(-1, 2), 0);
        assert_eq!(quantise(3, 2), 2);
        assert_eq!(quantise(5, 2), 3);
        assert_eq!(quantise(2, 4), 0);
        assert_eq!(quantise(3, 4), 1);
        assert_eq!(quantise(6, 4), 2);
        assert_eq!(quantise(85, 170), 0);
        assert_eq!(quantise(86, 170), 1);
        assert_eq!(quantise(255, 170), 2);
        assert_eq!(quantise(-255, 170), -2);
        assert_eq!(quantise(7, 1), 7);
        assert_eq!(quantise(-7, 0), -7);
        assert_eq!(quantise(i32::MIN, 3), -715_827_883);
        assert_eq!(dequantise(-2, 170), -340);
        assert_eq!(dequantise(9, 0), 9);
    }

    #[test]
    fn ranges_and_codes() {
        assert_eq!(range_limit(31, 1), 1860);
        assert_eq!(range_limit(31, 2), 930);
        assert_eq!(range_limit(31, 7), 265);
        assert_eq!(code_for_levels(1860, 1), Some(31));
        assert_eq!(code_for_levels(1861, 1), None);
        assert_eq!(code_for_levels(0, 5), Some(0));
        assert_eq!(code_for_levels(13, 5), Some(2));
        assert_eq!(code_for_value(1860), 31);
        assert_eq!(code_for_value(1859), 31);
        assert_eq!(code_for_value(-61), 2);
        assert_eq!(blend_max(1), 63);
        assert_eq!(blend_max(2), 32);
        assert_eq!(blend_max(31), 2);
    }
}
