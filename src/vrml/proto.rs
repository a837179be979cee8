//! PROTO instance expansion (VRML97 4.8): an instance becomes a fresh copy of the first node
//! of the PROTO body in which every `field IS protoField` takes the instance's value for
//! `protoField`, or the interface default when the instance does not give it. Nodes DEF'd
//! inside the body are per instance (the copy keeps their USE sharing); node values passed in
//! through IS are shared with the instance. Nested PROTO instances in the body are expanded
//! with their substituted fields.

use std::collections::HashMap;
use std::sync::Arc;

use super::error::ErrorKind;
use super::limits::{ParseLimits, HINT_DEPTH, HINT_NODES};
use super::tree::{Field, FieldValue, InterfaceDecl, Node, NodeRef, ProtoDecl, Statement};

/// Node budget shared with the parser.
pub struct Budget<'a> {
    /// Running node count.
    pub nodes: &'a mut u64,
    /// Limits.
    pub limits: ParseLimits,
}

/// Expand one instance. `depth` is the nesting depth of the instance.
pub fn expand(
    proto: &ProtoDecl,
    instance_fields: &[Field],
    budget: &mut Budget<'_>,
    depth: usize,
) -> Result<Option<NodeRef>, ErrorKind> {
    let Some(first) = proto.body.iter().find_map(|s| match s {
        Statement::Node(n) => Some(n),
        _ => None,
    }) else {
        return Ok(None);
    };
    let mut env: HashMap<&str, FieldValue> = HashMap::new();
    for decl in &proto.interface {
        let given = instance_fields.iter().find(|f| f.name == decl.name).map(|f| f.value.clone());
        if let Some(v) = given.or_else(|| decl.value.clone()) {
            env.insert(decl.name.as_str(), v);
        }
    }
    let mut copier = Copier { env: &env, copies: HashMap::new(), budget };
    copier.node(first, depth).map(Some)
}

struct Copier<'e, 'b, 'c> {
    env: &'e HashMap<&'e str, FieldValue>,
    /// Body node -> its copy (keeps DEF/USE sharing inside one instance).
    copies: HashMap<*const Node, NodeRef>,
    budget: &'b mut Budget<'c>,
}

impl Copier<'_, '_, '_> {
    fn node(&mut self, n: &NodeRef, depth: usize) -> Result<NodeRef, ErrorKind> {
        if let Some(c) = self.copies.get(&Arc::as_ptr(n)) {
            return Ok(c.clone());
        }
        if depth > self.budget.limits.max_depth {
            return Err(ErrorKind::Limit {
                what: "nesting depth",
                limit: self.budget.limits.max_depth as u64,
                hint: HINT_DEPTH,
            });
        }
        *self.budget.nodes += 1;
        if *self.budget.nodes > self.budget.limits.max_nodes {
            return Err(ErrorKind::Limit { what: "nodes", limit: self.budget.limits.max_nodes, hint: HINT_NODES });
        }
        let mut fields = Vec::with_capacity(n.fields.len());
        for f in &n.fields {
            match &f.value {
                FieldValue::Is(target) => {
                    // Events (no value) simply vanish from the copy.
                    if let Some(v) = self.env.get(target.as_str()) {
                        fields.push(Field { name: f.name.clone(), value: v.clone(), offset: f.offset });
                    }
                }
                v => fields.push(Field { name: f.name.clone(), value: self.value(v, depth)?, offset: f.offset }),
            }
        }
        let mut interface = Vec::with_capacity(n.interface.len());
        for d in &n.interface {
            let value = match &d.value {
                Some(FieldValue::Is(target)) => self.env.get(target.as_str()).cloned(),
                Some(v) => Some(self.value(v, depth)?),
                None => None,
            };
            interface.push(InterfaceDecl { value, ..d.clone() });
        }
        let mut copy = Node {
            type_name: n.type_name.clone(),
            def: n.def.clone(),
            fields,
            interface,
            statements: n.statements.clone(),
            expansion: None,
            proto: n.proto.clone(),
            offset: n.offset,
        };
        if let Some(p) = &n.proto {
            copy.expansion = expand(p, &copy.fields, self.budget, depth + 1)?;
        }
        let copy = Arc::new(copy);
        self.copies.insert(Arc::as_ptr(n), copy.clone());
        Ok(copy)
    }

    fn value(&mut self, v: &FieldValue, depth: usize) -> Result<FieldValue, ErrorKind> {
        Ok(match v {
            FieldValue::SFNode(Some(n)) => FieldValue::SFNode(Some(self.node(n, depth + 1)?)),
            FieldValue::MFNode(list) => {
                let mut out = Vec::with_capacity(list.len());
                for n in list {
                    out.push(self.node(n, depth + 1)?);
                }
                FieldValue::MFNode(out)
            }
            other => other.clone(),
        })
    }
}
