//! The `ROBOT` argument: a URDF file or a built-in model ([`pmp_urdf::RobotSource`], which
//! reads scenario bodies and Python's robots the same way), and [`ChainArgs`], the chain a
//! command works on (`ROBOT [--base B] --tip T`, flattened into fk, reach, learn and intent).

use pmp_chain::{FrameId, Model};
use pmp_urdf::{RobotChain, RobotSource, Warning};
use serde::Serialize;

use crate::CliError;

/// Help text for `ROBOT` arguments.
pub const ROBOT_HELP: &str = "URDF file, or builtin:paper-arm / builtin:paper-arm-left";

/// Loads `ROBOT`: `builtin:paper-arm`, `builtin:paper-arm-left` or a URDF path.
pub fn load(arg: &str) -> Result<RobotSource, CliError> {
    Ok(RobotSource::parse(arg)?)
}

/// `ROBOT [--base B] --tip T`. A command that says more about the base or the tip (its
/// frame, what it is) sets its own help with `#[command(mut_args(help("base", …)))]`.
#[derive(clap::Args)]
pub struct ChainArgs {
    /// The robot (its help: [`ROBOT_HELP`]).
    #[arg(help = ROBOT_HELP)]
    pub robot: String,
    /// Base link of the chain [default: the robot's root link].
    #[arg(long)]
    pub base: Option<String>,
    /// Tip link (or frame) of the chain.
    #[arg(long)]
    pub tip: String,
}

impl ChainArgs {
    /// Loads `ROBOT` and cuts out the chain from `--base` to `--tip` (see [`chain`]).
    pub fn load(&self) -> Result<RobotChain, CliError> {
        Ok(load(&self.robot)?.chain(self.base.as_deref(), &self.tip)?)
    }

    /// `--tip` as a frame of `model`; the error lists the frames there are.
    pub fn tip_frame(&self, model: &Model) -> Result<FrameId, CliError> {
        model.frame_id(&self.tip).map_err(|_| {
            let frames: Vec<&str> = model.frames().collect();
            CliError::Message(format!("unknown tip `{}` (frames: {})", self.tip, frames.join(", ")))
        })
    }
}

/// Sets the help of the argument `id` (e.g. `--base` of [`ChainArgs`]) for one command, in
/// place: the arguments keep their order in the usage line.
pub fn help(id: &'static str, text: &'static str) -> impl FnMut(clap::Arg) -> clap::Arg {
    move |arg| if arg.get_id() == id { arg.help(text) } else { arg }
}

/// Checks that `option` gives one of its `items` per degree of freedom of `model`; the error
/// names the chain's variables, e.g. `--start has 3 values but the chain has 7 degrees of
/// freedom (j1, …)`.
pub fn one_per_dof(model: &Model, option: &str, count: usize, items: &str) -> Result<(), CliError> {
    if count == model.dof() {
        return Ok(());
    }
    let names: Vec<&str> = model.variables().iter().map(|v| v.name.as_str()).collect();
    Err(CliError::Message(format!(
        "{option} has {count} {items} but the chain has {} degrees of freedom ({})",
        model.dof(),
        names.join(", ")
    )))
}

/// A load warning as the `--json` outputs carry it.
#[derive(Serialize)]
pub struct JsonWarning<'a> {
    element: &'a str,
    line: usize,
    message: &'a str,
}

/// `warnings` for a JSON output.
pub fn json_warnings(warnings: &[Warning]) -> Vec<JsonWarning<'_>> {
    warnings.iter().map(|w| JsonWarning { element: &w.element, line: w.line, message: &w.message }).collect()
}

/// Prints `warnings` on stderr, so that stdout stays the command's result.
pub fn print_warnings(source: &str, warnings: &[Warning]) {
    for w in warnings {
        eprintln!("pmp: warning: {source}: {w}");
    }
}
