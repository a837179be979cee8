//! Shared machinery of the ASCII parameter files (`.fap`, `.bap`, `.epf`): a tokenizer that
//! keeps line and column of every token, number parsing with explicit range and rounding
//! rules, and the error and warning types the readers report.
//!
//! Token rules (`shared/spec/bitstream.md` §8.1, §8.3): tokens are separated by blanks
//! (space, tab, CR, VT, FF); lines end with LF (a CR before it is a blank, so Windows files
//! read like Unix ones); a line whose first non-blank byte is `#` is a comment; empty lines are
//! ignored. The readers use line boundaries only to detect structural mistakes (a value line
//! shorter or longer than its mask), never to change the meaning of a well-formed token stream.

use std::fmt;

use crate::io::IoError;

/// Blanks between tokens.
fn is_blank(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | 0x0b | 0x0c)
}

/// One token with its position (1-based line and column, in bytes).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Token<'a> {
    pub text: &'a [u8],
    pub line: usize,
    pub column: usize,
}

impl Token<'_> {
    /// The token for messages (lossy, shortened to 40 bytes).
    pub fn show(&self) -> String {
        let t = self.text.get(..self.text.len().min(40)).unwrap_or_default();
        let mut s = String::from_utf8_lossy(t).into_owned();
        if self.text.len() > 40 {
            s.push('…');
        }
        s
    }
}

/// A non-empty, non-comment line: its raw bytes (without the LF) and its tokens.
#[derive(Debug)]
pub(crate) struct Line<'a> {
    pub number: usize,
    pub raw: &'a [u8],
    pub tokens: Vec<Token<'a>>,
}

/// Tokenize one raw line (`number` is its 1-based line number).
fn tokenize(raw: &[u8], number: usize) -> Vec<Token<'_>> {
    let mut tokens = Vec::new();
    let mut pos = 0;
    while pos < raw.len() {
        while raw.get(pos).is_some_and(|&b| is_blank(b)) {
            pos += 1;
        }
        let start = pos;
        while raw.get(pos).is_some_and(|&b| !is_blank(b)) {
            pos += 1;
        }
        if pos > start {
            if let Some(t) = raw.get(start..pos) {
                tokens.push(Token { text: t, line: number, column: start + 1 });
            }
        }
    }
    tokens
}

/// The content lines of an input, split and tokenized on demand.
///
/// Only the lines between the oldest one a reader still needs ([`LineStream::release`]) and
/// the furthest one it looked at are held, so memory is bounded by one record (a mask or value
/// record spans at most a few hundred tokens) plus the output, whatever the input size. Lines
/// longer than [`ReadLimits::max_line_bytes`] are refused while they are being scanned: the
/// scan never looks further than that many bytes ahead.
///
/// Line rules: LF ends a line, CR LF too (the CR is a blank, so Windows files read like Unix
/// ones), and so does a lone CR (old Mac files), so such a file is never read as one giant line.
pub(crate) struct LineStream<'a> {
    text: &'a [u8],
    source: &'a str,
    /// Next byte to split.
    next_byte: usize,
    /// Raw lines split so far (the number of the last one).
    raw_lines: usize,
    /// Content lines `base..base + buf.len()`.
    buf: std::collections::VecDeque<Line<'a>>,
    base: usize,
    max_line_bytes: usize,
}

impl<'a> LineStream<'a> {
    pub fn new(text: &'a [u8], source: &'a str, limits: &ReadLimits) -> Self {
        LineStream {
            text,
            source,
            next_byte: 0,
            raw_lines: 0,
            buf: std::collections::VecDeque::new(),
            base: 0,
            max_line_bytes: limits.max_line_bytes,
        }
    }

