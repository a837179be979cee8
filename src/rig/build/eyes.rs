//! Eyes: the eyeball spheres and the lid contours the eyelid FAPs follow.

use glam::Vec3;

use crate::face::Geometry;
use crate::fap::tables::fp;

use super::topology::bounds;
use super::Eyeball;
use crate::rig::points::{PartRole, RigSetup};
use crate::rig::regions::EyeFrame;

#[derive(Clone, Debug)]
pub(super) struct EyeContour {
    pub(super) upper_psi: Vec<(f32, f32)>,
    pub(super) lower_psi: Vec<(f32, f32)>,
    pub(super) upper_y: Vec<(f32, f32)>,
    pub(super) lower_y: Vec<(f32, f32)>,
    pub(super) x_range: (f32, f32),
}

pub(super) fn eyeball_for(geos: &[Geometry], setup: &RigSetup, left: bool, eye: Option<&EyeFrame>) -> Option<Eyeball> {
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

pub(super) fn contour_for(skin: &Geometry, loops: &[Vec<u32>], eye: &EyeFrame, ball: &Eyeball) -> EyeContour {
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
