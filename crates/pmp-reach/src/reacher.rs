//! [`Reacher`]: one covert PMP gesture per target, alone or in parallel batches.
//!
//! (Over 500 lines: one reach is a sequence of gestures, restarts and budgets that reads best
//! in one piece.)

use std::sync::{Arc, OnceLock};
use std::time::Instant;

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use pmp_chain::{Data, FrameId, Model};
use pmp_field::{Gains, Gating, PoseField, PositionField, RangeOfMotion};
use pmp_synergy::{Gate, RateLimits, RunOptions, Scene, Simulation, SynergyError, Timing};
use rayon::prelude::*;

use crate::target::check_frame;
use crate::{Mode, ReachError, ReachOptions, ReachResult, SplitMix64, Start, Target};

/// Reaches a chain's tip to targets by covert PMP gestures, from one start posture.
///
/// Each [`reach`](Self::reach) builds one scene: one body, one terminal gate Γ(0, T), and
/// bound to it a position field, a Rodrigues pose field (pose mode) and the range-of-motion
/// barrier; it runs the gesture without records and checks the final posture. Reaches are
/// independent and deterministic, so [`reach_all`](Self::reach_all) runs them in parallel
/// with the same results as [`reach_sequential`](Self::reach_sequential), bit for bit.
///
/// ```
/// use pmp_chain::Model;
/// use pmp_reach::{Reacher, ReachOptions};
/// let arm = Model::paper_arm();
/// let reacher = Reacher::new(arm, "hand_tip", ReachOptions::default()).unwrap();
/// let targets = reacher.random_targets(4, 1).unwrap();
/// for r in reacher.reach_all(&targets) {
///     let r = r.unwrap();
///     println!("reached {} with {:.1e} m in {:.0} µs", r.reached, r.position_error_m, r.micros);
/// }
/// ```
#[derive(Debug, Clone)]
pub struct Reacher {
    /// Shared with every gesture's scene (no copy per target).
    model: Arc<Model>,
    tip: FrameId,
    options: ReachOptions,
    q0: Vec<f64>,
    restarts: Vec<Vec<f64>>,
    /// Built on the first miss, then shared: its 1024 forward kinematics take 0.5–0.8 ms, over
    /// a hundred times the rest of a reacher's setup (4 µs), too much for one made for a single
    /// target that its first gesture reaches.
    library: OnceLock<Library>,
}

/// The buffers that the reaches of one thread share: the last gesture's simulation, renewed
/// for the next ([`Simulation::renew`]: its kinematics and integrator workspaces), and the
/// kinematics a result is checked with. Any reacher may use any `ReachWork`: one sized for
/// another model is sized again. [`reach`](Reacher::reach) makes its own; pass one to
/// [`reach_with`](Reacher::reach_with) across reaches (the batch methods do, one per thread).
#[derive(Default)]
pub struct ReachWork {
    simulation: Option<Simulation>,
    check: Option<(Arc<Model>, Data)>,
}

impl std::fmt::Debug for ReachWork {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ReachWork").field("warm", &self.simulation.is_some()).finish_non_exhaustive()
    }
}

impl ReachWork {
    /// Kinematics for `model`, kept when they were made for it (the same `Arc`).
    fn data_for(&mut self, model: &Arc<Model>) -> &mut Data {
        if !self.check.as_ref().is_some_and(|(m, _)| Arc::ptr_eq(m, model)) {
            self.check = Some((model.clone(), Data::new(model)));
        }
        &mut self.check.as_mut().expect("just set").1
    }
}

/// [`RESTART_LIBRARY`] postures and their tip poses, from which each reach picks the
/// [`NEAREST_RESTARTS`] nearest its target.
#[derive(Debug, Clone)]
struct Library {
    postures: Vec<Vec<f64>>,
    tips: Vec<(Vector3<f64>, UnitQuaternion<f64>)>,
    /// The length that makes positions comparable with angles: the median distance of the
    /// tips from the base (m).
    scale: f64,
}

