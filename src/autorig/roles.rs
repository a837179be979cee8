//! Mesh roles from geometry alone: the head may come as one unnamed mesh or as many named ones.
//!
//! 1. [`split_components`]: every mesh is split into its connected pieces (triangles sharing a
//!    vertex index; a vertex-ordered or welded file gives the same pieces), so an eyeball
//!    merged into the skin's mesh becomes its own.
//! 2. [`find_roles`], once the feature points are known: the skin is the largest piece; an
//!    eyeball is a piece whose bounding box centre sits behind a pupil (3.5 / 3.6) within its
//!    radius, its radius between [`EYE_RADIUS`] of ES0 (the sclera, iris and pupil caps of one eye
//!    all qualify; the largest comes first, a piece whose name says `pupil` gets FAPs 29/30);
//!    teeth and tongue are pieces inside the mouth box (between the mouth corners, from the
//!    nose bottom 9.15 to the chin 2.1, behind the lips): a hollow piece (an arch: its box
//!    centre is far from its vertices) is teeth, the upper arch the higher one (a closed
//!    mouth's lower arch reaches above the lip line); a solid piece of radius at least
//!    [`TONGUE_RADIUS`] ES0 is the tongue, a smaller one a tooth (by the mouth line). Everything else stays a passive mesh that moves with the head.

use std::collections::BTreeMap;

use glam::Vec3;

use crate::face::Geometry;
use crate::rig::PartRole;

/// Accepted eyeball radius, as fractions of ES0 (pupil distance; a human eye is about 0.2).
pub const EYE_RADIUS: (f32, f32) = (0.05, 0.35);
/// An arch's box centre lies further than this fraction of its box diagonal from its vertices.
pub const HOLLOW: f32 = 0.12;
/// A solid piece in the mouth this large (fraction of ES0) is the tongue; smaller, a tooth.
pub const TONGUE_RADIUS: f32 = 0.15;
/// Two arches whose box centres differ by less than this (fraction of ES0) go by the mouth line.
pub const ARCH_SPREAD: f32 = 0.05;

/// Split every geometry into its connected pieces (in order of their first triangle); a piece
/// keeps the name (with `#k` after the first), material and flags of its mesh. Vertices no
/// triangle uses are dropped.
pub fn split_components(geometries: Vec<Geometry>) -> Vec<Geometry> {
    let mut out = Vec::new();
    for g in geometries {
        let n = g.positions.len();
        let mut parent: Vec<usize> = (0..n).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while let Some(&p) = parent.get(i) {
                if p == i {
                    break;
                }
                let gp = parent.get(p).copied().unwrap_or(p);
                if let Some(slot) = parent.get_mut(i) {
                    *slot = gp;
                }
                i = p;
            }
            i
        }
        for t in &g.triangles {
            let a = root(&mut parent, t[0] as usize);
            for &v in t.iter().skip(1) {
                let b = root(&mut parent, v as usize);
                if let Some(slot) = parent.get_mut(b) {
                    *slot = a;
                }
            }
        }
        let mut pieces: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
        let mut order = Vec::new();
        for (k, t) in g.triangles.iter().enumerate() {
            let r = root(&mut parent, t[0] as usize);
            let entry = pieces.entry(r).or_default();
            if entry.is_empty() {
                order.push(r);
            }
            entry.push(k);
        }
        if order.len() <= 1 {
            out.push(g);
            continue;
        }
        for (piece, r) in order.iter().enumerate() {
            let tris = pieces.get(r).map(Vec::as_slice).unwrap_or(&[]);
            let mut local: BTreeMap<u32, u32> = BTreeMap::new();
            for &k in tris {
                if let Some(t) = g.triangles.get(k) {
                    for &v in t {
                        local.insert(v, 0);
                    }
                }
            }
            for (i, slot) in local.values_mut().enumerate() {
                *slot = i as u32;
            }
            let positions = local.keys().filter_map(|&v| g.positions.get(v as usize).copied()).collect();
            let normals =
                g.normals.as_ref().map(|ns| local.keys().filter_map(|&v| ns.get(v as usize).copied()).collect());
            let map = |v: u32| local.get(&v).copied().unwrap_or(0);
            let triangles = tris.iter().filter_map(|&k| g.triangles.get(k)).map(|t| t.map(map)).collect();
            let corner_uvs = g.corner_uvs.as_ref().map(|uv| tris.iter().filter_map(|&k| uv.get(k).copied()).collect());
            let name = if piece == 0 { g.name.clone() } else { format!("{}#{piece}", g.name) };
            out.push(Geometry {
                name,
                coord_def: None,
                positions,
                triangles,
                corner_uvs,
                normals,
                crease_angle: g.crease_angle,
                solid: g.solid,
                material: g.material.clone(),
            });
        }
    }
    // Unique names (the rig finds meshes by name).
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    for (i, g) in out.iter_mut().enumerate() {
        if g.name.is_empty() || seen.contains_key(&g.name) {
            g.name = format!("part{i}");
        }
        seen.insert(g.name.clone(), i);
    }
    out
}

