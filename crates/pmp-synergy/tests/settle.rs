//! [`Integrator::Settle`]: growing linearly implicit Euler steps to the flow's equilibrium, for
//! covert gestures whose end posture alone counts. Checked against the path-following adaptive
//! integrator on the same scenes: the same tasks met as tightly, an equilibrium (the flow's
//! rate below the convergence test), inside the limits, in a fraction of the evaluations.

use nalgebra::Vector3;
use pmp_chain::{Data, Model, synthetic};
use pmp_field::{PoseField, PositionField, RangeOfMotion};
use pmp_synergy::{Gate, Integrator, Outcome, RunOptions, Scene, Simulation};

/// The paper arm's hand to a pose of a feasible posture (position, Rodrigues pose and range of
/// motion under one gate of 1 s), run to the deadline.
fn paper_arm_pose_reach(integrator: Integrator) -> Outcome {
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    let goal_q: Vec<f64> = [-10.0_f64, 30.0, 60.0, 70.0, 20.0, 5.0, -10.0].iter().map(|d| d.to_radians()).collect();
    let mut data = Data::new(&arm);
    data.update(&arm, &goal_q).unwrap();
    let goal = *data.frame_pose(hand);
    let q0 = vec![0.0, 0.0, 0.0, 30f64.to_radians(), 0.0, 0.0, 0.0];
    let mut scene = Scene::new();
    let body = scene.add_body("arm", arm, q0).unwrap();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
    let position: Vector3<f64> = goal.translation.vector;
    scene.add_field(body, gate, PositionField::reach(hand, position, gate, 1.0, 50.0).unwrap()).unwrap();
    scene.add_field(body, gate, PoseField::reach(hand, &goal.rotation, gate, 1.0, 15.0).unwrap()).unwrap();
    scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
    let options = RunOptions { record_interval: None, ..RunOptions::default() };
    Simulation::new(scene, integrator).unwrap().run(&options).unwrap()
}

#[test]
fn settling_meets_the_tasks_of_the_adaptive_flow_at_an_equilibrium_in_a_fraction_of_the_evaluations() {
    let adaptive = paper_arm_pose_reach(Integrator::default()).report;
    let settle = paper_arm_pose_reach(Integrator::Settle).report;
    for report in [&adaptive, &settle] {
        assert!(report.reached && report.within_limits, "{report:?}");
    }
    // σ → ∞ at the deadline: the moving targets are at their goals and both runs end at rest
    // there. The adaptive flow's error is its tolerance's (1e-5 rad at most on the path);
    // the settled one stops where its rate passes the convergence test (1e-11 per unit σ).
    assert!(settle.converged, "the settled posture is an equilibrium");
    for (a, s) in adaptive.tasks.iter().zip(&settle.tasks) {
        assert!(s.error <= 1e-8 && a.error <= 1e-8, "{}: adaptive {:e}, settle {:e}", s.field, a.error, s.error);
    }
    let (a, s) = (adaptive.stats.evaluations, settle.stats.evaluations);
    assert!(3 * s <= a, "settle {s} evaluations against {a}");
}

/// A 1 m spatial snake of `n` joints from straight to a reachable tip position, stopped within
/// 1e-4 m (as a covert reach is).
fn snake_reach(n: usize, integrator: Integrator) -> Outcome {
    let snake = synthetic::spatial_snake(n, 1.0).unwrap();
    let tip = snake.frame_id("tip").unwrap();
    // A coiled posture (every joint within ±0.5 rad): its tip 0.1–0.5 m from the base.
    let bend: Vec<f64> = (0..n).map(|i| 0.5 * (0.37 * i as f64).sin()).collect();
    let mut data = Data::new(&snake);
    data.update(&snake, &bend).unwrap();
    let goal = data.frame_position(tip).coords;
    let mut scene = Scene::new();
    let body = scene.add_body("snake", snake, vec![0.0; n]).unwrap();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
    scene.add_field(body, gate, PositionField::reach(tip, goal, gate, 100.0, 500.0).unwrap()).unwrap();
    // As a covert reach runs (pmp-reach): no records, no speed ceiling, stopped when reached.
    let options =
        RunOptions { record_interval: None, stop_when_reached: true, speed_ceiling: false, ..RunOptions::default() };
    Simulation::new(scene, integrator).unwrap().run(&options).unwrap()
}

#[test]
fn a_long_snake_settles_in_a_few_evaluations_where_the_path_takes_dozens() {
    let adaptive = snake_reach(256, Integrator::Adaptive { tolerance: 3e-2 }).report;
    let settle = snake_reach(256, Integrator::Settle).report;
    for report in [&adaptive, &settle] {
        assert!(report.reached && report.tasks[0].error <= 1e-4, "{report:?}");
    }
    let (a, s) = (adaptive.stats.evaluations, settle.stats.evaluations);
    // Measured when written: 8 against 78 here; 10 against 53 as the median of 25 random
    // targets (`pmp bench scaling --solve`, 256 joints). 20 is twice the median; the adaptive
    // path has never taken fewer than 30 on these snakes.
    assert!(s <= 20 && 2 * s <= a, "settle {s} evaluations against {a}");
}
