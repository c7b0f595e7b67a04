//! Fig. 9: position + pose (Rodrigues, Eqs. 16–17) + range of motion: the hand reaches a goal
//! position and orientation together, at the deadline.
//!
//! `cargo run --release --example fig9`

use pmp::figures::{FIG9_GOAL_DEG, fig9_reach};
use pmp::synergy::Integrator;

mod common;
use common::plot;

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    println!("Fig. 9 — goal = hand pose at q = {FIG9_GOAL_DEG:?} deg; K1 = K3 = 1, K2 = 50, K4 = 15");
    let clock = std::time::Instant::now();
    let euler = fig9_reach(Integrator::Euler { dt: 1e-4 }).run()?;
    let ms_euler = clock.elapsed().as_secs_f64() * 1e3;
    let mut reach = fig9_reach(Integrator::default());
    reach.record_interval = Some(0.001);
    let clock = std::time::Instant::now();
    let o = reach.run()?;
    let ms = clock.elapsed().as_secs_f64() * 1e3;
    // The cost measure is a covert run (no records): recording caps the steps at the interval.
    let mut covert = fig9_reach(Integrator::default());
    covert.record_interval = None;
    let c = covert.run()?;
    println!(
        "  Euler 1e-4: position error {:.2e} m (target ≤ 5e-4), pose error {:.4}° (target ≤ 0.05°), {} evaluations, {ms_euler:.1} ms",
        euler.report.tasks[0].error,
        euler.report.tasks[1].error.to_degrees(),
        euler.report.stats.evaluations
    );
    println!(
        "  adaptive:   position error {:.2e} m (target ≤ 1e-4), pose error {:.5}° (target ≤ 0.005°), within limits {}, \
         {ms:.1} ms with records every 1 ms",
        o.report.tasks[0].error,
        o.report.tasks[1].error.to_degrees(),
        o.report.within_limits
    );
    println!("  adaptive, covert (no records): {} evaluations (target ≤ 1000)", c.report.stats.evaluations);
    let (t, ep, er) = (o.record.times(), o.record.task_errors(0), o.record.task_errors(1));
    let first_below = |e: &[f64], eps: f64| e.iter().position(|&x| x <= eps).map_or(f64::NAN, |k| t[k]);
    let (p, r) = (first_below(&ep, 1e-3), first_below(&er, 0.1f64.to_radians()));
    println!(
        "  position within 1 mm at {p:.3} s, pose within 0.1° at {r:.3} s: |Δ| {:.1} ms (target: ≤ 30 ms)",
        (p - r).abs() * 1e3
    );
    let (np, nr): (Vec<f64>, Vec<f64>) = ep.iter().zip(&er).map(|(a, b)| (a / ep[0], b / er[0])).unzip();
    plot(
        "errors / start errors vs time",
        ("t (s)", "relative error"),
        &[("position", 'p', &t, &np), ("pose", 'o', &t, &nr)],
    );
    let v = o.record.task_speeds(0);
    plot("hand speed vs time", ("t (s)", "speed (m/s)"), &[("speed", '*', &t, &v)]);
    Ok(())
}
