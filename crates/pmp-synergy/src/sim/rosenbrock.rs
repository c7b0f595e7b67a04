//! The adaptive integrator: ROS34PW2 W-steps over gate-aware segments, with its workspace
//! (stage vectors, LU factors, clusters of coupled bodies, matrix-free stage solvers).
//!
//! (Over 500 lines: the ROS34PW2 step and its stage solves read best in one piece.)

// Index loops below mirror the matrix formulas they implement (stage tables, C·H, LU blocks).
#![allow(clippy::needless_range_loop)]

use pmp_chain::Data;
use pmp_field::{Clock, State, TaskKind};

use super::Run;
use super::eval::{DenseStiffness, Flow, coupling_pair, pair_mut, stiffness_product};
use super::timeline::{Mode, Segment};
use crate::cluster::{self, Cluster};
use crate::krylov::Gmres;
use crate::woodbury::Woodbury;
use crate::{Compliance, StepError, SynergyError, lu};

/// ROS34PW2 (Rang & Angermann 2005): a 4-stage, order-3, stiffly accurate, L-stable
/// Rosenbrock **W-method** with an embedded order-2 solution. Being a W-method, it keeps its
/// order with any approximation W of the Jacobian: here the fields' Gauss–Newton stiffness,
/// with ∂f/∂x left out. Stages: (I − γhW) kᵢ = h f(x₀ + αᵢh, y₀ + Σⱼ aᵢⱼ kⱼ) + hW Σⱼ gᵢⱼ kⱼ,
/// y₁ = y₀ + Σ bᵢ kᵢ. Its order conditions are checked in a unit test.
// The table is kept as published (17 significant digits), not rounded to f64's shortest form.
#[allow(clippy::excessive_precision)]
pub(super) mod ros34pw2 {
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

/// The adaptive integrator's workspace.
#[derive(Default)]
pub(super) struct RosenbrockWork {
    /// The error tolerance (rad, mixed absolute/relative).
    tolerance: f64,
    pub(super) bodies: Vec<RosenbrockBody>,
    clusters: Vec<Cluster>,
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
    /// Every deadline segment so far ended with the posture settled.
    pub(super) converged: bool,
    /// [`Integrator::Settle`](crate::Integrator::Settle): linearly implicit Euler steps that
    /// grow toward the equilibrium instead of ROS34PW2's error-controlled ones.
    settle: bool,
}

/// How one body solves its stages.
pub(super) struct RosenbrockBody {
    /// The LU factors of I + h·C·H (dense bodies outside a cluster).
    lu: Vec<f64>,
    piv: Vec<usize>,
    /// The matrix-free stage solver (long chains), else `None`.
    pub(super) krylov: Option<Box<KrylovBody>>,
    /// The cluster of coupled bodies whose stages it solves with (dense bodies).
    cluster: Option<usize>,
}

/// What a matrix-free stage solve needs: the kinematics where W is taken (the step's start;
/// the stage evaluations overwrite the body's own `Data`), the factored stiffness there (when
/// the fields offer it and C is diagonal), and GMRES for when they do not.
pub(super) struct KrylovBody {
    pub(super) woodbury: Option<Woodbury>,
    gmres: Gmres,
    data0: Data,
    q0: Vec<f64>,
    rhs: Vec<f64>,
    product: Vec<f64>,
}

impl KrylovBody {
    fn new(model: &pmp_chain::Model, n: usize) -> Self {
        Self {
            woodbury: None,
            gmres: Gmres::new(n, KRYLOV_DIM.min(n)),
            data0: Data::new(model),
            q0: vec![0.0; n],
            rhs: vec![0.0; n],
            product: vec![0.0; n],
        }
    }
}

/// `v` as `len` zeros, in its own allocation when that is large enough.
fn zeroed<T: Default + Clone>(v: &mut Vec<T>, len: usize) {
    v.clear();
    v.resize(len, T::default());
}

impl RosenbrockWork {
    /// Sizes the workspace for `flow`'s bodies: matrix-free stage solves for long chains whose
    /// fields all offer products, dense buffers (in `flow`) for the others. `spare`'s buffers
    /// are taken where they fit: body `i`'s only if `kept[i]` (the same model as before).
    pub(super) fn new(
        flow: &mut Flow,
        tolerance: f64,
        settle: bool,
        spare: Option<&mut RosenbrockWork>,
        kept: &[bool],
    ) -> Self {
        let (m, g) = (flow.y.len(), flow.sigma.len());
        let mut old = spare.map(std::mem::take).unwrap_or_default();
        let mut spare_bodies = std::mem::take(&mut old.bodies).into_iter();
        let mut bodies = Vec::with_capacity(flow.bodies.len());
        for (bi, (w, b)) in flow.bodies.iter_mut().zip(&flow.scene.bodies).enumerate() {
            let n = w.dof;
            let spare = spare_bodies.next().filter(|_| kept.get(bi) == Some(&true));
            let (mut lu, mut piv, krylov) = match spare {
                Some(s) => (s.lu, s.piv, s.krylov),
                None => (Vec::new(), Vec::new(), None),
            };
            zeroed(&mut piv, n);
            let mut body = RosenbrockBody { lu: Vec::new(), piv, krylov: None, cluster: None };
            if w.matrix_free && n > DENSE_MAX_DOF {
                w.dense = None;
                let mut kb = krylov.unwrap_or_else(|| Box::new(KrylovBody::new(&b.model, n)));
                let diagonal = match &b.compliance {
                    Compliance::Identity => Some(None),
                    Compliance::Diagonal(d) => Some(Some(d.as_slice())),
                    Compliance::Dense(_) => None,
                };
                kb.woodbury = diagonal.map(|d| match kb.woodbury.take() {
                    Some(mut wb) => {
                        wb.renew(d);
                        wb
                    }
                    None => Woodbury::new(d.map_or_else(|| vec![1.0; n], <[f64]>::to_vec)),
                });
                body.krylov = Some(kb);
            } else {
                DenseStiffness::fit(&mut w.dense, n);
                zeroed(&mut lu, n * n);
                body.lu = lu;
            }
            bodies.push(body);
        }
        let offsets: Vec<usize> = flow.bodies.iter().map(|w| w.offset).collect();
        let clusters = cluster::clusters(&flow.scene, &offsets, |b| bodies[b].krylov.is_none());
        for (ci, c) in clusters.iter().enumerate() {
            for m in &c.members {
                bodies[m.body].cluster = Some(ci);
            }
        }
        for v in [&mut old.f_prev, &mut old.y_prev, &mut old.ysub, &mut old.fsub, &mut old.y_new] {
            zeroed(v, m);
        }
        for v in &mut old.stages {
            zeroed(v, m);
        }
        zeroed(&mut old.weights0, 2 * g);
        zeroed(&mut old.sigma0, g);
        // Every field named (no `..old`): a field added later must say whether a new gesture
        // keeps it.
        Self {
            tolerance,
            bodies,
            clusters,
            f_prev: old.f_prev,
            y_prev: old.y_prev,
            ysub: old.ysub,
            fsub: old.fsub,
            stages: old.stages,
            y_new: old.y_new,
            weights0: old.weights0,
            sigma0: old.sigma0,
            t0: flow.t,
            step_guess: None,
            converged: true,
            settle,
        }
    }

