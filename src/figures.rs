//! The paper's figures as scenes built with the public API, each returning its numbers.
//! `examples/figN.rs` print them; `tests/paper_figures.rs` asserts them; both call these.
//!
//! Units: SI (m, s, rad) unless a name says `deg`.

use std::sync::{Arc, OnceLock};

use nalgebra::{Rotation3, Vector3};
use pmp_chain::{Data, Model, Pose, synthetic};
use pmp_field::{GateId, Gating, MovingTarget, PoseField, PositionField, RangeOfMotion, Stiffness, Stroke};
use pmp_synergy::analysis;
use pmp_synergy::{Compliance, Gate, Integrator, Outcome, Record, RunOptions, Scene, Simulation, SynergyError};

/// Everything a figure needs to report can fail only through a typed error.
pub type FigResult<T> = Result<T, Box<dyn std::error::Error + Send + Sync>>;

fn deg(d: f64) -> f64 {
    d.to_radians()
}

/// Max distance of a path from the chord between its ends, divided by the chord length.
pub fn max_deviation_over_chord(path: &[Vector3<f64>]) -> f64 {
    let (a, b) = (path[0], *path.last().expect("non-empty path"));
    let chord = b - a;
    let u = chord.normalize();
    path.iter().map(|p| ((p - a) - u * (p - a).dot(&u)).norm()).fold(0.0, f64::max) / chord.norm()
}

// ------------------------------------------------------------------------------ Fig. 2

/// Fig. 2: a point under ṗ = Γ K (P_T − p)/B, isotropic (α = 0) and rotated (α = −15°).
#[derive(Debug, Clone)]
pub struct Fig2 {
    pub straight: Record,
    pub curved: Record,
    pub straight_max_dev_over_chord: f64,
    pub curved_max_dev_over_chord: f64,
    /// e^(−α·cot α)·sin|α|: the closed form for the rotated field's logarithmic spiral.
    pub curved_closed_form: f64,
    pub peak_speed_time_s: f64,
    pub final_error_m: f64,
}

/// One point-to-point movement of a free 2-D point (compliance 1/B = 1) in field `stiffness`.
pub fn point_reach(
    stiffness: Stiffness,
    start: Vector3<f64>,
    goal: Vector3<f64>,
    integrator: Integrator,
) -> Result<Outcome, SynergyError> {
    let point = synthetic::free_point(2).expect("valid");
    let frame = point.frame_id("point").expect("free point frame");
    let mut scene = Scene::new();
    let body = scene.add_body("point", point, vec![start.x, start.y])?;
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0)?);
    // The point itself is pulled: the target does not move (it starts at the goal).
    let target = MovingTarget::toward(gate, goal, Stiffness::Isotropic(1.0)).and_then(|t| t.starting_at(goal));
    let field = target.and_then(|t| PositionField::new(frame, t, stiffness)).map_err(|e| SynergyError::Field {
        body: "point".into(),
        field: "position".into(),
        source: e,
    })?;
    scene.add_field(body, gate, field)?;
    Simulation::new(scene, integrator)?.run(&RunOptions { record_interval: Some(0.002), ..Default::default() })
}

pub fn fig2() -> FigResult<Fig2> {
    let (start, goal) = (Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.3, 0.0, 0.0));
    let straight = point_reach(Stiffness::isotropic(1.0)?, start, goal, Integrator::default())?;
    let alpha = deg(-15.0);
    let curved = point_reach(Stiffness::rotated(1.0, alpha)?, start, goal, Integrator::default())?;
    let path = |o: &Outcome| o.record.task_values(0);
    let t = straight.record.times();
    let speed = straight.record.task_speeds(0);
    Ok(Fig2 {
        straight_max_dev_over_chord: max_deviation_over_chord(&path(&straight)),
        curved_max_dev_over_chord: max_deviation_over_chord(&path(&curved)),
        curved_closed_form: (-alpha / alpha.tan()).exp() * alpha.abs().sin(),
        peak_speed_time_s: analysis::peak_time(&t, &speed),
        final_error_m: straight.report.tasks[0].error.max(curved.report.tasks[0].error),
        straight: straight.record,
        curved: curved.record,
    })
}