impl Library {
    fn new(model: &Model, tip: FrameId) -> Self {
        let mut data = Data::new(model);
        let (mut postures, mut tips) = (Vec::with_capacity(RESTART_LIBRARY), Vec::with_capacity(RESTART_LIBRARY));
        for q in spread_postures(model, RESTART_LIBRARY, LIBRARY_SEED, LIBRARY_SPREAD) {
            // The postures have the model's length, so the kinematics cannot fail; were it to,
            // the posture would simply not be offered.
            if data.update(model, &q).is_ok() {
                let pose = data.frame_pose(tip);
                tips.push((pose.translation.vector, UnitQuaternion::from_rotation_matrix(&pose.rotation)));
                postures.push(q);
            }
        }
        let distances: Vec<f64> = tips.iter().map(|(p, _)| p.norm()).collect();
        let scale = crate::median(&distances).max(1e-6);
        Self { postures, tips, scale }
    }
}

/// A failed gesture that ended inside the limits at most this far from the target (m)…
pub const REFINE_POSITION_M: f64 = 1e-2;
/// …and (pose mode) at most this far in orientation (rad) is followed by a corrective one…
pub const REFINE_ORIENTATION_RAD: f64 = 5e-2;
/// …whose K₂ and K₄ are this many times stiffer: the flow's slowest rate scales with them.
pub const REFINE_STIFFNESS: f64 = 1000.0;
/// Fresh start postures of later attempts: mid-range ± this fraction of each half range
/// (± this fraction of π for unlimited joints), uniformly at random from a fixed seed.
///
/// Why three quarters: the hard targets are those whose postures lie near a limit, and a flow
/// from the middle half of the ranges keeps ending in the same constrained minimum short of
/// them (a Talos arm target: 16 fresh starts at ± 0.5, every one 2.1 mm short with joint 6
/// pressed on its limit). On 1000 random pose targets of each of 14 example-robot-data arms,
/// ± 0.5 left 6 of them below 99.8 % reached (SO-101 98.9 %, Talos 99.2 %, Romeo 99.7 %);
/// ± 0.75 reaches ≥ 99.8 % on all 14; ± 0.9 too, but costs more on the arms whose restarts
/// then begin at a limit (Panda p95 +23 %).
pub const RESTART_SPREAD: f64 = 0.75;
const RESTART_SEED: u64 = 0x0005_EED0_FAE5_7A27;

/// The second to fourth gestures of a reach start from the postures of a fixed library
/// ([`RESTART_LIBRARY`] postures, drawn like the fresh starts) whose tips lie nearest the
/// target, nearest first; later ones from the fresh starts.
///
/// Why: a flow from a posture whose tip is already near the target has a short way to go and
/// rarely meets a limit on it, while a fresh start lands, for the targets that a first gesture
/// misses, in the same constrained minimum again and again. On 1000 random pose targets of 14
/// example-robot-data arms (seeds 1 and 2), with the budget below, the 95th percentile of the
/// evaluations fell from 15–18× the median to 5.5–6.6× on Panda and Baxter, from 8–18× to
/// 5.0–5.7× on Romeo, Z1 and SO-101, the first gesture and the median unchanged. Three are
/// enough (5 or 8 change nothing: a target that three near starts miss is hard from any start).
pub const NEAREST_RESTARTS: usize = 3;
/// The size of the library of [`NEAREST_RESTARTS`]: 256, 1024 and 2048 postures put the Panda's
/// 95th percentile at 6.8×, 5.5× and 5.2× the median (in evaluations); the nearest are found by
/// one pass over the library (12 µs for the 1024 on the development VM), paid only by targets
/// that the first gesture misses.
pub const RESTART_LIBRARY: usize = 1024;
/// One radian of orientation error weighs as much as this fraction of the reach's scale in
/// position when the nearest library tips are chosen (0.1 and 1.0 did worse, 0 much worse).
const RESTART_ANGLE_WEIGHT: f64 = 0.3;
const LIBRARY_SEED: u64 = 0x11B2_A2F0_5EED_0001;
/// The library spans mid-range ± this fraction of each half range, wider than the fresh starts
/// (± [`RESTART_SPREAD`]): the targets that first gestures miss lie near limits, and a near
/// start must exist there. From ± 0.75 to ± 0.9, the 95th percentile went from 8–10× to 5.6×
/// the median on Z1 and from 5.6–9.5× to 5.4–5.6× on SO-101 (seeds 1 and 2), the others within
/// ±0.5×; ± 0.97 is no better (starts that close to a limit meet the barrier).
const LIBRARY_SPREAD: f64 = 0.9;

