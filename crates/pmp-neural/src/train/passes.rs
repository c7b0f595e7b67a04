//! The batched passes training runs over: forward, back-propagation, the full batch summed
//! in a fixed order, and the R-operator products of Gauss–Newton.

// Samples, units and coordinates index several parallel arrays at once: index loops read best.
#![allow(clippy::needless_range_loop)]

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

use crate::Activation;

/// Where each layer's W (rows × cols, column-major) and b live in one flat parameter vector,
/// so that optimisers run over one slice and faer sees matrix views.
pub(super) struct Layout {
    pub(super) shapes: Vec<(usize, usize)>,
    pub(super) w_at: Vec<usize>,
    pub(super) b_at: Vec<usize>,
    pub(super) len: usize,
}

impl Layout {
    pub(super) fn new(widths: &[usize]) -> Self {
        let (mut shapes, mut w_at, mut b_at, mut len) = (Vec::new(), Vec::new(), Vec::new(), 0);
        for w in widths.windows(2) {
            shapes.push((w[1], w[0]));
            w_at.push(len);
            len += w[1] * w[0];
            b_at.push(len);
            len += w[1];
        }
        Self { shapes, w_at, b_at, len }
    }

    pub(super) fn w<'a>(&self, values: &'a [f64], l: usize) -> MatRef<'a, f64> {
        let (r, c) = self.shapes[l];
        MatRef::from_column_major_slice(&values[self.w_at[l]..self.w_at[l] + r * c], r, c)
    }

    pub(super) fn b<'a>(&self, values: &'a [f64], l: usize) -> &'a [f64] {
        &values[self.b_at[l]..self.b_at[l] + self.shapes[l].0]
    }
}

/// Activations of up to `capacity` samples: per layer the output A, the gain G (hidden
/// layers), the back-propagated error Δ and the directional derivative R(A) of the
/// R-operator; the targets of the samples; and scratch for squares.
pub(super) struct Batch {
    pub(super) a: Vec<Vec<f64>>,
    pub(super) g: Vec<Vec<f64>>,
    pub(super) delta: Vec<Vec<f64>>,
    r: Vec<Vec<f64>>,
    pub(super) target: Vec<f64>,
    squares: [Vec<f64>; 2],
}

impl Batch {
    pub(super) fn new(widths: &[usize], capacity: usize) -> Self {
        let per_layer = || widths.iter().map(|w| vec![0.0; w * capacity]).collect();
        Self {
            a: per_layer(),
            g: per_layer(),
            delta: per_layer(),
            r: per_layer(),
            target: vec![0.0; widths[widths.len() - 1] * capacity],
            squares: [(); 2].map(|_| vec![0.0; widths.iter().max().unwrap_or(&0) * capacity]),
        }
    }

    /// Copies the normalised samples `which` into the first columns.
    pub(super) fn load(&mut self, set: &Normalised, which: &[usize]) {
        let (n0, m) = (set.inputs, set.outputs);
        for (col, &s) in which.iter().enumerate() {
            self.a[0][col * n0..(col + 1) * n0].copy_from_slice(&set.x[s * n0..(s + 1) * n0]);
            self.target[col * m..(col + 1) * m].copy_from_slice(&set.t[s * m..(s + 1) * m]);
        }
    }
}

/// The samples in normalised units, one column each.
pub(super) struct Normalised {
    pub(super) inputs: usize,
    pub(super) outputs: usize,
    pub(super) x: Vec<f64>,
    pub(super) t: Vec<f64>,
}

/// Samples per full-batch chunk: wide enough for efficient GEMMs, small enough for the cache.
pub(super) const CHUNK: usize = 1024;

pub(super) fn view(v: &[f64], rows: usize, cols: usize) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(&v[..rows * cols], rows, cols)
}

pub(super) fn view_mut(v: &mut [f64], rows: usize, cols: usize) -> MatMut<'_, f64> {
    MatMut::from_column_major_slice_mut(&mut v[..rows * cols], rows, cols)
}

