//! The field trait, how a field gives its stiffness, and its per-simulation workspace.

use std::any::Any;

use nalgebra::{DMatrix, Matrix6xX, Vector3};
use pmp_chain::{FrameId, Model};

use crate::{Clock, FieldError, GateId, Gating, Goal, Push, State, StiffnessFactors};

/// The kind of task a field serves, for records and reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TaskKind {
    /// A point position (m).
    Position,
    /// An orientation, as a Rodrigues vector; errors are angles (rad).
    Pose,
    /// Anything else (the error's unit is the field's).
    Other,
}

/// A task's value and errors at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskSample {
    pub kind: TaskKind,
    /// The task value x(q) (a position, a Rodrigues vector, …).
    pub value: Vector3<f64>,
    /// The moving target p_T(t) of block A.
    pub moving_target: Vector3<f64>,
    /// The final target P_T.
    pub goal: Vector3<f64>,
    /// Distance from x(q) to the goal: metres for positions, the rotation angle in radians
    /// for poses.
    pub error: f64,
}

/// How a field gives its stiffness H ≈ −∂τ/∂q. The scheduler asks once, when a simulation is
/// built ([`Field::stiffness_forms`]), and picks its linear algebra from the answer: the dense
/// n×n H, products H v (O(n)), or the factored form D + Lᵀ S L (the exact Woodbury solve on
/// long chains).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StiffnessForms {
    /// The field has no stiffness: every stiffness method adds nothing, and the field never
    /// holds a body back from a matrix-free solve.
    None,
    /// Only the dense H of [`Field::add_stiffness`] (the default).
    #[default]
    Dense,
    /// The dense H and its products ([`Field::add_stiffness_product`]).
    Products,
    /// The dense H, its products and its factors ([`Field::add_stiffness_factors`]).
    Factors,
}

impl StiffnessForms {
    /// Whether [`Field::add_stiffness_product`] gives the field's whole stiffness.
    pub fn products(self) -> bool {
        !matches!(self, StiffnessForms::Dense)
    }

    /// Whether [`Field::add_stiffness_factors`] gives the field's whole stiffness.
    pub fn factors(self) -> bool {
        matches!(self, StiffnessForms::None | StiffnessForms::Factors)
    }
}

/// A field's own scratch for one simulation, made once by [`Field::make_work`] and handed back
/// to every compute call, so that a field (which is `&self`, `Send + Sync` and may be shared
/// by many simulations) can keep buffers or warm starts without allocating per call. Empty by
/// default (no allocation); a field that needs one stores any `Send + Sync` value and gets it
/// back with [`get_mut`](Self::get_mut).
#[derive(Default)]
pub struct FieldWork(Option<Box<dyn Any + Send + Sync>>);

impl FieldWork {
    /// A workspace holding `scratch`.
    pub fn new<T: Any + Send + Sync>(scratch: T) -> Self {
        Self(Some(Box::new(scratch)))
    }

    /// The scratch, if this workspace holds a `T`.
    pub fn get_mut<T: Any>(&mut self) -> Option<&mut T> {
        self.0.as_mut()?.downcast_mut()
    }

    /// The scratch, read-only.
    pub fn get<T: Any>(&self) -> Option<&T> {
        self.0.as_ref()?.downcast_ref()
    }
}

impl std::fmt::Debug for FieldWork {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.is_some() { "FieldWork(..)" } else { "FieldWork(empty)" })
    }
}

/// A force field on one body. It must be cheap, deterministic and allocation-free: it runs
/// at every derivative evaluation.
///
/// The torques of every field bound to one gate are summed, gated by Γ and spread by C:
/// q̇ = Γ C Σ τ (Eq. 18). A field reads everything it needs from [`State`] (forward
/// kinematics already done) and [`Clock`] (gate progress for its moving targets).
///
/// **Capabilities and workspace.** A simulation asks a field once, when it is built, which
/// forms of its stiffness it gives ([`stiffness_forms`](Self::stiffness_forms)), and makes its
/// workspace ([`make_work`](Self::make_work)); every compute call then gets that workspace as
/// `&mut FieldWork`. (Before, `add_stiffness_product` and `add_stiffness_factors` returned
/// `bool`, "do I provide this", and the scheduler probed them with scratch vectors; they now
/// return `()`, and a field that overrides them says so in `stiffness_forms`.)
pub trait Field: Send + Sync + std::fmt::Debug {
    /// A short name for records and messages.
    fn name(&self) -> &str;

    /// How its gate drives it: [`Gating::Shared`] (Γ, Eq. 11) for a goal attractor,
    /// [`Gating::Paced`] (ξ̇) for a constraint that must not make the posture jump at the
    /// deadline. No default: a field says which it is. A scene may override it
    /// (pmp-synergy's `Scene::set_gating`).
    fn gating(&self) -> Gating;

