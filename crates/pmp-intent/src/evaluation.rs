//! The seeded evaluation behind `pmp intent-bench`: random reaching trials of the paper arm,
//! observed reaches made by generators that are **not** the observer, PMP intention reading
//! against a velocity-direction baseline.
//!
//! A trial draws a start posture (uniform in the middle 80 % of every joint range) and
//! [`CANDIDATES`] reachable goals (the hand at postures uniform within the limits, rejection
//! sampled: 15–45 cm from the start hand, ≥ 10 cm apart), one of them the true goal. Each
//! [`Generator`] (the PMP model with other gains, another arm's proportions, straight
//! minimum-jerk paths, bowed ones, skewed bells, joint-space reaches: each its own small function) then makes one
//! reach from the trial's true start toward the true goal,
//! sampled at 100 Hz with 0–100 ms of stillness before the onset and Gaussian noise σ per
//! coordinate; the observer sees its first 20, 30, 50 and 70 % (the samples up to
//! onset + fraction·T) and is not told the start posture: it infers its own from the first
//! sample.

use std::sync::Arc;

use nalgebra::Vector3;
use pmp_chain::{Data, FrameId, Model, PAPER_L1, PAPER_L2, PAPER_L3, PaperArmDimensions};
use pmp_field::{Gains, Gating, PositionField, RangeOfMotion};
use pmp_synergy::{Gate, Integrator, RunOptions, Scene, Simulation, min_jerk};
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

use crate::{IntentError, IntentOptions, Observation, Observer};

/// Candidate goals per trial.
pub const CANDIDATES: usize = 6;
/// Observed fractions of the movement.
pub const FRACTIONS: [f64; 4] = [0.2, 0.3, 0.5, 0.7];
/// Sampling interval of the observed reaches (s): 100 Hz.
pub const SAMPLE_INTERVAL: f64 = 0.01;
/// Distance of the goals from the start hand (m).
pub const GOAL_DISTANCE: (f64, f64) = (0.15, 0.45);
/// Least distance between two goals (m).
pub const GOAL_SPACING: f64 = 0.10;
/// Movement durations of the generators (s).
pub const DURATION: (f64, f64) = (0.7, 1.5);
/// Stillness before the onset (s).
pub const ONSET: (f64, f64) = (0.0, 0.1);
/// The PMP generator's K₁ and K₂ are the paper's, each scaled by a factor drawn in this range.
pub const GAIN_SCALE: (f64, f64) = (0.6, 1.4);
/// The [`Generator::Proportions`] arm's segment lengths are the paper's, each scaled by a factor
/// drawn in this range.
pub const PROPORTIONS: (f64, f64) = (0.85, 1.15);
/// The sideways bow of a [`Generator::Curved`] path at mid-reach (m).
pub const BOW: (f64, f64) = (0.02, 0.06);
/// The exponent a of a [`Generator::Skewed`] reach's time warp τᵃ.
pub const SKEW: (f64, f64) = (0.75, 1.33);
/// Samples of the baseline's velocity fit.
pub const BASELINE_SAMPLES: usize = 5;

/// Who makes the observed reach.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Generator {
    /// The PMP model with other gains (K₁, K₂ scaled by [`GAIN_SCALE`]) from the trial's true
    /// start posture: the hand path curves.
    Pmp,
    /// A straight minimum-jerk hand path x(t) = x₀ + (g − x₀)·ξ((t − t₀)/T), the classic model
    /// of human reaching (Flash & Hogan).
    MinJerk,
    /// The PMP model of another arm: the paper arm's three segments each scaled by a factor in
    /// [`PROPORTIONS`], its gains as [`Generator::Pmp`]'s, from the trial's start posture (so its
    /// hand starts elsewhere).
    Proportions,
    /// A minimum-jerk reach whose path bows sideways: x₀ + (g − x₀)ξ + b·n·4ξ(1 − ξ), b in
    /// [`BOW`], n a random direction across the reach.
    Curved,
    /// A straight reach with a skewed bell: ξ(τᵃ), a in [`SKEW`] (the speed peaks early for
    /// a < 1, late for a > 1).
    Skewed,
    /// Joint-space minimum jerk: every joint from the start posture to the posture the goal was
    /// drawn from, q(t) = q₀ + (q_g − q₀)·ξ(τ) (joint interpolation, a posture-based model of
    /// reaching, Rosenbaum et al. 1995): the hand path curves, often by many centimetres, and
    /// its end posture is not the observer's.
    Joint,
}

