//! A body's joint-rate limits, and how much of them a gesture uses.
//!
//! The gated flow is time-scale invariant (q̇ = Γ C τ with Γ ∝ 1/T): slowing every gate's
//! clock by a factor k keeps the path and its bell shape and divides q̇ by k, q̈ by k², the
//! jerk by k³ and the inertial part of the torque by k². [`LimitUse::stretch`] is the factor
//! each joint needs for each limit; the largest, over a gesture, is how much later it must end.

use pmp_chain::{Data, Model};

use crate::{Record, SynergyError};

/// Which limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LimitKind {
    /// |q̇| (rad/s; m/s for a prismatic joint).
    Velocity,
    /// |q̈| (rad/s²).
    Acceleration,
    /// |d³q/dt³| (rad/s³).
    Jerk,
    /// |τ| of inverse dynamics, gravity included (N·m; N).
    Effort,
}

impl LimitKind {
    /// Every kind, in report order.
    pub const ALL: [LimitKind; 4] = [Self::Velocity, Self::Acceleration, Self::Jerk, Self::Effort];

    /// The kind as reports and scenarios spell it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Velocity => "velocity",
            Self::Acceleration => "acceleration",
            Self::Jerk => "jerk",
            Self::Effort => "effort",
        }
    }
}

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
}

impl RateLimits {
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
        LimitKind::ALL.iter().all(|k| self.get(*k).is_none())
    }

    /// The limits of `kind`, if given.
    pub fn get(&self, kind: LimitKind) -> Option<&[f64]> {
        match kind {
            LimitKind::Velocity => self.velocity.as_deref(),
            LimitKind::Acceleration => self.acceleration.as_deref(),
            LimitKind::Jerk => self.jerk.as_deref(),
            LimitKind::Effort => self.effort.as_deref(),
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
            if let Some((j, &v)) = values.iter().enumerate().find(|(_, v)| !(**v > 0.0)) {
                return Err(bad(format!("{}[{j}]", kind.name()), v, "must be positive (∞: no limit), not NaN".into()));
            }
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

/// Central differences of q at uniform spacing `h`, the record padded at both ends with its
/// first and last postures (the robot is at rest before and after the gesture): the velocity,
/// acceleration and jerk at every sample. The same differences a user checks a record with.
pub(crate) struct Differences {
    h: f64,
}

impl Differences {
    /// q of joint `j` at sample `k` (padded).
    fn q(series: &[&[f64]], k: isize, j: usize) -> f64 {
        let last = series.len() as isize - 1;
        series[k.clamp(0, last) as usize][j]
    }

    /// (q̇, q̈, jerk) of joint `j` at sample `k`.
    fn at(&self, series: &[&[f64]], k: usize, j: usize) -> (f64, f64, f64) {
        let k = k as isize;
        let q = |d: isize| Self::q(series, k + d, j);
        let h = self.h;
        let v = (q(1) - q(-1)) / (2.0 * h);
        let a = (q(1) - 2.0 * q(0) + q(-1)) / (h * h);
        let jerk = (q(2) - 2.0 * q(1) + 2.0 * q(-1) - q(-2)) / (2.0 * h * h * h);
        (v, a, jerk)
    }
}

/// How much of `limits` body `body` of `record` used, by central differences of its postures
/// at the record's spacing (the samples must be evenly spaced but for the last, which is the
/// end posture held; the first is held before the gesture). One [`LimitUse`] per kind given.
/// Effort needs `model`'s inertias; gravity is −9.81 m/s² along the base frame's z.
pub fn limit_use(
    record: &Record,
    body: usize,
    model: &Model,
    limits: &RateLimits,
) -> Result<Vec<LimitUse>, SynergyError> {
    measure(record, body, model, limits, None)
}

/// [`limit_use`], and into `need` (one entry per sample, if given) the largest stretch any joint
/// and limit asks for at each sample, kept if larger than what is there.
pub(crate) fn measure(
    record: &Record,
    body: usize,
    model: &Model,
    limits: &RateLimits,
    mut need: Option<&mut [f64]>,
) -> Result<Vec<LimitUse>, SynergyError> {
    let n = record.samples.len();
    if n < 2 {
        return Err(SynergyError::TooFewSamples { samples: n, needed: 2 });
    }
    let h = record.samples[1].t - record.samples[0].t;
    let series: Vec<&[f64]> = record.samples.iter().map(|s| s.bodies[body].q.as_slice()).collect();
    let times: Vec<f64> = record.samples.iter().map(|s| s.t).collect();
    let diff = Differences { h };
    let dof = model.dof();
    let mut uses: Vec<LimitUse> = LimitKind::ALL
        .iter()
        .filter(|k| limits.get(**k).is_some())
        .map(|&kind| LimitUse {
            kind,
            peak: vec![0.0; dof],
            at: vec![times[0]; dof],
            ratio: vec![0.0; dof],
            stretch: vec![0.0; dof],
        })
        .collect();
    let gravity = nalgebra::Vector3::new(0.0, 0.0, -9.81);
    let mut dynamics =
        limits.effort.as_ref().map(|_| (Data::new(model), vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]));
    let (mut v, mut a, mut jerk) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
    let mut sample_need = need.take();
    for k in 0..n {
        for j in 0..dof {
            (v[j], a[j], jerk[j]) = diff.at(&series, k, j);
        }
        for u in uses.iter_mut() {
            let limit = limits.get(u.kind).expect("filtered above");
            let values: &[f64] = match u.kind {
                LimitKind::Velocity => &v,
                LimitKind::Acceleration => &a,
                LimitKind::Jerk => &jerk,
                LimitKind::Effort => {
                    let (data, tau, tau_g, zero) = dynamics.as_mut().expect("effort limits");
                    pmp_chain::rnea(model, data, series[k], &v, &a, &gravity, tau)
                        .map_err(|e| SynergyError::Body { body: record.bodies[body].clone(), source: e })?;
                    pmp_chain::rnea(model, data, series[k], zero, zero, &gravity, tau_g)
                        .map_err(|e| SynergyError::Body { body: record.bodies[body].clone(), source: e })?;
                    for j in 0..dof {
                        let (t, g, l) = (tau[j].abs(), tau_g[j].abs(), limit[j]);
                        if t > u.peak[j] {
                            (u.peak[j], u.at[j]) = (t, times[k]);
                        }
                        u.ratio[j] = u.ratio[j].max(t / l);
                        let inertial = (tau[j] - tau_g[j]).abs();
                        let need = if inertial == 0.0 {
                            if g <= l { 0.0 } else { f64::INFINITY }
                        } else if g < l {
                            (inertial / (l - g)).sqrt()
                        } else {
                            f64::INFINITY
                        };
                        u.stretch[j] = u.stretch[j].max(need);
                        if let Some(at) = sample_need.as_deref_mut() {
                            at[k] = at[k].max(need);
                        }
                    }
                    continue;
                }
            };
            let order = match u.kind {
                LimitKind::Velocity => 1.0,
                LimitKind::Acceleration => 2.0,
                _ => 3.0,
            };
            for j in 0..dof {
                let x = values[j].abs();
                if x > u.peak[j] {
                    (u.peak[j], u.at[j]) = (x, times[k]);
                }
                let r = x / limit[j];
                u.ratio[j] = u.ratio[j].max(r);
                let stretch = r.powf(1.0 / order);
                u.stretch[j] = u.stretch[j].max(stretch);
                if let Some(at) = sample_need.as_deref_mut() {
                    at[k] = at[k].max(stretch);
                }
            }
        }
    }
    Ok(uses)
}
