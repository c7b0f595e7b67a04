//! # pmp-field
//!
//! A PMP **field** turns a task (reach a point, hold a pose, stay inside the joint ranges,
//! keep off a table, …) into joint torques: it computes a task-space force from the current
//! state and pulls it back through the transpose Jacobian (Eq. 5). The scheduler
//! (`pmp-synergy`) sums the torques of all fields bound to a gate, gates them with Γ(t) and
//! spreads them with the compliance C (Eqs. 11, 18).
//!
//! Implement [`Field`] for a new task: only [`Field::add_torques`] is required. A field may
//! act at any point of any link (obstacle distance) and may use a task space that is not the
//! chain's own forward kinematics (a learned forward model). `examples/custom_field.rs`
//! shows both. A field that gives its stiffness (for implicit steps and Euler's saturation)
//! says once in which forms ([`Field::stiffness_forms`]: dense, products, factors); every
//! compute call gets the field's per-simulation scratch, a [`FieldWork`]
//! ([`Field::make_work`]). A [`CouplingField`] acts between two bodies (two arms kept apart)
//! and sees them as one [`Pair`].
//!
//! Block A of the paper (the moving target, Eqs. 4 and 16) is a [`MovingTarget`]. Its value is
//! an exact function of the progress σ of its gates, so no integrator ever approximates it.
//! Strokes are superposed as displacements (Figs. 3–4).
//!
//! What lives where: `context` (gate ids, the [`Clock`], a body's [`State`], [`FieldError`]:
//! what fields and targets are evaluated with), `field` (the [`Field`] trait, its
//! [`StiffnessForms`] and [`FieldWork`]), `coupling` (the two-body trait), `target` (block A),
//! `builtin` (the paper's fields), `balance` ([`BalanceField`]: the centre of mass's ground
//! projection kept inside the support polygon, §6), `barrier` (the barrier law the constraint
//! fields share, [`barrier_force`]), `factors` (the factored stiffness D + Lᵀ S L), `gains` (the
//! six gains of a reach and their one check), `push` (the goals' [`Push`] that a constraint near
//! its limit yields to), `reference` (where a pose task measures ρ from).

mod balance;
mod barrier;
mod builtin;
mod centre;
mod context;
mod coupling;
mod factors;
mod field;
mod gains;
mod push;
mod reference;
mod target;

pub use balance::{BalanceField, convex_hull_2d};
pub use barrier::{barrier_force, barrier_hold, barrier_potential};
pub use builtin::{PoseField, PositionField, PostureField, RangeOfMotion};
pub use centre::CentreOfMassField;
pub use context::{Clock, FieldError, GateId, Gating, State};
pub use coupling::{CouplingField, Pair, Side};
pub use factors::StiffnessFactors;
pub use field::{Field, FieldWork, StiffnessForms, TaskKind, TaskSample};
pub use gains::Gains;
pub use push::Push;
pub use reference::PoseFrame;
pub use target::{Goal, GoalPath, Interpolation, MovingTarget, Stiffness, Stroke, Waypoints};
