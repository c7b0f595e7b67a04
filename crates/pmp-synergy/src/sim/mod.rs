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
//! * [`Integrator::Settle`] is for covert gestures, where only the end posture counts: the
//!   same segments, each crossed by linearly implicit Euler steps (I + h·C·H) k = h·f whose size
//!   doubles after every step (ROS34PW2's stage solve with γh = h), one evaluation each, limited
//!   to 0.5 rad and to 0.9 of a joint's room to its limit, and continued past a deadline's
//!   σ-horizon (σ held there) until the posture settles. As h grows a step tends to a
//!   Gauss–Newton step damped by 1/h and the range of motion's stiffness: the flow's
//!   equilibrium in a few steps (9 evaluations on 1024-joint snakes, 78 on the path), not its
//!   path. `pmp-reach` runs it by default.
//!
//! What lives where: `eval` (the flow and the fields' stiffness, couplings), `rosenbrock` and
//! `euler` (each integrator with its own workspace), `timeline` (gate events, the independent
//! variable of each segment, scheduled changes), `recorder` (samples, dense output, stencils),
//! `report` (limit tracking, the end report), `options` (what a run is asked to do). State that
//! only a `run` needs (its recorder, stop tolerances, budget) is a [`Run`] passed down.

mod euler;
mod eval;
mod fit;
mod interrupt;
mod options;
mod recorder;
mod report;
mod rosenbrock;
#[cfg(test)]
mod tests;
mod timeline;
mod warp;

use std::sync::Arc;

use pmp_chain::{Model, OptionError};

pub use interrupt::Interrupt;
pub use options::{Integrator, RunOptions, Timing};
pub use timeline::Retiming;

use crate::record::{Record, Sample};
use crate::report::{Report, Stats};
use crate::{Scene, SynergyError};
use euler::EulerWork;
use eval::{BodyWork, Flow};
use fit::Origin;
use recorder::Recorder;
use rosenbrock::RosenbrockWork;
use timeline::{Mode, Scheduled, gate_events};
use warp::Warp;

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

impl Method {
    /// The workspace of `integrator` for `flow`, in `spare`'s buffers where they fit: body `i`'s
    /// only if `kept[i]` (its kinematics workspace was sized for the same model).
    fn new(flow: &mut Flow, integrator: Integrator, spare: Option<&mut Method>, kept: &[bool]) -> Self {
        let spare = match spare {
            Some(Method::Adaptive(ros)) => Some(ros),
            _ => None,
        };
        match integrator {
            Integrator::Euler { dt } => Method::Euler(EulerWork::new(flow, dt)),
            Integrator::Adaptive { tolerance } => {
                Method::Adaptive(RosenbrockWork::new(flow, tolerance, false, spare, kept))
            }
            Integrator::Settle => Method::Adaptive(RosenbrockWork::new(flow, 1.0, true, spare, kept)),
        }
    }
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
    /// The simulation's [`Interrupt`], polled before every step.
    interrupt: Option<Interrupt>,
}

impl Run {
    /// Records the samples due up to `t` while the posture holds (no recorder: nothing).
    fn hold(&mut self, flow: &mut Flow, t: f64) -> Result<(), SynergyError> {
        match &mut self.recorder {
            Some(recorder) => recorder.hold(flow, self.budget, t),
            None => Ok(()),
        }
    }

    /// [`SynergyError::Interrupted`] at time `t` once the interrupt asks for it.
    fn poll(&self, t: f64) -> Result<(), SynergyError> {
        match &self.interrupt {
            Some(i) if i.requested() => Err(SynergyError::Interrupted { t }),
            _ => Ok(()),
        }
    }
}

/// A running gesture: the scene, its state (t, every body's q, every gate's progress σ) and
/// preallocated workspaces. [`step`](Self::step) advances it for a control loop without
/// allocating; [`run`](Self::run) simulates to the end and returns a record and a report.
pub struct Simulation {
    flow: Flow,
    method: Method,
    integrator: Integrator,
    /// Every gate's start and deadline, sorted.
    events: Vec<f64>,
    /// Changes of goal to apply at their times, in time order.
    scheduled: Vec<Scheduled>,
    /// Γ of every gate at a change of goal (scratch).
    gamma_now: Vec<f64>,
    /// The gesture as built, to run it again re-timed ([`fit`](Self::fit)).
    origin: Origin,
    /// The factor every gate's clock is slowed by (1: as built).
    stretch: f64,
    /// [`fit`](Self::fit) has timed the gesture to its bodies' rate limits.
    fitted: bool,
    /// Polled between the steps of [`run`](Self::run) (not of [`step`](Self::step)).
    interrupt: Option<Interrupt>,
}

