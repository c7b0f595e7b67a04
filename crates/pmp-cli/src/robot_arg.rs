//! The `ROBOT` argument: a URDF file or a built-in model (loaded by pmp-scenario, which reads
//! scenario bodies the same way), and [`ChainArgs`], the chain a command works on
//! (`ROBOT [--base B] --tip T`, flattened into fk, reach, learn and intent).

use pmp_chain::{FrameId, Model};
use pmp_urdf::Warning;
use serde::Serialize;

use crate::CliError;

/// Help text for `ROBOT` arguments.
pub const ROBOT_HELP: &str = "URDF file, or builtin:paper-arm / builtin:paper-arm-left";

/// What a `ROBOT` argument names (the forms of a scenario body's `robot`).
pub use pmp_scenario::LoadedRobot as Loaded;

/// Loads `ROBOT`: `builtin:paper-arm`, `builtin:paper-arm-left` or a URDF path.
pub fn load(arg: &str) -> Result<Loaded, CliError> {
    Ok(pmp_scenario::load_robot(arg)?)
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
    pub fn load(&self) -> Result<Chain, CliError> {
        chain(load(&self.robot)?, self.base.as_deref(), &self.tip)
    }

    /// `--tip` as a frame of `model`; the error lists the frames there are.
    pub fn tip_frame(&self, model: &Model) -> Result<FrameId, CliError> {
        model.frame_id(&self.tip).map_err(|_| {
            let frames: Vec<&str> = model.frames().collect();
            CliError(format!("unknown tip `{}` (frames: {})", self.tip, frames.join(", ")))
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
    Err(CliError(format!(
        "{option} has {count} {items} but the chain has {} degrees of freedom ({})",
        model.dof(),
        names.join(", ")
    )))
}

/// A chain cut out of a `ROBOT`, with what its file's loading warned about.
pub struct Chain {
    pub model: Model,
    pub warnings: Vec<Warning>,
}

/// The chain of `loaded` from `base` (default: the robot's root link) to `tip`, as a model
/// whose base is the chain's base. A built-in model has one base, its own: another is an error.
pub fn chain(loaded: Loaded, base: Option<&str>, tip: &str) -> Result<Chain, CliError> {
    match loaded {
        Loaded::Urdf(robot) => {
            let base = base.unwrap_or(robot.root());
            let chain = robot.chain(base, tip)?;
            let warnings = chain.warnings().to_vec();
            Ok(Chain { model: chain.into_model(), warnings })
        }
        Loaded::Builtin(model) => {
            let root = model.frames().next().unwrap_or_default().to_owned();
            if base.is_some_and(|b| b != root) {
                return Err(CliError(format!(
                    "a built-in model has only its own base `{root}` (use a URDF such as robots/paper_arm.urdf for other bases)"
                )));
            }
            Ok(Chain { model, warnings: Vec::new() })
        }
    }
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
