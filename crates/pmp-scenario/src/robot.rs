//! A scenario body's `robot`: a URDF file or a built-in model, loaded by
//! [`pmp_urdf::RobotSource`] (the `pmp` command line's `ROBOT` arguments take the same forms).

use crate::ScenarioError;

/// What a robot name loads (pmp-urdf's [`RobotSource`](pmp_urdf::RobotSource)).
pub use pmp_urdf::RobotSource as LoadedRobot;

/// Loads `builtin:paper-arm`, `builtin:paper-arm-left` or a URDF file (any other name).
pub fn load_robot(name: &str) -> Result<LoadedRobot, ScenarioError> {
    Ok(LoadedRobot::parse(name)?)
}