impl Simulation {
    /// Prepares `scene` for integration: checks the integrator and the bodies' rate limits,
    /// sizes every workspace, asks every field once for its stiffness forms and workspace, and
    /// lets it capture its initial task value (`Field::begin`).
    pub fn new(scene: Scene, integrator: Integrator) -> Result<Self, SynergyError> {
        Self::build(scene, integrator, Vec::new(), None)
    }

    /// [`new`](Self::new) in this simulation's workspaces: a new gesture, the same as
    /// `Simulation::new(scene, integrator)` bit for bit, that keeps the buffers of every body
    /// whose model (the same `Arc`) sits at the same index as here. Many short gestures on one
    /// robot (covert reaches, retries) then allocate little: at 1024 joints a new simulation
    /// takes ≈ 0.8 MB (two kinematics workspaces, GMRES's basis), which the allocator hands back
    /// to the system and faults in again at the next one.
    pub fn renew(mut self, scene: Scene, integrator: Integrator) -> Result<Self, SynergyError> {
        let spare = self.flow.scene.bodies.into_iter().map(|b| b.model).zip(self.flow.bodies).collect();
        Self::build(scene, integrator, spare, Some(&mut self.method))
    }

    fn build(
        scene: Scene,
        integrator: Integrator,
        spare: Vec<(Arc<Model>, BodyWork)>,
        method: Option<&mut Method>,
    ) -> Result<Self, SynergyError> {
        integrator.validate()?;
        let mut y = Vec::new();
        let mut bodies = Vec::with_capacity(scene.bodies.len());
        let mut kept = Vec::with_capacity(scene.bodies.len());
        let mut spare = spare.into_iter();
        for b in &scene.bodies {
            b.limits.check(&b.model, &b.name)?;
            let old = spare.next().filter(|(model, _)| Arc::ptr_eq(model, &b.model)).map(|(_, w)| w);
            kept.push(old.is_some());
            bodies.push(BodyWork::new(b, y.len(), old)?);
            y.extend_from_slice(&b.q0);
        }
        // Re-timing a gate replaces its two events: the capacity never grows.
        let mut events = Vec::with_capacity(2 * scene.gates.len());
        gate_events(&scene.gates, &Warp::Identity, &mut events);
        let t = events.first().copied().unwrap_or(0.0).min(0.0);
        let (m, g) = (y.len(), scene.gates.len());
        let origin = Origin { t, gates: scene.gates.clone(), scheduled: Vec::new() };
        let mut flow = Flow {
            scene,
            t,
            y,
            f0: vec![0.0; m],
            sigma: vec![0.0; g],
            warp: Warp::Identity,
            weights: vec![0.0; 2 * g],
            s_rate: 1.0,
            ceiling_on: true,
            bodies,
            forms: Vec::new(),
            work: Vec::new(),
            coupling_work: Vec::new(),
            closed: Vec::new(),
            task_gates: Vec::new(),
            stats: Stats::default(),
        };
        flow.start_fields()?;
        let method = Method::new(&mut flow, integrator, method, &kept);
        Ok(Self {
            flow,
            method,
            integrator,
            events,
            scheduled: Vec::new(),
            gamma_now: vec![0.0; g],
            origin,
            stretch: 1.0,
            fitted: false,
            interrupt: None,
        })
    }

    /// Time (s).
    pub fn time(&self) -> f64 {
        self.flow.t
    }

    /// Current posture of body `index`.
    pub fn q(&self, index: usize) -> &[f64] {
        self.flow.bodies[index].of(&self.flow.y)
    }

