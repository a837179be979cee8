//! The generator: weights, motions, FaceDefMesh / FaceDefTransform tables, report.

use std::collections::BTreeMap;

use glam::{Quat, Vec3};

use crate::face::{
    Avatar, FaceDefMesh, FaceDefTable, FaceDefTransform, Geometry, MeshInstance, TransformDef, TransformNode,
};
use crate::fap::tables::{fp, FapUnit, FeaturePointId, FEATURE_POINTS};
use crate::fap::{Fapu, NUM_FEATURE_POINTS};

use super::motion::{self, Kind, Lip, JAW_REGIONS};
use super::points::{resolve, PartRole, PointsFile, RigSetup};
use super::regions::{EyeFrame, FaceFrame, Region};
use super::report::{Anchor, FapReport, MeshReport, RigReport, Status};
use super::{highlevel, RigError};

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

/// Smallest |slope| kept in a table (model units per FAP unit); smaller weights are dropped.
const MIN_WEIGHT: f32 = 1e-4;

/// 0 .. 1 cosine falloff, 1 at t = 0, 0 from t = 1.
pub fn falloff(t: f32) -> f32 {
    if t >= 1.0 {
        0.0
    } else {
        0.5 * (1.0 + (std::f32::consts::PI * t.max(0.0)).cos())
    }
}

