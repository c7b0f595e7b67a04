//! A scene: bodies, gates, and fields bound to gates.

use std::sync::Arc;

use nalgebra::DMatrix;
use pmp_chain::Model;
use pmp_field::{CouplingField, Field, GateId, Gating};

use crate::{Gate, RateLimits, SynergyError};

/// A field bound in a [`Scene`] (returned by [`Scene::add_field`]): how a control loop or a
/// scheduled event names the task whose goal it changes ([`Simulation::retarget`](crate::Simulation::retarget)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct FieldId(pub usize);

/// Index of a body in a [`Scene`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct BodyId(pub usize);

/// The compliance C that spreads gated torques over the joints: q̇ = Γ C τ (Eq. 7).
#[derive(Debug, Clone, PartialEq)]
pub enum Compliance {
    /// C = I (the paper's choice).
    Identity,
    /// A diagonal C (positive entries): a stiffer joint (smaller entry) moves less and the
    /// others make up for it.
    Diagonal(Vec<f64>),
    /// A dense symmetric positive-definite C.
    Dense(DMatrix<f64>),
}

impl Compliance {
    pub(crate) fn check(&self, dof: usize, body: &str) -> Result<(), SynergyError> {
        let bad = |reason: String| Err(SynergyError::Compliance { body: body.to_owned(), reason });
        match self {
            Self::Identity => Ok(()),
            Self::Diagonal(d) if d.len() != dof => bad(format!("{} entries for {dof} DoF", d.len())),
            Self::Diagonal(d) if d.iter().any(|c| !(c.is_finite() && *c > 0.0)) => {
                bad("entries must be finite and positive".into())
            }
            Self::Dense(m) if m.nrows() != dof || m.ncols() != dof => {
                bad(format!("{}×{} for {dof} DoF", m.nrows(), m.ncols()))
            }
            Self::Dense(m) if m.iter().any(|c| !c.is_finite()) || (m - m.transpose()).amax() > 1e-12 * m.amax() => {
                bad("must be finite and symmetric".into())
            }
            Self::Dense(m) if m.clone().cholesky().is_none() => bad("must be positive definite".into()),
            _ => Ok(()),
        }
    }

    /// out = C·v.
    pub(crate) fn apply(&self, v: &[f64], out: &mut [f64]) {
        match self {
            Self::Identity => out.copy_from_slice(v),
            Self::Diagonal(d) => out.iter_mut().zip(v).zip(d).for_each(|((o, x), c)| *o = c * x),
            Self::Dense(m) => {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = (0..v.len()).map(|j| m[(i, j)] * v[j]).sum();
                }
            }
        }
    }
}

/// A body: a kinematic model (an arm, a tree with a shared torso, a free point…), its
/// initial posture and its compliance. The model is shared, not copied: a batch of gestures of
/// one robot holds one model.
#[derive(Debug, Clone)]
pub struct Body {
    pub name: String,
    pub model: Arc<Model>,
    pub q0: Vec<f64>,
    pub compliance: Compliance,
    /// The joint-rate limits its overt gestures keep (by default the model's own: a URDF's
    /// velocity and effort limits).
    pub limits: RateLimits,
}

pub(crate) struct Binding {
    pub body: usize,
    pub gate: usize,
    pub gating: Gating,
    pub field: Box<dyn Field>,
}

/// A field between two bodies, bound to a gate.
pub(crate) struct Coupling {
    pub a: usize,
    pub b: usize,
    pub gate: usize,
    pub gating: Gating,
    pub field: Box<dyn CouplingField>,
}

/// A field's weight among a simulation's gate weights, which hold Γ of every gate, then every
/// gate's rate ξ̇ ([`Gating`]).
pub(crate) fn weight_of(gate: usize, gating: Gating, weights: &[f64]) -> f64 {
    match gating {
        Gating::Shared => weights[gate],
        Gating::Paced => weights[weights.len() / 2 + gate],
    }
}

impl Binding {
    /// This field's gate weight (Γ or ξ̇) among `weights`. A goal's stiffness keeps its full
    /// Γ: where a constraint takes a share of its push ([`Field::yield_push`]) the stiffness
    /// overstates the flow's, which a W-method tolerates.
    pub fn weight(&self, weights: &[f64]) -> f64 {
        weight_of(self.gate, self.gating, weights)
    }
}

impl Coupling {
    /// This coupling's gate weight (Γ or ξ̇) among `weights`.
    pub fn weight(&self, weights: &[f64]) -> f64 {
        weight_of(self.gate, self.gating, weights)
    }
}

/// Everything a gesture needs: bodies, gates and the fields bound to them.
///
/// ```
/// use pmp_synergy::{Gate, Scene};
/// use pmp_field::{PositionField, RangeOfMotion};
/// use pmp_chain::Model;
/// let mut scene = Scene::new();
/// let arm = Model::paper_arm();
/// let hand = arm.frame_id("hand_tip").unwrap();
/// let q0 = arm.mid_configuration();
/// let right = scene.add_body("right", arm, q0).unwrap();
/// let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
/// let goal = nalgebra::Vector3::new(0.3, -0.5, 0.6);
/// scene.add_field(right, gate, PositionField::reach(hand, goal, gate, 1.0, 50.0).unwrap()).unwrap();
/// scene.add_field(right, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
/// ```
#[derive(Default)]
pub struct Scene {
    pub(crate) bodies: Vec<Body>,
    pub(crate) gates: Vec<Gate>,
    pub(crate) bindings: Vec<Binding>,
    pub(crate) couplings: Vec<Coupling>,
}

