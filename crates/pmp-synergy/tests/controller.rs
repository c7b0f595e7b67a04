//! The control loop: a robot that follows its commands gets the gesture timed to its limits; a
//! robot that lags pulls the internal model, and the commands still keep the limits.

use nalgebra::Vector3;
use pmp_chain::{Data, Model};
use pmp_field::{PositionField, RangeOfMotion};
use pmp_synergy::{Controller, ControllerOptions, Gate, RateLimits, Scene, Simulation, SynergyError};

const V_MAX: f64 = 1.5;
const A_MAX: f64 = 10.0;

fn simulation() -> (Simulation, Vector3<f64>) {
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    let q0: Vec<f64> = [0.0, 0.0, 0.0, 30.0, 0.0, 0.0, 0.0].iter().map(|d: &f64| d.to_radians()).collect();
    let mut scene = Scene::new();
    let body = scene.add_body("arm", arm, q0).unwrap();
    let limits =
        RateLimits { velocity: Some(vec![V_MAX; 7]), acceleration: Some(vec![A_MAX; 7]), ..Default::default() };
    scene.set_limits(body, limits).unwrap();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
    let goal = Vector3::new(-0.1, -0.45, 0.1);
    scene.add_field(body, gate, PositionField::reach(hand, goal, gate, 1.0, 50.0).unwrap()).unwrap();
    scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
    (Simulation::new(scene, Default::default()).unwrap(), goal)
}

fn hand_error(q: &[f64], goal: &Vector3<f64>) -> f64 {
    let arm = Model::paper_arm();
    let mut data = Data::new(&arm);
    data.update(&arm, q).unwrap();
    (data.frame_position(arm.frame_id("hand_tip").unwrap()).coords - goal).norm()
}

/// Ticks to the end (plus 50 ms), the robot at `robot(command, robot)` each tick; every command's
/// rates against the limits. Returns the controller and the robot's last posture.
fn run(robot: impl Fn(&[f64], &[f64]) -> Vec<f64>) -> (Controller, Vec<f64>, f64, f64) {
    let (sim, _) = simulation();
    let mut c = Controller::new(sim, ControllerOptions::default()).unwrap();
    let mut measured = c.simulation().q(0).to_vec();
    let (mut v_peak, mut a_peak) = (0.0_f64, 0.0_f64);
    let mut last = measured.clone();
    let mut last_qd = [0.0; 7];
    while c.time() < c.duration() + 0.05 {
        let command = c.tick(&measured, None).unwrap();
        for j in 0..7 {
            let v = (command.q[j] - last[j]) / 1e-3;
            v_peak = v_peak.max(v.abs()).max(command.qd[j].abs());
            a_peak = a_peak.max(((v - last_qd[j]) / 1e-3).abs()).max(command.qdd[j].abs());
            last_qd[j] = v;
        }
        last = command.q.to_vec();
        measured = robot(command.q, &measured);
    }
    (c, measured, v_peak, a_peak)
}

#[test]
fn a_robot_that_follows_gets_the_gesture_timed_to_its_limits() {
    let (_, goal) = simulation();
    let (c, q, v, a) = run(|command, _| command.to_vec());
    assert_eq!(c.pulled(), 0);
    // The rates by differences of the commands, and as commanded: within the limits (the
    // commanded q̇ is exactly the difference; q̈ its difference).
    assert!(v <= V_MAX * (1.0 + 1e-12) && a <= A_MAX * (1.0 + 1e-9), "{v} {a}");
    assert!(c.duration() > 1.0, "the limits bind: the gesture is late ({})", c.duration());
    assert!(hand_error(&q, &goal) < 1e-3, "{}", hand_error(&q, &goal));
}

#[test]
fn a_lagging_robot_pulls_the_model_and_the_commands_keep_the_limits() {
    // The robot moves only 10 % of the way to each command per tick (a sluggish servo): at
    // 1.5 rad/s it lags by 9·q̇·dt ≈ 0.013 rad, more than the 0.01 rad tolerance.
    let (_, goal) = simulation();
    let (c, q, v, a) = run(|command, robot| robot.iter().zip(command).map(|(r, c)| r + 0.1 * (c - r)).collect());
    assert!(c.pulled() > 0);
    assert!(v <= V_MAX * (1.0 + 1e-12) && a <= A_MAX * (1.0 + 1e-9), "{v} {a}");
    // Pulled toward the robot, the model still lands it on the goal: within 1 mm once it has
    // settled 50 ms after the deadline (the lag closes geometrically, 0.9⁵⁰ ≈ 0.005).
    assert!(hand_error(&q, &goal) < 1e-3, "{}", hand_error(&q, &goal));
}

#[test]
fn bad_measurements_and_options_are_refused() {
    let (sim, _) = simulation();
    assert!(matches!(
        Controller::new(sim, ControllerOptions { pull: 0.0, ..Default::default() }),
        Err(SynergyError::Option(e)) if e.name == "pull"
    ));
    let (sim, _) = simulation();
    let mut c = Controller::new(sim, ControllerOptions::default()).unwrap();
    assert!(matches!(c.tick(&[0.0; 6], None), Err(SynergyError::Option(e)) if e.name == "measured"));
    assert!(matches!(c.tick(&[f64::NAN; 7], None), Err(SynergyError::Option(e)) if e.name == "measured"));
}
