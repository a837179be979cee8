//! The project's sample avatar (`fba sample-avatar`): the MediaPipe canonical face mask made
//! into a talking head (open mouth and eyes, subdivided skin, closed back of the head, eyeballs
//! with iris and pupil, teeth, tongue, mouth cavity), then rigged with [`super::rig`].
//!
//! Inputs (`samples/avatar/sample.json`, [`SampleSpec`]): the mask OBJ, the points file with
//! the MediaPipe landmark index of every MPEG-4 point on the mask, and the landmark loops of the
//! mouth and eye openings. The points on the generated parts (pupils 3.5/3.6, teeth 9.8-9.11,
//! tongue 6.1-6.4, head centre 7.1, skull 11.4/11.6) are computed here and documented in
//! `docs/rig.md`. Everything is deterministic: rebuilding gives the same file byte for byte.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use glam::{Vec2, Vec3};
use serde::Deserialize;

use crate::face::obj::read_obj;
use crate::face::{Geometry, Material};
use crate::fap::tables::fp;

use super::build::{rig, RigOutput};
use super::points::{parse_points, OneOrMany, PartRole, PointRef, PointsFile};
use super::RigError;

/// `sample.json`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SampleSpec {
    /// Mask OBJ, relative to the spec file.
    pub mask: String,
    /// Points JSON (MediaPipe landmark indices), relative to the spec file.
    pub points: String,
    /// Inner lip contour, upper lip, corner to corner.
    pub inner_lip_upper: Vec<u32>,
    /// Inner lip contour, lower lip, corner to corner.
    pub inner_lip_lower: Vec<u32>,
    /// Left eye opening: upper lid contour, corner to corner.
    pub left_eye_upper: Vec<u32>,
    /// Left eye opening: lower lid contour.
    pub left_eye_lower: Vec<u32>,
    /// Right eye opening: upper lid contour.
    pub right_eye_upper: Vec<u32>,
    /// Right eye opening: lower lid contour.
    pub right_eye_lower: Vec<u32>,
    /// Midpoint subdivisions of the skin (0..=2).
    pub subdivisions: u8,
    /// Free-form comment.
    #[serde(default)]
    pub comment: Option<serde_json::Value>,
}

/// A material of colour `rgb` with the given shininess and grey specular level.
pub(crate) fn material(rgb: [f32; 3], shininess: f32, specular: f32) -> Material {
    Material { diffuse: Vec3::from_array(rgb), specular: Vec3::splat(specular), shininess, ..Material::default() }
}

/// A sample mesh: its Coordinate DEF'd `NAME_COORD`, creaseAngle 1.2, two-sided.
pub(crate) fn geometry(name: &str, positions: Vec<Vec3>, triangles: Vec<[u32; 3]>, mat: Material) -> Geometry {
    Geometry {
        name: name.into(),
        coord_def: Some(format!("{name}_COORD")),
        positions,
        triangles,
        corner_uvs: None,
        normals: None,
        crease_angle: 1.2,
        solid: false,
        material: mat,
    }
}

/// Remove the triangles that cover an opening: all three corners on the opening's contour and
/// touching both of its sides.
fn open_hole(tris: &mut Vec<[u32; 3]>, upper: &[u32], lower: &[u32]) {
    let up: std::collections::BTreeSet<u32> = upper.iter().copied().collect();
    let lo: std::collections::BTreeSet<u32> = lower.iter().copied().collect();
    tris.retain(|t| {
        let on = t.iter().all(|v| up.contains(v) || lo.contains(v));
        let u = t.iter().any(|v| up.contains(v) && !lo.contains(v));
        let l = t.iter().any(|v| lo.contains(v) && !up.contains(v));
        !(on && u && l)
    });
}

