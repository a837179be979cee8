//! ImageTexture images for the rasteriser: decoded once to linear-in-file RGB floats,
//! sampled bilinearly with wrapping (VRML97 `repeatS` / `repeatT` default TRUE).
//!
//! VRML97 texture coordinates put (0, 0) at the image's lower-left corner, so `t` is flipped
//! against image rows.

use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};

/// Largest texture side accepted (bounded memory on hostile files).
pub const MAX_TEXTURE_SIDE: u32 = 8192;

/// A texture that could not be loaded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TextureError {
    /// The image file could not be read or decoded.
    #[error("{path}: cannot load texture: {source}")]
    Decode {
        /// File concerned.
        path: PathBuf,
        /// Decoder error.
        #[source]
        source: image::ImageError,
    },
    /// The image is larger than [`MAX_TEXTURE_SIDE`] or empty.
    #[error("{path}: texture size {width}x{height} is outside 1..={max} per side", max = MAX_TEXTURE_SIDE)]
    Size {
        /// File concerned.
        path: PathBuf,
        /// Width.
        width: u32,
        /// Height.
        height: u32,
    },
    /// The URL is not a local file name (e.g. `http:`), which `fba` does not fetch.
    #[error("texture URL {0:?} is not a local file")]
    NotLocal(String),
}

/// An RGB texture, rows top to bottom, values 0..1.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    width: u32,
    height: u32,
    texels: Vec<Vec3>,
}

impl Texture {
    /// Wrap an RGB8 image.
    pub fn from_rgb8(img: &image::RgbImage) -> Option<Texture> {
        let (width, height) = img.dimensions();
        if width == 0 || height == 0 || width > MAX_TEXTURE_SIDE || height > MAX_TEXTURE_SIDE {
            return None;
        }
        let texels = img.pixels().map(|p| Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32) / 255.0).collect();
        Some(Texture { width, height, texels })
    }

    /// Load an image file (PNG or JPEG), checking its size before decoding.
    pub fn load(path: &Path) -> Result<Texture, TextureError> {
        let decode = |source| TextureError::Decode { path: path.to_path_buf(), source };
        let reader = image::ImageReader::open(path)
            .map_err(|e| decode(image::ImageError::IoError(e)))?
            .with_guessed_format()
            .map_err(|e| decode(image::ImageError::IoError(e)))?;
        let (width, height) = reader.into_dimensions().map_err(decode)?;
        let size_error = || TextureError::Size { path: path.to_path_buf(), width, height };
        if width == 0 || height == 0 || width > MAX_TEXTURE_SIDE || height > MAX_TEXTURE_SIDE {
            return Err(size_error());
        }
        let img = image::ImageReader::open(path)
            .map_err(|e| decode(image::ImageError::IoError(e)))?
            .with_guessed_format()
            .map_err(|e| decode(image::ImageError::IoError(e)))?
            .decode()
            .map_err(decode)?
            .to_rgb8();
        Texture::from_rgb8(&img).ok_or_else(size_error)
    }

    /// Resolve a VRML `url` entry against the folder of the file that named it and load it.
    pub fn load_url(url: &str, base_dir: &Path) -> Result<Texture, TextureError> {
        let local = url.strip_prefix("file://").unwrap_or(url);
        if local.contains("://") || local.starts_with("urn:") {
            return Err(TextureError::NotLocal(url.to_string()));
        }
        let path = Path::new(local);
        let path = if path.is_absolute() { path.to_path_buf() } else { base_dir.join(path) };
        Texture::load(&path)
    }

    /// Width and height in texels.
    pub fn dimensions(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    fn texel(&self, x: usize, y: usize) -> Vec3 {
        self.texels.get(y * self.width as usize + x).copied().unwrap_or(Vec3::ZERO)
    }

    /// Bilinear sample at VRML texture coordinates (s, t), wrapping in both directions.
    pub fn sample(&self, uv: Vec2) -> Vec3 {
        if !uv.is_finite() {
            return self.texel(0, 0);
        }
        let (w, h) = (self.width as f32, self.height as f32);
        // Texel centres sit at half-integers; t = 0 is the bottom row.
        let x = uv.x.rem_euclid(1.0) * w - 0.5;
        let y = (1.0 - uv.y.rem_euclid(1.0)) * h - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let wrap = |v: f32, n: u32| (v as i64).rem_euclid(i64::from(n)) as usize;
        let (xa, xb) = (wrap(x0, self.width), wrap(x0 + 1.0, self.width));
        let (ya, yb) = (wrap(y0, self.height), wrap(y0 + 1.0, self.height));
        let top = self.texel(xa, ya).lerp(self.texel(xb, ya), fx);
        let bottom = self.texel(xa, yb).lerp(self.texel(xb, yb), fx);
        top.lerp(bottom, fy)
    }
}

