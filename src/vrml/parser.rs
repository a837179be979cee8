//! Statements and nodes (VRML97 clause 5 / vrml-face-nodes.md §2.2): DEF/USE, ROUTE, PROTO,
//! EXTERNPROTO, node bodies with typed fields, Script interfaces, `IS`, and BIFS-text extras
//! (§2.4: no header, `DEF` on ROUTEs, `AT ... { }` command blocks kept verbatim).
//!
//! Recursion happens only through nested nodes and is bounded by [`ParseLimits::max_depth`].

use std::collections::HashMap;
use std::sync::Arc;

use super::error::unwrap_fail;
use super::error::{ErrorKind, VrmlError};
use super::lexer::{
    self, at_keyword as keyword, expected, head, identifier, punct, skip, skip_ws as ws, string, Fail, Res,
};
use super::limits::{ParseLimits, HINT_DEPTH, HINT_NODES, HINT_TOTAL_VALUES};
use super::nodes;
use super::proto;
use super::tree::{
    Access, ExternProtoDecl, Field, FieldType, FieldValue, InterfaceDecl, Node, NodeRef, ProtoDecl, Route, Scene,
    Statement, Untyped,
};
use super::values;

/// A PROTO or EXTERNPROTO visible by name.
#[derive(Clone)]
enum ProtoEntry {
    Proto(Arc<ProtoDecl>),
    Extern(Arc<ExternProtoDecl>),
}

impl ProtoEntry {
    fn interface(&self) -> &[InterfaceDecl] {
        match self {
            ProtoEntry::Proto(p) => &p.interface,
            ProtoEntry::Extern(p) => &p.interface,
        }
    }
}

/// Parser state: DEF names, PROTO scopes, depth and node counters.
pub struct Parser<'s> {
    src: &'s [u8],
    source_name: &'s str,
    limits: ParseLimits,
    /// DEF name -> node, for the current name scope (file or PROTO body).
    defs: HashMap<String, NodeRef>,
    /// DEF names whose node bodies are being parsed (a USE of one is a cycle).
    open_defs: Vec<String>,
    /// PROTO name scopes, innermost last.
    protos: Vec<HashMap<String, ProtoEntry>>,
    /// Interfaces of the PROTO bodies being parsed, innermost last (for `IS`).
    proto_ifaces: Vec<Vec<InterfaceDecl>>,
    depth: usize,
    /// Nodes created so far, expansions included.
    pub(crate) nodes: u64,
    /// Field values parsed so far, all fields together ([`ParseLimits::max_total_values`]).
    values: u64,
}

/// Whether an X3D or VRML access keyword starts here.
fn access_keyword(i: &[u8]) -> Option<(&[u8], Access)> {
    const KW: [(&str, Access); 8] = [
        ("exposedField", Access::ExposedField),
        ("field", Access::Field),
        ("eventIn", Access::EventIn),
        ("eventOut", Access::EventOut),
        ("inputOutput", Access::ExposedField),
        ("initializeOnly", Access::Field),
        ("inputOnly", Access::EventIn),
        ("outputOnly", Access::EventOut),
    ];
    KW.iter().find_map(|(kw, a)| keyword(i, kw).map(|r| (r, *a)))
}