/// One level of midpoint subdivision; original vertices keep their indices, edge midpoints
/// are appended in order of first use.
fn subdivide(positions: &mut Vec<Vec3>, tris: &[[u32; 3]]) -> Result<Vec<[u32; 3]>, RigError> {
    let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
    let mut out = Vec::with_capacity(tris.len() * 4);
    for &[t0, t1, t2] in tris {
        let mut midpoint = |a: u32, b: u32| -> Result<u32, RigError> {
            let key = (a.min(b), a.max(b));
            if let Some(&m) = mid.get(&key) {
                return Ok(m);
            }
            let (Some(&pa), Some(&pb)) = (positions.get(a as usize), positions.get(b as usize)) else {
                return Err(RigError::Setup(format!(
                    "sample skin: triangle edge {a}-{b} outside its {} vertices",
                    positions.len()
                )));
            };
            positions.push((pa + pb) * 0.5);
            let m = (positions.len() - 1) as u32;
            mid.insert(key, m);
            Ok(m)
        };
        let m = [midpoint(t0, t1)?, midpoint(t1, t2)?, midpoint(t2, t0)?];
        out.push([t0, m[0], m[2]]);
        out.push([t1, m[1], m[0]]);
        out.push([t2, m[2], m[1]]);
        out.push([m[0], m[1], m[2]]);
    }
    Ok(out)
}

/// Ordered boundary loops (via the rig's helper) of a vertex/triangle set.
fn loops(positions: &[Vec3], tris: &[[u32; 3]]) -> Vec<Vec<u32>> {
    let g = geometry("tmp", positions.to_vec(), tris.to_vec(), Material::default());
    super::build::boundary_loops(&g)
}

/// Orient a strip's triangles so their normals point away from `inside`.
fn orient(positions: &[Vec3], tris: &mut [[u32; 3]], inside: Vec3) {
    let mut score = 0.0;
    for &[i, j, k] in tris.iter() {
        // The strips are built over `positions`; a corner outside it would add nothing.
        let (Some(&a), Some(&b), Some(&c)) =
            (positions.get(i as usize), positions.get(j as usize), positions.get(k as usize))
        else {
            continue;
        };
        score += (b - a).cross(c - a).dot((a + b + c) / 3.0 - inside);
    }
    if score < 0.0 {
        for t in tris.iter_mut() {
            t.swap(1, 2);
        }
    }
}

/// Rings from `rim` (existing vertices) to a pole, appended to `positions`.
fn cap_rings(positions: &mut Vec<Vec3>, rim: &[u32], rings: &[Vec<Vec3>], pole: Vec3) -> Vec<[u32; 3]> {
    let n = rim.len();
    let mut prev: Vec<u32> = rim.to_vec();
    let mut tris = Vec::new();
    for ring in rings {
        let start = positions.len() as u32;
        positions.extend_from_slice(ring);
        let cur: Vec<u32> = (0..n as u32).map(|i| start + i).collect();
        // (i, i + 1 mod n) of the previous and the current ring.
        let prev_edges = prev.iter().zip(prev.iter().cycle().skip(1));
        let cur_edges = cur.iter().zip(cur.iter().cycle().skip(1));
        for ((&pi, &pj), (&ci, &cj)) in prev_edges.zip(cur_edges) {
            tris.push([pi, pj, cj]);
            tris.push([pi, cj, ci]);
        }
        prev = cur;
    }
    positions.push(pole);
    let p = (positions.len() - 1) as u32;
    for (&a, &b) in prev.iter().zip(prev.iter().cycle().skip(1)) {
        tris.push([a, b, p]);
    }
    tris
}

fn slerp(a: Vec3, b: Vec3, t: f32) -> Vec3 {
    let d = a.dot(b).clamp(-1.0, 1.0);
    let th = d.acos();
    if th < 1e-4 {
        return a.lerp(b, t).normalize_or_zero();
    }
    (a * ((1.0 - t) * th).sin() + b * (t * th).sin()) / th.sin()
}

/// Triangles of a UV sphere whose points are: the first pole, `lat - 1` rings of `lon`
/// points from that pole on, the other pole (`lat >= 2`, `lon >= 3`).
pub(crate) fn uv_sphere_triangles(lat: u32, lon: u32) -> Vec<[u32; 3]> {
    let last = 1 + (lat - 1) * lon;
    let ring = |i: u32, j: u32| 1 + i * lon + (j % lon);
    let mut t = Vec::new();
    for j in 0..lon {
        t.push([0, ring(0, j), ring(0, j + 1)]);
        t.push([last, ring(lat - 2, j + 1), ring(lat - 2, j)]);
    }
    for i in 0..lat - 2 {
        for j in 0..lon {
            t.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
            t.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
        }
    }
    t
}

