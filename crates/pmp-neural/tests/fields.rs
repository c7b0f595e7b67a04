//! Learned fields against their closed forms: τ = Jᵀ K (p_T − x) with the network's own J
//! (position), τ = J_ρᵀ Φ with J_ρ from finite differences of ρ(q) = Eq. (A29) through the
//! network (pose), stiffness products against the dense stiffness, and the body checks.

use std::sync::Arc;

use nalgebra::{DMatrix, Matrix3, Matrix6xX, Rotation3, Vector3};
use pmp_chain::{Data, JointSpec, Model, ModelBuilder};
use pmp_field::{Clock, Field, FieldWork, GateId, State};
use pmp_neural::{Babbling, LearnedPoseField, LearnedPositionField, ModelSource, Network, Output, Precision, Training};

fn learn(output: Output) -> Arc<Network> {
    let mut arm = ModelSource::new(Model::paper_arm(), "hand_tip", output).unwrap();
    let data = Babbling { samples: 500, ..Babbling::default() }.run(&mut arm).unwrap();
    let training = Training { hidden: vec![16, 12], adam_epochs: 3, iterations: 20, ..Training::default() };
    Arc::new(training.train(&data).unwrap())
}

const Q: [f64; 7] = [0.2, 0.4, 0.6, 0.9, -0.2, 0.1, 0.3];

fn rho_of(net: &Network, q: &[f64]) -> Vector3<f64> {
    let m = Matrix3::from_row_slice(&net.predict(q));
    Vector3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]) / (1.0 + m.trace())
}

#[test]
fn learned_position_field_is_the_transpose_jacobian_of_the_network() {
    let net = learn(Output::Position);
    let model = Model::paper_arm();
    let mut data = Data::new(&model);
    data.update(&model, &Q).unwrap();
    let goal = Vector3::new(0.3, -0.4, 0.5);
    // In f64, the field's products are the network's own to round-off.
    let mut field =
        LearnedPositionField::reach(net.clone(), goal, GateId(0), 1.0, 50.0).unwrap().with_precision(Precision::Double);
    let state = State { model: &model, data: &data, q: &Q };
    field.begin(&state).unwrap();
    let work = &mut field.make_work(&model);
    // σ = ∞: the moving target is at the goal, F = K₂ (goal − x).
    let clock = Clock { t: 1.0, sigma: &[f64::INFINITY] };
    let mut tau = vec![0.0; 7];
    field.add_torques(&state, &clock, work, &mut tau).unwrap();
    let x = Vector3::from_column_slice(&net.predict(&Q));
    let j = net.jacobian(&Q);
    let expected = j.transpose() * DMatrix::from_column_slice(3, 1, (50.0 * (goal - x)).as_slice());
    for i in 0..7 {
        assert!((tau[i] - expected[i]).abs() <= 1e-12 * expected.norm(), "τ[{i}]");
    }
    // Dense Gauss–Newton stiffness Jᵀ K J, and the product agrees with it.
    let mut h = DMatrix::zeros(7, 7);
    field.add_stiffness(&state, &clock, work, &mut Matrix6xX::zeros(7), &mut h);
    let dense = j.transpose() * &j * 50.0;
    assert!((&h - &dense).norm() <= 1e-12 * dense.norm());
    let v = [0.3, -0.1, 0.2, 0.5, -0.4, 0.1, 0.7];
    let mut hv = vec![0.0; 7];
    assert!(field.stiffness_forms().products());
    field.add_stiffness_product(&state, &clock, work, &v, &mut hv);
    let expected = &dense * DMatrix::from_column_slice(7, 1, &v);
    for i in 0..7 {
        assert!((hv[i] - expected[i]).abs() <= 1e-12 * expected.norm());
    }
    let task = field.task(&state, &clock).unwrap();
    assert_eq!(task.value, x);
    assert!((task.error - (goal - x).norm()).abs() < 1e-15);
    // A workspace made for another field: the field falls back to its own, same torques.
    let mut fallback = vec![0.0; 7];
    field.add_torques(&state, &clock, &mut FieldWork::default(), &mut fallback).unwrap();
    assert_eq!(fallback, tau);
}

