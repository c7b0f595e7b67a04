//! Block A: the moving target, Eqs. (4) and (16), stroke superposition (Figs. 3–4), goals that
//! move, and changes of goal in mid-gesture.

use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};

use crate::{Clock, FieldError, GateId};

/// A stiffness matrix K (Eqs. 1, 4, 7). Targets use it as K₁/B, fields as K₂ or K₄.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stiffness {
    /// k·I: straight force lines.
    Isotropic(f64),
    /// The anisotropic field of §3 in the xy-plane: k·[[cos α, sin α], [−sin α, cos α]]
    /// (curved force lines), with stiffness `kz` along z.
    Rotated { k: f64, alpha: f64, kz: f64 },
    /// Any 3×3 matrix. Its eigenvalues must have positive real parts for an attractor.
    Matrix(Matrix3<f64>),
}

impl Stiffness {
    /// k·I, checked: k finite and positive.
    pub fn isotropic(k: f64) -> Result<Self, FieldError> {
        check_gain("stiffness", k)?;
        Ok(Self::Isotropic(k))
    }

    /// The rotated planar field of §3 (α in radians, |α| < 90° so that it attracts), with k
    /// along z too.
    pub fn rotated(k: f64, alpha: f64) -> Result<Self, FieldError> {
        check_gain("stiffness", k)?;
        if !(alpha.is_finite() && alpha.abs() < std::f64::consts::FRAC_PI_2) {
            return Err(invalid("stiffness", format!("rotation angle {alpha} rad is not within (−π/2, π/2)")));
        }
        Ok(Self::Rotated { k, alpha, kz: k })
    }

    /// The matrix K.
    pub fn matrix(&self) -> Matrix3<f64> {
        match *self {
            Self::Isotropic(k) => Matrix3::identity() * k,
            Self::Rotated { k, alpha, kz } => {
                let (s, c) = alpha.sin_cos();
                Matrix3::new(k * c, k * s, 0.0, -k * s, k * c, 0.0, 0.0, 0.0, kz)
            }
            Self::Matrix(m) => m,
        }
    }

    /// K·v.
    #[inline]
    pub fn apply(&self, v: &Vector3<f64>) -> Vector3<f64> {
        match *self {
            Self::Isotropic(k) => v * k,
            _ => self.matrix() * v,
        }
    }

    /// exp(−σK)·v, the solution operator of u̇ = −Γ K u after gate progress σ. Exact for
    /// every kind; σ = ∞ gives 0 (the attractor has been reached).
    pub fn decay(&self, sigma: f64, v: &Vector3<f64>) -> Vector3<f64> {
        if sigma == f64::INFINITY {
            return Vector3::zeros();
        }
        match *self {
            Self::Isotropic(k) => v * (-k * sigma).exp(),
            // K = k(cI + sJ), J = [[0, 1], [−1, 0]]: exp(−σK) = e^{−σkc}(cos(σks)I − sin(σks)J).
            Self::Rotated { k, alpha, kz } => {
                let (s, c) = alpha.sin_cos();
                let (sn, cs) = (sigma * k * s).sin_cos();
                let e = (-sigma * k * c).exp();
                Vector3::new(e * (cs * v.x - sn * v.y), e * (sn * v.x + cs * v.y), v.z * (-kz * sigma).exp())
            }
            Self::Matrix(m) => (m * -sigma).exp() * v,
        }
    }

    pub(crate) fn check(&self, what: &str) -> Result<(), FieldError> {
        if self.matrix().iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(invalid(what, "stiffness is not finite".into()))
        }
    }
}

pub(crate) fn invalid(field: &str, reason: String) -> FieldError {
    FieldError::Invalid { field: field.to_owned(), reason }
}

pub(crate) fn check_gain(what: &str, k: f64) -> Result<(), FieldError> {
    if k.is_finite() && k > 0.0 { Ok(()) } else { Err(invalid(what, format!("gain {k} must be finite and positive"))) }
}

