//! Fields between two bodies: they read both bodies' states and add torques to each.

use nalgebra::{DMatrix, Matrix6xX};
use pmp_chain::{FrameId, Model};

use crate::{Clock, FieldError, FieldWork, GateId, Gating, State, StiffnessForms};

/// The two bodies' states a coupling sees, each with its kinematics current.
#[derive(Debug, Clone, Copy)]
pub struct Pair<'a> {
    /// Body `a` (the coupling's first body).
    pub a: State<'a>,
    /// Body `b`.
    pub b: State<'a>,
}

impl<'a> Pair<'a> {
    /// The state of body `side`.
    pub fn side(&self, side: Side) -> &State<'a> {
        match side {
            Side::A => &self.a,
            Side::B => &self.b,
        }
    }
}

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
///
/// **The trait's shape.** Every call sees both bodies as one [`Pair`] (`pair.a`, `pair.b`;
/// an implementation may destructure it in its signature, `Pair { a, b }: &Pair`), and its
/// workspace as `&mut FieldWork` ([`make_work`](Self::make_work)). Capabilities are asked once
/// ([`stiffness_forms`](Self::stiffness_forms)); `add_stiffness_product` returns `()`. (Before,
/// every method took `a: &State, b: &State`, and `add_cross_stiffness` took seven arguments.)
pub trait CouplingField: Send + Sync + std::fmt::Debug {
    /// A short name for records and messages.
    fn name(&self) -> &str;

    /// How its gate drives it ([`Gating`]): a field between bodies is usually a constraint
    /// (keeping them apart), [`Gating::Paced`].
    fn gating(&self) -> Gating;

    /// Which forms of its diagonal blocks' stiffness the coupling gives, asked once per
    /// simulation (as [`Field::stiffness_forms`](crate::Field::stiffness_forms)). Only
    /// [`products`](StiffnessForms::products) is read: a coupling has no factored form. The
    /// default is [`StiffnessForms::Dense`].
    fn stiffness_forms(&self) -> StiffnessForms {
        StiffnessForms::Dense
    }

    /// The coupling's workspace for one simulation of bodies of models `a` and `b`, made once
    /// (as [`Field::make_work`](crate::Field::make_work)). The default is empty.
    fn make_work(&self, a: &Model, b: &Model) -> FieldWork {
        let _ = (a, b);
        FieldWork::default()
    }

    /// Called once when a gesture starts, before any evaluation.
    fn begin(&mut self, pair: &Pair) -> Result<(), FieldError> {
        let _ = pair;
        Ok(())
    }

    /// τ_a += the torques on body `a`, τ_b += those on body `b`.
    fn add_torques(
        &self,
        pair: &Pair,
        clock: &Clock,
        work: &mut FieldWork,
        tau_a: &mut [f64],
        tau_b: &mut [f64],
    ) -> Result<(), FieldError>;

    /// H += the stiffness block of body `side` (as [`Field::add_stiffness`](crate::Field::add_stiffness);
    /// `jacobian` is a 6×dof scratch buffer of that body). The default adds nothing.
    fn add_stiffness(
        &self,
        pair: &Pair,
        clock: &Clock,
        work: &mut FieldWork,
        side: Side,
        jacobian: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        let _ = (pair, clock, work, side, jacobian, h);
    }

    /// H_ab += the cross block −∂τ_a/∂q_b (dof_a × dof_b); `jac_a`, `jac_b` are 6×dof scratch
    /// buffers of each body. The default adds nothing (the bodies are then stiff only within
    /// themselves, which the integrator tolerates at the cost of smaller steps).
    fn add_cross_stiffness(
        &self,
        pair: &Pair,
        clock: &Clock,
        work: &mut FieldWork,
        jac_a: &mut Matrix6xX<f64>,
        jac_b: &mut Matrix6xX<f64>,
        h_ab: &mut DMatrix<f64>,
    ) {
        let _ = (pair, clock, work, jac_a, jac_b, h_ab);
    }

    /// out += H v for body `side`'s block, without forming it (as
    /// [`Field::add_stiffness_product`](crate::Field::add_stiffness_product)). Called only if
    /// [`stiffness_forms`](Self::stiffness_forms) says [`products`](StiffnessForms::products).
    /// The default adds nothing.
    fn add_stiffness_product(
        &self,
        pair: &Pair,
        clock: &Clock,
        work: &mut FieldWork,
        side: Side,
        v: &[f64],
        out: &mut [f64],
    ) {
        let _ = (pair, clock, work, side, v, out);
    }

    /// The gates this field depends on besides the one it is bound to.
    fn gates(&self) -> Vec<GateId> {
        Vec::new()
    }

    /// Takes up or puts down the shapes body `side` has on `frame` (a tool handed over), as
    /// [`Field::carry`](crate::Field::carry): returns whether any shape changed, and the caller
    /// then makes the coupling a fresh workspace. The default has no shapes: `false`.
    fn carry(&mut self, side: Side, frame: FrameId, carried: bool) -> bool {
        let _ = (side, frame, carried);
        false
    }

    /// The coupling as built, before a gesture is run again from its start: every shape
    /// carried (as [`Field::reset`](crate::Field::reset)). The default does nothing.
    fn reset(&mut self) {}
}
