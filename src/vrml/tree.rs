//! The generic VRML97 scene tree: what the parser produces, the writer prints and code builds.
//!
//! Nodes are shared through [`NodeRef`] (`Arc<Node>`): `USE NAME` in a file yields the *same*
//! `Arc` as the `DEF NAME` node, so a FaceDefMesh that `USE`s the face Shape points at the very
//! node drawn in the scene (vrml-face-nodes.md §2.2). Equality (`==`) is structural.
//!
//! Building in code:
//! ```
//! use fba::vrml::{FieldValue, Node, Scene};
//! let shape = Node::new("Shape").def("SKIN").into_ref();
//! let head = Node::new("Transform")
//!     .def("HEAD")
//!     .with("translation", FieldValue::SFVec3f([0.0, 1.0, 0.0]))
//!     .with("children", FieldValue::MFNode(vec![shape]));
//! let scene = Scene::new().with_node(head).with_route("CLOCK", "fraction_changed", "INTERP", "set_fraction");
//! assert!(fba::vrml::write(&scene).contains("DEF HEAD Transform"));
//! ```

use std::sync::Arc;

/// A shared node. `USE` in a file gives the same `Arc` as its `DEF`.
pub type NodeRef = Arc<Node>;

/// A parsed or built VRML97 file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene {
    /// Header line as found (`None` = the file had none, e.g. a BIFS-text `.bt` file).
    pub header: Option<String>,
    /// Top-level statements in file order.
    pub statements: Vec<Statement>,
}

/// One statement: a node, a ROUTE, a PROTO or EXTERNPROTO declaration, or a BIFS-text command.
#[derive(Clone, Debug, PartialEq)]
pub enum Statement {
    /// A node (top-level nodes are the scene's root children).
    Node(NodeRef),
    /// `ROUTE a.out TO b.in`.
    Route(Route),
    /// `PROTO Name [ ... ] { ... }`.
    Proto(Arc<ProtoDecl>),
    /// `EXTERNPROTO Name [ ... ] "url"`.
    ExternProto(Arc<ExternProtoDecl>),
    /// A BIFS-text (`.bt`) timed command block such as `AT 1000 { REPLACE ... }`, kept verbatim
    /// (the text between and including `AT` and its closing brace). vrml-face-nodes.md §2.4.
    BtCommand(String),
}

/// `[DEF name] ROUTE from_node.from_field TO to_node.to_field`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Route {
    /// BIFS-text `DEF R1 ROUTE ...` name (not VRML97; kept so BT files round-trip).
    pub def: Option<String>,
    /// Source node DEF name.
    pub from_node: String,
    /// Source eventOut (or exposedField) name.
    pub from_field: String,
    /// Destination node DEF name.
    pub to_node: String,
    /// Destination eventIn (or exposedField) name.
    pub to_field: String,
}

/// Field access kind of an interface declaration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Access {
    /// `field` (X3D `initializeOnly`).
    Field,
    /// `exposedField` (X3D `inputOutput`).
    ExposedField,
    /// `eventIn` (X3D `inputOnly`).
    EventIn,
    /// `eventOut` (X3D `outputOnly`).
    EventOut,
}

impl Access {
    /// VRML97 keyword.
    pub fn keyword(self) -> &'static str {
        match self {
            Access::Field => "field",
            Access::ExposedField => "exposedField",
            Access::EventIn => "eventIn",
            Access::EventOut => "eventOut",
        }
    }

    /// Whether declarations of this kind carry an initial value.
    pub fn has_value(self) -> bool {
        matches!(self, Access::Field | Access::ExposedField)
    }
}

/// The VRML97 field types.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[allow(missing_docs)]
pub enum FieldType {
    SFBool,
    SFInt32,
    SFFloat,
    SFTime,
    SFVec2f,
    SFVec3f,
    SFRotation,
    SFColor,
    SFString,
    SFImage,
    SFNode,
    MFInt32,
    MFFloat,
    MFTime,
    MFVec2f,
    MFVec3f,
    MFRotation,
    MFColor,
    MFString,
    MFNode,
}

impl FieldType {
    /// All types, for lookup by name.
    pub const ALL: [FieldType; 20] = [
        FieldType::SFBool,
        FieldType::SFInt32,
        FieldType::SFFloat,
        FieldType::SFTime,
        FieldType::SFVec2f,
        FieldType::SFVec3f,
        FieldType::SFRotation,
        FieldType::SFColor,
        FieldType::SFString,
        FieldType::SFImage,
        FieldType::SFNode,
        FieldType::MFInt32,
        FieldType::MFFloat,
        FieldType::MFTime,
        FieldType::MFVec2f,
        FieldType::MFVec3f,
        FieldType::MFRotation,
        FieldType::MFColor,
        FieldType::MFString,
        FieldType::MFNode,
    ];

