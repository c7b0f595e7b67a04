//! `pmp learn ROBOT [--base B] --tip T --samples N [--hidden 64,64] [--noise SIGMA] [--seed S]
//! [--output position|rotation] [--ranges-deg "lo:hi,…"] [--seconds MAX] [--test-samples N]
//! --out FILE [--json]`.
//!
//! The learned forward model of the paper's appendix A3 (pmp-neural): babbles on the chain's
//! forward kinematics (pseudo-random smooth movements within the joint ranges, or within
//! `--ranges-deg`), trains a feed-forward network on the recorded (q, x) pairs, measures it on
//! postures drawn uniformly within the full joint limits and saves it (safetensors). A scenario's
//! `position` or `pose` task then uses it with `network = "FILE"`.

use std::fmt::Write;
use std::path::PathBuf;
use std::time::Instant;

use pmp_chain::{JointKind, Model};
use pmp_neural::{Babbling, ModelSource, Network, Output, Source, Training, evaluate};
use serde::Serialize;

use pmp_urdf::RobotChain;

use crate::CliError;
use crate::lists::{RANGE, WIDTH};
use crate::output::emit;
use crate::progress;
use crate::robot_arg::{self, ChainArgs};

/// The long help.
pub const LONG_ABOUT: &str = "\
Learn a chain's forward model by babbling (the paper's appendix A3) and save the network.

The chain's tip is measured (its position, or its rotation matrix with --output rotation) at
--samples postures of a smooth pseudo-random walk of every joint within its range (or within
--ranges-deg), with optional Gaussian measurement noise; a feed-forward network with the
--hidden widths is trained on them (Adam, then Gauss–Newton, early stopping on a held-out 10 %)
within --seconds. The network is then measured on --test-samples postures drawn uniformly within the
FULL joint limits, not the babbling ranges: a network babbled on a region extrapolates outside
it, so its test error is large while it is precise inside the region (see the validation
error, held-out babbling samples). The file (safetensors, f64) keeps the architecture, the
joint names, the frame and these numbers; a scenario task uses it with network = \"FILE\".

Errors are Euclidean norms of the output error: metres for positions, the Frobenius norm of
the 3x3 rotation-matrix error (no unit) for rotations.";

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum OutputArg {
    Position,
    Rotation,
}

#[derive(clap::Args)]
#[command(mut_args(robot_arg::help("tip", "Tip link (or frame) whose position or rotation the network learns")))]
pub struct Args {
    #[command(flatten)]
    chain: ChainArgs,
    /// Babbling samples (q, x) to record and train on (at least 2).
    #[arg(long, value_name = "N")]
    samples: usize,
    /// Hidden layer widths, comma-separated (each at least 1).
    #[arg(long, default_value = "64,64", value_name = "W1,W2,…", value_delimiter = ',', value_parser = WIDTH)]
    hidden: Vec<usize>,
    /// σ of the Gaussian noise added to every measured coordinate (m for positions; ≥ 0).
    #[arg(long, default_value_t = 0.0, value_name = "SIGMA", allow_hyphen_values = true)]
    noise: f64,
    /// Seed of babbling, of the training split and initial weights (test postures use another
    /// stream derived from it).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// What the network predicts of the tip.
    #[arg(long, value_enum, default_value = "position")]
    output: OutputArg,
    /// Babble within these ranges instead of the full joint limits: one lo:hi pair per degree
    /// of freedom, base to tip (deg; m for a prismatic joint), e.g. "-10:20,0:30,…". A pair
    /// reaching past a limit is clipped to it (with a warning); one wholly outside is an error.
    #[arg(long, value_name = "LO:HI,…", value_delimiter = ',', value_parser = RANGE, allow_hyphen_values = true)]
    ranges_deg: Option<Vec<(f64, f64)>>,
    /// Wall-clock budget of the training (s).
    #[arg(long, default_value_t = 110.0, value_name = "MAX", allow_hyphen_values = true)]
    seconds: f64,
    /// Test postures, drawn uniformly within the full joint limits (not the babbling ranges).
    #[arg(long, default_value_t = 20_000, value_name = "N")]
    test_samples: usize,
    /// The network file to write (safetensors).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Print one JSON object: {"samples", "train_rms_m", "test_rms_m", "max_test_error_m",
    /// "seconds" (babbling and training wall time), "architecture"}.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct JsonOutput {
    samples: usize,
    train_rms_m: f64,
    test_rms_m: f64,
    max_test_error_m: f64,
    seconds: f64,
    architecture: String,
}

