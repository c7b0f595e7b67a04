//! Typed errors of observations, candidates, observers and rankings.

use pmp_chain::{ChainError, OptionError};
use pmp_reach::ReachError;
use pmp_synergy::SynergyError;

/// Everything that can go wrong in pmp-intent. File errors name the line (1-based, the header
/// being line 1).
// The fields are what the messages print; each variant's doc says what it means.
#[allow(missing_docs)]
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntentError {
    /// The observation has no header or no samples at all.
    #[error("observation: empty (expected a header `t_s,x,y,z` and one sample per line)")]
    Empty,
    /// The first line is not the header `t_s,x,y,z`.
    #[error("observation, line {line}: expected the header `t_s,x,y,z`, found `{found}`")]
    Header { line: usize, found: String },
    /// A line does not have 4 comma-separated columns.
    #[error("observation, line {line}: expected 4 columns (t_s,x,y,z), found {found}")]
    Columns { line: usize, found: usize },
    /// A cell is not a number.
    #[error("observation, line {line}, column `{column}`: `{text}` is not a number")]
    NotANumber { line: usize, column: &'static str, text: String },
    /// A cell is NaN or infinite.
    #[error("observation, line {line}, column `{column}`: {value} is not finite")]
    NonFinite { line: usize, column: &'static str, value: f64 },
    /// Times must increase strictly from sample to sample.
    #[error("observation, line {line}: time {t} s does not increase (previous {previous} s)")]
    TimeNotIncreasing { line: usize, t: f64, previous: f64 },
    /// Fewer samples than a ranking needs.
    #[error("observation: {got} samples, at least {needed} are needed")]
    TooFewSamples { got: usize, needed: usize },
    /// The observation's times and positions differ in length.
    #[error("observation: {times} times but {positions} positions")]
    Lengths { times: usize, positions: usize },
    /// The candidates file is not a JSON list of [x, y, z].
    #[error("candidates: {0}")]
    Candidates(String),
    /// No candidate goal.
    #[error("no candidate goals")]
    NoCandidates,
    /// A single candidate: nothing to choose between.
    #[error("a single candidate goal: intention reading chooses between at least two")]
    OneCandidate,
    /// Two candidates within [`SAME_GOAL`](crate::SAME_GOAL) of each other.
    #[error("candidates {first} and {second} are {distance_m:.1e} m apart: the same goal twice (give each goal once)")]
    DuplicateCandidates { first: usize, second: usize, distance_m: f64 },
    /// A candidate goal has a NaN or infinite coordinate.
    #[error("candidate {index}: [{}, {}, {}] is not finite", .position[0], .position[1], .position[2])]
    NonFiniteCandidate { index: usize, position: [f64; 3] },
    /// The tip frame does not exist in the model.
    #[error("tip: {0}")]
    Tip(ChainError),
    /// The given start posture has the wrong length or a NaN or infinite value.
    #[error("start posture: {0}")]
    Start(#[source] ChainError),
    /// The observer's covert reach to where the observation starts failed.
    #[error("start posture: {0}")]
    StartReach(#[from] ReachError),
    /// The observer's hand cannot reach where the observation starts (within [`START_REACH`](crate::START_REACH)).
    #[error(
        "start posture: the observer's hand cannot reach the first observed position [{}, {}, {}] (closest {closest_m:.3} m)",
        .position[0], .position[1], .position[2]
    )]
    StartUnreachable { position: [f64; 3], closest_m: f64 },
    /// An option is out of its range.
    #[error(transparent)]
    Option(#[from] OptionError),
    /// The covert gesture toward a candidate failed.
    #[error("covert gesture toward candidate {candidate}: {source}")]
    Gesture { candidate: usize, source: SynergyError },
}
