//! Shapes taken up and put down in mid-gesture (`Simulation::carry`, `schedule_carry`): a field
//! sees the change at its instant, re-timed with the gates when the gesture is re-run to keep
//! its rate limits, gets a fresh workspace, and is carried again by a re-run from the start.

use std::sync::{Arc, Mutex};

use nalgebra::Vector3;
use pmp_chain::{FrameId, Model, Pose};
use pmp_field::{Clock, Field, FieldError, FieldWork, Gating, PositionField, State};
use pmp_synergy::{BodyId, Gate, Integrator, RateLimits, RunOptions, Scene, Simulation, SynergyError, Timing};

/// What a probe saw: (t, carried) at each evaluation, and how many workspaces it was given.
#[derive(Debug, Default)]
struct Seen {
    evaluations: Vec<(f64, bool)>,
    works: usize,
}

/// A field with one "shape" on `frame`: no torque, it only records whether it is carried.
#[derive(Debug)]
struct Probe {
    frame: FrameId,
    carried: bool,
    seen: Arc<Mutex<Seen>>,
}

impl Field for Probe {
    fn name(&self) -> &str {
        "probe"
    }
    fn gating(&self) -> Gating {
        Gating::Paced
    }
    fn make_work(&self, _: &Model) -> FieldWork {
        self.seen.lock().unwrap().works += 1;
        FieldWork::default()
    }
    fn reset(&mut self) {
        self.carried = true;
    }
    fn carry(&mut self, frame: FrameId, carried: bool) -> bool {
        let changed = frame == self.frame && carried != self.carried;
        if frame == self.frame {
            self.carried = carried;
        }
        changed
    }
    fn add_torques(&self, _: &State, clock: &Clock, _: &mut FieldWork, _: &mut [f64]) -> Result<(), FieldError> {
        self.seen.lock().unwrap().evaluations.push((clock.t, self.carried));
        Ok(())
    }
}

/// The paper's arm reaching 0.6 m in 1 s (as tests/limits.rs), a probe on its hand; `limits`: a
/// velocity limit of 0.5 rad/s that the reach breaks, so that `run` re-times it.
fn simulation(limits: bool) -> (Simulation, FrameId, Arc<Mutex<Seen>>) {
    let model = Model::paper_arm();
    let hand = model.frame_id("hand_tip").unwrap();
    let mut scene = Scene::new();
    let q0 = vec![0.0, 0.0, 0.0, 30f64.to_radians(), 0.0, 0.0, 0.0];
    let body = scene.add_body("arm", model, q0).unwrap();
    if limits {
        let limits = RateLimits { velocity: Some(vec![0.5; 7]), ..RateLimits::default() };
        scene.set_limits(body, limits).unwrap();
    }
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
    let goal = Vector3::new(-0.1, -0.45, 0.1);
    scene.add_field(body, gate, PositionField::reach(hand, goal, gate, 1.0, 50.0).unwrap()).unwrap();
    let seen = Arc::new(Mutex::new(Seen::default()));
    scene.add_field(body, gate, Probe { frame: hand, carried: true, seen: seen.clone() }).unwrap();
    (Simulation::new(scene, Integrator::default()).unwrap(), hand, seen)
}

#[test]
fn a_scheduled_carry_takes_effect_at_its_instant_as_run() {
    for limits in [false, true] {
        let (mut sim, hand, seen) = simulation(limits);
        sim.schedule_carry(0.4, BodyId(0), hand, false).unwrap();
        let outcome = sim.run(&RunOptions { timing: Timing::WithinLimits, ..RunOptions::default() }).unwrap();
        let at = sim.time_as_run(0.4);
        if limits {
            assert!(
                outcome.report.timing.as_ref().is_some_and(|t| t.stretch > 1.0),
                "re-timed: {:?}",
                outcome.report.timing
            );
            assert!(at > 0.4);
        }
        let seen = seen.lock().unwrap();
        // The last run only (a re-timed gesture runs twice): from its start, carried again.
        let last = seen.evaluations.iter().rposition(|(t, _)| *t == 0.0).unwrap();
        let run = &seen.evaluations[last..];
        assert!(run.iter().any(|(t, _)| *t > at), "the run goes on past the change");
        // At the instant itself the stretch before it ends (its last evaluations see the shape
        // still carried) and the one after it starts (put down).
        for &(t, carried) in run.iter().filter(|(t, _)| *t != at) {
            assert_eq!(carried, t < at, "t = {t}, put down at {at} (limits: {limits})");
        }
        assert!(run.iter().any(|&(t, carried)| t == at && !carried), "the stretch after it starts at {at}");
        // A fresh workspace at every start and at every change.
        let (starts, changes) = (if limits { 2 } else { 1 }, if limits { 2 } else { 1 });
        assert_eq!(seen.works, starts + changes, "limits: {limits}");
    }
}

#[test]
fn carry_now_counts_the_fields_it_changed_and_checks_its_arguments() {
    let (mut sim, hand, _) = simulation(false);
    assert_eq!(sim.carry(BodyId(0), hand, false).unwrap(), 1);
    assert_eq!(sim.carry(BodyId(0), hand, false).unwrap(), 0, "already put down");
    assert!(matches!(sim.carry(BodyId(3), hand, true), Err(SynergyError::UnknownBody(3))));
    // A frame of a larger model is not one of this body's.
    let big = Model::paper_arm().with_frame("extra", hand, Pose::identity()).unwrap();
    let outside = big.frame_id("extra").unwrap();
    assert!(matches!(sim.carry(BodyId(0), outside, true), Err(SynergyError::Body { .. })));
    assert!(sim.schedule_carry(f64::NAN, BodyId(0), hand, true).is_err());
    assert!(sim.schedule_carry(-1.0, BodyId(0), hand, true).is_err(), "before now");
}

#[test]
fn a_task_whose_gate_closes_before_the_end_is_judged_there() {
    // The reach on a gate closing at 1 s, the run going on to 1.5 s (a second gate): the task is
    // judged at its deadline (Euler: at the first tick past it), for both integrators.
    for integrator in [Integrator::default(), Integrator::Euler { dt: 1e-3 }] {
        let arm = Model::paper_arm();
        let hand = arm.frame_id("hand_tip").unwrap();
        let mut scene = Scene::new();
        let body = scene.add_body("arm", arm, vec![0.0, 0.0, 0.0, 30f64.to_radians(), 0.0, 0.0, 0.0]).unwrap();
        let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
        let later = scene.add_gate(Gate::terminal(1.0, 0.5).unwrap());
        let goal = Vector3::new(-0.1, -0.45, 0.1);
        scene.add_field(body, gate, PositionField::reach(hand, goal, gate, 1.0, 50.0).unwrap()).unwrap();
        scene.add_field(body, later, pmp_field::RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
        let outcome = Simulation::new(scene, integrator)
            .unwrap()
            .run(&RunOptions::default())
            .map_err(|e| format!("{integrator:?}: {e}"))
            .unwrap();
        let task = &outcome.report.tasks[0];
        let tick = if matches!(integrator, Integrator::Euler { .. }) { 1e-3 } else { 1e-12 };
        assert!((1.0..=1.0 + tick).contains(&task.at), "{integrator:?}: judged at {}", task.at);
        assert!(outcome.report.final_time >= 1.5 - 1e-9 && task.reached, "{integrator:?}: {task:?}");
    }
}
