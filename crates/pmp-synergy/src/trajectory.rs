//! A record resampled as joint trajectories at a fixed rate, for a robot's trajectory
//! controller: t, q, q̇, q̈ per joint at t = t₀ + k/rate, the last point exactly at the end.
//!
//! Between two samples the trajectory is the quintic Hermite polynomial that takes each end's
//! recorded q and q̇ and an estimated q̈. The q̈ at a sample is the three-point derivative of
//! the recorded q̇ (centred on the non-uniform grid, one-sided at the two ends). So the
//! trajectory passes through every recorded posture with its recorded velocity, and q, q̇, q̈
//! are continuous (C²): a controller that differentiates it sees no steps in acceleration.
//!
//! Accuracy on a smooth motion with exact samples h apart: the q̈ estimates are off by at most
//! h²/3·max|q⁗| (one-sided; h²/6 centred), and the polynomial adds its own h⁶/46080·max|q⁽⁶⁾|
//! in q. The test module derives the bound it checks from these.

use pmp_chain::{JointKind, Model};
use thiserror::Error;

use crate::{Record, Scene};

/// Samples closer than this to the one before (s) are dropped: the recorder may add the
/// end within rounding of a grid sample, and a zero-length interval has no derivative.
const MERGE_S: f64 = 1e-9;

/// Why a record could not be resampled.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TrajectoryError {
    /// The rate is not a positive finite number of points per second.
    #[error("trajectory rate: {rate} Hz is not a positive finite number")]
    Rate {
        /// The rate given (Hz).
        rate: f64,
    },
    /// Fewer than two distinct sample times: nothing to interpolate.
    #[error("trajectory: the record has {samples} distinct sample time(s), at least 2 are needed")]
    TooFewSamples {
        /// Distinct sample times in the record.
        samples: usize,
    },
    /// Sample times go backwards (or are not finite).
    #[error("trajectory: record sample {index} at t = {t} s does not come after the one before (t = {before} s)")]
    NotIncreasing {
        /// Index of the sample in the record.
        index: usize,
        /// Its time (s).
        t: f64,
        /// The time of the sample before (s).
        before: f64,
    },
    /// A recorded q or q̇ is not finite.
    #[error("trajectory: body `{body}` has a non-finite q or q̇ at t = {t} s")]
    NonFinite {
        /// The body's name.
        body: String,
        /// The sample's time (s).
        t: f64,
    },
    /// Joint lists were given for another number of bodies than the record has.
    #[error("trajectory: joints given for {given} bodies, the record has {recorded}")]
    Bodies {
        /// Joint lists given.
        given: usize,
        /// Bodies in the record.
        recorded: usize,
    },
    /// The joints given for a body do not match its record.
    #[error("trajectory: body `{body}` has {given} joint(s) given for {recorded} recorded")]
    Joints {
        /// The body's name.
        body: String,
        /// Joints given.
        given: usize,
        /// Joint values per recorded sample.
        recorded: usize,
    },
}

/// A joint of a trajectory: its name and kind (radians or metres).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TrajectoryJoint {
    /// The joint's name (the model's [`Variable`](pmp_chain::Variable) name).
    pub name: String,
    /// Revolute (rad) or prismatic (m).
    pub kind: JointKind,
}

/// One body's joint trajectory; per-point values are stored point-major (`dof` per point).
#[derive(Debug, Clone, PartialEq)]
pub struct JointTrajectory {
    /// The body's name.
    pub body: String,
    /// Its joints, in record order.
    pub joints: Vec<TrajectoryJoint>,
    /// q of every point, `positions[k * dof + j]`.
    pub positions: Vec<f64>,
    /// q̇ of every point.
    pub velocities: Vec<f64>,
    /// q̈ of every point.
    pub accelerations: Vec<f64>,
}

impl JointTrajectory {
    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joints' names.
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.joints.iter().map(|j| j.name.as_str())
    }

    fn row<'a>(&self, v: &'a [f64], k: usize) -> &'a [f64] {
        &v[k * self.dof()..(k + 1) * self.dof()]
    }

    /// q at point `k`.
    pub fn position(&self, k: usize) -> &[f64] {
        self.row(&self.positions, k)
    }

    /// q̇ at point `k`.
    pub fn velocity(&self, k: usize) -> &[f64] {
        self.row(&self.velocities, k)
    }

    /// q̈ at point `k`.
    pub fn acceleration(&self, k: usize) -> &[f64] {
        self.row(&self.accelerations, k)
    }
}