/// Eq. (A18) batched: A_l = g(W_l A_{l−1} + b_l) for the first `cols` columns of `work.a[0]`.
pub(super) fn forward(layout: &Layout, values: &[f64], g: Activation, work: &mut Batch, cols: usize) {
    let par = Par::Seq;
    let layers = layout.shapes.len();
    for l in 0..layers {
        let (r, c) = layout.shapes[l];
        let (done, rest) = work.a.split_at_mut(l + 1);
        let out = &mut rest[0];
        matmul(view_mut(out, r, cols), Accum::Replace, layout.w(values, l), view(&done[l], c, cols), 1.0, par);
        let bias = layout.b(values, l);
        let gain = &mut work.g[l + 1];
        for col in 0..cols {
            for i in 0..r {
                let h = out[col * r + i] + bias[i];
                if l + 1 < layers {
                    (out[col * r + i], gain[col * r + i]) = g.eval(h);
                } else {
                    out[col * r + i] = h;
                }
            }
        }
    }
}

/// The gradient of the mean squared normalised output error, by back-propagation (Eq. A23
/// batched). `total` is the number of samples the mean runs over (`cols` for a mini-batch, the
/// whole set when chunks are accumulated with `accumulate`).
pub(super) fn backward(
    layout: &Layout,
    values: &[f64],
    work: &mut Batch,
    cols: usize,
    total: usize,
    accumulate: bool,
    grad: &mut [f64],
) {
    let layers = layout.shapes.len();
    let m = layout.shapes[layers - 1].0;
    let scale = 2.0 / (total * m) as f64;
    for i in 0..m * cols {
        work.delta[layers][i] = scale * (work.a[layers][i] - work.target[i]);
    }
    back_propagate(layout, values, work, cols, accumulate, grad);
}

/// Jᵀ Δ_out summed over the first `cols` samples, for the output errors Δ_out already in
/// `work.delta`'s last layer: the weights' gradient of Σ Δ_outᵀ y.
fn back_propagate(layout: &Layout, values: &[f64], work: &mut Batch, cols: usize, accumulate: bool, grad: &mut [f64]) {
    let layers = layout.shapes.len();
    let accum = if accumulate { Accum::Add } else { Accum::Replace };
    let par = Par::Seq;
    for l in (0..layers).rev() {
        let (r, c) = layout.shapes[l];
        let (wg, bg) = grad[layout.w_at[l]..layout.b_at[l] + r].split_at_mut(r * c);
        let d = &work.delta[l + 1];
        // dW = Δ Aᵀ, db = Δ 1.
        matmul(
            MatMut::from_column_major_slice_mut(wg, r, c),
            accum,
            view(d, r, cols),
            view(&work.a[l], c, cols).transpose(),
            1.0,
            par,
        );
        if !accumulate {
            bg.fill(0.0);
        }
        for col in 0..cols {
            for i in 0..r {
                bg[i] += d[col * r + i];
            }
        }
        if l > 0 {
            propagate_down(layout, values, work, l, cols, par);
        }
    }
}

/// Δ_{l−1} = (W_lᵀ Δ_l) ⊙ g′: back-propagation's step from layer `l` down to the one below it.
fn propagate_down(layout: &Layout, values: &[f64], work: &mut Batch, l: usize, cols: usize, par: Par) {
    let (r, c) = layout.shapes[l];
    let (below, above) = work.delta.split_at_mut(l + 1);
    let prev = &mut below[l];
    matmul(
        view_mut(prev, c, cols),
        Accum::Replace,
        layout.w(values, l).transpose(),
        view(&above[0], r, cols),
        1.0,
        par,
    );
    for (pi, gi) in prev[..c * cols].iter_mut().zip(&work.g[l]) {
        *pi *= gi;
    }
}

