//! The PMP synergy on the Fig. 9 system (paper arm; position + pose + range of motion):
//! one flow evaluation, one control tick of the paper's Euler, and whole covert gestures.
//! Then bimanual gestures under one gate: Fig. 7 (two paper arms, one shared goal), and the
//! humanoid of `robots/humanoid.urdf` (one 17-DoF tree, a shared torso serving both hands,
//! range of motion): one flow evaluation and the whole covert gesture.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use pmp::chain::{Data, Model};
use pmp::field::{Clock, Field, FieldWork, GateId, PoseField, PositionField, RangeOfMotion, State};
use pmp::figures::{fig7, fig9_reach};
use pmp::synergy::{Gate, Integrator, RateLimits, RunOptions, Scene, Simulation};
use pmp_urdf::{Robot, Selection};
use std::hint::black_box;

const HUMANOID: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/humanoid.urdf");
const HANDS: [&str; 2] = ["right_hand_tip", "left_hand_tip"];
/// The goals of tests/bimanual_humanoid.rs (pelvis frame): reachable with every joint inside
/// its range.
const HUMANOID_GOALS: [[f64; 3]; 2] = [[0.3, -0.6, 0.45], [-0.3, -0.75, 0.0]];

/// The humanoid tree (torso + both arms) and its start: torso upright, right arm as in
/// Figs. 6–9, left arm raised as in Fig. 7.
fn humanoid() -> (Model, Vec<f64>) {
    let robot = Robot::from_file(HUMANOID).unwrap();
    let model = robot.select(&Selection::new("pelvis").tip(HANDS[0]).tip(HANDS[1])).unwrap().model().clone();
    let deg = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 30.0, 0.0, 0.0, 0.0, 0.0, 10.0, 50.0, 80.0, 0.0, 0.0, 0.0_f64];
    (model, deg.iter().map(|d| d.to_radians()).collect())
}

/// The bimanual humanoid fields (one gate): a position field per hand, then range of motion.
fn humanoid_fields(model: &Model, gate: GateId) -> (PositionField, PositionField, RangeOfMotion) {
    let field = |i: usize| {
        PositionField::reach(model.frame_id(HANDS[i]).unwrap(), Vector3::from(HUMANOID_GOALS[i]), gate, 1.0, 50.0)
            .unwrap()
    };
    (field(0), field(1), RangeOfMotion::new(1.0, 50.0).unwrap())
}

/// The bimanual humanoid gesture (T = 1 s), ready to run: timed to the URDF's velocity limits
/// (a body carries its model's), or, `limited` false, without them (the flow alone).
fn humanoid_simulation(integrator: Integrator, limited: bool) -> Simulation {
    let (model, q0) = humanoid();
    let mut scene = Scene::new();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
    let (right, left, rom) = humanoid_fields(&model, gate);
    let body = scene.add_body("humanoid", model, q0).unwrap();
    if !limited {
        scene.set_limits(body, RateLimits::default()).unwrap();
    }
    scene.add_field(body, gate, right).unwrap();
    scene.add_field(body, gate, left).unwrap();
    scene.add_field(body, gate, rom).unwrap();
    Simulation::new(scene, integrator).unwrap()
}

