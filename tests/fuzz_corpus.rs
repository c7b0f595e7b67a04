//! The fuzz targets of `fuzz/` on stable, bounded: every file of each target's committed seed
//! corpus, then seeded mutations of each ([`fuzz::mutate`]), through the same entry points as
//! `cargo +nightly fuzz run`. No input may panic (each runs under `catch_unwind`) and each must
//! end as `Ok` or a typed error, within the bound of 10 s.
//!
//! `PMP_FUZZ_MUTATIONS=N` sets the mutations per seed file (default [`MUTATIONS`]) for a longer
//! campaign by hand; a panic's input is written to `CARGO_TARGET_TMPDIR/fuzz-panics/`.

#[path = "../fuzz/src/lib.rs"]
mod fuzz;

use std::cell::{Cell, RefCell};
use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::sync::Once;
use std::time::{Duration, Instant};

use fuzz::{Rng, Target, mutate};

/// Mutations of each seed file in CI. The slowest target, `scenario` (a build loads robots and
/// networks), takes ≈ 3 ms per input in the debug test profile; 15 seeds × 150 keep it near
/// 10 s, and the targets run in parallel (one test each).
const MUTATIONS: usize = 150;

/// The acceptance bound for one input (10 s), the same in debug: a parse or a build
/// that takes longer is a hang in the making (the −1e308 gate ran for minutes).
const SLOWEST: Duration = Duration::from_secs(10);

fn mutations() -> usize {
    std::env::var("PMP_FUZZ_MUTATIONS").ok().and_then(|v| v.parse().ok()).unwrap_or(MUTATIONS)
}

thread_local! {
    /// The message and place of the last panic on this thread (the hook records it; the
    /// targets run on the tests' threads in parallel).
    static PANIC: RefCell<Option<String>> = const { RefCell::new(None) };
    /// Whether this thread is running a fuzz input now: only those panics are recorded; a
    /// failing assertion of the test itself prints as usual.
    static IN_TARGET: Cell<bool> = const { Cell::new(false) };
}

/// Runs `f` with its panics recorded in [`PANIC`] instead of printed.
fn capturing<T>(f: impl FnOnce() -> T) -> T {
    IN_TARGET.with(|c| c.set(true));
    let out = f();
    IN_TARGET.with(|c| c.set(false));
    out
}

/// One hook for the whole test binary: records a fuzz input's panic instead of printing it.
fn record_panics() {
    static HOOK: Once = Once::new();
    HOOK.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !IN_TARGET.with(Cell::get) {
                return default(info);
            }
            let message = info
                .payload()
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| info.payload().downcast_ref::<String>().cloned())
                .unwrap_or_default();
            let place = info.location().map(|l| format!("{}:{}", l.file(), l.line())).unwrap_or_default();
            PANIC.with(|p| *p.borrow_mut() = Some(format!("{message} at {place}")));
        }));
    });
}

/// How the inputs of a campaign ended.
#[derive(Debug, Default)]
struct Tally {
    accepted: usize,
    refused: usize,
    /// (input, panic message and place).
    panics: Vec<(String, String)>,
    slowest: (Duration, String),
}

impl Tally {
    fn inputs(&self) -> usize {
        self.accepted + self.refused + self.panics.len()
    }

    /// Runs `input` (named `name`) through `target`.
    fn run(&mut self, target: Target, name: &str, input: &[u8]) -> Option<Result<(), String>> {
        let start = Instant::now();
        let outcome = capturing(|| catch_unwind(AssertUnwindSafe(|| target.run(input))));
        let took = start.elapsed();
        if took > self.slowest.0 {
            self.slowest = (took, name.to_owned());
        }
        match outcome {
            Ok(Ok(())) => self.accepted += 1,
            Ok(Err(ref message)) => {
                // A typed error says what is wrong: never an empty message.
                assert!(!message.is_empty(), "{}: {name} refused without a message", target.name());
                self.refused += 1;
            }
            Err(_) => {
                let message = PANIC.with(|p| p.borrow_mut().take()).unwrap_or_default();
                let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fuzz-panics");
                let file = dir.join(format!("{}-{}", target.name(), self.panics.len()));
                let _ = std::fs::create_dir_all(&dir).and_then(|()| std::fs::write(&file, input));
                self.panics.push((format!("{name} (saved as {})", file.display()), message));
            }
        }
        outcome.ok()
    }
}

/// Every seed of `target`, then [`mutations`] mutants of each (1 to 3 edits, donors the other
/// seeds), from one seeded stream: the same inputs on every run and machine.
fn campaign(target: Target) -> (Tally, Vec<(String, bool)>) {
    record_panics();
    let seeds = target.seeds();
    assert!(!seeds.is_empty(), "{}: no seed files in {:?}", target.name(), target.seed_dirs());
    let donors: Vec<Vec<u8>> = seeds.iter().map(|(_, b)| b.clone()).collect();
    let mut tally = Tally::default();
    let mut seed_outcomes = Vec::new();
    for (path, bytes) in &seeds {
        let name = path.strip_prefix(fuzz::root()).unwrap_or(path).display().to_string();
        let outcome = tally.run(target, &name, bytes);
        seed_outcomes.push((name, matches!(outcome, Some(Ok(())))));
    }
    let mut rng = Rng::new(target.name().bytes().fold(0x5eed, |h, b| h.wrapping_mul(31).wrapping_add(u64::from(b))));
    for (path, bytes) in &seeds {
        let file = path.file_name().unwrap_or_default().to_string_lossy().into_owned();
        for i in 0..mutations() {
            let mut input = bytes.clone();
            for _ in 0..1 + rng.below(3) {
                mutate(&mut input, &donors, &mut rng);
            }
            tally.run(target, &format!("{file} mutant #{i}"), &input);
        }
    }
    println!(
        "{}: {} inputs ({} seeds), {} accepted, {} refused, {} panics; slowest {:.1?} ({})",
        target.name(),
        tally.inputs(),
        seeds.len(),
        tally.accepted,
        tally.refused,
        tally.panics.len(),
        tally.slowest.0,
        tally.slowest.1
    );
    (tally, seed_outcomes)
}

