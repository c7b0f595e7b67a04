//! The honest feasibility report of a gesture.

use nalgebra::Vector3;
use pmp_field::TaskKind;

use crate::{LimitKind, LimitUse};

/// Counters of the integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Derivative evaluations (each evaluates every field once): the cost measure.
    pub evaluations: usize,
    /// Stiffness (Jacobian) evaluations.
    pub stiffness_evaluations: usize,
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (adaptive only).
    pub rejected: usize,
    /// Evaluations spent on records, not on integration.
    pub record_evaluations: usize,
}

/// One task at the end of the gesture.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskReport {
    pub body: String,
    pub field: String,
    pub kind: TaskKind,
    /// Distance to the goal when judged (`at`; m for positions, rad for poses).
    pub error: f64,
    pub tolerance: f64,
    pub reached: bool,
    pub value: Vector3<f64>,
    pub goal: Vector3<f64>,
    /// When it was judged (s): when its gate closed (the last of a stroke sequence's), or the
    /// end of the run if that came first or a gate of it never closes.
    pub at: f64,
}

/// One body at the end of the gesture.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyReport {
    pub name: String,
    /// The joints (independent variables) in record order: q, q̇ and the limit uses below
    /// list them in this order.
    pub joint_names: Vec<String>,
    pub q: Vec<f64>,
    /// Distance of each joint to its nearer limit (negative outside; `None` if unlimited).
    pub limit_margins: Vec<Option<f64>>,
    pub min_limit_margin: f64,
    /// The largest excursion beyond any limit during the whole gesture (0 if none).
    pub worst_limit_violation: f64,
    /// How much of each of its rate limits the gesture used (empty without limits), measured by
    /// central differences of postures sampled every millisecond or finer.
    pub limit_use: Vec<LimitUse>,
    /// The first and last times (s) at which the body's joint speeds were held under their
    /// ceiling ([`SPEED_CEILING_FACTOR`](crate::SPEED_CEILING_FACTOR): an obstacle thrown into
    /// it, a gesture timed far faster than its limits); `None` if they never neared it.
    pub speed_ceiling: Option<(f64, f64)>,
}

/// The limit that set a gesture's timing.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitBound {
    pub body: String,
    pub joint: String,
    pub kind: LimitKind,
    /// The stretch it asked for (> 1: the gesture had to end later).
    pub stretch: f64,
}

/// How a gesture was timed to keep its bodies' rate limits
/// ([`Timing`](crate::Timing)).
#[derive(Debug, Clone, PartialEq)]
pub struct TimingReport {
    /// The gesture's span as built: its first gate opening to its end (s).
    pub asked_s: f64,
    /// The span as run, every gate's clock slowed (or quickened) by `stretch` (s).
    pub duration_s: f64,
    /// How much later than asked the gesture ended (0 if on time).
    pub late_s: f64,
    /// The earliest span that keeps every limit, by the flow's time-scale invariance from the
    /// gesture as asked (exact for a scene that only the gates time; with a moving obstacle or
    /// a goal moving in real time, an estimate that `Timing::Earliest` measures).
    pub earliest_s: f64,
    /// The factor every gate's clock was slowed by.
    pub stretch: f64,
    /// The limit that bound the timing (the largest need of the gesture as asked; `None` when no
    /// limit came within reach).
    pub bound_by: Option<LimitBound>,
    /// Every limit held at every sample of the gesture as run.
    pub limits_kept: bool,
    /// Gestures run to find the timing (1: as asked).
    pub attempts: usize,
}

/// What the gesture achieved: final errors, limit margins, and whether the goal was reached.
/// An unreachable goal still gives a smooth gesture; the report says so with the residual.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Every task within its tolerance.
    pub reached: bool,
    /// No joint left its range at any point of the gesture.
    pub within_limits: bool,
    pub final_time: f64,
    /// The adaptive integrator met its convergence test (|dq/dσ| < 1e-11) at every deadline.
    /// A field that keeps pushing along the null space of the tasks (range of motion on a
    /// redundant arm) may keep the posture creeping for a long time after the tasks are met:
    /// then this is `false` while the task errors are still tiny.
    pub converged: bool,
    pub tasks: Vec<TaskReport>,
    pub bodies: Vec<BodyReport>,
    /// With rate limits on a body: how the gesture was timed to keep them.
    pub timing: Option<TimingReport>,
    pub stats: Stats,
}

impl Report {
    /// The task of field `field` on body `body`. (`tasks` lists only the fields that serve a
    /// task, so its indices are not the record's field indices.)
    pub fn task(&self, body: &str, field: &str) -> Option<&TaskReport> {
        self.tasks.iter().find(|t| t.body == body && t.field == field)
    }

    /// The largest final error among the tasks of `kind`.
    pub fn max_error(&self, kind: TaskKind) -> f64 {
        self.tasks.iter().filter(|t| t.kind == kind).map(|t| t.error).fold(0.0, f64::max)
    }

    /// The largest excursion beyond a joint limit during the gesture, over all bodies.
    pub fn max_limit_violation(&self) -> f64 {
        self.bodies.iter().map(|b| b.worst_limit_violation).fold(0.0, f64::max)
    }
}