fn bench_bimanual(c: &mut Criterion) {
    // One derivative evaluation of the humanoid: FK of the tree, both hands' Jᵀ F (the torso's
    // τ sums both), range of motion.
    let (model, q) = humanoid();
    let gate = GateId(0);
    let (mut right, mut left, rom) = humanoid_fields(&model, gate);
    let mut data = Data::new(&model);
    data.update(&model, &q).unwrap();
    let state = State { model: &model, data: &data, q: &q };
    right.begin(&state).unwrap();
    left.begin(&state).unwrap();
    let mut tau = vec![0.0; model.dof()];
    c.bench_function("synergy/bimanual_humanoid/field_evaluation", |b| {
        b.iter(|| {
            data.update(&model, black_box(&q)).unwrap();
            let state = State { model: &model, data: &data, q: &q };
            let clock = Clock { t: 0.5, sigma: &[0.69] };
            tau.fill(0.0);
            right.add_torques(&state, &clock, &mut FieldWork::default(), &mut tau).unwrap();
            left.add_torques(&state, &clock, &mut FieldWork::default(), &mut tau).unwrap();
            rom.add_torques(&state, &clock, &mut FieldWork::default(), &mut tau).unwrap();
            black_box(&tau);
        })
    });

    let mut group = c.benchmark_group("synergy/bimanual/gesture");
    group.sample_size(20);
    // Whole covert gestures, scene setup included (as a caller would run them), no records.
    for (name, limited) in [("humanoid_default", true), ("humanoid_default_unlimited", false)] {
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut sim = humanoid_simulation(Integrator::default(), limited);
                let options = RunOptions { record_interval: None, ..Default::default() };
                black_box(sim.run(&options).unwrap().report.tasks[0].error)
            })
        });
    }
    // Fig. 7 exactly as the figure runs it (two paper-arm bodies, samples every 0.5 ms).
    group.bench_function("fig7_default_recorded", |b| {
        b.iter(|| black_box(fig7(Integrator::default()).unwrap().report.tasks[0].error))
    });
    group.finish();
}

fn bench(c: &mut Criterion) {
    // One derivative evaluation: FK, then τ = J_pᵀF_p + J_ρᵀΦ + τ_RoM (Eq. 18), as the
    // integrators call it.
    let reach = fig9_reach(Integrator::default());
    let arm = pmp::chain::Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    let gate = pmp::field::GateId(0);
    let mut data = Data::new(&arm);
    data.update(&arm, &reach.q0).unwrap();
    let state = State { model: &arm, data: &data, q: &reach.q0 };
    let mut position = PositionField::reach(hand, reach.goal, gate, 1.0, 50.0).unwrap();
    let mut pose = PoseField::reach(hand, reach.pose_goal.as_ref().unwrap(), gate, 1.0, 15.0).unwrap();
    let rom = RangeOfMotion::new(1.0, 50.0).unwrap();
    position.begin(&state).unwrap();
    pose.begin(&state).unwrap();
    let q = reach.q0.clone();
    let mut tau = [0.0; 7];
    c.bench_function("synergy/fig9/field_evaluation", |b| {
        b.iter(|| {
            data.update(&arm, black_box(&q)).unwrap();
            let state = State { model: &arm, data: &data, q: &q };
            let clock = Clock { t: 0.5, sigma: &[0.69] };
            tau.fill(0.0);
            position.add_torques(&state, &clock, &mut FieldWork::default(), &mut tau).unwrap();
            pose.add_torques(&state, &clock, &mut FieldWork::default(), &mut tau).unwrap();
            rom.add_torques(&state, &clock, &mut FieldWork::default(), &mut tau).unwrap();
            black_box(&tau);
        })
    });

    // One tick of the paper's Euler (dt = 0.1 ms), saturation rate included.
    let mut sim = fig9_reach(Integrator::Euler { dt: 1e-4 }).simulation().unwrap();
    sim.step(0.3).unwrap();
    c.bench_function("synergy/fig9/euler_step", |b| {
        b.iter(|| {
            if sim.time() > 0.9 {
                sim = fig9_reach(Integrator::Euler { dt: 1e-4 }).simulation().unwrap();
                sim.step(0.3).unwrap();
            }
            sim.step(1e-4).unwrap();
        })
    });

    let mut group = c.benchmark_group("synergy/fig9/gesture");
    group.sample_size(20);
    // "covert_2e-3": the loosest tolerance whose final errors still meet ≤ 1e-6 m and ≤ 1e-4°
    // (2e-3 gives 3.8e-7 m and 8.9e-5°; 5e-3 gives 7.6e-7 m but 1.6e-4°).
    for (name, integrator) in [
        ("default", Integrator::default()),
        ("covert_2e-3", Integrator::Adaptive { tolerance: 2e-3 }),
        ("euler_1e-4", Integrator::Euler { dt: 1e-4 }),
    ] {
        let mut r = fig9_reach(integrator);
        r.record_interval = None;
        group.bench_function(name, |b| b.iter(|| black_box(r.run().unwrap().report.tasks[0].error)));
    }
    group.finish();
}

criterion_group!(benches, bench, bench_bimanual);
criterion_main!(benches);
