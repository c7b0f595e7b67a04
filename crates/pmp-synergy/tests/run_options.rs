//! Covert-run options. `stop_when_reached`: a gesture ends once every task is within its
//! tolerance, holds that posture to the deadline, and spends fewer evaluations than the full
//! flow (which refines the tasks far below any tolerance as σ → ∞). `max_evaluations`: a
//! typed abort once the budget is spent. [`Integrator::Settle`]: growing linearly implicit
//! Euler steps to the flow's equilibrium, checked against the path-following adaptive
//! integrator on the same scenes (the same tasks met as tightly, an equilibrium, inside the
//! limits, in a fraction of the evaluations).

use nalgebra::Vector3;
use pmp_chain::{Data, Model, synthetic};
use pmp_field::{PoseField, PositionField, RangeOfMotion};
use pmp_synergy::{Gate, Integrator, Outcome, RunOptions, Scene, Simulation, SynergyError};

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

#[test]
fn settling_meets_the_tasks_of_the_adaptive_flow_at_an_equilibrium_in_a_fraction_of_the_evaluations() {
    let run = |integrator| {
        let options = RunOptions { record_interval: None, ..RunOptions::default() };
        Simulation::new(reach_scene(), integrator).unwrap().run(&options).unwrap().report
    };
    let (adaptive, settle) = (run(Integrator::default()), run(Integrator::Settle));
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
