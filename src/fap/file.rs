//! The ASCII FAP file (`.fap`): reader and writer.
//!
//! Format (`shared/spec/bitstream.md` §8.1, `vrml-face-nodes.md` §4.6): `#` comment lines, a
//! header `version name frame_rate frame_count`, then per frame a mask line of 68 `0`/`1`
//! entries (FAP 1..68) and a value line: the frame number, then for each masked FAP in order
//! its value; FAP 1 takes four tokens (viseme_select1, viseme_select2, viseme_blend,
//! viseme_def) and FAP 2 six (expression_select1, intensity1, select2, intensity2, init_face,
//! expression_def), both only when masked (FQ-10).
//!
//! Reader policy:
//! - any version is read (VQ-24); versions other than 2.1 and 2.2 give a warning; the frame rate
//!   may be an integer or a float;
//! - the header name may contain blanks: first token = version, last two = rate and count;
//! - line breaks inside a mask or value record are accepted (the visage and Xface readers read a
//!   token stream), but a record must start and end on a line boundary, so a value line shorter
//!   or longer than its mask is an error naming the frame, never a silent shift;
//! - value tokens: integers, or floats handled by [`NonIntegral`] (integral floats accepted,
//!   others rounded with a warning by default); values must fit an `i32`; the FAP 1 / FAP 2
//!   fields must lie in their ranges (visemes 0..=14, blend and intensities 0..=63,
//!   expressions 0..=6, flags 0..=1);
//! - the Greta dialect (FQ-11) is detected from 69 mask columns in the first frame: column n is
//!   FAP n, column 69 a spare slot. Greta writes one integer per masked column, FAP 1 and 2
//!   included (`isir/greta` `bin/1-Welcome_1.fap` masks FAP 1 and gives one value), so in this
//!   dialect FAP 1 and 2 take one token each, stored raw in `values[0]` / `values[1]` of the
//!   frame (the viseme/expression fields stay default). A set 69th column gives a warning and
//!   its value is dropped;
//! - a header frame count that differs from the number of frames read is a warning.
//!
//! Writer (VQ-24): version 2.1, an integer frame rate, one mask line and one value line per
//! frame, entries separated by one space, no trailing blanks, LF line ends: exactly the layout
//! of the decoder output files in `tests/vectors/fba/*.recon.fap`.

use std::fmt::Write as _;
use std::path::Path;

use super::frame::{ExpressionParams, FapFrame, FapSequence, VisemeParams};
use super::tables::NUM_FAPS;
use super::text::{self, Ctx, FrameReader, Warnings};
pub use super::text::{NonIntegral, ParamFileError, ReadLimits, ReadOptions, SyntaxError, Warning};

/// Error type of the `.fap` reader and writer.
pub type FapFileError = ParamFileError;

/// Tokens of FAP 1 (viseme) in a standard value line.
pub const FAP1_TOKENS: usize = 4;
/// Tokens of FAP 2 (expression) in a standard value line.
pub const FAP2_TOKENS: usize = 6;
/// Mask columns of the Greta dialect (FQ-11).
pub const GRETA_COLUMNS: usize = NUM_FAPS + 1;
/// Version the writer puts in the header (VQ-24).
pub const WRITE_VERSION: &str = "2.1";

/// Which `.fap` column layout a file uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Dialect {
    /// The standard 68 columns (visage, Xface).
    #[default]
    Standard68,
    /// Greta: 69 columns, the last a spare; FAP 1 and 2 one token each (FQ-11).
    Greta69,
}

impl Dialect {
    /// Number of mask columns.
    pub fn columns(self) -> usize {
        match self {
            Dialect::Standard68 => NUM_FAPS,
            Dialect::Greta69 => GRETA_COLUMNS,
        }
    }

    /// Number of value tokens that mask column `col` (0-based) takes when masked.
    pub fn tokens_of_column(self, col: usize) -> usize {
        match (self, col) {
            (Dialect::Standard68, 0) => FAP1_TOKENS,
            (Dialect::Standard68, 1) => FAP2_TOKENS,
            _ => 1,
        }
    }
}

