//! The flow q̇ = Σ_g w_g C τ_g and the fields' stiffness: what every integrator evaluates.

// Index loops below mirror the matrix formulas they implement (C·H).
#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, Matrix6xX};
use pmp_chain::Data;
use pmp_field::{Clock, FieldWork, Gating, Pair, Push, Side, State, StiffnessForms, TaskSample};

use super::timeline::Mode;
use super::warp::{Clocked, Warp};
use crate::report::Stats;
use crate::scene::{Binding, Body, Coupling, weight_of};
use crate::{Compliance, Scene, StepError, SynergyError};

/// The scene and everything an evaluation reads or writes: the clock (t, σ, gate weights), the
/// state y and its flow f0, each body's kinematics and scratch, each field's workspace.
pub(super) struct Flow {
    pub scene: Scene,
    pub t: f64,
    pub y: Vec<f64>,
    /// f(t, y) where the integrator stands (the adaptive step's start; Euler's last flow).
    pub f0: Vec<f64>,
    pub sigma: Vec<f64>,
    /// The gates' clock against real time (identity: as built; see `warp`).
    pub warp: Warp,
    /// Each gate's weight as the integrator applies it: Γ_g (normalised by the lead gate's in
    /// σ-time), then, for paced fields, the same times e^(−σ_g) = 1 − ξ_g, i.e. ξ̇_g
    /// ([`Gating`](pmp_field::Gating)).
    pub weights: Vec<f64>,
    /// dq/ds (gesture time, as built) per unit of the flow as evaluated: the real-time flow
    /// times dt/ds, and in σ-time also times the lead gate's Γ.
    pub s_rate: f64,
    /// Whether the speed ceiling applies ([`RunOptions::speed_ceiling`](crate::RunOptions)).
    pub ceiling_on: bool,
    pub bodies: Vec<BodyWork>,
    /// Each binding's stiffness forms (asked once) and workspace, in binding order.
    pub forms: Vec<StiffnessForms>,
    pub work: Vec<FieldWork>,
    /// Each coupling's workspace, in coupling order.
    pub coupling_work: Vec<FieldWork>,
    /// Per binding, once its task's gates have closed: when, and its task then (`None`: no
    /// task). A task is judged when its gates close, since a later gate may move its frame on
    /// (a tool brought to a hand-over, then carried away).
    pub closed: Vec<Option<(f64, Option<TaskSample>)>>,
    /// Per binding, the gates whose closing ends its task: its own and those its targets
    /// depend on (a stroke sequence's).
    pub task_gates: Vec<Vec<usize>>,
    pub stats: Stats,
}

/// One body's kinematics and scratch.
pub(super) struct BodyWork {
    pub data: Data,
    pub offset: usize,
    pub dof: usize,
    pub tau: Vec<f64>,
    pub tmp: Vec<f64>,
    /// The goals' push (what Γ adds beyond the pace, [`Push`]) and its scratch.
    pub push: Vec<f64>,
    pub cg: Vec<f64>,
    pub unit: Vec<f64>,
    pub jac: Matrix6xX<f64>,
    /// The dense stiffness, for bodies that form it (`None`: applied as products only).
    pub dense: Option<DenseStiffness>,
    /// Every field on the body applies its stiffness as a product (O(n)).
    pub matrix_free: bool,
    pub worst_violation: f64,
    /// Each joint's speed ceiling in gesture time (`RateLimits::speed_ceiling`).
    pub ceiling: Vec<f64>,
    /// The first and last real times the ceiling bent the flow ([`Flow::eval`]).
    pub ceiling_hit: Option<(f64, f64)>,
}

/// A body's stiffness formed densely (n×n each).
pub(super) struct DenseStiffness {
    pub h: DMatrix<f64>,
    /// One field's stiffness, before weighting.
    pub hf: DMatrix<f64>,
    /// C·H (column-major).
    pub ch: Vec<f64>,
}

impl DenseStiffness {
    pub fn new(n: usize) -> Self {
        Self { h: DMatrix::zeros(n, n), hf: DMatrix::zeros(n, n), ch: vec![0.0; n * n] }
    }

    /// Gives `slot` buffers for `n` joints, keeping those it has when they fit (every entry is
    /// written before it is read).
    pub fn fit(slot: &mut Option<Self>, n: usize) {
        if slot.as_ref().is_none_or(|d| d.ch.len() != n * n) {
            *slot = Some(Self::new(n));
        }
    }
}