    /// Every body's C·H with H = Σ_g w_g H_g at `y` (FK already at `y`, clock set): dense
    /// bodies and clusters form it, matrix-free bodies keep their kinematics (and factored
    /// stiffness) to apply it later as products.
    fn take_stiffness(&mut self, flow: &mut Flow, y: &[f64]) {
        flow.stats.stiffness_evaluations += 1;
        let clock = Clock { t: flow.t, sigma: &flow.sigma };
        self.weights0.copy_from_slice(&flow.weights);
        self.sigma0.copy_from_slice(&flow.sigma);
        self.t0 = flow.t;
        for (bi, (body, w)) in flow.scene.bodies.iter().zip(flow.bodies.iter_mut()).enumerate() {
            let Some(kb) = &mut self.bodies[bi].krylov else { continue };
            let q = w.of(y);
            // W is applied later as products at this posture: keep its kinematics, and its
            // factored stiffness when every field offers it.
            kb.data0.copy_from(&w.data);
            kb.q0.copy_from_slice(q);
            if let Some(wb) = &mut kb.woodbury {
                let state = State { model: &body.model, data: &w.data, q };
                wb.factors.clear(w.dof);
                wb.complete = true;
                let fields = flow.scene.bindings.iter().zip(flow.work.iter_mut()).zip(&flow.forms);
                for ((binding, work), forms) in fields.filter(|((b, _), _)| b.body == bi) {
                    let weight = binding.weight(&flow.weights);
                    if weight == 0.0 {
                        continue;
                    }
                    wb.factors.set_weight(weight);
                    if !forms.factors() {
                        wb.complete = false;
                        break;
                    }
                    binding.field.add_stiffness_factors(&state, &clock, work, &mut w.jac, &mut wb.factors);
                }
            }
        }
        flow.dense_stiffness(y);
        self.cluster_stiffness(flow, y);
    }

