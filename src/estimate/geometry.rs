//! Small geometry: rectangles, rotated regions of interest, 2D similarity / affine fits,
//! 3D rotation fits (Horn's quaternion method), and the bilinear sampler that feeds the models.

use glam::{Affine2, Mat2, Mat3, Vec2, Vec3};

/// A point in image pixels (+x right, +y down).
pub type Point = Vec2;

/// An axis-aligned rectangle in image pixels.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Rect {
    /// Left.
    pub x0: f32,
    /// Top.
    pub y0: f32,
    /// Right.
    pub x1: f32,
    /// Bottom.
    pub y1: f32,
}

impl Rect {
    /// Width (0 when inverted).
    pub fn width(&self) -> f32 {
        (self.x1 - self.x0).max(0.0)
    }
    /// Height (0 when inverted).
    pub fn height(&self) -> f32 {
        (self.y1 - self.y0).max(0.0)
    }
    /// Area.
    pub fn area(&self) -> f32 {
        self.width() * self.height()
    }
    /// Centre.
    pub fn center(&self) -> Point {
        Vec2::new((self.x0 + self.x1) / 2.0, (self.y0 + self.y1) / 2.0)
    }
    /// Intersection over union (0 for empty rectangles).
    pub fn iou(&self, o: &Rect) -> f32 {
        let inter = Rect { x0: self.x0.max(o.x0), y0: self.y0.max(o.y0), x1: self.x1.min(o.x1), y1: self.y1.min(o.y1) };
        let i = inter.area();
        let u = self.area() + o.area() - i;
        if u > 0.0 {
            i / u
        } else {
            0.0
        }
    }
    /// Bounding box of points (None when empty or not finite).
    pub fn bounding(points: impl IntoIterator<Item = Point>) -> Option<Rect> {
        let mut r: Option<Rect> = None;
        for p in points {
            if !p.is_finite() {
                return None;
            }
            r = Some(match r {
                None => Rect { x0: p.x, y0: p.y, x1: p.x, y1: p.y },
                Some(r) => Rect { x0: r.x0.min(p.x), y0: r.y0.min(p.y), x1: r.x1.max(p.x), y1: r.y1.max(p.y) },
            });
        }
        r
    }
    /// Grown by `f` times its size on every side.
    pub fn grown(&self, f: f32) -> Rect {
        let (dw, dh) = (self.width() * f, self.height() * f);
        Rect { x0: self.x0 - dw, y0: self.y0 - dh, x1: self.x1 + dw, y1: self.y1 + dh }
    }
}

/// A square region of interest rotated by `angle` (radians, image frame: positive turns +x
/// toward +y). Its local axes are `u = (cos, sin)` and `v = (-sin, cos)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Roi {
    /// Centre in image pixels.
    pub center: Point,
    /// Side length in image pixels.
    pub size: f32,
    /// Rotation in radians.
    pub angle: f32,
}

impl Roi {
    /// The map from a `side` x `side` model input's pixel coordinates to image pixels.
    pub fn to_image(&self, side: f32) -> Affine2 {
        let s = self.size / side;
        let rot = Mat2::from_angle(self.angle);
        let m = rot * Mat2::from_diagonal(Vec2::splat(s));
        // input (side/2, side/2) -> centre
        let t = self.center - m * Vec2::splat(side / 2.0);
        Affine2::from_mat2_translation(m, t)
    }

    /// The rotated square bounding `points` after rotating them by `-angle` about their
    /// bounding centre, scaled by `scale` (MediaPipe's landmarks-to-ROI rule).
    pub fn around(points: &[Point], angle: f32, scale: f32) -> Option<Roi> {
        let rot_inv = Mat2::from_angle(-angle);
        let r = Rect::bounding(points.iter().map(|&p| rot_inv * p))?;
        let c = Mat2::from_angle(angle) * r.center();
        let size = r.width().max(r.height()) * scale;
        (size > 1.0 && size.is_finite()).then_some(Roi { center: c, size, angle })
    }
}

