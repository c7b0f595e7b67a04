//! Fields on a learned model: the position field of Eq. (7) and the Rodrigues pose field of
//! Eq. (17), with the task value x(q) from the network (Eq. A18) and τ = Jᵀ F through it
//! (Eq. A23). They never look at the body's kinematics, only at q.

use std::sync::{Arc, Mutex, MutexGuard};

use nalgebra::{DMatrix, Matrix3, Matrix6xX, Rotation3, Vector3};
use pmp_chain::{Model, rotation};
use pmp_field::{
    Clock, Field, FieldError, FieldWork, GateId, Gating, Goal, MovingTarget, PoseFrame, State, Stiffness,
    StiffnessForms, TaskKind, TaskSample,
};

use crate::network::Real;
use crate::{Network, NeuralError, Output, Workspace};

/// The precision a learned field runs its network in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// Hidden layers in f32, inputs, outputs and products in f64: 1.9× faster
    /// (`cargo bench --bench neural`), and the reach through the network moves by micrometres,
    /// a thousandth of the network's own millimetres of error (BENCHMARKS.md).
    #[default]
    Single,
    /// Everything in f64: the network's products to the last bits (the field then equals
    /// [`Network::jacobian`]'s Jᵀ F to 1e-12).
    Double,
}

/// The network, the precision it runs in, and a scratch for the calls that get no
/// [`FieldWork`] (`begin`, `task`, `task_velocity`, cold paths). The evaluations' scratch is
/// the simulation's [`FieldWork`] ([`Field::make_work`]): no lock on the hot path.
#[derive(Debug)]
struct Learned {
    network: Arc<Network>,
    precision: Precision,
    cold: Mutex<Box<dyn Pass>>,
}

/// One forward pass and the products on its gains, in one precision: the workspace of a
/// learned field.
trait Pass: Send + Sync + std::fmt::Debug {
    /// Eq. (A18) at q, or the pass already in the workspace if it was at q.
    fn forward(&mut self, network: &Network, q: &[f64]) -> &[f64];
    /// τ += Jᵀ F (Eq. A23) on the last pass's gains.
    fn add_transpose_product(&mut self, network: &Network, force: &[f64], tau: &mut [f64]);
    /// out = J v (Eq. A21) on the last pass's gains.
    fn jacobian_product(&mut self, network: &Network, v: &[f64], out: &mut [f64]);
    /// A dof × outputs scratch whose column k is Jᵀ `forces[k]` (Eq. A23) on the last pass's
    /// gains (the other columns as they were): with the unit forces, Jᵀ itself.
    fn transpose_products(&mut self, network: &Network, forces: &[[f64; 9]]) -> &DMatrix<f64>;
}

#[derive(Debug)]
struct Scratch<S: Real> {
    ws: Workspace<S>,
    /// Jᵀ (dof × outputs) for dense stiffness.
    jt: DMatrix<f64>,
    /// The posture of the last forward pass in `ws`: an integrator asks for torques and
    /// stiffness at the same q, and the second call reuses the pass (and its gains).
    at: Vec<f64>,
}

impl<S: Real> Pass for Scratch<S> {
    fn forward(&mut self, network: &Network, q: &[f64]) -> &[f64] {
        if self.at.as_slice() != q {
            network.forward(q, &mut self.ws);
            self.at.clear();
            self.at.extend_from_slice(q);
        }
        self.ws.output()
    }
    fn add_transpose_product(&mut self, network: &Network, force: &[f64], tau: &mut [f64]) {
        network.add_transpose_product(&mut self.ws, force, tau);
    }
    fn jacobian_product(&mut self, network: &Network, v: &[f64], out: &mut [f64]) {
        network.jacobian_product(&mut self.ws, v, out);
    }
    fn transpose_products(&mut self, network: &Network, forces: &[[f64; 9]]) -> &DMatrix<f64> {
        let m = network.outputs();
        for (k, f) in forces.iter().enumerate() {
            let mut column = self.jt.column_mut(k);
            column.fill(0.0);
            network.add_transpose_product(&mut self.ws, &f[..m], column.as_mut_slice());
        }
        &self.jt
    }
}

/// A fresh workspace for `network` in `precision`.
fn pass(network: &Network, precision: Precision) -> Box<dyn Pass> {
    fn made<S: Real>(network: &Network, ws: Workspace<S>) -> Box<dyn Pass> {
        let jt = DMatrix::zeros(network.inputs(), network.outputs());
        Box::new(Scratch { ws, jt, at: Vec::with_capacity(network.inputs()) })
    }
    match precision {
        Precision::Single => made(network, network.workspace_f32()),
        Precision::Double => made(network, network.workspace()),
    }
}

