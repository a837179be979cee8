//! Global flags raising the input size limits of the ASCII parameter readers
//! (`.fap`, `.bap`, `.epf`) and of the VRML97 parser (see `docs/reliability.md`), and the
//! [`InputLimits`] value built from them, which the subcommands pass to every reader they call.

use clap::Args;

use crate::fap::text::{ReadLimits, ReadOptions};
use crate::stream::epf::EpfOptions;
use crate::vrml::ParseLimits;

/// The input limits of one `fba` run: the built-in defaults raised or lowered by the global
/// `--max-param-*` and `--max-vrml-*` flags.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct InputLimits {
    /// Bounds of the VRML97 parser (every `.wrl` read, avatars and heads included).
    pub vrml: ParseLimits,
    /// Bounds of the `.fap` / `.bap` / `.epf` readers.
    pub params: ReadLimits,
}

impl InputLimits {
    /// The limits the flags ask for (no flag: the built-in defaults).
    pub fn from_flags(params: &ParamLimitArgs, vrml: &VrmlLimitArgs) -> InputLimits {
        InputLimits { vrml: vrml.limits(), params: params.limits() }
    }

    /// `.fap` / `.bap` reader options with these limits.
    pub fn read_options(&self) -> ReadOptions {
        ReadOptions { limits: self.params, ..ReadOptions::default() }
    }

    /// `.epf` reader options with these limits.
    pub fn epf_options(&self) -> EpfOptions {
        EpfOptions { limits: self.params, ..EpfOptions::default() }
    }
}

/// Size limits of the `.fap` / `.bap` / `.epf` readers (accepted by every subcommand).
#[derive(Debug, Args)]
pub struct ParamLimitArgs {
    /// Most frames a .fap/.bap/.epf file may have [default: 1000000].
    #[arg(long, global = true, value_name = "N", help_heading = "Input limits")]
    pub max_param_frames: Option<usize>,
    /// Longest line of a .fap/.bap/.epf file, in bytes [default: 1048576].
    #[arg(long, global = true, value_name = "BYTES", help_heading = "Input limits")]
    pub max_param_line: Option<usize>,
    /// Largest .fap/.bap/.epf file read, in bytes [default: 268435456].
    #[arg(long, global = true, value_name = "BYTES", help_heading = "Input limits")]
    pub max_param_bytes: Option<u64>,
}

impl ParamLimitArgs {
    /// The built-in limits with the given flags applied.
    pub fn limits(&self) -> ReadLimits {
        let d = ReadLimits::BUILT_IN;
        ReadLimits {
            max_frames: self.max_param_frames.unwrap_or(d.max_frames),
            max_line_bytes: self.max_param_line.unwrap_or(d.max_line_bytes),
            max_file_bytes: self.max_param_bytes.unwrap_or(d.max_file_bytes),
        }
    }
}

/// Limits of the VRML97 parser (accepted by every subcommand; they apply to every `.wrl` read,
/// avatars included).
#[derive(Debug, Args)]
pub struct VrmlLimitArgs {
    /// Deepest node nesting of a .wrl file [default: 200].
    #[arg(long, global = true, value_name = "N", help_heading = "Input limits")]
    pub max_vrml_depth: Option<usize>,
    /// Most nodes of a .wrl file, PROTO expansions included [default: 1048576].
    #[arg(long, global = true, value_name = "N", help_heading = "Input limits")]
    pub max_vrml_nodes: Option<u64>,
    /// Most values in one field of a .wrl file [default: 16777216].
    #[arg(long, global = true, value_name = "N", help_heading = "Input limits")]
    pub max_vrml_values: Option<u64>,
    /// Most values in all fields of a .wrl file together [default: 33554432].
    #[arg(long, global = true, value_name = "N", help_heading = "Input limits")]
    pub max_vrml_total_values: Option<u64>,
}

impl VrmlLimitArgs {
    /// The built-in limits with the given flags applied.
    pub fn limits(&self) -> ParseLimits {
        let d = ParseLimits::BUILT_IN;
        ParseLimits {
            max_depth: self.max_vrml_depth.unwrap_or(d.max_depth),
            max_nodes: self.max_vrml_nodes.unwrap_or(d.max_nodes),
            max_values: self.max_vrml_values.unwrap_or(d.max_values),
            max_total_values: self.max_vrml_total_values.unwrap_or(d.max_total_values),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_change_only_the_limits_they_name() {
        let none = ParamLimitArgs { max_param_frames: None, max_param_line: None, max_param_bytes: None };
        let vrml_none = VrmlLimitArgs {
            max_vrml_depth: None,
            max_vrml_nodes: None,
            max_vrml_values: None,
            max_vrml_total_values: None,
        };
        let d = InputLimits::from_flags(&none, &vrml_none);
        assert_eq!(d, InputLimits { vrml: ParseLimits::BUILT_IN, params: ReadLimits::BUILT_IN });
        let params = ParamLimitArgs { max_param_frames: Some(7), ..none };
        let vrml = VrmlLimitArgs { max_vrml_nodes: Some(9), ..vrml_none };
        let l = InputLimits::from_flags(&params, &vrml);
        assert_eq!(l.params, ReadLimits { max_frames: 7, ..ReadLimits::BUILT_IN });
        assert_eq!(l.vrml, ParseLimits { max_nodes: 9, ..ParseLimits::BUILT_IN });
        assert_eq!(l.read_options().limits, l.params);
        assert_eq!(l.epf_options().limits, l.params);
    }
}
