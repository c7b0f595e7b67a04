//! The checks of values that every part of the format shares: numbers within their documented
//! ranges, points, postures in degrees, rotations. Each error names its key as a path such as
//! `tasks[1].goal[0]`.
//!
//! **Ranges.** A finite number can still be absurd: a box side of 1e308 m makes parry's EPA
//! index out of bounds, a gate opening at −1e308 s runs for minutes. Every number of the format
//! is therefore checked against the range of its kind below, chosen from physics and from what
//! fits in memory, and documented in scenarios/README.md ("Ranges"): keep the two in step.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

use crate::ScenarioError;
pub(crate) use crate::error::err;

/// A documented range of a kind of number: [min, max], or (min, max] when `open`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Range {
    pub min: f64,
    pub max: f64,
    /// Whether `min` itself is excluded.
    pub open: bool,
    pub unit: &'static str,
}

const fn range(min: f64, max: f64, unit: &'static str) -> Range {
    Range { min, max, open: false, unit }
}

const fn above(min: f64, max: f64, unit: &'static str) -> Range {
    Range { min, max, open: true, unit }
}

/// Positions, offsets and waypoints (m): a robot scene is metres; a kilometre holds any
/// workcell, and keeps the scene within 10¹⁰ of parry's absolute tolerances (~1e-7 m).
pub(crate) const POSITION: Range = range(-1e3, 1e3, "m");
/// Sizes of shapes (m): radii, box sides, lengths, influence distances. Below a micron no
/// robot tolerance reaches; above 1 km the scene's bound (pmp_collide's, the same numbers).
pub(crate) const SIZE: Range = range(pmp_collide::MIN_OBSTACLE_SIZE, pmp_collide::MAX_SHAPE_SIZE, "m");
/// A capsule's length between its caps (m): 0 is a ball.
pub(crate) const LENGTH: Range = range(0.0, pmp_collide::MAX_SHAPE_SIZE, "m");
/// Instants (s): gate starts, event times, waypoint times. A gesture is seconds to hours;
/// 10⁵ s is a day and more.
pub(crate) const TIME: Range = range(-1e5, 1e5, "s");
/// Durations (s): gates, strokes, the run, a re-timed gate. Shorter than 1 ms is below the
/// rate limits' 1 ms differences and any actuator's bandwidth; longer than 10⁵ s, see TIME.
pub(crate) const DURATION: Range = range(1e-3, 1e5, "s");
/// The record interval (s): at least 10 µs; the sample count is capped apart
/// ([`MAX_SAMPLES`]).
pub(crate) const RECORD_INTERVAL: Range = range(1e-5, 1e5, "s");
/// Euler's step (s): 1 µs to 0.1 s (a gate of 1 ms needs steps well below it; 0.1 s is
/// coarser than any gate's course); the step count is capped apart ([`MAX_EULER_STEPS`]).
pub(crate) const STEP: Range = range(1e-6, 0.1, "s");
/// The adaptive integrator's error tolerance (rad): below 1e-12 is within a few thousand ulps
/// of a radian, where the error estimate is rounding, and the steps would never be accepted;
/// above 0.1 rad it no longer follows the gesture.
pub(crate) const TOLERANCE: Range = range(1e-12, 0.1, "rad");
/// When a position task counts as reached (m).
pub(crate) const POSITION_TOLERANCE: Range = above(0.0, 1.0, "m");
/// When a pose task counts as reached (deg).
pub(crate) const POSE_TOLERANCE: Range = above(0.0, 180.0, "deg");
/// Gains, stiffnesses, rates K/B and compliances (SI, per unit admittance): a rate of 10⁶/s is
/// a microsecond time constant, far beyond any actuator; the adaptive integrator's steps
/// shrink as 1/gain.
pub(crate) const GAIN: Range = above(0.0, 1e6, "");
/// A constant gate's rate Γ (1/s): see GAIN.
pub(crate) const GATE_RATE: Range = range(0.0, 1e6, "1/s");
/// Angles (deg) of postures and rotations; a prismatic joint's posture (m). 10⁴ deg is 28
/// turns, more than any wound-up continuous joint.
pub(crate) const ANGLE: Range = range(-1e4, 1e4, "deg");
/// Components of a direction (axis, normal) or of a rotation matrix's rows: only the
/// direction counts, the bound keeps its norm finite.
pub(crate) const DIRECTION: Range = range(-1e6, 1e6, "");
/// A mesh's scale factors: their size is bounded apart (|s| ≥ 1e-6 in pmp_collide), the hull
/// by [`SIZE`].
pub(crate) const SCALE: Range = range(-1e3, 1e3, "");
/// An obstacle's velocity (m/s): three times the speed of sound.
pub(crate) const SPEED: Range = range(-1e3, 1e3, "m/s");
/// Rate limits (rad/s, rad/s², rad/s³, N·m; m/s… N prismatic): below 1e-3 a gesture would
/// be stretched to hours per radian; above 1e9 a limit limits nothing.
pub(crate) const RATE_LIMIT: Range = range(1e-3, 1e9, "");
/// Samples of a record: each is a few kB (a 7-DoF body with three fields: ≈ 2.5 kB, measured
/// by `pmp run` on `panda_reach.toml`), so 2·10⁵ samples stay within ~500 MB.
pub(crate) const MAX_SAMPLES: f64 = 2e5;
/// Euler steps of a run: at ~1 µs each, 10⁸ steps are minutes.
pub(crate) const MAX_EULER_STEPS: f64 = 1e8;

