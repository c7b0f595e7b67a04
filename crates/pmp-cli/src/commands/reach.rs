//! `pmp reach ROBOT --base B --tip T (--targets F.json | --random N [--seed S]) [--mode pose|position]
//! [--start mid|zero|v1,v2,…] [--threads N] [--duration T] [--tolerance TOL] [--gains …] [--json]`.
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
use crate::lists::{Element, FINITE, finite};
use crate::output::emit;
use crate::progress;
use crate::robot_arg::{self, ChainArgs};

/// The long help: what the command does and why its defaults are what they are.
pub const LONG_ABOUT: &str = "\
Reach a chain's tip to target poses by covert PMP gestures, one reach per target, in
parallel on all cores.

Each gesture starts from the start posture under one terminal gate Γ(0, T) with a position
field (K1, K2), a Rodrigues pose field (K3, K4; pose mode) and the range-of-motion barrier
(K_RoM, γ), and runs without records; it ends as soon as every task is within its tolerance
(only the final posture matters). The final posture is checked by forward kinematics:
a target is reached when the position error is ≤ 1e-4 m, the orientation error (pose mode)
≤ 1e-3 rad, and every joint is inside its limits. Targets are in the base link's frame.
A gesture that misses is followed (up to --attempts) by a corrective one from where it
ended (K2, K4 ×1000) if it ended inside the limits within 1 cm / 0.05 rad, else by one from
a new posture (the three library postures whose tips lie nearest the target, then fresh
ones); the output reports the best, with the evaluations and time of all.