/// Hermite smoothstep of x between a and b.
pub fn smoothstep(a: f32, b: f32, x: f32) -> f32 {
    let t = ((x - a) / (b - a).max(1e-9)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Displacements of a FaceDefMesh at FAP value `f` with unit size `u`, parallel to
/// `coord_index`: the engine's own evaluation of the seed's eq. 8-10
/// ([`crate::animate::deform::displacements_at`]), so the rig scales its tables by the
/// motion the player will show.
pub fn eval_mesh(mesh: &FaceDefMesh, f: f32, u: f32) -> Vec<Vec3> {
    crate::animate::deform::displacements_at(mesh, f64::from(f), f64::from(u))
}

/// A motion sampled at the borders, for one mesh: (vertex, displacement at each border).
struct Sampled {
    geometry: usize,
    borders: Vec<i32>,
    u: f32,
    rows: Vec<(u32, Vec<Vec3>)>,
}

impl Sampled {
    fn into_mesh(self) -> Option<FaceDefMesh> {
        let k = self.borders.len().checked_sub(1)?;
        let mut coord_index = Vec::new();
        let mut displacements = Vec::new();
        let intervals = || self.borders.iter().zip(self.borders.iter().skip(1));
        for (v, disp) in self.rows {
            // `disp` has one entry per border (built that way); a shorter row has no slope on
            // some interval and is dropped rather than misaligning the table.
            if disp.len() != k + 1 {
                continue;
            }
            let slopes: Vec<Vec3> = intervals()
                .zip(disp.iter().zip(disp.iter().skip(1)))
                .map(|((&b0, &b1), (&d0, &d1))| {
                    let df = (b1 - b0) as f32 * self.u;
                    (d1 - d0) / df
                })
                .collect();
            if slopes.iter().all(|s| s.length() * self.u < MIN_WEIGHT * self.u) {
                continue;
            }
            coord_index.push(v);
            displacements.extend(slopes);
        }
        if coord_index.is_empty() {
            return None;
        }
        Some(FaceDefMesh { geometry: self.geometry, interval_borders: self.borders, coord_index, displacements })
    }
}

/// A linear motion: slope = weight x direction on every interval.
fn linear(geometry: usize, borders: &[i32], weights: &[(u32, f32)], dir: Vec3) -> Option<FaceDefMesh> {
    let k = borders.len().checked_sub(1)?;
    let mut coord_index = Vec::new();
    let mut displacements = Vec::new();
    for &(v, w) in weights {
        if w.abs() < MIN_WEIGHT {
            continue;
        }
        coord_index.push(v);
        displacements.extend(std::iter::repeat_n(dir * w, k));
    }
    (!coord_index.is_empty()).then(|| FaceDefMesh {
        geometry,
        interval_borders: borders.to_vec(),
        coord_index,
        displacements,
    })
}

/// Linear per-vertex slopes (the same on every interval).
fn linear_field(geometry: usize, borders: &[i32], slopes: &[(u32, Vec3)]) -> Option<FaceDefMesh> {
    let k = borders.len().checked_sub(1)?;
    let mut coord_index = Vec::new();
    let mut displacements = Vec::new();
    for &(v, s) in slopes {
        if s.length() < MIN_WEIGHT {
            continue;
        }
        coord_index.push(v);
        displacements.extend(std::iter::repeat_n(s, k));
    }
    (!coord_index.is_empty()).then(|| FaceDefMesh {
        geometry,
        interval_borders: borders.to_vec(),
        coord_index,
        displacements,
    })
}

/// Rotation of p about the x axis through `pivot` by `angle` (right-handed: +angle moves +z
/// points toward -y).
fn rotate_x(p: Vec3, pivot: Vec3, angle: f32) -> Vec3 {
    Quat::from_rotation_x(angle) * (p - pivot) + pivot
}

/// The rotation about the x axis through `pivot` that moves `point` by `dy` in y, keeping its
/// distance to the axis (asin branch with z > 0: the point stays in front of the axis).
fn angle_for_dy(point: Vec3, pivot: Vec3, dy: f32) -> f32 {
    let rel = point - pivot;
    let r = (rel.y * rel.y + rel.z * rel.z).sqrt().max(1e-9);
    let psi0 = rel.y.atan2(rel.z);
    let psi1 = ((rel.y + dy) / r).clamp(-1.0, 1.0).asin();
    psi0 - psi1
}

/// Piecewise-linear function over sorted (x, y) samples, clamped at the ends.
fn interp(samples: &[(f32, f32)], x: f32) -> f32 {
    let (Some(first), Some(last)) = (samples.first(), samples.last()) else { return 0.0 };
    if x <= first.0 {
        return first.1;
    }
    if x >= last.0 {
        return last.1;
    }
    for w in samples.windows(2) {
        if let [a, b] = w {
            if x <= b.0 {
                let t = (x - a.0) / (b.0 - a.0).max(1e-9);
                return a.1 + t * (b.1 - a.1);
            }
        }
    }
    last.1
}

/// Boundary loops of a triangle mesh (edges used by one triangle), as vertex lists.
pub fn boundary_loops(g: &Geometry) -> Vec<Vec<u32>> {
    let mut count: BTreeMap<(u32, u32), u32> = BTreeMap::new();
    for t in &g.triangles {
        let &[t0, t1, t2] = t;
        for (a, b) in [(t0, t1), (t1, t2), (t2, t0)] {
            *count.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let mut adj: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
    for (&(a, b), &c) in &count {
        if c == 1 {
            adj.entry(a).or_default().push(b);
            adj.entry(b).or_default().push(a);
        }
    }
    let mut seen = std::collections::BTreeSet::new();
    let mut loops = Vec::new();
    for &start in adj.keys() {
        if seen.contains(&start) {
            continue;
        }
        let mut lp = vec![start];
        seen.insert(start);
        let mut cur = start;
        loop {
            let next = adj.get(&cur).and_then(|n| n.iter().find(|v| !seen.contains(v)).copied());
            let Some(n) = next else { break };
            seen.insert(n);
            lp.push(n);
            cur = n;
        }
        loops.push(lp);
    }
    loops
}

/// Bounding-box centre and half extent of some geometries.
fn bounds(geos: &[&Geometry]) -> Option<(Vec3, Vec3)> {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for g in geos {
        for p in &g.positions {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
    }
    lo.x.is_finite().then(|| ((lo + hi) * 0.5, (hi - lo) * 0.5))
}

/// Position of vertex `v` of `geo`, or an error naming it.
fn vertex(geo: &Geometry, v: u32) -> Result<Vec3, String> {
    geo.positions
        .get(v as usize)
        .copied()
        .ok_or_else(|| format!("vertex {v} outside mesh {} of {} vertices", geo.name, geo.positions.len()))
}

/// The left (`left`) or right member of a per-eye pair.
fn eye_side<T>(pair: &[T; 2], left: bool) -> &T {
    let [l, r] = pair;
    if left {
        l
    } else {
        r
    }
}

/// Everything the per-FAP builders need.
struct Ctx<'a> {
    geos: &'a [Geometry],
    /// `geos[setup.skin]`.
    skin_geo: &'a Geometry,
    setup: &'a RigSetup,
    frame: FaceFrame,
    fapu: Fapu,
    labels: Vec<Region>,
    eyeballs: [Option<Eyeball>; 2],
    /// Per eye: upper and lower contour samples (x, psi) and (x, y), sorted by x.
    contours: [Option<EyeContour>; 2],
    jaw_pivot: Vec3,
}

#[derive(Clone, Debug)]
struct EyeContour {
    upper_psi: Vec<(f32, f32)>,
    lower_psi: Vec<(f32, f32)>,
    upper_y: Vec<(f32, f32)>,
    lower_y: Vec<(f32, f32)>,
    x_range: (f32, f32),
}

/// A built low-level table and its report details.
struct Built {
    meshes: Vec<FaceDefMesh>,
    transforms: Vec<FaceDefTransform>,
    anchor: Option<(usize, u32)>,
    borders: Vec<i32>,
    note: String,
}

impl Ctx<'_> {
    fn skin(&self) -> &Geometry {
        self.skin_geo
    }

    /// Geometry `g`, or an error naming it.
    fn geo(&self, g: usize) -> Result<&Geometry, String> {
        self.geos.get(g).ok_or_else(|| format!("mesh {g} does not exist ({} meshes)", self.geos.len()))
    }

    fn es0(&self) -> f32 {
        self.frame.es0
    }

    /// The vertex a feature point is tied to in geometry `g`: the vertex it was given as, or
    /// the nearest vertex passing `filter`.
    fn anchor(&self, id: FeaturePointId, g: usize, filter: &dyn Fn(u32) -> bool) -> Option<u32> {
        let p = self.setup.get(id)?;
        if let Some((pg, v)) = p.vertex {
            if pg == g {
                return Some(v);
            }
        }
        let geo = self.geos.get(g)?;
        geo.positions
            .iter()
            .enumerate()
            .filter(|(i, _)| filter(*i as u32))
            .min_by(|a, b| a.1.distance_squared(p.position).total_cmp(&b.1.distance_squared(p.position)))
            .map(|(i, _)| i as u32)
    }

    /// The jaw weight field at p (label None = not a skin vertex: no region check, no lateral fade).
    fn jaw_weight(&self, p: Vec3, label: Option<Region>) -> f32 {
        let f = &self.frame;
        let es = f.es0;
        let below = f.mouth_y(p.x) - p.y;
        if below <= 0.0 {
            return 0.0;
        }
        let Some(label) = label else { return smoothstep(0.0, 0.1 * es, below) };
        if !JAW_REGIONS.contains(&label) {
            return 0.0;
        }
        let dx = f.mouth_dx(p.x);
        let c = f.corner_x;
        let t = ((dx - 0.9 * c) / (0.1 * es)).clamp(0.0, 1.0);
        let sv = 1.0 + t * (smoothstep(0.0, 0.18 * es, below) - 1.0);
        let lat_end = (f.jaw_corner_x * 1.15).max(1.2 * c + 0.1 * es);
        let s_lat = 1.0 - smoothstep(1.1 * c, lat_end, dx);
        let s_z = smoothstep(f.back_z, f.back_z + 0.3 * es, p.z);
        sv * s_lat * s_z
    }

    /// Per-vertex jaw weights for each jaw-following geometry.
    fn jaw_weights(&self) -> Vec<(usize, Vec<(u32, f32)>)> {
        let mut out = Vec::new();
        let skin = self.skin();
        let w: Vec<(u32, f32)> = skin
            .positions
            .iter()
            .enumerate()
            .map(|(i, p)| (i as u32, self.jaw_weight(*p, self.labels.get(i).copied())))
            .collect();
        out.push((self.setup.skin, w));
        for role in [PartRole::LowerTeeth, PartRole::Tongue] {
            for &g in self.setup.part(role) {
                let n = self.geos.get(g).map(|g| g.positions.len()).unwrap_or(0);
                out.push((g, (0..n as u32).map(|i| (i, 1.0)).collect()));
            }
        }
        for &g in self.setup.part(PartRole::Mouth) {
            if let Some(geo) = self.geos.get(g) {
                let w = geo.positions.iter().enumerate().map(|(i, p)| (i as u32, self.jaw_weight(*p, None))).collect();
                out.push((g, w));
            }
        }
        out
    }

    fn build(&self, n: u8) -> Result<Built, String> {
        let info = motion::info(n).ok_or("no such FAP")?;
        let kind = motion::kind(n).ok_or("no rig rule")?;
        let borders = motion::borders(info, &kind);
        let u = self.fapu.size(info.unit) as f32;
        let skin = self.setup.skin;
        let dir = info.positive_direction.unit_vector().map(Vec3::from_array);
        let need_fp = |id: Option<FeaturePointId>| -> Result<FeaturePointId, String> {
            let id = id.ok_or("FAP has no feature point")?;
            if self.setup.get(id).is_none() {
                return Err(format!("feature point {id} is absent"));
            }
            Ok(id)
        };
        match kind {
            Kind::Radial { radius, regions, lip } => {
                let id = need_fp(info.feature_point)?;
                let dir = dir.ok_or("FAP has no translational direction")?;
                let allowed = |v: u32| self.labels.get(v as usize).is_some_and(|l| regions.contains(l));
                let a = self.anchor(id, skin, &allowed).ok_or(format!("no vertex of {regions:?} near {id}"))?;
                let geo = self.skin();
                let centre = vertex(geo, a)?;
                if !allowed(a) {
                    return Err(format!("feature point {id} lies outside its regions {regions:?}"));
                }
                let r = radius * self.es0();
                let fp_dx = self.frame.mouth_dx(centre.x);
                let raw = |i: usize, p: Vec3| -> f32 {
                    if !allowed(i as u32) {
                        return 0.0;
                    }
                    let mut w = falloff(p.distance(centre) / r);
                    if lip != Lip::None {
                        let dx = self.frame.mouth_dx(p.x);
                        if dx > fp_dx {
                            w *= 1.0 - smoothstep(fp_dx, self.frame.corner_x.max(fp_dx + 1e-6), dx);
                        }
                    }
                    w
                };
                let wa = raw(a as usize, centre).max(1e-9);
                let weights: Vec<(u32, f32)> = geo
                    .positions
                    .iter()
                    .enumerate()
                    .map(|(i, p)| (i as u32, if i as u32 == a { 1.0 } else { (raw(i, *p) / wa).min(1.0) }))
                    .collect();
                let mesh = linear(skin, &borders, &weights, dir).ok_or("no vertex moves")?;
                Ok(Built {
                    meshes: vec![mesh],
                    transforms: vec![],
                    anchor: Some((skin, a)),
                    borders,
                    note: format!("translation, cosine falloff radius {radius} ES0 in {}", region_list(regions)),
                })
            }
            Kind::JawOpen | Kind::JawTranslate => {
                let id = need_fp(info.feature_point)?;
                let a = self
                    .anchor(id, skin, &|v| self.labels.get(v as usize) == Some(&Region::Chin))
                    .ok_or("no chin vertex")?;
                let jaw = self.jaw_weights();
                let wa = jaw.first().and_then(|(_, w)| w.get(a as usize)).map(|x| x.1).unwrap_or(0.0);
                if wa <= 0.0 {
                    return Err(format!("feature point {id} gets no jaw weight"));
                }
                let mut meshes = Vec::new();
                if kind == Kind::JawTranslate {
                    let dir = dir.ok_or("no direction")?;
                    for (g, w) in jaw {
                        let w: Vec<(u32, f32)> =
                            w.into_iter().map(|(v, x)| (v, (x / if g == skin { wa } else { 1.0 }).min(1.0))).collect();
                        meshes.extend(linear(g, &borders, &w, dir));
                    }
                    return Ok(Built {
                        meshes,
                        transforms: vec![],
                        anchor: Some((skin, a)),
                        borders,
                        note: "jaw translation with the jaw weights".into(),
                    });
                }
                let chin = vertex(self.skin(), a)?;
                let pivot = self.jaw_pivot;
                for (g, w) in jaw {
                    let geo = self.geo(g)?;
                    // `jaw_weights` lists the vertices of `geo` by their own indices.
                    let rows: Vec<(u32, Vec<Vec3>)> = w
                        .into_iter()
                        .filter(|(_, x)| *x > MIN_WEIGHT)
                        .filter_map(|(v, x)| {
                            let x = if g == skin { (x / wa).min(1.0) } else { x };
                            let p = *geo.positions.get(v as usize)?;
                            let disp = borders
                                .iter()
                                .map(|&b| {
                                    let ang = angle_for_dy(chin, pivot, -(b as f32) * u);
                                    rotate_x(p, pivot, x * ang) - p
                                })
                                .collect();
                            Some((v, disp))
                        })
                        .collect();
                    meshes.extend(Sampled { geometry: g, borders: borders.clone(), u, rows }.into_mesh());
                }
                Ok(Built {
                    meshes,
                    transforms: vec![],
                    anchor: Some((skin, a)),
                    borders,
                    note: format!(
                        "rotation about the jaw axis (x through {:.3} {:.3} {:.3}), chin y drop = F x MNS at every border",
                        pivot.x, pivot.y, pivot.z
                    ),
                })
            }
            Kind::Eyelid { upper, left } => {
                let id = need_fp(info.feature_point)?;
                let eye = eye_side(&self.frame.eyes, left).ok_or("eye corner points missing")?;
                let ball = eye_side(&self.eyeballs, left).ok_or("no eyeball")?;
                let contour = eye_side(&self.contours, left).as_ref().ok_or("no eye contour")?;
                let region = match (upper, left) {
                    (true, true) => Region::UpperEyelidLeft,
                    (true, false) => Region::UpperEyelidRight,
                    (false, true) => Region::LowerEyelidLeft,
                    (false, false) => Region::LowerEyelidRight,
                };
                let allowed = |v: u32| self.labels.get(v as usize) == Some(&region);
                let a = self.anchor(id, skin, &allowed).ok_or("no eyelid vertex")?;
                if !allowed(a) {
                    return Err(format!("feature point {id} lies outside region {}", region.name()));
                }
                let geo = self.skin();
                let fpp = vertex(geo, a)?;
                let need = |x: f32| -> f32 {
                    if x < contour.x_range.0 || x > contour.x_range.1 {
                        return 0.0;
                    }
                    (interp(&contour.upper_psi, x) - interp(&contour.lower_psi, x)).max(0.0)
                };
                let need_a = need(fpp.x).max(1e-6);
                let rows: Vec<(u32, Vec<Vec3>)> = geo
                    .positions
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| allowed(*i as u32))
                    .filter_map(|(i, p)| {
                        let ratio = if i as u32 == a { 1.0 } else { (need(p.x) / need_a).min(1.5) };
                        let t = if upper {
                            let y0 = interp(&contour.upper_y, p.x);
                            (p.y - y0) / (eye.lid_top(p.x) - y0).max(1e-6)
                        } else {
                            let y0 = interp(&contour.lower_y, p.x);
                            (y0 - p.y) / (y0 - eye.lid_bottom(p.x)).max(1e-6)
                        };
                        let w = if i as u32 == a { 1.0 } else { ratio * (1.0 - smoothstep(0.0, 1.0, t)) };
                        (w > MIN_WEIGHT).then(|| {
                            let disp = borders
                                .iter()
                                .map(|&b| {
                                    let dy = if upper { -(b as f32) * u } else { b as f32 * u };
                                    let ang = angle_for_dy(fpp, ball.centre, dy);
                                    rotate_x(*p, ball.centre, w * ang) - *p
                                })
                                .collect();
                            (i as u32, disp)
                        })
                    })
                    .collect();
                let mesh = Sampled { geometry: skin, borders: borders.clone(), u, rows }
                    .into_mesh()
                    .ok_or("no vertex moves")?;
                let _ = eye;
                Ok(Built {
                    meshes: vec![mesh],
                    transforms: vec![],
                    anchor: Some((skin, a)),
                    borders,
                    note: format!(
                        "rotation over the eyeball (centre {:.3} {:.3} {:.3}, radius {:.3}); closes at F = 1024",
                        ball.centre.x, ball.centre.y, ball.centre.z, ball.radius
                    ),
                })
            }
            Kind::TongueTip | Kind::TongueBody | Kind::TongueRoll => {
                let id = need_fp(info.feature_point)?;
                let &g = self.setup.part(PartRole::Tongue).first().ok_or("no tongue mesh")?;
                let geo = self.geo(g)?;
                let a = self.anchor(id, g, &|_| true).ok_or("empty tongue mesh")?;
                let pa = vertex(geo, a)?;
                let (lo_z, hi_z) =
                    geo.positions.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), p| (l.min(p.z), h.max(p.z)));
                let len = (hi_z - lo_z).max(1e-6);
                let body = self.setup.pos(fp(6, 2)).unwrap_or(pa);
                let slopes: Vec<(u32, Vec3)> = match kind {
                    Kind::TongueTip => {
                        let dir = dir.ok_or("no direction")?;
                        let wa = smoothstep(0.25, 1.0, (pa.z - lo_z) / len).max(1e-6);
                        geo.positions
                            .iter()
                            .enumerate()
                            .map(|(i, p)| {
                                let w = if i as u32 == a {
                                    1.0
                                } else {
                                    (smoothstep(0.25, 1.0, (p.z - lo_z) / len) / wa).min(1.0)
                                };
                                (i as u32, dir * w)
                            })
                            .collect()
                    }
                    Kind::TongueBody => {
                        let dir = dir.ok_or("no direction")?;
                        geo.positions
                            .iter()
                            .enumerate()
                            .map(|(i, p)| {
                                let w = if i as u32 == a { 1.0 } else { falloff(p.distance(pa) / (0.7 * len)) };
                                (i as u32, dir * w)
                            })
                            .collect()
                    }
                    _ => geo
                        .positions
                        .iter()
                        .enumerate()
                        .map(|(i, p)| (i as u32, Vec3::Y * (p.x - body.x).abs()))
                        .collect(),
                };
                let mesh = linear_field(g, &borders, &slopes).ok_or("no vertex moves")?;
                let note = match kind {
                    Kind::TongueRoll => "borders rise by |x - 6.2.x| x angle (concave upward)".into(),
                    _ => "tongue translation with a falloff along the tongue".to_string(),
                };
                Ok(Built { meshes: vec![mesh], transforms: vec![], anchor: Some((g, a)), borders, note })
            }
            Kind::Pupil { left } => {
                let id = need_fp(info.feature_point)?;
                let role = if left { PartRole::LeftEye } else { PartRole::RightEye };
                let (g, geo) = self
                    .setup
                    .part(role)
                    .iter()
                    .filter_map(|&g| self.geos.get(g).map(|geo| (g, geo)))
                    .find(|(_, geo)| geo.name.to_ascii_lowercase().contains("pupil"))
                    .ok_or("no pupil mesh (a part mesh whose name contains 'pupil')")?;
                let n = geo.positions.len().max(1) as f32;
                let c = geo.positions.iter().copied().sum::<Vec3>() / n;
                let rim = geo.positions.iter().map(|p| (*p - c).truncate().length()).fold(0.0, f32::max).max(1e-6);
                let slopes: Vec<(u32, Vec3)> = geo
                    .positions
                    .iter()
                    .enumerate()
                    .map(|(i, p)| {
                        let d = (*p - c).truncate() / rim * 0.5;
                        (i as u32, Vec3::new(d.x, d.y, 0.0))
                    })
                    .collect();
                let mesh = linear_field(g, &borders, &slopes).ok_or("pupil has no rim")?;
                let _ = id;
                Ok(Built {
                    meshes: vec![mesh],
                    transforms: vec![],
                    anchor: None,
                    borders,
                    note: "pupil rim grows radially: diameter + F x IRISD".into(),
                })
            }
            Kind::EyeRotation { left, axis } => {
                let t = self.eye_transform(left).ok_or("no eye meshes")?;
                Ok(Built {
                    meshes: vec![],
                    transforms: vec![FaceDefTransform {
                        transform: t,
                        def: TransformDef::Rotation { axis: Vec3::from_array(axis), angle_factor: 1.0 },
                    }],
                    anchor: None,
                    borders: vec![],
                    note: "FaceDefTransform rotation of the eyeball Transform".into(),
                })
            }
            Kind::EyeThrust { left } => {
                let t = self.eye_transform(left).ok_or("no eye meshes")?;
                Ok(Built {
                    meshes: vec![],
                    transforms: vec![FaceDefTransform { transform: t, def: TransformDef::Translation(Vec3::Z) }],
                    anchor: None,
                    borders: vec![],
                    note: "FaceDefTransform translation of the eyeball Transform".into(),
                })
            }
            Kind::HeadRotation { axis } => {
                if self.setup.pos(fp(7, 1)).is_none() {
                    return Err("feature point 7.1 (centre of head rotation) is absent".into());
                }
                Ok(Built {
                    meshes: vec![],
                    transforms: vec![FaceDefTransform {
                        transform: HEAD_TRANSFORM,
                        def: TransformDef::Rotation { axis: Vec3::from_array(axis), angle_factor: 1.0 },
                    }],
                    anchor: None,
                    borders: vec![],
                    note: "FaceDefTransform rotation of the head Transform (centre 7.1)".into(),
                })
            }
        }
    }

    fn eye_transform(&self, left: bool) -> Option<usize> {
        let role = if left { PartRole::LeftEye } else { PartRole::RightEye };
        if self.setup.part(role).is_empty() || eye_side(&self.eyeballs, left).is_none() {
            return None;
        }
        // Transform 0 is the head; the eyes follow when present.
        let has_left = !self.setup.part(PartRole::LeftEye).is_empty();
        Some(if left || !has_left { 1 } else { 2 })
    }
}