/// Index of the largest geometry (most vertices).
pub fn largest(geometries: &[Geometry]) -> Option<usize> {
    geometries.iter().enumerate().max_by_key(|(_, g)| g.positions.len()).map(|(i, _)| i)
}

fn bounds(g: &Geometry) -> Option<(Vec3, Vec3)> {
    let first = *g.positions.first()?;
    Some(g.positions.iter().fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p))))
}

/// An eyeball's sphere as the rig takes it: its box centre and the larger of its half width
/// and half height.
pub fn ball(g: &Geometry) -> Option<(Vec3, f32)> {
    let (lo, hi) = bounds(g)?;
    let h = (hi - lo) * 0.5;
    Some(((lo + hi) * 0.5, h.x.max(h.y)))
}

/// The points [`find_roles`] reads (positions in the face frame).
#[derive(Clone, Copy, Debug)]
pub struct RolePoints {
    /// Pupils 3.5 (left), 3.6 (right).
    pub pupils: [Vec3; 2],
    /// Mouth corners 2.4, 2.5.
    pub corners: [Vec3; 2],
    /// Inner lip middles 2.2, 2.3.
    pub lips: [Vec3; 2],
    /// Nose bottom 9.15.
    pub nose: Vec3,
    /// Chin 2.1.
    pub chin: Vec3,
}

