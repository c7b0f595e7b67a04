//! Point distances to the primitive shapes built from URDF agree with closed forms, at random
//! points inside and outside, for random `<origin>`s: this checks the sizes (full vs half),
//! the placement, and the quarter turn that takes parry's cylinder axis (y) to URDF's (z).
//!
//! Tolerance 10⁻¹²  m: points lie within ≈ 2 m of the link origin, so each closed form and
//! each parry projection is a handful of operations with round-off ≈ 10⁻¹⁵ m, plus a few ulps
//! from turning the rotation matrix into parry's quaternion; a wrong axis or a half length
//! read as a full one errs by centimetres.

mod common;

use common::{Draw, Rng, origin_xml, urdf_pose};
use nalgebra::{Point3, Vector3};
use pmp_collide::CollisionModel;
use pmp_collide::convert::{point_from_parry, point_to_parry, pose_to_parry};
use pmp_urdf::{Geometry, Robot};

const TOL: f64 = 1e-12;

/// Half extents of the primitive's bounding box in its geometry frame.
fn half_extents(source: &Geometry) -> Vector3<f64> {
    match *source {
        Geometry::Box { size } => 0.5 * size,
        Geometry::Sphere { radius } => Vector3::repeat(radius),
        Geometry::Capsule { radius, length } => Vector3::new(radius, radius, radius + 0.5 * length),
        Geometry::Cylinder { radius, length } => Vector3::new(radius, radius, 0.5 * length),
        Geometry::Mesh { .. } => unreachable!("no mesh here"),
    }
}

/// Signed distance to a URDF primitive in its own geometry frame, in closed form.
fn closed_form(source: &Geometry, q: &Point3<f64>) -> f64 {
    match *source {
        Geometry::Box { size } => {
            let d = q.coords.abs() - 0.5 * size;
            d.sup(&Vector3::zeros()).norm() + d.max().min(0.0)
        }
        Geometry::Sphere { radius } => q.coords.norm() - radius,
        Geometry::Capsule { radius, length } => {
            let h = 0.5 * length;
            (q - Point3::new(0.0, 0.0, q.z.clamp(-h, h))).norm() - radius
        }
        Geometry::Cylinder { radius, length } => {
            let (radial, axial) = (q.x.hypot(q.y) - radius, q.z.abs() - 0.5 * length);
            radial.max(axial).min(0.0) + radial.max(0.0).hypot(axial.max(0.0))
        }
        Geometry::Mesh { .. } => unreachable!("no mesh here"),
    }
}

#[test]
fn point_distance_to_each_primitive_matches_its_closed_form() {
    let mut rng = Rng::new(2024);
    let mut xml = String::from(r#"<robot name="primitives"><link name="body">"#);
    let mut origins = Vec::new();
    for i in 0..40 {
        let (xyz, rpy) = (rng.vector(0.5), rng.rpy());
        let geometry = match i % 4 {
            0 => format!(
                r#"<box size="{} {} {}"/>"#,
                rng.uniform(0.02, 0.6),
                rng.uniform(0.02, 0.6),
                rng.uniform(0.02, 0.6)
            ),
            1 => format!(r#"<sphere radius="{}"/>"#, rng.uniform(0.01, 0.3)),
            2 => format!(r#"<capsule radius="{}" length="{}"/>"#, rng.uniform(0.01, 0.2), rng.uniform(0.0, 0.8)),
            _ => format!(r#"<cylinder radius="{}" length="{}"/>"#, rng.uniform(0.01, 0.2), rng.uniform(0.02, 0.8)),
        };
        xml += &format!("<collision>{}<geometry>{geometry}</geometry></collision>", origin_xml(&xyz, &rpy));
        origins.push(urdf_pose(xyz, rpy));
    }
    xml += "</link></robot>";
    let model = CollisionModel::from_robot(&Robot::from_urdf_str(&xml).unwrap()).unwrap();
    let shapes = model.link_by_name("body").unwrap().shapes();
    assert_eq!(shapes.len(), origins.len());

    let (mut inside, mut outside) = (0, 0);
    for (shape, origin) in shapes.iter().zip(&origins) {
        // The origin as the test reads it (its own rpy matrices) agrees with the model's.
        assert!((origin.to_homogeneous() - shape.origin().to_homogeneous()).amax() < 1e-15);
        let pose = pose_to_parry(shape.placement());
        for _ in 0..500 {
            // Uniform in 1.4 × the bounding box: about half the points inside, half outside.
            let q = Point3::from(rng.vector(1.4).component_mul(&half_extents(shape.geometry())));
            let p = origin * q;
            let expected = closed_form(shape.geometry(), &(origin.inverse() * p));
            let proj = shape.shape().project_point(&pose, point_to_parry(&p), false);
            let distance = (point_from_parry(proj.point) - p).norm();
            let signed = if proj.is_inside { -distance } else { distance };
            let kind = shape.geometry().kind();
            assert!(
                (signed - expected).abs() < TOL,
                "{kind} {:?} at {p}: parry {signed}, closed form {expected}",
                shape.geometry()
            );
            // The solid query is 0 inside and the distance outside.
            let solid = shape.shape().distance_to_point(&pose, point_to_parry(&p), true);
            assert!((solid - expected.max(0.0)).abs() < TOL, "{kind} solid at {p}: {solid} vs {expected}");
            if expected < 0.0 { inside += 1 } else { outside += 1 }
        }
    }
    println!("{inside} points inside, {outside} outside");
    assert!(inside > 4000 && outside > 4000, "{inside} inside, {outside} outside: both sides must be well sampled");
}

/// A cylinder standing on the origin along URDF's z: the point 1 m up its axis is 0.5 m above
/// its top, the point 1 m along x is 0.9 m from its side. Wrong axes would swap them.
#[test]
fn a_urdf_cylinder_lies_along_z() {
    let urdf = r#"<robot name="post"><link name="base"><collision><origin xyz="0 0 0.25"/>
        <geometry><cylinder radius="0.1" length="0.5"/></geometry></collision></link></robot>"#;
    let model = CollisionModel::from_robot(&Robot::from_urdf_str(urdf).unwrap()).unwrap();
    let post = &model.links()[0].shapes()[0];
    let pose = pose_to_parry(post.placement());
    let at =
        |x: f64, y: f64, z: f64| post.shape().distance_to_point(&pose, point_to_parry(&Point3::new(x, y, z)), true);
    assert!((at(0.0, 0.0, 1.0) - 0.5).abs() < TOL);
    assert!((at(1.0, 0.0, 0.25) - 0.9).abs() < TOL);
    assert!((at(0.0, 1.0, 0.25) - 0.9).abs() < TOL);
    assert!((at(0.0, 0.0, -1.0) - 1.0).abs() < TOL);
}
