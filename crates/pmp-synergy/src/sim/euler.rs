//! The paper's forward Euler, with its gates saturated by the flow's fastest rate.

use pmp_field::{Clock, Pair, Side, State};

use super::Run;
use super::eval::{DenseStiffness, Flow, kinematics_failed};
use super::warp::Clocked;
use crate::{Sample, SynergyError};

/// Power iterations per Euler step. Warm-started from the previous step's vector, whose matrix
/// differs by O(dt), the estimate converges over the first steps and then tracks λmax.
const POWER_ITERATIONS: usize = 1;

/// Euler's workspace: its step and, per body, the saturation rate and its power iteration.
pub(super) struct EulerWork {
    /// The step (s).
    pub(super) dt: f64,
    bodies: Vec<EulerBody>,
}

struct EulerBody {
    /// λmax(C·H), Euler's saturation rate.
    rate: f64,
    power: Vec<f64>,
    power_tmp: Vec<f64>,
}

impl EulerWork {
    /// Sizes the workspace; bodies whose fields do not all offer products get dense buffers
    /// (in `flow`) for their saturation rate.
    pub(super) fn new(flow: &mut Flow, dt: f64) -> Self {
        let mut bodies = Vec::with_capacity(flow.bodies.len());
        for w in &mut flow.bodies {
            if w.matrix_free {
                w.dense = None;
            } else {
                DenseStiffness::fit(&mut w.dense, w.dof);
            }
            bodies.push(EulerBody { rate: 0.0, power: vec![1.0; w.dof], power_tmp: vec![0.0; w.dof] });
        }
        Self { dt, bodies }
    }

    /// One step of `dt` (s), recording a sample when one is due.
    pub(super) fn step(&mut self, flow: &mut Flow, run: &mut Run, dt: f64) -> Result<(), SynergyError> {
        // Γ-normalised stiffness (unit weights) and its largest rate Λ per body.
        flow.weights.iter_mut().for_each(|w| *w = 1.0);
        let y = std::mem::take(&mut flow.y);
        for (body, w) in flow.scene.bodies.iter().zip(flow.bodies.iter_mut()) {
            w.data.update(&body.model, w.of(&y)).map_err(kinematics_failed(flow.t))?;
        }
        self.update_rates(flow, &y);
        self.saturate(flow, flow.t, dt);
        let mut f = std::mem::take(&mut flow.f0);
        let r = flow.eval(run.budget, &y, &mut f);
        flow.y = y;
        r?;
        flow.y.iter_mut().zip(&f).for_each(|(y, d)| *y += dt * d);
        flow.f0 = f;
        for (s, w) in flow.sigma.iter_mut().zip(&flow.weights) {
            *s += dt * w;
        }
        flow.t += dt;
        flow.stats.steps += 1;
        flow.track_limits();
        if run.recorder.as_ref().is_some_and(|rec| flow.t + 1e-12 >= rec.next()) {
            let sample = self.sample(flow, run.budget)?;
            run.recorder.as_mut().expect("checked").push(sample);
        }
        Ok(())
    }

    /// A sample of the current state, q̇ being the flow Euler applies (with its saturated gates).
    pub(super) fn sample(&self, flow: &mut Flow, budget: Option<(usize, usize)>) -> Result<Sample, SynergyError> {
        self.saturate(flow, flow.t, self.dt);
        flow.sample_current(budget)
    }

