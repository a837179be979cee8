//! A tiny built-in 3x5 bitmap font (digits, a few capitals and signs) for frame numbers and
//! labels on rendered pictures, so no font file is needed.

use image::{Rgb, RgbImage};

/// Glyph width and height in font pixels.
pub const GLYPH_W: u32 = 3;
/// Glyph height.
pub const GLYPH_H: u32 = 5;

/// Rows of a glyph, top first, bit 2 = left column. Unknown characters draw as blanks.
fn glyph(c: char) -> [u8; 5] {
    match c.to_ascii_uppercase() {
        '0' => [0b111, 0b101, 0b101, 0b101, 0b111],
        '1' => [0b010, 0b110, 0b010, 0b010, 0b111],
        '2' => [0b111, 0b001, 0b111, 0b100, 0b111],
        '3' => [0b111, 0b001, 0b011, 0b001, 0b111],
        '4' => [0b101, 0b101, 0b111, 0b001, 0b001],
        '5' => [0b111, 0b100, 0b111, 0b001, 0b111],
        '6' => [0b111, 0b100, 0b111, 0b101, 0b111],
        '7' => [0b111, 0b001, 0b010, 0b010, 0b010],
        '8' => [0b111, 0b101, 0b111, 0b101, 0b111],
        '9' => [0b111, 0b101, 0b111, 0b001, 0b111],
        'A' => [0b010, 0b101, 0b111, 0b101, 0b101],
        'B' => [0b110, 0b101, 0b110, 0b101, 0b110],
        'F' => [0b111, 0b100, 0b110, 0b100, 0b100],
        ':' => [0b000, 0b010, 0b000, 0b010, 0b000],
        '-' => [0b000, 0b000, 0b111, 0b000, 0b000],
        '/' => [0b001, 0b001, 0b010, 0b100, 0b100],
        '.' => [0b000, 0b000, 0b000, 0b000, 0b010],
        _ => [0; 5],
    }
}

/// Width in pixels of `text` drawn at `scale`.
pub fn text_width(text: &str, scale: u32) -> u32 {
    let n = text.chars().count() as u32;
    (n * (GLYPH_W + 1)).saturating_sub(1) * scale
}

/// Draw `text` with its top-left corner at (x, y), each font pixel a `scale` x `scale`
/// square, on a one-font-pixel backdrop for legibility. Clipped to the picture.
pub fn draw_text(img: &mut RgbImage, x: u32, y: u32, text: &str, scale: u32, ink: Rgb<u8>, backdrop: Rgb<u8>) {
    let scale = scale.max(1);
    let w = text_width(text, scale) + 2 * scale;
    let h = (GLYPH_H + 2) * scale;
    fill_rect(img, x, y, w, h, backdrop);
    for (i, c) in text.chars().enumerate() {
        let gx = x + scale + i as u32 * (GLYPH_W + 1) * scale;
        for (row, bits) in glyph(c).iter().enumerate() {
            for col in 0..GLYPH_W {
                if bits & (1 << (GLYPH_W - 1 - col)) != 0 {
                    fill_rect(img, gx + col * scale, y + scale + row as u32 * scale, scale, scale, ink);
                }
            }
        }
    }
}

fn fill_rect(img: &mut RgbImage, x: u32, y: u32, w: u32, h: u32, c: Rgb<u8>) {
    let (iw, ih) = img.dimensions();
    for yy in y..y.saturating_add(h).min(ih) {
        for xx in x..x.saturating_add(w).min(iw) {
            img.put_pixel(xx, yy, c);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digits_are_distinct_and_drawn_clipped() {
        let glyphs: Vec<_> = "0123456789".chars().map(glyph).collect();
        for i in 0..glyphs.len() {
            for j in i + 1..glyphs.len() {
                assert_ne!(glyphs[i], glyphs[j], "digits {i} and {j} look the same");
            }
        }
        let mut img = RgbImage::new(10, 10);
        draw_text(&mut img, 6, 6, "88", 2, Rgb([255, 255, 255]), Rgb([0, 0, 0]));
        assert_eq!(text_width("88", 2), 14);
        let mut img = RgbImage::new(40, 20);
        draw_text(&mut img, 0, 0, "1", 2, Rgb([255, 255, 255]), Rgb([0, 0, 0]));
        let lit = img.pixels().filter(|p| p[0] == 255).count();
        assert_eq!(lit, 8 * 4, "'1' has 8 font pixels of 2x2");
    }
}