    /// The type's name as written in interface declarations.
    pub fn name(self) -> &'static str {
        match self {
            FieldType::SFBool => "SFBool",
            FieldType::SFInt32 => "SFInt32",
            FieldType::SFFloat => "SFFloat",
            FieldType::SFTime => "SFTime",
            FieldType::SFVec2f => "SFVec2f",
            FieldType::SFVec3f => "SFVec3f",
            FieldType::SFRotation => "SFRotation",
            FieldType::SFColor => "SFColor",
            FieldType::SFString => "SFString",
            FieldType::SFImage => "SFImage",
            FieldType::SFNode => "SFNode",
            FieldType::MFInt32 => "MFInt32",
            FieldType::MFFloat => "MFFloat",
            FieldType::MFTime => "MFTime",
            FieldType::MFVec2f => "MFVec2f",
            FieldType::MFVec3f => "MFVec3f",
            FieldType::MFRotation => "MFRotation",
            FieldType::MFColor => "MFColor",
            FieldType::MFString => "MFString",
            FieldType::MFNode => "MFNode",
        }
    }

    /// Look a type up by name.
    pub fn from_name(name: &[u8]) -> Option<FieldType> {
        FieldType::ALL.iter().copied().find(|t| t.name().as_bytes() == name)
    }
}

/// SFImage: `width height components pixel...` (one integer per pixel, components packed
/// high byte first, e.g. `0xFF0000` for red in a 3-component image).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SfImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Components per pixel, 0..=4.
    pub components: u8,
    /// width x height packed pixels, row by row from the bottom (VRML97 5.5).
    pub pixels: Vec<u32>,
}

/// A field value.
#[derive(Clone, Debug, PartialEq)]
#[allow(missing_docs)]
pub enum FieldValue {
    SFBool(bool),
    SFInt32(i32),
    SFFloat(f32),
    SFTime(f64),
    SFVec2f([f32; 2]),
    SFVec3f([f32; 3]),
    SFRotation([f32; 4]),
    SFColor([f32; 3]),
    SFString(String),
    SFImage(SfImage),
    /// A node or `NULL`.
    SFNode(Option<NodeRef>),
    MFInt32(Vec<i32>),
    MFFloat(Vec<f32>),
    MFTime(Vec<f64>),
    MFVec2f(Vec<[f32; 2]>),
    MFVec3f(Vec<[f32; 3]>),
    MFRotation(Vec<[f32; 4]>),
    MFColor(Vec<[f32; 3]>),
    MFString(Vec<String>),
    MFNode(Vec<NodeRef>),
    /// `field IS protoField` inside a PROTO body.
    Is(String),
    /// The value of a field whose type is unknown (a field of an unknown node, or an unknown
    /// field of a known node), kept so nothing is lost. The type is inferred from the tokens.
    Untyped(Untyped),
}

/// A value of unknown type, classified by its tokens.
#[derive(Clone, Debug, PartialEq)]
pub enum Untyped {
    /// Numbers (`bracketed` = written in `[ ]`). Integers and hex are kept as their f64 value.
    Numbers {
        /// Whether the value was written in brackets.
        bracketed: bool,
        /// The numbers.
        values: Vec<f64>,
    },
    /// `TRUE` / `FALSE` values (`bracketed` as above; an unbracketed value holds one bool —
    /// the parser reads one, so several unbracketed bools built in code do not round-trip).
    Bools {
        /// Whether the value was written in brackets.
        bracketed: bool,
        /// The values.
        values: Vec<bool>,
    },
    /// `[ ]`: empty list of unknown element type.
    EmptyList,
}

impl FieldValue {
    /// The value's type (`None` for `Is` and `Untyped`).
    pub fn field_type(&self) -> Option<FieldType> {
        Some(match self {
            FieldValue::SFBool(_) => FieldType::SFBool,
            FieldValue::SFInt32(_) => FieldType::SFInt32,
            FieldValue::SFFloat(_) => FieldType::SFFloat,
            FieldValue::SFTime(_) => FieldType::SFTime,
            FieldValue::SFVec2f(_) => FieldType::SFVec2f,
            FieldValue::SFVec3f(_) => FieldType::SFVec3f,
            FieldValue::SFRotation(_) => FieldType::SFRotation,
            FieldValue::SFColor(_) => FieldType::SFColor,
            FieldValue::SFString(_) => FieldType::SFString,
            FieldValue::SFImage(_) => FieldType::SFImage,
            FieldValue::SFNode(_) => FieldType::SFNode,
            FieldValue::MFInt32(_) => FieldType::MFInt32,
            FieldValue::MFFloat(_) => FieldType::MFFloat,
            FieldValue::MFTime(_) => FieldType::MFTime,
            FieldValue::MFVec2f(_) => FieldType::MFVec2f,
            FieldValue::MFVec3f(_) => FieldType::MFVec3f,
            FieldValue::MFRotation(_) => FieldType::MFRotation,
            FieldValue::MFColor(_) => FieldType::MFColor,
            FieldValue::MFString(_) => FieldType::MFString,
            FieldValue::MFNode(_) => FieldType::MFNode,
            FieldValue::Is(_) | FieldValue::Untyped(_) => return None,
        })
    }

