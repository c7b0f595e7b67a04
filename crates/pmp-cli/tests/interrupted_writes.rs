//! `pmp run` killed or interrupted while it writes: every output file is the old one or the new
//! one, byte for byte, never a part; report.json is never newer than record.csv; Ctrl-C leaves no
//! temporary behind.
//!
//! The gesture is deterministic (same binary, same machine), so "complete" is checked exactly:
//! each file equals the one an uninterrupted run writes. Run with `--nocapture` for the counts.
#![cfg(unix)]

#[allow(dead_code, reason = "each test binary uses a part of the helpers")]
mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use common::scratch;

/// The files of one run, by name.
type Files = BTreeMap<String, Vec<u8>>;

const OUTPUTS: [&str; 3] = ["record.csv", "gesture.png", "report.json"];

/// Fig. 6's reach, sampled every `interval` seconds: a large record.csv (at 2e-5 s, 50 001 rows,
/// about 20 MB), so that writing it takes a good part of the run.
fn scenario(dir: &Path, name: &str, interval: f64) -> PathBuf {
    let fig6 = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/fig6.toml");
    let text = std::fs::read_to_string(fig6).unwrap();
    let text = text
        .lines()
        .map(|l| {
            if l.starts_with("record_interval") {
                format!("record_interval = {interval}")
            } else if l.starts_with("description") {
                format!("description = \"{name}\"")
            } else {
                l.to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn spawn(scenario: &Path, out: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_pmp"))
        .args(["run", scenario.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the pmp binary runs")
}

/// The output files present in `dir` (temporaries are listed apart).
fn read(dir: &Path) -> (Files, Vec<String>) {
    let mut files = Files::new();
    let mut temporaries = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        if pmp_io::is_temporary(&name) {
            temporaries.push(name);
        } else {
            files.insert(name.clone(), std::fs::read(dir.join(&name)).unwrap());
        }
    }
    (files, temporaries)
}

/// Whether a temporary of pmp-io has appeared in `dir` (the write phase has begun).
fn writing(dir: &Path) -> bool {
    std::fs::read_dir(dir)
        .map(|d| d.filter_map(Result::ok).any(|e| e.file_name().to_str().is_some_and(pmp_io::is_temporary)))
        .unwrap_or(false)
}

/// A full run of `scenario` into a fresh folder: its files, its wall time, and when (from the
/// start) the first temporary appeared.
fn reference(scenario: &Path, out: &Path) -> (Files, Duration, Duration) {
    let start = Instant::now();
    let mut child = spawn(scenario, out);
    let mut first = None;
    while child.try_wait().unwrap().is_none() {
        if first.is_none() && writing(out) {
            first = Some(start.elapsed());
        }
        std::thread::sleep(Duration::from_micros(500));
    }
    let total = start.elapsed();
    assert!(child.wait().unwrap().success(), "{}", scenario.display());
    let (files, temporaries) = read(out);
    assert!(temporaries.is_empty(), "{temporaries:?}");
    assert_eq!(files.keys().collect::<Vec<_>>(), ["gesture.png", "record.csv", "report.json"]);
    (files, total, first.unwrap_or(total))
}

/// What a folder holds after an interrupted run, file by file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum State {
    Absent,
    Old,
    New,
}

/// Each output's state; panics on a file that is neither the old nor the new one (truncated).
fn states(dir: &Path, old: Option<&Files>, new: &Files) -> BTreeMap<&'static str, State> {
    let (files, _) = read(dir);
    OUTPUTS
        .iter()
        .map(|&name| {
            let state = match files.get(name) {
                None => State::Absent,
                Some(bytes) if *bytes == new[name] => State::New,
                Some(bytes) if old.is_some_and(|o| *bytes == o[name]) => State::Old,
                Some(bytes) => panic!("{}/{name}: {} bytes, neither old nor new", dir.display(), bytes.len()),
            };
            if old.is_none() {
                assert_ne!(state, State::Old);
            }
            (name, state)
        })
        .collect()
}

/// report.json is renamed last: a new report stands beside a new record and figure.
fn assert_paired(s: &BTreeMap<&str, State>, dir: &Path) {
    if s["report.json"] == State::New {
        assert_eq!((s["record.csv"], s["gesture.png"]), (State::New, State::New), "{}: {s:?}", dir.display());
    }
}

/// A small seeded generator (xorshift64*): instants that are random but the same every run.
struct Seeded(u64);

impl Seeded {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Copies the old run's files into a fresh folder, as the state a new run overwrites.
fn seeded_folder(name: &str, old: Option<&Files>) -> PathBuf {
    let dir = scratch(name);
    for (file, bytes) in old.into_iter().flatten() {
        std::fs::write(dir.join(file), bytes).unwrap();
    }
    dir
}

/// Polls until the run writes (or ends), then waits `delay` more.
fn wait_for_writes(child: &mut Child, out: &Path, delay: Duration) {
    while !writing(out) && child.try_wait().unwrap().is_none() {
        std::thread::sleep(Duration::from_micros(200));
    }
    std::thread::sleep(delay);
}

#[test]
fn a_run_killed_mid_write_leaves_old_or_complete_files() {
    let root = scratch("kill");
    let (old_s, new_s) = (scenario(&root, "old", 4e-5), scenario(&root, "new", 2e-5));
    let (old, _, _) = reference(&old_s, &root.join("old-out"));
    let (new, total, first) = reference(&new_s, &root.join("new-out"));
    // The write phase: from the first temporary to the exit. Kills fall uniformly over it, and
    // 20 % past it (runs on a loaded machine vary), so some land on every file being written.
    let window = total.saturating_sub(first).max(Duration::from_millis(5));
    eprintln!("reference run {total:.2?}, writes begin at {first:.2?}, record {} bytes", new["record.csv"].len());
    let mut rng = Seeded(0x5eed_0f25);
    let mut outcomes: BTreeMap<String, usize> = BTreeMap::new();
    let mut leftover = 0;
    const TRIALS: usize = 12;
    for trial in 0..TRIALS {
        // Even trials overwrite an old run's files, odd ones write into an empty folder.
        let before = (trial % 2 == 0).then_some(&old);
        let out = seeded_folder(&format!("kill-{trial}"), before);
        let delay = window.mul_f64(1.2 * rng.unit());
        let mut child = spawn(&new_s, &out);
        wait_for_writes(&mut child, &out, delay);
        let _ = child.kill(); // SIGKILL: no handler runs
        child.wait().unwrap();
        let s = states(&out, before, &new);
        assert_paired(&s, &out);
        leftover += read(&out).1.len();
        *outcomes.entry(format!("{:?}", s.values().collect::<Vec<_>>())).or_default() += 1;
    }
    // Temporaries may stay after SIGKILL (nothing can remove them); they are never outputs.
    eprintln!(
        "{TRIALS} SIGKILLs, states of [gesture.png, record.csv, report.json]: {outcomes:?}; {leftover} temporaries left"
    );
}

/// SIGINT to a child, by the `kill` command (std has no signal API).
fn interrupt(child: &Child) {
    let status = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
}

fn finish(mut child: Child) -> (ExitStatus, String) {
    let status = child.wait().unwrap();
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    (status, err)
}

#[test]
fn ctrl_c_leaves_old_or_complete_files_and_no_temporary() {
    let root = scratch("sigint");
    let (old_s, new_s) = (scenario(&root, "old", 4e-5), scenario(&root, "new", 2e-5));
    let (old, _, _) = reference(&old_s, &root.join("old-out"));
    let (new, total, first) = reference(&new_s, &root.join("new-out"));
    let window = total.saturating_sub(first).max(Duration::from_millis(5));
    let mut rng = Seeded(0x1_2345);
    let mut outcomes: BTreeMap<String, usize> = BTreeMap::new();
    let mut latency = Duration::ZERO;
    const TRIALS: usize = 6;
    for trial in 0..TRIALS {
        let out = seeded_folder(&format!("sigint-{trial}"), Some(&old));
        let mut child = spawn(&new_s, &out);
        // Trial 0 interrupts the gesture itself, before any write; the others the writes.
        if trial == 0 {
            std::thread::sleep(first / 3);
        } else {
            wait_for_writes(&mut child, &out, window.mul_f64(rng.unit()));
        }
        let sent = Instant::now();
        interrupt(&child);
        let (status, err) = finish(child);
        latency = latency.max(sent.elapsed());
        let s = states(&out, Some(&old), &new);
        assert_paired(&s, &out);
        assert_eq!(read(&out).1, Vec::<String>::new(), "trial {trial}: temporaries left");
        match status.code() {
            // Interrupted: the handler's exit status and message.
            Some(130) => assert!(err.contains("interrupted"), "{err}"),
            // The run had finished before the signal came: everything is new.
            Some(0) => assert!(s.values().all(|&v| v == State::New), "{s:?}"),
            _ => panic!("trial {trial}: {status}: {err}"),
        }
        if trial == 0 {
            assert!(s.values().all(|&v| v == State::Old), "interrupted before writing: {s:?}");
        }
        *outcomes.entry(format!("{:?} {:?}", status.code(), s.values().collect::<Vec<_>>())).or_default() += 1;
    }
    // The handler runs on its own thread and exits at once; the bound is a loaded machine's
    // scheduling delay, not a property of the code (a gesture or a write is never waited for,
    // only a batch's renames, which take microseconds).
    assert!(latency < Duration::from_secs(2), "{latency:?}");
    eprintln!("{TRIALS} SIGINTs: {outcomes:?}; slowest exit {latency:.2?} after the signal");
}
