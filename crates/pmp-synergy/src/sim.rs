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
//!   W (with the fields' curvature terms); longer chains solve each stage by GMRES on the
//!   fields' stiffness products (`Field::add_stiffness_product`), O(n) per product and memory,
//!   which converges in a few products because H is low-rank plus diagonal.
//! * [`Integrator::Euler`] is the paper's forward Euler. Its gates are saturated so that it
//!   stays stable: Γ_eff = min(Γ, 1/(dt·Λ)), where Λ is the largest eigenvalue of C·H (H the
//!   fields' stiffness), i.e. the fastest rate of the Γ-normalised linearised flow, tracked by
//!   one warm-started power iteration per step on stiffness products: a step is O(n). The targets
//!   follow the saturated progress σ_eff = Σ dt·Γ_eff, so near the deadline Euler stops short
//!   by e^{−(K₁/B)·σ_eff}: that is the paper's scheme, faithfully.

// Index loops below mirror the matrix formulas they implement (stage tables, C·H, LU blocks).
#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, Matrix6xX};
use pmp_chain::Data;
use pmp_field::{Clock, GateId, Goal, Side, State, TaskKind, TaskSample};

use crate::cluster::{self, Cluster};
use crate::krylov::Gmres;
use crate::record::{BodySample, Record, Sample, TaskTrace};
use crate::report::{BodyReport, Report, Stats, TaskReport};
use crate::scene::{Binding, Body, Coupling};
use crate::woodbury::Woodbury;
use crate::{Compliance, FieldId, Gate, Scene, SynergyError, lu};

/// How a gesture is integrated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// The paper's forward Euler with step `dt` (s) and a saturated Γ (see the module docs).
    Euler { dt: f64 },
    /// Gate-aware linearly implicit extrapolation with error tolerance `tolerance` (rad,
    /// mixed absolute/relative).
    Adaptive { tolerance: f64 },
}

impl Default for Integrator {
    fn default() -> Self {
        Integrator::Adaptive { tolerance: 1e-5 }
    }
}

/// How a change of goal in mid-gesture is timed ([`Simulation::retarget`]). In both, the task's
/// moving target continues from its current value and velocity, so the hand speed does not jump.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Retiming {
    /// The gesture still ends at the deadline of the task's gate.
    KeepDeadline,
    /// The task's gate is re-timed to close `duration` seconds from now, with Γ continuous
    /// ([`Gate::retimed`]). Every field bound to that gate follows the new time course (range
    /// of motion, other tasks sharing it): give a task its own gate to re-time it alone.
    NewGate { duration: f64 },
}

/// A change of goal waiting for its time.
struct Scheduled {
    t: f64,
    field: FieldId,
    goal: Goal,
    timing: Retiming,
}

/// Options of [`Simulation::run`].
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// When to stop (s). Default: the last gate deadline.
    pub until: Option<f64>,
    /// Record a sample every so many seconds (`None`: only the start and the end).
    pub record_interval: Option<f64>,
    /// A position task is reached when its final error is at most this (m).
    pub position_tolerance: f64,
    /// A pose task is reached when its final angle error is at most this (rad).
    pub pose_tolerance: f64,
    /// End each deadline segment of the adaptive integrator as soon as every task is within
    /// its tolerance of its goal; the posture then holds until the deadline. For covert
    /// reaching, where only the final posture matters: the flow's last stretch only refines
    /// what is already reached. Off by default (the gesture runs to its deadline).
    pub stop_when_reached: bool,
    /// Abort with [`SynergyError::EvaluationBudget`] after this many derivative evaluations
    /// (`None`: no limit). A covert gesture caught against a joint limit can spend 10⁴–10⁶
    /// evaluations on rejected steps; a caller with other options (a restart) stops it early.
    pub max_evaluations: Option<usize>,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            until: None,
            record_interval: Some(0.005),
            position_tolerance: 1e-3,
            pose_tolerance: 1e-3,
            stop_when_reached: false,
            max_evaluations: None,
        }
    }
}

/// The outcome of [`Simulation::run`].
#[derive(Debug, Clone)]
pub struct Outcome {
    pub record: Record,
    pub report: Report,
}

