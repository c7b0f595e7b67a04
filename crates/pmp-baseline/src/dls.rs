//! Damped least squares: one allocation-free step ([`DlsStep`]) and an iterative solver with
//! joint-limit clamping ([`DlsSolver`]).
//!
//! With J the m×n task Jacobian of the tip (m = 6 for a pose, 3 for a position), e the task
//! error and λ the damping, the damped least-squares step is the minimiser of
//! ‖J Δq − e‖² + λ²‖Δq‖². It has two algebraically equal closed forms:
//!
//! * **task space** ([`Form::TaskSpace`]): Δq = Jᵀ (J Jᵀ + λ²I_m)⁻¹ e, an m×m Cholesky;
//!   forming J Jᵀ costs O(n·m²), the solve O(m³);
//! * **joint space** ([`Form::JointSpace`]): Δq = (JᵀJ + λ²I_n)⁻¹ Jᵀ e, an n×n Cholesky;
//!   forming JᵀJ costs O(n²·m), the factorisation O(n³/3).
//!
//! [`Form::Auto`] picks the smaller system: task space whenever n ≥ m (ties go to task space:
//! the systems are then the same size), joint space only for n < m.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt;
use faer::linalg::matmul::matmul;
use faer::linalg::matmul::triangular::{self, BlockStructure};
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Accum, MatMut, MatRef, Par};
use nalgebra::{Matrix6xX, UnitQuaternion, Vector3, Vector6};
use pmp_chain::{Data, FrameId, Model, OptionError, Pose};
pub use pmp_reach::Mode;

use crate::BaselineError;

/// Which closed form of the damped least-squares step to use (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    /// The cheaper one for the model's size: [`TaskSpace`](Self::TaskSpace) when n ≥ m,
    /// [`JointSpace`](Self::JointSpace) otherwise.
    Auto,
    /// Δq = Jᵀ (J Jᵀ + λ²I)⁻¹ e: an m×m solve, O(n·m²).
    TaskSpace,
    /// Δq = (JᵀJ + λ²I)⁻¹ Jᵀ e: an n×n solve, O(n³).
    JointSpace,
}

impl Form {
    /// The concrete form for `rows` task rows and `dof` joints ([`Auto`](Self::Auto) resolved;
    /// the others unchanged).
    pub fn resolve(self, rows: usize, dof: usize) -> Form {
        match self {
            Form::Auto if dof >= rows => Form::TaskSpace,
            Form::Auto => Form::JointSpace,
            other => other,
        }
    }

    /// A short name for reports: `"auto"`, `"task_space"` or `"joint_space"`.
    pub fn name(self) -> &'static str {
        match self {
            Form::Auto => "auto",
            Form::TaskSpace => "task_space",
            Form::JointSpace => "joint_space",
        }
    }
}

/// Settings of a damped least-squares step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DlsOptions {
    /// Pose (6 rows) or position (3 rows): the same choice as a PMP reach's.
    pub mode: Mode,
    /// The damping λ (> 0): trades tracking accuracy for bounded steps near singularities.
    pub damping: f64,
    /// The step gain α (> 0): q ← q + α Δq.
    pub gain: f64,
    /// Which closed form to use.
    pub form: Form,
}

impl DlsOptions {
    /// Checks the damping and the gain (both finite and > 0).
    pub fn validate(&self) -> Result<(), OptionError> {
        OptionError::positive("damping", self.damping)?;
        OptionError::positive("gain", self.gain)?;
        Ok(())
    }
}

impl Default for DlsOptions {
    /// A pose task, λ = 0.05 (a common choice for arms of about a metre), α = 1, [`Form::Auto`].
    fn default() -> Self {
        Self { mode: Mode::Pose, damping: 0.05, gain: 1.0, form: Form::Auto }
    }
}

