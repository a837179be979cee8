//! `fba eval-landmarks`: landmark accuracy against dlib 68-point annotations.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::estimate::eval::evaluate;
use crate::estimate::{Estimator, EstimatorOptions, Method};

/// Arguments of `fba eval-landmarks`.
#[derive(Debug, Args)]
pub struct EvalLandmarksArgs {
    /// dlib image-metadata XML (images are read from its folder); one or more.
    #[arg(required = true)]
    pub xml: Vec<PathBuf>,
    /// Locating method.
    #[arg(long, default_value = "mesh", value_parser = |s: &str| s.parse::<Method>())]
    pub method: Method,
    /// Skip the iris model.
    #[arg(long)]
    pub no_iris: bool,
    /// Face Mesh passes.
    #[arg(long, default_value_t = crate::estimate::mesh::DEFAULT_MESH_PASSES, value_parser = super::parse_mesh_passes)]
    pub passes: usize,
    /// Print every face.
    #[arg(long)]
    pub per_face: bool,
    /// Write the report as JSON to FILE (`-`: stdout, in place of the text).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

/// Run it.
pub fn run(a: EvalLandmarksArgs) -> Result<ExitCode, Box<dyn std::error::Error>> {
    let est = Estimator::new(EstimatorOptions {
        method: a.method,
        iris: !a.no_iris,
        mesh_passes: a.passes,
        ..EstimatorOptions::default()
    })?;
    let text = super::json::text_wanted(a.json.as_deref());
    // The text report, left out when the JSON goes to stdout.
    macro_rules! say {
        ($($arg:tt)*) => {
            if text {
                sayln!($($arg)*)
            }
        };
    }
    let mut all = Vec::new();
    let mut reports = Vec::new();
    for xml in &a.xml {
        let r = evaluate(&est, xml)?;
        if a.per_face {
            for f in &r.faces {
                match (f.nme, &f.error) {
                    (Some(n), _) => {
                        say!("{} #{}: NME {:.4}{}", f.image, f.index, n, if f.detected { "" } else { " (box-seeded)" })
                    }
                    (None, Some(e)) => say!("{} #{}: failed: {e}", f.image, f.index),
                    _ => say!("{} #{}: no shared points", f.image, f.index),
                }
            }
        }
        let ok = r.faces.iter().filter(|f| f.nme.is_some()).count();
        let det = r.faces.iter().filter(|f| f.detected).count();
        say!(
            "{}: method {}, {} faces, {ok} evaluated, {det} detected, mean NME {}, median {}",
            xml.display(),
            r.method,
            r.faces.len(),
            r.mean_nme.map_or("-".into(), |v| format!("{v:.4}")),
            r.median_nme.map_or("-".into(), |v| format!("{v:.4}"))
        );
        all.extend(r.faces.iter().filter_map(|f| f.nme));
        reports.push(r);
    }
    if a.xml.len() > 1 && !all.is_empty() {
        say!("overall: {} faces, mean NME {:.4}", all.len(), all.iter().sum::<f32>() / all.len() as f32);
    }
    if let Some(r) = reports.first() {
        let pp: Vec<String> = r.per_point.iter().map(|(id, e)| format!("{id} {e:.3}")).collect();
        say!("per point ({}): {}", a.xml.first().map(|p| p.display().to_string()).unwrap_or_default(), pp.join(", "));
    }
    if let Some(j) = &a.json {
        let text = serde_json::to_string_pretty(&reports)?;
        super::json::write(j, &text)?;
    }
    Ok(ExitCode::SUCCESS)
}
