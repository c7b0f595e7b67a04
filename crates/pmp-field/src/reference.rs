//! Where a pose task measures its Rodrigues vector from (Eqs. 13, 16–17).
//!
//! ρ = tan(θ/2)·u diverges at a half turn, so a pose task measured from the world frame (the
//! paper's Eqs. 16–17) cannot start or end with its frame a half turn from the world: a flange
//! pointing down, a robot arm's ordinary working pose. Measured from the geodesic midpoint of
//! the start and the goal, both ends have |ρ| = tan(θ/4) ≤ 1 for any rotation between them short
//! of a half turn, and the straight moving target ρ_T is the geodesic itself (ρ_start = −ρ_goal).

use nalgebra::Rotation3;
use pmp_chain::rotation::{geodesic_midpoint, rodrigues_from_rotation, rodrigues_rate, rotation_from_rodrigues};

use crate::target::invalid;
use crate::{Clock, FieldError, GateId, MovingTarget};

/// Where a pose task measures ρ from, and the rotation it stands for now: the world frame
/// (Eqs. 16–17 as the paper writes them), a fixed rotation R_ref (ρ = ρ(R_refᵀ R), goals and
/// targets relative to it too), or the geodesic midpoint of the start and the goal.
///
/// A midpoint is placed when the gesture begins, between the frame's rotation then and the
/// goal. A change of goal moves it to the midpoint of the moving target's rotation then and the
/// new goal, so that every stroke has |ρ| ≤ 1 at both ends.
#[derive(Debug, Clone)]
pub struct PoseFrame {
    /// R_ref now; `None` is the identity (the world), which skips its products.
    rotation: Option<Rotation3<f64>>,
    /// For a midpoint: the goal as built, in the world.
    midpoint_of: Option<Rotation3<f64>>,
}

impl PoseFrame {
    /// The world frame.
    pub fn world() -> Self {
        Self { rotation: None, midpoint_of: None }
    }

    /// A fixed reference rotation.
    pub fn fixed(reference: Rotation3<f64>) -> Self {
        Self { rotation: (reference != Rotation3::identity()).then_some(reference), midpoint_of: None }
    }

    /// The midpoint of the start and `goal` (world), placed by [`begin`](Self::begin).
    pub fn midpoint(goal: Rotation3<f64>) -> Self {
        Self { rotation: None, midpoint_of: Some(goal) }
    }

    /// Whether this is a midpoint reference.
    pub fn is_midpoint(&self) -> bool {
        self.midpoint_of.is_some()
    }

    /// R_ref now (`None`: the world).
    pub fn rotation(&self) -> Option<&Rotation3<f64>> {
        self.rotation.as_ref()
    }

    /// At the start of a gesture with the frame at rotation `start` (world): a midpoint
    /// reference is placed between `start` and the goal, and `target` re-aimed at the goal as
    /// seen from it. Nothing changes for a world or fixed reference.
    pub fn begin(&mut self, name: &str, start: &Rotation3<f64>, target: &mut MovingTarget) -> Result<(), FieldError> {
        let Some(goal) = self.midpoint_of else { return Ok(()) };
        if target.strokes().len() != 1 {
            return Err(invalid(name, "a midpoint reference needs a single-stroke pose target".into()));
        }
        let reference = geodesic_midpoint(start, &goal)?;
        target.aim(rodrigues_from_rotation(&(reference.inverse() * goal))?);
        self.rotation = Some(reference);
        Ok(())
    }

    /// A change of goal to `goal` (world) at `clock`: the target continues from where it is
    /// toward `goal` under `gate` (see [`MovingTarget::retarget`]). A midpoint reference first
    /// moves to the midpoint of the target's rotation now and `goal`, and the target's value
    /// and velocity are carried into the new coordinates, so that the target's rotation and
    /// angular velocity stay continuous (only the numbers of ρ change).
    pub fn retarget(
        &mut self,
        clock: &Clock,
        gamma: &[f64],
        gate: GateId,
        goal: &Rotation3<f64>,
        target: &mut MovingTarget,
    ) -> Result<(), FieldError> {
        let old = self.rotation.unwrap_or_else(Rotation3::identity);
        if !self.is_midpoint() {
            let rho = rodrigues_from_rotation(&(old.inverse() * goal))?;
            return target.retarget(clock, gamma, gate, &crate::Goal::Point(rho));
        }
        let (c, v) = (target.value(clock), target.velocity(clock, gamma));
        let now = old * rotation_from_rodrigues(&c);
        let reference = geodesic_midpoint(&now, goal)?;
        let c_new = rodrigues_from_rotation(&(reference.inverse() * now))?;
        // ρ̇ = G(ρ) ω with ω in reference coordinates (see `rodrigues_rate`), and
        // G⁻¹ = 2 (I + [ρ]×) / (1 + |ρ|²) (G (I + [ρ]×) = ½ (1 + |ρ|²) I since [ρ]×² = ρρᵀ − |ρ|² I).
        let omega_world =
            old * ((Rotation3::identity().matrix() + c.cross_matrix()) * v * (2.0 / (1.0 + c.norm_squared())));
        let v_new = rodrigues_rate(&c_new) * (reference.inverse() * omega_world);
        let rho_goal = rodrigues_from_rotation(&(reference.inverse() * goal))?;
        target.retarget_from(clock, gamma, gate, rho_goal, (c_new, v_new))?;
        // The goal as built stays: a gesture run again from its start begins toward it.
        self.rotation = Some(reference);
        Ok(())
    }
}
