//! `pmp run SCENARIO --out DIR [--quiet] [--trajectory FILE.{csv,json} [--trajectory-rate HZ]]`:
//! runs a scenario file (pmp-scenario loads, builds and runs it, and writes the data files'
//! text) and writes
//! `DIR/report.json` (the honest report), `DIR/record.csv` (one row per sample) and
//! `DIR/gesture.png` (hand paths, speeds, distances, Γ, joint angles, torques); with the cargo
//! feature `rerun`, also `DIR/gesture.rrd` (a rerun recording). The drawing and the
//! recording live in `crate::present`. With `--trajectory`, also the gesture resampled at
//! `--trajectory-rate` Hz (default 1000) for a robot's controller: CSV (t, q, q̇, q̈ per joint)
//! or ROS 2 `JointTrajectory` JSON, one message per body (pmp-scenario's `trajectory` module
//! documents both).
//!
//! Every file lands whole or not at all (pmp-io: a temporary beside it, fsync, rename), and
//! all of them together, report.json renamed last: a report.json is never newer than the
//! record.csv beside it. An error, or Ctrl-C, before that leaves the old files in place.
//!
//! The exit status is 0 whenever the gesture ran, reached or not: `report.json` (and the
//! summary) say whether every task met its tolerance, and why not; with `--strict` it is 1 when
//! the gesture did not reach its goals (the files are written all the same). Before the run,
//! what the scenario probably did not mean is printed as warnings (stderr); `--json` prints
//! report.json instead of the summary.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use pmp_chain::Model;
use pmp_field::TaskKind;
use pmp_scenario::report::{error_unit, kind_str};
use pmp_scenario::trajectory::TrajectoryFormat;
use pmp_scenario::{BodyClearance, Verdict};
use pmp_synergy::{RateLimits, Report, TrajectoryError};

use crate::CliError;
use crate::output::emit;
use crate::present::gesture::{GestureView, Marks};
use crate::present::scenery::Surroundings;

#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML; see scenarios/README.md).
    scenario: PathBuf,
    /// Output folder (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// Print nothing on success (errors and warnings still go to stderr).
    #[arg(long, conflicts_with = "json")]
    quiet: bool,
    /// Print report.json on stdout instead of the summary.
    #[arg(long)]
    json: bool,
    /// Exit with status 1 when the gesture does not reach its goals (for scripts); the files
    /// are written all the same.
    #[arg(long)]
    strict: bool,
    /// Also write the joint trajectory (t, q, q̇, q̈ per joint) to FILE: `.csv`, or `.json`
    /// shaped like ROS 2's trajectory_msgs/JointTrajectory (one per body, keyed by body name).
    #[arg(long, value_name = "FILE")]
    trajectory: Option<PathBuf>,
    /// Points per second of the trajectory (Hz); the last point is the gesture's end.
    #[arg(long, value_name = "HZ", default_value_t = 1000.0, requires = "trajectory", allow_negative_numbers = true)]
    trajectory_rate: f64,
}

