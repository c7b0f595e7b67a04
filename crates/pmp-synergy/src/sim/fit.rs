//! Timing a gesture to its bodies' rate limits: run it, measure every millisecond how much of
//! each limit it used, and run it again from its start with the gates' clock slowed where, and
//! only where, a limit asked for it (and, when the gesture must end late anyway, quickened
//! where it has slack, so that it ends as early as its limits allow).
//!
//! Why slowing the clock: the gated flow keeps its path under any common, monotone change of
//! the gates' clock ([`Warp`]): with ds/dt = λ the posture traces the same q(s), at q̇ = λ q',
//! q̈ = λ² q'' + λ λ' q', and so on. Clipping q̇ per joint would bend the path instead. A
//! sample that needs its neighbourhood slowed by ν (ν = |q̇|/limit for velocity, √ for
//! acceleration, ∛ for jerk) gets dt/ds multiplied by ν, spread smoothly over its
//! neighbourhood (a running maximum, then a Gaussian) so that λ' and λ'' add little; the
//! re-timed gesture is measured again, up to [`MAX_ATTEMPTS`] runs. What the gates do not time
//! (an obstacle or a goal moving in real time) sees the re-timed gesture at other instants, and
//! the measurement of the next run takes it into account.

use super::options::Timing;
use super::timeline::{Change, gate_events};
use super::warp::Warp;
use super::{Method, Outcome, RunOptions, Scheduled, Simulation};
use crate::LimitKind;
use crate::rates::{balance_need, measure};
use crate::report::{LimitBound, TimingReport};
use crate::{Gate, Retiming, Sample, SynergyError};

/// The sampling of the limit checks: the rates are central differences of postures this far
/// apart (or closer, to divide the record interval), as a robot's 1 kHz controller sees them.
const CHECK_INTERVAL: f64 = 1e-3;

/// At most this many samples per check (a long gesture is checked more coarsely).
const MAX_CHECK_SAMPLES: f64 = 20_000.0;

/// A slowed stretch is slowed this much more than the samples asked for, so that the path's
/// small changes between runs (integration tolerance, real-time motion) do not cross a limit.
const MARGIN: f64 = 1.02;

/// Runs at most, when the re-timed gesture still does not keep its limits.
const MAX_ATTEMPTS: usize = 8;

/// The most samples a check run records: ~2.5 kB each for a 7-DoF body with three fields, so
/// ~500 MB, the bound of a scenario's own record. It caps how much a gesture may be slowed:
/// dt/ds ≤ `MAX_RUN_SAMPLES`·fine/asked everywhere (133× for a 1.5 s gesture checked every
/// millisecond, 10× for one of 20 s or more). A gesture its limits would slow more (an absurd
/// inertia of 10¹⁹ kg·m², measured: a run that grew to 23 GB) ends at that cap, its report
/// saying that its limits were not kept, and which one bound it.
const MAX_RUN_SAMPLES: f64 = 2e5;

/// The fastest the clock may run ([`Timing::Earliest`]): dt/ds ≥ this.
const FASTEST: f64 = 0.05;

/// The gesture as built: its start, gates and scheduled changes, to run it again.
pub(super) struct Origin {
    pub t: f64,
    pub gates: Vec<Gate>,
    pub scheduled: Vec<Scheduled>,
}

impl Simulation {
    /// Some body has rate limits.
    pub(super) fn limited(&self) -> bool {
        self.flow.scene.bodies.iter().any(|b| !b.limits.is_empty())
    }

    /// The gesture stands at its start (nothing integrated yet).
    pub(super) fn at_origin(&self) -> bool {
        self.flow.t == self.origin.t && self.flow.stats.steps == 0
    }

    /// The gesture's span as run over its span as built (1: on time; set by
    /// [`fit`](Self::fit) and by [`run`](Self::run) when a body has rate limits).
    pub fn stretch(&self) -> f64 {
        self.stretch
    }

