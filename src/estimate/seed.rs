//! The seed paper's image processing (§3.E, Fig. 3-5), usable alone or to refine the mesh:
//! the face is split into brow, eye and mouth regions, each processed as the paper says,
//! and feature points are read off the contours.
//!
//! - Brows: grey, binarised at the automatic threshold 0.38 (of the region's grey range,
//!   [`BROW_THRESHOLD`]), eroded by a 3x3 square, contour; 4.1-4.6 are the contour's inner
//!   end, uppermost point and outer end.
//! - Eyes: smoothed, binarised (Otsu), Sobel gradient and Canny edges, contours; corners
//!   3.7/3.8/3.11/3.12 are the dark contour's horizontal ends, the eyelids 3.1-3.4 the
//!   nearest Canny edges above and below the pupil, the pupil 3.5/3.6 the darkest blob.
//! - Mouth: smoothed, Sobel vertical gradient (the horizontal lip edges), binarised (Otsu),
//!   contours; 8.1-8.4 from the outer contour, 2.2-2.5 from the dark gap between the lips.
//!
//! Regions come from the detector's keypoints ([`FaceRegions::from_detection`]) or from the
//! mesh ([`FaceRegions::from_mesh`]). The regions are taken axis-aligned: the method, like
//! the paper's, expects an upright face.

use glam::Vec2;
use image::{GrayImage, Luma, RgbImage};
use imageproc::contours::{find_contours, BorderType};
use imageproc::distance_transform::Norm;

use super::detect::{keypoint, Detection};
use super::geometry::Rect;
use super::mesh::MeshLandmarks;
use super::points::FeaturePoints;
use crate::fap::tables::{fp, FeaturePointId};

/// The paper's brow threshold (fraction of the grey range).
pub const BROW_THRESHOLD: f32 = 0.38;
/// Gaussian smoothing before the eye and mouth edges (pixels).
pub const SMOOTHING_SIGMA: f32 = 1.0;
/// Canny thresholds on the smoothed eye region.
pub const CANNY_LOW: f32 = 20.0;
/// Canny high threshold.
pub const CANNY_HIGH: f32 = 50.0;
/// Regions larger than this (pixels on the long side) are processed downscaled.
pub const MAX_REGION_SIDE: u32 = 256;

/// The five regions: index 0 = subject's left (image right), 1 = subject's right.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct FaceRegions {
    /// Brows.
    pub brows: [Rect; 2],
    /// Eyes.
    pub eyes: [Rect; 2],
    /// Mouth.
    pub mouth: Rect,
}

/// Face Mesh landmarks bounding each region.
pub mod mesh_regions {
    /// Subject's left brow (upper and lower contour).
    pub const LEFT_BROW: &[usize] = &[336, 296, 334, 293, 300, 285, 295, 282, 283, 276];
    /// Subject's right brow.
    pub const RIGHT_BROW: &[usize] = &[107, 66, 105, 63, 70, 55, 65, 52, 53, 46];
    /// Subject's left eye contour.
    pub const LEFT_EYE: &[usize] = &[263, 466, 388, 387, 386, 385, 384, 398, 362, 382, 381, 380, 374, 373, 390, 249];
    /// Subject's right eye contour.
    pub const RIGHT_EYE: &[usize] = &[33, 246, 161, 160, 159, 158, 157, 173, 133, 155, 154, 153, 145, 144, 163, 7];
    /// Outer lip contour.
    pub const LIPS: &[usize] =
        &[61, 185, 40, 39, 37, 0, 267, 269, 270, 409, 291, 375, 321, 405, 314, 17, 84, 181, 91, 146];
}

impl FaceRegions {
    /// Regions from BlazeFace's keypoints, in proportions of the inter-ocular distance.
    pub fn from_detection(d: &Detection) -> FaceRegions {
        let (r, l, mouth) =
            (d.keypoints[keypoint::RIGHT_EYE], d.keypoints[keypoint::LEFT_EYE], d.keypoints[keypoint::MOUTH]);
        let iod = l.distance(r).max(1.0);
        let rect = |c: Vec2, w: f32, y0: f32, y1: f32| Rect {
            x0: c.x - w * iod / 2.0,
            y0: c.y + y0 * iod,
            x1: c.x + w * iod / 2.0,
            y1: c.y + y1 * iod,
        };
        FaceRegions {
            brows: [rect(l, 0.9, -0.65, -0.15), rect(r, 0.9, -0.65, -0.15)],
            eyes: [rect(l, 0.7, -0.2, 0.2), rect(r, 0.7, -0.2, 0.2)],
            mouth: rect(mouth, 1.1, -0.3, 0.35),
        }
    }

