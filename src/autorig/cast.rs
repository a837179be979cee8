//! From picture to surface: the ray of a pixel of a [`Camera`] render and its first hit on a set
//! of meshes (Möller-Trumbore over every triangle; a head has a few tens of thousands).

use glam::{Vec2, Vec3};

use crate::face::Geometry;
use crate::render::Camera;

/// A ray: origin and unit direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Origin (the camera eye).
    pub origin: Vec3,
    /// Unit direction.
    pub dir: Vec3,
}

/// The ray through pixel position `px` (continuous pixel coordinates, (0, 0) the top-left
/// corner) of a `width` x `height` render seen by `camera` (the rasteriser's viewport:
/// x = (ndc.x / 2 + 1/2) W, y = (1/2 - ndc.y / 2) H).
pub fn pixel_ray(camera: &Camera, width: u32, height: u32, px: Vec2) -> Option<Ray> {
    let (w, h) = (width as f32, height as f32);
    if w <= 0.0 || h <= 0.0 {
        return None;
    }
    let ndc = Vec2::new(px.x / w * 2.0 - 1.0, 1.0 - px.y / h * 2.0);
    let inv = (camera.projection(w / h) * camera.view_matrix()).inverse();
    let far = inv.project_point3(ndc.extend(1.0));
    let dir = (far - camera.eye).try_normalize()?;
    Some(Ray { origin: camera.eye, dir })
}

/// Pixel position of a world point (the inverse of [`pixel_ray`]); None behind the camera.
pub fn project(camera: &Camera, width: u32, height: u32, p: Vec3) -> Option<Vec2> {
    let (w, h) = (width as f32, height as f32);
    let clip = camera.projection(w / h) * camera.view_matrix() * p.extend(1.0);
    if clip.w <= 0.0 {
        return None;
    }
    let ndc = clip.truncate() / clip.w;
    Some(Vec2::new((ndc.x * 0.5 + 0.5) * w, (0.5 - ndc.y * 0.5) * h))
}

/// A hit: distance along the ray, geometry, triangle, and the point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance from the origin.
    pub t: f32,
    /// Geometry index (into the slice given to [`first_hit`]).
    pub geometry: usize,
    /// Triangle index.
    pub triangle: usize,
    /// Hit point.
    pub point: Vec3,
}

/// Ray / triangle intersection distance (both faces count).
pub fn intersect(ray: &Ray, a: Vec3, b: Vec3, c: Vec3) -> Option<f32> {
    let e1 = b - a;
    let e2 = c - a;
    let p = ray.dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let s = ray.origin - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = ray.dir.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > 0.0).then_some(t)
}

/// The nearest hit of `ray` on the geometries whose index `use_geometry` accepts.
pub fn first_hit(ray: &Ray, geometries: &[Geometry], use_geometry: impl Fn(usize) -> bool) -> Option<Hit> {
    let mut best: Option<Hit> = None;
    for (g, geo) in geometries.iter().enumerate().filter(|(g, _)| use_geometry(*g)) {
        for (k, tri) in geo.triangles.iter().enumerate() {
            let v = |i: u32| geo.positions.get(i as usize).copied();
            let (Some(a), Some(b), Some(c)) = (v(tri[0]), v(tri[1]), v(tri[2])) else { continue };
            if let Some(t) = intersect(ray, a, b, c) {
                if best.is_none_or(|h| t < h.t) {
                    best = Some(Hit { t, geometry: g, triangle: k, point: ray.origin + ray.dir * t });
                }
            }
        }
    }
    best
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn a_pixel_ray_hits_what_projects_there() {
        let cam = Camera::framing(
            Vec3::splat(-1.0),
            Vec3::splat(1.0),
            Vec3::Z,
            Vec3::Y,
            1.0,
            (Vec3::splat(-1.0), Vec3::splat(1.0)),
        );
        let p = Vec3::new(0.3, -0.2, 0.5);
        let px = project(&cam, 200, 100, p).unwrap();
        let ray = pixel_ray(&cam, 200, 100, px).unwrap();
        let off = (p - ray.origin) - ray.dir * (p - ray.origin).dot(ray.dir);
        assert!(off.length() < 1e-4, "{off}");
        // The top-left quarter of the picture is up and to the left.
        let r = pixel_ray(&cam, 200, 100, Vec2::new(10.0, 10.0)).unwrap();
        assert!(r.dir.x < 0.0 && r.dir.y > 0.0 && r.dir.z < 0.0, "{:?}", r.dir);
    }

    #[test]
    fn the_nearest_triangle_is_hit() {
        let ray = Ray { origin: Vec3::new(0.1, 0.1, 5.0), dir: -Vec3::Z };
        let tri = |z: f32| [Vec3::new(-1.0, -1.0, z), Vec3::new(1.0, -1.0, z), Vec3::new(0.0, 1.0, z)];
        let g = |z: f32| Geometry {
            name: String::new(),
            coord_def: None,
            positions: tri(z).to_vec(),
            triangles: vec![[0, 1, 2]],
            corner_uvs: None,
            normals: None,
            crease_angle: 0.0,
            solid: false,
            material: Default::default(),
        };
        let geos = [g(0.0), g(1.0), g(-1.0)];
        let h = first_hit(&ray, &geos, |_| true).unwrap();
        assert_eq!(h.geometry, 1);
        assert!((h.point.z - 1.0).abs() < 1e-6);
        assert!(first_hit(&ray, &geos, |g| g == 2).is_some_and(|h| (h.t - 6.0).abs() < 1e-5));
        let miss = Ray { origin: Vec3::new(3.0, 0.0, 5.0), dir: -Vec3::Z };
        assert!(first_hit(&miss, &geos, |_| true).is_none());
    }
}
