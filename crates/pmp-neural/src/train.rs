//! Back-propagation on mini-batches with Adam, a learning rate halved on plateaus and early
//! stopping on a held-out split. Batched products are faer GEMMs.
//!
//! (Over 500 lines: Adam, L-BFGS and the held-out bookkeeping they share read best side by side.)

// Samples, units and coordinates index several parallel arrays at once: index loops read best.
#![allow(clippy::needless_range_loop)]

use std::time::Instant;

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use pmp_chain::OptionError;

use crate::babble::Random;
use crate::network::Layer;
use crate::{
    Activation, Architecture, Dataset, Network, NeuralError, Scaling, Source, TrainingReport, uniform_postures,
};

/// Training options.
///
/// Training runs in two phases: mini-batch **Adam** from the random start (cheap, robust
/// progress), then full-batch **L-BFGS** from Adam's best weights (the precision a forward
/// model needs: measured on the paper arm, Adam alone stalls near 3 cm RMS in the time L-BFGS
/// takes to reach millimetres). The held-out split decides when to stop and which weights to
/// keep (early stopping).
#[derive(Debug, Clone, PartialEq)]
pub struct Training {
    /// Hidden layer widths (at least one layer).
    pub hidden: Vec<usize>,
    pub activation: Activation,
    /// Adam: epochs, mini-batch size and initial step (halved when an epoch does not improve
    /// the held-out error).
    pub adam_epochs: usize,
    pub batch: usize,
    pub learning_rate: f64,
    /// L-BFGS: iterations and the number of curvature pairs remembered.
    pub lbfgs_iterations: usize,
    pub memory: usize,
    /// L-BFGS stops after this many held-out checks (one per 10 iterations) without
    /// improvement.
    pub patience: usize,
    /// Wall-clock budget (s) for both phases.
    pub max_seconds: f64,
    /// Held-out fraction for validation.
    pub validation: f64,
    pub seed: u64,
}

impl Default for Training {
    fn default() -> Self {
        Self {
            hidden: vec![64, 64],
            activation: Activation::Algebraic,
            adam_epochs: 30,
            batch: 64,
            learning_rate: 3e-3,
            lbfgs_iterations: 100_000,
            memory: 20,
            patience: 20,
            max_seconds: 110.0,
            validation: 0.1,
            seed: 1,
        }
    }
}

/// Where each layer's W (rows × cols, column-major) and b live in one flat parameter vector,
/// so that optimisers run over one slice and faer sees matrix views.
struct Layout {
    shapes: Vec<(usize, usize)>,
    w_at: Vec<usize>,
    b_at: Vec<usize>,
    len: usize,
}

impl Layout {
    fn new(widths: &[usize]) -> Self {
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

    fn w<'a>(&self, values: &'a [f64], l: usize) -> MatRef<'a, f64> {
        let (r, c) = self.shapes[l];
        MatRef::from_column_major_slice(&values[self.w_at[l]..self.w_at[l] + r * c], r, c)
    }

    fn b<'a>(&self, values: &'a [f64], l: usize) -> &'a [f64] {
        &values[self.b_at[l]..self.b_at[l] + self.shapes[l].0]
    }
}

/// Activations of up to `capacity` samples: per layer the output A, the gain G (hidden
/// layers) and the back-propagated error Δ; and the targets of the samples.
struct Batch {
    a: Vec<Vec<f64>>,
    g: Vec<Vec<f64>>,
    delta: Vec<Vec<f64>>,
    target: Vec<f64>,
}

impl Batch {
    fn new(widths: &[usize], capacity: usize) -> Self {
        let per_layer = || widths.iter().map(|w| vec![0.0; w * capacity]).collect();
        Self {
            a: per_layer(),
            g: per_layer(),
            delta: per_layer(),
            target: vec![0.0; widths[widths.len() - 1] * capacity],
        }
    }

    /// Copies the normalised samples `which` into the first columns.
    fn load(&mut self, set: &Normalised, which: &[usize]) {
        let (n0, m) = (set.inputs, set.outputs);
        for (col, &s) in which.iter().enumerate() {
            self.a[0][col * n0..(col + 1) * n0].copy_from_slice(&set.x[s * n0..(s + 1) * n0]);
            self.target[col * m..(col + 1) * m].copy_from_slice(&set.t[s * m..(s + 1) * m]);
        }
    }
}

