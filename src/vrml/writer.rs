//! Canonical VRML97 text: two-space indentation, one field per line, DEF names kept, the second
//! and later occurrences of a DEF'd node written as `USE`. Floats are written with the
//! shortest digits that read back to the same value, so `parse(write(scene)) == scene`.
//!
//! A shared node without a DEF name is written out again at each occurrence (a copy: equal
//! structurally, not shared). A DEF'd node whose name was re-DEF'd by another node in between
//! is copied likewise, since `USE` would name the other node. Non-finite floats cannot be
//! written in VRML; they are written as the nearest finite value (NaN as 0) — the parser never
//! produces them.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::sync::Arc;

use super::tree::{
    ExternProtoDecl, FieldValue, InterfaceDecl, Node, NodeRef, ProtoDecl, Route, Scene, Statement, Untyped,
};

/// The VRML97 header line.
pub const HEADER: &str = "#VRML V2.0 utf8";

/// Write a scene.
pub fn write(scene: &Scene) -> String {
    let mut w = Writer { out: String::new(), written: HashMap::new(), names: HashMap::new() };
    if let Some(h) = &scene.header {
        w.out.push_str(h);
        w.out.push_str("\n\n");
    }
    for s in &scene.statements {
        w.statement(s, 0);
        w.out.push('\n');
    }
    w.out
}

struct Writer {
    out: String,
    /// Nodes already written with their DEF: pointer -> name.
    written: HashMap<*const Node, String>,
    /// DEF name -> the node it currently names.
    names: HashMap<String, *const Node>,
}

fn indent(out: &mut String, level: usize) {
    for _ in 0..level {
        out.push_str("  ");
    }
}

/// f32 with the shortest round-trip digits; integers without a fraction (`-0` keeps its sign).
pub fn fmt_f32(out: &mut String, v: f32) {
    let v = if v.is_nan() { 0.0 } else { v.clamp(f32::MIN, f32::MAX) };
    if v == 0.0 && v.is_sign_negative() {
        out.push_str("-0");
    } else if v == v.trunc() && v.abs() < 1e9 {
        let _ = write!(out, "{}", v as i64);
    } else {
        let _ = write!(out, "{v:?}");
    }
}

/// f64 likewise.
pub fn fmt_f64(out: &mut String, v: f64) {
    let v = if v.is_nan() { 0.0 } else { v.clamp(f64::MIN, f64::MAX) };
    if v == 0.0 && v.is_sign_negative() {
        out.push_str("-0");
    } else if v == v.trunc() && v.abs() < 1e15 {
        let _ = write!(out, "{}", v as i64);
    } else {
        let _ = write!(out, "{v:?}");
    }
}

/// Quote a string: only `"` and `\` are escaped (VRML97 5.3.11).
pub fn fmt_string(out: &mut String, s: &str) {
    out.push('"');
    for c in s.chars() {
        if c == '"' || c == '\\' {
            out.push('\\');
        }
        out.push(c);
    }
    out.push('"');
}

fn floats(out: &mut String, v: &[f32]) {
    for (k, x) in v.iter().enumerate() {
        if k > 0 {
            out.push(' ');
        }
        fmt_f32(out, *x);
    }
}

impl Writer {
    fn statement(&mut self, s: &Statement, level: usize) {
        indent(&mut self.out, level);
        match s {
            Statement::Node(n) => self.node(n, level),
            Statement::Route(r) => self.route(r),
            Statement::Proto(p) => self.proto(p, level),
            Statement::ExternProto(p) => self.externproto(p, level),
            Statement::BtCommand(text) => self.out.push_str(text),
        }
        self.out.push('\n');
    }

    fn route(&mut self, r: &Route) {
        if let Some(d) = &r.def {
            let _ = write!(self.out, "DEF {d} ");
        }
        let _ = write!(self.out, "ROUTE {}.{} TO {}.{}", r.from_node, r.from_field, r.to_node, r.to_field);
    }