pub(crate) fn check_vector(what: &str, v: &Vector3<f64>) -> Result<(), FieldError> {
    if v.iter().all(|x| x.is_finite()) { Ok(()) } else { Err(invalid(what, format!("target {v:?} is not finite"))) }
}

/// One stroke of a moving target: under gate `gate` it drives its own displacement u toward
/// D = `to` − (previous via point) with u̇ = Γ·(K₁/B)·(D − u) (Eq. 4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke {
    pub gate: GateId,
    /// The via point this stroke aims at.
    pub to: Vector3<f64>,
    /// K₁/B (or K₃/B for a pose target).
    pub rate: Stiffness,
}

/// A goal that moves with time: a partner's hand at a hand-over, a conveyor. A target
/// following it meets the goal's position at the deadline (see [`MovingTarget::ending_on`]).
pub trait GoalPath: Send + Sync + std::fmt::Debug {
    /// The goal at time `t` (s). Must be finite.
    fn at(&self, t: f64) -> Vector3<f64>;

    /// Its velocity at `t` (m/s), for a change of goal that keeps the target's velocity. The
    /// default differentiates [`at`](Self::at) numerically.
    fn velocity(&self, t: f64) -> Vector3<f64> {
        let h = 1e-6 * (1.0 + t.abs());
        (self.at(t + h) - self.at(t - h)) / (2.0 * h)
    }
}

/// How a [`Waypoints`] path passes its points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Straight segments at constant speed: the velocity jumps at every waypoint, and so does
    /// the speed of a hand following it.
    #[default]
    Linear,
    /// Cubic Hermite (Catmull–Rom) segments: the velocity at a waypoint is the chord of its
    /// neighbours, 0 at the first and the last. C¹: a hand following it keeps a smooth speed,
    /// and comes to rest where the path ends.
    Cubic,
}

/// A path through `(t, point)` waypoints, held before the first and after the last.
#[derive(Debug, Clone, PartialEq)]
pub struct Waypoints {
    points: Vec<(f64, Vector3<f64>)>,
    interpolation: Interpolation,
}

impl Waypoints {
    /// Checked: at least one waypoint, all finite, times strictly increasing. Linear segments.
    pub fn new(points: Vec<(f64, Vector3<f64>)>) -> Result<Self, FieldError> {
        if points.is_empty() {
            return Err(invalid("waypoints", "need at least one waypoint".into()));
        }
        if points.iter().any(|(t, p)| !(t.is_finite() && p.iter().all(|x| x.is_finite()))) {
            return Err(invalid("waypoints", "times and points must be finite".into()));
        }
        if points.windows(2).any(|w| w[1].0 <= w[0].0) {
            return Err(invalid("waypoints", "times must increase".into()));
        }
        Ok(Self { points, interpolation: Interpolation::Linear })
    }

    /// The same waypoints passed with `interpolation`.
    pub fn interpolated(mut self, interpolation: Interpolation) -> Self {
        self.interpolation = interpolation;
        self
    }

    /// The waypoints.
    pub fn points(&self) -> &[(f64, Vector3<f64>)] {
        &self.points
    }

    /// The segment index i with t in [tᵢ₋₁, tᵢ), 0 before the first, len after the last.
    fn segment(&self, t: f64) -> usize {
        self.points.partition_point(|(ti, _)| *ti <= t)
    }

    /// The velocity a cubic path has at waypoint k.
    fn tangent(&self, k: usize) -> Vector3<f64> {
        if k == 0 || k + 1 >= self.points.len() {
            return Vector3::zeros();
        }
        let ((ta, a), (tb, b)) = (self.points[k - 1], self.points[k + 1]);
        (b - a) / (tb - ta)
    }

