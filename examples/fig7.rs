//! Fig. 7: both arms under ONE gate, hands starting at different distances from one shared
//! goal: they arrive together.
//!
//! `cargo run --release --example fig7`

use pmp::figures::{arrival_time, fig7};
use pmp::synergy::Integrator;

mod common;
use common::plot;

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    println!("Fig. 7 — bimanual reach to one goal, shoulders at x = ±0.2 m, one gate (T = 1 s)");
    let mut first = None;
    for (name, integrator) in [("adaptive", Integrator::default()), ("Euler 1e-4", Integrator::Euler { dt: 1e-4 })] {
        let clock = std::time::Instant::now();
        let o = fig7(integrator)?;
        let ms = clock.elapsed().as_secs_f64() * 1e3;
        let (er, el) = (o.record.task_errors(0), o.record.task_errors(1));
        let (a, b) = (arrival_time(&o.record, 0, 0.01), arrival_time(&o.record, 1, 0.01));
        println!("  {name:<11} start distances: right {:.3} m, left {:.3} m (target: differ by > 0.1 m)", er[0], el[0]);
        println!(
            "  {name:<11} 1 % arrival: right {a:.4} s, left {b:.4} s, |Δ| {:.3} ms (target: ≤ 1 ms); \
             final errors {:.1e}, {:.1e} m (target: ≤ 1e-3 m); {ms:.1} ms",
            (a - b).abs() * 1e3,
            o.report.tasks[0].error,
            o.report.tasks[1].error
        );
        first.get_or_insert(o);
    }
    let o = first.ok_or("no run")?;
    let t = o.record.times();
    let (er, el) = (o.record.task_errors(0), o.record.task_errors(1));
    plot(
        "distance to the shared goal vs time",
        ("t (s)", "distance (m)"),
        &[("right", 'r', &t, &er), ("left", 'l', &t, &el)],
    );
    // Normalised by the start distance the two curves nearly coincide: one gate, one profile.
    let (nr, nl): (Vec<f64>, Vec<f64>) = er.iter().zip(&el).map(|(r, l)| (r / er[0], l / el[0])).unzip();
    plot(
        "distance / start distance vs time",
        ("t (s)", "relative distance"),
        &[("right", 'r', &t, &nr), ("left", 'l', &t, &nl)],
    );
    Ok(())
}
