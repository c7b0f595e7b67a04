//! # pmp-fuzz
//!
//! The entry points of pmp's fuzz targets: every reader of a file a user hands to pmp, from the
//! bytes of the file to the checked value, as the library reads it. Each returns `Ok` when the
//! input was accepted and the message of the typed error that refused it otherwise. None may
//! panic, loop for long or allocate without bound, whatever the bytes.
//!
//! | target | reads | then |
//! | --- | --- | --- |
//! | [`urdf`] | URDF text ([`Robot::from_urdf_str_in`]: the strict pre-scan, urdf-rs, the checks) | forward kinematics at mid-range, a chain to each tip, all tips selected, the collision shapes |
//! | [`scenario`] | scenario TOML ([`Scenario::from_toml_str`]) | [`Scenario::build`] in `scenarios/` (robots, networks, the checks of every key) |
//! | [`observation`] | an observed hand path, CSV ([`Observation::from_csv`]) | its CSV written and read back to the same observation |
//! | [`candidates`] | candidate goals, JSON ([`parse_candidates`]) | |
//! | [`babble`] | recorded postures and positions, CSV ([`Dataset::read_csv`]) | |
//! | [`network`] | a network file, safetensors ([`Network::from_bytes`]) | a prediction and a Jacobian at the input offset, the bytes written and read back |
//! | [`observation_values`] | times and positions ([`Observation::new`]), from `arbitrary` | the CSV round trip |
//!
//! The same functions run on stable in the root test `tests/fuzz_corpus.rs` (the file is
//! included there with `#[path]`), over the seed corpus ([`Target::seed_dirs`]) and seeded
//! mutations of it ([`mutate`]), so that CI runs them without nightly.

use std::path::{Path, PathBuf};

use pmp_chain::Data;
use pmp_collide::CollisionModel;
use pmp_intent::{Observation, parse_candidates};
use pmp_neural::{Dataset, Network};
use pmp_scenario::Scenario;
use pmp_urdf::{Robot, Selection};

/// The repository root: the folder of `robots/` and `scenarios/`, found from the manifest of
/// the crate this file is compiled in (`fuzz/` or the root).
pub fn root() -> PathBuf {
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    if here.join("scenarios").is_dir() { here } else { here.join("..") }
}

/// The text of `data`: pmp reads files with `read_to_string`, which refuses what is not UTF-8.
fn text(data: &[u8]) -> Result<&str, String> {
    std::str::from_utf8(data).map_err(|e| format!("not UTF-8: {e}"))
}

/// A URDF as `pmp` reads a file of `robots/`: loaded, then its kinematics evaluated at
/// mid-range, a chain cut to each tip, all tips selected at once and its collision shapes
/// built (the errors of these steps are typed too; only the load's is returned).
pub fn urdf(data: &[u8]) -> Result<(), String> {
    let robot = Robot::from_urdf_str_in(text(data)?, root().join("robots")).map_err(|e| e.to_string())?;
    let model = robot.model();
    let mut state = Data::new(model);
    let _ = state.update(model, &model.mid_configuration());
    let tips = robot.tips();
    for tip in &tips {
        let _ = robot.chain(robot.root(), tip);
    }
    let selection = tips.iter().fold(Selection::new(robot.root()), |s, tip| s.tip(tip));
    let _ = robot.select(&selection);
    let _ = CollisionModel::from_robot(&robot);
    Ok(())
}

/// A scenario as `pmp run` reads it, up to a built simulation (not run): parsed, then checked
/// and built with `scenarios/` as its folder, so that its relative robot and network paths
/// resolve as those of the files there.
pub fn scenario(data: &[u8]) -> Result<(), String> {
    let scenario = Scenario::from_toml_str(text(data)?).map_err(|e| e.to_string())?;
    scenario.build(&root().join("scenarios")).map(drop).map_err(|e| e.to_string())
}

/// An observation CSV as `pmp intent` reads it; an accepted one must write back to CSV and read
/// back to the same observation (panics otherwise: a round-trip failure is a bug).
pub fn observation(data: &[u8]) -> Result<(), String> {
    let observed = Observation::from_csv(text(data)?).map_err(|e| e.to_string())?;
    round_trip(&observed);
    Ok(())
}

fn round_trip(observed: &Observation) {
    let again = Observation::from_csv(&observed.to_csv());
    assert_eq!(again.as_ref(), Ok(observed), "the CSV of an accepted observation reads back to it");
}

