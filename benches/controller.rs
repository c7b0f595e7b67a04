//! One control tick of overt execution at 1 kHz ([`Controller::tick`]): the Franka Panda
//! (robots/panda.urdf, its primitive collision shapes) from the ready pose to a goal 0.59 m away
//! in 1.5 s, past one ball of 8 cm on the straight path (not crowded: one obstacle), with
//! position + range of motion + obstacle field and its rate limits on (the URDF's velocities,
//! Franka's published accelerations and jerks), timed to them (4.3 s), the robot following the
//! commands. Ticks are timed one by one over whole gestures: criterion's figure is the mean;
//! the median and the 99th percentile of the same ticks are printed from their histogram (a
//! control loop's budget is its worst ticks, not its mean).

use std::hint::black_box;
use std::sync::Arc;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use pmp_collide::{Barrier, CollisionModel, Obstacle, ObstacleField, World};
use pmp_field::{PositionField, RangeOfMotion};
use pmp_synergy::{Controller, ControllerOptions, Gate, Integrator, RateLimits, Scene, Simulation};
use pmp_urdf::Robot;

const PANDA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/panda.urdf");

fn gesture(integrator: Integrator) -> Simulation {
    let robot = Robot::from_file(PANDA).unwrap();
    let robot = robot.chain("panda_link0", "panda_link8").unwrap();
    let model = robot.model().clone();
    let flange = model.frame_id("panda_link8").unwrap();
    let q0 = vec![0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let mut data = pmp_chain::Data::new(&model);
    data.update(&model, &q0).unwrap();
    let start = data.frame_position(flange).coords;
    let goal = start + Vector3::new(0.15, 0.45, -0.35);
    let mut world = World::new();
    world.add(Obstacle::ball("ball", 0.08, nalgebra::Point3::from(0.5 * (start + goal))).unwrap()).unwrap();
    let collision = CollisionModel::from_robot(&robot).unwrap();
    let mut scene = Scene::new();
    let body = scene.add_body("panda", model.clone(), q0).unwrap();
    let mut limits = RateLimits::of_model(&model);
    limits.acceleration = Some(vec![15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]);
    limits.jerk = Some(vec![7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0]);
    scene.set_limits(body, limits).unwrap();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.5).unwrap());
    scene.add_field(body, gate, PositionField::reach(flange, goal, gate, 1.0, 50.0).unwrap()).unwrap();
    scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
    let field = ObstacleField::new(&collision, Arc::new(world), Barrier::new(0.1, 1.0).unwrap());
    scene.add_field(body, gate, field).unwrap();
    Simulation::new(scene, integrator).unwrap()
}

fn bench(c: &mut Criterion) {
    // The default adaptive integrator (one Rosenbrock step per tick), and the paper's Euler at
    // the tick (one evaluation per tick, its Γ saturated near the deadline).
    for (name, integrator) in [("adaptive", Integrator::default()), ("euler", Integrator::Euler { dt: 1e-3 })] {
        let mut ticks: Vec<u64> = Vec::new();
        let mut controller = Controller::new(gesture(integrator), ControllerOptions::default()).unwrap();
        let mut measured = controller.simulation().q(0).to_vec();
        c.bench_function(&format!("controller/tick/panda-ball-limits/{name}"), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    if controller.time() > controller.duration() {
                        // A new gesture (planning, outside the timing).
                        controller = Controller::new(gesture(integrator), ControllerOptions::default()).unwrap();
                        measured = controller.simulation().q(0).to_vec();
                    }
                    let started = Instant::now();
                    let command = controller.tick(black_box(&measured), None).unwrap();
                    let elapsed = started.elapsed();
                    measured.copy_from_slice(command.q);
                    total += elapsed;
                    ticks.push(elapsed.as_nanos() as u64);
                }
                total
            })
        });
        ticks.sort_unstable();
        let at = |p: f64| ticks[((ticks.len() - 1) as f64 * p) as usize] as f64 / 1e3;
        eprintln!(
            "controller/tick/panda-ball-limits/{name}: {} ticks, median {:.2} µs, p90 {:.2} µs, p99 {:.2} µs, max {:.1} µs, gesture {:.3} s",
            ticks.len(),
            at(0.5),
            at(0.9),
            at(0.99),
            at(1.0),
            controller.duration()
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