/// ROS34PW2 (Rang & Angermann 2005): a 4-stage, order-3, stiffly accurate, L-stable
/// Rosenbrock **W-method** with an embedded order-2 solution. Being a W-method, it keeps its
/// order with any approximation W of the Jacobian: here the fields' Gauss–Newton stiffness,
/// with ∂f/∂x left out. Stages: (I − γhW) kᵢ = h f(x₀ + αᵢh, y₀ + Σⱼ aᵢⱼ kⱼ) + hW Σⱼ gᵢⱼ kⱼ,
/// y₁ = y₀ + Σ bᵢ kᵢ. Its order conditions are checked in a unit test.
// The table is kept as published (17 significant digits), not rounded to f64's shortest form.
#[allow(clippy::excessive_precision)]
mod ros34pw2 {
    pub const GAMMA: f64 = 4.3586652150845900e-1;
    pub const A: [[f64; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [8.7173304301691801e-1, 0.0, 0.0],
        [8.4457060015369423e-1, -1.1299064236484185e-1, 0.0],
        [0.0, 0.0, 1.0],
    ];
    pub const G: [[f64; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [-8.7173304301691801e-1, 0.0, 0.0],
        [-9.0338057013044082e-1, 5.4180672388095326e-2, 0.0],
        [2.4212380706095346e-1, -1.2232505839045147, 5.4526025533510214e-1],
    ];
    pub const B: [f64; 4] = [2.4212380706095346e-1, -1.2232505839045147, 1.5452602553351020, 4.3586652150845900e-1];
    pub const B_EMBEDDED: [f64; 4] = [3.7810903145819369e-1, -9.6042292212423178e-2, 0.5, 2.1793326075422950e-1];
    /// Order of the embedded solution + 1: the step-size exponent is 1/ORDER.
    pub const ORDER: f64 = 3.0;
}

/// In σ-time, the posture has settled when |dq/dσ| is below this (rad per unit of σ).
const CONVERGED_RATE: f64 = 1e-11;
/// A deadline segment ends when the posture has settled, or when every task has (its value
/// moves by less than this per unit of σ: m or rad), whichever comes first.
///
/// Why the tasks and not only the posture: range of motion on a redundant arm pinned near a
/// limit keeps moving the posture along the tasks' null space. That is a slow mode, e^(−λσ)
/// with λ < 1/3, while Γ grows like e^(σ/3), so its real-time speed grows toward the deadline.
/// In the ideal flow (∫Γ = ∞) it would jump by a finite amount in the last instant, which no
/// arm can follow. Once the tasks have converged, the gesture is done.
const TASK_SETTLED_RATE: f64 = 1e-11;
/// …and it ends at the latest this fraction of the gate's duration before the deadline
/// (σ ≈ 39, every target within e^(−39·K₁/B) of its goal). A slow mode that keeps the tasks
/// moving, such as a joint-limit barrier balancing the attractor on the same terminal gate, still
/// moves the posture visibly near the end (6° over Fig. 8's last 2 %, Eq. 11 as written): that is
/// the ideal flow's squeeze of the mode into the last instant, which no horizon removes without
/// a halt. Gating the barrier by a bounded gate does (`pmp::figures::fig8_reach`).
const DEADLINE_HORIZON: f64 = 1e-6;

/// Bodies with more DoF than this solve their implicit stages without forming the n×n matrix
/// when every field offers products: exactly by the Woodbury identity when every field also
/// offers its factored stiffness and C is diagonal (O(n·r²) per step), else by GMRES on
/// stiffness products (O(n) per product). Smaller bodies factor the dense n×n matrix, which
/// there is cheaper and also carries the fields' curvature terms.
const DENSE_MAX_DOF: usize = 48;
/// GMRES: Krylov dimension, restarts and relative residual of the stage solves.
const KRYLOV_DIM: usize = 24;
const KRYLOV_RESTARTS: usize = 4;
const KRYLOV_RTOL: f64 = 1e-10;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Mode {
    /// Independent variable t.
    Time,
    /// Independent variable σ of gate g*.
    Gate(usize),
}

struct BodyWork {
    data: Data,
    offset: usize,
    dof: usize,
    tau: Vec<f64>,
    tmp: Vec<f64>,
    jac: Matrix6xX<f64>,
    h: DMatrix<f64>,
    /// One field's stiffness, before weighting.
    hf: DMatrix<f64>,
    /// λmax(C·H), Euler's saturation rate.
    rate: f64,
    /// C·H, then the LU factors of I + h·C·H.
    ch: Vec<f64>,
    lu: Vec<f64>,
    piv: Vec<usize>,
    power: Vec<f64>,
    power_tmp: Vec<f64>,
    /// Every field on the body applies its stiffness as a product (O(n)): Euler's saturation
    /// rate needs no dense H, and the n×n buffers above stay empty unless the adaptive
    /// integrator needs them.
    matrix_free: bool,
    /// The adaptive integrator's matrix-free stage solver (long chains), else `None`.
    krylov: Option<Box<KrylovBody>>,
    /// The cluster of coupled bodies whose stages it solves with (adaptive, dense bodies).
    cluster: Option<usize>,
    worst_violation: f64,
}

impl BodyWork {
    /// Forms the stiffness densely (H, C·H and the LU of the stage matrix, n×n each) instead of
    /// as products.
    fn use_dense_stiffness(&mut self) {
        let n = self.dof;
        self.krylov = None;
        (self.h, self.hf) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
        (self.ch, self.lu) = (vec![0.0; n * n], vec![0.0; n * n]);
    }
}

/// What a matrix-free stage solve needs: the kinematics where W is taken (the step's start;
/// the stage evaluations overwrite the body's own `Data`), the factored stiffness there (when
/// the fields offer it and C is diagonal), and GMRES for when they do not.
struct KrylovBody {
    woodbury: Option<Woodbury>,
    gmres: Gmres,
    data0: Data,
    q0: Vec<f64>,
    rhs: Vec<f64>,
    product: Vec<f64>,
}

/// out = C·Σ_g w_g H_g·v for one body from its fields' stiffness products at `data` (`tau` is
/// scratch).
#[allow(clippy::too_many_arguments)]
fn stiffness_product(
    body: &Body,
    index: usize,
    bindings: &[Binding],
    weights: &[f64],
    clock: &Clock,
    data: &Data,
    q: &[f64],
    v: &[f64],
    tau: &mut [f64],
    out: &mut [f64],
) {
    tau.fill(0.0);
    let state = State { model: &body.model, data, q };
    for binding in bindings.iter().filter(|b| b.body == index) {
        let weight = weights[binding.gate];
        if weight == 0.0 {
            continue;
        }
        out.fill(0.0);
        binding.field.add_stiffness_product(&state, clock, v, out);
        tau.iter_mut().zip(out.iter()).for_each(|(t, o)| *t += weight * o);
    }
    body.compliance.apply(tau, out);
}

/// The two bodies of a coupling, mutably (they are different: `Scene::add_coupling` checks).
fn pair_mut(works: &mut [BodyWork], a: usize, b: usize) -> (&mut BodyWork, &mut BodyWork) {
    if a < b {
        let (left, right) = works.split_at_mut(b);
        (&mut left[a], &mut right[0])
    } else {
        let (left, right) = works.split_at_mut(a);
        (&mut right[0], &mut left[b])
    }
}

/// Both bodies' states for a coupling at `y` (their FK current).
fn coupling_states<'a>(
    scene: &'a Scene,
    coupling: &Coupling,
    wa: &'a Data,
    wb: &'a Data,
    qa: &'a [f64],
    qb: &'a [f64],
) -> (State<'a>, State<'a>) {
    let (ba, bb) = (&scene.bodies[coupling.a], &scene.bodies[coupling.b]);
    (State { model: &ba.model, data: wa, q: qa }, State { model: &bb.model, data: wb, q: qb })
}

/// τ += w_g × every coupling's torques, for both of its bodies (FK current at `y`; each body's
/// `tmp` is scratch).
fn add_coupling_torques(
    scene: &Scene,
    works: &mut [BodyWork],
    weights: &[f64],
    clock: &Clock,
    y: &[f64],
) -> Result<(), SynergyError> {
    for c in &scene.couplings {
        let weight = weights[c.gate];
        if weight == 0.0 {
            continue;
        }
        let (wa, wb) = pair_mut(works, c.a, c.b);
        let (qa, qb) = (&y[wa.offset..wa.offset + wa.dof], &y[wb.offset..wb.offset + wb.dof]);
        let (sa, sb) = coupling_states(scene, c, &wa.data, &wb.data, qa, qb);
        wa.tmp.fill(0.0);
        wb.tmp.fill(0.0);
        c.field.add_torques(&sa, &sb, clock, &mut wa.tmp, &mut wb.tmp).map_err(|e| SynergyError::Field {
            body: format!("{} + {}", scene.bodies[c.a].name, scene.bodies[c.b].name),
            field: c.field.name().to_owned(),
            source: e,
        })?;
        for w in [wa, wb] {
            w.tau.iter_mut().zip(&w.tmp).for_each(|(t, x)| *t += weight * x);
        }
    }
    Ok(())
}

/// The other body of coupling `c`, seen from body `bi`.
fn partner_index(c: &Coupling, bi: usize) -> usize {
    if c.a == bi { c.b } else { c.a }
}

/// A running gesture: the scene, its state (t, every body's q, every gate's progress σ) and
/// preallocated workspaces. [`step`](Self::step) advances it for a control loop without
/// allocating; [`run`](Self::run) simulates to the end and returns a record and a report.
pub struct Simulation {
    scene: Scene,
    integrator: Integrator,
    t: f64,
    y: Vec<f64>,
    sigma: Vec<f64>,
    weights: Vec<f64>,
    bodies: Vec<BodyWork>,
    clusters: Vec<Cluster>,
    events: Vec<f64>,
    // Adaptive-step buffers.
    f0: Vec<f64>,
    f_prev: Vec<f64>,
    y_prev: Vec<f64>,
    ysub: Vec<f64>,
    fsub: Vec<f64>,
    stages: [Vec<f64>; 4],
    y_new: Vec<f64>,
    /// The clock where the matrix-free bodies' W was taken (gate weights, progress, t).
    weights0: Vec<f64>,
    sigma0: Vec<f64>,
    t0: f64,
    /// The last accepted step size and the mode it was measured in (t or a gate's σ).
    step_guess: Option<(Mode, f64)>,
    stats: Stats,
    recorder: Option<Recorder>,
    /// While a `run` with `stop_when_reached` lasts: its (position, pose) tolerances.
    stop_tolerances: Option<(f64, f64)>,
    /// While a `run` with `max_evaluations` lasts: (the count at which it aborts, the budget).
    budget: Option<(usize, usize)>,
    converged: bool,
    /// Changes of goal to apply at their times, in time order.
    scheduled: Vec<Scheduled>,
    /// Γ of every gate at a change of goal (scratch).
    gamma_now: Vec<f64>,
}

struct Recorder {
    interval: f64,
    /// Samples fall at origin + k·interval (computed, never accumulated: no drift).
    origin: f64,
    /// k of the next sample due.
    index: u64,
    record: Record,
}

impl Recorder {
    /// Time of the next sample due.
    fn next(&self) -> f64 {
        self.origin + self.index as f64 * self.interval
    }
}

impl Simulation {
    /// Prepares `scene` for integration: checks the integrator, sizes every workspace and
    /// lets every field capture its initial task value (`Field::begin`).
    pub fn new(mut scene: Scene, integrator: Integrator) -> Result<Self, SynergyError> {
        match integrator {
            Integrator::Euler { dt } if !(dt.is_finite() && dt > 0.0) => {
                return Err(SynergyError::Integrator(format!("Euler step must be finite and positive, got {dt}")));
            }
            Integrator::Adaptive { tolerance } if !(tolerance.is_finite() && tolerance > 0.0) => {
                return Err(SynergyError::Integrator(format!(
                    "tolerance must be finite and positive, got {tolerance}"
                )));
            }
            _ => {}
        }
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
                jac: Matrix6xX::zeros(n),
                h: DMatrix::zeros(0, 0),
                hf: DMatrix::zeros(0, 0),
                rate: 0.0,
                ch: Vec::new(),
                lu: Vec::new(),
                piv: vec![0; n],
                power: vec![1.0; n],
                power_tmp: vec![0.0; n],
                matrix_free: true,
                krylov: None,
                cluster: None,
                worst_violation: 0.0,
            });
            y.extend_from_slice(&b.q0);
        }
        let sigma0 = vec![0.0; scene.gates.len()];
        for binding in &mut scene.bindings {
            let (b, w) = (&scene.bodies[binding.body], &mut bodies[binding.body]);
            let state = State { model: &b.model, data: &w.data, q: &b.q0 };
            binding.field.begin(&state).map_err(|e| SynergyError::Field {
                body: b.name.clone(),
                field: binding.field.name().to_owned(),
                source: e,
            })?;
            // Probe once whether the field offers its stiffness as a product.
            let clock = Clock { t: 0.0, sigma: &sigma0 };
            w.matrix_free &= binding.field.add_stiffness_product(&state, &clock, &w.power_tmp, &mut w.tmp);
        }
        for c in &mut scene.couplings {
            let (wa, wb) = (&bodies[c.a], &bodies[c.b]);
            let (ba, bb) = (&scene.bodies[c.a], &scene.bodies[c.b]);
            let sa = State { model: &ba.model, data: &wa.data, q: &ba.q0 };
            let sb = State { model: &bb.model, data: &wb.data, q: &bb.q0 };
            c.field.begin(&sa, &sb).map_err(|e| SynergyError::Field {
                body: format!("{} + {}", ba.name, bb.name),
                field: c.field.name().to_owned(),
                source: e,
            })?;
            let clock = Clock { t: 0.0, sigma: &sigma0 };
            let products = [(Side::A, wa), (Side::B, wb)].map(|(side, w)| {
                let (v, mut out) = (vec![0.0; w.dof], vec![0.0; w.dof]);
                c.field.add_stiffness_product(&sa, &sb, &clock, side, &v, &mut out)
            });
            bodies[c.a].matrix_free &= products[0];
            bodies[c.b].matrix_free &= products[1];
        }
        for (w, b) in bodies.iter_mut().zip(&scene.bodies) {
            let n = w.dof;
            let adaptive = matches!(integrator, Integrator::Adaptive { .. });
            if adaptive && w.matrix_free && n > DENSE_MAX_DOF {
                let woodbury = match &b.compliance {
                    Compliance::Identity => Some(Woodbury::new(vec![1.0; n])),
                    Compliance::Diagonal(d) => Some(Woodbury::new(d.clone())),
                    Compliance::Dense(_) => None,
                };
                w.krylov = Some(Box::new(KrylovBody {
                    woodbury,
                    gmres: Gmres::new(n, KRYLOV_DIM.min(n)),
                    data0: Data::new(&b.model),
                    q0: vec![0.0; n],
                    rhs: vec![0.0; n],
                    product: vec![0.0; n],
                }));
            } else if adaptive || !w.matrix_free {
                w.use_dense_stiffness();
            }
            w.tmp.fill(0.0);
        }
        let adaptive = matches!(integrator, Integrator::Adaptive { .. });
        let offsets: Vec<usize> = bodies.iter().map(|w| w.offset).collect();
        let clusters = cluster::clusters(&scene, &offsets, |b| adaptive && bodies[b].krylov.is_none());
        for (ci, c) in clusters.iter().enumerate() {
            for m in &c.members {
                bodies[m.body].cluster = Some(ci);
            }
        }
        // Re-timing a gate replaces its two events: the capacity never grows.
        let mut events = Vec::with_capacity(2 * scene.gates.len());
        gate_events(&scene.gates, &mut events);
        let t = events.first().copied().unwrap_or(0.0).min(0.0);
        let m = y.len();
        let g = scene.gates.len();
        Ok(Self {
            scene,
            integrator,
            t,
            y,
            sigma: vec![0.0; g],
            weights: vec![0.0; g],
            bodies,
            clusters,
            events,
            f0: vec![0.0; m],
            f_prev: vec![0.0; m],
            y_prev: vec![0.0; m],
            ysub: vec![0.0; m],
            fsub: vec![0.0; m],
            stages: std::array::from_fn(|_| vec![0.0; m]),
            y_new: vec![0.0; m],
            weights0: vec![0.0; g],
            sigma0: vec![0.0; g],
            t0: t,
            step_guess: None,
            stats: Stats::default(),
            recorder: None,
            stop_tolerances: None,
            budget: None,
            converged: true,
            scheduled: Vec::new(),
            gamma_now: vec![0.0; g],
        })
    }

    /// Changes the goal of the task served by `field` now (from a control loop, between
    /// [`step`](Self::step)s): its moving target continues from its current value and velocity
    /// toward `goal` ([`Goal::Point`] or [`Goal::Path`] for a position task, [`Goal::Rotation`]
    /// for a pose task), timed by `timing`. The posture and the hand speed are continuous. No
    /// allocation (a [`Goal::Path`] is allocated by the caller).
    ///
    /// Errors: an unknown field, a field without a goal, a goal of the wrong kind or not
    /// finite, a gate that has already closed (the gesture is over: start a new one), a
    /// [`Retiming::NewGate`] duration that is not positive or too long for the gate to slow
    /// down to without a jump in speed ([`GateError::TooLong`](crate::GateError::TooLong)).
    pub fn retarget(&mut self, field: FieldId, goal: Goal, timing: Retiming) -> Result<(), SynergyError> {
        let t = self.t;
        let binding = self.scene.bindings.get(field.0).ok_or(SynergyError::UnknownField(field.0))?;
        let g = binding.gate;
        let fail = |reason: String| SynergyError::Retarget { field: binding.field.name().to_owned(), t, reason };
        let gate = self.scene.gates[g];
        if gate.end().is_some_and(|end| t >= end) {
            return Err(fail(format!("its gate closed at t = {} s: the gesture is over", gate.end().unwrap_or(t))));
        }
        if let Retiming::NewGate { duration } = timing {
            let retimed = gate.retimed(t, duration).map_err(|e| fail(e.to_string()))?;
            self.scene.gates[g] = retimed;
            gate_events(&self.scene.gates, &mut self.events);
        }
        for (gamma, gate) in self.gamma_now.iter_mut().zip(&self.scene.gates) {
            *gamma = gate.gamma(t);
        }
        // σ is the integrator's own (Euler's saturated one included), never recomputed here.
        let clock = Clock { t, sigma: &self.sigma };
        let binding = &mut self.scene.bindings[field.0];
        binding.field.retarget(&clock, &self.gamma_now, GateId(g), &goal).map_err(|e| SynergyError::Field {
            body: self.scene.bodies[binding.body].name.clone(),
            field: binding.field.name().to_owned(),
            source: e,
        })
    }

    /// Changes the goal of `field` at time `t` (≥ now), during a later [`step`](Self::step) or
    /// [`run`](Self::run): the integration stops at `t`, applies [`retarget`](Self::retarget)
    /// and goes on. Scenario events use it. Its errors come from the step or run that reaches
    /// `t`; the field and the time are checked now.
    pub fn schedule(&mut self, t: f64, field: FieldId, goal: Goal, timing: Retiming) -> Result<(), SynergyError> {
        if !(t.is_finite() && t >= self.t) {
            return Err(SynergyError::Integrator(format!(
                "a change of goal must be scheduled at a finite time from now ({} s) on, got {t}",
                self.t
            )));
        }
        if field.0 >= self.scene.bindings.len() {
            return Err(SynergyError::UnknownField(field.0));
        }
        let at = self.scheduled.partition_point(|s| s.t <= t);
        self.scheduled.insert(at, Scheduled { t, field, goal, timing });
        Ok(())
    }

    /// Time (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Current posture of body `index`.
    pub fn q(&self, index: usize) -> &[f64] {
        let w = &self.bodies[index];
        &self.y[w.offset..w.offset + w.dof]
    }

    /// Each gate's progress σ (exact, or as saturated by Euler).
    pub fn gate_progress(&self) -> &[f64] {
        &self.sigma
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Counters so far (derivative evaluations, steps…).
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// The time at which the gesture ends by default: the last gate deadline.
    pub fn default_end(&self) -> Result<f64, SynergyError> {
        self.scene.gates.iter().filter_map(|g| g.end()).reduce(f64::max).ok_or(SynergyError::NoDuration)
    }

    /// Advances the gesture by `dt` seconds (a control-loop tick). Allocation-free.
    pub fn step(&mut self, dt: f64) -> Result<(), SynergyError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SynergyError::Integrator(format!("step must be finite and positive, got {dt}")));
        }
        self.advance_to(self.t + dt)
    }

    /// Simulates the gesture to its end (covert action) and returns what it did.
    pub fn run(&mut self, options: &RunOptions) -> Result<Outcome, SynergyError> {
        let until = match options.until {
            Some(u) if u.is_finite() => u,
            Some(u) => return Err(SynergyError::Integrator(format!("end time must be finite, got {u}"))),
            None => self.default_end()?,
        };
        let interval = match options.record_interval {
            Some(i) if !(i.is_finite() && i > 0.0) => {
                return Err(SynergyError::Integrator(format!("record interval must be positive, got {i}")));
            }
            Some(i) => i,
            None => f64::INFINITY,
        };
        let mut record = Record::new(&self.scene);
        let first = self.sample_current()?;
        record.samples.push(first);
        self.recorder = Some(Recorder { interval, origin: self.t, index: 1, record });
        self.stop_tolerances =
            options.stop_when_reached.then_some((options.position_tolerance, options.pose_tolerance));
        self.budget = options.max_evaluations.map(|b| (self.stats.evaluations.saturating_add(b), b));
        let result = self.advance_to(until);
        (self.stop_tolerances, self.budget) = (None, None);
        let mut recorder = self.recorder.take().expect("recorder set above");
        result?;
        if recorder.record.samples.last().is_none_or(|s| s.t < self.t) {
            let last = self.sample_current()?;
            recorder.record.samples.push(last);
        }
        if matches!(self.integrator, Integrator::Adaptive { .. }) {
            self.differentiate_path(&mut recorder.record.samples, interval)?;
        }
        let report = self.report(options)?;
        Ok(Outcome { record: recorder.record, report })
    }

    // ---------------------------------------------------------------- evaluation

    /// Sets t, σ and the gate weights for `mode` at independent variable `x`.
    fn set_clock(&mut self, mode: Mode, x: f64) {
        match mode {
            Mode::Time => {
                self.t = x;
                for (g, gate) in self.scene.gates.iter().enumerate() {
                    self.sigma[g] = gate.sigma(x);
                    self.weights[g] = gate.gamma(x);
                }
            }
            Mode::Gate(star) => {
                let (t, gamma_star) = self.scene.gates[star].clock_at_sigma(x);
                self.t = t;
                for (g, gate) in self.scene.gates.iter().enumerate() {
                    if g == star {
                        self.sigma[g] = x;
                        self.weights[g] = 1.0;
                    } else {
                        self.sigma[g] = gate.sigma(t);
                        self.weights[g] = gate.gamma(t) / gamma_star;
                    }
                }
            }
        }
    }

    /// out = Σ_g w_g C τ_g at state `y` (clock already set). Also refreshes every body's FK.
    fn eval(&mut self, y: &[f64], out: &mut [f64]) -> Result<(), SynergyError> {
        if let Some((limit, budget)) = self.budget
            && self.stats.evaluations >= limit
        {
            return Err(SynergyError::EvaluationBudget { budget, t: self.t });
        }
        self.stats.evaluations += 1;
        let clock = Clock { t: self.t, sigma: &self.sigma };
        for (bi, (body, w)) in self.scene.bodies.iter().zip(self.bodies.iter_mut()).enumerate() {
            let q = &y[w.offset..w.offset + w.dof];
            w.data
                .update(&body.model, q)
                .map_err(|e| SynergyError::StepFailed { t: clock.t, reason: e.to_string() })?;
            w.tau.fill(0.0);
            for binding in self.scene.bindings.iter().filter(|b| b.body == bi) {
                let weight = self.weights[binding.gate];
                if weight == 0.0 {
                    continue;
                }
                let state = State { model: &body.model, data: &w.data, q };
                let field_error = |e| SynergyError::Field {
                    body: body.name.clone(),
                    field: binding.field.name().to_owned(),
                    source: e,
                };
                // At unit weight (the lead gate in σ-time) a field adds into τ directly.
                if weight == 1.0 {
                    binding.field.add_torques(&state, &clock, &mut w.tau).map_err(field_error)?;
                    continue;
                }
                w.tmp.fill(0.0);
                binding.field.add_torques(&state, &clock, &mut w.tmp).map_err(field_error)?;
                w.tau.iter_mut().zip(&w.tmp).for_each(|(t, x)| *t += weight * x);
            }
        }
        add_coupling_torques(&self.scene, &mut self.bodies, &self.weights, &clock, y)?;
        for (body, w) in self.scene.bodies.iter().zip(&self.bodies) {
            body.compliance.apply(&w.tau, &mut out[w.offset..w.offset + w.dof]);
        }
        if out.iter().any(|x| !x.is_finite()) {
            return Err(SynergyError::StepFailed { t: self.t, reason: "a field produced a non-finite torque".into() });
        }
        Ok(())
    }

    /// Every body's C·H with H = Σ_g w_g H_g at `y` (FK already at `y`, clock set).
    fn eval_stiffness(&mut self, y: &[f64]) {
        self.stats.stiffness_evaluations += 1;
        let clock = Clock { t: self.t, sigma: &self.sigma };
        self.weights0.copy_from_slice(&self.weights);
        self.sigma0.copy_from_slice(&self.sigma);
        self.t0 = self.t;
        for (bi, (body, w)) in self.scene.bodies.iter().zip(self.bodies.iter_mut()).enumerate() {
            let q = &y[w.offset..w.offset + w.dof];
            if let Some(kb) = &mut w.krylov {
                // W is applied later as products at this posture: keep its kinematics, and its
                // factored stiffness when every field offers it.
                kb.data0.copy_from(&w.data);
                kb.q0.copy_from_slice(q);
                if let Some(wb) = &mut kb.woodbury {
                    let state = State { model: &body.model, data: &w.data, q };
                    wb.factors.clear(w.dof);
                    wb.complete = true;
                    for binding in self.scene.bindings.iter().filter(|b| b.body == bi) {
                        let weight = self.weights[binding.gate];
                        if weight == 0.0 {
                            continue;
                        }
                        wb.factors.set_weight(weight);
                        if !binding.field.add_stiffness_factors(&state, &clock, &mut w.jac, &mut wb.factors) {
                            wb.complete = false;
                            break;
                        }
                    }
                }
                continue;
            }
            w.h.as_mut_slice().fill(0.0);
            let state = State { model: &body.model, data: &w.data, q };
            for binding in self.scene.bindings.iter().filter(|b| b.body == bi) {
                let weight = self.weights[binding.gate];
                if weight == 0.0 {
                    continue;
                }
                // Fields add into H: at unit weight (the lead gate in σ-time) directly.
                if weight == 1.0 {
                    binding.field.add_stiffness(&state, &clock, &mut w.jac, &mut w.h);
                    continue;
                }
                w.hf.as_mut_slice().fill(0.0);
                binding.field.add_stiffness(&state, &clock, &mut w.jac, &mut w.hf);
                w.h.as_mut_slice().iter_mut().zip(w.hf.as_slice()).for_each(|(h, f)| *h += weight * f);
            }
        }
        // Couplings add their diagonal blocks (dense bodies only: a matrix-free body's stage
        // solve leaves them out, which a W-method allows).
        for c in &self.scene.couplings {
            let weight = self.weights[c.gate];
            if weight == 0.0 {
                continue;
            }
            let (wa, wb) = pair_mut(&mut self.bodies, c.a, c.b);
            let (qa, qb) = (&y[wa.offset..wa.offset + wa.dof], &y[wb.offset..wb.offset + wb.dof]);
            let (sa, sb) = coupling_states(&self.scene, c, &wa.data, &wb.data, qa, qb);
            let blocks = [
                (Side::A, &mut wa.jac, &mut wa.hf, &mut wa.h, wa.krylov.is_none()),
                (Side::B, &mut wb.jac, &mut wb.hf, &mut wb.h, wb.krylov.is_none()),
            ];
            for (side, jac, hf, h, dense) in blocks {
                if !dense {
                    continue;
                }
                hf.as_mut_slice().fill(0.0);
                c.field.add_stiffness(&sa, &sb, &clock, side, jac, hf);
                h.as_mut_slice().iter_mut().zip(hf.as_slice()).for_each(|(h, f)| *h += weight * f);
            }
        }
        for (body, w) in self.scene.bodies.iter().zip(self.bodies.iter_mut()) {
            if w.krylov.is_some() {
                continue;
            }
            let n = w.dof;
            match &body.compliance {
                Compliance::Identity => w.ch.copy_from_slice(w.h.as_slice()),
                Compliance::Diagonal(d) => {
                    for j in 0..n {
                        for i in 0..n {
                            w.ch[i + j * n] = d[i] * w.h[(i, j)];
                        }
                    }
                }
                Compliance::Dense(c) => {
                    for j in 0..n {
                        for i in 0..n {
                            w.ch[i + j * n] = (0..n).map(|k| c[(i, k)] * w.h[(k, j)]).sum();
                        }
                    }
                }
            }
        }
        self.cluster_stiffness(y);
    }

    /// Every cluster's C·H: its bodies' blocks and the couplings' cross blocks, at `y` (each
    /// body's C·H already formed, clock set).
    fn cluster_stiffness(&mut self, y: &[f64]) {
        let clock = Clock { t: self.t, sigma: &self.sigma };
        for cl in &mut self.clusters {
            let n = cl.n;
            cl.ch.fill(0.0);
            for m in &cl.members {
                let w = &self.bodies[m.body];
                for j in 0..m.dof {
                    for i in 0..m.dof {
                        cl.ch[(m.at + i) + (m.at + j) * n] = w.ch[i + j * m.dof];
                    }
                }
            }
            let mut cross = std::mem::take(&mut cl.cross);
            for (index, block) in &mut cross {
                let c = &self.scene.couplings[*index];
                let weight = self.weights[c.gate];
                if weight == 0.0 {
                    continue;
                }
                block.fill(0.0);
                let (wa, wb) = pair_mut(&mut self.bodies, c.a, c.b);
                let (qa, qb) = (&y[wa.offset..wa.offset + wa.dof], &y[wb.offset..wb.offset + wb.dof]);
                let (sa, sb) = coupling_states(&self.scene, c, &wa.data, &wb.data, qa, qb);
                c.field.add_cross_stiffness(&sa, &sb, &clock, &mut wa.jac, &mut wb.jac, block);
                *block *= weight;
                let (ca, cb) = (&self.scene.bodies[c.a].compliance, &self.scene.bodies[c.b].compliance);
                cl.add_block(c.a, c.b, ca, block, false);
                cl.add_block(c.b, c.a, cb, block, true);
            }
            cl.cross = cross;
        }
    }

    // ---------------------------------------------------------------- adaptive

    /// LU-factors I + γh·C·H (= I − γhW) for every body; false if singular (C·H may have
    /// negative eigenvalues where a field's curvature destabilises: a smaller h avoids it).
    fn factor(&mut self, gamma_h: f64) -> bool {
        for cl in &mut self.clusters {
            let n = cl.n;
            for (l, c) in cl.lu.iter_mut().zip(&cl.ch) {
                *l = gamma_h * c;
            }
            for i in 0..n {
                cl.lu[i + i * n] += 1.0;
            }
            if !lu::factor(&mut cl.lu, n, &mut cl.piv) {
                return false;
            }
        }
        for kb in self.bodies.iter_mut().filter_map(|w| w.krylov.as_mut()) {
            if let Some(wb) = kb.woodbury.as_mut().filter(|wb| wb.complete) {
                // Where it cannot factor, this step's stages fall back to GMRES.
                wb.complete = wb.factor(gamma_h);
            }
        }
        for w in self.bodies.iter_mut().filter(|w| w.krylov.is_none() && w.cluster.is_none()) {
            let n = w.dof;
            for (l, c) in w.lu.iter_mut().zip(&w.ch) {
                *l = gamma_h * c;
            }
            for i in 0..n {
                w.lu[i + i * n] += 1.0;
            }
            if !lu::factor(&mut w.lu, n, &mut w.piv) {
                return false;
            }
        }
        true
    }

    /// One ROS34PW2 step of size `h` from (x0, y); f0 = f(x0, y) and C·H at x0 are current.
    /// Leaves y₁ in `y_new` and returns the scaled error estimate.
    fn rosenbrock_step(&mut self, mode: Mode, x0: f64, h: f64, tol: f64) -> Result<f64, SynergyError> {
        use ros34pw2::*;
        if !self.factor(GAMMA * h) {
            return Ok(f64::INFINITY);
        }
        let mut ysub = std::mem::take(&mut self.ysub);
        let mut fsub = std::mem::take(&mut self.fsub);
        let mut result = Ok(());
        // False once a matrix-free stage solve fails to converge.
        let mut stages_solved = true;
        for i in 0..4 {
            // Stage input y₀ + Σ aᵢⱼ kⱼ and its derivative.
            if i == 0 {
                fsub.copy_from_slice(&self.f0);
            } else {
                ysub.copy_from_slice(&self.y);
                for j in 0..i {
                    let a = A[i][j];
                    if a != 0.0 {
                        ysub.iter_mut().zip(&self.stages[j]).for_each(|(y, k)| *y += a * k);
                    }
                }
                let alpha: f64 = A[i].iter().sum();
                self.set_clock(mode, x0 + alpha * h);
                result = self.eval(&ysub, &mut fsub);
                if result.is_err() {
                    break;
                }
            }
            // rhs = h f − h·C·H·(Σ gᵢⱼ kⱼ)   (W = −C·H), then solve (I + γh·C·H) kᵢ = rhs.
            ysub.iter_mut().for_each(|v| *v = 0.0);
            for j in 0..i {
                let g = G[i][j];
                if g != 0.0 {
                    ysub.iter_mut().zip(&self.stages[j]).for_each(|(s, k)| *s += g * k);
                }
            }
            let mut k = std::mem::take(&mut self.stages[i]);
            let clock0 = Clock { t: self.t0, sigma: &self.sigma0 };
            for (bi, (body, w)) in self.scene.bodies.iter().zip(self.bodies.iter_mut()).enumerate() {
                let (o, n) = (w.offset, w.dof);
                if w.cluster.is_some() {
                    continue; // solved with its cluster below
                }
                let Some(kb) = &mut w.krylov else {
                    for r in 0..n {
                        let chg: f64 = (0..n).map(|c| w.ch[r + c * n] * ysub[o + c]).sum();
                        k[o + r] = h * (fsub[o + r] - chg);
                    }
                    lu::solve(&w.lu, n, &w.piv, &mut k[o..o + n]);
                    continue;
                };
                let KrylovBody { woodbury, gmres, data0, q0, rhs, product } = &mut **kb;
                if let Some(wb) = woodbury.as_mut().filter(|wb| wb.complete) {
                    wb.product(&ysub[o..o + n], product);
                    let k = &mut k[o..o + n];
                    for r in 0..n {
                        k[r] = h * (fsub[o + r] - product[r]);
                    }
                    wb.solve(k);
                    continue;
                }
                let mut apply = |v: &[f64], out: &mut [f64]| {
                    let w0 = &self.weights0;
                    let bindings = &self.scene.bindings;
                    stiffness_product(body, bi, bindings, w0, &clock0, data0, q0, v, &mut w.tmp, out);
                };
                apply(&ysub[o..o + n], product);
                for r in 0..n {
                    rhs[r] = h * (fsub[o + r] - product[r]);
                }
                let gh = GAMMA * h;
                let solved = gmres.solve(rhs, &mut k[o..o + n], KRYLOV_RTOL, KRYLOV_RESTARTS, |v, out| {
                    apply(v, out);
                    out.iter_mut().zip(v).for_each(|(o, v)| *o = v + gh * *o);
                });
                if solved.is_none() {
                    stages_solved = false;
                    break;
                }
            }
            for cl in &mut self.clusters {
                let n = cl.n;
                for m in &cl.members {
                    cl.g[m.at..m.at + m.dof].copy_from_slice(&ysub[m.offset..m.offset + m.dof]);
                }
                for m in &cl.members {
                    for r in 0..m.dof {
                        let row = m.at + r;
                        let chg: f64 = (0..n).map(|c| cl.ch[row + c * n] * cl.g[c]).sum();
                        cl.rhs[row] = h * (fsub[m.offset + r] - chg);
                    }
                }
                lu::solve(&cl.lu, n, &cl.piv, &mut cl.rhs);
                for m in &cl.members {
                    k[m.offset..m.offset + m.dof].copy_from_slice(&cl.rhs[m.at..m.at + m.dof]);
                }
            }
            self.stages[i] = k;
            if !stages_solved {
                break;
            }
        }
        self.ysub = ysub;
        self.fsub = fsub;
        result?;
        if !stages_solved {
            // Treated like a singular W: the step is rejected and retried smaller.
            return Ok(f64::INFINITY);
        }
        // Root-mean-square of the scaled local error estimates (Hairer & Wanner's norm).
        let mut sum = 0.0_f64;
        for (idx, y) in self.y_new.iter_mut().enumerate() {
            let y0 = self.y[idx];
            let (mut high, mut low) = (y0, y0);
            for i in 0..4 {
                high += B[i] * self.stages[i][idx];
                low += B_EMBEDDED[i] * self.stages[i][idx];
            }
            *y = high;
            sum += ((high - low) / (tol * (1.0 + y0.abs()))).powi(2);
        }
        let mut err = (sum / self.y_new.len().max(1) as f64).sqrt();
        if self.y_new.iter().any(|v| !v.is_finite()) {
            err = f64::INFINITY;
        }
        Ok(err)
    }

    /// Whether every task's value has stopped moving: |dx/dx_clock| < TASK_SETTLED_RATE with
    /// the kinematics and f0 of the current state (no allocation). A scene whose fields serve
    /// no task (range of motion alone, a coupling) has no task to judge by: only its posture
    /// settles.
    fn tasks_settled(&self) -> bool {
        let mut tasks = 0;
        let settled = self.scene.bindings.iter().all(|binding| {
            let (body, w) = (&self.scene.bodies[binding.body], &self.bodies[binding.body]);
            let q = &self.y[w.offset..w.offset + w.dof];
            let qdot = &self.f0[w.offset..w.offset + w.dof];
            let state = State { model: &body.model, data: &w.data, q };
            let velocity = binding.field.task_velocity(&state, qdot);
            tasks += usize::from(velocity.is_some());
            velocity.is_none_or(|v| v.norm() < TASK_SETTLED_RATE)
        });
        settled && tasks > 0
    }

    /// With `stop_when_reached`: whether every task is within its tolerance of its goal (the
    /// kinematics of the current state are current). Always false without it.
    fn tasks_reached(&self) -> bool {
        let Some((position, pose)) = self.stop_tolerances else { return false };
        let clock = Clock { t: self.t, sigma: &self.sigma };
        self.scene.bindings.iter().all(|binding| {
            let (body, w) = (&self.scene.bodies[binding.body], &self.bodies[binding.body]);
            let state = State { model: &body.model, data: &w.data, q: &self.y[w.offset..w.offset + w.dof] };
            binding
                .field
                .task(&state, &clock)
                .is_none_or(|task| task.error <= if task.kind == TaskKind::Pose { pose } else { position })
        })
    }

    /// Sets the clock at x and refreshes what every step starts from: f0 = f(x, y) and C·H.
    fn refresh_at(&mut self, mode: Mode, x: f64) -> Result<(), SynergyError> {
        self.set_clock(mode, x);
        let y = std::mem::take(&mut self.y);
        let mut f0 = std::mem::take(&mut self.f0);
        let result = self.eval(&y, &mut f0);
        if result.is_ok() {
            self.eval_stiffness(&y);
        }
        (self.y, self.f0) = (y, f0);
        result
    }

    /// Integrates in `mode` from x0 to x1 from the current state. `deadline`: x1 is a gate's
    /// deadline horizon, and the segment may end earlier once the posture has settled.
    fn integrate_segment(
        &mut self,
        mode: Mode,
        x0: f64,
        x1: f64,
        deadline: bool,
        tol: f64,
    ) -> Result<(), SynergyError> {
        let mut x = x0;
        self.refresh_at(mode, x)?;
        let mut h = match self.step_guess {
            Some((m, h)) if m == mode => h,
            _ => match mode {
                Mode::Time => 1e-3,
                Mode::Gate(_) => 1e-2,
            },
        };
        let mut rejections = 0;
        let settled = |f0: &[f64]| f0.iter().fold(0.0_f64, |m, v| m.max(v.abs())) < CONVERGED_RATE;
        loop {
            if x >= x1
                || (deadline && x - x0 > 1.0 && (settled(&self.f0) || self.tasks_settled()))
                || (deadline && self.tasks_reached())
            {
                break;
            }
            // While recording, a step that would pass a sample ends on it instead, so that every
            // sample is a state of the integrator and its q̇ the flow there. Interpolating inside
            // a step cannot give the speed: the stiff flow's fast modes, which an L-stable step
            // jumps, bend the solution within the step (handwriting's recorded hand speed was off
            // by 1.4 % of its peak with cubic Hermite, at the default tolerance). The step-size
            // controller keeps its untruncated proposal. Covert runs keep their full steps.
            let landing = self.next_sample_x(mode, x).filter(|&xs| xs < x + h && xs < x1);
            let last = landing.is_none() && x1.is_finite() && h >= x1 - x;
            let hh = match landing {
                Some(xs) => xs - x,
                None if last => x1 - x,
                None => h,
            };
            if hh.is_nan() || hh <= 0.0 {
                return Err(SynergyError::StepFailed { t: self.t, reason: format!("non-positive step {hh:e}") });
            }
            let err = self.rosenbrock_step(mode, x, hh, tol)?;
            if err <= 1.0 {
                self.stats.steps += 1;
                self.y_prev.copy_from_slice(&self.y);
                self.f_prev.copy_from_slice(&self.f0);
                let (xp, xn) = (x, if last { x1 } else { landing.unwrap_or(x + hh) });
                self.y.copy_from_slice(&self.y_new);
                x = xn;
                self.refresh_at(mode, x)?;
                self.track_limits();
                self.record_dense(mode, xp, xn)?;
                rejections = 0;
            } else {
                self.stats.rejected += 1;
                rejections += 1;
                if rejections > 50 || hh < 1e-14 * (1.0 + x.abs()) {
                    return Err(SynergyError::StepFailed {
                        t: self.t,
                        reason: format!("step size underflow (error {err:e})"),
                    });
                }
            }
            let factor = if err == 0.0 { 4.0 } else { (0.9 * err.powf(-1.0 / ros34pw2::ORDER)).clamp(0.2, 4.0) };
            // A step truncated to land on x1 keeps the larger untruncated proposal, but must not
            // grow it: in a control loop every step is truncated, and ×4 per tick would diverge.
            h = if (last || landing.is_some()) && err <= 1.0 { h.max(hh * factor) } else { hh * factor };
        }
        self.step_guess = Some((mode, h));
        if deadline {
            self.converged &= settled(&self.f0);
        }
        Ok(())
    }

    /// Advances to time `until`, applying the changes of goal scheduled on the way.
    fn advance_to(&mut self, until: f64) -> Result<(), SynergyError> {
        while self.scheduled.first().is_some_and(|s| s.t <= until) {
            let next = self.scheduled.remove(0);
            if next.t > self.t {
                self.advance_through_gates(next.t)?;
            }
            self.retarget(next.field, next.goal, next.timing)?;
        }
        self.advance_through_gates(until)
    }

    /// Advances to time `until` through the gate events.
    fn advance_through_gates(&mut self, until: f64) -> Result<(), SynergyError> {
        match self.integrator {
            Integrator::Euler { dt } => {
                // Count the steps instead of accumulating t (1e4 additions of 1e-4 fall short
                // of 1 and would add a spurious tiny step).
                let start = self.t;
                let steps = ((until - start) / dt * (1.0 - 1e-12)).ceil().max(0.0) as usize;
                for k in 0..steps {
                    let h = (start + (k + 1) as f64 * dt).min(until) - self.t;
                    self.euler_step(h)?;
                }
                Ok(())
            }
            Integrator::Adaptive { tolerance } => {
                while self.t < until {
                    let t = self.t;
                    let next = self.events.iter().copied().find(|&e| e > t).unwrap_or(f64::INFINITY);
                    let seg_end = next.min(until);
                    let open = |gate: usize| {
                        let g = &self.scene.gates[gate];
                        g.start() <= t && g.end().is_none_or(|e| e > t)
                    };
                    let moving = self.scene.bindings.iter().any(|b| open(b.gate))
                        || self.scene.couplings.iter().any(|c| open(c.gate));
                    if !moving {
                        if seg_end == f64::INFINITY {
                            self.t = until;
                            break;
                        }
                        self.set_clock(Mode::Time, seg_end);
                        self.record_hold(seg_end)?;
                        continue;
                    }
                    // The gate whose deadline ends this segment, if it may serve as the clock:
                    // Γ_g/Γ_g* must stay bounded on the segment.
                    let lead = self.scene.gates.iter().position(|g| g.end() == Some(next) && g.start() <= t);
                    let clock_ok = lead.is_some_and(|star| {
                        let gs = self.scene.gates[star];
                        gs.gamma(t) > 0.0
                            || self.scene.gates.iter().all(|g| {
                                // A constant gate already open weighs Γ/Γ* → ∞ while Γ* rises
                                // from 0 (0/0 at the start itself).
                                let constant_open = g.end().is_none() && g.start() <= t;
                                !constant_open && (g.gamma(t) == 0.0 || g.start() >= gs.start())
                            })
                    });
                    match lead {
                        Some(star) if clock_ok => {
                            let gs = self.scene.gates[star];
                            let s0 = gs.sigma(t);
                            let deadline = seg_end >= next;
                            let s1 = if deadline {
                                let end = deadline_horizon(&gs).unwrap_or(next);
                                gs.sigma(end).max(s0)
                            } else {
                                gs.sigma(seg_end)
                            };
                            self.integrate_segment(Mode::Gate(star), s0, s1, deadline, tolerance)?;
                            if deadline {
                                self.set_clock(Mode::Time, next);
                                self.record_hold(next)?;
                            } else {
                                // t(σ(seg_end)) may round one ulp short of seg_end: pin it, or
                                // the loop would restart an empty segment forever.
                                self.set_clock(Mode::Time, seg_end);
                            }
                        }
                        Some(_) => {
                            let mid = 0.5 * (t + next);
                            self.integrate_segment(Mode::Time, t, mid.min(until), false, tolerance)?;
                        }
                        None => {
                            let end = if seg_end.is_finite() { seg_end } else { until };
                            self.integrate_segment(Mode::Time, t, end, false, tolerance)?;
                        }
                    }
                }
                Ok(())
            }
        }
    }

    // ---------------------------------------------------------------- Euler

    fn euler_step(&mut self, dt: f64) -> Result<(), SynergyError> {
        // Γ-normalised stiffness (unit weights) and its largest rate Λ per body.
        self.weights.iter_mut().for_each(|w| *w = 1.0);
        let y = std::mem::take(&mut self.y);
        for (body, w) in self.scene.bodies.iter().zip(self.bodies.iter_mut()) {
            w.data
                .update(&body.model, &y[w.offset..w.offset + w.dof])
                .map_err(|e| SynergyError::StepFailed { t: self.t, reason: e.to_string() })?;
        }
        self.update_rates(&y);
        self.set_saturated_weights(self.t, dt);
        let mut f = std::mem::take(&mut self.f0);
        let r = self.eval(&y, &mut f);
        self.y = y;
        r?;
        self.y.iter_mut().zip(&f).for_each(|(y, d)| *y += dt * d);
        self.f0 = f;
        for (s, w) in self.sigma.iter_mut().zip(&self.weights) {
            *s += dt * w;
        }
        self.t += dt;
        self.stats.steps += 1;
        self.track_limits();
        if let Some(rec) = &self.recorder
            && self.t + 1e-12 >= rec.next()
        {
            let sample = self.sample_current()?;
            let rec = self.recorder.as_mut().expect("checked");
            rec.record.samples.push(sample);
            rec.index += 1;
        }
        Ok(())
    }

    /// Euler's saturation rate Λ = λmax(C·H) of every body (unit gate weights, FK current at
    /// `y`): matrix-free in O(n) when every field offers its stiffness as a product, else from
    /// the dense H.
    fn update_rates(&mut self, y: &[f64]) {
        if self.bodies.iter().any(|w| !w.matrix_free) {
            self.eval_stiffness(y);
        }
        let clock = Clock { t: self.t, sigma: &self.sigma };
        for bi in 0..self.bodies.len() {
            let (left, rest) = self.bodies.split_at_mut(bi);
            let (w, right) = rest.split_first_mut().expect("body bi exists");
            let other = |k: usize| if k < bi { &left[k] } else { &right[k - bi - 1] };
            let body = &self.scene.bodies[bi];
            let (n, q) = (w.dof, &y[w.offset..w.offset + w.dof]);
            let (data, ch, tau) = (&w.data, &w.ch, &mut w.tau);
            let bindings = &self.scene.bindings;
            let scene = &self.scene;
            w.rate = power_iterations(&mut w.power, &mut w.power_tmp, |v, out| {
                if !w.matrix_free {
                    for (i, o) in out.iter_mut().enumerate() {
                        *o = (0..n).map(|j| ch[i + j * n] * v[j]).sum();
                    }
                    return;
                }
                tau.fill(0.0);
                let state = State { model: &body.model, data, q };
                for binding in bindings.iter().filter(|b| b.body == bi) {
                    binding.field.add_stiffness_product(&state, &clock, v, tau);
                }
                for c in scene.couplings.iter().filter(|c| c.a == bi || c.b == bi) {
                    let (side, partner) = if c.a == bi { (Side::A, other(c.b)) } else { (Side::B, other(c.a)) };
                    let partner_state = State {
                        model: &scene.bodies[partner_index(c, bi)].model,
                        data: &partner.data,
                        q: &y[partner.offset..partner.offset + partner.dof],
                    };
                    let (sa, sb) = match side {
                        Side::A => (state, partner_state),
                        Side::B => (partner_state, state),
                    };
                    c.field.add_stiffness_product(&sa, &sb, &clock, side, v, tau);
                }
                body.compliance.apply(tau, out);
            });
        }
    }

    // ---------------------------------------------------------------- records

    fn track_limits(&mut self) {
        for (body, w) in self.scene.bodies.iter().zip(self.bodies.iter_mut()) {
            let q = &self.y[w.offset..w.offset + w.dof];
            for (v, x) in body.model.variables().iter().zip(q) {
                if let Some(l) = v.limits {
                    w.worst_violation = w.worst_violation.max(-l.margin(*x));
                }
            }
        }
    }

    /// Euler's gates: Γ_eff,g(t) = min(Γ_g(t), 1/(dt·Λ_g)), Λ_g the largest rate λmax(C·H) of
    /// the bodies that gate g drives (from the last `update_rates`).
    fn set_saturated_weights(&mut self, t: f64, dt: f64) {
        for (g, gate) in self.scene.gates.iter().enumerate() {
            let lambda = self
                .scene
                .bindings
                .iter()
                .filter(|b| b.gate == g)
                .map(|b| b.body)
                .map(|b| self.bodies[b].rate)
                // Coupled bodies: λmax of the whole (PSD) stiffness is at most the sum of its
                // diagonal blocks' (‖H_ab‖ ≤ √(λ_a λ_b)).
                .chain(
                    self.scene
                        .couplings
                        .iter()
                        .filter(|c| c.gate == g)
                        .map(|c| self.bodies[c.a].rate + self.bodies[c.b].rate),
                )
                .fold(0.0_f64, f64::max);
            let gamma = gate.gamma(t);
            self.weights[g] = if lambda > 0.0 { gamma.min(1.0 / (dt * lambda)) } else { gamma };
        }
    }

    /// q̇ at `y` for a record (clock already set), counted as a record evaluation; zero where a
    /// weight is infinite (exactly at a deadline reached in real time).
    fn record_velocity(&mut self, y: &[f64], qdot: &mut [f64]) -> Result<(), SynergyError> {
        qdot.fill(0.0);
        if self.weights.iter().all(|w| w.is_finite()) {
            self.eval(y, qdot)?;
            self.stats.evaluations -= 1;
            self.stats.record_evaluations += 1;
        }
        Ok(())
    }

    /// A sample of the current state, q̇ being the flow the integrator applies at this time
    /// (Euler's: with its saturated gates).
    fn sample_current(&mut self) -> Result<Sample, SynergyError> {
        let (y, t) = (self.y.clone(), self.t);
        match self.integrator {
            Integrator::Euler { dt } => self.set_saturated_weights(t, dt),
            Integrator::Adaptive { .. } => self.set_clock(Mode::Time, t),
        }
        let mut qdot = vec![0.0; y.len()];
        self.record_velocity(&y, &mut qdot)?;
        self.sample_at(t, &y, &qdot)
    }

    fn sample_at(&mut self, t: f64, y: &[f64], qdot: &[f64]) -> Result<Sample, SynergyError> {
        let clock = Clock { t, sigma: &self.sigma };
        let mut bodies = Vec::with_capacity(self.bodies.len());
        let mut tasks = Vec::new();
        for (bi, (body, w)) in self.scene.bodies.iter().zip(self.bodies.iter_mut()).enumerate() {
            let q = &y[w.offset..w.offset + w.dof];
            let qd = &qdot[w.offset..w.offset + w.dof];
            w.data.update(&body.model, q).map_err(|e| SynergyError::StepFailed { t, reason: e.to_string() })?;
            let state = State { model: &body.model, data: &w.data, q };
            for binding in self.scene.bindings.iter().filter(|b| b.body == bi) {
                w.tmp.fill(0.0);
                let _ = binding.field.add_torques(&state, &clock, &mut w.tmp);
                let torque = w.tmp.iter().map(|x| x * x).sum::<f64>().sqrt();
                tasks.push(TaskTrace {
                    task: binding.field.task(&state, &clock),
                    velocity: binding.field.task_velocity(&state, qd),
                    torque_norm: torque,
                });
            }
            bodies.push(BodySample { q: q.to_vec(), qdot: qd.to_vec() });
        }
        let gamma = self.scene.gates.iter().map(|g| g.gamma(t)).collect();
        Ok(Sample { t, gamma, sigma: self.sigma.clone(), bodies, tasks })
    }

    /// Replaces the recorded q̇ (and every task velocity) by the derivative of the recorded path:
    /// a five-point, fourth-order stencil on the samples, which are the integrator's own states
    /// (its steps land on them). The flow at a state cannot serve: an integration error δq in a
    /// stiff direction shows in q̇ = f(q) as λ·δq, λ the field's rate (handwriting's hand speed
    /// was off by 1.6 % of its peak at the default tolerance, while the hand path was within
    /// 3.5e-5 m). Samples are cut into pieces at gate events, where q̇ may have a kink, and at
    /// breaks in the grid; a piece of fewer than five samples keeps the flow.
    fn differentiate_path(&mut self, samples: &mut [Sample], interval: f64) -> Result<(), SynergyError> {
        if !interval.is_finite() {
            return Ok(());
        }
        let slack = 1e-9 * interval;
        // Where q̇ may jump: a constant gate opening (Γ steps from 0 to its rate), or a deadline
        // no other gate spans (the posture holds after it, and may have been moving up to it).
        // Elsewhere Γ opens and closes smoothly and the stencil may span the event.
        let gates = &self.scene.gates;
        let breaks: Vec<f64> = self
            .events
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
            w.data
                .update(&body.model, q)
                .map_err(|e| SynergyError::StepFailed { t: sample.t, reason: e.to_string() })?;
            let state = State { model: &body.model, data: &w.data, q };
            for binding in self.scene.bindings.iter().filter(|b| b.body == bi) {
                sample.tasks[field].velocity = binding.field.task_velocity(&state, qd);
                field += 1;
            }
        }
        Ok(())
    }

    /// The independent variable of the next record sample after x, if one is due before the
    /// deadline horizon (samples past it belong to `record_hold`).
    fn next_sample_x(&self, mode: Mode, x: f64) -> Option<f64> {
        let rec = self.recorder.as_ref().filter(|r| r.interval.is_finite())?;
        let next = rec.next();
        let xs = match mode {
            Mode::Time => next,
            Mode::Gate(star) => {
                let gate = &self.scene.gates[star];
                if deadline_horizon(gate).is_some_and(|h| next >= h) {
                    return None;
                }
                gate.sigma(next)
            }
        };
        (xs > x).then_some(xs)
    }

    /// Records samples due in (x_prev, x_new]. Steps land on samples, so a sample is normally
    /// x_new itself; cubic Hermite interpolation of the step covers any other.
    fn record_dense(&mut self, mode: Mode, xp: f64, xn: f64) -> Result<(), SynergyError> {
        let Some(rec) = &self.recorder else { return Ok(()) };
        let (origin, interval, mut index) = (rec.origin, rec.interval, rec.index);
        let t_new = self.t;
        // Samples past the deadline horizon belong to `record_hold` at the deadline.
        let horizon = match mode {
            Mode::Gate(star) => deadline_horizon(&self.scene.gates[star]).unwrap_or(f64::INFINITY),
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
                Mode::Gate(star) => self.scene.gates[star].sigma(next).min(xn),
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
            let mut y = vec![0.0; self.y.len()];
            for (i, yi) in y.iter_mut().enumerate() {
                let (y0, y1, f0, f1) = (self.y_prev[i], self.y[i], self.f_prev[i], self.f0[i]);
                *yi = h00 * y0 + h10 * h * f0 + h01 * y1 + h11 * h * f1;
            }
            // q̇ from the interpolant's derivative, dq/dt = dq/dx · dx/dt. (The field evaluated at
            // the interpolated posture would be worse: the stiff field amplifies interpolation
            // errors relative to the small tracking lag.)
            let dxdt = match mode {
                Mode::Time => 1.0,
                Mode::Gate(star) => self.scene.gates[star].gamma(next),
            };
            let dy: Vec<f64> = (0..y.len())
                .map(|i| {
                    let (y0, y1, f0, f1) = (self.y_prev[i], self.y[i], self.f_prev[i], self.f0[i]);
                    let d = if h > 0.0 { (d00 * y0 + d01 * y1) / h + d10 * f0 + d11 * f1 } else { f1 };
                    d * dxdt
                })
                .collect();
            let saved = self.sigma.clone();
            for (g, gate) in self.scene.gates.iter().enumerate() {
                self.sigma[g] = gate.sigma(next);
            }
            let sample = self.sample_at(next, &y, &dy);
            self.sigma = saved;
            samples.push(sample?);
            index += 1;
        }
        let rec = self.recorder.as_mut().expect("checked");
        rec.index = index;
        rec.record.samples.extend(samples);
        Ok(())
    }

    /// Records samples due up to `t` while the posture holds (between gestures, or across the
    /// last instant before a deadline reached in σ-time). q̇ is the flow at each sample time: 0
    /// from a gate at its deadline (Γ = 0 there), but fields of other gates still count.
    fn record_hold(&mut self, t: f64) -> Result<(), SynergyError> {
        let Some(rec) = &self.recorder else { return Ok(()) };
        let (origin, interval, mut index) = (rec.origin, rec.interval, rec.index);
        let y = self.y.clone();
        let mut qdot = vec![0.0; y.len()];
        let mut samples = Vec::new();
        loop {
            let next = origin + index as f64 * interval;
            if next > t + 1e-12 {
                break;
            }
            self.set_clock(Mode::Time, next);
            // A gate within its deadline horizon has finished: the posture holds (its Γ, up to
            // 1e16 an ulp before the deadline, would multiply the integration's residual).
            for (w, gate) in self.weights.iter_mut().zip(&self.scene.gates) {
                if deadline_horizon(gate).is_some_and(|h| next >= h) {
                    *w = 0.0;
                }
            }
            self.record_velocity(&y, &mut qdot)?;
            samples.push(self.sample_at(next, &y, &qdot)?);
            index += 1;
        }
        self.set_clock(Mode::Time, t);
        let rec = self.recorder.as_mut().expect("checked");
        rec.index = index;
        rec.record.samples.extend(samples);
        Ok(())
    }

    // ---------------------------------------------------------------- report

    fn report(&mut self, options: &RunOptions) -> Result<Report, SynergyError> {
        let y = self.y.clone();
        let clock_sigma = self.sigma.clone();
        let mut tasks = Vec::new();
        let mut bodies = Vec::new();
        for (bi, (body, w)) in self.scene.bodies.iter().zip(self.bodies.iter_mut()).enumerate() {
            let q = &y[w.offset..w.offset + w.dof];
            w.data.update(&body.model, q).map_err(|e| SynergyError::StepFailed { t: self.t, reason: e.to_string() })?;
            let state = State { model: &body.model, data: &w.data, q };
            let clock = Clock { t: self.t, sigma: &clock_sigma };
            for binding in self.scene.bindings.iter().filter(|b| b.body == bi) {
                if let Some(TaskSample { kind, value, goal, error, .. }) = binding.field.task(&state, &clock) {
                    let tolerance = match kind {
                        TaskKind::Position => options.position_tolerance,
                        TaskKind::Pose => options.pose_tolerance,
                        TaskKind::Other => options.position_tolerance,
                    };
                    tasks.push(TaskReport {
                        body: body.name.clone(),
                        field: binding.field.name().to_owned(),
                        kind,
                        error,
                        tolerance,
                        reached: error <= tolerance,
                        value,
                        goal,
                    });
                }
            }
            let margins: Vec<Option<f64>> =
                body.model.variables().iter().zip(q).map(|(v, x)| v.limits.map(|l| l.margin(*x))).collect();
            let min_margin = margins.iter().flatten().copied().fold(f64::INFINITY, f64::min);
            bodies.push(BodyReport {
                name: body.name.clone(),
                q: q.to_vec(),
                limit_margins: margins,
                min_limit_margin: min_margin,
                worst_limit_violation: w.worst_violation,
            });
        }
        let within = bodies.iter().all(|b| b.worst_limit_violation <= 0.0);
        Ok(Report {
            reached: tasks.iter().all(|t| t.reached),
            within_limits: within,
            final_time: self.t,
            converged: self.converged,
            tasks,
            bodies,
            stats: self.stats,
        })
    }
}

