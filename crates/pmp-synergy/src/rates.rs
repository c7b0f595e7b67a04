//! Measuring how much of its rate limits a record used: central differences of its postures
//! (what a user checks a record with) and inverse dynamics for the torques.

use nalgebra::{Vector2, Vector3};
use pmp_chain::{Data, Model};

use crate::limits::{LimitKind, LimitUse, RateLimits};
use crate::stance::{Part, Split};
use crate::{Record, SynergyError};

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
/// Effort needs `model`'s inertias; gravity is −9.81 m/s² along the base frame's z; with a
/// [`RateLimits::stance`], the ground's push is shared between its feet ([`Stance`](crate::Stance)).
pub fn limit_use(
    record: &Record,
    body: usize,
    model: &Model,
    limits: &RateLimits,
) -> Result<Vec<LimitUse>, SynergyError> {
    measure(record, body, model, limits, None)
}

/// Gravity (m/s²) along the base frame's −z, the ground's normal.
const G: f64 = 9.81;

/// The whole body's centre of mass at one sample and its acceleration (m, m/s²; base frame).
pub type CentreOfMass = (Vector3<f64>, Vector3<f64>);

/// The whole body's centre of mass c at every sample of body `body` of `record`, with its
/// acceleration c̈ by second differences on the record's times (at rest beyond its ends, as
/// the rate limits take it): what its zero-moment point is made of ([`zero_moment_point`]).
pub fn centre_of_mass_path(record: &Record, body: usize, model: &Model) -> Result<Vec<CentreOfMass>, SynergyError> {
    let failed = |e| SynergyError::Body { body: record.bodies[body].clone(), source: e };
    let samples = &record.samples;
    if samples.len() < 2 {
        return Err(SynergyError::TooFewSamples { samples: samples.len(), needed: 2 });
    }
    let (mut data, mut com) = (Data::new(model), pmp_chain::CenterOfMass::new(model));
    let mut centres = Vec::with_capacity(samples.len());
    for s in samples {
        data.update(model, &s.bodies[body].q).map_err(failed)?;
        centres.push(com.update(model, &data).map_err(failed)?.coords);
    }
    let (last, h0) = (centres.len() - 1, samples[1].t - samples[0].t);
    Ok((0..centres.len())
        .map(|k| {
            let (before, after) = (k.saturating_sub(1), (k + 1).min(last));
            let dt_b = if k == 0 { h0 } else { samples[k].t - samples[before].t };
            let dt_a = if k == last { h0 } else { samples[after].t - samples[k].t };
            let c = centres[k];
            (c, 2.0 * ((centres[after] - c) / dt_a - (c - centres[before]) / dt_b) / (dt_a + dt_b))
        })
        .collect())
}

/// The zero-moment point of the cart–table model (Kajita et al. 2003: the mass at its centre
/// c, no rate of angular momentum) on the base frame's x–y plane, the ground, gravity along −z:
/// p = c̄ − c_z/(g + c̈_z) · c̈̄. Where the ground's push on the feet has no moment: if it leaves
/// the support polygon, the feet roll over its edge.
pub fn zero_moment_point(c: &Vector3<f64>, acc: &Vector3<f64>) -> Vector2<f64> {
    Vector2::new(c.x, c.y) - Vector2::new(acc.x, acc.y) * (c.z / (G + acc.z))
}

/// The stretch the zero-moment point asks for at each sample of body `body` of `record` (into
/// `need`, kept if larger), and the largest, to keep the point inside `support` by its margin
/// (the margin the centre of mass keeps: a real robot's servos sag), by [`zmp_stretch`].
pub(crate) fn balance_need(
    record: &Record,
    body: usize,
    model: &Model,
    support: &pmp_field::BalanceField,
    mut need: Option<&mut [f64]>,
) -> Result<f64, SynergyError> {
    let mut worst = 0.0_f64;
    for (k, (c, acc)) in centre_of_mass_path(record, body, model)?.into_iter().enumerate() {
        let at = zmp_stretch(support, &c, &acc);
        worst = worst.max(at);
        if let Some(need) = need.as_deref_mut() {
            need[k] = need[k].max(at);
        }
    }
    Ok(worst)
}

/// The stretch α that keeps the zero-moment point of (c, c̈) inside `support` less its margin,
/// the gesture slowed by α throughout: edge by edge, the point's clearance is the centre of
/// mass's, h, less c_z/g · n·c̈, and slowing by α divides c̈ by α², so α² = c_z n·c̈ / (g h) where
/// that is positive (∞ where the centre of mass itself is within the margin). At most 1 when the
/// point is inside.
pub fn zmp_stretch(support: &pmp_field::BalanceField, c: &Vector3<f64>, acc: &Vector3<f64>) -> f64 {
    let ground = Vector2::new(c.x, c.y);
    let mut at = 0.0_f64;
    for (normal, clearance) in support.edges(&ground) {
        let shift = c.z / G * normal.dot(&Vector2::new(acc.x, acc.y));
        if shift > 0.0 {
            at = at.max(if clearance > 0.0 { (shift / clearance).sqrt() } else { f64::INFINITY });
        }
    }
    at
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
    let gravity = Vector3::new(0.0, 0.0, -G);
    // The effort's workspace: the kinematics, τ, τ_g, a zero vector, the stance's split.
    let mut dynamics = limits.effort.as_ref().map(|_| {
        let split = limits.stance.as_ref().map(|stance| Split::new(stance, model));
        (Data::new(model), vec![0.0; dof], vec![0.0; dof], vec![0.0; dof], split)
    });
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
                LimitKind::Balance => continue,
                LimitKind::Effort => {
                    let (data, tau, tau_g, zero, split) = dynamics.as_mut().expect("effort limits");
                    let failed = |e| SynergyError::Body { body: record.bodies[body].clone(), source: e };
                    // Standing on more feet than the root, the ground's push is shared: the
                    // motion's and gravity's torques each with their own least-effort split.
                    // Slowed by s, the torque (1 − 1/s²) τ_g + τ/s² is then the torque of a
                    // split the feet can make too (their cones are convex), so the stretch
                    // below stays one the robot can keep.
                    let parts =
                        [(&v[..], &a[..], Part::Motion, &mut *tau), (&zero[..], &zero[..], Part::Gravity, &mut *tau_g)];
                    for (v, a, part, out) in parts {
                        match split.as_mut() {
                            Some(split) => {
                                let reaction = pmp_chain::rnea_reaction(model, data, series[k], v, a, &gravity, out)
                                    .map_err(failed)?;
                                split.share(model, data, &reaction, limit, part, out);
                            }
                            None => pmp_chain::rnea(model, data, series[k], v, a, &gravity, out).map_err(failed)?,
                        }
                    }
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
