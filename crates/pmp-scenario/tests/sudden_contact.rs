//! An obstacle that jumps into the arm: a ball teleported (in 0.1 ms) into the Panda's forearm
//! in mid-gesture. The barrier's force is at its ceiling there (10⁸ k, the link inside the
//! ball), and before the speed ceiling it flung the joints at 160 rad/s. Now every joint speed
//! stays under its ceiling in gesture time (`pmp_synergy::SPEED_CEILING_FACTOR`× the URDF's
//! velocity limit, or `DEFAULT_SPEED_CEILING` without one), the report says when the ceiling
//! was hit, and the gesture still ends, under both integrators.

use std::path::Path;

use pmp_chain::{Data, Model};
use pmp_scenario::{ScenarioRun, run_str};
use pmp_synergy::{DEFAULT_SPEED_CEILING, SPEED_CEILING_FACTOR};

/// The URDF's velocity limits (rad/s).
const VELOCITY: [f64; 7] = [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61];
const TELEPORT: f64 = 0.5;

fn scenario(limits: &str, integrator: &str, ball: &str) -> String {
    format!(
        r#"
record_interval = 0.001
timing = "as_built"
{integrator}

[[bodies]]
name = "panda"
robot = "robots/panda.urdf"
base = "panda_link0"
tip = "panda_link8"
q0_deg = [0, -45, 0, -135, 0, 90, 45]
{limits}

[[gates]]
name = "reach"
duration = 1.5

[[tasks]]
name = "flange"
body = "panda"
kind = "position"
frame = "panda_link8"
goal_offset = [0.15, 0.45, -0.35]
gate = "reach"
{ball}
"#
    )
}

fn run(text: &str) -> ScenarioRun {
    run_str(text, &Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")).unwrap()
}

/// The forearm's middle (between the origins of links 4 and 5) at `t` of a run.
fn forearm_at(run: &ScenarioRun, t: f64) -> [f64; 3] {
    let model: &Model = &run.simulation.scene().bodies()[0].model;
    let sample = run.outcome.record.samples.iter().min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs())).unwrap();
    let mut data = Data::new(model);
    data.update(model, &sample.bodies[0].q).unwrap();
    let p = |name: &str| data.frame_position(model.frame_id(name).unwrap());
    let m = nalgebra::center(&p("panda_link4"), &p("panda_link5"));
    [m.x, m.y, m.z]
}

/// A 6 cm ball far away until `TELEPORT`, then (0.1 ms later) at `at`, with the obstacles task.
fn ball(at: [f64; 3]) -> String {
    let (t1, t2) = (TELEPORT, TELEPORT + 1e-4);
    format!(
        r#"
[[obstacles]]
name = "ball"
shape = "sphere"
radius = 0.06
waypoints = [[0.0, 3.0, 3.0, 3.0], [{t1}, 3.0, 3.0, 3.0], [{t2}, {}, {}, {}], [2.0, {}, {}, {}]]

[[tasks]]
name = "ball"
body = "panda"
kind = "obstacles"
gate = "reach"
influence = 0.1
"#,
        at[0], at[1], at[2], at[0], at[1], at[2]
    )
}

/// The largest |q̇ᵢ| / ceilingᵢ over the record, by central differences of the 1 ms samples
/// (a difference quotient is an average of q̇ over 2 ms: never above the largest |q̇|).
fn worst_speed_over(run: &ScenarioRun, ceiling: &[f64; 7]) -> (f64, f64) {
    let s = &run.outcome.record.samples;
    let mut worst = (0.0_f64, 0.0);
    for k in 1..s.len() - 1 {
        let h = s[k + 1].t - s[k - 1].t;
        for (j, c) in ceiling.iter().enumerate() {
            let v = (s[k + 1].bodies[0].q[j] - s[k - 1].bodies[0].q[j]) / h;
            if v.abs() / c > worst.0 {
                worst = (v.abs() / c, s[k].t);
            }
        }
    }
    worst
}

/// Whether the speed ceiling must bend the flow after the teleport: the adaptive integrator
/// follows the barrier's force (10⁸ k) as it is, and without the ceiling would fling the
/// joints; forward Euler saturates each gate at the flow's stiffest rate (its stability bound,
/// `sim/euler.rs`), which already bounds every step, so its flow may stay under the ceiling.
#[derive(Clone, Copy, PartialEq)]
enum Bent {
    Must,
    May,
}

