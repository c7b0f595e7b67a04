//! Frames added to a model already built (a tool on a URDF robot's flange).

use nalgebra::{Rotation3, Translation3, Vector3};
use pmp_chain::{ChainError, Data, Model, Pose};

/// The added frame moves rigidly with its parent: its pose is the parent's times the offset,
/// at any posture, and its Jacobian is the parent's rigid-body transport (the frame point's
/// linear velocity ω × r + v), which the Jacobian of the same point on the parent gives.
#[test]
fn a_frame_added_after_the_build_moves_with_its_parent() {
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    let offset =
        Pose::from_parts(Translation3::new(0.03, -0.02, 0.2), Rotation3::from_axis_angle(&Vector3::x_axis(), 0.4));
    let tooled = arm.clone().with_frame("tool:pen", hand, offset).unwrap();
    let pen = tooled.frame_id("tool:pen").unwrap();
    assert_eq!(tooled.frame_id("hand_tip").unwrap(), hand, "existing frames keep their ids");
    let q: Vec<f64> = (0..tooled.dof()).map(|i| 0.3 - 0.1 * i as f64).collect();
    let mut data = Data::new(&tooled);
    data.update(&tooled, &q).unwrap();
    let want = data.frame_pose(hand) * offset;
    let got = data.frame_pose(pen);
    assert!((got.translation.vector - want.translation.vector).norm() < 1e-15);
    assert!((got.rotation.matrix() - want.rotation.matrix()).norm() < 1e-15);
    let point = data.frame_position(pen);
    let (a, b) = (data.jacobian(&tooled, pen, &point), data.jacobian(&tooled, hand, &point));
    assert!((a - b).norm() < 1e-15);
    // A name already taken is refused.
    let again = tooled.with_frame("hand_tip", hand, offset).unwrap_err();
    assert!(matches!(again, ChainError::DuplicateFrame(ref n) if n == "hand_tip"), "{again}");
}

/// A payload on a moving link joins that link's body (the centre of mass moves by
/// m (p − c) / (M + m), p the payload's centre in the world) and one on a frame fixed to the
/// base joins the base's; a payload with a negative mass is refused.
#[test]
fn a_payload_joins_the_body_that_carries_its_frame() {
    // A two-link arm with masses, on a base that weighs too.
    let mut b = pmp_chain::ModelBuilder::new("arm", "base");
    b.add_joint(pmp_chain::JointSpec::revolute("shoulder", "base", "upper").at(0.0, 0.0, 0.3).axis(Vector3::y()))
        .unwrap();
    b.add_joint(pmp_chain::JointSpec::revolute("elbow", "upper", "fore").at(0.0, 0.0, 0.3).axis(Vector3::x())).unwrap();
    for (link, m) in [("base", 3.0), ("upper", 2.0), ("fore", 1.0)] {
        b.set_inertial(link, pmp_chain::Inertial::point_mass(m, Vector3::new(0.01, 0.0, 0.15)).unwrap()).unwrap();
    }
    let arm = b.build().unwrap();
    let q = [0.4, -0.7];
    let payload = pmp_chain::Inertial::point_mass(0.5, Vector3::new(0.0, 0.0, 0.05)).unwrap();
    let hand = arm.frame_id("fore").unwrap();
    let centre = |model: &Model| {
        let mut data = Data::new(model);
        data.update(model, &q).unwrap();
        (pmp_chain::CenterOfMass::new(model).update(model, &data).unwrap(), data)
    };
    let (before, data) = centre(&arm);
    let held = arm.clone().with_payload(hand, &payload).unwrap();
    let (after, _) = centre(&held);
    let p = data.frame_pose(hand) * nalgebra::Point3::new(0.0, 0.0, 0.05);
    let (m, total) = (arm.total_mass(), held.total_mass());
    assert!((total - m - 0.5).abs() < 1e-12);
    let expected = (before.coords * m + p.coords * 0.5) / total;
    assert!((after.coords - expected).norm() < 1e-12, "{after} vs {expected}");
    // On the base: the base body weighs 0.5 kg more, the moving bodies as before.
    let base = arm.frame_id("base").unwrap();
    let based = arm.clone().with_payload(base, &payload).unwrap();
    assert!((based.moving_mass() - arm.moving_mass()).abs() < 1e-12 && (based.total_mass() - m - 0.5).abs() < 1e-12);
    let negative = pmp_chain::Inertial::point_mass(0.5, Vector3::zeros()).map(|mut i| {
        i.mass = -1.0;
        i
    });
    if let Ok(negative) = negative {
        assert!(arm.with_payload(hand, &negative).is_err());
    }
}
