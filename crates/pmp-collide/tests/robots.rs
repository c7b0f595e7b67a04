//! The robots of `robots/` that carry collision shapes: their collision models build, shapes
//! sit where the URDF says once posed by forward kinematics, and every link gets a capsule.

mod common;

use common::Rng;
use nalgebra::{Point3, Vector3};
use pmp_chain::Data;
use pmp_collide::CollisionModel;
use pmp_collide::convert::{point_to_parry, pose_to_parry};
use pmp_urdf::{Geometry, Robot};

const ROBOTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots");

#[test]
fn the_humanoid_and_the_paper_arm_build() {
    for (file, shapes, boxes, cylinders) in [("humanoid.urdf", 8, 4, 4), ("paper_arm.urdf", 3, 1, 2)] {
        let robot = Robot::from_file(format!("{ROBOTS}/{file}")).unwrap();
        let model = CollisionModel::from_robot(&robot).unwrap();
        assert_eq!(model.links().len(), robot.links().count(), "{file}");
        assert_eq!(model.shape_count(), shapes, "{file}");
        let count = |kind: &str| model.shapes().filter(|s| s.geometry().kind() == kind).count();
        assert_eq!((count("box"), count("cylinder")), (boxes, cylinders), "{file}");
        for shape in model.shapes() {
            assert_eq!(robot.model().frame_name(shape.frame()), shape.link());
            if let Geometry::Cylinder { .. } = shape.geometry() {
                // parry's cylinder axis (y of the placement) is URDF's (z of the origin).
                let parry_axis = shape.placement().rotation * Vector3::y();
                let urdf_axis = shape.origin().rotation * Vector3::z();
                assert!((parry_axis - urdf_axis).norm() < 1e-15, "{}", shape.link());
            }
        }
        // Every link has a capsule but the leaves without geometry.
        let leaves = robot.tips().into_iter().filter(|t| model.link_by_name(t).unwrap().shapes().is_empty()).count();
        assert_eq!(model.bounding_capsules(0.03).iter().filter(|c| c.is_none()).count(), leaves, "{file}");
    }
}

/// Posed at random configurations, a point δ off a shape's surface along its outward normal is
/// δ from the shape in the world: world pose = frame pose (forward kinematics) · placement.
#[test]
fn shapes_follow_their_links() {
    let robot = Robot::from_file(format!("{ROBOTS}/humanoid.urdf")).unwrap();
    let model = CollisionModel::from_robot(&robot).unwrap();
    let kinematics = robot.model();
    let mut data = Data::new(kinematics);
    let mut rng = Rng::new(9);
    for _ in 0..20 {
        let q: Vec<f64> = kinematics
            .variables()
            .iter()
            .map(|v| {
                let (lo, hi) = v.limits.map_or((-3.0, 3.0), |l| (l.lower, l.upper));
                rng.uniform(lo, hi)
            })
            .collect();
        data.update(kinematics, &q).unwrap();
        for shape in model.shapes() {
            let world = data.frame_pose(shape.frame()) * shape.placement();
            // A surface point and its outward normal in the URDF geometry frame: the middle of
            // the +x face of a box, a point of the side of a cylinder.
            let (surface, normal) = match *shape.geometry() {
                Geometry::Box { size } => (Point3::new(0.5 * size.x, 0.0, 0.0), Vector3::x()),
                Geometry::Cylinder { radius, .. } => (Point3::new(radius, 0.0, 0.0), Vector3::x()),
                _ => unreachable!("the humanoid has boxes and cylinders"),
            };
            let urdf_world = data.frame_pose(shape.frame()) * shape.origin();
            let delta = rng.uniform(0.001, 0.1);
            let p = urdf_world * (surface + delta * normal);
            let d = shape.shape().distance_to_point(&pose_to_parry(&world), point_to_parry(&p), true);
            assert!((d - delta).abs() < 1e-12, "{}: {d} vs {delta}", shape.link());
        }
    }
}

#[test]
fn every_robot_of_the_repository_has_collision_shapes() {
    // Every <collision> becomes a shape, and every link that a moving joint carries and that
    // has a body (not a tool or tip frame) has at least one.
    for (file, count) in [("paper_arm", 3), ("humanoid", 8), ("panda", 52), ("ur5", 21), ("iiwa14", 45)] {
        let path = format!("{}/../../robots/{file}.urdf", env!("CARGO_MANIFEST_DIR"));
        let robot = Robot::from_file(&path).unwrap();
        let model = CollisionModel::from_robot(&robot).unwrap();
        assert_eq!(model.shape_count(), count, "{file}");
        assert!(robot.warnings().is_empty(), "{file}: {:?}", robot.warnings());
        for joint in robot.joints().iter().filter(|j| j.kind != pmp_urdf::JointType::Fixed) {
            let link = model.link_by_name(&joint.child).unwrap();
            let wrist_frame = file == "paper_arm" || file == "humanoid";
            assert!(wrist_frame || !link.shapes().is_empty(), "{file}: link `{}` has no shape", joint.child);
        }
    }
}
