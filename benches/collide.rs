//! The distance queries collision fields make, with parry3d through pmp-collide: a point or a
//! capsule against a capsule or a Panda link's convex hull (link 4: 152 hull vertices), and the
//! closed forms pmp-collide offers for bounding capsules.
//!
//! `parry/*` go through parry's query dispatcher (`query::distance`, `PointQuery`), as a field
//! calling one entry point per pair would; `closed_form/*` are `BoundingCapsule`'s own.
//!
//! `obstacle_field/*`: one evaluation (the forward kinematics, then `add_torques`) of the
//! obstacle field on the real Panda (example-robot-data's URDF with its 17 collision shapes:
//! 9 mesh hulls and 8 finger boxes, shipped as test fixtures) against 10 obstacles (5 balls,
//! 5 boxes), with d₀ = 10 cm, with the hulls and with the bounding capsules, at a posture that
//! sways about the mid posture from one evaluation to the next as in a gesture (5 mrad a
//! joint), so that warm starts are measured as a simulation meets them:
//! `crowded`, every obstacle 10–22 cm from a link origin (dozens of pairs within d₀);
//! `scattered`, centres uniform in the workspace box [−0.8, 0.8]² × [0, 1.2] m; `none-within`,
//! every obstacle beyond d₀ (the broad phase alone).
//!
//! `self_collision/humanoid`: one evaluation of the self-collision field on the humanoid
//! (robots/humanoid.urdf, 8 shapes, both arms) at a posture with several pairs within d₀,
//! cold (no workspace);
//! `body_collision/two-pandas`: the body–body coupling between two Pandas (robots/panda.urdf,
//! 52 primitives each) 0.9 m apart about postures with several pairs within d₀ (`two-pandas`:
//! the arms cross, dozens of primitives penetrate; `two-pandas-apart`: none does), both arms
//! swaying as the obstacle field's Panda does, the kinematics timed with the field;
//! `gesture/reach-around-pole`: the whole covert gesture of scenarios/reach_around_pole.toml
//! (the Panda round a pole: position, obstacles, range of motion; 2 s, adaptive, no record),
//! timed to the URDF's velocity limits (checked every millisecond); `-unlimited`: without
//! rate limits, the flow alone.

use std::hint::black_box;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Point3, Vector3};
use pmp_chain::{Data, Pose};
use pmp_collide::parry3d_f64::query;
use pmp_collide::parry3d_f64::shape::SharedShape;
use pmp_collide::{Barrier, BoundingCapsule, CollisionModel, Obstacle, ObstacleField, World, convert, mesh_hull};
use pmp_field::{Clock, Field, FieldWork, Pair, State};
use pmp_testkit::rng::SplitMix64;
use pmp_urdf::Robot;

const PANDA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/crates/pmp-collide/tests/fixtures/panda/panda.urdf");
const LINK4: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/crates/pmp-collide/tests/fixtures/panda/link4.stl");

fn bench(c: &mut Criterion) {
    let identity = convert::pose_to_parry(&pmp_chain::Pose::identity());
    let hull = SharedShape::new(mesh_hull(LINK4.as_ref(), &Vector3::repeat(1.0)).unwrap().hull);
    let capsule = BoundingCapsule { a: Point3::new(0.0, 0.0, -0.1), b: Point3::new(0.0, 0.0, 0.1), radius: 0.05 };
    let other = BoundingCapsule { a: Point3::new(0.25, 0.1, 0.0), b: Point3::new(0.3, -0.2, 0.2), radius: 0.04 };
    let (capsule_shape, other_shape) = (capsule.shape(), other.shape());
    // Outside everything, 0.1–0.3 m away: the usual case of an obstacle field.
    let point = Point3::new(0.25, 0.15, 0.1);
    let p = convert::point_to_parry(&point);

    c.bench_function("collide/parry/point-capsule", |b| {
        b.iter(|| black_box(&capsule_shape).distance_to_point(&identity, black_box(p), true))
    });
    c.bench_function("collide/parry/capsule-capsule", |b| {
        b.iter(|| query::distance(&identity, black_box(&*capsule_shape), &identity, &*other_shape).unwrap().distance)
    });
    c.bench_function("collide/parry/point-hull", |b| {
        b.iter(|| black_box(&hull).distance_to_point(&identity, black_box(p), true))
    });
    c.bench_function("collide/parry/capsule-hull", |b| {
        b.iter(|| query::distance(&identity, black_box(&*other_shape), &identity, &*hull).unwrap().distance)
    });
    c.bench_function("collide/closed_form/point-capsule", |b| {
        b.iter(|| black_box(&capsule).signed_distance(black_box(&point)))
    });
    c.bench_function("collide/closed_form/capsule-capsule", |b| {
        b.iter(|| black_box(&capsule).distance_to(black_box(&other)))
    });
}

