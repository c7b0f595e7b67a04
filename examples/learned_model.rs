//! Model correction by a learned forward model (appendix A3: "it can compensate for model and
//! sensory inaccuracies").
//!
//! The *true* arm is the paper arm with the upper arm 4 % long, the forearm 3 % short and the
//! elbow 2° off; the robot's *nominal* model is `Model::paper_arm()`. The robot babbles on the
//! true arm (its own sensors see where the hand really goes), trains a network, and reaches a
//! set of targets by PMP gestures through the learned field (Eq. 7 with Jᵀ F by Eq. A23). The
//! same targets are reached with the analytic field on the nominal model. Both final postures
//! are then put through the TRUE arm: how far is the real hand from the target?
//!
//! Babbling covers a region of the joint space around the working posture (the targets lie in
//! front of the body); `--whole` babbles over the whole joint ranges instead.
//!
//! `cargo run --release --example learned_model [-- --samples N --hidden 64,64 --seconds S --whole]`

use std::sync::Arc;

use nalgebra::Vector3;
use pmp::chain::{Data, Model, PaperArmDimensions};
use pmp::field::{Field, PositionField, RangeOfMotion};
use pmp::synergy::{Gate, Integrator, RunOptions, Scene, Simulation};
use pmp_neural::{Babbling, LearnedPositionField, ModelSource, Output, Training, uniform_postures};

/// The working posture (deg) and the half-widths of the babbling region around it (deg).
const CENTRE_DEG: [f64; 7] = [0.0, 30.0, 45.0, 60.0, 0.0, 5.0, 0.0];
const HALF_DEG: [f64; 7] = [40.0, 30.0, 40.0, 40.0, 20.0, 15.0, 20.0];

fn true_arm() -> Model {
    let dims = PaperArmDimensions { l1: 0.52, l2: 0.485, elbow_offset: 2f64.to_radians(), ..Default::default() };
    Model::paper_arm_with(&dims).expect("finite dimensions")
}

fn region(shrink: f64) -> Vec<(f64, f64)> {
    CENTRE_DEG
        .iter()
        .zip(HALF_DEG)
        .map(|(c, h)| ((c - shrink * h).to_radians(), (c + shrink * h).to_radians()))
        .collect()
}

/// The final posture of a 1 s covert reach to `goal` from the working posture, with `field`
/// and the range of motion (paper gains K₁/B = 1, K₂ = 50).
fn reach(field: impl Field + 'static) -> Result<Vec<f64>, Box<dyn std::error::Error>> {
    let mut scene = Scene::new();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0)?);
    let q0: Vec<f64> = CENTRE_DEG.iter().map(|d| d.to_radians()).collect();
    let body = scene.add_body("arm", Model::paper_arm(), q0)?;
    scene.add_field(body, gate, field)?;
    scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0)?)?;
    let outcome = Simulation::new(scene, Integrator::default())?.run(&RunOptions::default())?;
    Ok(outcome.report.bodies[0].q.clone())
}

fn stats(mut e: Vec<f64>) -> (f64, f64, f64) {
    e.sort_by(f64::total_cmp);
    let rms = (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
    (e[e.len() / 2], rms, e[e.len() - 1])
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str| args.iter().position(|a| a == flag).and_then(|i| args.get(i + 1)).cloned();
    let samples = value("--samples").map_or(Ok(20_000), |s| s.parse())?;
    let seconds = value("--seconds").map_or(Ok(100.0), |s| s.parse())?;
    let hidden: Vec<usize> =
        value("--hidden").unwrap_or("64,64".into()).split(',').map(str::parse).collect::<Result<_, _>>()?;
    let whole = args.iter().any(|a| a == "--whole");

    // Babble on the true arm and learn.
    let mut sensors = ModelSource::new(true_arm(), "hand_tip", Output::Position)?;
    let babbling = Babbling { samples, ranges: (!whole).then(|| region(1.0)), ..Babbling::default() };
    let data = babbling.run(&mut sensors)?;
    let network = Arc::new(Training { hidden, max_seconds: seconds, ..Training::default() }.train(&data)?);
    let r = network.report().expect("trained");
    println!(
        "learned {} from {} babbled samples in {:.0} s: held-out RMS {:.2} mm",
        network.architecture().describe(),
        r.samples,
        r.seconds,
        r.validation_rms * 1e3
    );

    // Targets where the true hand goes at postures inside the region (60 % of it).
    let truth = true_arm();
    let hand = truth.frame_id("hand_tip")?;
    let mut data = Data::new(&truth);
    let mut true_hand = |q: &[f64]| -> Result<Vector3<f64>, Box<dyn std::error::Error>> {
        data.update(&truth, q)?;
        Ok(data.frame_position(hand).coords)
    };
    let (mut learned, mut nominal) = (Vec::new(), Vec::new());
    let targets = uniform_postures(&region(0.6), 60, 11);
    let clock = std::time::Instant::now();
    for q in &targets {
        let goal = true_hand(q)?;
        let gate = pmp::field::GateId(0);
        let q_learned = reach(LearnedPositionField::reach(network.clone(), goal, gate, 1.0, 50.0)?)?;
        let nominal_hand = Model::paper_arm().frame_id("hand_tip")?;
        let q_nominal = reach(PositionField::reach(nominal_hand, goal, gate, 1.0, 50.0)?)?;
        learned.push((true_hand(&q_learned)? - goal).norm());
        nominal.push((true_hand(&q_nominal)? - goal).norm());
    }
    let (lm, lr, lx) = stats(learned);
    let (nm, nr, nx) = stats(nominal);
    println!("{} targets, 2 gestures each, in {:.2} s", targets.len(), clock.elapsed().as_secs_f64());
    println!("true-arm hand error   median     RMS     max");
    println!("  nominal model     {:6.2} mm {:6.2} mm {:6.2} mm", nm * 1e3, nr * 1e3, nx * 1e3);
    println!("  learned model     {:6.2} mm {:6.2} mm {:6.2} mm", lm * 1e3, lr * 1e3, lx * 1e3);
    println!("the learned model's RMS error is {:.1}× smaller", nr / lr);
    Ok(())
}
