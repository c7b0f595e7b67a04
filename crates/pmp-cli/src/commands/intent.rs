//! `pmp intent ROBOT [--base B] --tip T --observed OBS.csv --candidates C.json
//! [--start q…|mid|zero | --start-deg d…]
//! [--noise SIGMA] [--json]`.
//!
//! Intention reading (pmp-intent): the observer's own covert gesture toward each candidate goal,
//! scored against the observed part of a partner's reach; posterior, log-likelihoods, fitted
//! duration and onset per candidate, and the best.

use std::fmt::Write;
use std::path::{Path, PathBuf};

use pmp_chain::{Model, Variable};
use pmp_intent::{IntentOptions, Observation, Observer, Ranking, parse_candidates};
use pmp_reach::Start;
use serde::Serialize;

use pmp_urdf::RobotChain;

use crate::CliError;
use crate::lists::{FINITE, POSTURE};
use crate::output::emit;
use crate::robot_arg::{self, ChainArgs, Given, Unit};

/// The long help.
pub const LONG_ABOUT: &str = "\
Guess which candidate goal a partner is reaching for, from the first part of the reach.

The observer takes its own body (ROBOT, from --base to --tip) as the model of the partner's. It
puts its own hand at the first observed position (a covert reach from mid-range; or uses
--start), runs its own covert PMP gesture toward every candidate (paper gains K1 = 1, K2 = 50,
range of motion K_RoM = 1, γ = 50; one gesture with T = 1 s serves every duration, since the
gated flow is time-scale invariant), and scores each against the samples: Gaussian noise σ
(--noise) plus a model error of 5 % of the distance moved. The onset and the duration
(0.3–3 s) are fitted (reported) and marginalised (the posterior); the start position's
noise is marginalised too. Prior: uniform over the candidates.

Observed file: CSV with the header t_s,x,y,z and one sample per line (seconds; metres in the
base frame); times strictly increasing; the clock's origin is free (it need not be the
onset). At least 5 samples. Candidates file: a JSON list of [x, y, z] (metres, base frame).";

#[derive(clap::Args)]
#[command(mut_args(robot_arg::help(
    "base",
    "Base link of the chain [default: the robot's root link]; positions are in its frame"
)))]
#[command(mut_args(robot_arg::help("tip", "Tip link (or frame) of the chain: the observed hand")))]
pub struct Args {
    #[command(flatten)]
    chain: ChainArgs,
    /// CSV file of the observed hand: header t_s,x,y,z, one sample per line.
    #[arg(long, value_name = "OBS.csv")]
    observed: PathBuf,
    /// JSON file of candidate goals: [[x, y, z], …].
    #[arg(long, value_name = "C.json")]
    candidates: PathBuf,
    /// The partner's start posture: joint values comma-separated in radians (m for prismatic
    /// joints; --start-deg for degrees), or mid, or zero [default: inferred from the first
    /// observed position].
    #[arg(long, value_name = "V1,V2,…|mid|zero", value_parser = POSTURE, allow_hyphen_values = true)]
    start: Option<Start>,
    /// The partner's start posture in degrees (m for prismatic joints), comma-separated.
    #[arg(long, value_name = "D1,D2,…", value_delimiter = ',', value_parser = FINITE, allow_hyphen_values = true, conflicts_with = "start")]
    start_deg: Option<Vec<f64>>,
    /// σ of the observation noise per coordinate (m).
    #[arg(long, default_value_t = 0.002, value_name = "SIGMA", allow_hyphen_values = true)]
    noise: f64,
    /// Print one JSON object: {"posterior", "best", "log_likelihood", "duration_s", "micros",
    /// "onset_s", "peak_log_likelihood", "start"}.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct JsonOutput<'a> {
    posterior: &'a [f64],
    best: usize,
    log_likelihood: &'a [f64],
    duration_s: &'a [f64],
    micros: f64,
    onset_s: &'a [f64],
    peak_log_likelihood: &'a [f64],
    start: &'a [f64],
}