impl<'s> Parser<'s> {
    /// A parser over `src`.
    pub fn new(src: &'s [u8], source_name: &'s str, limits: ParseLimits) -> Parser<'s> {
        Parser {
            src,
            source_name,
            limits,
            defs: HashMap::new(),
            open_defs: Vec::new(),
            protos: vec![HashMap::new()],
            proto_ifaces: Vec::new(),
            values: 0,
            depth: 0,
            nodes: 0,
        }
    }

    /// Byte offset of the remaining input `at` (a suffix of the source).
    fn offset_of(&self, at: &[u8]) -> usize {
        self.src.len().saturating_sub(at.len())
    }

    /// Turn a scanner failure into a located error.
    pub fn error(&self, fail: nom::Err<Fail<'_>>) -> VrmlError {
        unwrap_fail(fail).locate(self.src, self.source_name)
    }

    /// Parse the whole file.
    pub fn scene(&mut self) -> Result<Scene, VrmlError> {
        let (i, header) = header(self.src).map_err(|f| self.error(f))?;
        let mut statements = Vec::new();
        let mut i = ws(i);
        while !i.is_empty() {
            let (r, s) = self.statement(i, true).map_err(|f| self.error(f))?;
            statements.push(s);
            i = ws(r);
        }
        Ok(Scene { header, statements })
    }

    fn limit<'a>(&self, at: &'a [u8], what: &'static str, limit: u64, hint: &'static str) -> Fail<'a> {
        Fail::kind(at, ErrorKind::Limit { what, limit, hint })
    }

    /// Add the values of a parsed field to the file's total.
    fn count_values<'a>(&mut self, at: &'a [u8], v: &FieldValue) -> Result<(), nom::Err<Fail<'a>>> {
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
        self.values = self.values.saturating_add(n as u64);
        if self.values > self.limits.max_total_values {
            return Err(nom::Err::Error(self.limit(
                at,
                "values in all fields",
                self.limits.max_total_values,
                HINT_TOTAL_VALUES,
            )));
        }
        Ok(())
    }

    fn count_node<'a>(&mut self, at: &'a [u8]) -> Result<(), nom::Err<Fail<'a>>> {
        self.nodes += 1;
        if self.nodes > self.limits.max_nodes {
            return Err(nom::Err::Error(self.limit(at, "nodes", self.limits.max_nodes, HINT_NODES)));
        }
        Ok(())
    }

    /// One statement: node, ROUTE, PROTO, EXTERNPROTO (or a BT command at top level).
    fn statement<'a>(&mut self, i: &'a [u8], top: bool) -> Res<'a, Statement> {
        if let Some(r) = keyword(i, "PROTO") {
            let (r, p) = self.proto_decl(ws(r))?;
            return Ok((r, Statement::Proto(p)));
        }
        if let Some(r) = keyword(i, "EXTERNPROTO") {
            let (r, p) = self.externproto_decl(ws(r))?;
            return Ok((r, Statement::ExternProto(p)));
        }
        if let Some(r) = keyword(i, "ROUTE") {
            let (r, route) = route(ws(r), None)?;
            return Ok((r, Statement::Route(route)));
        }
        if top {
            if let Some(r) = bt_command(i)? {
                let text = String::from_utf8_lossy(head(i, i.len() - r.len())).into_owned();
                return Ok((r, Statement::BtCommand(text)));
            }
        }
        if let Some(r) = keyword(i, "DEF") {
            let (r2, name) = identifier(ws(r))?;
            if let Some(r3) = keyword(ws(r2), "ROUTE") {
                // BIFS-text: DEF'd ROUTE (§2.4).
                let (r4, route) = route(ws(r3), Some(name.to_string()))?;
                return Ok((r4, Statement::Route(route)));
            }
        }
        let (r, n) = self.sfnode(i)?;
        match n {
            Some(n) => Ok((r, Statement::Node(n))),
            None => expected(i, "a node, ROUTE, PROTO or EXTERNPROTO"),
        }
    }

    /// `NULL`, `USE name`, or `[DEF name] Type { ... }`.
    fn sfnode<'a>(&mut self, i: &'a [u8]) -> Res<'a, Option<NodeRef>> {
        if let Some(r) = keyword(i, "NULL") {
            return Ok((r, None));
        }
        if let Some(r) = keyword(i, "USE") {
            let at = ws(r);
            let (r, name) = identifier(at)?;
            return match self.defs.get(name) {
                Some(n) => Ok((r, Some(n.clone()))),
                None if self.open_defs.iter().any(|d| d == name) => {
                    Err(nom::Err::Error(Fail::kind(at, ErrorKind::Cycle { name: name.to_string() })))
                }
                None => Err(nom::Err::Error(Fail::kind(at, ErrorKind::UndefinedUse { name: name.to_string() }))),
            };
        }
        let mut def = None;
        let mut i = i;
        if let Some(r) = keyword(i, "DEF") {
            let (r, name) = identifier(ws(r))?;
            def = Some(name.to_string());
            i = ws(r);
        }
        if let Some(name) = &def {
            self.open_defs.push(name.clone());
        }
        let res = self.node_body(i, def.clone());
        if def.is_some() {
            self.open_defs.pop();
        }
        let (r, node) = res?;
        if let Some(name) = def {
            self.defs.insert(name, node.clone());
        }
        Ok((r, Some(node)))
    }

    /// `Type { body }` (after an optional DEF).
    fn node_body<'a>(&mut self, i: &'a [u8], def: Option<String>) -> Res<'a, NodeRef> {
        let start = i;
        let (i, type_name) = match identifier(i) {
            Ok(x) => x,
            Err(f) if is_utf8_failure(&f) => return Err(f),
            Err(_) => return expected(i, "a node type name"),
        };
        if matches!(type_name, "DEF" | "USE" | "NULL" | "ROUTE" | "PROTO" | "EXTERNPROTO" | "IS" | "TO") {
            return expected(start, "a node type name");
        }
        let (i, ()) = punct(b'{')(ws(i))?;
        self.count_node(start)?;
        self.depth += 1;
        if self.depth > self.limits.max_depth {
            return Err(nom::Err::Error(self.limit(start, "nesting depth", self.limits.max_depth as u64, HINT_DEPTH)));
        }
        let res = self.fields(i, type_name, def);
        self.depth -= 1;
        let (r, mut node) = res?;
        node.offset = Some(self.offset_of(start));
        // Expand PROTO instances outside PROTO bodies; inside a body the expansion happens when
        // the enclosing PROTO is itself instantiated (its IS values are known only then).
        if let (Some(p), true) = (&node.proto, self.proto_ifaces.is_empty()) {
            let p = p.clone();
            let mut budget = proto::Budget { nodes: &mut self.nodes, limits: self.limits };
            node.expansion = proto::expand(&p, &node.fields, &mut budget, self.depth)
                .map_err(|kind| nom::Err::Error(Fail::kind(start, kind)))?;
        }
        Ok((r, Arc::new(node)))
    }

    fn lookup_proto(&self, name: &str) -> Option<ProtoEntry> {
        self.protos.iter().rev().find_map(|s| s.get(name).cloned())
    }

    /// Node body after `{` up to and including `}`.
    fn fields<'a>(&mut self, i: &'a [u8], type_name: &str, def: Option<String>) -> Res<'a, Node> {
        let spec = nodes::node_spec(type_name.as_bytes());
        let proto = if spec.is_none() { self.lookup_proto(type_name) } else { None };
        let mut node = Node::new(type_name);
        node.def = def;
        if let Some(ProtoEntry::Proto(p)) = &proto {
            node.proto = Some(p.clone());
        }
        let mut i = ws(i);
        loop {
            match i.first() {
                Some(b'}') => return Ok((skip(i, 1), node)),
                None => return expected(i, "a field name or '}' closing the node"),
                _ => {}
            }
            if let Some(r) = keyword(i, "ROUTE") {
                let (r, route) = route(ws(r), None)?;
                node.statements.push(Statement::Route(route));
                i = ws(r);
                continue;
            }
            if keyword(i, "PROTO").is_some() || keyword(i, "EXTERNPROTO").is_some() {
                let (r, s) = self.statement(i, false)?;
                node.statements.push(s);
                i = ws(r);
                continue;
            }
            if let Some((r, access)) = access_keyword(i) {
                let at = i;
                let (r, decl) = self.interface_decl(ws(r), access, true)?;
                // A field set before its declaration was read without its type; the writer puts
                // declarations first, so accepting it would change the tree on a round trip
                // (vrml_parse fuzz finding, 2026-12-15).
                if node.fields.iter().any(|f| f.name == decl.name) {
                    return expected(at, format!("a declaration before any use of field '{}'", decl.name));
                }
                node.interface.push(decl);
                i = ws(r);
                continue;
            }
            let at = i;
            let (r, name) = match identifier(i) {
                Ok(x) => x,
                Err(f) if is_utf8_failure(&f) => return Err(f),
                Err(_) => return expected(i, "a field name or '}' closing the node"),
            };
            let r = ws(r);
            if let Some(r2) = keyword(r, "IS") {
                let (r3, target) = self.is_target(ws(r2))?;
                let offset = Some(self.offset_of(r));
                node.fields.push(Field { name: name.to_string(), value: FieldValue::Is(target), offset });
                i = ws(r3);
                continue;
            }
            let ty = match (&spec, &proto) {
                (Some(s), _) => nodes::field_type(s, name.as_bytes()),
                (None, Some(p)) => match p.interface().iter().find(|d| d.name == name) {
                    Some(d) => Some(d.field_type),
                    None => {
                        return expected(at, format!("a field of PROTO {type_name}"));
                    }
                },
                (None, None) => None,
            }
            .or_else(|| node.interface.iter().find(|d| d.name == name).map(|d| d.field_type));
            let offset = Some(self.offset_of(r));
            let (r, value) = match ty {
                Some(t) => self.typed_value(r, t)?,
                None => self.untyped_value(r)?,
            };
            node.fields.push(Field { name: name.to_string(), value, offset });
            i = ws(r);
        }
    }

    /// The proto field name after `IS`, checked against the enclosing PROTO interface.
    fn is_target<'a>(&self, i: &'a [u8]) -> Res<'a, String> {
        let (r, target) = identifier(i)?;
        let Some(iface) = self.proto_ifaces.last() else {
            return Err(nom::Err::Error(Fail::kind(
                i,
                ErrorKind::BadIs { message: format!("'IS {target}' outside a PROTO body") },
            )));
        };
        if !iface.iter().any(|d| d.name == target) {
            return Err(nom::Err::Error(Fail::kind(
                i,
                ErrorKind::BadIs { message: format!("the PROTO interface declares no field '{target}'") },
            )));
        }
        Ok((r, target.to_string()))
    }

    /// A value of a known type.
    fn typed_value<'a>(&mut self, i: &'a [u8], ty: FieldType) -> Res<'a, FieldValue> {
        match ty {
            FieldType::SFNode => {
                let (r, n) = self.sfnode(i)?;
                Ok((r, FieldValue::SFNode(n)))
            }
            FieldType::MFNode => {
                let (r, v) = self.mfnode(i)?;
                Ok((r, FieldValue::MFNode(v)))
            }
            t => {
                let (r, v) = values::field_value(i, t, &self.limits)?;
                self.count_values(i, &v)?;
                Ok((r, v))
            }
        }
    }

    /// `[ node* ]` or one node (NULL inside MFNode is tolerated and dropped: it holds no node).
    fn mfnode<'a>(&mut self, i: &'a [u8]) -> Res<'a, Vec<NodeRef>> {
        if i.first() != Some(&b'[') {
            let (r, n) = self.sfnode(i)?;
            return Ok((r, n.into_iter().collect()));
        }
        let mut i = ws(skip(i, 1));
        let mut out = Vec::new();
        loop {
            match i.first() {
                Some(b']') => return Ok((skip(i, 1), out)),
                None => return expected(i, "a node or ']' closing the list"),
                _ => {}
            }
            let (r, n) = self.sfnode(i)?;
            out.extend(n);
            i = ws(r);
        }
    }

    /// A value whose type is unknown: classify by its first token (see [`Untyped`]).
    fn untyped_value<'a>(&mut self, i: &'a [u8]) -> Res<'a, FieldValue> {
        let (r, v) = self.untyped_value_inner(i)?;
        if matches!(v, FieldValue::Untyped(_)) {
            self.count_values(i, &v)?;
        }
        Ok((r, v))
    }

    fn untyped_value_inner<'a>(&mut self, i: &'a [u8]) -> Res<'a, FieldValue> {
        let bracketed = i.first() == Some(&b'[');
        let body = if bracketed { ws(skip(i, 1)) } else { i };
        match body.first() {
            Some(b']') if bracketed => Ok((skip(body, 1), FieldValue::Untyped(Untyped::EmptyList))),
            Some(b'"') => self.typed_value(i, if bracketed { FieldType::MFString } else { FieldType::SFString }),
            _ if lexer::starts_number(body) => {
                let mut values = Vec::new();
                let mut j = body;
                loop {
                    let (r, v) = lexer::float64(j).or_else(|_| lexer::int32(j).map(|(r, v)| (r, f64::from(v))))?;
                    values.push(v);
                    if values.len() as u64 > self.limits.max_values {
                        return Err(nom::Err::Error(self.limit(
                            j,
                            "values in one field",
                            self.limits.max_values,
                            super::limits::HINT_VALUES,
                        )));
                    }
                    j = ws(r);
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
            _ if keyword(body, "TRUE").is_some() || keyword(body, "FALSE").is_some() => {
                let mut values = Vec::new();
                let mut j = body;
                loop {
                    let (r, v) = values::sfbool(j)?;
                    values.push(v);
                    j = ws(r);
                    if bracketed {
                        if let Some(b']') = j.first() {
                            j = skip(j, 1);
                            break;
                        }
                    } else {
                        break;
                    }
                }
                Ok((j, FieldValue::Untyped(Untyped::Bools { bracketed, values })))
            }
            _ => self.typed_value(i, if bracketed { FieldType::MFNode } else { FieldType::SFNode }),
        }
    }

    /// `Type name [value]` after the access keyword. `with_value`: PROTO/Script (values for
    /// field/exposedField) vs EXTERNPROTO (no values).
    fn interface_decl<'a>(&mut self, i: &'a [u8], access: Access, with_value: bool) -> Res<'a, InterfaceDecl> {
        let (r, tname) = identifier(i)?;
        let Some(field_type) = FieldType::from_name(tname.as_bytes()) else {
            return expected(i, "a field type (SFBool, SFInt32, ..., MFNode)");
        };
        let (r, name) = identifier(ws(r))?;
        let mut decl = InterfaceDecl { access, field_type, name: name.to_string(), value: None };
        let r = ws(r);
        if let Some(r2) = keyword(r, "IS") {
            let (r3, target) = self.is_target(ws(r2))?;
            decl.value = Some(FieldValue::Is(target));
            return Ok((r3, decl));
        }
        if with_value && access.has_value() {
            let (r, v) = self.typed_value(r, field_type)?;
            decl.value = Some(v);
            return Ok((r, decl));
        }
        Ok((r, decl))
    }

    /// `[ interface* ]`.
    fn interface_list<'a>(&mut self, i: &'a [u8], with_value: bool) -> Res<'a, Vec<InterfaceDecl>> {
        let (mut i, ()) = punct(b'[')(i)?;
        let mut out = Vec::new();
        loop {
            i = ws(i);
            if let Some(b']') = i.first() {
                return Ok((skip(i, 1), out));
            }
            let Some((r, access)) = access_keyword(i) else {
                return expected(i, "eventIn, eventOut, field, exposedField or ']'");
            };
            let (r, d) = self.interface_decl(ws(r), access, with_value)?;
            out.push(d);
            i = r;
        }
    }

    /// `PROTO Name [ interface ] { body }` (after `PROTO`).
    fn proto_decl<'a>(&mut self, i: &'a [u8]) -> Res<'a, Arc<ProtoDecl>> {
        let (r, name) = identifier(i)?;
        let name = name.to_string();
        // The body (and the interface's node defaults) form their own DEF name scope.
        let saved_defs = std::mem::take(&mut self.defs);
        let saved_open = std::mem::take(&mut self.open_defs);
        self.protos.push(HashMap::new());
        let res = self.proto_rest(ws(r), &name);
        self.protos.pop();
        self.defs = saved_defs;
        self.open_defs = saved_open;
        let (r, decl) = res?;
        let decl = Arc::new(decl);
        if let Some(scope) = self.protos.last_mut() {
            scope.insert(name, ProtoEntry::Proto(decl.clone()));
        }
        Ok((r, decl))
    }

    fn proto_rest<'a>(&mut self, i: &'a [u8], name: &str) -> Res<'a, ProtoDecl> {
        // Interface defaults are parsed outside the body's IS scope.
        let (r, interface) = self.interface_list(i, true)?;
        let (r, ()) = punct(b'{')(ws(r))?;
        self.proto_ifaces.push(interface.clone());
        let res = self.proto_body(r);
        self.proto_ifaces.pop();
        let (r, body) = res?;
        Ok((r, ProtoDecl { name: name.to_string(), interface, body }))
    }

    fn proto_body<'a>(&mut self, i: &'a [u8]) -> Res<'a, Vec<Statement>> {
        let mut body = Vec::new();
        let mut i = ws(i);
        loop {
            match i.first() {
                Some(b'}') => return Ok((skip(i, 1), body)),
                None => return expected(i, "a node or '}' closing the PROTO body"),
                _ => {}
            }
            let (r, s) = self.statement(i, false)?;
            body.push(s);
            i = ws(r);
        }
    }

    /// `EXTERNPROTO Name [ interface ] urls` (after `EXTERNPROTO`).
    fn externproto_decl<'a>(&mut self, i: &'a [u8]) -> Res<'a, Arc<ExternProtoDecl>> {
        let (r, name) = identifier(i)?;
        let (r, interface) = self.interface_list(ws(r), false)?;
        let (r, urls) = values::field_value(ws(r), FieldType::MFString, &self.limits)?;
        let FieldValue::MFString(urls) = urls else { return expected(r, "a URL list") };
        let decl = Arc::new(ExternProtoDecl { name: name.to_string(), interface, urls });
        if let Some(scope) = self.protos.last_mut() {
            scope.insert(name.to_string(), ProtoEntry::Extern(decl.clone()));
        }
        Ok((r, decl))
    }
}

