//! The obstacle field against independent computations: the barrier against its potential,
//! the torques against finite differences of the total potential, the stiffness product
//! against the dense stiffness, the broad phase against every pair, witness points against
//! brute force on hulls, and obstacle motions against their closed forms.

mod common;

use std::sync::{Arc, Mutex};

use common::{Draw, PANDA_MESHES, Rng, fixture, point_triangle_distance};
use nalgebra::{DMatrix, Matrix6xX, Point3, Translation3, Vector3};
use pmp_chain::{Data, Model, Pose};
use pmp_collide::parry3d_f64::query::PointQuery;
use pmp_collide::{
    Barrier, CollideError, CollisionModel, Motion, Obstacle, ObstacleField, ObstacleMotion, World, mesh_hull,
};
use pmp_field::{Clock, Field, FieldWork, State};
use pmp_urdf::Robot;

fn paper_arm() -> Robot {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/paper_arm.urdf");
    let robot = Robot::from_file(path).unwrap();
    robot.chain(robot.root(), "hand_tip").unwrap()
}

/// The paper arm at a bent posture, a ball beside its forearm, and a floor below it.
fn scene(capsules: bool) -> (Robot, ObstacleField, Vec<f64>) {
    let robot = paper_arm();
    let collision = CollisionModel::from_robot(&robot).unwrap();
    let q = vec![0.3, 0.7, -0.2, 1.1, 0.2, -0.3, 0.4];
    let mut data = Data::new(robot.model());
    data.update(robot.model(), &q).unwrap();
    // 8 cm from the forearm's axis at its middle: inside the 10 cm influence, outside the
    // 4 cm radius.
    let forearm = robot.model().frame_id("forearm").unwrap();
    let mid = data.frame_point(forearm, &Point3::new(0.0, 0.0, 0.25));
    let side = data.frame_pose(forearm).rotation * Vector3::x();
    let mut world = World::new();
    world.add(Obstacle::ball("ball", 0.05, mid + side * 0.13).unwrap()).unwrap();
    let barrier = Barrier::new(0.1, 0.5).unwrap();
    // A floor 6 cm below the arm's lowest shape: measured against a floor far below.
    let mut deep = World::new();
    deep.add(Obstacle::half_space("deep", Vector3::z(), -10.0).unwrap()).unwrap();
    let probe = if capsules { ObstacleField::capsules } else { ObstacleField::new };
    let s = State { model: robot.model(), data: &data, q: &q };
    let lowest = -10.0 + probe(&collision, Arc::new(deep), barrier).clearance(&s, 0.0).unwrap().distance;
    world.add(Obstacle::half_space("floor", Vector3::z(), lowest - 0.06).unwrap()).unwrap();
    let world = Arc::new(world);
    let field = probe(&collision, world, barrier);
    (robot, field, q)
}

fn state<'a>(model: &'a Model, data: &'a mut Data, q: &'a [f64]) -> State<'a> {
    data.update(model, q).unwrap();
    State { model, data, q }
}

/// Σ U(dᵢ) over the pairs within d₀: the potential whose negative gradient the field is.
fn potential(field: &ObstacleField, model: &Model, q: &[f64]) -> f64 {
    let mut data = Data::new(model);
    let s = state(model, &mut data, q);
    let mut u = 0.0;
    field.for_each_proximity(&s, 0.0, field.barrier().influence(), |p| u += field.barrier().potential(p.distance));
    u
}