/// The trajectory's format, checked before the gesture runs.
fn trajectory_format(args: &Args) -> Result<Option<TrajectoryFormat>, CliError> {
    let Some(path) = &args.trajectory else { return Ok(None) };
    let format = TrajectoryFormat::of_path(path).ok_or_else(|| {
        CliError::Message(format!("--trajectory `{}`: the file must end in .csv or .json", path.display()))
    })?;
    let rate = args.trajectory_rate;
    if !(rate.is_finite() && rate > 0.0) {
        return Err(CliError::Message(format!("--trajectory-rate: {}", TrajectoryError::Rate { rate })));
    }
    Ok(Some(format))
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let trajectory = trajectory_format(args)?;
    let spec = pmp_scenario::load(&args.scenario)?;
    let dir = args.scenario.parent().unwrap_or(Path::new("."));
    let in_file = |e: pmp_scenario::ScenarioError| CliError::from(e.in_file(&args.scenario));
    let built = spec.build(dir).map_err(in_file)?;
    for w in &built.annotations.warnings {
        eprintln!("pmp: warning: {}: {w}", args.scenario.display());
    }
    let ran = built.run().map_err(in_file)?;
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::Message(format!("cannot create the output folder `{}`: {e}", args.out.display())))?;
    let name = args.scenario.display().to_string();
    let surroundings = Surroundings { world: &ran.annotations.world, clearance: &ran.clearance };
    let (deadlines, events) = (ran.deadlines(), ran.event_times());
    let handovers: Vec<f64> = ran.handovers.iter().map(|h| h.t).collect();
    let title = if spec.description.is_empty() { name.clone() } else { spec.description.clone() };
    let models: Vec<&Model> = ran.simulation.scene().bodies().iter().map(|b| b.model.as_ref()).collect();
    let limits: Vec<RateLimits> = ran.simulation.scene().bodies().iter().map(|b| b.limits.clone()).collect();
    let status = crate::present::status::verdict_lines(&ran.outcome.report, &ran.verdict);
    let view = GestureView {
        title: &title,
        status: &status,
        outcome: &ran.outcome,
        models: &models,
        gate_names: &ran.annotations.gate_names,
        marks: Marks { deadlines: &deadlines, events: &events, handovers: &handovers },
        via: &ran.annotations.via,
        surroundings: Some(&surroundings),
        limits: &limits,
    };
    // One batch, renamed in this order, report.json last: once a reader sees the new report,
    // the record, the figure, the trajectory and the recording beside it are the new ones too.
    // Until the rename, each file is a temporary beside it; an error or Ctrl-C removes them.
    let mut batch = pmp_io::Batch::new();
    batch.write(args.out.join("record.csv"), ran.record_csv())?;
    batch.write(args.out.join("gesture.png"), view.figure().png()?)?;
    if let (Some(format), Some(path)) = (trajectory, &args.trajectory) {
        let resampled = ran
            .trajectory(args.trajectory_rate)
            .map_err(|e| CliError::Message(format!("--trajectory `{}`: {e}", path.display())))?;
        batch.write(path, format.text(&resampled))?;
    }
    #[cfg(feature = "rerun")]
    crate::present::rrd::stage(&mut batch, &args.out.join("gesture.rrd"), &view)?;
    batch.write(args.out.join("report.json"), ran.report_json(&name))?;
    // Listed in the order a reader knows them: the report first.
    let mut files: Vec<String> = batch.destinations().map(|p| p.display().to_string()).collect();
    files.rotate_right(1);
    batch.commit()?;
    if args.json {
        emit(&ran.report_json(&name))?;
    } else if !args.quiet {
        let mut text = summary(&name, &ran.outcome.report, &ran.verdict, ran.elapsed_s, &ran.clearance);
        for b in &ran.balance {
            let zmp = if !b.too_fast() {
                format!("zero-moment point ≥ {:.1} cm inside", b.zmp_clearance * 100.0)
            } else {
                format!(
                    "ZERO-MOMENT POINT {:.1} cm from the edge at {:.2} s (too fast: {:.2}× longer gates keep it inside)",
                    b.zmp_clearance * 100.0,
                    b.zmp_at,
                    b.slower_by
                )
            };
            let _ = writeln!(
                text,
                "  {}/{}: centre of mass ≥ {:.1} cm inside the support polygon, {zmp}",
                b.body,
                b.task,
                b.com_clearance * 100.0
            );
        }
        for h in &ran.handovers {
            let _ = writeln!(
                text,
                "  hand-over: `{}` from {} to {} at t = {:.3} s, the two copies of its frame {:.2e} m and {:.2e} deg apart",
                h.tool,
                h.from,
                h.to,
                h.t,
                h.gap,
                h.turn.to_degrees()
            );
        }
        let _ = writeln!(text, "wrote {}", files.join(", "));
        emit(&text)?;
    }
    if args.strict && !ran.verdict.reached {
        return Err(CliError::Message(format!(
            "--strict: {name} did not reach its goals (report.json's `why` says why)"
        )));
    }
    Ok(())
}

