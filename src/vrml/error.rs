//! Parse errors: where (file, line, column), what was expected, what was found, and who is at
//! fault (bad input, a limit reached, an unsupported construct); and [`Fail`], the error type
//! of the crate's nom parsers (it implements [`nom::error::ParseError`]).

use std::borrow::Cow;
use std::fmt;

use super::lexer::head;

/// What went wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The input breaks the VRML97 grammar.
    Syntax {
        /// What the grammar allows here.
        expected: String,
        /// What the input has.
        found: String,
    },
    /// A value is well-formed but not acceptable (integer overflow, float out of range,
    /// wrong SFImage pixel count, ...).
    Value {
        /// The rule broken.
        message: String,
    },
    /// `USE name` without an earlier `DEF name`.
    UndefinedUse {
        /// The name.
        name: String,
    },
    /// `USE name` inside the node `DEF name` itself (a node would contain itself).
    Cycle {
        /// The name.
        name: String,
    },
    /// `IS` outside a PROTO body or naming a field the PROTO does not declare.
    BadIs {
        /// Explanation.
        message: String,
    },
    /// A configured [`crate::vrml::ParseLimits`] bound was reached.
    Limit {
        /// What is limited ("nesting depth", "expanded nodes", ...).
        what: &'static str,
        /// The bound.
        limit: u64,
        /// How to raise it.
        hint: &'static str,
    },
}

/// A VRML parse error with its location.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct VrmlError {
    /// Source name given to the parser (usually the file path).
    pub source_name: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column (in bytes).
    pub column: usize,
    /// Byte offset.
    pub offset: usize,
    /// What went wrong.
    pub kind: ErrorKind,
}

impl VrmlError {
    /// Whether the error is a limit being reached (not an input fault as such).
    pub fn is_limit(&self) -> bool {
        matches!(self.kind, ErrorKind::Limit { .. })
    }
}

impl fmt::Display for VrmlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}: ", self.source_name, self.line, self.column)?;
        match &self.kind {
            ErrorKind::Syntax { expected, found } => write!(f, "syntax error: expected {expected}, found {found}"),
            ErrorKind::Value { message } => write!(f, "invalid value: {message}"),
            ErrorKind::UndefinedUse { name } => write!(f, "USE {name}: no node was DEF'd with this name before"),
            ErrorKind::Cycle { name } => {
                write!(f, "USE {name} inside the node DEF {name} itself: a node cannot contain itself")
            }
            ErrorKind::BadIs { message } => write!(f, "IS: {message}"),
            ErrorKind::Limit { what, limit, hint } => write!(f, "limit reached: {what} {limit} (raise with {hint})"),
        }
    }
}

/// Line and column (1-based) of byte `offset` in `src`.
pub fn line_col(src: &[u8], offset: usize) -> (usize, usize) {
    let upto = src.get(..offset.min(src.len())).unwrap_or(src);
    let line = 1 + upto.iter().filter(|&&b| b == b'\n').count();
    let col = 1 + upto.iter().rev().take_while(|&&b| b != b'\n').count();
    (line, col)
}

/// A short human description of the input at `rest` (for "found ...").
pub fn describe(rest: &[u8]) -> String {
    let Some(&b) = rest.first() else { return "end of file".into() };
    if b >= 0x80 {
        if let Err(e) = std::str::from_utf8(head(rest, rest.len().min(4))) {
            if e.valid_up_to() == 0 {
                return format!("invalid UTF-8 byte 0x{b:02X}");
            }
        }
    }
    if b < 0x20 && !matches!(b, b'\n' | b'\r' | b'\t') {
        return format!("control byte 0x{b:02X}");
    }
    let end = rest.iter().position(|&c| c.is_ascii_whitespace() || c == b',').unwrap_or(rest.len()).clamp(1, 24);
    let tok = String::from_utf8_lossy(head(rest, end));
    format!("'{tok}'")
}

/// What a nom parser of `src/vrml` reports: where (the rest of the input) and why. A syntax
/// failure keeps only what was expected; what was found is described from `at` when the
/// failure becomes a [`VrmlError`], so failing alternatives cost no allocation.
#[derive(Debug)]
pub struct Fail<'a> {
    /// Input at the failure point.
    pub at: &'a [u8],
    /// Why.
    pub why: Why,
}

/// The reason of a [`Fail`].
#[derive(Debug)]
pub enum Why {
    /// The grammar wants this here ("a number", "'{'", ...).
    Expected(Cow<'static, str>),
    /// Any other error (value, limit, DEF/USE, IS).
    Kind(ErrorKind),
    /// A bare nom primitive failed (never reaches a user: see `Fail::from_error_kind`).
    Nom(nom::error::ErrorKind),
}

/// Result of the crate's nom parsers: `nom::IResult` with [`Fail`] as the error. Lexical and
/// value parsers fail with `nom::Err::Error` (an alternative may follow); productions that are
/// committed after their first token wrap the rest in `nom::combinator::cut`.
pub type Res<'a, T> = nom::IResult<&'a [u8], T, Fail<'a>>;

impl<'a> Fail<'a> {
    /// A syntax failure at `at`.
    pub fn expected(at: &'a [u8], what: impl Into<Cow<'static, str>>) -> Fail<'a> {
        Fail { at, why: Why::Expected(what.into()) }
    }

    /// Any other failure at `at`.
    pub fn kind(at: &'a [u8], kind: ErrorKind) -> Fail<'a> {
        Fail { at, why: Why::Kind(kind) }
    }

    /// The located error, `at` being a suffix of `src`.
    pub fn locate(self, src: &[u8], source_name: &str) -> VrmlError {
        let offset = src.len().saturating_sub(self.at.len());
        let (line, column) = line_col(src, offset);
        let kind = match self.why {
            Why::Expected(what) => ErrorKind::Syntax { expected: what.into_owned(), found: describe(self.at) },
            Why::Kind(k) => k,
            Why::Nom(k) => ErrorKind::Syntax { expected: k.description().to_string(), found: describe(self.at) },
        };
        VrmlError { source_name: source_name.to_string(), line, column, offset, kind }
    }
}

/// A syntax failure at `at` (recoverable: `nom::Err::Error`).
pub fn expected<'a, T>(at: &'a [u8], what: impl Into<Cow<'static, str>>) -> Res<'a, T> {
    Err(nom::Err::Error(Fail::expected(at, what)))
}

/// A value failure at `at`.
pub fn bad_value<T>(at: &[u8], message: String) -> Res<'_, T> {
    Err(nom::Err::Error(Fail::kind(at, ErrorKind::Value { message })))
}

/// The failure inside a nom error (`Incomplete` cannot occur: every parser is `complete`).
pub fn unwrap_fail(e: nom::Err<Fail<'_>>) -> Fail<'_> {
    match e {
        nom::Err::Error(f) | nom::Err::Failure(f) => f,
        nom::Err::Incomplete(_) => Fail::expected(&[], "more input"),
    }
}

impl<'a> nom::error::ParseError<&'a [u8]> for Fail<'a> {
    /// A nom primitive failed: name it (the crate's parsers wrap primitives in
    /// [`super::lexer::expecting`], so this text is replaced before it reaches a user).
    fn from_error_kind(at: &'a [u8], kind: nom::error::ErrorKind) -> Self {
        Fail { at, why: Why::Nom(kind) }
    }

    /// Keep the innermost failure: it names the rule actually broken.
    fn append(_: &'a [u8], _: nom::error::ErrorKind, other: Self) -> Self {
        other
    }
}
