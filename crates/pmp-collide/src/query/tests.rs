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

/// A cylinder met on its side, in closed form: random pairs of a cylinder and a cylinder,
/// a capsule or a ball (parts), and of a cylinder and a box obstacle. Whenever `contact` /
/// `contact_obstacle` must take the barrel's closed form (apart, the axis witness strictly
/// between the ends), its answer is checked on its own: each witness lies on its shape's
/// surface (a cylinder's on its side), the distance apart. The barrel capsule contains the
/// cylinder, so its distance is a lower bound of theirs; witnesses on the shapes at that
/// distance make it exact. For a capsule or a ball it is also checked against an
/// independent distance (a ternary search along the axis of the exact point–cylinder
/// distance) to 1e-12 m, and for every shape it is never farther than parry's GJK on the
/// shapes. Every other pair (rims, caps, penetrations) must get the answer of the GJK path,
/// bit for bit.
#[test]
fn cylinders_met_on_their_side_in_closed_form() {
    use parry3d_f64::shape::SharedShape;
    let frame = pmp_chain::Model::paper_arm().frame_id("hand_tip").unwrap();
    let mut state = 11u64;
    let mut uniform = move |lo: f64, hi: f64| {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
    };
    let pose = |uniform: &mut dyn FnMut(f64, f64) -> f64, spread: f64| {
        let axis = Vector3::new(uniform(-3.0, 3.0), uniform(-3.0, 3.0), uniform(-3.0, 3.0));
        let at = Translation3::new(uniform(-spread, spread), uniform(-spread, spread), uniform(-spread, spread));
        Pose::from_parts(at, nalgebra::Rotation3::from_scaled_axis(axis))
    };
    // On a shape's surface: a cylinder's side (radius r, |y| ≤ h in its frame), a ball's
    // or a capsule's surface, a box's faces.
    let on_shape = |shape: &SharedShape, at: &Pose, w: &Point3<f64>| -> bool {
        let l = at.inverse_transform_point(w);
        if let Some(c) = shape.as_cylinder() {
            ((l.x * l.x + l.z * l.z).sqrt() - c.radius).abs() <= 1e-12 && l.y.abs() <= c.half_height + 1e-12
        } else if let Some(b) = shape.as_ball() {
            (l.coords.norm() - b.radius).abs() <= 1e-12
        } else if let Some(c) = shape.as_capsule() {
            let (a, b) = (point_from_parry(c.segment.a), point_from_parry(c.segment.b));
            let t = ((l - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
            ((l - (a + t * (b - a))).norm() - c.radius).abs() <= 1e-12
        } else if let Some(q) = shape.as_cuboid() {
            let h = q.half_extents;
            let h = [h.x, h.y, h.z];
            (0..3).any(|i| (l[i].abs() - h[i]).abs() <= 1e-12) && (0..3).all(|i| l[i].abs() <= h[i] + 1e-12)
        } else {
            unreachable!("the test's shapes")
        }
    };
    let (mut closed, mut other) = (0, 0);
    for case in 0..2000 {
        let cylinder = SharedShape::cylinder(uniform(0.02, 0.2), uniform(0.01, 0.08));
        let b_shape = match case % 5 {
            0 | 1 => SharedShape::cylinder(uniform(0.02, 0.2), uniform(0.01, 0.08)),
            2 => SharedShape::capsule_y(uniform(0.02, 0.2), uniform(0.01, 0.08)),
            3 => SharedShape::ball(uniform(0.01, 0.08)),
            _ => SharedShape::cuboid(uniform(0.02, 0.1), uniform(0.02, 0.1), uniform(0.02, 0.1)),
        };
        let a = Part::new(frame, "a", Pose::identity(), cylinder.clone());
        let b = Part::new(frame, "b", Pose::identity(), b_shape.clone());
        let (pose_a, pose_b) = (pose(&mut uniform, 0.0), pose(&mut uniform, 0.4));
        let horizon = 10.0;
        let barrel = a.barrel.as_ref().unwrap().transformed(&pose_a);
        // What the closed form gives, and whether the queries must take it.
        let (ours, closed_form, taken) = if case % 5 < 4 {
            let sb = b.closed_capsule().unwrap().transformed(&pose_b);
            let c = contact_capsule_capsule(&barrel, &sb);
            let taken = c.as_ref().is_some_and(|c| {
                a.on_side(&barrel, &(c.point_a - barrel.radius * c.normal), c.distance)
                    && b.on_side(&sb, &(c.point_b + sb.radius * c.normal), c.distance)
            });
            (contact(&a, &pose_a, &b, &pose_b, horizon, Narrow::new(0).pair(0)), c, taken)
        } else {
            let half = b_shape.as_cuboid().unwrap().half_extents;
            let half = Vector3::new(half.x, half.y, half.z);
            let mut world = crate::World::new();
            world.add(crate::Obstacle::cuboid("box", 2.0 * half, pose_b).unwrap()).unwrap();
            let placed = PlacedObstacle::new(&world.obstacles()[0], 0.0);
            let c = contact_capsule_box(&barrel, &pose_b, &half);
            let taken =
                c.as_ref().is_some_and(|c| a.on_side(&barrel, &(c.point_a - barrel.radius * c.normal), c.distance));
            (contact_obstacle(&a, &pose_a, &placed, horizon, Narrow::new(0).pair(0)), c, taken)
        };
        let ours = ours.expect("every pair is within the horizon");
        let (pa, pb) = (pose_to_parry(&pose_a), pose_to_parry(&pose_b));
        let theirs = if case % 5 == 4 {
            parry::contact(&pb, &*b_shape, &pa, &*cylinder, horizon).unwrap().unwrap().dist
        } else {
            parry::contact(&pa, &*cylinder, &pb, &*b_shape, horizon).unwrap().unwrap().dist
        };
        // Independent, for a capsule or a ball: its axis's distance to the cylinder (point
        // to cylinder in closed form, convex along the axis: a ternary search), less its
        // radius.
        let round = b_shape
            .as_capsule()
            .map(|c| (c.radius, c.segment))
            .or(b_shape.as_ball().map(|b| (b.radius, parry3d_f64::shape::Segment::new(Vector::ZERO, Vector::ZERO))));
        let reference = round.map(|(radius, axis)| {
            let cyl = cylinder.as_cylinder().unwrap();
            let (e0, e1) = (point_from_parry(axis.a), point_from_parry(axis.b));
            let to_cylinder = |t: f64| {
                let l = pose_a.inverse_transform_point(&(pose_b * (e0 + (e1 - e0) * t)));
                let radial = (l.x * l.x + l.z * l.z).sqrt() - cyl.radius;
                let axial = l.y.abs() - cyl.half_height;
                Vector3::new(radial.max(0.0), axial.max(0.0), 0.0).norm() + radial.max(axial).min(0.0)
            };
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..200 {
                let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
                if to_cylinder(m1) <= to_cylinder(m2) { hi = m2 } else { lo = m1 }
            }
            to_cylinder(0.5 * (lo + hi)) - radius
        });
        if taken {
            closed += 1;
            let c = closed_form.unwrap();
            assert_eq!((ours.point_a, ours.point_b, ours.distance), (c.point_a, c.point_b, c.distance), "case {case}");
            assert!(on_shape(&cylinder, &pose_a, &ours.point_a), "case {case}: cylinder witness");
            assert!(on_shape(&b_shape, &pose_b, &ours.point_b), "case {case}: the other witness");
            assert!(((ours.point_b - ours.point_a).norm() - ours.distance).abs() <= 1e-12, "case {case}");
            assert!(ours.distance <= theirs + 1e-12, "case {case}: {} farther than GJK's {theirs}", ours.distance);
            if let Some(reference) = reference {
                assert!((ours.distance - reference).abs() <= 1e-12, "case {case}: {} vs {reference}", ours.distance);
            }
        } else {
            other += 1;
            let mut gjk = a.clone();
            gjk.barrel = None;
            let path = if case % 5 < 4 {
                contact(&gjk, &pose_a, &b, &pose_b, horizon, Narrow::new(0).pair(0))
            } else {
                let half = b_shape.as_cuboid().unwrap().half_extents;
                let mut world = crate::World::new();
                let size = 2.0 * Vector3::new(half.x, half.y, half.z);
                world.add(crate::Obstacle::cuboid("box", size, pose_b).unwrap()).unwrap();
                let placed = PlacedObstacle::new(&world.obstacles()[0], 0.0);
                contact_obstacle(&gjk, &pose_a, &placed, horizon, Narrow::new(0).pair(0))
            };
            let path = path.unwrap();
            assert_eq!((ours.point_a, ours.distance), (path.point_a, path.distance), "case {case}: GJK's answer");
        }
    }
    assert!(closed > 250 && other > 250, "{closed} in closed form, {other} by GJK");
}
