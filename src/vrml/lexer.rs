//! Lexical level (VRML97 5.1 / vrml-face-nodes.md §2.1), the "lexical" section of
//! `grammar/vrml97.ebnf`: one nom parser per production (whitespace with commas and `#`
//! comments, identifiers, keywords, strings with `\"` / `\\` escapes), and hand-tuned number
//! primitives for the big MFFloat / MFInt32 / MFVec3f arrays (a nom parser each, like nom's own
//! `double`, but correctly rounded to f32 and refusing `inf` / `nan`).
//!
//! Every parser takes the remaining input and returns the rest after its production, so
//! positions are `source.len() - rest.len()`; failures ([`Fail`]) carry the rest slice where
//! they occurred. They fail with `nom::Err::Error` (recoverable); the productions that commit
//! wrap them in `cut`.

use std::borrow::Cow;

use nom::bytes::complete::{tag, take_till, take_while};
use nom::combinator::{not, recognize};
use nom::sequence::{preceded, terminated};
use nom::Parser;

pub use super::error::{bad_value, expected, Fail, Res};

/// `i` without its first `n` bytes; the empty tail of `i` if it is shorter (slicing that
/// cannot panic, keeping the position inside the input for error locations).
#[inline]
pub(crate) fn skip(i: &[u8], n: usize) -> &[u8] {
    i.get(n..).or_else(|| i.get(i.len()..)).unwrap_or_default()
}

/// The first `n` bytes of `i` (all of `i` if it is shorter).
#[inline]
pub(crate) fn head(i: &[u8], n: usize) -> &[u8] {
    i.get(..n).unwrap_or(i)
}

/// Run `p`; a recoverable failure becomes "expected `what`" at the start of the input (the
/// name of the production for the user, instead of what a nom primitive inside it saw).
#[inline]
pub fn expecting<'a, O>(
    what: &'static str,
    mut p: impl Parser<&'a [u8], Output = O, Error = Fail<'a>>,
) -> impl FnMut(&'a [u8]) -> Res<'a, O> {
    move |i| match p.parse(i) {
        Err(nom::Err::Error(_)) => expected(i, what),
        r => r,
    }
}

#[inline]
fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\n' | b',')
}

/// `comment = "#" { any-but-eol } ;`
#[inline]
pub fn comment(i: &[u8]) -> Res<'_, &[u8]> {
    recognize(preceded(tag(&b"#"[..]), take_till(|b| b == b'\n' || b == b'\r'))).parse(i)
}

/// `ws = { " " | "\t" | "\r" | "\n" | "," | comment } ;` (never fails). Hand-tuned: it runs
/// between any two numbers of the big arrays.
#[inline(always)]
pub fn ws(i: &[u8]) -> Res<'_, ()> {
    let mut i = i;
    while let Some(&b) = i.first() {
        if !is_space(b) {
            if b == b'#' {
                return ws_comments(i);
            }
            break;
        }
        i = skip(i, 1);
    }
    Ok((i, ()))
}

/// The rest of `ws` from a `#` (out of line: comments are rare between numbers).
#[cold]
#[inline(never)]
fn ws_comments(mut i: &[u8]) -> Res<'_, ()> {
    loop {
        i = skip(i, i.iter().position(|&b| !is_space(b)).unwrap_or(i.len()));
        match comment(i) {
            Ok((r, _)) => i = r,
            Err(_) => return Ok((i, ())),
        }
    }
}

/// `ws` as a function of the rest (for the loops that only skip).
#[inline]
pub fn skip_ws(i: &[u8]) -> &[u8] {
    match ws(i) {
        Ok((r, ())) => r,
        Err(_) => i,
    }
}

/// Bytes that end an identifier or a number.
#[inline]
pub fn is_delimiter(b: u8) -> bool {
    b <= b' ' || matches!(b, b',' | b'"' | b'#' | b'\'' | b'.' | b'[' | b'\\' | b']' | b'{' | b'}') || b == 0x7f
}

/// `id-rest = any byte > 0x20 except 0x7F and " # ' , . [ \ ] { } ;`
#[inline]
fn is_id_rest(b: u8) -> bool {
    !is_delimiter(b)
}

/// `id-first = id-rest - ( digit | "+" | "-" ) ;`
#[inline]
fn is_id_first(b: u8) -> bool {
    !b.is_ascii_digit() && b != b'+' && b != b'-' && is_id_rest(b)
}

/// `id = id-first { id-rest } ;` (valid UTF-8): node type, field, DEF name, PROTO name.
pub fn identifier(i: &[u8]) -> Res<'_, &str> {
    let (rest, id) =
        expecting("an identifier", recognize((take_while_m_n_1(is_id_first), take_while(is_id_rest)))).parse(i)?;
    match std::str::from_utf8(id) {
        Ok(s) => Ok((rest, s)),
        Err(e) => expected(skip(i, e.valid_up_to()), "an identifier (valid UTF-8)"),
    }
}