/// Where a gate's deadline segment ends: `DEADLINE_HORIZON` of its course before the deadline
/// (`None` for a constant gate).
fn deadline_horizon(gate: &Gate) -> Option<f64> {
    gate.end().map(|e| e - DEADLINE_HORIZON * (e - gate.start()))
}

/// Every gate's start and deadline, sorted, without repeats (into `events`, whose capacity
/// holds two per gate: no allocation).
fn gate_events(gates: &[Gate], events: &mut Vec<f64>) {
    events.clear();
    events.extend(gates.iter().flat_map(|g| [Some(g.start()), g.end()]).flatten());
    events.sort_unstable_by(f64::total_cmp);
    events.dedup();
}

/// The derivative at point j of five equally spaced samples, times 12·spacing: fourth order
/// (centred for j = 2, one-sided at the ends of a piece).
const STENCILS: [[f64; 5]; 5] = [
    [-25.0, 48.0, -36.0, 16.0, -3.0],
    [-3.0, -10.0, 18.0, -6.0, 1.0],
    [1.0, -8.0, 0.0, 8.0, -1.0],
    [-1.0, 6.0, -18.0, 10.0, 3.0],
    [3.0, -16.0, 36.0, -48.0, 25.0],
];

/// Power iterations per Euler step. Warm-started from the previous step's vector, whose matrix
/// differs by O(dt), the estimate converges over the first steps and then tracks λmax.
const POWER_ITERATIONS: usize = 1;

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