/// Adds the Gauss–Newton product G v to `out` for the first `cols` samples of `work`, whose
/// forward pass at `values` is already there: G = (2/(total·m)) Σ Jₛᵀ Jₛ, the mean squared
/// error's Hessian without its second-derivative term. J v comes from the R-operator (Pearlmutter
/// 1994: the forward pass differentiated along the weights' direction v), then Jᵀ from
/// back-propagation, so that J (m·cols × weights) is never formed.
pub(super) fn gauss_newton_product(
    layout: &Layout,
    values: &[f64],
    v: &[f64],
    work: &mut Batch,
    (cols, total): (usize, usize),
    out: &mut [f64],
) {
    let par = Par::Seq;
    let layers = layout.shapes.len();
    for l in 0..layers {
        let (r, c) = layout.shapes[l];
        // R(h_l) = V_l a_{l−1} + W_l R(a_{l−1}) + R(b_l), with R(a_0) = 0: the input is data.
        let (done, rest) = work.r.split_at_mut(l + 1);
        let rh = &mut rest[0];
        matmul(view_mut(rh, r, cols), Accum::Replace, layout.w(v, l), view(&work.a[l], c, cols), 1.0, par);
        if l > 0 {
            matmul(view_mut(rh, r, cols), Accum::Add, layout.w(values, l), view(&done[l], c, cols), 1.0, par);
        }
        let (bias, gain) = (layout.b(v, l), &work.g[l + 1]);
        for col in 0..cols {
            for i in 0..r {
                let x = rh[col * r + i] + bias[i];
                // R(a_l) = g′ ⊙ R(h_l) for hidden layers; the output layer is linear.
                rh[col * r + i] = if l + 1 < layers { gain[col * r + i] * x } else { x };
            }
        }
    }
    let m = layout.shapes[layers - 1].0;
    let scale = 2.0 / (total * m) as f64;
    for i in 0..m * cols {
        work.delta[layers][i] = scale * work.r[layers][i];
    }
    back_propagate(layout, values, work, cols, true, out);
}

/// Adds the diagonal of the Gauss–Newton matrix (as in [`gauss_newton_product`]) over the first
/// `cols` samples of `work` to `out`: Σₛ Σₖ (∂yₖ/∂w)², by one back-propagation of each output's
/// unit vector with squared products. The preconditioner of the conjugate gradients.
pub(super) fn gauss_newton_diagonal(
    layout: &Layout,
    values: &[f64],
    work: &mut Batch,
    (cols, total): (usize, usize),
    out: &mut [f64],
) {
    let par = Par::Seq;
    let layers = layout.shapes.len();
    let m = layout.shapes[layers - 1].0;
    let scale = 2.0 / (total * m) as f64;
    for k in 0..m {
        let top = &mut work.delta[layers][..m * cols];
        top.fill(0.0);
        top.iter_mut().skip(k).step_by(m).for_each(|d| *d = 1.0);
        for l in (0..layers).rev() {
            let (r, c) = layout.shapes[l];
            let [d2, a2] = &mut work.squares;
            d2[..r * cols].iter_mut().zip(&work.delta[l + 1]).for_each(|(s, d)| *s = d * d);
            a2[..c * cols].iter_mut().zip(&work.a[l]).for_each(|(s, a)| *s = a * a);
            let (wd, bd) = out[layout.w_at[l]..layout.b_at[l] + r].split_at_mut(r * c);
            matmul(
                MatMut::from_column_major_slice_mut(wd, r, c),
                Accum::Add,
                view(d2, r, cols),
                view(a2, c, cols).transpose(),
                scale,
                par,
            );
            for col in 0..cols {
                for i in 0..r {
                    bd[i] += scale * d2[col * r + i];
                }
            }
            if l > 0 {
                propagate_down(layout, values, work, l, cols, par);
            }
        }
    }
}

