//! `pmp reach ROBOT --base B --tip T (--targets F.json | --random N [--seed S]) [--mode pose|position]
//! [--start mid|zero|v1,v2,… | --start-deg d1,d2,…] [--threads N] [--duration T]
//! [--integrator-tolerance TOL] [--position-tolerance M] [--orientation-tolerance RAD] [--gains …]
//! [--json]`.
//!
//! One covert PMP gesture per target (pmp-reach), in parallel on all cores by default; per
//! target: reached, final q, errors, joint limits, µs; then the success rate, the median and
//! 95th-percentile µs, the wall time and the throughput.

use std::fmt::Write;
use std::path::PathBuf;
use std::time::Instant;

use nalgebra::{Matrix3, Vector3};
use pmp_reach::{Gains, Mode, ReachError, ReachOptions, ReachResult, Reacher, Start, Summary, Target};
use pmp_synergy::Integrator;
use serde::Serialize;
use serde_json::Value;

use pmp_urdf::RobotChain;

use crate::CliError;
use crate::lists::{FINITE, POSTURE};
use crate::output::emit;
use crate::progress;
use crate::robot_arg::{self, ChainArgs, Given, Unit};

/// The long help: what the command does and why its defaults are what they are.
pub const LONG_ABOUT: &str = "\
Reach a chain's tip to target poses by covert PMP gestures, one reach per target, in
parallel on all cores.

Each gesture starts from the start posture under one terminal gate Γ(0, T) with a position
field (K1, K2), a Rodrigues pose field (K3, K4; pose mode) and the range-of-motion barrier
(K_RoM, γ), and runs without records; it ends as soon as every task is within its tolerance
(only the final posture matters). The final posture is checked by forward kinematics:
a target is reached when the position error is ≤ 1e-4 m (--position-tolerance), the
orientation error (pose mode) ≤ 1e-3 rad (--orientation-tolerance), and every joint is
inside its limits. Targets are in the base link's frame.
A gesture that misses is followed (up to --attempts) by a corrective one from where it
ended (K2, K4 ×1000) if it ended inside the limits within 1 cm / 0.05 rad, else by one from
a new posture (the three library postures whose tips lie nearest the target, then fresh
ones); the output reports the best, with the evaluations and time of all.

