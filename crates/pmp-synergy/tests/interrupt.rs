//! `Simulation::set_interrupt`: the poll runs before every integrator step, and the run ends
//! with `SynergyError::Interrupted` at the first poll that answers `true`, under both
//! integrators and through the re-timing runs of a rate-limited gesture.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::Vector3;
use pmp_chain::Model;
use pmp_field::{PositionField, RangeOfMotion};
use pmp_synergy::{Gate, Integrator, Interrupt, RateLimits, RunOptions, Scene, Simulation, SynergyError};

/// The paper arm reaching 0.6 m in 1 s (with `limits`, if given).
fn reach(integrator: Integrator, limits: Option<RateLimits>) -> Simulation {
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    let q0 = vec![0.0, 0.0, 0.0, 30f64.to_radians(), 0.0, 0.0, 0.0];
    let mut scene = Scene::new();
    let body = scene.add_body("arm", arm, q0).unwrap();
    if let Some(limits) = limits {
        scene.set_limits(body, limits).unwrap();
    }
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
    let goal = Vector3::new(-0.1, -0.45, 0.1);
    scene.add_field(body, gate, PositionField::reach(hand, goal, gate, 1.0, 50.0).unwrap()).unwrap();
    scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
    Simulation::new(scene, integrator).unwrap()
}

/// An interrupt that counts its polls and asks to stop at poll number `stop_at` (1-based).
fn counting(stop_at: usize) -> (Interrupt, Arc<AtomicUsize>) {
    let polls = Arc::new(AtomicUsize::new(0));
    let seen = polls.clone();
    (Interrupt::new(move || seen.fetch_add(1, Ordering::Relaxed) + 1 >= stop_at), polls)
}

const INTEGRATORS: [Integrator; 2] = [Integrator::Adaptive { tolerance: 1e-5 }, Integrator::Euler { dt: 1e-3 }];

#[test]
fn the_interrupt_is_polled_once_per_step() {
    for integrator in INTEGRATORS {
        let mut sim = reach(integrator, None);
        let (interrupt, polls) = counting(usize::MAX);
        sim.set_interrupt(Some(interrupt));
        let outcome = sim.run(&RunOptions::default()).unwrap();
        let stats = outcome.report.stats;
        // One poll before each attempted step: accepted (`steps`) or rejected (adaptive only).
        assert_eq!(polls.load(Ordering::Relaxed), stats.steps + stats.rejected, "{integrator:?}");
        assert!(stats.steps > 10, "{integrator:?}: {stats:?}");
    }
}

#[test]
fn a_run_stops_at_the_poll_that_asks_it() {
    for integrator in INTEGRATORS {
        let stop_at = 5;
        let mut sim = reach(integrator, None);
        let (interrupt, polls) = counting(stop_at);
        sim.set_interrupt(Some(interrupt));
        match sim.run(&RunOptions::default()) {
            Err(SynergyError::Interrupted { t }) => assert!((0.0..1.0).contains(&t), "{integrator:?}: t = {t}"),
            other => panic!("{integrator:?}: expected Interrupted, got {other:?}"),
        }
        // Stopped at that poll: no step after it, and no poll either.
        assert_eq!(polls.load(Ordering::Relaxed), stop_at, "{integrator:?}");
        let stats = sim.stats();
        assert_eq!(stats.steps + stats.rejected, stop_at - 1, "{integrator:?}: {stats:?}");
        // Removed, the interrupt no longer stops the run (from where it stood).
        sim.set_interrupt(None);
        assert!(sim.run(&RunOptions::default()).is_ok(), "{integrator:?}");
    }
}

#[test]
fn a_rate_limited_gesture_is_interrupted_while_it_is_timed() {
    // With rate limits, `run` first runs the gesture to time it (`fit`): the interrupt stops
    // that run, and the error comes through the timing unchanged.
    let limits = RateLimits { velocity: Some(vec![0.5; 7]), ..RateLimits::default() };
    let mut sim = reach(Integrator::default(), Some(limits));
    let (interrupt, polls) = counting(20);
    sim.set_interrupt(Some(interrupt));
    assert!(matches!(sim.run(&RunOptions::default()), Err(SynergyError::Interrupted { .. })));
    assert_eq!(polls.load(Ordering::Relaxed), 20);
}
