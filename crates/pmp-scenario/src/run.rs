//! Running a built scenario: the outcome, the clearances measured on its record, and what the
//! writers of report.json, record.csv and the pictures need.

use std::path::Path;
use std::time::Instant;

use pmp_synergy::{Outcome, Simulation};

use crate::clearance::BodyClearance;
use crate::handover::HandOver;
use crate::{Annotations, BalanceMeasure, Built, Scenario, ScenarioError, Verdict, Warning, load};

/// A scenario that ran: plain data for the report, the record and the pictures.
pub struct ScenarioRun {
    /// The record and the report.
    pub outcome: Outcome,
    /// Every body's clearance over the record (empty when the scenario measures none).
    pub clearance: Vec<BodyClearance>,
    /// The simulation at the end of the gesture: its scene's bodies and gates (as events
    /// re-timed them).
    pub simulation: Simulation,
    /// Gate names, via points, obstacles, event times, warnings, description.
    pub annotations: Annotations,
    /// Wall time of the gesture itself (s), clearance measurement excluded.
    pub elapsed_s: f64,
    /// Whether the gesture reached its goals cleanly, and why each unmet goal fell short.
    pub verdict: Verdict,
    /// Each balance task's centre of mass and zero-moment point over the record.
    pub balance: Vec<BalanceMeasure>,
    /// Each tool handed from one body to another, and how far apart the two copies of its
    /// frame were then.
    pub handovers: Vec<HandOver>,
}

impl Built {
    /// Runs the gesture and measures the clearances on its record.
    pub fn run(self) -> Result<ScenarioRun, ScenarioError> {
        let Built { mut simulation, options, mut watch, mut annotations } = self;
        let started = Instant::now();
        let outcome = simulation.run(&options)?;
        let elapsed_s = started.elapsed().as_secs_f64();
        let holdings = &annotations.holdings;
        let as_run = |t: f64| simulation.time_as_run(t);
        let clearance = watch.as_mut().map(|w| w.measure(&outcome.record, holdings, as_run)).unwrap_or_default();
        let verdict = crate::explain::judge(&outcome.report, &clearance, &annotations, &simulation);
        let balance = crate::balance::measure(&outcome, &annotations, &simulation);
        for b in balance.iter().filter(|b| b.too_fast()) {
            annotations.warnings.push(Warning::new(
                "zmp_outside",
                b.key.clone(),
                format!(
                    "the gesture is too fast for its balance: the zero-moment point (cart–table model) comes \
                     {:.1} cm from the support polygon's edge at t = {:.2} s (negative: outside), where a real \
                     robot's feet roll over it (its centre of mass stays {:.1} cm inside); {:.2}× longer gates keep \
                     it inside by the task's margin",
                    b.zmp_clearance * 100.0,
                    b.zmp_at,
                    b.com_clearance * 100.0,
                    b.slower_by
                ),
            ));
        }
        let handovers = crate::handover::measure(&outcome, &annotations, &simulation);
        let (position, rotation) = (options.position_tolerance, options.orientation_tolerance);
        // Each copy within its tolerance of a shared goal: 2× apart at most (triangle inequality).
        for h in handovers.iter().filter(|h| h.gap > 2.0 * position || h.turn > 2.0 * rotation) {
            annotations.warnings.push(Warning::new(
                "handover_gap",
                h.key.clone(),
                format!(
                    "tool `{}` jumps between hands at t = {:.3} s: body `{}`'s copy of its frame is {:.2} mm and \
                     {:.2}° from body `{}`'s; bring both to one pose by then (a pose task on each copy, the same \
                     goal, on gates that close at the hand-over)",
                    h.tool,
                    h.t,
                    h.from,
                    h.gap * 1e3,
                    h.turn.to_degrees(),
                    h.to
                ),
            ));
        }
        Ok(ScenarioRun { outcome, clearance, simulation, annotations, elapsed_s, verdict, balance, handovers })
    }
}

impl ScenarioRun {
    /// The gates' deadlines (s, as run: re-timed to keep the rate limits), where Γ diverges.
    pub fn deadlines(&self) -> Vec<f64> {
        self.simulation.deadlines()
    }

    /// When the goals changed (s, as run).
    pub fn event_times(&self) -> Vec<f64> {
        self.annotations.event_times.iter().map(|&t| self.simulation.time_as_run(t)).collect()
    }
}

/// Builds `scenario` (relative paths against `dir`) and runs it.
pub fn run(scenario: &Scenario, dir: &Path) -> Result<ScenarioRun, ScenarioError> {
    scenario.build(dir)?.run()
}

/// Loads, builds and runs a scenario file. Every message names the file, as `pmp run`'s do.
pub fn run_file(path: &Path) -> Result<ScenarioRun, ScenarioError> {
    let scenario = load(path)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    run(&scenario, dir).map_err(|e| e.in_file(path))
}

/// Parses, builds and runs a scenario given as TOML text; its relative paths (URDFs, meshes,
/// networks) are resolved against `base_dir`.
pub fn run_str(toml_text: &str, base_dir: &Path) -> Result<ScenarioRun, ScenarioError> {
    run(&Scenario::from_toml_str(toml_text)?, base_dir)
}
