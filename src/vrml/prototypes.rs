//! Prototypes (VRML97 4.8-4.9 / vrml-face-nodes.md §2.2), the "prototypes" section of
//! `grammar/vrml97.ebnf`: PROTO and EXTERNPROTO declarations, interface declarations (also
//! the Script node's), access keywords, field types and `IS`. Instances are expanded by
//! [`super::proto`].

use std::collections::HashMap;
use std::sync::Arc;

use nom::branch::alt;
use nom::combinator::{cut, map, value};
use nom::multi::many_till;
use nom::sequence::{preceded, terminated};
use nom::Parser as _;

use super::error::{ErrorKind, Fail, Res};
use super::lexer::{expected, expecting, identifier, keyword, punct, ws};
use super::parser::{Parser, ProtoEntry};
use super::tree::{Access, ExternProtoDecl, FieldType, FieldValue, InterfaceDecl, ProtoDecl, Statement};
use super::values;

/// `access = "eventIn" | "eventOut" | "field" | "exposedField" | "inputOnly" | "outputOnly" |
/// "initializeOnly" | "inputOutput" ;` (the last four: X3D synonyms).
pub(super) fn access(i: &[u8]) -> Res<'_, Access> {
    alt((
        value(Access::ExposedField, keyword("exposedField")),
        value(Access::Field, keyword("field")),
        value(Access::EventIn, keyword("eventIn")),
        value(Access::EventOut, keyword("eventOut")),
        value(Access::ExposedField, keyword("inputOutput")),
        value(Access::Field, keyword("initializeOnly")),
        value(Access::EventIn, keyword("inputOnly")),
        value(Access::EventOut, keyword("outputOnly")),
    ))
    .parse(i)
}

/// `field-type = "SFBool" | "SFInt32" | ... | "MFNode" ;`
pub(super) fn field_type(i: &[u8]) -> Res<'_, FieldType> {
    let (r, name) = identifier(i)?;
    match FieldType::from_name(name.as_bytes()) {
        Some(t) => Ok((r, t)),
        None => expected(i, "a field type (SFBool, SFInt32, ..., MFNode)"),
    }
}

