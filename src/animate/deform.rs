//! FaceDefMesh: piecewise-linear vertex displacements (vrml-face-nodes.md §1.4, §3.1; the
//! seed paper's eq. 8-10).
//!
//! Borders I_1 < ... < I_n split the FAP axis into k = n - 1 intervals; D_{m,j} is the
//! displacement of vertex m per FAP unit on interval j, i.e. the *slope* dP/dF there, and the
//! displacement at F is the integral of the slope from 0 to F, times the FAPU size u:
//!
//! * F in an interval above the one holding 0 (seed eq. 8):
//!   `u (Σ_{i=k}^{j-1} (I_{i+1} - I_i) D_i + (F - I_j) D_j)` (the first term starts at 0),
//! * F in an interval below the one holding 0 (seed eq. 9):
//!   `u ((F - I_{j+1}) D_j + Σ_{i=j+1}^{k} (I_i - I_{i+1}) D_i)` (the last term ends at 0),
//! * F in the interval of 0 (seed eq. 10): `u F D_k`.
//!
//! 0 may be a border or lie inside an interval (the seed: "if FAP or 0 lies on one of the
//! boundaries, we can choose freely"); the interval holding 0 then contributes only its part
//! between 0 and its border. A table whose borders do not span 0 is refused
//! ([`check_interval_borders`]). This is the one implementation of the formula: the engine,
//! the rig ([`displacements_at`]) and, through the engine's poses, the glTF and VRML
//! exports all evaluate it here. The tests check it against a separate, case-by-case
//! transcription of eq. 8-10 (`tests/common/seed_formula.rs`).
//!
//! Choices the spec leaves open (§3.1, §8.2), as [`SignConvention`] and [`OutOfRange`]:
//! the integral form is the default; F outside [I_1, I_n] extends the first / last interval
//! linearly by default. Displacements are in the mesh's local frame (the Coordinate's),
//! before any Transform; several tables moving one vertex add up (superposition).
//!
//! [`CompiledMesh`] precomputes, per vertex, the integral at every border (already scaled by
//! u), so a frame costs one interval search per table and one multiply-add per vertex:
//! `disp = C_j + (F - I_j) u D_j`; in an interval with 0 as a border `C` drops out
//! (`disp = u D_j F`, [`CompiledMesh::from_zero`]), and the engine reads only the slopes.

use glam::{Vec3, Vec3A};

use crate::face::{check_interval_borders, FaceDefMesh};

/// Sign convention of the negative branch of the FaceDefMesh formula (§3.1, uncertain).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum SignConvention {
    /// D is the slope; the displacement is the integral from 0 to F (seed eq. 8-10; the
    /// weights of the negative branch are negative). Continuous, and a table with the same
    /// D on both sides moves a vertex the opposite way for negative F. Default.
    #[default]
    Integral,
    /// The variant quoted by some secondary write-ups: the negative branch uses the positive
    /// weights (I_{j+1} - F) and (I_{i+1} - I_i), i.e. the displacement for F < 0 is minus
    /// the integral. D on the negative side then gives the motion's direction for |F|.
    Magnitude,
}

/// What a FAP value outside [I_1, I_n] does (§3.1: not covered by the sources).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum OutOfRange {
    /// Continue the first / last interval's slope. Default (keeps continuity and linearity).
    #[default]
    Extend,
    /// Hold the displacement of the nearest border.
    Clamp,
}

/// Check a FaceDefMesh against its geometry's vertex count; the message names the rule.
pub fn validate(mesh: &FaceDefMesh, vertex_count: usize) -> Result<(), String> {
    let b = &mesh.interval_borders;
    check_interval_borders(b)?;
    let k = b.len() - 1;
    let expected = k.checked_mul(mesh.coord_index.len()).ok_or("displacement count overflows")?;
    if mesh.displacements.len() != expected {
        return Err(format!(
            "displacements has {} vectors, expected (intervals {k}) x (coordIndex {}) = {expected}",
            mesh.displacements.len(),
            mesh.coord_index.len()
        ));
    }
    if let Some((slot, &i)) = mesh.coord_index.iter().enumerate().find(|(_, &i)| i as usize >= vertex_count) {
        return Err(format!("coordIndex[{slot}] = {i} is outside the Coordinate's {vertex_count} points"));
    }
    if let Some(p) = mesh.displacements.iter().position(|d| !d.is_finite()) {
        return Err(format!("displacements[{p}] is not finite"));
    }
    Ok(())
}

