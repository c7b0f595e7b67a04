//! The checks of values that every part of the format shares: finite and positive numbers,
//! points, postures in degrees, rotations. Each error names its key as a path such as
//! `tasks[1].goal[0]`.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

use crate::ScenarioError;
pub(crate) use crate::error::err;

/// `v`, if finite.
pub(crate) fn finite(path: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() { Ok(v) } else { Err(err(path, format!("must be a finite number, got {v}"))) }
}

/// `v`, if finite and positive.
pub(crate) fn positive(path: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v > 0.0 { Ok(v) } else { Err(err(path, format!("must be finite and positive, got {v}"))) }
}

/// A point or vector with finite components.
pub(crate) fn vec3(path: &str, v: [f64; 3]) -> Result<Vector3<f64>, ScenarioError> {
    for (i, x) in v.iter().enumerate() {
        finite(&format!("{path}[{i}]"), *x)?;
    }
    Ok(Vector3::from(v))
}

/// Finite angles (deg), in radians.
pub(crate) fn degrees(path: &str, v: &[f64]) -> Result<Vec<f64>, ScenarioError> {
    v.iter().enumerate().map(|(i, d)| finite(&format!("{path}[{i}]"), *d).map(f64::to_radians)).collect()
}

/// The rotation by `angle_deg` about `axis` (any length but zero), the keys `axis` and
/// `angle_deg` of the element `path`.
pub(crate) fn axis_angle(path: &str, axis: [f64; 3], angle_deg: f64) -> Result<Rotation3<f64>, ScenarioError> {
    let (axis_key, angle_key) = (format!("{path}.axis"), format!("{path}.angle_deg"));
    let a = vec3(&axis_key, axis)?;
    let angle = finite(&angle_key, angle_deg)?;
    let a = Unit::try_new(a, 1e-12).ok_or_else(|| err(&axis_key, "must not be zero"))?;
    Ok(Rotation3::from_axis_angle(&a, angle.to_radians()))
}

/// A rotation matrix given by its rows: orthonormal (to 1e-6) with determinant +1.
pub(crate) fn rotation_matrix(path: &str, m: [[f64; 3]; 3]) -> Result<Rotation3<f64>, ScenarioError> {
    for (i, row) in m.iter().enumerate() {
        vec3(&format!("{path}[{i}]"), *row)?;
    }
    let r = Matrix3::from_fn(|i, j| m[i][j]);
    let orthogonality = (r.transpose() * r - Matrix3::identity()).amax();
    if orthogonality > 1e-6 || r.determinant() < 0.0 {
        return Err(err(
            path,
            format!("not a rotation (|RᵀR − I| = {orthogonality:.2e}, det = {:.6})", r.determinant()),
        ));
    }
    Ok(Rotation3::from_matrix_eps(&r, 1e-12, 100, Rotation3::identity()))
}