fn check(name: &str, limits: &str, integrator: &str, ceiling: [f64; 7], bent: Bent) {
    let free = run(&scenario(limits, integrator, ""));
    let at = forearm_at(&free, TELEPORT);
    let hit = run(&scenario(limits, integrator, &ball(at)));
    let body = &hit.outcome.report.bodies[0];
    let (worst, when) = worst_speed_over(&hit, &ceiling);
    let flange = &hit.outcome.report.tasks[0];
    println!(
        "{name}: ball at {at:?}; ceiling hit {:?} s; peak speed/ceiling {worst:.3} at {when:.3} s; flange error \
         {:.3} m, reached {}",
        body.speed_ceiling, flange.error, flange.reached
    );
    // The soft ceiling never lets a speed reach it (f(r) < 1 for every r).
    assert!(worst < 1.0, "{name}: {worst} at {when}");
    match body.speed_ceiling {
        // It bent the flow just after the teleport (the first evaluation there, at most one
        // step of the integrator late: Euler's 0.1 ms, the adaptive one's few ms).
        Some((first, _)) => assert!((TELEPORT..TELEPORT + 0.01).contains(&first), "{name}: first {first}"),
        // Not bent: then no evaluation's speed passed half the ceiling, where bending starts,
        // and no recorded one either (a difference quotient averages the flow).
        None => {
            assert!(bent == Bent::May, "{name}: the ceiling was hit and the report says so");
            assert!(worst <= 0.5, "{name}: {worst} with no hit reported");
        }
    }
    // And the free gesture never neared it (its peak stays below half the ceiling).
    assert!(free.outcome.report.bodies[0].speed_ceiling.is_none(), "{name}: free run");
    // The ball stays in the forearm: the flange cannot get there, and the report says so.
    assert!(!flange.reached && flange.error > flange.tolerance, "{name}: {flange:?}");
    // The gesture ends: the run reaches the deadline with finite postures.
    assert!(hit.outcome.report.final_time >= 1.5 - 1e-9);
    assert!(body.q.iter().all(|x| x.is_finite()));
}

const URDF_LIMITS: &str = "";
const NO_LIMITS: &str = "[bodies.limits]\nurdf = false";

#[test]
fn a_ball_teleported_into_the_forearm_keeps_the_speeds_under_the_ceiling_adaptive() {
    check("adaptive, URDF velocities", URDF_LIMITS, "", VELOCITY.map(|v| SPEED_CEILING_FACTOR * v), Bent::Must);
    check("adaptive, no limits", NO_LIMITS, "", [DEFAULT_SPEED_CEILING; 7], Bent::Must);
}

#[test]
fn a_ball_teleported_into_the_forearm_keeps_the_speeds_under_the_ceiling_euler() {
    let euler = "[integrator]\nkind = \"euler\"\ndt = 1e-4";
    check("Euler, URDF velocities", URDF_LIMITS, euler, VELOCITY.map(|v| SPEED_CEILING_FACTOR * v), Bent::May);
}

/// The same ball inside the forearm from the start is refused when the scenario is built, by
/// the obstacle's key and with the link: a barrier cannot push a link out of an obstacle it
/// starts inside (its normal flips as the link moves; a pole through a Panda's base ran for
/// minutes in issue 25's campaign). A ball only touching nothing at the start builds.
#[test]
fn a_ball_inside_the_forearm_at_the_start_is_refused() {
    let free = run(&scenario(URDF_LIMITS, "", ""));
    let start = forearm_at(&free, 0.0);
    let inside = format!(
        "[[obstacles]]\nname = \"ball\"\nshape = \"sphere\"\nradius = 0.06\ntranslation = [{}, {}, {}]\n\n\
         [[tasks]]\nname = \"ball\"\nbody = \"panda\"\nkind = \"obstacles\"\ngate = \"reach\"\ninfluence = 0.1\n",
        start[0], start[1], start[2]
    );
    let text = scenario(URDF_LIMITS, "", &inside);
    let error = run_str(&text, &Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")).err().expect("refused");
    let message = error.to_string();
    println!("{message}");
    assert!(
        message.contains("obstacles[0]") && message.contains("at the start") && message.contains("panda_link"),
        "{message}"
    );
    // Moved 0.5 m aside, the same ball builds and runs.
    let aside = inside.replace(&format!("translation = [{}", start[0]), &format!("translation = [{}", start[0] + 0.5));
    assert!(run_str(&scenario(URDF_LIMITS, "", &aside), &Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")).is_ok());
}
