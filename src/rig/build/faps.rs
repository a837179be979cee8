//! The per-FAP rules: one low-level table (FaceDefMesh / FaceDefTransform) per FAP.

use glam::Vec3;

use crate::face::{FaceDefTransform, TransformDef};
use crate::fap::tables::{fp, FeaturePointId};

use super::context::{eye_side, Built, Ctx};
use super::shape::{angle_for_dy, falloff, interp, linear, linear_field, rotate_x, smoothstep, Sampled, MIN_WEIGHT};
use super::topology::vertex;
use super::HEAD_TRANSFORM;
use crate::rig::motion::{self, Kind, Lip};
use crate::rig::points::PartRole;
use crate::rig::regions::Region;

impl Ctx<'_> {
    pub(super) fn build(&self, n: u8) -> Result<Built, String> {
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
}

pub(super) fn region_list(r: &[Region]) -> String {
    r.iter().map(|r| r.name()).collect::<Vec<_>>().join(", ")
}