    /// The next raw line (without its terminator), or `None` at the end of the input.
    fn split_next(&mut self) -> Result<Option<&'a [u8]>, ParamFileError> {
        let rest = self.text.get(self.next_byte..).unwrap_or_default();
        if rest.is_empty() {
            return Ok(None);
        }
        self.raw_lines += 1;
        let window = rest.get(..self.max_line_bytes.saturating_add(1)).unwrap_or(rest);
        let (line, used) = match window.iter().position(|&b| b == b'\n' || b == b'\r') {
            // CR LF: the CR stays in the line as a blank.
            Some(at) if window.get(at) == Some(&b'\r') && rest.get(at + 1) == Some(&b'\n') => {
                (rest.get(..at + 1).unwrap_or_default(), at + 2)
            }
            Some(at) => (rest.get(..at).unwrap_or_default(), at + 1),
            None if window.len() == rest.len() && rest.len() <= self.max_line_bytes => (rest, rest.len()),
            None => {
                return Err(ParamFileError::Limit {
                    source_name: self.source.to_string(),
                    line: self.raw_lines,
                    what: "line length in bytes",
                    limit: self.max_line_bytes as u64,
                    hint: HINT_LINE,
                })
            }
        };
        self.next_byte = self.next_byte.saturating_add(used);
        Ok(Some(line))
    }

    /// Make sure content line `i` (0-based) is buffered; `false` if the input has fewer lines.
    fn fill(&mut self, i: usize) -> Result<bool, ParamFileError> {
        while self.base + self.buf.len() <= i {
            let Some(raw) = self.split_next()? else { return Ok(false) };
            let number = self.raw_lines;
            match raw.iter().position(|&b| !is_blank(b)) {
                None => continue,
                Some(p) if raw.get(p) == Some(&b'#') => continue,
                _ => {}
            }
            self.buf.push_back(Line { number, raw, tokens: tokenize(raw, number) });
        }
        Ok(true)
    }

    /// Content line `i` (0-based), or `None` past the end. Lines already released are `None`.
    pub fn get(&mut self, i: usize) -> Result<Option<&Line<'a>>, ParamFileError> {
        if !self.fill(i)? {
            return Ok(None);
        }
        Ok(i.checked_sub(self.base).and_then(|k| self.buf.get(k)))
    }

    /// Whether the input has no content line `i`.
    pub fn past_end(&mut self, i: usize) -> Result<bool, ParamFileError> {
        Ok(!self.fill(i)?)
    }

    /// Forget the lines before `i`: the reader will not look at them again.
    pub fn release(&mut self, i: usize) {
        while self.base < i && self.buf.pop_front().is_some() {
            self.base += 1;
        }
    }

    /// Number of the last raw line split so far (at the end of the input: the last line).
    pub fn last_number(&self) -> usize {
        self.raw_lines
    }

    /// A limit error at `line`.
    pub fn limit(&self, line: usize, what: &'static str, limit: u64, hint: &'static str) -> ParamFileError {
        ParamFileError::Limit { source_name: self.source.to_string(), line, what, limit, hint }
    }
}

/// Split a whole input into content lines (tests and small inputs; the readers stream).
#[cfg(test)]
pub(crate) fn lines(text: &[u8]) -> Vec<Line<'_>> {
    let mut s = LineStream::new(text, "t", &ReadLimits { max_line_bytes: usize::MAX, ..ReadLimits::BUILT_IN });
    let mut out = Vec::new();
    let mut i = 0;
    while let Ok(true) = s.fill(i) {
        i += 1;
    }
    out.extend(s.buf.drain(..));
    out
}

/// Where a syntax error was found and which rule it breaks.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SyntaxError {
    /// File name (or another label of the input).
    pub source_name: String,
    /// 1-based line (0 when the error concerns the whole file, e.g. an empty one).
    pub line: usize,
    /// 1-based byte column (0 when not at a token).
    pub column: usize,
    /// Frame index in the file (0-based, counting frames as they appear), if inside a frame.
    pub frame: Option<usize>,
    /// The offending token, if any.
    pub token: Option<String>,
    /// The rule broken, e.g. "mask has 67 entries, expected 68".
    pub rule: String,
}

impl fmt::Display for SyntaxError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.source_name)?;
        if self.line > 0 {
            write!(f, ":{}", self.line)?;
            if self.column > 0 {
                write!(f, ":{}", self.column)?;
            }
        }
        write!(f, ": ")?;
        if let Some(fr) = self.frame {
            write!(f, "frame {fr}: ")?;
        }
        write!(f, "{}", self.rule)?;
        if let Some(t) = &self.token {
            write!(f, " (token `{t}`)")?;
        }
        Ok(())
    }
}

/// Error reading or writing an ASCII parameter file (`.fap`, `.bap`, `.epf`).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ParamFileError {
    /// The file could not be read or written.
    #[error(transparent)]
    Io(#[from] IoError),
    /// The input breaks the format (bad input: the file's fault).
    #[error("{0}")]
    Syntax(Box<SyntaxError>),
    /// The input uses a feature this implementation does not support (e.g. EPF `CDM 1`).
    #[error("{0}")]
    Unsupported(Box<SyntaxError>),
    /// A configured [`ReadLimits`] bound was reached (the file may be valid, but is larger
    /// than this reader accepts by default).
    #[error("{source_name}:{line}: limit reached: {what} {limit} (raise with {hint})")]
    Limit {
        /// File name (or another label of the input).
        source_name: String,
        /// 1-based line where the bound was crossed.
        line: usize,
        /// What is limited ("frames", "line length in bytes").
        what: &'static str,
        /// The bound.
        limit: u64,
        /// How to raise it.
        hint: &'static str,
    },
    /// The file is larger than [`ReadLimits::max_file_bytes`].
    #[error("{path}: file has {size} bytes, more than the limit of {limit} for ASCII parameter files (raise with {HINT_FILE})")]
    TooLarge {
        /// The file.
        path: String,
        /// Its size.
        size: u64,
        /// The limit.
        limit: u64,
    },
}

