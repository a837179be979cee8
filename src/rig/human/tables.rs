//! FaceDefTables of the sample human from the face units ([`super::faps`]).
//!
//! A unit FAP side with nominal value V and weighted units D (metres) gets the slope
//! D / (V x FAPU) on its interval: borders [-Vn, 0, Vp] (or [0, Vp], [-Vn, 0] with one side),
//! so the engine's piecewise-linear deformation gives exactly D at F = V (and -Vn gives the
//! negative side's units). Beyond the borders the engine extends the outer interval.

use std::collections::BTreeMap;

use glam::Vec3;

use crate::face::{FaceDefMesh, FaceDefTransform, TransformDef};
use crate::fap::tables::{fap, FeaturePointId};
use crate::fap::{FapUnit, Fapu};

use super::assemble::{Assembly, SCALE};
use super::faps::{BrowPart, Motion, Nominal, Part, Side, Term, UnitFap, Zone, OTHER_FAPS};
use super::obj::BaseMesh;
use super::points::Points;
use super::target::Target;
use super::HumanError;

/// Borders of the linear geometric motions (FAP units; the engine extends beyond them).
pub const LINEAR_RANGE: i32 = 512;
/// Motions below this (metres, at the nominal value or the border) are left out of the tables.
pub const MIN_DISPLACEMENT: f32 = 1e-5;

/// Transforms the tables drive.
#[derive(Clone, Copy, Debug)]
pub struct Rig {
    /// The HEAD Transform (centre 7.1).
    pub head: usize,
    /// LEFT_EYE, RIGHT_EYE Transforms (centres at the eye joints).
    pub eyes: [usize; 2],
}

/// Everything the builder reads.
pub struct Ctx<'a> {
    /// Base mesh (file units).
    pub mesh: &'a BaseMesh,
    /// Assembled geometries.
    pub asm: &'a Assembly,
    /// Feature points.
    pub points: &'a Points,
    /// Units measured from them.
    pub fapu: Fapu,
    /// Face units by name.
    pub units: &'a BTreeMap<String, Target>,
    /// Driven transforms.
    pub rig: Rig,
    /// Points whose motion along an axis other FAPs read ([`super::crosstalk`]).
    pub guards: &'a [super::crosstalk::Guard],
    /// Mesh class of each base vertex.
    pub classes: &'a BTreeMap<u32, super::crosstalk::Class>,
    /// Where the cross-talk kernels measure distances ([`super::crosstalk::metric`]).
    pub metric: &'a BTreeMap<u32, Vec3>,
}

/// Nominal values of one unit FAP (None = side without units).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Nominals {
    /// FAP number.
    pub fap: u8,
    /// Positive side's V.
    pub positive: Option<i32>,
    /// Negative side's V (a magnitude; the border is -V).
    pub negative: Option<i32>,
}

/// What [`Ctx::unit_fap`] builds.
pub struct UnitTables {
    /// The tables written to the file (cross-talk faded out).
    pub written: Vec<FaceDefMesh>,
    /// The tables of the whole face units (for visemes and expressions).
    pub whole: Vec<FaceDefMesh>,
    /// Nominal values.
    pub nominals: Nominals,
}

fn side_weight(side: Side, x: f32) -> f32 {
    const EPS: f32 = 1e-5;
    let s = if side == Side::L { x } else { -x };
    if s > EPS {
        1.0
    } else if s >= -EPS {
        0.5
    } else {
        0.0
    }
}

