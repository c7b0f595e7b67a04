//! Bimanual reach on a shared torso: `robots/humanoid.urdf`, one body from
//! the pelvis to both hands (3 torso + 2 × 7 arm joints), one PositionField per hand, each
//! with its own goal, and range of motion, all bound to ONE gate (Eq. 18).
//!
//! `cargo run --release --example bimanual_humanoid`

use nalgebra::Vector3;
use pmp::chain::Model;
use pmp::field::{PositionField, RangeOfMotion};
use pmp::figures::arrival_time;
use pmp::synergy::{Gate, Integrator, RunOptions, Scene, Simulation};
use pmp_urdf::{Robot, Selection};

mod common;
use common::plot;

const URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/humanoid.urdf");
const TIPS: [&str; 2] = ["right_hand_tip", "left_hand_tip"];
/// Pelvis frame: x right, y backward, z down; shoulders at (±0.2, 0, −0.45). Both goals lie in
/// front of the body (−y), the right one low, the left one at pelvis height, 1.1 and 0.85 m from
/// their shoulders. Even without range of motion their reach keeps every joint ≥ 13° inside its
/// range (checked: the closer goals we tried first made the torso lean past its roll limit).
const GOALS: [[f64; 3]; 2] = [[0.3, -0.6, 0.45], [-0.3, -0.75, 0.0]];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = Robot::from_file(URDF)?;
    let model: Model = robot.select(&Selection::new("pelvis").tip(TIPS[0]).tip(TIPS[1]))?.model().clone();
    println!("{}: {} DoF from `pelvis` to {TIPS:?}", robot.name(), model.dof());
    // Torso upright; right arm as in Figs. 6–9, left arm raised as in Fig. 7 (different starts).
    let deg = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 30.0, 0.0, 0.0, 0.0, 0.0, 10.0, 50.0, 80.0, 0.0, 0.0, 0.0];
    let q0: Vec<f64> = deg.iter().map(|d: &f64| d.to_radians()).collect();

    let mut scene = Scene::new();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0)?);
    let tips = [model.frame_id(TIPS[0])?, model.frame_id(TIPS[1])?];
    let body = scene.add_body("humanoid", model, q0)?;
    for (i, name) in ["right_hand", "left_hand"].iter().enumerate() {
        let field = PositionField::reach(tips[i], Vector3::from(GOALS[i]), gate, 1.0, 50.0)?.named(name);
        scene.add_field(body, gate, field)?;
    }
    scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0)?)?;
    let clock = std::time::Instant::now();
    let o = Simulation::new(scene, Integrator::default())?
        .run(&RunOptions { record_interval: Some(0.0005), ..Default::default() })?;
    let elapsed = clock.elapsed();

    let (t, er, el) = (o.record.times(), o.record.task_errors(0), o.record.task_errors(1));
    println!("start distance to goal: right {:.4} m, left {:.4} m", er[0], el[0]);
    for task in &o.report.tasks[..2] {
        println!("final error {:<10} {:.3e} m   (target: ≤ 1e-3 m)", task.field, task.error);
    }
    let (a, b) = (arrival_time(&o.record, 0, 0.01), arrival_time(&o.record, 1, 0.01));
    println!("1 % arrival: right {a:.5} s, left {b:.5} s, |Δ| = {:.3} ms   (target: ≤ 1 ms)", (a - b).abs() * 1e3);
    println!(
        "within limits: {} (worst excursion {:.3}°); {} evaluations, {:.1} ms wall",
        o.report.within_limits,
        o.report.max_limit_violation().to_degrees(),
        o.report.stats.evaluations,
        elapsed.as_secs_f64() * 1e3
    );
    let q = &o.report.bodies[0].q;
    println!(
        "final torso (yaw, pitch, roll): ({:.2}°, {:.2}°, {:.2}°)",
        q[0].to_degrees(),
        q[1].to_degrees(),
        q[2].to_degrees()
    );
    let (sr, sl) = (o.record.task_speeds(0), o.record.task_speeds(1));
    plot("distance to goal vs time", ("t (s)", "distance (m)"), &[("right", 'r', &t, &er), ("left", 'l', &t, &el)]);
    // The real-time speed Γ·|J C τ| is dominated near the deadline by Γ ~ 3/(T − t) times the
    // tiny residual torque: plot the first 99 % of the gesture.
    let n = t.iter().take_while(|&&x| x <= 0.99).count();
    plot(
        "hand speed vs time",
        ("t (s)", "speed (m/s)"),
        &[("right", 'r', &t[..n], &sr[..n]), ("left", 'l', &t[..n], &sl[..n])],
    );
    Ok(())
}