/// 5 balls (radius 3–6 cm) and 5 boxes (4×6×8 to 8×12×16 cm) at `centers`.
fn world_at(centers: impl Iterator<Item = Point3<f64>>, rng: &mut SplitMix64) -> World {
    let mut world = World::new();
    for (i, center) in centers.enumerate() {
        let obstacle = if i % 2 == 0 {
            Obstacle::ball(&format!("ball{i}"), 0.03 + 0.03 * rng.unit(), center)
        } else {
            let size = Vector3::new(0.04, 0.06, 0.08) * (1.0 + rng.unit());
            Obstacle::cuboid(&format!("box{i}"), size, Pose::translation(center.x, center.y, center.z))
        };
        world.add(obstacle.unwrap()).unwrap();
    }
    world
}

/// Crowded: each obstacle 10–22 cm (plus `shift`) from a link origin of the Panda at `data`.
fn crowded(robot: &Robot, data: &Data, shift: f64) -> World {
    let mut rng = SplitMix64::new(7);
    let links =
        ["panda_link2", "panda_link3", "panda_link4", "panda_link5", "panda_link6", "panda_link7", "panda_hand"];
    let centers: Vec<Point3<f64>> = (0..10)
        .map(|_| {
            let link = links[(rng.unit() * links.len() as f64) as usize];
            let at = data.frame_position(robot.model().frame_id(link).unwrap());
            let dir = Vector3::new(rng.unit() - 0.5, rng.unit() - 0.5, rng.unit() - 0.5).normalize();
            at + dir * (0.1 + 0.12 * rng.unit() + shift)
        })
        .collect();
    world_at(centers.into_iter(), &mut rng)
}

/// Scattered: centres uniform in the Panda's workspace box [−0.8, 0.8]² × [0, 1.2] m.
fn scattered() -> World {
    let mut rng = SplitMix64::new(11);
    let centers: Vec<Point3<f64>> = (0..10)
        .map(|_| {
            let mut c = || rng.unit();
            Point3::new(1.6 * c() - 0.8, 1.6 * c() - 0.8, 1.2 * c())
        })
        .collect();
    world_at(centers.into_iter(), &mut rng)
}

fn bench_field(c: &mut Criterion) {
    let robot = Robot::from_file(PANDA).unwrap().chain("panda_link0", "panda_hand").unwrap();
    let collision = CollisionModel::from_robot(&robot).unwrap();
    let model = robot.model();
    let q = model.mid_configuration();
    let mut data = Data::new(model);
    data.update(model, &q).unwrap();
    let clock = Clock { t: 0.0, sigma: &[] };
    let barrier = Barrier::new(0.1, 1.0).unwrap();
    let near = Arc::new(crowded(&robot, &data, 0.0));
    let spread = Arc::new(scattered());
    let far = Arc::new(crowded(&robot, &data, 1.5));
    let subjects = [
        ("hulls-crowded", ObstacleField::new(&collision, near.clone(), barrier)),
        ("capsules-crowded", ObstacleField::capsules(&collision, near, barrier)),
        ("hulls-scattered", ObstacleField::new(&collision, spread.clone(), barrier)),
        ("capsules-scattered", ObstacleField::capsules(&collision, spread, barrier)),
        ("hulls-none-within", ObstacleField::new(&collision, far, barrier)),
    ];
    // The posture sways as in a gesture (`pmp_testkit::sway`: 5 mrad a joint per evaluation,
    // out and back over 64, ±0.08 rad), and the kinematics is updated at every
    // evaluation (timed with the field). A warm-started query then starts where the same pair's last one ended, as in a
    // simulation, not on the answer it gave at the same posture.
    let sway = pmp_testkit::sway(&q, 64, 0.005);
    let mut moving = Data::new(model);
    let mut tau = vec![0.0; model.dof()];
    for (name, field) in &subjects {
        let (mut fewest, mut most) = (usize::MAX, 0);
        for q in &sway {
            moving.update(model, q).unwrap();
            let mut pairs = 0;
            field.for_each_proximity(&State { model, data: &moving, q }, 0.0, barrier.influence(), |_| pairs += 1);
            (fewest, most) = (fewest.min(pairs), most.max(pairs));
        }
        println!(
            "obstacle_field/{name}: {} shapes × 10 obstacles, {fewest}–{most} pairs within d₀ along the sway",
            field.part_count()
        );
        // The field's own workspace, as a simulation makes it (its per-link wrench sums and
        // its pairs' warm starts).
        let mut work = field.make_work(model);
        let mut k = 0;
        c.bench_function(&format!("obstacle_field/{name}"), |b| {
            b.iter(|| {
                k = (k + 1) % sway.len();
                moving.update(model, &sway[k]).unwrap();
                let state = State { model, data: &moving, q: &sway[k] };
                field.add_torques(black_box(&state), &clock, &mut work, black_box(&mut tau)).unwrap()
            })
        });
    }
}

