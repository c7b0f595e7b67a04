//! Appendix A3's claim, measured: a forward model learnt by babbling on the *true* arm corrects
//! a wrong nominal model. (The example `learned_model` is the long version, with its numbers in
//! BENCHMARKS.md.)
//!
//! True arm: upper arm +4 %, forearm −3 %, elbow 2° off. Both the learned and the nominal
//! analytic field reach 50 targets from the same posture; both final postures go through the
//! TRUE arm. The learned model's RMS error must be at most a third of the nominal one's. And
//! the learned field's f32 kernel (its default) must not move any reach by more than the
//! network's own error: the same reach in f64 lands within its held-out RMS.

use std::sync::Arc;

use nalgebra::Vector3;
use pmp::chain::{Data, Model, PaperArmDimensions};
use pmp::field::{Field, GateId, PositionField, RangeOfMotion};
use pmp::synergy::{Gate, Integrator, RunOptions, Scene, Simulation};
use pmp_neural::{Babbling, LearnedPositionField, ModelSource, Output, Precision, Training, uniform_postures};

const CENTRE_DEG: [f64; 7] = [0.0, 30.0, 45.0, 60.0, 0.0, 5.0, 0.0];
const HALF_DEG: [f64; 7] = [40.0, 30.0, 40.0, 40.0, 20.0, 15.0, 20.0];

fn region(shrink: f64) -> Vec<(f64, f64)> {
    CENTRE_DEG
        .iter()
        .zip(HALF_DEG)
        .map(|(c, h)| ((c - shrink * h).to_radians(), (c + shrink * h).to_radians()))
        .collect()
}

fn reach(field: impl Field + 'static) -> Vec<f64> {
    let mut scene = Scene::new();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
    let q0 = CENTRE_DEG.iter().map(|d| d.to_radians()).collect();
    let body = scene.add_body("arm", Model::paper_arm(), q0).unwrap();
    scene.add_field(body, gate, field).unwrap();
    scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
    let outcome = Simulation::new(scene, Integrator::default()).unwrap().run(&RunOptions::default()).unwrap();
    outcome.report.bodies[0].q.clone()
}

fn rms(e: &[f64]) -> f64 {
    (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
}

#[test]
fn a_network_learnt_on_the_true_arm_reaches_three_times_closer_than_the_nominal_model() {
    let dims = PaperArmDimensions { l1: 0.52, l2: 0.485, elbow_offset: 2f64.to_radians(), ..Default::default() };
    let truth = Model::paper_arm_with(&dims).unwrap();
    let mut sensors = ModelSource::new(truth.clone(), "hand_tip", Output::Position).unwrap();
    let data =
        Babbling { samples: 10_000, ranges: Some(region(1.0)), ..Babbling::default() }.run(&mut sensors).unwrap();
    // An iteration budget, not a time budget: the result does not depend on the machine's load.
    let training = Training { iterations: 60, max_seconds: 600.0, ..Training::default() };
    let network = Arc::new(training.train(&data).unwrap());

    let hand = truth.frame_id("hand_tip").unwrap();
    let nominal_hand = Model::paper_arm().frame_id("hand_tip").unwrap();
    let mut d = Data::new(&truth);
    let mut true_hand = |q: &[f64]| -> Vector3<f64> {
        d.update(&truth, q).unwrap();
        d.frame_position(hand).coords
    };
    let (mut learned, mut nominal, mut precision) = (Vec::new(), Vec::new(), Vec::new());
    for q in uniform_postures(&region(0.6), 50, 11) {
        let goal = true_hand(&q);
        let field = LearnedPositionField::reach(network.clone(), goal, GateId(0), 1.0, 50.0).unwrap();
        let q_l = reach(field.clone());
        let q_d = reach(field.with_precision(Precision::Double));
        let q_n = reach(PositionField::reach(nominal_hand, goal, GateId(0), 1.0, 50.0).unwrap());
        learned.push((true_hand(&q_l) - goal).norm());
        nominal.push((true_hand(&q_n) - goal).norm());
        precision.push((true_hand(&q_l) - true_hand(&q_d)).norm());
    }
    let own = network.report().expect("trained").validation_rms;
    let moved = precision.iter().copied().fold(0.0, f64::max);
    eprintln!("f32 against f64: the reach moves by at most {:.3} µm; held-out RMS {:.3} mm", moved * 1e6, own * 1e3);
    assert!(moved <= own, "f32 moved a reach by {:.2e} m, the network's own error is {own:.2e} m", moved);
    let (l, n) = (rms(&learned), rms(&nominal));
    // The nominal model's error is the miscalibration itself (≈ 1 cm here: +2 cm, −1.5 cm and
    // 2° at the elbow partly cancel in front of the body); the learned one is the network's
    // fit error where the gesture ends. A3's claim is "several times smaller": a third.
    eprintln!("true-arm reach error: learned RMS {:.2} mm, nominal {:.2} mm", l * 1e3, n * 1e3);
    assert!(n > 5e-3, "the miscalibration must matter: nominal RMS {n} m");
    assert!(l <= n / 3.0, "learned RMS {:.2} mm vs nominal {:.2} mm", l * 1e3, n * 1e3);
}