/// Candidate goals (JSON) as `pmp intent` reads them.
pub fn candidates(data: &[u8]) -> Result<(), String> {
    parse_candidates(text(data)?).map(drop).map_err(|e| e.to_string())
}

/// Recorded data (CSV `q1,…,qn,x,y,z`) as `pmp learn` reads it.
pub fn babble(data: &[u8]) -> Result<(), String> {
    Dataset::read_csv(text(data)?, "tip").map(drop).map_err(|e| e.to_string())
}

/// A network file as scenarios and `pmp` load it; an accepted network predicts and gives its
/// Jacobian at its input offset (a posture inside its training range), and its bytes read back
/// to the same network.
pub fn network(data: &[u8]) -> Result<(), String> {
    let network = Network::from_bytes(data).map_err(|e| e.to_string())?;
    let q = network.scaling().0.offset.clone();
    let _ = network.predict(&q);
    let _ = network.jacobian(&q);
    let again = Network::from_bytes(&network.to_bytes()).expect("a loaded network's bytes load");
    assert_eq!(again, network, "a network reads back to the same network");
    Ok(())
}

/// Times `t` and positions `x` through [`Observation::new`]; an accepted observation must
/// survive the CSV round trip.
pub fn observation_values(t: &[f64], x: &[[f64; 3]]) -> Result<(), String> {
    let x = x.iter().map(|p| nalgebra::Vector3::from(*p)).collect();
    let observed = Observation::new(t.to_vec(), x).map_err(|e| e.to_string())?;
    round_trip(&observed);
    Ok(())
}

/// A byte-input target: its name (that of its `fuzz_targets/` file), its entry point and
/// where its seeds are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// [`urdf`].
    Urdf,
    /// [`scenario`].
    Scenario,
    /// [`observation`].
    Observation,
    /// [`candidates`].
    Candidates,
    /// [`babble`].
    Babble,
    /// [`network`].
    Network,
}

impl Target {
    /// Every byte-input target.
    pub const ALL: [Target; 6] =
        [Target::Urdf, Target::Scenario, Target::Observation, Target::Candidates, Target::Babble, Target::Network];

    /// The target's name.
    pub fn name(self) -> &'static str {
        match self {
            Target::Urdf => "urdf",
            Target::Scenario => "scenario",
            Target::Observation => "observation",
            Target::Candidates => "candidates",
            Target::Babble => "babble",
            Target::Network => "network",
        }
    }

    /// Runs the entry point on `data`.
    pub fn run(self, data: &[u8]) -> Result<(), String> {
        match self {
            Target::Urdf => urdf(data),
            Target::Scenario => scenario(data),
            Target::Observation => observation(data),
            Target::Candidates => candidates(data),
            Target::Babble => babble(data),
            Target::Network => network(data),
        }
    }

    /// The folders of its seed corpus, relative to the repository root: the files the
    /// repository already has (robots, URDF test files, scenarios, networks) and
    /// `fuzz/seeds/NAME`.
    pub fn seed_dirs(self) -> &'static [&'static str] {
        match self {
            Target::Urdf => {
                &["robots", "crates/pmp-urdf/tests/accepted", "crates/pmp-urdf/tests/malformed", "fuzz/seeds/urdf"]
            }
            Target::Scenario => &["scenarios", "fuzz/seeds/scenario"],
            Target::Observation => &["fuzz/seeds/observation"],
            Target::Candidates => &["fuzz/seeds/candidates"],
            Target::Babble => &["fuzz/seeds/babble"],
            Target::Network => &["scenarios/models", "fuzz/seeds/network"],
        }
    }

    /// The seed files (sorted by path, so every run mutates them in the same order), read.
    pub fn seeds(self) -> Vec<(PathBuf, Vec<u8>)> {
        let root = root();
        let mut files: Vec<PathBuf> = self
            .seed_dirs()
            .iter()
            .filter_map(|d| std::fs::read_dir(root.join(d)).ok())
            .flatten()
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file() && self.takes(p))
            .collect();
        files.sort();
        files.into_iter().filter_map(|p| std::fs::read(&p).ok().map(|b| (p, b))).collect()
    }

    /// Whether a file of a seed folder is an input of this target (`scenarios/` also holds
    /// its README).
    fn takes(self, path: &Path) -> bool {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        match self {
            Target::Urdf => ext == "urdf",
            Target::Scenario => ext == "toml",
            Target::Observation | Target::Babble => ext == "csv",
            Target::Candidates => ext == "json",
            Target::Network => ext == "safetensors",
        }
    }
}