/// The first of `tries` seeded random postures of `model` (uniform in its limits) at which
/// `close(q)` holds.
fn find_posture(model: &pmp_chain::Model, seed: u64, close: impl Fn(&[f64]) -> bool) -> Vec<f64> {
    let mut s = SplitMix64::new(seed);
    for _ in 0..100_000 {
        let q: Vec<f64> = model
            .variables()
            .iter()
            .map(|v| v.limits.map_or(0.0, |l| l.lower + (l.upper - l.lower) * s.unit()))
            .collect();
        if close(&q) {
            return q;
        }
    }
    panic!("no posture found");
}

fn bench_pairs(c: &mut Criterion) {
    use pmp_collide::{BodyCollisionField, SelfCollisionField};
    use pmp_field::CouplingField;
    let barrier = Barrier::new(0.1, 1.0).unwrap();
    let clock = Clock { t: 0.0, sigma: &[] };

    let humanoid = Robot::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/robots/humanoid.urdf")).unwrap();
    let humanoid =
        humanoid.select(&pmp_urdf::Selection::new("pelvis").tip("right_hand_tip").tip("left_hand_tip")).unwrap();
    let shapes = CollisionModel::from_robot(&humanoid).unwrap();
    let model = humanoid.model();
    let field = SelfCollisionField::new(&shapes, model, &model.mid_configuration(), barrier).unwrap();
    let mut data = Data::new(model);
    let count = |data: &mut Data, q: &[f64]| {
        data.update(model, q).unwrap();
        let mut n = 0;
        field.for_each_proximity(&State { model, data, q }, 0.1, |p| n += usize::from(p.distance > 0.0));
        n
    };
    let q = find_posture(model, 7, |q| count(&mut Data::new(model), q) >= 3);
    let pairs = count(&mut data, &q);
    println!("self_collision/humanoid: {} watched link pairs, {pairs} shape pairs within d₀", field.link_pairs().len());
    let state = State { model, data: &data, q: &q };
    let mut tau = vec![0.0; model.dof()];
    c.bench_function("self_collision/humanoid", |b| {
        b.iter(|| field.add_torques(black_box(&state), &clock, &mut FieldWork::default(), black_box(&mut tau)).unwrap())
    });

    let panda = Robot::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/robots/panda.urdf")).unwrap();
    let panda = panda.chain("panda_link0", "panda_link8").unwrap();
    let shapes = CollisionModel::from_robot(&panda).unwrap();
    let a = panda.model().clone();
    let b = panda.model().placed_at(&Pose::translation(0.9, 0.0, 0.0));
    let field = BodyCollisionField::new(&shapes, &shapes, barrier);
    // (pairs apart within d₀, pairs that penetrate)
    let count = |qa: &[f64], qb: &[f64]| {
        let (mut da, mut db) = (Data::new(&a), Data::new(&b));
        da.update(&a, qa).unwrap();
        db.update(&b, qb).unwrap();
        let (mut near, mut into) = (0, 0);
        let (sa, sb) = (State { model: &a, data: &da, q: qa }, State { model: &b, data: &db, q: qb });
        field.for_each_proximity(&sa, &sb, 0.1, |p| match p.distance > 0.0 {
            true => near += 1,
            false => into += 1,
        });
        (near, into)
    };
    // Arm a leans toward b (+x), b toward a: a posture pair with several close shapes.
    let qa = find_posture(&a, 11, |q| {
        let mut d = Data::new(&a);
        d.update(&a, q).unwrap();
        d.frame_position(a.frame_id("panda_link8").unwrap()).x > 0.4
    });
    // `two-pandas`: the arms cross (many of their primitives penetrate, which a body–body
    // field exists to prevent); `two-pandas-apart`: close, but nothing penetrates, the state a
    // gesture under the field is in.
    let crossing = find_posture(&b, 13, |q| count(&qa, q).0 >= 4);
    let apart = find_posture(&b, 17, |q| matches!(count(&qa, q), (near, 0) if near >= 4));
    for (name, qb) in [("two-pandas", crossing), ("two-pandas-apart", apart)] {
        let (mut da, mut db) = (Data::new(&a), Data::new(&b));
        da.update(&a, &qa).unwrap();
        db.update(&b, &qb).unwrap();
        let (near, into) = count(&qa, &qb);
        println!(
            "body_collision/{name}: {} shapes each, {near} shape pairs apart within d₀, {into} penetrating",
            shapes.shape_count()
        );
        // Both arms sway as the obstacle field's Panda does (5 mrad a joint per evaluation),
        // the kinematics updated at each, in the field's own workspace (warm starts).
        let (sway_a, sway_b) = (pmp_testkit::sway(&qa, 64, 0.005), pmp_testkit::sway(&qb, 64, 0.005));
        let mut work = field.make_work(&a, &b);
        let (mut ta, mut tb) = (vec![0.0; 7], vec![0.0; 7]);
        let mut k = 0;
        c.bench_function(&format!("body_collision/{name}"), |bch| {
            bch.iter(|| {
                k = (k + 1) % sway_a.len();
                da.update(&a, &sway_a[k]).unwrap();
                db.update(&b, &sway_b[k]).unwrap();
                let sa = State { model: &a, data: &da, q: &sway_a[k] };
                let sb = State { model: &b, data: &db, q: &sway_b[k] };
                field.add_torques(black_box(&Pair { a: sa, b: sb }), &clock, &mut work, &mut ta, &mut tb).unwrap()
            })
        });
    }
}