/// A FaceDefMesh prepared for fast evaluation (module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct CompiledMesh {
    /// Geometry deformed.
    pub geometry: usize,
    /// Borders as reals, 0 inserted when it fell inside an interval.
    borders: Vec<f64>,
    /// Vertex indices.
    pub coord_index: Vec<u32>,
    /// Integral (scaled by u, signed per convention) at border b for vertex v: `b * V + v`.
    cum: Vec<Vec3A>,
    /// Slope scaled by u (signed per convention) on interval j for vertex v: `j * V + v`.
    slope: Vec<Vec3A>,
    range: OutOfRange,
}

/// Where a FAP value falls in a compiled table: interval and offset from its lower border.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Interval index.
    pub interval: usize,
    /// F - I_interval (after clamping).
    pub offset: f32,
}

impl CompiledMesh {
    /// Prepare a validated mesh ([`validate`] must have passed) with FAPU size `u`.
    pub fn new(mesh: &FaceDefMesh, u: f64, sign: SignConvention, range: OutOfRange) -> CompiledMesh {
        let v = mesh.coord_index.len();
        let k0 = mesh.interval_borders.len().saturating_sub(1);
        // Split an interval that holds 0 strictly inside, so every interval lies on one side.
        let mut borders = Vec::with_capacity(k0 + 2);
        let mut src = Vec::with_capacity(k0 + 1); // source interval of each new interval
        let ib = &mesh.interval_borders;
        for (j, (&lo, &hi)) in ib.iter().zip(ib.iter().skip(1)).enumerate() {
            borders.push(f64::from(lo));
            src.push(j);
            if lo < 0 && hi > 0 {
                borders.push(0.0);
                src.push(j);
            }
        }
        if let Some(&last) = mesh.interval_borders.last() {
            borders.push(f64::from(last));
        }
        // The magnitude convention mirrors by the sign of F, not by the side an interval lies
        // on: a table that starts (ends) at 0, extended below (above) it, needs an interval
        // on the other side of 0 with the mirrored slope. A virtual border 1 unit beyond 0
        // gives it; the extension continues that interval.
        if sign == SignConvention::Magnitude && range == OutOfRange::Extend {
            if borders.first() == Some(&0.0) && !src.is_empty() {
                borders.insert(0, -1.0);
                src.insert(0, 0);
            }
            if borders.last() == Some(&0.0) && !src.is_empty() {
                borders.push(1.0);
                src.push(k0.saturating_sub(1));
            }
        }
        let k = src.len();
        let zero = borders.iter().position(|&b| b == 0.0).unwrap_or(0);
        // Rows of `v` values per interval (slope) and per border (cum64). `max(1)`: with no
        // vertex both are empty and the chunk size only has to be non-zero.
        let row = v.max(1);
        let mut slope = vec![Vec3::ZERO; k * v];
        for ((&s, &upper), out) in src.iter().zip(borders.iter().skip(1)).zip(slope.chunks_exact_mut(row)) {
            let negative = upper <= 0.0;
            let factor = if negative && sign == SignConvention::Magnitude { -u } else { u };
            for (m, o) in out.iter_mut().enumerate() {
                let d = mesh.displacements.get(m * k0 + s).copied().unwrap_or(Vec3::ZERO);
                *o = (d.as_dvec3() * factor).as_vec3();
            }
        }
        // Integral at each border, outward from the zero border, in f64: border b's row from
        // its inner neighbour's row, the slope of the interval between them and its width.
        let mut cum64 = vec![glam::DVec3::ZERO; (k + 1) * v];
        let step = |inner: &[glam::DVec3], out: &mut [glam::DVec3], slope: &[Vec3], w: f64| {
            for ((o, &c), s) in out.iter_mut().zip(inner).zip(slope) {
                *o = c + s.as_dvec3() * w;
            }
        };
        // Upwards: border b = zero+1..=k from b-1 over interval b-1.
        let mut rows = cum64.chunks_exact_mut(row).skip(zero);
        if let Some(mut inner) = rows.next() {
            let intervals = slope.chunks_exact(row).skip(zero);
            let widths = borders.iter().skip(zero).zip(borders.iter().skip(zero + 1)).map(|(lo, hi)| hi - lo);
            for ((out, s), w) in rows.zip(intervals).zip(widths) {
                step(inner, out, s, w);
                inner = out;
            }
        }
        // Downwards: border b = zero-1..=0 from b+1 over interval b.
        let mut rows = cum64.chunks_exact_mut(row).take(zero + 1).rev();
        if let Some(mut inner) = rows.next() {
            let intervals = slope.chunks_exact(row).take(zero).rev();
            let widths = borders.iter().take(zero).zip(borders.iter().skip(1)).map(|(lo, hi)| lo - hi).rev();
            for ((out, s), w) in rows.zip(intervals).zip(widths) {
                step(inner, out, s, w);
                inner = out;
            }
        }
        let cum = cum64.into_iter().map(|c| Vec3A::from(c.as_vec3())).collect();
        let slope = slope.into_iter().map(Vec3A::from).collect();
        CompiledMesh { geometry: mesh.geometry, borders, coord_index: mesh.coord_index.clone(), cum, slope, range }
    }