impl BodyWork {
    /// The workspace of `body` at `offset` in the state, its kinematics at q₀: `spare`'s
    /// buffers when given (a workspace sized for the same model), else new ones.
    pub fn new(body: &Body, offset: usize, spare: Option<BodyWork>) -> Result<Self, SynergyError> {
        let n = body.model.dof();
        let mut w = match spare {
            Some(mut w) => {
                for v in [&mut w.tau, &mut w.tmp, &mut w.push, &mut w.cg, &mut w.unit] {
                    v.fill(0.0);
                }
                w.jac.fill(0.0);
                w
            }
            None => BodyWork {
                data: Data::new(&body.model),
                offset,
                dof: n,
                tau: vec![0.0; n],
                tmp: vec![0.0; n],
                push: vec![0.0; n],
                cg: vec![0.0; n],
                unit: vec![0.0; n],
                jac: Matrix6xX::zeros(n),
                dense: None,
                matrix_free: true,
                worst_violation: 0.0,
                ceiling: Vec::new(),
                ceiling_hit: None,
            },
        };
        w.data.update(&body.model, &body.q0).map_err(|e| SynergyError::Body { body: body.name.clone(), source: e })?;
        w.offset = offset;
        w.matrix_free = true;
        w.worst_violation = 0.0;
        w.ceiling = body.limits.speed_ceiling(n);
        w.ceiling_hit = None;
        Ok(w)
    }

    /// Body `w`'s share of the state `y`.
    pub fn of<'y>(&self, y: &'y [f64]) -> &'y [f64] {
        &y[self.offset..self.offset + self.dof]
    }
}

/// The soft speed ceiling: the factor m that scales a body's flow whose largest speed is r
/// times its ceiling. m = 1 up to r = ½ (the flow untouched: ordinary gestures stay exactly
/// what they were), then m = f(r)/r with f(r) = 1 − 1/(4r), which is C¹ at ½ (f = ½, f′ = 1)
/// and below 1 for every r: the direction of the flow is kept, its speed never reaches the
/// ceiling.
fn ceiling_factor(r: f64) -> f64 {
    if r <= 0.5 { 1.0 } else { (1.0 - 0.25 / r) / r }
}

/// A step's kinematics failed at time `t`.
pub(super) fn kinematics_failed(t: f64) -> impl Fn(pmp_chain::ChainError) -> SynergyError {
    move |e| SynergyError::StepFailed { t, source: StepError::Kinematics(e) }
}

impl Flow {
    /// Starts every field from the bodies' current postures (FK current): each forgets any
    /// change of goal (`Field::reset`) and captures its initial task value (`Field::begin`),
    /// is asked for its stiffness forms, and gets a fresh workspace.
    pub fn start_fields(&mut self) -> Result<(), SynergyError> {
        self.closed.clear();
        self.closed.resize(self.scene.bindings.len(), None);
        self.task_gates.clear();
        for b in &self.scene.bindings {
            let mut gates: Vec<usize> = b.field.gates().iter().map(|g| g.0).collect();
            gates.push(b.gate);
            self.task_gates.push(gates);
        }
        self.forms.clear();
        self.work.clear();
        self.coupling_work.clear();
        for w in &mut self.bodies {
            w.matrix_free = true;
        }
        let y = &self.y;
        for binding in &mut self.scene.bindings {
            let (b, w) = (&self.scene.bodies[binding.body], &mut self.bodies[binding.body]);
            let state = State { model: &b.model, data: &w.data, q: w.of(y) };
            binding.field.reset();
            binding.field.begin(&state).map_err(|e| SynergyError::Field {
                body: b.name.clone(),
                field: binding.field.name().to_owned(),
                source: e,
            })?;
            let f = binding.field.stiffness_forms();
            w.matrix_free &= f.products();
            self.forms.push(f);
            self.work.push(binding.field.make_work(&b.model));
        }
        for c in &mut self.scene.couplings {
            let (ba, bb) = (&self.scene.bodies[c.a], &self.scene.bodies[c.b]);
            let (wa, wb) = (&self.bodies[c.a], &self.bodies[c.b]);
            let pair = Pair {
                a: State { model: &ba.model, data: &wa.data, q: wa.of(y) },
                b: State { model: &bb.model, data: &wb.data, q: wb.of(y) },
            };
            c.field.reset();
            c.field.begin(&pair).map_err(|e| SynergyError::Field {
                body: format!("{} + {}", ba.name, bb.name),
                field: c.field.name().to_owned(),
                source: e,
            })?;
            let products = c.field.stiffness_forms().products();
            self.bodies[c.a].matrix_free &= products;
            self.bodies[c.b].matrix_free &= products;
            self.coupling_work.push(c.field.make_work(&ba.model, &bb.model));
        }
        Ok(())
    }