/// The samples in normalised units, one column each.
struct Normalised {
    inputs: usize,
    outputs: usize,
    x: Vec<f64>,
    t: Vec<f64>,
}

/// The best weights seen on the held-out split.
struct Best {
    rms: f64,
    epoch: usize,
    values: Vec<f64>,
}

impl Best {
    /// Keeps `values` if `rms` beats the best; true if it did.
    fn offer(&mut self, rms: f64, epoch: usize, values: &[f64]) -> Result<bool, NeuralError> {
        if !rms.is_finite() {
            return Err(NeuralError::Diverged { epoch });
        }
        let better = rms < self.rms;
        if better {
            (self.rms, self.epoch) = (rms, epoch);
            self.values.copy_from_slice(values);
        }
        Ok(better)
    }
}

/// Samples per full-batch chunk: wide enough for efficient GEMMs, small enough for the cache.
const CHUNK: usize = 1024;

impl Training {
    /// Checks every option: the one place where a bad one is named.
    pub fn validate(&self) -> Result<(), NeuralError> {
        if self.hidden.is_empty() || self.hidden.contains(&0) {
            return Err(NeuralError::HiddenLayers(self.hidden.clone()));
        }
        let at_least_one = |name, n: usize| OptionError::require(name, n as f64, n > 0, "must be at least 1");
        at_least_one("batch", self.batch)?;
        at_least_one("memory", self.memory)?;
        OptionError::positive("learning_rate", self.learning_rate)?;
        let v = self.validation;
        OptionError::require("validation", v, v > 0.0 && v < 1.0, "must be in (0, 1)")?;
        // An infinite budget is allowed: no time limit.
        let s = self.max_seconds;
        OptionError::require("max_seconds", s, s > 0.0, "must be positive (infinite: no limit)")?;
        Ok(())
    }

