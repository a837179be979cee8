//! Nodes (VRML97 5.4-5.6 / vrml-face-nodes.md §2.2), the node productions of the "file"
//! section of `grammar/vrml97.ebnf`: `node-statement` (NULL, USE, DEF), `node`, the elements
//! of a node body, and the values of SFNode / MFNode and untyped fields (those may hold nodes,
//! so they need the DEF/USE state of [`Parser`]).

use std::cell::RefCell;
use std::sync::Arc;

use nom::branch::alt;
use nom::bytes::complete::tag;
use nom::combinator::{cut, map, opt, peek, value};
use nom::multi::{fold_many0, many_till};
use nom::sequence::{preceded, terminated};
use nom::Parser as _;

use super::error::{ErrorKind, Fail, Res, Why};
use super::lexer::{self, expected, identifier, keyword, punct, skip, ws};
use super::limits::{HINT_DEPTH, HINT_VALUES};
use super::nodes::{self as specs, NodeSpec};
use super::parser::{route, Parser, ProtoEntry};
use super::proto;
use super::tree::{Field, FieldType, FieldValue, Node, NodeRef, Statement, Untyped};
use super::values;

/// The words that cannot name a node type (`node-type-id = id - keyword`).
const KEYWORDS: [&str; 8] = ["DEF", "USE", "NULL", "ROUTE", "PROTO", "EXTERNPROTO", "IS", "TO"];

/// A failure that names invalid UTF-8 (passed through where other failures are renamed).
fn is_utf8_failure(e: &nom::Err<Fail<'_>>) -> bool {
    matches!(e, nom::Err::Error(Fail { why: Why::Expected(w), .. }) if w.contains("UTF-8"))
}

/// `identifier`, any failure but invalid UTF-8 renamed "expected `what`" at `i` (committed).
fn named_id<'a>(i: &'a [u8], what: &'static str) -> Res<'a, &'a str> {
    match identifier(i) {
        Err(e) if is_utf8_failure(&e) => Err(e),
        Err(_) => Err(nom::Err::Failure(Fail::expected(i, what))),
        ok => ok,
    }
}

/// `node-type-id = id - keyword ;`
fn node_type_id(i: &[u8]) -> Res<'_, &str> {
    match named_id(i, "a node type name")? {
        (_, id) if KEYWORDS.contains(&id) => Err(nom::Err::Failure(Fail::expected(i, "a node type name"))),
        ok => Ok(ok),
    }
}

/// Where a field's type comes from while a node body is read.
struct BodyCtx<'p> {
    type_name: &'p str,
    spec: Option<&'static NodeSpec>,
    proto: Option<ProtoEntry>,
}

