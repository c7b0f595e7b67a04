//! Fig. 8: hand to the face, which needs more elbow flexion than its range allows: without the
//! range-of-motion field (Eq. 10) the elbow overshoots its limit; with it, the joints stay
//! inside and the hand stops a little short.
//!
//! `cargo run --release --example fig8`

use pmp::figures::fig8_reach;
use pmp::synergy::Integrator;

mod common;
use common::plot;

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    println!("Fig. 8 — reach to (−0.1, −0.2, −0.1) m, with and without range of motion (K_RoM = 1, γ = 50)");
    let clock = std::time::Instant::now();
    let free = fig8_reach(false, Integrator::default()).run()?;
    let bounded = fig8_reach(true, Integrator::default()).run()?;
    let ms = clock.elapsed().as_secs_f64() * 1e3;
    println!(
        "  without RoM: worst excursion past a limit {:.2}° (target: > 10°); final error {:.2e} m",
        free.report.max_limit_violation().to_degrees(),
        free.report.tasks[0].error
    );
    println!(
        "  with RoM:    worst excursion past a limit {:.3}° (target: ≤ 1°, soft barrier); final error {:.2e} m (target: ≤ 5e-3 m)",
        bounded.report.max_limit_violation().to_degrees(),
        bounded.report.tasks[0].error
    );
    println!("  computed in {ms:.1} ms");
    let elbow = |o: &pmp::synergy::Outcome| -> Vec<f64> {
        o.record.joint_angles(0).iter().map(|q| q[3].to_degrees()).collect()
    };
    let (tf, tb) = (free.record.times(), bounded.record.times());
    let limit = vec![145.0; tf.len()];
    plot(
        "elbow flexion q4 vs time",
        ("t (s)", "q4 (deg)"),
        &[
            ("limit 145°", '-', &tf, &limit),
            ("without RoM", 'f', &tf, &elbow(&free)),
            ("with RoM", 'b', &tb, &elbow(&bounded)),
        ],
    );
    Ok(())
}
