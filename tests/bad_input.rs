//! Bad input gets a typed error, an unreachable goal a smooth gesture and an honest report.

use nalgebra::Vector3;
use pmp::chain::Model;
use pmp::field::{FieldError, MovingTarget, PositionField, Stiffness};
use pmp::figures::{START_DEG, fig6_reach};
use pmp::synergy::{Compliance, Gate, GateError, Integrator, RunOptions, Scene, Simulation, SynergyError, analysis};

#[test]
fn unreachable_goal_gives_a_smooth_gesture_and_says_not_reached() {
    let mut reach = fig6_reach(Integrator::default());
    // 3 m from the shoulder: the arm reaches 1.24 m at most.
    reach.goal = Vector3::new(0.0, -3.0, 0.0);
    let o = reach.run().unwrap();
    let task = &o.report.tasks[0];
    assert!(!o.report.reached && !task.reached);
    // The hand ends stretched toward the goal: the residual is at least 3 − 1.24 m and the hand
    // points at the goal (within a few degrees: the flow slows down near the stretched
    // singular posture).
    assert!(task.error >= 3.0 - 1.24 - 1e-9, "{}", task.error);
    assert!(task.error <= 3.0 - 1.24 + 0.05, "{}", task.error);
    let v = o.record.task_speeds(0);
    assert!(v.iter().all(|x| x.is_finite()));
    assert_eq!(analysis::count_peaks(&v, 0.01), 1, "a single smooth speed maximum");
}

#[test]
fn non_finite_targets_are_typed_errors() {
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let goal = Vector3::new(0.3, bad, 0.2);
        let err = PositionField::reach(hand, goal, pmp::field::GateId(0), 1.0, 50.0).unwrap_err();
        assert!(matches!(err, FieldError::Invalid { .. }), "{err}");
        assert!(MovingTarget::toward(pmp::field::GateId(0), goal, Stiffness::Isotropic(1.0)).is_err());
    }
    assert!(Stiffness::isotropic(0.0).is_err());
    assert!(Stiffness::isotropic(-1.0).is_err());
    assert!(Stiffness::isotropic(f64::NAN).is_err());
}

#[test]
fn non_positive_durations_are_typed_errors() {
    for d in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(Gate::terminal(0.0, d), Err(GateError::Duration(_))), "{d}");
    }
    assert!(matches!(Gate::terminal(f64::NAN, 1.0), Err(GateError::Start(_))));
    assert!(matches!(Gate::constant(0.0, -1.0), Err(GateError::Rate(_))));
}

#[test]
fn scene_and_integrator_errors() {
    let arm = Model::paper_arm();
    let q0: Vec<f64> = START_DEG.iter().map(|d| d.to_radians()).collect();
    let mut scene = Scene::new();
    assert!(matches!(scene.add_body("short", arm.clone(), vec![0.0; 6]), Err(SynergyError::Body { .. })));
    let mut nan = q0.clone();
    nan[2] = f64::NAN;
    assert!(matches!(scene.add_body("nan", arm.clone(), nan), Err(SynergyError::Body { .. })));
    let body = scene.add_body("right", arm.clone(), q0).unwrap();
    assert!(matches!(
        scene.set_compliance(body, Compliance::Diagonal(vec![1.0; 3])),
        Err(SynergyError::Compliance { .. })
    ));
    assert!(matches!(
        scene.set_compliance(body, Compliance::Diagonal(vec![-1.0; 7])),
        Err(SynergyError::Compliance { .. })
    ));
    let hand = arm.frame_id("hand_tip").unwrap();
    // A field bound to a gate the scene does not have.
    let field = PositionField::reach(hand, Vector3::new(0.3, -0.5, 0.5), pmp::field::GateId(3), 1.0, 50.0).unwrap();
    assert!(matches!(scene.add_field(body, pmp::field::GateId(0), field), Err(SynergyError::UnknownGate { .. })));
    // No gate at all: no default end.
    let mut sim = Simulation::new(Scene::new(), Integrator::default()).unwrap();
    assert!(matches!(sim.run(&RunOptions::default()), Err(SynergyError::NoDuration)));
    assert!(matches!(sim.step(0.0), Err(SynergyError::Option(_))));
    assert!(matches!(sim.step(f64::NAN), Err(SynergyError::Option(_))));
    for bad in
        [Integrator::Euler { dt: 0.0 }, Integrator::Euler { dt: -1e-4 }, Integrator::Adaptive { tolerance: f64::NAN }]
    {
        assert!(matches!(Simulation::new(Scene::new(), bad), Err(SynergyError::Option(_))));
    }
}
