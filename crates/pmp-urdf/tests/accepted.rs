//! One test per file of `tests/accepted/`: files that urdfdom (the parser behind ROS, Pinocchio
//! and MoveIt) loads and that real robot packages ship. Each loads, with the warnings it should
//! give, and means what it should mean for kinematics.

use nalgebra::{Point3, Quaternion, Rotation3, UnitQuaternion, Vector3};
use pmp_chain::Data;
use pmp_urdf::{Geometry, Robot, UrdfError, Warning};

fn load(name: &str) -> Robot {
    let path = format!("{}/tests/accepted/{name}.urdf", env!("CARGO_MANIFEST_DIR"));
    Robot::from_file(&path).unwrap_or_else(|e| panic!("{name}.urdf: {e}"))
}

/// `(element, line)` of each warning, in order.
fn places(warnings: &[Warning]) -> Vec<(&str, usize)> {
    warnings.iter().map(|w| (w.element.as_str(), w.line)).collect()
}

#[test]
fn xmlns_xacro() {
    // xacro's output keeps the namespace declaration; nothing is left to expand.
    let robot = load("xmlns_xacro");
    assert!(robot.warnings().is_empty(), "{:?}", robot.warnings());
    assert_eq!(robot.model().dof(), 1);
    assert_eq!(robot.joint("shoulder").unwrap().limits.unwrap().upper, 2.0);
}

#[test]
fn texture_without_filename() {
    let robot = load("texture_without_filename");
    assert_eq!(
        places(robot.warnings()),
        [("material `skin` <texture>", 3), ("link `hand` <visual> <texture>", 9)],
        "{:?}",
        robot.warnings()
    );
    assert!(robot.warnings().iter().all(|w| w.message.contains("no `filename`")));
    // The collision of the same link is read.
    assert_eq!(robot.collisions().len(), 1);
    assert_eq!(robot.collisions()[0].link, "hand");
}

