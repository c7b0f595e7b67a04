//! Rodrigues vector round trips, Eqs. (13)–(15), across the whole range of angles.

mod common;

use nalgebra::{Rotation3, Unit, Vector3};
use pmp_chain::{ChainError, rotation::*};
use proptest::prelude::*;
use std::f64::consts::PI;

fn axis() -> impl Strategy<Value = Unit<Vector3<f64>>> {
    prop::array::uniform3(-1.0..1.0f64)
        .prop_filter("non-degenerate axis", |a| Vector3::from(*a).norm() > 1e-2)
        .prop_map(|a| Unit::new_normalize(Vector3::from(a)))
}

/// Angles from 1e-12 rad to π − 1e-5, log-spaced towards both ends.
fn angle() -> impl Strategy<Value = f64> {
    prop_oneof![
        0.0..PI - 1e-5,
        (-12.0..-1.0f64).prop_map(|e| 10f64.powf(e)),
        (-5.0..-1.0f64).prop_map(|e| PI - 10f64.powf(e)),
    ]
}

/// Eq. (15) as printed, for comparison away from the half turn.
fn eq15(r: &Rotation3<f64>) -> Vector3<f64> {
    let m = r.matrix();
    let d = 1.0 + m.trace();
    Vector3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]) / d
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]
    /// R → ρ → R and ρ is tan(θ/2)·u (Eq. 13). The accuracy of ρ is ε/cos(θ/2) relative
    /// (cos(θ/2) ≥ 5e-6 here, so 1e-15/5e-6·10 = 2e-9); R(ρ) is accurate to round-off.
    #[test]
    fn round_trip(u in axis(), theta in angle()) {
        let r = Rotation3::from_axis_angle(&u, theta);
        let rho = rodrigues_from_rotation(&r).unwrap();
        let expected = u.into_inner() * (theta / 2.0).tan();
        let tol = 1e-15 / (theta / 2.0).cos() * 10.0;
        prop_assert!((rho - expected).norm() <= tol * expected.norm().max(1.0), "{rho} vs {expected}");
        prop_assert!((rotation_from_rodrigues(&rho).matrix() - r.matrix()).norm() <= 1e-14);
        prop_assert!((rodrigues_angle(&rho) - theta).abs() <= 1e-13);
        if theta < 2.0 {
            prop_assert!((eq15(&r) - rho).norm() <= 1e-14 * rho.norm().max(1.0));
        }
    }

    /// ρ → R → ρ for any finite ρ that is not a near half turn.
    #[test]
    fn inverse_round_trip(v in prop::array::uniform3(-1e3..1e3f64)) {
        let rho = Vector3::from(v);
        let back = rodrigues_from_rotation(&rotation_from_rodrigues(&rho)).unwrap();
        // |ρ| ≤ 1.8e3 → cos(θ/2) ≥ 5.6e-4: relative error ≤ ~1e-12.
        prop_assert!((back - rho).norm() <= 1e-11 * rho.norm().max(1.0));
    }
}

#[test]
fn half_turn_is_a_typed_error() {
    for theta in [PI, PI - 1e-7] {
        let r = Rotation3::from_axis_angle(&Vector3::y_axis(), theta);
        assert!(matches!(rodrigues_from_rotation(&r), Err(ChainError::HalfTurn { .. })), "θ = {theta}");
    }
    assert!(rodrigues_from_rotation(&Rotation3::from_axis_angle(&Vector3::y_axis(), PI - 1e-5)).is_ok());
    assert_eq!(rodrigues_from_rotation(&Rotation3::identity()).unwrap(), Vector3::zeros());
}