    /// Interval and offset of FAP value `f`.
    pub fn segment(&self, f: f64) -> Segment {
        // A compiled validated mesh has at least 2 borders; without any there is no interval
        // and interval 0 holds no rows ([`CompiledMesh::interval`], [`CompiledMesh::rows`]).
        let (Some(&lo), Some((&hi, lower))) = (self.borders.first(), self.borders.split_last()) else {
            return Segment { interval: 0, offset: 0.0 };
        };
        let f = match self.range {
            OutOfRange::Extend => f,
            OutOfRange::Clamp => f.clamp(lo, hi),
        };
        let interval = lower.iter().rposition(|&b| b <= f).unwrap_or(0);
        // `interval` is a position in `lower`, or 0 with `lower` empty (one border: `lo`).
        let base = lower.get(interval).copied().unwrap_or(lo);
        Segment { interval, offset: (f - base) as f32 }
    }

    /// Number of vertices the table moves.
    pub fn len(&self) -> usize {
        self.coord_index.len()
    }

    /// Whether the table moves no vertex.
    pub fn is_empty(&self) -> bool {
        self.coord_index.is_empty()
    }

    /// Displacement of the table's vertex slot `m` at segment `s`.
    pub fn displacement(&self, s: Segment, m: usize) -> Vec3 {
        let v = self.coord_index.len();
        let c = self.cum.get(s.interval * v + m).copied().unwrap_or(Vec3A::ZERO);
        let d = self.slope.get(s.interval * v + m).copied().unwrap_or(Vec3A::ZERO);
        (c + d * s.offset).into()
    }

    /// Vertex indices, integrals at the lower border and slopes of interval `j` (empty
    /// slices for an interval that does not exist): the engine's inner loop reads these.
    pub fn interval(&self, j: usize) -> (&[u32], &[Vec3A], &[Vec3A]) {
        let v = self.coord_index.len();
        let range = j.checked_mul(v).and_then(|a| Some(a..a.checked_add(v)?));
        let cum = range.clone().and_then(|r| self.cum.get(r)).unwrap_or(&[]);
        let slope = range.and_then(|r| self.slope.get(r)).unwrap_or(&[]);
        (&self.coord_index, cum, slope)
    }

    /// For a segment in an interval with 0 as a border: F there (after clamping), since the
    /// integral from 0 is then the slope times F (`disp = u D_j F`, seed eq. 10 on either
    /// side of 0), and the engine's inner loop need not read the integrals
    /// ([`CompiledMesh::interval`]'s second slice). None for other intervals.
    pub fn from_zero(&self, s: Segment) -> Option<f32> {
        let lo = *self.borders.get(s.interval)?;
        let touches = lo == 0.0 || self.borders.get(s.interval + 1) == Some(&0.0);
        touches.then(|| (lo + f64::from(s.offset)) as f32)
    }

    /// `(vertex index, cum, slope)` rows of segment `s`, for the engine's inner loop.
    pub fn rows(&self, s: Segment) -> impl Iterator<Item = (usize, Vec3A, Vec3A)> + '_ {
        let v = self.coord_index.len();
        let cum = self.cum.get(s.interval * v..(s.interval + 1) * v).unwrap_or(&[]);
        let slope = self.slope.get(s.interval * v..(s.interval + 1) * v).unwrap_or(&[]);
        self.coord_index.iter().zip(cum.iter().zip(slope.iter())).map(|(&i, (&c, &d))| (i as usize, c, d))
    }
}

