//! Fields on a learned model: the position field of Eq. (7) and the Rodrigues pose field of
//! Eq. (17), with the task value x(q) from the network (Eq. A18) and τ = Jᵀ F through it
//! (Eq. A23). They never look at the body's kinematics, only at q.

use std::sync::{Arc, Mutex, MutexGuard};

use nalgebra::{DMatrix, Matrix3, Matrix6xX, Rotation3, Vector3};
use pmp_chain::rotation;
use pmp_field::{
    Clock, Field, FieldError, FieldWork, GateId, Gating, Goal, MovingTarget, PoseFrame, State, Stiffness,
    StiffnessForms, TaskKind, TaskSample,
};

use crate::{Network, NeuralError, Output, Workspace};

/// The network and its scratch space. Fields are evaluated through `&self` (and shared between
/// threads), so the workspace sits behind a mutex: never contended (a scene evaluates its
/// fields in turn), it costs one atomic operation per evaluation.
#[derive(Debug)]
struct Learned {
    network: Arc<Network>,
    scratch: Mutex<Scratch>,
}

#[derive(Debug)]
struct Scratch {
    ws: Workspace,
    /// Jᵀ (dof × outputs) for dense stiffness.
    jt: DMatrix<f64>,
    /// The posture of the last forward pass in `ws`: an integrator asks for torques and
    /// stiffness at the same q, and the second call reuses the pass (and its gains).
    at: Vec<f64>,
}

impl Scratch {
    /// Eq. (A18) at q, or the pass already in the workspace if it was at q.
    fn forward(&mut self, network: &Network, q: &[f64]) -> &[f64] {
        if self.at.as_slice() != q {
            network.forward(q, &mut self.ws);
            self.at.clear();
            self.at.extend_from_slice(q);
        }
        self.ws.output()
    }
}

impl Learned {
    fn new(network: Arc<Network>, expected: Output) -> Result<Self, NeuralError> {
        let got = network.architecture().output;
        if got != expected {
            let name = |o: Output| if o == Output::Position { "position" } else { "rotation" };
            return Err(NeuralError::OutputMismatch { expected: name(expected), got: name(got) });
        }
        let scratch = Scratch {
            ws: network.workspace(),
            jt: DMatrix::zeros(network.inputs(), network.outputs()),
            at: Vec::with_capacity(network.inputs()),
        };
        Ok(Self { network, scratch: Mutex::new(scratch) })
    }

    fn lock(&self) -> MutexGuard<'_, Scratch> {
        // The scratch holds no invariant across calls: a panic elsewhere cannot corrupt it.
        self.scratch.lock().unwrap_or_else(|e| e.into_inner())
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
        Self::new(self.network.clone(), self.network.architecture().output).expect("the output was checked")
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

    /// The network.
    pub fn network(&self) -> &Arc<Network> {
        &self.learned.network
    }

