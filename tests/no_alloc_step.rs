//! `Simulation::step` runs without allocating once set up: a counting global allocator (per
//! thread) sees zero allocations over many control ticks, for the default integrator and for
//! the paper's Euler, on the Fig. 9 system (position + pose + range of motion), on two arms
//! under one gate, and on a long chain. Euler's setup on a long chain stays O(n) in memory.
//! Reaches that share a `ReachWork` renew its buffers instead of allocating their own.

use nalgebra::Vector3;
use pmp::chain::{Model, Pose, synthetic};
use pmp::field::Goal;
use pmp::field::{Clock, Field, FieldError, FieldWork, Gating, PositionField, RangeOfMotion, State, StiffnessForms};
use pmp::figures::{START_DEG, fig9_reach};
use pmp::synergy::{FieldId, Gate, Integrator, Retiming, RunOptions, Scene, Simulation};

#[global_allocator]
static GLOBAL: pmp_testkit::Counting = pmp_testkit::Counting;

#[test]
fn control_loop_steps_do_not_allocate() {
    for integrator in [Integrator::default(), Integrator::Euler { dt: 1e-4 }] {
        assert_ticks_do_not_allocate(fig9_reach(integrator).simulation().unwrap(), &format!("Fig. 9, {integrator:?}"));
    }
    let before = pmp_testkit::allocations();
    drop(std::hint::black_box(vec![0u8; 8]));
    assert!(pmp_testkit::allocations() > before, "the counter counts");
}

/// 1 ms control ticks through a whole 1 s gesture, deadline included, must not allocate. The
/// first tick is outside the count (nothing is lazily allocated, but be fair to caches).
fn assert_ticks_do_not_allocate(mut sim: Simulation, what: &str) {
    // A body with rate limits (a URDF's) is timed to them first: planning, outside the count.
    sim.fit(&RunOptions::default()).unwrap();
    sim.step(1e-3).unwrap();
    let before = pmp_testkit::allocations();
    for _ in 0..1100 {
        sim.step(1e-3).unwrap();
    }
    let count = pmp_testkit::allocations() - before;
    assert_eq!(count, 0, "{what}: {count} allocations in 1100 control ticks");
    assert!(sim.time() > 1.0 && sim.stats().evaluations > 100, "{what}: the ticks did integrate");
}

/// Changing the goal from the control loop (every 10 ticks, keeping the deadline, and once with
/// a new gate) allocates nothing either: the target restarts in place and the gate events are
/// rebuilt in their own capacity.
#[test]
fn changing_the_goal_in_the_loop_does_not_allocate() {
    for integrator in [Integrator::default(), Integrator::Euler { dt: 1e-4 }] {
        let mut sim = fig9_reach(integrator).simulation().unwrap();
        let hand = FieldId(0);
        assert_eq!(sim.scene().field(hand).map(|f| f.2), Some("position"));
        sim.step(1e-3).unwrap();
        let before = pmp_testkit::allocations();
        for k in 0..1100 {
            if k % 10 == 0 && k < 800 {
                let goal = Vector3::new(0.3, -0.5, 0.6 + 0.002 * (k % 20) as f64);
                let timing = if k == 300 { Retiming::NewGate { duration: 0.8 } } else { Retiming::KeepDeadline };
                sim.retarget(hand, Goal::Point(goal), timing).unwrap();
            }
            sim.step(1e-3).unwrap();
        }
        let count = pmp_testkit::allocations() - before;
        assert_eq!(count, 0, "{integrator:?}: {count} allocations in 1100 ticks with 80 changes of goal");
        assert!(sim.time() > 1.1, "the ticks did integrate");
    }
}

#[test]
fn two_arms_under_one_gate_do_not_allocate() {
    // Fig. 7's scene: two bodies with different models, one shared gate.
    for integrator in [Integrator::default(), Integrator::Euler { dt: 1e-4 }] {
        let mut scene = Scene::new();
        let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
        let q0: Vec<f64> = START_DEG.iter().map(|d| d.to_radians()).collect();
        for (name, model, x) in [("right", Model::paper_arm(), 0.2), ("left", Model::paper_arm_left(), -0.2)] {
            let model = model.placed_at(&Pose::translation(x, 0.0, 0.0));
            let hand = model.frame_id("hand_tip").unwrap();
            let body = scene.add_body(name, model, q0.clone()).unwrap();
            let goal = Vector3::new(0.0, -0.6, 0.35);
            scene.add_field(body, gate, PositionField::reach(hand, goal, gate, 1.0, 50.0).unwrap()).unwrap();
            scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
        }
        assert_ticks_do_not_allocate(Simulation::new(scene, integrator).unwrap(), &format!("bimanual {integrator:?}"));
    }
}

