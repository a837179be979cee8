//! Contact sheets of the sample human's visemes and expressions (FAP 1 / FAP 2 tables at full
//! amplitude 63), each in a front and a three-quarter view, labelled:
//!
//! `cargo run --release --example human_sheet [samples/human.wrl] [docs]`
//!
//! writes `docs/human-visemes.png` (14 visemes) and `docs/human-expressions.png` (neutral and
//! the 6 expressions). `docs/human.md` shows them.

use std::path::{Path, PathBuf};

use fba::animate::{Engine, FapState};
use fba::face::Avatar;
use fba::fap::tables::{EXPRESSION_NAMES, VISEME_NAMES};
use fba::render::{Camera, RenderOptions, Renderer, View};
use image::{Rgb, RgbImage};

/// One cell: the picture side in pixels.
const CELL: u32 = 240;
/// Label strip under each pair of views.
const STRIP: u32 = 22;

/// 3x5 capitals, digits and a few signs (rows top first, bit 2 = left column).
fn glyph(c: char) -> [u8; 5] {
    match c.to_ascii_uppercase() {
        'A' => [2, 5, 7, 5, 5],
        'B' => [6, 5, 6, 5, 6],
        'C' => [3, 4, 4, 4, 3],
        'D' => [6, 5, 5, 5, 6],
        'E' => [7, 4, 6, 4, 7],
        'F' => [7, 4, 6, 4, 4],
        'G' => [3, 4, 5, 5, 3],
        'H' => [5, 5, 7, 5, 5],
        'I' => [7, 2, 2, 2, 7],
        'J' => [1, 1, 1, 5, 2],
        'K' => [5, 5, 6, 5, 5],
        'L' => [4, 4, 4, 4, 7],
        'M' => [5, 7, 7, 5, 5],
        'N' => [6, 5, 5, 5, 5],
        'O' => [2, 5, 5, 5, 2],
        'P' => [6, 5, 6, 4, 4],
        'Q' => [2, 5, 5, 6, 3],
        'R' => [6, 5, 6, 5, 5],
        'S' => [3, 4, 2, 1, 6],
        'T' => [7, 2, 2, 2, 2],
        'U' => [5, 5, 5, 5, 7],
        'V' => [5, 5, 5, 5, 2],
        'W' => [5, 5, 7, 7, 5],
        'X' => [5, 5, 2, 5, 5],
        'Y' => [5, 5, 2, 2, 2],
        'Z' => [7, 1, 2, 4, 7],
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 3, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 2, 2, 2],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        '=' => [0, 7, 0, 7, 0],
        ':' => [0, 2, 0, 2, 0],
        _ => [0; 5],
    }
}

fn draw_label(img: &mut RgbImage, x: u32, y: u32, text: &str, scale: u32) {
    for (i, c) in text.chars().enumerate() {
        let gx = x + i as u32 * 4 * scale;
        for (row, bits) in glyph(c).iter().enumerate() {
            for col in 0..3u32 {
                if bits & (4 >> col) != 0 {
                    for dy in 0..scale {
                        for dx in 0..scale {
                            let (px, py) = (gx + col * scale + dx, y + row as u32 * scale + dy);
                            if px < img.width() && py < img.height() {
                                img.put_pixel(px, py, Rgb([235, 235, 235]));
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Render one state in a view (camera framed on the neutral face, so cells compare).
fn render(
    avatar: &Avatar,
    engine: &mut Engine,
    state: &FapState,
    view: View,
) -> Result<RgbImage, Box<dyn std::error::Error>> {
    let options = RenderOptions { width: CELL, height: CELL, view, ..RenderOptions::default() };
    let neutral = fba::render::neutral_pose(avatar);
    let camera = Camera::frame_face(avatar, &neutral, view, 1.0);
    let mut renderer = Renderer::with_camera(avatar, options, camera)?;
    Ok(renderer.render(engine.update(state)))
}

/// A sheet of `cells` (label, state), `cols` pairs per row.
fn sheet(avatar: &Avatar, cells: &[(String, FapState)], cols: u32) -> Result<RgbImage, Box<dyn std::error::Error>> {
    let rows = (cells.len() as u32).div_ceil(cols);
    let (w, h) = (2 * CELL, CELL + STRIP);
    let mut out = RgbImage::from_pixel(cols * w, rows * h, Rgb([30, 32, 38]));
    let mut engine = Engine::new(avatar)?;
    for (i, (label, state)) in cells.iter().enumerate() {
        let (cx, cy) = ((i as u32 % cols) * w, (i as u32 / cols) * h);
        for (k, view) in [View::Front, View::ThreeQuarter].into_iter().enumerate() {
            let img = render(avatar, &mut engine, state, view)?;
            image::imageops::replace(&mut out, &img, i64::from(cx + k as u32 * CELL), i64::from(cy));
        }
        draw_label(&mut out, cx + 8, cy + CELL + 4, label, 3);
    }
    Ok(out)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let wrl = PathBuf::from(args.first().map_or("samples/human.wrl", String::as_str));
    let dir = PathBuf::from(args.get(1).map_or("docs", String::as_str));
    let avatar = Avatar::load(&wrl)?;
    let mut visemes = Vec::new();
    for (v, name) in VISEME_NAMES.iter().enumerate().skip(1) {
        let mut s = FapState { viseme_sent: true, ..FapState::default() };
        if let Some(a) = s.visemes.get_mut(v) {
            *a = 63.0;
        }
        visemes.push((format!("{v} {name}"), s));
    }
    let mut expressions = Vec::new();
    for (e, name) in EXPRESSION_NAMES.iter().enumerate() {
        let mut s = FapState { expression_sent: e > 0, ..FapState::default() };
        if let Some(a) = s.expressions.get_mut(e).filter(|_| e > 0) {
            *a = 63.0;
        }
        expressions.push((format!("{e} {name}"), s));
    }
    write(&dir.join("human-visemes.png"), &sheet(&avatar, &visemes, 4)?)?;
    write(&dir.join("human-expressions.png"), &sheet(&avatar, &expressions, 4)?)?;
    Ok(())
}

fn write(path: &Path, img: &RgbImage) -> Result<(), Box<dyn std::error::Error>> {
    fba::render::output::write_png(path, img)?;
    println!("wrote {}", path.display());
    Ok(())
}