#[test]
fn the_barrier_is_c1_at_the_influence_and_minus_the_slope_of_its_potential() {
    let b = Barrier::new(0.1, 2.0).unwrap();
    assert_eq!(b.force(0.1), (0.0, 0.0));
    assert_eq!(b.force(0.3), (0.0, 0.0));
    assert_eq!(b.potential(0.1), 0.0);
    // Just inside d₀ the force and its slope vanish quadratically and linearly: f ≈ k (ε/d₀)².
    let (f, kappa) = b.force(0.1 - 1e-6);
    assert!(f < 2.0 * 2e-10 && kappa < 2.0 * 2.0 * 1e-5 / 0.01 * 1.001, "f {f}, κ {kappa}");
    let mut d: f64 = 0.0999;
    let (k, d0) = (2.0, 0.1);
    while d > 2e-4 {
        let h = 1e-5 * d;
        let fd_force = -(b.potential(d + h) - b.potential(d - h)) / (2.0 * h);
        let fd_kappa = -(b.force(d + h).0 - b.force(d - h).0) / (2.0 * h);
        let (f, kappa) = b.force(d);
        // Central differences: truncation h²/6·|U‴| = h²/6·|f″| for the force and h²/6·|f‴|
        // for κ, with f = k (d₀²/d² − 2d₀/d + 1); round-off: U is a sum of terms up to
        // T = k (d₀²/d + 2 d₀ |ln(d₀/d)| + d₀ + d) that cancel near d₀, so its differences carry
        // ≈ 4εT/(2h), and f's ≈ 4εk(d₀/d)²/(2h).
        let eps = f64::EPSILON;
        let terms = k * (d0 * d0 / d + 2.0 * d0 * (d0 / d).ln().abs() + d0 + d);
        let f2 = k * (6.0 * d0 * d0 / d.powi(4) + 4.0 * d0 / d.powi(3));
        let f3 = k * (24.0 * d0 * d0 / d.powi(5) + 12.0 * d0 / d.powi(4));
        let force_tol = h * h / 6.0 * f2 + 2.0 * eps * terms / h;
        let kappa_tol = h * h / 6.0 * f3 + 2.0 * eps * k * (d0 / d).powi(2) / h;
        assert!((fd_force - f).abs() <= force_tol, "d {d}: f {f}, −U′ {fd_force}");
        assert!((fd_kappa - kappa).abs() <= kappa_tol, "d {d}: κ {kappa}, −f′ {fd_kappa}");
        // …and the bounds are tight enough to mean something: far below the values.
        assert!(force_tol < 1e-3 * f && kappa_tol < 1e-3 * kappa, "d {d}");
        d *= 0.9;
    }
    // Unbounded down to the floor, then a finite ceiling: ≈ k·10⁸ at and below 10⁻⁴ d₀.
    assert!(b.force(1e-3).0 > b.force(1e-2).0 * 50.0);
    let ceiling = b.force(1e-5).0;
    assert_eq!(b.force(0.0).0, ceiling);
    assert_eq!(b.force(-0.02).0, ceiling);
    assert!((ceiling / (2.0 * 9999.0_f64.powi(2)) - 1.0).abs() < 1e-12);
    assert!(Barrier::new(0.0, 1.0).is_err() && Barrier::new(0.1, f64::NAN).is_err());
}

#[test]
fn torques_are_minus_the_gradient_of_the_potential() {
    for capsules in [true, false] {
        let (robot, field, q) = scene(capsules);
        let model = robot.model();
        let mut data = Data::new(model);
        let s = state(model, &mut data, &q);
        let mut pairs = 0;
        field.for_each_proximity(&s, 0.0, 0.1, |_| pairs += 1);
        assert!(pairs >= 2, "capsules {capsules}: the test needs close pairs ({pairs})");
        let mut tau = vec![0.0; q.len()];
        field.add_torques(&s, &Clock { t: 0.0, sigma: &[] }, &mut FieldWork::default(), &mut tau).unwrap();
        let h = 1e-6;
        for i in 0..q.len() {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[i] += h;
            qm[i] -= h;
            let fd = -(potential(&field, model, &qp) - potential(&field, model, &qm)) / (2.0 * h);
            // The clearance of convex shapes is C¹ in q (the witness point slides without
            // changing d to first order), so central differences are O(h²): 1e-5 relative to
            // the torque scale leaves room for the barrier's curvature at these clearances.
            let scale = tau.iter().fold(0.0_f64, |m, t| m.max(t.abs()));
            assert!((fd - tau[i]).abs() <= 1e-5 * scale, "capsules {capsules}, joint {i}: τ {}, −∂U/∂q {fd}", tau[i]);
        }
    }
}