    /// Times the gesture to its bodies' rate limits, as [`run`](Self::run) would (covert runs
    /// measured every millisecond), and leaves it at its start, re-timed, for
    /// [`step`](Self::step). Without limits it does nothing and reports `None`. Changes of goal
    /// [`schedule`](Self::schedule)d before are part of the gesture and re-timed with it; a
    /// control loop's own [`retarget`](Self::retarget)s, later, are not foreseen.
    pub fn fit(&mut self, options: &RunOptions) -> Result<Option<TimingReport>, SynergyError> {
        options.validate()?;
        if !self.limited() {
            self.fitted = true;
            return Ok(None);
        }
        if !self.at_origin() {
            self.restart(Warp::Identity)?;
        }
        let outcome = self.run_within_limits(options)?;
        let warp = self.flow.warp.clone();
        self.restart(warp)?;
        self.fitted = true;
        Ok(outcome.report.timing)
    }

    /// [`run`](Self::run) with rate limits: measured, re-timed and run again until they hold.
    pub(super) fn run_within_limits(&mut self, options: &RunOptions) -> Result<Outcome, SynergyError> {
        let ts = self.origin.t;
        let end = match options.until {
            Some(u) => u,
            None => self.origin.gates.iter().filter_map(Gate::end).reduce(f64::max).ok_or(SynergyError::NoDuration)?,
        };
        let asked = (end - ts).max(0.0);
        let fine = check_interval(options.record_interval, asked);
        // dt/ds on nodes of gesture time, at the check spacing.
        let nodes = ((asked / fine).ceil() as usize + 1).max(2);
        let cap = (MAX_RUN_SAMPLES * fine / asked.max(fine)).max(1.0);
        let mut factor = vec![1.0; nodes];
        let mut first: Option<(f64, Option<LimitBound>)> = None;
        let mut attempts = 0;
        loop {
            attempts += 1;
            let opts = RunOptions {
                until: options.until.map(|u| self.flow.warp.t(u)),
                record_interval: Some(fine),
                ..options.clone()
            };
            let mut outcome = self.run_once(&opts)?;
            let mut local = vec![0.0; outcome.record.samples.len()];
            let (need, bound) = self.measure_limits(&mut outcome, Some(&mut local))?;
            let slow = spread(&self.flow.warp, &outcome.record.samples, &local, (ts, fine, nodes), asked);
            let earliest = || (0..nodes).map(|i| (MARGIN * slow[i]).max(FASTEST)).sum::<f64>() * fine;
            let (earliest_s, bound_by) = first.get_or_insert_with(|| (earliest(), bound)).clone();
            // The margin grows with the attempts: a need that hovers at 1 (an integration
            // detail that moves with the clock) is passed within a few.
            let margin = MARGIN.powi(attempts as i32);
            // The first re-timing sets dt/ds = max(floor, need): where a limit needs it slower,
            // elsewhere no faster than the floor. The floor is 1 (as asked) when that keeps the
            // deadline; for a gesture that would end late it is lowered, its slack stretches
            // quickened, until it ends on time, or as early as its limits allow (the earliest
            // timing's floor), so that it is late by no more than it must be.
            let span = |floor: f64| (0..nodes).map(|i| (margin * slow[i]).max(floor)).sum::<f64>() * fine;
            let floor = match options.timing {
                Timing::Earliest => FASTEST,
                _ if span(1.0) <= asked => 1.0,
                _ if span(FASTEST) >= asked => FASTEST,
                _ => {
                    let (mut lo, mut hi) = (FASTEST, 1.0);
                    for _ in 0..50 {
                        let mid = 0.5 * (lo + hi);
                        if span(mid) > asked { hi = mid } else { lo = mid }
                    }
                    lo
                }
            };
            let next: Vec<f64> = factor
                .iter()
                .zip(&slow)
                .map(|(k, s)| {
                    let k = if attempts == 1 {
                        (margin * s).max(floor)
                    } else {
                        // Only ever slower: a stretch slowed once stays slowed.
                        k * (margin * s).max(1.0)
                    };
                    k.min(cap)
                })
                .collect();
            // At the cap, the next run would be this one again.
            let done = attempts == MAX_ATTEMPTS
                || !need.is_finite()
                || (attempts > 1 && next == factor)
                || match options.timing {
                    Timing::AsBuilt => true,
                    Timing::WithinLimits => need <= 1.0,
                    // Once re-timed to the need (only slower after), or already at it.
                    Timing::Earliest => need <= 1.0 && (attempts > 1 || need * MARGIN >= 1.0),
                };
            if done {
                let duration = self.flow.warp.t(end) - ts;
                let earliest_s = if options.timing == Timing::Earliest && need <= 1.0 { duration } else { earliest_s };
                self.stretch = if asked > 0.0 { duration / asked } else { 1.0 };
                outcome.report.timing = Some(TimingReport {
                    asked_s: asked,
                    duration_s: duration,
                    late_s: (duration - asked).max(0.0),
                    earliest_s,
                    stretch: self.stretch,
                    bound_by,
                    limits_kept: need <= 1.0,
                    attempts,
                });
                keep_every(&mut outcome.record.samples, fine, options.record_interval);
                return Ok(outcome);
            }
            factor = next;
            self.restart(Warp::table(ts, fine, factor.clone()))?;
        }
    }

