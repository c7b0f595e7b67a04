//! The closed forms against independent computations and parry.

use super::*;
use nalgebra::Translation3;
use parry3d_f64::shape::{Capsule, Cuboid};

/// The closed form over random capsules and boxes (up to 30 cm apart, some penetrating,
/// some with the axis deep in the box) against two independent computations: a ternary
/// search of the box's signed distance along the axis (convex in t: the signed distance of
/// a convex set is convex; each value the exact point–box signed distance), to 1e-12 m; and
/// parry's GJK and EPA. Separated, GJK stops at its tolerance (a few µm on rounded shapes
/// here) and so may only be farther; with the axis inside, EPA's minimum translation moves
/// the whole capsule out, so it may only be deeper. The witnesses are checked on their
/// shapes and the distance apart (they need not be unique where the axis is parallel to a
/// face).
#[test]
fn a_capsule_against_a_box_matches_parry() {
    let mut state = 7u64;
    let mut uniform = move |lo: f64, hi: f64| {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
    };
    let (mut separated, mut inside) = (0, 0);
    for case in 0..3000 {
        let half = Vector3::new(uniform(0.02, 0.1), uniform(0.02, 0.1), uniform(0.02, 0.1));
        let axis = Vector3::new(uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-1.0, 1.0));
        let pose = Pose::from_parts(
            Translation3::new(uniform(-0.2, 0.2), uniform(-0.2, 0.2), uniform(-0.2, 0.2)),
            nalgebra::Rotation3::from_scaled_axis(axis),
        );
        // One case in four centred in or near the box, the axis reaching into it.
        let centre = if case % 4 == 0 {
            pose * Point3::from(half.map(|h| h * uniform(-1.2, 1.2)))
        } else {
            Point3::new(uniform(-0.4, 0.4), uniform(-0.4, 0.4), uniform(-0.4, 0.4))
        };
        let along = Vector3::new(uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-1.0, 1.0)) * uniform(0.0, 0.15);
        let capsule = BoundingCapsule { a: centre - along, b: centre + along, radius: uniform(0.01, 0.05) };
        let c = contact_capsule_box(&capsule, &pose, &half).expect("a closed form for every pair");
        let shape_a = Capsule::new(point_to_parry(&capsule.a), point_to_parry(&capsule.b), capsule.radius);
        let shape_b = Cuboid::new(Vector::new(half.x, half.y, half.z));
        let theirs =
            parry::contact(&ParryPose::IDENTITY, &shape_a, &pose_to_parry(&pose), &shape_b, 1.0).unwrap().unwrap();
        let (p0, p1) = (pose.inverse_transform_point(&capsule.a), pose.inverse_transform_point(&capsule.b));
        let signed = |t: f64| {
            let p = p0 + (p1 - p0) * t;
            let q = Vector3::from_fn(|i, _| p[i].abs() - half[i]);
            q.map(|v| v.max(0.0)).norm() + q.max().min(0.0)
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..200 {
            let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
            if signed(m1) <= signed(m2) { hi = m2 } else { lo = m1 }
        }
        let reference = signed(0.5 * (lo + hi)) - capsule.radius;
        assert!((c.distance - reference).abs() <= 1e-12, "distance {} vs search {reference}", c.distance);
        if reference + capsule.radius > 0.0 {
            separated += 1;
            assert!(c.distance <= theirs.dist + 1e-9, "distance {} vs parry {}", c.distance, theirs.dist);
        } else {
            inside += 1;
            assert!(c.distance >= theirs.dist - 1e-9, "depth {} vs EPA {}", c.distance, theirs.dist);
        }
        assert!(((c.point_b - c.point_a).norm() - c.distance.abs()).abs() <= 1e-12, "witnesses the distance apart");
        assert!((c.normal.norm() - 1.0).abs() <= 1e-12);
        // The box's witness is on its surface; the capsule's on its own when they are
        // apart, and in it (the radius along the normal from the deepest axis point) when
        // the axis is in the box.
        let local = pose.inverse_transform_point(&c.point_b).coords;
        let on_face = (0..3).any(|i| (local[i].abs() - half[i]).abs() <= 1e-12);
        assert!(on_face && (0..3).all(|i| local[i].abs() <= half[i] + 1e-12), "box witness {local:?}");
        let ab = capsule.b - capsule.a;
        let t = ((c.point_a - capsule.a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
        let from_axis = (c.point_a - (capsule.a + t * ab)).norm();
        let on_capsule = (from_axis - capsule.radius).abs() <= 1e-9;
        let in_capsule = from_axis <= capsule.radius + 1e-9;
        assert!(if reference + capsule.radius > 0.0 { on_capsule } else { in_capsule }, "capsule witness {from_axis}");
    }
    assert!(separated > 1000 && inside > 300, "{separated} separated and {inside} inside cases");
}