    /// Trains a network on `data`. Deterministic for a seed on one machine, on any number of
    /// threads (L-BFGS sums its full batch in a fixed order), unless the time budget cuts it
    /// short; faer's kernels may differ between CPUs.
    pub fn train(&self, data: &Dataset) -> Result<Network, NeuralError> {
        self.validate()?;
        data.check()?;
        if data.len() < 2 {
            return Err(NeuralError::NoSamples(format!("{} sample(s): training needs at least 2", data.len())));
        }
        let started = Instant::now();
        let out_of_time = || started.elapsed().as_secs_f64() > self.max_seconds;
        let (n0, m) = (data.joints.len(), data.output.len());
        let architecture =
            Architecture { inputs: n0, hidden: self.hidden.clone(), output: data.output, activation: self.activation };
        let widths = architecture.widths();
        let input = Scaling {
            offset: data.ranges.iter().map(|(lo, hi)| 0.5 * (lo + hi)).collect(),
            scale: data.ranges.iter().map(|(lo, hi)| if hi > lo { 0.5 * (hi - lo) } else { 1.0 }).collect(),
        };
        let output = output_scaling(data);
        let count = data.len();
        let mut set = Normalised { inputs: n0, outputs: m, x: vec![0.0; n0 * count], t: vec![0.0; m * count] };
        for s in 0..count {
            let (q, y) = data.sample(s);
            for i in 0..n0 {
                set.x[s * n0 + i] = (q[i] - input.offset[i]) / input.scale[i];
            }
            for k in 0..m {
                set.t[s * m + k] = (y[k] - output.offset[k]) / output.scale[k];
            }
        }

        // A seeded split and Glorot-uniform weights (zero biases).
        let mut rng = Random::new(self.seed);
        let mut order: Vec<usize> = (0..count).collect();
        shuffle(&mut order, &mut rng);
        let held = ((count as f64 * self.validation).round() as usize).clamp(1, count - 1);
        let (validation, train) = order.split_at(held);
        let (validation, mut train) = (validation.to_vec(), train.to_vec());
        let batch = self.batch.min(train.len());
        let layout = Layout::new(&widths);
        let mut values = vec![0.0; layout.len];
        for (l, &(r, c)) in layout.shapes.iter().enumerate() {
            let bound = (6.0 / (r + c) as f64).sqrt();
            for v in &mut values[layout.w_at[l]..layout.w_at[l] + r * c] {
                *v = bound * (2.0 * rng.uniform() - 1.0);
            }
        }
        let mut work = Batch::new(&widths, batch.max(CHUNK.min(count)));
        let g = self.activation;
        let validate =
            |values: &[f64], work: &mut Batch| rms_error(&layout, values, g, work, &set, &output.scale, &validation);
        let mut best = Best { rms: f64::INFINITY, epoch: 0, values: values.clone() };
        let mut grad = vec![0.0; layout.len];

        // Phase 1, mini-batch Adam.
        let (mut m1, mut m2) = (vec![0.0; layout.len], vec![0.0; layout.len]);
        let (beta1, beta2, eps) = (0.9f64, 0.999f64, 1e-8);
        let (mut lr, mut step, mut epochs) = (self.learning_rate, 0i32, 0);
        while epochs < self.adam_epochs && !out_of_time() {
            epochs += 1;
            shuffle(&mut train, &mut rng);
            for chunk in train.chunks_exact(batch) {
                work.load(&set, chunk);
                forward(&layout, &values, g, &mut work, batch);
                backward(&layout, &values, &mut work, batch, batch, false, &mut grad);
                step += 1;
                let (c1, c2) = (1.0 - beta1.powi(step), 1.0 - beta2.powi(step));
                for i in 0..layout.len {
                    m1[i] = beta1 * m1[i] + (1.0 - beta1) * grad[i];
                    m2[i] = beta2 * m2[i] + (1.0 - beta2) * grad[i] * grad[i];
                    values[i] -= lr * (m1[i] / c1) / ((m2[i] / c2).sqrt() + eps);
                }
            }
            if !best.offer(validate(&values, &mut work), epochs, &values)? {
                lr *= 0.5;
            }
        }

        // Phase 2, full-batch L-BFGS from Adam's best weights.
        values.copy_from_slice(&best.values);
        let mut memory = Lbfgs::new(self.memory);
        let mut works = FullBatch::new(&widths, layout.len, train.len());
        let mut loss = full_batch(&layout, &values, g, &mut works, &set, &train, &mut grad);
        let (mut trial, mut trial_grad, mut direction) =
            (vec![0.0; layout.len], vec![0.0; layout.len], vec![0.0; layout.len]);
        let (mut iterations, mut stale) = (0, 0);
        while iterations < self.lbfgs_iterations && !out_of_time() {
            iterations += 1;
            let mut slope = memory.direction(&grad, &mut direction);
            if slope >= 0.0 {
                // Lost curvature information: restart from steepest descent.
                memory.clear();
                slope = memory.direction(&grad, &mut direction);
            }
            // Armijo backtracking from the quasi-Newton step α = 1.
            let (mut alpha, mut accepted) = (1.0, None);
            for _ in 0..40 {
                for i in 0..layout.len {
                    trial[i] = values[i] + alpha * direction[i];
                }
                let l = full_batch(&layout, &trial, g, &mut works, &set, &train, &mut trial_grad);
                if l.is_finite() && l <= loss + 1e-4 * alpha * slope {
                    accepted = Some(l);
                    break;
                }
                alpha *= 0.5;
            }
            let Some(new_loss) = accepted else { break }; // no descent left at round-off
            memory.push(&values, &trial, &grad, &trial_grad);
            std::mem::swap(&mut values, &mut trial);
            std::mem::swap(&mut grad, &mut trial_grad);
            loss = new_loss;
            if iterations % 10 == 0 {
                if best.offer(validate(&values, &mut work), epochs + iterations, &values)? {
                    stale = 0;
                } else {
                    stale += 1;
                    if stale >= self.patience {
                        break; // early stopping: the held-out error stopped improving
                    }
                }
            }
        }
        best.offer(validate(&values, &mut work), epochs + iterations, &values)?;
        let train_rms = rms_error(&layout, &best.values, g, &mut work, &set, &output.scale, &train);
        let layers = (0..layout.shapes.len())
            .map(|l| {
                let (r, c) = layout.shapes[l];
                let w = layout.w(&best.values, l);
                let by_row = (0..r).flat_map(|i| (0..c).map(move |j| w[(i, j)])).collect();
                Layer::new(r, c, by_row, layout.b(&best.values, l).to_vec())
            })
            .collect();
        Ok(Network {
            architecture,
            joints: data.joints.clone(),
            frame: data.frame.clone(),
            input,
            output,
            layers,
            report: Some(TrainingReport {
                samples: count,
                validation_samples: validation.len(),
                epochs: epochs + iterations,
                best_epoch: best.epoch,
                train_rms,
                validation_rms: best.rms,
                test_rms: None,
                max_test_error: None,
                test_samples: None,
                seconds: started.elapsed().as_secs_f64(),
                seed: self.seed,
                noise: data.noise,
            }),
        })
    }
}