/// UV sphere (poles along +-z), `lat` rings, `lon` segments.
fn sphere(c: Vec3, r: Vec3, lat: u32, lon: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut p = vec![c + Vec3::new(0.0, 0.0, r.z)];
    for i in 1..lat {
        let th = std::f32::consts::PI * i as f32 / lat as f32;
        for j in 0..lon {
            let ph = std::f32::consts::TAU * j as f32 / lon as f32;
            p.push(c + Vec3::new(r.x * th.sin() * ph.cos(), r.y * th.sin() * ph.sin(), r.z * th.cos()));
        }
    }
    p.push(c - Vec3::new(0.0, 0.0, r.z));
    let mut t = uv_sphere_triangles(lat, lon);
    orient(&p, &mut t, c);
    (p, t)
}

/// Spherical cap on a sphere (centre c, radius r) around +z, angular radius `ang`.
fn cap(c: Vec3, r: f32, ang: f32, rings: u32, lon: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut p = vec![c + Vec3::Z * r];
    for i in 1..=rings {
        let th = ang * i as f32 / rings as f32;
        for j in 0..lon {
            let ph = std::f32::consts::TAU * j as f32 / lon as f32;
            p.push(c + r * Vec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()));
        }
    }
    let mut t = Vec::new();
    let ring = |i: u32, j: u32| 1 + i * lon + (j % lon);
    for j in 0..lon {
        t.push([0, ring(0, j), ring(0, j + 1)]);
    }
    for i in 0..rings - 1 {
        for j in 0..lon {
            t.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
            t.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
        }
    }
    orient(&p, &mut t, c);
    (p, t)
}

/// A tooth row: a rounded slab along an arch (front at `front`, half width `w`, depth `d`)
/// from y0 to y1.
fn teeth(front: Vec3, w: f32, d: f32, y0: f32, y1: f32, thick: f32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    const SEG: u32 = 28;
    // cross-section: (radial offset, y fraction) around a rounded rectangle
    let section: [(f32, f32); 8] =
        [(0.0, 0.0), (0.5, -0.08), (1.0, 0.0), (1.05, 0.5), (1.0, 1.0), (0.5, 1.06), (0.0, 1.0), (-0.05, 0.5)];
    let mut p = Vec::new();
    for s in 0..=SEG {
        let th = (s as f32 / SEG as f32 - 0.5) * std::f32::consts::PI * 0.92;
        let centre = Vec3::new(front.x + w * th.sin(), 0.0, front.z - d * (1.0 - th.cos()));
        // inward normal of the arch in xz
        let tangent = Vec3::new(w * th.cos(), 0.0, d * th.sin()).normalize_or_zero();
        let inward = Vec3::new(-tangent.z, 0.0, tangent.x) * -1.0;
        for &(rad, yf) in &section {
            let mut q = centre + inward * (rad * thick);
            q.y = y0 + (y1 - y0) * yf;
            p.push(q);
        }
    }
    let n = section.len() as u32;
    let mut t = Vec::new();
    for s in 0..SEG {
        for k in 0..n {
            let a = s * n + k;
            let b = s * n + (k + 1) % n;
            t.push([a, b, b + n]);
            t.push([a, b + n, a + n]);
        }
    }
    // Close the ends with fans around the section centre.
    for s in [0, SEG] {
        let c: Vec3 = p.iter().skip((s * n) as usize).take(n as usize).copied().sum::<Vec3>() / n as f32;
        p.push(c);
        let ci = (p.len() - 1) as u32;
        for k in 0..n {
            let (a, b) = (s * n + k, s * n + (k + 1) % n);
            if s == 0 {
                t.push([ci, b, a]);
            } else {
                t.push([ci, a, b]);
            }
        }
    }
    let mid = (front + Vec3::new(0.0, 0.0, -d * 0.5)).with_y((y0 + y1) * 0.5);
    let _ = mid;
    (p, t)
}

/// Everything built: geometries, points, and the sample's derived figures.
pub struct SampleHead {
    /// Geometries (skin first).
    pub geometries: Vec<Geometry>,
    /// Points and parts for the rig.
    pub points: PointsFile,
}

