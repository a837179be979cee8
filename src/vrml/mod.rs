//! VRML97 (ISO/IEC 14772-1) with the MPEG-4 face nodes: a nom-based parser into a generic,
//! shareable node tree ([`Scene`]), PROTO expansion, and a canonical writer.
//!
//! ```
//! let scene = fba::vrml::parse(b"#VRML V2.0 utf8\nDEF S Shape { geometry Box { size 1 2 3 } }", "box.wrl").unwrap();
//! let text = fba::vrml::write(&scene);
//! assert_eq!(fba::vrml::parse(text.as_bytes(), "again.wrl").unwrap(), scene);
//! ```
//!
//! Layout: one nom parser per production of `grammar/vrml97.ebnf`, in the files of its
//! sections: [`lexer`] (tokens, numbers), [`values`] (SF/MF values), [`node`] (DEF/USE, nodes,
//! node-typed and untyped values), [`prototypes`] (PROTO/EXTERNPROTO declarations, IS),
//! [`parser`] (the file, statements, ROUTE, BIFS-text commands, the parser state); then
//! [`proto`] (instance expansion), [`nodes`] (field tables), [`tree`] (the data), [`writer`],
//! [`limits`], [`error`].

pub mod error;
pub mod lexer;
pub mod limits;
pub mod node;
pub mod nodes;
pub mod parser;
pub mod proto;
pub mod prototypes;
#[cfg(any(test, feature = "testing"))]
pub mod synth;
pub mod tree;
pub mod values;
pub mod writer;

pub use error::{line_col, ErrorKind, VrmlError};
pub use limits::ParseLimits;
pub use tree::{
    Access, ExternProtoDecl, Field, FieldType, FieldValue, InterfaceDecl, Node, NodeRef, ProtoDecl, Route, Scene,
    SfImage, Statement, Untyped,
};
pub use writer::HEADER;

/// Parse a VRML97 / BIFS-text file with the default [`ParseLimits`]. `source_name` names the
/// input in errors.
pub fn parse(text: &[u8], source_name: &str) -> Result<Scene, VrmlError> {
    parse_with_limits(text, source_name, ParseLimits::default())
}

/// Parse with explicit limits.
pub fn parse_with_limits(text: &[u8], source_name: &str, limits: ParseLimits) -> Result<Scene, VrmlError> {
    parser::Parser::new(text, source_name, limits).scene()
}

/// Write a scene as canonical VRML97 text.
pub fn write(scene: &Scene) -> String {
    writer::write(scene)
}