#[test]
fn learned_pose_field_is_the_transpose_of_the_rodrigues_jacobian_through_the_network() {
    let net = learn(Output::Rotation);
    let model = Model::paper_arm();
    let mut data = Data::new(&model);
    data.update(&model, &Q).unwrap();
    let goal = Rotation3::from_euler_angles(0.3, -0.2, 0.4);
    let mut field =
        LearnedPoseField::reach(net.clone(), &goal, GateId(0), 1.0, 15.0).unwrap().with_precision(Precision::Double);
    let state = State { model: &model, data: &data, q: &Q };
    field.begin(&state).unwrap();
    let work = &mut field.make_work(&model);
    let clock = Clock { t: 1.0, sigma: &[f64::INFINITY] };
    // J_ρ by central differences of Eq. (A29) through the network. Truncation O(h²) ≈ 1e-10
    // and round-off ≈ 1e-11 at h = 1e-5: 1e-7 relative is the bound of the products.
    let h = 1e-5;
    let mut j_rho = DMatrix::zeros(3, 7);
    for i in 0..7 {
        let (mut a, mut b) = (Q, Q);
        a[i] += h;
        b[i] -= h;
        let d = (rho_of(&net, &a) - rho_of(&net, &b)) / (2.0 * h);
        j_rho.set_column(i, &d);
    }
    let rho = rho_of(&net, &Q);
    let pi = pmp_chain::rotation::rodrigues_from_rotation(&goal).unwrap();
    let phi = (pi - rho) * 15.0;
    let mut tau = vec![0.0; 7];
    field.add_torques(&state, &clock, work, &mut tau).unwrap();
    let expected = j_rho.transpose() * DMatrix::from_column_slice(3, 1, phi.as_slice());
    for i in 0..7 {
        assert!((tau[i] - expected[i]).abs() <= 1e-7 * expected.norm(), "τ[{i}] {} vs {}", tau[i], expected[i]);
    }
    let v = [0.3, -0.1, 0.2, 0.5, -0.4, 0.1, 0.7];
    let rate = field.task_velocity(&state, &v).unwrap();
    let fd = &j_rho * DMatrix::from_column_slice(7, 1, &v);
    assert!((rate - Vector3::new(fd[0], fd[1], fd[2])).norm() <= 1e-7 * fd.norm());
    let mut hd = DMatrix::zeros(7, 7);
    field.add_stiffness(&state, &clock, work, &mut Matrix6xX::zeros(7), &mut hd);
    // The dense stiffness is Gauss–Newton, J_ρᵀ K J_ρ with K = 15 I, against the same J_ρ from
    // finite differences. J_fd = J_ρ + E with ‖E‖_F ≤ δ‖J_ρ‖_F, δ = 1e-7 (the bound above), so
    // ‖J_fdᵀ K J_fd − J_ρᵀ K J_ρ‖_F ≤ 15 (2δ + δ²) ‖J_ρ‖_F² (‖Aᵀ B‖_F ≤ ‖A‖_F ‖B‖_F), and
    // ‖J_ρ‖_F ≤ ‖J_fd‖_F/(1 − δ); the products' own round-off (~10 ε relative) is far below.
    let delta = 1e-7;
    let from_fd = j_rho.transpose() * &j_rho * 15.0;
    let bound = 15.0 * (2.0 * delta + delta * delta) * j_rho.norm_squared() / (1.0 - delta).powi(2);
    assert!((&hd - &from_fd).norm() <= bound, "pose stiffness {} from J_ρ (bound {bound})", (&hd - &from_fd).norm());
    let mut hv = vec![0.0; 7];
    assert!(field.stiffness_forms().products());
    field.add_stiffness_product(&state, &clock, work, &v, &mut hv);
    let dense = &hd * DMatrix::from_column_slice(7, 1, &v);
    for i in 0..7 {
        assert!((hv[i] - dense[i]).abs() <= 1e-12 * dense.norm());
    }
}

#[test]
fn a_network_for_another_body_or_output_is_a_typed_error() {
    let net = learn(Output::Position);
    assert!(LearnedPoseField::reach(net.clone(), &Rotation3::identity(), GateId(0), 1.0, 15.0).is_err());
    // A 2-DoF body.
    let mut b = ModelBuilder::new("two", "base");
    b.add_joint(JointSpec::revolute("j1", "base", "l1").limits(-1.0, 1.0)).unwrap();
    b.add_joint(JointSpec::revolute("j2", "l1", "l2").at(0.0, 0.0, 0.3).limits(-1.0, 1.0)).unwrap();
    let model = b.build().unwrap();
    let mut data = Data::new(&model);
    data.update(&model, &[0.0, 0.0]).unwrap();
    let mut field = LearnedPositionField::reach(net, Vector3::zeros(), GateId(0), 1.0, 50.0).unwrap();
    let err = field.begin(&State { model: &model, data: &data, q: &[0.0, 0.0] }).unwrap_err();
    assert!(err.to_string().contains("7 inputs but the body has 2 degrees of freedom"), "{err}");
}