    /// How near a paced constraint is to being broken at `state`, in [0, 1], asked right after
    /// [`add_torques`](Self::add_torques) at that state (so that it may read what that left in
    /// `work`): 0 while it is clear, 1 at its limit. With a hold above 0 the constraint takes
    /// its share out of the goals' [`Push`] ([`yield_push`](Self::yield_push)). The default, 0,
    /// never yields anything.
    fn hold(&self, state: &State, work: &FieldWork) -> f64 {
        let _ = (state, work);
        0.0
    }

    /// Takes out of the goals' `push` on this body (what their Γ adds beyond the pace ξ̇) the
    /// part that would close this constraint's clearance, in proportion to `hold` (its
    /// [`hold`](Self::hold), above 0), at `state`, right after `hold`. `torques` are the
    /// field's own torques at that state, unweighted: the direction in which its clearance
    /// grows. A goal that a constraint forbids then cannot push through it as Γ diverges (its
    /// push into it is paced like the constraint, Eq. 11's balance between the two holding,
    /// and nothing is squeezed into the deadline's last instant; the report says "not
    /// reached"), while it keeps its Γ along the constraint and away from it: all of it where
    /// the constraints took little of its push, less where they took most (the scheduler keeps
    /// 1 − hold·(taken/push)² of what is left, so that the remainder of a goal pressing into
    /// curved constraints, tangent to them, is not squeezed into the deadline's last instant).
    ///
    /// The default yields along `torques` ([`Push::yield_along`]): exact for a constraint
    /// with one active face. A field with several independent ones (the range of motion's
    /// joints) yields to each.
    fn yield_push(&self, state: &State, work: &FieldWork, torques: &[f64], hold: f64, push: &mut Push) {
        let _ = (state, work);
        push.yield_along(torques, hold);
    }

    /// Whether this constraint bounds the body's whole flow, not only the goals' push: once
    /// every field and coupling has added its torques, a field that says so and holds (its
    /// [`hold`](Self::hold) above 0) yields the body's summed torque too
    /// ([`yield_push`](Self::yield_push) on it), so that no other field, a constraint's paced
    /// barrier included, presses through it. The range of motion does: a robot's joint limits
    /// are hard, and two paced barriers pressed against each other (a balance leaning a waist
    /// into its limit) would otherwise settle where both give way. The default: false.
    fn bounds_flow(&self) -> bool {
        false
    }

    /// Which forms of its stiffness the field gives, asked once per simulation. The default,
    /// [`StiffnessForms::Dense`], suits a field that overrides only
    /// [`add_stiffness`](Self::add_stiffness) (or nothing).
    fn stiffness_forms(&self) -> StiffnessForms {
        StiffnessForms::Dense
    }

    /// The field's workspace for one simulation of a body of `model`, made once when the
    /// simulation is built. The default is empty.
    fn make_work(&self, model: &Model) -> FieldWork {
        let _ = model;
        FieldWork::default()
    }

    /// Called once when a gesture starts from `state`, before any evaluation: a field may
    /// capture initial task values here (a moving target starts where the task is).
    fn begin(&mut self, state: &State) -> Result<(), FieldError> {
        let _ = state;
        Ok(())
    }

    /// Forgets every change of goal ([`retarget`](Self::retarget)): the field as built, before
    /// a gesture is run again from its start (re-timed to keep a robot's rate limits). A field
    /// that overrides `retarget` overrides this; the default does nothing.
    fn reset(&mut self) {}

    /// τ += this field's joint torques.
    fn add_torques(
        &self,
        state: &State,
        clock: &Clock,
        work: &mut FieldWork,
        tau: &mut [f64],
    ) -> Result<(), FieldError>;

    /// H += an approximation of −∂τ/∂q (Gauss–Newton: for F = K(p_T − x), H = Jᵀ K J, symmetric
    /// positive semi-definite when K is; its eigenvalues must have non-negative real parts).
    /// Implicit integrators use it, and so does the saturation rule of the paper's Euler
    /// scheme. `jacobian` is a 6×dof scratch buffer. The default adds nothing: the field is
    /// then treated as non-stiff, which is correct but may cost steps.
    fn add_stiffness(
        &self,
        state: &State,
        clock: &Clock,
        work: &mut FieldWork,
        jacobian: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        let _ = (state, clock, work, jacobian, h);
    }

    /// out += H v for the stiffness H of [`add_stiffness`](Self::add_stiffness) (its
    /// Gauss–Newton part Jᵀ K J suffices), without forming H: O(n) instead of O(n²). The
    /// paper's Euler scheme uses it for its saturation rate, so that a step stays O(n) on long
    /// chains. Called only if [`stiffness_forms`](Self::stiffness_forms) says
    /// [`products`](StiffnessForms::products) (else the scheduler forms H densely). The
    /// default adds nothing.
    fn add_stiffness_product(&self, state: &State, clock: &Clock, work: &mut FieldWork, v: &[f64], out: &mut [f64]) {
        let _ = (state, clock, work, v, out);
    }