/// Limited-memory BFGS: the last `capacity` pairs (s, y) of steps and gradient changes.
struct Lbfgs {
    s: Vec<Vec<f64>>,
    y: Vec<Vec<f64>>,
    rho: Vec<f64>,
    alpha: Vec<f64>,
    capacity: usize,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl Lbfgs {
    fn new(capacity: usize) -> Self {
        Self { s: Vec::new(), y: Vec::new(), rho: Vec::new(), alpha: vec![0.0; capacity], capacity }
    }

    fn clear(&mut self) {
        self.s.clear();
        self.y.clear();
        self.rho.clear();
    }

    /// Stores the pair of the step from `x` to `x_new`, if it has positive curvature.
    fn push(&mut self, x: &[f64], x_new: &[f64], g: &[f64], g_new: &[f64]) {
        let (mut s, mut y) = if self.s.len() == self.capacity {
            self.rho.remove(0);
            (self.s.remove(0), self.y.remove(0))
        } else {
            (vec![0.0; x.len()], vec![0.0; x.len()])
        };
        for i in 0..x.len() {
            s[i] = x_new[i] - x[i];
            y[i] = g_new[i] - g[i];
        }
        let sy = dot(&s, &y);
        if sy > 1e-12 * dot(&y, &y).sqrt() * dot(&s, &s).sqrt() {
            self.s.push(s);
            self.y.push(y);
            self.rho.push(1.0 / sy);
        }
    }

    /// d = −H g by the two-loop recursion; returns the slope gᵀd.
    fn direction(&mut self, g: &[f64], d: &mut [f64]) -> f64 {
        d.iter_mut().zip(g).for_each(|(di, gi)| *di = -gi);
        let k = self.s.len();
        for i in (0..k).rev() {
            self.alpha[i] = self.rho[i] * dot(&self.s[i], d);
            d.iter_mut().zip(&self.y[i]).for_each(|(di, yi)| *di -= self.alpha[i] * yi);
        }
        let gamma = if k > 0 {
            dot(&self.s[k - 1], &self.y[k - 1]) / dot(&self.y[k - 1], &self.y[k - 1])
        } else {
            // First step: a small one along −g.
            1e-3 / dot(g, g).sqrt().max(1e-300)
        };
        d.iter_mut().for_each(|di| *di *= gamma);
        for i in 0..k {
            let beta = self.rho[i] * dot(&self.y[i], d);
            d.iter_mut().zip(&self.s[i]).for_each(|(di, si)| *di += (self.alpha[i] - beta) * si);
        }
        dot(g, d)
    }
}

/// Per output: offset the mean, scale the standard deviation (1 for a constant output).
fn output_scaling(data: &Dataset) -> Scaling {
    let m = data.output.len();
    let n = data.len() as f64;
    let mut mean = vec![0.0; m];
    for s in 0..data.len() {
        for (k, y) in data.sample(s).1.iter().enumerate() {
            mean[k] += y / n;
        }
    }
    let mut var = vec![0.0; m];
    for s in 0..data.len() {
        for (k, y) in data.sample(s).1.iter().enumerate() {
            var[k] += (y - mean[k]).powi(2) / n;
        }
    }
    let scale = var.iter().map(|v| if v.sqrt() > 1e-12 { v.sqrt() } else { 1.0 }).collect();
    Scaling { offset: mean, scale }
}

fn shuffle(v: &mut [usize], rng: &mut Random) {
    for i in (1..v.len()).rev() {
        v.swap(i, rng.below(i + 1));
    }
}

fn view(v: &[f64], rows: usize, cols: usize) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(&v[..rows * cols], rows, cols)
}

