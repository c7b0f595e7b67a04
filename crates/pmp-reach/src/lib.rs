//! # pmp-reach
//!
//! Covert reaching: a chain's tip to target positions or poses by PMP gestures, one at a time
//! or in parallel batches. A [`Reacher`] holds a model, its tip frame and [`ReachOptions`]
//! (mode, start posture, gains, gate duration, integrator, tolerances). Each
//! [`Reacher::reach`] builds one scene (position field, Rodrigues pose field in pose mode and
//! the range-of-motion barrier under one terminal gate), runs it without records and checks the
//! final posture by an independent forward kinematics: errors, joint limits, reached or not,
//! wall time. [`Reacher::reach_all`] runs a batch on all cores (rayon); [`run_batch`] does the
//! same for arbitrary scenes. [`random_reachable_targets`] makes reachable test targets and
//! [`Summary`] the success rate and timing percentiles of a batch.
//!
//! What lives where: `options` (what a reach takes and gives: [`ReachOptions`] with its one
//! `validate`, [`ReachResult`]), `target` (validated targets, random reachable ones), `reacher`
//! (the gestures, restarts and evaluation budgets), `batch` (thread pools), `summary`
//! (percentiles), `error`.
//!
//! ## Defaults
//!
//! Tuned on 1000 random reachable targets per robot (postures uniform inside the limits,
//! seed 1), start at mid-range, `pmp reach … --random 1000 --threads 1` on a 2-core machine
//! (µs depend on the machine; evaluations do not). With the settling integrator, the default
//! (the evaluations in brackets: the adaptive integrator, the earlier default; the µs of one
//! run on a slow day, when the adaptive Panda pose median read about 2× its idle 59 µs):
//!
//! | robot | mode | reached | median µs | p95 µs | median evaluations |
//! | --- | --- | --- | --- | --- | --- |
//! | Panda | pose | 100 % | 66 | 370 | 16 (67) |
//! | Panda | position | 100 % | 32 | 54 | 10 (29) |
//! | UR5 | pose | 100 % | 61 | 184 | 17 (64) |
//! | UR5 | position | 100 % | 42 | 62 | 13 (40) |
//! | iiwa 14 | pose | 99.9 % | 57 | 135 | 14 (62) |
//! | iiwa 14 | position | 100 % | 24 | 51 | 11 (36) |
//! | paper arm | pose | 99.8 % | 52 | 338 | 13 (57) |
//! | paper arm | position | 100 % | 37 | 154 | 10 (32) |
//!
//! A single gesture from mid-range (`attempts: 1`) reaches about 80 % of the Panda pose targets
//! (example-robot-data's Panda: 77.5 % settling, 80.2 % adaptive):
//! the misses are caught at joint limits (most) or converge slowly near the stretched-elbow
//! singularity; see [`Reacher::reach`] for how later attempts recover them.
//!
//! ```
//! use pmp_chain::Model;
//! use pmp_reach::{ReachOptions, Reacher, Summary};
//! let reacher = Reacher::new(Model::paper_arm(), "hand_tip", ReachOptions::default()).unwrap();
//! let targets = reacher.random_targets(8, 42).unwrap();
//! let summary = Summary::of(&reacher.reach_all(&targets));
//! println!("{:.0} % reached, median {:.0} µs", 100.0 * summary.success_rate, summary.median_micros);
//! ```

#![warn(missing_docs)]

mod batch;
mod error;
mod options;
mod reacher;
mod summary;
mod target;

pub use batch::{run_batch, with_threads};
pub use error::{ReachError, TargetError};
pub use options::{Mode, ReachOptions, ReachResult, Start, TUNED_GAINS};
/// The gains type, shared with the paper's figures ([`Gains::PAPER`]); the reach's own
/// defaults are [`TUNED_GAINS`].
pub use pmp_field::Gains;
pub use reacher::{
    NEAREST_RESTARTS, REFINE_ORIENTATION_RAD, REFINE_POSITION_M, REFINE_STIFFNESS, RESTART_LIBRARY, RESTART_SPREAD,
    ReachWork, Reacher,
};
pub use summary::{Summary, median, percentile};
pub use target::{ORTHONORMAL_TOLERANCE, SplitMix64, Target, random_reachable_targets};
