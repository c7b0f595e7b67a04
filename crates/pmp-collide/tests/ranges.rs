//! Sizes beyond the documented bounds are typed errors before parry sees them: a box side of
//! 1e308 m made parry's EPA index out of bounds (issue 25). Obstacles take sizes in
//! [MIN_OBSTACLE_SIZE, MAX_SHAPE_SIZE]; link shapes from a URDF at most MAX_SHAPE_SIZE.

use nalgebra::{Point3, Vector3};
use pmp_chain::Pose;
use pmp_collide::{CollideError, CollisionModel, MAX_SHAPE_SIZE, MIN_OBSTACLE_SIZE, Obstacle, SharedShape};
use pmp_urdf::Robot;

fn bad(result: Result<Obstacle, CollideError>) -> String {
    match result {
        Err(CollideError::BadObstacle { name, reason }) => {
            assert_eq!(name, "o");
            reason
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn obstacle_sizes_outside_their_bounds_are_refused() {
    let pose = Pose::identity();
    let reason = bad(Obstacle::cuboid("o", Vector3::new(0.8, 1e308, 0.04), pose));
    assert!(reason.contains("every side must be in [0.000001, 1000] m"), "{reason}");
    bad(Obstacle::ball("o", MAX_SHAPE_SIZE * (1.0 + 1e-12), Point3::origin()));
    bad(Obstacle::ball("o", MIN_OBSTACLE_SIZE * 0.99, Point3::origin()));
    bad(Obstacle::capsule("o", 0.1, 1e308, pose));
    bad(Obstacle::cylinder("o", 1e-308, 1.0, pose));
    // Any parry shape: its bounding sphere.
    bad(Obstacle::new("o", SharedShape::cuboid(1e307, 1.0, 1.0), pose));
    // At the bounds, they build.
    Obstacle::cuboid("o", Vector3::new(MIN_OBSTACLE_SIZE, MAX_SHAPE_SIZE, 1.0), pose).unwrap();
    Obstacle::ball("o", MAX_SHAPE_SIZE, Point3::origin()).unwrap();
    Obstacle::capsule("o", 0.1, 0.0, pose).unwrap();
}

/// The 1e308 box of a URDF is refused when the URDF is read (pmp-urdf bounds every length to
/// ±1 km); what passes those bounds one number at a time can still exceed 1 km as a shape, and
/// that is refused here: a cylinder of radius 1 km and length 1 km has a bounding sphere of
/// √(1000² + 500²) = 1118 m.
#[test]
fn link_shapes_beyond_a_kilometre_are_refused() {
    let urdf = |geometry: &str| {
        format!(
            r#"<robot name="r"><link name="base"/><link name="arm"><collision><geometry>{geometry}</geometry></collision></link>
               <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
               <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#
        )
    };
    match Robot::from_urdf_str(&urdf(r#"<box size="0.1 1e308 0.1"/>"#)) {
        Err(pmp_urdf::UrdfError::BadNumber { attribute, expected, .. }) => {
            assert_eq!(attribute, "size");
            assert!(expected.contains("±1000 m"), "{expected}");
        }
        other => panic!("{other:?}"),
    }
    let robot = Robot::from_urdf_str(&urdf(r#"<cylinder radius="1000" length="1000"/>"#)).unwrap();
    match CollisionModel::from_robot(&robot) {
        Err(CollideError::DegenerateShape { link, kind, reason }) => {
            assert_eq!((link.as_str(), kind), ("arm", "cylinder"));
            assert!(reason.contains("≤ 1000 m"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    // A 1 km box (half-diagonal < 1 km) is a shape.
    CollisionModel::from_robot(&Robot::from_urdf_str(&urdf(r#"<box size="1000 1 1"/>"#)).unwrap()).unwrap();
}
