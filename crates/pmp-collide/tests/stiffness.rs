//! Every collision stiffness block against finite differences of the pair distances.
//!
//! The fields define their stiffness as Gauss–Newton, H = Σₚ κₚ gₚ gₚᵀ over the pairs closer
//! than d₀, with κ = −f′(d) the barrier's stiffness and g = ∂d/∂q the gradient of the pair's
//! clearance (field.rs, pairs.rs; the curvature term −f ∂²d/∂q² is left out on purpose, so
//! that H stays symmetric PSD). Here g is not taken from any Jacobian: each pair's distance
//! is asked of the distance query at q ± h eᵢ, and ĝᵢ = (d(q + h eᵢ) − d(q − h eᵢ)) / 2h.
//!
//! **The bound.** ĝ = g + e with |eᵢ| ≤ δ = h² D₃/6 + ε_d/h: central-difference truncation
//! (D₃ ≥ |∂³d/∂qᵢ³|) plus the distance query's own error ε_d, differenced over 2h. Then
//! |Ĥᵢⱼ − Hᵢⱼ| ≤ Σₚ κₚ (|gᵢ|δ + |gⱼ|δ + δ²), evaluated with |gᵢ| ≤ |ĝᵢ| + δ.
//!
//! - D₃: a clearance is d = φ(y) − radii, φ the distance from a point (or a line) to a point
//!   or a line or a face, y(q) the relative position of the closest features. |∇φ| = 1,
//!   |∇²φ| ≤ 1/ρ, |∇³φ| ≤ 3/ρ², ρ ≥ d the distance between the cores; a joint turns y about
//!   its axis, so |y′|, |y″|, |y‴| ≤ L, the largest distance of a witness point from a joint
//!   axis. By the chain rule, |d‴| ≤ L + 3L²/ρ + 3L³/ρ²; a factor 2 covers two closest points
//!   sliding at once (segment–segment). Taken at ρ = d, which over-estimates it.
//! - ε_d: closed forms (capsule–capsule, capsule–ball, cover ball–half-space) round the
//!   coordinates of ≤ 2 m that the forward kinematics gives through ≤ 40 joints: ≲ 10³ ulps of
//!   2 m, 5e-13 m. GJK (cylinders, boxes) stops when its upper and lower bounds on the core
//!   distance agree to √(10 ε) = 4.7e-8 relative (parry's `eps_rel`): ε_d = 4.7e-8 (d + r),
//!   r ≤ 0.1 m the inflation between the reported surface and the cores.
//!
//! h is chosen per scene near the balance of the two terms, (3 ε_d / D₃)^(1/3). Each test also
//! asserts that its bound is below 1e-3 of the block's largest entry: a missing factor, a
//! wrong witness point or a dropped pair (all of order 1) would fail it.

mod common;

use std::sync::Arc;

use common::Rng;
use nalgebra::{DMatrix, Matrix6xX, Point3, Rotation3, Translation3, Vector3};
use pmp_chain::{Data, Model, Pose};
use pmp_collide::{Barrier, BodyCollisionField, CollisionModel, Obstacle, ObstacleField, SelfCollisionField, World};
use pmp_field::{Clock, CouplingField, Field, FieldWork, Pair, Side, State};
use pmp_urdf::Robot;

const CLOCK: Clock = Clock { t: 0.0, sigma: &[] };

/// The closed forms' distance error ε_d (m), see the module's notes.
const CLOSED_FORM_NOISE: f64 = 5e-13;

/// GJK's relative tolerance on the core distance: √(10 ε) (parry 0.31's `eps_rel`).
fn gjk_noise(d: f64) -> f64 {
    (10.0 * f64::EPSILON).sqrt() * (d.abs() + 0.1)
}

