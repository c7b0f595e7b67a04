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