/// Largest `.fap` / `.bap` / `.epf` file the `read_*_file` functions load by default
/// ([`ReadLimits::max_file_bytes`]).
pub const MAX_FILE_BYTES: u64 = ReadLimits::BUILT_IN.max_file_bytes;

/// How to raise each bound (named in the limit errors).
pub(crate) const HINT_FRAMES: &str = "ReadLimits::max_frames, fba --max-param-frames";
pub(crate) const HINT_LINE: &str = "ReadLimits::max_line_bytes, fba --max-param-line";
pub(crate) const HINT_FILE: &str = "ReadLimits::max_file_bytes, fba --max-param-bytes";

/// Bounds that keep a hostile `.fap` / `.bap` / `.epf` input from exhausting memory or time.
/// Each bound, when crossed, gives a [`ParamFileError::Limit`] (or `TooLarge`) error naming
/// the field and the CLI flag that raise it.
///
/// Memory: the readers tokenize line by line and keep one record, so what a file can claim is
/// the parsed frames: about 370 bytes per FAP frame, 1.5 KiB per BAP frame and 0.3 to 5 KiB
/// per EPF frame. With the defaults a 1 GB hostile `.fap` held in memory stops after
/// 1,000,000 frames (~140 MB of input read, ~370 MB of frames); from disk it is refused by its
/// size before it is read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReadLimits {
    /// Most frames a file may have (default 1,000,000: 11 hours at 25 fps).
    pub max_frames: usize,
    /// Longest line in bytes, comments included (default 1 MiB; a 296-value BAP line of
    /// 11-character values is 3.6 KB). Bounds the tokens held for one line.
    pub max_line_bytes: usize,
    /// Largest file the `read_*_file` functions load (default 256 MiB: 1.7 million full FAP
    /// frames, 450,000 full BAP frames).
    pub max_file_bytes: u64,
}

impl ReadLimits {
    /// The built-in defaults.
    pub const BUILT_IN: ReadLimits =
        ReadLimits { max_frames: 1_000_000, max_line_bytes: 1 << 20, max_file_bytes: 256 << 20 };
}

impl Default for ReadLimits {
    /// [`ReadLimits::BUILT_IN`]. There is no process-wide setting: readers are given other
    /// bounds through [`ReadOptions::limits`] (the CLI builds them from its `--max-param-*`
    /// flags and passes them to every reader it calls).
    fn default() -> Self {
        ReadLimits::BUILT_IN
    }
}

/// Read a parameter file, refusing files above `limits.max_file_bytes`.
pub(crate) fn read_limited(path: &std::path::Path, limits: &ReadLimits) -> Result<Vec<u8>, ParamFileError> {
    let size = std::fs::metadata(path).map(|m| m.len()).map_err(|e| IoError::new(path, "cannot read", e))?;
    let limit = limits.max_file_bytes;
    if size > limit {
        return Err(ParamFileError::TooLarge { path: path.display().to_string(), size, limit });
    }
    Ok(crate::io::read_file(path)?)
}

impl ParamFileError {
    /// The syntax details, for `Syntax` and `Unsupported`.
    pub fn syntax(&self) -> Option<&SyntaxError> {
        match self {
            ParamFileError::Syntax(s) | ParamFileError::Unsupported(s) => Some(s),
            ParamFileError::Io(_) | ParamFileError::TooLarge { .. } | ParamFileError::Limit { .. } => None,
        }
    }

    /// Whether a size bound was reached (`Limit` or `TooLarge`): the input may be valid.
    pub fn is_limit(&self) -> bool {
        matches!(self, ParamFileError::Limit { .. } | ParamFileError::TooLarge { .. })
    }
}

/// A recoverable oddity in an input file (the data was read, but the user should know).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Warning {
    /// 1-based line of the first occurrence (0 for the whole file).
    pub line: usize,
    /// What was found and what the reader did about it.
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line > 0 {
            write!(f, "line {}: {}", self.line, self.message)
        } else {
            write!(f, "{}", self.message)
        }
    }
}

/// What to do with a value token like `12.5` where the format wants an integer.
///
/// The visage reader (`fscanf("%d")`) would stop at the dot and desynchronise; Xface reads
/// floats. Policy (issue 3): accept integral floats (`12.0`, `1e3`) silently, round
/// non-integral ones half away from zero with one warning per file (default), or reject them.
/// Values that do not fit an `i32` after rounding are always an error.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NonIntegral {
    /// Round half away from zero and warn (default).
    #[default]
    Round,
    /// Refuse the file.
    Reject,
}

