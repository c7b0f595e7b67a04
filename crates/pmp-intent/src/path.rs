//! The covert gesture toward one candidate, as a hand path over the gate's elapsed fraction τ.

use std::sync::Arc;

use nalgebra::Vector3;
use pmp_chain::{FrameId, Model};
use pmp_field::{Gains, Gating, PositionField, RangeOfMotion};
use pmp_synergy::{Gate, Integrator, RateLimits, RunOptions, Scene, Simulation, SynergyError};

/// Intervals of a [`HandPath`] table over τ ∈ [0, 1]: the T = 1 s gesture every 1 ms (resampled
/// from its records, see [`RECORD_INTERVAL`]).
pub const PATH_INTERVALS: usize = 1000;

/// A hand path x(τ), τ = (t − t₀)/T ∈ [0, 1], sampled uniformly (`PATH_INTERVALS` + 1 points)
/// and linearly interpolated. Outside [0, 1] it holds its ends: before the onset the hand sits
/// at its start, after the deadline at its end.
///
/// Why one table serves every duration: under the gate, q̇ = Γ(t) C Jᵀ K₂ (p_T(σ) − x(q)) with
/// dσ = Γ dt (Eqs. 7, 11, A1), so dq/dσ = C Jᵀ K₂ (p_T(σ) − x(q)) does not depend on T, and σ is
/// a function of τ alone (σ = −ln(1 − ξ(τ))). The posture, hence the hand, is a function of τ.
#[derive(Debug, Clone, PartialEq)]
pub struct HandPath {
    points: Vec<Vector3<f64>>,
}

impl HandPath {
    /// A path through `points` at τ = i/(len − 1) (at least 2 points).
    pub fn from_points(points: Vec<Vector3<f64>>) -> Option<Self> {
        (points.len() >= 2).then_some(Self { points })
    }

    /// The hand at τ (clamped to [0, 1]).
    #[inline]
    pub fn at(&self, tau: f64) -> Vector3<f64> {
        let last = self.points.len() - 1;
        let u = tau.clamp(0.0, 1.0) * last as f64;
        // u ≥ 0, so the cast truncates toward 0; the min keeps τ = 1 on the last interval.
        let j = (u as usize).min(last - 1);
        let f = u - j as f64;
        let (a, b) = (self.points[j], self.points[j + 1]);
        a + (b - a) * f
    }

    /// The straight minimum-jerk path from `start` to `goal` (Flash & Hogan 1985, the classic
    /// model of a human reach): x(τ) = start + (goal − start)·ξ(τ), ξ = 10τ³ − 15τ⁴ + 6τ⁵,
    /// on the same table as a covert gesture. A partner who does not move like the observer's
    /// arm (its hand path curved by its own joints) often moves like this.
    pub fn straight(start: Vector3<f64>, goal: Vector3<f64>) -> Self {
        let d = goal - start;
        let points =
            (0..=PATH_INTERVALS).map(|i| start + d * pmp_synergy::min_jerk(i as f64 / PATH_INTERVALS as f64)).collect();
        Self { points }
    }

    /// The start x(0).
    pub fn start(&self) -> Vector3<f64> {
        self.points[0]
    }

    /// The end x(1).
    pub fn end(&self) -> Vector3<f64> {
        self.points[self.points.len() - 1]
    }

    /// The table (τ = i/(len − 1)).
    pub fn points(&self) -> &[Vector3<f64>] {
        &self.points
    }
}

/// Seconds between the records of a covert gesture (T = 1 s), resampled onto the
/// [`PATH_INTERVALS`] table.
///
/// Why not record every 1 ms: records cap the integrator's step, so a 1 ms record costs 1000
/// steps (≈ 15 ms per gesture on the paper arm) where the gesture itself needs ~80
/// (≈ 0.45 ms). A 20 ms record with cubic Hermite interpolation on the recorded hand velocity
/// ẋ = J q̇ (≈ 0.5 ms) stays within 0.1 mm of the 1 ms record (see the tests), far below the
/// millimetres of noise a ranking works with.
pub const RECORD_INTERVAL: f64 = 0.02;

/// Runs the covert gesture of `model`'s `tip` from `q0` toward `goal` under one terminal gate
/// Γ(0, T = 1 s): the position field (K₁, K₂; Eqs. 4, 7) and the range-of-motion barrier
/// (K_RoM, γ; Eq. 10), C = I, integrated with the adaptive integrator at `tolerance` (rad).
/// Returns the hand path over τ.
pub fn covert_path(
    model: &Arc<Model>,
    tip: FrameId,
    q0: &[f64],
    goal: Vector3<f64>,
    gains: &Gains,
    tolerance: f64,
) -> Result<HandPath, SynergyError> {
    let mut scene = Scene::new();
    let body = scene.add_body("observer", model.clone(), q0.to_vec())?;
    // A covert gesture: the observer's rate limits play no part in reading the partner.
    scene.set_limits(body, RateLimits::default())?;
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0)?);
    let setup = |field: &str| {
        let field = field.to_owned();
        move |source| SynergyError::Field { body: "observer".into(), field, source }
    };
    let position = PositionField::reach(tip, goal, gate, gains.k1, gains.k2).map_err(setup("position"))?;
    scene.add_field(body, gate, position)?;
    let rom = RangeOfMotion::new(gains.k_rom, gains.gamma).map_err(setup("range of motion"))?;
    // A covert gesture of the observer: Eq. 11's shared gate, as the readings were calibrated.
    let rom = scene.add_field(body, gate, rom)?;
    scene.set_gating(rom, Gating::Shared)?;
    let options = RunOptions { record_interval: Some(RECORD_INTERVAL), ..RunOptions::default() };
    let record = Simulation::new(scene, Integrator::Adaptive { tolerance })?.run(&options)?.record;
    let field = record.field("observer", "position").unwrap_or(0);
    let mut times = Vec::with_capacity(record.samples.len());
    let mut values = Vec::with_capacity(record.samples.len());
    let mut speeds = Vec::with_capacity(record.samples.len());
    for s in &record.samples {
        let trace = s.tasks.get(field);
        let (Some(task), Some(v)) = (trace.and_then(|t| t.task), trace.and_then(|t| t.velocity)) else {
            return Err(SynergyError::NoTrace { field: "position".into() });
        };
        // A duplicated end sample adds nothing (and would make a zero-length interval).
        if times.last().is_some_and(|&t| s.t <= t) {
            continue;
        }
        times.push(s.t);
        values.push(task.value);
        speeds.push(v);
    }
    if times.len() < 2 {
        return Err(SynergyError::TooFewSamples { samples: times.len(), needed: 2 });
    }
    let mut points = Vec::with_capacity(PATH_INTERVALS + 1);
    let mut k = 0;
    for i in 0..=PATH_INTERVALS {
        let tau = i as f64 / PATH_INTERVALS as f64;
        while k + 2 < times.len() && times[k + 1] < tau {
            k += 1;
        }
        let h = times[k + 1] - times[k];
        let u = ((tau - times[k]) / h).clamp(0.0, 1.0);
        // Cubic Hermite on positions and velocities at the interval's ends.
        let (h00, h10, h01, h11) = (
            (1.0 + 2.0 * u) * (1.0 - u) * (1.0 - u),
            u * (1.0 - u) * (1.0 - u),
            u * u * (3.0 - 2.0 * u),
            u * u * (u - 1.0),
        );
        points.push(values[k] * h00 + speeds[k] * (h * h10) + values[k + 1] * h01 + speeds[k + 1] * (h * h11));
    }
    Ok(HandPath { points })
}