#[test]
fn the_stiffness_product_is_the_dense_stiffness_and_it_is_symmetric_psd() {
    let (robot, field, q) = scene(false);
    let model = robot.model();
    let mut data = Data::new(model);
    let s = state(model, &mut data, &q);
    let clock = Clock { t: 0.0, sigma: &[] };
    let n = q.len();
    let mut h = DMatrix::zeros(n, n);
    field.add_stiffness(&s, &clock, &mut FieldWork::default(), &mut Matrix6xX::zeros(n), &mut h);
    assert!(h.norm() > 0.0);
    assert!((&h - h.transpose()).amax() <= 1e-12 * h.amax());
    assert!(h.clone().symmetric_eigen().eigenvalues.min() >= -1e-12 * h.amax());
    let mut rng = Rng::new(3);
    for _ in 0..5 {
        let v: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let mut out = vec![0.0; n];
        assert!(field.stiffness_forms().products());
        field.add_stiffness_product(&s, &clock, &mut FieldWork::default(), &v, &mut out);
        let dense = &h * nalgebra::DVector::from_column_slice(&v);
        for i in 0..n {
            assert!((out[i] - dense[i]).abs() <= 1e-12 * h.amax(), "{i}: {} vs {}", out[i], dense[i]);
        }
    }
}

#[test]
fn the_broad_phase_keeps_every_pair_within_the_horizon() {
    // Random postures and horizons: the pairs found with the broad phase are exactly those
    // whose exact distance (taken over every pair) is below the horizon.
    let (robot, field, _) = scene(false);
    let model = robot.model();
    let mut rng = Rng::new(11);
    let mut data = Data::new(model);
    let mut kept = 0;
    for _ in 0..200 {
        let q: Vec<f64> = (0..7).map(|_| rng.uniform(-1.5, 1.5)).collect();
        let s = state(model, &mut data, &q);
        let horizon = rng.uniform(0.0, 0.3);
        let mut all = Vec::new();
        field.for_each_proximity(&s, 0.0, f64::INFINITY, |p| all.push(p));
        let mut near = Vec::new();
        field.for_each_proximity(&s, 0.0, horizon, |p| near.push(p));
        let expected: Vec<_> = all.iter().filter(|p| p.distance < horizon).collect();
        assert_eq!(near.len(), expected.len(), "horizon {horizon}");
        for (a, b) in near.iter().zip(expected) {
            assert_eq!((a.frame, a.obstacle), (b.frame, b.obstacle));
            assert!((a.distance - b.distance).abs() < 1e-12);
        }
        kept += near.len();
    }
    assert!(kept > 50, "the test saw too few close pairs ({kept})");
}

#[test]
fn witness_points_on_hulls_agree_with_brute_force() {
    // A ball obstacle against a Panda link hull: the clearance is the distance from the ball's
    // centre to the hull minus its radius, and the witness point is the hull's point nearest
    // to the centre, both found here over the hull's triangles without parry.
    let mut rng = Rng::new(5);
    for name in PANDA_MESHES {
        let hull = mesh_hull(&fixture(&format!("panda/{name}.stl")), &Vector3::repeat(1.0)).unwrap();
        let points: Vec<Point3<f64>> = hull.hull.points().iter().map(|v| Point3::new(v.x, v.y, v.z)).collect();
        let urdf = format!(
            r#"<robot name="r"><link name="l"><collision><geometry><mesh filename="{}"/></geometry></collision></link></robot>"#,
            fixture(&format!("panda/{name}.stl")).display()
        );
        let robot = Robot::from_urdf_str(&urdf).unwrap();
        let collision = CollisionModel::from_robot(&robot).unwrap();
        let model = robot.model();
        let mut data = Data::new(model);
        let s = state(model, &mut data, &[]);
        for _ in 0..20 {
            let center = Point3::from(rng.vector(1.0).normalize() * rng.uniform(0.05, 0.4));
            // The brute force below is the distance to the boundary: keep centres outside.
            if hull.hull.contains_local_point(pmp_collide::convert::point_to_parry(&center)) {
                continue;
            }
            let radius = 0.02;
            let mut world = World::new();
            world.add(Obstacle::ball("b", radius, center).unwrap()).unwrap();
            let field = ObstacleField::new(&collision, Arc::new(world), Barrier::new(1.0, 1.0).unwrap());
            let mut found = Vec::new();
            field.for_each_proximity(&s, 0.0, 1.0, |p| found.push(p));
            let [p] = found[..] else { panic!("{name}: {} pairs", found.len()) };
            let (mut best, mut witness) = (f64::INFINITY, Point3::origin());
            for t in &hull.triangles {
                let tri = t.map(|i| points[i as usize]);
                let d = point_triangle_distance(&center, &tri);
                if d < best {
                    best = d;
                    witness = common::closest_point_on_triangle(&center, &tri[0], &tri[1], &tri[2]);
                }
            }
            // GJK stops at a relative tolerance of its own; at Panda scale (10 cm) it agrees
            // with the brute force to well under a micrometre.
            assert!((p.distance - (best - radius)).abs() < 1e-7, "{name}: {} vs {}", p.distance, best - radius);
            assert!((p.point - witness).norm() < 1e-5, "{name}: witness {} vs {}", p.point, witness);
            assert!(
                (p.normal - (center - witness).normalize()).norm() < 1e-4,
                "{name}: normal {} vs {}, distance {} point error {}",
                p.normal,
                (center - witness).normalize(),
                p.distance,
                (p.point - witness).norm()
            );
        }
    }
}