/// Load the texture of every geometry that names one and has texture coordinates, resolving
/// URLs against `base_dir` (the avatar file's folder). Failures are returned beside the
/// textures that did load, so a caller can warn and draw those meshes untextured.
pub fn load_textures(
    avatar: &crate::face::Avatar,
    base_dir: &Path,
) -> (Vec<Option<std::sync::Arc<Texture>>>, Vec<TextureError>) {
    let mut cache: std::collections::HashMap<&str, std::sync::Arc<Texture>> = std::collections::HashMap::new();
    let mut out = Vec::with_capacity(avatar.geometries.len());
    let mut errors = Vec::new();
    for g in &avatar.geometries {
        let tex = match (&g.material.texture_url, &g.corner_uvs) {
            (Some(url), Some(_)) => match cache.get(url.as_str()) {
                Some(t) => Some(t.clone()),
                None => match Texture::load_url(url, base_dir) {
                    Ok(t) => {
                        let t = std::sync::Arc::new(t);
                        cache.insert(url.as_str(), t.clone());
                        Some(t)
                    }
                    Err(e) => {
                        errors.push(e);
                        None
                    }
                },
            },
            _ => None,
        };
        out.push(tex);
    }
    (out, errors)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_sampling_interpolates_and_wraps() {
        let mut img = image::RgbImage::new(2, 1);
        img.put_pixel(0, 0, image::Rgb([0, 0, 0]));
        img.put_pixel(1, 0, image::Rgb([255, 255, 255]));
        let t = Texture::from_rgb8(&img).unwrap();
        // Texel centres at s = 0.25 and 0.75.
        assert!((t.sample(Vec2::new(0.25, 0.5)).x - 0.0).abs() < 1e-6);
        assert!((t.sample(Vec2::new(0.75, 0.5)).x - 1.0).abs() < 1e-6);
        assert!((t.sample(Vec2::new(0.5, 0.5)).x - 0.5).abs() < 1e-6);
        // s = 0 is halfway between the last and the first texel (wrapping).
        assert!((t.sample(Vec2::new(0.0, 0.5)).x - 0.5).abs() < 1e-6);
        assert!((t.sample(Vec2::new(1.25, -3.5)).x - 0.0).abs() < 1e-6);
        assert_eq!(t.sample(Vec2::new(f32::NAN, 0.0)), Vec3::ZERO);
    }

    #[test]
    fn t_zero_is_the_bottom_row() {
        let mut img = image::RgbImage::new(1, 2);
        img.put_pixel(0, 0, image::Rgb([255, 0, 0]));
        img.put_pixel(0, 1, image::Rgb([0, 0, 255]));
        let t = Texture::from_rgb8(&img).unwrap();
        assert!(t.sample(Vec2::new(0.5, 0.25)).z > 0.99);
        assert!(t.sample(Vec2::new(0.5, 0.75)).x > 0.99);
    }

    #[test]
    fn remote_urls_are_refused() {
        assert!(matches!(Texture::load_url("http://x/y.png", Path::new(".")), Err(TextureError::NotLocal(_))));
        assert!(matches!(
            Texture::load_url("missing.png", Path::new("/nonexistent")),
            Err(TextureError::Decode { .. })
        ));
    }
}