/// A record resampled at a fixed rate: one time grid, one [`JointTrajectory`] per body.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Points per second (Hz).
    pub rate: f64,
    /// Times of the points (s, on the record's clock): `t[0] + k/rate`, and the record's end
    /// last (so the last interval may be shorter than 1/rate).
    pub t: Vec<f64>,
    /// One trajectory per body, in record order.
    pub bodies: Vec<JointTrajectory>,
}

impl Trajectory {
    /// Resamples `record` at `rate` Hz, the joints of each body from its model (the names of
    /// [`Model::variables`]), `models` in record order.
    pub fn from_models(record: &Record, models: &[&Model], rate: f64) -> Result<Self, TrajectoryError> {
        let joints: Vec<Vec<TrajectoryJoint>> = models
            .iter()
            .map(|m| m.variables().iter().map(|v| TrajectoryJoint { name: v.name.clone(), kind: v.kind }).collect())
            .collect();
        Self::resample(record, &joints, rate)
    }

    /// Resamples `record` at `rate` Hz, the joints of each body from `scene` (the scene the
    /// record was made from).
    pub fn from_scene(record: &Record, scene: &Scene, rate: f64) -> Result<Self, TrajectoryError> {
        let models: Vec<&Model> = scene.bodies().iter().map(|b| b.model.as_ref()).collect();
        Self::from_models(record, &models, rate)
    }