/// Build the sample head (unrigged) from its spec file.
pub fn build_head(spec_path: &Path) -> Result<SampleHead, RigError> {
    let text = crate::io::read_file(spec_path)?;
    let spec: SampleSpec = serde_json::from_slice(&text)
        .map_err(|e| RigError::Points { line: e.line(), message: format!("{}: {e}", spec_path.display()) })?;
    let dir = spec_path.parent().unwrap_or(Path::new("."));
    let mask = read_obj(&dir.join(&spec.mask))?;
    let pts_text = crate::io::read_file(&dir.join(&spec.points))?;
    let mut points = parse_points(&String::from_utf8_lossy(&pts_text))?;
    let mask = mask.into_iter().next().ok_or_else(|| RigError::Setup("mask OBJ has no mesh".into()))?;
    let n_mask = mask.positions.len() as u32;
    let all_ids = spec
        .inner_lip_upper
        .iter()
        .chain(&spec.inner_lip_lower)
        .chain(&spec.left_eye_upper)
        .chain(&spec.left_eye_lower)
        .chain(&spec.right_eye_upper)
        .chain(&spec.right_eye_lower);
    if let Some(bad) = all_ids.clone().find(|&&v| v >= n_mask) {
        return Err(RigError::Setup(format!("sample spec: landmark {bad} out of range (mask has {n_mask})")));
    }
    let mut pos = mask.positions.clone();
    let mut tris = mask.triangles.clone();
    open_hole(&mut tris, &spec.inner_lip_upper, &spec.inner_lip_lower);
    open_hole(&mut tris, &spec.left_eye_upper, &spec.left_eye_lower);
    open_hole(&mut tris, &spec.right_eye_upper, &spec.right_eye_lower);
    for _ in 0..spec.subdivisions.min(2) {
        tris = subdivide(&mut pos, &tris)?;
    }
    let base = pos.clone();
    let lm = |i: u32| -> Result<Vec3, RigError> {
        base.get(i as usize)
            .copied()
            .ok_or_else(|| RigError::Setup(format!("sample skin: vertex {i} outside its {} vertices", base.len())))
    };
    let get_pt = |label: &str| -> Result<Vec3, RigError> {
        match points.points.get(label) {
            Some(Some(PointRef::SkinVertex(v))) if *v < n_mask => lm(*v),
            _ => Err(RigError::Setup(format!("sample points: {label} must be a mask landmark index"))),
        }
    };

    // --- back of the head: rings from the mask's outer boundary to a pole behind.
    let bl = loops(&pos, &tris);
    let outer =
        bl.iter().max_by_key(|l| l.len()).cloned().ok_or_else(|| RigError::Setup("mask has no boundary".into()))?;
    let outer_pts: Vec<Vec3> = outer.iter().map(|&v| lm(v)).collect::<Result<_, _>>()?;
    let half_w = outer_pts.iter().map(|p| p.x.abs()).fold(0.0, f32::max);
    let top = outer_pts.iter().map(|p| p.y).fold(f32::NEG_INFINITY, f32::max);
    let bottom = outer_pts.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
    let centre = Vec3::new(0.0, 0.5 * (top + bottom) + 0.1 * (top - bottom), -0.35 * half_w);
    let axes = Vec3::new(half_w * 1.04, 0.62 * (top - bottom), 1.25 * half_w);
    let ell_r = |u: Vec3| 1.0 / ((u.x / axes.x).powi(2) + (u.y / axes.y).powi(2) + (u.z / axes.z).powi(2)).sqrt();
    const RINGS: usize = 24;
    let mut rings = Vec::new();
    for k in 1..=RINGS {
        let t = k as f32 / (RINGS + 1) as f32;
        let ring: Vec<Vec3> = outer_pts
            .iter()
            .map(|&q| {
                let d = q - centre;
                let dir = slerp(d.normalize_or_zero(), -Vec3::Z, t);
                let s = super::build::smoothstep(0.0, 0.35, t);
                let r = d.length() * (1.0 - s) + ell_r(dir) * s;
                centre + dir * r
            })
            .collect();
        rings.push(ring);
    }
    let pole = centre - Vec3::Z * axes.z;
    let mut back = cap_rings(&mut pos, &outer, &rings, pole);
    orient(&pos, &mut back, centre);
    let skull_top = pos.iter().copied().max_by(|a, b| a.y.total_cmp(&b.y)).unwrap_or(pole);
    tris.extend(back);
    let skin = geometry("head", pos.clone(), tris, material([0.87, 0.69, 0.58], 0.1, 0.1));

    // --- eyes: sphere behind each opening, touching the nearest lid vertex.
    let mut geos = vec![skin];
    let mut parts: BTreeMap<PartRole, OneOrMany> = BTreeMap::new();
    let irisd0 = get_pt("3.1")?.y - get_pt("3.3")?.y;
    let mut pupils = [Vec3::ZERO; 2];
    for (pupil, (up, lo, prefix, role)) in pupils.iter_mut().zip([
        (&spec.left_eye_upper, &spec.left_eye_lower, "l", PartRole::LeftEye),
        (&spec.right_eye_upper, &spec.right_eye_lower, "r", PartRole::RightEye),
    ]) {
        let ring: Vec<Vec3> = up.iter().chain(lo.iter()).map(|&v| lm(v)).collect::<Result<_, _>>()?;
        let (mut lo_b, mut hi_b) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for p in &ring {
            lo_b = lo_b.min(*p);
            hi_b = hi_b.max(*p);
        }
        let c_xy = (lo_b + hi_b) * 0.5;
        let radius = 0.5 * (hi_b.x - lo_b.x) * 1.05;
        let gap = 0.03 * radius;
        let mean_z = ring.iter().map(|p| p.z).sum::<f32>() / ring.len().max(1) as f32;
        let mut cz = mean_z;
        for p in &pos {
            let rho = (p.truncate() - c_xy.truncate()).length();
            if p.z > mean_z - 2.0 * radius && rho < radius + gap {
                cz = cz.min(p.z - ((radius + gap).powi(2) - rho * rho).sqrt());
            }
        }
        let c = Vec3::new(c_xy.x, c_xy.y, cz);
        let (sp, st) = sphere(c, Vec3::splat(radius), 20, 32);
        geos.push(geometry(&format!("{prefix}_eye"), sp, st, material([0.93, 0.92, 0.88], 0.6, 0.5)));
        let iris_r = 0.5 * irisd0;
        let (ip, it) = cap(c, radius * 1.004, (iris_r / radius).clamp(0.0, 1.0).asin(), 4, 32);
        geos.push(geometry(&format!("{prefix}_iris"), ip, it, material([0.26, 0.42, 0.55], 0.6, 0.5)));
        let (pp, pt) = cap(c, radius * 1.008, (iris_r / 3.0 / radius).clamp(0.0, 1.0).asin(), 3, 32);
        geos.push(geometry(&format!("{prefix}_pupil"), pp, pt, material([0.02, 0.02, 0.02], 0.8, 0.6)));
        *pupil = c + Vec3::Z * radius * 1.008;
        parts.insert(
            role,
            OneOrMany::Many(vec![format!("{prefix}_eye"), format!("{prefix}_iris"), format!("{prefix}_pupil")]),
        );
    }

    // --- teeth, tongue, mouth cavity.
    let up2 = get_pt("2.2")?;
    let lo2 = get_pt("2.3")?;
    let c4 = get_pt("2.4")?;
    let c5 = get_pt("2.5")?;
    let ym = 0.5 * (up2.y + lo2.y);
    let corner = 0.5 * (c4.x - c5.x).abs();
    let front = Vec3::new(0.5 * (c4.x + c5.x), ym, up2.z.min(lo2.z) - 0.35 * corner * 0.5);
    let tooth_h = 0.42 * corner;
    let arch_w = 0.95 * corner;
    let arch_d = 1.3 * corner;
    let thick = 0.22 * corner;
    let (tp, tt) = teeth(front, arch_w, arch_d, ym, ym + tooth_h, thick);
    geos.push(geometry("upper_teeth", tp, tt, material([0.95, 0.94, 0.88], 0.5, 0.4)));
    let lower_front = front - Vec3::Z * 0.05 * corner;
    let (bp, bt) = teeth(lower_front, arch_w * 0.95, arch_d, ym, ym - tooth_h, thick);
    geos.push(geometry("lower_teeth", bp, bt, material([0.95, 0.94, 0.88], 0.5, 0.4)));
    parts.insert(PartRole::UpperTeeth, OneOrMany::One("upper_teeth".into()));
    parts.insert(PartRole::LowerTeeth, OneOrMany::One("lower_teeth".into()));
    let tongue_r = Vec3::new(0.7 * corner, 0.16 * corner, 1.0 * corner);
    let tip = lower_front - Vec3::Z * (thick + 0.02 * corner) - Vec3::Y * 0.05 * corner;
    let tongue_c = tip - Vec3::Z * tongue_r.z - Vec3::Y * 0.0;
    let (gp, gt) = sphere(tongue_c, tongue_r, 12, 20);
    geos.push(geometry("tongue", gp, gt, material([0.75, 0.33, 0.35], 0.4, 0.3)));
    parts.insert(PartRole::Tongue, OneOrMany::One("tongue".into()));

    // Cavity: a pouch from a rim just inside the inner lips back into the head.
    let rim_ids: Vec<u32> =
        spec.inner_lip_upper.iter().chain(spec.inner_lip_lower.iter().rev().skip(1)).copied().collect();
    let rim: Vec<Vec3> = rim_ids
        .iter()
        .take(rim_ids.len().saturating_sub(1))
        .map(|&v| Ok(lm(v)? - Vec3::Z * 0.06 * corner))
        .collect::<Result<_, RigError>>()?;
    let m = rim.iter().copied().sum::<Vec3>() / rim.len().max(1) as f32;
    let depth = 2.6 * corner;
    let mut cav = rim.clone();
    let n = rim.len() as u32;
    const CAV_RINGS: usize = 10;
    for k in 1..=CAV_RINGS {
        let t = k as f32 / (CAV_RINGS + 1) as f32;
        let s = super::build::smoothstep(0.0, 0.3, t);
        let shrink = (1.0 - t * t).sqrt();
        for r in &rim {
            let a = (r.y - m.y).atan2(r.x - m.x);
            let ell = Vec3::new(
                m.x + 1.25 * corner * shrink * a.cos(),
                m.y - 0.2 * corner + 0.85 * corner * shrink * a.sin(),
                0.0,
            );
            let q = r.lerp(ell, s);
            cav.push(Vec3::new(q.x, q.y, m.z - depth * t));
        }
    }
    cav.push(Vec3::new(m.x, m.y - 0.2 * corner, m.z - depth));
    let mut ct = Vec::new();
    for k in 0..CAV_RINGS as u32 {
        for i in 0..n {
            let j = (i + 1) % n;
            let (a, b, c, d) = (k * n + i, k * n + j, (k + 1) * n + j, (k + 1) * n + i);
            ct.push([a, b, c]);
            ct.push([a, c, d]);
        }
    }
    let pole_i = (cav.len() - 1) as u32;
    for i in 0..n {
        ct.push([CAV_RINGS as u32 * n + i, CAV_RINGS as u32 * n + (i + 1) % n, pole_i]);
    }
    let inside = Vec3::new(m.x, m.y, m.z - 0.5 * depth);
    orient(&cav, &mut ct, inside);
    geos.push(geometry("mouth", cav, ct, material([0.32, 0.07, 0.08], 0.1, 0.05)));
    parts.insert(PartRole::Mouth, OneOrMany::One("mouth".into()));

    // Generated points.
    let c = |v: Vec3| Some(PointRef::Coords(v.to_array()));
    points.points.insert("3.5".into(), c(pupils[0]));
    points.points.insert("3.6".into(), c(pupils[1]));
    points.points.insert("9.10".into(), c(front));
    points.points.insert("9.8".into(), c(front + Vec3::Y * tooth_h));
    points.points.insert("9.11".into(), c(lower_front));
    points.points.insert("9.9".into(), c(lower_front - Vec3::Y * tooth_h));
    points.points.insert("6.1".into(), Some(PointRef::MeshVertex { mesh: "tongue".into(), vertex: 0 }));
    points.points.insert("6.2".into(), c(tongue_c + Vec3::Y * tongue_r.y));
    points.points.insert("6.3".into(), c(tongue_c + Vec3::X * tongue_r.x));
    points.points.insert("6.4".into(), c(tongue_c - Vec3::X * tongue_r.x));
    points.points.insert("7.1".into(), c(Vec3::new(0.0, centre.y - 0.45 * axes.y, centre.z - 0.25 * axes.z)));
    points.points.insert("11.4".into(), c(skull_top));
    points.points.insert("11.6".into(), c(pole));
    points.skin = Some("head".into());
    points.parts = parts;
    let _ = Vec2::ZERO;
    Ok(SampleHead { geometries: geos, points })
}

/// Build and rig the sample avatar.
pub fn build_sample(spec_path: &Path) -> Result<RigOutput, RigError> {
    let head = build_head(spec_path)?;
    let _ = fp(2, 1);
    rig(head.geometries, &head.points)
}
