//! # pmp — gesture formation with the Passive Motion Paradigm
//!
//! The facade crate: re-exports the layers and reproduces the paper's figures.
//!
//! * [`chain`]: kinematic trees, forward kinematics, Jacobian products (pmp-chain);
//! * [`field`]: the field trait and the built-in fields (pmp-field);
//! * [`synergy`]: gates, scenes, integrators, records and analysis (pmp-synergy);
//! * [`figures`]: the paper's Figs. 2–9 as functions returning their numbers.

pub use pmp_chain as chain;
pub use pmp_field as field;
pub use pmp_synergy as synergy;

pub mod figures;

/// The names most programs need.
pub mod prelude {
    pub use pmp_chain::{Data, FrameId, Model, Pose};
    pub use pmp_field::{
        Field, GateId, Goal, GoalPath, Interpolation, MovingTarget, PoseField, PositionField, PostureField,
        RangeOfMotion, Stiffness, Waypoints,
    };
    pub use pmp_synergy::{Compliance, FieldId, Gate, Integrator, Retiming, RunOptions, Scene, Simulation};
}