impl Scene {
    /// An empty scene.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a body at posture `q0` with C = I and the model's own rate limits
    /// ([`RateLimits::of_model`]). `model` is a [`Model`] or an `Arc<Model>` shared with other
    /// scenes.
    pub fn add_body(&mut self, name: &str, model: impl Into<Arc<Model>>, q0: Vec<f64>) -> Result<BodyId, SynergyError> {
        let model = model.into();
        model.check_configuration(&q0).map_err(|e| SynergyError::Body { body: name.to_owned(), source: e })?;
        let limits = RateLimits::of_model(&model);
        self.bodies.push(Body { name: name.to_owned(), model, q0, compliance: Compliance::Identity, limits });
        Ok(BodyId(self.bodies.len() - 1))
    }

    /// Sets a body's joint-rate limits (replacing the model's own; [`RateLimits::default`]:
    /// none). Checked: one positive entry per joint.
    pub fn set_limits(&mut self, body: BodyId, limits: RateLimits) -> Result<(), SynergyError> {
        let b = self.bodies.get_mut(body.0).ok_or(SynergyError::UnknownBody(body.0))?;
        limits.check(&b.model, &b.name)?;
        b.limits = limits;
        Ok(())
    }

    /// Sets a body's compliance C.
    pub fn set_compliance(&mut self, body: BodyId, compliance: Compliance) -> Result<(), SynergyError> {
        let b = self.bodies.get_mut(body.0).ok_or(SynergyError::UnknownBody(body.0))?;
        compliance.check(b.model.dof(), &b.name)?;
        b.compliance = compliance;
        Ok(())
    }

    /// Adds a gate; fields and targets refer to it by the returned id.
    pub fn add_gate(&mut self, gate: Gate) -> GateId {
        self.gates.push(gate);
        GateId(self.gates.len() - 1)
    }

    /// Binds `field` to `gate` on `body`: its torques are gated by that gate's Γ.
    pub fn add_field(
        &mut self,
        body: BodyId,
        gate: GateId,
        field: impl Field + 'static,
    ) -> Result<FieldId, SynergyError> {
        if body.0 >= self.bodies.len() {
            return Err(SynergyError::UnknownBody(body.0));
        }
        for g in std::iter::once(gate).chain(field.gates()) {
            if g.0 >= self.gates.len() {
                return Err(SynergyError::UnknownGate { field: field.name().to_owned(), gate: g.0 });
            }
        }
        let gating = field.gating();
        self.bindings.push(Binding { body: body.0, gate: gate.0, gating, field: Box::new(field) });
        Ok(FieldId(self.bindings.len() - 1))
    }

    /// Overrides how a bound field's gate drives it ([`Gating`]; by default, as the field
    /// says): e.g. [`Gating::Shared`] on a range of motion to draw the paper's Eq. 11 as
    /// written (Fig. 9), where the barrier, multiplied by the diverging Γ, may still move the
    /// posture in the last instant.
    pub fn set_gating(&mut self, field: FieldId, gating: Gating) -> Result<(), SynergyError> {
        let b = self.bindings.get_mut(field.0).ok_or(SynergyError::UnknownField(field.0))?;
        b.gating = gating;
        Ok(())
    }

    /// Overrides how a coupling's gate drives it (the `index`-th coupling added).
    pub fn set_coupling_gating(&mut self, index: usize, gating: Gating) -> Result<(), SynergyError> {
        let c = self.couplings.get_mut(index).ok_or(SynergyError::UnknownField(index))?;
        c.gating = gating;
        Ok(())
    }

    /// Binds a field between bodies `a` and `b` (two different bodies) to `gate`: its torques
    /// on both are gated by that gate's Γ (or rate, [`Gating`]). Returns the coupling's index
    /// (for [`set_coupling_gating`](Self::set_coupling_gating)).
    pub fn add_coupling(
        &mut self,
        a: BodyId,
        b: BodyId,
        gate: GateId,
        field: impl CouplingField + 'static,
    ) -> Result<usize, SynergyError> {
        for body in [a, b] {
            if body.0 >= self.bodies.len() {
                return Err(SynergyError::UnknownBody(body.0));
            }
        }
        if a == b {
            return Err(SynergyError::SameBody { field: field.name().to_owned(), body: self.bodies[a.0].name.clone() });
        }
        for g in std::iter::once(gate).chain(field.gates()) {
            if g.0 >= self.gates.len() {
                return Err(SynergyError::UnknownGate { field: field.name().to_owned(), gate: g.0 });
            }
        }
        let gating = field.gating();
        self.couplings.push(Coupling { a: a.0, b: b.0, gate: gate.0, gating, field: Box::new(field) });
        Ok(self.couplings.len() - 1)
    }

    /// The bodies.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// The gates (after a re-timing in a [`Simulation`](crate::Simulation), as re-timed).
    pub fn gates(&self) -> &[Gate] {
        &self.gates
    }

    /// The body, gate and name of a bound field.
    pub fn field(&self, id: FieldId) -> Option<(BodyId, GateId, &str)> {
        self.bindings.get(id.0).map(|b| (BodyId(b.body), GateId(b.gate), b.field.name()))
    }
}