impl Learned {
    fn new(network: Arc<Network>, expected: Output) -> Result<Self, NeuralError> {
        let got = network.architecture().output;
        if got != expected {
            let name = |o: Output| if o == Output::Position { "position" } else { "rotation" };
            return Err(NeuralError::OutputMismatch { expected: name(expected), got: name(got) });
        }
        Ok(Self::in_precision(network, Precision::default()))
    }

    fn in_precision(network: Arc<Network>, precision: Precision) -> Self {
        let cold = Mutex::new(pass(&network, precision));
        Self { network, precision, cold }
    }

    fn lock(&self) -> MutexGuard<'_, Box<dyn Pass>> {
        // The scratch holds no invariant across calls: a panic elsewhere cannot corrupt it.
        self.cold.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn make_work(&self) -> FieldWork {
        FieldWork::new(pass(&self.network, self.precision))
    }

    /// Runs `f` on the simulation's workspace, or on the cold one if `work` was made for
    /// another field (a caller that did not use [`Field::make_work`]).
    fn with<R>(&self, work: &mut FieldWork, f: impl FnOnce(&mut dyn Pass) -> R) -> R {
        match work.get_mut::<Box<dyn Pass>>() {
            Some(p) => f(p.as_mut()),
            None => f(self.lock().as_mut()),
        }
    }

    /// The body must be the one the network learnt: same DoF, same joints in the same order.
    fn check_body(&self, field: &str, state: &State) -> Result<(), FieldError> {
        let invalid = |e: NeuralError| FieldError::Invalid { field: field.to_owned(), reason: e.to_string() };
        let net = &self.network;
        if state.model.dof() != net.inputs() {
            return Err(invalid(NeuralError::DofMismatch { inputs: net.inputs(), dof: state.model.dof() }));
        }
        let body: Vec<String> = state.model.variables().iter().map(|v| v.name.clone()).collect();
        if body != net.joints() {
            return Err(invalid(NeuralError::JointMismatch { network: net.joints().to_vec(), body }));
        }
        Ok(())
    }
}

impl Clone for Learned {
    fn clone(&self) -> Self {
        Self::in_precision(self.network.clone(), self.precision)
    }
}

/// H += Jᵀ K J from the first three columns of Jᵀ (n × ≥3), without allocating.
fn add_quadratic(jt: &DMatrix<f64>, k: &Matrix3<f64>, h: &mut DMatrix<f64>) {
    let row = |i: usize| Vector3::new(jt[(i, 0)], jt[(i, 1)], jt[(i, 2)]);
    for j in 0..jt.nrows() {
        let kj = k * row(j);
        for i in 0..jt.nrows() {
            h[(i, j)] += row(i).dot(&kj);
        }
    }
}

/// The paper's reach: a single stroke to `goal` under `gate` with isotropic rate K₁/B (K₃/B)
/// and field stiffness K₂ (K₄), as the analytic fields' `reach` builds them.
fn reach_target(gate: GateId, goal: Vector3<f64>, rate: f64, k: f64) -> Result<(MovingTarget, Stiffness), NeuralError> {
    let target = MovingTarget::toward(gate, goal, Stiffness::isotropic(rate)?)?;
    Ok((target, Stiffness::isotropic(k)?))
}

/// Eq. (7) on a learned forward model: F = K₂ (p_T − x(q)), τ = Jᵀ F by Eq. (A23).
#[derive(Debug, Clone)]
pub struct LearnedPositionField {
    name: String,
    learned: Learned,
    target: MovingTarget,
    stiffness: Stiffness,
}

impl LearnedPositionField {
    /// Attracts the network's position output to `target` with stiffness K₂ = `stiffness`.
    pub fn new(network: Arc<Network>, target: MovingTarget, stiffness: Stiffness) -> Result<Self, NeuralError> {
        Ok(Self {
            name: "learned position".into(),
            learned: Learned::new(network, Output::Position)?,
            target,
            stiffness,
        })
    }

    /// The paper's reach: goal P_T under `gate`, isotropic K₁/B and K₂.
    pub fn reach(
        network: Arc<Network>,
        goal: Vector3<f64>,
        gate: GateId,
        k1_over_b: f64,
        k2: f64,
    ) -> Result<Self, NeuralError> {
        let (target, stiffness) = reach_target(gate, goal, k1_over_b, k2)?;
        Self::new(network, target, stiffness)
    }

    /// Renames the field (records and messages).
    pub fn named(mut self, name: &str) -> Self {
        self.name = name.to_owned();
        self
    }