    /// Moves body `index` to posture `q` between steps (a control loop's feedback: the model
    /// pulled toward the measured robot). The next step starts its flow there.
    pub fn set_q(&mut self, index: usize, q: &[f64]) -> Result<(), SynergyError> {
        let w = self.flow.bodies.get(index).ok_or(SynergyError::UnknownBody(index))?;
        let body = &self.flow.scene.bodies[index];
        body.model.check_configuration(q).map_err(|e| SynergyError::Body { body: body.name.clone(), source: e })?;
        let (offset, dof) = (w.offset, w.dof);
        self.flow.y[offset..offset + dof].copy_from_slice(q);
        Ok(())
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

    /// Every gate's deadline (s), as the gesture runs: re-timed when it keeps rate limits.
    pub fn deadlines(&self) -> Vec<f64> {
        (0..self.flow.scene.gates.len()).filter_map(|g| self.flow.clocked(g).end()).collect()
    }

    /// The instant (s) at which the gesture as it runs reaches instant `as_built` of the gesture
    /// as built (the same, unless re-timed to keep rate limits).
    pub fn time_as_run(&self, as_built: f64) -> f64 {
        self.flow.warp.t(as_built)
    }

    /// The time at which the gesture ends by default: the last gate deadline.
    pub fn default_end(&self) -> Result<f64, SynergyError> {
        (0..self.flow.scene.gates.len())
            .filter_map(|g| self.flow.clocked(g).end())
            .reduce(f64::max)
            .ok_or(SynergyError::NoDuration)
    }

    /// Lets `interrupt` stop every later [`run`](Self::run) (and [`fit`](Self::fit)) between
    /// two steps, with [`SynergyError::Interrupted`]; `None` removes it. A control loop's
    /// [`step`](Self::step) is short and never polls it.
    pub fn set_interrupt(&mut self, interrupt: Option<Interrupt>) {
        self.interrupt = interrupt;
    }

    /// Advances the gesture by `dt` seconds (a control-loop tick). Allocation-free. A scene
    /// whose bodies have rate limits must be [`fit`](Self::fit) first.
    pub fn step(&mut self, dt: f64) -> Result<(), SynergyError> {
        OptionError::positive("dt", dt)?;
        if !self.fitted
            && let Some(b) = self.flow.scene.bodies.iter().find(|b| !b.limits.is_empty())
        {
            return Err(SynergyError::NotFitted { body: b.name.clone() });
        }
        self.advance_to(&mut Run::default(), self.flow.t + dt)
    }

    /// Simulates the gesture to its end and returns what it did. With rate limits on a body
    /// (from its start, as built), the gesture is timed by `options.timing` to keep them: run,
    /// measured every millisecond, and run again with every gate's clock slowed by the factor
    /// the tightest limit needs (the report's `timing`).
    pub fn run(&mut self, options: &RunOptions) -> Result<Outcome, SynergyError> {
        options.validate()?;
        self.flow.ceiling_on = options.speed_ceiling;
        let outcome = self.run_timed(options);
        // `step` always caps.
        self.flow.ceiling_on = true;
        outcome
    }

    fn run_timed(&mut self, options: &RunOptions) -> Result<Outcome, SynergyError> {
        if self.limited() && self.at_origin() {
            return self.run_within_limits(options);
        }
        let mut outcome = self.run_once(options)?;
        if self.limited() {
            // Stepped before: measured as it ran, not re-timed.
            self.measure_limits(&mut outcome, None)?;
        }
        Ok(outcome)
    }

    /// One run from where the gesture stands, as timed now.
    fn run_once(&mut self, options: &RunOptions) -> Result<Outcome, SynergyError> {
        let until = match options.until {
            Some(u) => u,
            None => self.default_end()?,
        };
        let interval = options.record_interval.unwrap_or(f64::INFINITY);
        let keep = options.record || self.limited();
        let first = if keep { Some(self.sample_now(None)?) } else { None };
        let recorder = first.map(|first| Recorder::new(&self.flow.scene, first, self.flow.t, interval));
        let mut run = Run {
            recorder,
            stop_tolerances: options
                .stop_when_reached
                .then_some((options.position_tolerance, options.orientation_tolerance)),
            budget: options.max_evaluations.map(|b| (self.flow.stats.evaluations.saturating_add(b), b)),
            interrupt: self.interrupt.clone(),
        };
        self.advance_to(&mut run, until)?;
        let mut record = match run.recorder.take() {
            Some(recorder) => recorder.record,
            None => Record::new(&self.flow.scene),
        };
        if keep && record.samples.last().is_none_or(|s| s.t < self.flow.t) {
            let last = self.sample_now(None)?;
            record.samples.push(last);
        }
        let converged = match &self.method {
            Method::Euler(_) => true,
            Method::Adaptive(ros) => {
                self.flow.differentiate_path(&self.events, &mut record.samples, interval)?;
                ros.converged
            }
        };
        let report = self.flow.report(options, converged)?;
        Ok(Outcome { record, report })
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
