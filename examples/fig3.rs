//! Fig. 3: two curved strokes (α = −15°) with 50 % overlap, superposed in block A (Eq. 4) as
//! displacements, against the alternative of summing two gated attractors on one point.
//!
//! `cargo run --release --example fig3`

use pmp::figures::fig3;
use pmp::synergy::analysis;

mod common;
use common::plot;

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let clock = std::time::Instant::now();
    let f = fig3()?;
    let ms = clock.elapsed().as_secs_f64() * 1e3;
    println!("Fig. 3 — strokes (0,0) → (0.2,0.2) → (0.4,0), T = 1 s each, 50 % overlap");
    println!(
        "  superposed: closest approach to via point 1   {:.4} m   (target: > 0.01 m, the corner is cut)",
        f.target1_miss_m
    );
    println!(
        "  superposed: largest speed jump / peak speed   {:.4}     (target: ≤ 0.01, smooth)",
        f.max_speed_jump_rel
    );
    println!(
        "  summed:     closest approach to via point 1   {:.2e} m (target: ≤ 1e-6 m, it stops there)",
        f.summed_target1_miss_m
    );
    println!(
        "  summed:     largest speed jump / peak speed   {:.3}     (target: ≥ 0.5, a jump)",
        f.summed_max_speed_jump_rel
    );
    println!("  superposed: final error                       {:.2e} m (target: ≤ 1e-9 m)", f.final_error_m);
    println!("  computed in {ms:.1} ms");
    let s = &f.superposed;
    let (xs, ys): (Vec<f64>, Vec<f64>) = s.path.iter().map(|p| (p.x, p.y)).unzip();
    let summed = f.summed.task_values(0);
    let (xa, ya): (Vec<f64>, Vec<f64>) = summed.iter().map(|p| (p.x, p.y)).unzip();
    plot("paths", ("x (m)", "y (m)"), &[("summed", 'o', &xa, &ya), ("superposed", '*', &xs, &ys)]);
    let ta = f.summed.times();
    // The summed attractors' speed spikes where Γ₁ diverges at t = 1 s: clip it at twice the
    // superposed peak so that both profiles stay readable.
    let peak = s.speed.iter().copied().fold(0.0, f64::max);
    let va: Vec<f64> = analysis::speed(&ta, &summed).iter().map(|v| v.min(2.0 * peak)).collect();
    plot(
        "speed vs time",
        ("t (s)", "speed (m/s)"),
        &[("summed (clipped)", 'o', &ta, &va), ("superposed", '*', &s.t, &s.speed)],
    );
    Ok(())
}
