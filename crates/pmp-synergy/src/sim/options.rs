//! What a simulation and a run are asked to do, and the one check of each.

use pmp_chain::OptionError;

/// How a gesture is integrated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// The paper's forward Euler with step `dt` (s) and a saturated Γ (see the module docs).
    Euler { dt: f64 },
    /// Gate-aware linearly implicit extrapolation with error tolerance `tolerance` (rad,
    /// mixed absolute/relative).
    Adaptive { tolerance: f64 },
    /// For a covert gesture whose end posture alone counts: the same gate-aware segments,
    /// each crossed by linearly implicit Euler steps that grow toward the flow's equilibrium
    /// (a few, one evaluation each) instead of following its path. The recorded path is not
    /// the flow's; the final posture is an equilibrium of the same fields.
    Settle,
}

impl Default for Integrator {
    fn default() -> Self {
        Integrator::Adaptive { tolerance: 1e-5 }
    }
}

impl Integrator {
    /// Checks the step (`dt`) or the tolerance: finite and positive.
    pub fn validate(&self) -> Result<(), OptionError> {
        match *self {
            Integrator::Euler { dt } => _ = OptionError::positive("dt", dt)?,
            Integrator::Adaptive { tolerance } => _ = OptionError::positive("tolerance", tolerance)?,
            Integrator::Settle => {}
        };
        Ok(())
    }
}

/// How a gesture whose bodies have rate limits ([`RateLimits`](crate::RateLimits)) is timed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Timing {
    /// On time when the limits allow it; otherwise the gates' clock is slowed where a limit
    /// needs it (and quickened where the gesture has slack), and the gesture ends late, as early
    /// as its limits allow (reported as `late_s`).
    #[default]
    WithinLimits,
    /// As fast as the limits allow: every gate's clock is quickened or slowed until the
    /// tightest limit is just kept.
    Earliest,
    /// As built: the limits are measured and reported, never enforced.
    AsBuilt,
}

/// Options of [`Simulation::run`](crate::Simulation::run).
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// When to stop (s). Default: the last gate deadline.
    pub until: Option<f64>,
    /// Record a sample every so many seconds (`None`: only the start and the end).
    pub record_interval: Option<f64>,
    /// Keep a record (on by default). Off, the run takes no sample, not even the start and the
    /// end (two kinematics passes and two field passes each), and the outcome's record has
    /// none: for a covert search that reads only the report (its final posture and errors).
    /// A body with rate limits is measured on a record, so it keeps one anyway.
    pub record: bool,
    /// A position task is reached when its final error is at most this (m).
    pub position_tolerance: f64,
    /// An orientation (pose) task is reached when its final angle error is at most this (rad).
    pub orientation_tolerance: f64,
    /// End each deadline segment of the adaptive integrator as soon as every task is within
    /// its tolerance of its goal; the posture then holds until the deadline. For covert
    /// reaching, where only the final posture matters: the flow's last stretch only refines
    /// what is already reached. Off by default (the gesture runs to its deadline).
    pub stop_when_reached: bool,
    /// Abort with [`SynergyError::EvaluationBudget`](crate::SynergyError::EvaluationBudget)
    /// after this many derivative evaluations (`None`: no limit). A covert gesture caught
    /// against a joint limit can spend 10⁴–10⁶ evaluations on rejected steps; a caller with
    /// other options (a restart) stops it early.
    pub max_evaluations: Option<usize>,
    /// How the gesture is timed when a body has rate limits.
    pub timing: Timing,
    /// Soft-cap each joint's speed in gesture time
    /// ([`RateLimits::speed_ceiling`](crate::RateLimits::speed_ceiling)), so that a sudden
    /// contact cannot fling the arm. On by default, and always in
    /// [`Simulation::step`](crate::Simulation::step). A covert search, where no joint moves and
    /// only the final posture counts, may turn it off: there the cap only slows the search
    /// (pmp-reach: 17 % more evaluations over 1000 Panda pose reaches with it).
    pub speed_ceiling: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            until: None,
            record_interval: Some(0.005),
            record: true,
            position_tolerance: 1e-3,
            orientation_tolerance: 1e-3,
            stop_when_reached: false,
            max_evaluations: None,
            timing: Timing::default(),
            speed_ceiling: true,
        }
    }
}

impl RunOptions {
    /// Checks the end time (finite) and the record interval (finite and positive). The
    /// tolerances are compared with, never divided by, so any value is meaningful.
    pub fn validate(&self) -> Result<(), OptionError> {
        if let Some(until) = self.until {
            OptionError::finite("until", until)?;
        }
        if let Some(interval) = self.record_interval {
            OptionError::positive("record_interval", interval)?;
        }
        Ok(())
    }
}
