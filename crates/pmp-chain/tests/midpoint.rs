//! The geodesic midpoint of two rotations: halfway along the shortest rotation, both halves
//! equal, and refused only at a (numerically) exact half turn.

use nalgebra::{Rotation3, Unit, Vector3};
use pmp_chain::ChainError;
use pmp_chain::rotation::{MIDPOINT_MARGIN, geodesic_midpoint};
use std::f64::consts::PI;

fn angle_between(a: &Rotation3<f64>, b: &Rotation3<f64>) -> f64 {
    (a.inverse() * b).angle()
}

#[test]
fn the_midpoint_halves_the_shortest_rotation_up_to_a_whisker_of_a_half_turn() {
    let a = Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::new(0.3, -1.0, 0.2)), 2.1);
    let axis = Unit::new_normalize(Vector3::new(1.0, 0.4, -0.7));
    // 179.9999° is 1.7e-6 rad short of π: far beyond MIDPOINT_MARGIN, so it has a midpoint.
    for theta in [1e-9, 0.3, 1.5, 3.0, PI - 1e-3, PI - 1.7e-6] {
        let b = a * Rotation3::from_axis_angle(&axis, theta);
        let m = geodesic_midpoint(&a, &b).unwrap();
        // Both halves are θ/2 to rounding: angle() is acos-based, ~1e-8 accurate at worst
        // (√ε near 0 and π); the midpoint lies on the geodesic about `axis` (its axis from a
        // is `axis` itself, exactly for θ < π).
        let (ha, hb) = (angle_between(&a, &m), angle_between(&m, &b));
        assert!((ha - theta / 2.0).abs() < 1e-7 && (hb - theta / 2.0).abs() < 1e-7, "θ = {theta}: {ha}, {hb}");
        let step = (a.inverse() * m).scaled_axis();
        assert!((step - axis.into_inner() * theta / 2.0).norm() < 1e-7, "θ = {theta}: {step:?}");
    }
}

#[test]
fn an_exact_half_turn_has_no_midpoint() {
    let a = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.4);
    // 180° typed in degrees, and a rotation matrix diag(1, −1, −1): both exact half turns.
    for b in [
        a * Rotation3::from_axis_angle(&Vector3::x_axis(), 180f64.to_radians()),
        a * Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0))),
    ] {
        match geodesic_midpoint(&a, &b) {
            Err(ChainError::NoMidpoint { angle_deg }) => assert!((angle_deg - 180.0).abs() < 1e-6, "{angle_deg}"),
            other => panic!("expected NoMidpoint, got {other:?}"),
        }
    }
    // Just outside the margin it is defined again.
    let b = a * Rotation3::from_axis_angle(&Vector3::x_axis(), PI - 1e3 * MIDPOINT_MARGIN);
    assert!(geodesic_midpoint(&a, &b).is_ok());
}