    /// Fills every limited body's `limit_use` in the report from the record (evenly sampled),
    /// and into `local` (one per sample) the largest stretch any limit asks for there: the
    /// largest stretch overall, and its limit (`None` with no joint limited).
    pub(super) fn measure_limits(
        &self,
        outcome: &mut Outcome,
        mut local: Option<&mut [f64]>,
    ) -> Result<(f64, Option<LimitBound>), SynergyError> {
        let (mut need, mut bound) = (0.0_f64, None);
        for (bi, body) in self.flow.scene.bodies.iter().enumerate() {
            if body.limits.is_empty() {
                continue;
            }
            let uses = measure(&outcome.record, bi, &body.model, &body.limits, local.as_deref_mut())?;
            if let Some(support) = &body.limits.support {
                let s = balance_need(&outcome.record, bi, &body.model, support, local.as_deref_mut())?;
                if s > need || bound.is_none() {
                    need = need.max(s);
                    let joint = "centre of mass".to_owned();
                    bound = Some(LimitBound { body: body.name.clone(), joint, kind: LimitKind::Balance, stretch: s });
                }
            }
            for u in &uses {
                if let Some((j, s)) = u.worst()
                    && (s > need || bound.is_none())
                {
                    need = need.max(s);
                    bound = Some(LimitBound {
                        body: body.name.clone(),
                        joint: body.model.variables()[j].name.clone(),
                        kind: u.kind,
                        stretch: s,
                    });
                }
            }
            outcome.report.bodies[bi].limit_use = uses;
        }
        Ok((need, bound))
    }

    /// Back to the gesture's start as built, the gates' clock set to `warp`: gates as built,
    /// scheduled changes at their re-timed instants, postures, progress, fields
    /// (`Field::reset`, `begin`) and the integrator's workspace as new (in its own buffers).
    pub(super) fn restart(&mut self, warp: Warp) -> Result<(), SynergyError> {
        let flow = &mut self.flow;
        flow.scene.gates.clear();
        flow.scene.gates.extend_from_slice(&self.origin.gates);
        gate_events(&flow.scene.gates, &warp, &mut self.events);
        self.scheduled = self.origin.scheduled.iter().map(|s| s.warped(&warp)).collect();
        flow.warp = warp;
        flow.t = self.origin.t;
        flow.sigma.fill(0.0);
        flow.weights.fill(0.0);
        flow.f0.fill(0.0);
        for (body, w) in flow.scene.bodies.iter().zip(flow.bodies.iter_mut()) {
            flow.y[w.offset..w.offset + w.dof].copy_from_slice(&body.q0);
            w.data
                .update(&body.model, &body.q0)
                .map_err(|e| SynergyError::Body { body: body.name.clone(), source: e })?;
            w.worst_violation = 0.0;
            w.ceiling_hit = None;
        }
        flow.start_fields()?;
        let kept = vec![true; flow.bodies.len()];
        let method = Method::new(flow, self.integrator, Some(&mut self.method), &kept);
        self.method = method;
        self.fitted = false;
        Ok(())
    }
}

