//! Bounds that keep hostile input from exhausting the stack or memory.

/// Parser limits. Every bound, when reached, gives an [`super::ErrorKind::Limit`] error that
/// names the field to raise.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParseLimits {
    /// Maximum nesting depth of nodes (each node inside a field of another adds one; PROTO
    /// bodies count from their declaration). The parser recurses once per level, so this
    /// bounds the stack: the default (200) fits a 2 MiB thread stack in debug builds.
    pub max_depth: usize,
    /// Maximum number of nodes, counting every PROTO expansion (guards against exponential
    /// PROTO nesting).
    pub max_nodes: u64,
    /// Maximum number of values in one MF field (or pixels in one SFImage).
    pub max_values: u64,
    /// Maximum number of values in all fields of the file together (a value of an MF field
    /// counts one per element, any other field one).
    pub max_total_values: u64,
}

/// The defaults are chosen so that a hostile file of any size stops in bounded memory
/// (issue 10: "a 1 GB hostile file stops quickly"), while real avatars are far below them
/// (the largest faces we know have about 10^5 vertices, 10^3 nodes):
///
/// - `max_depth` 200: the recursion fits a 2 MiB thread stack in debug builds.
/// - `max_nodes` 2^20 (1,048,576 nodes, PROTO expansions included): a parsed node with a few
///   fields takes about 200 to 400 bytes, so at most a few hundred MB; 50 million (the former
///   default) let `Group{}` repeated over 400 MB claim about 10 GB.
/// - `max_values` 2^24 (16.7 M values in one field, KF-limit-3): an MFVec3f of that size is
///   200 MB; 2^30 (the former default) allowed 12 GB in one field.
/// - `max_total_values` 2^25 (33.5 M values in all fields): at most 400 MB of MFVec3f, about
///   540 MB for untyped numbers (f64) and 800 MB for MFString of empty strings, the worst
///   case per value (24 bytes); without it, many fields under `max_values` each could add up
///   to several times the input size.
impl ParseLimits {
    /// The built-in defaults (see above).
    pub const BUILT_IN: ParseLimits =
        ParseLimits { max_depth: 200, max_nodes: 1 << 20, max_values: 1 << 24, max_total_values: 1 << 25 };
}

impl Default for ParseLimits {
    /// [`ParseLimits::BUILT_IN`]. There is no process-wide setting: a reader that should use
    /// other bounds is given them ([`crate::vrml::parse_with_limits`]; the CLI builds them from
    /// its `--max-vrml-*` flags and passes them to every VRML reader it calls).
    fn default() -> Self {
        ParseLimits::BUILT_IN
    }
}

/// Hint strings for the error messages: the library field and the CLI flag.
pub(crate) const HINT_DEPTH: &str = "ParseLimits::max_depth, fba --max-vrml-depth";
pub(crate) const HINT_NODES: &str = "ParseLimits::max_nodes, fba --max-vrml-nodes";
pub(crate) const HINT_VALUES: &str = "ParseLimits::max_values, fba --max-vrml-values";
pub(crate) const HINT_TOTAL_VALUES: &str = "ParseLimits::max_total_values, fba --max-vrml-total-values";