fn is_utf8_failure(f: &nom::Err<Fail<'_>>) -> bool {
    matches!(f, nom::Err::Error(Fail { why: super::error::Why::Expected(e), .. }) if e.contains("UTF-8"))
}

/// `from.field TO to.field` (after `ROUTE`).
fn route(i: &[u8], def: Option<String>) -> Res<'_, Route> {
    let (r, from_node) = identifier(i)?;
    let (r, ()) = punct(b'.')(r)?;
    let (r, from_field) = identifier(r)?;
    let Some(r) = keyword(ws(r), "TO") else { return expected(ws(r), "TO") };
    let (r, to_node) = identifier(ws(r))?;
    let (r, ()) = punct(b'.')(r)?;
    let (r, to_field) = identifier(r)?;
    Ok((
        r,
        Route {
            def,
            from_node: from_node.into(),
            from_field: from_field.into(),
            to_node: to_node.into(),
            to_field: to_field.into(),
        },
    ))
}

/// The header line. `#VRML V2.0 ...` and `#X3D V3.x ...` (classic encoding) are accepted and
/// kept; any other `#VRML` version is refused; a file without a header (BIFS-text) is fine.
fn header(i: &[u8]) -> Res<'_, Option<String>> {
    let i = i.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(i);
    if !(i.starts_with(b"#VRML") || i.starts_with(b"#X3D")) {
        return Ok((i, None));
    }
    let n = i.iter().position(|&b| b == b'\n' || b == b'\r').unwrap_or(i.len());
    let line = head(i, n);
    let ok = line.starts_with(b"#VRML V2.0") || line.starts_with(b"#X3D V3.");
    if !ok {
        return expected(i, "'#VRML V2.0 utf8' (VRML97; VRML 1.0 is not supported)");
    }
    match std::str::from_utf8(line) {
        Ok(s) => Ok((skip(i, n), Some(s.trim_end().to_string()))),
        Err(e) => expected(skip(i, e.valid_up_to()), "a valid UTF-8 header line"),
    }
}