/// A `.fap` file as read.
#[derive(Clone, Debug, PartialEq)]
pub struct FapFile {
    /// Version token of the header, as written (`2.1`, `2.2`, ...).
    pub version: String,
    /// The frames.
    pub sequence: FapSequence,
    /// Column layout detected.
    pub dialect: Dialect,
    /// Frame count announced by the header (the sequence holds what was actually read).
    pub declared_frames: u64,
    /// Recoverable oddities found while reading.
    pub warnings: Vec<Warning>,
}

/// Parse a `.fap` file held in memory; `source` names it in errors.
pub fn parse_fap(text: &[u8], source: &str) -> Result<FapFile, FapFileError> {
    parse_fap_with(text, source, &ReadOptions::default())
}

/// [`parse_fap`] with explicit options.
pub fn parse_fap_with(text: &[u8], source: &str, opts: &ReadOptions) -> Result<FapFile, FapFileError> {
    let ctx = Ctx { source };
    let mut lines = text::LineStream::new(text, source, &opts.limits);
    let mut warnings = Warnings::default();
    let header = text::parse_header(&ctx, &mut lines, &mut warnings)?;
    let known = ["2.1", "2.2"];
    if !known.iter().any(|k| k.parse::<f64>().is_ok_and(|v| (v - header.version_value).abs() < 1e-6)) {
        warnings.add("version", header.line, || {
            format!("unknown FAP file version {} (expected 2.1 or 2.2); read as 2.1", header.version)
        });
    }
    let mut seq = FapSequence::new(header.name.clone(), header.frame_rate);
    let mut reader =
        FrameReader { ctx: ctx.clone(), lines, pos: header.next_line, known_widths: &[NUM_FAPS, GRETA_COLUMNS] };
    let mut dialect: Option<Dialect> = None;
    let mut index = 0usize;
    let mut last_number: Option<u32> = None;
    while !reader.at_end()? {
        reader.check_frame_limit(index, opts.limits.max_frames)?;
        let allowed: &[usize] = match dialect {
            None => &[NUM_FAPS, GRETA_COLUMNS],
            Some(Dialect::Standard68) => &[NUM_FAPS],
            Some(_) => &[GRETA_COLUMNS],
        };
        let raw = reader.read_frame(index, allowed, |mask| {
            let d = if mask.len() == GRETA_COLUMNS { Dialect::Greta69 } else { Dialect::Standard68 };
            mask.iter().enumerate().filter(|(_, &m)| m).map(|(c, _)| d.tokens_of_column(c)).sum()
        })?;
        let d = if raw.mask.len() == GRETA_COLUMNS { Dialect::Greta69 } else { Dialect::Standard68 };
        dialect.get_or_insert(d);
        let number = text::ordered_frame_number(&ctx, &raw.number, index, &mut last_number, opts, &mut warnings)?;
        let mut frame = FapFrame::new(number);
        let mut vals = raw.values.iter();
        let mut next = |what: &str, lo: i64, hi: i64, w: &mut Warnings| -> Result<i64, FapFileError> {
            let tok = vals.next().ok_or_else(|| ctx.line(raw.mask_line, Some(index), "value line too short"))?;
            text::parse_int(&ctx, tok, Some(index), what, lo, hi, opts, w)
        };
        for (col, &m) in raw.mask.iter().enumerate() {
            if !m {
                continue;
            }
            let w = &mut warnings;
            match (d, col) {
                (Dialect::Standard68, 0) => {
                    frame.viseme = VisemeParams {
                        select1: next("viseme_select1", 0, 14, w)? as u8,
                        select2: next("viseme_select2", 0, 14, w)? as u8,
                        blend: next("viseme_blend", 0, 63, w)? as u8,
                        def: next("viseme_def", 0, 1, w)? == 1,
                    };
                    frame.mask[0] = true;
                }
                (Dialect::Standard68, 1) => {
                    frame.expression = ExpressionParams {
                        select1: next("expression_select1", 0, 6, w)? as u8,
                        intensity1: next("expression_intensity1", 0, 63, w)? as u8,
                        select2: next("expression_select2", 0, 6, w)? as u8,
                        intensity2: next("expression_intensity2", 0, 63, w)? as u8,
                        init_face: next("init_face", 0, 1, w)? == 1,
                        def: next("expression_def", 0, 1, w)? == 1,
                    };
                    frame.mask[1] = true;
                }
                (_, c) if c < NUM_FAPS => {
                    let what = if c < 2 { "Greta FAP 1/2 value" } else { "FAP value" };
                    let v = next(what, i64::from(i32::MIN), i64::from(i32::MAX), w)? as i32;
                    if let (Some(mk), Some(slot)) = (frame.mask.get_mut(c), frame.values.get_mut(c)) {
                        *mk = true;
                        *slot = v;
                    }
                }
                _ => {
                    let v = next("spare column value", i64::from(i32::MIN), i64::from(i32::MAX), w)?;
                    w.add("greta69", raw.mask_line, || {
                        format!("frame {index}: Greta spare column 69 is set (value {v}); dropped")
                    });
                }
            }
        }
        seq.frames.push(frame);
        index += 1;
    }
    text::check_frame_count(&header, seq.frames.len(), &mut warnings);
    Ok(FapFile {
        version: header.version,
        sequence: seq,
        dialect: dialect.unwrap_or_default(),
        declared_frames: header.frame_count,
        warnings: warnings.finish(),
    })
}