    /// Position and velocity at `t`.
    fn eval(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let i = self.segment(t);
        if i == 0 || i == self.points.len() {
            return (self.points[i.saturating_sub(1)].1, Vector3::zeros());
        }
        let ((ta, a), (tb, b)) = (self.points[i - 1], self.points[i]);
        let h = tb - ta;
        let u = (t - ta) / h;
        match self.interpolation {
            Interpolation::Linear => (a + (b - a) * u, (b - a) / h),
            Interpolation::Cubic => {
                let (ma, mb) = (self.tangent(i - 1) * h, self.tangent(i) * h);
                let (u2, u3) = (u * u, u * u * u);
                let p = a * (2.0 * u3 - 3.0 * u2 + 1.0)
                    + ma * (u3 - 2.0 * u2 + u)
                    + b * (3.0 * u2 - 2.0 * u3)
                    + mb * (u3 - u2);
                let v = a * (6.0 * u2 - 6.0 * u)
                    + ma * (3.0 * u2 - 4.0 * u + 1.0)
                    + b * (6.0 * u - 6.0 * u2)
                    + mb * (3.0 * u2 - 2.0 * u);
                (p, v / h)
            }
        }
    }
}

impl GoalPath for Waypoints {
    fn at(&self, t: f64) -> Vector3<f64> {
        self.eval(t).0
    }
    /// Exact (right-continuous at waypoints of a linear path).
    fn velocity(&self, t: f64) -> Vector3<f64> {
        self.eval(t).1
    }
}

/// A new goal for a task in mid-gesture (see [`Field::retarget`](crate::Field::retarget)).
#[derive(Debug, Clone)]
pub enum Goal {
    /// A point (position tasks, world coordinates).
    Point(Vector3<f64>),
    /// A point that moves (position tasks): met at the deadline.
    Path(Arc<dyn GoalPath>),
    /// An orientation (pose tasks, world coordinates).
    Rotation(nalgebra::Rotation3<f64>),
}

/// Block A after a change of goal at progress σₑ of gate `gate`: from its value c there it
/// continues toward the new goal P′ and keeps its velocity,
///
/// p_T(s) = P′ − e^(−sK)(P′ − c) + s e^(−sK) w,   s = σ − σₑ,
///
/// the solution of Eq. (4) toward P′ plus a term that carries the old velocity and dies out
/// by the deadline (s → ∞). w = vₑ/Γₑ − K(P′ − c) makes dp_T/dσ, hence dp_T/dt, continuous.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Restart {
    gate: GateId,
    sigma: f64,
    from: Vector3<f64>,
    to: Vector3<f64>,
    bend: Vector3<f64>,
    rate: Stiffness,
}

/// Block A: the moving target p_T(t) of a task.
///
/// With strokes i = 1…m aiming at via points P₁…P_m from p₀, the target is the superposition
/// of stroke displacements p_T = p₀ + Σᵢ uᵢ with uᵢ = (I − exp(−σᵢ K₁/B))·(Pᵢ − Pᵢ₋₁). That is the
/// exact solution of Eq. (4) for each stroke, as a function of its gate's progress σᵢ. With one
/// stroke and K₁ = B it is the minimum-jerk polynomial p₀ + (P − p₀)·ξ(t). Overlapping gates
/// blend strokes smoothly and miss the intermediate via points, as in Fig. 3.
///
/// The final via point may move ([`ending_on`](Self::ending_on)): p_T = P(t) − e^(−σK)(P(t) − p₀)
/// for one stroke, which meets P at the deadline (σ = ∞). The goal may also change in
/// mid-gesture ([`retarget`](Self::retarget)); the target then continues from where it is.
#[derive(Debug, Clone)]
pub struct MovingTarget {
    /// p₀ fixed by the user, or `None` to start where the task is when the gesture begins.
    fixed_start: Option<Vector3<f64>>,
    start: Vector3<f64>,
    strokes: Vec<Stroke>,
    /// A moving final goal, replacing the last via point.
    path: Option<Arc<dyn GoalPath>>,
    /// The moving goal as built, before any change of goal ([`reset`](Self::reset)).
    built_path: Option<Arc<dyn GoalPath>>,
    restart: Option<Restart>,
}

/// t·exp(−σK)v with t·0 = 0 at σ = ∞.
fn carried(rate: &Stiffness, s: f64, v: &Vector3<f64>) -> Vector3<f64> {
    if s == f64::INFINITY { Vector3::zeros() } else { s * rate.decay(s, v) }
}