fn load(file: &str) -> Robot {
    Robot::from_file(format!("{}/../../robots/{file}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

fn paper_arm() -> Robot {
    let robot = load("paper_arm.urdf");
    robot.chain(robot.root(), "hand_tip").unwrap()
}

fn state<'a>(model: &'a Model, data: &'a mut Data, q: &'a [f64]) -> State<'a> {
    data.update(model, q).unwrap();
    State { model, data, q }
}

/// How a scene's distances are differenced.
struct Differencing {
    /// The step h (rad).
    step: f64,
    /// L (m): the largest distance of a witness point from a joint axis.
    lever: f64,
    /// ε_d (m) of a pair at clearance d.
    noise: fn(f64) -> f64,
}

impl Differencing {
    /// δ, the bound on one difference quotient's error at clearance `d` (module notes).
    fn delta(&self, d: f64) -> f64 {
        let (h, l, rho) = (self.step, self.lever, d);
        let d3 = 2.0 * (l + 3.0 * l * l / rho + 3.0 * l.powi(3) / (rho * rho));
        h * h * d3 / 6.0 + (self.noise)(d) / h
    }
}

/// Σ κ ĝ ĝᵀ over the pairs of `all(q)` closer than d₀ at `q`, and its entrywise error bound.
/// `all(q)` lists every pair's clearance, in a fixed order, with no horizon (so that the list
/// does not change between q ± h eᵢ).
fn finite_difference_block(
    q: &[f64],
    barrier: Barrier,
    how: &Differencing,
    all: impl Fn(&[f64]) -> Vec<f64>,
) -> (DMatrix<f64>, DMatrix<f64>, usize) {
    let n = q.len();
    let d0 = all(q);
    let active: Vec<usize> = (0..d0.len()).filter(|&p| d0[p] < barrier.influence()).collect();
    let h = how.step;
    let mut grads = vec![vec![0.0; n]; d0.len()];
    for i in 0..n {
        let (mut up, mut down) = (q.to_vec(), q.to_vec());
        up[i] += h;
        down[i] -= h;
        let (du, dd) = (all(&up), all(&down));
        assert_eq!((du.len(), dd.len()), (d0.len(), d0.len()), "the same pairs, in the same order");
        for &p in &active {
            grads[p][i] = (du[p] - dd[p]) / (2.0 * h);
        }
    }
    let (mut block, mut bound) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
    for &p in &active {
        assert!(d0[p] > 5e-3, "pair {p} at {} m: keep pairs clear, where D₃ is moderate", d0[p]);
        let kappa = barrier.force(d0[p]).1;
        let (g, delta) = (&grads[p], how.delta(d0[p]));
        for i in 0..n {
            for j in 0..n {
                block[(i, j)] += kappa * g[i] * g[j];
                bound[(i, j)] += kappa * ((g[i].abs() + delta) * delta + (g[j].abs() + delta) * delta + delta * delta);
            }
        }
    }
    (block, bound, active.len())
}

/// Asserts |H − Ĥ| ≤ bound entrywise (plus the dense sums' rounding, 1e-13 of the largest
/// entry), and that the bound is tight enough to catch an error of order 1.
fn assert_matches(what: &str, h: &DMatrix<f64>, fd: &DMatrix<f64>, bound: &DMatrix<f64>, active: usize) {
    assert!(active >= 1 && h.amax() > 0.0, "{what}: the scene needs close pairs ({active})");
    let scale = h.amax();
    let (mut worst, mut worst_bound) = (0.0_f64, 0.0_f64);
    for i in 0..h.nrows() {
        for j in 0..h.ncols() {
            let error = (h[(i, j)] - fd[(i, j)]).abs();
            let allowed = bound[(i, j)] + 1e-13 * scale;
            assert!(
                error <= allowed,
                "{what} ({i}, {j}): H {} vs Σκĝĝᵀ {} (allowed {allowed:e})",
                h[(i, j)],
                fd[(i, j)]
            );
            worst = worst.max(error);
            worst_bound = worst_bound.max(allowed);
        }
    }
    println!(
        "{what}: {active} close pairs, largest |H − Σκĝĝᵀ| {:.1e} of max|H|, bound {:.1e}",
        worst / scale,
        worst_bound / scale
    );
    assert!(worst_bound <= 1e-3 * scale, "{what}: the bound {worst_bound:e} is too loose to fail on a real error");
}

/// The paper arm at a bent posture, a ball beside its forearm and a floor 6 cm below its
/// lowest shape (the scene of obstacles.rs).
fn obstacle_scene(capsules: bool) -> (Robot, ObstacleField, Vec<f64>) {
    let robot = paper_arm();
    let collision = CollisionModel::from_robot(&robot).unwrap();
    let q = vec![0.3, 0.7, -0.2, 1.1, 0.2, -0.3, 0.4];
    let mut data = Data::new(robot.model());
    data.update(robot.model(), &q).unwrap();
    let forearm = robot.model().frame_id("forearm").unwrap();
    let mid = data.frame_point(forearm, &Point3::new(0.0, 0.0, 0.25));
    let side = data.frame_pose(forearm).rotation * Vector3::x();
    let mut world = World::new();
    world.add(Obstacle::ball("ball", 0.05, mid + side * 0.13).unwrap()).unwrap();
    let barrier = Barrier::new(0.1, 0.5).unwrap();
    let mut deep = World::new();
    deep.add(Obstacle::half_space("deep", Vector3::z(), -10.0).unwrap()).unwrap();
    let make = if capsules { ObstacleField::capsules } else { ObstacleField::new };
    let s = State { model: robot.model(), data: &data, q: &q };
    let lowest = -10.0 + make(&collision, Arc::new(deep), barrier).clearance(&s, 0.0).unwrap().distance;
    world.add(Obstacle::half_space("floor", Vector3::z(), lowest - 0.06).unwrap()).unwrap();
    let field = make(&collision, Arc::new(world), barrier);
    (robot, field, q)
}

#[test]
fn the_obstacle_stiffness_is_gauss_newton_of_the_pair_distances() {
    // Capsules: closed forms (capsule–ball, cover balls on the floor), h = 3e-6 ≈ (3·5e-13/4e3)^⅓.
    // Shapes: GJK for the cylinders and the box against the ball, h = 2e-4 ≈ (3·7e-9/4e3)^⅓.
    // L = 1.5 m: the paper arm's shapes lie within 1.3 m of its shoulder, its joints' axes
    // pass through the shoulder, the elbow and the wrist.
    for (capsules, how) in [
        (true, Differencing { step: 3e-6, lever: 1.5, noise: |_| CLOSED_FORM_NOISE }),
        (false, Differencing { step: 2e-4, lever: 1.5, noise: gjk_noise }),
    ] {
        let (robot, field, q) = obstacle_scene(capsules);
        let model = robot.model();
        let n = q.len();
        let mut data = Data::new(model);
        let s = state(model, &mut data, &q);
        let mut h = DMatrix::zeros(n, n);
        field.add_stiffness(&s, &CLOCK, &mut FieldWork::default(), &mut Matrix6xX::zeros(n), &mut h);
        let all = |q: &[f64]| {
            let mut data = Data::new(model);
            let s = state(model, &mut data, q);
            let mut d = Vec::new();
            field.for_each_proximity(&s, 0.0, f64::INFINITY, |p| d.push(p.distance));
            d
        };
        let (fd, bound, active) = finite_difference_block(&q, field.barrier(), &how, all);
        assert!(active >= 2, "the ball and the floor");
        assert_matches(&format!("obstacles (capsules {capsules})"), &h, &fd, &bound, active);
    }
}

/// A planar snake of `n` revolute joints (z axes), 5 cm links with capsules of radius 1 cm
/// (pairs.rs's).
fn snake(n: usize) -> Robot {
    let mut urdf = String::from(r#"<robot name="snake"><link name="l0"/>"#);
    for i in 1..=n {
        urdf += &format!(
            r#"<link name="l{i}"><collision><origin xyz="0.025 0 0" rpy="0 1.5707963267948966 0"/>
               <geometry><capsule radius="0.01" length="0.03"/></geometry></collision></link>
               <joint name="j{i}" type="revolute"><parent link="l{p}"/><child link="l{i}"/>
               <origin xyz="{x} 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>"#,
            p = i - 1,
            x = if i == 1 { 0.0 } else { 0.05 },
        );
    }
    Robot::from_urdf_str(&(urdf + "</robot>")).unwrap()
}

/// A posture of `field`'s body with `want` pairs within `horizon`, all clearer than 1 cm.
fn close_posture(model: &Model, field: &SelfCollisionField, seed: u64, want: usize, horizon: f64) -> Vec<f64> {
    let mut rng = Rng::new(seed);
    let mut data = Data::new(model);
    for _ in 0..20000 {
        let q: Vec<f64> =
            model.variables().iter().map(|v| v.limits.map_or(0.0, |l| rng.uniform(l.lower, l.upper))).collect();
        let s = state(model, &mut data, &q);
        let (mut close, mut min) = (0, f64::INFINITY);
        field.for_each_proximity(&s, horizon, |p| {
            close += 1;
            min = min.min(p.distance);
        });
        if close >= want && min > 0.01 {
            return q;
        }
    }
    panic!("no posture with {want} close pairs");
}

#[test]
fn the_self_collision_stiffness_is_gauss_newton_of_the_pair_distances() {
    let self_block = |what: &str, model: &Model, field: &SelfCollisionField, q: &[f64], how: &Differencing| {
        let n = q.len();
        let mut data = Data::new(model);
        let s = state(model, &mut data, q);
        let mut h = DMatrix::zeros(n, n);
        field.add_stiffness(&s, &CLOCK, &mut FieldWork::default(), &mut Matrix6xX::zeros(n), &mut h);
        let all = |q: &[f64]| {
            let mut data = Data::new(model);
            let s = state(model, &mut data, q);
            let mut d = Vec::new();
            field.for_each_proximity(&s, f64::INFINITY, |p| d.push(p.distance));
            d
        };
        let (fd, bound, active) = finite_difference_block(q, field.barrier(), how, all);
        assert_matches(what, &h, &fd, &bound, active);
    };

    // A 40-joint snake curled into a ring that nearly closes, its bends jittered so that no
    // symmetry hides an error: capsule–capsule in closed form, and the dense block assembled
    // past one 32-column block. L = 2 m ≥ its length.
    let robot = snake(40);
    let model = robot.model();
    let collision = CollisionModel::from_robot(&robot).unwrap();
    let field = SelfCollisionField::new(&collision, model, &[0.0; 40], Barrier::new(0.05, 1.0).unwrap()).unwrap();
    let mut rng = Rng::new(12);
    let q: Vec<f64> = (0..40).map(|_| 2.0 * std::f64::consts::PI / 40.0 * 0.97 + rng.uniform(-2e-3, 2e-3)).collect();
    let how = Differencing { step: 3e-6, lever: 2.0, noise: |_| CLOSED_FORM_NOISE };
    self_block("self-collision, 40-joint snake", model, &field, &q, &how);

    // The humanoid with its arms close to each other and the torso: cylinders and boxes by GJK
    // (shapes) and capsules in closed form. L = 2 m: its shapes lie within 1.7 m of the torso's
    // joints.
    let robot = load("humanoid.urdf");
    let model = robot.model();
    let collision = CollisionModel::from_robot(&robot).unwrap();
    let reference = model.mid_configuration();
    for capsules in [false, true] {
        let make = if capsules { SelfCollisionField::capsules } else { SelfCollisionField::new };
        let field = make(&collision, model, &reference, Barrier::new(0.1, 0.5).unwrap()).unwrap();
        let q = close_posture(model, &field, 23, 3, 0.1);
        // The steps of the obstacle test, for the same reasons (closed forms, GJK).
        let how = if capsules {
            Differencing { step: 3e-6, lever: 2.0, noise: |_| CLOSED_FORM_NOISE }
        } else {
            Differencing { step: 5e-5, lever: 2.0, noise: gjk_noise }
        };
        self_block(&format!("self-collision, humanoid (capsules {capsules})"), model, &field, &q, &how);
    }
}

#[test]
fn the_body_collision_stiffness_is_gauss_newton_of_the_pair_distances_on_each_side() {
    // Two paper arms 0.9 m apart facing each other (pairs.rs's scene); each side's block is
    // Σ κ g_s g_sᵀ with g_s = ∂d/∂q_s, q_s that side's joints, the other side held.
    let robot = load("paper_arm.urdf");
    let collision = CollisionModel::from_robot(&robot).unwrap();
    let a = robot.model().clone();
    let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI);
    let b = robot.model().placed_at(&Pose::from_parts(Translation3::new(0.0, -0.9, 0.0), turn));
    for capsules in [false, true] {
        let barrier = Barrier::new(0.15, 0.5).unwrap();
        let field = if capsules {
            BodyCollisionField::capsules(&collision, &collision, barrier)
        } else {
            BodyCollisionField::new(&collision, &collision, barrier)
        };
        // The steps of the obstacle test, for the same reasons (closed forms, GJK).
        let how = if capsules {
            Differencing { step: 3e-6, lever: 1.5, noise: |_| CLOSED_FORM_NOISE }
        } else {
            Differencing { step: 2e-4, lever: 1.5, noise: gjk_noise }
        };
        let distances = |qa: &[f64], qb: &[f64]| {
            let (mut da, mut db) = (Data::new(&a), Data::new(&b));
            let (sa, sb) = (state(&a, &mut da, qa), state(&b, &mut db, qb));
            let mut d = Vec::new();
            field.for_each_proximity(&sa, &sb, f64::INFINITY, |p| d.push(p.distance));
            d
        };
        // Postures that bring the hands within d₀ (and no pair closer than 1 cm).
        let mut rng = Rng::new(31);
        let random = |rng: &mut Rng, m: &Model| -> Vec<f64> {
            m.variables().iter().map(|v| v.limits.map_or(0.0, |l| rng.uniform(l.lower, l.upper))).collect()
        };
        let (qa, qb) = (0..20000)
            .map(|_| (random(&mut rng, &a), random(&mut rng, &b)))
            .find(|(qa, qb)| {
                let d = distances(qa, qb);
                d.iter().filter(|&&x| x < 0.15).count() >= 2 && d.iter().all(|&x| x > 0.01)
            })
            .expect("close postures");
        let (mut da, mut db) = (Data::new(&a), Data::new(&b));
        let (sa, sb) = (state(&a, &mut da, &qa), state(&b, &mut db, &qb));
        for side in [Side::A, Side::B] {
            let n = 7;
            let mut h = DMatrix::zeros(n, n);
            let pair = Pair { a: sa, b: sb };
            field.add_stiffness(&pair, &CLOCK, &mut FieldWork::default(), side, &mut Matrix6xX::zeros(n), &mut h);
            let (fd, bound, active) = match side {
                Side::A => finite_difference_block(&qa, barrier, &how, |q| distances(q, &qb)),
                Side::B => finite_difference_block(&qb, barrier, &how, |q| distances(&qa, q)),
            };
            assert_matches(&format!("body collision side {side:?} (capsules {capsules})"), &h, &fd, &bound, active);
        }
    }
}

/// The stiffness passes read the proximities the torques found at the same posture (the memo
/// in the field's workspace), and query afresh anywhere else. In one workspace: the torques at
/// q₁, then the stiffness and a stiffness product at q₁, must equal those of a fresh workspace
/// at q₁; then the stiffness at q₂ (every joint 0.02 rad away) must equal a fresh one at q₂,
/// and differ from q₁'s (so that a stale memo would fail). The bound, 1e-9 of the block's
/// largest entry: a warm and a cold query end on the same simplex features and agree to
/// rounding (1e-13 measured, warm_started_queries_give_the_cold_answers), while moving the
/// arm by 0.02 rad changes the block by ~1e-2 of it.
#[test]
fn stiffness_passes_reuse_the_torques_proximities_only_at_the_same_state() {
    let (robot, field, q1) = obstacle_scene(false);
    let model = robot.model();
    let n = q1.len();
    let q2: Vec<f64> = q1.iter().map(|x| x + 0.02).collect();
    let stiffness = |q: &[f64], work: &mut FieldWork| {
        let mut data = Data::new(model);
        let s = state(model, &mut data, q);
        let mut h = DMatrix::zeros(n, n);
        field.add_stiffness(&s, &CLOCK, work, &mut Matrix6xX::zeros(n), &mut h);
        h
    };
    let product = |q: &[f64], work: &mut FieldWork| {
        let mut data = Data::new(model);
        let s = state(model, &mut data, q);
        let v: Vec<f64> = (0..n).map(|i| 1.0 - 0.1 * i as f64).collect();
        let mut out = vec![0.0; n];
        field.add_stiffness_product(&s, &CLOCK, work, &v, &mut out);
        DMatrix::from_vec(n, 1, out)
    };
    let close = |what: &str, a: &DMatrix<f64>, b: &DMatrix<f64>| {
        let scale = b.amax();
        assert!(scale > 0.0, "{what}: pairs within d₀");
        assert!((a - b).amax() <= 1e-9 * scale, "{what}: {:e} of {scale:e}", (a - b).amax());
    };
    let mut work = field.make_work(model);
    {
        let mut data = Data::new(model);
        let s = state(model, &mut data, &q1);
        field.add_torques(&s, &CLOCK, &mut work, &mut vec![0.0; n]).unwrap();
    }
    close("stiffness at q₁", &stiffness(&q1, &mut work), &stiffness(&q1, &mut field.make_work(model)));
    close("product at q₁", &product(&q1, &mut work), &product(&q1, &mut field.make_work(model)));
    let (at_q2, fresh_q2) = (stiffness(&q2, &mut work), stiffness(&q2, &mut field.make_work(model)));
    close("stiffness at q₂", &at_q2, &fresh_q2);
    let at_q1 = stiffness(&q1, &mut field.make_work(model));
    assert!((&at_q2 - &at_q1).amax() > 1e-3 * at_q1.amax(), "q₂'s block is not q₁'s");

    // Two bodies: each side's block and the cross block after the torques, then at a new pair.
    let collision = CollisionModel::from_robot(&robot).unwrap();
    let a = model.clone();
    // Side by side, 30 cm apart: their upper arms within d₀ = 20 cm.
    let b = model.placed_at(&Pose::translation(0.3, 0.0, 0.0));
    let field = BodyCollisionField::new(&collision, &collision, Barrier::new(0.2, 0.5).unwrap());
    let blocks = |qa: &[f64], qb: &[f64], work: &mut FieldWork| {
        let (mut da, mut db) = (Data::new(&a), Data::new(&b));
        let (sa, sb) = (state(&a, &mut da, qa), state(&b, &mut db, qb));
        let pair = Pair { a: sa, b: sb };
        let (mut ja, mut jb) = (Matrix6xX::zeros(n), Matrix6xX::zeros(n));
        let (mut ha, mut hb, mut hab) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n), DMatrix::zeros(n, n));
        field.add_stiffness(&pair, &CLOCK, work, Side::A, &mut ja, &mut ha);
        field.add_stiffness(&pair, &CLOCK, work, Side::B, &mut jb, &mut hb);
        field.add_cross_stiffness(&pair, &CLOCK, work, &mut ja, &mut jb, &mut hab);
        [ha, hb, hab]
    };
    let mut work = field.make_work(&a, &b);
    {
        let (mut da, mut db) = (Data::new(&a), Data::new(&b));
        let pair = Pair { a: state(&a, &mut da, &q1), b: state(&b, &mut db, &q1) };
        field.add_torques(&pair, &CLOCK, &mut work, &mut vec![0.0; n], &mut vec![0.0; n]).unwrap();
    }
    let (kept, fresh) = (blocks(&q1, &q1, &mut work), blocks(&q1, &q1, &mut field.make_work(&a, &b)));
    for (what, k, f) in
        [("side a", &kept[0], &fresh[0]), ("side b", &kept[1], &fresh[1]), ("cross", &kept[2], &fresh[2])]
    {
        close(what, k, f);
    }
    let (moved, fresh) = (blocks(&q1, &q2, &mut work), blocks(&q1, &q2, &mut field.make_work(&a, &b)));
    close("side b at a new posture of b", &moved[1], &fresh[1]);
    assert!((&moved[1] - &kept[1]).amax() > 1e-3 * kept[1].amax(), "b's block moved with b");
}
