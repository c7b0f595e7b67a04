//! `pmp intent ROBOT [--base B] --tip T --observed OBS.csv --candidates C.json
//! [--start q…|mid|zero | --start-deg d…]
//! [--noise SIGMA] [--stream] [--plot FILE.png] [--json]`.
//!
//! Intention reading (pmp-intent): the observer's own covert gesture toward each candidate goal,
//! scored against the observed part of a partner's reach; posterior, log-likelihoods, fitted
//! duration and onset per candidate, and the best.

use std::fmt::Write;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use pmp_chain::{Model, Variable};
use pmp_intent::{IntentOptions, Observation, Observer, Ranking, parse_candidates};
use pmp_reach::Start;
use serde::Serialize;

use pmp_urdf::RobotChain;
use pmp_viz::{Color, Figure, GREY, PALETTE, Panel, Series};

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
onset). At least 5 samples. Candidates file: a JSON list of [x, y, z] (metres, base frame), at
least two, distinct.

--stream feeds the samples one at a time, as a control loop would (pmp_intent::Stream: the
covert gestures once, then a refit per sample), and prints the posterior after every sample
from the 5th on. --plot FILE.png draws the posterior of each candidate over time beside the
observed path and the candidates.";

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
    /// Feed the samples one at a time and print the posterior after each (from the 5th on):
    /// `t_s p0 p1 … best µs`; with --json one object per line {"t_s", "posterior", "best",
    /// "micros"}.
    #[arg(long)]
    stream: bool,
    /// Also draw the posterior of each candidate over time, the observed path and the
    /// candidates, to FILE.png.
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
    /// Print one JSON object: {"posterior", "best", "log_likelihood", "duration_s", "micros",
    /// "onset_s", "peak_log_likelihood", "straight_share", "start"}.
    #[arg(long)]
    json: bool,
}

/// The posterior after each sample of a stream (from the 5th on): (t, ranking).
type Trace = Vec<(f64, Ranking)>;

/// Feeds `observed` to a stream sample by sample.
fn trace(
    observer: &Observer,
    observed: &Observation,
    candidates: &[Vector3<f64>],
    start: Option<&[f64]>,
) -> Result<Trace, CliError> {
    let mut stream = observer.stream(candidates, start).map_err(CliError::from)?;
    let mut out = Vec::new();
    for (t, x) in observed.times().iter().zip(observed.positions()) {
        if let Some(r) = stream.push(*t, *x).map_err(CliError::from)? {
            out.push((*t, r.clone()));
        }
    }
    Ok(out)
}

fn stream_text(trace: &Trace, json: bool) -> Result<String, CliError> {
    let mut out = String::new();
    if json {
        for (t, r) in trace {
            let line = serde_json::json!({"t_s": t, "posterior": r.posterior, "best": r.best, "micros": r.micros});
            let _ = writeln!(out, "{line}");
        }
        return Ok(out);
    }
    let k = trace.first().map_or(0, |(_, r)| r.posterior.len());
    let heads: Vec<String> = (0..k).map(|i| format!("{:>7}", format!("p{i}"))).collect();
    let _ = writeln!(out, "{:>8}  {}  best      µs", "t_s", heads.join(" "));
    for (t, r) in trace {
        let p: Vec<String> = r.posterior.iter().map(|p| format!("{p:>7.4}")).collect();
        let _ = writeln!(out, "{t:>8.3}  {}  {:>4}  {:>6.0}", p.join(" "), r.best, r.micros);
    }
    Ok(out)
}

/// Candidate `k`'s colour, the same in both panels.
fn colour(k: usize) -> Color {
    PALETTE[k % PALETTE.len()]
}

/// The picture: each candidate's posterior over time, and the observed path with the candidates
/// in the plane of the two largest spreads of path and candidates together.
fn plot(path: &Path, trace: &Trace, observed: &Observation, candidates: &[Vector3<f64>]) -> Result<(), CliError> {
    let mut posterior = Panel::new("posterior of each candidate as the samples arrive")
        .x_label("t (s)")
        .y_label("posterior")
        .y_range(0.0, 1.0);
    for k in 0..candidates.len() {
        let points = trace.iter().map(|(t, r)| (*t, r.posterior[k])).collect();
        posterior = posterior.with(Series::line(&format!("candidate {k}"), points).color(colour(k)));
    }
    // The plane: the two world axes along which the points spread most.
    let points: Vec<Vector3<f64>> = observed.positions().iter().chain(candidates).copied().collect();
    let spread = |a: usize| {
        let (lo, hi) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p[a]), h.max(p[a])));
        hi - lo
    };
    let mut axes = [0usize, 1, 2];
    axes.sort_by(|&a, &b| spread(b).total_cmp(&spread(a)));
    let (u, v) = (axes[0].min(axes[1]), axes[0].max(axes[1]));
    let name = ["x (m)", "y (m)", "z (m)"];
    let mut scene = Panel::new("observed path and candidates").x_label(name[u]).y_label(name[v]).equal_aspect();
    let track = observed.positions().iter().map(|p| (p[u], p[v])).collect();
    scene = scene.with(Series::line("observed", track).color(GREY));
    for (k, c) in candidates.iter().enumerate() {
        scene = scene.with(Series::markers(&format!("candidate {k}"), vec![(c[u], c[v])]).color(colour(k)));
    }
    let png = Figure::new(2).title("intention reading").with(posterior).with(scene).png()?;
    pmp_io::write(path, png)?;
    Ok(())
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
    straight_share: &'a [f64],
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
    if args.stream || args.plot.is_some() {
        let trace = trace(&observer, &observed, &candidates, start.as_deref())?;
        if let Some(path) = &args.plot {
            plot(path, &trace, &observed, &candidates)?;
        }
        if args.stream {
            return emit(&stream_text(&trace, args.json)?);
        }
    }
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
            straight_share: &ranking.straight_share,
            start: &ranking.start,
        };
        let text = serde_json::to_string(&out).map_err(|e| CliError::Message(format!("JSON output: {e}")))?;
        return emit(&(text + "\n"));
    }
    emit(&table(&ranking))
}