impl MovingTarget {
    /// A single stroke to `goal` under `gate` with rate K₁/B = `rate`.
    pub fn toward(gate: GateId, goal: Vector3<f64>, rate: Stiffness) -> Result<Self, FieldError> {
        Self::through(vec![Stroke { gate, to: goal, rate }])
    }

    /// A sequence of strokes through their via points (the last one is the goal).
    pub fn through(strokes: Vec<Stroke>) -> Result<Self, FieldError> {
        if strokes.is_empty() {
            return Err(invalid("moving target", "needs at least one stroke".into()));
        }
        for s in &strokes {
            check_vector("moving target", &s.to)?;
            s.rate.check("moving target")?;
        }
        Ok(Self { fixed_start: None, start: Vector3::zeros(), strokes, path: None, built_path: None, restart: None })
    }

    /// Starts from `p0` rather than from the task's value when the gesture begins.
    pub fn starting_at(mut self, p0: Vector3<f64>) -> Result<Self, FieldError> {
        check_vector("moving target start", &p0)?;
        self.fixed_start = Some(p0);
        self.start = p0;
        Ok(self)
    }

    /// Makes the final goal follow `path` (the last stroke's via point is ignored): the task
    /// meets the path's position at the deadline.
    pub fn ending_on(mut self, path: Arc<dyn GoalPath>) -> Self {
        self.built_path = Some(path.clone());
        self.path = Some(path);
        self
    }

    /// Sets p₀ to the task value at the beginning of the gesture (unless fixed by the user).
    pub fn begin(&mut self, current: Vector3<f64>) {
        self.start = self.fixed_start.unwrap_or(current);
    }

    /// The final goal at time `t`.
    pub fn goal(&self, t: f64) -> Vector3<f64> {
        match (&self.path, &self.restart) {
            (Some(path), _) => path.at(t),
            (None, Some(r)) => r.to,
            (None, None) => self.strokes.last().map_or(self.start, |s| s.to),
        }
    }

    /// dP/dt of a moving goal (0 for a fixed one).
    fn goal_velocity(&self, t: f64) -> Vector3<f64> {
        self.path.as_ref().map_or_else(Vector3::zeros, |p| p.velocity(t))
    }

    /// p_T at `clock` (gate progresses indexed by gate id).
    pub fn value(&self, clock: &Clock) -> Vector3<f64> {
        let goal = self.goal(clock.t);
        if let Some(r) = &self.restart {
            let s = (clock.sigma[r.gate.0] - r.sigma).max(0.0);
            return goal - r.rate.decay(s, &(goal - r.from)) + carried(&r.rate, s, &r.bend);
        }
        let mut p = self.start;
        let mut from = self.start;
        let last = self.strokes.len() - 1;
        for (i, s) in self.strokes.iter().enumerate() {
            let to = if i == last { goal } else { s.to };
            let d = to - from;
            p += d - s.rate.decay(clock.sigma[s.gate.0], &d);
            from = to;
        }
        p
    }

    /// dp_T/dt at `clock`, with `gamma[g]` = Γ_g now (0 where a gate's Γ is infinite: its
    /// strokes have arrived).
    pub fn velocity(&self, clock: &Clock, gamma: &[f64]) -> Vector3<f64> {
        let finite = |g: GateId| if gamma[g.0].is_finite() { gamma[g.0] } else { 0.0 };
        let (goal, goal_velocity) = (self.goal(clock.t), self.goal_velocity(clock.t));
        if let Some(r) = &self.restart {
            let s = (clock.sigma[r.gate.0] - r.sigma).max(0.0);
            // d/dσ of P′ − e^(−sK)(P′ − c) + s e^(−sK) w, and the goal's own motion.
            let along = r.rate.apply(&r.rate.decay(s, &(goal - r.from))) + r.rate.decay(s, &r.bend)
                - r.rate.apply(&carried(&r.rate, s, &r.bend));
            return finite(r.gate) * along + goal_velocity - r.rate.decay(s, &goal_velocity);
        }
        let mut v = Vector3::zeros();
        let mut from = self.start;
        let last = self.strokes.len() - 1;
        for (i, s) in self.strokes.iter().enumerate() {
            let sigma = clock.sigma[s.gate.0];
            let to = if i == last { goal } else { s.to };
            let d = to - from;
            v += finite(s.gate) * s.rate.apply(&s.rate.decay(sigma, &d));
            if i == last {
                v += goal_velocity - s.rate.decay(sigma, &goal_velocity);
            }
            from = to;
        }
        v
    }