/// Read a `.fap` file from disk.
pub fn read_fap_file(path: impl AsRef<Path>) -> Result<FapFile, FapFileError> {
    read_fap_file_with(path, &ReadOptions::default())
}

/// [`read_fap_file`] with explicit options (including the size limits).
pub fn read_fap_file_with(path: impl AsRef<Path>, opts: &ReadOptions) -> Result<FapFile, FapFileError> {
    let path = path.as_ref();
    let bytes = text::read_limited(path, &opts.limits)?;
    parse_fap_with(&bytes, &path.display().to_string(), opts)
}

/// Writer options.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WriteOptions {
    /// Column layout (standard by default; FQ-11 says write standard files).
    pub dialect: Dialect,
    /// Write the frame rate as an integer (VQ-24, default: visage reads it with `%d`).
    pub integer_rate: bool,
}

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions { dialect: Dialect::Standard68, integer_rate: true }
    }
}

/// Write a sequence as a standard `.fap` file (version 2.1, integer rate).
pub fn write_fap(seq: &FapSequence) -> String {
    write_fap_with(seq, &WriteOptions::default())
}

/// [`write_fap`] with explicit options.
pub fn write_fap_with(seq: &FapSequence, opts: &WriteOptions) -> String {
    let mut out = String::with_capacity(64 + seq.frames.len() * 400);
    let _ = writeln!(
        out,
        "{WRITE_VERSION} {} {} {}",
        text::header_name(&seq.name),
        text::format_rate(seq.frame_rate, opts.integer_rate),
        seq.frames.len()
    );
    let cols = opts.dialect.columns();
    for f in &seq.frames {
        for c in 0..cols {
            if c > 0 {
                out.push(' ');
            }
            out.push(if f.mask.get(c).copied().unwrap_or(false) { '1' } else { '0' });
        }
        out.push('\n');
        let _ = write!(out, "{}", f.number);
        for (c, _) in f.mask.iter().enumerate().filter(|(_, &m)| m) {
            match (opts.dialect, c) {
                (Dialect::Standard68, 0) => {
                    let v = &f.viseme;
                    let _ = write!(out, " {} {} {} {}", v.select1, v.select2, v.blend, u8::from(v.def));
                }
                (Dialect::Standard68, 1) => {
                    let e = &f.expression;
                    let _ = write!(
                        out,
                        " {} {} {} {} {} {}",
                        e.select1,
                        e.intensity1,
                        e.select2,
                        e.intensity2,
                        u8::from(e.init_face),
                        u8::from(e.def)
                    );
                }
                _ => {
                    let _ = write!(out, " {}", f.values.get(c).copied().unwrap_or(0));
                }
            }
        }
        out.push('\n');
    }
    out
}

