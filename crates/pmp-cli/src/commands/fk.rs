//! `pmp fk ROBOT --base B --tip T (--q v1,v2,… | --q-file F.json) [--json]`.
//!
//! Prints, for each configuration, the tip's position and rotation relative to the base link
//! and the 6×n Jacobian of the tip point in the base link's axes (linear rows first), with one
//! column per joint of the chain, base to tip (mimic joints folded into their masters; joints
//! off the chain held at 0). Numbers are printed in full, as shortest round-trip decimals (Rust's
//! `{:?}`, which switches to exponent notation for tiny and huge values; serde_json in JSON), so
//! the output is the library's result to the last digit. What loading the URDF warned about goes
//! to stderr, or into the JSON's `warnings` list.

use std::fmt::Write;
use std::path::PathBuf;

use pmp_chain::{Data, FrameId, Model};
use serde::Serialize;

use pmp_urdf::{RobotChain, RobotSource};

use crate::CliError;
use crate::lists::FINITE;
use crate::output::emit;
use crate::robot_arg::{self, ChainArgs};

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    chain: ChainArgs,
    /// One configuration: comma-separated joint values, base to tip (rad, m).
    #[arg(
        long,
        value_name = "V1,V2,…",
        value_delimiter = ',',
        value_parser = FINITE,
        allow_hyphen_values = true,
        required_unless_present = "q_file"
    )]
    q: Option<Vec<f64>>,
    /// A JSON file holding a list of configurations, e.g. [[0, 0.1], [0.2, 0.3]].
    #[arg(long, value_name = "FILE", conflicts_with = "q")]
    q_file: Option<PathBuf>,
    /// Print JSON: {"joints": […], "results": [{"q", "position", "rotation", "jacobian"}…]}.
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
    let tip = model.frame_id(&args.tip)?;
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
            "configuration {index} has {} values but the chain has {} joints ({})",
            q_chain.len(),
            chain.columns.len(),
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

fn join(values: &[f64]) -> String {
    values.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(" ")
}

fn text(out: &Output<'_>) -> String {
    let mut s = format!("joints: {}\n", out.joints.join(" "));
    for e in &out.results {
        let _ = writeln!(s, "\nq: {}", join(&e.q));
        let _ = writeln!(s, "position: {}", join(&e.position));
        let _ = writeln!(s, "rotation:");
        for row in &e.rotation {
            let _ = writeln!(s, "  {}", join(row));
        }
        let _ = writeln!(s, "jacobian (rows vx vy vz wx wy wz):");
        for row in &e.jacobian {
            let _ = writeln!(s, "  {}", join(row));
        }
    }
    s
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let configurations = match (&args.q, &args.q_file) {
        (Some(q), _) => vec![q.clone()],
        (None, Some(path)) => read_q_file(path)?,
        (None, None) => return Err(CliError::Message("give --q or --q-file".to_owned())),
    };
    let chain = chain(&args.chain)?;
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
