//! Readers of the small MakeHuman side files: the eye material (`eye_settings.default.json`) and
//! the region masks (`mpfb_*.jpg`, white = region, in the body's UV layout).

use std::path::Path;

use glam::{Vec2, Vec3};
use serde::Deserialize;

use super::HumanError;

/// The eye colours and proportions the sample uses (other keys of the file are ignored).
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct EyeSettings {
    /// Sclera colour (RGBA).
    #[serde(rename = "EyeWhiteColor")]
    pub eye_white: [f32; 4],
    /// Main iris colour (RGBA).
    #[serde(rename = "IrisMajorColor")]
    pub iris_major: [f32; 4],
    /// Secondary iris colour (RGBA), the outer ring.
    #[serde(rename = "IrisMinorColor")]
    pub iris_minor: [f32; 4],
    /// Pupil colour (RGBA).
    #[serde(rename = "PupilColor")]
    pub pupil: [f32; 4],
    /// Iris radius as a fraction of the eyeball radius.
    #[serde(rename = "IrisToEyeWhiteRelation")]
    pub iris_to_eye: f32,
    /// Pupil radius as a fraction of the iris radius.
    #[serde(rename = "PupilSize")]
    pub pupil_size: f32,
}

impl EyeSettings {
    /// RGB part of an RGBA colour.
    pub fn rgb(c: [f32; 4]) -> Vec3 {
        Vec3::new(c[0], c[1], c[2])
    }
}

/// Read and check the eye settings.
pub fn read_eye_settings(path: &Path) -> Result<EyeSettings, HumanError> {
    let bytes = crate::io::read_file(path)?;
    let s: EyeSettings = serde_json::from_slice(&bytes).map_err(|e| HumanError::Asset {
        path: path.to_path_buf(),
        line: e.line(),
        message: e.to_string(),
    })?;
    let colours = [s.eye_white, s.iris_major, s.iris_minor, s.pupil];
    if colours.iter().flatten().any(|c| !(0.0..=1.0).contains(c)) {
        return Err(HumanError::Asset {
            path: path.to_path_buf(),
            line: 0,
            message: "colours must lie in 0..=1".into(),
        });
    }
    if !(s.iris_to_eye > 0.0 && s.iris_to_eye < 1.0 && s.pupil_size > 0.0 && s.pupil_size < 1.0) {
        return Err(HumanError::Asset {
            path: path.to_path_buf(),
            line: 0,
            message: "IrisToEyeWhiteRelation and PupilSize must lie strictly between 0 and 1".into(),
        });
    }
    Ok(s)
}

/// A grey-level region mask.
#[derive(Clone, Debug)]
pub struct Mask {
    width: u32,
    height: u32,
    luma: Vec<u8>,
}

impl Mask {
    /// Build from raw luminance rows (top row first).
    pub fn from_luma(width: u32, height: u32, luma: Vec<u8>) -> Option<Mask> {
        (width > 0 && height > 0 && luma.len() == width as usize * height as usize).then_some(Mask {
            width,
            height,
            luma,
        })
    }

    /// Whether texture coordinate `uv` (OBJ convention: v = 0 at the bottom row) lies in the
    /// region (nearest pixel brighter than half). Coordinates outside 0..1 wrap.
    pub fn contains(&self, uv: Vec2) -> bool {
        let u = uv.x.rem_euclid(1.0);
        let v = 1.0 - uv.y.rem_euclid(1.0);
        let x = ((u * self.width as f32) as u32).min(self.width - 1);
        let y = ((v * self.height as f32) as u32).min(self.height - 1);
        self.luma.get((y * self.width + x) as usize).is_some_and(|&l| l >= 128)
    }
}

/// Read a mask image (any format the `image` crate decodes; JPEG here).
pub fn read_mask(path: &Path) -> Result<Mask, HumanError> {
    let bytes = crate::io::read_file(path)?;
    let img = image::load_from_memory(&bytes)
        .map_err(|e| HumanError::Image { path: path.to_path_buf(), source: e })?
        .to_luma8();
    let (w, h) = img.dimensions();
    Mask::from_luma(w, h, img.into_raw()).ok_or_else(|| HumanError::Asset {
        path: path.to_path_buf(),
        line: 0,
        message: "empty mask image".into(),
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn mask_lookup_flips_v() {
        // 2x2: top row white/black, bottom row black/black.
        let m = Mask::from_luma(2, 2, vec![255, 0, 0, 0]).unwrap();
        assert!(m.contains(Vec2::new(0.25, 0.75)));
        assert!(!m.contains(Vec2::new(0.25, 0.25)));
        assert!(!m.contains(Vec2::new(0.75, 0.75)));
        assert!(m.contains(Vec2::new(1.25, -0.25)));
        assert!(Mask::from_luma(2, 2, vec![0; 3]).is_none());
    }

    #[test]
    fn eye_settings_are_checked() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("eye.json");
        let good = r#"{"EyeWhiteColor":[1,1,1,1],"IrisMajorColor":[0.2,0.5,0.9,1],"IrisMinorColor":[0.1,0.1,0.4,1],
            "PupilColor":[0,0,0,1],"IrisToEyeWhiteRelation":0.39,"PupilSize":0.3,"Other":5}"#;
        std::fs::write(&p, good).unwrap();
        let s = read_eye_settings(&p).unwrap();
        assert_eq!(EyeSettings::rgb(s.iris_major), Vec3::new(0.2, 0.5, 0.9));
        std::fs::write(&p, good.replace("0.39", "1.5")).unwrap();
        assert!(read_eye_settings(&p).unwrap_err().to_string().contains("IrisToEyeWhiteRelation"));
        std::fs::write(&p, "{\n\"EyeWhiteColor\": 3\n}").unwrap();
        assert!(read_eye_settings(&p).unwrap_err().to_string().contains("line 2"));
    }
}