    /// Notes the task of every field whose gates (`task_gates`) have all closed by now (t) and
    /// was not noted yet (`closed`). Allocation-free; forward kinematics only for a body with such a field.
    pub fn note_closed(&mut self) -> Result<(), SynergyError> {
        let Self { scene, bodies, closed, task_gates, y, t, sigma, warp, .. } = self;
        for ((binding, noted), gates) in scene.bindings.iter().zip(closed.iter_mut()).zip(task_gates.iter()) {
            let open = |&g: &usize| Clocked { gate: &scene.gates[g], warp }.end().is_none_or(|end| end > *t);
            if noted.is_some() || gates.iter().any(open) {
                continue;
            }
            let (b, w) = (&scene.bodies[binding.body], &mut bodies[binding.body]);
            let q = w.of(y);
            w.data.update(&b.model, q).map_err(kinematics_failed(*t))?;
            let state = State { model: &b.model, data: &w.data, q };
            *noted = Some((*t, binding.field.task(&state, &Clock { t: *t, sigma })));
        }
        Ok(())
    }

    /// Gate `g` in real time.
    pub fn clocked(&self, g: usize) -> Clocked<'_> {
        Clocked { gate: &self.scene.gates[g], warp: &self.warp }
    }

    /// Sets t, σ and the gate weights for `mode` at independent variable `x`.
    pub fn set_clock(&mut self, mode: Mode, x: f64) {
        match mode {
            Mode::Time => {
                self.t = x;
                for (g, gate) in self.scene.gates.iter().enumerate() {
                    let gate = Clocked { gate, warp: &self.warp };
                    self.sigma[g] = gate.sigma(x);
                    self.weights[g] = gate.gamma(x);
                }
                self.s_rate = self.warp.factor_at_real(x);
            }
            Mode::Gate(star) => {
                let (t, gamma_star) = Clocked { gate: &self.scene.gates[star], warp: &self.warp }.clock_at_sigma(x);
                self.t = t;
                for (g, gate) in self.scene.gates.iter().enumerate() {
                    let gate = Clocked { gate, warp: &self.warp };
                    if g == star {
                        self.sigma[g] = x;
                        self.weights[g] = 1.0;
                    } else {
                        self.sigma[g] = gate.sigma(t);
                        // A gate not open yet weighs nothing, also at the lead gate's own start,
                        // where Γ* = 0 too (0/0 made a later gate's fields NaN at t = 0).
                        let gamma = gate.gamma(t);
                        self.weights[g] = if gamma == 0.0 { 0.0 } else { gamma / gamma_star };
                    }
                }
                self.s_rate = gamma_star * self.warp.factor_at_real(t);
            }
        }
        self.pace();
    }

    /// The paced weights from the shared ones: ξ̇_g = Γ_g·e^(−σ_g) on a terminal gate (exact up
    /// to the deadline, where e^(−σ) → 0 wins over Γ → ∞), Γ_g on a constant one.
    pub fn pace(&mut self) {
        let g = self.sigma.len();
        let (shared, paced) = self.weights.split_at_mut(g);
        for ((p, w), (gate, sigma)) in paced.iter_mut().zip(shared.iter()).zip(self.scene.gates.iter().zip(&self.sigma))
        {
            *p = if gate.end().is_some() { *w * (-sigma).exp() } else { *w };
        }
    }

    /// out = Σ_g w_g C τ_g at state `y` (clock already set). Also refreshes every body's FK.
    /// `budget`: (the evaluation count at which the run aborts, the budget).
    pub fn eval(&mut self, budget: Option<(usize, usize)>, y: &[f64], out: &mut [f64]) -> Result<(), SynergyError> {
        if let Some((limit, budget)) = budget
            && self.stats.evaluations >= limit
        {
            return Err(SynergyError::EvaluationBudget { budget, t: self.t });
        }
        self.stats.evaluations += 1;
        let clock = Clock { t: self.t, sigma: &self.sigma };
        for (bi, (body, w)) in self.scene.bodies.iter().zip(self.bodies.iter_mut()).enumerate() {
            let q = w.of(y);
            w.data.update(&body.model, q).map_err(kinematics_failed(clock.t))?;
            w.tau.fill(0.0);
            w.push.fill(0.0);
            let mut pushing = false;
            // The push's squared size before the first constraint yields, what the limits took
            // out of it, the largest hold.
            let (mut before, mut taken, mut held) = (0.0, 0.0, 0.0_f64);
            for pass in [Gating::Shared, Gating::Paced] {
                let bindings = self.scene.bindings.iter().zip(self.work.iter_mut());
                for (binding, work) in bindings.filter(|(b, _)| b.body == bi && b.gating == pass) {
                    let state = State { model: &body.model, data: &w.data, q };
                    let field_error = |e| SynergyError::Field {
                        body: body.name.clone(),
                        field: binding.field.name().to_owned(),
                        source: e,
                    };
                    let paced = weight_of(binding.gate, Gating::Paced, &self.weights);
                    let gamma = binding.weight(&self.weights);
                    // A constraint is asked even at zero pace while the goals push (its hold).
                    if gamma == 0.0 && !(pass == Gating::Paced && pushing) {
                        continue;
                    }
                    w.tmp.fill(0.0);
                    binding.field.add_torques(&state, &clock, work, &mut w.tmp).map_err(field_error)?;
                    w.tau.iter_mut().zip(&w.tmp).for_each(|(t, x)| *t += paced * x);
                    if pass == Gating::Shared {
                        // A goal: its pace into τ, what Γ adds beyond it into the push (Eq. 11).
                        pushing |= gamma != paced;
                        w.push.iter_mut().zip(&w.tmp).for_each(|(p, x)| *p += (gamma - paced) * x);
                        continue;
                    }
                    // A constraint near its limit takes out of the push what would close it.
                    let hold = hold_of(binding, &state, work);
                    if pushing && hold > 0.0 {
                        if held == 0.0 {
                            before = w.push.iter().map(|p| p * p).sum::<f64>();
                        }
                        held = held.max(hold);
                        let compliance = |v: &[f64], out: &mut [f64]| body.compliance.apply(v, out);
                        let mut push = Push::new(&mut w.push, &compliance, &mut w.cg, &mut w.unit);
                        binding.field.yield_push(&state, work, &w.tmp, hold, &mut push);
                        taken += push.taken();
                    }
                }
            }
            // A goal that presses mostly into its limits is mostly blocked by them: what is left
            // of its push (along them) keeps Γ only in proportion to how little of it the limits
            // took, times the hold. Else, with Γ → ∞, the small remainder of a blocked goal's
            // push, tangent to a curved constraint, would be squeezed into the deadline's last
            // instant. A goal that slides along them keeps nearly all of it.
            if held > 0.0 && before > 0.0 {
                let keep = 1.0 - held * (taken / before).clamp(0.0, 1.0);
                w.push.iter_mut().for_each(|p| *p *= keep);
            }
            w.tau.iter_mut().zip(&w.push).for_each(|(t, p)| *t += p);
        }
        add_coupling_torques(&self.scene, &mut self.bodies, &mut self.coupling_work, &self.weights, &clock, y)?;
        bound_flows(&self.scene, &mut self.bodies, &mut self.work, &self.weights, &clock, y)?;
        for (body, w) in self.scene.bodies.iter().zip(self.bodies.iter_mut()) {
            let out = &mut out[w.offset..w.offset + w.dof];
            body.compliance.apply(&w.tau, out);
            if !self.ceiling_on {
                continue;
            }
            let r = out.iter().zip(&w.ceiling).fold(0.0_f64, |r, (v, c)| r.max(v.abs() * self.s_rate / c));
            let m = ceiling_factor(r);
            if m < 1.0 {
                out.iter_mut().for_each(|v| *v *= m);
                let (first, _) = w.ceiling_hit.unwrap_or((self.t, self.t));
                w.ceiling_hit = Some((first.min(self.t), self.t));
            }
        }
        if out.iter().any(|x| !x.is_finite()) {
            return Err(SynergyError::StepFailed { t: self.t, source: StepError::NonFiniteTorque });
        }
        Ok(())
    }

    /// Every dense body's C·H with H = Σ_g w_g H_g at `y` (FK already at `y`, clock set),
    /// couplings' diagonal blocks included. Bodies without dense buffers are left out (their
    /// stiffness is applied as products; a W-method allows leaving couplings out there).
    pub fn dense_stiffness(&mut self, y: &[f64]) {
        let clock = Clock { t: self.t, sigma: &self.sigma };
        for (bi, (body, w)) in self.scene.bodies.iter().zip(self.bodies.iter_mut()).enumerate() {
            let q = w.of(y);
            let Some(d) = &mut w.dense else { continue };
            d.h.as_mut_slice().fill(0.0);
            let state = State { model: &body.model, data: &w.data, q };
            for (binding, work) in self.scene.bindings.iter().zip(self.work.iter_mut()).filter(|(b, _)| b.body == bi) {
                let weight = binding.weight(&self.weights);
                if weight == 0.0 {
                    continue;
                }
                // Fields add into H: at unit weight (the lead gate in σ-time) directly.
                if weight == 1.0 {
                    binding.field.add_stiffness(&state, &clock, work, &mut w.jac, &mut d.h);
                    continue;
                }
                d.hf.as_mut_slice().fill(0.0);
                binding.field.add_stiffness(&state, &clock, work, &mut w.jac, &mut d.hf);
                d.h.as_mut_slice().iter_mut().zip(d.hf.as_slice()).for_each(|(h, f)| *h += weight * f);
            }
        }
        for (c, work) in self.scene.couplings.iter().zip(self.coupling_work.iter_mut()) {
            let weight = c.weight(&self.weights);
            if weight == 0.0 {
                continue;
            }
            let (wa, wb) = pair_mut(&mut self.bodies, c.a, c.b);
            let (qa, qb) = (wa.of(y), wb.of(y));
            let pair = coupling_pair(&self.scene, c, &wa.data, &wb.data, qa, qb);
            let blocks = [(Side::A, &mut wa.jac, &mut wa.dense), (Side::B, &mut wb.jac, &mut wb.dense)];
            for (side, jac, dense) in blocks {
                let Some(d) = dense else { continue };
                d.hf.as_mut_slice().fill(0.0);
                c.field.add_stiffness(&pair, &clock, work, side, jac, &mut d.hf);
                d.h.as_mut_slice().iter_mut().zip(d.hf.as_slice()).for_each(|(h, f)| *h += weight * f);
            }
        }
        for (body, w) in self.scene.bodies.iter().zip(self.bodies.iter_mut()) {
            let Some(d) = &mut w.dense else { continue };
            let n = w.dof;
            match &body.compliance {
                Compliance::Identity => d.ch.copy_from_slice(d.h.as_slice()),
                Compliance::Diagonal(c) => {
                    for j in 0..n {
                        for i in 0..n {
                            d.ch[i + j * n] = c[i] * d.h[(i, j)];
                        }
                    }
                }
                Compliance::Dense(c) => {
                    for j in 0..n {
                        for i in 0..n {
                            d.ch[i + j * n] = (0..n).map(|k| c[(i, k)] * d.h[(k, j)]).sum();
                        }
                    }
                }
            }
        }
    }
}

