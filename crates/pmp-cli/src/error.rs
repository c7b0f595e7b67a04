//! The CLI's error: a message for the user (the library errors already name the element).

use std::fmt;

/// An error to print before exiting with a non-zero status.
#[derive(Debug)]
pub struct CliError(pub String);

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for CliError {}

impl From<pmp_urdf::UrdfError> for CliError {
    fn from(e: pmp_urdf::UrdfError) -> Self {
        Self(e.to_string())
    }
}

impl From<pmp_chain::ChainError> for CliError {
    fn from(e: pmp_chain::ChainError) -> Self {
        Self(e.to_string())
    }
}

impl From<pmp_neural::NeuralError> for CliError {
    fn from(e: pmp_neural::NeuralError) -> Self {
        Self(e.to_string())
    }
}

impl From<pmp_scenario::ScenarioError> for CliError {
    fn from(e: pmp_scenario::ScenarioError) -> Self {
        Self(e.to_string())
    }
}
