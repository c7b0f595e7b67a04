//! Recording a run: samples on a fixed grid that the steps land on, dense output across held
//! postures, and the recorded path's derivative by finite-difference stencils.

use pmp_field::{Clock, State};

use super::eval::{Flow, kinematics_failed};
use super::timeline::{Mode, deadline_horizon};
use super::warp::{Clocked, Warp};
use crate::record::{BodySample, Record, Sample, TaskTrace};
use crate::{Scene, SynergyError};

/// The derivative at point j of five equally spaced samples, times 12·spacing: fourth order
/// (centred for j = 2, one-sided at the ends of a piece).
const STENCILS: [[f64; 5]; 5] = [
    [-25.0, 48.0, -36.0, 16.0, -3.0],
    [-3.0, -10.0, 18.0, -6.0, 1.0],
    [1.0, -8.0, 0.0, 8.0, -1.0],
    [-1.0, 6.0, -18.0, 10.0, 3.0],
    [3.0, -16.0, 36.0, -48.0, 25.0],
];

/// A run's record and its sampling grid.
pub(super) struct Recorder {
    pub(super) interval: f64,
    /// Samples fall at origin + k·interval (computed, never accumulated: no drift).
    origin: f64,
    /// k of the next sample due.
    index: u64,
    pub(super) record: Record,
}

impl Recorder {
    /// A record of `scene` starting with `first`, sampled every `interval` s from `origin`.
    pub(super) fn new(scene: &Scene, first: Sample, origin: f64, interval: f64) -> Self {
        let mut record = Record::new(scene);
        record.samples.push(first);
        Self { interval, origin, index: 1, record }
    }

    /// Time of the next sample due.
    pub(super) fn next(&self) -> f64 {
        self.origin + self.index as f64 * self.interval
    }

    /// Appends the sample due.
    pub(super) fn push(&mut self, sample: Sample) {
        self.record.samples.push(sample);
        self.index += 1;
    }

    /// The independent variable of the next record sample after x, if one is due before the
    /// deadline horizon (samples past it belong to `hold`).
    pub(super) fn next_x(&self, scene: &Scene, warp: &Warp, mode: Mode, x: f64) -> Option<f64> {
        if !self.interval.is_finite() {
            return None;
        }
        let next = self.next();
        let xs = match mode {
            Mode::Time => next,
            Mode::Gate(star) => {
                let gate = Clocked { gate: &scene.gates[star], warp };
                if deadline_horizon(gate).is_some_and(|h| next >= h) {
                    return None;
                }
                gate.sigma(next)
            }
        };
        (xs > x).then_some(xs)
    }

    /// Records samples due in (x_prev, x_new] of the step that went from (y_prev, f_prev) to
    /// the flow's state. Steps land on samples, so a sample is normally x_new itself; cubic
    /// Hermite interpolation of the step covers any other.
    pub(super) fn record_dense(
        &mut self,
        flow: &mut Flow,
        (y_prev, f_prev): (&[f64], &[f64]),
        mode: Mode,
        (xp, xn): (f64, f64),
    ) -> Result<(), SynergyError> {
        let (origin, interval, mut index) = (self.origin, self.interval, self.index);
        let t_new = flow.t;
        // Samples past the deadline horizon belong to `hold` at the deadline.
        let horizon = match mode {
            Mode::Gate(star) => deadline_horizon(flow.clocked(star)).unwrap_or(f64::INFINITY),
            Mode::Time => f64::INFINITY,
        };
        let mut samples = Vec::new();
        loop {
            let next = origin + index as f64 * interval;
            if next > t_new + 1e-12 || next >= horizon {
                break;
            }
            let x = match mode {
                Mode::Time => next,
                Mode::Gate(star) => flow.clocked(star).sigma(next).min(xn),
            };
            let h = xn - xp;
            let u = if h > 0.0 { ((x - xp) / h).clamp(0.0, 1.0) } else { 1.0 };
            let (h00, h10, h01, h11) = (
                (1.0 + 2.0 * u) * (1.0 - u) * (1.0 - u),
                u * (1.0 - u) * (1.0 - u),
                u * u * (3.0 - 2.0 * u),
                u * u * (u - 1.0),
            );
            let (d00, d10, d01, d11) =
                (6.0 * u * u - 6.0 * u, 3.0 * u * u - 4.0 * u + 1.0, 6.0 * u - 6.0 * u * u, 3.0 * u * u - 2.0 * u);
            let mut y = vec![0.0; flow.y.len()];
            for (i, yi) in y.iter_mut().enumerate() {
                let (y0, y1, f0, f1) = (y_prev[i], flow.y[i], f_prev[i], flow.f0[i]);
                *yi = h00 * y0 + h10 * h * f0 + h01 * y1 + h11 * h * f1;
            }
            // q̇ from the interpolant's derivative, dq/dt = dq/dx · dx/dt. (The field evaluated at
            // the interpolated posture would be worse: the stiff field amplifies interpolation
            // errors relative to the small tracking lag.)
            let dxdt = match mode {
                Mode::Time => 1.0,
                Mode::Gate(star) => flow.clocked(star).gamma(next),
            };
            let dy: Vec<f64> = (0..y.len())
                .map(|i| {
                    let (y0, y1, f0, f1) = (y_prev[i], flow.y[i], f_prev[i], flow.f0[i]);
                    let d = if h > 0.0 { (d00 * y0 + d01 * y1) / h + d10 * f0 + d11 * f1 } else { f1 };
                    d * dxdt
                })
                .collect();
            let saved = flow.sigma.clone();
            for (g, gate) in flow.scene.gates.iter().enumerate() {
                flow.sigma[g] = Clocked { gate, warp: &flow.warp }.sigma(next);
            }
            let sample = flow.sample_at(next, &y, &dy);
            flow.sigma = saved;
            samples.push(sample?);
            index += 1;
        }
        self.index = index;
        self.record.samples.extend(samples);
        Ok(())
    }