/// Angle of the line from `a` to `b` in the image frame (radians), in (-pi, pi].
pub fn line_angle(a: Point, b: Point) -> f32 {
    (b.y - a.y).atan2(b.x - a.x)
}

/// Sample `img` through `map` (model input pixel -> image pixel, pixel centres at +0.5)
/// into an NHWC f32 tensor of `w` x `h` x 3, each channel scaled to `lo..hi`.
/// Outside the image the border colour is black (as MediaPipe pads).
pub fn sample_rgb(
    img: &image::RgbImage,
    map: &Affine2,
    w: usize,
    h: usize,
    lo: f32,
    hi: f32,
    flip_x: bool,
) -> Vec<f32> {
    let (iw, ih) = (img.width() as i64, img.height() as i64);
    let raw = img.as_raw();
    let scale = (hi - lo) / 255.0;
    let mut out = Vec::with_capacity(w * h * 3);
    let px = |x: i64, y: i64, c: usize| -> f32 {
        if x < 0 || y < 0 || x >= iw || y >= ih {
            return 0.0;
        }
        let i = ((y * iw + x) * 3) as usize + c;
        raw.get(i).map_or(0.0, |&v| f32::from(v))
    };
    for v in 0..h {
        for u in 0..w {
            let uu = if flip_x { (w - 1 - u) as f32 } else { u as f32 };
            let p = map.transform_point2(Vec2::new(uu + 0.5, v as f32 + 0.5)) - Vec2::splat(0.5);
            let (fx, fy) = (p.x.floor(), p.y.floor());
            let (ax, ay) = (p.x - fx, p.y - fy);
            let (x, y) = (fx as i64, fy as i64);
            for c in 0..3 {
                let top = px(x, y, c) * (1.0 - ax) + px(x + 1, y, c) * ax;
                let bot = px(x, y + 1, c) * (1.0 - ax) + px(x + 1, y + 1, c) * ax;
                out.push(lo + (top * (1.0 - ay) + bot * ay) * scale);
            }
        }
    }
    out
}

/// A 2D similarity (rotation, uniform scale, translation) or affine map fitted by least
/// squares, `dst ≈ map(src)`. `None` when the points are degenerate.
pub fn fit_similarity(src: &[Point], dst: &[Point]) -> Option<Affine2> {
    let n = src.len().min(dst.len());
    if n < 2 {
        return None;
    }
    let cs = src.iter().take(n).copied().sum::<Vec2>() / n as f32;
    let cd = dst.iter().take(n).copied().sum::<Vec2>() / n as f32;
    let (mut a, mut b, mut ss) = (0.0f64, 0.0f64, 0.0f64);
    for (s, d) in src.iter().zip(dst).take(n) {
        let (s, d) = (*s - cs, *d - cd);
        a += f64::from(s.x * d.x + s.y * d.y);
        b += f64::from(s.x * d.y - s.y * d.x);
        ss += f64::from(s.length_squared());
    }
    if ss <= 1e-9 {
        return None;
    }
    let (a, b) = ((a / ss) as f32, (b / ss) as f32);
    let m = Mat2::from_cols(Vec2::new(a, b), Vec2::new(-b, a));
    Some(Affine2::from_mat2_translation(m, cd - m * cs)).filter(|m| m.is_finite())
}

/// Least-squares affine map `dst ≈ map(src)` (needs 3 non-collinear points).
pub fn fit_affine(src: &[Point], dst: &[Point]) -> Option<Affine2> {
    let n = src.len().min(dst.len());
    if n < 3 {
        return None;
    }
    let cs = src.iter().take(n).copied().sum::<Vec2>() / n as f32;
    let cd = dst.iter().take(n).copied().sum::<Vec2>() / n as f32;
    // Solve M * S = D with S = sum s s^T, D = sum d s^T.
    let mut sxx = Mat2::ZERO;
    let mut dxs = Mat2::ZERO;
    for (s, d) in src.iter().zip(dst).take(n) {
        let (s, d) = (*s - cs, *d - cd);
        sxx += Mat2::from_cols(s * s.x, s * s.y);
        dxs += Mat2::from_cols(d * s.x, d * s.y);
    }
    if sxx.determinant().abs() < 1e-6 {
        return None;
    }
    let m = dxs * sxx.inverse();
    Some(Affine2::from_mat2_translation(m, cd - m * cs)).filter(|m| m.is_finite())
}

