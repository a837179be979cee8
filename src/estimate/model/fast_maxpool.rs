//! 2x2 max pooling with stride 2 and no padding (every Face Mesh and iris downsampling) as
//! one pass over pairs of input rows.
//!
//! tract 0.23 runs such a pool (`OptMaxPool`, channels first) through its generic 2x2 loop:
//! per output a bounds test for each of the four taps, no vectorisation (its fast path is for
//! stride 1 only). [`MaxPool2x2`] folds the same four taps in the same order with the same
//! `f32::max` from `f32::MIN`, so the values are bit for bit tract's (unit test in the parent
//! module); it replaces the optimised pool nodes after tract's optimisation, so tract's layout
//! choices stay as they were.

use tract_onnx::tract_core::ops::cnn::OptMaxPool;
use tract_onnx::tract_core::ops::nn::DataFormat;
use tract_onnx::tract_hir::internal::*;

/// 2x2 max pool, stride 2, no padding, of an f32 tensor of shape `input` (N C H W, or
/// N H W C with `channels_last`; H and W even).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MaxPool2x2 {
    channels_last: bool,
    input: [usize; 4],
    output: [usize; 4],
}

impl MaxPool2x2 {
    /// The op for `pool` on an input of `fact` whose output is `out`, if it is such a pool.
    fn for_pool(pool: &OptMaxPool, fact: &TypedFact, out: &TypedFact) -> Option<MaxPool2x2> {
        let spec = &pool.pool_spec;
        let channels_last = match spec.data_format {
            DataFormat::NCHW => false,
            DataFormat::NHWC => true,
            _ => return None,
        };
        let simple = pool.with_index_outputs.is_none()
            && fact.datum_type == f32::datum_type()
            && out.datum_type == f32::datum_type()
            && spec.kernel_shape.as_slice() == [2, 2]
            && spec.strides().as_ref() == [2, 2]
            && spec.dilations().as_ref() == [1, 1];
        if !simple {
            return None;
        }
        let dims = fact.shape.as_concrete()?;
        let input: [usize; 4] = dims.try_into().ok()?;
        let [n, a, b, c] = input;
        let (h, w) = if channels_last { (a, b) } else { (b, c) };
        if h % 2 != 0 || w % 2 != 0 || h == 0 || w == 0 {
            return None;
        }
        let unpadded = spec.computed_padding(&[h, w]).iter().all(|d| d.pad_before == 0 && d.pad_after == 0);
        let output = if channels_last { [n, h / 2, w / 2, c] } else { [n, a, h / 2, w / 2] };
        (unpadded && out.shape.as_concrete() == Some(output.as_slice())).then_some(MaxPool2x2 {
            channels_last,
            input,
            output,
        })
    }
}

/// Replace every optimised 2x2 stride-2 unpadded f32 max pool of `model` by [`MaxPool2x2`];
/// the number replaced.
pub fn replace_max_pools(model: &mut TypedModel) -> TractResult<usize> {
    let mut replaced = 0;
    for id in 0..model.nodes().len() {
        let op = {
            let node = model.node(id);
            let (Some(pool), [input], 1) = (node.op_as::<OptMaxPool>(), node.inputs.as_slice(), node.outputs.len())
            else {
                continue;
            };
            MaxPool2x2::for_pool(pool, model.outlet_fact(*input)?, model.outlet_fact(OutletId::new(id, 0))?)
        };
        if let Some(op) = op {
            model.node_mut(id).op = Box::new(op);
            replaced += 1;
        }
    }
    Ok(replaced)
}

