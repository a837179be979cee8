//! The ASCII BAP file (`.bap`): reader and writer.
//!
//! Format (`shared/spec/bitstream.md` §8.3): as `.fap` (§8.1): `#` comment lines, a header
//! `version name frame_rate frame_count`, then per frame a mask line and a value line (the
//! frame number, then one integer per masked BAP in BAP-number order).
//!
//! Reader policy (VQ-33): version 3.2 (±0.01, as visage compares it) has 296 mask columns;
//! 3.1 has 186 (the extension BAPs 187-296 stay unmasked); any other version is read like visage
//! with 186 columns and a warning, unless [`ReadOptions::force_296_columns`] is set. The frame
//! rate may be an integer or a float. Line structure, value and error rules are those of the
//! `.fap` reader (`crate::fap::file`): a value line shorter or longer than its mask is an error
//! naming the frame; non-integral values follow [`NonIntegral`]; values must fit an `i32`.
//!
//! Writer: version 3.2, 296 columns, integer frame rate, values in BAP-number order, one space
//! between entries, LF line ends: the layout of `tests/vectors/fba/bap/*.recon.bap`.

use std::fmt::Write as _;
use std::path::Path;

use super::frame::{BapFrame, BapSequence};
use super::tables::{NUM_BAPS, NUM_BAPS_V31};
use crate::fap::text::{self, Ctx, FrameReader, Warnings};
pub use crate::fap::text::{NonIntegral, ParamFileError, ReadLimits, ReadOptions, SyntaxError, Warning};

/// Error type of the `.bap` reader and writer.
pub type BapFileError = ParamFileError;

/// Version the writer puts in the header.
pub const WRITE_VERSION: &str = "3.2";

/// A `.bap` file as read.
#[derive(Clone, Debug, PartialEq)]
pub struct BapFile {
    /// Version token of the header, as written.
    pub version: String,
    /// Mask columns the file was read with (296 or 186).
    pub columns: usize,
    /// The frames (always 296 entries per frame).
    pub sequence: BapSequence,
    /// Frame count announced by the header.
    pub declared_frames: u64,
    /// Recoverable oddities found while reading.
    pub warnings: Vec<Warning>,
}

/// Parse a `.bap` file held in memory; `source` names it in errors.
pub fn parse_bap(text: &[u8], source: &str) -> Result<BapFile, BapFileError> {
    parse_bap_with(text, source, &ReadOptions::default())
}

/// [`parse_bap`] with explicit options.
pub fn parse_bap_with(text: &[u8], source: &str, opts: &ReadOptions) -> Result<BapFile, BapFileError> {
    let ctx = Ctx { source };
    let mut lines = text::LineStream::new(text, source, &opts.limits);
    let mut warnings = Warnings::default();
    let header = text::parse_header(&ctx, &mut lines, &mut warnings)?;
    let v = header.version_value;
    let is_32 = (v - 3.2).abs() <= 0.01;
    let is_31 = (v - 3.1).abs() <= 0.01;
    let columns = if is_32 || opts.force_296_columns { NUM_BAPS } else { NUM_BAPS_V31 };
    if !is_32 && !is_31 {
        warnings.add("version", header.line, || {
            format!("unknown BAP file version {} (expected 3.1 or 3.2); read with {columns} columns", header.version)
        });
    }
    let mut seq = BapSequence::new(header.name.clone(), header.frame_rate);
    let mut reader =
        FrameReader { ctx: ctx.clone(), lines, pos: header.next_line, known_widths: &[NUM_BAPS_V31, NUM_BAPS] };
    let allowed = [columns];
    let mut index = 0usize;
    let mut last_number: Option<u32> = None;
    while !reader.at_end()? {
        reader.check_frame_limit(index, opts.limits.max_frames)?;
        let raw = reader
            .read_frame(index, &allowed, |mask| mask.iter().filter(|&&m| m).count())
            .map_err(|e| hint_version(e, columns, &header.version))?;
        let number = text::ordered_frame_number(&ctx, &raw.number, index, &mut last_number, opts, &mut warnings)?;
        let mut frame = BapFrame::new(number);
        let mut vals = raw.values.iter();
        for (i, _) in raw.mask.iter().enumerate().filter(|(_, &m)| m) {
            let tok = vals.next().ok_or_else(|| ctx.line(raw.mask_line, Some(index), "value line too short"))?;
            let v = text::parse_int(
                &ctx,
                tok,
                Some(index),
                "BAP value",
                i64::from(i32::MIN),
                i64::from(i32::MAX),
                opts,
                &mut warnings,
            )? as i32;
            frame.set(i as u16 + 1, v);
        }
        seq.frames.push(frame);
        index += 1;
    }
    text::check_frame_count(&header, seq.frames.len(), &mut warnings);
    Ok(BapFile {
        version: header.version,
        columns,
        sequence: seq,
        declared_frames: header.frame_count,
        warnings: warnings.finish(),
    })
}

/// Add the version rule to a mask-width error, which is the usual cause of one.
fn hint_version(e: BapFileError, columns: usize, version: &str) -> BapFileError {
    match e {
        ParamFileError::Syntax(mut s) if s.rule.starts_with("mask") && s.rule.contains("expected") => {
            s.rule.push_str(&format!(
                "; version {version} means {columns} columns (3.2: 296, others: 186; see force_296_columns)"
            ));
            ParamFileError::Syntax(s)
        }
        other => other,
    }
}