impl Generator {
    /// Every generator, in report order.
    pub const ALL: [Generator; 6] = [
        Generator::Pmp,
        Generator::MinJerk,
        Generator::Proportions,
        Generator::Curved,
        Generator::Skewed,
        Generator::Joint,
    ];

    /// A short name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Pmp => "pmp",
            Self::MinJerk => "min-jerk",
            Self::Proportions => "other-arm",
            Self::Curved => "curved",
            Self::Skewed => "skewed",
            Self::Joint => "joint",
        }
    }
}

/// Seeded random numbers: ChaCha8, portable and reproducible.
pub struct Random(ChaCha8Rng);

impl Random {
    /// A stream from `seed`.
    pub fn new(seed: u64) -> Self {
        Self(ChaCha8Rng::seed_from_u64(seed))
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_seed() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// 64 random bits: the seed of a sub-stream.
    pub fn next_seed(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// Uniform in [lo, hi).
    pub fn between(&mut self, (lo, hi): (f64, f64)) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u = 1.0 - self.uniform(); // (0, 1]
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }

    /// A uniform index below `n` (n ≥ 1).
    pub fn below(&mut self, n: usize) -> usize {
        ((self.uniform() * n as f64) as usize).min(n.saturating_sub(1))
    }
}

/// One trial: where the partner starts, the candidates, which one is true.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// The partner's true start posture (not given to the observer).
    pub start: Vec<f64>,
    /// The partner's start hand position.
    pub start_hand: Vector3<f64>,
    /// The candidate goals.
    pub candidates: Vec<Vector3<f64>>,
    /// The postures whose hands are the candidates (as drawn).
    pub goal_postures: Vec<Vec<f64>>,
    /// Index of the true goal.
    pub truth: usize,
}

/// One observed reach: the whole sampled movement up to 70 % (and a little more), noisy.
#[derive(Debug, Clone, PartialEq)]
pub struct Reach {
    /// The whole observation; [`Reach::observed`] cuts it at a fraction.
    pub observation: Observation,
    /// True onset (s) and duration (s).
    pub onset: f64,
    /// True duration (s).
    pub duration: f64,
}

impl Reach {
    /// The samples up to onset + `fraction`·T.
    pub fn observed(&self, fraction: f64) -> Observation {
        let end = self.onset + fraction * self.duration;
        let n = self.observation.times().iter().take_while(|&&t| t <= end + 1e-12).count();
        self.observation.prefix(n)
    }
}

fn hand(model: &Model, data: &mut Data, tip: FrameId, q: &[f64]) -> Vector3<f64> {
    // The postures drawn here are within the limits and of the right length.
    match data.update(model, q) {
        Ok(()) => data.frame_position(tip).coords,
        Err(_) => Vector3::from_element(f64::NAN),
    }
}

/// Draws a trial (see the module docs).
pub fn trial(model: &Model, tip: FrameId, rng: &mut Random) -> Trial {
    let mut data = Data::new(model);
    let uniform = |rng: &mut Random, spread: f64| -> Vec<f64> {
        model
            .variables()
            .iter()
            .map(|v| match v.limits {
                Some(l) => l.mid() + spread * (l.upper - l.lower) * (rng.uniform() - 0.5),
                None => spread * std::f64::consts::PI * (2.0 * rng.uniform() - 1.0),
            })
            .collect()
    };
    loop {
        let start = uniform(rng, 0.8);
        let start_hand = hand(model, &mut data, tip, &start);
        let mut candidates: Vec<Vector3<f64>> = Vec::with_capacity(CANDIDATES);
        let mut goal_postures = Vec::with_capacity(CANDIDATES);
        // Rejection sampling; a start whose neighbourhood is too cramped is redrawn.
        for _ in 0..20_000 {
            let q = uniform(rng, 1.0);
            let g = hand(model, &mut data, tip, &q);
            let d = (g - start_hand).norm();
            if (GOAL_DISTANCE.0..=GOAL_DISTANCE.1).contains(&d)
                && candidates.iter().all(|c| (c - g).norm() >= GOAL_SPACING)
            {
                candidates.push(g);
                goal_postures.push(q);
                if candidates.len() == CANDIDATES {
                    let truth = rng.below(CANDIDATES);
                    return Trial { start, start_hand, candidates, goal_postures, truth };
                }
            }
        }
    }
}