/// The human summary printed after a run: the headline, each task (and why it fell short), the
/// limits, the timing and the clearances.
fn summary(name: &str, report: &Report, verdict: &Verdict, elapsed_s: f64, clearance: &[BodyClearance]) -> String {
    let yes = |b: bool| if b { "yes" } else { "NO" };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{name}: reached {}{}, within joint ranges {}, t = {:.3} s ({} evaluations, {} steps, {:.2} s wall)",
        yes(verdict.reached),
        if report.reached && !verdict.reached { " (every goal met, but see below)" } else { "" },
        yes(report.within_limits),
        report.final_time,
        report.stats.evaluations,
        report.stats.steps,
        elapsed_s
    );
    for w in &verdict.gesture {
        let _ = writeln!(s, "  {}: {}", w.kind.to_uppercase().replace('_', " "), w.message);
    }
    for (t, whys) in report.tasks.iter().zip(&verdict.tasks) {
        let (e, tol, u) = match t.kind {
            TaskKind::Pose => (t.error.to_degrees(), t.tolerance.to_degrees(), "deg"),
            k => (t.error, t.tolerance, error_unit(k)),
        };
        // A task whose gate closed before the end is judged there.
        let at = if t.at < report.final_time { format!(" at t = {:.3} s", t.at) } else { String::new() };
        let _ = writeln!(
            s,
            "  {}/{} ({}): error {e:.3e} {u}{at} (tolerance {tol:.1e} {u}){}",
            t.body,
            t.field,
            kind_str(t.kind),
            if t.reached { "" } else { "  NOT REACHED" }
        );
        for w in whys {
            let _ = writeln!(s, "    why ({}): {}", w.kind, w.message);
        }
    }
    for b in &report.bodies {
        let _ = writeln!(
            s,
            "  {}: smallest final limit margin {:.2} deg, worst excursion past a limit {:.3} deg",
            b.name,
            b.min_limit_margin.to_degrees(),
            b.worst_limit_violation.to_degrees()
        );
    }
    for b in &report.bodies {
        if let Some((first, last)) = b.speed_ceiling {
            let _ = writeln!(
                s,
                "  {}: SPEED CEILING HIT from {first:.4} s to {last:.4} s (joint speeds held under {}× their limits, \
                 {} rad/s without one)",
                b.name,
                pmp_synergy::SPEED_CEILING_FACTOR,
                pmp_synergy::DEFAULT_SPEED_CEILING
            );
        }
    }
    for b in report.bodies.iter().filter(|b| !b.limit_use.is_empty()) {
        let uses: Vec<String> = b
            .limit_use
            .iter()
            .map(|u| {
                let (j, r) = u.ratio.iter().copied().enumerate().fold((0, 0.0), |a, x| if x.1 > a.1 { x } else { a });
                format!("{} {:.2} ({})", u.kind.name(), r, b.joint_names[j])
            })
            .collect();
        let _ = writeln!(s, "  {}: peak rate / limit: {}", b.name, uses.join(", "));
    }
    if let Some(t) = &report.timing {
        let bound = t.bound_by.as_ref().map_or(String::new(), |b| {
            format!(", bound by {}/{} {} (×{:.3})", b.body, b.joint, b.kind.name(), b.stretch)
        });
        let _ = writeln!(
            s,
            "  timing: {:.3} s asked, {:.3} s run, late {:.3} s, earliest {:.3} s{bound}{}",
            t.asked_s,
            t.duration_s,
            t.late_s,
            t.earliest_s,
            if t.limits_kept { "" } else { "  LIMITS NOT KEPT" }
        );
    }
    for c in clearance {
        if let Some(m) = &c.min {
            let _ = writeln!(
                s,
                "  {}: smallest clearance {:.4} m ({} to {} {}, t = {:.3} s){}",
                c.body,
                m.distance,
                m.link,
                m.kind,
                m.other,
                m.t,
                if c.penetrations > 0 { format!("  PENETRATING in {} samples", c.penetrations) } else { String::new() }
            );
        }
    }
    s
}