/// Reader options shared by the `.fap` and `.bap` readers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// Treatment of non-integral value tokens.
    pub non_integral: NonIntegral,
    /// `.bap` only: read 296 columns whatever the version says (VQ-33 switch).
    pub force_296_columns: bool,
    /// Size bounds (frames, line length, file size).
    pub limits: ReadLimits,
}

/// Collects warnings, one per kind with a count, so a hostile file cannot produce millions.
#[derive(Debug, Default)]
pub(crate) struct Warnings {
    items: Vec<(&'static str, usize, String, usize)>,
}

impl Warnings {
    /// Record one occurrence of `kind` (the first message is kept).
    pub fn add(&mut self, kind: &'static str, line: usize, message: impl FnOnce() -> String) {
        if let Some(item) = self.items.iter_mut().find(|i| i.0 == kind) {
            item.3 += 1;
        } else {
            self.items.push((kind, line, message(), 1));
        }
    }

    /// The collected warnings; repeated kinds say how often they occurred.
    pub fn finish(self) -> Vec<Warning> {
        self.items
            .into_iter()
            .map(|(_, line, message, count)| {
                let message = if count > 1 { format!("{message} ({count} occurrences, first shown)") } else { message };
                Warning { line, message }
            })
            .collect()
    }
}

/// Builds errors for one input.
#[derive(Clone, Debug)]
pub(crate) struct Ctx<'s> {
    pub source: &'s str,
}

impl Ctx<'_> {
    pub fn at(&self, tok: &Token<'_>, frame: Option<usize>, rule: impl Into<String>) -> ParamFileError {
        ParamFileError::Syntax(Box::new(SyntaxError {
            source_name: self.source.to_string(),
            line: tok.line,
            column: tok.column,
            frame,
            token: Some(tok.show()),
            rule: rule.into(),
        }))
    }

    pub fn line(&self, line: usize, frame: Option<usize>, rule: impl Into<String>) -> ParamFileError {
        ParamFileError::Syntax(Box::new(SyntaxError {
            source_name: self.source.to_string(),
            line,
            column: 0,
            frame,
            token: None,
            rule: rule.into(),
        }))
    }

    pub fn unsupported(&self, tok: &Token<'_>, rule: impl Into<String>) -> ParamFileError {
        ParamFileError::Unsupported(Box::new(SyntaxError {
            source_name: self.source.to_string(),
            line: tok.line,
            column: tok.column,
            frame: None,
            token: Some(tok.show()),
            rule: rule.into(),
        }))
    }
}

/// A token as a plain decimal integer (`-12`, `+3`), if it is one.
fn as_integer(t: &[u8]) -> Option<Result<i64, ()>> {
    let digits = match t.first() {
        Some(b'-') | Some(b'+') => t.get(1..)?,
        _ => t,
    };
    if digits.is_empty() || !digits.iter().all(u8::is_ascii_digit) {
        return None;
    }
    let s = std::str::from_utf8(t).ok()?;
    Some(s.parse::<i64>().map_err(|_| ()))
}

/// A token as a finite decimal float (`12.5`, `-1e3`); `inf`/`nan` are not numbers here.
fn as_float(t: &[u8]) -> Option<f64> {
    if t.is_empty() || !t.iter().all(|b| b.is_ascii_digit() || matches!(b, b'+' | b'-' | b'.' | b'e' | b'E')) {
        return None;
    }
    let v: f64 = std::str::from_utf8(t).ok()?.parse().ok()?;
    v.is_finite().then_some(v)
}

/// Parse a value token as an integer in `lo..=hi` following `opts.non_integral`.
#[allow(clippy::too_many_arguments)] // one flat call per token; a context struct would only move the list
pub(crate) fn parse_int(
    ctx: &Ctx<'_>,
    tok: &Token<'_>,
    frame: Option<usize>,
    what: &str,
    lo: i64,
    hi: i64,
    opts: &ReadOptions,
    warnings: &mut Warnings,
) -> Result<i64, ParamFileError> {
    let v = match as_integer(tok.text) {
        Some(Ok(v)) => v,
        Some(Err(())) => return Err(ctx.at(tok, frame, format!("{what} is out of range {lo}..={hi}"))),
        None => {
            let Some(f) = as_float(tok.text) else {
                return Err(ctx.at(tok, frame, format!("{what} is not a number")));
            };
            let r = f.round();
            if r != f {
                match opts.non_integral {
                    NonIntegral::Reject => {
                        return Err(ctx.at(tok, frame, format!("{what} must be an integer")));
                    }
                    NonIntegral::Round => warnings.add("non-integral", tok.line, || {
                        format!("{what} `{}` is not an integer; rounded to {r}", tok.show())
                    }),
                }
            }
            if !(lo as f64..=hi as f64).contains(&r) {
                return Err(ctx.at(tok, frame, format!("{what} is out of range {lo}..={hi}")));
            }
            r as i64
        }
    };
    if v < lo || v > hi {
        return Err(ctx.at(tok, frame, format!("{what} is out of range {lo}..={hi}")));
    }
    Ok(v)
}

