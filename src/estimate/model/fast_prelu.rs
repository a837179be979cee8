//! ONNX `PRelu` as one pass over the tensor (see `onnx_fast_prelu` in the parent module).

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
        let zero = tensor0(0.0).cast_to_dt(model.outlet_fact(a)?.datum_type)?.into_owned().broadcast_into_rank(rank)?;
        let ab = single(model.wire_node(format!("{name}.mul"), math::mul(), &[a, b])?)?;
        let zero = model.add_const(format!("{name}.zero"), zero)?;
        let test = model.wire_node(format!("{name}.test"), TypedBinOp(logic::comp_gt(), None), &[zero, a])?;
        model.wire_node(format!("{name}.iff"), logic::Iff, &[single(test)?, ab, a])
    }
}