Targets file: a JSON list of {\"position\": [x, y, z], \"rotation\": [[r00, r01, r02], [r10, …],
[r20, …]]} (metres; rotation row-major, orthonormal within 1e-6 with det +1; position mode
accepts targets without \"rotation\" and ignores it).

Defaults, tuned on 1000 random reachable targets of each robot in robots/ (success first,
then evaluations; Panda pose, example-robot-data's URDF: 100 % reached, median 16
evaluations):
  K1 = K3 = 100    the targets arrive by σ ≈ 0.05: an almost pure gradient flow that settles
                   early (K1 = K3 = 1 takes 2x the evaluations for the same success)
  K2 = K4 = 500    the cheapest at full success: 2000 and 5000 cost 20 % and 40 % more for
                   ±1 target in 1000; the paper's 50 and 15 leave more to later attempts
  K_RoM = 1, γ = 500  a barrier only within range/500 of a limit, so that targets near a
                   limit are met to 1e-4 m (γ = 50: 40 % more evaluations, fewer reached)
  T = 1 s          a covert gesture integrates in the gate's progress σ, where the flow
                   dq/dσ = C·τ does not depend on T: T only labels time
  integrator settle  only the final posture matters, an equilibrium of the flow: growing
                   linearly implicit steps reach it in a few evaluations (Panda pose: 16
                   against 66 for the path-following adaptive integrator, which
                   --integrator-tolerance chooses, with its error tolerance)
  attempts 35      one gesture from mid reaches 80 % of Panda pose targets (the misses are
                   caught at joint limits or slow near the stretched elbow); the next three
                   start from the library postures whose tips lie nearest the target, the
                   rest from fresh postures: 99.9-100 % of the targets of 14 real arms. They
                   cost only on hard targets (and on unreachable ones, which try them all)
  budget 300       evaluations per gesture (set with the adaptive integrator, where one that
                   reaches its target needed 95-440 at the 99th percentile and one caught
                   at a limit 10^4-10^6 on rejected steps): past 300, a start near the
                   target is the cheaper bet";

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum ModeArg {
    Pose,
    Position,
}

#[derive(clap::Args)]
#[command(mut_args(robot_arg::help(
    "base",
    "Base link of the chain [default: the robot's root link]; targets are in its frame"
)))]
// Exactly one source of targets: a missing one names both.
#[command(group(clap::ArgGroup::new("target_source").args(["targets", "random"]).required(true).multiple(false)))]
pub struct Args {
    #[command(flatten)]
    chain: ChainArgs,
    /// JSON file of targets: [{"position": [x, y, z], "rotation": [[…], […], […]]}, …].
    #[arg(long, value_name = "FILE")]
    targets: Option<PathBuf>,
    /// Instead of --targets: N random reachable targets (the tip pose at postures drawn
    /// uniformly inside the joint limits); N ≥ 1.
    #[arg(long, value_name = "N")]
    random: Option<usize>,
    /// Seed of --random [default: 1].
    // Checked in `run`: clap's `requires = "random"` lets `--targets F --seed 2` through.
    #[arg(long)]
    seed: Option<u64>,
    /// pose: position and orientation; position: position only.
    #[arg(long, value_enum, default_value = "pose")]
    mode: ModeArg,
    /// Start posture: mid (middle of every range), zero, or joint values comma-separated in
    /// radians (m for prismatic joints; --start-deg for degrees).
    #[arg(long, default_value = "mid", value_name = "mid|zero|V1,V2,…", value_parser = POSTURE, allow_hyphen_values = true)]
    start: Start,
    /// Start posture in degrees (m for prismatic joints), comma-separated, base to tip.
    #[arg(long, value_name = "D1,D2,…", value_delimiter = ',', value_parser = FINITE, allow_hyphen_values = true, conflicts_with = "start")]
    start_deg: Option<Vec<f64>>,
    /// Worker threads [default: one per core]; 1 runs the targets one after the other.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    #[arg(long, allow_hyphen_values = true, value_name = "T", help = format!("Gate duration T (s) [default: {}]", defaults().duration))]
    duration: Option<f64>,
    // `--tolerance` was this option's name: kept, hidden, so that scripts keep running.
    #[arg(long, allow_hyphen_values = true, value_name = "TOL", alias = "tolerance", help = integrator_tolerance_help())]
    integrator_tolerance: Option<f64>,
    #[arg(long, allow_hyphen_values = true, value_name = "M", help = format!(
        "A target is reached when the tip is this close to it (m) [default: {:e}]",
        defaults().position_tolerance
    ))]
    position_tolerance: Option<f64>,
    #[arg(long, allow_hyphen_values = true, value_name = "RAD", help = format!(
        "…and, in pose mode, when its orientation error is at most this (rad) [default: {:e}]",
        defaults().orientation_tolerance
    ))]
    orientation_tolerance: Option<f64>,
    #[arg(long, value_name = "N", help = format!(
        "Gestures tried per target [default: {}]; 1: only the gesture from the start",
        defaults().attempts
    ))]
    attempts: Option<usize>,
    #[arg(long, value_name = "N", help = format!(
        "Derivative evaluations one gesture may spend before it is abandoned [default: {}]; 0: no limit",
        defaults().evaluation_budget.map_or("none".to_owned(), |n| n.to_string())
    ))]
    budget: Option<usize>,
    #[arg(long, value_name = "K1,K2,K3,K4,KROM,GAMMA", allow_hyphen_values = true, value_delimiter = ',', value_parser = FINITE, help = {
        let g = defaults().gains;
        format!("Gains K1,K2,K3,K4,K_RoM,γ [default: {},{},{},{},{},{}]", g.k1, g.k2, g.k3, g.k4, g.k_rom, g.gamma)
    })]
    gains: Option<Vec<f64>>,
    /// Print JSON: {"results": [{"target": {"position", "rotation" (pose mode)}, "reached", "q",
    /// "position_error_m", "orientation_error_rad" (null in position mode), "within_limits",
    /// "micros", "evaluations", "attempts"}…], "success_rate", "median_micros", "p95_micros",
    /// "wall_micros", "warnings"}. A target whose gesture failed has "reached": false, nulls and
    /// an "error" message.
    #[arg(long)]
    json: bool,
}

/// The library's defaults, which the help shows and an option left out keeps.
fn defaults() -> ReachOptions {
    ReachOptions::default()
}

