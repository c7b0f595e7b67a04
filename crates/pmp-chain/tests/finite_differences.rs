//! Jacobians and Jacobian products against central finite differences of forward kinematics
//! (≥ 1000 paper-arm postures, ≥ 200 random trees with prismatic and mimic joints).

mod common;

use common::*;
use nalgebra::{DVector, Point3, Vector3};
use pmp_chain::{Data, FrameId, Model};
use proptest::prelude::*;

/// Checks J at one posture against finite differences, and every product against the matrix:
/// add_force_torques = J_vᵀ F, add_moment_torques = J_ωᵀ M, add_wrench_torques = the sum of
/// add_force_torques over the wrench's forces, point_velocity = J_v q̇,
/// angular_velocity = J_ω q̇ (exact identities: 1e-12 relative is round-off only).
fn check(
    model: &Model,
    q: &[f64],
    frame: FrameId,
    local: Point3<f64>,
    f: Vector3<f64>,
    m: Vector3<f64>,
    qdot: &[f64],
) -> Result<(), TestCaseError> {
    let mut data = Data::new(model);
    data.update(model, q).unwrap();
    let p = data.frame_point(frame, &local);
    let j = data.jacobian(model, frame, &p);
    let err = rel_err(&j, &fd_jacobian(model, q, frame, &local));
    prop_assert!(err <= FD_TOL, "J vs finite differences: {err:e}");

    let n = model.dof();
    let mut tau = vec![0.0; n];
    data.add_force_torques(model, frame, &p, &f, &mut tau);
    let expect = j.fixed_rows::<3>(0).transpose() * f;
    prop_assert!(rel_err(&DVector::from_vec(tau.clone()), &expect) <= 1e-12);
    tau.fill(0.0);
    data.add_moment_torques(model, frame, &m, &mut tau);
    let expect = j.fixed_rows::<3>(3).transpose() * m;
    prop_assert!(rel_err(&DVector::from_vec(tau.clone()), &expect) <= 1e-12);
    // A wrench: f at p and m (as a force) at a second point on the frame, summed into one
    // force and its moment about the world origin, is the two add_force_torques.
    let p2 = data.frame_point(frame, &(local + Vector3::new(0.3, -0.2, 0.1)));
    let mut each = vec![0.0; n];
    data.add_force_torques(model, frame, &p, &f, &mut each);
    data.add_force_torques(model, frame, &p2, &m, &mut each);
    tau.fill(0.0);
    data.add_wrench_torques(model, frame, &(f + m), &(p.coords.cross(&f) + p2.coords.cross(&m)), &mut tau);
    prop_assert!(rel_err(&DVector::from_vec(tau), &DVector::from_vec(each)) <= 1e-12);

    let qd = DVector::from_column_slice(qdot);
    let v = j.fixed_rows::<3>(0) * &qd;
    let w = j.fixed_rows::<3>(3) * &qd;
    prop_assert!(rel_err(&data.point_velocity(model, frame, &p, qdot), &v) <= 1e-12);
    prop_assert!(rel_err(&data.angular_velocity(model, frame, qdot), &w) <= 1e-12);
    Ok(())
}

fn vec3() -> impl Strategy<Value = Vector3<f64>> {
    prop::array::uniform3(-10.0..10.0f64).prop_map(Vector3::from)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]
    #[test]
    fn paper_arm_jacobian_matches_finite_differences(
        q in prop::array::uniform7(-std::f64::consts::PI..std::f64::consts::PI),
        qdot in prop::array::uniform7(-3.0..3.0f64),
        local in prop::array::uniform3(-0.3..0.3f64),
        f in vec3(), m in vec3(),
    ) {
        for model in [Model::paper_arm(), Model::paper_arm_left()] {
            let hand = model.frame_id("hand_tip").unwrap();
            check(&model, &q, hand, Point3::origin(), f, m, &qdot)?;
            // Any point rigidly attached to any frame, e.g. on the forearm.
            check(&model, &q, model.frame_id("forearm").unwrap(), Point3::from(local), f, m, &qdot)?;
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    #[test]
    fn random_tree_jacobians_match_finite_differences(
        model in random_tree(),
        seed in prop::collection::vec(-2.0..2.0f64, 64),
        local in prop::array::uniform3(-0.5..0.5f64),
        f in vec3(), m in vec3(),
    ) {
        let n = model.dof();
        let q: Vec<f64> = (0..n).map(|i| seed[i % 64]).collect();
        let qdot: Vec<f64> = (0..n).map(|i| seed[(i + 7) % 64]).collect();
        // Every frame of the tree: links, fixed-joint links and user frames.
        for k in 0..model.frames().len() {
            let frame = model.frame_id(model.frames().nth(k).unwrap()).unwrap();
            check(&model, &q, frame, Point3::from(local), f, m, &qdot)?;
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    /// Σₖ Fₖ ∂²xₖ/∂q² = ∂(J_vᵀ F)/∂q for a fixed F, against central differences of the
    /// (verified) add_force_torques. Error budget: truncation h²/6·|τ‴| with |τ‴| ≤ |F|·m³·r
    /// ≤ 17·3.4·15 ≈ 900 (≈ 1.5e-8), plus round-off ε|τ|/h ≈ 2e-16·250/1e-5 ≈ 5e-9, relative to
    /// max(1, |H|) ≥ 1: 1e-7 leaves a margin of 5.
    #[test]
    fn force_curvature_matches_finite_differences_of_jt_f(
        model in random_tree(),
        seed in prop::collection::vec(-2.0..2.0f64, 64),
        local in prop::array::uniform3(-0.5..0.5f64),
        f in vec3(),
    ) {
        let n = model.dof();
        let q: Vec<f64> = (0..n).map(|i| seed[i % 64]).collect();
        let frame = model.frame_id(model.frames().last().unwrap()).unwrap();
        let mut data = Data::new(&model);
        let torque = |data: &mut Data, q: &[f64]| {
            data.update(&model, q).unwrap();
            let p = data.frame_point(frame, &Point3::from(local));
            let mut tau = vec![0.0; n];
            data.add_force_torques(&model, frame, &p, &f, &mut tau);
            tau
        };
        let mut fd = nalgebra::DMatrix::zeros(n, n);
        let mut qq = q.clone();
        for i in 0..n {
            qq[i] = q[i] + FD_STEP;
            let plus = torque(&mut data, &qq);
            qq[i] = q[i] - FD_STEP;
            let minus = torque(&mut data, &qq);
            qq[i] = q[i];
            for j in 0..n {
                fd[(j, i)] = (plus[j] - minus[j]) / (2.0 * FD_STEP);
            }
        }
        data.update(&model, &q).unwrap();
        let p = data.frame_point(frame, &Point3::from(local));
        let mut h = nalgebra::DMatrix::zeros(n, n);
        data.add_force_curvature(&model, frame, &p, &f, 1.0, &mut h);
        let err = rel_err(&h, &fd);
        prop_assert!(err <= 1e-7, "curvature vs FD: {err:e}");
        prop_assert!(rel_err(&h, &h.transpose()) <= 1e-14, "symmetric");
    }
}