    /// Runs the network in `precision` (default [`Precision::Single`]).
    pub fn with_precision(mut self, precision: Precision) -> Self {
        self.learned = Learned::in_precision(self.learned.network.clone(), precision);
        self
    }

    /// The network.
    pub fn network(&self) -> &Arc<Network> {
        &self.learned.network
    }

    fn position(&self, s: &mut dyn Pass, q: &[f64]) -> Vector3<f64> {
        Vector3::from_column_slice(s.forward(&self.learned.network, q))
    }
}

impl Field for LearnedPositionField {
    fn name(&self) -> &str {
        &self.name
    }
    fn gating(&self) -> Gating {
        Gating::Shared
    }
    fn stiffness_forms(&self) -> StiffnessForms {
        StiffnessForms::Products
    }
    fn make_work(&self, _model: &Model) -> FieldWork {
        self.learned.make_work()
    }
    fn begin(&mut self, state: &State) -> Result<(), FieldError> {
        self.learned.check_body(&self.name, state)?;
        let x = self.position(self.learned.lock().as_mut(), state.q);
        self.target.begin(x);
        Ok(())
    }
    fn add_torques(
        &self,
        state: &State,
        clock: &Clock,
        work: &mut FieldWork,
        tau: &mut [f64],
    ) -> Result<(), FieldError> {
        let net = &self.learned.network;
        self.learned.with(work, |s| {
            // One forward pass; Jᵀ F reuses its hidden gains (Eqs. A18, A23).
            let x = self.position(s, state.q);
            let force = self.stiffness.apply(&(self.target.value(clock) - x));
            s.add_transpose_product(net, force.as_slice(), tau);
        });
        Ok(())
    }
    fn add_stiffness(
        &self,
        state: &State,
        _: &Clock,
        work: &mut FieldWork,
        _: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        // Gauss–Newton: H += Jᵀ K J with the network's own J.
        self.learned.with(work, |s| {
            self.position(s, state.q);
            let unit = |k: usize| std::array::from_fn(|i| if i == k { 1.0 } else { 0.0 });
            let jt = s.transpose_products(&self.learned.network, &[unit(0), unit(1), unit(2)]);
            add_quadratic(jt, &self.stiffness.matrix(), h);
        });
    }
    fn add_stiffness_product(&self, state: &State, _: &Clock, work: &mut FieldWork, v: &[f64], out: &mut [f64]) {
        // Jᵀ K (J v): one forward pass, Eq. (A21) then Eq. (A23) on the same gains.
        let net = &self.learned.network;
        self.learned.with(work, |s| {
            self.position(s, state.q);
            let mut jv = [0.0; 3];
            s.jacobian_product(net, v, &mut jv);
            let f = self.stiffness.apply(&Vector3::from(jv));
            s.add_transpose_product(net, f.as_slice(), out);
        });
    }
    fn task(&self, state: &State, clock: &Clock) -> Option<TaskSample> {
        let x = self.position(self.learned.lock().as_mut(), state.q);
        let goal = self.target.goal(clock.t);
        Some(TaskSample {
            kind: TaskKind::Position,
            value: x,
            moving_target: self.target.value(clock),
            goal,
            error: (goal - x).norm(),
        })
    }
    fn task_velocity(&self, state: &State, qdot: &[f64]) -> Option<Vector3<f64>> {
        let s = &mut **self.learned.lock();
        self.position(s, state.q);
        let mut v = [0.0; 3];
        s.jacobian_product(&self.learned.network, qdot, &mut v);
        Some(Vector3::from(v))
    }
    fn gates(&self) -> Vec<GateId> {
        self.target.gates()
    }
    fn reset(&mut self) {
        self.target.reset()
    }
    fn retarget(&mut self, clock: &Clock, gamma: &[f64], gate: GateId, goal: &Goal) -> Result<(), FieldError> {
        self.target.retarget(clock, gamma, gate, goal)
    }
}

/// Eq. (17) on a learned rotation: the network predicts the frame's rotation matrix Y(q)
/// ([`Output::Rotation`]); ρ is the Rodrigues vector of M = R_refᵀ Y by Eq. (A29),
/// ρ = (m₃₂ − m₂₃, m₁₃ − m₃₁, m₂₁ − m₁₂)/(1 + tr M), and τ = J_ρᵀ Φ with J_ρ = (∂ρ/∂M)(∂M/∂Y) J_Y:
/// the partial derivatives of Eq. (A30) times the network's Jacobian, applied backwards through
/// it (Eq. A23). Y need not be exactly orthonormal: the formula is smooth in its entries.
#[derive(Debug, Clone)]
pub struct LearnedPoseField {
    name: String,
    learned: Learned,
    /// R_ref (the world by default).
    reference: PoseFrame,
    target: MovingTarget,
    stiffness: Stiffness,
}