/// SplitMix64: a seeded, portable stream for the mutations (the same on every machine).
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A stream from `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`n` > 0; the modulo bias of n ≪ 2⁶⁴ does not matter here).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// Numbers that break readers: extremes that are finite (the 1e308 box and −1e308
/// gate), non-finite spellings, integer overflows, garbage and wrong counts.
const NUMBERS: [&str; 24] = [
    "0",
    "-0",
    "-1",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e-308",
    "5e-324",
    "1e999",
    "nan",
    "inf",
    "-inf",
    "4294967296",
    "18446744073709551615",
    "18446744073709551616",
    "-9223372036854775809",
    "1e9",
    "1e15",
    "",
    "oops",
    "1 2",
    "0x10",
    "1,5",
    "--1",
];

/// Tokens of the formats read (XML, TOML, JSON, CSV), inserted anywhere.
const TOKENS: [&str; 22] = [
    "<", ">", "/>", "\"", "=", "[", "]", "[[", "]]", "{", "}", ",", ":", "\n", "\r\n", "#", "'", "\\", "null", "true",
    "[]", "\u{e9}",
];

/// The header of a safetensors file (its first 8 + n bytes, n the little-endian u64 they
/// start with), if `data` has one: what a network reader parses, the rest being tensor data.
fn safetensors_header(data: &[u8]) -> Option<usize> {
    let n = u64::from_le_bytes(data.get(..8)?.try_into().ok()?);
    let end = usize::try_from(n).ok()?.checked_add(8)?;
    (end <= data.len()).then_some(end)
}

/// One random edit of `data`: a byte changed, a range deleted, duplicated or moved, a number
/// replaced by one of [`NUMBERS`], a token inserted, a line deleted or repeated, or a range
/// spliced in from a `donor` (another seed of the same target). In a safetensors file, three
/// edits in four fall in the header.
pub fn mutate(data: &mut Vec<u8>, donors: &[Vec<u8>], rng: &mut Rng) {
    let span = if rng.below(4) > 0 { safetensors_header(data).unwrap_or(data.len()) } else { data.len() };
    if span == 0 {
        data.extend_from_slice(TOKENS[rng.below(TOKENS.len())].as_bytes());
        return;
    }
    let at = rng.below(span);
    match rng.below(9) {
        0 => data[at] = rng.below(256) as u8,
        1 => {
            let end = (at + 1 + rng.below(40)).min(data.len());
            data.drain(at..end);
        }
        2 => {
            let end = (at + 1 + rng.below(200)).min(data.len());
            let piece = data[at..end].to_vec();
            let to = rng.below(data.len() + 1);
            data.splice(to..to, piece);
        }
        3 | 4 => {
            // The run of number characters at the next digit.
            if let Some(d) = data[at..].iter().position(u8::is_ascii_digit).map(|d| at + d) {
                let is_num = |b: &u8| b.is_ascii_digit() || matches!(b, b'.' | b'-' | b'+' | b'e' | b'E');
                let start = data[..d].iter().rposition(|b| !is_num(b)).map_or(0, |p| p + 1);
                let end = d + data[d..].iter().position(|b| !is_num(b)).unwrap_or(data.len() - d);
                data.splice(start..end, NUMBERS[rng.below(NUMBERS.len())].bytes());
            }
        }
        5 => {
            data.splice(at..at, TOKENS[rng.below(TOKENS.len())].bytes());
        }
        6 => {
            // The line around `at`, deleted or repeated.
            let start = data[..at].iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1);
            let end = data[at..].iter().position(|&b| b == b'\n').map_or(data.len(), |p| at + p + 1);
            if rng.below(2) == 0 {
                data.drain(start..end);
            } else {
                let line = data[start..end].to_vec();
                data.splice(end..end, line);
            }
        }
        7 => {
            let end = (at + 1 + rng.below(200)).min(data.len());
            let piece: Vec<u8> = data.drain(at..end).collect();
            let to = rng.below(data.len() + 1);
            data.splice(to..to, piece);
        }
        _ => {
            if donors.is_empty() {
                return;
            }
            let donor = &donors[rng.below(donors.len())];
            if donor.is_empty() {
                return;
            }
            let from = rng.below(donor.len());
            let piece = &donor[from..(from + 1 + rng.below(300)).min(donor.len())];
            let end = (at + rng.below(300)).min(data.len());
            data.splice(at..end, piece.iter().copied());
        }
    }
}
