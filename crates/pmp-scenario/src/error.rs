//! The error of loading, building and running a scenario.
//!
//! Every message is the text `pmp run` prints after `pmp: error: `: users read it, and tests
//! compare it.

use std::path::PathBuf;

/// What went wrong with a scenario.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The scenario file could not be read.
    #[error("cannot read `{}`: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The TOML is malformed, or a key is unknown or of the wrong type: toml's message, which
    /// names the key and shows the line.
    #[error("{message}")]
    Parse {
        /// toml's message.
        message: String,
    },
    /// A key has a value the format does not accept (an unknown frame or gate, a non-finite
    /// number, a key of another kind of task…).
    #[error("{key}{}: {message}", line.map_or(String::new(), |l| format!(" (line {l})")))]
    Invalid {
        /// Where, as a path such as `tasks[1].frame` (or a section such as `bodies`).
        key: String,
        /// What is wrong with it.
        message: String,
        /// The key's line in the scenario's text, when it is written there.
        line: Option<usize>,
    },
    /// A robot could not be loaded: its URDF, or `builtin:NAME` naming no built-in model.
    #[error(transparent)]
    Urdf(#[from] pmp_urdf::UrdfError),
    /// The scene's collision checks could not be set up.
    #[error(transparent)]
    Collide(#[from] pmp_collide::CollideError),
    /// The simulation rejected the scene, or failed while running it.
    #[error(transparent)]
    Synergy(#[from] pmp_synergy::SynergyError),
    /// An error of the scenario file `file` (the message then starts with the file's name).
    #[error("{}: {source}", file.display())]
    InFile {
        /// The scenario file.
        file: PathBuf,
        /// The error.
        source: Box<ScenarioError>,
    },
}

impl ScenarioError {
    /// This error with the line of its key in `text` (when it is a keyed error whose key is
    /// written there).
    pub(crate) fn at_line(self, text: Option<&str>) -> Self {
        match (self, text) {
            (Self::Invalid { key, message, line: None }, Some(text)) => {
                let line = crate::lines::line_of(text, &key);
                Self::Invalid { key, message, line }
            }
            (e, _) => e,
        }
    }

    /// This error, named as one of the scenario file `file` (as `pmp run` reports it).
    pub fn in_file(self, file: impl Into<PathBuf>) -> Self {
        Self::InFile { file: file.into(), source: Box::new(self) }
    }
}

/// The error of the key `key`.
pub(crate) fn err(key: &str, message: impl std::fmt::Display) -> ScenarioError {
    ScenarioError::Invalid { key: key.to_owned(), message: message.to_string(), line: None }
}
