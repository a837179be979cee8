//! Global flags raising the input size limits of the ASCII parameter readers
//! (`.fap`, `.bap`, `.epf`) and of the VRML97 parser (see `docs/reliability.md`).

use clap::Args;

use crate::fap::text::ReadLimits;
use crate::vrml::ParseLimits;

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
    /// Make the given limits the process defaults (no flag: nothing changes).
    pub fn apply(&self) {
        if self.max_param_frames.is_none() && self.max_param_line.is_none() && self.max_param_bytes.is_none() {
            return;
        }
        let d = ReadLimits::default();
        ReadLimits::set_process_default(ReadLimits {
            max_frames: self.max_param_frames.unwrap_or(d.max_frames),
            max_line_bytes: self.max_param_line.unwrap_or(d.max_line_bytes),
            max_file_bytes: self.max_param_bytes.unwrap_or(d.max_file_bytes),
        });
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
    /// Make the given limits the process defaults (no flag: nothing changes).
    pub fn apply(&self) {
        if self.max_vrml_depth.is_none()
            && self.max_vrml_nodes.is_none()
            && self.max_vrml_values.is_none()
            && self.max_vrml_total_values.is_none()
        {
            return;
        }
        let d = ParseLimits::BUILT_IN;
        ParseLimits::set_process_default(ParseLimits {
            max_depth: self.max_vrml_depth.unwrap_or(d.max_depth),
            max_nodes: self.max_vrml_nodes.unwrap_or(d.max_nodes),
            max_values: self.max_vrml_values.unwrap_or(d.max_values),
            max_total_values: self.max_vrml_total_values.unwrap_or(d.max_total_values),
        });
    }
}