/// A snake of `n` joints reaching with its tip under one gate.
fn snake_simulation(n: usize, integrator: Integrator) -> Simulation {
    snake_simulation_with(n, integrator, |f| Box::new(f))
}

/// A field that gives its stiffness only as products (as a user's field may): long chains then
/// solve their stages by GMRES instead of the exact factored solve.
#[derive(Debug)]
struct ProductsOnly(PositionField);

impl Field for ProductsOnly {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn gating(&self) -> Gating {
        Gating::Shared
    }
    fn stiffness_forms(&self) -> StiffnessForms {
        StiffnessForms::Products
    }
    fn begin(&mut self, state: &State) -> Result<(), FieldError> {
        self.0.begin(state)
    }
    fn add_torques(
        &self,
        state: &State,
        clock: &Clock,
        work: &mut FieldWork,
        tau: &mut [f64],
    ) -> Result<(), FieldError> {
        self.0.add_torques(state, clock, work, tau)
    }
    fn add_stiffness_product(&self, state: &State, clock: &Clock, work: &mut FieldWork, v: &[f64], out: &mut [f64]) {
        self.0.add_stiffness_product(state, clock, work, v, out)
    }
}

fn snake_simulation_with(
    n: usize,
    integrator: Integrator,
    wrap: impl Fn(PositionField) -> Box<dyn Field>,
) -> Simulation {
    let snake = synthetic::spatial_snake(n, 2.0).unwrap();
    let tip = snake.frame_id("tip").unwrap();
    let q0: Vec<f64> = (0..n).map(|i| 0.01 * ((i % 7) as f64 - 3.0)).collect();
    let mut scene = Scene::new();
    let body = scene.add_body("snake", snake, q0).unwrap();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
    let goal = Vector3::new(0.5, 0.5, 1.0);
    scene.add_field(body, gate, wrap(PositionField::reach(tip, goal, gate, 1.0, 50.0).unwrap())).unwrap();
    scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
    Simulation::new(scene, integrator).unwrap()
}

/// A covert reach on a 1024-joint snake in a fresh `ReachWork` against one in the buffers the
/// last reach left: the kinematics workspaces (one per simulation, one to check the result, each
/// ≈ 300 kB) and GMRES's basis (25 vectors, 205 kB) are kept, with the integrator's vectors.
/// What a renewed reach still allocates is its scene and its report: the start posture, the
/// speed ceilings, the report's posture, limit margins and joint names, the result's posture,
/// each about n f64s (≈ 16 of them, measured). Bound: 24 such vectors (197 kB), below the
/// smallest kept buffer, so that any one of them allocated again fails it.
#[test]
fn reaches_in_one_workspace_renew_its_buffers() {
    let n = 1024;
    let model = synthetic::spatial_snake(n, 1.0).unwrap();
    let options = pmp_reach::ReachOptions { mode: pmp_reach::Mode::Position, ..Default::default() };
    let reacher = pmp_reach::Reacher::new(model, "tip", options).unwrap();
    let targets = reacher.random_targets(3, 1).unwrap();
    let (fresh, first) = pmp_testkit::bytes_in(|| reacher.reach(&targets[0]).unwrap());
    let mut work = pmp_reach::ReachWork::default();
    reacher.reach_with(&targets[1], &mut work).unwrap();
    let (renewed, again) = pmp_testkit::bytes_in(|| reacher.reach_with(&targets[0], &mut work).unwrap());
    println!("fresh reach {fresh} B, renewed {renewed} B ({} per joint)", renewed / n);
    assert!(first.reached, "the snake reaches its target");
    assert_eq!((again.q, again.evaluations), (first.q, first.evaluations), "the same reach");
    assert!(renewed <= 24 * 8 * n, "a renewed reach allocated {renewed} B (a fresh one {fresh} B)");
}