impl<'s> Parser<'s> {
    /// `proto-statement = proto | externproto ;` Committed after the keyword.
    pub(super) fn proto_statement(&self, i: &'s [u8]) -> Res<'s, Statement> {
        alt((
            map(preceded(keyword("PROTO"), cut(preceded(ws, |i| self.proto(i)))), Statement::Proto),
            map(preceded(keyword("EXTERNPROTO"), cut(preceded(ws, |i| self.externproto(i)))), Statement::ExternProto),
        ))
        .parse(i)
    }

    pub(super) fn lookup_proto(&self, name: &str) -> Option<ProtoEntry> {
        self.protos.borrow().iter().rev().find_map(|s| s.get(name).cloned())
    }

    /// `proto = "PROTO" ws id { ws } "[" { ws } { interface-decl { ws } } "]" { ws } "{" { ws }
    /// { statement { ws } } "}" ;` after `PROTO ws`. The body (and the interface's node
    /// defaults) form their own DEF name scope and PROTO scope.
    fn proto(&self, i: &'s [u8]) -> Res<'s, Arc<ProtoDecl>> {
        let (r, name) = identifier(i)?;
        let saved_defs = self.defs.replace(HashMap::new());
        let saved_open = self.open_defs.replace(Vec::new());
        self.protos.borrow_mut().push(HashMap::new());
        let res = self.proto_rest(r, name);
        self.protos.borrow_mut().pop();
        self.defs.replace(saved_defs);
        self.open_defs.replace(saved_open);
        let (r, decl) = res?;
        let decl = Arc::new(decl);
        if let Some(scope) = self.protos.borrow_mut().last_mut() {
            scope.insert(name.to_string(), ProtoEntry::Proto(decl.clone()));
        }
        Ok((r, decl))
    }

    /// The interface and the body of a PROTO (interface defaults are parsed outside the
    /// body's IS scope).
    fn proto_rest(&self, i: &'s [u8], name: &str) -> Res<'s, ProtoDecl> {
        let (r, interface) = preceded(ws, |i| self.interface_list(i, true)).parse(i)?;
        let (r, ()) = preceded(ws, punct(b'{')).parse(r)?;
        let statement = |i: &'s [u8]| match i.is_empty() {
            true => Err(nom::Err::Failure(Fail::expected(i, "a node or '}' closing the PROTO body"))),
            false => self.statement(i, false),
        };
        self.proto_ifaces.borrow_mut().push(interface.clone());
        let res = preceded(ws, many_till(terminated(statement, ws), punct(b'}'))).parse(r);
        self.proto_ifaces.borrow_mut().pop();
        let (r, (body, ())) = res?;
        Ok((r, ProtoDecl { name: name.to_string(), interface, body }))
    }

    /// `externproto = "EXTERNPROTO" ws id { ws } "[" { ws } { extern-decl { ws } } "]" { ws }
    /// mfstring-value ;` after `EXTERNPROTO ws` (kept, not fetched).
    fn externproto(&self, i: &'s [u8]) -> Res<'s, Arc<ExternProtoDecl>> {
        let (r, name) = identifier(i)?;
        let (r, interface) = preceded(ws, |i| self.interface_list(i, false)).parse(r)?;
        let (r, ()) = ws(r)?;
        let (r, urls) = values::field_value(r, FieldType::MFString, &self.limits)?;
        let FieldValue::MFString(urls) = urls else { return expected(r, "a URL list") };
        let decl = Arc::new(ExternProtoDecl { name: name.to_string(), interface, urls });
        if let Some(scope) = self.protos.borrow_mut().last_mut() {
            scope.insert(name.to_string(), ProtoEntry::Extern(decl.clone()));
        }
        Ok((r, decl))
    }

    /// `"[" { ws } { interface-decl { ws } } "]"` (PROTO, `with_value`) or
    /// `"[" { ws } { extern-decl { ws } } "]"` (EXTERNPROTO).
    fn interface_list(&self, i: &'s [u8], with_value: bool) -> Res<'s, Vec<InterfaceDecl>> {
        let decl = |i: &'s [u8]| {
            let (r, access) = expecting("eventIn, eventOut, field, exposedField or ']'", access).parse(i)?;
            preceded(ws, move |i| self.interface_decl_rest(i, access, with_value)).parse(r)
        };
        let list = many_till(preceded(ws, decl), preceded(ws, punct(b']')));
        let (r, (decls, ())) = preceded(punct(b'['), list).parse(i)?;
        Ok((r, decls))
    }

    /// `interface-decl = access ws field-type ws id [ ws ( field-value | "IS" ws id ) ] ;` in
    /// a node body (Script); committed after the access keyword.
    pub(super) fn interface_decl(&self, i: &'s [u8], with_value: bool) -> Res<'s, InterfaceDecl> {
        let (r, access) = access(i)?;
        cut(preceded(ws, move |i| self.interface_decl_rest(i, access, with_value))).parse(r)
    }

    /// `field-type ws id [ ws ( field-value | "IS" ws id ) ]` after the access keyword. A
    /// value only for field/exposedField with `with_value` (not in an `extern-decl`).
    fn interface_decl_rest(&self, i: &'s [u8], access: Access, with_value: bool) -> Res<'s, InterfaceDecl> {
        let (r, field_type) = field_type(i)?;
        let (r, name) = preceded(ws, identifier).parse(r)?;
        let mut decl = InterfaceDecl { access, field_type, name: name.to_string(), value: None };
        let (r, ()) = ws(r)?;
        if let Ok((r2, _)) = keyword("IS").parse(r) {
            let (r3, target) = preceded(ws, |i| self.is_target(i)).parse(r2)?;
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

    /// The PROTO field name after `IS`, checked against the enclosing PROTO interface.
    pub(super) fn is_target(&self, i: &'s [u8]) -> Res<'s, String> {
        let (r, target) = identifier(i)?;
        let ifaces = self.proto_ifaces.borrow();
        let message = match ifaces.last() {
            None => format!("'IS {target}' outside a PROTO body"),
            Some(iface) if !iface.iter().any(|d| d.name == target) => {
                format!("the PROTO interface declares no field '{target}'")
            }
            Some(_) => return Ok((r, target.to_string())),
        };
        Err(nom::Err::Failure(Fail::kind(i, ErrorKind::BadIs { message })))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn access_and_field_type_keywords() {
        assert_eq!(access(b"inputOutput SFInt32 x").unwrap().1, Access::ExposedField);
        assert!(access(b"fields").is_err());
        assert_eq!(field_type(b"MFVec3f x").unwrap().1, FieldType::MFVec3f);
        assert!(field_type(b"SFVec9f x").is_err());
    }
}
