//! Global flags raising the input size limits of the ASCII parameter readers
//! (`.fap`, `.bap`, `.epf`; see `docs/reliability.md`).

use clap::Args;

use crate::fap::text::ReadLimits;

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
