//! What every field and moving target is evaluated with: gate ids, the gates' progress
//! ([`Clock`]), one body's state ([`State`]), and what can go wrong ([`FieldError`]). It sits
//! below both `field` (the traits) and `target` (block A), which use it and not each other's.

use pmp_chain::{ChainError, Data, Model};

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

/// How a gate drives a field bound to it.
///
/// The paper sums every field under one Γ (Eq. 11). Γ diverges at the deadline, which is what
/// lands a goal attractor exactly on time; it also multiplies a barrier still pushing then, and
/// the posture jumps by a finite amount in the last instant (a Panda past a ball: 170 rad/s in
/// the last 5 ms). A field that is not a goal attractor is therefore *paced*: it moves with the
/// gate's rate ξ̇ = Γ·(1 − ξ) = Γ·e^(−σ) (Eq. A1's bell), which is Γ while the gesture starts
/// and falls smoothly to 0 at the deadline. The attractor, under the full Γ, then wins the last
/// instant: the redundancy absorbs the barrier, the goal is reached, and q̇, q̈ end at 0. A
/// constraint at its limit ([`Field::hold`](crate::Field::hold)) holds its body's goals back to
/// its own ξ̇, so that a goal it forbids cannot push through it either.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Gating {
    /// Weight Γ(t): a goal attractor, Eq. 11 as written. Its error vanishes at the deadline.
    Shared,
    /// Weight ξ̇(t) = Γ·e^(−σ) on a terminal gate (Γ itself on a constant gate): a constraint
    /// (range of motion, obstacles, self- and body-collision, a posture preference).
    Paced,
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