/// One byte satisfying `f`.
#[inline]
fn take_while_m_n_1<'a>(f: impl Fn(u8) -> bool) -> impl Parser<&'a [u8], Output = &'a [u8], Error = Fail<'a>> {
    nom::bytes::complete::take_while_m_n(1, 1, f)
}

/// `keyword`: `kw` followed by a delimiter (so `DEFINE` is no `DEF`); fails with "expected
/// `kw`".
#[inline]
pub fn keyword<'a>(kw: &'static str) -> impl FnMut(&'a [u8]) -> Res<'a, &'a [u8]> {
    expecting(kw, terminated(tag(kw.as_bytes()), not(take_while_m_n_1(is_id_rest))))
}

/// Whether `i` starts with keyword `kw`: the rest after it.
#[inline]
pub fn at_keyword<'a>(i: &'a [u8], kw: &'static str) -> Option<&'a [u8]> {
    keyword(kw)(i).ok().map(|(r, _)| r)
}

/// The single byte `c` (punctuation: `{ } [ ] .`); fails with "expected 'c'" (no allocation
/// for the punctuation of the grammar).
#[inline]
pub fn punct<'a>(c: u8) -> impl FnMut(&'a [u8]) -> Res<'a, ()> {
    move |i| match i.first() {
        Some(&b) if b == c => Ok((skip(i, 1), ())),
        _ => expected(
            i,
            match c {
                b'{' => Cow::Borrowed("'{'"),
                b'}' => Cow::Borrowed("'}'"),
                b'[' => Cow::Borrowed("'['"),
                b']' => Cow::Borrowed("']'"),
                b'.' => Cow::Borrowed("'.'"),
                _ => Cow::Owned(format!("'{}'", c as char)),
            },
        ),
    }
}

/// `string = '"' { any-but-quote-or-backslash | "\" any } '"' ;` (only `\"` and `\\` are
/// escapes: any other `\x` yields `x`, VRML97 5.3.11; may span lines; valid UTF-8).
pub fn string(i: &[u8]) -> Res<'_, String> {
    let (body, _) = expecting("a string", tag(&b"\""[..])).parse(i)?;
    let mut out: Vec<u8> = Vec::new();
    let mut k = 0;
    loop {
        let (_, run) = take_while(|b| b != b'"' && b != b'\\').parse(skip(body, k))?;
        out.extend_from_slice(run);
        k += run.len();
        match body.get(k) {
            Some(b'"') => break,
            Some(b'\\') => match body.get(k + 1) {
                Some(&c) => {
                    out.push(c);
                    k += 2;
                }
                None => return expected(skip(body, body.len()), "the closing '\"' of the string"),
            },
            _ => return expected(skip(body, body.len()), "the closing '\"' of the string"),
        }
    }
    let rest = skip(body, k + 1);
    match String::from_utf8(out) {
        Ok(s) => Ok((rest, s)),
        Err(_) => {
            // Point at the first invalid byte of the original text.
            let off = match std::str::from_utf8(head(body, k)) {
                Err(e) => e.valid_up_to(),
                Ok(_) => 0,
            };
            expected(skip(body, off), "valid UTF-8 in the string")
        }
    }
}

/// Exact powers of ten for the f32 fast path.
const POW10_F32: [f32; 11] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10];
/// Exact powers of ten for the f64 fast path (Clinger).
const POW10_F64: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20,
    1e21, 1e22,
];

/// A scanned decimal floating-point literal.
struct Scanned {
    len: usize,
    negative: bool,
    /// Mantissa digits as an integer (valid when `digits <= 19`).
    mantissa: u64,
    /// Number of significant digits accumulated (leading zeros excluded).
    digits: u32,
    /// Decimal exponent applied to `mantissa`.
    exp10: i64,
}

