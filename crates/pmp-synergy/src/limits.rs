//! A body's joint-rate limits, and how much of them a gesture uses.
//!
//! The gated flow is time-scale invariant (q̇ = Γ C τ with Γ ∝ 1/T): slowing every gate's
//! clock by a factor k keeps the path and its bell shape and divides q̇ by k, q̈ by k², the
//! jerk by k³ and the inertial part of the torque by k². [`LimitUse::stretch`] is the factor
//! each joint needs for each limit; the largest, over a gesture, is how much later it must end.

use pmp_chain::Model;

use crate::{Stance, SynergyError};

/// Which limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LimitKind {
    /// |q̇| (rad/s; m/s for a prismatic joint).
    Velocity,
    /// |q̈| (rad/s²).
    Acceleration,
    /// |d³q/dt³| (rad/s³).
    Jerk,
    /// |τ| of inverse dynamics, gravity included (N·m; N); the ground's push shared between
    /// the feet of a [`Stance`](crate::Stance) ([`RateLimits::stance`]).
    Effort,
    /// The whole body's zero-moment point inside its support polygon ([`RateLimits::support`]):
    /// not a joint's limit, the body's.
    Balance,
}

impl LimitKind {
    /// Every joint's kind, in report order ([`Balance`](Self::Balance) is the body's).
    pub const ALL: [LimitKind; 4] = [Self::Velocity, Self::Acceleration, Self::Jerk, Self::Effort];

    /// The kind as reports and scenarios spell it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Velocity => "velocity",
            Self::Acceleration => "acceleration",
            Self::Jerk => "jerk",
            Self::Effort => "effort",
            Self::Balance => "zero_moment_point",
        }
    }
}

/// The speed ceiling of a joint with a velocity limit v: dq/ds never exceeds
/// `SPEED_CEILING_FACTOR`·v in the gesture's own time s (as built, before any re-timing).
///
/// Why a ceiling at all: a barrier's force is finite but huge at contact (10⁸ k, see
/// `pmp_collide::Barrier`), so an obstacle that jumps into an arm would fling it at thousands of
/// rad/s. Why in s and not in real time: a cap on dq/ds is the same in every re-timed run, so the
/// path stays one path under the warp (`sim/warp.rs`) and re-timing (at most this factor, near the
/// event) brings the joint back inside v. Why 10: ordinary gestures reach it only when timed 10×
/// faster than their limits allow (5×, where the soft ceiling starts to bend), and re-timing ten
/// times slower over a few milliseconds of contact costs little.
pub const SPEED_CEILING_FACTOR: f64 = 10.0;

/// The speed ceiling (rad/s, m/s for a prismatic joint) of a joint without a velocity limit.
///
/// Why 200: the soft ceiling bends the flow from half of it, 100 rad/s, and the paper's ideal
/// flows must pass untouched. Their joints stay under 3 rad/s for most of the gesture, but in
/// the last microseconds, where Γ → ∞ closes the residual a constraint held open, they reach
/// 44 rad/s (Fig. 9), 21 rad/s (Fig. 8) and 17 rad/s (handwriting), measured at every
/// derivative evaluation of the scenarios: 100 rad/s leaves a factor 2.3 above the fastest.
/// A sudden contact flings an unbounded arm at 160 rad/s to thousands (issue 25): bent here.
pub const DEFAULT_SPEED_CEILING: f64 = 200.0;

/// Per-joint limits of a body, one entry per variable ([`Model::variables`] order), in SI
/// units: rad/s, rad/s², rad/s³, N·m (m/s… and N for a prismatic joint). `None`: that kind is
/// not limited; `f64::INFINITY` leaves one joint free. Every overt gesture of the body keeps
/// them at every instant ([`Simulation::run`](crate::Simulation::run) ends late when it must).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RateLimits {
    pub velocity: Option<Vec<f64>>,
    pub acceleration: Option<Vec<f64>>,
    pub jerk: Option<Vec<f64>>,
    /// Needs the model's inertias ([`Model::has_inertia`]).
    pub effort: Option<Vec<f64>>,
    /// The support polygon the whole body's zero-moment point stays inside by its margin (a
    /// balance task's;
    /// cart–table model: p = c̄ − c_z/(g + c̈_z) c̈̄, the base frame's x–y plane the ground): a
    /// gesture too fast for its balance is slowed there, as for a joint's acceleration.
    pub support: Option<pmp_field::BalanceField>,
    /// The feet the body stands on ([`Stance`]; the root's sole among them, or no foot at the
    /// root): the effort limits then take the ground's push on every foot, split between them
    /// to need the least effort, instead of the whole body carried by the root (a chain rooted
    /// at one sole). Without it, the fixed base carries everything.
    pub stance: Option<Stance>,
}

