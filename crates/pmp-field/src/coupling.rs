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
/// **Stiffness.** The coupling's stiffness H = −∂(τ_a, τ_b)/∂(q_a, q_b) is given by blocks
/// (Gauss–Newton parts suffice, symmetric positive semi-definite as a whole): the diagonal
/// blocks with [`add_stiffness`](Self::add_stiffness) and the cross block H_ab with
/// [`add_cross_stiffness`](Self::add_cross_stiffness) (H_ba = H_abᵀ). The adaptive integrator
/// factors coupled bodies together with all of them; Euler's saturation rate and matrix-free
/// (long-chain) stages use the diagonal blocks.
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

    /// H_ab += the cross block −∂τ_a/∂q_b (dof_a × dof_b); `jac_a`, `jac_b` are 6×dof scratch
    /// buffers of each body. The default adds nothing (the bodies are then stiff only within
    /// themselves, which the integrator tolerates at the cost of smaller steps).
    #[allow(clippy::too_many_arguments)]
    fn add_cross_stiffness(
        &self,
        a: &State,
        b: &State,
        clock: &Clock,
        jac_a: &mut Matrix6xX<f64>,
        jac_b: &mut Matrix6xX<f64>,
        h_ab: &mut DMatrix<f64>,
    ) {
        let _ = (a, b, clock, jac_a, jac_b, h_ab);
    }

    /// out += H v for body `side`'s block, without forming it (as
    /// [`Field::add_stiffness_product`](crate::Field::add_stiffness_product)). Return `false`
    /// (the default) if not provided.
    fn add_stiffness_product(
        &self,
        a: &State,
        b: &State,
        clock: &Clock,
        side: Side,
        v: &[f64],
        out: &mut [f64],
    ) -> bool {
        let _ = (a, b, clock, side, v, out);
        false
    }

    /// The gates this field depends on besides the one it is bound to.
    fn gates(&self) -> Vec<GateId> {
        Vec::new()
    }
}