/// Roles of the non-skin geometries (see the module notes); `skin` is excluded.
pub fn find_roles(geometries: &[Geometry], skin: usize, p: &RolePoints) -> BTreeMap<PartRole, Vec<usize>> {
    let es0 = (p.pupils[0] - p.pupils[1]).length().max(1e-9);
    let line_y = 0.5 * (p.lips[0].y + p.lips[1].y);
    let lip_z = p.lips[0].z.max(p.lips[1].z);
    let (x_lo, x_hi) = (p.corners[0].x.min(p.corners[1].x), p.corners[0].x.max(p.corners[1].x));
    let margin = 0.5 * (x_hi - x_lo);
    let mut roles: BTreeMap<PartRole, Vec<(f32, usize)>> = BTreeMap::new();
    let mut arches: Vec<(f32, f32, usize)> = Vec::new();
    for (i, g) in geometries.iter().enumerate() {
        if i == skin {
            continue;
        }
        let Some((lo, hi)) = bounds(g) else { continue };
        let c = (lo + hi) * 0.5;
        let r = 0.5 * (hi - lo).max_element();
        let eye = [PartRole::LeftEye, PartRole::RightEye].into_iter().zip(p.pupils).find(|(_, pupil)| {
            let d = c - *pupil;
            (EYE_RADIUS.0 * es0..=EYE_RADIUS.1 * es0).contains(&r) && d.length() <= 1.3 * r && d.z < 0.0
        });
        if let Some((role, _)) = eye {
            roles.entry(role).or_default().push((r, i));
            continue;
        }
        let in_mouth = c.x >= x_lo - margin
            && c.x <= x_hi + margin
            && c.y <= p.nose.y
            && c.y >= p.chin.y
            && c.z < lip_z
            && r < 1.5 * es0;
        if !in_mouth {
            continue;
        }
        let gap = g.positions.iter().map(|q| q.distance(c)).fold(f32::MAX, f32::min);
        if gap > HOLLOW * (hi - lo).length() {
            arches.push((c.y, r, i));
        } else if r >= TONGUE_RADIUS * es0 {
            roles.entry(PartRole::Tongue).or_default().push((r, i));
        } else {
            // A single tooth: by the mouth line.
            let role = if c.y >= line_y { PartRole::UpperTeeth } else { PartRole::LowerTeeth };
            roles.entry(role).or_default().push((r, i));
        }
    }
    // The arches: with two or more, the upper teeth are those above the middle of their box
    // centres' span (a closed mouth's lower arch reaches above the lip line); one alone goes by
    // the mouth line.
    let (y_lo, y_hi) = arches.iter().fold((f32::MAX, f32::MIN), |(l, h), a| (l.min(a.0), h.max(a.0)));
    let split = if arches.len() >= 2 && y_hi - y_lo > ARCH_SPREAD * es0 { 0.5 * (y_lo + y_hi) } else { line_y };
    for (y, r, i) in arches {
        let role = if y >= split { PartRole::UpperTeeth } else { PartRole::LowerTeeth };
        roles.entry(role).or_default().push((r, i));
    }
    roles
        .into_iter()
        .map(|(role, mut v)| {
            v.sort_by(|a, b| b.0.total_cmp(&a.0));
            (role, v.into_iter().map(|(_, i)| i).collect())
        })
        .collect()
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    fn geo(name: &str, positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Geometry {
        Geometry {
            name: name.into(),
            coord_def: None,
            positions,
            triangles,
            corner_uvs: None,
            normals: None,
            crease_angle: 0.0,
            solid: false,
            material: Default::default(),
        }
    }

    /// A lat-long sphere (its vertices all `r` from its box centre: hollow by the rule).
    fn sphere(name: &str, c: Vec3, r: f32) -> Geometry {
        let (lat, lon) = (8u32, 12u32);
        let mut p = Vec::new();
        for i in 0..=lat {
            for j in 0..lon {
                let (th, ph) =
                    (std::f32::consts::PI * i as f32 / lat as f32, std::f32::consts::TAU * j as f32 / lon as f32);
                p.push(c + r * Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin()));
            }
        }
        let mut t = Vec::new();
        for i in 0..lat {
            for j in 0..lon {
                let v = |a: u32, b: u32| a * lon + b % lon;
                t.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
                t.push([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
            }
        }
        geo(name, p, t)
    }

    /// A solid lump: a sphere with its centre as a vertex too (the tongue's many inner
    /// vertices, in short).
    fn blob(name: &str, c: Vec3, r: f32) -> Geometry {
        let mut g = sphere(name, c, r);
        g.positions.push(c);
        let n = g.positions.len() as u32 - 1;
        g.triangles.push([n, 0, 1]);
        g
    }

    /// A horseshoe band (an arch of teeth) opening backward, centred on `c` in x, front at `c.z`.
    fn arch(name: &str, c: Vec3, r: f32, h: f32) -> Geometry {
        let k = 10u32;
        let mut p = Vec::new();
        for i in 0..=k {
            let a = std::f32::consts::PI * i as f32 / k as f32;
            let q = Vec3::new(c.x + r * a.cos(), c.y, c.z - r + r * a.sin());
            p.push(q);
            p.push(q + Vec3::Y * h);
        }
        let t = (0..k).flat_map(|i| [[2 * i, 2 * i + 1, 2 * i + 2], [2 * i + 1, 2 * i + 3, 2 * i + 2]]).collect();
        geo(name, p, t)
    }

    #[test]
    fn eyes_arches_and_tongue_are_told_apart() {
        // A face 1 unit wide: pupils 0.6 apart at y = 1, lips at y = 0, chin at -0.5.
        let p = RolePoints {
            pupils: [Vec3::new(0.3, 1.0, 1.0), Vec3::new(-0.3, 1.0, 1.0)],
            corners: [Vec3::new(0.25, 0.0, 0.9), Vec3::new(-0.25, 0.0, 0.9)],
            lips: [Vec3::new(0.0, 0.01, 1.0), Vec3::new(0.0, -0.01, 1.0)],
            nose: Vec3::new(0.0, 0.4, 1.1),
            chin: Vec3::new(0.0, -0.5, 0.9),
        };
        let geos = vec![
            sphere("skin", Vec3::new(0.0, 0.5, 0.0), 1.0),
            sphere("l", Vec3::new(0.3, 1.0, 0.9), 0.12),
            sphere("r", Vec3::new(-0.3, 1.0, 0.9), 0.12),
            // Closed mouth: the lower arch reaches above the lip line, its centre too.
            arch("up", Vec3::new(0.0, 0.05, 0.95), 0.2, 0.15),
            arch("low", Vec3::new(0.0, -0.1, 0.93), 0.19, 0.16),
            blob("tongue", Vec3::new(0.0, 0.02, 0.75), 0.12),
        ];
        let roles = find_roles(&geos, 0, &p);
        assert_eq!(roles.get(&PartRole::LeftEye), Some(&vec![1]));
        assert_eq!(roles.get(&PartRole::RightEye), Some(&vec![2]));
        assert_eq!(roles.get(&PartRole::UpperTeeth), Some(&vec![3]), "{roles:?}");
        assert_eq!(roles.get(&PartRole::LowerTeeth), Some(&vec![4]), "{roles:?}");
        assert_eq!(roles.get(&PartRole::Tongue), Some(&vec![5]), "{roles:?}");
        let (c, r) = ball(&geos[1]).unwrap();
        assert!(c.distance(Vec3::new(0.3, 1.0, 0.9)) < 1e-5 && (r - 0.12).abs() < 1e-5, "{c} {r}");
    }
}
