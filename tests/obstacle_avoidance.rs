//! Gestures around obstacles: the paper arm (from `robots/paper_arm.urdf`, with its collision
//! shapes) reaches a goal whose straight path crosses an obstacle. Without the obstacle field
//! the arm goes through it (clearance < 0): that proves each scene tests something. With the
//! field it keeps clear and still reaches the goal on time.

use std::sync::Arc;

use nalgebra::{Point3, Vector3};
use pmp::chain::{Data, Model};
use pmp::field::{Gating, PositionField, RangeOfMotion, State};
use pmp::synergy::{Gate, Integrator, Outcome, RateLimits, RunOptions, Scene, Simulation};
use pmp_collide::{Barrier, CollisionModel, Motion, Obstacle, ObstacleField, World};
use pmp_urdf::Robot;

fn paper_arm() -> Robot {
    let robot = Robot::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/robots/paper_arm.urdf")).unwrap();
    robot.chain(robot.root(), "hand_tip").unwrap()
}

/// A 1 s reach of the hand tip to `goal` from the paper's start posture, with or without an
/// obstacle field over `world` (paced, as by default).
fn reach(robot: &Robot, goal: Vector3<f64>, world: Option<Arc<World>>, capsules: bool) -> Outcome {
    reach_gated(robot, goal, world, capsules, Gating::Paced)
}

/// The same, with the obstacle field gated by `gating`.
fn reach_gated(
    robot: &Robot,
    goal: Vector3<f64>,
    world: Option<Arc<World>>,
    capsules: bool,
    gating: Gating,
) -> Outcome {
    let model = robot.model().clone();
    let hand = model.frame_id("hand_tip").unwrap();
    let q0: Vec<f64> = [0.0, 0.0, 0.0, 30.0, 0.0, 0.0, 0.0].iter().map(|d: &f64| d.to_radians()).collect();
    let mut scene = Scene::new();
    let body = scene.add_body("arm", model, q0).unwrap();
    // Clearance at the paper's timing: robots/paper_arm.urdf's 3 rad/s would re-time the reach
    // past the ball (tests/executable.rs keeps limits with obstacles).
    scene.set_limits(body, RateLimits::default()).unwrap();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
    scene.add_field(body, gate, PositionField::reach(hand, goal, gate, 1.0, 50.0).unwrap()).unwrap();
    scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
    if let Some(world) = world {
        let collision = CollisionModel::from_robot(robot).unwrap();
        // d₀ = 8 cm, k = 1: at 2 cm the push is 9, comparable to the reach's K₂·|error| early on.
        let barrier = Barrier::new(0.08, 1.0).unwrap();
        let field = if capsules {
            ObstacleField::capsules(&collision, world, barrier)
        } else {
            ObstacleField::new(&collision, world, barrier)
        };
        let id = scene.add_field(body, gate, field).unwrap();
        scene.set_gating(id, gating).unwrap();
    }
    // A budget turns a crawling integrator into a failure instead of a hang: these gestures
    // take about 2100 evaluations.
    let options = RunOptions { record_interval: Some(0.002), max_evaluations: Some(20_000), ..RunOptions::default() };
    Simulation::new(scene, Integrator::default()).unwrap().run(&options).unwrap()
}

/// The smallest clearance (m) between the arm's collision shapes and the world over a record,
/// measured with every pair (no influence cut-off).
fn min_clearance(robot: &Robot, world: &Arc<World>, outcome: &Outcome) -> f64 {
    let collision = CollisionModel::from_robot(robot).unwrap();
    let probe = ObstacleField::new(&collision, world.clone(), Barrier::new(1.0, 1.0).unwrap());
    let model: &Model = robot.model();
    let mut data = Data::new(model);
    let mut least = f64::INFINITY;
    for sample in &outcome.record.samples {
        let q = &sample.bodies[0].q;
        data.update(model, q).unwrap();
        let state = State { model, data: &data, q };
        least = least.min(probe.clearance(&state, sample.t).unwrap().distance);
    }
    least
}

/// The hand tip's position halfway through the free gesture.
fn halfway(robot: &Robot, free: &Outcome) -> Point3<f64> {
    let model = robot.model();
    let mid = &free.record.samples[free.record.samples.len() / 2];
    let mut data = Data::new(model);
    data.update(model, &mid.bodies[0].q).unwrap();
    data.frame_position(model.frame_id("hand_tip").unwrap())
}