/// The reach of `generator` in `trial`, with the generator's random draws (gains, duration,
/// onset, noise σ per coordinate) from `rng`.
pub fn reach(
    model: &Arc<Model>,
    tip: FrameId,
    trial: &Trial,
    generator: Generator,
    noise: f64,
    rng: &mut Random,
) -> Result<Reach, IntentError> {
    let duration = rng.between(DURATION);
    let onset = rng.between(ONSET);
    let goal = trial.candidates[trial.truth];
    // Up to just past the largest fraction.
    let end = onset + (FRACTIONS[FRACTIONS.len() - 1] + 0.05) * duration;
    let n = (end / SAMPLE_INTERVAL).floor() as usize + 1;
    let times: Vec<f64> = (0..n).map(|i| i as f64 * SAMPLE_INTERVAL).collect();
    let tau = |t: f64| (t - onset) / duration;
    let clean: Vec<Vector3<f64>> = match generator {
        Generator::MinJerk => straight(trial.start_hand, goal, &times, |t| min_jerk(tau(t))),
        Generator::Curved => curved(trial.start_hand, goal, &times, tau, rng),
        Generator::Skewed => {
            let a = rng.between(SKEW);
            straight(trial.start_hand, goal, &times, |t| min_jerk(tau(t).clamp(0.0, 1.0).powf(a)))
        }
        Generator::Joint => joint_space(model, tip, trial, &times, tau),
        Generator::Pmp => pmp_partner(model, tip, trial, &times, (onset, duration), rng)?,
        Generator::Proportions => {
            let scale = |rng: &mut Random| rng.between(PROPORTIONS);
            let dims = PaperArmDimensions {
                l1: PAPER_L1 * scale(rng),
                l2: PAPER_L2 * scale(rng),
                l3: PAPER_L3 * scale(rng),
                elbow_offset: 0.0,
            };
            let other = Arc::new(Model::paper_arm_with(&dims).map_err(IntentError::Tip)?);
            pmp_partner(&other, tip, trial, &times, (onset, duration), rng)?
        }
    };
    let noisy = clean.iter().map(|x| x + Vector3::new(rng.normal(), rng.normal(), rng.normal()) * noise).collect();
    Ok(Reach { observation: Observation::new(times, noisy)?, onset, duration })
}

/// A straight reach from `start` to `goal` along the profile `xi(t)` ∈ [0, 1].
fn straight(start: Vector3<f64>, goal: Vector3<f64>, times: &[f64], xi: impl Fn(f64) -> f64) -> Vec<Vector3<f64>> {
    times.iter().map(|&t| start + (goal - start) * xi(t)).collect()
}

/// A minimum-jerk reach bowed sideways ([`Generator::Curved`]).
fn curved(
    start: Vector3<f64>,
    goal: Vector3<f64>,
    times: &[f64],
    tau: impl Fn(f64) -> f64,
    rng: &mut Random,
) -> Vec<Vector3<f64>> {
    let d = goal - start;
    // A random direction across the reach: a random vector, its component along d removed.
    let r = Vector3::new(rng.normal(), rng.normal(), rng.normal());
    let across = (r - d * (r.dot(&d) / d.norm_squared())).normalize() * rng.between(BOW);
    times
        .iter()
        .map(|&t| {
            let xi = min_jerk(tau(t));
            start + d * xi + across * (4.0 * xi * (1.0 - xi))
        })
        .collect()
}

/// Joint-space minimum jerk from the trial's start posture to the true goal's ([`Generator::Joint`]).
fn joint_space(
    model: &Model,
    tip: FrameId,
    trial: &Trial,
    times: &[f64],
    tau: impl Fn(f64) -> f64,
) -> Vec<Vector3<f64>> {
    let mut data = Data::new(model);
    let (q0, q1) = (&trial.start, &trial.goal_postures[trial.truth]);
    let mut q = q0.clone();
    times
        .iter()
        .map(|&t| {
            let xi = min_jerk(tau(t));
            for ((q, a), b) in q.iter_mut().zip(q0).zip(q1) {
                *q = a + (b - a) * xi;
            }
            hand(model, &mut data, tip, &q)
        })
        .collect()
}

