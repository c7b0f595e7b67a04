//! `Data::update` and every Jacobian product run without allocating: a counting global
//! allocator (per thread, so the test harness's own threads do not interfere) sees zero.

use nalgebra::{Matrix6xX, Vector3};
use pmp_chain::{Data, JointSpec, Model, ModelBuilder, rotation, synthetic};
use pmp_testkit::allocations_in;

#[global_allocator]
static GLOBAL: pmp_testkit::Counting = pmp_testkit::Counting;

fn tree_with_mimic_and_prismatic() -> Model {
    let mut b = ModelBuilder::new("tree", "base");
    b.add_joint(JointSpec::revolute("torso", "base", "chest").axis(Vector3::z())).unwrap();
    b.add_joint(JointSpec::prismatic("lift", "chest", "arm").at(0.1, 0.0, 0.3)).unwrap();
    b.add_joint(JointSpec::revolute("left", "chest", "lhand").at(0.0, 0.2, 0.3)).unwrap();
    b.add_joint(JointSpec::fixed("tool", "arm", "tool_link").at(0.0, 0.0, 0.1)).unwrap();
    b.add_joint(JointSpec::revolute("finger", "tool_link", "tip").mimic("left", -1.0, 0.2)).unwrap();
    b.build().unwrap()
}

#[test]
fn update_and_products_do_not_allocate() {
    let models = [Model::paper_arm(), tree_with_mimic_and_prismatic(), synthetic::spatial_snake(1000, 2.0).unwrap()];
    for model in &models {
        let n = model.dof();
        let mut data = Data::new(model);
        let q: Vec<f64> = (0..n).map(|i| 0.1 * i as f64).collect();
        let qdot = vec![0.5; n];
        let mut tau = vec![0.0; n];
        let mut jac = Matrix6xX::zeros(n);
        let frame = model.frame_id(model.frames().last().unwrap()).unwrap();
        let force = Vector3::new(1.0, -2.0, 0.5);
        let count = allocations_in(|| {
            for _ in 0..10 {
                data.update(model, &q).unwrap();
                let p = data.frame_position(frame);
                data.add_force_torques(model, frame, &p, &force, &mut tau);
                data.add_moment_torques(model, frame, &force, &mut tau);
                std::hint::black_box(data.point_velocity(model, frame, &p, &qdot));
                std::hint::black_box(data.angular_velocity(model, frame, &qdot));
                data.jacobian_into(model, frame, &p, &mut jac);
                let rot = data.frame_pose(frame).rotation;
                if let Ok(rho) = rotation::rodrigues_from_rotation(&rot) {
                    std::hint::black_box(rotation::rodrigues_rate(&rho) * force);
                }
            }
        });
        assert_eq!(count, 0, "{}: {count} allocations on the kinematics path", model.name());
        // The counter itself works: an allocation is seen.
        assert!(allocations_in(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1);
    }
}