#[test]
fn the_arm_reaches_around_a_ball_on_its_path() {
    let robot = paper_arm();
    let goal = Vector3::new(0.3, -0.45, 0.55);
    let free = reach(&robot, goal, None, false);
    assert!(free.report.reached);
    let mut world = World::new();
    world.add(Obstacle::ball("ball", 0.05, halfway(&robot, &free)).unwrap()).unwrap();
    let world = Arc::new(world);
    let through = min_clearance(&robot, &world, &free);
    // The ball sits on the free path: the hand passes through its centre.
    assert!(through < -0.04, "the free gesture must collide (clearance {through})");
    for capsules in [false, true] {
        let avoided = reach(&robot, goal, Some(world.clone()), capsules);
        let clearance = min_clearance(&robot, &world, &avoided);
        let error = avoided.report.tasks[0].error;
        println!("capsules {capsules}: min clearance {clearance:.4} m, final error {error:.2e} m");
        assert!(clearance > 0.0, "capsules {capsules}: clearance {clearance}");
        assert!(avoided.report.reached && (avoided.report.final_time - 1.0).abs() < 1e-9, "{:?}", avoided.report);
    }
}

#[test]
fn a_ball_crossing_the_path_mid_gesture_is_avoided() {
    // The ball crosses the hand's path sideways (horizontally, across the path) at 1.2 m/s and
    // is on it at t = 0.5 s, when the hand gets there; then it goes on, out of the way.
    let robot = paper_arm();
    let goal = Vector3::new(0.3, -0.45, 0.55);
    let free = reach(&robot, goal, None, false);
    let meet = halfway(&robot, &free);
    let start_hand = free.record.samples[0].tasks[0].task.unwrap().value;
    let across = (goal - start_hand).cross(&Vector3::z()).normalize();
    let velocity = across * 1.2;
    let start = meet - velocity * 0.5;
    let moving = Obstacle::ball("ball", 0.05, start).unwrap().moving(Motion::Velocity { t0: 0.0, velocity }).unwrap();
    let mut world = World::new();
    world.add(moving).unwrap();
    let world = Arc::new(world);
    let through = min_clearance(&robot, &world, &free);
    assert!(through < 0.0, "the free gesture must collide ({through})");
    let avoided = reach(&robot, goal, Some(world.clone()), false);
    let clearance = min_clearance(&robot, &world, &avoided);
    println!("moving ball: free {through:.4}, avoided {clearance:.4}, error {:.2e}", avoided.report.tasks[0].error);
    assert!(clearance > 0.0, "clearance {clearance}");
    assert!(avoided.report.reached, "{:?}", avoided.report.tasks);
}

#[test]
fn a_goal_close_to_a_table_is_reached_clear_of_it_and_eq11_compromises() {
    // A table top 20 cm below the shoulder and a goal 5 mm above it. The free gesture dips
    // the hand's box (its lowest corner hangs 7 mm below the tip) into the table. With the
    // field, the goal lies inside the barrier's 8 cm influence.
    let robot = paper_arm();
    let goal = Vector3::new(0.35, -0.55, -0.195);
    let free = reach(&robot, goal, None, false);
    let mut world = World::new();
    world.add(Obstacle::half_space("table", Vector3::z(), -0.2).unwrap()).unwrap();
    let world = Arc::new(world);
    let free_clearance = min_clearance(&robot, &world, &free);
    assert!(free_clearance < 0.0, "the free gesture must enter the table ({free_clearance})");
    // Paced (the default): the barrier falls silent at the deadline while the attractor's Γ
    // diverges, so the redundancy absorbs it: the hand turns its box clear of the table and
    // reaches the goal, on time.
    let paced = reach(&robot, goal, Some(world.clone()), false);
    let clearance = min_clearance(&robot, &world, &paced);
    let task = &paced.report.tasks[0];
    println!("table, paced: free {free_clearance:.4}, avoided {clearance:.4}, error {:.2e}", task.error);
    assert!(clearance > 0.0, "clearance {clearance}");
    assert!((paced.report.final_time - 1.0).abs() < 1e-9);
    assert!(task.reached, "{task:?}");
    // Eq. 11 as written (the barrier shares Γ): the hand stops where the pull and the push
    // balance, clear of the table, and the report says "not reached" with the residual, the
    // tip's height above the goal, within the influence distance of the table.
    let shared = reach_gated(&robot, goal, Some(world.clone()), false, Gating::Shared);
    let clearance = min_clearance(&robot, &world, &shared);
    let task = &shared.report.tasks[0];
    println!("table, shared: avoided {clearance:.4}, error {:.2e}", task.error);
    assert!(clearance > 0.0, "clearance {clearance}");
    assert!(!task.reached && task.error > 0.0 && task.error < 0.08, "{task:?}");
    assert!((task.error - (task.value.z - goal.z)).abs() < 1e-3, "{task:?}");
}
