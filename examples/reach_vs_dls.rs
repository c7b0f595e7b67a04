//! PMP covert reaching against the classical damped-least-squares baseline on the same 1000
//! random reachable Panda pose targets, from the middle of the joint ranges, one thread.
//!
//! "Reached" is the same test for both: position ≤ 1e-4 m, orientation ≤ 1e-3 rad, every joint
//! inside its limits (DLS clamps to the limits at every iteration, so it never leaves them).
//!
//! `cargo run --release --example reach_vs_dls [-- COUNT]`

use std::time::Instant;

use pmp::chain::Pose;
use pmp_baseline::{DlsOptions, DlsSolver};
use pmp_reach::{ReachOptions, Reacher, Summary, median, percentile};
use pmp_urdf::Robot;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let count: usize = std::env::args().nth(1).map_or(Ok(1000), |a| a.parse())?;
    let robot = Robot::from_file("robots/panda.urdf")?;
    let chain = robot.chain("panda_link0", "panda_link8")?;
    let model = chain.model().clone();
    let tip = model.frame_id("panda_link8")?;

    let reacher = Reacher::new(model.clone(), "panda_link8", ReachOptions::default())?;
    let targets = reacher.random_targets(count, 1)?;
    let pmp = reacher.reach_sequential(&targets);
    let summary = Summary::of(&pmp);
    let single = Reacher::new(model.clone(), "panda_link8", ReachOptions { attempts: 1, ..ReachOptions::default() })?;
    let single = Summary::of(&single.reach_sequential(&targets));

    // DLS: λ = 0.05, α = 1, up to 200 iterations to 1e-4 (m and rad), from the same start.
    let mut dls = DlsSolver::new(model.clone(), tip, DlsOptions::default())?;
    let q0 = model.mid_configuration();
    let (mut reached, mut micros) = (0, Vec::with_capacity(count));
    for target in &targets {
        let rotation = target.target_rotation().expect("pose targets");
        let goal = Pose::from_parts(target.target_position().into(), rotation);
        let start = Instant::now();
        let solution = dls.solve(&goal, &q0, 200, 1e-4)?;
        micros.push(start.elapsed().as_secs_f64() * 1e6);
        let e = solution.final_error();
        reached += usize::from(e.position <= 1e-4 && e.orientation <= 1e-3);
    }

    println!("{count} random reachable Panda pose targets from mid-range, one thread:");
    println!(
        "  PMP reach (defaults)   {:5.1} % reached, median {:6.1} µs, p95 {:7.1} µs",
        100.0 * summary.success_rate,
        summary.median_micros,
        summary.p95_micros
    );
    println!(
        "  PMP, one gesture only  {:5.1} % reached, median {:6.1} µs, p95 {:7.1} µs",
        100.0 * single.success_rate,
        single.median_micros,
        single.p95_micros
    );
    println!(
        "  DLS (λ 0.05, ≤ 200 it) {:5.1} % reached, median {:6.1} µs, p95 {:7.1} µs",
        100.0 * reached as f64 / count as f64,
        median(&micros),
        percentile(&micros, 95.0)
    );
    Ok(())
}