/// Parse a header number (version, frame rate) as a finite float.
pub(crate) fn parse_float(ctx: &Ctx<'_>, tok: &Token<'_>, what: &str) -> Result<f64, ParamFileError> {
    match as_integer(tok.text) {
        Some(Ok(v)) => Ok(v as f64),
        _ => as_float(tok.text).ok_or_else(|| ctx.at(tok, None, format!("{what} is not a number"))),
    }
}

/// A parsed file header `version name frame_rate frame_count`.
#[derive(Debug)]
pub(crate) struct Header {
    pub version: String,
    pub version_value: f64,
    pub name: String,
    pub frame_rate: f64,
    pub frame_count: u64,
    /// Index of the first line after the header.
    pub next_line: usize,
    pub line: usize,
}

/// Read the header. If its first line has four or more tokens, the first is the version,
/// the last two the frame rate and count and the raw text between them (trimmed) the name,
/// which may contain blanks (`bitstream.md` §8.1, Greta example). A shorter first line is
/// continued by the next lines as a token stream (version, name, rate, count), as the
/// visage and Xface readers do.
pub(crate) fn parse_header(
    ctx: &Ctx<'_>,
    lines: &mut LineStream<'_>,
    warnings: &mut Warnings,
) -> Result<Header, ParamFileError> {
    let Some(first) = lines.get(0)? else {
        return Err(ctx.line(0, None, "empty file: no header line `version name frame_rate frame_count`"));
    };
    let first_number = first.number;
    let (version_tok, name, rate_tok, count_tok, next_line) = if first.tokens.len() >= 4 {
        let n = first.tokens.len();
        let (Some(v), Some(r), Some(c), Some(name_start)) =
            (first.tokens.first(), first.tokens.get(n - 2), first.tokens.get(n - 1), first.tokens.get(1))
        else {
            return Err(ctx.line(first.number, None, "malformed header"));
        };
        let name_end = r.column - 1;
        let raw = first.raw.get(name_start.column - 1..name_end).unwrap_or_default();
        let raw = trim_blanks(raw);
        (*v, raw, *r, *c, 1)
    } else {
        let mut toks: Vec<Token<'_>> = Vec::with_capacity(4);
        let mut next = 0;
        while toks.len() < 4 {
            let Some(l) = lines.get(next)? else {
                return Err(ctx.line(
                    first_number,
                    None,
                    format!("header has {} of its 4 fields `version name frame_rate frame_count`", toks.len()),
                ));
            };
            toks.extend(l.tokens.iter().copied());
            next += 1;
        }
        if toks.len() > 4 {
            let extra = toks.get(4).copied();
            return Err(match extra {
                Some(t) => ctx.at(&t, None, "header `version name frame_rate frame_count` has extra tokens"),
                None => ctx.line(first_number, None, "malformed header"),
            });
        }
        let (Some(v), Some(nm), Some(r), Some(c)) = (toks.first(), toks.get(1), toks.get(2), toks.get(3)) else {
            return Err(ctx.line(first_number, None, "malformed header"));
        };
        (*v, nm.text, *r, *c, next)
    };
    let version_value = parse_float(ctx, &version_tok, "version")?;
    let frame_rate = parse_float(ctx, &rate_tok, "frame rate")?;
    if frame_rate < 0.0 {
        return Err(ctx.at(&rate_tok, None, "frame rate must not be negative"));
    }
    if frame_rate == 0.0 {
        warnings.add("rate0", rate_tok.line, || "frame rate 0: the rate is unknown".into());
    }
    let frame_count = match as_integer(count_tok.text) {
        Some(Ok(v)) if v >= 0 => v as u64,
        _ => return Err(ctx.at(&count_tok, None, "frame count must be a non-negative integer")),
    };
    let name = match std::str::from_utf8(name) {
        Ok(s) => s.to_string(),
        Err(_) => {
            warnings.add("name-utf8", first_number, || "name is not UTF-8; invalid bytes replaced".into());
            String::from_utf8_lossy(name).into_owned()
        }
    };
    Ok(Header {
        version: String::from_utf8_lossy(version_tok.text).into_owned(),
        version_value,
        name,
        frame_rate,
        frame_count,
        next_line,
        line: first_number,
    })
}

fn trim_blanks(raw: &[u8]) -> &[u8] {
    let start = raw.iter().position(|&b| !is_blank(b)).unwrap_or(raw.len());
    let end = raw.iter().rposition(|&b| !is_blank(b)).map_or(start, |e| e + 1);
    raw.get(start..end).unwrap_or_default()
}