#[test]
fn garbled_visual() {
    let robot = load("garbled_visual");
    assert_eq!(
        places(robot.warnings()),
        [("material `grey` <color>", 2), ("link `base` <visual> <origin>", 5), ("link `base` <visual>", 8)],
        "{:?}",
        robot.warnings()
    );
    let messages: Vec<&str> = robot.warnings().iter().map(|w| w.message.as_str()).collect();
    assert!(messages[0].contains("rgba") && messages[1].contains("1 oops 2") && messages[2].contains("<geometry>"));
    // Lines after the cut elements keep their numbers: an error there still names its line.
    let text = std::fs::read_to_string(format!("{}/tests/accepted/garbled_visual.urdf", env!("CARGO_MANIFEST_DIR")))
        .unwrap()
        .replace(r#"radius="0.02""#, r#"radius="x""#);
    match Robot::from_urdf_str(&text) {
        Err(UrdfError::BadNumber { line, ref element, .. }) => {
            assert_eq!((line, element.as_str()), (13, "link `tip` <cylinder>"));
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(robot.collisions().len(), 1);
}

#[test]
fn mimic_on_fixed() {
    // urdfdom and Pinocchio load it; a fixed joint cannot move, so the mimic has no effect.
    let robot = load("mimic_on_fixed");
    assert_eq!(places(robot.warnings()), [("joint `pad_joint` <mimic>", 15)]);
    assert!(robot.joint("pad_joint").unwrap().mimic.is_none());
    let chain = robot.chain("base", "pad").unwrap();
    assert_eq!(chain.model().dof(), 1);
    let model = chain.model();
    let mut data = Data::new(model);
    data.update(model, &[std::f64::consts::FRAC_PI_2]).unwrap();
    let pad = data.frame_position(model.frame_id("pad").unwrap());
    assert!((pad - Point3::new(0.0, 0.1, 0.0)).norm() < 1e-15, "{pad}");
}

#[test]
fn missing_mimic_master() {
    // The hand's master joint is missing (a hand description left out of the file): the rest
    // of the robot still loads, and only a chain that moves that finger is refused.
    let robot = load("missing_mimic_master");
    assert_eq!(places(robot.warnings()), [("joint `index_q2` <mimic>", 23)]);
    assert!(robot.warnings()[0].message.contains("`index_q1` does not exist"));
    let head = robot.chain("torso", "head").unwrap();
    assert_eq!(head.model().dof(), 1);
    assert_eq!(head.warnings(), robot.warnings(), "a selection keeps the file's warnings");
    match robot.chain("torso", "index") {
        Err(UrdfError::BadMimic { joint, reason }) => {
            assert_eq!(joint, "index_q2");
            assert!(reason.contains("index_q1"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    // The whole tree is a model too: the orphan moves freely there.
    assert_eq!(robot.model().dof(), 2);
}

#[test]
fn mimic_of_mimic() {
    let robot = load("mimic_of_mimic");
    assert!(robot.warnings()[0].message.contains("itself a mimic"), "{:?}", robot.warnings());
    assert!(robot.chain("a", "c").is_ok(), "the chain to c does not move m");
    let e = robot.chain("a", "d").unwrap_err();
    assert!(
        matches!(&e, UrdfError::BadMimic { joint, reason } if joint == "m" && reason.contains("itself a mimic")),
        "{e}"
    );
}

#[test]
fn mimic_master_fixed() {
    let robot = load("mimic_master_fixed");
    let e = robot.chain("a", "c").unwrap_err();
    assert!(matches!(&e, UrdfError::BadMimic { joint, reason } if joint == "k" && reason.contains("fixed")), "{e}");
    assert!(robot.chain("a", "b").is_ok());
}

#[test]
fn inverted_limits() {
    // pybullet's files write lower="1" upper="-1" for "no limit".
    let robot = load("inverted_limits");
    assert_eq!(places(robot.warnings()), [("joint `j` <limit>", 7)]);
    assert!(robot.warnings()[0].message.contains("no limit"));
    assert_eq!(robot.joint("j").unwrap().limits, None);
    assert_eq!(robot.model().variables()[0].limits, None);
}

#[test]
fn repeated_elements() {
    // urdfdom reads a joint's <axis>, <origin>, <limit>… and a <geometry>'s shape with
    // FirstChildElement: the first one counts and the others are never read, even garbled ones
    // (Pinocchio 4.1 with urdfdom 6.0 loads this file with the shoulder about z).
    let robot = load("repeated_elements");
    assert_eq!(
        places(robot.warnings()),
        [
            ("link `base` <sphere>", 4),
            ("joint `shoulder` <axis>", 14),
            ("joint `elbow` <origin>", 19),
            ("joint `elbow` <limit>", 24),
        ],
        "{:?}",
        robot.warnings()
    );
    assert!(robot.warnings()[0].message.contains("<geometry> has a shape already"), "{:?}", robot.warnings());
    assert!(robot.warnings()[1].message.contains("<joint> has a <axis> already"), "{:?}", robot.warnings());
    assert!(robot.warnings().iter().all(|w| w.message.contains("urdfdom reads only the first")));
    let shoulder = robot.joint("shoulder").unwrap();
    assert_eq!(shoulder.axis.into_inner(), Vector3::z());
    let elbow = robot.joint("elbow").unwrap();
    assert_eq!(elbow.limits.map(|l| (l.lower, l.upper)), Some((-1.0, 1.0)));
    assert_eq!(elbow.origin.translation.vector, Vector3::x());
    assert!(matches!(robot.collisions()[0].geometry, Geometry::Box { .. }));
    // The shoulder turns about z: a quarter turn takes the tip from (2, 0, 0) to (0, 2, 0)
    // (about y it would go to (0, 0, −2)). Bound: a few roundings of cos(π/2) ≈ 6e-17 and of
    // lengths ≤ 2, so 1e-15.
    let model = robot.model();
    let mut data = Data::new(model);
    data.update(model, &[std::f64::consts::FRAC_PI_2, 0.0]).unwrap();
    let tip = data.frame_position(model.frame_id("tip").unwrap());
    assert!((tip - Point3::new(0.0, 2.0, 0.0)).norm() < 1e-15, "{tip}");
}

#[test]
fn mesh_scale_four_numbers() {
    // urdfdom 6.0 logs "Could not parse collision element" and drops the collision; pmp loads
    // the kinematics and keeps the defect until the shapes are built, where it is a typed
    // error: a link that silently lost its shape would not be avoided.
    let robot = load("mesh_scale_four_numbers");
    assert_eq!(places(robot.warnings()), [("link `arm` <mesh>", 12)], "{:?}", robot.warnings());
    let message = &robot.warnings()[0].message;
    assert!(message.contains(r#"scale="1 1 1 1""#) && message.contains("cannot be built"), "{message}");
    assert_eq!(robot.model().dof(), 1);
    let shapes: Vec<(&str, &str)> = robot.collisions().iter().map(|c| (c.link.as_str(), c.geometry.kind())).collect();
    assert_eq!(shapes, [("base", "box"), ("arm", "sphere"), ("arm", "mesh")]);
    match &robot.collisions()[2].geometry {
        Geometry::Mesh { resolved, scale, .. } => {
            assert!(resolved.is_some(), "the mesh file exists, so only the scale is wrong");
            assert!(scale.iter().all(|s| s.is_nan()), "{scale}");
        }
        other => panic!("{other:?}"),
    }
    match pmp_collide::CollisionModel::from_robot(&robot) {
        Err(pmp_collide::CollideError::DegenerateShape { link, kind: "mesh", reason }) => {
            assert_eq!(link, "arm");
            assert!(reason.contains("scale"), "{reason}");
        }
        other => panic!("{:?}", other.map(|_| "built")),
    }
    // The same scale, garbled instead of too long, and a good one: only the bad one warns.
    let dir = format!("{}/tests/accepted", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(format!("{dir}/mesh_scale_four_numbers.urdf")).unwrap();
    let garbled = Robot::from_urdf_str_in(&text.replace("1 1 1 1", "1 x 1"), &dir).unwrap();
    assert!(garbled.warnings()[0].message.contains(r#"scale="1 x 1""#), "{:?}", garbled.warnings());
    let good = Robot::from_urdf_str_in(&text.replace("1 1 1 1", "0.5 1 2"), &dir).unwrap();
    assert!(good.warnings().is_empty(), "{:?}", good.warnings());
    assert!(
        matches!(good.collisions()[2].geometry, Geometry::Mesh { scale, .. } if scale == Vector3::new(0.5, 1.0, 2.0))
    );
}

/// A robot with one fixed joint whose `<origin>` carries `orientation` (attributes).
fn origin_robot(version: &str, orientation: &str) -> String {
    format!(
        r#"<robot name="r" version="{version}"><link name="a"/><link name="b"/>
        <joint name="j" type="fixed"><parent link="a"/><child link="b"/>
        <origin xyz="0 0 1" {orientation}/></joint></robot>"#
    )
}

#[test]
fn quat_xyzw_is_applied_from_urdf_1_1_and_ignored_before() {
    // URDF 1.1's quaternion origin (x y z w), here (1, 2, 3, 4)/√30: urdfdom 6.0 applies it in
    // 1.1 and ignores the attribute in 1.0, as urdf-rs does.
    let q = [1.0, 2.0, 3.0, 4.0].map(|c: f64| c / 30f64.sqrt());
    let quat = format!(r#"quat_xyzw="{} {} {} {}""#, q[0], q[1], q[2], q[3]);
    let expected = UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2])).to_rotation_matrix();
    let robot = Robot::from_urdf_str(&origin_robot("1.1", &quat)).unwrap();
    assert!(robot.warnings().is_empty(), "{:?}", robot.warnings());
    let origin = robot.joint("j").unwrap().origin;
    // urdf-rs turns the quaternion into roll, pitch, yaw (atan2, asin) and pmp back into a
    // matrix (sines and cosines): each entry is a sum of products of a few numbers ≤ 1 each
    // rounded once (≤ 1.1e-16), so ≤ ~1e-15 apart; 1e-14 leaves a margin of 10.
    let difference = (origin.rotation.into_inner() - expected.into_inner()).abs().max();
    assert!(difference < 1e-14, "{difference:e}");
    assert_eq!(origin.translation.vector, Vector3::z());
    // 1.0 ignores it, with a warning: the orientation is the (absent) rpy, the identity.
    let robot = Robot::from_urdf_str(&origin_robot("1.0", &quat)).unwrap();
    assert_eq!(places(robot.warnings()), [("joint `j` <origin>", 3)]);
    assert!(robot.warnings()[0].message.contains("ignored"), "{:?}", robot.warnings());
    assert_eq!(robot.joint("j").unwrap().origin.rotation, Rotation3::identity());
    // Not read in 1.0, so not checked either; in 1.1 a garbled one is an error, and so are both
    // rpy and quat_xyzw (urdfdom: "Both rpy and quat_xyzw orientations are defined").
    assert!(Robot::from_urdf_str(&origin_robot("1.0", r#"quat_xyzw="0 0 1""#)).is_ok());
    match Robot::from_urdf_str(&origin_robot("1.1", r#"quat_xyzw="0 0 1""#)) {
        Err(UrdfError::BadNumber { attribute, expected, .. }) => {
            assert_eq!((attribute.as_str(), expected.as_str()), ("quat_xyzw", "4 finite numbers"));
        }
        other => panic!("{other:?}"),
    }
    match Robot::from_urdf_str(&origin_robot("1.1", &format!(r#"rpy="0 0 1" {quat}"#))) {
        Err(UrdfError::Invalid(message)) => assert!(message.contains("Both rpy and quat_xyzw"), "{message}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn every_file_of_the_corpus_has_a_test() {
    let dir = format!("{}/tests/accepted", env!("CARGO_MANIFEST_DIR"));
    let this = include_str!("accepted.rs");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let stem = path.file_stem().unwrap().to_str().unwrap().to_owned();
        assert!(this.contains(&format!("fn {stem}()")), "{stem}.urdf has no test");
    }
}