/// Best rotation, scale and translation with `dst ≈ s R src + t` (Horn 1987, quaternion
/// method; Jacobi eigen-decomposition of the 4x4 matrix, bounded sweeps).
pub fn fit_similarity_3d(src: &[Vec3], dst: &[Vec3]) -> Option<(Mat3, f32, Vec3)> {
    let n = src.len().min(dst.len());
    if n < 3 {
        return None;
    }
    let cs = src.iter().take(n).copied().sum::<Vec3>() / n as f32;
    let cd = dst.iter().take(n).copied().sum::<Vec3>() / n as f32;
    let mut m = [[0.0f64; 3]; 3];
    let (mut ss, mut sd) = (0.0f64, 0.0f64);
    for (s, d) in src.iter().zip(dst).take(n) {
        let (s, d) = (*s - cs, *d - cd);
        let (s, d) = ([s.x, s.y, s.z].map(f64::from), [d.x, d.y, d.z].map(f64::from));
        for (row, si) in m.iter_mut().zip(s) {
            for (cell, dj) in row.iter_mut().zip(d) {
                *cell += si * dj;
            }
        }
        ss += s.iter().map(|v| v * v).sum::<f64>();
        sd += d.iter().map(|v| v * v).sum::<f64>();
    }
    if ss <= 1e-12 || sd <= 1e-12 {
        return None;
    }
    let [[sxx, sxy, sxz], [syx, syy, syz], [szx, szy, szz]] = m;
    let k = [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ];
    let q = largest_eigenvector4(k)?;
    let rot = glam::Quat::from_xyzw(q[1] as f32, q[2] as f32, q[3] as f32, q[0] as f32).normalize();
    let r = Mat3::from_quat(rot);
    // scale: sum d . R s / sum |s|^2
    let mut num = 0.0f64;
    for (s, d) in src.iter().zip(dst).take(n) {
        num += f64::from((*d - cd).dot(r * (*s - cs)));
    }
    let scale = (num / ss) as f32;
    let t = cd - scale * (r * cs);
    (scale.is_finite() && scale > 0.0 && t.is_finite()).then_some((r, scale, t))
}