// ------------------------------------------------------------------------------ Figs. 3–4

/// A sampled stroke sequence: block A with several strokes, evaluated exactly.
#[derive(Debug, Clone)]
pub struct StrokePath {
    pub t: Vec<f64>,
    pub path: Vec<Vector3<f64>>,
    pub speed: Vec<f64>,
    pub gates: Vec<Gate>,
}

/// Samples the superposed moving target of strokes through `via` (one gate each).
pub fn superposed_strokes(
    start: Vector3<f64>,
    via: &[Vector3<f64>],
    gates: &[Gate],
    rate: Stiffness,
    dt: f64,
) -> FigResult<StrokePath> {
    let strokes = via.iter().enumerate().map(|(i, p)| Stroke { gate: GateId(i), to: *p, rate }).collect();
    let target = MovingTarget::through(strokes)?.starting_at(start)?;
    let end = gates.iter().filter_map(|g| g.end()).fold(0.0, f64::max);
    let n = (end / dt).round() as usize;
    let t: Vec<f64> = (0..=n).map(|k| k as f64 * dt).collect();
    let path: Vec<Vector3<f64>> = t
        .iter()
        .map(|&ti| {
            let sigma: Vec<f64> = gates.iter().map(|g| g.sigma(ti)).collect();
            target.value(&pmp_field::Clock { t: ti, sigma: &sigma })
        })
        .collect();
    let speed = analysis::speed(&t, &path);
    Ok(StrokePath { t, path, speed, gates: gates.to_vec() })
}

/// Fig. 3: two curved strokes (α = −15°), 50 % overlap.
#[derive(Debug, Clone)]
pub struct Fig3 {
    pub superposed: StrokePath,
    /// The alternative: both gated attractors summed on one point (through the scheduler).
    pub summed: Record,
    pub target1_miss_m: f64,
    pub summed_target1_miss_m: f64,
    /// Largest speed change between consecutive samples, relative to the peak speed.
    pub max_speed_jump_rel: f64,
    pub summed_max_speed_jump_rel: f64,
    pub final_error_m: f64,
}

fn max_jump_rel(speed: &[f64]) -> f64 {
    let peak = speed.iter().copied().fold(0.0, f64::max);
    speed.windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0, f64::max) / peak
}

pub fn fig3() -> FigResult<Fig3> {
    let start = Vector3::zeros();
    let via = [Vector3::new(0.2, 0.2, 0.0), Vector3::new(0.4, 0.0, 0.0)];
    let gates = Gate::strokes(0.0, 1.0, 2, 0.5)?;
    let rate = Stiffness::rotated(1.0, deg(-15.0))?;
    let dt = 1e-3;
    let superposed = superposed_strokes(start, &via, &gates, rate, dt)?;
    let miss = |path: &[Vector3<f64>]| path.iter().map(|p| (p - via[0]).norm()).fold(f64::INFINITY, f64::min);

    // The alternative: ṗ = Σᵢ Γᵢ K (Pᵢ − p) on one point.
    let point = synthetic::free_point(2)?;
    let frame = point.frame_id("point")?;
    let mut scene = Scene::new();
    let body = scene.add_body("point", point, vec![0.0, 0.0])?;
    for (i, g) in gates.iter().enumerate() {
        let gate = scene.add_gate(*g);
        let target = MovingTarget::toward(gate, via[i], Stiffness::Isotropic(1.0))?.starting_at(via[i])?;
        scene.add_field(body, gate, PositionField::new(frame, target, rate)?.named(&format!("stroke{i}")))?;
    }
    let summed = Simulation::new(scene, Integrator::default())?
        .run(&RunOptions { record_interval: Some(dt), ..Default::default() })?;
    let summed_path = summed.record.task_values(0);
    let summed_speed = analysis::speed(&summed.record.times(), &summed_path);
    Ok(Fig3 {
        target1_miss_m: miss(&superposed.path),
        summed_target1_miss_m: miss(&summed_path),
        max_speed_jump_rel: max_jump_rel(&superposed.speed),
        summed_max_speed_jump_rel: max_jump_rel(&summed_speed),
        final_error_m: (superposed.path.last().expect("samples") - via[1]).norm(),
        superposed,
        summed: summed.record,
    })
}

