//! Loading and running the three MediaPipe ONNX models with `tract-onnx`.
//!
//! The models ship in the repository (`models/`, Apache-2.0, see `models/README.md`) and are
//! compiled into the library, so the binary needs no files at run time and never downloads
//! anything. [`ModelPaths`] overrides any of them with a file (e.g. a newer conversion).
//!
//! The runtime is behind the default cargo feature `onnx`. A build without it (the fuzz crate,
//! quick builds of the codec and player) keeps the whole estimation API and the seed's image
//! processing, but [`Net::load`] reports [`EstimateError::Model`] naming the missing feature.

use std::path::{Path, PathBuf};
#[cfg(feature = "onnx")]
use std::sync::Arc;

#[cfg(feature = "onnx")]
use tract_onnx::prelude::*;

use super::EstimateError;

/// BlazeFace short range, as shipped.
pub static FACE_DETECTION_ONNX: &[u8] = include_bytes!("../../models/face_detection_short_range.onnx");
/// Face Mesh (468 landmarks), as shipped.
pub static FACE_LANDMARK_ONNX: &[u8] = include_bytes!("../../models/face_landmark.onnx");
/// Iris landmarks, as shipped.
pub static IRIS_LANDMARK_ONNX: &[u8] = include_bytes!("../../models/iris_landmark.onnx");

/// Optional replacements for the built-in model files.
#[derive(Clone, Debug, Default)]
pub struct ModelPaths {
    /// BlazeFace short-range detector.
    pub detector: Option<PathBuf>,
    /// Face Mesh.
    pub mesh: Option<PathBuf>,
    /// Iris.
    pub iris: Option<PathBuf>,
}

impl ModelPaths {
    /// The three files `face_detection_short_range.onnx`, `face_landmark.onnx` and
    /// `iris_landmark.onnx` in `dir`.
    pub fn in_dir(dir: &Path) -> ModelPaths {
        ModelPaths {
            detector: Some(dir.join("face_detection_short_range.onnx")),
            mesh: Some(dir.join("face_landmark.onnx")),
            iris: Some(dir.join("iris_landmark.onnx")),
        }
    }
}

/// One loaded, optimised network with a single NHWC image input.
#[derive(Clone)]
pub struct Net {
    name: &'static str,
    #[cfg(feature = "onnx")]
    plan: Arc<TypedRunnableModel>,
    side: usize,
    /// The converted file takes NCHW (else NHWC, TFLite's layout).
    #[cfg_attr(not(feature = "onnx"), allow(dead_code))]
    nchw: bool,
}

impl std::fmt::Debug for Net {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Net({}, {}x{})", self.name, self.side, self.side)
    }
}

impl Net {
    /// Without the `onnx` feature there is no runtime: every load fails with a clear message.
    #[cfg(not(feature = "onnx"))]
    pub fn load(name: &'static str, _builtin: &[u8], _path: Option<&Path>, _side: usize) -> Result<Net, EstimateError> {
        Err(EstimateError::Model {
            name,
            reason: "this build of fba has no ONNX runtime (rebuild with the default `onnx` cargo feature)".into(),
        })
    }

    /// Load `path` if given, else the built-in bytes; the input is fixed to 1 x side x side x 3.
    #[cfg(feature = "onnx")]
    pub fn load(name: &'static str, builtin: &[u8], path: Option<&Path>, side: usize) -> Result<Net, EstimateError> {
        let err = |e: TractError| EstimateError::Model { name, reason: format!("{e:#}") };
        let bytes;
        let data: &[u8] = match path {
            Some(p) => {
                bytes = crate::io::read_file(p)?;
                &bytes
            }
            None => builtin,
        };
        let build = |shape: [usize; 4]| {
            tract_onnx::onnx()
                .model_for_read(&mut std::io::Cursor::new(data))
                .and_then(|m| m.with_input_fact(0, f32::fact(shape).into()))
                .and_then(|m| m.into_optimized())
                .and_then(|m| m.into_runnable())
        };
        // tflite2onnx keeps NHWC for some graphs and transposes others to NCHW.
        match build([1, side, side, 3]) {
            Ok(plan) => Ok(Net { name, plan, side, nchw: false }),
            Err(first) => match build([1, 3, side, side]) {
                Ok(plan) => Ok(Net { name, plan, side, nchw: true }),
                Err(_) => Err(err(first)),
            },
        }
    }

    /// Input side in pixels.
    pub fn side(&self) -> usize {
        self.side
    }

    /// Without the `onnx` feature a `Net` cannot be built, so this is never reached.
    #[cfg(not(feature = "onnx"))]
    pub fn run(&self, _input: Vec<f32>) -> Result<Vec<Vec<f32>>, EstimateError> {
        Err(EstimateError::Model { name: self.name, reason: "no ONNX runtime in this build".into() })
    }

    /// Run on one NHWC input; every output flattened, in the model's output order.
    #[cfg(feature = "onnx")]
    pub fn run(&self, input: Vec<f32>) -> Result<Vec<Vec<f32>>, EstimateError> {
        let name = self.name;
        let err = |e: TractError| EstimateError::Model { name, reason: format!("{e:#}") };
        let expected = self.side * self.side * 3;
        if input.len() != expected {
            return Err(EstimateError::ModelOutput { name, got: input.len(), expected });
        }
        let t = if self.nchw {
            let plane = self.side * self.side;
            let mut planar = vec![0.0f32; expected];
            for (i, px) in input.chunks_exact(3).enumerate() {
                for (c, &v) in px.iter().enumerate() {
                    if let Some(slot) = planar.get_mut(c * plane + i) {
                        *slot = v;
                    }
                }
            }
            Tensor::from_shape(&[1, 3, self.side, self.side], &planar).map_err(err)?
        } else {
            Tensor::from_shape(&[1, self.side, self.side, 3], &input).map_err(err)?
        };
        let out = self.plan.run(tvec!(t.into())).map_err(err)?;
        out.iter()
            .map(|v| v.try_as_plain_ram().and_then(|p| p.as_slice::<f32>().map(|s| s.to_vec())).map_err(err))
            .collect()
    }
}