/// A PMP partner of body `model` from the trial's start posture: gains K₁, K₂ scaled by
/// [`GAIN_SCALE`], a real-time run under Γ(onset, T) sampled at `times`.
fn pmp_partner(
    model: &Arc<Model>,
    tip: FrameId,
    trial: &Trial,
    times: &[f64],
    (onset, duration): (f64, f64),
    rng: &mut Random,
) -> Result<Vec<Vector3<f64>>, IntentError> {
    let goal = trial.candidates[trial.truth];
    let n = times.len();
    let k1 = Gains::PAPER.k1 * rng.between(GAIN_SCALE);
    let k2 = Gains::PAPER.k2 * rng.between(GAIN_SCALE);
    let failed = |source| IntentError::Gesture { candidate: trial.truth, source };
    let field_failed =
        |source| failed(pmp_synergy::SynergyError::Field { body: "partner".into(), field: "setup".into(), source });
    let mut scene = Scene::new();
    let body = scene.add_body("partner", model.clone(), trial.start.clone()).map_err(failed)?;
    let gate = scene.add_gate(Gate::terminal(onset, duration).map_err(|e| failed(e.into()))?);
    let position = PositionField::reach(tip, goal, gate, k1, k2).map_err(field_failed)?;
    scene.add_field(body, gate, position).map_err(failed)?;
    let rom = RangeOfMotion::new(Gains::PAPER.k_rom, Gains::PAPER.gamma).map_err(field_failed)?;
    // The generated partner of earlier evaluations: Eq. 11's shared gate.
    let rom = scene.add_field(body, gate, rom).map_err(failed)?;
    scene.set_gating(rom, Gating::Shared).map_err(failed)?;
    // A real-time run of the partner's gesture with its own onset and duration, recorded at
    // the sampling rate: it does not use the observer's time-scale trick.
    let options =
        RunOptions { until: Some(times[n - 1]), record_interval: Some(SAMPLE_INTERVAL), ..RunOptions::default() };
    let record =
        Simulation::new(scene, Integrator::default()).and_then(|mut s| s.run(&options)).map_err(failed)?.record;
    let (rt, rx) = (record.times(), record.task_values(0));
    Ok(times
        .iter()
        .map(|t| {
            // The record's times are the sampling times (to rounding).
            let k = rt.iter().position(|r| (r - t).abs() < 1e-9).unwrap_or(rt.len() - 1);
            rx.get(k).copied().unwrap_or(trial.start_hand)
        })
        .collect())
}

/// The velocity-direction baseline: the candidate with the smallest angle between the hand
/// velocity (least-squares slope of the last [`BASELINE_SAMPLES`] samples) and the direction
/// from the current position (the fit's value at the last sample) to the candidate.
pub fn velocity_baseline(observed: &Observation, candidates: &[Vector3<f64>]) -> usize {
    let n = observed.len();
    let k = BASELINE_SAMPLES.min(n);
    let (t, x) = (&observed.times()[n - k..], &observed.positions()[n - k..]);
    let t_mean = t.iter().sum::<f64>() / k as f64;
    let x_mean = x.iter().sum::<Vector3<f64>>() / k as f64;
    let (mut num, mut den) = (Vector3::zeros(), 0.0);
    for (ti, xi) in t.iter().zip(x) {
        num += (xi - x_mean) * (ti - t_mean);
        den += (ti - t_mean) * (ti - t_mean);
    }
    let v = if den > 0.0 { num / den } else { Vector3::zeros() };
    let current = x_mean + v * (t[k - 1] - t_mean);
    let cosine = |c: &Vector3<f64>| {
        let d = c - current;
        v.dot(&d) / (v.norm() * d.norm()).max(f64::MIN_POSITIVE)
    };
    (0..candidates.len()).max_by(|&i, &j| cosine(&candidates[i]).total_cmp(&cosine(&candidates[j]))).unwrap_or(0)
}

/// What the evaluation runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Trials per generator.
    pub trials: usize,
    /// Seed of the trials (and of everything random in them).
    pub seed: u64,
    /// σ of the observation noise per coordinate (m); the observer is told the same.
    pub noise: f64,
    /// The observer's options (its `noise` is set to the evaluation's).
    pub options: IntentOptions,
    /// Tell the observer the partner's true start posture instead of letting it infer its own
    /// (what the observer cannot know: this measures what not knowing it costs).
    pub known_start: bool,
    /// The generators run (each trial's reach of every one is drawn all the same, so a subset
    /// sees the same trials and reaches as the whole).
    pub generators: Vec<Generator>,
}

