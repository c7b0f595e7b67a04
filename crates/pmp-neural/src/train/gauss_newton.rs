//! Training's second phase: damped Gauss–Newton steps, each solved matrix-free by
//! preconditioned conjugate gradients on a random subsample ("Hessian-free" optimisation,
//! Martens 2010), with Levenberg–Marquardt damping.
//!
//! Why: the forward model's fit is a least-squares problem whose curvature spans many orders of
//! magnitude. First-order methods and L-BFGS stall near 3 cm RMS on the paper arm's whole
//! workspace; the Gauss–Newton matrix G = (2/(N·m)) Σ Jᵀ J sees that curvature. Forming G for
//! the 7-64-64-3 network's 4 867 weights costs ~3·10¹¹ flop per 10⁴ samples, so G is only ever
//! applied to a vector: J v by the R-operator, then Jᵀ by back-propagation, at about twice the
//! cost of a gradient on the subsample.

// Samples, units and coordinates index several parallel arrays at once: index loops read best.
#![allow(clippy::needless_range_loop)]

use rayon::prelude::*;

use super::passes::{
    Batch, FullBatch, Layout, Normalised, forward, full_batch, gauss_newton_diagonal, gauss_newton_product, part_length,
};
use crate::Activation;
use crate::babble::Random;

/// The curvature's subsample: its samples in chunks, each with its forward pass cached (the
/// conjugate gradients apply G at fixed weights many times) and its partial product. Chunks
/// run in parallel and are summed in chunk order: the same sums on any number of threads.
pub(super) struct Curvature {
    chunks: Vec<Chunk>,
    pool: Vec<usize>,
}

struct Chunk {
    samples: Vec<usize>,
    work: Batch,
    product: Vec<f64>,
}

impl Curvature {
    /// Room for `size` samples drawn from `train`.
    pub(super) fn new(widths: &[usize], parameters: usize, size: usize, train: &[usize]) -> Self {
        let size = size.clamp(1, train.len());
        let len = part_length(size);
        let chunks = (0..size.div_ceil(len))
            .map(|c| {
                let n = len.min(size - c * len);
                Chunk { samples: vec![0; n], work: Batch::new(widths, n), product: vec![0.0; parameters] }
            })
            .collect();
        Self { chunks, pool: train.to_vec() }
    }

    /// Draws a fresh subsample (a partial shuffle of the training samples) and runs its
    /// forward pass at `values`.
    pub(super) fn draw(&mut self, rng: &mut Random, set: &Normalised, layout: &Layout, values: &[f64], g: Activation) {
        let mut next = 0;
        for chunk in &mut self.chunks {
            for s in &mut chunk.samples {
                let pick = next + rng.below(self.pool.len() - next);
                self.pool.swap(next, pick);
                *s = self.pool[next];
                next += 1;
            }
        }
        self.chunks.par_iter_mut().for_each(|c| {
            c.work.load(set, &c.samples);
            forward(layout, values, g, &mut c.work, c.samples.len());
        });
    }

    fn size(&self) -> usize {
        self.chunks.iter().map(|c| c.samples.len()).sum()
    }

    /// out = G v (`diagonal`: out = diag G, v unused), over the subsample.
    fn apply(&mut self, layout: &Layout, values: &[f64], v: &[f64], diagonal: bool, out: &mut [f64]) {
        let total = self.size();
        self.chunks.par_iter_mut().for_each(|c| {
            c.product.fill(0.0);
            let cols = (c.samples.len(), total);
            if diagonal {
                gauss_newton_diagonal(layout, values, &mut c.work, cols, &mut c.product);
            } else {
                gauss_newton_product(layout, values, v, &mut c.work, cols, &mut c.product);
            }
        });
        out.fill(0.0);
        for c in &self.chunks {
            out.iter_mut().zip(&c.product).for_each(|(o, p)| *o += p);
        }
    }
}

/// The state carried between Gauss–Newton steps.
pub(super) struct GaussNewton {
    /// Levenberg–Marquardt damping λ of (G + λI) d = −∇L.
    lambda: f64,
    /// The conjugate gradients each step's linear system gets at most.
    cg_iterations: usize,
    /// The last step: the conjugate gradients start from a fraction of it (Martens 2010 §4.5).
    previous: Vec<f64>,
    /// Conjugate-gradient vectors: residual, preconditioned residual, direction, G·direction,
    /// and the preconditioner's diagonal.
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    gp: Vec<f64>,
    inverse_diagonal: Vec<f64>,
}

/// What one step did.
pub(super) enum Step {
    /// Accepted: the new loss.
    Taken(f64),
    /// No decrease along the solved direction, even shortened: the damping was raised.
    Rejected,
}

