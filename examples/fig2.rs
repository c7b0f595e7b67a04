//! Fig. 2: a point attracted by ṗ = Γ(t)·K·(P_T − p)/B (Eq. 1 gated by Eq. A1), with an
//! isotropic field (straight force lines, α = 0) and a rotated one (α = −15°, curved lines).
//!
//! `cargo run --release --example fig2`

use pmp::figures::fig2;
use pmp::synergy::Record;

mod common;
use common::plot;

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let clock = std::time::Instant::now();
    let f = fig2()?;
    let ms = clock.elapsed().as_secs_f64() * 1e3;
    println!("Fig. 2 — point reach 0.3 m along x under one gate (t0 = 0, T = 1 s), K/B = 1");
    println!(
        "  straight: max deviation / chord  {:.3e}      (expected 0: the path is the chord)",
        f.straight_max_dev_over_chord
    );
    println!(
        "  curved:   max deviation / chord  {:.5}        (closed form e^(−α·cot α)·sin|α| = {:.5}; target: within 1e-3)",
        f.curved_max_dev_over_chord, f.curved_closed_form
    );
    println!("  speed peak at                    {:.4} s     (minimum jerk: T/2 = 0.5 s)", f.peak_speed_time_s);
    println!("  final error (worse of the two)   {:.3e} m   (target: ≤ 1e-9 m)", f.final_error_m);
    println!("  computed in {ms:.1} ms");
    let xy = |r: &Record| -> (Vec<f64>, Vec<f64>) { r.task_values(0).iter().map(|p| (p.x, p.y)).unzip() };
    let ((xs, ys), (xc, yc)) = (xy(&f.straight), xy(&f.curved));
    plot("paths in the plane", ("x (m)", "y (m)"), &[("α = 0", 's', &xs, &ys), ("α = −15°", 'c', &xc, &yc)]);
    let (t, v) = (f.straight.times(), f.straight.task_speeds(0));
    plot("speed of the straight reach vs time: a minimum-jerk bell", ("t (s)", "|ṗ| (m/s)"), &[("speed", '*', &t, &v)]);
    Ok(())
}
