//! Field values of every non-node type (VRML97 5.2-5.3 / vrml-face-nodes.md §2.3): SF values
//! and MF values written either as one bare value or as `[ v1, v2 ... ]`.

use super::lexer::{self, bad_value, expected, float32, float64, int32, skip, string, uint32, ws, Res};
use super::limits::{ParseLimits, HINT_VALUES};
use super::tree::{FieldType, FieldValue, SfImage};
use super::ErrorKind;

/// SFBool: exactly `TRUE` or `FALSE`.
pub fn sfbool(i: &[u8]) -> Res<'_, bool> {
    if let Some(r) = lexer::keyword(i, "TRUE") {
        Ok((r, true))
    } else if let Some(r) = lexer::keyword(i, "FALSE") {
        Ok((r, false))
    } else {
        expected(i, "TRUE or FALSE")
    }
}

#[inline]
fn floats<const N: usize>(mut i: &[u8]) -> Res<'_, [f32; N]> {
    let mut out = [0f32; N];
    for (k, slot) in out.iter_mut().enumerate() {
        if k > 0 {
            i = ws(i);
        }
        let (r, v) = float32(i)?;
        *slot = v;
        i = r;
    }
    Ok((i, out))
}

/// SFImage: `width height components` then width x height pixels.
pub fn sfimage<'a>(i: &'a [u8], limits: &ParseLimits) -> Res<'a, SfImage> {
    let (i, width) = uint32(i)?;
    let (i, height) = uint32(ws(i))?;
    let at = ws(i);
    let (mut i, components) = uint32(at)?;
    if components > 4 {
        return bad_value(at, format!("SFImage has {components} components (0 to 4 allowed)"));
    }
    let count = u64::from(width) * u64::from(height);
    if count > limits.max_values {
        return Err(lexer::Fail {
            at,
            kind: ErrorKind::Limit { what: "values in one field", limit: limits.max_values, hint: HINT_VALUES },
        });
    }
    let mut pixels = Vec::with_capacity(count.min(1 << 20) as usize);
    for _ in 0..count {
        let (r, p) = uint32(ws(i))?;
        pixels.push(p);
        i = r;
    }
    Ok((i, SfImage { width, height, components: components as u8, pixels }))
}

/// A list `[ item* ]` or one bare item.
#[inline]
fn mf<'a, T>(
    i: &'a [u8],
    limits: &ParseLimits,
    mut item: impl FnMut(&'a [u8]) -> Res<'a, T>,
    hint_size: usize,
) -> Res<'a, Vec<T>> {
    if i.first() != Some(&b'[') {
        let (r, v) = item(i)?;
        return Ok((r, vec![v]));
    }
    let mut i = ws(skip(i, 1));
    // Size hint from the remaining bytes keeps reallocations (and peak memory) low on big
    // arrays without trusting the input: at most one element per `hint_size` bytes.
    let mut out = Vec::new();
    let mut n: u64 = 0;
    loop {
        if let Some(b']') = i.first() {
            return Ok((skip(i, 1), out));
        }
        if i.is_empty() {
            return expected(i, "']' closing the list");
        }
        n += 1;
        if n > limits.max_values {
            return Err(lexer::Fail {
                at: i,
                kind: ErrorKind::Limit { what: "values in one field", limit: limits.max_values, hint: HINT_VALUES },
            });
        }
        if out.capacity() == out.len() && out.len() >= 1024 {
            // Grow by the smaller of doubling and a bound from the bytes left.
            let left = i.len() / hint_size.max(1);
            out.reserve_exact(out.len().min(left.max(1024)));
        }
        let (r, v) = item(i)?;
        out.push(v);
        i = ws(r);
    }
}

/// Parse a value of a non-node type. `SFNode` / `MFNode` are handled by the parser.
pub fn value<'a>(i: &'a [u8], ty: FieldType, limits: &ParseLimits) -> Res<'a, FieldValue> {
    use FieldType as T;
    Ok(match ty {
        T::SFBool => sfbool(i).map(|(r, v)| (r, FieldValue::SFBool(v)))?,
        T::SFInt32 => int32(i).map(|(r, v)| (r, FieldValue::SFInt32(v)))?,
        T::SFFloat => float32(i).map(|(r, v)| (r, FieldValue::SFFloat(v)))?,
        T::SFTime => float64(i).map(|(r, v)| (r, FieldValue::SFTime(v)))?,
        T::SFVec2f => floats::<2>(i).map(|(r, v)| (r, FieldValue::SFVec2f(v)))?,
        T::SFVec3f => floats::<3>(i).map(|(r, v)| (r, FieldValue::SFVec3f(v)))?,
        T::SFColor => floats::<3>(i).map(|(r, v)| (r, FieldValue::SFColor(v)))?,
        T::SFRotation => floats::<4>(i).map(|(r, v)| (r, FieldValue::SFRotation(v)))?,
        T::SFString => string(i).map(|(r, v)| (r, FieldValue::SFString(v)))?,
        T::SFImage => sfimage(i, limits).map(|(r, v)| (r, FieldValue::SFImage(v)))?,
        T::MFInt32 => mf(i, limits, int32, 2).map(|(r, v)| (r, FieldValue::MFInt32(v)))?,
        T::MFFloat => mf(i, limits, float32, 2).map(|(r, v)| (r, FieldValue::MFFloat(v)))?,
        T::MFTime => mf(i, limits, float64, 2).map(|(r, v)| (r, FieldValue::MFTime(v)))?,
        T::MFVec2f => mf(i, limits, floats::<2>, 4).map(|(r, v)| (r, FieldValue::MFVec2f(v)))?,
        T::MFVec3f => mf(i, limits, floats::<3>, 6).map(|(r, v)| (r, FieldValue::MFVec3f(v)))?,
        T::MFColor => mf(i, limits, floats::<3>, 6).map(|(r, v)| (r, FieldValue::MFColor(v)))?,
        T::MFRotation => mf(i, limits, floats::<4>, 8).map(|(r, v)| (r, FieldValue::MFRotation(v)))?,
        T::MFString => mf(i, limits, string, 3).map(|(r, v)| (r, FieldValue::MFString(v)))?,
        T::SFNode | T::MFNode => return expected(i, "a node"),
    })
}