/// The size of a task error e: its position part (m) and its orientation part (rad; 0 for a
/// position task).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskError {
    /// ‖p_goal − p_tip‖ (m).
    pub position: f64,
    /// The angle of R_goal R_tipᵀ (rad), 0 for a [`Mode::Position`] task.
    pub orientation: f64,
}

/// A preallocated damped least-squares workspace for one model and tip frame.
///
/// [`new`](Self::new) allocates everything (the kinematics workspace, the 6×n Jacobian, the
/// Gram matrix of the chosen form and faer's scratch memory); [`step`](Self::step) then
/// allocates nothing: it runs `Data::update`, `Data::jacobian_into`, forms the Gram matrix
/// with faer, factors it in place (Cholesky LLᵀ) and updates q.
pub struct DlsStep {
    model: Model,
    tip: FrameId,
    options: DlsOptions,
    /// The resolved form (never [`Form::Auto`]).
    form: Form,
    data: Data,
    /// 6×n, column-major: a position task views its first 3 rows with column stride 6.
    jacobian: Matrix6xX<f64>,
    /// The error e (m entries used).
    error: Vector6<f64>,
    /// The k×k Gram matrix, column-major (k = m or n); only its lower triangle is used.
    gram: Vec<f64>,
    /// The task-space solve's right-hand side, then its solution y (m entries).
    task_rhs: Vec<f64>,
    /// Δq before the gain (n entries).
    delta: Vec<f64>,
    /// faer's scratch for the factorisation and the solve.
    stack: MemBuffer,
}

impl std::fmt::Debug for DlsStep {
    // By hand: faer's scratch buffer has no Debug, and the buffers are noise anyway.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DlsStep")
            .field("model", &self.model.name())
            .field("dof", &self.model.dof())
            .field("tip", &self.tip)
            .field("options", &self.options)
            .field("form", &self.form)
            .finish_non_exhaustive()
    }
}