fn integrator_tolerance_help() -> String {
    let default = match defaults().integrator {
        Integrator::Adaptive { tolerance } => format!(" [default: {tolerance:e}]"),
        Integrator::Settle => " [default: none, the settling integrator]".to_owned(),
        Integrator::Euler { .. } => String::new(),
    };
    format!(
        "Run each gesture with the adaptive integrator at this error tolerance (rad, mixed \
         absolute and relative): how accurately the path is followed, not how close the tip must \
         come, which --position-tolerance and --orientation-tolerance set{default}"
    )
}

/// `--gains`: the six gains.
fn gains(values: &[f64]) -> Result<Gains, CliError> {
    match *values {
        [k1, k2, k3, k4, k_rom, gamma] => Ok(Gains { k1, k2, k3, k4, k_rom, gamma }),
        _ => Err(CliError::Message(format!("--gains: expected 6 values K1,K2,K3,K4,K_RoM,γ, got {}", values.len()))),
    }
}

/// A JSON number array of length `n` at `path`.
fn numbers(value: &Value, n: usize, path: &str) -> Result<Vec<f64>, CliError> {
    let list = value.as_array().filter(|a| a.len() == n);
    let list = list.ok_or_else(|| CliError::Message(format!("{path}: expected a list of {n} numbers")))?;
    list.iter()
        .enumerate()
        .map(|(i, v)| v.as_f64().ok_or_else(|| CliError::Message(format!("{path}[{i}]: expected a number, got {v}"))))
        .collect()
}

/// Parses a targets file (JSON); every message names the element, e.g. `targets[3].rotation`.
pub fn parse_targets(text: &str, mode: Mode) -> Result<Vec<Target>, CliError> {
    let json: Value =
        serde_json::from_str(text).map_err(|e| CliError::Message(format!("targets: invalid JSON: {e}")))?;
    let list =
        json.as_array().ok_or_else(|| CliError::Message("targets: expected a JSON list of targets".to_owned()))?;
    list.iter()
        .enumerate()
        .map(|(i, item)| {
            let at = format!("targets[{i}]");
            let object = item.as_object().ok_or_else(|| {
                CliError::Message(format!(
                    "{at}: expected an object {{\"position\": [x, y, z], \"rotation\": [[…], […], […]]}}"
                ))
            })?;
            if let Some(key) = object.keys().find(|k| *k != "position" && *k != "rotation") {
                return Err(CliError::Message(format!("{at}: unknown key `{key}` (known: position, rotation)")));
            }
            let position =
                object.get("position").ok_or_else(|| CliError::Message(format!("{at}: missing \"position\"")))?;
            let p = numbers(position, 3, &format!("{at}.position"))?;
            let rotation = match object.get("rotation") {
                None if mode == Mode::Pose => {
                    return Err(CliError::Message(format!(
                        "{at}: pose mode needs a \"rotation\" (or use --mode position)"
                    )));
                }
                None => None,
                Some(r) => {
                    let rows = r.as_array().filter(|a| a.len() == 3);
                    let rows =
                        rows.ok_or_else(|| CliError::Message(format!("{at}.rotation: expected 3 rows of 3 numbers")))?;
                    let mut m = Matrix3::zeros();
                    for (row, value) in rows.iter().enumerate() {
                        let v = numbers(value, 3, &format!("{at}.rotation[{row}]"))?;
                        for (col, x) in v.into_iter().enumerate() {
                            m[(row, col)] = x;
                        }
                    }
                    Some(m)
                }
            };
            Target::new(Vector3::new(p[0], p[1], p[2]), rotation)
                .map_err(|e| CliError::Message(format!("{at}.{}: {e}", e.field())))
        })
        .collect()
}

/// A target as the JSON output gives it back, so that each result can be matched to its
/// target (random ones are known only from here).
#[derive(Serialize)]
struct JsonTarget {
    position: [f64; 3],
    /// Row-major, as in a targets file; only in pose mode (position mode ignores it).
    #[serde(skip_serializing_if = "Option::is_none")]
    rotation: Option<[[f64; 3]; 3]>,
}

impl JsonTarget {
    fn new(target: &Target, mode: Mode) -> Self {
        let p = target.target_position();
        let rotation = target.target_rotation().filter(|_| mode == Mode::Pose).map(|r| {
            let m = r.matrix();
            [0, 1, 2].map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]])
        });
        Self { position: [p.x, p.y, p.z], rotation }
    }
}