    /// Regions bounding the mesh's brow, eye and lip landmarks, grown by 20 %.
    pub fn from_mesh(m: &MeshLandmarks) -> FaceRegions {
        let rect = |idx: &[usize], grow: f32| {
            Rect::bounding(idx.iter().filter_map(|&i| m.xy(i))).map(|r| r.grown(grow)).unwrap_or(Rect {
                x0: 0.0,
                y0: 0.0,
                x1: 0.0,
                y1: 0.0,
            })
        };
        use mesh_regions::*;
        FaceRegions {
            brows: [rect(LEFT_BROW, 0.3), rect(RIGHT_BROW, 0.3)],
            eyes: [rect(LEFT_EYE, 0.2), rect(RIGHT_EYE, 0.2)],
            mouth: rect(LIPS, 0.2),
        }
    }
}

/// What the seed processing found.
#[derive(Clone, Debug, Default)]
pub struct SeedResult {
    /// The regions.
    pub regions: Option<FaceRegions>,
    /// Contours in image pixels (for overlays).
    pub contours: Vec<Vec<Vec2>>,
    /// Feature points found.
    pub points: FeaturePoints,
}

/// A grey crop of a region with its placement in the image.
struct Crop {
    img: GrayImage,
    x0: f32,
    y0: f32,
    scale: f32,
}

impl Crop {
    fn new(grey: &GrayImage, r: &Rect) -> Option<Crop> {
        let x0 = r.x0.max(0.0).floor();
        let y0 = r.y0.max(0.0).floor();
        let x1 = r.x1.min(grey.width() as f32).ceil();
        let y1 = r.y1.min(grey.height() as f32).ceil();
        if !(x1 - x0 >= 6.0 && y1 - y0 >= 6.0) {
            return None;
        }
        let (w, h) = ((x1 - x0) as u32, (y1 - y0) as u32);
        let mut img = image::imageops::crop_imm(grey, x0 as u32, y0 as u32, w, h).to_image();
        let mut scale = 1.0;
        let long = w.max(h);
        if long > MAX_REGION_SIDE {
            scale = long as f32 / MAX_REGION_SIDE as f32;
            let (nw, nh) = (((w as f32 / scale) as u32).max(1), ((h as f32 / scale) as u32).max(1));
            img = image::imageops::resize(&img, nw, nh, image::imageops::FilterType::Triangle);
        }
        Some(Crop { img, x0, y0, scale })
    }
    fn to_image(&self, x: f32, y: f32) -> Vec2 {
        Vec2::new(self.x0 + (x + 0.5) * self.scale, self.y0 + (y + 0.5) * self.scale)
    }
}

fn stretch(img: &GrayImage) -> GrayImage {
    let (lo, hi) = img.pixels().fold((255u8, 0u8), |(lo, hi), p| (lo.min(p[0]), hi.max(p[0])));
    let range = f32::from(hi.saturating_sub(lo)).max(1.0);
    GrayImage::from_fn(img.width(), img.height(), |x, y| {
        let v = f32::from(img.get_pixel(x, y)[0].saturating_sub(lo)) / range;
        Luma([(v * 255.0).round() as u8])
    })
}

/// Binary image: 255 where `pred(value)`.
fn binarise(img: &GrayImage, pred: impl Fn(u8) -> bool) -> GrayImage {
    GrayImage::from_fn(img.width(), img.height(), |x, y| Luma([if pred(img.get_pixel(x, y)[0]) { 255 } else { 0 }]))
}

/// The largest outer contour (by bounding-box area) whose centre lies inside `keep`.
fn largest_contour(bin: &GrayImage, keep: impl Fn(f32, f32) -> bool) -> Option<Vec<(f32, f32)>> {
    find_contours::<i32>(bin)
        .into_iter()
        .filter(|c| c.border_type == BorderType::Outer && c.points.len() >= 4)
        .map(|c| c.points.iter().map(|p| (p.x as f32, p.y as f32)).collect::<Vec<_>>())
        .filter(|pts| {
            let n = pts.len() as f32;
            let (cx, cy) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0 / n, a.1 + p.1 / n));
            keep(cx, cy)
        })
        .max_by(|a, b| bbox_area(a).total_cmp(&bbox_area(b)))
}