impl DlsStep {
    /// A workspace for `model`, solving `options.mode` at frame `tip`.
    ///
    /// Rejects a non-positive or non-finite damping or gain. The joint-space form allocates an
    /// n×n matrix (8·n² bytes), the task-space form an m×m one.
    pub fn new(model: Model, tip: FrameId, options: DlsOptions) -> Result<Self, BaselineError> {
        options.validate()?;
        let (m, n) = (options.mode.rows(), model.dof());
        let form = options.form.resolve(m, n);
        let k = match form {
            Form::JointSpace => n,
            _ => m,
        };
        let req = StackReq::or(
            llt::factor::cholesky_in_place_scratch::<f64>(k, Par::Seq, Default::default()),
            llt::solve::solve_in_place_scratch::<f64>(k, 1, Par::Seq),
        );
        Ok(Self {
            data: Data::new(&model),
            jacobian: Matrix6xX::zeros(n),
            error: Vector6::zeros(),
            gram: vec![0.0; k * k],
            task_rhs: vec![0.0; m],
            delta: vec![0.0; n],
            stack: MemBuffer::new(req),
            model,
            tip,
            options,
            form,
        })
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The tip frame.
    pub fn tip(&self) -> FrameId {
        self.tip
    }

    /// The options it was built with.
    pub fn options(&self) -> &DlsOptions {
        &self.options
    }

    /// The form in use ([`Form::Auto`] resolved for this model's size).
    pub fn form(&self) -> Form {
        self.form
    }

    /// One damped least-squares step toward `goal` (a position task reads only its
    /// translation): q ← q + α Δq. Returns the task error at the q it was given.
    /// Allocation-free. Equivalent to [`linearize`](Self::linearize) then
    /// [`apply`](Self::apply).
    pub fn step(&mut self, q: &mut [f64], goal: &Pose) -> Result<TaskError, BaselineError> {
        let e = self.linearize(q, goal)?;
        self.apply(q)?;
        Ok(e)
    }

    /// Forward kinematics, the Jacobian J and the error e at `q`: the first half of a step.
    /// The orientation error is the rotation vector (axis · angle) of R_goal R_tipᵀ, in the
    /// world frame like the Jacobian's angular rows.
    pub fn linearize(&mut self, q: &[f64], goal: &Pose) -> Result<TaskError, BaselineError> {
        self.data.update(&self.model, q)?;
        let tip = self.data.frame_pose(self.tip);
        let p = tip.translation.vector;
        let dp = goal.translation.vector - p;
        let dr = match self.options.mode {
            // Through the unit quaternion (atan2 of its parts): Rotation3::scaled_axis takes
            // the acos of the trace, which is NaN when rounding puts it a hair above 3.
            Mode::Pose => {
                UnitQuaternion::from_rotation_matrix(&(goal.rotation * tip.rotation.transpose())).scaled_axis()
            }
            Mode::Position => Vector3::zeros(),
        };
        self.error.fixed_rows_mut::<3>(0).copy_from(&dp);
        self.error.fixed_rows_mut::<3>(3).copy_from(&dr);
        self.data.jacobian_into(&self.model, self.tip, &p.into(), &mut self.jacobian);
        Ok(TaskError { position: dp.norm(), orientation: dr.norm() })
    }

    /// Solves for Δq at the last [`linearize`](Self::linearize) and applies q ← q + α Δq:
    /// the second half of a step. Allocation-free.
    pub fn apply(&mut self, q: &mut [f64]) -> Result<(), BaselineError> {
        let (m, n) = (self.options.mode.rows(), self.model.dof());
        if q.len() != n {
            return Err(pmp_chain::ChainError::DofMismatch { expected: n, got: q.len() }.into());
        }
        let lambda2 = self.options.damping * self.options.damping;
        // J (m×n) is a strided view of the 6×n nalgebra matrix: no copy.
        let j = MatRef::from_column_major_slice_with_stride(self.jacobian.as_slice(), m, n, 6);
        let e = MatRef::from_column_major_slice(&self.error.as_slice()[..m], m, 1);
        let stack = MemStack::new(&mut self.stack);
        match self.form {
            Form::JointSpace => {
                let mut a = MatMut::from_column_major_slice_mut(&mut self.gram, n, n);
                damped_cholesky(a.rb_mut(), j.transpose(), lambda2, stack)?;
                let mut g = MatMut::from_column_major_slice_mut(&mut self.delta, n, 1);
                matmul(g.rb_mut(), Accum::Replace, j.transpose(), e, 1.0, Par::Seq);
                llt::solve::solve_in_place(a.rb(), g, Par::Seq, stack);
            }
            Form::TaskSpace | Form::Auto => {
                let mut a = MatMut::from_column_major_slice_mut(&mut self.gram, m, m);
                damped_cholesky(a.rb_mut(), j, lambda2, stack)?;
                self.task_rhs.copy_from_slice(&self.error.as_slice()[..m]);
                let mut y = MatMut::from_column_major_slice_mut(&mut self.task_rhs, m, 1);
                llt::solve::solve_in_place(a.rb(), y.rb_mut(), Par::Seq, stack);
                let mut dq = MatMut::from_column_major_slice_mut(&mut self.delta, n, 1);
                matmul(dq.rb_mut(), Accum::Replace, j.transpose(), y.rb(), 1.0, Par::Seq);
            }
        }
        let alpha = self.options.gain;
        q.iter_mut().zip(&self.delta).for_each(|(q, d)| *q += alpha * d);
        Ok(())
    }

    /// Δq of the last step, before the gain α.
    pub fn delta(&self) -> &[f64] {
        &self.delta
    }

    /// The 6×n world-aligned Jacobian of the last step (a position task uses its first 3 rows).
    pub fn jacobian(&self) -> &Matrix6xX<f64> {
        &self.jacobian
    }

    /// The error e of the last step: position error, then the orientation error as a rotation
    /// vector (zero for a position task).
    pub fn error(&self) -> &Vector6<f64> {
        &self.error
    }
}

/// a += s·I on the diagonal (the damping λ²I).
/// a ← the Cholesky factor (lower) of x xᵀ + λ²I, in place: the damped Gram matrix of either
/// form (x = J for task space, x = Jᵀ for joint space).
fn damped_cholesky(
    mut a: MatMut<'_, f64>,
    x: MatRef<'_, f64>,
    lambda2: f64,
    stack: &mut MemStack,
) -> Result<(), BaselineError> {
    // Only the lower triangle: the Cholesky reads no more, and it halves the Gram product.
    triangular::matmul(
        a.rb_mut(),
        BlockStructure::TriangularLower,
        Accum::Replace,
        x,
        BlockStructure::Rectangular,
        x.transpose(),
        BlockStructure::Rectangular,
        1.0,
        Par::Seq,
    );
    for i in 0..a.nrows() {
        a[(i, i)] += lambda2;
    }
    llt::factor::cholesky_in_place(a, Default::default(), Par::Seq, stack, Default::default())
        .map(|_| ())
        .map_err(|err| BaselineError::Factorization(format!("{err:?}")))
}

/// Clamps every limited variable of `model` into its range: the standard way a DLS solver
/// keeps to joint limits.
pub fn clamp_to_limits(model: &Model, q: &mut [f64]) {
    for (x, v) in q.iter_mut().zip(model.variables()) {
        if let Some(l) = v.limits {
            *x = x.clamp(l.lower, l.upper);
        }
    }
}

/// What [`DlsSolver::solve`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct DlsSolution {
    /// The final configuration (within the joint limits).
    pub q: Vec<f64>,
    /// Steps taken.
    pub iterations: usize,
    /// Whether the final error is within the tolerance.
    pub converged: bool,
    /// The task error at the start and after each step: `iterations + 1` entries, the last
    /// being the error at `q`.
    pub errors: Vec<TaskError>,
}