fn read(path: &Path) -> Result<String, CliError> {
    std::fs::read_to_string(path).map_err(|e| CliError::Message(format!("cannot read `{}`: {e}", path.display())))
}

fn table(r: &Ranking) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "candidate  posterior  log-likelihood  duration_s  onset_s");
    for k in 0..r.posterior.len() {
        let mark = if k == r.best { " *" } else { "" };
        let _ = writeln!(
            out,
            "{k:>9}  {:>9.4}  {:>14.2}  {:>10.3}  {:>7.3}{mark}",
            r.posterior[k], r.log_likelihood[k], r.duration_s[k], r.onset_s[k]
        );
    }
    let q: Vec<String> = r.start.iter().map(|x| format!("{x:.4}")).collect();
    let _ = writeln!(out, "best: candidate {} (posterior {:.4})", r.best, r.posterior[r.best]);
    let _ = writeln!(out, "start posture: [{}]", q.join(", "));
    let _ = writeln!(out, "ranked in {:.0} µs", r.micros);
    out
}

/// `--start` or `--start-deg` (rad, m), checked against the chain; warns on stderr about values
/// outside their limits.
fn start(args: &Args, model: &Model) -> Result<Option<Vec<f64>>, CliError> {
    let variables: Vec<&Variable> = model.variables().iter().collect();
    let (given, q) = match (&args.start_deg, &args.start) {
        (Some(deg), _) => {
            robot_arg::one_per_dof(model, "--start-deg", deg.len(), "value")?;
            (Given::degrees("--start-deg"), robot_arg::to_si(&variables, deg, Unit::Degrees))
        }
        (None, Some(Start::Posture(q))) => {
            robot_arg::one_per_dof(model, "--start", q.len(), "value")?;
            (Given::radians("--start", "--start-deg"), q.clone())
        }
        (None, Some(Start::Zero)) => (Given::word("--start zero"), vec![0.0; model.dof()]),
        (None, Some(Start::Mid)) => return Ok(Some(model.mid_configuration())),
        (None, None) => return Ok(None),
    };
    robot_arg::print_lines(&robot_arg::limit_warnings(&given, &variables, &q));
    Ok(Some(q))
}

pub fn run(args: &Args) -> Result<(), CliError> {
    if !(args.noise.is_finite() && args.noise > 0.0) {
        return Err(CliError::Message(format!("--noise {}: σ must be finite and positive", args.noise)));
    }
    let observed = Observation::from_csv(&read(&args.observed)?)
        .map_err(|e| CliError::Message(format!("`{}`: {e}", args.observed.display())))?;
    let candidates = parse_candidates(&read(&args.candidates)?)
        .map_err(|e| CliError::Message(format!("`{}`: {e}", args.candidates.display())))?;
    let RobotChain { model, warnings } = args.chain.load()?;
    robot_arg::print_warnings(&args.chain.robot, &warnings);
    let start = start(args, &model)?;
    let options = IntentOptions { noise: args.noise, ..IntentOptions::default() };
    let observer = Observer::new(model, &args.chain.tip, options).map_err(CliError::from)?;
    let ranking = observer.rank(&observed, &candidates, start.as_deref()).map_err(CliError::from)?;
    if args.json {
        let out = JsonOutput {
            posterior: &ranking.posterior,
            best: ranking.best,
            log_likelihood: &ranking.log_likelihood,
            duration_s: &ranking.duration_s,
            micros: ranking.micros,
            onset_s: &ranking.onset_s,
            peak_log_likelihood: &ranking.peak_log_likelihood,
            start: &ranking.start,
        };
        let text = serde_json::to_string(&out).map_err(|e| CliError::Message(format!("JSON output: {e}")))?;
        return emit(&(text + "\n"));
    }
    emit(&table(&ranking))
}
