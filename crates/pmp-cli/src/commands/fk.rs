//! `pmp fk ROBOT --base B --tip T (--q v1,v2,…|zero|mid | --q-deg v1,v2,… | --q-file F.json)
//! [--json]`.
//!
//! Prints, for each configuration, the tip's position and rotation relative to the base link
//! and the 6×n Jacobian of the tip point in the base link's axes (linear rows first), with one
//! column per joint of the chain, base to tip (mimic joints folded into their masters; joints
//! off the chain held at 0). The text is rounded to 6 decimals (µm, µrad), for reading; the
//! JSON has every number in full, as shortest round-trip decimals (serde_json), so it is the
//! library's result to the last digit. What loading the URDF warned about goes to stderr, or
//! into the JSON's `warnings` list; joint values outside their limits are warned about on
//! stderr, and computed all the same.

use std::fmt::Write;
use std::path::PathBuf;

use pmp_chain::{Data, FrameId, Model, Variable};
use pmp_reach::Start;
use serde::Serialize;

use pmp_urdf::{RobotChain, RobotSource};

use crate::CliError;
use crate::lists::{FINITE, POSTURE};
use crate::output::emit;
use crate::robot_arg::{self, ChainArgs, Given, Unit};

#[derive(clap::Args)]
// Exactly one of the three: a missing one names them all.
#[command(group(clap::ArgGroup::new("configuration").args(["q", "q_deg", "q_file"]).required(true).multiple(false)))]
pub struct Args {
    #[command(flatten)]
    chain: ChainArgs,
    /// One configuration: joint values base to tip, comma-separated, in radians (m for
    /// prismatic joints; --q-deg for degrees), or `zero`, or `mid` (the middle of every range).
    #[arg(long, value_name = "V1,V2,…|zero|mid", value_parser = POSTURE, allow_hyphen_values = true)]
    q: Option<Start>,
    /// One configuration in degrees (m for prismatic joints), comma-separated, base to tip.
    #[arg(long, value_name = "D1,D2,…", value_delimiter = ',', value_parser = FINITE, allow_hyphen_values = true)]
    q_deg: Option<Vec<f64>>,
    /// A JSON file holding a list of configurations in radians (m for prismatic joints), e.g.
    /// [[0, 0.1], [0.2, 0.3]].
    #[arg(long, value_name = "FILE")]
    q_file: Option<PathBuf>,
    /// Print JSON, every number in full (the text rounds to 6 decimals): {"joints": […],
    /// "results": [{"q" (rad, m), "position" (m), "rotation", "jacobian"}…], "warnings"}.
    #[arg(long)]
    json: bool,
}

/// The chain to evaluate: a model whose base is the chain's base, its tip frame and, for each
/// chain joint, the model variable it drives.
struct Chain {
    model: Model,
    warnings: Vec<pmp_urdf::Warning>,
    tip: FrameId,
    columns: Vec<usize>,
    joints: Vec<String>,
}

/// The chain of `ROBOT` from `--base` to `--tip`, with its columns: every variable of a URDF
/// chain (selected from base to tip), the variables that move the tip of a built-in model.
fn chain(args: &ChainArgs) -> Result<Chain, CliError> {
    let loaded = robot_arg::load(&args.robot)?;
    let whole = matches!(loaded, RobotSource::Urdf(_));
    let RobotChain { model, warnings } = loaded.chain(args.base.as_deref(), &args.tip)?;
    let tip = args.tip_frame(&model)?;
    let columns = if whole { (0..model.dof()).collect() } else { model.variables_moving(tip) };
    let joints = columns.iter().map(|&c| model.variables()[c].name.clone()).collect();
    Ok(Chain { model, warnings, tip, columns, joints })
}

fn read_q_file(path: &PathBuf) -> Result<Vec<Vec<f64>>, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::Message(format!("cannot read `{}`: {e}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| {
        CliError::Message(format!(
            "`{}`: expected a JSON list of configurations (lists of numbers): {e}",
            path.display()
        ))
    })
}

#[derive(Serialize)]
struct Output<'a> {
    joints: &'a [String],
    results: Vec<Evaluation>,
    /// What loading the URDF warned about (dropped visual data, ignored mimics, …).
    warnings: Vec<robot_arg::JsonWarning<'a>>,
}

#[derive(Serialize)]
struct Evaluation {
    q: Vec<f64>,
    position: [f64; 3],
    rotation: [[f64; 3]; 3],
    jacobian: Vec<Vec<f64>>,
}

fn evaluate(chain: &Chain, data: &mut Data, q_chain: &[f64], index: usize) -> Result<Evaluation, CliError> {
    if q_chain.len() != chain.columns.len() {
        return Err(CliError::Message(format!(
            "configuration {index} has {} but the chain has {} ({})",
            robot_arg::plural(q_chain.len(), "value"),
            robot_arg::plural(chain.columns.len(), "joint"),
            chain.joints.join(", ")
        )));
    }
    let mut q = vec![0.0; chain.model.dof()];
    for (&c, &v) in chain.columns.iter().zip(q_chain) {
        q[c] = v;
    }
    data.update(&chain.model, &q)?;
    let pose = data.frame_pose(chain.tip);
    let p = pose.translation.vector;
    let r = pose.rotation.matrix();
    let j = data.jacobian(&chain.model, chain.tip, &p.into());
    let e = Evaluation {
        q: q_chain.to_vec(),
        position: [p.x, p.y, p.z],
        rotation: [0, 1, 2].map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]),
        jacobian: (0..6).map(|row| chain.columns.iter().map(|&c| j[(row, c)]).collect()).collect(),
    };
    // Huge inputs can overflow; JSON would silently print null for them.
    let finite =
        e.position.iter().chain(e.rotation.iter().flatten()).chain(e.jacobian.iter().flatten()).all(|x| x.is_finite());
    if finite {
        Ok(e)
    } else {
        Err(CliError::Message(format!("configuration {index}: the result overflows (not finite)")))
    }
}

