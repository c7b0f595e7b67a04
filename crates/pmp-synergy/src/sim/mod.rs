//! Running a scene: derivative evaluation, integrators, `step` and `run`.
//!
//! The flow is q̇_b = C_b Σ_g Γ_g(t) τ_{b,g}(q, σ(t)) for every body b (Eqs. 11, 18), with each
//! moving target an exact function of its gates' progress σ (block A, see `pmp-field`). τ_{b,g}
//! sums the fields on body b and the couplings between b and another body.
//!
//! * [`Integrator::Adaptive`] (the default) is gate-aware. Between gate events (starts and
//!   deadlines), when the next event is a gate's deadline, it integrates in that gate's
//!   progress s = σ_g* instead of in t: dq/ds = C Σ_g (Γ_g/Γ_g*) τ_g. The deadline, where Γ
//!   diverges, then becomes s → ∞, an ordinary convergence. Elsewhere it integrates in t. Each
//!   step is a ROS34PW2 Rosenbrock W-step (order 3, L-stable, embedded error estimate). Its
//!   Jacobian is the fields' Gauss–Newton stiffness; a W-method keeps its order with such an
//!   approximation. The σ-time flow is stiff: the hand field's
//!   rate K₂|J|² ≈ 100 is set against the target's 1. Bodies of up to 48 DoF factor the dense
//!   W (with the fields' curvature terms). Longer chains whose fields all give their stiffness
//!   as products never form it: when every field also gives it factored (a diagonal plus
//!   low-rank task rows, `Field::add_stiffness_factors`) and C is diagonal, each stage is
//!   solved exactly by the Woodbury identity in O(n·r²); otherwise (fields with products only,
//!   or a dense C) by GMRES on the stiffness products, O(n) per product, which converges in a
//!   few products because H is low-rank plus diagonal.
//! * [`Integrator::Euler`] is the paper's forward Euler. Its gates are saturated so that it
//!   stays stable: Γ_eff = min(Γ, 1/(dt·Λ)), where Λ is the largest eigenvalue of C·H (H the
//!   fields' stiffness), i.e. the fastest rate of the Γ-normalised linearised flow, tracked by
//!   one warm-started power iteration per step on stiffness products: a step is O(n). The targets
//!   follow the saturated progress σ_eff = Σ dt·Γ_eff, so near the deadline Euler stops short
//!   by e^{−(K₁/B)·σ_eff}: that is the paper's scheme, faithfully.
//!
//! What lives where: `eval` (the flow and the fields' stiffness, couplings), `rosenbrock` and
//! `euler` (each integrator with its own workspace), `timeline` (gate events, the independent
//! variable of each segment, changes of goal), `recorder` (samples, dense output, stencils),
//! `report` (limit tracking, the end report), `options` (what a run is asked to do). State that
//! only a `run` needs (its recorder, stop tolerances, budget) is a [`Run`] passed down.

mod euler;
mod eval;
mod options;
mod recorder;
mod report;
mod rosenbrock;
#[cfg(test)]
mod tests;
mod timeline;

use pmp_chain::{Data, OptionError};
use pmp_field::{Pair, State};

pub use options::{Integrator, RunOptions};
pub use timeline::Retiming;

use crate::record::{Record, Sample};
use crate::report::{Report, Stats};
use crate::{Scene, SynergyError};
use euler::EulerWork;
use eval::{BodyWork, Flow};
use recorder::Recorder;
use rosenbrock::RosenbrockWork;
use timeline::{Mode, Scheduled, gate_events};

/// The outcome of [`Simulation::run`].
#[derive(Debug, Clone)]
pub struct Outcome {
    pub record: Record,
    pub report: Report,
}

/// The integrator, with its own workspace.
// One per simulation, matched at every step: kept inline rather than boxed.
#[allow(clippy::large_enum_variant)]
enum Method {
    Euler(EulerWork),
    Adaptive(RosenbrockWork),
}

