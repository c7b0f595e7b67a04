//! Typed errors of targets, reachers and reaches.

use pmp_chain::{ChainError, OptionError};
use pmp_field::FieldError;
use pmp_synergy::SynergyError;

/// Why a [`Target`](crate::Target) is invalid. [`field`](Self::field) says which part of it is
/// wrong, so that a caller can name the element (`targets[3].rotation: …`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TargetError {
    /// A position component is NaN or infinite.
    #[error("position is not finite: [{}, {}, {}]", .0[0], .0[1], .0[2])]
    NonFinitePosition([f64; 3]),
    /// The rotation is not one (not finite, not orthonormal, a reflection), in the words every
    /// reader of rotations uses.
    #[error(transparent)]
    Rotation(#[from] pmp_chain::rotation::NotRotation),
}

impl TargetError {
    /// The part of the target at fault: `"position"` or `"rotation"`.
    pub fn field(&self) -> &'static str {
        match self {
            Self::NonFinitePosition(_) => "position",
            _ => "rotation",
        }
    }
}

/// Everything that can go wrong when a [`Reacher`](crate::Reacher) is made or runs a reach.
///
/// An unreachable target is *not* an error: it gives a [`ReachResult`](crate::ReachResult) with
/// `reached == false` and the honest residual.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReachError {
    /// An invalid target.
    #[error(transparent)]
    Target(#[from] TargetError),
    /// Pose mode needs a target rotation.
    #[error("pose mode needs a target rotation (this target has a position only)")]
    MissingRotation,
    /// The tip frame does not exist in the model.
    #[error("tip: {0}")]
    Tip(ChainError),
    /// The start posture has the wrong length or a NaN or infinite value.
    #[error("start posture: {0}")]
    Start(#[source] ChainError),
    /// A gain, duration or tolerance is out of its range.
    #[error(transparent)]
    Option(#[from] OptionError),
    /// A gesture without an evaluation budget neither ended nor failed (cannot happen: kept as
    /// an error rather than a panic).
    #[error("the unbudgeted gesture did not end")]
    Unfinished,
    /// A field could not be set up (should not happen with validated options).
    #[error("field setup: {0}")]
    Field(#[from] FieldError),
    /// The scene or the integration failed (a step-size underflow, a non-finite torque…).
    #[error("gesture: {0}")]
    Gesture(#[from] SynergyError),
    /// The thread pool of a batch could not be built.
    #[error("thread pool: {0}")]
    ThreadPool(String),
}