    /// Every cluster's C·H: its bodies' blocks and the couplings' cross blocks, at `y` (each
    /// body's C·H already formed, clock set).
    fn cluster_stiffness(&mut self, flow: &mut Flow, y: &[f64]) {
        let clock = Clock { t: flow.t, sigma: &flow.sigma };
        for cl in &mut self.clusters {
            let n = cl.n;
            cl.ch.fill(0.0);
            for m in &cl.members {
                let ch = &flow.bodies[m.body].dense.as_ref().expect("a cluster's bodies are dense").ch;
                for j in 0..m.dof {
                    for i in 0..m.dof {
                        cl.ch[(m.at + i) + (m.at + j) * n] = ch[i + j * m.dof];
                    }
                }
            }
            let mut cross = std::mem::take(&mut cl.cross);
            for (index, block) in &mut cross {
                let c = &flow.scene.couplings[*index];
                let weight = c.weight(&flow.weights);
                if weight == 0.0 {
                    continue;
                }
                block.fill(0.0);
                let (wa, wb) = pair_mut(&mut flow.bodies, c.a, c.b);
                let (qa, qb) = (wa.of(y), wb.of(y));
                let pair = coupling_pair(&flow.scene, c, &wa.data, &wb.data, qa, qb);
                let work = &mut flow.coupling_work[*index];
                c.field.add_cross_stiffness(&pair, &clock, work, &mut wa.jac, &mut wb.jac, block);
                *block *= weight;
                let (ca, cb) = (&flow.scene.bodies[c.a].compliance, &flow.scene.bodies[c.b].compliance);
                cl.add_block(c.a, c.b, ca, block, false);
                cl.add_block(c.b, c.a, cb, block, true);
            }
            cl.cross = cross;
        }
    }

    /// LU-factors I + γh·C·H (= I − γhW) for every body; false if singular (C·H may have
    /// negative eigenvalues where a field's curvature destabilises: a smaller h avoids it).
    fn factor(&mut self, flow: &Flow, gamma_h: f64) -> bool {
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
        for kb in self.bodies.iter_mut().filter_map(|rb| rb.krylov.as_mut()) {
            if let Some(wb) = kb.woodbury.as_mut().filter(|wb| wb.complete) {
                // Where it cannot factor, this step's stages fall back to GMRES.
                wb.complete = wb.factor(gamma_h);
            }
        }
        for (rb, w) in self.bodies.iter_mut().zip(&flow.bodies) {
            let (Some(d), None) = (&w.dense, &rb.cluster) else { continue };
            let n = w.dof;
            for (l, c) in rb.lu.iter_mut().zip(&d.ch) {
                *l = gamma_h * c;
            }
            for i in 0..n {
                rb.lu[i + i * n] += 1.0;
            }
            if !lu::factor(&mut rb.lu, n, &mut rb.piv) {
                return false;
            }
        }
        true
    }