/// The fresh start postures, the same for every target (so a reach is a pure function of its
/// target and options).
fn restart_postures(model: &Model, count: usize) -> Vec<Vec<f64>> {
    spread_postures(model, count, RESTART_SEED, RESTART_SPREAD)
}

/// `count` postures uniform in mid-range ± `spread` of each half range (± that fraction of π
/// for unlimited joints), from `seed`.
fn spread_postures(model: &Model, count: usize, seed: u64, spread: f64) -> Vec<Vec<f64>> {
    let mut rng = SplitMix64::new(seed);
    (0..count)
        .map(|_| {
            model
                .variables()
                .iter()
                .map(|v| {
                    let u = 2.0 * rng.next_f64() - 1.0;
                    match v.limits {
                        Some(l) => l.mid() + spread * 0.5 * (l.upper - l.lower) * u,
                        None => spread * std::f64::consts::PI * u,
                    }
                })
                .collect()
        })
        .collect()
}

/// θ of a rotation matrix, accurate at every angle: atan2(sin θ, cos θ) with sin θ from the
/// skew part (acos of the trace alone loses half the digits near 0).
pub(crate) fn rotation_angle(r: &Matrix3<f64>) -> f64 {
    let s = 0.5
        * ((r[(2, 1)] - r[(1, 2)]).powi(2) + (r[(0, 2)] - r[(2, 0)]).powi(2) + (r[(1, 0)] - r[(0, 1)]).powi(2)).sqrt();
    let c = 0.5 * (r.trace() - 1.0);
    s.atan2(c)
}

impl Reacher {
    /// A reacher of frame `tip` of `model` (whose base is the frame targets are expressed in).
    pub fn new(model: impl Into<Arc<Model>>, tip: &str, options: ReachOptions) -> Result<Self, ReachError> {
        let model = model.into();
        let frame = model.frame_id(tip).map_err(ReachError::Tip)?;
        Self::with_frame(model, frame, options)
    }