/// out = C·Σ_g w_g H_g·v for body `index` from its fields' stiffness products at `state`
/// (`tau` is scratch; `work` holds every binding's workspace, in binding order).
pub(super) fn stiffness_product(
    body: &Body,
    index: usize,
    (bindings, work): (&[Binding], &mut [FieldWork]),
    (weights, clock): (&[f64], &Clock),
    state: &State,
    v: &[f64],
    (tau, out): (&mut [f64], &mut [f64]),
) {
    tau.fill(0.0);
    for (binding, work) in bindings.iter().zip(work.iter_mut()).filter(|(b, _)| b.body == index) {
        let weight = binding.weight(weights);
        if weight == 0.0 {
            continue;
        }
        out.fill(0.0);
        binding.field.add_stiffness_product(state, clock, work, v, out);
        tau.iter_mut().zip(out.iter()).for_each(|(t, o)| *t += weight * o);
    }
    body.compliance.apply(tau, out);
}

/// The two bodies of a coupling, mutably (they are different: `Scene::add_coupling` checks).
pub(super) fn pair_mut(works: &mut [BodyWork], a: usize, b: usize) -> (&mut BodyWork, &mut BodyWork) {
    if a < b {
        let (left, right) = works.split_at_mut(b);
        (&mut left[a], &mut right[0])
    } else {
        let (left, right) = works.split_at_mut(a);
        (&mut right[0], &mut left[b])
    }
}