fn bbox_area(p: &[(f32, f32)]) -> f32 {
    let (mut x0, mut y0, mut x1, mut y1) = (f32::MAX, f32::MAX, f32::MIN, f32::MIN);
    for &(x, y) in p {
        x0 = x0.min(x);
        y0 = y0.min(y);
        x1 = x1.max(x);
        y1 = y1.max(y);
    }
    (x1 - x0).max(0.0) * (y1 - y0).max(0.0)
}

/// Mean of the contour points within 1 px of the extreme of `key`.
fn extreme(pts: &[(f32, f32)], key: impl Fn(&(f32, f32)) -> f32, max: bool) -> Option<(f32, f32)> {
    let sign = if max { 1.0 } else { -1.0 };
    let best = pts.iter().map(|p| sign * key(p)).fold(f32::MIN, f32::max);
    let sel: Vec<_> = pts.iter().filter(|p| sign * key(p) >= best - 1.0).collect();
    let n = sel.len() as f32;
    (n > 0.0).then(|| sel.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0 / n, a.1 + p.1 / n)))
}

/// Run the paper's processing on all regions.
pub fn locate_regions(img: &RgbImage, regions: &FaceRegions) -> SeedResult {
    let grey = image::imageops::grayscale(img);
    let mut out = SeedResult { regions: Some(*regions), ..SeedResult::default() };
    for (side, (b, e)) in regions.brows.iter().zip(&regions.eyes).enumerate() {
        brow(&grey, b, side, &mut out);
        eye(&grey, e, side, &mut out);
    }
    mouth(&grey, &regions.mouth, &mut out);
    out
}

fn push_contour(out: &mut SeedResult, crop: &Crop, pts: &[(f32, f32)]) {
    out.contours.push(pts.iter().map(|&(x, y)| crop.to_image(x, y)).collect());
}

fn set(out: &mut SeedResult, crop: &Crop, id: FeaturePointId, p: Option<(f32, f32)>) {
    if let Some((x, y)) = p {
        out.points.set(id, crop.to_image(x, y));
    }
}

/// Brow: grey, threshold 0.38, 3x3 erosion, contour.
fn brow(grey: &GrayImage, r: &Rect, side: usize, out: &mut SeedResult) {
    let Some(crop) = Crop::new(grey, r) else { return };
    let level = (BROW_THRESHOLD * 255.0).round() as u8;
    let bin = binarise(&stretch(&crop.img), |v| v < level);
    let bin = imageproc::morphology::erode(&bin, Norm::LInf, 1);
    let h = crop.img.height() as f32;
    let Some(c) = largest_contour(&bin, |_, cy| cy < h * 0.8) else { return };
    push_contour(out, &crop, &c);
    // Subject's left brow (side 0) is on the image right: its inner end has the smallest x.
    let inner_is_min_x = side == 0;
    let (inner, top, outer) = if side == 0 { (fp(4, 1), fp(4, 3), fp(4, 5)) } else { (fp(4, 2), fp(4, 4), fp(4, 6)) };
    set(out, &crop, inner, extreme(&c, |p| p.0, !inner_is_min_x));
    set(out, &crop, outer, extreme(&c, |p| p.0, inner_is_min_x));
    set(out, &crop, top, extreme(&c, |p| p.1, false));
}