/// scenarios/reach_around_pole.toml, built in code: what a gesture needs, loaded once.
struct PoleGesture {
    model: Arc<pmp_chain::Model>,
    shapes: CollisionModel,
    world: Arc<World>,
    q0: Vec<f64>,
    goal: Vector3<f64>,
}

impl PoleGesture {
    fn load() -> Self {
        let panda = Robot::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/robots/panda.urdf")).unwrap();
        let panda = panda.chain("panda_link0", "panda_link8").unwrap();
        let shapes = CollisionModel::from_robot(&panda).unwrap();
        let model = panda.model().clone();
        let deg = |v: [f64; 7]| v.map(f64::to_radians).to_vec();
        let mut data = Data::new(&model);
        data.update(&model, &deg([30.0, 30.0, 0.0, -90.0, 0.0, 120.0, 45.0])).unwrap();
        let goal = data.frame_position(model.frame_id("panda_link8").unwrap()).coords;
        let mut world = World::new();
        world.add(Obstacle::cylinder("pole", 0.04, 1.0, Pose::translation(0.53, 0.02, 0.5)).unwrap()).unwrap();
        let q0 = deg([-40.0, 0.0, 0.0, -130.0, 0.0, 130.0, 45.0]);
        Self { model: Arc::new(model), shapes, world: Arc::new(world), q0, goal }
    }

    /// A fresh simulation of the gesture (fields built from the loaded parts), timed to the
    /// URDF's velocity limits (`limited`: a run measured every millisecond, re-timed if need be)
    /// or not.
    fn simulation(&self, limited: bool) -> pmp_synergy::Simulation {
        use pmp_field::{PositionField, RangeOfMotion};
        use pmp_synergy::{Gate, Integrator, RateLimits, Scene, Simulation};
        let flange = self.model.frame_id("panda_link8").unwrap();
        let mut scene = Scene::new();
        let body = scene.add_body("panda", self.model.clone(), self.q0.clone()).unwrap();
        if !limited {
            scene.set_limits(body, RateLimits::default()).unwrap();
        }
        let gate = scene.add_gate(Gate::terminal(0.0, 2.0).unwrap());
        scene.add_field(body, gate, PositionField::reach(flange, self.goal, gate, 1.0, 50.0).unwrap()).unwrap();
        let avoid = ObstacleField::new(&self.shapes, self.world.clone(), Barrier::new(0.1, 1.0).unwrap());
        scene.add_field(body, gate, avoid).unwrap();
        scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
        Simulation::new(scene, Integrator::default()).unwrap()
    }
}

fn bench_gesture(c: &mut Criterion) {
    let options = pmp_synergy::RunOptions { record_interval: None, ..Default::default() };
    let gesture = PoleGesture::load();
    let mut group = c.benchmark_group("gesture");
    group.sample_size(20);
    for (name, limited) in [("reach-around-pole", true), ("reach-around-pole-unlimited", false)] {
        let outcome = gesture.simulation(limited).run(&options).unwrap();
        let r = &outcome.report;
        println!(
            "gesture/{name}: reached {}, error {:.2e} m, {} evaluations, {} stiffness evaluations, {} steps",
            r.reached, r.tasks[0].error, r.stats.evaluations, r.stats.stiffness_evaluations, r.stats.steps
        );
        group.bench_function(name, |b| b.iter(|| gesture.simulation(limited).run(black_box(&options)).unwrap()));
    }
    group.finish();
}

criterion_group!(benches, bench, bench_field, bench_pairs, bench_gesture);
criterion_main!(benches);
