//! Block A's moving target: its velocity against finite differences of its value, changes of
//! goal (continuous value and velocity, the new goal at σ = ∞), moving goals and waypoints.

use std::sync::Arc;

use nalgebra::Vector3;
use pmp_field::{Clock, GateId, Goal, GoalPath, Interpolation, MovingTarget, Stiffness, Stroke, Waypoints};

/// σ and Γ of two minimum-jerk gates at t: (0, 1) and (0.3, 1).
fn clock(t: f64) -> ([f64; 2], [f64; 2]) {
    let course = |t0: f64| {
        let tau = (t - t0).clamp(0.0, 1.0);
        let xi = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
        let xidot = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau);
        (-(1.0 - xi).ln(), if tau > 0.0 && tau < 1.0 { xidot / (1.0 - xi) } else { 0.0 })
    };
    let ((s0, g0), (s1, g1)) = (course(0.0), course(0.3));
    ([s0, s1], [g0, g1])
}

fn value(target: &MovingTarget, t: f64) -> Vector3<f64> {
    let (sigma, _) = clock(t);
    target.value(&Clock { t, sigma: &sigma })
}

fn velocity(target: &MovingTarget, t: f64) -> Vector3<f64> {
    let (sigma, gamma) = clock(t);
    target.velocity(&Clock { t, sigma: &sigma }, &gamma)
}

/// Central differences of the value, O(h²) accurate: h = 1e-6 s leaves ~1e-9 of round-off and
/// truncation on velocities of order 1 m/s.
fn assert_velocity_matches(target: &MovingTarget, times: &[f64], what: &str) {
    for &t in times {
        let h = 1e-6;
        let fd = (value(target, t + h) - value(target, t - h)) / (2.0 * h);
        let v = velocity(target, t);
        assert!((fd - v).norm() <= 1e-7 * (1.0 + v.norm()), "{what} at t = {t}: {v:?} vs {fd:?}");
    }
}

fn rotated() -> Stiffness {
    Stiffness::rotated(1.3, 0.4).unwrap()
}

fn strokes() -> MovingTarget {
    let s = |g, to| Stroke { gate: GateId(g), to, rate: rotated() };
    MovingTarget::through(vec![s(0, Vector3::new(0.2, 0.1, 0.0)), s(1, Vector3::new(0.3, -0.2, 0.1))])
        .unwrap()
        .starting_at(Vector3::new(0.0, 0.0, 0.5))
        .unwrap()
}

#[test]
fn the_velocity_is_the_derivative_of_the_value() {
    let times = [0.1, 0.35, 0.6, 0.9, 1.2];
    assert_velocity_matches(&strokes(), &times, "two strokes, rotated K");
    let path = Arc::new(Waypoints::new(vec![(0.0, Vector3::zeros()), (1.0, Vector3::new(0.4, 0.2, -0.1))]).unwrap());
    let moving = MovingTarget::toward(GateId(0), Vector3::zeros(), Stiffness::isotropic(1.0).unwrap())
        .unwrap()
        .starting_at(Vector3::new(0.1, 0.0, 0.0))
        .unwrap()
        .ending_on(path);
    assert_velocity_matches(&moving, &[0.2, 0.5, 0.8], "a moving goal");
}