/// Jaw pivot: this many chin-to-nose heights behind the chin, at the nose-bottom level. A pivot
/// further back than the condyles stands for the condyles' forward glide: the chin moves
/// mainly down (its backward motion is about 1/1.8 of its drop).
pub const JAW_PIVOT_BACK: f32 = 1.8;

/// Index of the head Transform (always the first).
pub const HEAD_TRANSFORM: usize = 0;

fn region_list(r: &[Region]) -> String {
    r.iter().map(|r| r.name()).collect::<Vec<_>>().join(", ")
}

fn eyeball_for(geos: &[Geometry], setup: &RigSetup, left: bool, eye: Option<&EyeFrame>) -> Option<Eyeball> {
    let role = if left { PartRole::LeftEye } else { PartRole::RightEye };
    let parts: Vec<&Geometry> = setup.part(role).iter().filter_map(|&g| geos.get(g)).collect();
    if let Some(first) = parts.first() {
        let (c, h) = bounds(&[first])?;
        return Some(Eyeball { centre: c, radius: h.x.max(h.y) });
    }
    let e = eye?;
    let r = 1.05 * e.half_width();
    let pupil = setup.pos(if left { fp(3, 5) } else { fp(3, 6) }).unwrap_or(e.centre());
    Some(Eyeball { centre: pupil - Vec3::Z * r, radius: r })
}

