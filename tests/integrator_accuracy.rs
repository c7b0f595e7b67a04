//! The default integrator's trajectory at intermediate times, against closed forms: a test a
//! wrong stage combination would fail even if it still converged as σ → ∞ (where every
//! integrator ends on the goal, and a straight path stays on its chord whatever the steps).
//!
//! The subject is Fig. 2's free point in the curved field: dp/dσ = K (P − p) with the rotated
//! K of §3, so p(t) = P + e^(−K σ(t)) (p₀ − P), σ = −ln(1 − ξ(t)), ξ the minimum-jerk polynomial.
//! The reference is computed here, by nalgebra's matrix exponential and the polynomial, not by
//! the gate or the field.

use nalgebra::{Matrix2, Vector2, Vector3};
use pmp::chain::synthetic;
use pmp::field::{MovingTarget, PositionField, Stiffness};
use pmp::figures::point_reach;
use pmp::synergy::{Gate, Integrator, Scene, Simulation};

const ALPHA_DEG: f64 = -15.0;

/// σ(t) of the terminal gate Γ(0, 1 s).
fn sigma(t: f64) -> f64 {
    let tau = t.clamp(0.0, 1.0);
    let xi = tau.powi(3) * (10.0 - 15.0 * tau + 6.0 * tau * tau);
    -(-xi).ln_1p()
}

/// The largest distance (m) between the recorded point and the closed form, over the samples
/// with σ ≤ 20 (the last ones are within e^(−20)·0.3 m ≈ 6e-10 m of the goal anyway).
fn max_error(tolerance: f64) -> (f64, usize) {
    let (start, goal) = (Vector3::zeros(), Vector3::new(0.3, 0.0, 0.0));
    let k = Stiffness::rotated(1.0, ALPHA_DEG.to_radians()).unwrap();
    let o = point_reach(k, start, goal, Integrator::Adaptive { tolerance }).unwrap();
    let m = k.matrix();
    let k2 = Matrix2::new(m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]);
    let (p0, goal2) = (Vector2::new(start.x, start.y), Vector2::new(goal.x, goal.y));
    let mut worst: f64 = 0.0;
    for (t, p) in o.record.times().into_iter().zip(o.record.task_values(0)) {
        let s = sigma(t);
        if s > 20.0 {
            continue;
        }
        let exact = goal2 + (-k2 * s).exp() * (p0 - goal2);
        worst = worst.max((Vector2::new(p.x, p.y) - exact).norm());
    }
    (worst, o.report.stats.steps)
}

#[test]
fn the_default_integrator_follows_the_closed_form_at_every_record() {
    let (error, _) = max_error(1e-5);
    // The default tolerance, 1e-5, bounds each step's local error relative to the state
    // (~0.3 m): the global error on this contracting flow stays of that order, ~3e-6 m. The
    // deviation from the chord that the curved field causes is 0.0974 × 0.3 = 2.9 cm: an
    // integrator that got the curl wrong by even 0.1 % of it would fail.
    assert!(error <= 3e-6, "{error} m");
}

/// The same flow stepped as a control loop does, 0.1 s at a time (no records, so the steps
/// are the controller's own): the largest error at t = 0.1, …, 0.9 s, and the step count.
fn stepped_error(tolerance: f64) -> (f64, usize) {
    let (start, goal) = (Vector3::zeros(), Vector3::new(0.3, 0.0, 0.0));
    let k = Stiffness::rotated(1.0, ALPHA_DEG.to_radians()).unwrap();
    let point = synthetic::free_point(2).unwrap();
    let frame = point.frame_id("point").unwrap();
    let mut scene = Scene::new();
    let body = scene.add_body("point", point, vec![start.x, start.y]).unwrap();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
    let target = MovingTarget::toward(gate, goal, Stiffness::Isotropic(1.0)).unwrap().starting_at(goal).unwrap();
    scene.add_field(body, gate, PositionField::new(frame, target, k).unwrap()).unwrap();
    let mut sim = Simulation::new(scene, Integrator::Adaptive { tolerance }).unwrap();
    let m = k.matrix();
    let k2 = Matrix2::new(m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]);
    let mut worst: f64 = 0.0;
    for i in 1..10 {
        sim.step(0.1).unwrap();
        let t = 0.1 * i as f64;
        let exact = Vector2::new(goal.x, goal.y) + (-k2 * sigma(t)).exp() * Vector2::new(start.x - goal.x, start.y);
        let q = sim.q(0);
        worst = worst.max((Vector2::new(q[0], q[1]) - exact).norm());
    }
    (worst, sim.stats().steps)
}

#[test]
fn the_error_falls_with_the_tolerance_at_the_methods_order() {
    let runs: Vec<(f64, f64, usize)> = [1e-4, 1e-6, 1e-8]
        .iter()
        .map(|&tol| {
            let (e, steps) = stepped_error(tol);
            (tol, e, steps)
        })
        .collect();
    for w in runs.windows(2) {
        let ((t0, e0, n0), (t1, e1, n1)) = (w[0], w[1]);
        // ROS34PW2 is of order 3 with an embedded order-2 estimate: the controller takes
        // h ∝ tol^(1/3), the global error of the order-3 solution goes as h³ ∝ tol, and the
        // step count as tol^(−1/3). Slopes over each factor 100 of tolerance: error 0.7–1.3,
        // steps −0.2 to −0.5 (an order-2 combination gives an error slope of 2/3).
        let error_slope = (e1 / e0).ln() / (t1 / t0).ln();
        let step_slope = (n1 as f64 / n0 as f64).ln() / (t1 / t0).ln();
        assert!((0.7..=1.3).contains(&error_slope), "{runs:?}: error slope {error_slope}");
        assert!((-0.5..=-0.2).contains(&step_slope), "{runs:?}: step slope {step_slope}");
    }
}