impl Range {
    fn contains(&self, v: f64) -> bool {
        v <= self.max && if self.open { v > self.min } else { v >= self.min }
    }
}

impl std::fmt::Display for Range {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let unit = if self.unit.is_empty() { String::new() } else { format!(" {}", self.unit) };
        write!(f, "{}{}, {}]{unit}", if self.open { "(" } else { "[" }, self.min, self.max)
    }
}

/// `v`, if within `range`.
pub(crate) fn within(path: &str, v: f64, range: Range) -> Result<f64, ScenarioError> {
    if range.contains(v) {
        Ok(v)
    } else {
        let what = if v.is_finite() { "must be" } else { "must be a finite number" };
        Err(err(path, format!("{what} in {range} (scenarios/README.md, \"Ranges\"), got {}", Number(v))))
    }
}

/// A number as a person types it: `1e308`, not its 309 digits (`{}` of an f64 prints every
/// digit of a large one); plain `{}` between 10⁻⁴ and 10¹⁵, where that is short.
struct Number(f64);

impl std::fmt::Display for Number {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || !a.is_finite() || (1e-4..1e15).contains(&a) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

/// A point or vector with components within `range`.
pub(crate) fn vec3(path: &str, v: [f64; 3], range: Range) -> Result<Vector3<f64>, ScenarioError> {
    for (i, x) in v.iter().enumerate() {
        within(&format!("{path}[{i}]"), *x, range)?;
    }
    Ok(Vector3::from(v))
}

/// A waypoint [t, x, y, z]: t within [`TIME`], x, y, z within [`POSITION`].
pub(crate) fn waypoint(path: &str, p: [f64; 4]) -> Result<(f64, Vector3<f64>), ScenarioError> {
    let t = within(&format!("{path}[0]"), p[0], TIME)?;
    for (i, x) in p.iter().enumerate().skip(1) {
        within(&format!("{path}[{i}]"), *x, POSITION)?;
    }
    Ok((t, Vector3::new(p[1], p[2], p[3])))
}

/// Angles (deg) within [`ANGLE`], in radians.
pub(crate) fn degrees(path: &str, v: &[f64]) -> Result<Vec<f64>, ScenarioError> {
    v.iter().enumerate().map(|(i, d)| within(&format!("{path}[{i}]"), *d, ANGLE).map(f64::to_radians)).collect()
}

/// The rotation by `angle_deg` about `axis` (any length but zero), the keys `axis` and
/// `angle_deg` of the element `path`.
pub(crate) fn axis_angle(path: &str, axis: [f64; 3], angle_deg: f64) -> Result<Rotation3<f64>, ScenarioError> {
    let (axis_key, angle_key) = (format!("{path}.axis"), format!("{path}.angle_deg"));
    let a = vec3(&axis_key, axis, DIRECTION)?;
    let angle = within(&angle_key, angle_deg, ANGLE)?;
    let a = Unit::try_new(a, 1e-12).ok_or_else(|| err(&axis_key, "must not be zero"))?;
    Ok(Rotation3::from_axis_angle(&a, angle.to_radians()))
}

/// A rotation matrix given by its rows: orthonormal (to
/// [`ORTHONORMAL_TOLERANCE`](pmp_chain::rotation::ORTHONORMAL_TOLERANCE)) with determinant +1,
/// worded as every reader of rotations words it.
pub(crate) fn rotation_matrix(path: &str, m: [[f64; 3]; 3]) -> Result<Rotation3<f64>, ScenarioError> {
    for (i, row) in m.iter().enumerate() {
        vec3(&format!("{path}[{i}]"), *row, DIRECTION)?;
    }
    pmp_chain::rotation::rotation_from_matrix(&Matrix3::from_fn(|i, j| m[i][j]))
        .map_err(|e| err(path, format!("{e}; or give the rotation as `axis` = [x, y, z] and `angle_deg`")))
}