/// Both bodies' states for a coupling at `y` (their FK current).
pub(super) fn coupling_pair<'a>(
    scene: &'a Scene,
    coupling: &Coupling,
    wa: &'a Data,
    wb: &'a Data,
    qa: &'a [f64],
    qb: &'a [f64],
) -> Pair<'a> {
    let (ba, bb) = (&scene.bodies[coupling.a], &scene.bodies[coupling.b]);
    Pair { a: State { model: &ba.model, data: wa, q: qa }, b: State { model: &bb.model, data: wb, q: qb } }
}

/// `binding`'s hold at `state`, in [0, 1]; a NaN hold holds fully (a constraint that cannot
/// say how near it is must not be pushed through).
fn hold_of(binding: &Binding, state: &State, work: &FieldWork) -> f64 {
    let hold = binding.field.hold(state, work);
    if hold.is_nan() { 1.0 } else { hold.clamp(0.0, 1.0) }
}

/// The fields that bound the whole flow ([`Field::bounds_flow`](pmp_field::Field::bounds_flow),
/// the joints' limits) yield each body's summed torque where they hold: the goals', the other
/// constraints' and the couplings' (FK current at `y`; every field already evaluated there, so
/// that its hold reads this state; `tmp` is scratch). Their own torques are asked again only
/// where they hold.
fn bound_flows(
    scene: &Scene,
    works: &mut [BodyWork],
    field_work: &mut [FieldWork],
    weights: &[f64],
    clock: &Clock,
    y: &[f64],
) -> Result<(), SynergyError> {
    let bounding = scene.bindings.iter().zip(field_work.iter_mut()).filter(|(b, _)| b.field.bounds_flow());
    for (binding, work) in bounding {
        if binding.weight(weights) == 0.0 {
            continue;
        }
        let (body, w) = (&scene.bodies[binding.body], &mut works[binding.body]);
        let state = State { model: &body.model, data: &w.data, q: w.of(y) };
        let hold = hold_of(binding, &state, work);
        if hold == 0.0 {
            continue;
        }
        w.tmp.fill(0.0);
        binding.field.add_torques(&state, clock, work, &mut w.tmp).map_err(|e| SynergyError::Field {
            body: body.name.clone(),
            field: binding.field.name().to_owned(),
            source: e,
        })?;
        let compliance = |v: &[f64], out: &mut [f64]| body.compliance.apply(v, out);
        let mut flow = Push::new(&mut w.tau, &compliance, &mut w.cg, &mut w.unit);
        binding.field.yield_push(&state, work, &w.tmp, hold, &mut flow);
    }
    Ok(())
}

/// τ += w_g × every coupling's torques, for both of its bodies (FK current at `y`; each body's
/// `tmp` is scratch).
fn add_coupling_torques(
    scene: &Scene,
    works: &mut [BodyWork],
    coupling_work: &mut [FieldWork],
    weights: &[f64],
    clock: &Clock,
    y: &[f64],
) -> Result<(), SynergyError> {
    for (c, work) in scene.couplings.iter().zip(coupling_work.iter_mut()) {
        let weight = c.weight(weights);
        if weight == 0.0 {
            continue;
        }
        let (wa, wb) = pair_mut(works, c.a, c.b);
        let (qa, qb) = (wa.of(y), wb.of(y));
        let pair = coupling_pair(scene, c, &wa.data, &wb.data, qa, qb);
        wa.tmp.fill(0.0);
        wb.tmp.fill(0.0);
        c.field.add_torques(&pair, clock, work, &mut wa.tmp, &mut wb.tmp).map_err(|e| SynergyError::Field {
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