/// The campaign's verdicts: no panic, nothing slow, and the mutants both accepted and refused
/// (mutations that only break the syntax would test the parser alone).
fn check(target: Target, tally: &Tally) {
    let panics: BTreeMap<&str, &str> = tally.panics.iter().map(|(i, m)| (i.as_str(), m.as_str())).collect();
    assert!(tally.panics.is_empty(), "{}: {} panics: {panics:#?}", target.name(), tally.panics.len());
    assert!(tally.slowest.0 <= SLOWEST, "{}: {:?} for {}", target.name(), tally.slowest.0, tally.slowest.1);
    assert!(tally.accepted > 0 && tally.refused > 0, "{}: {tally:?}", target.name());
}

/// The seeds whose outcome is not `accepted` (`true`) or refused (`false`) as named.
fn unexpected(outcomes: &[(String, bool)], accepted: impl Fn(&str) -> bool) -> Vec<&str> {
    outcomes.iter().filter(|(name, ok)| *ok != accepted(name)).map(|(name, _)| name.as_str()).collect()
}

#[test]
fn every_target_has_its_fuzz_target_file_and_seeds() {
    for target in Target::ALL {
        let file = fuzz::root().join(format!("fuzz/fuzz_targets/{}.rs", target.name()));
        assert!(file.is_file(), "{}", file.display());
        assert!(!target.seeds().is_empty(), "{}", target.name());
    }
}

#[test]
fn urdf_corpus() {
    let (tally, seeds) = campaign(Target::Urdf);
    check(Target::Urdf, &tally);
    // The robots and the accepted files load; every file of tests/malformed is refused.
    assert_eq!(unexpected(&seeds, |name| !name.contains("malformed")), Vec::<&str>::new());
}

#[test]
fn scenario_corpus() {
    let (tally, seeds) = campaign(Target::Scenario);
    check(Target::Scenario, &tally);
    // Every scenario of the repository builds.
    assert_eq!(unexpected(&seeds, |_| true), Vec::<&str>::new());
}

#[test]
fn observation_corpus() {
    let (tally, seeds) = campaign(Target::Observation);
    check(Target::Observation, &tally);
    assert_eq!(unexpected(&seeds, |_| true), Vec::<&str>::new());
}

#[test]
fn candidates_corpus() {
    let (tally, seeds) = campaign(Target::Candidates);
    check(Target::Candidates, &tally);
    // A single candidate is refused (intention reading chooses between at least two).
    assert_eq!(unexpected(&seeds, |name| !name.ends_with("one.json")), Vec::<&str>::new());
}

#[test]
fn babble_corpus() {
    let (tally, seeds) = campaign(Target::Babble);
    check(Target::Babble, &tally);
    assert_eq!(unexpected(&seeds, |_| true), Vec::<&str>::new());
}

#[test]
fn network_corpus() {
    let (tally, seeds) = campaign(Target::Network);
    check(Target::Network, &tally);
    assert_eq!(unexpected(&seeds, |_| true), Vec::<&str>::new());
}

/// The `observation_values` target: seeded samples with the values that break validation (NaN,
/// ±inf, ±0, extremes) and times in and out of order, through `Observation::new` and the CSV
/// round trip.
#[test]
fn observation_values() {
    record_panics();
    const SPECIAL: [f64; 9] =
        [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0, f64::MAX, f64::MIN_POSITIVE, 5e-324, 1.0];
    let mut rng = Rng::new(0x0b5e_17ed);
    let value = |rng: &mut Rng| {
        if rng.below(8) == 0 {
            SPECIAL[rng.below(SPECIAL.len())]
        } else {
            (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    };
    let (mut accepted, mut refused) = (0, 0);
    for case in 0..20 * mutations() {
        let n = rng.below(12);
        let m = if rng.below(10) == 0 { n + 1 } else { n };
        let mut t: Vec<f64> = (0..n).map(|_| value(&mut rng)).collect();
        if rng.below(2) == 0 {
            t.sort_by(f64::total_cmp);
        }
        let x: Vec<[f64; 3]> = (0..m).map(|_| [value(&mut rng), value(&mut rng), value(&mut rng)]).collect();
        match capturing(|| catch_unwind(|| fuzz::observation_values(&t, &x))) {
            Ok(Ok(())) => accepted += 1,
            Ok(Err(_)) => refused += 1,
            Err(_) => panic!("case {case}: t = {t:?}, x = {x:?}: {:?}", PANIC.with(|p| p.borrow_mut().take())),
        }
    }
    println!("observation_values: {} cases, {accepted} accepted, {refused} refused", accepted + refused);
    assert!(accepted > 0 && refused > 0, "{accepted} accepted, {refused} refused");
}