    /// Records samples due up to `t` while the posture holds (between gestures, or across the
    /// last instant before a deadline reached in σ-time). q̇ is the flow at each sample time: 0
    /// from a gate at its deadline (Γ = 0 there), but fields of other gates still count.
    pub(super) fn hold(&mut self, flow: &mut Flow, budget: Option<(usize, usize)>, t: f64) -> Result<(), SynergyError> {
        let (origin, interval, mut index) = (self.origin, self.interval, self.index);
        let y = flow.y.clone();
        let mut qdot = vec![0.0; y.len()];
        let mut samples = Vec::new();
        loop {
            let next = origin + index as f64 * interval;
            if next > t + 1e-12 {
                break;
            }
            flow.set_clock(Mode::Time, next);
            // A gate within its deadline horizon has finished: the posture holds (its Γ, up to
            // 1e16 an ulp before the deadline, would multiply the integration's residual).
            let gates = flow.scene.gates.len();
            for (g, gate) in flow.scene.gates.iter().enumerate() {
                if deadline_horizon(Clocked { gate, warp: &flow.warp }).is_some_and(|h| next >= h) {
                    flow.weights[g] = 0.0;
                    flow.weights[gates + g] = 0.0;
                }
            }
            flow.record_velocity(budget, &y, &mut qdot)?;
            samples.push(flow.sample_at(next, &y, &qdot)?);
            index += 1;
        }
        flow.set_clock(Mode::Time, t);
        self.index = index;
        self.record.samples.extend(samples);
        Ok(())
    }
}

impl Flow {
    /// q̇ at `y` for a record (clock already set), counted as a record evaluation; zero where a
    /// weight is infinite (exactly at a deadline reached in real time).
    fn record_velocity(
        &mut self,
        budget: Option<(usize, usize)>,
        y: &[f64],
        qdot: &mut [f64],
    ) -> Result<(), SynergyError> {
        qdot.fill(0.0);
        if self.weights.iter().all(|w| w.is_finite()) {
            self.eval(budget, y, qdot)?;
            self.stats.evaluations -= 1;
            self.stats.record_evaluations += 1;
        }
        Ok(())
    }

    /// A sample of the current state, q̇ being the flow at the clock already set (the
    /// integrator's own gate weights).
    pub(super) fn sample_current(&mut self, budget: Option<(usize, usize)>) -> Result<Sample, SynergyError> {
        let (y, t) = (self.y.clone(), self.t);
        let mut qdot = vec![0.0; y.len()];
        self.record_velocity(budget, &y, &mut qdot)?;
        self.sample_at(t, &y, &qdot)
    }

    fn sample_at(&mut self, t: f64, y: &[f64], qdot: &[f64]) -> Result<Sample, SynergyError> {
        let clock = Clock { t, sigma: &self.sigma };
        let mut bodies = Vec::with_capacity(self.bodies.len());
        let mut tasks = Vec::new();
        for (bi, (body, w)) in self.scene.bodies.iter().zip(self.bodies.iter_mut()).enumerate() {
            let q = w.of(y);
            let qd = w.of(qdot);
            w.data.update(&body.model, q).map_err(kinematics_failed(t))?;
            let state = State { model: &body.model, data: &w.data, q };
            for (binding, work) in self.scene.bindings.iter().zip(self.work.iter_mut()).filter(|(b, _)| b.body == bi) {
                w.tmp.fill(0.0);
                let _ = binding.field.add_torques(&state, &clock, work, &mut w.tmp);
                let torque = w.tmp.iter().map(|x| x * x).sum::<f64>().sqrt();
                tasks.push(TaskTrace {
                    task: binding.field.task(&state, &clock),
                    velocity: binding.field.task_velocity(&state, qd),
                    torque_norm: torque,
                });
            }
            bodies.push(BodySample { q: q.to_vec(), qdot: qd.to_vec() });
        }
        let gamma = self.scene.gates.iter().map(|gate| Clocked { gate, warp: &self.warp }.gamma(t)).collect();
        Ok(Sample { t, gamma, sigma: self.sigma.clone(), bodies, tasks })
    }