#[derive(Serialize)]
struct JsonResult<'a> {
    target: JsonTarget,
    reached: bool,
    q: Option<&'a [f64]>,
    position_error_m: Option<f64>,
    orientation_error_rad: Option<f64>,
    within_limits: Option<bool>,
    micros: Option<f64>,
    evaluations: Option<usize>,
    attempts: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<String>,
}

impl<'a> JsonResult<'a> {
    fn new(result: &'a Result<ReachResult, ReachError>, target: JsonTarget) -> Self {
        match result {
            Ok(r) => Self {
                target,
                reached: r.reached,
                q: Some(&r.q),
                position_error_m: Some(r.position_error_m),
                orientation_error_rad: r.orientation_error_rad,
                within_limits: Some(r.within_limits),
                micros: Some(r.micros),
                evaluations: Some(r.evaluations),
                attempts: Some(r.attempts),
                error: None,
            },
            Err(e) => Self {
                target,
                reached: false,
                q: None,
                position_error_m: None,
                orientation_error_rad: None,
                within_limits: None,
                micros: None,
                evaluations: None,
                attempts: None,
                error: Some(e.to_string()),
            },
        }
    }
}

#[derive(Serialize)]
struct JsonOutput<'a> {
    results: Vec<JsonResult<'a>>,
    success_rate: f64,
    /// null when no reach ran (serde_json prints NaN as null anyway; say so explicitly).
    median_micros: Option<f64>,
    p95_micros: Option<f64>,
    wall_micros: f64,
    /// What loading the URDF warned about.
    warnings: Vec<robot_arg::JsonWarning<'a>>,
}

/// Per-target lines only for small batches: a thousand lines would bury the summary.
const MAX_TABLE_ROWS: usize = 20;

fn text(results: &[Result<ReachResult, ReachError>], summary: &Summary, wall_s: f64, threads: usize) -> String {
    let mut s = String::new();
    if results.len() <= MAX_TABLE_ROWS {
        let _ = writeln!(
            s,
            "{:>4}  {:<7}  {:>10}  {:>11}  {:<6}  {:>8}  {:>5}  {:>8}  q",
            "#", "reached", "pos err m", "ori err rad", "limits", "µs", "evals", "attempts"
        );
        for (i, r) in results.iter().enumerate() {
            match r {
                Ok(r) => {
                    let ori = r.orientation_error_rad.map_or("-".to_owned(), |e| format!("{e:.2e}"));
                    let q: Vec<String> = r.q.iter().map(|x| format!("{x:.4}")).collect();
                    let _ = writeln!(
                        s,
                        "{i:>4}  {:<7}  {:>10.2e}  {ori:>11}  {:<6}  {:>8.1}  {:>5}  {:>8}  {}",
                        if r.reached { "yes" } else { "no" },
                        r.position_error_m,
                        if r.within_limits { "inside" } else { "OUT" },
                        r.micros,
                        r.evaluations,
                        r.attempts,
                        q.join(" ")
                    );
                }
                Err(e) => {
                    let _ = writeln!(s, "{i:>4}  error: {e}");
                }
            }
        }
        s.push('\n');
    }
    let _ = writeln!(
        s,
        "reached: {}/{} ({:.1} %){}",
        summary.reached,
        summary.count,
        100.0 * summary.success_rate,
        if summary.errors > 0 { format!(", {} failed with an error", summary.errors) } else { String::new() }
    );
    if summary.median_micros.is_finite() {
        let evaluations = summary.median_evaluations;
        let _ = writeln!(
            s,
            "time per reach: median {:.1} µs, p95 {:.1} µs (median {evaluations} evaluation{})",
            summary.median_micros,
            summary.p95_micros,
            if evaluations == 1.0 { "" } else { "s" }
        );
    } else {
        // Every reach failed with an error: no time to summarise (not `median NaN µs`).
        let _ = writeln!(s, "time per reach: none measured");
    }
    let _ = writeln!(
        s,
        "wall time: {:.1} ms for {} on {}: {:.0} reaches/s",
        wall_s * 1e3,
        robot_arg::plural(summary.count, "target"),
        robot_arg::plural(threads, "thread"),
        summary.count as f64 / wall_s
    );
    s
}

