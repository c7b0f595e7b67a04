//! Inverse dynamics: the joint torques that produce a motion (q, q̇, q̈) under gravity.
//!
//! The recursive Newton–Euler algorithm (Luh, Walker & Paul 1980, "On-line computational scheme
//! for mechanical manipulators", J. Dyn. Syst. Meas. Control 102; Featherstone 2008, *Rigid
//! Body Dynamics Algorithms*, §5.3 Table 5.1) in two O(n) passes over the tree, with every
//! vector in the base frame — the frame [`Data::update`] already computes poses and axes in, so
//! no per-joint frame change is needed:
//!
//! * **Outward** (parents first): each body's angular velocity ω, angular acceleration α and the
//!   linear acceleration a of its joint origin o, from its parent's (p) and the joint rate
//!   (LWP eqs. for a revolute joint i with world axis z, r = oᵢ − oₚ, q̇ᵢ, q̈ᵢ the joint's own):
//!   ωᵢ = ωₚ + z q̇ᵢ, αᵢ = αₚ + z q̈ᵢ + ωₚ × z q̇ᵢ, aᵢ = aₚ + αₚ × r + ωₚ × (ωₚ × r);
//!   a prismatic joint keeps ωᵢ = ωₚ, αᵢ = αₚ and adds z q̈ᵢ + 2 ωₚ × z q̇ᵢ to aᵢ (Coriolis).
//!   Gravity enters as an upward acceleration of the base, a₀ = −g (Featherstone §5.3), so no
//!   body needs a separate weight term.
//! * **Body wrenches** (Newton and Euler about the centre of mass c, world tensor I = R I_b Rᵀ):
//!   f = m (aᵢ + αᵢ × d + ωᵢ × (ωᵢ × d)) with d = c − oᵢ, n = I αᵢ + ωᵢ × I ωᵢ + d × f, the
//!   moment taken about oᵢ.
//! * **Inward** (children first): each body's wrench about oᵢ plus its children's, moved to oᵢ
//!   (Fₚ += Fᵢ, Nₚ += Nᵢ + (oᵢ − oₚ) × Fᵢ); the joint torque is the wrench's component the joint
//!   transmits: τᵢ = z·Nᵢ (revolute) or z·Fᵢ (prismatic). A mimic joint (q = m q_v + offset)
//!   moves with q̇ = m q̇_v, q̈ = m q̈_v and adds m τᵢ to its variable (virtual work).
//!
//! Bodies without mass properties are massless; a model without any gives zero torques
//! ([`Model::has_inertia`]).

use nalgebra::Vector3;

use crate::{ChainError, Data, JointKind, Model};

/// Checks a joint-space vector `x` named `what`: length [`Model::dof`], every entry finite.
fn check_vector(model: &Model, x: &[f64], what: &'static str) -> Result<(), ChainError> {
    if x.len() != model.dof() {
        return Err(ChainError::LengthMismatch { what, expected: model.dof(), got: x.len() });
    }
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => {
            Err(ChainError::NonFiniteValue { what, index, name: model.variables[index].name.clone(), value: x[index] })
        }
        None => Ok(()),
    }
}

/// Inverse dynamics by the recursive Newton–Euler algorithm (Luh, Walker & Paul 1980;
/// Featherstone 2008 §5.3; an outward pass of body velocities and accelerations, an inward pass
/// of wrenches, all in the base frame; the equations are in the comments of its source):
/// writes into `tau` the joint torques (N·m, or N for a prismatic joint) that give the
/// configuration `q` the velocity `v` and acceleration `a` under the gravity `gravity` (m/s²,
/// in the frame the model's poses are in: its base, or the world of a
/// [`placed_at`](Model::placed_at) model; e.g. `[0, 0, −9.81]`).
///
/// τ = M(q) q̈ + C(q, q̇) q̇ + g(q), as Pinocchio's `rnea` computes it on the same model. Runs in
/// O(n) on `data`'s workspace without allocating, and leaves `data` updated at `q` (poses read
/// off it afterwards are at `q`). Errors: a wrong length or a non-finite value in `q`, `v`, `a`
/// or `tau`'s length ([`ChainError::DofMismatch`], [`ChainError::LengthMismatch`],
/// [`ChainError::NonFiniteConfiguration`], [`ChainError::NonFiniteValue`]), a non-finite
/// gravity ([`ChainError::NonFinite`]).
///
/// ```
/// use nalgebra::Vector3;
/// use pmp_chain::{Data, Inertial, JointSpec, ModelBuilder, rnea};
/// // A point mass m at l below a pivot about y: τ = m l² q̈ + m g l sin q.
/// let (m, l, g) = (2.0, 0.5, 9.81);
/// let mut b = ModelBuilder::new("pendulum", "base");
/// b.add_joint(JointSpec::continuous("swing", "base", "rod").axis(Vector3::y())).unwrap();
/// b.set_inertial("rod", Inertial::point_mass(m, Vector3::new(0.0, 0.0, -l)).unwrap()).unwrap();
/// let model = b.build().unwrap();
/// let mut data = Data::new(&model);
/// let mut tau = [0.0];
/// rnea(&model, &mut data, &[0.3], &[1.0], &[2.0], &Vector3::new(0.0, 0.0, -g), &mut tau).unwrap();
/// assert!((tau[0] - (m * l * l * 2.0 + m * g * l * 0.3_f64.sin())).abs() < 1e-12);
/// ```
pub fn rnea(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    gravity: &Vector3<f64>,
    tau: &mut [f64],
) -> Result<(), ChainError> {
    check_vector(model, v, "v")?;
    check_vector(model, a, "a")?;
    newton_euler(model, data, q, Some((v, a)), gravity, tau)
}