/// The mask/value frame structure shared by `.fap` and `.bap` files.
pub(crate) struct FrameReader<'a> {
    pub ctx: Ctx<'a>,
    pub lines: LineStream<'a>,
    /// Next content line to read.
    pub pos: usize,
    /// Every mask width the format knows (a first mask line of one of these widths is taken
    /// as a whole mask, never continued by the next line).
    pub known_widths: &'static [usize],
}

/// One frame's raw tokens.
pub(crate) struct RawFrame<'l> {
    pub mask: Vec<bool>,
    pub mask_line: usize,
    pub number: Token<'l>,
    pub values: Vec<Token<'l>>,
}

impl<'a> FrameReader<'a> {
    /// Whether all lines are consumed.
    pub fn at_end(&mut self) -> Result<bool, ParamFileError> {
        self.lines.past_end(self.pos)
    }

    /// Refuse frame `index` (0-based) if it would be one more than `max_frames`.
    pub fn check_frame_limit(&mut self, index: usize, max_frames: usize) -> Result<(), ParamFileError> {
        if index < max_frames {
            return Ok(());
        }
        let line = self.lines.get(self.pos)?.map(|l| l.number);
        let line = line.unwrap_or_else(|| self.lines.last_number());
        Err(self.lines.limit(line, "frames", max_frames as u64, HINT_FRAMES))
    }

    /// Whether line `l` looks like a complete mask line of one of the `allowed` widths.
    fn looks_like_mask(l: &Line<'_>, allowed: &[usize]) -> bool {
        allowed.contains(&l.tokens.len()) && l.tokens.iter().all(|t| t.text == b"0" || t.text == b"1")
    }

    /// Read one mask. It starts at a line start and must end at a line end; it may span
    /// lines. `allowed` lists the acceptable widths (the first frame detects the dialect;
    /// later frames pass the detected width only).
    pub fn read_mask(&mut self, frame: usize, allowed: &[usize]) -> Result<(Vec<bool>, usize), ParamFileError> {
        let min = allowed.iter().copied().min().unwrap_or(0);
        let expected = allowed.iter().map(|w| w.to_string()).collect::<Vec<_>>().join(" or ");
        let Some(first) = self.lines.get(self.pos)? else {
            return Err(self.ctx.line(0, Some(frame), "unexpected end of file before the mask"));
        };
        let first_number = first.number;
        let first_count = first.tokens.len();
        let mut toks: Vec<Token<'a>> = Vec::new();
        let mut next = self.pos;
        if self.known_widths.contains(&first_count) {
            toks.extend(first.tokens.iter().copied());
            next += 1;
        } else {
            // Each line adds at least one token, so this looks at most `min` lines ahead.
            while toks.len() < min {
                let Some(l) = self.lines.get(next)? else { break };
                toks.extend(l.tokens.iter().copied());
                next += 1;
            }
        }
        if !allowed.contains(&toks.len()) {
            let rule = if next == self.pos + 1 {
                format!("mask has {} entries, expected {expected}", toks.len())
            } else if toks.len() < min {
                format!("mask has {} entries, expected {expected} (end of file)", toks.len())
            } else {
                let last = next.saturating_sub(1);
                let last_line = self.lines.get(last)?.map_or(0, |l| l.number);
                format!(
                    "mask on lines {first_number}-{last_line} has {} entries, expected {expected} (line {first_number} has {first_count})",
                    toks.len(),
                )
            };
            return Err(self.ctx.line(first_number, Some(frame), rule));
        }
        let mut mask = Vec::with_capacity(toks.len());
        for t in &toks {
            match t.text {
                b"0" => mask.push(false),
                b"1" => mask.push(true),
                _ => {
                    return Err(self.ctx.at(t, Some(frame), "mask entry must be 0 or 1"));
                }
            }
        }
        self.pos = next;
        self.lines.release(next);
        Ok((mask, first_number))
    }

