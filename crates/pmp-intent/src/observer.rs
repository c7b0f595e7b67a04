//! [`Observer`]: ranks candidate goals of an observed partial reach by covert gestures.

use std::sync::Arc;
use std::time::Instant;

use nalgebra::Vector3;
use pmp_chain::{Data, FrameId, Model, OptionError};
use pmp_field::Gains;
use pmp_reach::{Mode, ReachError, ReachOptions, Reacher, Start, Target};
use rayon::prelude::*;

use crate::fit;
use crate::likelihood::Likelihood;
use crate::observation::check_candidates;
use crate::{HandPath, IntentError, Observation, covert_path};

/// How far beyond the observer's reach a partner's first position may be (m) for the observer's
/// closest posture to stand in for its start ([`Observer::infer_start`]): a partner whose arm
/// is up to ~20 % longer than the paper arm's 1.24 m.
pub const START_REACH: f64 = 0.25;

/// A ranking needs at least this many samples: the first fixes the start, the others
/// constrain t₀, T and the direction.
pub const MIN_SAMPLES: usize = 5;

/// Options of an [`Observer`]. `Default`: σ = 2 mm, κ = 4, ε = 0, the paper's gains, T in
/// 0.3–3 s, the onset from 0.1 s before the first sample to the last one, a 24 × 16 grid.
#[derive(Debug, Clone, PartialEq)]
pub struct IntentOptions {
    /// σ of the measurement noise per coordinate (m).
    pub noise: f64,
    /// ε, a model error relative to the distance the hand has moved, as measurement noise: the
    /// likelihood's variance per coordinate is σ² + (ε·|x̂(τ) − x̂(0)|)². Off by default: the
    /// [`deviation`](Self::deviation) process models the same misfit as what it is, smooth and
    /// corrected by the deadline. With both, white noise of a few centimetres let a generic
    /// smooth deviation explain every candidate as well as the true one (tuning seed: top-1 at
    /// 70 % observed fell to 70–93 %).
    pub model_error: f64,
    /// The observer's own gains: K₁, K₂ of the position field and K_RoM, γ of the
    /// range-of-motion barrier (K₃, K₄ are not used).
    pub gains: Gains,
    /// Shortest and longest duration T considered (s).
    pub durations: (f64, f64),
    /// How long before the first sample the onset may lie (s): an observation that starts
    /// just after the onset (the hand has barely moved) is still a start.
    pub onset_lead: f64,
    /// Grid points in t₀ and in T before the local refinement.
    pub grid: (usize, usize),
    /// Error tolerance of the covert gestures' adaptive integrator (rad): 1e-5 rad is 10 µm
    /// at the hand of a 1 m arm, far below the noise.
    pub tolerance: f64,
    /// Run the candidates' covert gestures and fits in parallel (rayon).
    pub parallel: bool,
    /// Also explain the observation by a straight minimum-jerk hand path to each candidate
    /// ([`HandPath::straight`]), beside the observer's own covert gesture: each candidate's
    /// likelihood is then the mean of the two families' (equal prior weight). Why: a partner
    /// is not the observer. A person's hand path is nearly straight where the observer's own
    /// arm curves by centimetres, and a wrong candidate whose curved path happens to fit would
    /// otherwise win, confidently.
    pub straight_paths: bool,
    /// κ, the partner's deviation from each family's path, relative to the displacement d of
    /// the path: a smooth deviation driven by white jerk of intensity κ²|d|² (per unit of the
    /// gesture's elapsed fraction τ) and corrected toward the path by the deadline (min-jerk
    /// feedback), marginalised over κ/4 … 8κ (see the crate docs). 0 turns it off. Chosen on
    /// the tuning seed 7 among 1, 2, 4, 8, 16: 4 is the largest that keeps the straight
    /// partners' confidence calibrated at 20 % observed (ECE 3 %; 9.5 % at 8).
    pub deviation: f64,
}

impl Default for IntentOptions {
    fn default() -> Self {
        Self {
            noise: 0.002,
            model_error: 0.0,
            gains: Gains::PAPER,
            durations: (0.3, 3.0),
            onset_lead: 0.1,
            grid: (24, 16),
            tolerance: 1e-5,
            parallel: true,
            straight_paths: true,
            deviation: 4.0,
        }
    }
}