impl Ctx<'_> {
    fn point(&self, label: &str) -> Result<Vec3, HumanError> {
        FeaturePointId::parse(label)
            .and_then(|id| self.points.get(id))
            .ok_or_else(|| HumanError::Build(format!("feature point {label} is missing")))
    }

    fn eye(&self, side: Side) -> super::assemble::Eyeball {
        let [l, r] = self.asm.eyes;
        if side == Side::L {
            l
        } else {
            r
        }
    }

    fn unit(&self, name: &str) -> Result<&Target, HumanError> {
        self.units.get(name).ok_or_else(|| HumanError::Build(format!("face unit {name:?} was not loaded")))
    }

    /// Weight of zone `zone` at position `p` (metres).
    pub fn zone_weight(&self, zone: Zone, p: Vec3) -> Result<f32, HumanError> {
        Ok(match zone {
            Zone::All => 1.0,
            Zone::Side(s) => side_weight(s, p.x),
            Zone::Mid => (1.0 - p.x.abs() / self.point("2.6")?.x.abs().max(1e-6)).clamp(0.0, 1.0),
            Zone::Beside(s) => side_weight(s, p.x) * (1.0 - self.zone_weight(Zone::Mid, p)?),
            Zone::UpperLip | Zone::LowerLip => {
                let line = 0.5 * (self.point("2.2")?.y + self.point("2.3")?.y);
                let upper = p.y >= line;
                f32::from(u8::from(upper == (zone == Zone::UpperLip)))
            }
            Zone::Brow(s, part) => {
                let (a, b, c) = match s {
                    Side::L => (self.point("4.1")?.x, self.point("4.3")?.x, self.point("4.5")?.x),
                    Side::R => (-self.point("4.2")?.x, -self.point("4.4")?.x, -self.point("4.6")?.x),
                };
                let ax = p.x.abs();
                let inner = ((b - ax) / (b - a).max(1e-6)).clamp(0.0, 1.0);
                let outer = ((ax - b) / (c - b).max(1e-6)).clamp(0.0, 1.0);
                let w = match part {
                    BrowPart::In => inner,
                    BrowPart::Out => outer,
                    BrowPart::Mid => 1.0 - inner - outer,
                };
                side_weight(s, p.x) * w
            }
        })
    }

    /// Weighted units of one side: base vertex -> displacement in metres.
    pub fn side_field(&self, terms: &[Term]) -> Result<BTreeMap<u32, Vec3>, HumanError> {
        let mut field: BTreeMap<u32, Vec3> = BTreeMap::new();
        for &Term(name, zone, weight) in terms {
            for &(v, d) in &self.unit(name)?.offsets {
                let p = self.mesh.positions.get(v as usize).copied().unwrap_or(Vec3::ZERO) * SCALE;
                let w = weight * self.zone_weight(zone, p)?;
                if w != 0.0 {
                    *field.entry(v).or_insert(Vec3::ZERO) += d * SCALE * w;
                }
            }
        }
        Ok(field)
    }

    /// Signed nominal value of a side (positive when the side moves the FAP positively).
    fn nominal(
        &self,
        fap_id: u8,
        terms: &[Term],
        field: &BTreeMap<u32, Vec3>,
        how: Nominal,
    ) -> Result<f64, HumanError> {
        let info = fap(fap_id).ok_or_else(|| HumanError::Build(format!("FAP {fap_id} does not exist")))?;
        let u = self.fapu.size(info.unit);
        let names: Vec<&str> = terms.iter().map(|t| t.0).collect();
        let value = match how {
            Nominal::Fixed(v) => return Ok(f64::from(v)),
            Nominal::Measured => {
                let id = info
                    .feature_point
                    .ok_or_else(|| HumanError::Build(format!("FAP {fap_id} has no feature point to measure")))?;
                let v = self.points.vertex(id).ok_or_else(|| {
                    HumanError::Build(format!("FAP {fap_id}: feature point {id} is not a mesh vertex"))
                })?;
                let dir = info.positive_direction.unit_vector().map(Vec3::from_array).ok_or_else(|| {
                    HumanError::Build(format!("FAP {fap_id}: no translational direction to measure along"))
                })?;
                f64::from(field.get(&v).copied().unwrap_or(Vec3::ZERO).dot(dir)) / u
            }
            Nominal::EyeAngle => {
                let (side, axis) = OTHER_FAPS
                    .iter()
                    .find_map(|(f, m)| match m {
                        Motion::EyeRotation(s, a) if *f == fap_id => Some((*s, Vec3::from_array(*a))),
                        _ => None,
                    })
                    .ok_or_else(|| HumanError::Build(format!("FAP {fap_id}: EyeAngle without an eyeball turn")))?;
                let helper = if side == Side::L { "helper-l-eye" } else { "helper-r-eye" };
                let eye = self.eye(side);
                let verts = self.mesh.group_vertices(helper);
                let pole = verts
                    .iter()
                    .copied()
                    .max_by(|&a, &b| {
                        let z = |v: u32| self.mesh.positions.get(v as usize).map_or(f32::MIN, |p| p.z);
                        z(a).total_cmp(&z(b))
                    })
                    .ok_or_else(|| HumanError::Build(format!("{helper} is empty")))?;
                let p0 = self.mesh.positions.get(pole as usize).copied().unwrap_or(Vec3::ZERO) * SCALE - eye.centre;
                let mut d = Vec3::ZERO;
                for t in terms {
                    d += self.unit(t.0)?.at(pole) * SCALE * t.2;
                }
                let p1 = p0 + d;
                let angle = f64::from(p0.cross(p1).dot(axis)).atan2(f64::from(p0.dot(p1)));
                angle / u
            }
        };
        if value.abs() < 8.0 {
            return Err(HumanError::Build(format!(
                "FAP {fap_id} ({}): the units {names:?} move its feature point {value:.2} FAP units; \
                 give the side a Fixed nominal value",
                info.name
            )));
        }
        Ok(value)
    }

    /// Tables of one unit FAP and its nominal values: the written tables, with the cross-talk
    /// on the other FAPs' points faded out ([`super::crosstalk`]; not for the eyeball FAPs,
    /// whose lids follow the gaze), and the tables of the whole units (what visemes and
    /// expressions are built from).
    pub fn unit_fap(&self, spec: &UnitFap) -> Result<UnitTables, HumanError> {
        let &(fap_id, pos, neg, how) = spec;
        let info = fap(fap_id).ok_or_else(|| HumanError::Build(format!("FAP {fap_id} does not exist")))?;
        let u = self.fapu.size(info.unit) as f32;
        let mut sides: Vec<(BTreeMap<u32, Vec3>, i32, bool)> = Vec::new();
        for (terms, positive) in [(neg, false), (pos, true)] {
            if terms.is_empty() {
                continue;
            }
            let field = self.side_field(terms)?;
            let v = self.nominal(fap_id, terms, &field, how)?;
            let v = if positive || matches!(how, Nominal::Fixed(_)) { v } else { -v };
            if v <= 0.0 {
                return Err(HumanError::Build(format!(
                    "FAP {fap_id} ({}): the {} side's units move it the other way (sign in the map is wrong)",
                    info.name,
                    if positive { "positive" } else { "negative" }
                )));
            }
            sides.push((field, v.round().clamp(1.0, 1e6) as i32, positive));
        }
        let mut borders = Vec::new();
        let neg_v = sides.iter().find(|s| !s.2).map(|s| s.1);
        let pos_v = sides.iter().find(|s| s.2).map(|s| s.1);
        if let Some(n) = neg_v {
            borders.push(-n);
        }
        borders.push(0);
        if let Some(p) = pos_v {
            borders.push(p);
        }
        let slopes = |sides: &[(BTreeMap<u32, Vec3>, i32, bool)]| {
            self.meshes(&borders, u, |b| {
                sides
                    .iter()
                    .map(|(field, v, positive)| {
                        let d = field.get(&b).copied().unwrap_or(Vec3::ZERO);
                        let sign = if *positive { 1.0 } else { -1.0 };
                        d * sign / (*v as f32 * u)
                    })
                    .collect()
            })
        };
        let whole = slopes(&sides);
        let written = if how == Nominal::EyeAngle {
            whole.clone()
        } else {
            let corrected: Vec<_> = sides
                .iter()
                .map(|(field, v, p)| {
                    (super::crosstalk::correct(fap_id, field, self.guards, self.classes, self.metric), *v, *p)
                })
                .collect();
            slopes(&corrected)
        };
        Ok(UnitTables { written, whole, nominals: Nominals { fap: fap_id, positive: pos_v, negative: neg_v } })
    }

    /// FaceDefMeshes over every geometry with base vertices: `slopes(base vertex)` gives one
    /// slope per interval of `borders`.
    fn meshes(&self, borders: &[i32], u: f32, slopes: impl Fn(u32) -> Vec<Vec3>) -> Vec<FaceDefMesh> {
        let mut out = Vec::new();
        for (g, src) in self.asm.sources.iter().enumerate() {
            let mut coord_index = Vec::new();
            let mut displacements = Vec::new();
            for (local, b) in src.iter().enumerate() {
                let Some(b) = *b else { continue };
                let s = slopes(b);
                let widths = borders.iter().zip(borders.iter().skip(1)).map(|(lo, hi)| (hi - lo) as f32);
                let reach = s.iter().zip(widths).map(|(d, w)| d.length() * w * u).fold(0.0, f32::max);
                if reach < MIN_DISPLACEMENT {
                    continue;
                }
                coord_index.push(local as u32);
                displacements.extend(s);
            }
            if !coord_index.is_empty() {
                out.push(FaceDefMesh { geometry: g, interval_borders: borders.to_vec(), coord_index, displacements });
            }
        }
        out
    }

    /// Table of one transform or geometric FAP.
    pub fn other_fap(
        &self,
        fap_id: u8,
        motion: Motion,
    ) -> Result<(Vec<FaceDefMesh>, Vec<FaceDefTransform>), HumanError> {
        let info = fap(fap_id).ok_or_else(|| HumanError::Build(format!("FAP {fap_id} does not exist")))?;
        let eye_t = |s: Side| if s == Side::L { self.rig.eyes[0] } else { self.rig.eyes[1] };
        let borders = [-LINEAR_RANGE, 0, LINEAR_RANGE];
        Ok(match motion {
            Motion::EyeRotation(side, axis) => {
                let def = TransformDef::Rotation { axis: Vec3::from_array(axis), angle_factor: 1.0 };
                (Vec::new(), vec![FaceDefTransform { transform: eye_t(side), def }])
            }
            Motion::EyeThrust(side) => {
                (Vec::new(), vec![FaceDefTransform { transform: eye_t(side), def: TransformDef::Translation(Vec3::Z) }])
            }
            Motion::Head(axis) => {
                let def = TransformDef::Rotation { axis: Vec3::from_array(axis), angle_factor: 1.0 };
                (Vec::new(), vec![FaceDefTransform { transform: self.rig.head, def }])
            }
            Motion::Pupil(side) => {
                let eye = self.eye(side);
                let g = eye.geometries[2];
                let geo = self
                    .asm
                    .geometries
                    .get(g)
                    .ok_or_else(|| HumanError::Build(format!("FAP {fap_id}: pupil geometry {g} missing")))?;
                let radial: Vec<Vec3> = geo
                    .positions
                    .iter()
                    .map(|p| {
                        let d = *p - eye.centre;
                        d - d.dot(eye.gaze) * eye.gaze
                    })
                    .collect();
                let rim = radial.iter().map(|r| r.length()).fold(0.0, f32::max).max(1e-9);
                let mut coord_index = Vec::new();
                let mut displacements = Vec::new();
                for (k, r) in radial.iter().enumerate() {
                    if r.length() > 0.0 {
                        coord_index.push(k as u32);
                        // Diameter + F x IRISD: the rim moves F x IRISD / 2 outwards.
                        let slope = *r / rim * 0.5;
                        displacements.extend([slope, slope]);
                    }
                }
                let mesh = FaceDefMesh { geometry: g, interval_borders: borders.to_vec(), coord_index, displacements };
                (vec![mesh], Vec::new())
            }
            Motion::Falloff { part, fp, radius, ear } => {
                let centre = self.point(fp)?;
                let dir = info
                    .positive_direction
                    .unit_vector()
                    .map(Vec3::from_array)
                    .ok_or_else(|| HumanError::Build(format!("FAP {fap_id}: no translational direction")))?;
                let root = match ear {
                    Some(Side::L) => Some((1.0, self.point("10.1")?.x.abs().min(self.point("10.7")?.x.abs()))),
                    Some(Side::R) => Some((-1.0, self.point("10.2")?.x.abs().min(self.point("10.8")?.x.abs()))),
                    None => None,
                };
                let names: &[&str] = match part {
                    Part::Skin => &["skin", "lips", "eyelids", "mouth", "brows"],
                    Part::Tongue => &["tongue"],
                };
                let mut out = Vec::new();
                for (g, geo) in self.asm.geometries.iter().enumerate() {
                    if !names.contains(&geo.name.as_str()) {
                        continue;
                    }
                    let mut coord_index = Vec::new();
                    let mut displacements = Vec::new();
                    for (k, p) in geo.positions.iter().enumerate() {
                        let mut w = crate::rig::build::falloff(p.distance(centre) / radius);
                        if let Some((sign, x0)) = root {
                            w *= crate::rig::build::smoothstep(x0, x0 + 0.004, sign * p.x);
                        }
                        if w > 1e-3 {
                            coord_index.push(k as u32);
                            displacements.extend([dir * w, dir * w]);
                        }
                    }
                    if !coord_index.is_empty() {
                        out.push(FaceDefMesh {
                            geometry: g,
                            interval_borders: borders.to_vec(),
                            coord_index,
                            displacements,
                        });
                    }
                }
                if out.is_empty() {
                    return Err(HumanError::Build(format!("FAP {fap_id}: nothing within {radius} m of {fp}")));
                }
                (out, Vec::new())
            }
        })
    }
}

/// The unit of FAP `n` (None for unknown FAPs).
pub fn unit_of(n: u8) -> FapUnit {
    fap(n).map_or(FapUnit::None, |f| f.unit)
}