/// What a written file will not carry faithfully (an empty list means nothing is lost).
pub fn write_warnings(seq: &FapSequence, opts: &WriteOptions) -> Vec<Warning> {
    let mut w = Vec::new();
    if opts.integer_rate && (seq.frame_rate.fract() != 0.0 || !seq.frame_rate.is_finite()) {
        w.push(Warning {
            line: 0,
            message: format!(
                "frame rate {} is not an integer; written as {} for visage (VQ-24)",
                seq.frame_rate,
                text::format_rate(seq.frame_rate, true)
            ),
        });
    }
    if text::header_name(&seq.name) != seq.name {
        w.push(Warning {
            line: 0,
            message: format!("name {:?} written as {:?}", seq.name, text::header_name(&seq.name)),
        });
    }
    let bad_fields = |f: &FapFrame| {
        let (v, e) = (&f.viseme, &f.expression);
        (f.mask[0] && (v.select1 > 14 || v.select2 > 14 || v.blend > 63))
            || (f.mask[1] && (e.select1 > 6 || e.select2 > 6 || e.intensity1 > 63 || e.intensity2 > 63))
    };
    if opts.dialect == Dialect::Standard68 {
        if let Some(f) = seq.frames.iter().find(|f| bad_fields(f)) {
            w.push(Warning {
                line: 0,
                message: format!(
                    "frame {}: FAP 1/2 fields out of range (visemes 0-14, expressions 0-6, blend and \
                     intensities 0-63); readers will refuse the file",
                    f.number
                ),
            });
        }
    }
    if opts.dialect == Dialect::Standard68
        && seq.frames.iter().any(|f| (f.mask[0] && f.values[0] != 0) || (f.mask[1] && f.values[1] != 0))
    {
        w.push(Warning {
            line: 0,
            message: "raw Greta FAP 1/2 values are not representable in the standard dialect; the viseme and \
                      expression fields are written instead"
                .into(),
        });
    }
    w
}

/// Write a `.fap` file atomically (standard dialect, version 2.1, integer rate).
pub fn write_fap_file(path: impl AsRef<Path>, seq: &FapSequence) -> Result<(), FapFileError> {
    write_fap_file_with(path, seq, &WriteOptions::default())
}

