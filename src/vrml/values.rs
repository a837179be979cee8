//! Field values of every non-node type (VRML97 5.2-5.3 / vrml-face-nodes.md §2.3), the
//! "field values" section of `grammar/vrml97.ebnf`: one nom parser per production. MF values
//! are written either as one bare value or as `[ v1, v2 ... ]`.

use std::cell::Cell;

use nom::branch::alt;
use nom::bytes::complete::tag;
use nom::combinator::{cut, map, value};
use nom::multi::{count, fold_many0};
use nom::sequence::preceded;
use nom::Parser;

use super::lexer::{
    bad_value, expected, expecting, float32, float64, int32, keyword, skip, string, uint32, ws, Fail, Res,
};
use super::limits::{ParseLimits, HINT_VALUES};
use super::tree::{FieldType, FieldValue, SfImage};
use super::ErrorKind;

/// `sfbool = "TRUE" | "FALSE" ;`
pub fn sfbool(i: &[u8]) -> Res<'_, bool> {
    expecting("TRUE or FALSE", alt((value(true, keyword("TRUE")), value(false, keyword("FALSE"))))).parse(i)
}

/// `sfvec2f = float ws float ;`
#[inline]
pub fn sfvec2f(i: &[u8]) -> Res<'_, [f32; 2]> {
    map((float32, preceded(ws, float32)), |(a, b)| [a, b]).parse(i)
}

/// `sfvec3f = float ws float ws float ;` (also `sfcolor`).
#[inline]
pub fn sfvec3f(i: &[u8]) -> Res<'_, [f32; 3]> {
    map((float32, preceded(ws, float32), preceded(ws, float32)), |(a, b, c)| [a, b, c]).parse(i)
}

/// `sfrotation = float ws float ws float ws float ;`
#[inline]
pub fn sfrotation(i: &[u8]) -> Res<'_, [f32; 4]> {
    map((float32, preceded(ws, float32), preceded(ws, float32), preceded(ws, float32)), |(a, b, c, d)| [a, b, c, d])
        .parse(i)
}

/// `sfimage = uint ws uint ws uint { ws uint } ;` width, height, components (0 to 4), then
/// width x height pixels.
pub fn sfimage<'a>(i: &'a [u8], limits: &ParseLimits) -> Res<'a, SfImage> {
    let (i, width) = uint32(i)?;
    let (i, height) = preceded(ws, uint32).parse(i)?;
    let (at, ()) = ws(i)?;
    let (i, components) = uint32(at)?;
    if components > 4 {
        return bad_value(at, format!("SFImage has {components} components (0 to 4 allowed)"));
    }
    let n = u64::from(width) * u64::from(height);
    if n > limits.max_values {
        return Err(nom::Err::Error(Fail::kind(
            at,
            ErrorKind::Limit { what: "values in one field", limit: limits.max_values, hint: HINT_VALUES },
        )));
    }
    // `n` fits usize: it is at most `max_values` (u64) and `count` reserves a bounded amount.
    let (i, pixels) = count(preceded(ws, uint32), usize::try_from(n).unwrap_or(usize::MAX)).parse(i)?;
    Ok((i, SfImage { width, height, components: components as u8, pixels }))
}

/// `mf-value = "[" { ws } { sf-value { ws } } "]" | sf-value ;` (one bare value is a 1-element
/// list). `hint_size`: the fewest bytes one element takes, for the growth bound below.
#[inline]
fn mf_value<'a, T>(
    i: &'a [u8],
    limits: &ParseLimits,
    item: impl Parser<&'a [u8], Output = T, Error = Fail<'a>>,
    hint_size: usize,
) -> Res<'a, Vec<T>> {
    let mut item = item;
    if i.first() != Some(&b'[') {
        return map(|i| item.parse(i), |v| vec![v]).parse(i);
    }
    let n = Cell::new(0u64);
    // One element and the whitespace after it; a recoverable failure (at ']' or the end) ends
    // the list, anything else is committed.
    let element = |i: &'a [u8]| {
        if matches!(i.first(), None | Some(b']')) {
            return expected(i, "']' closing the list");
        }
        n.set(n.get() + 1);
        if n.get() > limits.max_values {
            return Err(nom::Err::Failure(Fail::kind(
                i,
                ErrorKind::Limit { what: "values in one field", limit: limits.max_values, hint: HINT_VALUES },
            )));
        }
        let (r, v) = cut(|i| item.parse(i)).parse(i)?;
        let (r, ()) = ws(r)?;
        Ok((r, (v, r.len())))
    };
    // Size hint from the remaining bytes keeps reallocations (and peak memory) low on big
    // arrays without trusting the input: grow by the smaller of doubling and one element per
    // `hint_size` bytes left.
    let push = |mut out: Vec<T>, (v, left): (T, usize)| {
        if out.capacity() == out.len() && out.len() >= 1024 {
            let left = left / hint_size.max(1);
            out.reserve_exact(out.len().min(left.max(1024)));
        }
        out.push(v);
        out
    };
    let close = |i: &'a [u8]| match i.first() {
        Some(b']') => Ok((skip(i, 1), ())),
        _ => expected(i, "']' closing the list"),
    };
    let (i, out) = preceded((tag(&b"["[..]), ws), fold_many0(element, Vec::new, push)).parse(i)?;
    let (i, ()) = cut(close).parse(i)?;
    Ok((i, out))
}

/// `field-value = sf-value | mf-value ;` for a field of type `ty` other than SFNode / MFNode
/// (those need the parser's DEF/USE state: [`super::parser::Parser`]).
pub fn field_value<'a>(i: &'a [u8], ty: FieldType, limits: &ParseLimits) -> Res<'a, FieldValue> {
    use FieldType as T;
    use FieldValue as V;
    match ty {
        T::SFBool => map(sfbool, V::SFBool).parse(i),
        T::SFInt32 => map(int32, V::SFInt32).parse(i),
        T::SFFloat => map(float32, V::SFFloat).parse(i),
        T::SFTime => map(float64, V::SFTime).parse(i),
        T::SFVec2f => map(sfvec2f, V::SFVec2f).parse(i),
        T::SFVec3f => map(sfvec3f, V::SFVec3f).parse(i),
        T::SFColor => map(sfvec3f, V::SFColor).parse(i),
        T::SFRotation => map(sfrotation, V::SFRotation).parse(i),
        T::SFString => map(string, V::SFString).parse(i),
        T::SFImage => map(|i| sfimage(i, limits), V::SFImage).parse(i),
        T::MFInt32 => map(|i| mf_value(i, limits, int32, 2), V::MFInt32).parse(i),
        T::MFFloat => map(|i| mf_value(i, limits, float32, 2), V::MFFloat).parse(i),
        T::MFTime => map(|i| mf_value(i, limits, float64, 2), V::MFTime).parse(i),
        T::MFVec2f => map(|i| mf_value(i, limits, sfvec2f, 4), V::MFVec2f).parse(i),
        T::MFVec3f => map(|i| mf_value(i, limits, sfvec3f, 6), V::MFVec3f).parse(i),
        T::MFColor => map(|i| mf_value(i, limits, sfvec3f, 6), V::MFColor).parse(i),
        T::MFRotation => map(|i| mf_value(i, limits, sfrotation, 8), V::MFRotation).parse(i),
        T::MFString => map(|i| mf_value(i, limits, string, 3), V::MFString).parse(i),
        T::SFNode | T::MFNode => expected(i, "a node"),
    }
}
