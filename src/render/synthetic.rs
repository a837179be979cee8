//! Synthetic avatars for tests, benches and demonstrations: a UV-sphere "head", two
//! sphere eyes and a box mouth, each a Shape under its own Transform, with FDP feature
//! points on them so camera framing and FAPU measurement work. No file needed.

use glam::{Vec2, Vec3};

use crate::face::{Avatar, Geometry, Material, MeshInstance, TransformNode};
use crate::fap::{Fapu, FeaturePointId, NUM_FEATURE_POINTS};

/// What to build.
#[derive(Clone, Debug)]
pub struct Options {
    /// Sphere segments around (longitude); rings = half of it.
    pub segments: u32,
    /// Head radius.
    pub head_radius: f32,
    /// Give the head per-corner texture coordinates (equirectangular).
    pub head_uvs: bool,
    /// Texture URL for the head material (only stored; the caller supplies the image).
    pub head_texture: Option<String>,
}

impl Default for Options {
    fn default() -> Self {
        Options { segments: 32, head_radius: 1.0, head_uvs: false, head_texture: None }
    }
}

/// A UV sphere of `segments` x `segments/2` quads (fans at the poles), counter-clockwise
/// seen from outside. Vertices are shared (one per pole, no seam duplicates), so normals are
/// smooth everywhere; the equirectangular texture coordinates are per triangle corner.
pub fn uv_sphere(centre: Vec3, radius: f32, segments: u32) -> (Vec<Vec3>, Vec<[u32; 3]>, Vec<[Vec2; 3]>) {
    let segs = segments.max(3);
    let rings = (segs / 2).max(2);
    let mut positions = vec![centre + radius * Vec3::Y];
    for r in 1..rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32; // 0 at the top
        for s in 0..segs {
            let phi = std::f32::consts::TAU * s as f32 / segs as f32;
            positions.push(centre + radius * Vec3::new(theta.sin() * phi.sin(), theta.cos(), theta.sin() * phi.cos()));
        }
    }
    let bottom = positions.len() as u32;
    positions.push(centre - radius * Vec3::Y);
    // Vertex of ring r (0 = top pole, rings = bottom pole), segment s (wrapping).
    let index = |r: u32, s: u32| match r {
        0 => 0,
        r if r == rings => bottom,
        r => 1 + (r - 1) * segs + s % segs,
    };
    let uv = |r: u32, s: u32| Vec2::new(s as f32 / segs as f32, 1.0 - r as f32 / rings as f32);
    let mut triangles = Vec::new();
    let mut uvs = Vec::new();
    for r in 0..rings {
        for s in 0..segs {
            let (a, b, c, d) = (index(r, s), index(r + 1, s), index(r + 1, s + 1), index(r, s + 1));
            let (ua, ub, uc, ud) = (uv(r, s), uv(r + 1, s), uv(r + 1, s + 1), uv(r, s + 1));
            if r != 0 {
                triangles.push([a, b, d]);
                uvs.push([ua, ub, ud]);
            }
            if r + 1 != rings {
                triangles.push([b, c, d]);
                uvs.push([ub, uc, ud]);
            }
        }
    }
    (positions, triangles, uvs)
}

/// An axis-aligned box, 8 shared corners, 12 triangles counter-clockwise seen from outside.
pub fn cuboid(centre: Vec3, half: Vec3) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut positions = Vec::with_capacity(8);
    for i in 0..8u32 {
        let s = Vec3::new(
            if i & 1 != 0 { 1.0 } else { -1.0 },
            if i & 2 != 0 { 1.0 } else { -1.0 },
            if i & 4 != 0 { 1.0 } else { -1.0 },
        );
        positions.push(centre + s * half);
    }
    let quads: [[u32; 4]; 6] = [
        [0, 2, 3, 1], // -z
        [4, 5, 7, 6], // +z
        [0, 1, 5, 4], // -y
        [2, 6, 7, 3], // +y
        [0, 4, 6, 2], // -x
        [1, 3, 7, 5], // +x
    ];
    let triangles = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
    (positions, triangles)
}

fn material(diffuse: Vec3, specular: Vec3, shininess: f32) -> Material {
    Material { diffuse, specular, shininess, ..Material::default() }
}

