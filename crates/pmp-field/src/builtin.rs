//! The built-in fields: position (Eq. 7), Rodrigues pose (Eq. 17), range of motion (Eq. 10)
//! and a joint-space posture attractor.

use nalgebra::{DMatrix, Matrix3, Matrix6xX, Point3, Rotation3, Vector3};
use pmp_chain::{FrameId, rotation};

use crate::target::{check_gain, invalid};
use crate::{
    Clock, Field, FieldError, FieldWork, GateId, Gating, Goal, MovingTarget, PoseFrame, Push, State, Stiffness,
    StiffnessFactors, StiffnessForms, TaskKind, TaskSample,
};

/// H += Aᵀ S A for a 3×n matrix A given column by column (no allocation).
pub(crate) fn add_quadratic(n: usize, column: impl Fn(usize) -> Vector3<f64>, s: &Matrix3<f64>, h: &mut DMatrix<f64>) {
    for j in 0..n {
        let cj = column(j);
        if cj == Vector3::zeros() {
            continue;
        }
        let scj = s * cj;
        for i in 0..n {
            h[(i, j)] += column(i).dot(&scj);
        }
    }
}

/// Eq. (7): F = K₂ (p_T − x) on a point of a frame, τ = Jᵀ F.
#[derive(Debug, Clone)]
pub struct PositionField {
    name: String,
    frame: FrameId,
    point: Point3<f64>,
    target: MovingTarget,
    stiffness: Stiffness,
}

impl PositionField {
    /// Attracts the origin of `frame` to `target` with stiffness K₂ = `stiffness`.
    pub fn new(frame: FrameId, target: MovingTarget, stiffness: Stiffness) -> Result<Self, FieldError> {
        stiffness.check("position field")?;
        Ok(Self { name: "position".into(), frame, point: Point3::origin(), target, stiffness })
    }

    /// The paper's reach (Figs. 6–9): goal P_T under `gate`, isotropic K₁/B and K₂.
    pub fn reach(
        frame: FrameId,
        goal: Vector3<f64>,
        gate: GateId,
        k1_over_b: f64,
        k2: f64,
    ) -> Result<Self, FieldError> {
        let target = MovingTarget::toward(gate, goal, Stiffness::isotropic(k1_over_b)?)?;
        Self::new(frame, target, Stiffness::isotropic(k2)?)
    }

    /// Acts on `point` (in the frame's coordinates) instead of the frame origin.
    pub fn at_point(mut self, point: Point3<f64>) -> Self {
        self.point = point;
        self
    }

    /// Renames the field (records and messages).
    pub fn named(mut self, name: &str) -> Self {
        self.name = name.to_owned();
        self
    }

    /// The moving target (block A).
    pub fn target(&self) -> &MovingTarget {
        &self.target
    }

    fn position(&self, state: &State) -> Point3<f64> {
        // Most fields act on the frame origin: skip the point transform.
        if self.point == Point3::origin() {
            return state.data.frame_position(self.frame);
        }
        state.data.frame_point(self.frame, &self.point)
    }

    /// The point and its 6×n Jacobian (into `jacobian`), whose linear rows are the task's J.
    fn jacobian(&self, state: &State, jacobian: &mut Matrix6xX<f64>) -> Point3<f64> {
        let p = self.position(state);
        state.data.jacobian_into(state.model, self.frame, &p, jacobian);
        p
    }
}

