//! Fields between two bodies: they read both bodies' states and add torques to each.

use nalgebra::{DMatrix, Matrix6xX};

use crate::{Clock, FieldError, GateId, State};

/// Which body of a coupled pair a call is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The first body of the pair (`a`).
    A,
    /// The second body (`b`).
    B,
}

/// A force field between two bodies of a scene: two arms kept apart, an object handed over,
/// two hands held a fixed distance apart. It sees both bodies' kinematics and adds torques to
/// both, each through its own body's Jacobian.
///
/// It is the two-body sibling of [`Field`](crate::Field), with the same contract: cheap,
/// deterministic, allocation-free. The scheduler gates its torques with one Γ, like a field's,
/// and spreads each body's share with that body's compliance. Scenes of more bodies bind one
/// coupling per pair.
///
/// **Stiffness.** An implicit integrator solves each body's stage on its own, so a coupling
/// gives only the diagonal blocks of its stiffness, −∂τ_a/∂q_a and −∂τ_b/∂q_b (Gauss–Newton
/// parts suffice). The cross blocks are left out; the integrator is a W-method, which keeps its
/// order with any approximation of the Jacobian.
pub trait CouplingField: Send + Sync + std::fmt::Debug {
    /// A short name for records and messages.
    fn name(&self) -> &str;

    /// Called once when a gesture starts, before any evaluation.
    fn begin(&mut self, a: &State, b: &State) -> Result<(), FieldError> {
        let _ = (a, b);
        Ok(())
    }

    /// τ_a += the torques on body `a`, τ_b += those on body `b`.
    fn add_torques(
        &self,
        a: &State,
        b: &State,
        clock: &Clock,
        tau_a: &mut [f64],
        tau_b: &mut [f64],
    ) -> Result<(), FieldError>;

    /// H += the stiffness block of body `side` (as [`Field::add_stiffness`](crate::Field::add_stiffness);
    /// `jacobian` is a 6×dof scratch buffer of that body). The default adds nothing.
    fn add_stiffness(
        &self,
        a: &State,
        b: &State,
        clock: &Clock,
        side: Side,
        jacobian: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        let _ = (a, b, clock, side, jacobian, h);
    }

    /// out += H v for body `side`'s block, without forming it (as
    /// [`Field::add_stiffness_product`](crate::Field::add_stiffness_product)). Return `false`
    /// (the default) if not provided.
    fn add_stiffness_product(&self, a: &State, b: &State, clock: &Clock, side: Side, v: &[f64], out: &mut [f64]) -> bool {
        let _ = (a, b, clock, side, v, out);
        false
    }

    /// The gates this field depends on besides the one it is bound to.
    fn gates(&self) -> Vec<GateId> {
        Vec::new()
    }
}