    fn position(&self, s: &mut Scratch, q: &[f64]) -> Vector3<f64> {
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
    fn begin(&mut self, state: &State) -> Result<(), FieldError> {
        self.learned.check_body(&self.name, state)?;
        let x = self.position(&mut self.learned.lock(), state.q);
        self.target.begin(x);
        Ok(())
    }
    fn add_torques(
        &self,
        state: &State,
        clock: &Clock,
        _work: &mut FieldWork,
        tau: &mut [f64],
    ) -> Result<(), FieldError> {
        let s = &mut *self.learned.lock();
        // One forward pass; Jᵀ F reuses its hidden gains (Eqs. A18, A23).
        let x = self.position(s, state.q);
        let force = self.stiffness.apply(&(self.target.value(clock) - x));
        self.learned.network.add_transpose_product(&mut s.ws, force.as_slice(), tau);
        Ok(())
    }
    fn add_stiffness(
        &self,
        state: &State,
        _: &Clock,
        _work: &mut FieldWork,
        _: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        // Gauss–Newton: H += Jᵀ K J with the network's own J.
        let s = &mut *self.learned.lock();
        self.position(s, state.q);
        self.learned.network.jacobian_transpose_from_gains(&mut s.ws, &mut s.jt);
        add_quadratic(&s.jt, &self.stiffness.matrix(), h);
    }
    fn add_stiffness_product(&self, state: &State, _: &Clock, _work: &mut FieldWork, v: &[f64], out: &mut [f64]) {
        // Jᵀ K (J v): one forward pass, Eq. (A21) then Eq. (A23) on the same gains.
        let s = &mut *self.learned.lock();
        self.position(s, state.q);
        let mut jv = [0.0; 3];
        self.learned.network.jacobian_product(&mut s.ws, v, &mut jv);
        let f = self.stiffness.apply(&Vector3::from(jv));
        self.learned.network.add_transpose_product(&mut s.ws, f.as_slice(), out);
    }
    fn task(&self, state: &State, clock: &Clock) -> Option<TaskSample> {
        let x = self.position(&mut self.learned.lock(), state.q);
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
        let s = &mut *self.learned.lock();
        self.position(s, state.q);
        let mut v = [0.0; 3];
        self.learned.network.jacobian_product(&mut s.ws, qdot, &mut v);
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

    /// M = R_refᵀ Y and ρ(M) (Eq. A29), after a forward pass into `s`.
    fn rho(&self, s: &mut Scratch, q: &[f64]) -> (Matrix3<f64>, Vector3<f64>) {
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
    fn rho_rate(&self, s: &mut Scratch, m: &Matrix3<f64>, rho: &Vector3<f64>, v: &[f64]) -> Vector3<f64> {
        let mut ydot = [0.0; 9];
        self.learned.network.jacobian_product(&mut s.ws, v, &mut ydot);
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
    fn begin(&mut self, state: &State) -> Result<(), FieldError> {
        self.learned.check_body(&self.name, state)?;
        if self.reference.is_midpoint() {
            // The predicted Y(q) need not be exactly orthonormal: its nearest rotation.
            let y = Matrix3::from_row_slice(self.learned.lock().forward(&self.learned.network, state.q));
            let start = Rotation3::from_matrix(&y);
            self.reference.begin(&self.name, &start, &mut self.target)?;
        }
        let (_, rho) = self.rho(&mut self.learned.lock(), state.q);
        self.target.begin(rho);
        Ok(())
    }
    fn add_torques(
        &self,
        state: &State,
        clock: &Clock,
        _work: &mut FieldWork,
        tau: &mut [f64],
    ) -> Result<(), FieldError> {
        let s = &mut *self.learned.lock();
        let (m, rho) = self.rho(s, state.q);
        let phi = self.stiffness.apply(&(self.target.value(clock) - rho));
        let mut f = [0.0; 9];
        self.output_force(&m, &rho, &phi, &mut f);
        self.learned.network.add_transpose_product(&mut s.ws, &f, tau);
        Ok(())
    }
    fn add_stiffness_product(&self, state: &State, _: &Clock, _work: &mut FieldWork, v: &[f64], out: &mut [f64]) {
        // J_ρᵀ K (J_ρ v) through the net, on one forward pass.
        let s = &mut *self.learned.lock();
        let (m, rho) = self.rho(s, state.q);
        let rate = self.rho_rate(s, &m, &rho, v);
        let mut f = [0.0; 9];
        self.output_force(&m, &rho, &self.stiffness.apply(&rate), &mut f);
        self.learned.network.add_transpose_product(&mut s.ws, &f, out);
    }
    fn add_stiffness(
        &self,
        state: &State,
        _: &Clock,
        _work: &mut FieldWork,
        _: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        // Gauss–Newton H = J_ρᵀ K J_ρ, J_ρ's rows from three products J_ρᵀ e_k.
        let s = &mut *self.learned.lock();
        let (m, rho) = self.rho(s, state.q);
        let Scratch { ws, jt, .. } = s;
        for a in 0..3 {
            let mut f = [0.0; 9];
            self.output_force(&m, &rho, &Vector3::ith(a, 1.0), &mut f);
            let mut col = jt.column_mut(a);
            col.fill(0.0);
            self.learned.network.add_transpose_product(ws, &f, col.as_mut_slice());
        }
        add_quadratic(jt, &self.stiffness.matrix(), h);
    }
    fn task(&self, state: &State, clock: &Clock) -> Option<TaskSample> {
        let (_, rho) = self.rho(&mut self.learned.lock(), state.q);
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
        let s = &mut *self.learned.lock();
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
