//! Training: mini-batch Adam, then damped Gauss–Newton ([`gauss_newton`]), with early stopping
//! on a held-out split. The batched passes both run over are in [`passes`] (faer GEMMs).

// Samples, units and coordinates index several parallel arrays at once: index loops read best.
#![allow(clippy::needless_range_loop)]

mod gauss_newton;
mod passes;

use std::time::Instant;

use pmp_chain::OptionError;

use gauss_newton::{Curvature, GaussNewton, Step};
use passes::{Batch, CHUNK, FullBatch, Layout, Normalised, backward, forward, full_batch, rms_error};

use crate::babble::Random;
use crate::network::Layer;
use crate::{
    Activation, Architecture, Dataset, Network, NeuralError, Scaling, Source, TrainingReport, uniform_postures,
};

/// Training options.
///
/// Training runs in two phases: mini-batch **Adam** from the random start (cheap, robust
/// progress), then **Gauss–Newton** steps from Adam's best weights: the full batch's gradient,
/// the curvature of a fresh random `subsample` each step, Levenberg–Marquardt damping, and at
/// most `cg_iterations` preconditioned conjugate gradients per step (matrix-free: the Jacobian
/// is never formed). Measured on the paper arm's whole workspace, Adam, and L-BFGS after it,
/// stall near 3 cm RMS where Gauss–Newton goes on to millimetres (BENCHMARKS.md). The held-out
/// split decides when to stop and which weights to keep (early stopping).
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
    /// Gauss–Newton: steps, the samples its curvature is measured on each step, and the
    /// conjugate gradients each step's linear system gets.
    pub iterations: usize,
    pub subsample: usize,
    pub cg_iterations: usize,
    /// Gauss–Newton stops after this many steps without a better held-out error.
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
            iterations: 100_000,
            subsample: 2000,
            cg_iterations: 250,
            patience: 20,
            max_seconds: 110.0,
            validation: 0.1,
            seed: 1,
        }
    }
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

impl Training {
    /// Checks every option: the one place where a bad one is named.
    pub fn validate(&self) -> Result<(), NeuralError> {
        if self.hidden.is_empty() || self.hidden.contains(&0) {
            return Err(NeuralError::HiddenLayers(self.hidden.clone()));
        }
        let at_least_one = |name, n: usize| OptionError::require(name, n as f64, n > 0, "must be at least 1");
        at_least_one("batch", self.batch)?;
        at_least_one("subsample", self.subsample)?;
        at_least_one("cg_iterations", self.cg_iterations)?;
        OptionError::positive("learning_rate", self.learning_rate)?;
        let v = self.validation;
        OptionError::require("validation", v, v > 0.0 && v < 1.0, "must be in (0, 1)")?;
        // An infinite budget is allowed: no time limit.
        let s = self.max_seconds;
        OptionError::require("max_seconds", s, s > 0.0, "must be positive (infinite: no limit)")?;
        Ok(())
    }

    /// Trains a network on `data`. Deterministic for a seed on one machine, on any number of
    /// threads (Gauss–Newton sums its full batch and its subsample's chunks in a fixed order), unless the time budget cuts it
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

        // Phase 2, Gauss–Newton from Adam's best weights.
        values.copy_from_slice(&best.values);
        let mut full = FullBatch::new(&widths, layout.len, train.len());
        let mut loss = full_batch(&layout, &values, g, &mut full, &set, &train, &mut grad);
        let mut curvature = Curvature::new(&widths, layout.len, self.subsample, &train);
        let mut solver = GaussNewton::new(layout.len, self.cg_iterations);
        let (mut trial, mut trial_grad) = (vec![0.0; layout.len], vec![0.0; layout.len]);
        let (mut iterations, mut stale) = (0, 0);
        while iterations < self.iterations && !out_of_time() {
            iterations += 1;
            curvature.draw(&mut rng, &set, &layout, &values, g);
            let step = solver.step(
                &mut curvature,
                (&layout, g, &set, &train),
                &mut full,
                (&mut values, &mut grad, loss),
                (&mut trial, &mut trial_grad),
            );
            let improved = match step {
                Step::Taken(l) => {
                    loss = l;
                    best.offer(validate(&values, &mut work), epochs + iterations, &values)?
                }
                Step::Rejected => false,
            };
            if improved {
                stale = 0;
            } else {
                stale += 1;
                if stale >= self.patience {
                    break; // early stopping: the held-out error stopped improving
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