    /// Changes the goal now (at `clock`, Γ of every gate in `gamma`): the target continues from
    /// its current value toward `goal` under `gate`, with its current velocity, and reaches it
    /// when `gate` closes. Strokes not yet drawn are dropped. Where Γ of `gate` is 0 now (the
    /// gate has not opened) the target starts from rest, which it is then unless other gates
    /// move it. `goal` is a point or a moving point (a pose target's ρ is a point too).
    pub fn retarget(&mut self, clock: &Clock, gamma: &[f64], gate: GateId, goal: &Goal) -> Result<(), FieldError> {
        let (goal, path) = match goal {
            Goal::Point(p) => (*p, None),
            Goal::Path(path) => (path.at(clock.t), Some(path.clone())),
            Goal::Rotation(_) => {
                return Err(invalid("moving target", "takes a point as its goal, not a rotation".into()));
            }
        };
        let now = (self.value(clock), self.velocity(clock, gamma));
        self.restart_from(clock, gamma, gate, (goal, path), now)
    }

    /// [`retarget`](Self::retarget) toward the point `goal` from value c and velocity v =
    /// dp_T/dt given by the caller, for a target whose coordinates change at the event (a pose
    /// task re-centring its reference: the same rotation has a new ρ).
    pub fn retarget_from(
        &mut self,
        clock: &Clock,
        gamma: &[f64],
        gate: GateId,
        goal: Vector3<f64>,
        now: (Vector3<f64>, Vector3<f64>),
    ) -> Result<(), FieldError> {
        check_vector("target value", &now.0)?;
        check_vector("target velocity", &now.1)?;
        self.restart_from(clock, gamma, gate, (goal, None), now)
    }

    fn restart_from(
        &mut self,
        clock: &Clock,
        gamma: &[f64],
        gate: GateId,
        (goal, path): (Vector3<f64>, Option<Arc<dyn GoalPath>>),
        (c, v): (Vector3<f64>, Vector3<f64>),
    ) -> Result<(), FieldError> {
        check_vector("new goal", &goal)?;
        let sigma = clock.sigma[gate.0];
        if !sigma.is_finite() {
            return Err(invalid("moving target", "its gate has closed: the gesture is over".into()));
        }
        let rate = self.restart.map_or_else(|| self.strokes.last().expect("one stroke at least").rate, |r| r.rate);
        self.path = path;
        let g = gamma[gate.0];
        let bend = if g > 0.0 && g.is_finite() { v / g - rate.apply(&(goal - c)) } else { Vector3::zeros() };
        self.restart = Some(Restart { gate, sigma, from: c, to: goal, bend, rate });
        Ok(())
    }

    /// Moves the last via point (the goal as built) to `to`: a pose target re-expressed in the
    /// reference its field chose when the gesture began.
    pub(crate) fn aim(&mut self, to: Vector3<f64>) {
        if let Some(last) = self.strokes.last_mut() {
            last.to = to;
        }
    }

    /// Forgets every change of goal ([`retarget`](Self::retarget)): the target as built, for a
    /// gesture run again from its start.
    pub fn reset(&mut self) {
        self.restart = None;
        self.path = self.built_path.clone();
    }

    /// The start p₀ (after [`begin`](Self::begin)).
    pub fn start(&self) -> Vector3<f64> {
        self.start
    }

    /// The strokes.
    pub fn strokes(&self) -> &[Stroke] {
        &self.strokes
    }

    /// The gates the target depends on (one per stroke), for `Field::gates`.
    pub fn gates(&self) -> Vec<GateId> {
        self.strokes.iter().map(|s| s.gate).chain(self.restart.map(|r| r.gate)).collect()
    }
}