/// Damping adapts to how well the quadratic model predicted the loss's change ρ: the
/// classic trust-region thresholds and Martens's factor 3/2.
const DAMPING_FACTOR: f64 = 1.5;

impl GaussNewton {
    /// The damping starts at λ = 1: Adam's weights are far from a Gauss–Newton step's reach
    /// (the first steps are short), and ρ brings it down in about 15 steps; starting at 10⁻³
    /// measured no better (BENCHMARKS.md).
    pub(super) fn new(parameters: usize, cg_iterations: usize) -> Self {
        let zeros = || vec![0.0; parameters];
        Self {
            lambda: 1.0,
            cg_iterations,
            previous: zeros(),
            r: zeros(),
            z: zeros(),
            p: zeros(),
            gp: zeros(),
            inverse_diagonal: zeros(),
        }
    }

    /// One step from `values` (loss `loss`, gradient `grad`); on success `values`, `grad` hold
    /// the new point.
    pub(super) fn step(
        &mut self,
        curvature: &mut Curvature,
        (layout, g, set, train): (&Layout, Activation, &Normalised, &[usize]),
        full: &mut FullBatch,
        (values, grad, loss): (&mut Vec<f64>, &mut Vec<f64>, f64),
        (trial, trial_grad): (&mut Vec<f64>, &mut Vec<f64>),
    ) -> Step {
        // Jacobi preconditioner 1/(diag G + λ).
        curvature.apply(layout, values, &[], true, &mut self.inverse_diagonal);
        let lambda = self.lambda;
        self.inverse_diagonal.iter_mut().for_each(|d| *d = 1.0 / (*d + lambda));

        // Preconditioned CG on (G + λI) x = −∇L, x in `trial` (used as the step until the line
        // search), from 0.95 of the last step.
        let x = &mut *trial;
        x.iter_mut().zip(&self.previous).for_each(|(x, p)| *x = 0.95 * p);
        curvature.apply(layout, values, x, false, &mut self.gp);
        for i in 0..x.len() {
            self.r[i] = -grad[i] - self.gp[i] - lambda * x[i];
            self.z[i] = self.inverse_diagonal[i] * self.r[i];
        }
        self.p.copy_from_slice(&self.z);
        let mut rz = dot(&self.r, &self.z);
        let tolerance = 1e-10 * dot(grad, grad);
        for _ in 0..self.cg_iterations {
            curvature.apply(layout, values, &self.p, false, &mut self.gp);
            self.gp.iter_mut().zip(&self.p).for_each(|(gp, p)| *gp += lambda * p);
            let curvature_along = dot(&self.p, &self.gp);
            if curvature_along <= 0.0 {
                break;
            }
            let alpha = rz / curvature_along;
            for i in 0..x.len() {
                x[i] += alpha * self.p[i];
                self.r[i] -= alpha * self.gp[i];
            }
            if dot(&self.r, &self.r) < tolerance {
                break;
            }
            for i in 0..x.len() {
                self.z[i] = self.inverse_diagonal[i] * self.r[i];
            }
            let rz_next = dot(&self.r, &self.z);
            for i in 0..x.len() {
                self.p[i] = self.z[i] + (rz_next / rz) * self.p[i];
            }
            rz = rz_next;
        }
        // The model's predicted change q(x) = ∇Lᵀx + ½ xᵀG x, with G x = −∇L − r − λx (the CG
        // residual's definition), so no further product is needed.
        let predicted = 0.5 * dot(grad, x) - 0.5 * dot(x, &self.r) - 0.5 * lambda * dot(x, x);
        self.previous.copy_from_slice(x);

        // Backtrack along x until the full-batch loss falls.
        let mut fraction = 1.0;
        let mut accepted = None;
        for _ in 0..8 {
            for i in 0..values.len() {
                trial[i] = values[i] + fraction * self.previous[i];
            }
            let l = full_batch(layout, trial, g, full, set, train, trial_grad);
            if l.is_finite() && l < loss {
                accepted = Some(l);
                break;
            }
            fraction *= 0.5;
        }
        // ρ: the actual over the predicted change, for the full step only.
        let rho = match accepted {
            Some(l) if fraction == 1.0 && predicted < 0.0 => (l - loss) / predicted,
            _ => 0.0,
        };
        if rho < 0.25 {
            self.lambda *= DAMPING_FACTOR;
        } else if rho > 0.75 {
            self.lambda /= DAMPING_FACTOR;
        }
        match accepted {
            Some(l) => {
                std::mem::swap(values, trial);
                std::mem::swap(grad, trial_grad);
                self.previous.iter_mut().for_each(|p| *p *= fraction);
                Step::Taken(l)
            }
            None => {
                self.previous.fill(0.0);
                Step::Rejected
            }
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