/// The parts a full batch of `n` samples is summed over: at most [`PARTS`], each of at most
/// [`CHUNK`] samples while the batch allows. A function of `n` alone, never of the thread count,
/// so that the sum over parts, taken in part order, is the same on any number of threads.
pub(super) fn part_length(n: usize) -> usize {
    n.div_ceil(n.div_ceil(CHUNK).clamp(1, PARTS)).max(1)
}

/// Most parts of a full batch: its threads' useful count, and its partial gradients' memory.
pub(super) const PARTS: usize = 32;

/// The full batch's workspaces: one partial loss and gradient per part, one [`Batch`] per
/// thread (made when a thread is first used).
pub(super) struct FullBatch {
    widths: Vec<usize>,
    parts: Vec<(f64, Vec<f64>)>,
    works: Vec<Batch>,
}

impl FullBatch {
    pub(super) fn new(widths: &[usize], parameters: usize, samples: usize) -> Self {
        let parts = samples.div_ceil(part_length(samples));
        Self { widths: widths.to_vec(), parts: vec![(0.0, vec![0.0; parameters]); parts], works: Vec::new() }
    }
}

/// One part of a full batch for a thread: its samples, and its partial loss and gradient.
pub(super) type PartJob<'a> = (&'a [usize], &'a mut (f64, Vec<f64>));

/// Loss and gradient over the whole training set. The parts of [`part_length`] are shared
/// between rayon's threads (part p on thread p mod T), each summed into its own gradient, and the
/// parts are then added in part order: the same floating-point sums on 1 thread or 32.
pub(super) fn full_batch(
    layout: &Layout,
    values: &[f64],
    g: Activation,
    fb: &mut FullBatch,
    set: &Normalised,
    samples: &[usize],
    grad: &mut [f64],
) -> f64 {
    let len = part_length(samples.len());
    let threads = rayon::current_num_threads().clamp(1, fb.parts.len());
    while fb.works.len() < threads {
        fb.works.push(Batch::new(&fb.widths, CHUNK.min(len)));
    }
    let mut mine: Vec<Vec<PartJob>> = (0..threads).map(|_| Vec::new()).collect();
    for (p, (part, slot)) in samples.chunks(len).zip(&mut fb.parts).enumerate() {
        mine[p % threads].push((part, slot));
    }
    rayon::scope(|scope| {
        for (work, mine) in fb.works.iter_mut().zip(mine) {
            scope.spawn(move |_| {
                let (m, layers) = (set.outputs, layout.shapes.len());
                for (part, (sum, grad)) in mine {
                    *sum = 0.0;
                    grad.fill(0.0);
                    for chunk in part.chunks(CHUNK) {
                        work.load(set, chunk);
                        forward(layout, values, g, work, chunk.len());
                        for i in 0..m * chunk.len() {
                            *sum += (work.a[layers][i] - work.target[i]).powi(2);
                        }
                        backward(layout, values, work, chunk.len(), samples.len(), true, grad);
                    }
                }
            });
        }
    });
    grad.fill(0.0);
    let mut loss = 0.0;
    for (sum, part) in &fb.parts {
        loss += sum;
        grad.iter_mut().zip(part).for_each(|(g, p)| *g += p);
    }
    loss / (samples.len() * set.outputs) as f64
}

/// RMS over `samples` of the Euclidean output error, in output units.
pub(super) fn rms_error(
    layout: &Layout,
    values: &[f64],
    g: Activation,
    work: &mut Batch,
    set: &Normalised,
    scale: &[f64],
    samples: &[usize],
) -> f64 {
    let m = set.outputs;
    let layers = layout.shapes.len();
    let mut sum = 0.0;
    for chunk in samples.chunks(CHUNK) {
        work.load(set, chunk);
        forward(layout, values, g, work, chunk.len());
        for col in 0..chunk.len() {
            for k in 0..m {
                sum += (scale[k] * (work.a[layers][col * m + k] - work.target[col * m + k])).powi(2);
            }
        }
    }
    (sum / samples.len() as f64).sqrt()
}
