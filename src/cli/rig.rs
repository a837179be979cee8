//! `fba rig` and `fba sample-avatar`: argument parsing only; the work is in [`crate::rig`].

use std::path::PathBuf;

use clap::Args;

use crate::autorig::{auto_rig, points_json};
use crate::estimate::EstimatorOptions;
use crate::rig::io::{load_head_with, write_outputs, SAMPLE_NOTICE};
use crate::rig::{parse_points, rig};

/// Arguments of `fba rig`.
#[derive(Debug, Args)]
pub struct RigArgs {
    /// Neutral head: .obj or .wrl (one or more meshes).
    pub head: PathBuf,
    /// Feature points and mesh roles (JSON, see docs/rig.md). Without it, they are located on
    /// the mesh (front render + photo landmarks) and written to the report.
    #[arg(long)]
    pub points: Option<PathBuf>,
    /// With --points: locate the points anyway and let the file correct them entry by entry
    /// (its coordinates in the output's frame, as the report writes them).
    #[arg(long, requires = "points")]
    pub locate: bool,
    /// Output VRML97 avatar (written atomically).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Also write the rig report (JSON).
    #[arg(long)]
    pub report: Option<PathBuf>,
}

/// Run `fba rig`.
pub fn run(args: &RigArgs, limits: &super::limits::InputLimits) -> Result<(), Box<dyn std::error::Error>> {
    let geometries = load_head_with(&args.head, &limits.vrml)?;
    let points = match &args.points {
        Some(path) => {
            let text = crate::io::read_file(path)?;
            Some(parse_points(&String::from_utf8_lossy(&text)).map_err(|e| format!("{}: {e}", path.display()))?)
        }
        None => None,
    };
    match points {
        Some(points) if !args.locate => {
            let out = rig(geometries, &points)?;
            write_outputs(&out, &args.output, args.report.as_deref(), None)?;
            summary(&out);
        }
        corrections => {
            let auto = auto_rig(geometries, corrections.as_ref(), &EstimatorOptions::default())
                .map_err(|e| format!("{}: {e}", args.head.display()))?;
            let located = points_json(&auto.located);
            write_auto_outputs(&auto.rig, &located, &args.output, args.report.as_deref())?;
            for m in &auto.located.messages {
                eprintln!("fba rig: {m}");
            }
            summary(&auto.rig);
            if args.report.is_none() {
                eprintln!("fba rig: the located points go to the report: add --report REPORT.json to see or fix them");
            }
        }
    }
    Ok(())
}

/// Write the avatar and the report with the located points under `located_points`.
fn write_auto_outputs(
    out: &crate::rig::RigOutput,
    located: &serde_json::Value,
    wrl: &std::path::Path,
    report: Option<&std::path::Path>,
) -> Result<(), Box<dyn std::error::Error>> {
    let text = crate::rig::io::avatar_text(&out.avatar, None);
    match report {
        Some(r) => {
            let mut value = serde_json::to_value(&out.report)?;
            if let Some(map) = value.as_object_mut() {
                map.insert("located_points".into(), located.clone());
            }
            let json = serde_json::to_string_pretty(&value)? + "\n";
            let mut set = crate::io::OutputSet::new();
            set.add(wrl, text.as_bytes())?;
            set.add(r, json.as_bytes())?;
            set.commit()?;
        }
        None => crate::io::write_atomic(wrl, text.as_bytes())?,
    }
    Ok(())
}

/// Arguments of `fba sample-avatar`.
#[derive(Debug, Args)]
pub struct SampleAvatarArgs {
    /// Generator spec.
    #[arg(default_value = "samples/avatar/sample.json")]
    pub spec: PathBuf,
    /// Output VRML97 avatar.
    #[arg(short, long, default_value = "samples/avatar.wrl")]
    pub output: PathBuf,
    /// Also write the rig report (JSON).
    #[arg(long)]
    pub report: Option<PathBuf>,
}

/// Run `fba sample-avatar`.
pub fn run_sample(args: &SampleAvatarArgs) -> Result<(), Box<dyn std::error::Error>> {
    let out = crate::rig::sample::build_sample(&args.spec)?;
    write_outputs(&out, &args.output, args.report.as_deref(), Some(SAMPLE_NOTICE))?;
    summary(&out);
    Ok(())
}

fn summary(out: &crate::rig::RigOutput) {
    use crate::rig::report::Status;
    let rigged = out.report.faps.iter().filter(|r| r.status == Status::Rigged).count();
    eprintln!(
        "fba rig: {} meshes, {} vertices, {} tables ({} entries rigged, {} skipped)",
        out.avatar.geometries.len(),
        out.report.vertices_total,
        out.avatar.tables.len(),
        rigged,
        out.report.faps.len() - rigged
    );
    for r in out.report.faps.iter().filter(|r| r.status == Status::Skipped) {
        eprintln!("  skipped FAP {} {}: {}", r.fap, r.name, r.note);
    }
}