/// The start posture, and what to warn about it: values outside their limits, degrees typed
/// as radians.
fn start(args: &Args, model: &pmp_chain::Model) -> Result<(Start, Vec<String>), CliError> {
    let variables: Vec<&pmp_chain::Variable> = model.variables().iter().collect();
    let (given, q) = match (&args.start_deg, &args.start) {
        (Some(deg), _) => {
            robot_arg::one_per_dof(model, "--start-deg", deg.len(), "value")?;
            (Given::degrees("--start-deg"), robot_arg::to_si(&variables, deg, Unit::Degrees))
        }
        (None, Start::Posture(q)) => {
            robot_arg::one_per_dof(model, "--start", q.len(), "value")?;
            (Given::radians("--start", "--start-deg"), q.clone())
        }
        (None, Start::Zero) => (Given::word("--start zero"), vec![0.0; model.dof()]),
        // The middle of every range is inside it.
        (None, Start::Mid) => return Ok((Start::Mid, Vec::new())),
    };
    let warnings = robot_arg::limit_warnings(&given, &variables, &q);
    let start = if args.start_deg.is_some() { Start::Posture(q) } else { args.start.clone() };
    Ok((start, warnings))
}

pub fn run(args: &Args) -> Result<(), CliError> {
    // Before loading anything: zero targets would print a summary of nothing (median NaN µs).
    if args.random == Some(0) {
        return Err(CliError::Message("--random 0: give at least 1 target".to_owned()));
    }
    if args.seed.is_some() && args.random.is_none() {
        return Err(CliError::Message("--seed is the seed of --random: a targets file has no use for it".to_owned()));
    }
    let RobotChain { model, warnings } = args.chain.load()?;
    let mode = match args.mode {
        ModeArg::Pose => Mode::Pose,
        ModeArg::Position => Mode::Position,
    };
    let (start, start_warnings) = start(args, &model)?;
    let mut options = ReachOptions { mode, start, ..ReachOptions::default() };
    if let Some(t) = args.duration {
        options.duration = t;
    }
    if let Some(tol) = args.integrator_tolerance {
        options.integrator = Integrator::Adaptive { tolerance: tol };
    }
    if let Some(tol) = args.position_tolerance {
        options.position_tolerance = tol;
    }
    if let Some(tol) = args.orientation_tolerance {
        options.orientation_tolerance = tol;
    }
    if let Some(n) = args.attempts {
        options.attempts = n;
    }
    if let Some(n) = args.budget {
        options.evaluation_budget = (n > 0).then_some(n);
    }
    if let Some(g) = &args.gains {
        options.gains = gains(g)?;
    }
    let reacher = Reacher::new(model, &args.chain.tip, options).map_err(CliError::from)?;
    let targets = match (&args.targets, args.random) {
        (_, Some(n)) => reacher.random_targets(n, args.seed.unwrap_or(1)).map_err(CliError::from)?,
        (Some(path), None) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| CliError::Message(format!("cannot read `{}`: {e}", path.display())))?;
            let targets =
                parse_targets(&text, mode).map_err(|e| CliError::Message(format!("`{}`: {e}", path.display())))?;
            if targets.is_empty() {
                return Err(CliError::Message(format!("`{}`: the list of targets is empty", path.display())));
            }
            targets
        }
        (None, None) => return Err(CliError::Message("give --targets or --random".to_owned())),
    };
    robot_arg::print_lines(&start_warnings);
    let threads = match args.threads {
        Some(0) => return Err(CliError::Message("--threads must be at least 1".to_owned())),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let bar = progress::bar(targets.len(), "reaching", args.json);
    let clock = Instant::now();
    let results = reacher.reach_on(&targets, threads, &|| bar.inc(1)).map_err(CliError::from)?;
    let wall_s = clock.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let summary = Summary::of(&results);
    if args.json {
        let finite = |x: f64| x.is_finite().then_some(x);
        let out = JsonOutput {
            results: results.iter().zip(&targets).map(|(r, t)| JsonResult::new(r, JsonTarget::new(t, mode))).collect(),
            success_rate: summary.success_rate,
            median_micros: finite(summary.median_micros),
            p95_micros: finite(summary.p95_micros),
            wall_micros: wall_s * 1e6,
            warnings: robot_arg::json_warnings(&warnings),
        };
        let json =
            serde_json::to_string_pretty(&out).map_err(|e| CliError::Message(format!("cannot write JSON: {e}")))?;
        emit(&(json + "\n"))
    } else {
        robot_arg::print_warnings(&args.chain.robot, &warnings);
        emit(&text(&results, &summary, wall_s, threads))
    }
}