    /// Nodes held by this value (SFNode / MFNode), in order.
    pub fn nodes(&self) -> &[NodeRef] {
        match self {
            FieldValue::SFNode(Some(n)) => std::slice::from_ref(n),
            FieldValue::MFNode(v) => v,
            _ => &[],
        }
    }
}

/// `name value` inside a node body.
#[derive(Clone, Debug)]
pub struct Field {
    /// Field name as written.
    pub name: String,
    /// Its value.
    pub value: FieldValue,
    /// Byte offset of the value in the parsed text (`None` for a built field): semantic
    /// errors found later point at it (line:column is computed only then). Not part of
    /// equality.
    pub offset: Option<usize>,
}

impl Field {
    /// A field without a source position.
    pub fn new(name: impl Into<String>, value: FieldValue) -> Field {
        Field { name: name.into(), value, offset: None }
    }
}

impl PartialEq for Field {
    fn eq(&self, other: &Field) -> bool {
        self.name == other.name && self.value == other.value
    }
}

/// An interface declaration of a PROTO, EXTERNPROTO or Script node.
#[derive(Clone, Debug, PartialEq)]
pub struct InterfaceDecl {
    /// Access kind.
    pub access: Access,
    /// Field type.
    pub field_type: FieldType,
    /// Name.
    pub name: String,
    /// Initial value (field/exposedField of PROTO and Script; `None` for events and
    /// EXTERNPROTO). May be `FieldValue::Is` in a Script inside a PROTO body.
    pub value: Option<FieldValue>,
}

/// `PROTO Name [ interface ] { body }`.
#[derive(Clone, Debug, PartialEq)]
pub struct ProtoDecl {
    /// Prototype name (a new node type name).
    pub name: String,
    /// Interface.
    pub interface: Vec<InterfaceDecl>,
    /// Body statements; the first node decides the node type of an instance.
    pub body: Vec<Statement>,
}

/// `EXTERNPROTO Name [ interface ] urls`.
#[derive(Clone, Debug, PartialEq)]
pub struct ExternProtoDecl {
    /// Prototype name.
    pub name: String,
    /// Interface (no values).
    pub interface: Vec<InterfaceDecl>,
    /// URL list.
    pub urls: Vec<String>,
}

/// A node: `[DEF name] TypeName { fields }`.
#[derive(Clone, Debug, Default)]
pub struct Node {
    /// Node type name (a standard node, an MPEG-4 node, a PROTO name or an unknown name).
    pub type_name: String,
    /// DEF name.
    pub def: Option<String>,
    /// Fields in file order.
    pub fields: Vec<Field>,
    /// Script interface declarations (`eventIn SFFloat x`, `field SFInt32 n 3`).
    pub interface: Vec<InterfaceDecl>,
    /// ROUTE / PROTO statements written inside the node body.
    pub statements: Vec<Statement>,
    /// For a PROTO instance: the first node of the PROTO body with every `IS` replaced by the
    /// instance's field value (or the interface default), nested instances expanded too.
    /// `None` for ordinary nodes and EXTERNPROTO instances.
    pub expansion: Option<NodeRef>,
    /// For a PROTO instance: its declaration (not part of equality; the scene holds it).
    pub proto: Option<Arc<ProtoDecl>>,
    /// Byte offset of the node's type name in the parsed text (`None` for a built node);
    /// not part of equality.
    pub offset: Option<usize>,
}

impl PartialEq for Node {
    fn eq(&self, other: &Node) -> bool {
        self.type_name == other.type_name
            && self.def == other.def
            && self.fields == other.fields
            && self.interface == other.interface
            && self.statements == other.statements
            && self.expansion == other.expansion
    }
}

impl Node {
    /// A node of type `type_name` without fields.
    pub fn new(type_name: impl Into<String>) -> Node {
        Node { type_name: type_name.into(), ..Node::default() }
    }

    /// Set the DEF name.
    pub fn def(mut self, name: impl Into<String>) -> Node {
        self.def = Some(name.into());
        self
    }

    /// Add (or replace) a field.
    pub fn with(mut self, name: impl Into<String>, value: FieldValue) -> Node {
        self.set(name, value);
        self
    }

    /// Add a Script interface declaration.
    pub fn with_interface(mut self, decl: InterfaceDecl) -> Node {
        self.interface.push(decl);
        self
    }

    /// Add a ROUTE inside the node body.
    pub fn with_route(mut self, route: Route) -> Node {
        self.statements.push(Statement::Route(route));
        self
    }

