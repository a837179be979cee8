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

use glam::Affine2;
use image::RgbImage;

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

/// The ONNX loader with `PRelu` as one pass ([`fast_prelu::PreluAxis`]) where its slope is
/// a constant varying along one axis (per channel, as in every MediaPipe model). tract's own
/// expansion is `0 > x ? slope * x : x` in three nodes (a product, a comparison into a
/// boolean tensor, a select over it), the last two not vectorised: a third of Face Mesh's and
/// of the iris model's time. The single pass computes the same expression, so the values are
/// bit for bit tract's (unit test below). Other `PRelu`s keep tract's expansion.
#[cfg(feature = "onnx")]
fn onnx_fast_prelu() -> tract_onnx::Onnx {
    let mut onnx = tract_onnx::onnx();
    onnx.op_register
        .insert("PRelu", |_, _| Ok((tract_onnx::tract_hir::ops::expandable::expand(fast_prelu::Prelu), vec![])));
    onnx
}

#[cfg(feature = "onnx")]
mod fast_maxpool;
#[cfg(feature = "onnx")]
mod fast_prelu;
mod sample;

#[cfg(feature = "onnx")]
use sample::sample_rgb_into;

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
        Net::from_bytes(name, data, side, onnx_fast_prelu, true).map_err(err)
    }

    /// The network in `data` through `loader`, the input fixed to 1 x side x side x 3 (NHWC)
    /// or, where the graph wants it, 1 x 3 x side x side; with `fast_pools`, its 2x2 stride-2
    /// max pools as [`fast_maxpool::MaxPool2x2`] once optimised.
    #[cfg(feature = "onnx")]
    fn from_bytes(
        name: &'static str,
        data: &[u8],
        side: usize,
        loader: fn() -> tract_onnx::Onnx,
        fast_pools: bool,
    ) -> TractResult<Net> {
        let build = |shape: [usize; 4]| {
            loader()
                .model_for_read(&mut std::io::Cursor::new(data))
                .and_then(|m| m.with_input_fact(0, f32::fact(shape).into()))
                .and_then(|m| m.into_optimized())
                .and_then(|mut m| {
                    if fast_pools {
                        fast_maxpool::replace_max_pools(&mut m)?;
                    }
                    m.into_runnable()
                })
        };
        // tflite2onnx keeps NHWC for some graphs and transposes others to NCHW.
        match build([1, side, side, 3]) {
            Ok(plan) => Ok(Net { name, plan, side, nchw: false }),
            Err(first) => match build([1, 3, side, side]) {
                Ok(plan) => Ok(Net { name, plan, side, nchw: true }),
                Err(_) => Err(first),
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

    /// Without the `onnx` feature a `Net` cannot be built, so this is never reached.
    #[cfg(not(feature = "onnx"))]
    pub fn run_image(
        &self,
        _img: &RgbImage,
        _map: &Affine2,
        _range: (f32, f32),
        _flip_x: bool,
    ) -> Result<Vec<Vec<f32>>, EstimateError> {
        Err(EstimateError::Model { name: self.name, reason: "no ONNX runtime in this build".into() })
    }

    /// Run on one NHWC input; every output flattened, in the model's output order.
    #[cfg(feature = "onnx")]
    pub fn run(&self, input: Vec<f32>) -> Result<Vec<Vec<f32>>, EstimateError> {
        let expected = self.side * self.side * 3;
        if input.len() != expected {
            return Err(EstimateError::ModelOutput { name: self.name, got: input.len(), expected });
        }
        let input = if self.nchw {
            let plane = self.side * self.side;
            let mut planar = vec![0.0f32; expected];
            for (i, px) in input.chunks_exact(3).enumerate() {
                for (c, &v) in px.iter().enumerate() {
                    if let Some(slot) = planar.get_mut(c * plane + i) {
                        *slot = v;
                    }
                }
            }
            planar
        } else {
            input
        };
        self.run_layout(input)
    }

    /// Run on `img` sampled through `map` (model input pixel -> image pixel), each channel
    /// scaled to `range`, mirrored with `flip_x`: the values of
    /// [`geometry::sample_rgb`](super::geometry::sample_rgb) then [`Net::run`], sampled
    /// straight into the layout the network takes (no NHWC copy to transpose).
    #[cfg(feature = "onnx")]
    pub fn run_image(
        &self,
        img: &RgbImage,
        map: &Affine2,
        range: (f32, f32),
        flip_x: bool,
    ) -> Result<Vec<Vec<f32>>, EstimateError> {
        self.run_layout(sample_rgb_into(img, map, self.side, range, flip_x, self.nchw))
    }

    /// Run on an input already in the network's layout (`side * side * 3` values).
    #[cfg(feature = "onnx")]
    fn run_layout(&self, input: Vec<f32>) -> Result<Vec<Vec<f32>>, EstimateError> {
        let name = self.name;
        let err = |e: TractError| EstimateError::Model { name, reason: format!("{e:#}") };
        let s = self.side;
        let shape = if self.nchw { [1, 3, s, s] } else { [1, s, s, 3] };
        let t: Tensor = tract_ndarray::Array4::from_shape_vec(shape, input)
            .map_err(|e| EstimateError::Model { name, reason: format!("input: {e}") })?
            .into();
        let out = self.plan.run(tvec!(t.into())).map_err(err)?;
        out.iter()
            .map(|v| v.try_as_plain_ram().and_then(|p| p.as_slice::<f32>().map(|s| s.to_vec())).map_err(err))
            .collect()
    }
}

#[cfg(all(test, feature = "onnx"))]
mod tests {
    use super::*;

    /// A deterministic input in [0, 1) (a small LCG; no dependency).
    fn input(len: usize) -> Vec<f32> {
        let mut x = 0x2545_f491u32;
        (0..len)
            .map(|_| {
                x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                (x >> 8) as f32 / (1u32 << 24) as f32
            })
            .collect()
    }

    /// The one-pass `PRelu` gives tract's own outputs, bit for bit, on both models that use it.
    #[test]
    fn fast_prelu_matches_tracts_prelu() {
        for (name, data, side) in
            [("iris_landmark", IRIS_LANDMARK_ONNX, 64), ("face_landmark", FACE_LANDMARK_ONNX, 192)]
        {
            let fast = Net::from_bytes(name, data, side, onnx_fast_prelu, false).expect("fast");
            let stock = Net::from_bytes(name, data, side, tract_onnx::onnx, false).expect("stock");
            let iffs = |n: &Net| n.plan.model().nodes().iter().filter(|n| n.op().name() == "Iff").count();
            assert_eq!(iffs(&fast), 0, "{name}: every PRelu is one pass");
            assert!(iffs(&stock) > 10, "{name}: tract's own PRelu selects");
            let x = input(side * side * 3);
            let (a, b) = (fast.run(x.clone()).expect("run"), stock.run(x).expect("run"));
            assert_eq!(a.len(), b.len(), "{name}");
            for (oa, ob) in a.iter().zip(&b) {
                assert_eq!(oa.len(), ob.len(), "{name}");
                let same = oa.iter().zip(ob).all(|(p, q)| p.to_bits() == q.to_bits() || (*p == 0.0 && *q == 0.0));
                assert!(same, "{name}: outputs differ");
            }
        }
    }
    /// The one-pass 2x2 max pool gives tract's own outputs, bit for bit, on every model, and
    /// replaces every pool of Face Mesh and of the iris model.
    #[test]
    fn fast_maxpool_matches_tracts_pool() {
        for (name, data, side) in [
            ("iris_landmark", IRIS_LANDMARK_ONNX, 64),
            ("face_landmark", FACE_LANDMARK_ONNX, 192),
            ("face_detection", FACE_DETECTION_ONNX, 128),
        ] {
            let fast = Net::from_bytes(name, data, side, onnx_fast_prelu, true).expect("fast");
            let stock = Net::from_bytes(name, data, side, onnx_fast_prelu, false).expect("stock");
            let count = |n: &Net, op: &str| n.plan.model().nodes().iter().filter(|n| n.op().name() == op).count();
            if name != "face_detection" {
                assert_eq!(count(&fast, "OptMaxPool"), 0, "{name}: every pool replaced");
                assert!(count(&fast, "MaxPool2x2") > 0 && count(&stock, "OptMaxPool") > 0, "{name}: pools");
            }
            assert_eq!(count(&fast, "MaxPool2x2") + count(&fast, "OptMaxPool"), count(&stock, "OptMaxPool"), "{name}");
            let x = input(side * side * 3);
            let (a, b) = (fast.run(x.clone()).expect("run"), stock.run(x).expect("run"));
            assert_eq!(a.len(), b.len(), "{name}");
            for (oa, ob) in a.iter().zip(&b) {
                assert_eq!(oa.len(), ob.len(), "{name}");
                assert!(oa.iter().zip(ob).all(|(p, q)| p.to_bits() == q.to_bits()), "{name}: outputs differ");
            }
        }
    }
}
