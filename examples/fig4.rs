//! Fig. 4: twelve overlapping curved strokes (a seeded scribble) and the two-thirds power law
//! v = γ·c^(−1/3) that emerges from stroke superposition.
//!
//! `cargo run --release --example fig4`

use pmp::figures::fig4;

mod common;
use common::plot;

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let clock = std::time::Instant::now();
    let f = fig4()?;
    let ms = clock.elapsed().as_secs_f64() * 1e3;
    println!("Fig. 4 — 12 strokes of 0.5 s, 50 % overlap, via points at ±5 cm with 1 cm jitter (seeded)");
    println!(
        "  power-law slope of log v on log c   {:.4}   (two-thirds law: −1/3; target: within [−0.36, −0.28])",
        f.fit.slope
    );
    println!("  correlation r(log c, log v)         {:.4}   (target: ≤ −0.9)", f.fit.r);
    println!("  samples in the fit                  {}      (target: > 1000)", f.fit.samples);
    println!("  correlation r(c, v)                 {:.4}   (target: < −0.3)", f.r_c_v);
    println!("  computed in {ms:.1} ms");
    let s = &f.strokes;
    let (x, y): (Vec<f64>, Vec<f64>) = s.path.iter().map(|p| (p.x, p.y)).unzip();
    plot("the scribble", ("x (m)", "y (m)"), &[("path", '*', &x, &y)]);
    plot("speed vs time", ("t (s)", "speed (m/s)"), &[("speed", '*', &s.t, &s.speed)]);
    let (lc, lv): (Vec<f64>, Vec<f64>) = f
        .curvature
        .iter()
        .zip(&s.speed)
        .filter(|(c, v)| **c > 0.0 && **v > 0.0)
        .map(|(c, v)| (c.log10(), v.log10()))
        .unzip();
    plot("log speed vs log curvature", ("log10 c (1/m)", "log10 v (m/s)"), &[("samples", '.', &lc, &lv)]);
    Ok(())
}
