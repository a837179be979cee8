//! The generator: weights, motions, FaceDefMesh / FaceDefTransform tables, report.

use std::collections::BTreeMap;

use glam::Vec3;

use crate::face::{Avatar, FaceDefMesh, FaceDefTable, Geometry, MeshInstance, TransformDef, TransformNode};
use crate::fap::tables::{fp, FapUnit, FEATURE_POINTS};
use crate::fap::{Fapu, NUM_FEATURE_POINTS};

use self::context::Ctx;
use self::eyes::{contour_for, eyeball_for};
use self::reports::{high_reports_push, mesh_report, transform_reach};
use super::motion::{self};
use super::points::{resolve, PartRole, PointsFile};
use super::regions::{EyeFrame, FaceFrame, Region};
use super::report::{Anchor, FapReport, RigReport, Status};
use super::{highlevel, RigError};

mod context;
mod eyes;
mod faps;
mod reports;
mod shape;
mod topology;

pub use shape::{eval_mesh, falloff, smoothstep};
pub use topology::boundary_loops;

/// Result of rigging.
#[derive(Clone, Debug)]
pub struct RigOutput {
    /// The animatable avatar.
    pub avatar: Avatar,
    /// What was rigged.
    pub report: RigReport,
}

/// Eyeball sphere (centre and radius), from the eye meshes or estimated from the lid points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Eyeball {
    /// Centre.
    pub centre: Vec3,
    /// Radius.
    pub radius: f32,
}

/// Jaw pivot: this many chin-to-nose heights behind the chin, at the nose-bottom level. A pivot
/// further back than the condyles stands for the condyles' forward glide: the chin moves
/// mainly down (its backward motion is about 1/1.8 of its drop).
pub const JAW_PIVOT_BACK: f32 = 1.8;

/// Index of the head Transform (always the first).
pub const HEAD_TRANSFORM: usize = 0;