impl<'s> Parser<'s> {
    /// `node-statement = "NULL" | "USE" ws id | [ "DEF" ws id ws ] node ;` (`sfnode`): `None`
    /// for NULL.
    pub(super) fn node_statement(&self, i: &'s [u8]) -> Res<'s, Option<NodeRef>> {
        let use_node = preceded(keyword("USE"), cut(preceded(ws, |at| self.use_target(at))));
        let def_node = |i| {
            let def = terminated(preceded(keyword("DEF"), cut(preceded(ws, identifier))), ws);
            let (i, name) = opt(def).parse(i)?;
            let (r, node) = self.defined_node(i, name)?;
            Ok((r, Some(node)))
        };
        alt((value(None, keyword("NULL")), map(use_node, Some), def_node)).parse(i)
    }

    /// The node a `USE name` names (`at`: the name).
    fn use_target(&self, at: &'s [u8]) -> Res<'s, NodeRef> {
        let (r, name) = identifier(at)?;
        if let Some(n) = self.defs.borrow().get(name) {
            return Ok((r, n.clone()));
        }
        let kind = if self.open_defs.borrow().iter().any(|d| d == name) {
            ErrorKind::Cycle { name: name.to_string() }
        } else {
            ErrorKind::UndefinedUse { name: name.to_string() }
        };
        Err(nom::Err::Failure(Fail::kind(at, kind)))
    }

    /// `node` after an optional `DEF name`: the name is open (a USE of it is a cycle) while
    /// the body is read, then defined.
    fn defined_node(&self, i: &'s [u8], def: Option<&str>) -> Res<'s, NodeRef> {
        let Some(name) = def else { return self.node(i, None) };
        self.open_defs.borrow_mut().push(name.to_string());
        let res = self.node(i, Some(name.to_string()));
        self.open_defs.borrow_mut().pop();
        let (r, node) = res?;
        self.defs.borrow_mut().insert(name.to_string(), node.clone());
        Ok((r, node))
    }

    /// `node = node-type-id { ws } "{" { ws } { node-body-element { ws } } "}" ;` Committed
    /// once the type name is read; counts against the node and depth limits; a PROTO instance
    /// outside PROTO bodies is expanded here (inside a body it is expanded when the enclosing
    /// PROTO is instantiated: its IS values are known only then).
    fn node(&self, start: &'s [u8], def: Option<String>) -> Res<'s, NodeRef> {
        let (i, type_name) = node_type_id(start)?;
        let (i, ()) = cut(preceded(ws, punct(b'{'))).parse(i)?;
        self.count_node(start)?;
        let depth = self.depth.get() + 1;
        if depth > self.limits.max_depth {
            return self.limit(start, "nesting depth", self.limits.max_depth as u64, HINT_DEPTH);
        }
        self.depth.set(depth);
        let res = self.node_body(i, type_name, def);
        self.depth.set(depth - 1);
        let (r, mut node) = res?;
        node.offset = Some(self.offset_of(start));
        let proto = node.proto.clone();
        if let (Some(p), true) = (proto, self.proto_ifaces.borrow().is_empty()) {
            let mut nodes = self.nodes.get();
            let mut budget = proto::Budget { nodes: &mut nodes, limits: self.limits };
            let expanded = proto::expand(&p, &node.fields, &mut budget, depth - 1);
            self.nodes.set(nodes);
            node.expansion = expanded.map_err(|kind| nom::Err::Failure(Fail::kind(start, kind)))?;
        }
        Ok((r, Arc::new(node)))
    }

    /// The node body after `{`, up to and including `}`.
    fn node_body(&self, i: &'s [u8], type_name: &str, def: Option<String>) -> Res<'s, Node> {
        let spec = specs::node_spec(type_name.as_bytes());
        let proto = if spec.is_none() { self.lookup_proto(type_name) } else { None };
        let mut node = Node::new(type_name);
        node.def = def;
        if let Some(ProtoEntry::Proto(p)) = &proto {
            node.proto = Some(p.clone());
        }
        let ctx = BodyCtx { type_name, spec, proto };
        let node = RefCell::new(node);
        let element = terminated(|i| self.node_body_element(i, &ctx, &node), ws);
        let (r, _) = preceded(ws, many_till(element, punct(b'}'))).parse(i)?;
        Ok((r, node.into_inner()))
    }

    /// `node-body-element = field-id ws "IS" ws id | field-id ws field-value | interface-decl
    /// | route | proto-statement ;` added to `node`; committed (the caller tried `}` first).
    fn node_body_element(&self, i: &'s [u8], ctx: &BodyCtx<'_>, node: &RefCell<Node>) -> Res<'s, ()> {
        if let (r, Some(route)) = opt(preceded(peek(keyword("ROUTE")), route)).parse(i)? {
            node.borrow_mut().statements.push(Statement::Route(route));
            return Ok((r, ()));
        }
        if let (r, Some(s)) = opt(|i| self.proto_statement(i)).parse(i)? {
            node.borrow_mut().statements.push(s);
            return Ok((r, ()));
        }
        if let (r, Some(decl)) = opt(|i| self.interface_decl(i, true)).parse(i)? {
            // A field set before its declaration was read without its type; the writer puts
            // declarations first, so accepting it would change the tree on a round trip
            // (vrml_parse fuzz finding, 2026-12-15).
            let mut n = node.borrow_mut();
            if n.fields.iter().any(|f| f.name == decl.name) {
                let what = format!("a declaration before any use of field '{}'", decl.name);
                return Err(nom::Err::Failure(Fail::expected(i, what)));
            }
            n.interface.push(decl);
            return Ok((r, ()));
        }
        let at = i;
        let (r, name) = named_id(i, "a field name or '}' closing the node")?;
        let (r, ()) = ws(r)?;
        let offset = Some(self.offset_of(r));
        if let Ok((r2, _)) = keyword("IS").parse(r) {
            let (r3, target) = preceded(ws, |i| self.is_target(i)).parse(r2)?;
            node.borrow_mut().fields.push(Field { name: name.to_string(), value: FieldValue::Is(target), offset });
            return Ok((r3, ()));
        }
        let ty = match (ctx.spec, &ctx.proto) {
            (Some(s), _) => specs::field_type(s, name.as_bytes()),
            (None, Some(p)) => match p.interface().iter().find(|d| d.name == name) {
                Some(d) => Some(d.field_type),
                None => {
                    let what = format!("a field of PROTO {}", ctx.type_name);
                    return Err(nom::Err::Failure(Fail::expected(at, what)));
                }
            },
            (None, None) => None,
        }
        .or_else(|| node.borrow().interface.iter().find(|d| d.name == name).map(|d| d.field_type));
        let (r, value) = match ty {
            Some(t) => cut(|i| self.typed_value(i, t)).parse(r)?,
            None => cut(|i| self.untyped_value(i)).parse(r)?,
        };
        node.borrow_mut().fields.push(Field { name: name.to_string(), value, offset });
        Ok((r, ()))
    }

    /// `field-value` of a known type (`sfnode = node-statement ;` for SFNode).
    pub(super) fn typed_value(&self, i: &'s [u8], ty: FieldType) -> Res<'s, FieldValue> {
        match ty {
            FieldType::SFNode => map(|i| self.node_statement(i), FieldValue::SFNode).parse(i),
            FieldType::MFNode => map(|i| self.mfnode(i), FieldValue::MFNode).parse(i),
            t => {
                let (r, v) = values::field_value(i, t, &self.limits)?;
                self.count_values(i, &v)?;
                Ok((r, v))
            }
        }
    }

    /// `mf-value` of nodes: `"[" { ws } { node-statement { ws } } "]" | node-statement ;`
    /// (NULL inside the list is tolerated and dropped: it holds no node).
    fn mfnode(&self, i: &'s [u8]) -> Res<'s, Vec<NodeRef>> {
        if i.first() != Some(&b'[') {
            return map(|i| self.node_statement(i), |n| n.into_iter().collect()).parse(i);
        }
        // Stops (recoverably) before `]`; anything else is committed.
        let element = terminated(
            |i: &'s [u8]| match i.first() {
                None => Err(nom::Err::Failure(Fail::expected(i, "a node or ']' closing the list"))),
                Some(b']') => expected(i, "a node"),
                Some(_) => cut(|i| self.node_statement(i)).parse(i),
            },
            ws,
        );
        let list = fold_many0(element, Vec::new, |mut out: Vec<NodeRef>, n| {
            out.extend(n);
            out
        });
        let (r, (out, ())) = preceded((tag(&b"["[..]), ws), (list, punct(b']'))).parse(i)?;
        Ok((r, out))
    }

    /// `untyped-value`: a field whose type is unknown, classified by its first token (see
    /// [`Untyped`]).
    fn untyped_value(&self, i: &'s [u8]) -> Res<'s, FieldValue> {
        let bracketed = i.first() == Some(&b'[');
        let body = if bracketed { lexer::skip_ws(skip(i, 1)) } else { i };
        let (r, v) = match body.first() {
            Some(b']') if bracketed => (skip(body, 1), FieldValue::Untyped(Untyped::EmptyList)),
            Some(b'"') => {
                return self.typed_value(i, if bracketed { FieldType::MFString } else { FieldType::SFString })
            }
            _ if lexer::starts_number(body) => self.untyped_numbers(body, bracketed)?,
            _ if values::sfbool(body).is_ok() => untyped_bools(body, bracketed)?,
            _ => return self.typed_value(i, if bracketed { FieldType::MFNode } else { FieldType::SFNode }),
        };
        self.count_values(i, &v)?;
        Ok((r, v))
    }

    /// `"[" { ws } number { ws number } { ws } "]" | number { ws number }` (`body`: after the
    /// bracket); numbers kept as f64.
    fn untyped_numbers(&self, body: &'s [u8], bracketed: bool) -> Res<'s, FieldValue> {
        let mut values = Vec::new();
        let mut j = body;
        loop {
            let (r, v) = alt((lexer::float64, map(lexer::int32, f64::from))).parse(j)?;
            values.push(v);
            if values.len() as u64 > self.limits.max_values {
                return self.limit(j, "values in one field", self.limits.max_values, HINT_VALUES);
            }
            let (r, ()) = ws(r)?;
            j = r;
            if bracketed {
                match j.first() {
                    Some(b']') => {
                        j = skip(j, 1);
                        break;
                    }
                    None => return expected(j, "']' closing the list"),
                    _ => {}
                }
            } else if !lexer::starts_number(j) {
                break;
            }
        }
        Ok((j, FieldValue::Untyped(Untyped::Numbers { bracketed, values })))
    }
}

/// `"[" { ws } sfbool { ws sfbool } { ws } "]" | sfbool` (`body`: after the bracket).
fn untyped_bools(body: &[u8], bracketed: bool) -> Res<'_, FieldValue> {
    let (r, values) = if bracketed {
        let (r, (values, ())) = many_till(terminated(values::sfbool, ws), punct(b']')).parse(body)?;
        (r, values)
    } else {
        map(terminated(values::sfbool, ws), |v| vec![v]).parse(body)?
    };
    Ok((r, FieldValue::Untyped(Untyped::Bools { bracketed, values })))
}
