//! The temporaries this process has created and not yet renamed, so that an interrupt can
//! remove them before the process exits.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};

/// The live temporaries. One lock for the whole process: creating a temporary, renaming a
/// batch and [`interrupt`] exclude one another, so an interrupt never splits a batch.
static LIVE: Mutex<Live> = Mutex::new(Live { paths: Vec::new() });

#[derive(Debug)]
pub(crate) struct Live {
    paths: Vec<PathBuf>,
}

impl Live {
    pub(crate) fn add(&mut self, path: &Path) {
        self.paths.push(path.to_owned());
    }

    pub(crate) fn forget<'a>(&mut self, gone: impl IntoIterator<Item = &'a Path>) {
        for path in gone {
            if let Some(i) = self.paths.iter().position(|p| p == path) {
                self.paths.swap_remove(i);
            }
        }
    }
}

/// The registry, even after a panic elsewhere (its list stays meaningful: entries are pushed
/// and removed whole).
pub(crate) fn lock() -> MutexGuard<'static, Live> {
    LIVE.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Records a temporary that a writer is about to create.
pub(crate) fn register(path: &Path) {
    lock().add(path);
}

/// Holds back every write and rename of this process while it lives (see [`interrupt`]).
#[derive(Debug)]
#[must_use = "writes resume when the guard is dropped: hold it until the process exits"]
pub struct Interrupted {
    _live: MutexGuard<'static, Live>,
    removed: usize,
}

impl Interrupted {
    /// How many temporaries were removed.
    pub fn removed(&self) -> usize {
        self.removed
    }
}

/// Removes every temporary that this process has created and not renamed, and holds back all
/// later ones: no temporary is created and no batch renamed while the guard lives. A batch
/// being renamed finishes first, so the files of one batch land all or none.
///
/// For a signal handler that runs on its own thread (as `ctrlc`'s does) just before
/// `std::process::exit`. Writers on other threads wait on the lock until the process ends.
/// One window stays open: a [`write_with`](crate::write_with) writer (an encoder that opens the
/// file itself) may create its file between this removal and the exit.
pub fn interrupt() -> Interrupted {
    let mut live = lock();
    let removed = live.paths.len();
    for path in live.paths.drain(..) {
        let _ = std::fs::remove_file(path);
    }
    Interrupted { _live: live, removed }
}
