//! A scenario body's `robot`: a URDF file or a built-in model (the `pmp` command line's
//! `ROBOT` arguments take the same forms).

use pmp_chain::Model;
use pmp_urdf::Robot;

use crate::ScenarioError;

/// What a robot name loads.
pub enum LoadedRobot {
    /// A URDF robot, with its joint descriptions.
    Urdf(Robot),
    /// A model built in code (pmp-chain), which exposes frames and variables only.
    Builtin(Model),
}

/// Loads `builtin:paper-arm`, `builtin:paper-arm-left` or a URDF file (any other name).
pub fn load_robot(name: &str) -> Result<LoadedRobot, ScenarioError> {
    match name.strip_prefix("builtin:") {
        Some("paper-arm") => Ok(LoadedRobot::Builtin(Model::paper_arm())),
        Some("paper-arm-left") => Ok(LoadedRobot::Builtin(Model::paper_arm_left())),
        Some(other) => Err(ScenarioError::UnknownBuiltin { name: other.to_owned() }),
        None => Ok(LoadedRobot::Urdf(Robot::from_file(name)?)),
    }
}