/// Fig. 4: twelve curved strokes alternating left and right with a seeded jitter.
#[derive(Debug, Clone)]
pub struct Fig4 {
    pub strokes: StrokePath,
    pub curvature: Vec<f64>,
    pub fit: analysis::PowerLawFit,
    /// Correlation of c and v (not logged).
    pub r_c_v: f64,
}

/// A small deterministic generator (SplitMix64) for the jitter: no dependency, same numbers
/// everywhere.
pub fn splitmix(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *seed;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

/// The geometry of Fig. 4's scribble.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scribble {
    /// Via points alternate at ±`amplitude` (m) on x…
    pub amplitude: f64,
    /// …while advancing by `advance` (m) along y per stroke…
    pub advance: f64,
    /// …with a uniform jitter of ±`jitter`/2 (m) on both coordinates (seeded).
    pub jitter: f64,
    pub strokes: usize,
    /// Duration of each stroke (s); strokes overlap by 50 %.
    pub duration: f64,
    pub seed: u64,
}

impl Default for Scribble {
    fn default() -> Self {
        // The paper's scribble repeats in place ("pseudo-repetition") with a slight jitter.
        Self { amplitude: 0.05, advance: 0.0, jitter: 0.01, strokes: 12, duration: 0.5, seed: 4 }
    }
}

pub fn fig4() -> FigResult<Fig4> {
    fig4_with(&Scribble::default())
}

pub fn fig4_with(s: &Scribble) -> FigResult<Fig4> {
    let mut seed = s.seed;
    let count = s.strokes;
    let via: Vec<Vector3<f64>> = (0..count)
        .map(|i| {
            let side = if i % 2 == 0 { 1.0 } else { -1.0 };
            let jx = s.jitter * (splitmix(&mut seed) - 0.5);
            let jy = s.jitter * (splitmix(&mut seed) - 0.5);
            Vector3::new(side * s.amplitude + jx, s.advance * i as f64 + jy, 0.0)
        })
        .collect();
    let gates = Gate::strokes(0.0, s.duration, count, 0.5)?;
    let strokes = superposed_strokes(Vector3::zeros(), &via, &gates, Stiffness::rotated(1.0, deg(-15.0))?, 1e-3)?;
    let curvature = analysis::curvature(&strokes.t, &strokes.path);
    // Fit over the middle of the scribble (leave out the first and last stroke's transients).
    let (t0, t1) = (gates[1].start(), gates[count - 2].end().expect("terminal"));
    let window: Vec<usize> = (0..strokes.t.len()).filter(|&i| strokes.t[i] >= t0 && strokes.t[i] <= t1).collect();
    let range = window[0]..window[window.len() - 1] + 1;
    let fit = analysis::power_law(&strokes.speed, &curvature, range.clone());
    let r_c_v = analysis::correlation(&curvature[range.clone()], &strokes.speed[range]);
    Ok(Fig4 { strokes, curvature, fit, r_c_v })
}

// ------------------------------------------------------------------------------ arm figures

/// The gains of the arm figures: [`Gains::PAPER`] by default (§5), with C = I and B = 1.
pub use pmp_field::Gains;

/// The start posture of Figs. 6, 8, 9 (deg): arm down, elbow bent 30°.
pub const START_DEG: [f64; 7] = [0.0, 0.0, 0.0, 30.0, 0.0, 0.0, 0.0];

/// Hand position of the paper arm at posture `q`.
pub fn hand_position(model: &Model, q: &[f64]) -> Vector3<f64> {
    let mut data = Data::new(model);
    data.update(model, q).expect("valid posture");
    data.frame_position(model.frame_id("hand_tip").expect("paper arm")).coords
}

/// A reach task of the paper arm: which fields, which goal, which integrator.
#[derive(Debug, Clone)]
pub struct Reach {
    pub q0: Vec<f64>,
    pub goal: Vector3<f64>,
    pub pose_goal: Option<Rotation3<f64>>,
    pub range_of_motion: bool,
    /// The range-of-motion field's gate: `None` shares the reach's gate (Eq. 11 as written);
    /// `Some(rate)` gives it a constant gate Γ = rate (1/s). A barrier is a constraint, not a
    /// goal: on the terminal gate, its balance against the attractor is a slow mode that Γ → ∞
    /// squeezes into the last milliseconds (see [`fig8_reach`]).
    pub limits_rate: Option<f64>,
    pub gains: Gains,
    pub compliance: Compliance,
    pub integrator: Integrator,
    pub record_interval: Option<f64>,
}

