//! The field trait and what a field sees.

use nalgebra::{DMatrix, Matrix6xX, Vector3};
use pmp_chain::{ChainError, Data, Model};

use crate::{Goal, StiffnessFactors};

/// Index of a gate in a scene. Fields and targets refer to gates by id. The scheduler owns
/// the gates themselves and tells fields their progress through a [`Clock`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct GateId(pub usize);

/// The progress of every gate of the scene at the instant a field is evaluated.
///
/// `sigma[g]` = σ_g = ∫Γ_g dt = −ln(1 − ξ_g(t)) ∈ [0, ∞] (exact, or as saturated by the paper's
/// Euler scheme). Moving targets are functions of σ (see [`MovingTarget`](crate::MovingTarget)).
#[derive(Debug, Clone, Copy)]
pub struct Clock<'a> {
    /// Time (s).
    pub t: f64,
    pub sigma: &'a [f64],
}

/// One body's state as a field sees it: its model, its kinematics already updated at `q`,
/// and `q` itself.
#[derive(Debug, Clone, Copy)]
pub struct State<'a> {
    pub model: &'a Model,
    pub data: &'a Data,
    pub q: &'a [f64],
}

/// What went wrong inside a field during a gesture.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FieldError {
    #[error(transparent)]
    Chain(#[from] ChainError),
    #[error("field `{field}`: {reason}")]
    Invalid { field: String, reason: String },
}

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

/// A force field on one body. It must be cheap, deterministic and allocation-free: it runs
/// at every derivative evaluation.
///
/// The torques of every field bound to one gate are summed, gated by Γ and spread by C:
/// q̇ = Γ C Σ τ (Eq. 18). A field reads everything it needs from [`State`] (forward
/// kinematics already done) and [`Clock`] (gate progress for its moving targets).
pub trait Field: Send + Sync + std::fmt::Debug {
    /// A short name for records and messages.
    fn name(&self) -> &str;

    /// Called once when a gesture starts from `state`, before any evaluation: a field may
    /// capture initial task values here (a moving target starts where the task is).
    fn begin(&mut self, state: &State) -> Result<(), FieldError> {
        let _ = state;
        Ok(())
    }

    /// τ += this field's joint torques.
    fn add_torques(&self, state: &State, clock: &Clock, tau: &mut [f64]) -> Result<(), FieldError>;

    /// H += an approximation of −∂τ/∂q (Gauss–Newton: for F = K(p_T − x), H = Jᵀ K J, symmetric
    /// positive semi-definite when K is; its eigenvalues must have non-negative real parts). Implicit integrators use it, and so does the saturation
    /// rule of the paper's Euler scheme. `jacobian` is a 6×dof scratch buffer. The default adds
    /// nothing: the field is then treated as non-stiff, which is correct but may cost steps.
    fn add_stiffness(&self, state: &State, clock: &Clock, jacobian: &mut Matrix6xX<f64>, h: &mut DMatrix<f64>) {
        let _ = (state, clock, jacobian, h);
    }

    /// out += H v for the stiffness H of [`add_stiffness`](Self::add_stiffness) (its
    /// Gauss–Newton part Jᵀ K J suffices), without forming H: O(n) instead of O(n²). The
    /// paper's Euler scheme uses it for its saturation rate, so that a step stays O(n) on long
    /// chains. Return `false` (the default) if the field does not provide it: the scheduler then
    /// forms H densely. A field without stiffness returns `true` and adds nothing.
    fn add_stiffness_product(&self, state: &State, clock: &Clock, v: &[f64], out: &mut [f64]) -> bool {
        let _ = (state, clock, v, out);
        false
    }

    /// factors += the stiffness of [`add_stiffness_product`](Self::add_stiffness_product) in
    /// factored form, a diagonal plus low-rank task rows (H = D + Lᵀ S L; for F = K(p_T − x),
    /// L = J and S = K). Long chains then solve their implicit stages exactly in O(n·r²)
    /// instead of iterating on products. `jacobian` is a 6×dof scratch buffer. Return `false`
    /// (the default) if the field does not provide it: the scheduler then iterates on its
    /// products. A field without stiffness returns `true` and adds nothing.
    fn add_stiffness_factors(
        &self,
        state: &State,
        clock: &Clock,
        jacobian: &mut Matrix6xX<f64>,
        factors: &mut StiffnessFactors,
    ) -> bool {
        let _ = (state, clock, jacobian, factors);
        false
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
}

/// A boxed field is a field: code that chooses its fields at run time (a scenario's extra
/// fields, a Python callable) binds them as `Box<dyn Field>`.
impl<F: Field + ?Sized> Field for Box<F> {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn begin(&mut self, state: &State) -> Result<(), FieldError> {
        (**self).begin(state)
    }
    fn add_torques(&self, state: &State, clock: &Clock, tau: &mut [f64]) -> Result<(), FieldError> {
        (**self).add_torques(state, clock, tau)
    }
    fn add_stiffness(&self, state: &State, clock: &Clock, jacobian: &mut Matrix6xX<f64>, h: &mut DMatrix<f64>) {
        (**self).add_stiffness(state, clock, jacobian, h)
    }
    fn add_stiffness_product(&self, state: &State, clock: &Clock, v: &[f64], out: &mut [f64]) -> bool {
        (**self).add_stiffness_product(state, clock, v, out)
    }
    fn add_stiffness_factors(
        &self,
        state: &State,
        clock: &Clock,
        jacobian: &mut Matrix6xX<f64>,
        factors: &mut StiffnessFactors,
    ) -> bool {
        (**self).add_stiffness_factors(state, clock, jacobian, factors)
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
