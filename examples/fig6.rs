//! Fig. 6: reach of the 7-DoF arm, position field only (K1 = 1, K2 = 50, C = I, T = 1 s), to a
//! goal 1.04 m from the hand: a bell-shaped speed profile, on time.
//!
//! `cargo run --release --example fig6`

use pmp::chain::Model;
use pmp::figures::{fig6_reach, hand_position};
use pmp::synergy::{Integrator, analysis};

mod common;
use common::plot;

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    println!("Fig. 6 — position reach of the paper arm, goal 1.04 m away, T = 1 s");
    let reach = fig6_reach(Integrator::default());
    let start = hand_position(&Model::paper_arm(), &reach.q0);
    println!("  start distance {:.4} m (target: 1.04 m)", (reach.goal - start).norm());
    let mut adaptive = None;
    for (name, integrator, bound) in
        [("adaptive", Integrator::default(), "≤ 1e-6 m"), ("Euler 1e-4", Integrator::Euler { dt: 1e-4 }, "≤ 1e-4 m")]
    {
        let clock = std::time::Instant::now();
        let o = fig6_reach(integrator).run()?;
        let ms = clock.elapsed().as_secs_f64() * 1e3;
        let (t, v) = (o.record.times(), o.record.task_speeds(0));
        println!(
            "  {name:<11} final error {:.2e} m (target {bound}); speed peak at {:.3} s (target: 0.4–0.6); \
             maxima {} (target: 1); {} evaluations, {ms:.1} ms",
            o.report.tasks[0].error,
            analysis::peak_time(&t, &v),
            analysis::count_peaks(&v, 0.01),
            o.report.stats.evaluations
        );
        adaptive.get_or_insert(o);
    }
    let o = adaptive.ok_or("no run")?;
    let (t, v, e) = (o.record.times(), o.record.task_speeds(0), o.record.task_errors(0));
    plot("hand speed vs time (adaptive)", ("t (s)", "speed (m/s)"), &[("speed", '*', &t, &v)]);
    plot("distance to the goal vs time", ("t (s)", "distance (m)"), &[("distance", '*', &t, &e)]);
    Ok(())
}