    /// Read a value record: the frame number then `needed` value tokens. It starts at a line
    /// start and must end at a line end. A continuation line that is a complete mask line
    /// means the value line was short: an error, never a silent shift.
    pub fn read_values(
        &mut self,
        frame: usize,
        needed: usize,
        mask_widths: &[usize],
    ) -> Result<(Token<'a>, Vec<Token<'a>>), ParamFileError> {
        let Some(first) = self.lines.get(self.pos)? else {
            return Err(self.ctx.line(
                self.lines.last_number(),
                Some(frame),
                format!("value line missing: expected the frame number and {needed} values (end of file)"),
            ));
        };
        let first_number = first.number;
        // A line that is exactly a complete value record is one, even if it happens to
        // consist of 0s and 1s; otherwise a mask-like line means the value line is missing.
        if first.tokens.len() != needed + 1 && Self::looks_like_mask(first, mask_widths) {
            return Err(self.ctx.line(
                first_number,
                Some(frame),
                format!("expected the value line (frame number and {needed} values), found another mask line"),
            ));
        }
        let mut iter = first.tokens.iter().copied();
        let Some(number) = iter.next() else {
            return Err(self.ctx.line(first_number, Some(frame), "empty value line"));
        };
        let mut values: Vec<Token<'a>> = iter.collect();
        let mut next = self.pos + 1;
        // Each line adds at least one token, so this looks at most `needed` lines ahead.
        while values.len() < needed {
            let Some(l) = self.lines.get(next)? else {
                return Err(self.ctx.line(
                    first_number,
                    Some(frame),
                    format!("value line has {} values, the mask expects {needed} (end of file)", values.len()),
                ));
            };
            if l.tokens.len() != needed - values.len() && Self::looks_like_mask(l, mask_widths) {
                return Err(self.ctx.line(
                    first_number,
                    Some(frame),
                    format!(
                        "value line has {} values, the mask expects {needed} (line {} is the next mask)",
                        values.len(),
                        l.number
                    ),
                ));
            }
            values.extend(l.tokens.iter().copied());
            next += 1;
        }
        if values.len() > needed {
            let extra = values.get(needed).copied();
            let rule = format!("value line has {} values, the mask expects {needed}", values.len());
            return Err(match extra {
                Some(t) => self.ctx.at(&t, Some(frame), rule),
                None => self.ctx.line(first_number, Some(frame), rule),
            });
        }
        self.pos = next;
        self.lines.release(next);
        Ok((number, values))
    }

    /// Read a whole frame whose number of value tokens follows from the mask.
    pub fn read_frame(
        &mut self,
        frame: usize,
        allowed: &[usize],
        tokens_for: impl Fn(&[bool]) -> usize,
    ) -> Result<RawFrame<'a>, ParamFileError> {
        let (mask, mask_line) = self.read_mask(frame, allowed)?;
        let widths = [mask.len()];
        let needed = tokens_for(&mask);
        let (number, values) = self.read_values(frame, needed, &widths)?;
        Ok(RawFrame { mask, mask_line, number, values })
    }
}

/// Parse a frame number token (non-negative integer that fits a `u32`).
pub(crate) fn parse_frame_number(
    ctx: &Ctx<'_>,
    tok: &Token<'_>,
    frame: usize,
    opts: &ReadOptions,
    warnings: &mut Warnings,
) -> Result<u32, ParamFileError> {
    let v = parse_int(ctx, tok, Some(frame), "frame number", 0, i64::from(u32::MAX), opts, warnings)?;
    u32::try_from(v).map_err(|_| ctx.at(tok, Some(frame), "frame number is out of range"))
}

/// The number of frame `index` (the token after its mask) with the order rule both readers
/// share: a number that does not increase is a warning (`last` is the previous number).
pub(crate) fn ordered_frame_number(
    ctx: &Ctx<'_>,
    tok: &Token<'_>,
    index: usize,
    last: &mut Option<u32>,
    opts: &ReadOptions,
    warnings: &mut Warnings,
) -> Result<u32, ParamFileError> {
    let number = parse_frame_number(ctx, tok, index, opts, warnings)?;
    if let Some(prev) = *last {
        if number <= prev {
            warnings.add("order", tok.line, || {
                format!("frame {index}: frame number {number} does not increase (previous {prev})")
            });
        }
    }
    *last = Some(number);
    Ok(number)
}

/// The warning for a header whose frame count is not the number of frames read.
pub(crate) fn check_frame_count(header: &Header, frames: usize, warnings: &mut Warnings) {
    if frames as u64 != header.frame_count {
        warnings.add("count", header.line, || {
            format!("header announces {} frames, the file has {frames}", header.frame_count)
        });
    }
}

/// Format a frame rate for a writer: an integer (VQ-24) unless `float_rate` is set.
pub(crate) fn format_rate(rate: f64, integer: bool) -> String {
    if !rate.is_finite() {
        return "0".to_string();
    }
    // `Display` of an integral f64 has no fraction ("25"), at any magnitude.
    if integer {
        format!("{}", rate.round())
    } else {
        format!("{rate}")
    }
}