impl IntentOptions {
    /// Checks every option: the one place where a bad one is named.
    pub fn validate(&self) -> Result<(), OptionError> {
        OptionError::positive("noise", self.noise)?;
        OptionError::positive("tolerance", self.tolerance)?;
        self.gains.check_position()?;
        let (shortest, longest) = self.durations;
        OptionError::positive("shortest duration", shortest)?;
        OptionError::positive("longest duration", longest)?;
        OptionError::require("longest duration", longest, longest > shortest, "must exceed the shortest")?;
        OptionError::non_negative("model_error", self.model_error)?;
        OptionError::non_negative("deviation", self.deviation)?;
        OptionError::non_negative("onset_lead", self.onset_lead)?;
        let fewest = self.grid.0.min(self.grid.1);
        OptionError::require("grid", fewest as f64, fewest >= 2, "needs at least 2 points per axis")?;
        Ok(())
    }
}

/// The result of a ranking. Vectors are in candidate order.
#[derive(Debug, Clone, PartialEq)]
pub struct Ranking {
    /// p(goal k | observation) with a uniform prior over the candidates; sums to 1.
    pub posterior: Vec<f64>,
    /// ln p(observation | goal k): the likelihood with t₀, T and the start error marginalised
    /// (see the crate docs); `posterior` is its softmax.
    pub log_likelihood: Vec<f64>,
    /// ln p(observation | goal k, t₀*, T*) at the best fit.
    pub peak_log_likelihood: Vec<f64>,
    /// The best-fitting duration T* (s).
    pub duration_s: Vec<f64>,
    /// The best-fitting onset t₀* (s, on the observation's clock).
    pub onset_s: Vec<f64>,
    /// Per candidate, the share of its likelihood that the straight minimum-jerk path explains
    /// (0: the observer's own gesture explains it all; absent family: 0).
    pub straight_share: Vec<f64>,
    /// The candidate with the largest posterior.
    pub best: usize,
    /// The start posture of the covert gestures (inferred or given).
    pub start: Vec<f64>,
    /// Wall time of the ranking: start posture, covert gestures and fits (µs).
    pub micros: f64,
}

/// The covert paths of a candidate set from one start posture: computed once, then used to
/// rank any observation that starts there (e.g. a growing one, as samples arrive).
#[derive(Debug, Clone)]
pub struct Prepared {
    start: Vec<f64>,
    paths: Vec<HandPath>,
    /// Straight minimum-jerk paths from the first observed position (empty when the option is
    /// off).
    straight: Vec<HandPath>,
}

impl Prepared {
    /// The start posture of the covert gestures.
    pub fn start(&self) -> &[f64] {
        &self.start
    }

    /// One covert hand path per candidate.
    pub fn paths(&self) -> &[HandPath] {
        &self.paths
    }
}

/// An observer: its own body as the model of the partner's, its tip frame, and options.
///
/// [`rank`](Self::rank) answers "which goal is the partner reaching for?" by running the
/// observer's own gesture covertly toward each candidate and asking how well each explains the
/// observed samples:
/// 1. **Start posture.** Given, or inferred: the observer puts its own hand at the first
///    observed position by a covert reach (pmp-reach, position mode, from mid-range). A 7-DoF
///    arm has many postures for one hand position; the observer takes its own, which is what
///    it can know.
/// 2. **One covert gesture per candidate**, T = 1 s, recorded every 1 ms ([`covert_path`]).
///    By the time-scale invariance of the gated flow this one gesture predicts the hand at any
///    onset t₀ and duration T: x̂(t) = P((t − t₀)/T).
/// 3. **Fit.** t₀ and T are unknown: a grid (t₀ uniform over the window, T log-spaced) and a
///    Nelder–Mead refinement give the best fit (reported as `onset_s`, `duration_s`); the
///    evidence marginalises both by a Laplace approximation under uniform priors (t₀ in the
///    window, ln T in [ln T_min, ln T_max]), and the start error in closed form.
/// 4. **Posterior** = softmax of the evidences (uniform prior over the candidates).
#[derive(Debug, Clone)]
pub struct Observer {
    model: Arc<Model>,
    tip: FrameId,
    options: IntentOptions,
    reacher: Reacher,
}

