//! Mass properties of a rigid body, and how bodies rigidly attached to each other add up.

use nalgebra::{Matrix3, Vector3};

use crate::{ChainError, Pose};

/// The mass properties of a link or body, as URDF's `<inertial>` gives them: `mass` (kg), the
/// centre of mass `com` in the link's frame (m), and the inertia tensor `inertia` about the
/// centre of mass, in the link frame's axes (kg·m²).
///
/// URDF states the tensor in the axes of the `<inertial><origin>` frame; the loader rotates it
/// into the link's axes (`R I Rᵀ`). Build one checked with [`Inertial::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertial {
    pub mass: f64,
    pub com: Vector3<f64>,
    pub inertia: Matrix3<f64>,
}

impl Inertial {
    /// Mass properties, checked: finite values, `mass ≥ 0`, a symmetric tensor (to 1e-9 of its
    /// largest entry); otherwise [`ChainError::BadInertial`].
    pub fn new(mass: f64, com: Vector3<f64>, inertia: Matrix3<f64>) -> Result<Self, ChainError> {
        Self { mass, com, inertia }.checked("inertial")
    }

    /// A point mass at `com` (no rotational inertia of its own).
    pub fn point_mass(mass: f64, com: Vector3<f64>) -> Result<Self, ChainError> {
        Self::new(mass, com, Matrix3::zeros())
    }

    /// The checks of [`new`](Self::new), naming `what` in the error.
    pub(crate) fn checked(self, what: &str) -> Result<Self, ChainError> {
        let bad = |reason: String| Err(ChainError::BadInertial { what: what.to_owned(), reason });
        if !self.mass.is_finite()
            || !self.com.iter().all(|x| x.is_finite())
            || !self.inertia.iter().all(|x| x.is_finite())
        {
            return bad("a value is not finite".to_owned());
        }
        if self.mass < 0.0 {
            return bad(format!("the mass {} is negative", self.mass));
        }
        let scale = self.inertia.amax();
        if (self.inertia - self.inertia.transpose()).amax() > 1e-9 * scale {
            return bad("the inertia tensor is not symmetric".to_owned());
        }
        Ok(self)
    }

    /// The same body described in the frame `pose` maps from: `pose` takes this body's frame
    /// into the new one (`x_new = pose · x_old`). The tensor turns with the axes, `R I Rᵀ`.
    pub fn transformed(&self, pose: &Pose) -> Self {
        let r = pose.rotation.matrix();
        let com = pose.rotation * self.com + pose.translation.vector;
        Self { mass: self.mass, com, inertia: r * self.inertia * r.transpose() }
    }

    /// Two bodies rigidly joined, both described in the same frame: masses add, the centre of
    /// mass is the mass-weighted mean, and each tensor moves to the common centre of mass by the
    /// parallel-axis theorem, I_c = I + m (|d|² 1 − d dᵀ) with d the offset of its own centre.
    pub fn combined(&self, other: &Self) -> Self {
        let mass = self.mass + other.mass;
        // Two massless bodies: no centre of mass; keep the tensors (about the origin they share
        // no meaning, but they stay zero-mass rotational inertia).
        let com = if mass > 0.0 { (self.com * self.mass + other.com * other.mass) / mass } else { self.com };
        let shift = |b: &Self| {
            let d = b.com - com;
            b.inertia + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * b.mass
        };
        Self { mass, com, inertia: shift(self) + shift(other) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_point_masses_make_a_rod_like_tensor() {
        // Masses 1 at ±1 on x: com at 0, I = diag(0, 2, 2).
        let a = Inertial::point_mass(1.0, Vector3::new(1.0, 0.0, 0.0)).unwrap();
        let b = Inertial::point_mass(1.0, Vector3::new(-1.0, 0.0, 0.0)).unwrap();
        let c = a.combined(&b);
        assert_eq!(c.mass, 2.0);
        assert_eq!(c.com, Vector3::zeros());
        assert!((c.inertia - Matrix3::from_diagonal(&Vector3::new(0.0, 2.0, 2.0))).amax() < 1e-15);
    }

    #[test]
    fn a_transform_moves_the_centre_and_turns_the_tensor() {
        // A quarter turn about z takes x to y; then a shift by (0, 0, 1).
        let pose = Pose::from_parts(
            nalgebra::Translation3::new(0.0, 0.0, 1.0),
            nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2),
        );
        let body =
            Inertial::new(2.0, Vector3::new(1.0, 0.0, 0.0), Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 3.0)));
        let moved = body.unwrap().transformed(&pose);
        assert!((moved.com - Vector3::new(0.0, 1.0, 1.0)).norm() < 1e-15);
        assert!((moved.inertia - Matrix3::from_diagonal(&Vector3::new(2.0, 1.0, 3.0))).amax() < 1e-15);
    }

    #[test]
    fn bad_values_are_refused() {
        assert!(Inertial::point_mass(-1.0, Vector3::zeros()).is_err());
        assert!(Inertial::point_mass(f64::NAN, Vector3::zeros()).is_err());
        let mut i = Matrix3::identity();
        i[(0, 1)] = 0.5;
        assert!(matches!(Inertial::new(1.0, Vector3::zeros(), i), Err(ChainError::BadInertial { .. })));
    }
}
