//! Typed errors of scenes and gestures.

use pmp_chain::{ChainError, OptionError};
use pmp_field::FieldError;

use crate::GateError;

/// Everything that can go wrong when a scene is built or a gesture runs.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SynergyError {
    #[error("body `{body}`: {source}")]
    Body { body: String, source: ChainError },
    #[error("no body with index {0}")]
    UnknownBody(usize),
    #[error("field `{field}` refers to gate {gate}, which the scene does not have")]
    UnknownGate { field: String, gate: usize },
    #[error("coupling field `{field}` binds body `{body}` to itself (use a single-body field)")]
    SameBody { field: String, body: String },
    #[error("compliance of body `{body}`: {reason}")]
    Compliance { body: String, reason: String },
    /// A body's rate limit out of its range (`key`: `velocity`, `acceleration[3]`…).
    #[error("limits of body `{body}`: `{key}` = {value}: {reason}")]
    Limit { body: String, key: String, value: f64, reason: String },
    /// A [`Stance`](crate::Stance) that cannot be stood on.
    #[error("stance: {reason}")]
    Stance { reason: String },
    /// [`Simulation::step`](crate::Simulation::step) on a scene whose bodies have rate limits,
    /// before [`Simulation::fit`](crate::Simulation::fit) timed the gesture to keep them.
    #[error("body `{body}` has rate limits: call Simulation::fit before stepping, so that the gesture keeps them")]
    NotFitted { body: String },
    #[error(transparent)]
    Gate(#[from] GateError),
    #[error("field `{field}` on body `{body}`: {source}")]
    Field { body: String, field: String, source: FieldError },
    /// An option out of its range: an integrator's step or tolerance, a `step`'s `dt`, a run's
    /// end time or record interval, a scheduled time.
    #[error(transparent)]
    Option(#[from] OptionError),
    #[error("the gesture has no end: give a duration (only constant gates, or none)")]
    NoDuration,
    /// An integration step failed at time `t`, for the reason `source`.
    #[error("integration failed at t = {t} s: {source}")]
    StepFailed {
        t: f64,
        #[source]
        source: StepError,
    },
    /// A record has no trace of the task a reader needs (`field`: the field's name).
    #[error("the record has no trace of task `{field}`")]
    NoTrace { field: String },
    /// A record has fewer samples than its reader needs.
    #[error("the record has {samples} samples, at least {needed} needed")]
    TooFewSamples { samples: usize, needed: usize },
    #[error("the gesture spent its budget of {budget} evaluations at t = {t} s")]
    EvaluationBudget { budget: usize, t: f64 },
    /// The run's [`Interrupt`](crate::Interrupt) stopped it at time `t` (s, as integrated).
    #[error("the gesture was interrupted at t = {t} s")]
    Interrupted { t: f64 },
    #[error("no field with index {0}")]
    UnknownField(usize),
    #[error(
        "cannot change the goal of field `{field}` at t = {t} s: its gate closed at t = {closed} s: the gesture is over"
    )]
    GateClosed { field: String, t: f64, closed: f64 },
    #[error("cannot change the goal of field `{field}` at t = {t} s: {source}")]
    Retime {
        field: String,
        t: f64,
        #[source]
        source: GateError,
    },
}

/// Why an integration step failed ([`SynergyError::StepFailed`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    /// The kinematics could not be updated at a posture (a non-finite q).
    #[error(transparent)]
    Kinematics(#[from] ChainError),
    /// A field produced a non-finite torque.
    #[error("a field produced a non-finite torque")]
    NonFiniteTorque,
    /// The step the controller proposed is not positive (or NaN).
    #[error("non-positive step {0:e}")]
    NonPositiveStep(f64),
    /// The step size fell below round-off (after this error estimate).
    #[error("step size underflow (error {0:e})")]
    Underflow(f64),
}