    fn interface(&mut self, decls: &[InterfaceDecl], level: usize) {
        for d in decls {
            indent(&mut self.out, level);
            let _ = write!(self.out, "{} {} {}", d.access.keyword(), d.field_type.name(), d.name);
            if let Some(v) = &d.value {
                self.out.push(' ');
                if let FieldValue::Is(t) = v {
                    let _ = write!(self.out, "IS {t}");
                } else {
                    self.value(v, level);
                }
            }
            self.out.push('\n');
        }
    }

    /// PROTO bodies are their own DEF scope.
    fn scoped<T>(&mut self, f: impl FnOnce(&mut Writer) -> T) -> T {
        let written = std::mem::take(&mut self.written);
        let names = std::mem::take(&mut self.names);
        let r = f(self);
        self.written = written;
        self.names = names;
        r
    }

    fn proto(&mut self, p: &ProtoDecl, level: usize) {
        let _ = writeln!(self.out, "PROTO {} [", p.name);
        self.scoped(|w| {
            w.interface(&p.interface, level + 1);
            indent(&mut w.out, level);
            w.out.push_str("] {\n");
            for s in &p.body {
                w.statement(s, level + 1);
            }
        });
        indent(&mut self.out, level);
        self.out.push('}');
    }

    fn externproto(&mut self, p: &ExternProtoDecl, level: usize) {
        let _ = writeln!(self.out, "EXTERNPROTO {} [", p.name);
        self.interface(&p.interface, level + 1);
        indent(&mut self.out, level);
        self.out.push_str("] ");
        self.strings(&p.urls, level);
    }

    fn node(&mut self, n: &NodeRef, level: usize) {
        let ptr = Arc::as_ptr(n);
        if let Some(name) = self.written.get(&ptr) {
            if self.names.get(name) == Some(&ptr) {
                let _ = write!(self.out, "USE {name}");
                return;
            }
        }
        if let Some(d) = &n.def {
            let _ = write!(self.out, "DEF {d} ");
        }
        let _ = write!(self.out, "{} {{", n.type_name);
        if n.fields.is_empty() && n.interface.is_empty() && n.statements.is_empty() {
            self.out.push_str(" }");
        } else {
            self.out.push('\n');
            self.interface(&n.interface, level + 1);
            for f in &n.fields {
                indent(&mut self.out, level + 1);
                self.out.push_str(&f.name);
                self.out.push(' ');
                self.value(&f.value, level + 1);
                self.out.push('\n');
            }
            for s in &n.statements {
                self.statement(s, level + 1);
            }
            indent(&mut self.out, level);
            self.out.push('}');
        }
        // The name becomes visible after the node (a USE inside its own body is a cycle).
        if let Some(d) = &n.def {
            self.written.insert(ptr, d.clone());
            self.names.insert(d.clone(), ptr);
        }
    }

    fn strings(&mut self, v: &[String], level: usize) {
        // One string still in brackets: in a field the reader does not know the type of (an
        // undeclared Script field, an unknown node), a bare string reads back as an SFString
        // (found by the vrml_parse fuzz target, 2026-12-15).
        if let [only] = v {
            self.out.push_str("[ ");
            fmt_string(&mut self.out, only);
            self.out.push_str(" ]");
            return;
        }
        self.out.push('[');
        for s in v {
            self.out.push('\n');
            indent(&mut self.out, level + 1);
            fmt_string(&mut self.out, s);
        }
        if !v.is_empty() {
            self.out.push('\n');
            indent(&mut self.out, level);
        }
        self.out.push(']');
    }

    /// An MF list with `per_line` items per line.
    fn list<T>(&mut self, v: &[T], level: usize, per_line: usize, mut item: impl FnMut(&mut String, &T)) {
        self.out.push('[');
        for (k, x) in v.iter().enumerate() {
            if k % per_line == 0 {
                self.out.push('\n');
                indent(&mut self.out, level + 1);
            } else {
                self.out.push(' ');
            }
            item(&mut self.out, x);
        }
        if !v.is_empty() {
            self.out.push('\n');
            indent(&mut self.out, level);
        }
        self.out.push(']');
    }

