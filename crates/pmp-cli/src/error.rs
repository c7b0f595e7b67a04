//! The CLI's error: a library's error kept whole until `main` prints it (the libraries' errors
//! already name the element), or a message about the command line itself.

use pmp_baseline::BaselineError;
use pmp_chain::ChainError;
use pmp_collide::CollideError;
use pmp_intent::IntentError;
use pmp_io::WriteError;
use pmp_neural::NeuralError;
use pmp_reach::ReachError;
use pmp_scenario::ScenarioError;
use pmp_urdf::UrdfError;
use pmp_viz::VizError;

/// An error to print before exiting with a non-zero status.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// What is wrong with the command line or its files, in the command's own words.
    #[error("{0}")]
    Message(String),
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    #[error(transparent)]
    Chain(#[from] ChainError),
    #[error(transparent)]
    Collide(#[from] CollideError),
    #[error(transparent)]
    Neural(#[from] NeuralError),
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    Reach(#[from] ReachError),
    #[error(transparent)]
    Intent(#[from] IntentError),
    #[error(transparent)]
    Baseline(#[from] BaselineError),
    #[error(transparent)]
    Viz(#[from] VizError),
    /// An output file that could not be written (the error names it and the failed step).
    #[error(transparent)]
    Write(#[from] WriteError),
}
