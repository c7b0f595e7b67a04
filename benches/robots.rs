//! Kinematics cost on real robots: `Data::update` alone, `update` + one τ += Jᵀ F at the tip
//! (what a PMP field costs), and `update` + the full 6×n Jacobian (what a Jacobian-based IK
//! has to form first), for the built-in paper arm and each URDF in `robots/`.
//!
//! The humanoid runs three ways: each arm as a chain from the pelvis (3 torso + 7 arm joints),
//! and the whole tree (17 DoF) with a force at each hand, as the bimanual gesture uses it.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use pmp::chain::{Data, FrameId, Model};
use pmp_urdf::{Robot, Selection};

const ROBOTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/robots");

/// A model to time and the frames a force acts on.
struct Subject {
    name: &'static str,
    model: Model,
    tips: Vec<FrameId>,
}

fn urdf_chain(name: &'static str, file: &str, base: &str, tip: &str) -> Subject {
    let robot = Robot::from_file(format!("{ROBOTS}/{file}")).unwrap();
    let model = robot.chain(base, tip).unwrap().into_model();
    let tips = vec![model.frame_id(tip).unwrap()];
    Subject { name, model, tips }
}

fn subjects() -> Vec<Subject> {
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    let humanoid = Robot::from_file(format!("{ROBOTS}/humanoid.urdf")).unwrap();
    let tree = humanoid.select(&Selection::new("pelvis").tip("right_hand_tip").tip("left_hand_tip")).unwrap();
    let tree = tree.model().clone();
    let hands = vec![tree.frame_id("right_hand_tip").unwrap(), tree.frame_id("left_hand_tip").unwrap()];
    vec![
        Subject { name: "paper_arm", model: arm, tips: vec![hand] },
        urdf_chain("paper_arm_urdf", "paper_arm.urdf", "base", "hand_tip"),
        urdf_chain("panda", "panda.urdf", "panda_link0", "panda_link8"),
        urdf_chain("ur5", "ur5.urdf", "base_link", "tool0"),
        urdf_chain("iiwa14", "iiwa14.urdf", "iiwa_link_0", "iiwa_link_ee"),
        urdf_chain("humanoid_right_arm", "humanoid.urdf", "pelvis", "right_hand_tip"),
        urdf_chain("humanoid_left_arm", "humanoid.urdf", "pelvis", "left_hand_tip"),
        Subject { name: "humanoid_both_arms", model: tree, tips: hands },
    ]
}

fn bench(c: &mut Criterion) {
    let force = Vector3::new(1.0, -0.5, 0.25);
    for s in subjects() {
        let n = s.model.dof();
        // A generic configuration inside every robot's ranges (small angles, all distinct).
        let q: Vec<f64> = (0..n).map(|i| 0.1 + 0.02 * i as f64).collect();
        let mut data = Data::new(&s.model);
        let mut tau = vec![0.0; n];
        let mut jacobian = nalgebra::Matrix6xX::zeros(n);
        let mut group = c.benchmark_group(format!("robots/{}", s.name));
        group.bench_function("update", |b| {
            b.iter(|| {
                data.update(&s.model, black_box(&q)).unwrap();
                black_box(&data);
            })
        });
        group.bench_function("update+JtF", |b| {
            b.iter(|| {
                data.update(&s.model, black_box(&q)).unwrap();
                for &tip in &s.tips {
                    let p = data.frame_position(tip);
                    data.add_force_torques(&s.model, tip, &p, black_box(&force), &mut tau);
                }
                black_box(&tau);
            })
        });
        group.bench_function("update+jacobian", |b| {
            b.iter(|| {
                data.update(&s.model, black_box(&q)).unwrap();
                for &tip in &s.tips {
                    let p = data.frame_position(tip);
                    data.jacobian_into(&s.model, tip, &p, &mut jacobian);
                    black_box(&jacobian);
                }
            })
        });
        group.finish();
    }
}

criterion_group! {
    name = benches;
    // Nanosecond-scale bodies: short windows are already stable, and keep `cargo bench` short.
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500))
        .measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