    /// coordIndex-style lists: one polygon per line when the list uses -1 separators.
    fn ints(&mut self, v: &[i32], level: usize) {
        if !v.contains(&-1) || v.len() < 8 {
            self.list(v, level, 16, |o, x| {
                let _ = write!(o, "{x}");
            });
            return;
        }
        self.out.push('[');
        let mut start = true;
        for x in v {
            if start {
                self.out.push('\n');
                indent(&mut self.out, level + 1);
                start = false;
            } else {
                self.out.push(' ');
            }
            let _ = write!(self.out, "{x}");
            if *x == -1 {
                self.out.push(',');
                start = true;
            }
        }
        self.out.push('\n');
        indent(&mut self.out, level);
        self.out.push(']');
    }

    fn value(&mut self, v: &FieldValue, level: usize) {
        match v {
            FieldValue::SFBool(b) => self.out.push_str(if *b { "TRUE" } else { "FALSE" }),
            FieldValue::SFInt32(x) => {
                let _ = write!(self.out, "{x}");
            }
            FieldValue::SFFloat(x) => fmt_f32(&mut self.out, *x),
            FieldValue::SFTime(x) => fmt_f64(&mut self.out, *x),
            FieldValue::SFVec2f(x) => floats(&mut self.out, x),
            FieldValue::SFVec3f(x) | FieldValue::SFColor(x) => floats(&mut self.out, x),
            FieldValue::SFRotation(x) => floats(&mut self.out, x),
            FieldValue::SFString(s) => fmt_string(&mut self.out, s),
            FieldValue::SFImage(img) => {
                let _ = write!(self.out, "{} {} {}", img.width, img.height, img.components);
                for (k, p) in img.pixels.iter().enumerate() {
                    if k % 8 == 0 {
                        self.out.push('\n');
                        indent(&mut self.out, level + 1);
                    } else {
                        self.out.push(' ');
                    }
                    let _ = write!(self.out, "0x{p:X}");
                }
            }
            FieldValue::SFNode(None) => self.out.push_str("NULL"),
            FieldValue::SFNode(Some(n)) => self.node(n, level),
            FieldValue::MFInt32(v) => self.ints(v, level),
            FieldValue::MFFloat(v) => self.list(v, level, 8, |o, x| fmt_f32(o, *x)),
            FieldValue::MFTime(v) => self.list(v, level, 4, |o, x| fmt_f64(o, *x)),
            FieldValue::MFVec2f(v) => self.list(v, level, 4, |o, x| {
                floats(o, x);
                o.push(',');
            }),
            FieldValue::MFVec3f(v) | FieldValue::MFColor(v) => self.list(v, level, 1, |o, x| {
                floats(o, x);
                o.push(',');
            }),
            FieldValue::MFRotation(v) => self.list(v, level, 1, |o, x| {
                floats(o, x);
                o.push(',');
            }),
            FieldValue::MFString(v) => self.strings(v, level),
            FieldValue::MFNode(v) => {
                self.out.push('[');
                for n in v {
                    self.out.push('\n');
                    indent(&mut self.out, level + 1);
                    self.node(n, level + 1);
                }
                if !v.is_empty() {
                    self.out.push('\n');
                    indent(&mut self.out, level);
                }
                self.out.push(']');
            }
            FieldValue::Is(t) => {
                let _ = write!(self.out, "IS {t}");
            }
            FieldValue::Untyped(u) => match u {
                Untyped::EmptyList => self.out.push_str("[]"),
                Untyped::Numbers { bracketed, values } => {
                    if *bracketed {
                        self.list(values, level, 8, |o, x| fmt_f64(o, *x));
                    } else {
                        for (k, x) in values.iter().enumerate() {
                            if k > 0 {
                                self.out.push(' ');
                            }
                            fmt_f64(&mut self.out, *x);
                        }
                    }
                }
                Untyped::Bools { bracketed, values } => {
                    if *bracketed {
                        self.list(values, level, 8, |o, b| o.push_str(if *b { "TRUE" } else { "FALSE" }));
                    } else {
                        for (k, b) in values.iter().enumerate() {
                            if k > 0 {
                                self.out.push(' ');
                            }
                            self.out.push_str(if *b { "TRUE" } else { "FALSE" });
                        }
                    }
                }
            },
        }
    }
}