impl Observer {
    /// An observer of `model`'s frame `tip`.
    pub fn new(model: impl Into<Arc<Model>>, tip: &str, options: IntentOptions) -> Result<Self, IntentError> {
        let model = model.into();
        let tip_id = model.frame_id(tip).map_err(IntentError::Tip)?;
        options.validate()?;
        // The covert reach to the start uses the observer's own range-of-motion barrier: with
        // the reach's sharper default (γ = 500) it may end inside the band near a limit where
        // the observer's barrier (γ = 50) then pushes the first moments of every gesture.
        let gains = Gains { k_rom: options.gains.k_rom, gamma: options.gains.gamma, ..pmp_reach::TUNED_GAINS };
        let reach = ReachOptions { mode: Mode::Position, start: Start::Mid, gains, ..ReachOptions::default() };
        let reacher = Reacher::with_frame(model.clone(), tip_id, reach)?;
        Ok(Self { model, tip: tip_id, options, reacher })
    }

    /// The model.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The tip frame.
    pub fn tip(&self) -> FrameId {
        self.tip
    }

    /// The options.
    pub fn options(&self) -> &IntentOptions {
        &self.options
    }

    /// The observer's own posture with its hand at `position`, or as close to it as its arm
    /// comes: a covert reach from mid-range. A partner whose arm is longer may start where the
    /// observer's hand cannot be; within [`START_REACH`] of it, the closest posture stands in
    /// (the likelihood's start offset c absorbs the gap, and the straight family does not use
    /// the posture at all). Farther, an error: the observer cannot model that partner.
    pub fn infer_start(&self, position: Vector3<f64>) -> Result<Vec<f64>, IntentError> {
        let target = Target::position(position).map_err(ReachError::from)?;
        let reached = self.reacher.reach(&target)?;
        if reached.position_error_m > START_REACH {
            return Err(IntentError::StartUnreachable {
                position: position.into(),
                closest_m: reached.position_error_m,
            });
        }
        Ok(reached.q)
    }

    /// Checks a given start posture.
    fn check_start(&self, q: &[f64]) -> Result<(), IntentError> {
        self.model.check_configuration(q).map_err(IntentError::Start)
    }

    /// The covert paths toward `candidates` from `start` (given, or inferred from
    /// `first_position`).
    pub fn prepare(
        &self,
        first_position: Vector3<f64>,
        candidates: &[Vector3<f64>],
        start: Option<&[f64]>,
    ) -> Result<Prepared, IntentError> {
        check_candidates(candidates)?;
        let start = match start {
            Some(q) => {
                self.check_start(q)?;
                q.to_vec()
            }
            None => self.infer_start(first_position)?,
        };
        let g = &self.options.gains;
        let one = |(candidate, goal): (usize, &Vector3<f64>)| {
            covert_path(&self.model, self.tip, &start, *goal, g, self.options.tolerance)
                .map_err(|source| IntentError::Gesture { candidate, source })
        };
        // Collected in candidate order before the errors are looked at: a parallel collect
        // into a Result would report whichever failure came first in time.
        let results: Vec<Result<HandPath, IntentError>> = if self.options.parallel {
            candidates.par_iter().enumerate().map(one).collect()
        } else {
            candidates.iter().enumerate().map(one).collect()
        };
        let paths = results.into_iter().collect::<Result<Vec<_>, _>>()?;
        let straight = match self.options.straight_paths {
            true => candidates.iter().map(|g| HandPath::straight(first_position, *g)).collect(),
            false => Vec::new(),
        };
        Ok(Prepared { start, paths, straight })
    }

    /// Ranks `candidates` as the goal of `observed` (see the type's docs). `start`: the
    /// partner's start posture if known, else it is inferred from the first sample.
    pub fn rank(
        &self,
        observed: &Observation,
        candidates: &[Vector3<f64>],
        start: Option<&[f64]>,
    ) -> Result<Ranking, IntentError> {
        let clock = Instant::now();
        check_samples(observed)?;
        let prepared = self.prepare(observed.positions()[0], candidates, start)?;
        let mut ranking = self.rank_prepared(&prepared, observed)?;
        ranking.micros = clock.elapsed().as_secs_f64() * 1e6;
        Ok(ranking)
    }

    /// Ranks with covert paths already computed by [`prepare`](Self::prepare) (`micros` then
    /// counts the fits only).
    pub fn rank_prepared(&self, prepared: &Prepared, observed: &Observation) -> Result<Ranking, IntentError> {
        let clock = Instant::now();
        check_samples(observed)?;
        let fits = self.fit_families(prepared, observed, None);
        Ok(ranking(&fits, prepared, clock.elapsed().as_secs_f64() * 1e6))
    }

