//! Statements (VRML97 clause 5 / vrml-face-nodes.md §2.2), the "file" section of
//! `grammar/vrml97.ebnf`: the file, its header, statements, ROUTEs and the BIFS-text extras
//! (§2.4: no header, `DEF` on ROUTEs, `AT ... { }` command blocks kept verbatim). Each
//! production is a nom parser named after it; nodes are in [`super::node`], prototypes in
//! [`super::prototypes`], field values in [`super::values`], tokens in [`super::lexer`].
//!
//! [`Parser`] holds what the grammar alone cannot: DEF/USE scopes, PROTO scopes, the depth and
//! count limits. Its parsers are `&self` methods (the state sits in `Cell` / `RefCell`, never
//! borrowed across a nested parse), so they combine as closures: `alt((|i| self.a(i), ...))`.
//! Recursion happens only through nested nodes and is bounded by [`ParseLimits::max_depth`].

use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::sync::Arc;

use nom::branch::alt;
use nom::bytes::complete::{tag, take_till, take_while1};
use nom::combinator::{cut, eof, map, opt, peek, recognize, value, verify};
use nom::multi::{fold_many0, many_till};
use nom::sequence::{preceded, terminated};
use nom::Parser as _;

use super::error::{unwrap_fail, ErrorKind, VrmlError};
use super::lexer::{self, expected, expecting, identifier, keyword, punct, skip, string, ws, Fail, Res};
use super::limits::{ParseLimits, HINT_NODES, HINT_TOTAL_VALUES};
use super::tree::{ExternProtoDecl, FieldValue, InterfaceDecl, NodeRef, ProtoDecl, Route, Scene, Statement, Untyped};

/// A PROTO or EXTERNPROTO visible by name.
#[derive(Clone)]
pub(super) enum ProtoEntry {
    Proto(Arc<ProtoDecl>),
    Extern(Arc<ExternProtoDecl>),
}

impl ProtoEntry {
    pub(super) fn interface(&self) -> &[InterfaceDecl] {
        match self {
            ProtoEntry::Proto(p) => &p.interface,
            ProtoEntry::Extern(p) => &p.interface,
        }
    }
}

/// Parser state: DEF names, PROTO scopes, depth and node counters.
pub struct Parser<'s> {
    pub(super) src: &'s [u8],
    source_name: &'s str,
    pub(super) limits: ParseLimits,
    /// DEF name -> node, for the current name scope (file or PROTO body).
    pub(super) defs: RefCell<HashMap<String, NodeRef>>,
    /// DEF names whose node bodies are being parsed (a USE of one is a cycle).
    pub(super) open_defs: RefCell<Vec<String>>,
    /// PROTO name scopes, innermost last.
    pub(super) protos: RefCell<Vec<HashMap<String, ProtoEntry>>>,
    /// Interfaces of the PROTO bodies being parsed, innermost last (for `IS`).
    pub(super) proto_ifaces: RefCell<Vec<Vec<InterfaceDecl>>>,
    pub(super) depth: Cell<usize>,
    /// Nodes created so far, expansions included.
    pub(crate) nodes: Cell<u64>,
    /// Field values parsed so far, all fields together ([`ParseLimits::max_total_values`]).
    values: Cell<u64>,
}