impl Default for Evaluation {
    fn default() -> Self {
        Self {
            trials: 200,
            seed: 1,
            noise: 0.002,
            options: IntentOptions::default(),
            known_start: false,
            generators: Generator::ALL.to_vec(),
        }
    }
}

/// One generator × fraction cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// The generator.
    pub generator: Generator,
    /// The observed fraction.
    pub fraction: f64,
    /// Trials.
    pub trials: usize,
    /// Trials where PMP intention reading ranked the true goal first.
    pub pmp_correct: usize,
    /// Trials where the velocity baseline picked the true goal.
    pub baseline_correct: usize,
    /// Mean posterior of the true goal.
    pub mean_true_posterior: f64,
    /// Median |T* − T|/T of the true goal's fit.
    pub median_duration_error: f64,
    /// Median observed samples.
    pub median_samples: f64,
    /// Trials ranked wrongly with a posterior of the best ≥ 0.99 (over-confidence).
    pub confident_wrong: usize,
    /// Trials ranked wrongly with a posterior of the best ≥ 0.9: confident errors.
    pub wrong_at_90: usize,
    /// Expected calibration error of the top-1 posterior ([`calibration_error`]).
    pub calibration_error: f64,
    /// Mean top-1 posterior: above the accuracy, over-confident; below, under-confident.
    pub mean_confidence: f64,
    /// Trials PMP ranked right and the baseline wrong (for a paired comparison).
    pub only_pmp_correct: usize,
    /// Trials the baseline got right and PMP wrong.
    pub only_baseline_correct: usize,
}

impl Cell {
    /// Top-1 accuracy of PMP intention reading.
    pub fn pmp_accuracy(&self) -> f64 {
        self.pmp_correct as f64 / self.trials.max(1) as f64
    }

    /// Accuracy of the velocity baseline.
    pub fn baseline_accuracy(&self) -> f64 {
        self.baseline_correct as f64 / self.trials.max(1) as f64
    }

    /// PMP's accuracy minus the baseline's, and the standard error of that difference for
    /// paired trials (both rank the same observations): √(b + c − (b − c)²/n)/n with b, c the
    /// trials only one of them got right.
    pub fn paired_difference(&self) -> (f64, f64) {
        let n = self.trials.max(1) as f64;
        let (b, c) = (self.only_pmp_correct as f64, self.only_baseline_correct as f64);
        ((b - c) / n, (b + c - (b - c) * (b - c) / n).max(0.0).sqrt() / n)
    }
}

/// The evaluation's results.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Generator × fraction, the evaluation's generators in [`Generator::ALL`] order, fractions in
    /// [`FRACTIONS`] order.
    pub cells: Vec<Cell>,
    /// Wall time of every ranking (µs), in run order.
    pub micros: Vec<f64>,
}

impl Report {
    /// The cell of `generator` at `fraction`.
    pub fn cell(&self, generator: Generator, fraction: f64) -> Option<&Cell> {
        self.cells.iter().find(|c| c.generator == generator && (c.fraction - fraction).abs() < 1e-9)
    }

    /// Median wall time of one ranking (µs).
    pub fn median_micros(&self) -> f64 {
        median(&self.micros)
    }
}

fn median(values: &[f64]) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 { v[m] } else { 0.5 * (v[m - 1] + v[m]) }
}

/// Running counts of one cell.
#[derive(Default)]
struct Tally {
    pmp: usize,
    baseline: usize,
    only_pmp: usize,
    only_baseline: usize,
    posterior: f64,
    duration_errors: Vec<f64>,
    samples: Vec<f64>,
    confident_wrong: usize,
    wrong_at_90: usize,
    /// (top-1 posterior, whether top-1 was right) per trial.
    top: Vec<(f64, bool)>,
}

/// Bins of [`calibration_error`].
pub const CALIBRATION_BINS: usize = 10;

