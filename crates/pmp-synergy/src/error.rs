//! Typed errors of scenes and gestures.

use pmp_chain::ChainError;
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
    #[error(transparent)]
    Gate(#[from] GateError),
    #[error("field `{field}` on body `{body}`: {source}")]
    Field { body: String, field: String, source: FieldError },
    #[error("integrator: {0}")]
    Integrator(String),
    #[error("the gesture has no end: give a duration (only constant gates, or none)")]
    NoDuration,
    #[error("integration failed at t = {t} s: {reason}")]
    StepFailed { t: f64, reason: String },
    #[error("the gesture spent its budget of {budget} evaluations at t = {t} s")]
    EvaluationBudget { budget: usize, t: f64 },
    #[error("no field with index {0}")]
    UnknownField(usize),
    #[error("cannot change the goal of field `{field}` at t = {t} s: {reason}")]
    Retarget { field: String, t: f64, reason: String },
}
