//! Shape helpers of the generator: falloffs, sampled and linear tables, rotations about x,
//! piecewise-linear curves.

use glam::{Quat, Vec3};

use crate::face::FaceDefMesh;

/// Smallest |slope| kept in a table (model units per FAP unit); smaller weights are dropped.
pub(super) const MIN_WEIGHT: f32 = 1e-4;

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
pub(super) struct Sampled {
    pub(super) geometry: usize,
    pub(super) borders: Vec<i32>,
    pub(super) u: f32,
    pub(super) rows: Vec<(u32, Vec<Vec3>)>,
}

impl Sampled {
    pub(super) fn into_mesh(self) -> Option<FaceDefMesh> {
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
pub(super) fn linear(geometry: usize, borders: &[i32], weights: &[(u32, f32)], dir: Vec3) -> Option<FaceDefMesh> {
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
pub(super) fn linear_field(geometry: usize, borders: &[i32], slopes: &[(u32, Vec3)]) -> Option<FaceDefMesh> {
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
pub(super) fn rotate_x(p: Vec3, pivot: Vec3, angle: f32) -> Vec3 {
    Quat::from_rotation_x(angle) * (p - pivot) + pivot
}

/// The rotation about the x axis through `pivot` that moves `point` by `dy` in y, keeping its
/// distance to the axis (asin branch with z > 0: the point stays in front of the axis).
pub(super) fn angle_for_dy(point: Vec3, pivot: Vec3, dy: f32) -> f32 {
    let rel = point - pivot;
    let r = (rel.y * rel.y + rel.z * rel.z).sqrt().max(1e-9);
    let psi0 = rel.y.atan2(rel.z);
    let psi1 = ((rel.y + dy) / r).clamp(-1.0, 1.0).asin();
    psi0 - psi1
}

/// Piecewise-linear function over sorted (x, y) samples, clamped at the ends.
pub(super) fn interp(samples: &[(f32, f32)], x: f32) -> f32 {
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
}
