//! Per-FAP and per-mesh reports of a rig.

use std::collections::BTreeMap;

use crate::face::{FaceDefMesh, Geometry, MeshInstance, TransformNode};

use super::context::Ctx;
use crate::rig::report::{FapReport, MeshReport};

pub(super) fn high_reports_push(reports: &mut Vec<FapReport>, rep: FapReport) {
    reports.push(rep);
}

pub(super) fn transform_reach(geos: &[Geometry], inst: &[MeshInstance], transforms: &[TransformNode], t: usize) -> f32 {
    let Some(node) = transforms.get(t) else { return 0.0 };
    let below = |mut p: Option<usize>| {
        let mut guard = 0;
        while let Some(x) = p {
            if x == t {
                return true;
            }
            p = transforms.get(x).and_then(|n| n.parent);
            guard += 1;
            if guard > transforms.len() {
                break;
            }
        }
        false
    };
    inst.iter()
        .filter(|i| below(i.parent))
        .filter_map(|i| geos.get(i.geometry))
        .flat_map(|g| g.positions.iter())
        .map(|p| p.distance(node.center))
        .fold(0.0, f32::max)
}

pub(super) fn mesh_report(ctx: &Ctx<'_>, geos: &[Geometry], m: &FaceDefMesh) -> MeshReport {
    let mut regions = BTreeMap::new();
    if m.geometry == ctx.setup.skin {
        for &v in &m.coord_index {
            if let Some(l) = ctx.labels.get(v as usize) {
                *regions.entry(l.name().to_string()).or_insert(0) += 1;
            }
        }
    } else {
        let role = ctx
            .setup
            .parts
            .iter()
            .find(|(_, g)| g.contains(&m.geometry))
            .map(|(r, _)| format!("{r:?}"))
            .unwrap_or_else(|| "other".into());
        regions.insert(role, m.coord_index.len());
    }
    MeshReport {
        mesh: geos.get(m.geometry).map(|g| g.name.clone()).unwrap_or_default(),
        vertices: m.coord_index.len(),
        regions,
    }
}