fn contour_for(skin: &Geometry, loops: &[Vec<u32>], eye: &EyeFrame, ball: &Eyeball) -> EyeContour {
    let c = eye.centre();
    let hw = eye.half_width();
    let lp = loops
        .iter()
        .filter(|l| l.len() >= 4)
        .map(|l| {
            let n = l.len() as f32;
            let m = l.iter().filter_map(|&v| skin.positions.get(v as usize)).copied().sum::<Vec3>() / n;
            (l, (m - c).truncate().length())
        })
        .filter(|(_, d)| *d < 0.5 * hw)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(l, _)| l.iter().filter_map(|&v| skin.positions.get(v as usize)).copied().collect::<Vec<Vec3>>());
    let pts = lp.unwrap_or_else(|| vec![eye.outer, eye.upper, eye.inner, eye.lower]);
    let psi = |p: Vec3| (p.y - ball.centre.y).atan2(p.z - ball.centre.z);
    let mut up: Vec<Vec3> = pts.iter().copied().filter(|p| p.y >= eye.line_y(p.x)).collect();
    let mut lo: Vec<Vec3> = pts.iter().copied().filter(|p| p.y <= eye.line_y(p.x)).collect();
    for v in [&mut up, &mut lo] {
        for corner in [eye.outer, eye.inner] {
            if !v.iter().any(|p| p.distance(corner) < 1e-6) {
                v.push(corner);
            }
        }
        v.sort_by(|a, b| a.x.total_cmp(&b.x));
    }
    let x_range = (eye.outer.x.min(eye.inner.x), eye.outer.x.max(eye.inner.x));
    EyeContour {
        upper_psi: up.iter().map(|p| (p.x, psi(*p))).collect(),
        lower_psi: lo.iter().map(|p| (p.x, psi(*p))).collect(),
        upper_y: up.iter().map(|p| (p.x, p.y)).collect(),
        lower_y: lo.iter().map(|p| (p.x, p.y)).collect(),
        x_range,
    }
}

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

