//! # pmp-synergy
//!
//! The PMP scheduler. A [`Scene`] holds **bodies** (an arm, two arms, a tree with a shared
//! torso, a free point), **gates** (the terminal attractor Γ of appendix A1, as data), and
//! **fields** bound to gates. A [`Simulation`] integrates the synergy
//! q̇_b = C_b Σ_g Γ_g(t) Σ_{f∈g} τ_f (Eqs. 11, 18). Use [`Simulation::step`] in a control
//! loop (allocation-free), or [`Simulation::run`] for a covert simulation that returns a
//! [`Record`] and an honest [`Report`]. [`Simulation::retarget`] changes a task's goal in
//! mid-gesture (a partner moved the cup), at once or at a scheduled time
//! ([`Simulation::schedule`]). [`analysis`] measures what came out: speed, curvature, the power
//! law, peak timing.
//!
//! What lives where: `gate` (Γ and the minimum-jerk polynomial it is checked against), `scene`
//! (bodies, compliances, fields bound to gates), `sim/` (running a scene: evaluation, the two
//! integrators each with its workspace, gate events, records, the end report; its module doc
//! has the map), `record` and `report` (what a run gives back), `trajectory` (a record
//! resampled at a fixed rate for a robot's controller), `limits` and `rates` (a body's rate
//! limits and how much of them a record used), `stance` (the ground's push shared between the
//! feet, for the effort limits of a body standing on more than its root), `lu`, `krylov`,
//! `woodbury` and `cluster` (the linear algebra of the implicit stages), `error` (one enum, the
//! failing step's cause kept as its source).

pub mod analysis;
mod cluster;
mod controller;
mod error;
mod gate;
mod krylov;
mod limits;
mod lu;
mod rates;
mod record;
mod report;
mod scene;
mod sim;
mod stance;
mod trajectory;
mod woodbury;

pub use controller::{Command, Controller, ControllerOptions};
pub use error::{StepError, SynergyError};
pub use gate::{Gate, GateError, MAX_GATE_TIME, MAX_STROKES, min_jerk};
pub use limits::{DEFAULT_SPEED_CEILING, LimitKind, LimitUse, RateLimits, SPEED_CEILING_FACTOR};
pub use rates::{CentreOfMass, centre_of_mass_path, limit_use, zero_moment_point, zmp_stretch};
pub use record::{BodySample, FieldInfo, Record, Sample, TaskTrace};
pub use report::{BodyReport, LimitBound, Report, Stats, TaskReport, TimingReport};
pub use scene::{Body, BodyId, Compliance, FieldId, Scene};
pub use sim::{Integrator, Interrupt, Outcome, Retiming, RunOptions, Simulation, Timing};
pub use stance::{Foot, Stance};
pub use trajectory::{JointTrajectory, Trajectory, TrajectoryError, TrajectoryJoint};