/// The pool of `images` images of `h` rows of `w` pixels of `px` values each (`px` 1: one
/// channel plane per image), into `out` (the same with `h / 2` rows of `w / 2` pixels).
fn pool(input: &[f32], out: &mut [f32], h: usize, w: usize, px: usize) {
    let (row, out_row) = (w * px, w / 2 * px);
    let fold = |a: f32, b: f32, c: f32, d: f32| f32::MIN.max(a).max(b).max(c).max(d);
    for (image, out_image) in input.chunks_exact(h * row).zip(out.chunks_exact_mut(h / 2 * out_row)) {
        for (rows, o) in image.chunks_exact(2 * row).zip(out_image.chunks_exact_mut(out_row)) {
            let (top, bottom) = rows.split_at(row);
            if px == 1 {
                for ((o, t), b) in o.iter_mut().zip(top.chunks_exact(2)).zip(bottom.chunks_exact(2)) {
                    if let ([t0, t1], [b0, b1]) = (t, b) {
                        *o = fold(*t0, *t1, *b0, *b1);
                    }
                }
            } else {
                for ((o, t), b) in o.chunks_exact_mut(px).zip(top.chunks_exact(2 * px)).zip(bottom.chunks_exact(2 * px))
                {
                    let ((t0, t1), (b0, b1)) = (t.split_at(px), b.split_at(px));
                    for ((((o, t0), t1), b0), b1) in o.iter_mut().zip(t0).zip(t1).zip(b0).zip(b1) {
                        *o = fold(*t0, *t1, *b0, *b1);
                    }
                }
            }
        }
    }
}

impl Op for MaxPool2x2 {
    fn name(&self) -> StaticName {
        "MaxPool2x2".into()
    }
    op_as_typed_op!();
}

impl EvalOp for MaxPool2x2 {
    op_out_of_plan!();

    fn eval(&self, _ctx: &EvalContext, inputs: TVec<TValue>) -> TractResult<TVec<TValue>> {
        let x = args_1!(inputs);
        ensure!(x.shape() == self.input.as_slice(), "MaxPool2x2: input {:?}, expected {:?}", x.shape(), self.input);
        // N H W C: images of H rows of W pixels of C values; N C H W: N x C planes of H rows of
        // W values.
        let [_, a, b, c] = self.input;
        let (h, w, px) = if self.channels_last { (a, b, c) } else { (b, c, 1) };
        let mut out = Tensor::zero::<f32>(&self.output)?;
        {
            let input = x.try_as_plain_ram()?;
            let mut output = out.try_as_plain_ram_mut()?;
            pool(input.as_slice::<f32>()?, output.as_slice_mut::<f32>()?, h, w, px);
        }
        Ok(tvec!(out.into_tvalue()))
    }
}

impl TypedOp for MaxPool2x2 {
    as_op!();

    fn output_facts(&self, _inputs: &[&TypedFact]) -> TractResult<TVec<TypedFact>> {
        Ok(tvec!(f32::fact(self.output)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pool of a small NCHW and NHWC tensor, against the definition.
    #[test]
    fn pools_both_layouts() {
        let (h, w, c) = (4, 6, 3);
        let v = |y: usize, x: usize, k: usize| ((y * 7 + x * 3 + k * 5) % 11) as f32 - 5.0;
        let nchw: Vec<f32> = (0..c).flat_map(|k| (0..h).flat_map(move |y| (0..w).map(move |x| v(y, x, k)))).collect();
        let nhwc: Vec<f32> = (0..h).flat_map(|y| (0..w).flat_map(move |x| (0..c).map(move |k| v(y, x, k)))).collect();
        let want = |y: usize, x: usize, k: usize| {
            v(2 * y, 2 * x, k).max(v(2 * y, 2 * x + 1, k)).max(v(2 * y + 1, 2 * x, k)).max(v(2 * y + 1, 2 * x + 1, k))
        };
        let mut out = vec![0.0; h * w * c / 4];
        pool(&nchw, &mut out, h, w, 1);
        let planar: Vec<f32> =
            (0..c).flat_map(|k| (0..h / 2).flat_map(move |y| (0..w / 2).map(move |x| want(y, x, k)))).collect();
        assert_eq!(out, planar);
        pool(&nhwc, &mut out, h, w, c);
        let last: Vec<f32> =
            (0..h / 2).flat_map(|y| (0..w / 2).flat_map(move |x| (0..c).map(move |k| want(y, x, k)))).collect();
        assert_eq!(out, last);
    }
}
