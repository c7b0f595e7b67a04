//! # pmp-scenario
//!
//! Scenario files: a gesture described in TOML (bodies, gates, tasks, obstacles, changes of
//! goal, integrator, duration), checked, built into a [`Simulation`](pmp_synergy::Simulation)
//! and run. `scenarios/README.md` documents the format with an annotated example; the `pmp run`
//! command is a thin shell over this crate.
//!
//! Plain data in, plain data out:
//! - in: a file ([`load`], [`run_file`]) or TOML text with the folder its relative paths are
//!   resolved against ([`Scenario::from_toml_str`], [`run_str`]);
//! - [`Scenario::build`] checks the meaning and returns a [`Built`] simulation;
//!   [`Built::run`] runs it and measures every body's clearance on the record;
//! - out: a [`ScenarioRun`] with the outcome (record and report), the clearances and what a
//!   figure needs (gate names, via points, obstacles, event times, deadlines), and the text of
//!   report.json and record.csv, or the record as named columns
//!   ([`ScenarioRun::record_columns`], with record.csv's headers).
//!
//! ## What lives where
//!
//! - [`format`](mod@format): the file as serde types, nothing else (one struct per task kind,
//!   so that a key of another kind is refused by the parser);
//! - `check`: the value checks every part shares (finite, positive, points, degrees, rotations);
//! - `build/`: a checked scene, one file per part (gates, bodies, goals, networks, one function
//!   per task kind, world, events);
//! - `run`, `clearance`, `holding`, `handover`, [`report`]: running it, measuring clearances
//!   (a tool's shape counting while it is held) and hand-overs, writing the data files;
//! - [`trajectory`](mod@trajectory): the gesture resampled for a robot's controller
//!   ([`ScenarioRun::trajectory`]), written as CSV or as ROS 2 `JointTrajectory` JSON.
//!
//! Errors are [`ScenarioError`]s whose text is what `pmp run` prints: a key path such as
//! `tasks[1].frame` and what is wrong with it, prefixed by the file's name when the scenario
//! came from a file.
//!
//! ## No pictures here
//!
//! gesture.png (pmp-viz) and gesture.rrd (rerun) stay in the `pmp` command line. They are
//! presentations of the data this crate returns, not part of the format: a library user (or
//! Python, with its own plotting) should not build plotters, a bundled font or the rerun SDK
//! (hundreds of crates, pinned to a rustc) to load and run a scenario. The figure code also
//! serves `pmp figures`, which is not about scenario files.
//!
//! ```
//! let text = r#"
//! [[bodies]]
//! name = "arm"
//! robot = "builtin:paper-arm"
//!
//! [[gates]]
//! name = "reach"
//! duration = 1.0
//!
//! [[tasks]]
//! body = "arm"
//! kind = "position"
//! frame = "hand_tip"
//! gate = "reach"
//! goal_offset = [0.05, 0.0, 0.0]
//! "#;
//! let run = pmp_scenario::run_str(text, std::path::Path::new(".")).unwrap();
//! assert!(run.outcome.report.reached);
//! let columns = run.record_columns();
//! assert_eq!(columns[0].0, "t_s");
//! ```

#![warn(missing_docs)]

mod balance;
mod build;
mod check;
mod clearance;
mod error;
mod explain;
pub mod format;
mod handover;
mod holding;
mod lines;
pub mod report;
mod run;
pub mod trajectory;

pub use balance::BalanceMeasure;
pub use build::{Annotations, BarrierNote, Built, ExtraField, MakeField, ReachNote, TaskNote, build_world};
pub use clearance::{BodyClearance, Closest, Watch, WatchedBody};
pub use error::ScenarioError;
pub use explain::{Verdict, Why};
pub use format::{
    BodySpec, EventSpec, GateSpec, GatingSpec, GeometrySpec, IntegratorSpec, InterpolationSpec, LimitsSpec,
    ObstacleSpec, PerJoint, PolicySpec, Scenario, ShapeSpec, TaskKindSpec, TaskSpec, TimingSpec, Tolerances, load,
};
pub use handover::HandOver;
pub use holding::Holding;
pub use run::{ScenarioRun, run, run_file, run_str};

/// Something a scenario says that runs but is probably not what was meant (a start posture
/// outside the joint ranges, a goal beyond reach, a run cut before its deadline…), or a URDF
/// defect that was read past. `pmp run` prints each as `warning: KEY: MESSAGE`; report.json
/// lists them under `warnings`.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// What kind of slip, as report.json spells it (scenarios/README.md lists them): `urdf`,
    /// `joint_outside_limits`, `goal_beyond_reach`, `duration_before_deadline`, `no_obstacles`,
    /// `frame_past_tip`, `near_half_turn`, `grip_kept_apart`; after the run, `zmp_outside` and
    /// `handover_gap`.
    pub kind: &'static str,
    /// The key it is about, such as `bodies[0].q0_deg` or `tasks[1].goal`.
    pub key: String,
    /// What is wrong and what to change, in a sentence or two.
    pub message: String,
    /// The key's line in the scenario's text, when it is written there.
    pub line: Option<usize>,
}

impl Warning {
    pub(crate) fn new(kind: &'static str, key: impl Into<String>, message: impl Into<String>) -> Self {
        Self { kind, key: key.into(), message: message.into(), line: None }
    }
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.line {
            Some(l) => write!(f, "{} (line {l}): {}", self.key, self.message),
            None => write!(f, "{}: {}", self.key, self.message),
        }
    }
}