/// Babbling ranges (rad, m), one per DoF, and warnings about the pairs clipped to the limits.
type Clipped = (Vec<(f64, f64)>, Vec<String>);

/// A conversion between how a joint value is written (deg, m) and its SI value (rad, m).
type Convert = fn(f64) -> f64;

/// `--ranges-deg`: one `lo:hi` pair per DoF (deg; m for prismatic joints), clipped to `limits`
/// (rad, m). Returns the ranges (rad, m) and the warnings about clipped pairs.
fn clip_ranges(pairs: &[(f64, f64)], model: &Model, limits: &[(f64, f64)]) -> Result<Clipped, CliError> {
    robot_arg::one_per_dof(model, "--ranges-deg", pairs.len(), "pair")?;
    let mut ranges = Vec::new();
    let mut warnings = Vec::new();
    for ((&(lo, hi), &(lower, upper)), variable) in pairs.iter().zip(limits).zip(model.variables()) {
        let name = &variable.name;
        // Revolute values are written in degrees, prismatic ones in metres.
        let (to_si, from_si, u): (Convert, Convert, &str) = match variable.kind {
            JointKind::Revolute => (f64::to_radians, f64::to_degrees, "deg"),
            JointKind::Prismatic => (|x| x, |x| x, "m"),
        };
        let (lo_si, hi_si) = (to_si(lo), to_si(hi));
        // A hair of slack: a limit written in degrees converts back to the radian limit ± 1 ulp.
        let slack = 1e-9;
        if hi_si < lower - slack || lo_si > upper + slack {
            return Err(CliError::Message(format!(
                "--ranges-deg, joint `{name}`: {lo}:{hi} {u} is outside its limits [{:.3}, {:.3}] {u}",
                from_si(lower),
                from_si(upper)
            )));
        }
        let clipped = (lo_si.max(lower), hi_si.min(upper));
        if lo_si < lower - slack || hi_si > upper + slack {
            warnings.push(format!(
                "--ranges-deg, joint `{name}`: {lo}:{hi} {u} clipped to its limits, {:.3}:{:.3} {u}",
                from_si(clipped.0),
                from_si(clipped.1)
            ));
        }
        ranges.push(clipped);
    }
    Ok((ranges, warnings))
}

fn unit(output: Output) -> &'static str {
    match output {
        Output::Position => "m",
        Output::Rotation => "(rotation-matrix norm)",
    }
}

