//! `fba inspect FILE.wrl [--json FILE]`: meshes, feature points and what each FAP moves.

use std::path::PathBuf;

use clap::Args;
use glam::Vec3;

use crate::face::load::{load_file_with, LoadReport};
use crate::face::Avatar;
use crate::fap::FeaturePointId;

/// Arguments of `fba inspect`.
#[derive(Debug, Args)]
pub struct InspectArgs {
    /// VRML97 file (.wrl) to inspect.
    pub file: PathBuf,
    /// Write the report as JSON to FILE (`-`: stdout, in place of the text).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

/// One rendered Shape instance.
#[derive(Debug, serde::Serialize)]
pub struct MeshInfo {
    /// Shape DEF name (or generated `meshN`).
    pub name: String,
    /// Vertex count of its Coordinate.
    pub vertices: usize,
    /// Triangles after triangulating polygons.
    pub triangles: usize,
    /// World-space bounds `{min, max}` (None for a mesh without vertices).
    pub bounds: Option<Bounds>,
}

/// Axis-aligned box.
#[derive(Debug, serde::Serialize)]
pub struct Bounds {
    /// Minimum corner.
    pub min: [f32; 3],
    /// Maximum corner.
    pub max: [f32; 3],
}

/// What one FAP's FaceDefTables move.
#[derive(Debug, serde::Serialize)]
pub struct FapInfo {
    /// FAP number.
    pub fap: u8,
    /// FAP name (14496-2).
    pub name: String,
    /// Viseme / expression number for FAPs 1 and 2.
    pub high_level_select: Option<u8>,
    /// Meshes displaced (geometry names).
    pub meshes: Vec<String>,
    /// Transforms driven (names, or `#id`).
    pub transforms: Vec<String>,
}

/// The whole report.
#[derive(Debug, serde::Serialize)]
pub struct InspectReport {
    /// Rendered Shape instances.
    pub meshes: Vec<MeshInfo>,
    /// Labels of the FDP feature points present.
    pub feature_points: Vec<String>,
    /// One entry per FAP that has FaceDefTables.
    pub faps: Vec<FapInfo>,
    /// Whether FAPU could be measured from the feature points.
    pub fapu: Option<crate::fap::Fapu>,
    /// Shapes that are not IndexedFaceSets (not counted as meshes).
    pub skipped_shapes: Vec<String>,
}

/// Build the report for a loaded avatar.
pub fn report(avatar: &Avatar, load: &LoadReport) -> InspectReport {
    let meshes = avatar
        .instances
        .iter()
        // A loaded avatar's instances all name one of its geometries; an instance that does
        // not is left out of the report rather than indexed.
        .filter_map(|inst| {
            let g = avatar.geometries.get(inst.geometry)?;
            let m = avatar.world_matrix(inst.parent);
            let mut lo = Vec3::splat(f32::INFINITY);
            let mut hi = Vec3::splat(f32::NEG_INFINITY);
            for p in &g.positions {
                let w = m.transform_point3(*p);
                lo = lo.min(w);
                hi = hi.max(w);
            }
            Some(MeshInfo {
                name: g.name.clone(),
                vertices: g.positions.len(),
                triangles: g.triangles.len(),
                bounds: (!g.positions.is_empty()).then(|| Bounds { min: lo.to_array(), max: hi.to_array() }),
            })
        })
        .collect();
    let feature_points = avatar
        .feature_points
        .iter()
        .enumerate()
        .filter(|(_, p)| p.is_some())
        .filter_map(|(slot, _)| FeaturePointId::from_slot(slot).map(|id| id.to_string()))
        .collect();
    // One entry per FAP (per viseme / expression for FAPs 1 and 2), tables merged.
    let mut faps: Vec<FapInfo> = Vec::new();
    for t in &avatar.tables {
        let hls = (t.fap_id <= 2).then_some(t.high_level_select);
        let idx = match faps.iter().position(|f| f.fap == t.fap_id && f.high_level_select == hls) {
            Some(i) => i,
            None => {
                faps.push(FapInfo {
                    fap: t.fap_id,
                    name: crate::fap::tables::fap(t.fap_id).map(|f| f.name.to_string()).unwrap_or_default(),
                    high_level_select: hls,
                    meshes: Vec::new(),
                    transforms: Vec::new(),
                });
                faps.len() - 1
            }
        };
        // `idx` was just found in or pushed to `faps`.
        let Some(entry) = faps.get_mut(idx) else { continue };
        for m in &t.meshes {
            let name = avatar.geometries.get(m.geometry).map(|g| g.name.clone()).unwrap_or_default();
            if !entry.meshes.contains(&name) {
                entry.meshes.push(name);
            }
        }
        for d in &t.transforms {
            let name = avatar
                .transforms
                .get(d.transform)
                .and_then(|t| t.name.clone())
                .unwrap_or_else(|| format!("#{}", d.transform));
            if !entry.transforms.contains(&name) {
                entry.transforms.push(name);
            }
        }
    }
    InspectReport { meshes, feature_points, faps, fapu: avatar.fapu, skipped_shapes: load.skipped_shapes.clone() }
}

/// Run the command.
pub fn run(args: &InspectArgs, limits: &super::limits::InputLimits) -> Result<(), Box<dyn std::error::Error>> {
    let (avatar, load) = load_file_with(&args.file, &limits.vrml)?;
    let r = report(&avatar, &load);
    if let Some(j) = &args.json {
        super::json::write(j, &serde_json::to_string_pretty(&r)?)?;
    }
    if !super::json::text_wanted(args.json.as_deref()) {
        return Ok(());
    }
    sayln!("{}: {} mesh instance(s)", args.file.display(), r.meshes.len());
    for m in &r.meshes {
        let b = m
            .bounds
            .as_ref()
            .map(|b| {
                format!(
                    "[{:.4} {:.4} {:.4}] .. [{:.4} {:.4} {:.4}]",
                    b.min[0], b.min[1], b.min[2], b.max[0], b.max[1], b.max[2]
                )
            })
            .unwrap_or_else(|| "empty".into());
        sayln!("  {:<24} {:>8} vertices {:>8} triangles  {b}", m.name, m.vertices, m.triangles);
    }
    if !r.skipped_shapes.is_empty() {
        sayln!("  skipped (not IndexedFaceSet): {}", r.skipped_shapes.join(", "));
    }
    for c in &load.lenient {
        sayln!("  lenient form accepted: {c}");
    }
    sayln!(
        "feature points: {} of 84{}",
        r.feature_points.len(),
        if r.feature_points.is_empty() { String::new() } else { format!(" ({})", r.feature_points.join(" ")) }
    );
    match &r.fapu {
        Some(u) => {
            sayln!("FAPU: IRISD {:.6} ES {:.6} ENS {:.6} MNS {:.6} MW {:.6}", u.irisd, u.es, u.ens, u.mns, u.mw)
        }
        None => sayln!("FAPU: not measurable from the feature points"),
    }
    sayln!("FaceDefTables: {}", r.faps.len());
    for f in &r.faps {
        let sel = f.high_level_select.map(|s| format!(" select {s}")).unwrap_or_default();
        sayln!(
            "  FAP {:>2} {:<24}{sel} meshes [{}] transforms [{}]",
            f.fap,
            f.name,
            f.meshes.join(", "),
            f.transforms.join(", ")
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::MeshInstance;

    #[test]
    fn an_instance_without_geometry_is_left_out() {
        let mut avatar = crate::render::synthetic::avatar(&crate::render::synthetic::Options::default());
        let meshes = avatar.instances.len();
        avatar.instances.push(MeshInstance { geometry: avatar.geometries.len(), parent: None });
        let r = report(&avatar, &LoadReport::default());
        assert_eq!(r.meshes.len(), meshes);
        assert!(r.meshes.iter().all(|m| m.vertices > 0));
    }
}
