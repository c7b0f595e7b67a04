//! # pmp-chain
//!
//! The kinematic core of pmp: an immutable [`Model`] of an arbitrary-DoF kinematic **tree**
//! and a reusable [`Data`] workspace, following Pinocchio's split. One call to
//! [`Data::update`] computes, in O(n) and without allocating, every joint's world origin and
//! axis and every frame's pose. Everything PMP needs is then a cheap product read off `Data`:
//!
//! * τ += Jᵀ F for a force at any point of any frame ([`Data::add_force_torques`], Eq. 5),
//! * τ += J_ωᵀ M for a moment ([`Data::add_moment_torques`]),
//! * ẋ = J q̇ ([`Data::point_velocity`], [`Data::angular_velocity`], Eq. 6),
//!
//! none of which forms J. With mass properties ([`Inertial`], one per moving body, links on
//! fixed joints lumped in), [`rnea`] gives the inverse dynamics τ = M(q) q̈ + C(q, q̇) q̇ + g(q)
//! on the same `Data`, also allocation-free ([`gravity_torques`] at rest), and the whole model's
//! centre of mass with J_comᵀ F and J_com q̇ ([`CenterOfMass`], a workspace beside `Data`; the
//! links fixed to the base count,
//! [`Model::base_inertial`]; Pinocchio's `centerOfMass` and `jacobianCenterOfMass` to 1e-16 on
//! Talos, G1, Solo12 and ANYmal, `crates/pmp-py/tests/test_com.py`). Each configuration
//! variable carries optional velocity and effort limits ([`Variable`], [`Model::velocity_limits`],
//! [`Model::effort_limits`]); a URDF's 0 reads as "not given".
//!
//! The full 6×n Jacobian ([`Data::jacobian`]) exists for tests and
//! baselines. [`rotation`] holds the Rodrigues vector of Eqs. 13–15 and the rate matrix that
//! gives the pose Jacobian J_ρ of Eq. A26. [`Model::paper_arm`] is the 7-DoF arm of appendix A2;
//! [`synthetic`] makes chains of any length for scaling benchmarks.
//!
//! ```
//! use pmp_chain::{Model, Data};
//! let arm = Model::paper_arm();
//! let hand = arm.frame_id("hand_tip").unwrap();
//! let mut data = Data::new(&arm);
//! data.update(&arm, &[0.1, 0.2, 0.3, 1.0, 0.0, 0.1, 0.2]).unwrap();
//! let p = data.frame_pose(hand).translation.vector;
//! let mut tau = [0.0; 7];
//! data.add_force_torques(&arm, hand, &p.into(), &nalgebra::Vector3::new(0.0, 0.0, 1.0), &mut tau);
//! ```

mod builder;
mod com;
mod data;
mod dynamics;
mod error;
mod inertial;
mod model;
pub mod names;
mod option;
mod paper_arm;
pub mod rotation;
pub mod synthetic;

pub use builder::{JointSpec, ModelBuilder};
pub use com::CenterOfMass;
pub use data::Data;
pub use dynamics::{gravity_torques, rnea, rnea_reaction};
pub use error::ChainError;
pub use inertial::Inertial;
pub use model::{FrameId, JointKind, Limits, Model, Variable};
pub use option::OptionError;
pub use paper_arm::{PAPER_ARM_DOF, PAPER_L1, PAPER_L2, PAPER_L3, PaperArmDimensions};

/// Rigid transform used throughout: a rotation matrix and a translation (nalgebra).
pub type Pose = nalgebra::IsometryMatrix3<f64>;