    /// factors += the stiffness of [`add_stiffness_product`](Self::add_stiffness_product) in
    /// factored form, a diagonal plus low-rank task rows (H = D + Lᵀ S L; for F = K(p_T − x),
    /// L = J and S = K). Long chains then solve their implicit stages exactly in O(n·r²)
    /// instead of iterating on products. `jacobian` is a 6×dof scratch buffer. Called only if
    /// [`stiffness_forms`](Self::stiffness_forms) says [`factors`](StiffnessForms::factors)
    /// (else the scheduler iterates on products). The default adds nothing.
    fn add_stiffness_factors(
        &self,
        state: &State,
        clock: &Clock,
        work: &mut FieldWork,
        jacobian: &mut Matrix6xX<f64>,
        factors: &mut StiffnessFactors,
    ) {
        let _ = (state, clock, work, jacobian, factors);
    }

    /// The task this field serves, for records and the final report (`None` for fields that
    /// serve no target, such as range of motion).
    fn task(&self, state: &State, clock: &Clock) -> Option<TaskSample> {
        let _ = (state, clock);
        None
    }

    /// ẋ = J q̇ of the task, for records (speed profiles). `None` if not applicable.
    fn task_velocity(&self, state: &State, qdot: &[f64]) -> Option<Vector3<f64>> {
        let _ = (state, qdot);
        None
    }

    /// The gates this field's targets depend on, besides the gate it is bound to (strokes).
    fn gates(&self) -> Vec<GateId> {
        Vec::new()
    }

    /// Changes the task's goal in mid-gesture: its moving target continues from its current
    /// value and velocity toward `goal`, and arrives when `gate` closes (see
    /// [`MovingTarget::retarget`](crate::MovingTarget::retarget)). `clock` is now, `gamma[g]`
    /// each gate's Γ now. The default refuses: the field has no goal to change.
    fn retarget(&mut self, clock: &Clock, gamma: &[f64], gate: GateId, goal: &Goal) -> Result<(), FieldError> {
        let _ = (clock, gamma, gate, goal);
        Err(FieldError::Invalid { field: self.name().to_owned(), reason: "it has no goal to change".into() })
    }

    /// Takes up (`carried`) or puts down the shapes this field keeps on `frame`: a tool held
    /// from a time, or let go of (a hand-over). Returns whether any shape changed: the caller
    /// then gives the field a fresh workspace, since what it remembered of the last state (a
    /// memo of proximities, warm starts) no longer holds. Every shape is carried as built, and
    /// [`reset`](Self::reset) carries them all again. The default has no shapes: `false`.
    fn carry(&mut self, frame: FrameId, carried: bool) -> bool {
        let _ = (frame, carried);
        false
    }
}

/// A boxed field is a field: code that chooses its fields at run time (a scenario's extra
/// fields, a Python callable) binds them as `Box<dyn Field>`.
impl<F: Field + ?Sized> Field for Box<F> {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn gating(&self) -> Gating {
        (**self).gating()
    }
    fn hold(&self, state: &State, work: &FieldWork) -> f64 {
        (**self).hold(state, work)
    }
    fn yield_push(&self, state: &State, work: &FieldWork, torques: &[f64], hold: f64, push: &mut Push) {
        (**self).yield_push(state, work, torques, hold, push)
    }
    fn bounds_flow(&self) -> bool {
        (**self).bounds_flow()
    }
    fn stiffness_forms(&self) -> StiffnessForms {
        (**self).stiffness_forms()
    }
    fn make_work(&self, model: &Model) -> FieldWork {
        (**self).make_work(model)
    }
    fn begin(&mut self, state: &State) -> Result<(), FieldError> {
        (**self).begin(state)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
    fn carry(&mut self, frame: FrameId, carried: bool) -> bool {
        (**self).carry(frame, carried)
    }
    fn add_torques(
        &self,
        state: &State,
        clock: &Clock,
        work: &mut FieldWork,
        tau: &mut [f64],
    ) -> Result<(), FieldError> {
        (**self).add_torques(state, clock, work, tau)
    }
    fn add_stiffness(
        &self,
        state: &State,
        clock: &Clock,
        work: &mut FieldWork,
        jacobian: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        (**self).add_stiffness(state, clock, work, jacobian, h)
    }
    fn add_stiffness_product(&self, state: &State, clock: &Clock, work: &mut FieldWork, v: &[f64], out: &mut [f64]) {
        (**self).add_stiffness_product(state, clock, work, v, out)
    }
    fn add_stiffness_factors(
        &self,
        state: &State,
        clock: &Clock,
        work: &mut FieldWork,
        jacobian: &mut Matrix6xX<f64>,
        factors: &mut StiffnessFactors,
    ) {
        (**self).add_stiffness_factors(state, clock, work, jacobian, factors)
    }
    fn task(&self, state: &State, clock: &Clock) -> Option<TaskSample> {
        (**self).task(state, clock)
    }
    fn task_velocity(&self, state: &State, qdot: &[f64]) -> Option<Vector3<f64>> {
        (**self).task_velocity(state, qdot)
    }
    fn gates(&self) -> Vec<GateId> {
        (**self).gates()
    }
    fn retarget(&mut self, clock: &Clock, gamma: &[f64], gate: GateId, goal: &Goal) -> Result<(), FieldError> {
        (**self).retarget(clock, gamma, gate, goal)
    }
}
