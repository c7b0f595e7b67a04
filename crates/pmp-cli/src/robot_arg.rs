//! The `ROBOT` argument: a URDF file or a built-in model.

use pmp_chain::Model;
use pmp_urdf::Robot;

use crate::CliError;

/// Help text for `ROBOT` arguments.
pub const ROBOT_HELP: &str = "URDF file, or builtin:paper-arm / builtin:paper-arm-left";

/// What a `ROBOT` argument names.
pub enum Loaded {
    /// A URDF robot, with its joint descriptions.
    Urdf(Robot),
    /// A model built in code (pmp-chain), which exposes frames and variables only.
    Builtin(Model),
}

/// Loads `ROBOT`: `builtin:paper-arm`, `builtin:paper-arm-left` or a URDF path.
pub fn load(arg: &str) -> Result<Loaded, CliError> {
    match arg.strip_prefix("builtin:") {
        Some("paper-arm") => Ok(Loaded::Builtin(Model::paper_arm())),
        Some("paper-arm-left") => Ok(Loaded::Builtin(Model::paper_arm_left())),
        Some(other) => Err(CliError(format!(
            "unknown built-in robot `{other}` (known: builtin:paper-arm, builtin:paper-arm-left)"
        ))),
        None => Ok(Loaded::Urdf(Robot::from_file(arg)?)),
    }
}

/// The chain of `loaded` from `base` (default: the robot's root link) to `tip`, as a model
/// whose base is the chain's base. A built-in model has one base, its own: another is an error.
pub fn chain(loaded: Loaded, base: Option<&str>, tip: &str) -> Result<Model, CliError> {
    match loaded {
        Loaded::Urdf(robot) => {
            let base = base.unwrap_or(robot.root());
            Ok(robot.chain(base, tip)?.into_model())
        }
        Loaded::Builtin(model) => {
            let root = model.frames().next().unwrap_or_default().to_owned();
            if base.is_some_and(|b| b != root) {
                return Err(CliError(format!(
                    "a built-in model has only its own base `{root}` (use a URDF such as robots/paper_arm.urdf for other bases)"
                )));
            }
            Ok(model)
        }
    }
}
