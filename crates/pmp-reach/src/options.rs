//! What a reach takes and gives: [`ReachOptions`] in (mode, start, gains, timing, tolerances),
//! [`ReachResult`] out.

use pmp_chain::OptionError;
use pmp_field::Gains;
use pmp_synergy::Integrator;

/// What the tip must reach.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mode {
    /// Position and orientation (position field + Rodrigues pose field + range of motion).
    #[default]
    Pose,
    /// Position only (position field + range of motion); a target rotation is ignored.
    Position,
}

impl Mode {
    /// The number of task rows: 6 for a pose (linear first, angular after), 3 for a position.
    pub fn rows(self) -> usize {
        match self {
            Mode::Pose => 6,
            Mode::Position => 3,
        }
    }
}

/// The posture every gesture starts from.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Start {
    /// The middle of every joint range (0 for unlimited joints).
    #[default]
    Mid,
    /// q = 0 (which may lie outside some ranges, e.g. the Panda's joint 4).
    Zero,
    /// A given posture, one value per degree of freedom (rad, m).
    Posture(Vec<f64>),
}

/// The reach's tuned gains (C = I, B = 1), the default of [`ReachOptions::gains`].
///
/// Tuned on random reachable targets of the robots in `robots/` (see the crate docs for the
/// table): success first, then cost.
/// * K₁ = K₃ = 100: the targets arrive by σ ≈ 0.05, so the gesture is almost a pure gradient
///   flow and settles early (K₁ = K₃ = 1 takes twice the evaluations for the same success).
/// * K₂ = K₄ = 500: the cheapest at full success; 2000 and 5000 cost 20 % and 40 % more
///   evaluations for ±1 target in 1000; the paper's 50 and 15 leave more targets to the
///   later attempts.
/// * K_RoM = 1, γ = 500: a barrier that acts only within range/500 (≈ 0.01 rad) of a limit,
///   so that targets whose postures lie near a limit are met to 1e-4 m, yet strong enough to
///   stop the task at the limit (γ = 50: 40 % more evaluations and fewer reached).
pub const TUNED_GAINS: Gains = Gains { k1: 100.0, k2: 500.0, k3: 100.0, k4: 500.0, k_rom: 1.0, gamma: 500.0 };

/// Options of a [`Reacher`](crate::Reacher). `Default` gives the tuned defaults:
/// [`TUNED_GAINS`], T = 1 s, `Integrator::Settle`, 35 attempts of at most 300 evaluations each.
///
/// Why [`Integrator::Settle`]: only the end posture of a covert gesture matters, an equilibrium
/// of the flow, and its growing linearly implicit steps reach it in a few evaluations where
/// the error-controlled `Integrator::Adaptive { tolerance: 3e-2 }` (the earlier default)
/// follows the path: median 16 evaluations against 66 on Panda pose targets, 9 against 78 on
/// 1 m snakes of 1024 joints, with the same success on the twelve arms of BENCHMARKS.md. (A
/// tighter adaptive tolerance costs more; a looser one, 1e-1, took 266 evaluations on the
/// 1024-joint snakes: its overshoots fail the first gesture.)
#[derive(Debug, Clone, PartialEq)]
pub struct ReachOptions {
    /// Position and orientation, or position only.
    pub mode: Mode,
    /// The posture the first gesture starts from.
    pub start: Start,
    /// The fields' gains.
    pub gains: Gains,
    /// Gate duration T (s). A covert gesture integrates in the gate's progress σ, where the
    /// flow dq/dσ = C·τ does not depend on T: T only labels time.
    pub duration: f64,
    /// How each gesture is integrated.
    pub integrator: Integrator,
    /// Reached when the final position error is at most this (m).
    pub position_tolerance: f64,
    /// Reached (pose mode) when the final orientation error is at most this (rad).
    pub orientation_tolerance: f64,
    /// Gestures tried per target, at least 1 (see [`Reacher::reach`](crate::Reacher::reach)): the
    /// first from the start posture, each further one only if the previous did not reach the
    /// target. They cost
    /// only on hard targets (and on unreachable ones, which try them all).
    pub attempts: usize,
    /// Derivative evaluations one gesture may spend before it is abandoned (`None`: no limit).
    /// If no gesture of a reach ran to its end, the first one is run again without a limit, so
    /// that the result still reports an honest residual.
    pub evaluation_budget: Option<usize>,
}

impl Default for ReachOptions {
    fn default() -> Self {
        Self {
            mode: Mode::Pose,
            start: Start::Mid,
            gains: TUNED_GAINS,
            duration: 1.0,
            integrator: Integrator::Settle,
            position_tolerance: 1e-4,
            orientation_tolerance: 1e-3,
            // 1 + NEAREST_RESTARTS + the 31 fresh starts of earlier releases.
            attempts: 35,
            // Successful first gestures need 95–440 evaluations at their 99th percentile (1000
            // random pose targets of each of 14 arms): past 300 a gesture is more often caught at
            // a limit than slow, and a start near the target is cheaper than waiting (Panda's
            // p95 is 5.5× its median with 300, 7.7× with 400, 1000: 14×).
            evaluation_budget: Some(300),
        }
    }
}

/// What one reach achieved, measured on the final posture by an independent forward
/// kinematics (not taken from the gesture's report, whose tolerances differ).
#[derive(Debug, Clone, PartialEq)]
pub struct ReachResult {
    /// Position error ≤ tolerance, orientation error ≤ tolerance (pose mode) and
    /// [`within_limits`](Self::within_limits).
    pub reached: bool,
    /// The final posture.
    pub q: Vec<f64>,
    /// |p_tip(q) − p_target| (m).
    pub position_error_m: f64,
    /// The angle of R_targetᵀ·R_tip(q) (rad); `None` in position mode.
    pub orientation_error_rad: Option<f64>,
    /// Every limited joint of the final posture lies inside its range (bounds included).
    pub within_limits: bool,
    /// Wall time of the whole reach, scene setup included (µs).
    pub micros: f64,
    /// Derivative evaluations of the integration, over all attempts (the cost measure that does
    /// not depend on the machine).
    pub evaluations: usize,
    /// Gestures run (1 when the first one reached the target).
    pub attempts: usize,
}

impl ReachOptions {
    /// Checks every option: the one place where a bad one is named.
    pub fn validate(&self) -> Result<(), OptionError> {
        self.gains.check()?;
        let at_least_one = |name, n: usize| OptionError::require(name, n as f64, n > 0, "must be at least 1");
        if let Some(budget) = self.evaluation_budget {
            at_least_one("evaluation_budget", budget)?;
        }
        at_least_one("attempts", self.attempts)?;
        OptionError::positive("duration", self.duration)?;
        match self.integrator {
            Integrator::Adaptive { tolerance } => OptionError::positive("integrator tolerance", tolerance)?,
            Integrator::Euler { dt } => OptionError::positive("Euler step", dt)?,
            Integrator::Settle => 0.0,
        };
        OptionError::non_negative("position_tolerance", self.position_tolerance)?;
        OptionError::non_negative("orientation_tolerance", self.orientation_tolerance)?;
        Ok(())
    }
}