#[test]
fn a_change_of_goal_keeps_value_and_velocity_and_ends_at_the_new_goal() {
    let new_goal = Vector3::new(-0.2, 0.4, 0.3);
    // Under gate 0, open at all these times (a gate not yet open cannot carry a velocity: Γ = 0).
    for t in [0.2, 0.5, 0.8] {
        let mut target = strokes();
        let (before, v_before) = (value(&target, t), velocity(&target, t));
        let (sigma, gamma) = clock(t);
        target.retarget(&Clock { t, sigma: &sigma }, &gamma, GateId(0), &Goal::Point(new_goal)).unwrap();
        let (after, v_after) = (value(&target, t), velocity(&target, t));
        assert!((after - before).norm() <= 1e-15, "value continuous at {t}");
        assert!(
            (v_after - v_before).norm() <= 1e-12 * (1.0 + v_before.norm()),
            "velocity at {t}: {v_before:?} → {v_after:?}"
        );
        assert_velocity_matches(&target, &[t + 0.05, t + 0.3, 1.25], "after a change");
        assert_eq!(target.goal(t), new_goal);
        let end = target.value(&Clock { t: 2.0, sigma: &[f64::INFINITY, f64::INFINITY] });
        assert_eq!(end, new_goal, "exactly at the new goal when the gate closes");
        // A second change keeps continuity too.
        let t2 = t + 0.1;
        let (b2, vb2) = (value(&target, t2), velocity(&target, t2));
        let (sigma, gamma) = clock(t2);
        target.retarget(&Clock { t: t2, sigma: &sigma }, &gamma, GateId(0), &Goal::Point(Vector3::zeros())).unwrap();
        assert!((value(&target, t2) - b2).norm() <= 1e-15);
        assert!((velocity(&target, t2) - vb2).norm() <= 1e-12 * (1.0 + vb2.norm()));
    }
    // Closed form for one isotropic stroke from rest before the gate opens: the minimum-jerk
    // polynomial toward the new goal from where the target is.
    let mut target = MovingTarget::toward(GateId(1), Vector3::x(), Stiffness::isotropic(1.0).unwrap())
        .unwrap()
        .starting_at(Vector3::zeros())
        .unwrap();
    let (sigma, gamma) = clock(0.1);
    target.retarget(&Clock { t: 0.1, sigma: &sigma }, &gamma, GateId(1), &Goal::Point(new_goal)).unwrap();
    for t in [0.5, 0.8, 1.1] {
        let tau: f64 = t - 0.3;
        let xi = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
        assert!((value(&target, t) - new_goal * xi).norm() <= 1e-12, "minimum jerk at {t}");
    }
}

#[test]
fn bad_changes_of_goal_are_errors() {
    let mut target = strokes();
    let (sigma, gamma) = clock(0.5);
    let now = Clock { t: 0.5, sigma: &sigma };
    let nan = Goal::Point(Vector3::new(0.0, f64::NAN, 0.0));
    assert!(target.retarget(&now, &gamma, GateId(1), &nan).is_err());
    let rotation = Goal::Rotation(nalgebra::Rotation3::identity());
    assert!(target.retarget(&now, &gamma, GateId(1), &rotation).is_err());
    let closed = Clock { t: 2.0, sigma: &[f64::INFINITY; 2] };
    assert!(target.retarget(&closed, &[0.0; 2], GateId(1), &Goal::Point(Vector3::zeros())).is_err());
    assert_eq!(value(&target, 0.7), value(&strokes(), 0.7), "a refused change changes nothing");
}

#[test]
fn waypoints_interpolate_and_check_their_input() {
    let points = vec![(0.0, Vector3::zeros()), (1.0, Vector3::new(1.0, 0.0, 0.0)), (3.0, Vector3::new(1.0, 2.0, 0.0))];
    let linear = Waypoints::new(points.clone()).unwrap();
    assert_eq!(linear.at(-1.0), Vector3::zeros());
    assert_eq!(linear.at(0.5), Vector3::new(0.5, 0.0, 0.0));
    assert_eq!(linear.at(2.0), Vector3::new(1.0, 1.0, 0.0));
    assert_eq!(linear.at(9.0), points[2].1);
    assert_eq!(linear.velocity(2.0), Vector3::new(0.0, 1.0, 0.0));
    let cubic = Waypoints::new(points.clone()).unwrap().interpolated(Interpolation::Cubic);
    for (t, p) in &points {
        assert!((cubic.at(*t) - p).norm() <= 1e-15, "passes its waypoints");
    }
    assert_eq!(cubic.velocity(0.0), Vector3::zeros());
    assert_eq!(cubic.velocity(3.0), Vector3::zeros());
    // C¹: the same velocity either side of the interior waypoint, and it is the chord (Catmull–Rom).
    let (left, right) = (cubic.velocity(1.0 - 1e-9), cubic.velocity(1.0 + 1e-9));
    assert!((left - right).norm() < 1e-6 && (right - Vector3::new(1.0, 2.0, 0.0) / 3.0).norm() < 1e-6);
    for t in [0.3, 1.7, 2.9] {
        let fd = (cubic.at(t + 1e-6) - cubic.at(t - 1e-6)) / 2e-6;
        assert!((fd - cubic.velocity(t)).norm() < 1e-8, "velocity at {t}");
    }
    assert!(Waypoints::new(Vec::new()).is_err());
    assert!(Waypoints::new(vec![(1.0, Vector3::zeros()), (1.0, Vector3::x())]).is_err());
    assert!(Waypoints::new(vec![(f64::NAN, Vector3::zeros())]).is_err());
}