impl Reach {
    /// Runs the reach on the right paper arm under one gate (t₀ = 0, T = 1 s).
    pub fn run(&self) -> Result<Outcome, SynergyError> {
        let options = RunOptions { record_interval: self.record_interval, ..Default::default() };
        self.simulation()?.run(&options)
    }

    /// The reach as a ready [`Simulation`] (for control-loop use with `step`).
    pub fn simulation(&self) -> Result<Simulation, SynergyError> {
        // Built once and shared by every reach: building a model (names, maps) costs more
        // than a covert gesture's integration.
        static ARM: OnceLock<Arc<Model>> = OnceLock::new();
        let arm = ARM.get_or_init(|| Arc::new(Model::paper_arm())).clone();
        let hand = arm.frame_id("hand_tip").expect("paper arm");
        let mut scene = Scene::new();
        let body = scene.add_body("right", arm, self.q0.clone())?;
        scene.set_compliance(body, self.compliance.clone())?;
        let gate = scene.add_gate(Gate::terminal(0.0, 1.0)?);
        let field_err = |e| SynergyError::Field { body: "right".into(), field: "setup".into(), source: e };
        let g = self.gains;
        scene.add_field(body, gate, PositionField::reach(hand, self.goal, gate, g.k1, g.k2).map_err(field_err)?)?;
        if let Some(r) = &self.pose_goal {
            scene.add_field(body, gate, PoseField::reach(hand, r, gate, g.k3, g.k4).map_err(field_err)?)?;
        }
        if self.range_of_motion {
            let limits = match self.limits_rate {
                Some(rate) => scene.add_gate(Gate::constant(0.0, rate)?),
                None => gate,
            };
            let rom = scene.add_field(body, limits, RangeOfMotion::new(g.k_rom, g.gamma).map_err(field_err)?.soft())?;
            // Eq. 10 as the paper has it (a soft barrier). The paper's Eq. 11: the barrier shares Γ (Fig. 9); on Fig. 8's constant gate
            // shared and paced are the same.
            scene.set_gating(rom, Gating::Shared)?;
        }
        Simulation::new(scene, self.integrator)
    }
}

/// Fig. 6: position reach with K₁ = 1, K₂ = 50, C = I, T = 1 s, goal 1.04 m from the hand.
pub fn fig6_reach(integrator: Integrator) -> Reach {
    let q0: Vec<f64> = START_DEG.iter().map(|d| deg(*d)).collect();
    let p0 = hand_position(&Model::paper_arm(), &q0);
    let direction = Vector3::new(0.3, -0.55, -0.78).normalize();
    Reach {
        goal: p0 + direction * 1.04,
        q0,
        pose_goal: None,
        range_of_motion: false,
        limits_rate: None,
        gains: Gains::default(),
        compliance: Compliance::Identity,
        integrator,
        record_interval: Some(0.002),
    }
}

/// Fig. 8: hand to the face, which needs more elbow flexion than the range allows.
///
/// The range-of-motion field has its own constant gate, Γ = [`FIG8_LIMITS_RATE`]. On the
/// reach's terminal gate (Eq. 11 as written) barrier and attractor settle into a balance 2.6 mm
/// short of the goal along a slow mode, e^(−λσ) with λ < 1/3, whose real-time speed Γ·λ·e^(−λσ)
/// grows toward the deadline: the joints moved 6° in the last 2 % of the gesture, 4° of it in the
/// last 2 ms. The paper's saturated Euler hides it (1.7° in the last 2 %). On a bounded gate the
/// barrier still holds every joint inside its range, the attractor's Γ → ∞ wins at the end, and
/// the hand reaches the goal: the last 2 % moves the joints by < 0.8°.
pub fn fig8_reach(range_of_motion: bool, integrator: Integrator) -> Reach {
    let q0: Vec<f64> = START_DEG.iter().map(|d| deg(*d)).collect();
    Reach {
        q0,
        goal: Vector3::new(-0.1, -0.2, -0.1),
        pose_goal: None,
        range_of_motion,
        limits_rate: Some(FIG8_LIMITS_RATE),
        gains: Gains::default(),
        compliance: Compliance::Identity,
        integrator,
        record_interval: Some(0.002),
    }
}

