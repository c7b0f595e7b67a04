//! # pmp-io: output files that appear whole or not at all
//!
//! Every file pmp writes (report.json, record.csv, summary.json, trajectories, networks,
//! PNG figures, rerun recordings) goes through this crate:
//!
//! 1. the bytes go to a temporary file in the destination's own folder, named
//!    `<stem>.tmp-<pid>-<n>.<extension>` (the extension is kept: plotters and the image crate
//!    pick the encoder from it);
//! 2. the temporary is flushed to the disk (`fsync`);
//! 3. it is renamed onto the destination, which replaces an old file in one step;
//! 4. the folder is flushed too (on Unix), which makes the new name itself durable.
//!
//! Why the `fsync` before the rename: file systems with delayed allocation (ext4, xfs, btrfs)
//! may commit the rename to their journal before the data blocks. After a power loss the new
//! name would then point at an empty or partial file, the very truncated output this crate is
//! there to prevent. A rename in the same folder is atomic on POSIX file systems, and on NTFS
//! for a replace within one volume; that is why the temporary never lives in `/tmp`.
//!
//! A reader therefore sees the old file, or the new one complete, never a part. A process killed
//! at any instant (even by SIGKILL) leaves at most a temporary beside the destination.
//!
//! ## Files that land together
//! [`Batch`] stages several files, then renames them in the order they were staged, under one
//! lock. `pmp run` stages record.csv, gesture.png, the trajectory and gesture.rrd first and
//! report.json last: once report.json is the new one, every file it describes is new too, so a
//! reader never pairs a new report with an old record. (Two renames are not one atomic step:
//! between them, or after a kill there, the record can be newer than the report. A reader that
//! must rule that out reads report.json, then record.csv, then checks that report.json was not
//! replaced meanwhile, e.g. by its modification time.)
//!
//! ## Interrupts
//! [`interrupt`] removes every temporary this process has not yet renamed and holds back every
//! later write and rename for as long as its guard lives. The CLI calls it from its SIGINT
//! handler just before exiting, so Ctrl-C leaves the files of finished work and nothing else.
//!
//! ```no_run
//! let mut batch = pmp_io::Batch::new();
//! batch.write("out/record.csv", "t,x\n0,1\n")?;
//! batch.write("out/report.json", "{}\n")?; // staged last, renamed last
//! batch.commit()?;
//! pmp_io::write("out/summary.json", b"{}\n")?; // one file alone
//! # Ok::<(), pmp_io::WriteError>(())
//! ```

mod error;
mod live;

use std::fs::{File, OpenOptions};
use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

pub use error::{Step, WriteError};
pub use live::{Interrupted, interrupt};

/// Writes `contents` to `path` atomically: the old file or the new one, never a part of it.
/// Same arguments as [`std::fs::write`].
pub fn write(path: impl AsRef<Path>, contents: impl AsRef<[u8]>) -> Result<(), WriteError> {
    let mut batch = Batch::new();
    batch.write(path, contents)?;
    batch.commit()
}