    /// Both families of every candidate fitted to `observed`, in one parallel pass: (own
    /// gesture, straight). With `previous` (the same candidates' fits one sample ago) and two
    /// candidates: those refitted from their last fits ([`fit::refit`]), every other one
    /// advanced by the new sample at its last (t₀, T) ([`fit::advance`]), instead of the grid
    /// search.
    fn fit_families(
        &self,
        prepared: &Prepared,
        observed: &Observation,
        previous: Option<(&[FamilyFits], [usize; 2])>,
    ) -> Vec<FamilyFits> {
        let o = &self.options;
        let (t, x) = (observed.times(), observed.positions());
        let model = fit::Model {
            noise2: o.noise * o.noise,
            model_error2: o.model_error * o.model_error,
            onset: (t[0] - o.onset_lead, t[t.len() - 1]),
            ln_duration: (o.durations.0.ln(), o.durations.1.ln()),
            grid: o.grid,
        };
        let one = |path: &HandPath, from: Option<(&fit::Fit, bool)>| {
            let like = Likelihood {
                t,
                x,
                path,
                offset: x[0] - path.start(),
                noise2: model.noise2,
                model_error2: model.model_error2,
                deviation2: o.deviation * o.deviation,
            };
            match from {
                Some((f, true)) => fit::refit(&like, &model, f),
                Some((f, false)) => fit::advance(&like, f),
                None => fit::fit(&like, &model),
            }
        };
        let both = |k: usize| {
            let from = previous.and_then(|(p, refit)| p.get(k).map(|f| (f, refit.contains(&k))));
            let own = one(&prepared.paths[k], from.map(|(f, r)| (&f.0, r)));
            let straight =
                prepared.straight.get(k).map(|path| one(path, from.and_then(|(f, r)| f.1.as_ref().map(|s| (s, r)))));
            (own, straight)
        };
        // Advancing costs a few µs: only a full search is worth spreading over threads.
        if o.parallel && previous.is_none() {
            (0..prepared.paths.len()).into_par_iter().map(both).collect()
        } else {
            (0..prepared.paths.len()).map(both).collect()
        }
    }

    /// A ranking that follows an observation sample by sample ([`Stream::push`]), toward
    /// `candidates`, from the partner's `start` posture if known (else inferred at the first
    /// ranking from the first sample).
    pub fn stream(&self, candidates: &[Vector3<f64>], start: Option<&[f64]>) -> Result<Stream, IntentError> {
        check_candidates(candidates)?;
        if let Some(q) = start {
            self.check_start(q)?;
        }
        Ok(Stream {
            observer: self.clone(),
            candidates: candidates.to_vec(),
            start: start.map(<[f64]>::to_vec),
            observation: None,
            prepared: None,
            fits: Vec::new(),
            ranking: None,
        })
    }

    /// The observer's hand at posture `q` (forward kinematics).
    pub fn hand(&self, q: &[f64]) -> Result<Vector3<f64>, IntentError> {
        let mut data = Data::new(&self.model);
        data.update(&self.model, q).map_err(IntentError::Tip)?;
        Ok(data.frame_position(self.tip).coords)
    }
}

/// One candidate's fits: the observer's own gesture and (with the option) the straight path.
type FamilyFits = (fit::Fit, Option<fit::Fit>);

/// The ranking from every candidate's family fits: p(x | goal) = ½ p(x | goal, own) +
/// ½ p(x | goal, straight), the posterior its softmax (uniform prior over the candidates).
fn ranking(fits: &[FamilyFits], prepared: &Prepared, micros: f64) -> Ranking {
    let mixed: Vec<(f64, f64)> = fits
        .iter()
        .map(|(own, straight)| match straight {
            Some(s) => {
                let top = own.evidence.max(s.evidence);
                let (a, b) = ((own.evidence - top).exp(), (s.evidence - top).exp());
                (top + (0.5 * (a + b)).ln(), b / (a + b))
            }
            None => (own.evidence, 0.0),
        })
        .collect();
    // The fit reported is the family that explains the candidate better.
    let best_fits: Vec<fit::Fit> = fits
        .iter()
        .map(|(own, straight)| match straight {
            Some(s) if s.evidence > own.evidence => *s,
            _ => *own,
        })
        .collect();
    let log_likelihood: Vec<f64> = mixed.iter().map(|m| m.0).collect();
    let max = log_likelihood.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let weights: Vec<f64> = log_likelihood.iter().map(|l| (l - max).exp()).collect();
    let total: f64 = weights.iter().sum();
    let posterior: Vec<f64> = weights.iter().map(|w| w / total).collect();
    let best = (0..posterior.len()).max_by(|&i, &j| posterior[i].total_cmp(&posterior[j])).unwrap_or(0);
    Ranking {
        posterior,
        log_likelihood,
        peak_log_likelihood: best_fits.iter().map(|f| f.peak).collect(),
        duration_s: best_fits.iter().map(|f| f.duration).collect(),
        onset_s: best_fits.iter().map(|f| f.onset).collect(),
        straight_share: mixed.iter().map(|m| m.1).collect(),
        best,
        start: prepared.start.clone(),
        micros,
    }
}