    /// Solves one stage for every body: (I + gh·C·H) k = h (f − C·H·g), with `fsub` = f and
    /// `ysub` = g (ROS34PW2: Σⱼ gᵢⱼ kⱼ), gh = γh, the factors of I + gh·C·H current (see
    /// [`factor`](Self::factor)). False when a matrix-free solve does not converge.
    fn solve_stage(
        &mut self,
        flow: &mut Flow,
        (h, gh): (f64, f64),
        (fsub, ysub): (&[f64], &[f64]),
        k: &mut [f64],
    ) -> bool {
        let clock0 = Clock { t: self.t0, sigma: &self.sigma0 };
        for (bi, (body, w)) in flow.scene.bodies.iter().zip(flow.bodies.iter_mut()).enumerate() {
            let rb = &mut self.bodies[bi];
            let (o, n) = (w.offset, w.dof);
            if rb.cluster.is_some() {
                continue; // solved with its cluster below
            }
            let Some(kb) = &mut rb.krylov else {
                let ch = &w.dense.as_ref().expect("a body without a matrix-free solver is dense").ch;
                for r in 0..n {
                    let chg: f64 = (0..n).map(|c| ch[r + c * n] * ysub[o + c]).sum();
                    k[o + r] = h * (fsub[o + r] - chg);
                }
                lu::solve(&rb.lu, n, &rb.piv, &mut k[o..o + n]);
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
            let (bindings, work, tmp) = (&flow.scene.bindings, &mut flow.work, &mut w.tmp);
            let (weights0, state0) = (&self.weights0, State { model: &body.model, data: data0, q: q0 });
            let mut apply = |v: &[f64], out: &mut [f64]| {
                stiffness_product(body, bi, (bindings, work), (weights0, &clock0), &state0, v, (tmp, out));
            };
            apply(&ysub[o..o + n], product);
            for r in 0..n {
                rhs[r] = h * (fsub[o + r] - product[r]);
            }
            let solved = gmres.solve(rhs, &mut k[o..o + n], KRYLOV_RTOL, KRYLOV_RESTARTS, |v, out| {
                apply(v, out);
                out.iter_mut().zip(v).for_each(|(o, v)| *o = v + gh * *o);
            });
            if solved.is_none() {
                return false;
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
        true
    }

    /// One ROS34PW2 step of size `h` from (x0, y); f0 = f(x0, y) and C·H at x0 are current.
    /// Leaves y₁ in `y_new` and returns the scaled error estimate.
    fn step(
        &mut self,
        flow: &mut Flow,
        budget: Option<(usize, usize)>,
        mode: Mode,
        x0: f64,
        h: f64,
    ) -> Result<f64, SynergyError> {
        use ros34pw2::*;
        if !self.factor(flow, GAMMA * h) {
            return Ok(f64::INFINITY);
        }
        let tol = self.tolerance;
        let mut ysub = std::mem::take(&mut self.ysub);
        let mut fsub = std::mem::take(&mut self.fsub);
        let mut result = Ok(());
        // False once a matrix-free stage solve fails to converge.
        let mut stages_solved = true;
        for i in 0..4 {
            // Stage input y₀ + Σ aᵢⱼ kⱼ and its derivative.
            if i == 0 {
                fsub.copy_from_slice(&flow.f0);
            } else {
                ysub.copy_from_slice(&flow.y);
                for j in 0..i {
                    let a = A[i][j];
                    if a != 0.0 {
                        ysub.iter_mut().zip(&self.stages[j]).for_each(|(y, k)| *y += a * k);
                    }
                }
                let alpha: f64 = A[i].iter().sum();
                flow.set_clock(mode, x0 + alpha * h);
                result = flow.eval(budget, &ysub, &mut fsub);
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
            stages_solved = self.solve_stage(flow, (h, GAMMA * h), (&fsub, &ysub), &mut k);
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
            let y0 = flow.y[idx];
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

    /// Sets the clock at x and refreshes what every step starts from: f0 = f(x, y) and C·H.
    fn refresh_at(
        &mut self,
        flow: &mut Flow,
        budget: Option<(usize, usize)>,
        mode: Mode,
        x: f64,
    ) -> Result<(), SynergyError> {
        flow.set_clock(mode, x);
        let y = std::mem::take(&mut flow.y);
        let mut f0 = std::mem::take(&mut flow.f0);
        let result = flow.eval(budget, &y, &mut f0);
        if result.is_ok() {
            self.take_stiffness(flow, &y);
        }
        (flow.y, flow.f0) = (y, f0);
        result
    }

    /// The first step of a segment in `mode`: the last accepted one in that mode, else 1 ms
    /// (time) or 0.01 (σ).
    fn first_step(&self, mode: Mode) -> f64 {
        match self.step_guess {
            Some((m, h)) if m == mode => h,
            _ => match mode {
                Mode::Time => 1e-3,
                Mode::Gate(_) => 1e-2,
            },
        }
    }

    /// Integrates `segment` from the current state.
    pub(super) fn integrate_segment(
        &mut self,
        flow: &mut Flow,
        run: &mut Run,
        segment: Segment,
    ) -> Result<(), SynergyError> {
        if self.settle {
            return self.settle_segment(flow, run, segment);
        }
        let Segment { mode, x0, x1, deadline } = segment;
        let budget = run.budget;
        let mut x = x0;
        self.refresh_at(flow, budget, mode, x)?;
        let mut h = self.first_step(mode);
        let mut rejections = 0;
        loop {
            if x >= x1
                || (deadline && x - x0 > 1.0 && (settled(&flow.f0) || tasks_settled(flow)))
                || (deadline && run.stop_tolerances.is_some_and(|tolerances| tasks_reached(flow, tolerances)))
            {
                break;
            }
            // While recording, a step that would pass a sample ends on it instead, so that every
            // sample is a state of the integrator and its q̇ the flow there. Interpolating inside
            // a step cannot give the speed: the stiff flow's fast modes, which an L-stable step
            // jumps, bend the solution within the step (handwriting's recorded hand speed was off
            // by 1.4 % of its peak with cubic Hermite, at the default tolerance). The step-size
            // controller keeps its untruncated proposal. Covert runs keep their full steps.
            let next_sample = run.recorder.as_ref().and_then(|r| r.next_x(&flow.scene, &flow.warp, mode, x));
            let landing = next_sample.filter(|&xs| xs < x + h && xs < x1);
            let last = landing.is_none() && x1.is_finite() && h >= x1 - x;
            let hh = match landing {
                Some(xs) => xs - x,
                None if last => x1 - x,
                None => h,
            };
            if hh.is_nan() || hh <= 0.0 {
                return Err(SynergyError::StepFailed { t: flow.t, source: StepError::NonPositiveStep(hh) });
            }
            run.poll(flow.t)?;
            let err = self.step(flow, budget, mode, x, hh)?;
            if err <= 1.0 {
                flow.stats.steps += 1;
                self.y_prev.copy_from_slice(&flow.y);
                self.f_prev.copy_from_slice(&flow.f0);
                let (xp, xn) = (x, if last { x1 } else { landing.unwrap_or(x + hh) });
                flow.y.copy_from_slice(&self.y_new);
                x = xn;
                self.refresh_at(flow, budget, mode, x)?;
                flow.track_limits();
                if let Some(recorder) = &mut run.recorder {
                    recorder.record_dense(flow, (&self.y_prev, &self.f_prev), mode, (xp, xn))?;
                }
                rejections = 0;
            } else {
                flow.stats.rejected += 1;
                rejections += 1;
                if rejections > 50 || hh < 1e-14 * (1.0 + x.abs()) {
                    return Err(SynergyError::StepFailed { t: flow.t, source: StepError::Underflow(err) });
                }
            }
            let factor = if err == 0.0 { 4.0 } else { (0.9 * err.powf(-1.0 / ros34pw2::ORDER)).clamp(0.2, 4.0) };
            // A step truncated to land on x1 keeps the larger untruncated proposal, but must not
            // grow it: in a control loop every step is truncated, and ×4 per tick would diverge.
            h = if (last || landing.is_some()) && err <= 1.0 { h.max(hh * factor) } else { hh * factor };
        }
        self.step_guess = Some((mode, h));
        if deadline {
            self.converged &= settled(&flow.f0);
        }
        Ok(())
    }

    /// [`Integrator::Settle`](crate::Integrator::Settle) over `segment`: linearly implicit
    /// Euler, (I + h·C·H) k = h f, y ← y + k, one evaluation per step (f and C·H at the new
    /// posture). The step grows ×[`SETTLE_GROWTH`] while no joint turns by more than
    /// [`SETTLE_TURN`] in one step, else it is retried ×1/[`SETTLE_GROWTH`]. As h → ∞ the step
    /// tends to the equilibrium of the linearised flow: a Gauss–Newton step damped by the range of motion's stiffness and by
    /// 1/h, so the posture settles in a few steps where an error-controlled path needs
    /// dozens. The path between is not the flow's: only the end posture counts.
    fn settle_segment(&mut self, flow: &mut Flow, run: &mut Run, segment: Segment) -> Result<(), SynergyError> {
        let Segment { mode, x0, x1, deadline } = segment;
        let budget = run.budget;
        let mut x = x0;
        self.refresh_at(flow, budget, mode, x)?;
        let mut h = self.first_step(mode);
        let (mut rejections, mut beyond) = (0, 0);
        let mut k = std::mem::take(&mut self.stages[0]);
        let mut zero = std::mem::take(&mut self.ysub);
        zero.iter_mut().for_each(|v| *v = 0.0);
        let result = loop {
            // A deadline's σ-horizon is where the moving targets have arrived, not where the
            // flow has: it goes on toward σ = ∞, which the gate reaches at the deadline. So at
            // the horizon the steps go on, σ held there, for up to SETTLE_BEYOND more.
            let horizon = x >= x1 && (!deadline || beyond >= SETTLE_BEYOND);
            if horizon
                || (deadline && x - x0 > 1.0 && (settled(&flow.f0) || tasks_settled(flow)))
                || (deadline && run.stop_tolerances.is_some_and(|tolerances| tasks_reached(flow, tolerances)))
            {
                break Ok(());
            }
            beyond += usize::from(x >= x1);
            let hh = if x1.is_finite() && x < x1 { h.min(x1 - x) } else { h };
            if let Err(e) = run.poll(flow.t) {
                break Err(e);
            }
            let f0 = std::mem::take(&mut flow.f0);
            let solved = self.factor(flow, hh) && self.solve_stage(flow, (hh, hh), (&f0, &zero), &mut k);
            flow.f0 = f0;
            // A step is taken while it turns no joint by more than SETTLE_TURN: the
            // linearisation it solves holds that far.
            let stepped = solved && k.iter().all(|v| v.is_finite() && v.abs() <= SETTLE_TURN);
            if stepped {
                // No further than SETTLE_TO_LIMIT of the way to a joint's limit: the range of
                // motion's barrier is too steep for its linearisation to stop a long step.
                let scale = to_limits(flow, &k);
                flow.y.iter_mut().zip(&k).for_each(|(y, k)| *y += scale * k);
                x = (x + hh).min(x1);
                if let Err(e) = self.refresh_at(flow, budget, mode, x) {
                    break Err(e);
                }
                flow.stats.steps += 1;
                flow.track_limits();
                h = hh * SETTLE_GROWTH;
                rejections = 0;
                continue;
            }
            flow.stats.rejected += 1;
            rejections += 1;
            if rejections > 50 || hh < 1e-14 * (1.0 + x.abs()) {
                break Err(SynergyError::StepFailed { t: flow.t, source: StepError::Underflow(f64::INFINITY) });
            }
            h = hh / SETTLE_GROWTH;
        };
        self.stages[0] = k;
        self.ysub = zero;
        result?;
        self.step_guess = Some((mode, h));
        if deadline {
            self.converged &= settled(&flow.f0);
        }
        Ok(())
    }
}

/// The largest fraction of `k` that keeps every joint within [`SETTLE_TO_LIMIT`] of the way
/// from where it is to its limit (interior-point methods' fraction to the boundary).
fn to_limits(flow: &Flow, k: &[f64]) -> f64 {
    let mut scale = 1.0_f64;
    for (body, w) in flow.scene.bodies.iter().zip(&flow.bodies) {
        for (i, v) in body.model.variables().iter().enumerate() {
            let (Some(l), step) = (v.limits, k[w.offset + i]) else { continue };
            let q = flow.y[w.offset + i];
            let room = if step > 0.0 { l.upper - q } else { q - l.lower };
            if step != 0.0 && room > 0.0 && step.abs() > SETTLE_TO_LIMIT * room {
                scale = scale.min(SETTLE_TO_LIMIT * room / step.abs());
            }
        }
    }
    scale
}

/// [`Integrator::Settle`](crate::Integrator::Settle): steps at most past a deadline's
/// σ-horizon, while the posture has not settled.
const SETTLE_BEYOND: usize = 20;

/// [`Integrator::Settle`](crate::Integrator::Settle): how far toward a joint's limit one step
/// may go, as a fraction of the room left.
const SETTLE_TO_LIMIT: f64 = 0.9;

/// [`Integrator::Settle`](crate::Integrator::Settle): a step's growth after an accepted one
/// (and its shrinking after a rejected one).
const SETTLE_GROWTH: f64 = 2.0;
/// [`Integrator::Settle`](crate::Integrator::Settle): the largest turn of a joint in one step
/// (rad), where the linearisation a step solves is still close.
const SETTLE_TURN: f64 = 0.5;

/// The posture has settled: |dq/dσ|∞ below [`CONVERGED_RATE`].
fn settled(f0: &[f64]) -> bool {
    f0.iter().fold(0.0_f64, |m, v| m.max(v.abs())) < CONVERGED_RATE
}

/// Whether every task's value has stopped moving: |dx/dx_clock| < TASK_SETTLED_RATE with
/// the kinematics and f0 of the current state (no allocation). A scene whose fields serve
/// no task (range of motion alone, a coupling) has no task to judge by: only its posture
/// settles.
fn tasks_settled(flow: &Flow) -> bool {
    let mut tasks = 0;
    let settled = flow.scene.bindings.iter().all(|binding| {
        let (body, w) = (&flow.scene.bodies[binding.body], &flow.bodies[binding.body]);
        let (q, qdot) = (w.of(&flow.y), w.of(&flow.f0));
        let state = State { model: &body.model, data: &w.data, q };
        let velocity = binding.field.task_velocity(&state, qdot);
        tasks += usize::from(velocity.is_some());
        velocity.is_none_or(|v| v.norm() < TASK_SETTLED_RATE)
    });
    settled && tasks > 0
}

/// Whether every task is within its tolerance of its goal, `(position, orientation)` (the
/// kinematics of the current state are current).
fn tasks_reached(flow: &Flow, (position, orientation): (f64, f64)) -> bool {
    let clock = Clock { t: flow.t, sigma: &flow.sigma };
    flow.scene.bindings.iter().all(|binding| {
        let (body, w) = (&flow.scene.bodies[binding.body], &flow.bodies[binding.body]);
        let state = State { model: &body.model, data: &w.data, q: w.of(&flow.y) };
        binding
            .field
            .task(&state, &clock)
            .is_none_or(|task| task.error <= if task.kind == TaskKind::Pose { orientation } else { position })
    })
}

#[cfg(test)]
impl RosenbrockWork {
    /// Makes body `b` factor its dense stiffness instead of solving its stages matrix-free.
    pub(super) fn force_dense(&mut self, flow: &mut Flow, b: usize) {
        let n = flow.bodies[b].dof;
        self.bodies[b].krylov = None;
        self.bodies[b].lu = vec![0.0; n * n];
        flow.bodies[b].dense = Some(DenseStiffness::new(n));
    }
}