/// A large --q-file warns about its first few configurations outside the limits, then counts
/// the others: a thousand warnings would bury the result.
const WARNED_CONFIGURATIONS_AT_MOST: usize = 5;

/// Decimals of the text output: µm for positions, 1e-6 for rotations and Jacobians.
const DECIMALS: usize = 6;

/// `x` rounded to [`DECIMALS`], right-aligned for columns; what rounds to zero prints as `0`
/// (never `-0.000000`, nor the `-9.8e-12` of rounding noise).
fn fixed(x: f64) -> String {
    let half_ulp = 0.5 * 10f64.powi(-(DECIMALS as i32));
    if x.abs() < half_ulp {
        format!("{:>w$}", "0", w = DECIMALS + 4)
    } else {
        format!("{x:>w$.DECIMALS$}", w = DECIMALS + 4)
    }
}

fn join(values: &[f64]) -> String {
    values.iter().map(|&v| fixed(v)).collect::<Vec<_>>().join(" ")
}

fn text(out: &Output<'_>) -> String {
    let mut s = format!("joints: {}\n", out.joints.join(" "));
    for e in &out.results {
        let _ = writeln!(s, "\nq (rad, m): {}", join(&e.q));
        let _ = writeln!(s, "position (m): {}", join(&e.position));
        let _ = writeln!(s, "rotation:");
        for row in &e.rotation {
            let _ = writeln!(s, "  {}", join(row));
        }
        let _ = writeln!(s, "jacobian (rows vx vy vz wx wy wz, per unit of each joint):");
        for row in &e.jacobian {
            let _ = writeln!(s, "  {}", join(row));
        }
    }
    s
}

/// The configurations to evaluate (rad, m), each with where it came from, as a warning about
/// its limits names it.
fn configurations(args: &Args, chain: &Chain, variables: &[&Variable]) -> Result<Vec<(Given, Vec<f64>)>, CliError> {
    Ok(match (&args.q, &args.q_deg, &args.q_file) {
        (Some(Start::Posture(q)), _, _) => vec![(Given::radians("--q", "--q-deg"), q.clone())],
        (Some(Start::Zero), _, _) => vec![(Given::word("--q zero"), vec![0.0; variables.len()])],
        (Some(Start::Mid), _, _) => {
            let mid = chain.model.mid_configuration();
            vec![(Given::word("--q mid"), chain.columns.iter().map(|&c| mid[c]).collect())]
        }
        (None, Some(deg), _) => vec![(Given::degrees("--q-deg"), robot_arg::to_si(variables, deg, Unit::Degrees))],
        (None, None, Some(path)) => read_q_file(path)?
            .into_iter()
            .enumerate()
            .map(|(i, q)| (Given::radians(format!("--q-file[{i}]"), "radians in the file (or --q-deg)"), q))
            .collect(),
        (None, None, None) => return Err(CliError::Message("give --q, --q-deg or --q-file".to_owned())),
    })
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let chain = chain(&args.chain)?;
    let variables: Vec<&Variable> = chain.columns.iter().map(|&c| &chain.model.variables()[c]).collect();
    let given = configurations(args, &chain, &variables)?;
    let mut configurations = Vec::with_capacity(given.len());
    let mut warned = 0;
    for (g, q) in given {
        // A wrong length is an error in `evaluate`; only whole configurations are checked here.
        let lines = if q.len() == variables.len() { robot_arg::limit_warnings(&g, &variables, &q) } else { Vec::new() };
        if !lines.is_empty() {
            warned += 1;
            if warned <= WARNED_CONFIGURATIONS_AT_MOST {
                robot_arg::print_lines(&lines);
            }
        }
        configurations.push(q);
    }
    if warned > WARNED_CONFIGURATIONS_AT_MOST {
        let more = warned - WARNED_CONFIGURATIONS_AT_MOST;
        let more = robot_arg::count(more, "configuration has", "configurations have");
        robot_arg::print_lines(&[format!("--q-file: {more} values outside their limits too")]);
    }
    let mut data = Data::new(&chain.model);
    let results = configurations
        .iter()
        .enumerate()
        .map(|(i, q)| evaluate(&chain, &mut data, q, i))
        .collect::<Result<Vec<_>, _>>()?;
    let out = Output { joints: &chain.joints, results, warnings: robot_arg::json_warnings(&chain.warnings) };
    if args.json {
        let json =
            serde_json::to_string_pretty(&out).map_err(|e| CliError::Message(format!("cannot write JSON: {e}")))?;
        emit(&(json + "\n"))
    } else {
        robot_arg::print_warnings(&args.chain.robot, &chain.warnings);
        emit(&text(&out))
    }
}