fn high_reports_push(reports: &mut Vec<FapReport>, rep: FapReport) {
    reports.push(rep);
}

fn transform_reach(geos: &[Geometry], inst: &[MeshInstance], transforms: &[TransformNode], t: usize) -> f32 {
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

fn mesh_report(ctx: &Ctx<'_>, geos: &[Geometry], m: &FaceDefMesh) -> MeshReport {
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

/// Unit of a FAP (for callers evaluating tables).
pub fn unit_of(n: u8) -> FapUnit {
    motion::info(n).map(|i| i.unit).unwrap_or(FapUnit::None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eval_mesh_evaluates_zero_inside_a_segment() {
        // 0 inside [-100, 50]: the segment contributes from 0 only (seed eq. 8).
        let m = FaceDefMesh {
            geometry: 0,
            interval_borders: vec![-100, 50, 300],
            coord_index: vec![7],
            displacements: vec![Vec3::X, Vec3::Y],
        };
        let at = |f: f32| eval_mesh(&m, f, 2.0)[0];
        assert_eq!(at(0.0), Vec3::ZERO);
        assert!((at(100.0) - Vec3::new(100.0, 100.0, 0.0)).length() < 1e-3);
        assert!((at(-80.0) - Vec3::new(-160.0, 0.0, 0.0)).length() < 1e-3);
    }

    #[test]
    fn rotation_angle_gives_the_requested_drop() {
        let pivot = Vec3::new(0.0, 1.0, -5.0);
        let p = Vec3::new(0.3, -4.0, 3.0);
        for dy in [-0.5f32, -0.1, 0.2] {
            let a = angle_for_dy(p, pivot, dy);
            let q = rotate_x(p, pivot, a);
            assert!((q.y - p.y - dy).abs() < 1e-5, "dy {dy}: got {}", q.y - p.y);
            assert!((q.distance(pivot) - p.distance(pivot)).abs() < 1e-5);
        }
        assert!(angle_for_dy(p, pivot, -0.1) > 0.0, "downward = positive rotation about +x");
    }

    #[test]
    fn falloff_and_smoothstep_are_bounded_and_monotone() {
        let mut last = 1.0;
        for i in 0..=20 {
            let w = falloff(i as f32 / 16.0);
            assert!((0.0..=1.0).contains(&w) && w <= last);
            last = w;
        }
        assert_eq!(falloff(0.0), 1.0);
        assert_eq!(falloff(1.0), 0.0);
        assert_eq!(smoothstep(0.0, 1.0, -1.0), 0.0);
        assert_eq!(smoothstep(0.0, 1.0, 2.0), 1.0);
    }

    #[test]
    fn boundary_loop_of_a_quad_strip() {
        let g = Geometry {
            name: "q".into(),
            coord_def: None,
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            corner_uvs: None,
            normals: None,
            crease_angle: 0.0,
            solid: false,
            material: Default::default(),
        };
        let loops = boundary_loops(&g);
        assert_eq!(loops.len(), 1);
        assert_eq!(loops[0].len(), 4);
    }
}
