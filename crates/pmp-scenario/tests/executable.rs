//! Gestures a robot can execute: the Franka Panda (robots/panda.urdf, with its inertials) from
//! the ready pose to a goal 0.59 m away in 1.5 s, past a ball at mid-path, past a ball crossing
//! the path at 0.6 m/s, and re-targeted in mid-gesture. Every 1 ms sample keeps the URDF's
//! velocity and effort limits and Franka's accelerations and jerks, checked here by central
//! differences of the record and by inverse dynamics, independently of the library's own check.

use std::path::Path;

use nalgebra::Vector3;
use pmp_chain::{Data, Model};
use pmp_scenario::{ScenarioRun, run_str};

const VELOCITY: [f64; 7] = [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61];
const ACCELERATION: [f64; 7] = [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0];
const JERK: [f64; 7] = [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0];
const EFFORT: [f64; 7] = [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0];

/// The Panda's reach with `extra` TOML (obstacles, tasks, events) appended.
fn panda(extra: &str) -> ScenarioRun {
    let text = format!(
        r#"
record_interval = 0.001

[[bodies]]
name = "panda"
robot = "robots/panda.urdf"
base = "panda_link0"
tip = "panda_link8"
q0_deg = [0, -45, 0, -135, 0, 90, 45]
[bodies.limits]
acceleration = [15, 7.5, 10, 12.5, 15, 20, 20]
jerk = [7500, 3750, 5000, 6250, 7500, 10000, 10000]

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

[[tasks]]
body = "panda"
kind = "range_of_motion"
gate = "reach"
{extra}
"#
    );
    run_str(&text, &Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")).unwrap()
}

/// The largest ratio to its limit of |q̇|, |q̈|, |jerk| and |τ| over every joint and 1 ms sample
/// (the record padded with its end postures: at rest before and after).
fn worst_ratios(run: &ScenarioRun) -> [f64; 4] {
    let model: &Model = &run.simulation.scene().bodies()[0].model;
    assert!(model.has_inertia(), "robots/panda.urdf carries its inertials");
    let s = &run.outcome.record.samples;
    let h = s[1].t - s[0].t;
    assert!((h - 1e-3).abs() < 1e-12, "{h}");
    let n = s.len() as isize;
    let q = |k: isize, j: usize| s[k.clamp(0, n - 1) as usize].bodies[0].q[j];
    let mut data = Data::new(model);
    let (mut tau, gravity) = (vec![0.0; 7], Vector3::new(0.0, 0.0, -9.81));
    let mut worst = [0.0_f64; 4];
    for k in 0..n {
        let v: Vec<f64> = (0..7).map(|j| (q(k + 1, j) - q(k - 1, j)) / (2.0 * h)).collect();
        let a: Vec<f64> = (0..7).map(|j| (q(k + 1, j) - 2.0 * q(k, j) + q(k - 1, j)) / (h * h)).collect();
        let jerk: Vec<f64> = (0..7)
            .map(|j| (q(k + 2, j) - 2.0 * q(k + 1, j) + 2.0 * q(k - 1, j) - q(k - 2, j)) / (2.0 * h * h * h))
            .collect();
        let posture: Vec<f64> = (0..7).map(|j| q(k, j)).collect();
        pmp_chain::rnea(model, &mut data, &posture, &v, &a, &gravity, &mut tau).unwrap();
        for j in 0..7 {
            let r = [v[j] / VELOCITY[j], a[j] / ACCELERATION[j], jerk[j] / JERK[j], tau[j] / EFFORT[j]];
            for (w, x) in worst.iter_mut().zip(r) {
                *w = w.max(x.abs());
            }
        }
    }
    worst
}

/// A ball of 8 cm placed (or moved) by `place` (`translation = …` or `waypoints = …`), with the
/// Panda's obstacles task on the reach gate (influence 10 cm).
fn ball(place: &str) -> String {
    format!(
        r#"
[[obstacles]]
name = "ball"
shape = "sphere"
radius = 0.08
{place}

[[tasks]]
name = "ball"
body = "panda"
kind = "obstacles"
gate = "reach"
influence = 0.1
"#
    )
}

fn check(name: &str, run: &ScenarioRun) {
    let report = &run.outcome.report;
    let timing = report.timing.as_ref().expect("the Panda has rate limits");
    let worst = worst_ratios(run);
    println!(
        "{name}: {:.3} s (asked 1.5, earliest {:.3}), peak/limit: velocity {:.3}, acceleration {:.3}, jerk {:.3}, effort {:.3}",
        timing.duration_s, timing.earliest_s, worst[0], worst[1], worst[2], worst[3]
    );
    // Every limit at every sample: the library's own check and this one agree on the same
    // differences, so the bound is the limit itself.
    assert!(timing.limits_kept, "{name}: {timing:?}");
    assert!(worst.iter().all(|&w| w <= 1.0), "{name}: {worst:?}");
    // On the goal, on time or late by a reported amount within 10 % of the earliest span found.
    assert!(report.reached, "{name}: {:?}", report.tasks);
    assert!((timing.late_s - (timing.duration_s - 1.5).max(0.0)).abs() < 1e-9);
    assert!(timing.duration_s <= 1.1 * timing.earliest_s.max(1.5), "{name}: {timing:?}");
    // Clear of every obstacle at every sample.
    for c in &run.clearance {
        assert_eq!(c.penetrations, 0, "{name}: {c:?}");
    }
}

#[test]
fn the_free_reach_keeps_every_limit() {
    check("free", &panda(""));
}

#[test]
fn the_reach_past_a_ball_at_mid_path_keeps_every_limit_and_ends_on_the_goal() {
    // The flange starts at (0.307, 0, 0.590); the ball sits on the straight path's midpoint.
    let run = panda(&ball("translation = [0.382, 0.225, 0.415]"));
    check("ball", &run);
    assert!(run.outcome.report.timing.as_ref().unwrap().late_s > 0.0, "the barrier's release needs a slower clock");
}

#[test]
fn the_reach_past_a_crossing_ball_keeps_every_limit() {
    // A ball crossing the path at 0.6 m/s, at the midpoint when the free gesture is there.
    let run = panda(&ball("waypoints = [[0.0, 0.382, -0.225, 0.415], [1.5, 0.382, 0.675, 0.415]]"));
    check("crossing ball", &run);
}

#[test]
fn a_retargeted_reach_keeps_every_limit() {
    let run = panda(
        r#"
[[events]]
t = 0.6
task = "flange"
goal_offset = [0.25, 0.3, -0.3]
"#,
    );
    check("retarget", &run);
}
