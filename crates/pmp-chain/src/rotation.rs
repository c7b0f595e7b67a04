//! Rodrigues vectors, Eqs. (13)–(15), and the rate matrix behind the pose Jacobian (A26).
//!
//! ρ = tan(θ/2)·u for a rotation of angle θ ∈ [0, π) about the unit axis u (Eq. 13). It
//! diverges at θ = π, so a rotation within [`HALF_TURN_MARGIN`] of a half turn has no
//! Rodrigues vector here: [`rodrigues_from_rotation`] returns
//! [`ChainError::HalfTurn`] instead of a huge, inaccurate vector.
//! (A pose field avoids the problem by measuring rotations relative to a reference close to
//! the gesture, not to the world.)

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

use crate::ChainError;

/// Rotations with θ > π − `HALF_TURN_MARGIN` (rad) are refused: there |ρ| > 1/tan(margin/2)
/// ≈ 2·10⁶ and its relative accuracy degrades as ε/cos(θ/2).
pub const HALF_TURN_MARGIN: f64 = 1e-6;

/// How far a rotation typed as a matrix may be from orthonormal: max |RᵀR − I| ≤ this. Rows typed
/// with 7 significant digits or more pass; a matrix rounded to 3 digits (|RᵀR − I| ~ 1e-3) does
/// not: it is another rotation by up to 0.06°, and its sign of error is unknown.
pub const ORTHONORMAL_TOLERANCE: f64 = 1e-6;

/// Why a matrix is not a rotation ([`rotation_from_matrix`]). Every reader of rotations (scenario
/// files, targets files, Python) says it in these words, adding where the matrix was.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum NotRotation {
    /// An entry is NaN or infinite.
    #[error("not a rotation: an entry is not finite")]
    NonFinite,
    /// max |RᵀR − I| exceeds [`ORTHONORMAL_TOLERANCE`].
    #[error(
        "not a rotation: max |RᵀR − I| = {} exceeds {ORTHONORMAL_TOLERANCE:.0e} (give the entries to 7 \
         significant digits or more)",
        short(*deviation)
    )]
    NotOrthonormal {
        /// max |RᵀR − I|.
        deviation: f64,
    },
    /// det R < 0: a reflection.
    #[error("not a rotation: det = {determinant:.6} (a reflection; a rotation has det = +1)")]
    Reflection {
        /// det R.
        determinant: f64,
    },
}

/// A deviation as a person reads it: 0.021 or 3.000, and 2.1e-4 below 0.01.
fn short(x: f64) -> String {
    if x >= 0.01 { format!("{x:.3}") } else { format!("{x:.1e}") }
}

/// A rotation matrix checked: finite, orthonormal within [`ORTHONORMAL_TOLERANCE`], det = +1;
/// then re-orthonormalised so that later products stay exact rotations (unless it already is
/// one to rounding: a rotation printed in full and read back is the same rotation).
pub fn rotation_from_matrix(m: &Matrix3<f64>) -> Result<Rotation3<f64>, NotRotation> {
    if m.iter().any(|x| !x.is_finite()) {
        return Err(NotRotation::NonFinite);
    }
    let deviation = (m.transpose() * m - Matrix3::identity()).amax();
    if deviation > ORTHONORMAL_TOLERANCE {
        return Err(NotRotation::NotOrthonormal { deviation });
    }
    let determinant = m.determinant();
    if determinant <= 0.0 {
        return Err(NotRotation::Reflection { determinant });
    }
    if deviation <= 8.0 * f64::EPSILON {
        return Ok(Rotation3::from_matrix_unchecked(*m));
    }
    // Polar projection by Newton steps R ← ½(R + R⁻ᵀ): within 1e-6 of a rotation, two steps
    // reach machine precision. (det > 0 and near-orthonormal: always invertible.)
    let mut r = *m;
    for _ in 0..3 {
        let inv_t = r.try_inverse().ok_or(NotRotation::NotOrthonormal { deviation })?.transpose();
        r = 0.5 * (r + inv_t);
    }
    Ok(Rotation3::from_matrix_unchecked(r))
}

/// Eq. (14): the rotation matrix of a Rodrigues vector,
/// R = ((1 − ρᵀρ) I + 2ρρᵀ + 2\[ρ\]×) / (1 + ρᵀρ). Defined for every finite ρ.
pub fn rotation_from_rodrigues(rho: &Vector3<f64>) -> Rotation3<f64> {
    let n2 = rho.norm_squared();
    let m = (Matrix3::identity() * (1.0 - n2) + rho * rho.transpose() * 2.0 + rho.cross_matrix() * 2.0) / (1.0 + n2);
    Rotation3::from_matrix_unchecked(m)
}

