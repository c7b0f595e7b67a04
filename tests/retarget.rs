//! Changing a task's goal in mid-gesture (re-targeting), goals that move (hand-over), and
//! their errors. The speed bounds: no jump of the hand's speed at a change of goal (the step
//! between the 1 ms samples across the change is at most twice the largest step within
//! ±20 ms of it, see [`event_step`]), and the new goal is met within 1 mm at the deadline.

use std::sync::Arc;

use nalgebra::{Rotation3, Vector3};
use pmp::chain::Model;
use pmp::field::{Goal, Interpolation, MovingTarget, PositionField, RangeOfMotion, Stiffness, Waypoints};
use pmp::figures::{START_DEG, hand_position};
use pmp::synergy::{FieldId, Gate, Integrator, Outcome, Retiming, RunOptions, Scene, Simulation, SynergyError};

const TICK: f64 = 1e-3;

fn q0() -> Vec<f64> {
    START_DEG.iter().map(|d| d.to_radians()).collect()
}

/// The paper arm from Fig. 6's start, hand task and range of motion under one gate of `duration`.
fn arm_scene(target: impl FnOnce(pmp::field::GateId) -> MovingTarget, duration: f64) -> (Simulation, FieldId) {
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    let mut scene = Scene::new();
    let body = scene.add_body("right", arm, q0()).unwrap();
    let gate = scene.add_gate(Gate::terminal(0.0, duration).unwrap());
    let field = PositionField::new(hand, target(gate), Stiffness::isotropic(50.0).unwrap()).unwrap();
    let task = scene.add_field(body, gate, field).unwrap();
    scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
    (Simulation::new(scene, Integrator::default()).unwrap(), task)
}

fn reach(goal: Vector3<f64>) -> (Simulation, FieldId) {
    arm_scene(|gate| MovingTarget::toward(gate, goal, Stiffness::isotropic(1.0).unwrap()).unwrap(), 1.0)
}

/// retarget.toml's goals: 52 cm from the hand's start, then 20 cm sideways.
fn goals() -> (Vector3<f64>, Vector3<f64>) {
    let p0 = hand_position(&Model::paper_arm(), &q0());
    (p0 + Vector3::new(0.15, -0.30, -0.40), p0 + Vector3::new(0.15, -0.14, -0.52))
}

fn run_to(sim: &mut Simulation, until: f64) -> Outcome {
    sim.run(&RunOptions { record_interval: Some(TICK), until: Some(until), ..Default::default() }).unwrap()
}

/// (t, hand speed) of every sample.
fn speeds(out: &Outcome) -> Vec<(f64, f64)> {
    out.record.samples.iter().map(|s| (s.t, s.tasks[0].velocity.unwrap().norm())).collect()
}

/// The largest change of speed between consecutive samples, as a fraction of the peak speed.
fn largest_speed_step(v: &[(f64, f64)]) -> f64 {
    let peak = v.iter().map(|x| x.1).fold(0.0, f64::max);
    v.windows(2).map(|w| (w[1].1 - w[0].1).abs()).fold(0.0, f64::max) / peak
}

/// The speed step across an event at `t` (the larger of the two 1 ms steps that end or start
/// at `t`) and the largest step within ±20 ms of it, the event's own steps left out.
///
/// Why "≤ 2× the neighbours'": a smooth speed changes between 1 ms samples by |v̇|·1 ms, and v̇
/// changes little over 20 ms (minimum jerk: |v̇| ≤ 5.77 D/T², a step of ≤ 0.31 % of the peak
/// 1.875 D/T at T = 1 s; |v̈| ≤ 60 D/T³ moves it by ≤ 0.06 % of the peak in 20 ms). A change of
/// goal may kink the speed (v̇ differs either side): the step across a kink lies between the
/// slopes on its two sides, both in the window, so it is at most 1× the neighbours'. The
/// second factor of 1 covers the recorded speed's own error, ~1e-5 of the peak
/// (pmp-scenario's recorded_speed.rs), twice per step. A jump J of the speed adds J to the
/// event's step: it fails once J exceeds about the neighbours' step, ≈ 0.2–0.3 % of the peak
/// here, so that the 1.5 % jump the old bound (2 % of the peak per step) let through fails.
fn event_step(v: &[(f64, f64)], t: f64) -> (f64, f64) {
    let peak = v.iter().map(|x| x.1).fold(0.0, f64::max);
    let (mut at, mut around) = (0.0_f64, 0.0_f64);
    for w in v.windows(2) {
        let step = (w[1].1 - w[0].1).abs() / peak;
        let touches = (w[0].0 - t).abs() < 1e-9 || (w[1].0 - t).abs() < 1e-9;
        if touches {
            at = at.max(step);
        } else if w[0].0 >= t - 0.02 - 1e-9 && w[1].0 <= t + 0.02 + 1e-9 {
            around = around.max(step);
        }
    }
    assert!(at > 0.0 && around > 0.0, "samples either side of {t}");
    (at, around)
}