/// What only a [`Simulation::run`] needs, passed down to the integrators (a control loop's
/// [`Simulation::step`] runs with the empty context).
#[derive(Default)]
struct Run {
    recorder: Option<Recorder>,
    /// With `stop_when_reached`: the (position, orientation) tolerances.
    stop_tolerances: Option<(f64, f64)>,
    /// With `max_evaluations`: (the count at which the run aborts, the budget).
    budget: Option<(usize, usize)>,
}

impl Run {
    /// Records the samples due up to `t` while the posture holds (no recorder: nothing).
    fn hold(&mut self, flow: &mut Flow, t: f64) -> Result<(), SynergyError> {
        match &mut self.recorder {
            Some(recorder) => recorder.hold(flow, self.budget, t),
            None => Ok(()),
        }
    }
}

/// A running gesture: the scene, its state (t, every body's q, every gate's progress σ) and
/// preallocated workspaces. [`step`](Self::step) advances it for a control loop without
/// allocating; [`run`](Self::run) simulates to the end and returns a record and a report.
pub struct Simulation {
    flow: Flow,
    method: Method,
    /// Every gate's start and deadline, sorted.
    events: Vec<f64>,
    /// Changes of goal to apply at their times, in time order.
    scheduled: Vec<Scheduled>,
    /// Γ of every gate at a change of goal (scratch).
    gamma_now: Vec<f64>,
}

impl Simulation {
    /// Prepares `scene` for integration: checks the integrator, sizes every workspace, asks
    /// every field once for its stiffness forms and workspace, and lets it capture its initial
    /// task value (`Field::begin`).
    pub fn new(mut scene: Scene, integrator: Integrator) -> Result<Self, SynergyError> {
        integrator.validate()?;
        let mut y = Vec::new();
        let mut bodies = Vec::new();
        for b in &scene.bodies {
            let n = b.model.dof();
            let mut data = Data::new(&b.model);
            data.update(&b.model, &b.q0).map_err(|e| SynergyError::Body { body: b.name.clone(), source: e })?;
            bodies.push(BodyWork {
                data,
                offset: y.len(),
                dof: n,
                tau: vec![0.0; n],
                tmp: vec![0.0; n],
                jac: nalgebra::Matrix6xX::zeros(n),
                dense: None,
                matrix_free: true,
                worst_violation: 0.0,
            });
            y.extend_from_slice(&b.q0);
        }
        let (mut forms, mut work) = (Vec::new(), Vec::new());
        for binding in &mut scene.bindings {
            let (b, w) = (&scene.bodies[binding.body], &mut bodies[binding.body]);
            let state = State { model: &b.model, data: &w.data, q: &b.q0 };
            binding.field.begin(&state).map_err(|e| SynergyError::Field {
                body: b.name.clone(),
                field: binding.field.name().to_owned(),
                source: e,
            })?;
            let f = binding.field.stiffness_forms();
            w.matrix_free &= f.products();
            forms.push(f);
            work.push(binding.field.make_work(&b.model));
        }
        let mut coupling_work = Vec::new();
        for c in &mut scene.couplings {
            let (ba, bb) = (&scene.bodies[c.a], &scene.bodies[c.b]);
            let pair = Pair {
                a: State { model: &ba.model, data: &bodies[c.a].data, q: &ba.q0 },
                b: State { model: &bb.model, data: &bodies[c.b].data, q: &bb.q0 },
            };
            c.field.begin(&pair).map_err(|e| SynergyError::Field {
                body: format!("{} + {}", ba.name, bb.name),
                field: c.field.name().to_owned(),
                source: e,
            })?;
            let products = c.field.stiffness_forms().products();
            bodies[c.a].matrix_free &= products;
            bodies[c.b].matrix_free &= products;
            coupling_work.push(c.field.make_work(&ba.model, &bb.model));
        }
        // Re-timing a gate replaces its two events: the capacity never grows.
        let mut events = Vec::with_capacity(2 * scene.gates.len());
        gate_events(&scene.gates, &mut events);
        let t = events.first().copied().unwrap_or(0.0).min(0.0);
        let (m, g) = (y.len(), scene.gates.len());
        let mut flow = Flow {
            scene,
            t,
            y,
            f0: vec![0.0; m],
            sigma: vec![0.0; g],
            weights: vec![0.0; g],
            bodies,
            forms,
            work,
            coupling_work,
            stats: Stats::default(),
        };
        let method = match integrator {
            Integrator::Euler { dt } => Method::Euler(EulerWork::new(&mut flow, dt)),
            Integrator::Adaptive { tolerance } => Method::Adaptive(RosenbrockWork::new(&mut flow, tolerance)),
        };
        Ok(Self { flow, method, events, scheduled: Vec::new(), gamma_now: vec![0.0; g] })
    }

