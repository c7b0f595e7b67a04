//! The step-cost scaling measurement: one PMP step and one DLS step on the same
//! synthetic spatial snake, for any number of joints.
//!
//! Both `benches/scaling.rs` (criterion) and `pmp bench scaling` build their subjects here and
//! time them with [`Stepper::time_steps`], so they measure exactly the same thing.
//!
//! * **The snake**: [`pmp_chain::synthetic::spatial_snake`]`(n, `[`SNAKE_REACH`]`)`, starting
//!   gently bent ([`SnakeTask::q0`]) and asked to bring its `tip` to the tip position of
//!   another bent posture (reachable by construction). Its joints have no limits, so the PMP
//!   scene has no range-of-motion field: the task is position only for both methods.
//! * **PMP** ([`PmpScaling`]): one `Simulation::step(dt)` with `Integrator::Euler { dt }`,
//!   dt = [`EULER_DT`], a `PositionField` (K₁/B = 1, K₂ = 50) under a terminal gate of
//!   [`GESTURE_DURATION`]. Every step includes Euler's Γ saturation (λmax of C·H).
//! * **DLS** ([`DlsScaling`]): one [`DlsStep::step`] on the position task (m = 3), λ = 0.05,
//!   α = 1, in the form asked for ([`Form::Auto`]: the m×m task-space form for n ≥ 3).

use std::hint::black_box;
use std::time::{Duration, Instant};

use nalgebra::Vector3;
use pmp_chain::{Data, FrameId, Model, Pose, synthetic};
use pmp_field::PositionField;
use pmp_synergy::{Gate, Integrator, Scene, Simulation};

use crate::{BaselineError, DlsOptions, DlsStep, Form, Mode};

/// The joint counts of the scaling measurement.
pub const SCALING_DOFS: [usize; 10] = [7, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096];

/// The snake's length (m), whatever its number of joints.
pub const SNAKE_REACH: f64 = 2.0;

/// Euler's step (s): 2⁻¹³ ≈ 0.12 ms, near the paper's 0.1 ms but a power of two, so that
/// t = k·dt is exact and each `Simulation::step(dt)` is exactly one Euler step (with 1e-4 the
/// rounding of t + dt can add a spurious tiny second step).
pub const EULER_DT: f64 = 1.0 / 8192.0;

/// The gate's duration T (s).
pub const GESTURE_DURATION: f64 = 1.0;

/// The PMP gesture is rebuilt (outside the timing) once t reaches this fraction of T, so every
/// timed step is an ordinary mid-gesture step, not one at or past the deadline.
const RESET_FRACTION: f64 = 0.9;

/// The reach task both methods solve on an n-joint snake.
#[derive(Debug, Clone)]
pub struct SnakeTask {
    /// The snake.
    pub model: Model,
    /// Its `tip` frame.
    pub tip: FrameId,
    /// Start posture: every joint at 2/n rad, a gentle bend of the same total curvature for
    /// any n (uniform angles of fixed size would coil a long snake into a ball).
    pub q0: Vec<f64>,
    /// Goal: the tip position at every joint −1.5/n rad (reachable by construction).
    pub goal: Vector3<f64>,
}

impl SnakeTask {
    /// The task for an `n`-joint snake (1 ≤ n ≤ [`synthetic::MAX_JOINTS`]).
    pub fn new(n: usize) -> Result<Self, BaselineError> {
        let model = synthetic::spatial_snake(n, SNAKE_REACH)?;
        let tip = model.frame_id("tip")?;
        let q0 = vec![2.0 / n as f64; n];
        let q_goal = vec![-1.5 / n as f64; n];
        let mut data = Data::new(&model);
        data.update(&model, &q_goal)?;
        let goal = data.frame_position(tip).coords;
        Ok(Self { model, tip, q0, goal })
    }

    /// The number of joints.
    pub fn dof(&self) -> usize {
        self.model.dof()
    }

    /// A fresh PMP simulation of the task (see the module docs).
    pub fn simulation(&self) -> Result<Simulation, BaselineError> {
        let mut scene = Scene::new();
        let body = scene.add_body("snake", self.model.clone(), self.q0.clone())?;
        let gate = scene.add_gate(Gate::terminal(0.0, GESTURE_DURATION)?);
        scene.add_field(body, gate, PositionField::reach(self.tip, self.goal, gate, 1.0, 50.0)?)?;
        Ok(Simulation::new(scene, Integrator::Euler { dt: EULER_DT })?)
    }
}

/// Something whose step cost is measured.
pub trait Stepper {
    /// Runs `steps` steps and returns the time they took, excluding any reset between them.
    fn time_steps(&mut self, steps: u64) -> Result<Duration, BaselineError>;
}

/// One PMP step (`Simulation::step(EULER_DT)`) on a [`SnakeTask`].
pub struct PmpScaling {
    task: SnakeTask,
    sim: Simulation,
}

impl PmpScaling {
    /// Builds the task and its simulation for an `n`-joint snake.
    pub fn new(n: usize) -> Result<Self, BaselineError> {
        let task = SnakeTask::new(n)?;
        let sim = task.simulation()?;
        Ok(Self { task, sim })
    }