#[test]
fn long_chains_step_without_allocating_in_linear_memory() {
    // Both integrators: Euler's saturation and the adaptive stages (above 48 DoF the exact
    // solve on the fields' factored stiffness, or GMRES on their products) use O(n) workspaces.
    let products_only = snake_simulation_with(256, Integrator::default(), |f| Box::new(ProductsOnly(f)));
    assert_ticks_do_not_allocate(products_only, "256-joint snake, stages by GMRES");
    for integrator in [Integrator::Euler { dt: 1e-4 }, Integrator::default()] {
        assert_ticks_do_not_allocate(snake_simulation(256, integrator), &format!("256-joint snake, {integrator:?}"));
        // Setup memory: the model, its workspace and the simulation's vectors are O(n), a few
        // hundred bytes per joint (poses of 96 B, axes, per-joint scalars, a 6×n Jacobian, a
        // 25-vector Krylov basis, inverse dynamics' spatial velocities, accelerations and forces;
        // the factored stiffness's 3 task rows come with the first step). A dense n×n stiffness
        // and its factors (4 matrices) would be 4·8·n = 131 kB per joint at n = 4096. Bound:
        // 5 kB per joint, 26× below the dense cost.
        let n = 4096;
        let before = pmp_testkit::bytes();
        let sim = snake_simulation(n, integrator);
        let bytes = pmp_testkit::bytes() - before;
        assert!(bytes <= 5120 * n, "{integrator:?}: {n}-joint setup allocated {bytes} bytes ({} per joint)", bytes / n);
        drop(sim);
    }
}

#[test]
fn obstacle_fields_do_not_allocate() {
    // The paper arm (URDF, with its collision shapes) reaching past a ball on its free path
    // (tests/obstacle_avoidance.rs: the hand passes within 2–4 cm of it) and above a floor, with
    // the hull model and with the capsule model, under both integrators.
    use pmp_collide::{Barrier, CollisionModel, Obstacle, ObstacleField, World};
    let robot = pmp_urdf::Robot::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/robots/paper_arm.urdf")).unwrap();
    let robot = robot.chain(robot.root(), "hand_tip").unwrap();
    let collision = CollisionModel::from_robot(&robot).unwrap();
    let mut world = World::new();
    world.add(Obstacle::ball("ball", 0.05, nalgebra::Point3::new(0.16, -0.46, 0.92)).unwrap()).unwrap();
    world.add(Obstacle::half_space("floor", Vector3::z(), -0.3).unwrap()).unwrap();
    let world = std::sync::Arc::new(world);
    let barrier = Barrier::new(0.08, 1.0).unwrap();
    for capsules in [false, true] {
        for integrator in [Integrator::default(), Integrator::Euler { dt: 1e-4 }] {
            let model = robot.model().clone();
            let hand = model.frame_id("hand_tip").unwrap();
            let q0: Vec<f64> = START_DEG.iter().map(|d| d.to_radians()).collect();
            let mut scene = Scene::new();
            let body = scene.add_body("arm", model, q0).unwrap();
            let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
            let goal = Vector3::new(0.3, -0.45, 0.55);
            scene.add_field(body, gate, PositionField::reach(hand, goal, gate, 1.0, 50.0).unwrap()).unwrap();
            scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
            let field = if capsules {
                ObstacleField::capsules(&collision, world.clone(), barrier)
            } else {
                ObstacleField::new(&collision, world.clone(), barrier)
            };
            scene.add_field(body, gate, field).unwrap();
            let sim = Simulation::new(scene, integrator).unwrap();
            assert_ticks_do_not_allocate(sim, &format!("obstacles (capsules {capsules}), {integrator:?}"));
        }
    }
}

