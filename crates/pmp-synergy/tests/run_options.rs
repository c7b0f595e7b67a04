//! Covert-run options. `stop_when_reached`: a gesture ends once every task is within its
//! tolerance, holds that posture to the deadline, and spends fewer evaluations than the full
//! flow (which refines the tasks far below any tolerance as σ → ∞). `max_evaluations`: a
//! typed abort once the budget is spent.

use nalgebra::Vector3;
use pmp_chain::{Data, Model};
use pmp_field::{PoseField, PositionField, RangeOfMotion};
use pmp_synergy::{Gate, Integrator, RunOptions, Scene, Simulation, SynergyError};

fn reach() -> Simulation {
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    // The goal: the hand pose at a feasible posture (reachable by construction).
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
    Simulation::new(scene, Integrator::default()).unwrap()
}

#[test]
fn a_covert_reach_stops_once_its_tasks_are_within_tolerance() {
    let (position_tolerance, orientation_tolerance) = (1e-4, 1e-3);
    let options = |stop| RunOptions {
        record_interval: None,
        position_tolerance,
        orientation_tolerance,
        stop_when_reached: stop,
        ..RunOptions::default()
    };
    let full = reach().run(&options(false)).unwrap().report;
    let stopped = reach().run(&options(true)).unwrap().report;
    for report in [&full, &stopped] {
        assert!(report.reached, "{report:?}");
        assert_eq!(report.final_time, 1.0, "the posture holds to the deadline");
    }
    // The early end is the whole point: the full flow keeps refining (to ~1e-7 m here).
    assert!(
        stopped.stats.evaluations < full.stats.evaluations,
        "stopped {} vs full {} evaluations",
        stopped.stats.evaluations,
        full.stats.evaluations
    );
    assert!(stopped.tasks.iter().all(|t| t.error <= t.tolerance));
    println!("evaluations: full {}, stopped {}", full.stats.evaluations, stopped.stats.evaluations);
}

#[test]
fn an_evaluation_budget_ends_the_gesture_with_a_typed_error() {
    // The whole gesture takes 667 evaluations (see above): a budget of 100 must stop it, at
    // exactly 100, and a budget above the need must not.
    let options = |budget| RunOptions { record_interval: None, max_evaluations: Some(budget), ..RunOptions::default() };
    let mut sim = reach();
    match sim.run(&options(100)) {
        Err(SynergyError::EvaluationBudget { budget: 100, t }) => assert!(t > 0.0 && t < 1.0, "t = {t}"),
        other => panic!("expected a spent budget, got {other:?}"),
    }
    assert_eq!(sim.stats().evaluations, 100);
    assert!(reach().run(&options(10_000)).unwrap().report.reached);
}