impl Field for PositionField {
    fn name(&self) -> &str {
        &self.name
    }
    fn gating(&self) -> Gating {
        Gating::Shared
    }
    fn stiffness_forms(&self) -> StiffnessForms {
        StiffnessForms::Factors
    }
    fn begin(&mut self, state: &State) -> Result<(), FieldError> {
        let p = self.position(state);
        self.target.begin(p.coords);
        Ok(())
    }
    fn add_torques(
        &self,
        state: &State,
        clock: &Clock,
        _work: &mut FieldWork,
        tau: &mut [f64],
    ) -> Result<(), FieldError> {
        let p = self.position(state);
        let force = self.stiffness.apply(&(self.target.value(clock) - p.coords));
        state.data.add_force_torques(state.model, self.frame, &p, &force, tau);
        Ok(())
    }
    fn add_stiffness(
        &self,
        state: &State,
        clock: &Clock,
        _work: &mut FieldWork,
        jacobian: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        let p = self.jacobian(state, jacobian);
        // −∂τ/∂q = Jᵀ K J − Σₖ Fₖ ∂²xₖ/∂q², exactly. K is taken as given: a rotated
        // (non-symmetric) K keeps its rotation, which implicit steps need to damp the field's curl.
        let jac = &*jacobian;
        add_quadratic(jac.ncols(), |j| jac.fixed_view::<3, 1>(0, j).into_owned(), &self.stiffness.matrix(), h);
        let force = self.stiffness.apply(&(self.target.value(clock) - p.coords));
        state.data.add_force_curvature(state.model, self.frame, &p, &force, -1.0, h);
    }
    fn add_stiffness_product(&self, state: &State, _: &Clock, _work: &mut FieldWork, v: &[f64], out: &mut [f64]) {
        // Jᵀ K (J v): two O(n) passes (the curvature term is left out, see the trait).
        let p = self.position(state);
        let jv = state.data.point_velocity(state.model, self.frame, &p, v);
        state.data.add_force_torques(state.model, self.frame, &p, &self.stiffness.apply(&jv), out);
    }
    fn add_stiffness_factors(
        &self,
        state: &State,
        _: &Clock,
        _work: &mut FieldWork,
        jacobian: &mut Matrix6xX<f64>,
        factors: &mut StiffnessFactors,
    ) {
        // L = J (the point's linear rows), S = K: the product's Jᵀ K J.
        self.jacobian(state, jacobian);
        let jac = &*jacobian;
        factors.add_rank3(|j| jac.fixed_view::<3, 1>(0, j).into_owned(), &self.stiffness.matrix());
    }
    fn task(&self, state: &State, clock: &Clock) -> Option<TaskSample> {
        let p = self.position(state).coords;
        let goal = self.target.goal(clock.t);
        Some(TaskSample {
            kind: TaskKind::Position,
            value: p,
            moving_target: self.target.value(clock),
            goal,
            error: (goal - p).norm(),
        })
    }
    fn task_velocity(&self, state: &State, qdot: &[f64]) -> Option<Vector3<f64>> {
        Some(state.data.point_velocity(state.model, self.frame, &self.position(state), qdot))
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

/// Eqs. (16)–(17): the pose of a frame as a Rodrigues vector ρ, attracted to a moving pose
/// target ρ_T with Φ = K₄ (ρ_T − ρ), τ = J_ρᵀ Φ.
///
/// ρ is measured relative to a reference rotation R_ref: ρ = ρ(R_refᵀ R_ee). The default
/// R_ref = I is the paper's (world) convention. A reference near the gesture keeps ρ away from
/// the half-turn singularity: [`reach_about_midpoint`](Self::reach_about_midpoint) reaches any goal short of
/// a half turn from the start (see [`PoseFrame`]). J_ρᵀ Φ is computed as a moment
/// M = R_ref G(ρ)ᵀ Φ with G = ½(I + ρρᵀ − \[ρ\]×), so no 3×n J_ρ is formed.
#[derive(Debug, Clone)]
pub struct PoseField {
    name: String,
    frame: FrameId,
    /// R_ref (the paper's world convention by default).
    reference: PoseFrame,
    target: MovingTarget,
    stiffness: Stiffness,
}

impl PoseField {
    /// Attracts the Rodrigues vector of `frame` (relative to the world) to `target`.
    pub fn new(frame: FrameId, target: MovingTarget, stiffness: Stiffness) -> Result<Self, FieldError> {
        stiffness.check("pose field")?;
        Ok(Self { name: "pose".into(), frame, reference: PoseFrame::world(), target, stiffness })
    }

    /// The paper's pose reach (Fig. 9): goal rotation under `gate`, isotropic K₃/B and K₄.
    pub fn reach(
        frame: FrameId,
        goal: &Rotation3<f64>,
        gate: GateId,
        k3_over_b: f64,
        k4: f64,
    ) -> Result<Self, FieldError> {
        let pi = rotation::rodrigues_from_rotation(goal)?;
        let target = MovingTarget::toward(gate, pi, Stiffness::isotropic(k3_over_b)?)?;
        Self::new(frame, target, Stiffness::isotropic(k4)?)
    }

    /// [`reach`](Self::reach) with ρ measured from the geodesic midpoint of the frame's rotation
    /// when the gesture begins and `goal` ([`PoseFrame::midpoint`]): any goal short of a half
    /// turn from the start, a flange turned over included, where the world's ρ diverges.
    pub fn reach_about_midpoint(
        frame: FrameId,
        goal: &Rotation3<f64>,
        gate: GateId,
        k3_over_b: f64,
        k4: f64,
    ) -> Result<Self, FieldError> {
        // The goal's ρ is set when the midpoint is (`begin`); until then the target aims at the
        // identity's ρ, 0.
        let field = Self::reach(frame, &Rotation3::identity(), gate, k3_over_b, k4)?;
        Ok(Self { reference: PoseFrame::midpoint(*goal), ..field })
    }

    /// Measures ρ relative to `reference` (targets must be expressed relative to it too).
    pub fn relative_to(mut self, reference: Rotation3<f64>) -> Self {
        self.reference = PoseFrame::fixed(reference);
        self
    }

    /// Renames the field.
    pub fn named(mut self, name: &str) -> Self {
        self.name = name.to_owned();
        self
    }

    fn rho(&self, state: &State) -> Result<Vector3<f64>, FieldError> {
        let r = &state.data.frame_pose(self.frame).rotation;
        match self.reference.rotation() {
            None => Ok(rotation::rodrigues_from_rotation(r)?),
            Some(reference) => Ok(rotation::rodrigues_from_rotation(&(reference.inverse() * r))?),
        }
    }

    /// A world vector in the reference frame: R_refᵀ v.
    fn to_reference(&self, v: Vector3<f64>) -> Vector3<f64> {
        self.reference.rotation().map_or(v, |r| r.inverse() * v)
    }

    /// A vector of the reference frame in world coordinates: R_ref v.
    fn to_world(&self, v: Vector3<f64>) -> Vector3<f64> {
        self.reference.rotation().map_or(v, |r| r * v)
    }

    /// A = G(ρ) R_refᵀ, with the frame's 6×n Jacobian in `jacobian`: J_ρ = A J_ω. `None` where ρ
    /// is undefined.
    fn rho_jacobian(&self, state: &State, jacobian: &mut Matrix6xX<f64>) -> Option<Matrix3<f64>> {
        let rho = self.rho(state).ok()?;
        let p = state.data.frame_position(self.frame);
        state.data.jacobian_into(state.model, self.frame, &p, jacobian);
        Some(
            rotation::rodrigues_rate(&rho)
                * self.reference.rotation().map_or(Matrix3::identity(), |r| *r.inverse().matrix()),
        )
    }
}

impl Field for PoseField {
    fn name(&self) -> &str {
        &self.name
    }
    fn gating(&self) -> Gating {
        Gating::Shared
    }
    fn stiffness_forms(&self) -> StiffnessForms {
        StiffnessForms::Factors
    }
    fn begin(&mut self, state: &State) -> Result<(), FieldError> {
        let start = state.data.frame_pose(self.frame).rotation;
        self.reference.begin(&self.name, &start, &mut self.target)?;
        let rho = self.rho(state)?;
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
        let rho = self.rho(state)?;
        let phi = self.stiffness.apply(&(self.target.value(clock) - rho));
        let moment = self.to_world(rotation::rodrigues_rate_transpose_times(&rho, &phi));
        state.data.add_moment_torques(state.model, self.frame, &moment, tau);
        Ok(())
    }
    fn add_stiffness(
        &self,
        state: &State,
        _: &Clock,
        _work: &mut FieldWork,
        jacobian: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        let Some(a) = self.rho_jacobian(state, jacobian) else { return };
        let jac = &*jacobian;
        add_quadratic(jac.ncols(), |j| a * jac.fixed_view::<3, 1>(3, j), &self.stiffness.matrix(), h);
    }
    fn add_stiffness_product(&self, state: &State, _: &Clock, _work: &mut FieldWork, v: &[f64], out: &mut [f64]) {
        // J_ρᵀ K (J_ρ v) with J_ρ = G R_refᵀ J_ω, as moments: two O(n) passes.
        let Ok(rho) = self.rho(state) else { return };
        let g = rotation::rodrigues_rate(&rho);
        let omega = self.to_reference(state.data.angular_velocity(state.model, self.frame, v));
        let moment = self.to_world(g.transpose() * self.stiffness.apply(&(g * omega)));
        state.data.add_moment_torques(state.model, self.frame, &moment, out);
    }
    fn add_stiffness_factors(
        &self,
        state: &State,
        _: &Clock,
        _work: &mut FieldWork,
        jacobian: &mut Matrix6xX<f64>,
        factors: &mut StiffnessFactors,
    ) {
        // L = J_ρ = G R_refᵀ J_ω, S = K.
        let Some(a) = self.rho_jacobian(state, jacobian) else { return };
        let jac = &*jacobian;
        factors.add_rank3(|j| a * jac.fixed_view::<3, 1>(3, j), &self.stiffness.matrix());
    }
    fn task(&self, state: &State, clock: &Clock) -> Option<TaskSample> {
        let rho = self.rho(state).ok()?;
        let goal = self.target.goal(clock.t);
        let error = rotation::rodrigues_angle_between(&goal, &rho);
        Some(TaskSample { kind: TaskKind::Pose, value: rho, moving_target: self.target.value(clock), goal, error })
    }
    fn task_velocity(&self, state: &State, qdot: &[f64]) -> Option<Vector3<f64>> {
        let rho = self.rho(state).ok()?;
        let omega = self.to_reference(state.data.angular_velocity(state.model, self.frame, qdot));
        Some(rotation::rodrigues_rate(&rho) * omega)
    }
    fn gates(&self) -> Vec<GateId> {
        self.target.gates()
    }
    fn reset(&mut self) {
        self.target.reset()
    }
    fn retarget(&mut self, clock: &Clock, gamma: &[f64], gate: GateId, goal: &Goal) -> Result<(), FieldError> {
        let Goal::Rotation(r) = goal else {
            return Err(invalid(&self.name, "a pose task takes a rotation as its goal".into()));
        };
        // The goal as ρ relative to the reference, like the target (Eq. 16).
        self.reference.retarget(clock, gamma, gate, r, &mut self.target)
    }
}

/// Eq. (10): a repulsive torque from both joint limits of every limited variable,
/// τᵢ = −K_RoM [exp((q − q_max)/Δq) − exp(−(q − q_min)/Δq)], Δq = (q_max − q_min)/γ.
/// Near zero in the middle of the range, it rises sharply near either limit: a soft barrier,
/// so a strong enough pull can still push a joint slightly past its limit.
#[derive(Debug, Clone)]
pub struct RangeOfMotion {
    k: f64,
    gamma: f64,
    /// e^(−γ), the product of the two barrier terms.
    exp_neg_gamma: f64,
    /// Whether the limits bound the body's whole flow ([`Field::bounds_flow`]).
    hard: bool,
}

/// Exponents are clamped here so that a joint far outside its range gets a huge but finite
/// torque (e^300 ≈ 2·10¹³⁰), never ∞ or NaN.
const MAX_EXPONENT: f64 = 300.0;

impl RangeOfMotion {
    /// K_RoM = `k`, γ = `gamma` (the paper: 1 and 50). The limits are hard: near one, no
    /// other field presses the joint through it ([`Field::bounds_flow`]).
    pub fn new(k: f64, gamma: f64) -> Result<Self, FieldError> {
        check_gain("range of motion", k)?;
        check_gain("range of motion", gamma)?;
        Ok(Self { k, gamma, exp_neg_gamma: (-gamma).exp(), hard: true })
    }

    /// Eq. (10) alone, as in the paper: a soft barrier, which a pull stronger than it (a goal,
    /// another constraint's barrier) pushes slightly past the limit. The paper's figures use it.
    pub fn soft(mut self) -> Self {
        self.hard = false;
        self
    }

    /// (e⁺, e⁻) = (exp((q − q_max)/Δq), exp(−(q − q_min)/Δq)) and 1/Δq, per limited variable.
    fn terms<'a>(&'a self, state: &'a State) -> impl Iterator<Item = (usize, f64, f64, f64)> + 'a {
        state.model.variables().iter().enumerate().filter_map(move |(i, v)| {
            let l = v.limits?;
            let range = l.upper - l.lower;
            if range <= 0.0 {
                return None;
            }
            // One division per joint (1/Δq), not three: they dominate the field's cost.
            let inv_dq = self.gamma / range;
            let q = state.q[i];
            // The two exponents always sum to −γ: one exp serves both. Take the larger one (the
            // nearer limit) directly; the other is e^(−γ) divided by it, with no overflow.
            let a = (q - l.upper) * inv_dq;
            let b = (l.lower - q) * inv_dq;
            // When even the larger term underflows (γ ≳ 1490 at mid-range), both are 0, not 0/0.
            let (up, down) = if a >= b {
                let up = a.min(MAX_EXPONENT).exp();
                (up, if up > 0.0 { self.exp_neg_gamma / up } else { 0.0 })
            } else {
                let down = b.min(MAX_EXPONENT).exp();
                (if down > 0.0 { self.exp_neg_gamma / down } else { 0.0 }, down)
            };
            Some((i, up, down, inv_dq))
        })
    }
}

impl RangeOfMotion {
    /// (variable, whether its nearer limit is the lower one, hold) for each limited variable
    /// within three decay lengths Δq of a limit: the hold a smoothstep of its margin, 1 at the
    /// limit.
    fn joint_holds<'a>(&'a self, state: &'a State) -> impl Iterator<Item = (usize, bool, f64)> + 'a {
        state.model.variables().iter().zip(state.q).enumerate().filter_map(move |(i, (v, q))| {
            let l = v.limits?;
            let reach = 3.0 * (l.upper - l.lower) / self.gamma;
            let x = (1.0 - l.margin(*q) / reach).clamp(0.0, 1.0);
            (reach > 0.0 && x > 0.0).then(|| (i, q - l.lower < l.upper - q, x * x * (3.0 - 2.0 * x)))
        })
    }
}

impl Field for RangeOfMotion {
    fn name(&self) -> &str {
        "range_of_motion"
    }
    fn gating(&self) -> Gating {
        Gating::Paced
    }
    /// 1 at or past a limit, 0 more than three decay lengths Δq inside every limit, smooth between
    /// (a smoothstep of the nearest joint's margin): a goal that pushes a joint against its limit
    /// then yields its Γ there ([`yield_push`](Field::yield_push)), and Eq. 10's barrier holds
    /// the joint at a bounded depth (against a goal under the full Γ, a paced barrier would
    /// give way by Δq·ln(1/(1 − ξ)), without bound at the deadline).
    fn hold(&self, state: &State, _work: &FieldWork) -> f64 {
        self.joint_holds(state).fold(0.0, |hold, (_, _, h)| hold.max(h))
    }
    /// Each joint near a limit yields on its own (the joints' limits are independent faces):
    /// a goal keeps its full Γ on every other joint, and on this one away from the limit.
    fn yield_push(&self, state: &State, _work: &FieldWork, _torques: &[f64], _hold: f64, push: &mut Push) {
        for (i, lower, hold) in self.joint_holds(state) {
            push.yield_joint(i, lower, hold);
        }
    }
    /// The joints' limits are the robot's: no other field presses a joint through them (unless
    /// [`soft`](RangeOfMotion::soft)).
    fn bounds_flow(&self) -> bool {
        self.hard
    }
    fn stiffness_forms(&self) -> StiffnessForms {
        StiffnessForms::Factors
    }
    fn add_torques(&self, state: &State, _: &Clock, _work: &mut FieldWork, tau: &mut [f64]) -> Result<(), FieldError> {
        for (i, up, down, _) in self.terms(state) {
            tau[i] -= self.k * (up - down);
        }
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
        // −∂τᵢ/∂qᵢ = K (e⁺ + e⁻)/Δq > 0: exact, and diagonal.
        for (i, up, down, inv_dq) in self.terms(state) {
            h[(i, i)] += self.k * (up + down) * inv_dq;
        }
    }
    fn add_stiffness_product(&self, state: &State, _: &Clock, _work: &mut FieldWork, v: &[f64], out: &mut [f64]) {
        for (i, up, down, inv_dq) in self.terms(state) {
            out[i] += self.k * (up + down) * inv_dq * v[i];
        }
    }
    fn add_stiffness_factors(
        &self,
        state: &State,
        _: &Clock,
        _work: &mut FieldWork,
        _: &mut Matrix6xX<f64>,
        f: &mut StiffnessFactors,
    ) {
        for (i, up, down, inv_dq) in self.terms(state) {
            f.add_diagonal(i, self.k * (up + down) * inv_dq);
        }
    }
}

/// A joint-space attractor to a rest posture: τ = k (q_rest − q). Cheap; useful to choose
/// among the redundant solutions (keep the elbow down, stay near a comfortable posture).
#[derive(Debug, Clone)]
pub struct PostureField {
    rest: Vec<f64>,
    k: f64,
}

impl PostureField {
    /// Attraction with stiffness `k` to `rest` (one value per DoF, checked at `begin`).
    pub fn new(rest: Vec<f64>, k: f64) -> Result<Self, FieldError> {
        check_gain("posture", k)?;
        if rest.iter().any(|x| !x.is_finite()) {
            return Err(invalid("posture", "rest posture is not finite".into()));
        }
        Ok(Self { rest, k })
    }
}

impl Field for PostureField {
    fn name(&self) -> &str {
        "posture"
    }
    fn gating(&self) -> Gating {
        Gating::Paced
    }
    fn stiffness_forms(&self) -> StiffnessForms {
        StiffnessForms::Factors
    }
    fn begin(&mut self, state: &State) -> Result<(), FieldError> {
        if self.rest.len() != state.model.dof() {
            return Err(invalid(
                "posture",
                format!("rest has {} values, the body {} DoF", self.rest.len(), state.model.dof()),
            ));
        }
        Ok(())
    }
    fn add_torques(&self, state: &State, _: &Clock, _work: &mut FieldWork, tau: &mut [f64]) -> Result<(), FieldError> {
        for ((t, r), q) in tau.iter_mut().zip(&self.rest).zip(state.q) {
            *t += self.k * (r - q);
        }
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
        for i in 0..state.model.dof() {
            h[(i, i)] += self.k;
        }
    }
    fn add_stiffness_product(&self, _: &State, _: &Clock, _work: &mut FieldWork, v: &[f64], out: &mut [f64]) {
        out.iter_mut().zip(v).for_each(|(o, x)| *o += self.k * x);
    }
    fn add_stiffness_factors(
        &self,
        state: &State,
        _: &Clock,
        _work: &mut FieldWork,
        _: &mut Matrix6xX<f64>,
        f: &mut StiffnessFactors,
    ) {
        (0..state.model.dof()).for_each(|i| f.add_diagonal(i, self.k));
    }
}