impl LearnedPoseField {
    /// Attracts ρ(R_refᵀ Y(q)) (R_ref = I: the world) to `target`.
    pub fn new(network: Arc<Network>, target: MovingTarget, stiffness: Stiffness) -> Result<Self, NeuralError> {
        Ok(Self {
            name: "learned pose".into(),
            learned: Learned::new(network, Output::Rotation)?,
            reference: PoseFrame::world(),
            target,
            stiffness,
        })
    }

    /// The paper's pose reach: goal rotation under `gate` (relative to the reference set with
    /// [`relative_to`](Self::relative_to) before, or the world), isotropic K₃/B and K₄.
    pub fn reach(
        network: Arc<Network>,
        goal: &Rotation3<f64>,
        gate: GateId,
        k3_over_b: f64,
        k4: f64,
    ) -> Result<Self, NeuralError> {
        let pi = rotation::rodrigues_from_rotation(goal)?;
        let (target, stiffness) = reach_target(gate, pi, k3_over_b, k4)?;
        Self::new(network, target, stiffness)
    }

    /// [`reach`](Self::reach) with ρ measured from the geodesic midpoint of the predicted
    /// rotation when the gesture begins and `goal` ([`PoseFrame::midpoint`]): any goal short of
    /// a half turn from the start.
    pub fn reach_about_midpoint(
        network: Arc<Network>,
        goal: &Rotation3<f64>,
        gate: GateId,
        k3_over_b: f64,
        k4: f64,
    ) -> Result<Self, NeuralError> {
        // The goal's ρ is set when the midpoint is (`begin`); until then the target aims at the
        // identity's ρ, 0.
        let field = Self::reach(network, &Rotation3::identity(), gate, k3_over_b, k4)?;
        Ok(Self { reference: PoseFrame::midpoint(*goal), ..field })
    }

    /// Measures ρ relative to `reference` (targets must be expressed relative to it too).
    pub fn relative_to(mut self, reference: Rotation3<f64>) -> Self {
        self.reference = PoseFrame::fixed(reference);
        self
    }

    /// R_ref as a matrix (the identity for the world).
    fn reference_matrix(&self) -> Matrix3<f64> {
        self.reference.rotation().map_or_else(Matrix3::identity, |r| *r.matrix())
    }

    /// Renames the field.
    pub fn named(mut self, name: &str) -> Self {
        self.name = name.to_owned();
        self
    }

    /// Runs the network in `precision` (default [`Precision::Single`]).
    pub fn with_precision(mut self, precision: Precision) -> Self {
        self.learned = Learned::in_precision(self.learned.network.clone(), precision);
        self
    }

    /// M = R_refᵀ Y and ρ(M) (Eq. A29), after a forward pass into `s`.
    fn rho(&self, s: &mut dyn Pass, q: &[f64]) -> (Matrix3<f64>, Vector3<f64>) {
        let y = s.forward(&self.learned.network, q);
        let m = self.reference_matrix().transpose() * Matrix3::from_row_slice(y);
        let d = 1.0 + m.trace();
        (m, Vector3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]) / d)
    }

    /// ∂(Φ·ρ)/∂Y, row by row (the force on the network's nine outputs): Eq. (A30) gives
    /// ∂(Φ·ρ)/∂M = ([Φ]-antisymmetric part − (Φ·ρ) I)/D, and M = R_refᵀ Y adds R_ref in front.
    fn output_force(&self, m: &Matrix3<f64>, rho: &Vector3<f64>, phi: &Vector3<f64>, out: &mut [f64; 9]) {
        let d = 1.0 + m.trace();
        let pr = phi.dot(rho);
        let g = Matrix3::new(-pr, -phi.z, phi.y, phi.z, -pr, -phi.x, -phi.y, phi.x, -pr) / d;
        let gy = self.reference_matrix() * g;
        for i in 0..3 {
            for j in 0..3 {
                out[3 * i + j] = gy[(i, j)];
            }
        }
    }

    /// J_ρ v: ρ̇ = (∂ρ/∂M) R_refᵀ Ẏ with Ẏ = J_Y v (Eq. A21).
    fn rho_rate(&self, s: &mut dyn Pass, m: &Matrix3<f64>, rho: &Vector3<f64>, v: &[f64]) -> Vector3<f64> {
        let mut ydot = [0.0; 9];
        s.jacobian_product(&self.learned.network, v, &mut ydot);
        let mdot = self.reference_matrix().transpose() * Matrix3::from_row_slice(&ydot);
        let d = 1.0 + m.trace();
        let n = Vector3::new(mdot[(2, 1)] - mdot[(1, 2)], mdot[(0, 2)] - mdot[(2, 0)], mdot[(1, 0)] - mdot[(0, 1)]);
        (n - rho * mdot.trace()) / d
    }
}