#[test]
fn self_collision_and_body_coupling_do_not_allocate() {
    // The humanoid's two hands swapping places (its arms cross, the self-collision field keeps
    // them apart), and two paper arms (URDF, with collision
    // shapes) reaching for one point (the body–body coupling keeps them apart, their stages
    // factored together), under both integrators. Each run is checked to have engaged its field.
    use pmp_collide::{Barrier, BodyCollisionField, CollisionModel, SelfCollisionField};
    // A wide influence (25 cm): the fields must be engaged over much of the counted ticks.
    let barrier = Barrier::new(0.25, 0.2).unwrap();
    let humanoid = pmp_urdf::Robot::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/robots/humanoid.urdf")).unwrap();
    let humanoid =
        humanoid.select(&pmp_urdf::Selection::new("pelvis").tip("right_hand_tip").tip("left_hand_tip")).unwrap();
    let collision = CollisionModel::from_robot(&humanoid).unwrap();
    let model = humanoid.model().clone();
    let q0 = model.mid_configuration();
    let field = SelfCollisionField::new(&collision, &model, &q0, barrier).unwrap();
    for integrator in [Integrator::default(), Integrator::Euler { dt: 1e-4 }] {
        let mut scene = Scene::new();
        let body = scene.add_body("humanoid", model.clone(), q0.clone()).unwrap();
        // The fields' ticks are what is counted: the URDF's rate limits (whose timing would
        // cost a dozen covert runs of the self-collision field in a debug build) are left out.
        scene.set_limits(body, pmp::synergy::RateLimits::default()).unwrap();
        let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
        let mut data = pmp::chain::Data::new(&model);
        data.update(&model, &q0).unwrap();
        let (r, l) = (model.frame_id("right_hand_tip").unwrap(), model.frame_id("left_hand_tip").unwrap());
        // Crossing: each hand to where the other starts.
        let (pr, pl) = (data.frame_position(r).coords, data.frame_position(l).coords);
        for (hand, goal) in [(r, pl), (l, pr)] {
            scene.add_field(body, gate, PositionField::reach(hand, goal, gate, 1.0, 50.0).unwrap()).unwrap();
        }
        scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
        scene.add_field(body, gate, field.clone()).unwrap();
        let sim = Simulation::new(scene, integrator).unwrap();
        let closest = assert_ticks_do_not_allocate_watching(sim, &format!("self-collision, {integrator:?}"), |sim| {
            let mut d = pmp::chain::Data::new(&model);
            d.update(&model, sim.q(0)).unwrap();
            field.clearance(&pmp::field::State { model: &model, data: &d, q: sim.q(0) }).unwrap().distance
        });
        assert!(closest < 0.25, "self-collision, {integrator:?}: the field never engaged ({closest} m)");
    }

    let arm = pmp_urdf::Robot::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/robots/paper_arm.urdf")).unwrap();
    let arm = arm.chain(arm.root(), "hand_tip").unwrap();
    let collision = CollisionModel::from_robot(&arm).unwrap();
    let field = BodyCollisionField::new(&collision, &collision, barrier);
    let q0: Vec<f64> = START_DEG.iter().map(|d| d.to_radians()).collect();
    let models = [0.2, -0.2].map(|x| arm.model().placed_at(&Pose::translation(x, 0.0, 0.0)));
    for integrator in [Integrator::default(), Integrator::Euler { dt: 1e-4 }] {
        let mut scene = Scene::new();
        let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
        let mut ids = Vec::new();
        for (name, model) in ["right", "left"].iter().zip(&models) {
            let hand = model.frame_id("hand_tip").unwrap();
            let body = scene.add_body(name, model.clone(), q0.clone()).unwrap();
            scene.set_limits(body, pmp::synergy::RateLimits::default()).unwrap();
            let goal = Vector3::new(0.0, -0.6, 0.35);
            scene.add_field(body, gate, PositionField::reach(hand, goal, gate, 1.0, 50.0).unwrap()).unwrap();
            ids.push(body);
        }
        let c = scene.add_coupling(ids[0], ids[1], gate, field.clone()).unwrap();
        // Both hands are sent to one goal. Paced, the barrier yields at the deadline and the
        // hands end touching, where parry's penetration query (EPA) allocates; Eq. 11's shared
        // gate keeps them at the compromise, clear, and the ticks are what is measured here.
        scene.set_coupling_gating(c, pmp::field::Gating::Shared).unwrap();
        let sim = Simulation::new(scene, integrator).unwrap();
        let closest = assert_ticks_do_not_allocate_watching(sim, &format!("two arms, {integrator:?}"), |sim| {
            let (mut da, mut db) = (pmp::chain::Data::new(&models[0]), pmp::chain::Data::new(&models[1]));
            da.update(&models[0], sim.q(0)).unwrap();
            db.update(&models[1], sim.q(1)).unwrap();
            let sa = pmp::field::State { model: &models[0], data: &da, q: sim.q(0) };
            let sb = pmp::field::State { model: &models[1], data: &db, q: sim.q(1) };
            field.clearance(&sa, &sb).unwrap().distance
        });
        assert!(closest < 0.25, "two arms, {integrator:?}: the coupling never engaged ({closest} m)");
    }
}