/// Rig a head: `geometries` in the face frame (no transforms), points and parts in `file`.
pub fn rig(geometries: Vec<Geometry>, file: &PointsFile) -> Result<RigOutput, RigError> {
    let setup = resolve(file, &geometries)?;
    let frame = FaceFrame::new(&setup)?;
    let mut fp_array = [None; NUM_FEATURE_POINTS];
    for (slot, p) in fp_array.iter_mut().zip(&setup.points) {
        *slot = p.map(|p| p.position.to_array());
    }
    let fapu = Fapu::from_feature_points(&fp_array).map_err(|e| RigError::Setup(e.to_string()))?;
    let skin = geometries.get(setup.skin).ok_or_else(|| RigError::Setup("no skin mesh".into()))?;
    let labels: Vec<Region> = skin.positions.iter().map(|p| frame.classify(*p)).collect();
    let eyeballs = [
        eyeball_for(&geometries, &setup, true, frame.eyes[0].as_ref()),
        eyeball_for(&geometries, &setup, false, frame.eyes[1].as_ref()),
    ];
    let loops = boundary_loops(skin);
    let contour = |eye: Option<&EyeFrame>, ball: Option<&Eyeball>| match (eye, ball) {
        (Some(e), Some(b)) => Some(contour_for(skin, &loops, e, b)),
        _ => None,
    };
    let contours =
        [contour(frame.eyes[0].as_ref(), eyeballs[0].as_ref()), contour(frame.eyes[1].as_ref(), eyeballs[1].as_ref())];
    let chin = setup.pos(fp(2, 1)).unwrap_or(Vec3::new(frame.mouth_cx, frame.nose_bottom_y - frame.es0, 0.0));
    let drop = frame.nose_bottom_y - chin.y;
    let jaw_pivot = Vec3::new(frame.mouth_cx, frame.nose_bottom_y, chin.z - JAW_PIVOT_BACK * drop);
    let ctx =
        Ctx { geos: &geometries, skin_geo: skin, setup: &setup, frame, fapu, labels, eyeballs, contours, jaw_pivot };

    // Transforms: head (centre 7.1), then the eyes present.
    let mut transforms = vec![TransformNode {
        name: Some("HEAD".into()),
        center: setup.pos(fp(7, 1)).unwrap_or(Vec3::ZERO),
        ..TransformNode::default()
    }];
    let mut eye_t: [Option<usize>; 2] = [None, None];
    for ((slot, ball), (role, name)) in
        eye_t.iter_mut().zip(ctx.eyeballs).zip([(PartRole::LeftEye, "LEFT_EYE"), (PartRole::RightEye, "RIGHT_EYE")])
    {
        if let (false, Some(ball)) = (setup.part(role).is_empty(), ball) {
            *slot = Some(transforms.len());
            transforms.push(TransformNode {
                name: Some(name.into()),
                parent: Some(HEAD_TRANSFORM),
                center: ball.centre,
                ..TransformNode::default()
            });
        }
    }
    let instances: Vec<MeshInstance> = (0..geometries.len())
        .map(|g| {
            let parent = if setup.part(PartRole::LeftEye).contains(&g) {
                eye_t[0]
            } else if setup.part(PartRole::RightEye).contains(&g) {
                eye_t[1]
            } else {
                Some(HEAD_TRANSFORM)
            };
            MeshInstance { geometry: g, parent }
        })
        .collect();

    let mut tables = Vec::new();
    let mut reports = Vec::new();
    let mut low: BTreeMap<u8, Vec<FaceDefMesh>> = BTreeMap::new();
    for n in 3..=68u8 {
        let Some(info) = motion::info(n) else { continue };
        let typical = info.default_i_range;
        let mut rep = FapReport {
            fap: n,
            high_level_select: 0,
            name: info.name.to_string(),
            unit: info.unit.name(),
            status: Status::Skipped,
            note: String::new(),
            feature_point: info.feature_point.map(|p| p.to_string()),
            anchor: None,
            borders: vec![],
            meshes: vec![],
            transforms: vec![],
            typical_range: typical,
            max_displacement: 0.0,
            feature_point_displacement: None,
        };
        match ctx.build(n) {
            Ok(b) => {
                let u = fapu.size(info.unit) as f32;
                rep.status = Status::Rigged;
                rep.note = b.note;
                rep.borders = b.borders;
                rep.anchor = b.anchor.map(|(g, v)| Anchor {
                    mesh: geometries.get(g).map(|m| m.name.clone()).unwrap_or_default(),
                    geometry: g,
                    vertex: v,
                });
                for m in &b.meshes {
                    rep.meshes.push(mesh_report(&ctx, &geometries, m));
                    for f in [typical as f32, -(typical as f32)] {
                        let d = eval_mesh(m, f, u);
                        rep.max_displacement =
                            rep.max_displacement.max(d.iter().map(|v| v.length()).fold(0.0, f32::max));
                    }
                    if let Some((g, v)) = b.anchor {
                        if m.geometry == g {
                            if let Some(k) = m.coord_index.iter().position(|&c| c == v) {
                                rep.feature_point_displacement =
                                    eval_mesh(m, typical as f32, u).get(k).map(|d| d.to_array());
                            }
                        }
                    }
                }
                for t in &b.transforms {
                    let name = transforms.get(t.transform).and_then(|t| t.name.clone()).unwrap_or_default();
                    rep.transforms.push(format!("{name} {:?}", t.def));
                    let reach = transform_reach(&geometries, &instances, &transforms, t.transform);
                    let amount = typical as f32 * u;
                    rep.max_displacement = match t.def {
                        TransformDef::Rotation { .. } => 2.0 * reach * (amount * 0.5).sin().abs(),
                        _ => amount.abs(),
                    };
                }
                low.insert(n, b.meshes.clone());
                tables.push(FaceDefTable {
                    fap_id: n,
                    high_level_select: 1,
                    meshes: b.meshes,
                    transforms: b.transforms,
                });
            }
            Err(why) => rep.note = why,
        }
        reports.push(rep);
    }

    // Visemes and expressions from low-level combinations.
    let mut high = Vec::new();
    for (fap_id, select, name, combo) in highlevel::definitions() {
        let (table, rep) = highlevel::build(fap_id, select, name, combo, &low, &fapu, &geometries, |m| {
            mesh_report(&ctx, &geometries, m)
        });
        if let Some(t) = table {
            high.push(t);
        }
        high_reports_push(&mut reports, rep);
    }
    let mut all_tables = high;
    all_tables.extend(tables);

    let mut skin_regions = BTreeMap::new();
    for l in &ctx.labels {
        *skin_regions.entry(l.name().to_string()).or_insert(0) += 1;
    }
    let vertices_total = geometries.iter().map(|g| g.positions.len()).sum();
    let feature_points: Vec<Option<Vec3>> = setup.points.iter().map(|p| p.map(|p| p.position)).collect();
    debug_assert_eq!(feature_points.len(), FEATURE_POINTS.len());
    let avatar =
        Avatar { geometries, transforms, instances, feature_points, tables: all_tables, fit: None, fapu: Some(fapu) };
    reports.sort_by_key(|r| (r.fap, r.high_level_select));
    Ok(RigOutput { avatar, report: RigReport { fapu, skin_regions, vertices_total, faps: reports } })
}

/// Unit of a FAP (for callers evaluating tables).
pub fn unit_of(n: u8) -> FapUnit {
    motion::info(n).map(|i| i.unit).unwrap_or(FapUnit::None)
}