impl Scheduled {
    /// The same change at the real instant its gesture time maps to (a new gate's duration
    /// too).
    fn warped(&self, warp: &Warp) -> Self {
        let t = warp.t(self.t);
        let change = match &self.change {
            Change::Goal { field, goal, timing: Retiming::NewGate { duration } } => Change::Goal {
                field: *field,
                goal: goal.clone(),
                timing: Retiming::NewGate { duration: warp.t(self.t + duration) - t },
            },
            other => other.clone(),
        };
        Self { t, change }
    }
}

/// The slow-down each node of gesture time (s₀ + i·h, `nodes` of them) asks for: every
/// sample's need (`local`, at real times) at its gesture time, the running maximum over ±2w,
/// then a Gaussian of width w, w = `span`/15 within [20, 100] ms: a slow-down that sets in and
/// ends smoothly, so that the clock's own acceleration adds little to the joints'.
fn spread(warp: &Warp, samples: &[Sample], local: &[f64], (s0, h, nodes): (f64, f64, usize), span: f64) -> Vec<f64> {
    let mut at = vec![0.0_f64; nodes];
    for (sample, &need) in samples.iter().zip(local) {
        let i = ((warp.s(sample.t) - s0) / h).round();
        if i >= 0.0 && (i as usize) < nodes {
            at[i as usize] = at[i as usize].max(need);
        }
    }
    let w = (span / 15.0).clamp(0.02, 0.1);
    let reach = (2.0 * w / h).ceil() as usize;
    let max: Vec<f64> = (0..nodes)
        .map(|i| at[i.saturating_sub(reach)..(i + reach + 1).min(nodes)].iter().copied().fold(0.0, f64::max))
        .collect();
    let sigma = w / h;
    let radius = (3.0 * sigma).ceil() as isize;
    let kernel: Vec<f64> = (-radius..=radius).map(|d| (-0.5 * (d as f64 / sigma).powi(2)).exp()).collect();
    (0..nodes as isize)
        .map(|i| {
            let (mut sum, mut weight) = (0.0, 0.0);
            for (d, c) in (-radius..=radius).zip(&kernel) {
                let j = (i + d).clamp(0, nodes as isize - 1) as usize;
                sum += c * max[j];
                weight += c;
            }
            sum / weight
        })
        .collect()
}

/// The spacing of the limit checks: [`CHECK_INTERVAL`] or finer, dividing the record interval
/// (so that the record is every m-th check sample).
fn check_interval(record: Option<f64>, span: f64) -> f64 {
    let coarsest = (span / MAX_CHECK_SAMPLES).max(CHECK_INTERVAL);
    match record {
        Some(i) => i / (i / coarsest * (1.0 - 1e-9)).ceil().max(1.0),
        None => coarsest,
    }
}

/// Keeps every sample on the record grid `interval` (`None`: the first and the last) of
/// samples at spacing `fine`, and the last.
fn keep_every(samples: &mut Vec<Sample>, fine: f64, interval: Option<f64>) {
    let n = samples.len();
    let m = match interval {
        Some(i) => (i / fine).round().max(1.0) as usize,
        None => usize::MAX,
    };
    if m == 1 {
        return;
    }
    let mut k = 0;
    samples.retain(|_| {
        let keep = k % m == 0 || k + 1 == n;
        k += 1;
        keep
    });
}