impl RateLimits {
    /// Each joint's speed ceiling in gesture time ([`SPEED_CEILING_FACTOR`],
    /// [`DEFAULT_SPEED_CEILING`]), for `dof` joints.
    pub fn speed_ceiling(&self, dof: usize) -> Vec<f64> {
        let limit = |i: usize| self.velocity.as_ref().map_or(f64::INFINITY, |v| v[i]);
        (0..dof)
            .map(|i| if limit(i).is_finite() { SPEED_CEILING_FACTOR * limit(i) } else { DEFAULT_SPEED_CEILING })
            .collect()
    }

    /// The model's own velocity and effort limits (a URDF's `<limit velocity effort>`; a
    /// joint without one is free). Effort only with inertias to compute torques from.
    pub fn of_model(model: &Model) -> Self {
        let free = |v: Vec<Option<f64>>| {
            v.iter().any(Option::is_some).then(|| v.iter().map(|l| l.unwrap_or(f64::INFINITY)).collect())
        };
        let effort = if model.has_inertia() { free(model.effort_limits()) } else { None };
        Self { velocity: free(model.velocity_limits()), effort, ..Self::default() }
    }

    /// No limit of any kind.
    pub fn is_empty(&self) -> bool {
        LimitKind::ALL.iter().all(|k| self.get(*k).is_none()) && self.support.is_none()
    }

    /// The limits of `kind`, if given.
    pub fn get(&self, kind: LimitKind) -> Option<&[f64]> {
        match kind {
            LimitKind::Velocity => self.velocity.as_deref(),
            LimitKind::Acceleration => self.acceleration.as_deref(),
            LimitKind::Jerk => self.jerk.as_deref(),
            LimitKind::Effort => self.effort.as_deref(),
            LimitKind::Balance => None,
        }
    }

    /// Checks every entry (positive, not NaN; ∞ = free) and every length against `model`.
    pub fn check(&self, model: &Model, body: &str) -> Result<(), SynergyError> {
        let dof = model.dof();
        for kind in LimitKind::ALL {
            let Some(values) = self.get(kind) else { continue };
            let bad = |key: String, value: f64, reason: String| SynergyError::Limit {
                body: body.to_owned(),
                key,
                value,
                reason,
            };
            if values.len() != dof {
                return Err(bad(
                    kind.name().to_owned(),
                    values.len() as f64,
                    format!("{} entries for {dof} joints", values.len()),
                ));
            }
            if let Some((j, &v)) = values.iter().enumerate().find(|(_, v)| v.is_nan() || **v <= 0.0) {
                return Err(bad(format!("{}[{j}]", kind.name()), v, "must be positive (∞: no limit), not NaN".into()));
            }
        }
        if let Some(stance) = &self.stance {
            stance.check(model)?;
        }
        if self.effort.is_some() && !model.has_inertia() {
            return Err(SynergyError::Limit {
                body: body.to_owned(),
                key: "effort".into(),
                value: f64::NAN,
                reason: "the model has no inertias to compute torques from".into(),
            });
        }
        Ok(())
    }
}

/// How much of one limit a gesture used, per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitUse {
    pub kind: LimitKind,
    /// Peak |value| (velocity, acceleration, jerk, torque) per joint.
    pub peak: Vec<f64>,
    /// When each peak happened (s).
    pub at: Vec<f64>,
    /// Peak |value| / limit per joint (0 for a free joint).
    pub ratio: Vec<f64>,
    /// The factor by which the gesture's time would have to stretch for the joint to keep the
    /// limit at every sample: the ratio for velocity, its square root for acceleration, its
    /// cube root for jerk; for effort √(|τ − τ_g| / (limit − |τ_g|)), ∞ where gravity alone
    /// exceeds the limit. Below 1: the joint could go faster.
    pub stretch: Vec<f64>,
}

impl LimitUse {
    /// The joint with the largest stretch, and that stretch (`None` for no joint).
    pub fn worst(&self) -> Option<(usize, f64)> {
        self.stretch.iter().copied().enumerate().reduce(|a, b| if b.1 > a.1 { b } else { a })
    }
}