/// A stream searches the whole (t₀, T) window at every sample until it has this many: early
/// on, T is barely constrained and the optimum jumps (a refit from the last one would stay in
/// a local optimum the grid leaves), and a fit of few samples costs little.
const FULL_SEARCH_UNTIL: usize = 32;

/// A ranking kept up to date sample by sample, for a control loop ([`Observer::stream`]).
///
/// The first [`MIN_SAMPLES`] − 1 samples only gather; at the [`MIN_SAMPLES`]th the start posture
/// is inferred (unless given) and the covert gestures run, once. Up to 32 samples every
/// ranking searches the whole window; after, each sample refits the leading candidate's onset
/// and duration and one other's, in turn, from where they were (a Newton step, no grid), and
/// takes the sample into every other candidate's likelihood at its last fit (one
/// deviation-filter step per scale), with a full search again whenever the count of samples
/// doubles. 0.30 ms a push at the 100th sample on one thread (criterion, 6 candidates).
/// It holds a copy of its observer (a model behind an `Arc`, options), so that it can live on
/// its own: in a control loop's state, or behind Python's `pmp.Observer`.
#[derive(Debug, Clone)]
pub struct Stream {
    observer: Observer,
    candidates: Vec<Vector3<f64>>,
    start: Option<Vec<f64>>,
    observation: Option<Observation>,
    prepared: Option<Prepared>,
    fits: Vec<FamilyFits>,
    ranking: Option<Ranking>,
}

impl Stream {
    /// Adds the sample (t, x) and returns the updated ranking, or `None` while there are fewer
    /// than [`MIN_SAMPLES`]. A sample that is not finite, or not later than the last, is an
    /// error and leaves the stream as it was.
    pub fn push(&mut self, t: f64, x: Vector3<f64>) -> Result<Option<&Ranking>, IntentError> {
        let clock = Instant::now();
        match &mut self.observation {
            Some(o) => o.push(t, x)?,
            None => self.observation = Some(Observation::new(vec![t], vec![x])?),
        }
        let observed = self.observation.as_ref().expect("set above");
        let n = observed.len();
        if n < MIN_SAMPLES {
            return Ok(None);
        }
        if self.prepared.is_none() {
            let start = self.start.as_deref();
            self.prepared = Some(self.observer.prepare(observed.positions()[0], &self.candidates, start)?);
        }
        let prepared = self.prepared.as_ref().expect("set above");
        let warm = n >= FULL_SEARCH_UNTIL && !n.is_power_of_two() && self.fits.len() == self.candidates.len();
        // Between full searches, a push refits the leader (whose fit decides the ranking) and one
        // other candidate in turn, by a Newton step each; the others take the sample in at
        // their last (t₀, T). Candidates are at least 2 (checked).
        let k = self.candidates.len();
        let leader = self.ranking.as_ref().map_or(0, |r| r.best);
        let turn = (leader + 1 + n % (k - 1)) % k;
        let fits =
            self.observer.fit_families(prepared, observed, warm.then_some((self.fits.as_slice(), [leader, turn])));
        self.ranking = Some(ranking(&fits, prepared, clock.elapsed().as_secs_f64() * 1e6));
        self.fits = fits;
        Ok(self.ranking.as_ref())
    }

    /// The ranking after the last sample (`None` before [`MIN_SAMPLES`]).
    pub fn ranking(&self) -> Option<&Ranking> {
        self.ranking.as_ref()
    }

    /// The samples so far.
    pub fn observation(&self) -> Option<&Observation> {
        self.observation.as_ref()
    }
}

fn check_samples(observed: &Observation) -> Result<(), IntentError> {
    if observed.len() < MIN_SAMPLES {
        return Err(IntentError::TooFewSamples { got: observed.len(), needed: MIN_SAMPLES });
    }
    Ok(())
}
