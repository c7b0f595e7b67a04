//! # pmp-baseline
//!
//! Classical damped least-squares (DLS) inverse kinematics, the baseline PMP is compared
//! with, and the shared step-cost scaling measurement of both.
//!
//! * [`DlsStep`]: a preallocated workspace; one [`step`](DlsStep::step) is forward kinematics,
//!   the tip's 6×n (or 3×n) Jacobian, then Δq = Jᵀ(JJᵀ + λ²I)⁻¹e or (JᵀJ + λ²I)⁻¹Jᵀe with
//!   faer's Cholesky, whichever system is smaller ([`Form`]), and q ← q + αΔq. No allocation.
//! * [`DlsSolver`]: iterates steps with joint-limit clamping to a tolerance.
//! * [`scaling`]: PMP's `Simulation::step` and a DLS step on synthetic snakes of any length,
//!   timed the same way for `benches/scaling.rs` and `pmp bench scaling`.
//! * [`solve`]: whole PMP reaches and whole DLS solves to the same tolerance on snakes of fixed
//!   length, for `pmp bench scaling --solve` and the `scaling/solve` bench.
//!
//! ```
//! use pmp_baseline::{DlsOptions, DlsSolver};
//! use pmp_chain::{Data, Model};
//! let arm = Model::paper_arm();
//! let hand = arm.frame_id("hand_tip").unwrap();
//! // A reachable target: the hand pose at another posture.
//! let mut data = Data::new(&arm);
//! data.update(&arm, &[-0.2, 0.5, 1.0, 1.2, 0.3, 0.1, -0.2]).unwrap();
//! let target = *data.frame_pose(hand);
//! let mut solver = DlsSolver::new(arm.clone(), hand, DlsOptions::default()).unwrap();
//! let s = solver.solve(&target, &arm.mid_configuration(), 200, 1e-6).unwrap();
//! assert!(s.converged);
//! ```

#![warn(missing_docs)]

mod dls;
pub mod scaling;
pub mod solve;

pub use dls::{DlsOptions, DlsSolution, DlsSolver, DlsStep, Form, Mode, TaskError, clamp_to_limits};

use pmp_chain::{ChainError, OptionError};
use pmp_field::FieldError;
use pmp_reach::ReachError;
use pmp_synergy::{GateError, SynergyError};

/// Everything that can go wrong in the baseline or the scaling setup.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BaselineError {
    /// A model query or forward kinematics failed (wrong length, non-finite value…).
    #[error(transparent)]
    Chain(#[from] ChainError),
    /// An option is out of range.
    #[error("DLS {0}")]
    Option(#[from] OptionError),
    /// The Cholesky factorisation failed (cannot happen with λ > 0 and finite J; reported, not
    /// hidden, if rounding ever breaks positive definiteness).
    #[error("DLS factorisation failed: {0}")]
    Factorization(String),
    /// The PMP side of a scaling measurement failed.
    #[error(transparent)]
    Synergy(#[from] SynergyError),
    /// A field of the PMP scaling scene was rejected.
    #[error(transparent)]
    Field(#[from] FieldError),
    /// The gate of the PMP scaling scene was rejected.
    #[error(transparent)]
    Gate(#[from] GateError),
    /// A covert PMP reach of the time-to-solution measurement failed.
    #[error(transparent)]
    Reach(#[from] ReachError),
}