impl<'s> Parser<'s> {
    /// A parser over `src`.
    pub fn new(src: &'s [u8], source_name: &'s str, limits: ParseLimits) -> Parser<'s> {
        Parser {
            src,
            source_name,
            limits,
            defs: RefCell::new(HashMap::new()),
            open_defs: RefCell::new(Vec::new()),
            protos: RefCell::new(vec![HashMap::new()]),
            proto_ifaces: RefCell::new(Vec::new()),
            values: Cell::new(0),
            depth: Cell::new(0),
            nodes: Cell::new(0),
        }
    }

    /// Byte offset of the remaining input `at` (a suffix of the source).
    pub(super) fn offset_of(&self, at: &[u8]) -> usize {
        self.src.len().saturating_sub(at.len())
    }

    /// Turn a parser failure into a located error.
    pub fn error(&self, e: nom::Err<Fail<'_>>) -> VrmlError {
        unwrap_fail(e).locate(self.src, self.source_name)
    }

    /// `file = [ bom ] [ header ] { ws } { statement { ws } } ;`
    pub fn scene(&self) -> Result<Scene, VrmlError> {
        let statements = many_till(terminated(|i| self.statement(i, true), ws), eof);
        let (_, (header, (statements, _))) =
            (header, preceded(ws, statements)).parse(self.src).map_err(|e| self.error(e))?;
        Ok(Scene { header, statements })
    }

    /// A limit failure (committed).
    pub(super) fn limit<T>(&self, at: &'s [u8], what: &'static str, limit: u64, hint: &'static str) -> Res<'s, T> {
        Err(nom::Err::Failure(Fail::kind(at, ErrorKind::Limit { what, limit, hint })))
    }

    /// Add the values of a parsed field to the file's total.
    pub(super) fn count_values(&self, at: &'s [u8], v: &FieldValue) -> Res<'s, ()> {
        let n = match v {
            FieldValue::MFInt32(v) => v.len(),
            FieldValue::MFFloat(v) => v.len(),
            FieldValue::MFTime(v) => v.len(),
            FieldValue::MFVec2f(v) => v.len(),
            FieldValue::MFVec3f(v) | FieldValue::MFColor(v) => v.len(),
            FieldValue::MFRotation(v) => v.len(),
            FieldValue::MFString(v) => v.len(),
            FieldValue::SFImage(img) => img.pixels.len(),
            FieldValue::Untyped(Untyped::Numbers { values, .. }) => values.len(),
            FieldValue::Untyped(Untyped::Bools { values, .. }) => values.len(),
            _ => 1,
        };
        self.values.set(self.values.get().saturating_add(n as u64));
        if self.values.get() > self.limits.max_total_values {
            return self.limit(at, "values in all fields", self.limits.max_total_values, HINT_TOTAL_VALUES);
        }
        Ok((at, ()))
    }

    /// Count one more node against [`ParseLimits::max_nodes`].
    pub(super) fn count_node(&self, at: &'s [u8]) -> Res<'s, ()> {
        self.nodes.set(self.nodes.get() + 1);
        if self.nodes.get() > self.limits.max_nodes {
            return self.limit(at, "nodes", self.limits.max_nodes, HINT_NODES);
        }
        Ok((at, ()))
    }

    /// `statement = proto-statement | route | node-statement | bt-command ;` (bt-command at
    /// the top level only). `NULL` is no statement.
    pub(super) fn statement(&self, i: &'s [u8], top: bool) -> Res<'s, Statement> {
        let bt = |i| if top { map(bt_command, Statement::BtCommand).parse(i) } else { expected(i, "a statement") };
        let node = |i| match self.node_statement(i)? {
            (r, Some(n)) => Ok((r, Statement::Node(n))),
            (_, None) => Err(nom::Err::Failure(Fail::expected(i, "a node, ROUTE, PROTO or EXTERNPROTO"))),
        };
        alt((|i| self.proto_statement(i), map(route, Statement::Route), bt, node)).parse(i)
    }
}

/// `route = [ "DEF" ws id ws ] "ROUTE" ws id "." id ws "TO" ws id "." id ;` (DEF: BIFS-text).
/// Committed after `ROUTE`.
pub(super) fn route(i: &[u8]) -> Res<'_, Route> {
    let def = terminated(preceded(keyword("DEF"), cut(preceded(ws, identifier))), ws);
    let ends = (
        preceded(ws, identifier),
        punct(b'.'),
        identifier,
        preceded(ws, keyword("TO")),
        preceded(ws, identifier),
        punct(b'.'),
        identifier,
    );
    let (i, (def, _, (from_node, (), from_field, _, to_node, (), to_field))) =
        (opt(def), keyword("ROUTE"), cut(ends)).parse(i)?;
    let route = Route {
        def: def.map(str::to_string),
        from_node: from_node.into(),
        from_field: from_field.into(),
        to_node: to_node.into(),
        to_field: to_field.into(),
    };
    Ok((i, route))
}

/// `header = ( "#VRML V2.0" | "#X3D V3." ) { any-but-eol } ;` after `[ bom ]`, kept verbatim;
/// any other `#VRML` version is refused; a file without a header (BIFS-text) is fine.
fn header(i: &[u8]) -> Res<'_, Option<String>> {
    let (i, _) = opt(tag(&b"\xEF\xBB\xBF"[..])).parse(i)?;
    let start = alt((tag::<_, _, Fail>(&b"#VRML"[..]), tag(&b"#X3D"[..])));
    let Ok((rest, line)) = recognize((start, take_till(|b| b == b'\n' || b == b'\r'))).parse(i) else {
        return Ok((i, None));
    };
    if !(line.starts_with(b"#VRML V2.0") || line.starts_with(b"#X3D V3.")) {
        return expected(i, "'#VRML V2.0 utf8' (VRML97; VRML 1.0 is not supported)");
    }
    match std::str::from_utf8(line) {
        Ok(s) => Ok((rest, Some(s.trim_end().to_string()))),
        Err(e) => expected(skip(i, e.valid_up_to()), "a valid UTF-8 header line"),
    }
}

/// `bt-command = [ "RAP" ws ] "AT" ws [ "D" ] number { any-but-brace } "{" balanced "}" ;`
/// a BIFS-text timed command block (`[RAP] AT [D]<time> [IN <id>] { ... }`), kept verbatim.
/// Committed once `AT` and a number start it.
fn bt_command(i: &[u8]) -> Res<'_, String> {
    let time =
        peek((
            ws,
            opt(tag(&b"D"[..])),
            |i| {
                if lexer::starts_number(i) {
                    Ok((i, ()))
                } else {
                    expected(i, "a number")
                }
            },
        ));
    let open = expecting("'{' opening the AT command block", (take_till(|b| b == b'{'), punct(b'{')));
    let close = expecting("'}' closing the AT command block", punct(b'}'));
    let (r, text) =
        recognize((opt((keyword("RAP"), ws)), keyword("AT"), time, cut((open, balanced, close)))).parse(i)?;
    Ok((r, String::from_utf8_lossy(text).into_owned()))
}