impl Field for LearnedPoseField {
    fn name(&self) -> &str {
        &self.name
    }
    fn gating(&self) -> Gating {
        Gating::Shared
    }
    fn stiffness_forms(&self) -> StiffnessForms {
        StiffnessForms::Products
    }
    fn make_work(&self, _model: &Model) -> FieldWork {
        self.learned.make_work()
    }
    fn begin(&mut self, state: &State) -> Result<(), FieldError> {
        self.learned.check_body(&self.name, state)?;
        if self.reference.is_midpoint() {
            // The predicted Y(q) need not be exactly orthonormal: its nearest rotation.
            let y = Matrix3::from_row_slice(self.learned.lock().forward(&self.learned.network, state.q));
            let start = Rotation3::from_matrix(&y);
            self.reference.begin(&self.name, &start, &mut self.target)?;
        }
        let (_, rho) = self.rho(self.learned.lock().as_mut(), state.q);
        self.target.begin(rho);
        Ok(())
    }
    fn add_torques(
        &self,
        state: &State,
        clock: &Clock,
        work: &mut FieldWork,
        tau: &mut [f64],
    ) -> Result<(), FieldError> {
        self.learned.with(work, |s| {
            let (m, rho) = self.rho(s, state.q);
            let phi = self.stiffness.apply(&(self.target.value(clock) - rho));
            let mut f = [0.0; 9];
            self.output_force(&m, &rho, &phi, &mut f);
            s.add_transpose_product(&self.learned.network, &f, tau);
        });
        Ok(())
    }
    fn add_stiffness_product(&self, state: &State, _: &Clock, work: &mut FieldWork, v: &[f64], out: &mut [f64]) {
        // J_ρᵀ K (J_ρ v) through the net, on one forward pass.
        self.learned.with(work, |s| {
            let (m, rho) = self.rho(s, state.q);
            let rate = self.rho_rate(s, &m, &rho, v);
            let mut f = [0.0; 9];
            self.output_force(&m, &rho, &self.stiffness.apply(&rate), &mut f);
            s.add_transpose_product(&self.learned.network, &f, out);
        });
    }
    fn add_stiffness(
        &self,
        state: &State,
        _: &Clock,
        work: &mut FieldWork,
        _: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        // Gauss–Newton H = J_ρᵀ K J_ρ, J_ρ's rows from three products J_ρᵀ e_k.
        self.learned.with(work, |s| {
            let (m, rho) = self.rho(s, state.q);
            let mut forces = [[0.0; 9]; 3];
            for (a, f) in forces.iter_mut().enumerate() {
                self.output_force(&m, &rho, &Vector3::ith(a, 1.0), f);
            }
            add_quadratic(s.transpose_products(&self.learned.network, &forces), &self.stiffness.matrix(), h);
        });
    }
    fn task(&self, state: &State, clock: &Clock) -> Option<TaskSample> {
        let (_, rho) = self.rho(self.learned.lock().as_mut(), state.q);
        let goal = self.target.goal(clock.t);
        Some(TaskSample {
            kind: TaskKind::Pose,
            value: rho,
            moving_target: self.target.value(clock),
            goal,
            error: rotation::rodrigues_angle_between(&goal, &rho),
        })
    }
    fn task_velocity(&self, state: &State, qdot: &[f64]) -> Option<Vector3<f64>> {
        let s = &mut **self.learned.lock();
        let (m, rho) = self.rho(s, state.q);
        Some(self.rho_rate(s, &m, &rho, qdot))
    }
    fn gates(&self) -> Vec<GateId> {
        self.target.gates()
    }
    fn reset(&mut self) {
        self.target.reset()
    }
    fn retarget(&mut self, clock: &Clock, gamma: &[f64], gate: GateId, goal: &Goal) -> Result<(), FieldError> {
        let Goal::Rotation(r) = goal else {
            return Err(FieldError::Invalid {
                field: self.name.clone(),
                reason: "a pose task takes a rotation".into(),
            });
        };
        // ρ of the goal relative to the reference, as the target is (Eq. 16).
        self.reference.retarget(clock, gamma, gate, r, &mut self.target)
    }
}
