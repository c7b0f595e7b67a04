//! A constant gate that opens with the reach's terminal gate (both at t = 0): the constant
//! gate's weight against the terminal clock, Γ_c/Γ*, would be 0/0 at the start and unbounded
//! just after; the gesture must run and reach (it failed with a non-finite torque).

use nalgebra::Vector3;
use pmp_chain::Model;
use pmp_field::{PositionField, RangeOfMotion};
use pmp_synergy::{Gate, Integrator, RunOptions, Scene, Simulation};

#[test]
fn a_constant_gate_opening_with_the_reach_runs_and_reaches() {
    for integrator in [Integrator::default(), Integrator::Euler { dt: 1e-4 }] {
        let arm = Model::paper_arm();
        let hand = arm.frame_id("hand_tip").unwrap();
        let q0 = arm.mid_configuration();
        let mut scene = Scene::new();
        let body = scene.add_body("arm", arm, q0).unwrap();
        let reach = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
        let always = scene.add_gate(Gate::constant(0.0, 2.0).unwrap());
        let goal = Vector3::new(0.3, -0.5, 0.6);
        scene.add_field(body, reach, PositionField::reach(hand, goal, reach, 1.0, 50.0).unwrap()).unwrap();
        scene.add_field(body, always, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
        let outcome = Simulation::new(scene, integrator).unwrap().run(&RunOptions::default()).unwrap();
        // The adaptive flow ends on the goal to its usual 1e-6 m or better; the paper's
        // saturated Euler stops short by e^(−σ_eff) ≈ 3e-4 of the 0.4 m reach at most.
        let bound = if matches!(integrator, Integrator::Euler { .. }) { 1e-3 } else { 1e-6 };
        assert!(outcome.report.tasks[0].error < bound, "{integrator:?}: {:?}", outcome.report.tasks[0]);
    }
}
