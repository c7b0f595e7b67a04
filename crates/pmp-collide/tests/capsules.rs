//! Bounding capsules contain every shape of their link, and are tight where the answer is
//! known: a capsule gives itself back, a ball a ball, a long box its long axis.
//!
//! Containment is checked on points of the *URDF* shapes (corners, vertices, surface samples),
//! written here from the URDF definitions, not from the cover the library uses. Tolerance
//! 10⁻¹² m: coordinates are below 1 m and the fit is a few dozen flops per point.

mod common;

use std::f64::consts::PI;

use common::{Draw, Rng, fixture, origin_xml, urdf_pose};
use nalgebra::{Point3, Vector3};
use pmp_chain::Pose;
use pmp_collide::convert::{point_to_parry, pose_to_parry};
use pmp_collide::{BoundingCapsule, CollisionModel, Sphere, bounding_capsule, load_mesh_vertices};
use pmp_urdf::Robot;

const TOL: f64 = 1e-12;

/// Relative tolerance on segment ends when many points lie on the capsule's cylindrical
/// surface (box corners, cylinder rims): each end is t ± √((R − r)² − ρ²), and for such a point
/// the difference of squares is a round-off of ≈ ε R², whose square root is √ε R ≈ 1.5·10⁻⁸ R.
/// The segment may come out that much shorter, never less contained.
const ENDS: f64 = 1e-7;