    /// Time (s).
    pub fn time(&self) -> f64 {
        self.flow.t
    }

    /// Current posture of body `index`.
    pub fn q(&self, index: usize) -> &[f64] {
        self.flow.bodies[index].of(&self.flow.y)
    }

    /// Each gate's progress σ (exact, or as saturated by Euler).
    pub fn gate_progress(&self) -> &[f64] {
        &self.flow.sigma
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.flow.scene
    }

    /// Counters so far (derivative evaluations, steps…).
    pub fn stats(&self) -> Stats {
        self.flow.stats
    }

    /// The time at which the gesture ends by default: the last gate deadline.
    pub fn default_end(&self) -> Result<f64, SynergyError> {
        self.flow.scene.gates.iter().filter_map(|g| g.end()).reduce(f64::max).ok_or(SynergyError::NoDuration)
    }

    /// Advances the gesture by `dt` seconds (a control-loop tick). Allocation-free.
    pub fn step(&mut self, dt: f64) -> Result<(), SynergyError> {
        OptionError::positive("dt", dt)?;
        self.advance_to(&mut Run::default(), self.flow.t + dt)
    }

    /// Simulates the gesture to its end (covert action) and returns what it did.
    pub fn run(&mut self, options: &RunOptions) -> Result<Outcome, SynergyError> {
        options.validate()?;
        let until = match options.until {
            Some(u) => u,
            None => self.default_end()?,
        };
        let interval = options.record_interval.unwrap_or(f64::INFINITY);
        let first = self.sample_now(None)?;
        let mut run = Run {
            recorder: Some(Recorder::new(&self.flow.scene, first, self.flow.t, interval)),
            stop_tolerances: options
                .stop_when_reached
                .then_some((options.position_tolerance, options.orientation_tolerance)),
            budget: options.max_evaluations.map(|b| (self.flow.stats.evaluations.saturating_add(b), b)),
        };
        let result = self.advance_to(&mut run, until);
        let mut recorder = run.recorder.take().expect("recorder set above");
        result?;
        if recorder.record.samples.last().is_none_or(|s| s.t < self.flow.t) {
            let last = self.sample_now(None)?;
            recorder.record.samples.push(last);
        }
        let converged = match &self.method {
            Method::Euler(_) => true,
            Method::Adaptive(ros) => {
                self.flow.differentiate_path(&self.events, &mut recorder.record.samples, interval)?;
                ros.converged
            }
        };
        let report = self.flow.report(options, converged)?;
        Ok(Outcome { record: recorder.record, report })
    }

    /// A sample of the current state, q̇ being the flow the integrator applies at this time
    /// (Euler's: with its saturated gates).
    fn sample_now(&mut self, budget: Option<(usize, usize)>) -> Result<Sample, SynergyError> {
        match &self.method {
            Method::Euler(euler) => euler.sample(&mut self.flow, budget),
            Method::Adaptive(_) => {
                self.flow.set_clock(Mode::Time, self.flow.t);
                self.flow.sample_current(budget)
            }
        }
    }
}
