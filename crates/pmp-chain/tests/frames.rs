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