    /// Euler's saturation rate Λ = λmax(C·H) of every body (unit gate weights, FK current at
    /// `y`): matrix-free in O(n) when every field offers its stiffness as a product, else from
    /// the dense H.
    fn update_rates(&mut self, flow: &mut Flow, y: &[f64]) {
        if flow.bodies.iter().any(|w| !w.matrix_free) {
            flow.stats.stiffness_evaluations += 1;
            flow.dense_stiffness(y);
        }
        let clock = Clock { t: flow.t, sigma: &flow.sigma };
        for (bi, eb) in self.bodies.iter_mut().enumerate() {
            let (left, rest) = flow.bodies.split_at_mut(bi);
            let (w, right) = rest.split_first_mut().expect("body bi exists");
            let other = |k: usize| if k < bi { &left[k] } else { &right[k - bi - 1] };
            let scene = &flow.scene;
            let body = &scene.bodies[bi];
            let (n, q) = (w.dof, w.of(y));
            let (data, dense, tau, matrix_free) = (&w.data, &w.dense, &mut w.tau, w.matrix_free);
            let (work, coupling_work) = (&mut flow.work, &mut flow.coupling_work);
            eb.rate = power_iterations(&mut eb.power, &mut eb.power_tmp, |v, out| {
                if !matrix_free {
                    let ch = &dense.as_ref().expect("a body without products is dense").ch;
                    for (i, o) in out.iter_mut().enumerate() {
                        *o = (0..n).map(|j| ch[i + j * n] * v[j]).sum();
                    }
                    return;
                }
                tau.fill(0.0);
                let state = State { model: &body.model, data, q };
                for (binding, work) in scene.bindings.iter().zip(work.iter_mut()).filter(|(b, _)| b.body == bi) {
                    binding.field.add_stiffness_product(&state, &clock, work, v, tau);
                }
                let couplings = scene.couplings.iter().zip(coupling_work.iter_mut());
                for (c, work) in couplings.filter(|(c, _)| c.a == bi || c.b == bi) {
                    let (side, partner, pi) =
                        if c.a == bi { (Side::A, other(c.b), c.b) } else { (Side::B, other(c.a), c.a) };
                    let partner_state = State { model: &scene.bodies[pi].model, data: &partner.data, q: partner.of(y) };
                    let pair = match side {
                        Side::A => Pair { a: state, b: partner_state },
                        Side::B => Pair { a: partner_state, b: state },
                    };
                    c.field.add_stiffness_product(&pair, &clock, work, side, v, tau);
                }
                body.compliance.apply(tau, out);
            });
        }
    }

    /// Euler's gates: Γ_eff,g(t) = min(Γ_g(t), 1/(dt·Λ_g)), Λ_g the largest rate λmax(C·H) of
    /// the bodies that gate g drives (from the last `update_rates`).
    fn saturate(&self, flow: &mut Flow, t: f64, dt: f64) {
        let scene = &flow.scene;
        for (g, gate) in scene.gates.iter().enumerate() {
            let lambda = scene
                .bindings
                .iter()
                .filter(|b| b.gate == g)
                .map(|b| b.body)
                .map(|b| self.bodies[b].rate)
                // Coupled bodies: λmax of the whole (PSD) stiffness is at most the sum of its
                // diagonal blocks' (‖H_ab‖ ≤ √(λ_a λ_b)).
                .chain(
                    scene
                        .couplings
                        .iter()
                        .filter(|c| c.gate == g)
                        .map(|c| self.bodies[c.a].rate + self.bodies[c.b].rate),
                )
                .fold(0.0_f64, f64::max);
            let gamma = Clocked { gate, warp: &flow.warp }.gamma(t);
            flow.weights[g] = if lambda > 0.0 { gamma.min(1.0 / (dt * lambda)) } else { gamma };
        }
        flow.pace();
    }
}

/// A few warm-started power iterations for λmax(C·H) (C·H has real non-negative eigenvalues:
/// it is similar to C^½ H C^½). `apply(v, out)` sets out = C·H·v.
fn power_iterations(power: &mut [f64], tmp: &mut [f64], mut apply: impl FnMut(&[f64], &mut [f64])) -> f64 {
    let mut rate = 0.0;
    for _ in 0..POWER_ITERATIONS {
        apply(power, tmp);
        let norm = tmp.iter().map(|x| x * x).sum::<f64>().sqrt();
        let prev = power.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm == 0.0 || prev == 0.0 || !norm.is_finite() {
            power.iter_mut().for_each(|x| *x = 1.0);
            return if norm.is_finite() { 0.0 } else { f64::INFINITY };
        }
        rate = norm / prev;
        power.iter_mut().zip(tmp.iter()).for_each(|(p, t)| *p = t / norm);
    }
    rate
}