/// Scan `float = [ sign ] ( digits [ "." { digit } ] | "." digits ) [ ( "e" | "E" ) [ sign ]
/// digits ] ;` and check the delimiter after it, accumulating the mantissa on the way (one pass
/// over the bytes: the hot loop of big arrays).
#[inline]
fn scan_float(i: &[u8]) -> Option<Scanned> {
    let mut k = 0;
    let mut negative = false;
    match i.first() {
        Some(b'-') => {
            negative = true;
            k = 1;
        }
        Some(b'+') => k = 1,
        _ => {}
    }
    let mut mantissa: u64 = 0;
    let mut digits: u32 = 0;
    let mut exp10: i64 = 0;
    let mut any = false;
    while let Some(&b) = i.get(k) {
        if !b.is_ascii_digit() {
            break;
        }
        any = true;
        if digits < 19 {
            if mantissa != 0 || b != b'0' {
                mantissa = mantissa * 10 + u64::from(b - b'0');
                digits += u32::from(mantissa != 0);
            }
        } else {
            digits += 1;
            exp10 += 1;
        }
        k += 1;
    }
    if i.get(k) == Some(&b'.') {
        k += 1;
        while let Some(&b) = i.get(k) {
            if !b.is_ascii_digit() {
                break;
            }
            any = true;
            if digits < 19 {
                mantissa = mantissa * 10 + u64::from(b - b'0');
                if mantissa != 0 {
                    digits += 1;
                }
                exp10 -= 1;
            } else {
                digits += 1;
            }
            k += 1;
        }
    }
    if !any {
        return None;
    }
    if let Some(b'e' | b'E') = i.get(k) {
        let mut j = k + 1;
        let mut eneg = false;
        match i.get(j) {
            Some(b'-') => {
                eneg = true;
                j += 1;
            }
            Some(b'+') => j += 1,
            _ => {}
        }
        let start = j;
        let mut e: i64 = 0;
        while let Some(&b) = i.get(j) {
            if !b.is_ascii_digit() {
                break;
            }
            e = (e * 10 + i64::from(b - b'0')).min(1_000_000);
            j += 1;
        }
        if j == start {
            return None;
        }
        exp10 += if eneg { -e } else { e };
        k = j;
    }
    match i.get(k) {
        Some(&b) if !is_delimiter(b) || b == b'.' || b == b'\'' || b == b'\\' => None,
        _ => Some(Scanned { len: k, negative, mantissa, digits, exp10 }),
    }
}

/// Parse a float literal with the standard library (correctly rounded) when the fast path
/// does not apply.
fn slow<T: std::str::FromStr>(text: &[u8]) -> Option<T> {
    std::str::from_utf8(text).ok()?.parse().ok()
}

/// `sffloat = float ;` correctly rounded to f32. Out-of-range values are errors.
#[inline]
pub fn float32(i: &[u8]) -> Res<'_, f32> {
    let Some(s) = scan_float(i) else { return expected(i, "a number") };
    let v = if s.digits <= 7 && s.mantissa < (1 << 24) && (-10..=10).contains(&s.exp10) {
        // Both operands exact in f32: one IEEE operation rounds correctly.
        let m = s.mantissa as f32;
        let p = POW10_F32.get(s.exp10.unsigned_abs() as usize).copied().unwrap_or(1.0); // exp10 in -10..=10
        let v = if s.exp10 < 0 { m / p } else { m * p };
        if s.negative {
            -v
        } else {
            v
        }
    } else {
        match slow::<f32>(head(i, s.len)) {
            Some(v) => v,
            None => return expected(i, "a number"),
        }
    };
    if !v.is_finite() {
        return bad_value(i, format!("{} does not fit a 32-bit float", String::from_utf8_lossy(head(i, s.len))));
    }
    Ok((skip(i, s.len), v))
}

/// `sftime = float ;` as f64.
#[inline]
pub fn float64(i: &[u8]) -> Res<'_, f64> {
    let Some(s) = scan_float(i) else { return expected(i, "a number") };
    let v = if s.digits <= 15 && s.mantissa < (1 << 53) && (-22..=22).contains(&s.exp10) {
        let m = s.mantissa as f64;
        let p = POW10_F64.get(s.exp10.unsigned_abs() as usize).copied().unwrap_or(1.0); // range checked above
        let v = if s.exp10 < 0 { m / p } else { m * p };
        if s.negative {
            -v
        } else {
            v
        }
    } else {
        match slow::<f64>(head(i, s.len)) {
            Some(v) => v,
            None => return expected(i, "a number"),
        }
    };
    if !v.is_finite() {
        return bad_value(i, format!("{} does not fit a 64-bit float", String::from_utf8_lossy(head(i, s.len))));
    }
    Ok((skip(i, s.len), v))
}