/// ρ̇ = G(ρ) ω for Ṙ = [ω]× R (world angular velocity): finite differences of ρ(exp([ω]×h) R).
#[test]
fn rate_matrix_maps_world_angular_velocity() {
    let omega = Vector3::new(0.3, -0.7, 0.5);
    for theta in [0.0, 0.5, 1.5, 2.5, 3.0] {
        let r = Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::new(1.0, 2.0, -0.5)), theta);
        let rho = rodrigues_from_rotation(&r).unwrap();
        let h = 1e-6;
        let plus = rodrigues_from_rotation(&(Rotation3::new(omega * h) * r)).unwrap();
        let minus = rodrigues_from_rotation(&(Rotation3::new(-omega * h) * r)).unwrap();
        let fd = (plus - minus) / (2.0 * h);
        // Central differences of f(h) = ρ(exp([ω]×h) R): round-off 2ε|ρ|/h (ρ to ε relative,
        // twice, over 2h), truncation h²|f‴|/6. f′ = G(ρ)ω with |G| ≤ (1 + ρ²)/2 and |∂G/∂ρ| ≤
        // |ρ|, so each derivative adds a factor ≤ √(1 + ρ²)|ω|: |f‴| ≲ (1 + ρ²)²|ω|³ (¾ from
        // tan(θ/2)‴). At θ = 3 (|ρ| = tan 1.5 ≈ 14): 6e-9 + 4e-9 against a measured 1e-9.
        let r2 = 1.0 + rho.norm_squared();
        let tol = 2.0 * f64::EPSILON * rho.norm().max(1.0) / h + h * h / 6.0 * 0.75 * r2.powi(2) * omega.norm().powi(3);
        let err = (rodrigues_rate(&rho) * omega - fd).norm();
        assert!(err <= tol, "θ = {theta}: {err:e} > {tol:e}");
        // The matrix-free Gᵀφ equals the matrix product: a few roundings of terms ≤ |ρ|²|φ|.
        let phi = Vector3::new(-0.2, 0.9, 0.4);
        let direct = rodrigues_rate_transpose_times(&rho, &phi);
        let matrix = rodrigues_rate(&rho).transpose() * phi;
        assert!((direct - matrix).norm() <= 8.0 * f64::EPSILON * (1.0 + rho.norm_squared()), "θ = {theta}");
    }
}

/// The angle between two Rodrigues vectors against nalgebra's angle of R_aᵀ R_b (moderate
/// angles, where acos is accurate to ~1e-12), and exactly at tiny angles.
#[test]
fn angle_between_rodrigues_vectors() {
    let axis = Unit::new_normalize(Vector3::new(0.3, -1.0, 0.4));
    let other = Unit::new_normalize(Vector3::new(-0.7, 0.2, 0.5));
    for (ta, tb) in [(0.3, 1.2), (2.0, -1.0), (-2.9, 2.9), (0.0, 1.0)] {
        let (ra, rb) = (Rotation3::from_axis_angle(&axis, ta), Rotation3::from_axis_angle(&other, tb));
        let (a, b) = (rodrigues_from_rotation(&ra).unwrap(), rodrigues_from_rotation(&rb).unwrap());
        let reference = (ra.inverse() * rb).angle();
        assert!((rodrigues_angle_between(&a, &b) - reference).abs() <= 1e-10, "θa = {ta}, θb = {tb}");
    }
    // A rotation by δ about any axis after ρ_a: the angle is δ to a few ε relative.
    let a = rodrigues_from_rotation(&Rotation3::from_axis_angle(&axis, 1.1)).unwrap();
    for delta in [1e-12, 1e-9, 1e-6] {
        let rb = Rotation3::from_axis_angle(&axis, 1.1) * Rotation3::from_axis_angle(&other, delta);
        let b = rodrigues_from_rotation(&rb).unwrap();
        let angle = rodrigues_angle_between(&a, &b);
        // ρ carries ~ε|ρ| absolute round-off, i.e. ~1e-16 rad of angle.
        assert!((angle - delta).abs() <= 1e-15 + 1e-9 * delta, "δ = {delta}: {angle}");
    }
    assert_eq!(rodrigues_angle_between(&a, &a), 0.0);
}
