//! VRML97 (ISO/IEC 14772-1) with the MPEG-4 face nodes: a nom-based parser into a generic,
//! shareable node tree ([`Scene`]), PROTO expansion, and a canonical writer.
//!
//! ```
//! let scene = fba::vrml::parse(b"#VRML V2.0 utf8\nDEF S Shape { geometry Box { size 1 2 3 } }", "box.wrl").unwrap();
//! let text = fba::vrml::write(&scene);
//! assert_eq!(fba::vrml::parse(text.as_bytes(), "again.wrl").unwrap(), scene);
//! ```
//!
//! Layout: [`lexer`] (tokens, numbers), [`values`] (SF/MF values), [`parser`] (statements,
//! nodes, DEF/USE, PROTO declarations), [`proto`] (instance expansion), [`nodes`] (field
//! tables), [`tree`] (the data), [`writer`], [`limits`], [`error`]. The grammar is in
//! `grammar/vrml97.ebnf`.

pub mod error;
pub mod lexer;
pub mod limits;
pub mod nodes;
pub mod parser;
pub mod proto;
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
