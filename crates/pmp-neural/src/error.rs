//! Typed errors of babbling, training, files and learned fields.

use pmp_chain::{ChainError, OptionError};
use pmp_field::FieldError;

/// Everything that can go wrong in pmp-neural.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NeuralError {
    #[error(transparent)]
    Chain(#[from] ChainError),
    #[error("no samples: {0}")]
    NoSamples(String),
    #[error("sample {index}: {what} is not finite")]
    NonFinite { index: usize, what: String },
    #[error(transparent)]
    Option(#[from] OptionError),
    #[error("hidden layers {0:?}: need at least one, each with at least one unit")]
    HiddenLayers(Vec<usize>),
    #[error("{got} babbling ranges for {joints} joints")]
    RangeCount { got: usize, joints: usize },
    #[error("babbling range [{lo}, {hi}] is not an interval")]
    BadRange { lo: f64, hi: f64 },
    #[error("training diverged at epoch {epoch}: try a smaller learning rate")]
    Diverged { epoch: usize },
    #[error("field setup: {0}")]
    Field(#[from] FieldError),
    #[error("recorded data, line {line}: {reason}")]
    BadData { line: usize, reason: String },
    #[error("network file `{path}`: {reason}")]
    BadFile { path: String, reason: String },
    /// A network file that could not be written (it names the file and the failed step).
    #[error(transparent)]
    Write(#[from] pmp_io::WriteError),
    #[error("the network has {inputs} inputs but the body has {dof} degrees of freedom")]
    DofMismatch { inputs: usize, dof: usize },
    #[error("the network was trained on joints {network:?} but the body's are {body:?}")]
    JointMismatch { network: Vec<String>, body: Vec<String> },
    #[error("a {expected} field needs a network that outputs a {expected}, this one outputs a {got}")]
    OutputMismatch { expected: &'static str, got: &'static str },
}