/// Displacements of a validated FaceDefMesh at FAP value `f`, FAPU size `u`, parallel to its
/// `coordIndex`, with the default conventions (integral, extend): for code that evaluates a
/// table once (the rig checks and scales its own tables with it) rather than per frame.
pub fn displacements_at(mesh: &FaceDefMesh, f: f64, u: f64) -> Vec<Vec3> {
    let c = CompiledMesh::new(mesh, u, SignConvention::Integral, OutOfRange::Extend);
    let s = c.segment(f);
    (0..c.len()).map(|m| c.displacement(s, m)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mesh(borders: Vec<i32>, d: Vec<Vec3>) -> FaceDefMesh {
        FaceDefMesh { geometry: 0, interval_borders: borders, coord_index: vec![0], displacements: d }
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    const I: SignConvention = SignConvention::Integral;
    const M: SignConvention = SignConvention::Magnitude;
    const E: OutOfRange = OutOfRange::Extend;
    const C: OutOfRange = OutOfRange::Clamp;

    /// The spec's example table: borders [-1000 0 500 1000], D = (1,0,0), (0.9,0,0), (1.5,0,4).
    fn spec_table() -> (Vec<i32>, Vec<Vec3>) {
        (vec![-1000, 0, 500, 1000], vec![Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.9, 0.0, 0.0), Vec3::new(1.5, 0.0, 4.0)])
    }

    /// The compiled table of a one-vertex mesh evaluated at `f`.
    fn at(b: &[i32], d: &[Vec3], f: f64, u: f64, sign: SignConvention, range: OutOfRange) -> Vec3 {
        let c = CompiledMesh::new(&mesh(b.to_vec(), d.to_vec()), u, sign, range);
        c.displacement(c.segment(f), 0)
    }

    #[test]
    fn hand_computed_cases() {
        let (b, d) = spec_table();
        let u = 0.5;
        // In the zero segment (eq. 10): 300 * 0.9 * u.
        assert!(close(at(&b, &d, 300.0, u, I, E), Vec3::new(135.0, 0.0, 0.0)));
        // Above (eq. 8): 500 * 0.9 + 200 * (1.5, 0, 4) = (750, 0, 800), times u.
        assert!(close(at(&b, &d, 700.0, u, I, E), Vec3::new(375.0, 0.0, 400.0)));
        // Below (eq. 9): (-400 - 0) * (1,0,0) = (-400, 0, 0), times u: the opposite way.
        assert!(close(at(&b, &d, -400.0, u, I, E), Vec3::new(-200.0, 0.0, 0.0)));
        // The other convention flips the negative side only.
        assert!(close(at(&b, &d, -400.0, u, M, E), Vec3::new(200.0, 0.0, 0.0)));
        assert!(close(at(&b, &d, 700.0, u, M, E), Vec3::new(375.0, 0.0, 400.0)));
        // Outside: extend the last slope, or clamp at 1000 -> (450 + 750, 0, 2000) u.
        assert!(close(at(&b, &d, 1200.0, 1.0, I, E), Vec3::new(1500.0, 0.0, 2800.0)));
        assert!(close(at(&b, &d, 1200.0, 1.0, I, C), Vec3::new(1200.0, 0.0, 2000.0)));
        assert!(close(at(&b, &d, -1500.0, 1.0, I, C), Vec3::new(-1000.0, 0.0, 0.0)));
        assert!(close(at(&b, &d, -1500.0, 1.0, I, E), Vec3::new(-1500.0, 0.0, 0.0)));
        assert_eq!(at(&b, &d, 0.0, u, I, E), Vec3::ZERO);
    }

    #[test]
    fn multi_interval_negative_side() {
        // Borders [-600 -200 0 100]: below -200 the slope is (0,2,0), between (0,1,0).
        let b = vec![-600, -200, 0, 100];
        let d = vec![Vec3::new(0.0, 2.0, 0.0), Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 0.0, 1.0)];
        // -500: (-500 - -200) * 2 + (-200 - 0) * 1 = -600 - 200 = -800.
        assert!(close(at(&b, &d, -500.0, 1.0, I, E), Vec3::new(0.0, -800.0, 0.0)));
        assert!(close(at(&b, &d, -500.0, 1.0, M, E), Vec3::new(0.0, 800.0, 0.0)));
        assert!(close(at(&b, &d, -100.0, 1.0, I, E), Vec3::new(0.0, -100.0, 0.0)));
    }

    #[test]
    fn zero_inside_a_segment_as_the_seed_allows() {
        // Borders [-100 50 300]: 0 lies inside [-100, 50], which contributes from 0 only.
        let b = vec![-100, 50, 300];
        let d = vec![Vec3::X, Vec3::Y];
        assert!(close(at(&b, &d, 20.0, 1.0, I, E), Vec3::new(20.0, 0.0, 0.0)));
        assert!(close(at(&b, &d, -80.0, 1.0, I, E), Vec3::new(-80.0, 0.0, 0.0)));
        assert!(close(at(&b, &d, -80.0, 1.0, M, E), Vec3::new(80.0, 0.0, 0.0)));
        // eq. 8 with k = 0: (50 - 0) X + (100 - 50) Y, not a full (50 - -100) X.
        assert!(close(at(&b, &d, 100.0, 1.0, I, E), Vec3::new(50.0, 50.0, 0.0)));
        // Borders all on one side but for 0 inside the last segment: [-300 -100 40].
        let b = vec![-300, -100, 40];
        let d = vec![Vec3::Z, Vec3::X];
        // eq. 9 with k = 1: (-200 - -100) Z + (-100 - 0) X.
        assert!(close(at(&b, &d, -200.0, 1.0, I, E), Vec3::new(-100.0, 0.0, -100.0)));
        assert!(close(at(&b, &d, 30.0, 2.0, I, E), Vec3::new(60.0, 0.0, 0.0)));
    }

    #[test]
    fn displacements_at_uses_the_compiled_table() {
        let m = FaceDefMesh {
            geometry: 0,
            interval_borders: vec![-1000, 0, 500, 1000],
            coord_index: vec![7],
            displacements: vec![Vec3::X, Vec3::new(0.9, 0.0, 0.0), Vec3::new(1.5, 0.0, 4.0)],
        };
        let one = |f: f64| displacements_at(&m, f, 2.0).first().copied().unwrap_or(Vec3::NAN);
        assert_eq!(one(0.0), Vec3::ZERO);
        assert!(close(one(250.0), Vec3::new(450.0, 0.0, 0.0)));
        assert!(close(one(750.0), Vec3::new(900.0 + 750.0, 0.0, 2000.0)));
        assert!(close(one(-500.0), Vec3::new(-1000.0, 0.0, 0.0)));
        // Extension beyond the last border keeps the last slope.
        assert!(close(one(1100.0) - one(1000.0), Vec3::new(300.0, 0.0, 800.0)));
    }

    #[test]
    fn validation_names_the_rule() {
        let (b, d) = spec_table();
        assert!(validate(&mesh(b.clone(), d.clone()), 1).is_ok());
        assert!(validate(&mesh(vec![0, 0, 10], d.clone()), 1).unwrap_err().contains("increase strictly"));
        assert!(validate(&mesh(vec![10, 20, 30, 40], d.clone()), 1).unwrap_err().contains("do not span 0"));
        assert!(validate(&mesh(vec![-40, -20, -10, -1], d.clone()), 1).unwrap_err().contains("do not span 0"));
        assert!(validate(&mesh(vec![-40, 20, 30, 40], d.clone()), 1).is_ok());
        assert!(validate(&mesh(b.clone(), d[..2].to_vec()), 1).unwrap_err().contains("expected"));
        assert!(validate(&mesh(b.clone(), d.clone()), 0).unwrap_err().contains("coordIndex[0]"));
        assert!(validate(&mesh(vec![0], vec![]), 1).is_err());
        let mut nan = d.clone();
        nan[1].y = f32::NAN;
        assert!(validate(&mesh(b, nan), 1).unwrap_err().contains("not finite"));
    }

    #[test]
    fn unvalidated_meshes_do_not_panic() {
        // No borders: no interval, so no rows.
        let c = CompiledMesh::new(&mesh(vec![], vec![]), 1.0, I, E);
        assert_eq!(c.segment(5.0), Segment { interval: 0, offset: 0.0 });
        assert_eq!(c.rows(c.segment(5.0)).count(), 0);
        // One border: interval 0 from it, still no rows.
        let c = CompiledMesh::new(&mesh(vec![0], vec![]), 1.0, I, C);
        assert_eq!(c.segment(5.0), Segment { interval: 0, offset: 0.0 });
        assert_eq!(c.rows(c.segment(5.0)).count(), 0);
        // No vertex: valid, and nothing moves.
        let (b, _) = spec_table();
        let empty = FaceDefMesh { geometry: 0, interval_borders: b, coord_index: vec![], displacements: vec![] };
        assert!(validate(&empty, 0).is_ok());
        let c = CompiledMesh::new(&empty, 1.0, M, E);
        assert_eq!(c.rows(c.segment(700.0)).count(), 0);
    }
}