/// Local maxima of the speed above 5 % of the peak (sub-movements).
fn speed_maxima(v: &[(f64, f64)]) -> usize {
    let peak = v.iter().map(|x| x.1).fold(0.0, f64::max);
    v.windows(3).filter(|w| w[1].1 > w[0].1 && w[1].1 >= w[2].1 && w[1].1 > 0.05 * peak).count()
}

fn hand_at(out: &Outcome, t: f64) -> Vector3<f64> {
    let s = out.record.samples.iter().min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs())).unwrap();
    s.tasks[0].task.unwrap().value
}

#[test]
fn a_goal_jump_keeps_the_deadline_and_the_speed_smooth() {
    let (first, second) = goals();
    let (mut sim, task) = reach(first);
    sim.schedule(0.4, task, Goal::Point(second), Retiming::KeepDeadline).unwrap();
    let out = run_to(&mut sim, 1.0);
    let error = (out.report.tasks[0].value - second).norm();
    let v = speeds(&out);
    let ((at, around), maxima) = (event_step(&v, 0.4), speed_maxima(&v));
    println!(
        "keep deadline: error {error:.2e} m, speed step at the change {:.4} % of the peak, within ±20 ms {:.4} %, \
         largest anywhere {:.4} %, {maxima} maxima",
        100.0 * at,
        100.0 * around,
        100.0 * largest_speed_step(&v),
    );
    assert!(error <= 1e-3, "new goal missed by {error} m");
    assert!(at <= 2.0 * around, "the speed jumps at the change: {at} against {around} around it");
    assert_eq!(maxima, 1, "one bell, not a second one started at the jump");
    // The jump did change the gesture: halfway after it, the hand is off the line to the old goal.
    let p0 = hand_position(&Model::paper_arm(), &q0());
    let (mid, axis) = (hand_at(&out, 0.7) - p0, (first - p0).normalize());
    assert!((mid - axis * mid.dot(&axis)).norm() > 0.05, "the hand heads for the new goal");
}

#[test]
fn a_new_gate_ends_the_gesture_at_its_own_deadline() {
    let (first, second) = goals();
    let (mut sim, task) = reach(first);
    sim.schedule(0.4, task, Goal::Point(second), Retiming::NewGate { duration: 0.8 }).unwrap();
    let out = run_to(&mut sim, 1.3);
    let v = speeds(&out);
    let (step, around) = event_step(&v, 0.4);
    let at = |t: f64| (hand_at(&out, t) - second).norm();
    println!(
        "new gate: {:.1} mm to go at the old deadline, {:.2e} m at the new one, step at the change {:.4} %, \
         within ±20 ms {:.4} %",
        1e3 * at(1.0),
        at(1.2),
        100.0 * step,
        100.0 * around
    );
    assert_eq!(sim.scene().gates()[0].end(), Some(0.4 + 0.8), "the deadline moved to now + duration");
    assert!(at(1.0) > 0.01, "still on the way at the old deadline");
    assert!(at(1.2) <= 1e-3 && out.report.tasks[0].error <= 1e-3, "arrived at the new deadline");
    assert!(step <= 2.0 * around, "the speed jumps at the change: {step} against {around} around it");
    assert_eq!(speed_maxima(&v), 1);
    // Γ is continuous at the change (Gate::retimed): the samples either side differ by Γ's own
    // slope over 1 ms, not by a jump.
    let gamma = |t: f64| out.record.samples.iter().find(|s| (s.t - t).abs() < 1e-9).unwrap().gamma[0];
    let (before, after) = (gamma(0.399), gamma(0.401));
    assert!((after - before).abs() < 0.02 * before, "Γ {before} → {after}");
}

/// A goal that jumps 20 cm back and forth every 5 ms for 60 % of the gesture, from a control
/// loop: the integrator copes, the speed stays that of one gesture, and the last goal is met on
/// time.
#[test]
fn a_goal_toggling_every_few_milliseconds_does_not_break_the_integrator() {
    let (first, second) = goals();
    let (mut plain, _) = reach(first);
    let plain = run_to(&mut plain, 1.0);
    let plain_peak = speeds(&plain).iter().map(|x| x.1).fold(0.0, f64::max);
    let (mut sim, task) = reach(first);
    let mut peak: f64 = 0.0;
    let mut last = first;
    let mut hand = hand_position(&Model::paper_arm(), sim.q(0));
    for k in 1..=1000 {
        if k % 5 == 0 && k < 600 {
            last = if last == first { second } else { first };
            sim.retarget(task, Goal::Point(last), Retiming::KeepDeadline).unwrap();
        }
        sim.step(TICK).unwrap();
        let next = hand_position(&Model::paper_arm(), sim.q(0));
        peak = peak.max((next - hand).norm() / TICK);
        hand = next;
    }
    let hand = hand_position(&Model::paper_arm(), sim.q(0));
    let error = (hand - last).norm();
    println!(
        "toggling: error {error:.2e} m, {} evaluations, peak speed {peak:.3} m/s (one gesture: {plain_peak:.3})",
        sim.stats().evaluations
    );
    assert!(error <= 1e-3, "last goal missed by {error} m");
    // While the goal toggles, the target (a critically damped follower of the goal in σ, see
    // MovingTarget::retarget) averages the two; the last 10 cm are left for the last 0.4 s.
    // Toggling until late would need a fast hand by the physics of a deadline, not by a fault:
    // 10 cm in the last 50 ms is a 4 m/s minimum-jerk peak.
    assert!(peak <= 1.1 * plain_peak, "peak hand speed {peak} m/s");
    assert!(sim.stats().evaluations < 20 * plain.report.stats.evaluations.max(1000), "{:?}", sim.stats());
}