fn model(links: &str) -> CollisionModel {
    CollisionModel::from_robot(&Robot::from_urdf_str(&format!(r#"<robot name="r">{links}</robot>"#)).unwrap()).unwrap()
}

fn collision(origin: &Pose, xyz: &Vector3<f64>, rpy: &[f64; 3], geometry: &str) -> (String, Pose) {
    (format!("<collision>{}<geometry>{geometry}</geometry></collision>", origin_xml(xyz, rpy)), *origin)
}

fn assert_contains(capsule: &BoundingCapsule, points: &[Point3<f64>], what: &str) {
    for p in points {
        let d = capsule.signed_distance(p);
        assert!(d <= TOL, "{what}: {p} is {d:e} m outside {capsule:?}");
    }
}

/// Points of a URDF primitive's surface (or its corners and vertices), in its geometry frame.
fn surface_points(kind: &str, a: f64, b: f64, c: f64, rng: &mut Rng) -> Vec<Point3<f64>> {
    let on_sphere = |rng: &mut Rng| loop {
        let v = rng.vector(1.0);
        if v.norm() > 1e-3 && v.norm() <= 1.0 {
            return v.normalize();
        }
    };
    match kind {
        // Full sizes a, b, c: the 8 corners.
        "box" => {
            (0..8).map(|i| Point3::new(0.5 * a * sign(i & 1), 0.5 * b * sign(i & 2), 0.5 * c * sign(i & 4))).collect()
        }
        // Radius a.
        "sphere" => (0..500).map(|_| Point3::from(a * on_sphere(rng))).collect(),
        // Radius a, length b along z: sphere points pushed to either end.
        "capsule" => (0..500)
            .map(|_| {
                let v = a * on_sphere(rng);
                Point3::from(v + Vector3::z() * 0.5 * b * v.z.signum())
            })
            .collect(),
        // Radius a, length b along z: both rims densely, the side, the caps.
        "cylinder" => {
            let mut points = Vec::new();
            for k in 0..720 {
                let (s, co) = (2.0 * PI * k as f64 / 720.0).sin_cos();
                points.push(Point3::new(a * co, a * s, 0.5 * b));
                points.push(Point3::new(a * co, a * s, -0.5 * b));
                points.push(Point3::new(a * co, a * s, rng.uniform(-0.5, 0.5) * b));
                let r = a * rng.uniform(0.0, 1.0).sqrt();
                points.push(Point3::new(r * co, r * s, 0.5 * b * sign(k & 1)));
            }
            points
        }
        _ => unreachable!(),
    }
}

fn sign(bit: usize) -> f64 {
    if bit == 0 { -1.0 } else { 1.0 }
}

#[test]
fn a_capsule_gives_itself_back() {
    let mut rng = Rng::new(1);
    for _ in 0..50 {
        let (xyz, rpy) = (rng.vector(0.5), rng.rpy());
        let (radius, length) = (rng.uniform(0.01, 0.2), rng.uniform(0.0, 0.8));
        let origin = urdf_pose(xyz, rpy);
        let (c, _) = collision(&origin, &xyz, &rpy, &format!(r#"<capsule radius="{radius}" length="{length}"/>"#));
        let capsule = model(&format!(r#"<link name="l">{c}</link>"#)).links()[0].bounding_capsule(0.0).unwrap();
        let (top, bottom) =
            (origin * Point3::new(0.0, 0.0, 0.5 * length), origin * Point3::new(0.0, 0.0, -0.5 * length));
        let ends = ((capsule.a - bottom).norm() + (capsule.b - top).norm())
            .min((capsule.a - top).norm() + (capsule.b - bottom).norm());
        assert!(ends < 1e-9, "ends off by {ends:e}: {capsule:?}");
        assert!((capsule.radius - radius).abs() < 1e-9, "{} vs {radius}", capsule.radius);
    }
}

#[test]
fn a_ball_gives_a_ball() {
    let capsule = model(r#"<link name="l"><collision><origin xyz="0.1 -0.2 0.3"/><geometry><sphere radius="0.07"/></geometry></collision></link>"#)
        .links()[0]
        .bounding_capsule(0.0)
        .unwrap();
    assert!(capsule.length() < 1e-15 && (capsule.a - Point3::new(0.1, -0.2, 0.3)).norm() < 1e-15);
    assert!((capsule.radius - 0.07).abs() < 1e-15);
}

/// A 0.6 × 0.2 × 0.1 box: the capsule on its long axis, from face centre to face centre, with
/// the radius of its cross-section's half diagonal. Any cube: no larger than its circumscribed
/// ball.
#[test]
fn boxes_get_their_long_axis_and_cubes_no_more_than_their_ball() {
    let mut rng = Rng::new(2);
    for _ in 0..20 {
        let (xyz, rpy) = (rng.vector(0.5), rng.rpy());
        let origin = urdf_pose(xyz, rpy);
        let (c, _) = collision(&origin, &xyz, &rpy, r#"<box size="0.6 0.2 0.1"/>"#);
        let capsule = model(&format!(r#"<link name="l">{c}</link>"#)).links()[0].bounding_capsule(0.0).unwrap();
        let corners: Vec<_> = surface_points("box", 0.6, 0.2, 0.1, &mut rng).iter().map(|p| origin * p).collect();
        assert_contains(&capsule, &corners, "box");
        assert!((capsule.radius - 0.5 * (0.2f64.powi(2) + 0.1f64.powi(2)).sqrt()).abs() < 1e-12, "{capsule:?}");
        let axis = origin * Point3::new(0.3, 0.0, 0.0) - origin * Point3::new(-0.3, 0.0, 0.0);
        // The ends: see `ENDS`.
        assert!(((capsule.b - capsule.a).abs() - axis.abs()).norm() < ENDS * 0.6, "{capsule:?}");

        let side = rng.uniform(0.05, 0.5);
        let (c, _) = collision(&origin, &xyz, &rpy, &format!(r#"<box size="{side} {side} {side}"/>"#));
        let capsule = model(&format!(r#"<link name="l">{c}</link>"#)).links()[0].bounding_capsule(0.0).unwrap();
        let corners: Vec<_> = surface_points("box", side, side, side, &mut rng).iter().map(|p| origin * p).collect();
        assert_contains(&capsule, &corners, "cube");
        let ball = 4.0 / 3.0 * PI * (0.5 * 3f64.sqrt() * side).powi(3);
        assert!(capsule.volume() <= ball * (1.0 + 1e-12), "{} > {ball}", capsule.volume());
    }
}

/// A cylinder's capsule lies on its axis, from cap to cap, with the rim's radius enlarged by
/// at most the circumscribed-polygon factor 1/cos(π/32) ≈ 1.0048.
#[test]
fn a_cylinder_is_contained_on_its_axis() {
    let mut rng = Rng::new(3);
    for _ in 0..20 {
        let (xyz, rpy) = (rng.vector(0.5), rng.rpy());
        let (radius, length) = (rng.uniform(0.02, 0.1), rng.uniform(0.3, 0.8));
        let origin = urdf_pose(xyz, rpy);
        let (c, _) = collision(&origin, &xyz, &rpy, &format!(r#"<cylinder radius="{radius}" length="{length}"/>"#));
        let capsule = model(&format!(r#"<link name="l">{c}</link>"#)).links()[0].bounding_capsule(0.0).unwrap();
        let points: Vec<_> =
            surface_points("cylinder", radius, length, 0.0, &mut rng).iter().map(|p| origin * p).collect();
        assert_contains(&capsule, &points, "cylinder");
        assert!(capsule.radius >= radius && capsule.radius <= radius / (PI / 32.0).cos() + 1e-12, "{capsule:?}");
        assert!((capsule.length() - length).abs() < ENDS * length, "{capsule:?}");
    }
}

/// Every link of the Panda gripper fixture: each mesh vertex, as read from the file and placed
/// by its `<origin>`, lies in the link's capsule.
#[test]
fn mesh_links_are_contained() {
    let robot = Robot::from_file(fixture("gripper.urdf")).unwrap();
    let model = CollisionModel::from_robot(&robot).unwrap();
    for link in model.links() {
        let Some(capsule) = link.bounding_capsule(0.03) else { continue };
        let mut hull_volume = 0.0;
        for shape in link.shapes() {
            let pmp_urdf::Geometry::Mesh { resolved: Some(path), .. } = shape.geometry() else { unreachable!() };
            let vertices: Vec<_> =
                load_mesh_vertices(path).unwrap().vertices.iter().map(|v| shape.origin() * v).collect();
            assert_contains(&capsule, &vertices, link.name());
            hull_volume += shape.shape().mass_properties(1.0).mass();
        }
        let ratio = if link.shapes().is_empty() { f64::NAN } else { capsule.volume() / hull_volume };
        println!(
            "{}: capsule radius {:.4} m, length {:.4} m, volume {:.2e} m³ = {ratio:.2} × the hull's",
            link.name(),
            capsule.radius,
            capsule.length(),
            capsule.volume(),
        );
        // Not a law: a guard against a regression of the fit (the values were 1.55 to 2.37).
        assert!(link.shapes().is_empty() || ratio <= 2.6, "{}: the capsule is {ratio:.2} × the hull", link.name());
    }
}

/// A link with a mesh and a few primitives at random origins.
#[test]
fn mixed_links_are_contained() {
    let mut rng = Rng::new(4);
    let finger = fixture("panda/finger.stl");
    for _ in 0..10 {
        let mut xml = String::new();
        let mut points = Vec::new();
        for (kind, a, b, c) in [
            ("box", 0.1, 0.05, 0.2),
            ("sphere", 0.04, 0.0, 0.0),
            ("capsule", 0.03, 0.2, 0.0),
            ("cylinder", 0.05, 0.1, 0.0),
        ] {
            let (xyz, rpy) = (rng.vector(0.3), rng.rpy());
            let origin = urdf_pose(xyz, rpy);
            let geometry = match kind {
                "box" => format!(r#"<box size="{a} {b} {c}"/>"#),
                "sphere" => format!(r#"<sphere radius="{a}"/>"#),
                _ => format!(r#"<{kind} radius="{a}" length="{b}"/>"#),
            };
            xml += &collision(&origin, &xyz, &rpy, &geometry).0;
            points.extend(surface_points(kind, a, b, c, &mut rng).iter().map(|p| origin * p));
        }
        let (xyz, rpy) = (rng.vector(0.3), rng.rpy());
        let origin = urdf_pose(xyz, rpy);
        xml += &collision(&origin, &xyz, &rpy, &format!(r#"<mesh filename="{}" scale="2 2 2"/>"#, finger.display())).0;
        points.extend(
            load_mesh_vertices(&finger).unwrap().vertices.iter().map(|v| origin * Point3::from(2.0 * v.coords)),
        );
        let capsule = model(&format!(r#"<link name="l">{xml}</link>"#)).links()[0].bounding_capsule(0.0).unwrap();
        assert_contains(&capsule, &points, "mixed link");
    }
}

#[test]
fn links_without_geometry_span_their_joints() {
    let robot = Robot::from_file(fixture("gripper.urdf")).unwrap();
    let model = CollisionModel::from_robot(&robot).unwrap();
    // link8: one child joint, 0.107 m up.
    let capsule = model.link_by_name("link8").unwrap().bounding_capsule(0.04).unwrap();
    let ends = [capsule.a, capsule.b];
    assert!(ends.contains(&Point3::origin()) && ends.contains(&Point3::new(0.0, 0.0, 0.107)), "{capsule:?}");
    assert_eq!(capsule.radius, 0.04);
    // tcp: a leaf without geometry.
    assert!(model.link_by_name("tcp").unwrap().bounding_capsule(0.04).is_none());
    assert!(model.link_by_name("link8").unwrap().bounding_capsule(f64::NAN).is_none());
    assert_eq!(model.bounding_capsules(0.04).iter().filter(|c| c.is_none()).count(), 1);

    // A branching link without geometry: its origin and both children, each within the radius.
    let urdf = r#"<robot name="y"><link name="torso"/><link name="left"/><link name="right"/>
        <joint name="l" type="fixed"><origin xyz="0 0.2 0.4"/><parent link="torso"/><child link="left"/></joint>
        <joint name="r" type="fixed"><origin xyz="0 -0.2 0.4"/><parent link="torso"/><child link="right"/></joint></robot>"#;
    let model = CollisionModel::from_robot(&Robot::from_urdf_str(urdf).unwrap()).unwrap();
    let torso = model.link_by_name("torso").unwrap();
    assert_eq!(torso.child_joint_origins().len(), 2);
    let capsule = torso.bounding_capsule(0.05).unwrap();
    for p in [Point3::origin(), Point3::new(0.0, 0.2, 0.4), Point3::new(0.0, -0.2, 0.4)] {
        assert!(capsule.signed_distance(&p) <= -0.05 + TOL, "{p}: {capsule:?}");
    }
}

/// Random sets of balls: each lies inside, and the radius is as small as the axis allows (some
/// ball touches the surface).
#[test]
fn random_balls_are_contained_and_touch() {
    let mut rng = Rng::new(5);
    for n in 1..200 {
        let count = 1 + n % 30;
        let spheres: Vec<Sphere> =
            (0..count).map(|_| Sphere { center: rng.point(0.5), radius: rng.uniform(0.0, 0.1) }).collect();
        let capsule = bounding_capsule(&spheres).unwrap();
        let gaps: Vec<f64> = spheres.iter().map(|s| capsule.signed_distance(&s.center) + s.radius).collect();
        let worst = gaps.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert!(worst <= TOL, "{count} balls: one sticks out by {worst:e}");
        assert!(worst >= -TOL, "{count} balls: none touches ({worst:e})");
    }
    assert!(bounding_capsule(&[]).is_none());
    assert!(bounding_capsule(&[Sphere { center: Point3::new(f64::NAN, 0.0, 0.0), radius: 0.1 }]).is_none());
}

/// The parry capsule is the same capsule.
#[test]
fn the_parry_capsule_agrees_with_the_closed_form() {
    let mut rng = Rng::new(6);
    let capsule = BoundingCapsule { a: Point3::new(0.1, 0.2, -0.1), b: Point3::new(-0.2, 0.3, 0.4), radius: 0.07 };
    let shape = capsule.shape();
    let identity = pose_to_parry(&Pose::identity());
    for _ in 0..1000 {
        let p = rng.point(0.6);
        let parry = shape.distance_to_point(&identity, point_to_parry(&p), true);
        assert!((parry - capsule.signed_distance(&p).max(0.0)).abs() < TOL, "{p}");
    }
}

/// parry's GJK between two capsules: it converges only linearly on rounded shapes and returns
/// when its bound stalls, far from its nominal √(10 ε). Worst seen over these 2000 pairs:
/// 1.7·10⁻⁴ relative (11 µm at 6.5 cm), printed by the test.
const GJK_ROUNDED: f64 = 1e-3;

/// Distance between segments [a, b] and [c, d] by nested minimisation, independent of parry:
/// the distance from a point moving along one segment to the other segment is convex in its
/// parameter, so a ternary search converges to it (200 steps: (2/3)²⁰⁰, to round-off).
fn segment_distance(a: &Point3<f64>, b: &Point3<f64>, c: &Point3<f64>, d: &Point3<f64>) -> f64 {
    let to_cd = |p: Point3<f64>| {
        let cd = d - c;
        let t = if cd.norm_squared() > 0.0 { ((p - c).dot(&cd) / cd.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
        (p - (c + t * cd)).norm()
    };
    let at = |s: f64| to_cd(a + s * (b - a));
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..200 {
        let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if at(m1) < at(m2) { hi = m2 } else { lo = m1 }
    }
    at(0.5 * (lo + hi)).min(at(0.0)).min(at(1.0))
}

/// Capsule–capsule distances (segment–segment closed form) agree with an independent
/// minimisation to 10⁻¹², and with parry's GJK on the same capsules to [`GJK_ROUNDED`].
#[test]
fn capsule_distances_match_an_independent_minimisation_and_gjk() {
    let mut rng = Rng::new(7);
    let identity = pose_to_parry(&Pose::identity());
    let (mut separated, mut worst_gjk) = (0, 0.0f64);
    for _ in 0..2000 {
        let capsule =
            |rng: &mut Rng| BoundingCapsule { a: rng.point(0.5), b: rng.point(0.5), radius: rng.uniform(0.0, 0.1) };
        let (c1, c2) = (capsule(&mut rng), capsule(&mut rng));
        let ours = c1.distance_to(&c2);
        let independent = segment_distance(&c1.a, &c1.b, &c2.a, &c2.b) - c1.radius - c2.radius;
        assert!((ours - independent).abs() < 1e-12, "{c1:?} {c2:?}: {ours} vs {independent}");
        let gjk = pmp_collide::parry3d_f64::query::distance(&identity, &*c1.shape(), &identity, &*c2.shape())
            .unwrap()
            .distance;
        if ours > 0.0 {
            worst_gjk = worst_gjk.max((ours - gjk).abs() / ours);
            assert!((ours - gjk).abs() <= GJK_ROUNDED * ours + 1e-12, "{c1:?} {c2:?}: {ours} vs GJK {gjk}");
            separated += 1;
        } else {
            assert_eq!(gjk, 0.0, "{c1:?} {c2:?}: overlapping ({ours}) but GJK says {gjk}");
        }
    }
    println!("{separated} separated pairs; GJK's worst relative error {worst_gjk:.1e}");
    assert!(separated > 500, "{separated} separated pairs");
    // Parallel, 0.3 m apart, radii 0.05 and 0.1: 0.15 m. Crossing at right angles: −(r₁ + r₂).
    let c = |a: [f64; 3], b: [f64; 3], radius| BoundingCapsule { a: a.into(), b: b.into(), radius };
    let d = c([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.05).distance_to(&c([0.0, 0.3, 0.0], [1.0, 0.3, 0.0], 0.1));
    assert!((d - 0.15).abs() < 1e-15, "{d}");
    let d = c([-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.05).distance_to(&c([0.0, -1.0, 0.0], [0.0, 1.0, 0.0], 0.1));
    assert!((d + 0.15).abs() < 1e-15, "{d}");
    // Moving both by one pose changes nothing.
    let pose = urdf_pose(Vector3::new(0.3, -0.2, 1.0), [0.4, -1.1, 2.0]);
    let (c1, c2) = (c([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.05), c([0.0, 0.3, 0.2], [1.0, 0.7, 0.0], 0.1));
    assert!((c1.transformed(&pose).distance_to(&c2.transformed(&pose)) - c1.distance_to(&c2)).abs() < 1e-14);
}
