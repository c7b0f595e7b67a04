//! The learned forward model (appendix A3): one forward pass + Jᵀ F of a 7 → 64 → 64 → 3
//! network (Eqs. A18, A23) in f64 and in the fields' f32 kernel, the same with J v (Eq. A21),
//! and a covert Fig. 6 gesture through the learned field (f32, and f64) against the analytic
//! one.

use std::hint::black_box;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use pmp::chain::Model;
use pmp::field::{Field, GateId, PositionField};
use pmp::synergy::{Gate, Integrator, RunOptions, Scene, Simulation};
use pmp_neural::{Babbling, LearnedPositionField, ModelSource, Network, Output, Precision, Training};

/// A 7-w-w-3 network with generic (briefly trained) weights: the products' cost does not
/// depend on how well it is trained.
fn network(width: usize) -> Network {
    let mut arm = ModelSource::new(Model::paper_arm(), "hand_tip", Output::Position).unwrap();
    let data = Babbling { samples: 2000, ..Babbling::default() }.run(&mut arm).unwrap();
    Training { hidden: vec![width, width], adam_epochs: 2, iterations: 10, ..Training::default() }.train(&data).unwrap()
}

/// The network `scenarios/fig6_learned.toml` reaches through (trained on Fig. 6's region): a
/// gesture's step count depends on how smooth and accurate the network is, so the covert
/// gesture is also timed on it.
fn scenario_network() -> Network {
    Network::load(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/models/paper_arm_hand.safetensors")).unwrap()
}

const Q: [f64; 7] = [0.1, 0.3, 0.5, 0.9, 0.1, 0.05, -0.1];
/// Fig. 6's goal offset from the start (m).
const FIG6_OFFSET: [f64; 3] = [0.311859694699, -0.571742773615, -0.810835206217];

fn fig6(field: impl Field + 'static) -> Simulation {
    let mut scene = Scene::new();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
    let q0 = vec![0.0, 0.0, 0.0, 30f64.to_radians(), 0.0, 0.0, 0.0];
    let body = scene.add_body("arm", Model::paper_arm(), q0).unwrap();
    scene.add_field(body, gate, field).unwrap();
    Simulation::new(scene, Integrator::default()).unwrap()
}

fn bench(c: &mut Criterion) {
    let small = network(32);
    let mut ws_small = small.workspace_f32();
    let (force, mut tau) = ([0.3, -0.2, 0.5], [0.0; 7]);
    c.bench_function("neural/7-32-32-3/forward+JtF/f32", |b| {
        b.iter(|| {
            small.forward(black_box(&Q), &mut ws_small);
            small.add_transpose_product(&mut ws_small, black_box(&force), &mut tau);
            black_box(&tau);
        })
    });
    let net = network(64);
    let mut ws = net.workspace();
    c.bench_function("neural/7-64-64-3/forward+JtF", |b| {
        b.iter(|| {
            net.forward(black_box(&Q), &mut ws);
            net.add_transpose_product(&mut ws, black_box(&force), &mut tau);
            black_box(&tau);
        })
    });
    let mut ws32 = net.workspace_f32();
    c.bench_function("neural/7-64-64-3/forward+JtF/f32", |b| {
        b.iter(|| {
            net.forward(black_box(&Q), &mut ws32);
            net.add_transpose_product(&mut ws32, black_box(&force), &mut tau);
            black_box(&tau);
        })
    });
    let mut jv = [0.0; 3];
    c.bench_function("neural/7-64-64-3/forward+Jv+JtF", |b| {
        b.iter(|| {
            net.forward(black_box(&Q), &mut ws);
            net.jacobian_product(&mut ws, black_box(&Q), &mut jv);
            net.add_transpose_product(&mut ws, black_box(&force), &mut tau);
            black_box(&tau);
        })
    });

    // Fig. 6 covertly: the same start, gate and gains; the learned field's goal is the network's
    // own start value plus the offset (where it believes the hand goes).
    let net = Arc::new(net);
    let model = Model::paper_arm();
    let hand = model.frame_id("hand_tip").unwrap();
    let q0 = [0.0, 0.0, 0.0, 30f64.to_radians(), 0.0, 0.0, 0.0];
    let mut data = pmp::chain::Data::new(&model);
    data.update(&model, &q0).unwrap();
    let analytic_goal = data.frame_position(hand).coords + Vector3::from(FIG6_OFFSET);
    let learned_goal = Vector3::from_column_slice(&net.predict(&q0)) + Vector3::from(FIG6_OFFSET);
    let options = RunOptions::default();
    let mut group = c.benchmark_group("neural/fig6-covert");
    group.sample_size(20);
    group.bench_function("analytic", |b| {
        b.iter(|| {
            let field = PositionField::reach(hand, analytic_goal, GateId(0), 1.0, 50.0).unwrap();
            black_box(fig6(field).run(&options).unwrap())
        })
    });
    group.bench_function("learned", |b| {
        b.iter(|| {
            let field = LearnedPositionField::reach(net.clone(), learned_goal, GateId(0), 1.0, 50.0).unwrap();
            black_box(fig6(field).run(&options).unwrap())
        })
    });
    let scenario = Arc::new(scenario_network());
    let scenario_goal = Vector3::from_column_slice(&scenario.predict(&q0)) + Vector3::from(FIG6_OFFSET);
    let label = format!(
        "learned-scenario-{}",
        scenario.architecture().hidden.iter().map(|w| w.to_string()).collect::<Vec<_>>().join("-")
    );
    group.bench_function(label, |b| {
        b.iter(|| {
            let field = LearnedPositionField::reach(scenario.clone(), scenario_goal, GateId(0), 1.0, 50.0).unwrap();
            black_box(fig6(field).run(&options).unwrap())
        })
    });
    group.bench_function("learned-f64", |b| {
        b.iter(|| {
            let field = LearnedPositionField::reach(net.clone(), learned_goal, GateId(0), 1.0, 50.0).unwrap();
            black_box(fig6(field.with_precision(Precision::Double)).run(&options).unwrap())
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
