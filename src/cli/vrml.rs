//! `fba vrml IN.wrl -o OUT.wrl`: parse and re-write canonically (DEF names kept), atomically;
//! MPEG-4 face nodes in their standard form (`crate::face::canonical`), each change reported.

use std::path::PathBuf;

use clap::Args;

use crate::vrml::ParseLimits;

/// Arguments of `fba vrml`.
#[derive(Debug, Args)]
pub struct VrmlArgs {
    /// Input VRML97 file.
    pub input: PathBuf,
    /// Output file (written atomically).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Maximum node nesting depth accepted (same as the global --max-vrml-depth) [default: 200].
    #[arg(long)]
    pub max_depth: Option<usize>,
}

/// Run the command.
pub fn run(args: &VrmlArgs, limits: &super::limits::InputLimits) -> Result<(), Box<dyn std::error::Error>> {
    let bytes = crate::io::read_file(&args.input)?;
    let limits = ParseLimits { max_depth: args.max_depth.unwrap_or(limits.vrml.max_depth), ..limits.vrml };
    let scene = crate::vrml::parse_with_limits(&bytes, &args.input.display().to_string(), limits)?;
    let (scene, changes) = crate::face::canonical::canonical_scene(&scene);
    for c in &changes {
        eprintln!("fba: note: {}: {c}", args.input.display());
    }
    let text = crate::vrml::write(&scene);
    crate::io::write_atomic(&args.output, text.as_bytes())?;
    Ok(())
}