/// The rate (1/s) of Fig. 8's range-of-motion gate. The barrier's hold grows with it only
/// logarithmically (its torque is exponential in the depth): at rates 5, 10, 20 and 50 the
/// tightest joint ends 2.1°, 3.9°, 5.6° and 7.2° inside its limit (at 5 it crossed it by 0.14° on
/// the way). 10/s is the terminal gate's Γ at 75 % of a 1 s reach.
pub const FIG8_LIMITS_RATE: f64 = 10.0;

/// The posture (deg) whose hand pose is Fig. 9's goal: a feasible pose by construction.
pub const FIG9_GOAL_DEG: [f64; 7] = [-10.0, 30.0, 60.0, 70.0, 20.0, 5.0, -10.0];

/// Fig. 9: position + pose + range of motion, goal = the hand pose at [`FIG9_GOAL_DEG`].
pub fn fig9_reach(integrator: Integrator) -> Reach {
    fig9_reach_to(&FIG9_GOAL_DEG, integrator)
}

/// Position + pose + range of motion toward the hand pose at posture `goal_deg`.
pub fn fig9_reach_to(goal_deg: &[f64; 7], integrator: Integrator) -> Reach {
    let arm = Model::paper_arm();
    let q_goal: Vec<f64> = goal_deg.iter().map(|d| deg(*d)).collect();
    let mut data = Data::new(&arm);
    data.update(&arm, &q_goal).expect("valid posture");
    let pose = data.frame_pose(arm.frame_id("hand_tip").expect("paper arm"));
    let mut reach = fig6_reach(integrator);
    reach.goal = pose.translation.vector;
    reach.range_of_motion = true;
    reach.pose_goal = Some(pose.rotation);
    reach
}

/// Fig. 7: both arms, one gate, hands starting at different distances from one shared goal.
/// Fig. 7's two arms, right and left, their shoulders 0.4 m apart.
pub fn fig7_arms() -> [Model; 2] {
    let shoulder = 0.2;
    [
        Model::paper_arm().placed_at(&Pose::translation(shoulder, 0.0, 0.0)),
        Model::paper_arm_left().placed_at(&Pose::translation(-shoulder, 0.0, 0.0)),
    ]
}

pub fn fig7(integrator: Integrator) -> Result<Outcome, SynergyError> {
    let [right, left] = fig7_arms();
    let goal = Vector3::new(0.0, -0.6, 0.35);
    let q_right: Vec<f64> = START_DEG.iter().map(|d| deg(*d)).collect();
    let q_left: Vec<f64> = [0.0, 10.0, 50.0, 80.0, 0.0, 0.0, 0.0].iter().map(|d| deg(*d)).collect();
    let mut scene = Scene::new();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0)?);
    let field_err = |e| SynergyError::Field { body: "arm".into(), field: "position".into(), source: e };
    for (name, model, q0) in [("right", right, q_right), ("left", left, q_left)] {
        let hand = model.frame_id("hand_tip").expect("paper arm");
        let body = scene.add_body(name, model, q0)?;
        scene.add_field(body, gate, PositionField::reach(hand, goal, gate, 1.0, 50.0).map_err(field_err)?)?;
    }
    Simulation::new(scene, integrator)?.run(&RunOptions { record_interval: Some(0.0005), ..Default::default() })
}

/// The first time a hand's distance to its goal falls within `fraction` of its start distance.
pub fn arrival_time(record: &Record, field: usize, fraction: f64) -> f64 {
    let (t, e) = (record.times(), record.task_errors(field));
    let threshold = fraction * e[0];
    match e.iter().position(|&x| x <= threshold) {
        Some(0) | None => f64::NAN,
        Some(k) => t[k - 1] + (t[k] - t[k - 1]) * (e[k - 1] - threshold) / (e[k - 1] - e[k]),
    }
}