/// The expected calibration error of `(confidence, correct)` pairs: the confidences binned in
/// [`CALIBRATION_BINS`] equal-width bins over [0, 1] (1 in the last), and the mean over bins of
/// |accuracy − mean confidence| weighted by the bin's share of the pairs. 0 for no pairs. A
/// posterior that means what it says has an ECE near 0: of the rankings that say 0.8, 80 % are
/// right.
pub fn calibration_error(pairs: &[(f64, bool)]) -> f64 {
    let mut bins = [(0usize, 0.0f64, 0usize); CALIBRATION_BINS];
    for &(p, right) in pairs {
        let b = ((p.clamp(0.0, 1.0) * CALIBRATION_BINS as f64) as usize).min(CALIBRATION_BINS - 1);
        bins[b].0 += 1;
        bins[b].1 += p;
        bins[b].2 += usize::from(right);
    }
    let n = pairs.len().max(1) as f64;
    bins.iter().filter(|b| b.0 > 0).map(|&(_, conf, right)| (right as f64 - conf).abs() / n).sum()
}

impl Evaluation {
    /// Runs the trials on the paper arm (tip `hand_tip`): the same trials (start, candidates,
    /// truth) for both generators, each generator's reach drawn from its own stream.
    pub fn run(&self) -> Result<Report, IntentError> {
        let model = Arc::new(Model::paper_arm());
        let tip = model.frame_id("hand_tip").map_err(IntentError::Tip)?;
        let observer =
            Observer::new(model.clone(), "hand_tip", IntentOptions { noise: self.noise, ..self.options.clone() })?;
        let mut rng = Random::new(self.seed);
        let mut micros = Vec::new();
        let mut tally: Vec<Vec<Tally>> =
            Generator::ALL.iter().map(|_| FRACTIONS.iter().map(|_| Tally::default()).collect()).collect();
        for _ in 0..self.trials {
            let trial = trial(&model, tip, &mut rng);
            for (g, generator) in Generator::ALL.iter().enumerate() {
                // Every generator's stream is drawn, run or not: a subset sees the same trials.
                let mut stream = Random::new(rng.next_seed());
                if !self.generators.contains(generator) {
                    continue;
                }
                let reach = reach(&model, tip, &trial, *generator, self.noise, &mut stream)?;
                for (f, fraction) in FRACTIONS.iter().enumerate() {
                    let observed = reach.observed(*fraction);
                    let ranking = observer.rank(
                        &observed,
                        &trial.candidates,
                        self.known_start.then_some(trial.start.as_slice()),
                    )?;
                    micros.push(ranking.micros);
                    let cell = &mut tally[g][f];
                    let pmp = ranking.best == trial.truth;
                    let baseline = velocity_baseline(&observed, &trial.candidates) == trial.truth;
                    cell.pmp += usize::from(pmp);
                    cell.baseline += usize::from(baseline);
                    cell.only_pmp += usize::from(pmp && !baseline);
                    cell.only_baseline += usize::from(baseline && !pmp);
                    cell.posterior += ranking.posterior[trial.truth];
                    cell.duration_errors
                        .push((ranking.duration_s[trial.truth] - reach.duration).abs() / reach.duration);
                    cell.samples.push(observed.len() as f64);
                    let top = ranking.posterior[ranking.best];
                    cell.confident_wrong += usize::from(!pmp && top >= 0.99);
                    cell.wrong_at_90 += usize::from(!pmp && top >= 0.9);
                    cell.top.push((top, pmp));
                }
            }
        }
        let mut cells = Vec::new();
        for (g, generator) in Generator::ALL.iter().enumerate().filter(|(_, g)| self.generators.contains(g)) {
            for (f, fraction) in FRACTIONS.iter().enumerate() {
                let t = &tally[g][f];
                cells.push(Cell {
                    generator: *generator,
                    fraction: *fraction,
                    trials: self.trials,
                    pmp_correct: t.pmp,
                    baseline_correct: t.baseline,
                    mean_true_posterior: t.posterior / self.trials.max(1) as f64,
                    median_duration_error: median(&t.duration_errors),
                    median_samples: median(&t.samples),
                    confident_wrong: t.confident_wrong,
                    wrong_at_90: t.wrong_at_90,
                    calibration_error: calibration_error(&t.top),
                    mean_confidence: t.top.iter().map(|p| p.0).sum::<f64>() / t.top.len().max(1) as f64,
                    only_pmp_correct: t.only_pmp,
                    only_baseline_correct: t.only_baseline,
                });
            }
        }
        Ok(Report { cells, micros })
    }
}
