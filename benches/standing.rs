//! Whole-body reaching while standing (scenarios/reach_while_standing.toml): one evaluation of
//! Talos's scene, as the integrators call it: forward kinematics of the 21-DoF tree rooted at
//! the left sole, the hand's reach, the right foot's position and pose, the balance barrier
//! (the whole body's centre of mass, 60 links) and the range of motion. Measured at a posture
//! where the balance barrier is inside its influence (it pushes), so that its J_comᵀ F runs.
//! Pinocchio's `centerOfMass` + one frame Jacobian on the same robot is measured beside it by
//! `python3 benches/standing_pinocchio.py` (BENCHMARKS.md).

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use pmp::chain::{Data, Model};
use pmp::field::{BalanceField, Clock, Field, GateId, PoseField, PositionField, RangeOfMotion, State};
use pmp_urdf::{Robot, Selection};
use std::hint::black_box;

const TALOS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/talos/talos.urdf");

/// The chain of the scenario: left sole to the right gripper and the right sole.
fn talos() -> Model {
    let robot = Robot::from_file(TALOS).unwrap();
    let selection = Selection::new("left_sole_link").tip("gripper_right_base_link").tip("right_sole_link");
    robot.select(&selection).unwrap().model().clone()
}

/// Half-sitting (the scenario's q0), then leaning forward at the hips by 0.5 rad: the centre of
/// mass moves toward the toes, into the balance barrier's influence.
fn postures() -> (Vec<f64>, Vec<f64>) {
    let deg = [
        -0.0979, -25.671, 49.239, -23.569, 0.0, 0.0, 0.0, 0.3874, -14.809, -9.915, 0.01146, -30.101, 0.0, 0.0, 5.7296,
        0.0, 0.0, -23.569, 49.239, -25.671, -0.0979,
    ];
    let q0: Vec<f64> = deg.iter().map(|d: &f64| d.to_radians()).collect();
    let mut lean = q0.clone();
    lean[3] -= 0.5; // leg_left_3 (hip pitch, reversed): the trunk pitches forward
    lean[17] -= 0.5; // leg_right_3
    (q0, lean)
}

fn bench(c: &mut Criterion) {
    let model = talos();
    let (q0, q) = postures();
    let (hand, foot) = (model.frame_id("gripper_right_base_link").unwrap(), model.frame_id("right_sole_link").unwrap());
    let gate = GateId(0);
    let mut data = Data::new(&model);
    data.update(&model, &q0).unwrap();
    let start = State { model: &model, data: &data, q: &q0 };
    let mut reach = PositionField::reach(hand, Vector3::new(0.6, -0.2, 0.45), gate, 1.0, 50.0).unwrap();
    let foot_at = data.frame_position(foot).coords;
    let mut stay = PositionField::reach(foot, foot_at, gate, 1.0, 1e5).unwrap();
    let mut turn = PoseField::reach(foot, &data.frame_pose(foot).rotation, gate, 1.0, 1e5).unwrap();
    // The feet's corners (tests/ground.rs).
    let feet: Vec<[f64; 2]> = [0.0, -0.17]
        .iter()
        .flat_map(|y| [[-0.105, y - 0.065], [-0.105, y + 0.065], [0.105, y - 0.065], [0.105, y + 0.065]])
        .collect();
    let balance = BalanceField::new(&feet, 0.01, 0.05, 1.0).unwrap();
    let rom = RangeOfMotion::new(1.0, 50.0).unwrap();
    for f in [&mut reach, &mut stay] {
        f.begin(&start).unwrap();
    }
    turn.begin(&start).unwrap();
    let mut works: Vec<_> =
        [&reach as &dyn Field, &stay, &turn, &balance, &rom].iter().map(|f| f.make_work(&model)).collect();
    let mut tau = vec![0.0; model.dof()];
    data.update(&model, &q).unwrap();
    let check = State { model: &model, data: &data, q: &q };
    let mut probe = vec![0.0; model.dof()];
    balance.add_torques(&check, &Clock { t: 0.5, sigma: &[0.5] }, &mut works[3], &mut probe).unwrap();
    assert!(probe.iter().any(|t| t.abs() > 0.0), "the bench posture must be inside the balance barrier's influence");
    // Two postures in turn: a field may cache what it computed at one posture (the balance's
    // centre-of-mass pass), and an evaluation as the integrators call it is at a new one.
    let mut other = q.clone();
    other[0] += 1e-6;
    let postures = [q, other];
    let mut which = 0;
    c.bench_function("standing/talos/scene_evaluation", |b| {
        b.iter(|| {
            which ^= 1;
            let q = &postures[which];
            data.update(&model, black_box(q)).unwrap();
            let state = State { model: &model, data: &data, q };
            let clock = Clock { t: 0.5, sigma: &[0.5] };
            tau.fill(0.0);
            let fields: [&dyn Field; 5] = [&reach, &stay, &turn, &balance, &rom];
            for (f, w) in fields.iter().zip(works.iter_mut()) {
                f.add_torques(&state, &clock, w, &mut tau).unwrap();
            }
            black_box(&tau);
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