    /// Resamples `record` at `rate` Hz; `joints[b]` names body b's joints in record order.
    pub fn resample(record: &Record, joints: &[Vec<TrajectoryJoint>], rate: f64) -> Result<Self, TrajectoryError> {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(TrajectoryError::Rate { rate });
        }
        let knots = knots(record)?;
        if record.bodies.len() != joints.len() {
            return Err(TrajectoryError::Bodies { given: joints.len(), recorded: record.bodies.len() });
        }
        let times: Vec<f64> = knots.iter().map(|&i| record.samples[i].t).collect();
        let grid = grid(times[0], times[times.len() - 1], rate);
        let mut bodies = Vec::with_capacity(joints.len());
        for (b, body_joints) in joints.iter().enumerate() {
            let name = &record.bodies[b];
            let dof = record.samples[0].bodies[b].q.len();
            if body_joints.len() != dof {
                return Err(TrajectoryError::Joints { body: name.clone(), given: body_joints.len(), recorded: dof });
            }
            let mut q = Vec::with_capacity(knots.len());
            let mut v = Vec::with_capacity(knots.len());
            for &i in &knots {
                let s = &record.samples[i];
                let sb = &s.bodies[b];
                if sb.q.len() != dof || sb.qdot.len() != dof || sb.q.iter().chain(&sb.qdot).any(|x| !x.is_finite()) {
                    return Err(TrajectoryError::NonFinite { body: name.clone(), t: s.t });
                }
                q.push(sb.q.as_slice());
                v.push(sb.qdot.as_slice());
            }
            let a = accelerations(&times, &v, dof);
            bodies.push(evaluate(name, body_joints, &grid, &times, &q, &v, &a));
        }
        Ok(Self { rate, t: grid, bodies })
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether it has no points (never, once built).
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// Indices of the samples kept: times strictly increasing, near-duplicates dropped (the later
/// one kept, so the end sample stays).
fn knots(record: &Record) -> Result<Vec<usize>, TrajectoryError> {
    let mut kept: Vec<usize> = Vec::with_capacity(record.samples.len());
    for (i, s) in record.samples.iter().enumerate() {
        if !s.t.is_finite() {
            let before = kept.last().map_or(f64::NAN, |&k| record.samples[k].t);
            return Err(TrajectoryError::NotIncreasing { index: i, t: s.t, before });
        }
        if let Some(&last) = kept.last() {
            let before = record.samples[last].t;
            if s.t < before {
                return Err(TrajectoryError::NotIncreasing { index: i, t: s.t, before });
            }
            if s.t - before < MERGE_S {
                kept.pop();
            }
        }
        kept.push(i);
    }
    if kept.len() < 2 {
        return Err(TrajectoryError::TooFewSamples { samples: kept.len() });
    }
    Ok(kept)
}

/// t₀ + k/rate while before the end (by more than a millionth of an interval), then the end.
fn grid(t0: f64, t1: f64, rate: f64) -> Vec<f64> {
    let span = (t1 - t0) * rate;
    // k/rate computed from k (never accumulated), so the grid does not drift.
    let n = (span - 1e-6).ceil().max(1.0) as usize;
    let mut t: Vec<f64> = (0..n).map(|k| t0 + k as f64 / rate).collect();
    t.push(t1);
    t
}

/// q̈ at every knot: the three-point derivative of q̇ on the non-uniform grid (second order).
fn accelerations(t: &[f64], v: &[&[f64]], dof: usize) -> Vec<Vec<f64>> {
    let n = t.len();
    if n == 2 {
        let h = t[1] - t[0];
        let a: Vec<f64> = (0..dof).map(|j| (v[1][j] - v[0][j]) / h).collect();
        return vec![a.clone(), a];
    }
    // Weights of f(t_{i-1}), f(t_i), f(t_{i+1}) in f'(t_c) for c = i-1, i, i+1,
    // h0 = t_i − t_{i-1}, h1 = t_{i+1} − t_i (Lagrange's parabola through the three).
    let weights = |h0: f64, h1: f64, at: usize| -> [f64; 3] {
        let s = h0 + h1;
        match at {
            0 => [-(2.0 * h0 + h1) / (h0 * s), s / (h0 * h1), -h0 / (h1 * s)],
            1 => [-h1 / (h0 * s), (h1 - h0) / (h0 * h1), h0 / (h1 * s)],
            _ => [h1 / (h0 * s), -s / (h0 * h1), (2.0 * h1 + h0) / (h1 * s)],
        }
    };
    (0..n)
        .map(|c| {
            let (i, at) = match c {
                0 => (1, 0),
                c if c == n - 1 => (n - 2, 2),
                c => (c, 1),
            };
            let w = weights(t[i] - t[i - 1], t[i + 1] - t[i], at);
            (0..dof).map(|j| w[0] * v[i - 1][j] + w[1] * v[i][j] + w[2] * v[i + 1][j]).collect()
        })
        .collect()
}

/// The quintic Hermite interpolant of (q, q̇, q̈) at the knots, evaluated on `grid`.
fn evaluate(
    body: &str,
    joints: &[TrajectoryJoint],
    grid: &[f64],
    t: &[f64],
    q: &[&[f64]],
    v: &[&[f64]],
    a: &[Vec<f64>],
) -> JointTrajectory {
    let dof = joints.len();
    let mut out = JointTrajectory {
        body: body.to_owned(),
        joints: joints.to_vec(),
        positions: Vec::with_capacity(grid.len() * dof),
        velocities: Vec::with_capacity(grid.len() * dof),
        accelerations: Vec::with_capacity(grid.len() * dof),
    };
    let mut i = 0; // interval [t_i, t_{i+1}]; the grid is increasing, so i only grows
    for &tk in grid {
        while i + 2 < t.len() && tk >= t[i + 1] {
            i += 1;
        }
        let h = t[i + 1] - t[i];
        let s = ((tk - t[i]) / h).clamp(0.0, 1.0);
        for j in 0..dof {
            let (p0, p1) = (q[i][j], q[i + 1][j]);
            let (v0, v1) = (v[i][j] * h, v[i + 1][j] * h);
            let (a0, a1) = (a[i][j] * h * h, a[i + 1][j] * h * h);
            // p(s) = Σ c_n sⁿ with p, p', p'' matching both ends (s in [0, 1]).
            let d = p1 - p0;
            let c = [
                p0,
                v0,
                0.5 * a0,
                10.0 * d - 6.0 * v0 - 4.0 * v1 - 1.5 * a0 + 0.5 * a1,
                -15.0 * d + 8.0 * v0 + 7.0 * v1 + 1.5 * a0 - a1,
                6.0 * d - 3.0 * (v0 + v1) - 0.5 * (a0 - a1),
            ];
            let p = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
            let dp = c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5])));
            let ddp = 2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5]));
            out.positions.push(p);
            out.velocities.push(dp / h);
            out.accelerations.push(ddp / (h * h));
        }
    }
    out
}

#[cfg(test)]
#[path = "trajectory_tests.rs"]
mod tests;