/// [`rnea`], and the wrench the base exerts on the body to make that motion: its force (N) and
/// its moment about the base frame's origin (N·m), in the frame the poses are in. The bodies
/// fixed to the base count ([`Model::base_inertial`]): they stand on it too. For a chain rooted
/// at a sole, this is the ground's push when that foot carries the body alone; the torques of
/// another foot's share are Jᵀ of that share, taken off `tau`, and the share off this wrench.
///
/// By Newton and Euler on the whole body it is the rate of its momentum less gravity's wrench:
/// at rest, the weight held up, F = −M g, moment c × F.
pub fn rnea_reaction(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    gravity: &Vector3<f64>,
    tau: &mut [f64],
) -> Result<(Vector3<f64>, Vector3<f64>), ChainError> {
    rnea(model, data, q, v, a, gravity, tau)?;
    // The inward pass left each root joint's subtree wrench about its origin oᵢ.
    let (mut force, mut moment) = match model.base_body {
        Some(b) => {
            let f = -gravity * b.mass;
            (f, b.com.cross(&f))
        }
        None => (Vector3::zeros(), Vector3::zeros()),
    };
    for i in (0..model.nodes.len()).filter(|&i| model.nodes[i].parent.is_none()) {
        let (f, m) = (data.dynamics.force[i], data.dynamics.moment[i]);
        force += f;
        moment += m + data.node_pose[i].translation.vector.cross(&f);
    }
    Ok((force, moment))
}

/// The gravity torques g(q): [`rnea`] at rest (q̇ = q̈ = 0), the torques that hold the posture.
pub fn gravity_torques(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    gravity: &Vector3<f64>,
    tau: &mut [f64],
) -> Result<(), ChainError> {
    newton_euler(model, data, q, None, gravity, tau)
}

fn newton_euler(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    motion: Option<(&[f64], &[f64])>,
    gravity: &Vector3<f64>,
    tau: &mut [f64],
) -> Result<(), ChainError> {
    if tau.len() != model.dof() {
        return Err(ChainError::LengthMismatch { what: "tau", expected: model.dof(), got: tau.len() });
    }
    if !gravity.iter().all(|g| g.is_finite()) {
        return Err(ChainError::NonFinite { what: "gravity".to_owned() });
    }
    data.update(model, q)?;
    let Data { node_pose, node_axis, dynamics: w, .. } = data;
    let base_accel = -gravity;
    for (i, n) in model.nodes.iter().enumerate() {
        let o = node_pose[i].translation.vector;
        let z = node_axis[i];
        let (omega_p, alpha_p, mut accel) = match n.parent {
            Some(p) => {
                let r = o - node_pose[p].translation.vector;
                let (wp, ap) = (w.omega[p], w.alpha[p]);
                (wp, ap, w.accel[p] + ap.cross(&r) + wp.cross(&wp.cross(&r)))
            }
            // The base neither turns nor moves: a uniform acceleration −g everywhere.
            None => (Vector3::zeros(), Vector3::zeros(), base_accel),
        };
        let (qd, qdd) =
            motion.map_or((0.0, 0.0), |(v, a)| (n.multiplier * v[n.variable], n.multiplier * a[n.variable]));
        let (omega, alpha) = match n.kind {
            JointKind::Revolute => (omega_p + z * qd, alpha_p + z * qdd + omega_p.cross(&z) * qd),
            JointKind::Prismatic => {
                accel += z * qdd + omega_p.cross(&z) * (2.0 * qd);
                (omega_p, alpha_p)
            }
        };
        let (force, moment) = match &n.body {
            Some(b) => {
                let rot = node_pose[i].rotation.matrix();
                let d = rot * b.com;
                let inertia = rot * b.inertia * rot.transpose();
                let f = (accel + alpha.cross(&d) + omega.cross(&omega.cross(&d))) * b.mass;
                (f, inertia * alpha + omega.cross(&(inertia * omega)) + d.cross(&f))
            }
            None => (Vector3::zeros(), Vector3::zeros()),
        };
        (w.omega[i], w.alpha[i], w.accel[i], w.force[i], w.moment[i]) = (omega, alpha, accel, force, moment);
    }
    tau.fill(0.0);
    for (i, n) in model.nodes.iter().enumerate().rev() {
        let (force, moment) = (w.force[i], w.moment[i]);
        let t = match n.kind {
            JointKind::Revolute => node_axis[i].dot(&moment),
            JointKind::Prismatic => node_axis[i].dot(&force),
        };
        tau[n.variable] += n.multiplier * t;
        if let Some(p) = n.parent {
            let r = node_pose[i].translation.vector - node_pose[p].translation.vector;
            w.force[p] += force;
            w.moment[p] += moment + r.cross(&force);
        }
    }
    Ok(())
}