fn view_mut(v: &mut [f64], rows: usize, cols: usize) -> MatMut<'_, f64> {
    MatMut::from_column_major_slice_mut(&mut v[..rows * cols], rows, cols)
}

/// Eq. (A18) batched: A_l = g(W_l A_{l−1} + b_l) for the first `cols` columns of `work.a[0]`.
fn forward(layout: &Layout, values: &[f64], g: Activation, work: &mut Batch, cols: usize) {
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
fn backward(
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
    let accum = if accumulate { Accum::Add } else { Accum::Replace };
    let par = Par::Seq;
    for i in 0..m * cols {
        work.delta[layers][i] = scale * (work.a[layers][i] - work.target[i]);
    }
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
            // Δ_{l−1} = (Wᵀ Δ_l) ⊙ g′.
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
    }
}

/// The parts a full batch of `n` samples is summed over: at most [`PARTS`], each of at most
/// [`CHUNK`] samples while the batch allows. A function of `n` alone, never of the thread count,
/// so that the sum over parts, taken in part order, is the same on any number of threads.
fn part_length(n: usize) -> usize {
    n.div_ceil(n.div_ceil(CHUNK).clamp(1, PARTS)).max(1)
}

/// Most parts of a full batch: its threads' useful count, and its partial gradients' memory.
const PARTS: usize = 32;

/// The full batch's workspaces: one partial loss and gradient per part, one [`Batch`] per
/// thread (made when a thread is first used).
struct FullBatch {
    widths: Vec<usize>,
    parts: Vec<(f64, Vec<f64>)>,
    works: Vec<Batch>,
}

impl FullBatch {
    fn new(widths: &[usize], parameters: usize, samples: usize) -> Self {
        let parts = samples.div_ceil(part_length(samples));
        Self { widths: widths.to_vec(), parts: vec![(0.0, vec![0.0; parameters]); parts], works: Vec::new() }
    }
}

/// One part of a full batch for a thread: its samples, and its partial loss and gradient.
type PartJob<'a> = (&'a [usize], &'a mut (f64, Vec<f64>));

/// Loss and gradient over the whole training set. The parts of [`part_length`] are shared
/// between rayon's threads (part p on thread p mod T), each summed into its own gradient, and the
/// parts are then added in part order: the same floating-point sums on 1 thread or 32.
fn full_batch(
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
fn rms_error(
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

/// Measures `network` against `source` at `count` postures drawn uniformly within the
/// source's ranges: (RMS, maximum) of the Euclidean output error. Also stores them in the
/// network's report.
pub fn evaluate(
    network: &mut Network,
    source: &mut dyn Source,
    count: usize,
    seed: u64,
) -> Result<(f64, f64), NeuralError> {
    if count == 0 {
        return Err(NeuralError::NoSamples("an evaluation needs at least one posture".into()));
    }
    if source.joints() != network.joints() {
        return Err(NeuralError::JointMismatch { network: network.joints.clone(), body: source.joints().to_vec() });
    }
    let mut ws = network.workspace();
    let mut y = vec![0.0; network.outputs()];
    let (mut sum, mut max) = (0.0, 0.0f64);
    for q in uniform_postures(source.ranges(), count, seed) {
        source.measure(&q, &mut y)?;
        let e2: f64 = network.forward(&q, &mut ws).iter().zip(&y).map(|(a, b)| (a - b).powi(2)).sum();
        sum += e2;
        max = max.max(e2.sqrt());
    }
    let rms = (sum / count as f64).sqrt();
    if let Some(r) = &mut network.report {
        (r.test_rms, r.max_test_error, r.test_samples) = (Some(rms), Some(max), Some(count));
    }
    Ok((rms, max))
}
