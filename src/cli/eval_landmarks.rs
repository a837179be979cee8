//! `fba eval-landmarks`: landmark accuracy against 68-point annotations (dlib XML, or PTS
//! files as 300-W distributes them).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::estimate::annotations::{pts_files_in, read_dlib_xml, read_pts_face, AnnotatedFace, PtsOrigin};
use crate::estimate::eval::evaluate;
use crate::estimate::EstimateError;
use crate::estimate::{Estimator, EstimatorOptions, Method};

/// Arguments of `fba eval-landmarks`.
#[derive(Debug, Args)]
pub struct EvalLandmarksArgs {
    /// Annotations, one or more: a dlib image-metadata XML (images are read from its folder),
    /// a PTS file (its image beside it: same stem, .png / .jpg / .jpeg), or a folder of PTS
    /// files. Each XML and each folder is one set; loose PTS files together form one set.
    #[arg(required = true, value_name = "ANNOTATIONS")]
    pub inputs: Vec<PathBuf>,
    /// How PTS coordinates count pixels: 1 (the first pixel is 1, as in 300-W) or 0.
    #[arg(long, default_value = "1", value_parser = |s: &str| s.parse::<PtsOrigin>())]
    pub pts_origin: PtsOrigin,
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
    let sets = annotation_sets(&a.inputs, a.pts_origin)?;
    for (name, faces) in &sets {
        let r = evaluate(&est, faces);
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
            name,
            r.method,
            r.faces.len(),
            r.mean_nme.map_or("-".into(), |v| format!("{v:.4}")),
            r.median_nme.map_or("-".into(), |v| format!("{v:.4}"))
        );
        all.extend(r.faces.iter().filter_map(|f| f.nme));
        reports.push(r);
    }
    if sets.len() > 1 && !all.is_empty() {
        say!("overall: {} faces, mean NME {:.4}", all.len(), all.iter().sum::<f32>() / all.len() as f32);
    }
    if let Some(r) = reports.first() {
        let pp: Vec<String> = r.per_point.iter().map(|(id, e)| format!("{id} {e:.3}")).collect();
        say!("per point ({}): {}", sets.first().map(|(n, _)| n.as_str()).unwrap_or_default(), pp.join(", "));
    }
    if let Some(j) = &a.json {
        let text = serde_json::to_string_pretty(&reports)?;
        super::json::write(j, &text)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The annotation sets named on the command line: (name, faces).
fn annotation_sets(inputs: &[PathBuf], origin: PtsOrigin) -> Result<Vec<(String, Vec<AnnotatedFace>)>, EstimateError> {
    let mut sets = Vec::new();
    let mut loose = Vec::new();
    for p in inputs {
        if p.is_dir() {
            let files = pts_files_in(p)?;
            if files.is_empty() {
                return Err(EstimateError::PointsFile {
                    path: p.clone(),
                    reason: "no .pts file in this folder".into(),
                });
            }
            let faces = files.iter().map(|f| read_pts_face(f, origin)).collect::<Result<Vec<_>, _>>()?;
            sets.push((p.display().to_string(), faces));
        } else if p.extension().is_some_and(|x| x.eq_ignore_ascii_case("pts")) {
            loose.push(read_pts_face(p, origin)?);
        } else {
            sets.push((p.display().to_string(), read_dlib_xml(p)?));
        }
    }
    if !loose.is_empty() {
        sets.push((format!("{} PTS files", loose.len()), loose));
    }
    Ok(sets)
}