#[cfg(test)]
mod tests {
    use super::ros34pw2::*;
    use super::*;
    use crate::Gate;
    use nalgebra::Vector3;
    use pmp_chain::synthetic;
    use pmp_field::{PositionField, RangeOfMotion};

    /// A 60-joint snake reaching with its tip, range of motion on every joint.
    fn snake(tolerance: f64) -> Simulation {
        let n = 60;
        let model = synthetic::spatial_snake(n, 2.0).unwrap();
        let tip = model.frame_id("tip").unwrap();
        let q0: Vec<f64> = (0..n).map(|i| 0.02 * ((i % 5) as f64 - 2.0)).collect();
        let mut scene = Scene::new();
        let body = scene.add_body("snake", model, q0).unwrap();
        let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
        let goal = Vector3::new(0.6, -0.4, 1.2);
        scene.add_field(body, gate, PositionField::reach(tip, goal, gate, 1.0, 50.0).unwrap()).unwrap();
        scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
        Simulation::new(scene, Integrator::Adaptive { tolerance }).unwrap()
    }

    /// The matrix-free stage solves (GMRES on stiffness products) against the dense LU of the
    /// same body: two W-methods on one ODE, W = Gauss–Newton vs W with the curvature term. Both
    /// keep order 3, so at tolerance 1e-9 their postures agree to the integration error; a wrong
    /// stage solve would leave an O(1) difference or fail the step control.
    #[test]
    fn matrix_free_stages_match_the_dense_solve() {
        let options = RunOptions { record_interval: None, ..Default::default() };
        let mut krylov = snake(1e-9);
        assert!(krylov.bodies[0].krylov.is_some(), "60 DoF with product fields is matrix-free");
        let k = krylov.run(&options).unwrap();
        let mut dense = snake(1e-9);
        dense.bodies[0].use_dense_stiffness();
        let d = dense.run(&options).unwrap();
        let diff =
            k.report.bodies[0].q.iter().zip(&d.report.bodies[0].q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        // Global error ≲ 100 × the local tolerance (1 + |q|) over the gesture's ~100 steps.
        assert!(diff <= 1e-6, "matrix-free vs dense posture: {diff:e}");
        assert!(k.report.tasks[0].error <= 1e-6 && d.report.tasks[0].error <= 1e-6, "both reach");
        println!(
            "matrix-free {} evaluations, dense {}, |Δq| {diff:e}",
            k.report.stats.evaluations, d.report.stats.evaluations
        );
    }

    /// The exact (Woodbury) stage solves against GMRES on the same products: the same W, solved
    /// to GMRES's relative residual 1e-10, so the postures agree to far below the integration
    /// error (the step controller sees the same errors up to ~1e-10 of the tolerance).
    #[test]
    fn woodbury_stages_match_gmres() {
        let options = RunOptions { record_interval: None, ..Default::default() };
        let mut exact = snake(1e-9);
        let e = exact.run(&options).unwrap();
        assert!(exact.bodies[0].krylov.as_ref().unwrap().woodbury.as_ref().is_some_and(|wb| wb.complete));
        let mut iterative = snake(1e-9);
        iterative.bodies[0].krylov.as_mut().unwrap().woodbury = None;
        let g = iterative.run(&options).unwrap();
        let diff =
            e.report.bodies[0].q.iter().zip(&g.report.bodies[0].q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        // Stage errors ~1e-10 relative, over ~100 steps of |k| ≲ 1: ≲ 1e-8.
        assert!(diff <= 1e-8, "Woodbury vs GMRES posture: {diff:e}");
        assert_eq!(e.report.stats.steps, g.report.stats.steps, "the same step sequence");
        println!("Woodbury {} steps, GMRES {}, |Δq| {diff:e}", e.report.stats.steps, g.report.stats.steps);
    }

    /// The order-3 conditions of a Rosenbrock method (Hairer & Wanner IV.7) with βᵢⱼ = aᵢⱼ + gᵢⱼ,
    /// and the order-2 conditions of the embedded solution: guards against a mistyped digit.
    #[test]
    fn ros34pw2_meets_its_order_conditions() {
        let beta = |i: usize, j: usize| A[i][j] + G[i][j];
        let beta_sum = |i: usize| (0..i).map(|j| beta(i, j)).sum::<f64>();
        let alpha = |i: usize| A[i].iter().sum::<f64>();
        let g = GAMMA;
        let eps = 1e-14;
        for b in [B, B_EMBEDDED] {
            assert!((b.iter().sum::<f64>() - 1.0).abs() < eps);
            assert!(((0..4).map(|i| b[i] * beta_sum(i)).sum::<f64>() - (0.5 - g)).abs() < eps);
        }
        assert!(((0..4).map(|i| B[i] * alpha(i).powi(2)).sum::<f64>() - 1.0 / 3.0).abs() < eps);
        let tree: f64 = (0..4).map(|i| B[i] * (0..i).map(|j| beta(i, j) * beta_sum(j)).sum::<f64>()).sum();
        assert!((tree - (1.0 / 6.0 - g + g * g)).abs() < eps);
    }
}