/// Hand-over: the goal moves along a cubic path and stops at the deadline; the hand meets it
/// there with one speed maximum. The same path passed linearly kinks the speed at the interior
/// waypoint (the target's velocity jumps there) and is still moving at the deadline, where the
/// hand stops with it: a second maximum and a step. That is why the cubic exists.
#[test]
fn a_hand_over_meets_the_moving_hand_at_the_deadline() {
    let points = vec![
        (0.0, Vector3::new(0.30, -0.85, 0.75)),
        (0.6, Vector3::new(0.20, -0.90, 0.70)),
        (1.2, Vector3::new(0.05, -0.85, 0.72)),
    ];
    let mut steps = Vec::new();
    for interpolation in [Interpolation::Cubic, Interpolation::Linear] {
        let path = Arc::new(Waypoints::new(points.clone()).unwrap().interpolated(interpolation));
        let (mut sim, _) = arm_scene(
            |gate| {
                MovingTarget::toward(gate, Vector3::zeros(), Stiffness::isotropic(1.0).unwrap())
                    .unwrap()
                    .ending_on(path)
            },
            1.2,
        );
        let out = run_to(&mut sim, 1.2);
        let error = (out.report.tasks[0].value - points[2].1).norm();
        let v = speeds(&out);
        println!(
            "{interpolation:?}: error {error:.2e} m, maxima {}, step {:.3} %",
            speed_maxima(&v),
            100.0 * largest_speed_step(&v)
        );
        assert!(error <= 1e-3, "{interpolation:?}: the hand missed the partner's by {error} m");
        steps.push(largest_speed_step(&v));
        if interpolation == Interpolation::Cubic {
            assert_eq!(speed_maxima(&v), 1);
            assert!(largest_speed_step(&v) <= 0.02);
        }
    }
    assert!(steps[1] > 2.0 * steps[0], "the linear path's kink shows in the speed: {steps:?}");
}

#[test]
fn bad_changes_of_goal_are_typed_errors() {
    let (first, second) = goals();
    let (mut sim, task) = reach(first);
    let field = |e: SynergyError| matches!(e, SynergyError::Field { .. });
    assert!(matches!(
        sim.retarget(FieldId(7), Goal::Point(second), Retiming::KeepDeadline),
        Err(SynergyError::UnknownField(7))
    ));
    assert!(
        field(sim.retarget(FieldId(1), Goal::Point(second), Retiming::KeepDeadline).unwrap_err()),
        "range of motion has no goal"
    );
    let rotation = Goal::Rotation(Rotation3::identity());
    assert!(field(sim.retarget(task, rotation, Retiming::KeepDeadline).unwrap_err()), "a position task takes a point");
    let nan = Goal::Point(Vector3::new(f64::NAN, 0.0, 0.0));
    assert!(field(sim.retarget(task, nan, Retiming::KeepDeadline).unwrap_err()));
    assert!(sim.retarget(task, Goal::Point(second), Retiming::NewGate { duration: -1.0 }).is_err());
    assert!(sim.schedule(f64::NAN, task, Goal::Point(second), Retiming::KeepDeadline).is_err());
    // Late in the gesture the gate moves too fast to be stretched far: the error says how far.
    // At 60 %, Γ = h(0.6)/(0.4 s) = 5.44/s: at most 3/Γ = 0.55 s (Gate::retimed).
    for _ in 0..600 {
        sim.step(TICK).unwrap();
    }
    let err = sim.retarget(task, Goal::Point(second), Retiming::NewGate { duration: 2.0 }).unwrap_err();
    assert!(err.to_string().contains("at most 0.551 s"), "{err}");
    sim.retarget(task, Goal::Point(second), Retiming::NewGate { duration: 0.5 }).unwrap();
    for _ in 0..550 {
        sim.step(TICK).unwrap();
    }
    let err = sim.retarget(task, Goal::Point(first), Retiming::KeepDeadline).unwrap_err();
    assert!(err.to_string().contains("the gesture is over"), "{err}");
    let hand = hand_position(&Model::paper_arm(), sim.q(0));
    assert!((hand - second).norm() <= 1e-3, "the late change was met: {}", (hand - second).norm());
}
