//! What the per-FAP builders share: the rig context and its queries (anchors, jaw weights,
//! eye transforms).

use glam::Vec3;

use crate::face::{FaceDefMesh, FaceDefTransform, Geometry};
use crate::fap::tables::FeaturePointId;
use crate::fap::Fapu;

use super::eyes::EyeContour;
use super::shape::smoothstep;
use super::Eyeball;
use crate::rig::motion::JAW_REGIONS;
use crate::rig::points::{PartRole, RigSetup};
use crate::rig::regions::{FaceFrame, Region};

/// The left (`left`) or right member of a per-eye pair.
pub(super) fn eye_side<T>(pair: &[T; 2], left: bool) -> &T {
    let [l, r] = pair;
    if left {
        l
    } else {
        r
    }
}

/// Everything the per-FAP builders need.
pub(super) struct Ctx<'a> {
    pub(super) geos: &'a [Geometry],
    /// `geos[setup.skin]`.
    pub(super) skin_geo: &'a Geometry,
    pub(super) setup: &'a RigSetup,
    pub(super) frame: FaceFrame,
    pub(super) fapu: Fapu,
    pub(super) labels: Vec<Region>,
    pub(super) eyeballs: [Option<Eyeball>; 2],
    /// Per eye: upper and lower contour samples (x, psi) and (x, y), sorted by x.
    pub(super) contours: [Option<EyeContour>; 2],
    pub(super) jaw_pivot: Vec3,
}

/// A built low-level table and its report details.
pub(super) struct Built {
    pub(super) meshes: Vec<FaceDefMesh>,
    pub(super) transforms: Vec<FaceDefTransform>,
    pub(super) anchor: Option<(usize, u32)>,
    pub(super) borders: Vec<i32>,
    pub(super) note: String,
}

impl Ctx<'_> {
    pub(super) fn skin(&self) -> &Geometry {
        self.skin_geo
    }

    /// Geometry `g`, or an error naming it.
    pub(super) fn geo(&self, g: usize) -> Result<&Geometry, String> {
        self.geos.get(g).ok_or_else(|| format!("mesh {g} does not exist ({} meshes)", self.geos.len()))
    }

    pub(super) fn es0(&self) -> f32 {
        self.frame.es0
    }

    /// The vertex a feature point is tied to in geometry `g`: the vertex it was given as, or
    /// the nearest vertex passing `filter`.
    pub(super) fn anchor(&self, id: FeaturePointId, g: usize, filter: &dyn Fn(u32) -> bool) -> Option<u32> {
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
    pub(super) fn jaw_weight(&self, p: Vec3, label: Option<Region>) -> f32 {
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
    pub(super) fn jaw_weights(&self) -> Vec<(usize, Vec<(u32, f32)>)> {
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

    pub(super) fn eye_transform(&self, left: bool) -> Option<usize> {
        let role = if left { PartRole::LeftEye } else { PartRole::RightEye };
        if self.setup.part(role).is_empty() || eye_side(&self.eyeballs, left).is_none() {
            return None;
        }
        // Transform 0 is the head; the eyes follow when present.
        let has_left = !self.setup.part(PartRole::LeftEye).is_empty();
        Some(if left || !has_left { 1 } else { 2 })
    }
}