/// `[ sign ] digits | [ sign ] ( "0x" | "0X" ) hexdigits` (up to 32 bits). Hex values are
/// returned as their unsigned value.
#[inline]
fn integer(i: &[u8]) -> Res<'_, i64> {
    let mut k = 0;
    let mut negative = false;
    match i.first() {
        Some(b'-') => {
            negative = true;
            k = 1;
        }
        Some(b'+') => k = 1,
        _ => {}
    }
    let mut v: i64 = 0;
    let start;
    if i.get(k) == Some(&b'0') && matches!(i.get(k + 1), Some(b'x' | b'X')) {
        k += 2;
        start = k;
        while let Some(&b) = i.get(k) {
            let d = match b {
                b'0'..=b'9' => b - b'0',
                b'a'..=b'f' => b - b'a' + 10,
                b'A'..=b'F' => b - b'A' + 10,
                _ => break,
            };
            v = v * 16 + i64::from(d);
            if v > i64::from(u32::MAX) {
                return bad_value(i, "hexadecimal integer larger than 32 bits".into());
            }
            k += 1;
        }
    } else {
        start = k;
        while let Some(&b) = i.get(k) {
            if !b.is_ascii_digit() {
                break;
            }
            v = v * 10 + i64::from(b - b'0');
            if v > 1 << 32 {
                return bad_value(i, "integer does not fit 32 bits".into());
            }
            k += 1;
        }
    }
    if k == start {
        return expected(i, "an integer");
    }
    match i.get(k) {
        Some(&b) if !is_delimiter(b) || b == b'.' || b == b'\'' || b == b'\\' => expected(i, "an integer"),
        _ => Ok((skip(i, k), if negative { -v } else { v })),
    }
}

/// `sfint32`: decimal in i32 range, or hexadecimal up to `0xFFFFFFFF` (taken as the 32-bit
/// pattern, so `0xFFFFFFFF` is -1).
#[inline]
pub fn int32(i: &[u8]) -> Res<'_, i32> {
    let hex = {
        let j = if matches!(i.first(), Some(b'-' | b'+')) { 1 } else { 0 };
        i.get(j) == Some(&b'0') && matches!(i.get(j + 1), Some(b'x' | b'X'))
    };
    let (rest, v) = integer(i)?;
    if hex && v >= 0 {
        return Ok((rest, v as u32 as i32));
    }
    match i32::try_from(v) {
        Ok(x) => Ok((rest, x)),
        Err(_) => bad_value(i, format!("{v} does not fit a 32-bit integer")),
    }
}

/// `uint = digits | ( "0x" | "0X" ) hexdigits ;` an SFImage pixel or size, up to 32 bits.
pub fn uint32(i: &[u8]) -> Res<'_, u32> {
    let (rest, v) = integer(i)?;
    match u32::try_from(v) {
        Ok(x) => Ok((rest, x)),
        Err(_) => bad_value(i, format!("{v} is not an unsigned 32-bit integer")),
    }
}

/// Whether the input starts like a `number` (the lookahead of untyped values and BT commands).
#[inline]
pub fn starts_number(i: &[u8]) -> bool {
    match i.first() {
        Some(b'0'..=b'9') => true,
        Some(b'+' | b'-' | b'.') => matches!(i.get(1), Some(b'0'..=b'9' | b'.')),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_round_correctly() {
        for t in ["0", "1", "-2.5", ".5", "1.", "1e3", "-2.5e-3", "1E+2", "0.1", "3.4028235e38", "123456789", "1e-40"] {
            let (rest, v) = float32(t.as_bytes()).unwrap();
            assert!(rest.is_empty(), "{t}");
            assert_eq!(v, t.parse::<f32>().unwrap(), "{t}");
        }
        let (_, v) = float64(b"1234.5678").unwrap();
        assert_eq!(v, 1234.5678);
        assert!(float32(b"1e39").is_err());
        assert!(float32(b"1.5.3").is_err());
        assert!(float32(b"-").is_err());
        assert!(float32(b"1e").is_err());
    }

    #[test]
    fn integers() {
        assert_eq!(int32(b"-12 ").unwrap().1, -12);
        assert_eq!(int32(b"+7").unwrap().1, 7);
        assert_eq!(int32(b"0x1F").unwrap().1, 31);
        assert_eq!(int32(b"0xFFFFFFFF").unwrap().1, -1);
        assert!(int32(b"2147483648").is_err());
        assert_eq!(int32(b"-2147483648").unwrap().1, i32::MIN);
        assert!(int32(b"99999999999999999999999").is_err());
        assert!(int32(b"12abc").is_err());
    }

    #[test]
    fn strings_and_ws() {
        let (rest, s) = string(br#""a \"q\" \\ b" x"#).unwrap();
        assert_eq!(s, r#"a "q" \ b"#);
        assert_eq!(rest, b" x");
        assert!(string(b"\"open").is_err());
        assert!(string(b"\"\xff\"").is_err());
        assert_eq!(skip_ws(b" ,\t# c\n ,x"), b"x");
        assert_eq!(skip_ws(b"# a\r\n# b\n\t"), b"");
        assert_eq!(at_keyword(b"DEF X", "DEF"), Some(&b" X"[..]));
        assert_eq!(at_keyword(b"DEFINE X", "DEF"), None);
        assert_eq!(at_keyword(b"DEF", "DEF"), Some(&b""[..]));
        assert_eq!(identifier(b"Foo-1 {").unwrap().1, "Foo-1");
        assert!(identifier(b"1abc").is_err());
    }
}