/// As `assert_ticks_do_not_allocate`, counting only the ticks themselves: every 10 ticks,
/// outside the count, `watch` looks at the state. Returns the smallest value it saw.
fn assert_ticks_do_not_allocate_watching(mut sim: Simulation, what: &str, watch: impl Fn(&Simulation) -> f64) -> f64 {
    sim.fit(&RunOptions::default()).unwrap();
    sim.step(1e-3).unwrap();
    let mut smallest = watch(&sim);
    let mut count = 0;
    for k in 0..1100 {
        let before = pmp_testkit::allocations();
        sim.step(1e-3).unwrap();
        count += pmp_testkit::allocations() - before;
        if k % 10 == 9 {
            smallest = smallest.min(watch(&sim));
        }
    }
    assert_eq!(count, 0, "{what}: {count} allocations in 1100 control ticks");
    assert!(sim.time() > 1.0 && sim.stats().evaluations > 100, "{what}: the ticks did integrate");
    smallest
}

#[test]
fn learned_fields_do_not_allocate() {
    // A learned position field (Eqs. A18, A23) and a learned pose field (A29–A30 through a
    // rotation network), with range of motion, on the paper arm, under one gate, for both
    // integrators. The networks are briefly trained: allocation does not depend on weights.
    use pmp_neural::{Babbling, LearnedPoseField, LearnedPositionField, ModelSource, Output, Training};
    use std::sync::Arc;
    let learn = |output| {
        let mut arm = ModelSource::new(Model::paper_arm(), "hand_tip", output).unwrap();
        let data = Babbling { samples: 300, ..Babbling::default() }.run(&mut arm).unwrap();
        let training = Training { hidden: vec![16, 16], adam_epochs: 2, iterations: 5, ..Training::default() };
        Arc::new(training.train(&data).unwrap())
    };
    let (position, rotation) = (learn(Output::Position), learn(Output::Rotation));
    for integrator in [Integrator::default(), Integrator::Euler { dt: 1e-4 }] {
        let mut scene = Scene::new();
        let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
        let q0: Vec<f64> = START_DEG.iter().map(|d: &f64| d.to_radians()).collect();
        let goal = Vector3::from_column_slice(&position.predict(&q0)) + Vector3::new(0.2, -0.3, -0.2);
        let body = scene.add_body("arm", Model::paper_arm(), q0).unwrap();
        scene
            .add_field(body, gate, LearnedPositionField::reach(position.clone(), goal, gate, 1.0, 50.0).unwrap())
            .unwrap();
        let turn = nalgebra::Rotation3::from_euler_angles(0.2, -0.1, 0.3);
        scene
            .add_field(body, gate, LearnedPoseField::reach(rotation.clone(), &turn, gate, 1.0, 15.0).unwrap())
            .unwrap();
        scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
        assert_ticks_do_not_allocate(
            Simulation::new(scene, integrator).unwrap(),
            &format!("learned fields, {integrator:?}"),
        );
    }
}

#[test]
fn controller_ticks_do_not_allocate() {
    // The control loop around a reach with rate limits (so that it is timed to them, its
    // commands clamped when needed): after `Controller::new` (planning), ticks allocate nothing,
    // with a robot that lags and pulls the model.
    use pmp::synergy::{Controller, ControllerOptions, RateLimits};
    let limits = RateLimits { velocity: Some(vec![1.5; 7]), acceleration: Some(vec![10.0; 7]), ..Default::default() };
    let mut scene = Scene::new();
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    let q0: Vec<f64> = START_DEG.iter().map(|d| d.to_radians()).collect();
    let body = scene.add_body("arm", arm, q0).unwrap();
    scene.set_limits(body, limits).unwrap();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
    scene
        .add_field(body, gate, PositionField::reach(hand, Vector3::new(-0.1, -0.45, 0.1), gate, 1.0, 50.0).unwrap())
        .unwrap();
    scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
    let sim = Simulation::new(scene, Integrator::default()).unwrap();
    let mut controller = Controller::new(sim, ControllerOptions::default()).unwrap();
    let mut measured = controller.simulation().q(0).to_vec();
    let before = pmp_testkit::allocations();
    for _ in 0..1500 {
        let command = controller.tick(&measured, None).unwrap();
        for (m, c) in measured.iter_mut().zip(command.q) {
            *m += 0.1 * (c - *m);
        }
    }
    let count = pmp_testkit::allocations() - before;
    assert_eq!(count, 0, "{count} allocations in 1500 controller ticks");
    assert!(controller.pulled() > 0 && controller.time() > 1.0);
}
