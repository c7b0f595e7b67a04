//! The helper's promises, each on a fresh folder: the extension kept, the path named, no
//! temporary left behind, an old file replaced, a batch renamed in order.

use std::fs;
use std::path::{Path, PathBuf};

use super::*;

/// A fresh, empty folder under the target's temporary directory, unique per test.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pmp-io-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    v.sort();
    v
}

#[test]
fn a_temporary_keeps_the_folder_and_the_extension() {
    let dir = folder("extension");
    let dest = dir.join("gesture.png");
    let mut seen = None;
    write_with(&dest, |tmp: &Path| {
        seen = Some(tmp.to_owned());
        fs::write(tmp, b"png bytes").map_err(|e| WriteError::new(&dest, tmp, Step::Write, e))
    })
    .unwrap();
    let tmp = seen.unwrap();
    assert_eq!(tmp.parent(), Some(dir.as_path()), "same folder, so the rename stays on one file system");
    assert_eq!(tmp.extension().unwrap(), "png", "plotters picks the encoder from the extension");
    let name = tmp.file_name().unwrap().to_str().unwrap();
    assert!(name.starts_with(&format!("gesture.tmp-{}-", std::process::id())), "{name}");
    assert!(is_temporary(name), "{name}");
    assert_eq!(fs::read(&dest).unwrap(), b"png bytes");
    assert_eq!(names(&dir), ["gesture.png"]);
    // A name with two dots keeps its last extension; one without gets none of its own.
    assert_eq!(temporary_for(Path::new("a/net.v1.safetensors")).extension().unwrap(), "safetensors");
    let bare = temporary_for(Path::new("a/README"));
    assert!(bare.file_name().unwrap().to_str().unwrap().starts_with("README.tmp-"), "{}", bare.display());
}

#[test]
fn only_temporary_names_are_temporary() {
    for name in ["record.tmp-12-0.csv", "README.tmp-1-22", ".x.tmp-3-4.json"] {
        assert!(is_temporary(name), "{name}");
    }
    for name in ["record.csv", "tmp-1.csv", "a.tmp-.csv", "a.tmp-1-.csv", "a.tmp-x-1.csv", "report.json"] {
        assert!(!is_temporary(name), "{name}");
    }
}

#[test]
fn an_error_names_the_path_and_the_step() {
    let dir = folder("missing");
    let dest = dir.join("no-such-folder").join("report.json");
    let e = write(&dest, "{}").unwrap_err();
    assert_eq!(e.path(), dest);
    assert_eq!(e.step(), Step::Create);
    assert_eq!(e.io_error().kind(), std::io::ErrorKind::NotFound);
    let text = e.to_string();
    assert!(text.contains(&dest.display().to_string()), "{text}");
    // The error is a value: cloned, compared, its cause kept as the source.
    assert_eq!(e.clone(), e);
    assert!(std::error::Error::source(&e).is_some());
}

#[test]
fn a_failed_rename_leaves_no_temporary_and_the_old_destination() {
    let dir = folder("rename");
    // A folder where the file should go: the rename fails, after the data was written.
    let dest = dir.join("record.csv");
    fs::create_dir(&dest).unwrap();
    fs::write(dest.join("inside"), "old").unwrap();
    let e = write(&dest, "t\n0\n").unwrap_err();
    assert_eq!((e.path(), e.step()), (dest.as_path(), Step::Rename));
    assert_eq!(names(&dir), ["record.csv"]);
    assert_eq!(fs::read_to_string(dest.join("inside")).unwrap(), "old");
}

#[test]
fn a_failed_writer_leaves_no_temporary() {
    let dir = folder("writer");
    let dest = dir.join("gesture.png");
    fs::write(&dest, "old").unwrap();
    // The writer creates its file, writes half, then fails.
    let e = write_with(&dest, |tmp: &Path| {
        fs::write(tmp, "half").unwrap();
        Err(WriteError::new(&dest, tmp, Step::Write, std::io::Error::other("encoder failed")))
    })
    .unwrap_err();
    assert_eq!(e.step(), Step::Write);
    assert_eq!(names(&dir), ["gesture.png"]);
    assert_eq!(fs::read_to_string(&dest).unwrap(), "old");
    // A writer that reports success but wrote nothing is caught at the flush.
    let e = write_with(&dest, |_: &Path| Ok::<(), WriteError>(())).unwrap_err();
    assert_eq!((e.step(), e.io_error().kind()), (Step::Sync, std::io::ErrorKind::NotFound));
    assert_eq!(fs::read_to_string(&dest).unwrap(), "old");
}

#[test]
fn an_uncommitted_batch_leaves_nothing() {
    let dir = folder("dropped");
    {
        let mut batch = Batch::new();
        batch.write(dir.join("record.csv"), "t\n").unwrap();
        batch.write(dir.join("report.json"), "{}").unwrap();
        assert_eq!(names(&dir).len(), 2, "two temporaries while staged");
        assert!(names(&dir).iter().all(|n| is_temporary(n)));
    }
    assert!(names(&dir).is_empty(), "{:?}", names(&dir));
}

#[test]
fn a_rename_replaces_an_old_file() {
    let dir = folder("replace");
    let dest = dir.join("report.json");
    write(&dest, "old, and longer than the new text").unwrap();
    write(&dest, "new").unwrap();
    assert_eq!(fs::read_to_string(&dest).unwrap(), "new");
    assert_eq!(names(&dir), ["report.json"]);
}

#[test]
fn a_batch_lands_in_staging_order() {
    let dir = folder("order");
    let (record, blocked, report) = (dir.join("record.csv"), dir.join("gesture.png"), dir.join("report.json"));
    fs::write(&report, "old report").unwrap();
    fs::create_dir(&blocked).unwrap();
    let mut batch = Batch::new();
    batch.write(&record, "new record").unwrap();
    batch.write(&blocked, "png").unwrap();
    batch.write(&report, "new report").unwrap();
    assert_eq!(batch.destinations().collect::<Vec<_>>(), [&record, &blocked, &report]);
    let e = batch.commit().unwrap_err();
    assert_eq!((e.path(), e.step()), (blocked.as_path(), Step::Rename));
    // Staged before the failure: in place; after it: the old file, and no temporary.
    assert_eq!(fs::read_to_string(&record).unwrap(), "new record");
    assert_eq!(fs::read_to_string(&report).unwrap(), "old report");
    assert_eq!(names(&dir), ["gesture.png", "record.csv", "report.json"]);
}

#[test]
fn a_bare_file_name_syncs_the_current_folder() {
    assert_eq!(folder_of(Path::new("report.json")), Path::new("."));
    assert_eq!(folder_of(Path::new("out/report.json")), Path::new("out"));
}