/// Eye: smoothing, binarisation, Sobel and Canny edges, contours.
fn eye(grey: &GrayImage, r: &Rect, side: usize, out: &mut SeedResult) {
    let Some(crop) = Crop::new(grey, r) else { return };
    let smooth = imageproc::filter::gaussian_blur_f32(&stretch(&crop.img), SMOOTHING_SIGMA);
    let level = imageproc::contrast::otsu_level(&smooth);
    let bin = binarise(&smooth, |v| v < level);
    let (w, h) = (smooth.width() as f32, smooth.height() as f32);
    let Some(c) = largest_contour(&bin, |cx, cy| (cx - w / 2.0).abs() < w * 0.3 && (cy - h / 2.0).abs() < h * 0.3)
    else {
        return;
    };
    push_contour(out, &crop, &c);
    let (upper, lower, pupil, outer, inner) = if side == 0 {
        (fp(3, 1), fp(3, 3), fp(3, 5), fp(3, 7), fp(3, 11))
    } else {
        (fp(3, 2), fp(3, 4), fp(3, 6), fp(3, 8), fp(3, 12))
    };
    // Subject's left eye: outer corner has the largest x.
    set(out, &crop, outer, extreme(&c, |p| p.0, side == 0));
    set(out, &crop, inner, extreme(&c, |p| p.0, side != 0));
    // Pupil: centroid of the darkest 8 % of the pixels inside the contour's bounding box.
    let mut vals: Vec<u8> = smooth.pixels().map(|p| p[0]).collect();
    vals.sort_unstable();
    let dark = vals.get(vals.len() * 8 / 100).copied().unwrap_or(0);
    let (mut sx, mut sy, mut n) = (0.0f32, 0.0f32, 0.0f32);
    for (x, y, p) in smooth.enumerate_pixels() {
        if p[0] <= dark {
            sx += x as f32;
            sy += y as f32;
            n += 1.0;
        }
    }
    if n == 0.0 {
        return;
    }
    let (px, py) = (sx / n, sy / n);
    set(out, &crop, pupil, Some((px, py)));
    // Eyelids: strongest Canny edge above and below the pupil in its column band, checked
    // against the Sobel magnitude.
    let edges = imageproc::edges::canny(&smooth, CANNY_LOW, CANNY_HIGH);
    let grad = imageproc::gradients::sobel_gradients(&smooth);
    let col = px.round() as i64;
    let find = |dir: i64| -> Option<(f32, f32)> {
        let mut y = py.round() as i64 + dir * 2;
        let mut best: Option<(f32, f32, u16)> = None;
        while y >= 0 && (y as u32) < smooth.height() {
            for dx in -1..=1i64 {
                let x = col + dx;
                if x >= 0 && (x as u32) < smooth.width() && edges.get_pixel(x as u32, y as u32)[0] > 0 {
                    let g = grad.get_pixel(x as u32, y as u32)[0];
                    if best.is_none_or(|b| g > b.2) {
                        best = Some((x as f32, y as f32, g));
                    }
                }
            }
            if best.is_some() {
                break;
            }
            y += dir;
        }
        best.map(|b| (b.0, b.1))
    };
    set(out, &crop, upper, find(-1));
    set(out, &crop, lower, find(1));
}

