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

use glam::{Affine2, Vec2};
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

    /// The one outlet a node wired.
    fn single(outlets: TVec<OutletId>) -> TractResult<OutletId> {
        outlets.first().copied().context("a node without output")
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
            let (Some(x), Some(y)) = (inputs.first(), outputs.first()) else { bail!("PRelu: no input or output") };
            s.equals(&x.datum_type, &y.datum_type)?;
            s.equals(&x.shape, &y.shape)?;
            Ok(())
        }

        fn wire(&self, name: &str, model: &mut TypedModel, inputs: &[OutletId]) -> TractResult<TVec<OutletId>> {
            let (a, mut b) = match inputs {
                [a, b] => (*a, *b),
                _ => bail!("PRelu takes 2 inputs, got {}", inputs.len()),
            };
            let rank = model.outlet_fact(a)?.rank();
            while model.outlet_fact(b)?.rank() < rank {
                let axis = format!("{name}.add-axis-{}", model.outlet_fact(b)?.rank());
                b = single(model.wire_node(axis, AxisOp::Add(0), &[b])?)?;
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
            let ab = single(model.wire_node(format!("{name}.mul"), math::mul(), &[a, b])?)?;
            let zero = model.add_const(format!("{name}.zero"), zero)?;
            let test = model.wire_node(format!("{name}.test"), TypedBinOp(logic::comp_gt(), None), &[zero, a])?;
            model.wire_node(format!("{name}.iff"), logic::Iff, &[single(test)?, ab, a])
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

/// [`geometry::sample_rgb`](super::geometry::sample_rgb) of a `side` x `side` input, bit for
/// bit the same values, written channel-planar (NCHW) with `planar`, else interleaved
/// (NHWC). Pixels whose four neighbours are all inside the image read them without bounds
/// tests; the others go through the same border rule (black outside).
#[cfg_attr(not(feature = "onnx"), allow(dead_code))]
fn sample_rgb_into(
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
    for v in 0..side {
        for u in 0..side {
            let uu = if flip_x { (side - 1 - u) as f32 } else { u as f32 };
            let p = map.transform_point2(Vec2::new(uu + 0.5, v as f32 + 0.5)) - Vec2::splat(0.5);
            let (fx, fy) = (floor(p.x), floor(p.y));
            let (ax, ay) = (p.x - fx, p.y - fy);
            let (x, y) = (fx as i64, fy as i64);
            // The four neighbours' bytes when all are inside: rows y and y + 1 from x.
            let inside = x >= 0 && y >= 0 && x + 1 < iw && y + 1 < ih;
            let quad = if inside {
                let i = y as usize * stride + x as usize * 3;
                match (raw.get(i..i + 6), raw.get(i + stride..i + stride + 6)) {
                    (Some(t), Some(b)) => Some((t, b)),
                    _ => None,
                }
            } else {
                None
            };
            let k = v * side + u;
            for c in 0..3 {
                let (p00, p10, p01, p11) = match quad {
                    Some((t, b)) => (
                        t.get(c).map_or(0.0, |&q| f32::from(q)),
                        t.get(c + 3).map_or(0.0, |&q| f32::from(q)),
                        b.get(c).map_or(0.0, |&q| f32::from(q)),
                        b.get(c + 3).map_or(0.0, |&q| f32::from(q)),
                    ),
                    None => (px(x, y, c), px(x + 1, y, c), px(x, y + 1, c), px(x + 1, y + 1, c)),
                };
                let top = p00 * (1.0 - ax) + p10 * ax;
                let bot = p01 * (1.0 - ax) + p11 * ax;
                let slot = if planar { c * plane + k } else { k * 3 + c };
                if let Some(o) = out.get_mut(slot) {
                    *o = lo + (top * (1.0 - ay) + bot * ay) * scale;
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

#[cfg(test)]
mod sample_tests {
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
