//! The error of a failed write: which file, at which step, and the OS's error.

use std::fmt;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The step of an atomic write that failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// Creating the temporary file beside the destination (a missing folder, no permission).
    Create,
    /// Writing the bytes (a full disk).
    Write,
    /// Flushing the temporary to the disk (or opening it to do so: a writer that wrote nothing).
    Sync,
    /// Renaming the temporary onto the destination (a destination that is a folder).
    Rename,
}

impl fmt::Display for Step {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Step::Create => "creating",
            Step::Write => "writing",
            Step::Sync => "flushing",
            Step::Rename => "renaming onto it",
        })
    }
}

/// A file that could not be written: the destination, the temporary and the step. When this
/// is returned the destination holds what it held before (or, after a failed rename in a
/// [`Batch`](crate::Batch), the earlier files of the batch are in place) and the temporary is
/// gone.
#[derive(Debug, Clone, thiserror::Error)]
#[error("cannot write `{}` ({step} its temporary `{}`): {source}", path.display(), temporary.display())]
pub struct WriteError {
    path: PathBuf,
    temporary: PathBuf,
    step: Step,
    /// Shared so that the error stays `Clone` (the errors of pmp-viz and pmp-neural are).
    #[source]
    source: Arc<io::Error>,
}

impl WriteError {
    pub(crate) fn new(path: &Path, temporary: &Path, step: Step, source: io::Error) -> Self {
        Self { path: path.to_owned(), temporary: temporary.to_owned(), step, source: Arc::new(source) }
    }

    /// The destination that was not written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The temporary (already removed).
    pub fn temporary(&self) -> &Path {
        &self.temporary
    }

    /// The step that failed.
    pub fn step(&self) -> Step {
        self.step
    }

    /// The operating system's error.
    pub fn io_error(&self) -> &io::Error {
        &self.source
    }
}

/// Equal when the same step failed on the same file for the same kind of reason (an
/// `io::Error` itself has no equality).
impl PartialEq for WriteError {
    fn eq(&self, other: &Self) -> bool {
        self.path == other.path
            && self.temporary == other.temporary
            && self.step == other.step
            && self.source.kind() == other.source.kind()
    }
}