/// Eq. (15): the Rodrigues vector of a rotation. Computed through the unit quaternion
/// (w, v) with w ≥ 0 as ρ = v / w, which equals Eq. (15) (1 + tr R = 4w²) but stays accurate
/// at large angles where 1 + tr R cancels.
pub fn rodrigues_from_rotation(rotation: &Rotation3<f64>) -> Result<Vector3<f64>, ChainError> {
    let m = rotation.matrix();
    let trace = m.trace();
    // Below 120° (tr R > 0), Eq. (15) itself is accurate, 1 + tr R ∈ (1, 4] does not cancel,
    // and it needs one division where the quaternion needs a square root and four.
    if trace > 0.0 {
        let skew = Vector3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]);
        return Ok(skew * (1.0 / (1.0 + trace)));
    }
    let q = UnitQuaternion::from_rotation_matrix(rotation);
    let (w, v) = if q.w < 0.0 { (-q.w, -q.imag()) } else { (q.w, q.imag()) };
    // w = cos(θ/2); θ > π − m  ⇔  w < sin(m/2).
    if w.is_nan() || w < (0.5 * HALF_TURN_MARGIN).sin() {
        let angle = 2.0 * v.norm().atan2(w);
        return Err(ChainError::HalfTurn { angle_deg: angle.to_degrees() });
    }
    Ok(v / w)
}

/// Rotations closer than this (rad) to a half turn apart have no [`geodesic_midpoint`].
///
/// Why this small: the midpoint is a·exp(½ log(aᵀb)), and log picks the shorter way round by
/// the sign of the relative quaternion's w = cos(θ/2). w is computed from a rotation matrix to
/// a few ε (≈ 1e-15), so its sign, hence the midpoint, is certain while w > 1e-12, i.e. up to
/// θ = π − 2e-12. Only a (numerically) exact half turn, such as 180° typed in degrees, is refused.
pub const MIDPOINT_MARGIN: f64 = 2e-12;

/// The midpoint of the shortest rotation from `a` to `b`: a·exp(½ log(aᵀb)), the reference that
/// puts both at |ρ| = tan(θ/4) ≤ 1 (a pose task's ρ measured from it never nears the half turn
/// where ρ = tan(θ/2)·u diverges). [`ChainError::NoMidpoint`] for rotations a half turn apart
/// (within [`MIDPOINT_MARGIN`]): there two shortest paths exist.
pub fn geodesic_midpoint(a: &Rotation3<f64>, b: &Rotation3<f64>) -> Result<Rotation3<f64>, ChainError> {
    let relative = UnitQuaternion::from_rotation_matrix(&(a.inverse() * b));
    if relative.w.abs() < (0.5 * MIDPOINT_MARGIN).sin() || !relative.w.is_finite() {
        return Err(ChainError::NoMidpoint { angle_deg: relative.angle().to_degrees() });
    }
    // Through the quaternion: its angle is atan2-based, exact near 0 and never NaN.
    Ok(a * Rotation3::from_scaled_axis(relative.scaled_axis() * 0.5))
}

/// Rotation angle θ = 2·atan|ρ| (rad) of a Rodrigues vector.
pub fn rodrigues_angle(rho: &Vector3<f64>) -> f64 {
    2.0 * rho.norm().atan()
}

/// The rate matrix G(ρ) = ½ (I + ρρᵀ − \[ρ\]×) with ρ̇ = G(ρ) ω for the world-frame angular
/// velocity ω (Ṙ = \[ω\]× R). Hence J_ρ = G(ρ) J_ω (Eq. A26 without the 63 partial derivatives
/// of A27–A38) and J_ρᵀ Φ = J_ωᵀ (G(ρ)ᵀ Φ): a pose force is a moment M = Gᵀ Φ.
///
/// Derivation: with q = (w, v), q̇ = ½ (0, ω) ⊗ q gives ẇ = −½ ω·v, v̇ = ½ (w ω + ω × v), and
/// ρ̇ = v̇/w − v ẇ/w² = ½ (ω + ω × ρ + ρ (ρ·ω)).
pub fn rodrigues_rate(rho: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() + rho * rho.transpose() - rho.cross_matrix()) * 0.5
}

/// G(ρ)ᵀ φ = ½ (φ + ρ(ρ·φ) + ρ × φ) without forming G: the moment of a pose force φ.
pub fn rodrigues_rate_transpose_times(rho: &Vector3<f64>, phi: &Vector3<f64>) -> Vector3<f64> {
    (phi + rho * rho.dot(phi) + rho.cross(phi)) * 0.5
}

/// The angle (rad, in [0, π]) of the rotation from ρ_a to ρ_b, from their quaternions
/// (1, ρ)/√(1 + |ρ|²): q̄_a q_b ∝ (1 + a·b, b − a − a×b), angle 2·atan2(|v|, |w|). Accurate for
/// tiny angles, where acos((tr R − 1)/2) loses half the digits (and can give NaN when the
/// trace rounds above 3).
pub fn rodrigues_angle_between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let w = 1.0 + a.dot(b);
    let v = b - a - a.cross(b);
    2.0 * v.norm().atan2(w.abs())
}