impl DlsSolution {
    /// The error at the final configuration.
    pub fn final_error(&self) -> TaskError {
        *self.errors.last().expect("a solution holds at least the initial error")
    }
}

/// Iterative damped least-squares IK: steps of [`DlsStep`], each followed by clamping to the
/// joint limits, until the error is within tolerance or the iterations run out.
#[derive(Debug)]
pub struct DlsSolver {
    step: DlsStep,
}

impl DlsSolver {
    /// A solver for `options.mode` at frame `tip` of `model`.
    pub fn new(model: Model, tip: FrameId, options: DlsOptions) -> Result<Self, BaselineError> {
        Ok(Self { step: DlsStep::new(model, tip, options)? })
    }

    /// The underlying step workspace.
    pub fn step(&self) -> &DlsStep {
        &self.step
    }

    /// Iterates from `q0` (clamped first) toward `target` for at most `max_iters` steps.
    /// Converged means position error ≤ `tol` (m) and, for a pose task, orientation error
    /// ≤ `tol` (rad). Allocates only the returned solution.
    pub fn solve(
        &mut self,
        target: &Pose,
        q0: &[f64],
        max_iters: usize,
        tol: f64,
    ) -> Result<DlsSolution, BaselineError> {
        let mut q = q0.to_vec();
        clamp_to_limits(&self.step.model, &mut q);
        let mut errors = Vec::with_capacity(max_iters.min(10_000) + 1);
        let mut iterations = 0;
        loop {
            // linearize gives the error at q; apply reuses that J, so each iteration runs the
            // forward kinematics once.
            let e = self.step.linearize(&q, target)?;
            errors.push(e);
            let converged = e.position <= tol && e.orientation <= tol;
            if converged || iterations == max_iters {
                return Ok(DlsSolution { q, iterations, converged, errors });
            }
            self.step.apply(&mut q)?;
            clamp_to_limits(&self.step.model, &mut q);
            iterations += 1;
        }
    }
}