/// The synthetic face: head (geometry 0), left eye (1), right eye (2), mouth (3), each under
/// its own Transform (0..=3), feature points for eyes, mouth corners, nose, chin and head top.
pub fn avatar(opts: &Options) -> Avatar {
    let r = opts.head_radius;
    let (head_p, head_t, head_uv) = uv_sphere(Vec3::ZERO, r, opts.segments);
    let eye_r = 0.12 * r;
    let eye_segs = (opts.segments / 2).max(8);
    let left_eye_c = Vec3::new(0.33 * r, 0.22 * r, 0.88 * r);
    let right_eye_c = Vec3::new(-0.33 * r, 0.22 * r, 0.88 * r);
    let (le_p, le_t, _) = uv_sphere(left_eye_c, eye_r, eye_segs);
    let (re_p, re_t, _) = uv_sphere(right_eye_c, eye_r, eye_segs);
    let mouth_c = Vec3::new(0.0, -0.42 * r, 0.86 * r);
    let mouth_half = Vec3::new(0.3 * r, 0.06 * r, 0.1 * r);
    let (m_p, m_t) = cuboid(mouth_c, mouth_half);

    let mut head_material = material(Vec3::new(0.85, 0.66, 0.55), Vec3::splat(0.25), 0.2);
    head_material.texture_url = opts.head_texture.clone();
    let geometries = vec![
        Geometry {
            name: "Head".into(),
            coord_def: Some("HeadCoord".into()),
            positions: head_p,
            triangles: head_t,
            corner_uvs: opts.head_uvs.then_some(head_uv),
            normals: None,
            crease_angle: 1.0,
            solid: true,
            material: head_material,
        },
        sphere_geometry("LeftEye", le_p, le_t),
        sphere_geometry("RightEye", re_p, re_t),
        Geometry {
            name: "Mouth".into(),
            coord_def: Some("MouthCoord".into()),
            positions: m_p,
            triangles: m_t,
            corner_uvs: None,
            normals: None,
            crease_angle: 0.0,
            solid: true,
            material: material(Vec3::new(0.6, 0.1, 0.12), Vec3::splat(0.1), 0.1),
        },
    ];
    let names = ["HeadT", "LeftEyeT", "RightEyeT", "MouthT"];
    let transforms =
        names.iter().map(|n| TransformNode { name: Some((*n).into()), ..TransformNode::default() }).collect();
    let instances = (0..4).map(|i| MeshInstance { geometry: i, parent: Some(i) }).collect();

    let mut feature_points = vec![None; NUM_FEATURE_POINTS];
    let mut put = |text: &str, p: Vec3| {
        if let Some(fp) = FeaturePointId::parse(text).and_then(|id| id.slot()).and_then(|s| feature_points.get_mut(s)) {
            *fp = Some(p);
        }
    };
    put("3.5", left_eye_c + Vec3::Z * eye_r); // left pupil
    put("3.6", right_eye_c + Vec3::Z * eye_r); // right pupil
    put("3.1", left_eye_c + Vec3::Y * eye_r); // left upper eyelid
    put("3.3", left_eye_c - Vec3::Y * eye_r); // left lower eyelid
    put("3.2", right_eye_c + Vec3::Y * eye_r);
    put("3.4", right_eye_c - Vec3::Y * eye_r);
    put("8.3", mouth_c + Vec3::new(mouth_half.x, 0.0, mouth_half.z)); // left mouth corner
    put("8.4", mouth_c + Vec3::new(-mouth_half.x, 0.0, mouth_half.z));
    put("9.15", Vec3::new(0.0, -0.05 * r, r)); // nose
    put("2.1", Vec3::new(0.0, -0.85 * r, 0.5 * r)); // chin
    put("11.1", Vec3::new(0.0, r, 0.0)); // top of head
    put("2.2", mouth_c + Vec3::new(0.0, mouth_half.y, mouth_half.z)); // upper lip
    put("2.3", mouth_c + Vec3::new(0.0, -mouth_half.y, mouth_half.z)); // lower lip
    let mut avatar =
        Avatar { geometries, transforms, instances, feature_points, tables: Vec::new(), fit: None, fapu: None };
    avatar.fapu = Fapu::from_feature_points(&avatar.feature_point_array()).ok();
    avatar
}

fn sphere_geometry(name: &str, positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Geometry {
    Geometry {
        name: name.into(),
        coord_def: Some(format!("{name}Coord")),
        positions,
        triangles,
        corner_uvs: None,
        normals: None,
        crease_angle: 1.0,
        solid: true,
        material: material(Vec3::new(0.15, 0.25, 0.55), Vec3::splat(0.8), 0.6),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_is_closed_and_outward() {
        let (p, t, uv) = uv_sphere(Vec3::ZERO, 1.0, 16);
        assert_eq!(t.len(), uv.len());
        // Every triangle's geometric normal points away from the centre.
        for tri in &t {
            let [a, b, c] = tri.map(|i| p[i as usize]);
            let n = (b - a).cross(c - a);
            assert!(n.dot((a + b + c) / 3.0) > 0.0, "inward triangle {tri:?}");
        }
        let (bp, bt) = cuboid(Vec3::ZERO, Vec3::ONE);
        for tri in &bt {
            let [a, b, c] = tri.map(|i| bp[i as usize]);
            assert!((b - a).cross(c - a).dot(a + b + c) > 0.0);
        }
    }

    #[test]
    fn avatar_has_units_and_feature_points() {
        let a = avatar(&Options::default());
        assert_eq!(a.geometries.len(), 4);
        assert!(a.feature_points.iter().filter(|p| p.is_some()).count() >= 10);
        assert!(a.fapu.is_some(), "FAPU must be measurable from the synthetic feature points");
    }
}