/// Lets `writer` write a temporary path that keeps `path`'s extension, then renames it onto
/// `path` atomically, for encoders that open the file themselves (plotters, rerun). If `writer`
/// fails, the temporary is removed and its error returned.
pub fn write_with<E: From<WriteError>>(
    path: impl AsRef<Path>,
    writer: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<(), E> {
    let mut batch = Batch::new();
    batch.write_with(path, writer)?;
    Ok(batch.commit()?)
}

/// Whether a file name is one of this crate's temporaries (`<stem>.tmp-<pid>-<n>[.<ext>]`):
/// what a process killed mid-write may leave behind.
pub fn is_temporary(name: &str) -> bool {
    name.split('.').any(|part| {
        part.strip_prefix("tmp-").and_then(|rest| rest.split_once('-')).is_some_and(|(pid, n)| {
            !pid.is_empty()
                && !n.is_empty()
                && pid.bytes().all(|b| b.is_ascii_digit())
                && n.bytes().all(|b| b.is_ascii_digit())
        })
    })
}

/// Distinguishes the temporaries of one process (two threads writing the same destination,
/// or a name left by an earlier process with the same pid).
static NEXT: AtomicU64 = AtomicU64::new(0);

/// `dir/<stem>.tmp-<pid>-<n>.<ext>` beside `path`.
fn temporary_for(path: &Path) -> PathBuf {
    let stem = path.file_stem().map_or_else(|| "file".into(), |s| s.to_string_lossy());
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let mut name = format!("{stem}.tmp-{}-{n}", std::process::id());
    if let Some(ext) = path.extension() {
        name.push('.');
        name.push_str(&ext.to_string_lossy());
    }
    path.with_file_name(name)
}

/// The folder to flush after a rename (`.` for a bare file name).
fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// One staged file: its temporary, and where it goes.
#[derive(Debug)]
struct Staged {
    temporary: PathBuf,
    destination: PathBuf,
}

/// Files written to temporaries, renamed onto their destinations together by
/// [`commit`](Self::commit), in the order they were staged. Dropping a batch that was not
/// committed (an error, a panic) removes its temporaries.
#[derive(Debug, Default)]
#[must_use = "nothing is in place until `commit`"]
pub struct Batch {
    staged: Vec<Staged>,
}

impl Batch {
    /// An empty batch.
    pub fn new() -> Self {
        Self::default()
    }

    /// The destinations staged so far, in order.
    pub fn destinations(&self) -> impl Iterator<Item = &Path> {
        self.staged.iter().map(|s| s.destination.as_path())
    }

    /// Writes `contents` to a temporary beside `path` and flushes it to the disk.
    pub fn write(&mut self, path: impl AsRef<Path>, contents: impl AsRef<[u8]>) -> Result<(), WriteError> {
        let path = path.as_ref();
        let (temporary, mut file) = create(path)?;
        // Staged before the data goes in: if writing fails, dropping the batch removes it.
        self.staged.push(Staged { temporary: temporary.clone(), destination: path.to_owned() });
        let fail = |step, e| WriteError::new(path, &temporary, step, e);
        let result = file.write_all(contents.as_ref()).map_err(|e| fail(Step::Write, e));
        result.and_then(|()| file.sync_all().map_err(|e| fail(Step::Sync, e))).inspect_err(|_| self.discard_last())
    }

    /// Lets `writer` write a temporary path beside `path` (with `path`'s extension), then
    /// flushes it to the disk. If `writer` fails, the temporary is removed.
    pub fn write_with<E: From<WriteError>>(
        &mut self,
        path: impl AsRef<Path>,
        writer: impl FnOnce(&Path) -> Result<(), E>,
    ) -> Result<(), E> {
        let path = path.as_ref();
        let temporary = temporary_for(path);
        live::register(&temporary);
        self.staged.push(Staged { temporary: temporary.clone(), destination: path.to_owned() });
        if let Err(e) = writer(&temporary) {
            self.discard_last();
            return Err(e);
        }
        // Write access: Windows refuses to flush a handle opened read-only.
        let synced = OpenOptions::new().write(true).open(&temporary).and_then(|f| f.sync_all());
        if let Err(e) = synced {
            self.discard_last();
            return Err(WriteError::new(path, &temporary, Step::Sync, e).into());
        }
        Ok(())
    }

    /// Renames every staged file onto its destination, in staging order, under the lock that
    /// [`interrupt`] takes (so an interrupt falls before or after the whole batch), then flushes
    /// their folders. On a failed rename, the files before it are in place (each complete) and
    /// the rest are removed.
    pub fn commit(mut self) -> Result<(), WriteError> {
        let staged = std::mem::take(&mut self.staged);
        let mut folders: Vec<&Path> = Vec::new();
        {
            let mut live = live::lock();
            for (i, s) in staged.iter().enumerate() {
                if let Err(e) = std::fs::rename(&s.temporary, &s.destination) {
                    for rest in &staged[i..] {
                        remove_quietly(&rest.temporary);
                    }
                    live.forget(staged.iter().map(|s| s.temporary.as_path()));
                    return Err(WriteError::new(&s.destination, &s.temporary, Step::Rename, e));
                }
                let folder = folder_of(&s.destination);
                if !folders.contains(&folder) {
                    folders.push(folder);
                }
            }
            live.forget(staged.iter().map(|s| s.temporary.as_path()));
        }
        for folder in folders {
            sync_folder(folder);
        }
        Ok(())
    }

    /// Removes the temporary staged last (its write failed).
    fn discard_last(&mut self) {
        if let Some(s) = self.staged.pop() {
            remove_quietly(&s.temporary);
            live::lock().forget([s.temporary.as_path()]);
        }
    }
}

impl Drop for Batch {
    fn drop(&mut self) {
        if self.staged.is_empty() {
            return;
        }
        let mut live = live::lock();
        for s in &self.staged {
            remove_quietly(&s.temporary);
        }
        live.forget(self.staged.iter().map(|s| s.temporary.as_path()));
    }
}

/// Creates a new temporary beside `path` (never an existing file: `create_new`), registered
/// under the lock so that an [`interrupt`] either sees it or comes before it exists.
fn create(path: &Path) -> Result<(PathBuf, File), WriteError> {
    // A few names: one may be left by a killed process that had our pid.
    let mut last = None;
    for _ in 0..8 {
        let temporary = temporary_for(path);
        let mut live = live::lock();
        match OpenOptions::new().write(true).create_new(true).open(&temporary) {
            Ok(file) => {
                live.add(&temporary);
                return Ok((temporary, file));
            }
            Err(e) if e.kind() == ErrorKind::AlreadyExists => last = Some((temporary, e)),
            Err(e) => return Err(WriteError::new(path, &temporary, Step::Create, e)),
        }
    }
    let (temporary, e) = last.expect("the loop ran");
    Err(WriteError::new(path, &temporary, Step::Create, e))
}

fn remove_quietly(path: &Path) {
    // NotFound is fine: a writer that failed before creating it, or an interrupt that came first.
    let _ = std::fs::remove_file(path);
}

/// Flushes a folder's entries (the rename) to the disk. Best effort: the files are already in
/// place and complete; some file systems refuse `fsync` on a folder, and Windows cannot open one.
fn sync_folder(folder: &Path) {
    #[cfg(unix)]
    if let Ok(dir) = File::open(folder) {
        let _ = dir.sync_all();
    }
    #[cfg(not(unix))]
    let _ = folder;
}

#[cfg(test)]
mod tests;