/// Make a sequence name writable on a header line: line breaks and other control
/// characters become `_`, surrounding blanks are dropped, an empty name becomes `unnamed`.
pub(crate) fn header_name(name: &str) -> String {
    let cleaned: String = name.chars().map(|c| if c.is_control() && c != '\t' { '_' } else { c }).collect();
    let t = cleaned.trim_matches(|c: char| c == ' ' || c == '\t');
    if t.is_empty() {
        "unnamed".into()
    } else {
        t.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_keep_positions_and_skip_comments() {
        let ls = lines(b"# c\n  \n 2.1 a b\r\n\t#x\n1  2\n");
        assert_eq!(lines(b"a b\rc\r\nd\r").iter().map(|l| l.number).collect::<Vec<_>>(), vec![1, 2, 3]);
        assert_eq!(ls.len(), 2);
        assert_eq!(ls[0].number, 3);
        assert_eq!(ls[0].tokens.len(), 3);
        assert_eq!(ls[0].tokens[1].column, 6);
        assert_eq!(ls[1].number, 5);
        assert_eq!(ls[1].tokens[1].text, b"2");
    }

    #[test]
    fn numbers_follow_the_policy() {
        let ctx = Ctx { source: "t" };
        let mut w = Warnings::default();
        let opts = ReadOptions::default();
        let tok = |s: &'static str| Token { text: s.as_bytes(), line: 1, column: 1 };
        assert_eq!(parse_int(&ctx, &tok("-12"), None, "v", -100, 100, &opts, &mut w).unwrap(), -12);
        assert_eq!(parse_int(&ctx, &tok("12.0"), None, "v", -100, 100, &opts, &mut w).unwrap(), 12);
        assert!(w.items.is_empty());
        assert_eq!(parse_int(&ctx, &tok("-2.5"), None, "v", -100, 100, &opts, &mut w).unwrap(), -3);
        assert_eq!(w.items.len(), 1);
        let reject = ReadOptions { non_integral: NonIntegral::Reject, ..opts };
        assert!(parse_int(&ctx, &tok("2.5"), None, "v", -100, 100, &reject, &mut w).is_err());
        assert!(parse_int(&ctx, &tok("101"), None, "v", -100, 100, &opts, &mut w).is_err());
        assert!(parse_int(&ctx, &tok("99999999999999999999999"), None, "v", -100, 100, &opts, &mut w).is_err());
        assert!(parse_int(&ctx, &tok("1e300"), None, "v", -100, 100, &opts, &mut w).is_err());
        assert!(parse_int(&ctx, &tok("nan"), None, "v", -100, 100, &opts, &mut w).is_err());
        assert!(parse_int(&ctx, &tok("inf"), None, "v", -100, 100, &opts, &mut w).is_err());
        assert!(parse_int(&ctx, &tok("-"), None, "v", -100, 100, &opts, &mut w).is_err());
    }

    fn hdr(b: &[u8]) -> Result<Header, ParamFileError> {
        parse_header(
            &Ctx { source: "t" },
            &mut LineStream::new(b, "t", &ReadLimits::BUILT_IN),
            &mut Warnings::default(),
        )
    }

    #[test]
    fn header_names_may_contain_spaces() {
        let h = hdr(b"2.1 AU Interpolation_1134.fap 25 1\n").unwrap();
        assert_eq!(h.name, "AU Interpolation_1134.fap");
        assert_eq!((h.frame_rate, h.frame_count), (25.0, 1));
        let h = hdr(b"2.2 x\n25.5\n3\n").unwrap();
        assert_eq!((h.name.as_str(), h.frame_rate, h.frame_count, h.next_line), ("x", 25.5, 3, 3));
        assert!(hdr(b"2.1 x 25\n").is_err());
        assert!(hdr(b"").is_err());
        assert!(hdr(b"2.1 x -25 3\n").is_err());
        assert!(hdr(b"2.1 x 25 3.5\n").is_err());
    }

    #[test]
    fn long_lines_stop_at_the_cap_without_scanning_further() {
        let limits = ReadLimits { max_line_bytes: 8, ..ReadLimits::BUILT_IN };
        // Exactly 8 bytes (with LF, CR LF, or at the end) is fine; 9 is not.
        for ok in [&b"12345678\nx"[..], b"12345678\r\nx", b"12345678"] {
            let mut s = LineStream::new(ok, "t", &limits);
            assert!(s.get(0).unwrap().is_some(), "{ok:?}");
        }
        for bad in [&b"123456789\n"[..], b"123456789", b"a\n123456789 1 2 3"] {
            let mut s = LineStream::new(bad, "t", &limits);
            let e = (0..3).find_map(|i| s.get(i).err()).unwrap();
            assert!(e.is_limit(), "{bad:?}: {e}");
            assert!(e.to_string().contains("line length in bytes 8 (raise with ReadLimits::max_line_bytes"), "{e}");
        }
    }

    #[test]
    fn released_lines_are_dropped() {
        let text = b"a\nb\n\n# c\nd\n";
        let mut s = LineStream::new(text, "t", &ReadLimits::BUILT_IN);
        assert_eq!(s.get(2).unwrap().map(|l| l.number), Some(5));
        s.release(2);
        assert!(s.get(0).unwrap().is_none());
        assert_eq!(s.buf.len(), 1);
        assert!(s.past_end(3).unwrap());
        assert_eq!(s.last_number(), 5);
    }
}