    /// As [`new`](Self::new), with the tip given by id.
    pub fn with_frame(model: impl Into<Arc<Model>>, tip: FrameId, options: ReachOptions) -> Result<Self, ReachError> {
        let model = model.into();
        check_frame(&model, tip)?;
        options.validate()?;
        let q0 = match &options.start {
            Start::Mid => model.mid_configuration(),
            Start::Zero => vec![0.0; model.dof()],
            Start::Posture(q) => {
                model.check_configuration(q).map_err(ReachError::Start)?;
                q.clone()
            }
        };
        let mut data = Data::new(&model);
        data.update(&model, &q0).map_err(ReachError::Tip)?;
        // The first attempt and the near starts need none of them.
        let restarts = restart_postures(&model, options.attempts.saturating_sub(1 + NEAREST_RESTARTS));
        Ok(Self { model, tip, options, q0, restarts, library: OnceLock::new() })
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The tip frame.
    pub fn tip(&self) -> FrameId {
        self.tip
    }

    /// The options.
    pub fn options(&self) -> &ReachOptions {
        &self.options
    }

    /// The start posture every gesture begins from.
    pub fn start_posture(&self) -> &[f64] {
        &self.q0
    }

    /// `count` random reachable targets of this reacher's tip (see
    /// [`random_reachable_targets`](crate::random_reachable_targets)).
    pub fn random_targets(&self, count: usize, seed: u64) -> Result<Vec<Target>, ReachError> {
        crate::random_reachable_targets(&self.model, self.tip, count, seed)
    }

    /// The scene of the first gesture toward `target`: one body at the start posture, one
    /// terminal gate Γ(0, T), the position field, the pose field (pose mode) and the
    /// range-of-motion barrier.
    pub fn scene(&self, target: &Target) -> Result<Scene, ReachError> {
        self.scene_with(target, &self.q0, &self.options.gains)
    }

    fn scene_with(&self, target: &Target, q0: &[f64], g: &Gains) -> Result<Scene, ReachError> {
        let mut scene = Scene::new();
        let body = scene.add_body("robot", self.model.clone(), q0.to_vec())?;
        // Covert: only the end posture counts, so no rate limit is measured or kept.
        scene.set_limits(body, RateLimits::default())?;
        let gate = Gate::terminal(0.0, self.options.duration).map_err(pmp_synergy::SynergyError::from)?;
        let gate = scene.add_gate(gate);
        scene.add_field(body, gate, PositionField::reach(self.tip, target.target_position(), gate, g.k1, g.k2)?)?;
        if self.options.mode == Mode::Pose {
            let goal = target.target_rotation().ok_or(ReachError::MissingRotation)?;
            // ρ is measured from the geodesic midpoint of the start and goal rotations, so both
            // ends have |ρ| = tan(θ/4) ≤ 1 for any θ < π, far from the half turn where
            // ρ = tan(θ/2)·u diverges (a world-frame ρ would meet it on every target that
            // points the flange down: that is a half turn about a horizontal axis).
            let field = PoseField::reach_about_midpoint(self.tip, &goal, gate, g.k3, g.k4)?;
            scene.add_field(body, gate, field)?;
        }
        // A covert reach needs only its end posture: Eq. 11's shared gate, as it always ran
        // (pacing the barrier would move the end postures and evaluation counts).
        let rom = scene.add_field(body, gate, RangeOfMotion::new(g.k_rom, g.gamma)?)?;
        scene.set_gating(rom, Gating::Shared)?;
        Ok(scene)
    }

    /// One covert gesture from `q0`: the final posture (`None` if it spent its evaluation
    /// budget) and the derivative evaluations.
    fn gesture(
        &self,
        target: &Target,
        q0: &[f64],
        gains: &Gains,
        budget: Option<usize>,
        work: &mut ReachWork,
    ) -> Result<(Option<Vec<f64>>, usize), ReachError> {
        let scene = self.scene_with(target, q0, gains)?;
        let options = RunOptions {
            until: None,
            record_interval: None,
            // Only the report is read: no start and end samples.
            record: false,
            position_tolerance: self.options.position_tolerance,
            orientation_tolerance: self.options.orientation_tolerance,
            // Only the final posture matters: the gesture ends once the tolerances are met.
            stop_when_reached: true,
            max_evaluations: budget,
            timing: Timing::AsBuilt,
            // Covert: nothing moves, and a capped flow only takes longer to the same posture.
            speed_ceiling: false,
        };
        let integrator = self.options.integrator;
        let mut simulation = match work.simulation.take() {
            Some(last) => last.renew(scene, integrator)?,
            None => Simulation::new(scene, integrator)?,
        };
        let ran = simulation.run(&options);
        work.simulation = Some(simulation);
        match ran {
            Ok(outcome) => {
                let evaluations = outcome.report.stats.evaluations;
                let q = outcome.report.bodies.into_iter().next().map(|b| b.q).unwrap_or_default();
                Ok((Some(q), evaluations))
            }
            Err(SynergyError::EvaluationBudget { budget, .. }) => Ok((None, budget)),
            Err(e) => Err(e.into()),
        }
    }

    /// Reaches one target with covert gestures. An unreachable target gives
    /// `reached == false` with the residual of the best attempt, not an error.
    ///
    /// The first gesture starts at the start posture. If it does not reach the target and
    /// more [`attempts`](ReachOptions::attempts) are allowed, the next gesture is
    /// * a *corrective sub-movement* from where the last one ended, with K₂ and K₄
    ///   [`REFINE_STIFFNESS`] times stiffer, when that posture is inside the limits and within
    ///   [`REFINE_POSITION_M`] and [`REFINE_ORIENTATION_RAD`] of the target (a slow final
    ///   approach: near the stretched-elbow singularity the flow's rate falls with the
    ///   distance to the workspace boundary);
    /// * otherwise a gesture from a new posture, since the last one was caught at a joint limit
    ///   on its way (the flange roll driven the short way round into its limit, a wrist flip
    ///   blocked at the Panda's joint-6 limit, …): first the [`NEAREST_RESTARTS`] postures of a
    ///   fixed library whose tips lie nearest the target, then fresh postures (the same seeded
    ///   sequence for every target: mid-range ± [`RESTART_SPREAD`] of each half range). A
    ///   gradient flow from one posture reaches ~80 % of random Panda pose targets; the whole
    ///   sequence 99.9–100 % of those of 14 example-robot-data arms.
    ///
    /// Each gesture may spend [`evaluation_budget`](ReachOptions::evaluation_budget)
    /// evaluations: a gesture that reaches its target needs at most ~700 (1000 random targets
    /// of each robot; 95–440 at the 99th percentile), one caught at a limit may spend 10⁴–10⁶
    /// in rejected steps.
    ///
    /// The result is that of the first gesture that reached the target, or else of the best
    /// attempt (inside the limits first, then the smallest error relative to the tolerances);
    /// `evaluations`, `attempts` and `micros` count every gesture. A gesture that fails with an
    /// error counts as an attempt; the error is returned only if no attempt ran to its end.
    pub fn reach(&self, target: &Target) -> Result<ReachResult, ReachError> {
        self.reach_with(target, &mut ReachWork::default())
    }

    /// [`reach`](Self::reach) in `work`'s buffers: the same result, with less allocation when
    /// `work` is passed from reach to reach (at 1024 joints a fresh reach allocates ≈ 1.5 MB, a
    /// renewed one ≈ 0.13 MB: its scene and its report).
    pub fn reach_with(&self, target: &Target, work: &mut ReachWork) -> Result<ReachResult, ReachError> {
        let clock = Instant::now();
        if self.options.mode == Mode::Pose && target.target_rotation().is_none() {
            return Err(ReachError::MissingRotation);
        }
        let base = self.options.gains;
        let stiff = Gains { k2: base.k2 * REFINE_STIFFNESS, k4: base.k4 * REFINE_STIFFNESS, ..base };
        let mut q0 = self.q0.clone();
        let mut refining = false;
        // The restarts, found only once the first gesture has missed (most never do).
        let (mut nearest, mut fresh) = (None, self.restarts.iter());
        let mut next_restart = || {
            let near = nearest.get_or_insert_with(|| self.nearest_library_postures(target).into_iter());
            near.next().map(|i| &self.library().postures[i]).or_else(|| fresh.next())
        };
        let mut evaluations = 0;
        let mut best: Option<ReachResult> = None;
        let mut first_error = None;
        let mut ran = 0;
        for _ in 0..self.options.attempts {
            ran += 1;
            let gains = if refining { &stiff } else { &base };
            // A single attempt has no restart to give its budget to: abandoned, it would only be
            // run again without a limit (below).
            let budget = if self.options.attempts == 1 { None } else { self.options.evaluation_budget };
            let ended = self.gesture(target, &q0, gains, budget, work).and_then(|(q, e)| {
                evaluations += e;
                q.map(|q| self.evaluate_in(target, q, work.data_for(&self.model))).transpose()
            });
            let result = match ended {
                Ok(Some(r)) => r,
                // Budget spent or failed: a fresh start, if any is left.
                outcome => {
                    if let Err(e) = outcome {
                        first_error.get_or_insert(e);
                    }
                    refining = false;
                    match next_restart() {
                        Some(q) => q0.clone_from(q),
                        None => break,
                    }
                    continue;
                }
            };
            if result.reached {
                best = Some(result);
                break;
            }
            let near = result.within_limits
                && result.position_error_m <= REFINE_POSITION_M
                && result.orientation_error_rad.is_none_or(|e| e <= REFINE_ORIENTATION_RAD);
            if near && !refining {
                refining = true;
                q0.clone_from(&result.q);
            } else {
                refining = false;
                if let Some(q) = next_restart() {
                    q0.clone_from(q);
                }
            }
            if best.as_ref().is_none_or(|b| self.rank(&result) < self.rank(b)) {
                best = Some(result);
            }
        }
        if best.is_none() && first_error.is_none() {
            // Every gesture spent its budget: the first one again, to its end, for an honest
            // residual.
            ran += 1;
            let (q, e) = self.gesture(target, &self.q0, &base, None, work)?;
            evaluations += e;
            best = q.map(|q| self.evaluate_in(target, q, work.data_for(&self.model))).transpose()?;
        }
        let mut result = match (best, first_error) {
            (Some(b), _) => b,
            (None, Some(e)) => return Err(e),
            // A gesture without a budget ends or fails. Kept as an error rather than a panic
            // all the same.
            (None, None) => return Err(ReachError::Unfinished),
        };
        result.evaluations = evaluations;
        result.attempts = ran;
        result.micros = clock.elapsed().as_secs_f64() * 1e6;
        Ok(result)
    }

    /// The [`NEAREST_RESTARTS`] library postures whose tips lie nearest `target`, nearest first:
    /// by |Δp| / scale + [`RESTART_ANGLE_WEIGHT`]·4 sin(θ/4) (≈ θ; from the quaternion chord,
    /// no trigonometry), θ the orientation error in pose mode.
    fn nearest_library_postures(&self, target: &Target) -> Vec<usize> {
        let library = self.library();
        let p = target.target_position();
        let goal = match (self.options.mode, target.target_rotation()) {
            (Mode::Pose, Some(r)) => Some(UnitQuaternion::from_rotation_matrix(&r)),
            _ => None,
        };
        let mut keyed: Vec<(f64, usize)> = library
            .tips
            .iter()
            .enumerate()
            .map(|(i, (tp, tq))| {
                let mut d = (tp - p).norm() / library.scale;
                if let Some(g) = &goal {
                    // |q₁ ∓ q₂| = 2 sin(θ/4) for the nearer sign.
                    let chord = (2.0 - 2.0 * g.coords.dot(&tq.coords).abs()).max(0.0).sqrt();
                    d += RESTART_ANGLE_WEIGHT * 2.0 * chord;
                }
                (d, i)
            })
            .collect();
        let k = NEAREST_RESTARTS.min(keyed.len());
        if k < keyed.len() {
            keyed.select_nth_unstable_by(k, |a, b| a.0.total_cmp(&b.0));
        }
        keyed.truncate(k);
        keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
        keyed.into_iter().map(|(_, i)| i).collect()
    }

    fn library(&self) -> &Library {
        self.library.get_or_init(|| Library::new(&self.model, self.tip))
    }

    /// Orders failed attempts: inside the limits first, then by the error relative to the
    /// tolerances (a tolerance of 0 counts as 1e-12 to keep the ratio finite).
    fn rank(&self, r: &ReachResult) -> (bool, f64) {
        let p = r.position_error_m / self.options.position_tolerance.max(1e-12);
        let o = r.orientation_error_rad.map_or(0.0, |e| e / self.options.orientation_tolerance.max(1e-12));
        (!r.within_limits, p.max(o))
    }

    /// Checks posture `q` against `target` by forward kinematics: errors, limits, reached.
    /// (`micros`, `evaluations` and `attempts` are 0.)
    pub fn evaluate(&self, target: &Target, q: Vec<f64>) -> Result<ReachResult, ReachError> {
        self.evaluate_in(target, q, &mut Data::new(&self.model))
    }

    /// [`evaluate`](Self::evaluate) with `data` as its kinematics workspace.
    fn evaluate_in(&self, target: &Target, q: Vec<f64>, data: &mut Data) -> Result<ReachResult, ReachError> {
        data.update(&self.model, &q).map_err(ReachError::Tip)?;
        let pose = data.frame_pose(self.tip);
        let position_error_m = (pose.translation.vector - target.target_position()).norm();
        let orientation_error_rad = match self.options.mode {
            Mode::Position => None,
            Mode::Pose => {
                let goal = target.target_rotation().ok_or(ReachError::MissingRotation)?;
                Some(rotation_angle(&(goal.matrix().transpose() * pose.rotation.matrix())))
            }
        };
        let within_limits =
            self.model.variables().iter().zip(&q).all(|(v, x)| v.limits.is_none_or(|l| l.margin(*x) >= 0.0));
        let reached = within_limits
            && position_error_m <= self.options.position_tolerance
            && orientation_error_rad.is_none_or(|e| e <= self.options.orientation_tolerance);
        Ok(ReachResult {
            reached,
            q,
            position_error_m,
            orientation_error_rad,
            within_limits,
            micros: 0.0,
            evaluations: 0,
            attempts: 0,
        })
    }

    /// Reaches every target in parallel on the current rayon pool (all cores unless called
    /// inside [`with_threads`](crate::with_threads)). Results are in target order.
    pub fn reach_all(&self, targets: &[Target]) -> Vec<Result<ReachResult, ReachError>> {
        targets.par_iter().map_init(ReachWork::default, |work, t| self.reach_with(t, work)).collect()
    }

    /// Reaches every target one after the other on the calling thread.
    pub fn reach_sequential(&self, targets: &[Target]) -> Vec<Result<ReachResult, ReachError>> {
        let mut work = ReachWork::default();
        targets.iter().map(|t| self.reach_with(t, &mut work)).collect()
    }

    /// Reaches every target on `threads` threads: [`reach_sequential`](Self::reach_sequential)
    /// for 1, else [`reach_all`](Self::reach_all) on a pool of that many
    /// ([`with_threads`](crate::with_threads)). `done` is called after each target, from the
    /// thread that reached it (a progress bar). Results are in target order.
    pub fn reach_on(
        &self,
        targets: &[Target],
        threads: usize,
        done: &(dyn Fn() + Sync),
    ) -> Result<Vec<Result<ReachResult, ReachError>>, ReachError> {
        let reach = |work: &mut ReachWork, t: &Target| {
            let r = self.reach_with(t, work);
            done();
            r
        };
        if threads == 1 {
            let mut work = ReachWork::default();
            Ok(targets.iter().map(|t| reach(&mut work, t)).collect())
        } else {
            crate::with_threads(threads, || targets.par_iter().map_init(ReachWork::default, reach).collect())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The library order against an independent measure: the target at one library posture's
    /// own tip comes first (distance 0), and the rest are sorted by |Δp| / scale + 0.3·4 sin(θ/4)
    /// with θ from the rotation matrices (atan2), not from the quaternion chord.
    #[test]
    fn restarts_begin_at_the_library_tips_nearest_the_target() {
        let reacher = Reacher::new(Model::paper_arm(), "hand_tip", ReachOptions::default()).unwrap();
        let mut data = Data::new(reacher.model());
        let k = 100;
        let library = reacher.library();
        data.update(reacher.model(), &library.postures[k]).unwrap();
        let pose = *data.frame_pose(reacher.tip());
        let target = Target::pose(pose.translation.vector, *pose.rotation.matrix()).unwrap();
        let nearest = reacher.nearest_library_postures(&target);
        assert_eq!(nearest.len(), NEAREST_RESTARTS);
        assert_eq!(nearest[0], k);
        let mut distance = |i: usize| {
            data.update(reacher.model(), &library.postures[i]).unwrap();
            let p = data.frame_pose(reacher.tip());
            let theta = rotation_angle(&(pose.rotation.matrix().transpose() * p.rotation.matrix()));
            (p.translation.vector - pose.translation.vector).norm() / library.scale
                + RESTART_ANGLE_WEIGHT * 4.0 * (theta / 4.0).sin()
        };
        let chosen: Vec<f64> = nearest.iter().map(|&i| distance(i)).collect();
        assert!(chosen.windows(2).all(|w| w[0] <= w[1] + 1e-12), "{chosen:?}");
        // No posture left out is nearer than the last one chosen.
        let last = chosen[NEAREST_RESTARTS - 1];
        let nearer = (0..RESTART_LIBRARY).filter(|i| !nearest.contains(i) && distance(*i) < last - 1e-12).count();
        assert_eq!(nearer, 0);

        // In position mode orientation does not count: the same position with another rotation
        // still picks posture k first.
        let position = Reacher::new(
            Model::paper_arm(),
            "hand_tip",
            ReachOptions { mode: Mode::Position, ..ReachOptions::default() },
        )
        .unwrap();
        let moved = Target::position(pose.translation.vector).unwrap();
        assert_eq!(position.nearest_library_postures(&moved)[0], k);
    }
}