/// [`write_fap_file`] with explicit options.
pub fn write_fap_file_with(path: impl AsRef<Path>, seq: &FapSequence, opts: &WriteOptions) -> Result<(), FapFileError> {
    crate::io::write_atomic(path.as_ref(), write_fap_with(seq, opts).as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mask_line(set: &[usize], cols: usize) -> String {
        (1..=cols).map(|n| if set.contains(&n) { "1" } else { "0" }).collect::<Vec<_>>().join(" ")
    }

    #[test]
    fn spec_example_reads_and_writes_back() {
        let m = mask_line(&[1, 3], 68);
        let src = format!("2.1 example 25 2\n{m}\n0 10 1 63 0 250\n{m}\n1 10 4 40 0 262\n");
        let f = parse_fap(src.as_bytes(), "ex.fap").unwrap();
        assert!(f.warnings.is_empty(), "{:?}", f.warnings);
        assert_eq!(f.dialect, Dialect::Standard68);
        let s = &f.sequence;
        assert_eq!((s.name.as_str(), s.frame_rate, s.frames.len()), ("example", 25.0, 2));
        assert_eq!(s.frames[1].viseme, VisemeParams { select1: 10, select2: 4, blend: 40, def: false });
        assert_eq!(s.frames[1].get(3), Some(262));
        assert_eq!(write_fap(s), src);
    }

    #[test]
    fn expression_takes_six_tokens_and_comments_and_breaks_are_ignored() {
        let m = mask_line(&[2, 68], 68);
        let (a, b) = m.split_at(40);
        let src = format!("# made by hand\n2.2 two words 30.0 1\n{a}\n# inside\n{b}\n7 1 63\n 2 10 1 0\n-5\n");
        let f = parse_fap(src.as_bytes(), "x").unwrap();
        let fr = &f.sequence.frames[0];
        assert_eq!(f.sequence.name, "two words");
        assert_eq!(fr.number, 7);
        assert_eq!(
            fr.expression,
            ExpressionParams { select1: 1, intensity1: 63, select2: 2, intensity2: 10, init_face: true, def: false }
        );
        assert_eq!(fr.get(68), Some(-5));
        let out = write_fap(&f.sequence);
        assert!(out.starts_with("2.1 two words 30 1\n"));
        assert_eq!(parse_fap(out.as_bytes(), "y").unwrap().sequence, f.sequence);
    }

    fn rule_of(e: FapFileError) -> String {
        e.syntax().map(|s| s.to_string()).unwrap_or_default()
    }

    #[test]
    fn short_mask_and_short_or_long_value_lines_are_errors() {
        let m = mask_line(&[3, 4], 68);
        let short_mask = mask_line(&[3], 67);
        let src = format!("2.1 x 25 2\n{m}\n0 1 2\n{short_mask}\n1 5\n");
        let e = rule_of(parse_fap(src.as_bytes(), "f.fap").unwrap_err());
        assert!(e.contains("f.fap:4") && e.contains("frame 1: mask") && e.contains("expected 68"), "{e}");
        let src = format!("2.1 x 25 2\n{m}\n0 1\n{m}\n1 5 6\n");
        let e = rule_of(parse_fap(src.as_bytes(), "f.fap").unwrap_err());
        assert!(e.contains("frame 0: value line has 1 values, the mask expects 2"), "{e}");
        let src = format!("2.1 x 25 1\n{m}\n0 1 2 3\n");
        let e = rule_of(parse_fap(src.as_bytes(), "f.fap").unwrap_err());
        assert!(e.contains("value line has 3 values, the mask expects 2") && e.contains("`3`"), "{e}");
        let src = format!("2.1 x 25 1\n{m}\n0 1\n");
        let e = rule_of(parse_fap(src.as_bytes(), "f.fap").unwrap_err());
        assert!(e.contains("end of file"), "{e}");
        let src = format!("2.1 x 25 1\n{m}\n0 1 2x\n");
        let e = rule_of(parse_fap(src.as_bytes(), "f.fap").unwrap_err());
        assert!(e.contains("f.fap:3:5") && e.contains("not a number"), "{e}");
        let src = format!("2.1 x 25 1\n{m}\n0 1 3000000000\n");
        assert!(rule_of(parse_fap(src.as_bytes(), "f").unwrap_err()).contains("out of range"));
        let v = mask_line(&[1], 68);
        let src = format!("2.1 x 25 1\n{v}\n0 15 0 0 0\n");
        assert!(rule_of(parse_fap(src.as_bytes(), "f").unwrap_err()).contains("viseme_select1"));
        let src = format!("2.1 x 25 2\n{m}\n{m}\n0 1 2\n");
        assert!(rule_of(parse_fap(src.as_bytes(), "f").unwrap_err()).contains("found another mask line"));
        let src = format!("2.1 x 25 1\n{}\n0\n", m.replace("1 1", "1 2"));
        assert!(rule_of(parse_fap(src.as_bytes(), "f").unwrap_err()).contains("0 or 1"));
    }

    #[test]
    fn a_value_line_of_zeros_and_ones_that_fits_exactly_is_a_value_line() {
        // FAP 1 (4 tokens) and 63 low-level FAPs: 67 values, 68 tokens with the frame number,
        // all 0/1, i.e. shaped like a mask line.
        let set: Vec<usize> = std::iter::once(1).chain(3..=65).collect();
        let m = mask_line(&set, 68);
        let zeros = vec!["0"; 68].join(" ");
        let src = format!("2.1 x 25 2\n{m}\n{zeros}\n{m}\n1 {}\n", vec!["1"; 67].join(" "));
        let f = parse_fap(src.as_bytes(), "f").unwrap();
        assert_eq!(f.sequence.frames[1].get(65), Some(1));
        assert_eq!(f.sequence.frames[1].viseme, VisemeParams { select1: 1, select2: 1, blend: 1, def: true });
    }

    #[test]
    fn floats_are_rounded_with_a_warning_or_rejected() {
        let m = mask_line(&[3, 4], 68);
        let src = format!("2.1 x 25 1\n{m}\n0 12.0 -2.5\n");
        let f = parse_fap(src.as_bytes(), "f").unwrap();
        assert_eq!((f.sequence.frames[0].get(3), f.sequence.frames[0].get(4)), (Some(12), Some(-3)));
        assert_eq!(f.warnings.len(), 1);
        let strict = ReadOptions { non_integral: NonIntegral::Reject, ..Default::default() };
        assert!(parse_fap_with(src.as_bytes(), "f", &strict).is_err());
    }

    #[test]
    fn greta_dialect_is_detected() {
        // isir/greta bin/1-Welcome_1.fap (169 bytes): FAP 1 masked with a single value.
        let src = format!("2.1 1-Welcome_1.fap 25 1\n{} \n0 0 \n", mask_line(&[1], 69));
        let f = parse_fap(src.as_bytes(), "g").unwrap();
        assert_eq!(f.dialect, Dialect::Greta69);
        assert!(f.sequence.frames[0].mask[0]);
        let src =
            format!("2.1 AU Interpolation_1134.fap 25 1\n{} \n0 626 626 133 133 \n", mask_line(&[19, 20, 21, 22], 69));
        let f = parse_fap(src.as_bytes(), "g").unwrap();
        assert_eq!(f.sequence.name, "AU Interpolation_1134.fap");
        assert_eq!(f.sequence.frames[0].get(21), Some(133));
        assert!(f.warnings.is_empty());
        let greta = write_fap_with(&f.sequence, &WriteOptions { dialect: Dialect::Greta69, ..Default::default() });
        assert_eq!(parse_fap(greta.as_bytes(), "g2").unwrap().sequence, f.sequence);
        let src = format!("2.1 g 25 1\n{}\n0 5 9\n", mask_line(&[3, 69], 69));
        let f = parse_fap(src.as_bytes(), "g").unwrap();
        assert_eq!(f.sequence.frames[0].get(3), Some(5));
        assert_eq!(f.warnings.len(), 1);
        // A later frame must keep the first frame's width.
        let src = format!("2.1 g 25 2\n{}\n0\n{}\n1\n", mask_line(&[], 69), mask_line(&[], 68));
        assert!(rule_of(parse_fap(src.as_bytes(), "g").unwrap_err()).contains("expected 69"));
    }

    #[test]
    fn count_and_version_mismatches_warn() {
        let src = format!("2.0 x 25 3\n{}\n0\n", mask_line(&[], 68));
        let f = parse_fap(src.as_bytes(), "f").unwrap();
        assert_eq!(f.warnings.len(), 2, "{:?}", f.warnings);
        assert_eq!(f.declared_frames, 3);
    }

    #[test]
    fn writer_rounds_the_rate_and_reports_it() {
        let mut s = FapSequence::new("", 29.97);
        s.frames.push(FapFrame::new(0));
        let out = write_fap(&s);
        assert!(out.starts_with("2.1 unnamed 30 1\n"), "{out}");
        assert_eq!(write_warnings(&s, &WriteOptions::default()).len(), 2);
        s.frames[0].mask[0] = true;
        s.frames[0].viseme.select1 = 15;
        assert_eq!(write_warnings(&s, &WriteOptions::default()).len(), 3);
        let float = write_fap_with(&s, &WriteOptions { integer_rate: false, ..Default::default() });
        assert!(float.starts_with("2.1 unnamed 29.97 1\n"));
    }
}
