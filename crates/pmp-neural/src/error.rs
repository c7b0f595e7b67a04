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
    /// A network file that cannot be read or written (the I/O error).
    #[error("network file `{path}`: {reason}")]
    BadFile { path: String, reason: String },
    /// A network file that was read but is not a valid pmp network.
    #[error("network file `{path}`: {problem}")]
    NetworkFile { path: String, problem: FileProblem },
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

/// What is wrong with the contents of a network file ([`NeuralError::NetworkFile`]): every
/// check of [`Network::from_bytes`](crate::Network::from_bytes), one variant each.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FileProblem {
    #[error("not a safetensors file ({0})")]
    NotSafetensors(String),
    /// The metadata's `format` tag is missing (`None`) or another one.
    #[error("format tag {found:?}, expected `{expected}`: not a pmp network of this version")]
    Format { found: Option<String>, expected: &'static str },
    #[error("metadata `{key}`: {reason}")]
    Metadata { key: &'static str, reason: String },
    #[error("no tensor `{0}`")]
    MissingTensor(String),
    #[error("tensor `{name}` is {found}, architecture {architecture} needs F64 {expected:?}")]
    Shape { name: String, found: String, expected: Vec<usize>, architecture: String },
    #[error("tensor `{name}` entry {index} is {value}: not finite")]
    NotFinite { name: String, index: usize, value: f64 },
    #[error("tensors {0:?} are not part of the architecture")]
    ExtraTensors(Vec<String>),
    /// A normalisation scale that is not a positive normal number (zero, negative, subnormal):
    /// dividing by it would give infinities or mirror the inputs.
    #[error("`{name}` entry {index} is {value}: a scale must be positive and normal")]
    Scale { name: String, index: usize, value: f64 },
}