#[derive(Debug)]
struct Tracked(Mutex<Pose>);

impl ObstacleMotion for Tracked {
    fn pose(&self, _: f64) -> Pose {
        *self.0.lock().unwrap()
    }
}

#[test]
fn obstacles_move_as_their_motions_say() {
    let ball = || Obstacle::ball("b", 0.1, Point3::new(1.0, 0.0, 0.0)).unwrap();
    let v = ball().moving(Motion::Velocity { t0: 0.5, velocity: Vector3::new(0.0, 2.0, 0.0) }).unwrap();
    assert_eq!(v.pose_at(0.2).translation.vector, Vector3::new(1.0, 0.0, 0.0));
    assert!((v.pose_at(1.0).translation.vector - Vector3::new(1.0, 1.0, 0.0)).norm() < 1e-15);
    let path = vec![(0.0, Vector3::zeros()), (1.0, Vector3::new(1.0, 0.0, 0.0)), (3.0, Vector3::new(1.0, 2.0, 0.0))];
    let w = ball().moving(Motion::Waypoints(pmp_field::Waypoints::new(path).unwrap())).unwrap();
    assert_eq!(w.pose_at(-1.0).translation.vector, Vector3::zeros());
    assert!((w.pose_at(0.25).translation.vector - Vector3::new(0.25, 0.0, 0.0)).norm() < 1e-15);
    assert!((w.pose_at(2.0).translation.vector - Vector3::new(1.0, 1.0, 0.0)).norm() < 1e-15);
    assert_eq!(w.pose_at(9.0).translation.vector, Vector3::new(1.0, 2.0, 0.0));
    // A sensor-tracked obstacle: the control loop writes, the field reads.
    let tracked = Arc::new(Tracked(Mutex::new(Pose::identity())));
    let c = ball().moving(Motion::Custom(tracked.clone())).unwrap();
    *tracked.0.lock().unwrap() = Translation3::new(0.0, 0.0, 3.0).into();
    assert_eq!(c.pose_at(0.0).translation.vector, Vector3::new(0.0, 0.0, 3.0));
    assert!(c.is_moving() && !ball().is_moving());
}

#[test]
fn bad_obstacles_are_typed_errors() {
    let bad = |r: Result<Obstacle, CollideError>, needle: &str| {
        let e = r.unwrap_err();
        assert!(matches!(e, CollideError::BadObstacle { .. } | CollideError::ObstacleMesh { .. }), "{e:?}");
        assert!(e.to_string().contains(needle), "{e} does not mention {needle}");
    };
    bad(Obstacle::ball("b", f64::NAN, Point3::origin()), "obstacle `b`: the radius");
    bad(Obstacle::ball("b", -1.0, Point3::origin()), "radius");
    bad(Obstacle::ball("b", 1.0, Point3::new(f64::INFINITY, 0.0, 0.0)), "pose");
    bad(Obstacle::cuboid("c", Vector3::new(1.0, 0.0, 1.0), Pose::identity()), "every side");
    bad(Obstacle::cylinder("y", 0.1, f64::INFINITY, Pose::identity()), "length");
    bad(Obstacle::half_space("f", Vector3::zeros(), 0.0), "normal");
    bad(Obstacle::convex_mesh("m", &fixture("nowhere.stl"), Vector3::repeat(1.0), Pose::identity()), "nowhere.stl");
    let ball = Obstacle::ball("b", 0.1, Point3::origin()).unwrap();
    // Waypoint paths are checked when made (pmp_field::Waypoints::new): times must increase.
    assert!(pmp_field::Waypoints::new(vec![(1.0, Vector3::zeros()), (1.0, Vector3::x())]).is_err());
    bad(ball.clone().moving(Motion::Velocity { t0: 0.0, velocity: Vector3::new(f64::NAN, 0.0, 0.0) }), "finite");
    let mut world = World::new();
    world.add(ball.clone()).unwrap();
    assert!(world.add(ball).unwrap_err().to_string().contains("twice"));
    let (_, field, _) = scene(true);
    assert!(field.only_links(&["ghost"]).unwrap_err().to_string().contains("`ghost`"));
}

