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
mod fast_prelu {
    use tract_onnx::tract_core::ops::binary::TypedBinOp;
    use tract_onnx::tract_core::ops::{logic, math};
    use tract_onnx::tract_hir::internal::*;

    /// The ONNX `PRelu` node, wired as [`PreluAxis`] where it can be.
    #[derive(Debug, Clone, Hash, PartialEq, Eq)]
    pub struct Prelu;

    /// `x < 0 ? slope[c] * x : x`, `c` the index along `axis` (the slope's only axis longer
    /// than 1; a single slope has `axis` 0 and one value).
    #[derive(Debug, Clone)]
    pub struct PreluAxis {
        axis: usize,
        slopes: Vec<f32>,
    }

    /// Equal when the axis and every slope's bits are (tract compares ops to merge nodes).
    impl PartialEq for PreluAxis {
        fn eq(&self, other: &Self) -> bool {
            self.axis == other.axis
                && self.slopes.len() == other.slopes.len()
                && self.slopes.iter().zip(&other.slopes).all(|(a, b)| a.to_bits() == b.to_bits())
        }
    }

    impl Eq for PreluAxis {}

    impl PreluAxis {
        /// The op for an f32 input of `rank` and a constant `slope` of the same rank, if the
        /// slope varies along one axis at most.
        fn new(rank: usize, slope: &Tensor) -> Option<PreluAxis> {
            if slope.datum_type() != f32::datum_type() || slope.rank() != rank {
                return None;
            }
            let long: Vec<usize> = (0..rank).filter(|&k| slope.shape().get(k).is_some_and(|&d| d != 1)).collect();
            let axis = match long.as_slice() {
                [] => 0,
                [k] => *k,
                _ => return None,
            };
            let slopes = slope.try_as_plain_ram().ok()?.as_slice::<f32>().ok()?.to_vec();
            Some(PreluAxis { axis, slopes })
        }
    }

    impl Op for PreluAxis {
        fn name(&self) -> StaticName {
            "PreluAxis".into()
        }
        op_as_typed_op!();
    }

    impl EvalOp for PreluAxis {
        op_out_of_plan!();

        fn eval(&self, _ctx: &EvalContext, inputs: TVec<TValue>) -> TractResult<TVec<TValue>> {
            let x = args_1!(inputs);
            let shape: TVec<usize> = x.shape().into();
            let along = shape.get(self.axis).copied().unwrap_or(1);
            let n = self.slopes.len();
            ensure!(n == 1 || n == along, "PRelu: {n} slopes for an axis of {along}");
            // Elements sharing one slope are contiguous runs of `inner` (the axes after `axis`).
            let inner: usize = if n == 1 { shape.iter().product() } else { shape.iter().skip(self.axis + 1).product() };
            let mut t = x.into_tensor();
            {
                let mut plain = t.try_as_plain_ram_mut()?;
                let data = plain.as_slice_mut::<f32>()?;
                for (run, &s) in data.chunks_mut(inner.max(1)).zip(self.slopes.iter().cycle()) {
                    for v in run {
                        *v = if *v < 0.0 { s * *v } else { *v };
                    }
                }
            }
            Ok(tvec!(t.into_tvalue()))
        }
    }

    impl TypedOp for PreluAxis {
        as_op!();

        fn output_facts(&self, inputs: &[&TypedFact]) -> TractResult<TVec<TypedFact>> {
            let x = inputs.first().context("PRelu: no input")?;
            Ok(tvec!(x.datum_type.fact(x.shape.clone())))
        }
    }

    impl Expansion for Prelu {
        fn name(&self) -> StaticName {
            "Prelu".into()
        }

        fn rules<'r, 'p: 'r, 's: 'r>(
            &'s self,
            s: &mut Solver<'r>,
            inputs: &'p [TensorProxy],
            outputs: &'p [TensorProxy],
        ) -> InferenceResult {
            check_input_arity(inputs, 2)?;
            check_output_arity(outputs, 1)?;
            s.equals(&inputs[0].datum_type, &outputs[0].datum_type)?;
            s.equals(&inputs[0].shape, &outputs[0].shape)?;
            Ok(())
        }

        fn wire(&self, name: &str, model: &mut TypedModel, inputs: &[OutletId]) -> TractResult<TVec<OutletId>> {
            let (a, mut b) = match inputs {
                [a, b] => (*a, *b),
                _ => bail!("PRelu takes 2 inputs, got {}", inputs.len()),
            };
            let rank = model.outlet_fact(a)?.rank();
            while model.outlet_fact(b)?.rank() < rank {
                b = model.wire_node(
                    format!("{name}.add-axis-{}", model.outlet_fact(b)?.rank()),
                    AxisOp::Add(0),
                    &[b],
                )?[0];
            }
            let fast = match (&model.outlet_fact(a)?.datum_type, &model.outlet_fact(b)?.konst) {
                (dt, Some(slope)) if *dt == f32::datum_type() => PreluAxis::new(rank, slope),
                _ => None,
            };
            if let Some(op) = fast {
                return model.wire_node(name, op, &[a]);
            }
            // tract's own expansion.
            let zero =
                tensor0(0.0).cast_to_dt(model.outlet_fact(a)?.datum_type)?.into_owned().broadcast_into_rank(rank)?;
            let ab = model.wire_node(format!("{name}.mul"), math::mul(), &[a, b])?[0];
            let zero = model.add_const(format!("{name}.zero"), zero)?;
            let test = model.wire_node(format!("{name}.test"), TypedBinOp(logic::comp_gt(), None), &[zero, a])?;
            model.wire_node(format!("{name}.iff"), logic::Iff, &[test[0], ab, a])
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
        Net::from_bytes(name, data, side, onnx_fast_prelu).map_err(err)
    }

    /// The network in `data` through `loader`, the input fixed to 1 x side x side x 3 (NHWC)
    /// or, where the graph wants it, 1 x 3 x side x side.
    #[cfg(feature = "onnx")]
    fn from_bytes(name: &'static str, data: &[u8], side: usize, loader: fn() -> tract_onnx::Onnx) -> TractResult<Net> {
        let build = |shape: [usize; 4]| {
            loader()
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

    /// The max/min `PRelu` gives tract's own outputs, bit for bit, on both models that use it.
    #[test]
    fn fast_prelu_matches_tracts_prelu() {
        for (name, data, side) in
            [("iris_landmark", IRIS_LANDMARK_ONNX, 64), ("face_landmark", FACE_LANDMARK_ONNX, 192)]
        {
            let fast = Net::from_bytes(name, data, side, onnx_fast_prelu).expect("fast");
            let stock = Net::from_bytes(name, data, side, tract_onnx::onnx).expect("stock");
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
}
