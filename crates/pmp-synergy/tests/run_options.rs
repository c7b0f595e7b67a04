//! Covert-run options. `stop_when_reached`: a gesture ends once every task is within its
//! tolerance, holds that posture to the deadline, and spends fewer evaluations than the full
//! flow (which refines the tasks far below any tolerance as σ → ∞). `max_evaluations`: a
//! typed abort once the budget is spent.

use nalgebra::Vector3;
use pmp_chain::{Data, Model};
use pmp_field::{PoseField, PositionField, RangeOfMotion};
use pmp_synergy::{Gate, Integrator, RunOptions, Scene, Simulation, SynergyError};

fn reach() -> Simulation {
    Simulation::new(reach_scene(), Integrator::default()).unwrap()
}

fn reach_scene() -> Scene {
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
    scene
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

/// `speed_ceiling`: on by default, off for a covert search. The same reach with velocity limits
/// of 0.05 rad/s (ceiling 10× that, bending from 0.25 rad/s) as built, i.e. not re-timed: its
/// joints, which move ~1 rad in 1 s, pass half the ceiling, so the capped flow is bent and ends
/// elsewhere; uncapped, it is the reach without limits (as built, a limit enters the flow only
/// through the ceiling), to the integrator's error.
#[test]
fn the_speed_ceiling_bends_a_run_unless_turned_off() {
    use pmp_synergy::{RateLimits, Timing};
    let limited = || {
        let mut scene = reach_scene();
        let limits = RateLimits { velocity: Some(vec![0.05; 7]), ..RateLimits::default() };
        scene.set_limits(pmp_synergy::BodyId(0), limits).unwrap();
        Simulation::new(scene, Integrator::default()).unwrap()
    };
    let options = |ceiling| RunOptions {
        record_interval: None,
        timing: Timing::AsBuilt,
        speed_ceiling: ceiling,
        ..RunOptions::default()
    };
    let capped = limited().run(&options(true)).unwrap().report;
    let free = limited().run(&options(false)).unwrap().report;
    let unlimited = reach().run(&options(false)).unwrap().report;
    let (first, last) = capped.bodies[0].speed_ceiling.expect("the capped run was bent");
    assert!(0.0 <= first && first < last && last <= 1.0, "{first}…{last}");
    assert_eq!(free.bodies[0].speed_ceiling, None);
    let gap = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    let (bent, noise) = (gap(&capped.bodies[0].q, &free.bodies[0].q), gap(&free.bodies[0].q, &unlimited.bodies[0].q));
    println!("capped vs uncapped: {bent:.2e} rad; uncapped vs no limits: {noise:.2e} rad");
    // The limited run is sampled every millisecond (to measure its rates), which moves the
    // adaptive steps, so the uncapped run differs from the unlimited one by the integrator's
    // error; the cap moves it by more than 100× that.
    assert!(bent > 100.0 * noise, "{bent} against {noise}");
}