#[test]
fn a_half_space_is_solid_below_its_plane() {
    // The floor z ≤ 0.2 and a ball link 0.25 m above it at the origin: clearance 0.05.
    let robot = Robot::from_urdf_str(
        r#"<robot name="r"><link name="l"><collision><origin xyz="0 0 0.45"/><geometry><sphere radius="0.2"/></geometry></collision></link></robot>"#,
    )
    .unwrap();
    let collision = CollisionModel::from_robot(&robot).unwrap();
    let mut world = World::new();
    world.add(Obstacle::half_space("floor", Vector3::new(0.0, 0.0, 2.0), 0.2).unwrap()).unwrap();
    let field = ObstacleField::new(&collision, Arc::new(world), Barrier::new(0.1, 1.0).unwrap());
    let model = robot.model();
    let mut data = Data::new(model);
    let s = state(model, &mut data, &[]);
    let c = field.clearance(&s, 0.0).unwrap();
    assert!((c.distance - 0.05).abs() < 1e-12, "{c:?}");
    assert_eq!((c.link.as_str(), c.other.as_str()), ("l", "floor"));
    let mut seen = Vec::new();
    field.for_each_proximity(&s, 0.0, 0.1, |p| seen.push(p));
    assert!((seen[0].normal - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-12, "{:?}", seen[0]);
}

#[test]
fn capsule_and_ball_links_meet_balls_in_closed_form() {
    // A capsule link (radius 3 cm, axis 0.4 m along z, centred 0.3 m up) and a ball link: their
    // clearance to ball obstacles against the segment–point distance written here, at random
    // obstacle centres (penetrating ones included: capsule–ball depth is exact too).
    let robot = Robot::from_urdf_str(
        r#"<robot name="r"><link name="l">
          <collision><origin xyz="0 0 0.3"/><geometry><capsule radius="0.03" length="0.4"/></geometry></collision>
          <collision><origin xyz="0.5 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
        </link></robot>"#,
    )
    .unwrap();
    let collision = CollisionModel::from_robot(&robot).unwrap();
    let model = robot.model();
    let mut data = Data::new(model);
    let s = state(model, &mut data, &[]);
    let mut rng = Rng::new(17);
    for _ in 0..500 {
        let center = Point3::from(rng.vector(0.8));
        let radius = rng.uniform(0.01, 0.1);
        let mut world = World::new();
        world.add(Obstacle::ball("b", radius, center).unwrap()).unwrap();
        let field = ObstacleField::new(&collision, Arc::new(world), Barrier::new(1.0, 1.0).unwrap());
        let mut seen = Vec::new();
        field.for_each_proximity(&s, 0.0, f64::INFINITY, |p| seen.push(p));
        let z = center.z.clamp(0.1, 0.5);
        let capsule = (center - Point3::new(0.0, 0.0, z)).norm() - 0.03 - radius;
        let ball = (center - Point3::new(0.5, 0.0, 0.0)).norm() - 0.05 - radius;
        assert_eq!(seen.len(), 2);
        assert!((seen[0].distance - capsule).abs() < 1e-14 && (seen[1].distance - ball).abs() < 1e-14);
        for p in &seen {
            // The witness point is on the link's surface, the normal points at the obstacle's
            // centre, and the obstacle's surface lies `distance` further along it.
            assert!((p.point + p.normal * (p.distance + radius) - center).norm() < 1e-12);
        }
    }
}

#[test]
fn warm_started_queries_give_the_cold_answers() {
    // The Panda's hulls among balls and boxes placed 5–20 cm from its link origins (dozens of
    // pairs within d₀, some penetrating), along a path that sways 5 mrad a joint per
    // evaluation, as a gesture does: one workspace carried along the path (each pair's GJK
    // and hull climbs start where they last ended, EPA reuses its buffers) against a fresh
    // workspace at every posture (every query cold). Both are exact to GJK's tolerance, so
    // they differ only there.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/panda/panda.urdf");
    let robot = Robot::from_file(path).unwrap().chain("panda_link0", "panda_hand").unwrap();
    let collision = CollisionModel::from_robot(&robot).unwrap();
    let model = robot.model();
    let q0 = model.mid_configuration();
    let mut data = Data::new(model);
    data.update(model, &q0).unwrap();
    let mut rng = Rng::new(17);
    let mut world = World::new();
    for (i, link) in ["panda_link3", "panda_link4", "panda_link5", "panda_link6", "panda_link7", "panda_hand"]
        .iter()
        .cycle()
        .take(12)
        .enumerate()
    {
        let at =
            data.frame_position(model.frame_id(link).unwrap()) + rng.vector(1.0).normalize() * rng.uniform(0.05, 0.2);
        let obstacle = if i % 2 == 0 {
            Obstacle::ball(&format!("ball{i}"), rng.uniform(0.02, 0.05), at)
        } else {
            let size = Vector3::new(rng.uniform(0.03, 0.1), rng.uniform(0.03, 0.1), rng.uniform(0.03, 0.1));
            Obstacle::cuboid(&format!("box{i}"), size, {
                let [r, p, y] = rng.rpy();
                Pose::from_parts(Translation3::from(at.coords), nalgebra::Rotation3::from_euler_angles(r, p, y))
            })
        };
        world.add(obstacle.unwrap()).unwrap();
    }
    let field = ObstacleField::new(&collision, Arc::new(world), Barrier::new(0.1, 1.0).unwrap());
    let clock = Clock { t: 0.0, sigma: &[] };
    let mut warm = field.make_work(model);
    let (mut pairs, mut penetrating, mut worst) = (0, 0, 0.0f64);
    for q in pmp_testkit::sway(&q0, 40, 0.005) {
        let s = state(model, &mut data, &q);
        field.for_each_proximity(&s, 0.0, 0.1, |p| {
            pairs += 1;
            penetrating += usize::from(p.distance < 0.0);
        });
        let (mut tau_warm, mut tau_cold) = (vec![0.0; 7], vec![0.0; 7]);
        field.add_torques(&s, &clock, &mut warm, &mut tau_warm).unwrap();
        field.add_torques(&s, &clock, &mut field.make_work(model), &mut tau_cold).unwrap();
        let norm = tau_cold.iter().map(|t| t * t).sum::<f64>().sqrt();
        let gap = tau_warm.iter().zip(&tau_cold).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
        worst = worst.max(gap / norm);
    }
    assert!(pairs >= 40 * 20 && penetrating >= 40, "{pairs} pairs within d₀, {penetrating} penetrating");
    assert!(worst <= 1e-6, "warm and cold torques differ by {worst:e} of their norm");
}

#[test]
fn shapes_put_down_are_skipped_until_taken_up_and_reset_carries_them_all() {
    // The forearm's shapes against the ball and the floor, put down (a tool let go of), taken up
    // again, and carried again by `reset` (a gesture run again from its start).
    let (robot, mut field, q) = scene(false);
    let (model, mut data) = (robot.model(), Data::new(robot.model()));
    let s = state(model, &mut data, &q);
    let forearm = model.frame_id("forearm").unwrap();
    let near = |field: &ObstacleField| {
        let mut frames = Vec::new();
        field.for_each_proximity(&s, 0.0, 0.1, |p| frames.push(p.frame));
        frames
    };
    let all = near(&field);
    assert!(all.contains(&forearm), "the scene's ball is within d₀ of the forearm: {all:?}");
    let torques = |field: &ObstacleField| {
        let mut work = field.make_work(model);
        let mut tau = vec![0.0; model.dof()];
        field.add_torques(&s, &Clock { t: 0.0, sigma: &[] }, &mut work, &mut tau).unwrap();
        tau
    };
    let with = torques(&field);
    assert!(Field::carry(&mut field, forearm, false), "the forearm has shapes: a change");
    assert!(!Field::carry(&mut field, forearm, false), "already put down: no change");
    let without: Vec<_> = all.iter().copied().filter(|f| *f != forearm).collect();
    assert_eq!(near(&field), without);
    assert_ne!(torques(&field), with, "the forearm's push is gone");
    // A frame without shapes changes nothing.
    assert!(!Field::carry(&mut field, model.frame_id("hand_tip").unwrap(), false));
    field.reset();
    assert_eq!(near(&field), all);
    assert_eq!(torques(&field), with, "bit for bit as built");
}
