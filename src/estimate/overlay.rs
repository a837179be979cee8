//! Overlay PNGs: the seed regions (yellow), contours (cyan), Face Mesh landmarks (grey dots),
//! irises (blue circles) and the MPEG-4 feature points (red crosses) drawn on the photo.

use std::path::Path;

use image::{Rgb, RgbImage};
use imageproc::drawing::{draw_cross_mut, draw_hollow_circle_mut, draw_hollow_rect_mut, draw_line_segment_mut};

use super::pipeline::Located;
use super::points::FeaturePoints;
use super::seed::FaceRegions;
use super::EstimateError;

const REGION: Rgb<u8> = Rgb([255, 220, 0]);
const CONTOUR: Rgb<u8> = Rgb([0, 230, 230]);
const MESH: Rgb<u8> = Rgb([160, 160, 160]);
const IRIS: Rgb<u8> = Rgb([60, 120, 255]);
const POINT: Rgb<u8> = Rgb([255, 30, 30]);

fn rect(img: &mut RgbImage, r: &super::Rect) {
    if r.width() >= 1.0 && r.height() >= 1.0 && r.x0.abs() < 1e6 && r.y0.abs() < 1e6 {
        let rr = imageproc::rect::Rect::at(r.x0 as i32, r.y0 as i32).of_size(r.width() as u32, r.height() as u32);
        draw_hollow_rect_mut(img, rr, REGION);
    }
}

/// Draw everything `located` holds on a copy of `photo`.
pub fn draw(photo: &RgbImage, located: &Located) -> RgbImage {
    let mut img = photo.clone();
    if let Some(m) = &located.mesh {
        for p in &m.points {
            if p.x >= 0.0 && p.y >= 0.0 && (p.x as u32) < img.width() && (p.y as u32) < img.height() {
                img.put_pixel(p.x as u32, p.y as u32, MESH);
            }
        }
    }
    if let Some(s) = &located.seed {
        if let Some(FaceRegions { brows, eyes, mouth }) = &s.regions {
            for r in brows.iter().chain(eyes.iter()).chain(std::iter::once(mouth)) {
                rect(&mut img, r);
            }
        }
        for c in &s.contours {
            for (a, b) in c.iter().zip(c.iter().skip(1)) {
                draw_line_segment_mut(&mut img, (a.x, a.y), (b.x, b.y), CONTOUR);
            }
        }
    }
    if let Some(irises) = &located.irises {
        for ir in irises.iter().flatten() {
            let r = ir.radius.round().clamp(1.0, 10_000.0) as i32;
            draw_hollow_circle_mut(&mut img, (ir.center[0] as i32, ir.center[1] as i32), r, IRIS);
        }
    }
    draw_points(&mut img, &located.points);
    img
}

/// Draw feature points as crosses.
pub fn draw_points(img: &mut RgbImage, points: &FeaturePoints) {
    for (_, p) in points.iter() {
        if p.x.abs() < 1e6 && p.y.abs() < 1e6 {
            draw_cross_mut(img, POINT, p.x.round() as i32, p.y.round() as i32);
        }
    }
}

/// Encode as PNG and write atomically.
pub fn write_png(img: &RgbImage, path: &Path) -> Result<(), EstimateError> {
    let mut bytes = Vec::new();
    image::DynamicImage::ImageRgb8(img.clone())
        .write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
        .map_err(|e| EstimateError::Photo { path: path.to_path_buf(), reason: format!("cannot encode PNG: {e}") })?;
    crate::io::write_atomic(path, &bytes)?;
    Ok(())
}