// Every index below is a loop variable over 0..4 (or `best`, the argmax of such a loop) into
// a 4x4 array: in bounds by construction. Cyclic Jacobi needs the (p, q) element pairs.
#[allow(clippy::indexing_slicing)]
fn largest_eigenvector4(mut a: [[f64; 4]; 4]) -> Option<[f64; 4]> {
    let mut v = [[0.0f64; 4]; 4];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for _sweep in 0..50 {
        let off: f64 = (0..4)
            .flat_map(|i| (0..4).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum();
        if off < 1e-22 {
            break;
        }
        for p in 0..4 {
            for q in (p + 1)..4 {
                if a[p][q].abs() < 1e-30 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for row in a.iter_mut() {
                    let (akp, akq) = (row[p], row[q]);
                    row[p] = c * akp - s * akq;
                    row[q] = s * akp + c * akq;
                }
                // Rows p < q of `a`, side by side.
                let (upper, lower) = a.split_at_mut(q);
                if let (Some(rp), Some(rq)) = (upper.get_mut(p), lower.first_mut()) {
                    for (x, y) in rp.iter_mut().zip(rq.iter_mut()) {
                        let (apk, aqk) = (*x, *y);
                        *x = c * apk - s * aqk;
                        *y = s * apk + c * aqk;
                    }
                }
                for row in v.iter_mut() {
                    let (vkp, vkq) = (row[p], row[q]);
                    row[p] = c * vkp - s * vkq;
                    row[q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let best = (0..4).max_by(|&i, &j| a[i][i].total_cmp(&a[j][j]))?;
    let e = [v[0][best], v[1][best], v[2][best], v[3][best]];
    e.iter().all(|x| x.is_finite()).then_some(e)
}

/// Pitch (positive = chin down), yaw (positive = nose toward the face's left) and roll
/// (positive = top of the head toward the face's right) of a rotation in the camera frame
/// (+x = viewer's right = the frontal face's left, +y up, +z toward the viewer), in radians,
/// following the directions of FAPs 48-50 (bitstream.md §6.2).
pub fn head_angles(r: &Mat3) -> [f32; 3] {
    // Column 2 is where the face's forward axis went, column 1 its up axis.
    let fwd = r.z_axis;
    let up = r.y_axis;
    let yaw = fwd.x.atan2(fwd.z);
    let pitch = (-fwd.y).atan2((fwd.x * fwd.x + fwd.z * fwd.z).sqrt());
    let roll = (-up.x).atan2(up.y);
    [pitch, yaw, roll]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn similarity_recovers_known_map() {
        let m = Affine2::from_scale_angle_translation(Vec2::splat(1.7), 0.3, Vec2::new(5.0, -2.0));
        let src = [Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0), Vec2::new(3.0, 7.0), Vec2::new(-4.0, 2.0)];
        let dst: Vec<_> = src.iter().map(|&p| m.transform_point2(p)).collect();
        let f = fit_similarity(&src, &dst).unwrap();
        for (s, d) in src.iter().zip(&dst) {
            assert!((f.transform_point2(*s) - *d).length() < 1e-3);
        }
        let a = fit_affine(&src, &dst).unwrap();
        for (s, d) in src.iter().zip(&dst) {
            assert!((a.transform_point2(*s) - *d).length() < 1e-3);
        }
        assert!(fit_similarity(&[Vec2::ONE, Vec2::ONE], &[Vec2::ZERO, Vec2::ONE]).is_none());
    }

    #[test]
    fn rotation_3d_fit_and_angles() {
        let r = Mat3::from_rotation_y(0.2) * Mat3::from_rotation_x(-0.1);
        let src =
            [Vec3::new(0.0, 0.0, 1.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0), Vec3::new(1.0, 2.0, 3.0)];
        let dst: Vec<_> = src.iter().map(|&p| 2.0 * (r * p) + Vec3::X).collect();
        let (fr, s, t) = fit_similarity_3d(&src, &dst).unwrap();
        assert!((s - 2.0).abs() < 1e-4, "{s}");
        assert!((t - Vec3::X).length() < 1e-4);
        assert!((fr - r).to_cols_array().iter().all(|v| v.abs() < 1e-4));
        let [pitch, yaw, _roll] = head_angles(&Mat3::from_rotation_y(0.2));
        assert!((yaw - 0.2).abs() < 1e-5 && pitch.abs() < 1e-5);
        let [pitch, _, _] = head_angles(&Mat3::from_rotation_x(0.1));
        assert!((pitch - 0.1).abs() < 1e-5, "rotation about +x moves the nose down: {pitch}");
        let [_, _, roll] = head_angles(&Mat3::from_rotation_z(0.1));
        assert!((roll - 0.1).abs() < 1e-5, "{roll}");
    }

    #[test]
    fn roi_maps_centre_and_corners() {
        let roi = Roi { center: Vec2::new(100.0, 50.0), size: 60.0, angle: 0.0 };
        let m = roi.to_image(192.0);
        assert!((m.transform_point2(Vec2::splat(96.0)) - roi.center).length() < 1e-4);
        assert!((m.transform_point2(Vec2::ZERO) - Vec2::new(70.0, 20.0)).length() < 1e-4);
    }
}
