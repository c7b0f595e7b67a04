//! URDF semantics: conventions, joint kinds, mimic, ordering, collisions, package paths,
//! selections.

mod common;

use std::f64::consts::FRAC_PI_2;

use common::*;
use nalgebra::{Point3, Vector3};
use pmp_chain::{Data, JointKind};
use pmp_urdf::{Geometry, JointType, Robot, Selection, UrdfError, resolve_resource};

fn two_links(joint: &str) -> String {
    format!(r#"<robot name="t"><link name="a"/><link name="b"/>{joint}</robot>"#)
}

#[test]
fn rpy_is_fixed_axis_roll_pitch_yaw() {
    let robot = Robot::from_urdf_str(&two_links(
        r#"<joint name="j" type="fixed"><parent link="a"/><child link="b"/><origin xyz="1 2 3" rpy="0.3 -0.7 1.1"/></joint>"#,
    ))
    .unwrap();
    let origin = robot.joint("j").unwrap().origin;
    let want = homogeneous(rot_z(1.1) * rot_y(-0.7) * rot_x(0.3), Vector3::new(1.0, 2.0, 3.0));
    // One product of three rotations: a few ε.
    assert!(pose_err(&origin, &want) < 1e-15, "{}", pose_err(&origin, &want));
}

#[test]
fn axis_defaults_to_x_and_is_normalised() {
    let robot = Robot::from_urdf_str(&two_links(
        r#"<joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint>"#,
    ))
    .unwrap();
    assert_eq!(robot.joint("j").unwrap().axis.into_inner(), Vector3::x());
    let robot = Robot::from_urdf_str(&two_links(
        r#"<joint name="j" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="0 3 4"/>
        <limit lower="-1" upper="2" effort="1" velocity="1"/></joint>"#,
    ))
    .unwrap();
    let model = robot.model();
    assert_eq!(model.variables()[0].kind, JointKind::Prismatic);
    let l = model.variables()[0].limits.unwrap();
    assert_eq!((l.lower, l.upper), (-1.0, 2.0));
    let mut data = Data::new(model);
    data.update(model, &[2.0]).unwrap();
    // 2 m along the unit axis (0, 0.6, 0.8): exact up to the rounding of 3/5 and 4/5.
    let p = data.frame_position(model.frame_id("b").unwrap());
    assert!((p - Point3::new(0.0, 1.2, 1.6)).norm() < 1e-15, "{p}");
}

#[test]
fn continuous_joints_are_unlimited_and_fixed_joints_become_frames() {
    let robot = Robot::from_urdf_str(
        r#"<robot name="t"><link name="a"/><link name="b"/><link name="c"/>
        <joint name="spin" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
          <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="weld" type="fixed"><parent link="b"/><child link="c"/><origin xyz="1 0 0"/></joint></robot>"#,
    )
    .unwrap();
    let model = robot.model();
    assert_eq!((model.dof(), model.joint_count()), (1, 1));
    assert_eq!(model.variables()[0].limits, None);
    let mut data = Data::new(model);
    data.update(model, &[FRAC_PI_2]).unwrap();
    let c = data.frame_position(model.frame_id("c").unwrap());
    assert!((c - Point3::new(0.0, 1.0, 0.0)).norm() < 1e-15, "{c}");
}

#[test]
fn joints_listed_in_any_order_are_sorted_parents_first() {
    // Listed tip first: the builder needs parents first, so this only loads if sorted.
    let robot = Robot::from_urdf_str(
        r#"<robot name="t"><link name="c"/><link name="b"/><link name="a"/>
        <joint name="j2" type="continuous"><parent link="b"/><child link="c"/></joint>
        <joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint></robot>"#,
    )
    .unwrap();
    assert_eq!(robot.root(), "a");
    let names: Vec<&str> = robot.model().variables().iter().map(|v| v.name.as_str()).collect();
    assert_eq!(names, ["j1", "j2"]);
    assert_eq!(robot.joints()[0].name, "j1");
}

#[test]
fn mimic_defaults_and_coefficients() {
    let robot = Robot::from_urdf_str(
        r#"<robot name="t"><link name="a"/><link name="b"/><link name="c"/><link name="d"/>
        <joint name="m" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
        <joint name="f1" type="continuous"><parent link="a"/><child link="c"/><axis xyz="0 0 1"/><mimic joint="m"/></joint>
        <joint name="f2" type="prismatic"><parent link="a"/><child link="d"/><axis xyz="1 0 0"/>
          <limit lower="-10" upper="10" effort="1" velocity="1"/><mimic joint="m" multiplier="2" offset="0.5"/></joint></robot>"#,
    )
    .unwrap();
    let f1 = robot.joint("f1").unwrap().mimic.clone().unwrap();
    assert_eq!((f1.joint.as_str(), f1.multiplier, f1.offset), ("m", 1.0, 0.0));
    let model = robot.model();
    assert_eq!(model.dof(), 1);
    let mut data = Data::new(model);
    data.update(model, &[0.25]).unwrap();
    // d slides by 2·0.25 + 0.5 = 1 along x; c turns with m.
    let d = data.frame_position(model.frame_id("d").unwrap());
    assert!((d - Point3::new(1.0, 0.0, 0.0)).norm() < 1e-15, "{d}");
    let (rb, rc) = (data.frame_pose(model.frame_id("b").unwrap()), data.frame_pose(model.frame_id("c").unwrap()));
    assert!((rb.rotation.matrix() - rc.rotation.matrix()).abs().max() < 1e-15);
    let j = data.jacobian(model, model.frame_id("d").unwrap(), &d);
    let fd = fd_jacobian(model, &[0.25], model.frame_id("d").unwrap(), &Point3::origin());
    assert!(rel_err(&j, &fd) < FD_TOL);
    assert!((j[(0, 0)] - 2.0).abs() < 1e-15);
}

#[test]
fn urdf_1_2_joints_without_limits_are_unbounded() {
    let robot = Robot::from_urdf_str(
        r#"<robot name="t" version="1.2"><link name="a"/><link name="b"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint></robot>"#,
    )
    .unwrap();
    assert_eq!(robot.model().variables()[0].limits, None);
    assert_eq!(robot.joint("j").unwrap().kind, JointType::Revolute);
}

#[test]
fn collisions_are_kept_on_their_link_frames() {
    let robot = Robot::from_urdf_str(
        r#"<robot name="t">
        <link name="a"><collision name="body"><origin xyz="0 0 0.5"/><geometry><box size="1 2 3"/></geometry></collision></link>
        <link name="b">
          <collision><geometry><cylinder radius="0.1" length="0.4"/></geometry></collision>
          <collision><geometry><sphere radius="0.2"/></geometry></collision>
          <collision><geometry><capsule radius="0.05" length="0.3"/></geometry></collision>
          <collision><geometry><mesh filename="package://nowhere/meshes/b.stl" scale="2 2 2"/></geometry></collision>
        </link>
        <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint></robot>"#,
    )
    .unwrap();
    let c = robot.collisions();
    assert_eq!(c.len(), 5);
    assert_eq!((c[0].link.as_str(), c[0].name.as_deref()), ("a", Some("body")));
    assert_eq!(c[0].geometry, Geometry::Box { size: Vector3::new(1.0, 2.0, 3.0) });
    assert_eq!(c[0].origin.translation.vector, Vector3::new(0.0, 0.0, 0.5));
    assert_eq!(c[1].frame, robot.model().frame_id("b").unwrap());
    assert_eq!(c[1].geometry, Geometry::Cylinder { radius: 0.1, length: 0.4 });
    assert_eq!(c[2].geometry, Geometry::Sphere { radius: 0.2 });
    assert_eq!(c[3].geometry, Geometry::Capsule { radius: 0.05, length: 0.3 });
    assert!(matches!(&c[4].geometry, Geometry::Mesh { filename, resolved: None, scale }
        if filename == "package://nowhere/meshes/b.stl" && *scale == Vector3::repeat(2.0)));
}

#[test]
fn package_paths_resolve_without_ros() {
    let root = std::env::temp_dir().join(format!("pmp-urdf-pkg-{}", std::process::id()));
    let mesh = root.join("ws/my_robot/meshes/link.stl");
    std::fs::create_dir_all(mesh.parent().unwrap()).unwrap();
    std::fs::write(&mesh, b"solid").unwrap();
    let urdf_dir = root.join("ws/my_robot/urdf");
    std::fs::create_dir_all(&urdf_dir).unwrap();
    let uri = "package://my_robot/meshes/link.stl";
    // Through a ROS_PACKAGE_PATH-like list holding the workspace…
    let ros = std::ffi::OsString::from(format!("/nonexistent:{}", root.join("ws").display()));
    assert_eq!(resolve_resource(uri, None, Some(&ros)), Some(mesh.clone()));
    // …or through the folders above the URDF (the package folder itself is an ancestor).
    assert_eq!(resolve_resource(uri, Some(&urdf_dir), None), Some(mesh.clone()));
    // Talos's files write `package:///pkg/…`.
    assert_eq!(resolve_resource("package:///my_robot/meshes/link.stl", Some(&urdf_dir), None), Some(mesh.clone()));
    assert_eq!(
        resolve_resource("../meshes/link.stl", Some(&urdf_dir), None),
        Some(urdf_dir.join("../meshes/link.stl"))
    );
    assert_eq!(resolve_resource(&format!("file://{}", mesh.display()), None, None), Some(mesh.clone()));
    assert_eq!(resolve_resource("package://other/meshes/link.stl", Some(&urdf_dir), None), None);
    assert_eq!(resolve_resource("package://", Some(&urdf_dir), None), None);
    assert_eq!(resolve_resource("https://example.com/a.stl", Some(&urdf_dir), None), None);
    // Loading a file resolves its meshes the same way.
    let file = urdf_dir.join("r.urdf");
    std::fs::write(&file, format!(r#"<robot name="r"><link name="a"><collision><geometry><mesh filename="{uri}"/></geometry></collision></link></robot>"#)).unwrap();
    let robot = Robot::from_file(&file).unwrap();
    assert!(matches!(&robot.collisions()[0].geometry, Geometry::Mesh { resolved: Some(p), .. } if *p == mesh));
    std::fs::remove_dir_all(&root).ok();
}

#[test]
fn xacro_is_detected_in_several_forms() {
    for text in [
        r#"<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:macro name="m"/><link name="a"/></robot>"#,
        r#"<robot name="r"><xacro:include filename="x.xacro"/><link name="a"/></robot>"#,
        r#"<robot name="r"><link name="a"><visual><geometry><box size="${w} 1 1"/></geometry></visual></link></robot>"#,
        r#"<robot name="r"><link name="$(arg prefix)a"/></robot>"#,
    ] {
        assert!(matches!(Robot::from_urdf_str(text), Err(UrdfError::Xacro { .. })), "{text}");
    }
}

#[test]
fn a_chain_equals_the_whole_tree_with_other_joints_at_their_locked_values() {
    let robot = load("humanoid.urdf");
    let full = robot.model();
    // The right arm from the pelvis, the left shoulder yaw locked at 0.4, the rest at 0.
    let sel = Selection::new("pelvis").tip("right_hand_tip").lock("left_shoulder_yaw", 0.4);
    let cut = robot.select(&sel).unwrap();
    let model = cut.model();
    assert_eq!(model.dof(), 10);
    assert_eq!(cut.collisions().len(), robot.collisions().len());
    let (mut df, mut dc) = (Data::new(full), Data::new(model));
    let mut rng = Rng::new(7);
    for _ in 0..50 {
        let q = random_q(model, &mut rng);
        let mut q_full = vec![0.0; full.dof()];
        for (v, value) in model.variables().iter().zip(&q) {
            q_full[full.variable_index(&v.name).unwrap()] = *value;
        }
        q_full[full.variable_index("left_shoulder_yaw").unwrap()] = 0.4;
        df.update(full, &q_full).unwrap();
        dc.update(model, &q).unwrap();
        for link in ["right_hand_tip", "left_hand_tip", "chest"] {
            let (a, b) = (df.frame_pose(full.frame_id(link).unwrap()), dc.frame_pose(model.frame_id(link).unwrap()));
            assert!(pose_err(a, &b.to_homogeneous()) < SAME_TOL, "{link}");
        }
    }
}

#[test]
fn a_base_below_the_root_keeps_the_links_above_it() {
    // Cut at the right arm base: the pelvis now hangs from it through inverted fixed joints.
    let robot = load("humanoid.urdf");
    let arm = robot.chain("right_arm_base", "right_hand_tip").unwrap();
    let model = arm.model();
    assert_eq!(arm.root(), "right_arm_base");
    let mut data = Data::new(model);
    data.update(model, &[0.0; 7]).unwrap();
    // With the torso at 0 the pelvis is at −(0.2, 0, −0.45) from the shoulder.
    let pelvis = data.frame_position(model.frame_id("pelvis").unwrap());
    assert!((pelvis - Point3::new(-0.2, 0.0, 0.45)).norm() < 1e-15, "{pelvis}");
    let left = data.frame_position(model.frame_id("left_hand_tip").unwrap());
    assert!((left - Point3::new(-0.4, 0.0, 1.24)).norm() < 1e-15, "{left}");
}

#[test]
fn selection_errors_are_typed() {
    let robot = load("humanoid.urdf");
    let e = |s: Selection| robot.select(&s).unwrap_err();
    assert!(matches!(e(Selection::new("ghost").tip("chest")), UrdfError::UnknownLink { name, .. } if name == "ghost"));
    assert!(matches!(e(Selection::new("pelvis")), UrdfError::NoTips));
    let base = || Selection::new("pelvis").tip("right_hand_tip");
    assert!(matches!(e(base().lock("ghost", 0.0)), UrdfError::UnknownJoint { .. }));
    assert!(matches!(e(base().lock("torso_yaw", 0.0)), UrdfError::BadLock { reason, .. } if reason.contains("moves")));
    assert!(
        matches!(e(base().lock("left_elbow_roll", -1.0)), UrdfError::BadLock { reason, .. } if reason.contains("outside"))
    );
    assert!(
        matches!(e(base().lock("left_shoulder_mount", 0.0)), UrdfError::BadLock { reason, .. } if reason.contains("fixed"))
    );
    assert!(matches!(e(base().lock("left_elbow_roll", f64::NAN)), UrdfError::BadLock { .. }));
    assert!(matches!(e(base().lock("left_elbow_roll", 0.1).lock("left_elbow_roll", 0.2)), UrdfError::BadLock { .. }));
}

#[test]
fn a_mimic_on_the_chain_brings_its_master() {
    // The gripper finger mimics a joint on another branch: the chain to the finger drives it.
    let robot = Robot::from_urdf_str(
        r#"<robot name="t"><link name="a"/><link name="b"/><link name="c"/>
        <joint name="m" type="continuous"><parent link="a"/><child link="b"/></joint>
        <joint name="f" type="continuous"><parent link="a"/><child link="c"/><mimic joint="m" multiplier="-1"/></joint></robot>"#,
    )
    .unwrap();
    let chain = robot.chain("a", "c").unwrap();
    let names: Vec<&str> = chain.model().variables().iter().map(|v| v.name.as_str()).collect();
    assert_eq!(names, ["m"]);
    let e = robot.select(&Selection::new("a").tip("c").lock("m", 0.1)).unwrap_err();
    assert!(matches!(e, UrdfError::BadLock { .. }), "{e}");
}

/// A chain rooted at a leaf: from the right hand, up the right arm (its seven joints run in
/// reverse), across the chest and down the left arm. Its forward kinematics is the whole tree's,
/// seen from the new root: T(right hand → left hand) = T(pelvis → right hand)⁻¹ T(pelvis → left
/// hand) at the same joint values; its Jacobian is the finite differences of that pose (the
/// reversed axes and their signs right); its variables keep the URDF joints' limits.
#[test]
fn a_chain_rooted_at_a_hand_reaches_the_other_hand() {
    let robot = load("humanoid.urdf");
    let chain = robot.chain("right_hand_tip", "left_hand_tip").unwrap();
    let (model, whole) = (chain.model(), robot.model());
    let names: Vec<&str> = model.variables().iter().map(|v| v.name.as_str()).collect();
    // 7 + 7: the arms meet on the chest, above the torso joints.
    assert_eq!(names.len(), 14, "{names:?}");
    assert_eq!(names[0], "right_wrist_roll", "the climb comes first, from the new root: {names:?}");
    for v in model.variables() {
        let original = whole.variables().iter().find(|w| w.name == v.name).unwrap();
        assert_eq!(v.limits, original.limits, "{}", v.name);
    }
    let q: Vec<f64> = (0..names.len()).map(|i| 0.3 * (i as f64 * 1.7).sin()).collect();
    let mut full_q = vec![0.0; whole.dof()];
    for (name, value) in names.iter().zip(&q) {
        full_q[whole.variables().iter().position(|w| w.name == *name).unwrap()] = *value;
    }
    let (tip, right, left) = (
        model.frame_id("left_hand_tip").unwrap(),
        whole.frame_id("right_hand_tip").unwrap(),
        whole.frame_id("left_hand_tip").unwrap(),
    );
    let pose = |q: &[f64]| {
        let mut data = Data::new(model);
        data.update(model, q).unwrap();
        *data.frame_pose(tip)
    };
    let mut data = Data::new(whole);
    data.update(whole, &full_q).unwrap();
    let expected = data.frame_pose(right).inverse() * data.frame_pose(left);
    let got = pose(&q);
    assert!((got.translation.vector - expected.translation.vector).norm() < 1e-12, "{got} vs {expected}");
    assert!((got.rotation.matrix() - expected.rotation.matrix()).norm() < 1e-12);
    let mut chain_data = Data::new(model);
    chain_data.update(model, &q).unwrap();
    let j = chain_data.jacobian(model, tip, &chain_data.frame_position(tip));
    let h = 1e-6;
    for k in 0..q.len() {
        let (mut plus, mut minus) = (q.clone(), q.clone());
        plus[k] += h;
        minus[k] -= h;
        let (a, b) = (pose(&plus), pose(&minus));
        let linear = (a.translation.vector - b.translation.vector) / (2.0 * h);
        // ω from the rotation's derivative: (Ṙ Rᵀ)ˇ.
        let w = (a.rotation.matrix() - b.rotation.matrix()) / (2.0 * h) * got.rotation.matrix().transpose();
        let angular = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
        assert!((linear - j.fixed_view::<3, 1>(0, k)).norm() < 1e-8, "column {k} ({})", names[k]);
        assert!((angular - j.fixed_view::<3, 1>(3, k)).norm() < 1e-8, "column {k} ({})", names[k]);
    }
}