Targets file: a JSON list of {\"position\": [x, y, z], \"rotation\": [[r00, r01, r02], [r10, …],
[r20, …]]} (metres; rotation row-major, orthonormal within 1e-6 with det +1; position mode
accepts targets without \"rotation\" and ignores it).

Defaults, tuned on 1000 random reachable targets of each robot in robots/ (success first,
then evaluations; Panda pose: 99.9 % reached, median 67 evaluations):
  K1 = K3 = 100    the targets arrive by σ ≈ 0.05: an almost pure gradient flow that settles
                   early (K1 = K3 = 1 takes 2x the evaluations for the same success)
  K2 = K4 = 500    the cheapest at full success: 2000 and 5000 cost 20 % and 40 % more for
                   ±1 target in 1000; the paper's 50 and 15 leave more to later attempts
  K_RoM = 1, γ = 500  a barrier only within range/500 of a limit, so that targets near a
                   limit are met to 1e-4 m (γ = 50: 40 % more evaluations, fewer reached)
  T = 1 s          a covert gesture integrates in the gate's progress σ, where the flow
                   dq/dσ = C·τ does not depend on T: T only labels time
  tolerance 3e-2   only the final posture matters, an equilibrium the L-stable steps reach
                   whatever the path's accuracy: 1e-2 costs 15 % more, 3e-3 45 %
  attempts 35      one gesture from mid reaches 80 % of Panda pose targets (the misses are
                   caught at joint limits or slow near the stretched elbow); the next three
                   start from the library postures whose tips lie nearest the target, the
                   rest from fresh postures: 99.9-100 % of the targets of 14 real arms. They
                   cost only on hard targets (and on unreachable ones, which try them all)
  budget 300       evaluations per gesture: one that reaches its target needs 95-440 at the
                   99th percentile, one caught at a limit can spend 10^4-10^6 on rejected
                   steps: past 300, a start near the target is the cheaper bet";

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
pub struct Args {
    #[command(flatten)]
    chain: ChainArgs,
    /// JSON file of targets: [{"position": [x, y, z], "rotation": [[…], […], […]]}, …].
    #[arg(long, value_name = "FILE", required_unless_present = "random", conflicts_with = "random")]
    targets: Option<PathBuf>,
    /// Instead of --targets: N random reachable targets (the tip pose at postures drawn
    /// uniformly inside the joint limits).
    #[arg(long, value_name = "N")]
    random: Option<usize>,
    /// Seed of --random.
    #[arg(long, default_value_t = 1, requires = "random")]
    seed: u64,
    /// pose: position and orientation; position: position only.
    #[arg(long, value_enum, default_value = "pose")]
    mode: ModeArg,
    /// Start posture: mid (middle of every range), zero, or comma-separated values (rad, m).
    #[arg(long, default_value = "mid", value_name = "mid|zero|V1,V2,…", value_parser = START, allow_hyphen_values = true)]
    start: Start,
    /// Worker threads [default: one per core]; 1 runs the targets one after the other.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Gate duration T (s) [default: 1].
    #[arg(long, value_name = "T")]
    duration: Option<f64>,
    /// Error tolerance of the adaptive integrator [default: see above].
    #[arg(long, value_name = "TOL")]
    tolerance: Option<f64>,
    /// Gestures tried per target [default: see above]; 1: only the gesture from the start.
    #[arg(long, value_name = "N")]
    attempts: Option<usize>,
    /// Derivative evaluations one gesture may spend before it is abandoned [default: see
    /// above]; 0: no limit.
    #[arg(long, value_name = "N")]
    budget: Option<usize>,
    /// Gains K1,K2,K3,K4,K_RoM,γ [default: see above].
    #[arg(long, value_name = "K1,K2,K3,K4,KROM,GAMMA", value_delimiter = ',', value_parser = FINITE)]
    gains: Option<Vec<f64>>,
    /// Print JSON: {"results": [{"reached", "q", "position_error_m", "orientation_error_rad"
    /// (null in position mode), "within_limits", "micros", "evaluations", "attempts"}…], "success_rate",
    /// "median_micros", "p95_micros", "wall_micros"}. A target whose gesture failed has
    /// "reached": false, nulls and an "error" message.
    #[arg(long)]
    json: bool,
}

/// `--start`: `mid`, `zero` or a posture, comma-separated (one value: its list is not split).
const START: Element<Start> = Element(|t| match t {
    "mid" => Ok(Start::Mid),
    "zero" => Ok(Start::Zero),
    list => list.split(',').map(|v| finite(v.trim())).collect::<Result<_, _>>().map(Start::Posture),
});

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

#[derive(Serialize)]
struct JsonResult<'a> {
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
    fn new(result: &'a Result<ReachResult, ReachError>) -> Self {
        match result {
            Ok(r) => Self {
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
    let _ = writeln!(
        s,
        "time per reach: median {:.1} µs, p95 {:.1} µs (median {} evaluations)",
        summary.median_micros, summary.p95_micros, summary.median_evaluations
    );
    let _ = writeln!(
        s,
        "wall time: {:.1} ms for {} targets on {threads} thread{}: {:.0} reaches/s",
        wall_s * 1e3,
        summary.count,
        if threads == 1 { "" } else { "s" },
        summary.count as f64 / wall_s
    );
    s
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let RobotChain { model, warnings } = args.chain.load()?;
    let mode = match args.mode {
        ModeArg::Pose => Mode::Pose,
        ModeArg::Position => Mode::Position,
    };
    if let Start::Posture(q) = &args.start {
        robot_arg::one_per_dof(&model, "--start", q.len(), "values")?;
    }
    let mut options = ReachOptions { mode, start: args.start.clone(), ..ReachOptions::default() };
    if let Some(t) = args.duration {
        options.duration = t;
    }
    if let Some(tol) = args.tolerance {
        options.integrator = Integrator::Adaptive { tolerance: tol };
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
        (_, Some(n)) => reacher.random_targets(n, args.seed).map_err(CliError::from)?,
        (Some(path), None) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| CliError::Message(format!("cannot read `{}`: {e}", path.display())))?;
            parse_targets(&text, mode).map_err(|e| CliError::Message(format!("`{}`: {e}", path.display())))?
        }
        (None, None) => return Err(CliError::Message("give --targets or --random".to_owned())),
    };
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
            results: results.iter().map(JsonResult::new).collect(),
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
