//! Parse errors: where (file, line, column), what was expected, what was found, and who is at
//! fault (bad input, a limit reached, an unsupported construct).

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