    /// The task.
    pub fn task(&self) -> &SnakeTask {
        &self.task
    }

    /// The running simulation.
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// One step, untimed (restarts the gesture first if it is near its deadline).
    pub fn step(&mut self) -> Result<(), BaselineError> {
        self.time_steps(1).map(|_| ())
    }
}

impl Stepper for PmpScaling {
    fn time_steps(&mut self, steps: u64) -> Result<Duration, BaselineError> {
        let reset_at = RESET_FRACTION * GESTURE_DURATION;
        let mut total = Duration::ZERO;
        let mut left = steps;
        while left > 0 {
            if self.sim.time() >= reset_at {
                self.sim = self.task.simulation()?;
            }
            // Steps left before the reset point: time them in one run (one clock read per run).
            let room = (((reset_at - self.sim.time()) / EULER_DT).ceil() as u64).max(1);
            let k = left.min(room);
            let start = Instant::now();
            for _ in 0..k {
                self.sim.step(EULER_DT)?;
            }
            total += start.elapsed();
            left -= k;
        }
        Ok(total)
    }
}

/// One DLS step ([`DlsStep::step`]) on a [`SnakeTask`]'s position goal.
pub struct DlsScaling {
    task: SnakeTask,
    step: DlsStep,
    q: Vec<f64>,
    goal: Pose,
}

impl DlsScaling {
    /// Builds the task and a DLS workspace in `form` for an `n`-joint snake. The joint-space
    /// form allocates 8·n² bytes.
    pub fn new(n: usize, form: Form) -> Result<Self, BaselineError> {
        let task = SnakeTask::new(n)?;
        let options = DlsOptions { mode: Mode::Position, form, ..Default::default() };
        let step = DlsStep::new(task.model.clone(), task.tip, options)?;
        let goal = Pose::translation(task.goal.x, task.goal.y, task.goal.z);
        let q = task.q0.clone();
        Ok(Self { task, step, q, goal })
    }

    /// The task.
    pub fn task(&self) -> &SnakeTask {
        &self.task
    }

    /// The form in use ([`Form::Auto`] resolved).
    pub fn form(&self) -> Form {
        self.step.form()
    }

    /// The current posture.
    pub fn q(&self) -> &[f64] {
        &self.q
    }
}

impl Stepper for DlsScaling {
    fn time_steps(&mut self, steps: u64) -> Result<Duration, BaselineError> {
        // No reset: a DLS step costs the same whether or not it has converged (the same
        // products and factorisation run on whatever the values are).
        let start = Instant::now();
        for _ in 0..steps {
            black_box(self.step.step(&mut self.q, &self.goal)?);
        }
        Ok(start.elapsed())
    }
}

/// The result of [`measure`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// The median over batches of the time per step (ns).
    pub median_ns: f64,
    /// How many batches were timed.
    pub batches: usize,
    /// Steps per batch.
    pub batch_steps: u64,
}

/// Times `stepper`: warms up for about a tenth of `min_time` (which also sizes the batches to
/// about a twentieth of it), then repeats batches until at least `min_time` has been measured
/// and at least 5 batches have run. Returns the median ns per step over the batches: the
/// median, because a shared machine adds occasional slow batches, never fast ones.
pub fn measure(stepper: &mut dyn Stepper, min_time: Duration) -> Result<Measurement, BaselineError> {
    let warm_up = min_time / 10;
    let (mut steps, mut spent, mut ran) = (1_u64, Duration::ZERO, 0_u64);
    while spent < warm_up {
        spent += stepper.time_steps(steps)?;
        ran += steps;
        steps = steps.saturating_mul(2);
    }
    let per_step = spent.as_secs_f64() / ran.max(1) as f64;
    let batch_steps =
        if per_step > 0.0 { ((min_time.as_secs_f64() / 20.0) / per_step).ceil() as u64 } else { 1 }.max(1);
    let mut samples = Vec::new();
    let mut total = Duration::ZERO;
    while total < min_time || samples.len() < 5 {
        let t = stepper.time_steps(batch_steps)?;
        total += t;
        samples.push(t.as_secs_f64() * 1e9 / batch_steps as f64);
    }
    Ok(Measurement { median_ns: median(&mut samples), batches: samples.len(), batch_steps })
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let k = v.len() / 2;
    if v.len() % 2 == 1 { v[k] } else { 0.5 * (v[k - 1] + v[k]) }
}

/// The least-squares slope of log(y) against log(x): the exponent p of y ∝ xᵖ. NaN with fewer
/// than two distinct x.
pub fn loglog_slope(x: &[f64], y: &[f64]) -> f64 {
    assert_eq!(x.len(), y.len(), "as many x as y");
    let (lx, ly): (Vec<f64>, Vec<f64>) = x.iter().zip(y).map(|(a, b)| (a.ln(), b.ln())).unzip();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    if sxx > 0.0 { sxy / sxx } else { f64::NAN }
}