/// Read a `.bap` file from disk.
pub fn read_bap_file(path: impl AsRef<Path>) -> Result<BapFile, BapFileError> {
    read_bap_file_with(path, &ReadOptions::default())
}

/// [`read_bap_file`] with explicit options (including the size limits).
pub fn read_bap_file_with(path: impl AsRef<Path>, opts: &ReadOptions) -> Result<BapFile, BapFileError> {
    let path = path.as_ref();
    let bytes = text::read_limited(path, &opts.limits)?;
    parse_bap_with(&bytes, &path.display().to_string(), opts)
}

/// Write a sequence as a version 3.2 `.bap` file (296 columns, integer frame rate).
pub fn write_bap(seq: &BapSequence) -> String {
    let mut out = String::with_capacity(64 + seq.frames.len() * 1400);
    let _ = writeln!(
        out,
        "{WRITE_VERSION} {} {} {}",
        text::header_name(&seq.name),
        text::format_rate(seq.frame_rate, true),
        seq.frames.len()
    );
    for f in &seq.frames {
        for i in 0..NUM_BAPS {
            if i > 0 {
                out.push(' ');
            }
            out.push(if f.mask.get(i).copied().unwrap_or(false) { '1' } else { '0' });
        }
        out.push('\n');
        let _ = write!(out, "{}", f.number);
        for (i, _) in f.mask.iter().enumerate().take(NUM_BAPS).filter(|(_, &m)| m) {
            let _ = write!(out, " {}", f.values.get(i).copied().unwrap_or(0));
        }
        out.push('\n');
    }
    out
}

/// What a written file will not carry faithfully (non-integral rate, unwritable name,
/// frames whose vectors are not 296 long).
pub fn write_warnings(seq: &BapSequence) -> Vec<Warning> {
    let mut w = Vec::new();
    if seq.frame_rate.fract() != 0.0 || !seq.frame_rate.is_finite() {
        w.push(Warning {
            line: 0,
            message: format!(
                "frame rate {} is not an integer; written as {}",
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
    if let Some(f) = seq.frames.iter().find(|f| !f.is_well_formed()) {
        w.push(Warning {
            line: 0,
            message: format!("frame {}: mask/value vectors are not {NUM_BAPS} long; padded or cut", f.number),
        });
    }
    w
}

/// Write a `.bap` file atomically.
pub fn write_bap_file(path: impl AsRef<Path>, seq: &BapSequence) -> Result<(), BapFileError> {
    crate::io::write_atomic(path.as_ref(), write_bap(seq).as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mask_line(set: &[usize], cols: usize) -> String {
        (1..=cols).map(|n| if set.contains(&n) { "1" } else { "0" }).collect::<Vec<_>>().join(" ")
    }

    #[test]
    fn v32_round_trip() {
        let m = mask_line(&[4, 181, 296], 296);
        let src = format!("3.2 lit a 10 2\n{m}\n0 17000 -12 5\n{m}\n1 17350 0 -5\n");
        let f = parse_bap(src.as_bytes(), "t.bap").unwrap();
        assert!(f.warnings.is_empty(), "{:?}", f.warnings);
        assert_eq!(f.columns, 296);
        assert_eq!(f.sequence.name, "lit a");
        assert_eq!(f.sequence.frames[1].get(4), Some(17350));
        assert_eq!(f.sequence.frames[1].get(296), Some(-5));
        assert_eq!(write_bap(&f.sequence), src);
    }

    #[test]
    fn v31_and_other_versions_read_186_columns() {
        let src = format!("3.1 x 25.0 1\n{}\n0 7\n", mask_line(&[186], 186));
        let f = parse_bap(src.as_bytes(), "t").unwrap();
        assert_eq!((f.columns, f.sequence.frames[0].get(186)), (186, Some(7)));
        assert!(f.warnings.is_empty());
        assert_eq!(f.sequence.frames[0].mask.len(), 296);
        let src = format!("3.0 x 25 1\n{}\n0 7\n", mask_line(&[1], 186));
        let f = parse_bap(src.as_bytes(), "t").unwrap();
        assert_eq!(f.warnings.len(), 1);
        let src = format!("3.0 x 25 1\n{}\n0 7\n", mask_line(&[1], 296));
        let e = parse_bap(src.as_bytes(), "t").unwrap_err().to_string();
        assert!(e.contains("mask has 296 entries, expected 186") && e.contains("force_296_columns"), "{e}");
        let forced = ReadOptions { force_296_columns: true, ..Default::default() };
        assert_eq!(parse_bap_with(src.as_bytes(), "t", &forced).unwrap().columns, 296);
    }

    #[test]
    fn structural_errors_name_the_frame() {
        let m = mask_line(&[1, 2], 296);
        let src = format!("3.2 x 25 2\n{m}\n0 1 2\n{m}\n1 1\n");
        let e = parse_bap(src.as_bytes(), "t.bap").unwrap_err().to_string();
        assert!(e.contains("t.bap:5") && e.contains("frame 1: value line has 1 values, the mask expects 2"), "{e}");
        let src = format!("3.2 x 25 2\n{m}\n0 1\n{m}\n1 1 2\n");
        let e = parse_bap(src.as_bytes(), "t.bap").unwrap_err().to_string();
        assert!(e.contains("frame 0") && e.contains("next mask"), "{e}");
    }
}