/// Mouth: smoothing, Sobel vertical gradient, binarisation, contours; inner lips from the
/// dark gap along the centre column.
fn mouth(grey: &GrayImage, r: &Rect, out: &mut SeedResult) {
    let Some(crop) = Crop::new(grey, r) else { return };
    let smooth = imageproc::filter::gaussian_blur_f32(&stretch(&crop.img), SMOOTHING_SIGMA);
    let gy = imageproc::gradients::vertical_sobel(&smooth);
    let max = gy.pixels().map(|p| p[0].unsigned_abs()).max().unwrap_or(0).max(1);
    let mag = GrayImage::from_fn(smooth.width(), smooth.height(), |x, y| {
        Luma([(u32::from(gy.get_pixel(x, y)[0].unsigned_abs()) * 255 / u32::from(max)) as u8])
    });
    let level = imageproc::contrast::otsu_level(&mag);
    let bin = imageproc::morphology::close(&binarise(&mag, |v| v > level), Norm::LInf, 2);
    let (w, h) = (smooth.width() as f32, smooth.height() as f32);
    let Some(c) = largest_contour(&bin, |cx, cy| (cx - w / 2.0).abs() < w * 0.25 && (cy - h / 2.0).abs() < h * 0.3)
    else {
        return;
    };
    push_contour(out, &crop, &c);
    set(out, &crop, fp(8, 3), extreme(&c, |p| p.0, true));
    set(out, &crop, fp(8, 4), extreme(&c, |p| p.0, false));
    let mid = (extreme(&c, |p| p.0, true).map_or(w / 2.0, |p| p.0)
        + extreme(&c, |p| p.0, false).map_or(w / 2.0, |p| p.0))
        / 2.0;
    let band: Vec<_> = c.iter().filter(|p| (p.0 - mid).abs() <= 1.5).copied().collect();
    let top = extreme(&band, |p| p.1, false);
    let bottom = extreme(&band, |p| p.1, true);
    set(out, &crop, fp(8, 1), top);
    set(out, &crop, fp(8, 2), bottom);
    let (Some(top), Some(bottom)) = (top, bottom) else { return };
    // Inner lips: the darkest run along the centre column between the outer lips.
    let x = (mid.round() as u32).min(smooth.width().saturating_sub(1));
    let (y0, y1) = (top.1.max(0.0) as u32, (bottom.1 as u32).min(smooth.height().saturating_sub(1)));
    if y1 <= y0 + 2 {
        return;
    }
    let column: Vec<u8> = (y0..=y1).map(|y| smooth.get_pixel(x, y)[0]).collect();
    let Some((dy, &darkest)) = column.iter().enumerate().min_by_key(|(_, &v)| v) else { return };
    let lip_level = {
        let mut s = column.clone();
        s.sort_unstable();
        s.get(s.len() / 2).copied().unwrap_or(0)
    };
    let gap = darkest.saturating_add(lip_level.saturating_sub(darkest) / 3);
    let mut a = dy;
    while a > 0 && column.get(a - 1).is_some_and(|&v| v <= gap) {
        a -= 1;
    }
    let mut b = dy;
    while column.get(b + 1).is_some_and(|&v| v <= gap) {
        b += 1;
    }
    let yy = |i: usize| y0 as f32 + i as f32;
    set(out, &crop, fp(2, 2), Some((mid, yy(a))));
    set(out, &crop, fp(2, 3), Some((mid, yy(b))));
    // Inner corners: follow the dark line outward from the centre.
    let row = ((yy(a) + yy(b)) / 2.0).round() as u32;
    let row = row.min(smooth.height().saturating_sub(1));
    let walk = |step: i64| -> f32 {
        let mut xx = x as i64;
        loop {
            let nx = xx + step;
            if nx < 0 || nx as u32 >= smooth.width() || smooth.get_pixel(nx as u32, row)[0] > gap {
                break;
            }
            xx = nx;
        }
        xx as f32
    };
    set(out, &crop, fp(2, 4), Some((walk(1), row as f32)));
    set(out, &crop, fp(2, 5), Some((walk(-1), row as f32)));
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic face: light skin, dark brows, dark almond eyes, dark mouth line.
    fn synthetic() -> (RgbImage, FaceRegions) {
        let mut img = RgbImage::from_pixel(200, 200, image::Rgb([200, 170, 150]));
        let mut fill = |x0: u32, y0: u32, x1: u32, y1: u32, v: u8| {
            for y in y0..y1 {
                for x in x0..x1 {
                    img.put_pixel(x, y, image::Rgb([v, v, v]));
                }
            }
        };
        fill(115, 50, 160, 58, 40); // left brow (image right)
        fill(40, 50, 85, 58, 40); // right brow
        fill(120, 75, 155, 85, 60); // left eye
        fill(45, 75, 80, 85, 60);
        fill(130, 77, 140, 83, 10); // pupils
        fill(57, 77, 67, 83, 10);
        fill(70, 140, 130, 148, 90); // lips
        fill(78, 143, 122, 145, 20); // gap
        let r = |x0: f32, y0: f32, x1: f32, y1: f32| Rect { x0, y0, x1, y1 };
        let regions = FaceRegions {
            brows: [r(105.0, 40.0, 170.0, 68.0), r(30.0, 40.0, 95.0, 68.0)],
            eyes: [r(110.0, 68.0, 165.0, 92.0), r(35.0, 68.0, 90.0, 92.0)],
            mouth: r(55.0, 125.0, 145.0, 165.0),
        };
        (img, regions)
    }

    #[test]
    fn finds_points_on_a_synthetic_face() {
        let (img, regions) = synthetic();
        let s = locate_regions(&img, &regions);
        let near = |id, x: f32, y: f32, tol: f32| {
            let p = s.points.get(id).unwrap_or_else(|| panic!("{id} missing"));
            assert!((p - Vec2::new(x, y)).length() <= tol, "{id}: {p} vs ({x}, {y})");
        };
        near(fp(4, 1), 116.0, 54.0, 3.0);
        near(fp(4, 5), 159.0, 54.0, 3.0);
        near(fp(4, 2), 84.0, 54.0, 3.0);
        near(fp(4, 6), 41.0, 54.0, 3.0);
        near(fp(3, 7), 155.0, 80.0, 3.0);
        near(fp(3, 11), 120.0, 80.0, 3.0);
        near(fp(3, 5), 135.0, 80.0, 3.0);
        near(fp(8, 3), 130.0, 144.0, 4.0);
        near(fp(8, 4), 70.0, 144.0, 4.0);
        assert!(s.contours.len() >= 5);
    }

    #[test]
    fn tiny_or_outside_regions_are_skipped() {
        let (img, _) = synthetic();
        let r = Rect { x0: 500.0, y0: 500.0, x1: 600.0, y1: 600.0 };
        let s = locate_regions(&img, &FaceRegions { brows: [r; 2], eyes: [r; 2], mouth: r });
        assert!(s.points.is_empty());
    }
}