pub fn run(args: &Args) -> Result<(), CliError> {
    // Options first: a bad one must not cost a babbling run.
    if args.samples < 2 {
        return Err(CliError::Message(format!("--samples {}: training needs at least 2 samples", args.samples)));
    }
    if !(args.noise.is_finite() && args.noise >= 0.0) {
        return Err(CliError::Message(format!("--noise {}: σ must be finite and ≥ 0", args.noise)));
    }
    if !(args.seconds.is_finite() && args.seconds > 0.0) {
        return Err(CliError::Message(format!(
            "--seconds {}: the training budget must be finite and positive",
            args.seconds
        )));
    }
    if args.test_samples == 0 {
        return Err(CliError::Message("--test-samples 0: the test needs at least one posture".to_owned()));
    }
    if let Some(parent) = args.out.parent().filter(|p| !p.as_os_str().is_empty())
        && !parent.is_dir()
    {
        return Err(CliError::Message(format!("--out: the folder `{}` does not exist", parent.display())));
    }

    let RobotChain { model, warnings } = args.chain.load()?;
    if model.dof() == 0 {
        return Err(CliError::Message(format!(
            "the chain to `{}` has no degrees of freedom: nothing to learn",
            args.chain.tip
        )));
    }
    let output = match args.output {
        OutputArg::Position => Output::Position,
        OutputArg::Rotation => Output::Rotation,
    };
    let mut source = ModelSource::new(model.clone(), &args.chain.tip, output)?;
    let (ranges, clipped) = match &args.ranges_deg {
        Some(pairs) => {
            let (r, w) = clip_ranges(pairs, &model, source.ranges())?;
            (Some(r), w)
        }
        None => (None, Vec::new()),
    };
    robot_arg::print_warnings(&args.chain.robot, &warnings);
    for w in &clipped {
        eprintln!("pmp: warning: {w}");
    }

    let started = Instant::now();
    let babbling =
        Babbling { samples: args.samples, seed: args.seed, noise: args.noise, ranges, ..Babbling::default() };
    let spinner = progress::spinner(&format!("babbling {} samples", args.samples), args.json);
    let learned = (|| {
        let data = babbling.run(&mut source)?;
        let babbled = started.elapsed().as_secs_f64();
        spinner.set_message(format!("training (at most {} s)", args.seconds));
        let training =
            Training { hidden: args.hidden.clone(), max_seconds: args.seconds, seed: args.seed, ..Training::default() };
        let mut network = training.train(&data)?;
        let seconds = started.elapsed().as_secs_f64();
        spinner.set_message(format!("testing on {}", robot_arg::plural(args.test_samples, "posture")));
        // The test postures: another stream than the babbling's (same seed, complemented).
        let (test_rms, max_test) = evaluate(&mut network, &mut source, args.test_samples, !args.seed)?;
        Ok::<_, CliError>((network, babbled, seconds, test_rms, max_test))
    })();
    spinner.finish_and_clear();
    let (network, babbled, seconds, test_rms, max_test) = learned?;
    network.save(&args.out)?;

    let report = network.report().ok_or_else(|| CliError::Message("training gave no report".to_owned()))?;
    let architecture = network.architecture().describe();
    if args.json {
        let out = JsonOutput {
            samples: report.samples,
            train_rms_m: report.train_rms,
            test_rms_m: test_rms,
            max_test_error_m: max_test,
            seconds,
            architecture,
        };
        let json = serde_json::to_string(&out).map_err(|e| CliError::Message(format!("cannot write JSON: {e}")))?;
        emit(&(json + "\n"))
    } else {
        emit(&summary(args, &network, &source, babbling.ranges.as_deref(), (test_rms, max_test), (babbled, seconds)))
    }
}

/// The human summary.
fn summary(
    args: &Args,
    network: &Network,
    source: &ModelSource,
    ranges: Option<&[(f64, f64)]>,
    (test_rms, max_test): (f64, f64),
    (babbled, seconds): (f64, f64),
) -> String {
    let u = unit(network.architecture().output);
    let mut s = String::new();
    let r = network.report().expect("a trained network has a report");
    let region = match ranges {
        None => "within the joint limits".to_owned(),
        Some(ranges) => {
            let pairs: Vec<String> = ranges
                .iter()
                .zip(source.model().variables())
                .map(|((lo, hi), v)| match v.kind {
                    JointKind::Revolute => format!("{:.1}:{:.1}", lo.to_degrees(), hi.to_degrees()),
                    JointKind::Prismatic => format!("{lo:.3}:{hi:.3} m"),
                })
                .collect();
            format!("within {} (deg)", pairs.join(","))
        }
    };
    let _ = writeln!(
        s,
        "babbled {} samples of `{}` on {} {region} in {babbled:.2} s (noise σ = {} {u})",
        r.samples,
        source.frame(),
        args.chain.robot,
        args.noise
    );
    let _ = writeln!(
        s,
        "trained {} ({} parameters) in {:.2} s: {} epochs/iterations, best at {}",
        network.architecture().describe(),
        network.architecture().parameters(),
        r.seconds,
        r.epochs,
        r.best_epoch
    );
    let _ = writeln!(
        s,
        "  train RMS {:.3e} {u}, validation RMS {:.3e} {u} (held-out babbling samples)",
        r.train_rms, r.validation_rms
    );
    let _ = writeln!(
        s,
        "  test RMS {test_rms:.3e} {u}, max {max_test:.3e} {u} ({} uniform within the full joint limits)",
        robot_arg::plural(args.test_samples, "posture")
    );
    let _ = writeln!(s, "wrote {} ({seconds:.2} s babbling and training)", args.out.display());
    s
}