/// A BIFS-text timed command block: `[RAP] AT [D]<time> [IN <id>] { ... }`, kept verbatim.
/// Returns the rest after the closing brace, or `None` when no command starts here.
fn bt_command(i: &[u8]) -> Result<Option<&[u8]>, nom::Err<Fail<'_>>> {
    let after = match keyword(i, "RAP") {
        Some(r) => match keyword(ws(r), "AT") {
            Some(r) => r,
            None => return Ok(None),
        },
        None => match keyword(i, "AT") {
            Some(r) => r,
            None => return Ok(None),
        },
    };
    let t = ws(after);
    let t = t.strip_prefix(b"D").unwrap_or(t);
    if !lexer::starts_number(t) {
        return Ok(None);
    }
    let Some(open) = after.iter().position(|&b| b == b'{') else {
        return expected(after, "'{' opening the AT command block").map(|_: (&[u8], ())| None);
    };
    let mut depth = 0usize;
    let mut k = open;
    while let Some(&b) = after.get(k) {
        match b {
            b'{' => depth += 1,
            b'}' => {
                depth -= 1;
                if depth == 0 {
                    return Ok(Some(skip(after, k + 1)));
                }
            }
            b'"' => {
                let (r, _) = string(skip(after, k))?;
                k = after.len() - r.len();
                continue;
            }
            b'#' => {
                let n = skip(after, k).iter().position(|&c| c == b'\n').unwrap_or(after.len() - k);
                k += n;
                continue;
            }
            _ => {}
        }
        k += 1;
    }
    expected(skip(after, after.len()), "'}' closing the AT command block").map(|_: (&[u8], ())| None)
}