/// `balanced = { any-but-brace-or-quote | string | comment | "{" balanced "}" } ;` scanned
/// with a depth counter instead of recursion (a hostile file of braces cannot overflow the
/// stack); stops before the `}` that closes the block.
fn balanced(i: &[u8]) -> Res<'_, ()> {
    let depth = Cell::new(0usize);
    let item = alt((
        value((), take_while1(|b| !matches!(b, b'{' | b'}' | b'"' | b'#'))),
        value((), preceded(peek(tag(&b"\""[..])), cut(string))),
        value((), (tag(&b"#"[..]), take_till(|b| b == b'\n'))),
        map(tag(&b"{"[..]), |_| depth.set(depth.get() + 1)),
        map(verify(tag(&b"}"[..]), |_: &[u8]| depth.get() > 0), |_| depth.set(depth.get() - 1)),
    ));
    let mut scan = fold_many0(item, || (), |(), ()| ());
    scan.parse(i)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vrml::lexer::head;

    #[test]
    fn bt_blocks_nest_and_skip_strings_and_comments() {
        let (r, t) = bt_command(b"AT 0 { a { \"}\" # }\n } } rest").unwrap();
        assert_eq!(t, "AT 0 { a { \"}\" # }\n } }");
        assert_eq!(r, b" rest");
        assert!(bt_command(b"AT x { }").is_err());
        assert!(matches!(bt_command(b"AT 1 { {"), Err(nom::Err::Failure(_))));
        assert_eq!(head(b"abc", 2), b"ab");
    }

    #[test]
    fn routes() {
        let (_, r) = route(b"DEF R ROUTE A.b TO C.d").unwrap();
        assert_eq!((r.def.as_deref(), r.from_node.as_str(), r.to_field.as_str()), (Some("R"), "A", "d"));
        assert!(matches!(route(b"ROUTE A.b C.d"), Err(nom::Err::Failure(_))));
        assert!(matches!(route(b"DEF X Group {}"), Err(nom::Err::Error(_))));
    }
}
