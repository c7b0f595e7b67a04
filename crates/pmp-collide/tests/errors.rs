//! Typed errors: every one names the link, and the file when there is one. Meshes are read only
//! when collision shapes are asked for, never for kinematics.

mod common;

use common::fixture;
use pmp_collide::{CollideError, CollisionModel};
use pmp_urdf::Robot;

fn one_link(link: &str, geometry: &str) -> Robot {
    let urdf = format!(
        r#"<robot name="r"><link name="base"/><link name="{link}"><collision><geometry>{geometry}</geometry></collision></link>
           <joint name="j" type="revolute"><parent link="base"/><child link="{link}"/><axis xyz="0 0 1"/>
           <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#
    );
    Robot::from_urdf_str(&urdf).unwrap()
}

#[test]
fn a_missing_mesh_is_an_error_only_when_collision_shapes_are_asked_for() {
    let robot = one_link("forearm", r#"<mesh filename="package://no_such_package/meshes/forearm.stl"/>"#);
    // The kinematics is there.
    assert_eq!(robot.model().dof(), 1);
    let err = CollisionModel::from_robot(&robot).unwrap_err();
    match &err {
        CollideError::MeshNotFound { link, filename } => {
            assert_eq!(link, "forearm");
            assert_eq!(filename, "package://no_such_package/meshes/forearm.stl");
        }
        other => panic!("{other:?}"),
    }
    let message = err.to_string();
    assert!(message.contains("forearm") && message.contains("no_such_package/meshes/forearm.stl"), "{message}");
}

#[test]
fn an_unreadable_mesh_names_the_link_and_the_path() {
    let path = fixture("garbage.stl");
    let robot = one_link("wrist", &format!(r#"<mesh filename="{}"/>"#, path.display()));
    match CollisionModel::from_robot(&robot).unwrap_err() {
        CollideError::MeshUnreadable { link, path: p, reason } => {
            assert_eq!(link, "wrist");
            assert_eq!(p, path);
            assert!(!reason.is_empty());
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_flat_mesh_has_no_hull() {
    let path = fixture("flat_square.stl");
    let robot = one_link("plate", &format!(r#"<mesh filename="{}"/>"#, path.display()));
    match CollisionModel::from_robot(&robot).unwrap_err() {
        CollideError::DegenerateHull { link, path: p, vertices, reason } => {
            assert_eq!((link.as_str(), vertices), ("plate", 4));
            assert_eq!(p, path);
            assert!(reason.contains("plane"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    // A zero scale component flattens any mesh: refused before reading it.
    let panda = fixture("panda/link1.stl");
    let robot = one_link("link1", &format!(r#"<mesh filename="{}" scale="1 0 1"/>"#, panda.display()));
    assert!(matches!(
        CollisionModel::from_robot(&robot).unwrap_err(),
        CollideError::DegenerateShape { link, kind: "mesh", .. } if link == "link1"
    ));
}

#[test]
fn zero_sizes_are_degenerate_shapes() {
    for (geometry, kind) in [
        (r#"<box size="0.1 0 0.1"/>"#, "box"),
        (r#"<sphere radius="0"/>"#, "sphere"),
        (r#"<cylinder radius="0.1" length="0"/>"#, "cylinder"),
        (r#"<cylinder radius="0" length="0.1"/>"#, "cylinder"),
        (r#"<capsule radius="0" length="0.1"/>"#, "capsule"),
    ] {
        match CollisionModel::from_robot(&one_link("thing", geometry)).unwrap_err() {
            CollideError::DegenerateShape { link, kind: k, .. } => {
                assert_eq!((link.as_str(), k), ("thing", kind), "{geometry}")
            }
            other => panic!("{geometry}: {other:?}"),
        }
    }
    // A capsule of length 0 is a ball: fine.
    assert!(CollisionModel::from_robot(&one_link("thing", r#"<capsule radius="0.1" length="0"/>"#)).is_ok());
}

#[test]
fn relative_and_package_paths_resolve_and_a_shared_mesh_is_one_hull() {
    let robot = Robot::from_file(fixture("gripper.urdf")).unwrap();
    let model = CollisionModel::from_robot(&robot).unwrap();
    assert_eq!(model.links().len(), 7);
    assert_eq!(model.shape_count(), 5);
    let mesh = |link: &str| {
        let shape = &model.link_by_name(link).unwrap().shapes()[0];
        let pmp_urdf::Geometry::Mesh { filename, resolved: Some(path), .. } = shape.geometry() else {
            panic!("{link}")
        };
        (shape.clone(), filename.clone(), path.clone(), *shape.mesh_info().unwrap())
    };
    let (_, filename, path, info) = mesh("link1");
    assert_eq!(filename, "package://fixtures/panda/link1.stl");
    assert_eq!(path, fixture("panda/link1.stl"));
    assert_eq!((info.meshes, info.vertices, info.hull_vertices), (1, 152, 152));
    assert_eq!(mesh("link0").2, fixture("panda/link0.stl"));
    assert_eq!(model.link_by_name("link1").unwrap().shapes()[0].name(), Some("link1_hull"));
    let (left, right) = (mesh("leftfinger").0, mesh("rightfinger").0);
    assert!(std::sync::Arc::ptr_eq(&left.shape().0, &right.shape().0), "the fingers share one hull");
    assert_ne!(left.placement(), right.placement());
    assert!(model.link_by_name("tcp").unwrap().shapes().is_empty());
}