    /// Replaces the recorded q̇ (and every task velocity) by the derivative of the recorded path:
    /// a five-point, fourth-order stencil on the samples, which are the integrator's own states
    /// (its steps land on them). The flow at a state cannot serve: an integration error δq in a
    /// stiff direction shows in q̇ = f(q) as λ·δq, λ the field's rate (handwriting's hand speed
    /// was off by 1.6 % of its peak at the default tolerance, while the hand path was within
    /// 3.5e-5 m). Samples are cut into pieces at gate `events`, where q̇ may have a kink, and at
    /// breaks in the grid; a piece of fewer than five samples keeps the flow.
    pub(super) fn differentiate_path(
        &mut self,
        events: &[f64],
        samples: &mut [Sample],
        interval: f64,
    ) -> Result<(), SynergyError> {
        if !interval.is_finite() {
            return Ok(());
        }
        let slack = 1e-9 * interval;
        // Where q̇ may jump: a constant gate opening (Γ steps from 0 to its rate), or a deadline
        // no other gate spans (the posture holds after it, and may have been moving up to it).
        // Elsewhere Γ opens and closes smoothly and the stencil may span the event.
        let gates: Vec<Clocked> = self.scene.gates.iter().map(|gate| Clocked { gate, warp: &self.warp }).collect();
        let breaks: Vec<f64> = events
            .iter()
            .copied()
            .filter(|&e| {
                let constant_opens = gates.iter().any(|g| g.end().is_none() && g.start() == e);
                let spanned = gates.iter().any(|g| g.start() < e && g.end().is_none_or(|end| end > e));
                constant_opens || !spanned
            })
            .collect();
        let event_at = |t: f64| breaks.iter().any(|&e| (e - t).abs() <= slack);
        let event_within = |a: f64, b: f64| breaks.iter().any(|&e| e > a + slack && e < b - slack);
        self.differentiate_pieces(samples, interval, event_at, event_within)
    }
    fn differentiate_pieces(
        &mut self,
        samples: &mut [Sample],
        interval: f64,
        event_at: impl Fn(f64) -> bool,
        event_within: impl Fn(f64, f64) -> bool,
    ) -> Result<(), SynergyError> {
        let slack = 1e-9 * interval;
        let mut start = 0;
        while start + 1 < samples.len() {
            // The piece [start, end]: on the grid, no event strictly inside.
            let mut end = start;
            while end + 1 < samples.len() {
                let (a, b) = (samples[end].t, samples[end + 1].t);
                if (b - a - interval).abs() > slack || event_within(a, b) || (end > start && event_at(a)) {
                    break;
                }
                end += 1;
            }
            if end + 1 - start >= 5 {
                for k in start..=end {
                    // Where no gate is open the posture is at rest: the flow's q̇ = 0 is exact
                    // there, and a stencil (one-sided at a gesture's onset) only near it.
                    if samples[k].gamma.iter().all(|&g| g == 0.0) {
                        continue;
                    }
                    let w = k.saturating_sub(2).clamp(start, end - 4);
                    let c = STENCILS[k - w];
                    for b in 0..samples[k].bodies.len() {
                        let qdot: Vec<f64> = (0..samples[k].bodies[b].q.len())
                            .map(|i| {
                                (0..5).map(|j| c[j] * samples[w + j].bodies[b].q[i]).sum::<f64>() / (12.0 * interval)
                            })
                            .collect();
                        samples[k].bodies[b].qdot = qdot;
                    }
                    self.refresh_task_velocities(&mut samples[k])?;
                }
            }
            // A sample at an event ends one piece and starts the next (whose q̇ it keeps).
            start = if end > start && event_at(samples[end].t) { end } else { end + 1 };
        }
        Ok(())
    }

    /// Recomputes a sample's task velocities ẋ = J q̇ from its q and q̇.
    fn refresh_task_velocities(&mut self, sample: &mut Sample) -> Result<(), SynergyError> {
        let mut field = 0;
        for (bi, (body, w)) in self.scene.bodies.iter().zip(self.bodies.iter_mut()).enumerate() {
            let (q, qd) = (&sample.bodies[bi].q, &sample.bodies[bi].qdot);
            w.data.update(&body.model, q).map_err(kinematics_failed(sample.t))?;
            let state = State { model: &body.model, data: &w.data, q };
            for binding in self.scene.bindings.iter().filter(|b| b.body == bi) {
                sample.tasks[field].velocity = binding.field.task_velocity(&state, qd);
                field += 1;
            }
        }
        Ok(())
    }
}
