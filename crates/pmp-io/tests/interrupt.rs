//! `interrupt` removes the live temporaries of the whole process, so it has a test binary of
//! its own (the unit tests run in parallel threads of one process).

use std::fs;

#[test]
fn an_interrupt_removes_live_temporaries_and_holds_back_renames() {
    let dir = std::env::temp_dir().join(format!("pmp-io-interrupt-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    let (record, report) = (dir.join("record.csv"), dir.join("report.json"));
    fs::write(&report, "old").unwrap();
    let mut batch = pmp_io::Batch::new();
    batch.write(&record, "new record").unwrap();
    batch.write(&report, "new report").unwrap();

    let held = pmp_io::interrupt();
    assert_eq!(held.removed(), 2);
    // While the guard lives, a commit on another thread waits.
    let committing = std::thread::spawn(move || batch.commit());
    std::thread::sleep(std::time::Duration::from_millis(50));
    assert!(!committing.is_finished(), "a rename went through during an interrupt");
    drop(held);
    // The temporaries are gone, so the batch cannot land: the old report stays, alone.
    let e = committing.join().unwrap().unwrap_err();
    assert_eq!(e.step(), pmp_io::Step::Rename);
    let names: Vec<_> = fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, ["report.json"]);
    assert_eq!(fs::read_to_string(&report).unwrap(), "old");
}