    /// Set a field, replacing an existing one of the same name.
    pub fn set(&mut self, name: impl Into<String>, value: FieldValue) {
        let name = name.into();
        match self.fields.iter_mut().find(|f| f.name == name) {
            Some(f) => f.value = value,
            None => self.fields.push(Field { name, value, offset: None }),
        }
    }

    /// Wrap in an `Arc` for use as a child.
    pub fn into_ref(self) -> NodeRef {
        Arc::new(self)
    }

    /// The value of field `name`, if given.
    pub fn get(&self, name: &str) -> Option<&FieldValue> {
        self.fields.iter().find(|f| f.name == name).map(|f| &f.value)
    }

    /// The first field of `names` that is given (for alias spellings such as FQ-3).
    pub fn get_any(&self, names: &[&str]) -> Option<(&str, &FieldValue)> {
        names.iter().find_map(|n| self.fields.iter().find(|f| f.name == *n).map(|f| (f.name.as_str(), &f.value)))
    }

    /// The node as rendered: its PROTO expansion when it is a PROTO instance, else itself.
    pub fn effective(&self) -> &Node {
        let mut cur = self;
        // Expansions are already fully expanded, but follow the chain defensively.
        for _ in 0..64 {
            match &cur.expansion {
                Some(e) => cur = e,
                None => break,
            }
        }
        cur
    }

    /// All child nodes of all SFNode/MFNode fields, in field order.
    pub fn children(&self) -> impl Iterator<Item = &NodeRef> {
        self.fields.iter().flat_map(|f| f.value.nodes().iter())
    }
}

impl Route {
    /// `ROUTE from_node.from_field TO to_node.to_field`.
    pub fn new(from_node: &str, from_field: &str, to_node: &str, to_field: &str) -> Route {
        Route {
            def: None,
            from_node: from_node.into(),
            from_field: from_field.into(),
            to_node: to_node.into(),
            to_field: to_field.into(),
        }
    }
}

impl Scene {
    /// An empty scene with the VRML97 header.
    pub fn new() -> Scene {
        Scene { header: Some(crate::vrml::HEADER.to_string()), statements: Vec::new() }
    }

    /// Append a top-level node.
    pub fn with_node(mut self, node: Node) -> Scene {
        self.statements.push(Statement::Node(node.into_ref()));
        self
    }

    /// Append a top-level shared node.
    pub fn with_node_ref(mut self, node: NodeRef) -> Scene {
        self.statements.push(Statement::Node(node));
        self
    }

    /// Append a ROUTE.
    pub fn with_route(mut self, from_node: &str, from_field: &str, to_node: &str, to_field: &str) -> Scene {
        self.statements.push(Statement::Route(Route::new(from_node, from_field, to_node, to_field)));
        self
    }

    /// Top-level nodes.
    pub fn nodes(&self) -> impl Iterator<Item = &NodeRef> {
        self.statements.iter().filter_map(|s| match s {
            Statement::Node(n) => Some(n),
            _ => None,
        })
    }

    /// All ROUTEs (top level and inside node bodies), in file order.
    pub fn routes(&self) -> Vec<&Route> {
        let mut out = Vec::new();
        let mut seen = std::collections::HashSet::new();
        for s in &self.statements {
            match s {
                Statement::Route(r) => out.push(r),
                Statement::Node(n) => walk_node_routes(n, &mut seen, &mut out),
                _ => {}
            }
        }
        out
    }

    /// Find the last node DEF'd with `name` (top level, children, PROTO expansions excluded).
    pub fn find_def(&self, name: &str) -> Option<NodeRef> {
        let mut found = None;
        let mut seen = std::collections::HashSet::new();
        let mut stack: Vec<NodeRef> = self.nodes().cloned().collect();
        stack.reverse();
        while let Some(n) = stack.pop() {
            if !seen.insert(Arc::as_ptr(&n)) {
                continue;
            }
            if n.def.as_deref() == Some(name) {
                found = Some(n.clone());
            }
            let mut kids: Vec<NodeRef> = n.children().cloned().collect();
            kids.reverse();
            stack.extend(kids);
        }
        found
    }
}

fn walk_node_routes<'a>(n: &'a NodeRef, seen: &mut std::collections::HashSet<*const Node>, out: &mut Vec<&'a Route>) {
    // Iterative to stay safe on deep trees.
    let mut stack: Vec<&'a NodeRef> = vec![n];
    while let Some(n) = stack.pop() {
        if !seen.insert(Arc::as_ptr(n)) {
            continue;
        }
        for s in &n.statements {
            if let Statement::Route(r) = s {
                out.push(r);
            }
        }
        let mut kids: Vec<&'a NodeRef> = n.children().collect();
        kids.reverse();
        stack.extend(kids);
    }
}
