//! The ROI of an image as a network input: bilinear samples through a map, in the layout
//! the network takes.

use glam::{Affine2, Vec2};
use image::RgbImage;

/// [`geometry::sample_rgb`](crate::estimate::geometry::sample_rgb) of a `side` x `side` input, bit for
/// bit the same values, written channel-planar (NCHW) with `planar`, else interleaved
/// (NHWC). Pixels whose four neighbours are all inside the image read them without bounds
/// tests; the others go through the same border rule (black outside).
#[cfg_attr(not(feature = "onnx"), allow(dead_code))]
pub(super) fn sample_rgb_into(
    img: &RgbImage,
    map: &Affine2,
    side: usize,
    range: (f32, f32),
    flip_x: bool,
    planar: bool,
) -> Vec<f32> {
    let (lo, hi) = range;
    let (iw, ih) = (img.width() as i64, img.height() as i64);
    let raw = img.as_raw();
    let scale = (hi - lo) / 255.0;
    let plane = side * side;
    let mut out = vec![0.0f32; plane * 3];
    let px = |x: i64, y: i64, c: usize| -> f32 {
        if x < 0 || y < 0 || x >= iw || y >= ih {
            return 0.0;
        }
        let i = ((y * iw + x) * 3) as usize + c;
        raw.get(i).map_or(0.0, |&v| f32::from(v))
    };
    let stride = (iw.max(0) as usize) * 3;
    let six = |i: usize| raw.get(i..i + 6).and_then(|s| <&[u8; 6]>::try_from(s).ok());
    for v in 0..side {
        for u in 0..side {
            let uu = if flip_x { (side - 1 - u) as f32 } else { u as f32 };
            let p = map.transform_point2(Vec2::new(uu + 0.5, v as f32 + 0.5)) - Vec2::splat(0.5);
            let (fx, fy) = (floor(p.x), floor(p.y));
            let (ax, ay) = (p.x - fx, p.y - fy);
            let (x, y) = (fx as i64, fy as i64);
            // The four neighbours' bytes when all are inside: rows y and y + 1 from x.
            let inside = x >= 0 && y >= 0 && x + 1 < iw && y + 1 < ih;
            let i = if inside { y as usize * stride + x as usize * 3 } else { 0 };
            let value = |p00: f32, p10: f32, p01: f32, p11: f32| {
                let top = p00 * (1.0 - ax) + p10 * ax;
                let bot = p01 * (1.0 - ax) + p11 * ax;
                lo + (top * (1.0 - ay) + bot * ay) * scale
            };
            let rgb: [f32; 3] = match (inside, six(i), six(i + stride)) {
                (true, Some(t), Some(b)) => {
                    let f = |q: u8| f32::from(q);
                    [
                        value(f(t[0]), f(t[3]), f(b[0]), f(b[3])),
                        value(f(t[1]), f(t[4]), f(b[1]), f(b[4])),
                        value(f(t[2]), f(t[5]), f(b[2]), f(b[5])),
                    ]
                }
                _ => [0, 1, 2].map(|c| value(px(x, y, c), px(x + 1, y, c), px(x, y + 1, c), px(x + 1, y + 1, c))),
            };
            let k = v * side + u;
            for (c, value) in rgb.into_iter().enumerate() {
                let slot = if planar { c * plane + k } else { k * 3 + c };
                if let Some(o) = out.get_mut(slot) {
                    *o = value;
                }
            }
        }
    }
    out
}

#[cfg_attr(not(feature = "onnx"), allow(dead_code))]
/// `x.floor()` without the libm call the baseline x86-64 target makes of it (no SSE4.1
/// `roundss`): the same value for every finite `x` (through the integers, exact below 2^63;
/// beyond 2^23 every float is an integer already) and NaN for NaN.
fn floor(x: f32) -> f32 {
    if x.abs() >= 8_388_608.0 || x.is_nan() {
        return if x.is_nan() { x } else { x.floor() };
    }
    let t = x as i32 as f32;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimate::geometry::sample_rgb;

    /// `sample_rgb_into` gives `sample_rgb`'s values bit for bit, interleaved and planar,
    /// mirrored or not, for maps inside, across and outside the image's border.
    #[test]
    fn sampler_matches_sample_rgb() {
        let img = RgbImage::from_fn(37, 29, |x, y| image::Rgb([(x * 7 + y) as u8, (y * 9) as u8, (x * y % 251) as u8]));
        let maps = [
            Affine2::from_scale_angle_translation(Vec2::splat(0.6), 0.3, Vec2::new(5.0, 3.0)),
            Affine2::from_scale_angle_translation(Vec2::splat(1.7), -0.5, Vec2::new(-9.0, 12.5)),
            Affine2::from_scale_angle_translation(Vec2::splat(0.9), 2.0, Vec2::new(40.0, -3.0)),
        ];
        for map in &maps {
            for flip in [false, true] {
                let side = 16;
                let want = sample_rgb(&img, map, side, side, -1.0, 1.0, flip);
                let nhwc = sample_rgb_into(&img, map, side, (-1.0, 1.0), flip, false);
                assert!(want.iter().zip(&nhwc).all(|(a, b)| a.to_bits() == b.to_bits()) && want.len() == nhwc.len());
                let nchw = sample_rgb_into(&img, map, side, (-1.0, 1.0), flip, true);
                let plane = side * side;
                for (i, px) in want.chunks_exact(3).enumerate() {
                    for (c, v) in px.iter().enumerate() {
                        assert_eq!(v.to_bits(), nchw[c * plane + i].to_bits(), "pixel {i} channel {c}");
                    }
                }
            }
        }
        // Some of the first map's pixels are inside, the third's partly outside (black).
        let third = sample_rgb_into(&img, &maps[2], 16, (0.0, 1.0), false, false);
        assert!(third.contains(&0.0) && third.iter().any(|&v| v > 0.0));
    }

    #[test]
    fn floor_is_floor() {
        for x in [-3.5f32, -3.0, -0.25, -0.0, 0.0, 0.25, 2.999, 3.0, 1e7, -1e7, 8_388_607.5, -8_388_607.5, 3e9, -3e9] {
            assert_eq!(floor(x).to_bits() | 0x8000_0000, x.floor().to_bits() | 0x8000_0000, "{x}");
            assert_eq!(floor(x), x.floor(), "{x}");
        }
        assert!(floor(f32::NAN).is_nan());
    }
}
