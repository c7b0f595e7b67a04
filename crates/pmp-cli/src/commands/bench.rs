//! `pmp bench scaling [--dof 7,16,…,4096] [--json] [--min-time-ms M]`: the step cost of PMP and
//! of a damped least-squares baseline on synthetic snakes, and the log-log slope of each.
//! `pmp bench scaling --solve [--dof 16,64,256,1024] [--targets N]`: the time to solution of
//! both, reach by reach.
//!
//! The subjects and the timing loop are `pmp_baseline::scaling`'s and `pmp_baseline::solve`'s,
//! the same ones `benches/scaling.rs` uses, so the command and the criterion bench measure the
//! same thing.

use std::fmt::Write as _;
use std::time::Duration;

use pmp_baseline::Form;
use pmp_baseline::scaling::{DlsScaling, PmpScaling, SCALING_DOFS, loglog_slope, measure};
use pmp_baseline::solve::{SOLVE_DOFS, Solve, SolveTask};
use serde::Serialize;

use crate::CliError;
use crate::output::emit;

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    what: What,
}

#[derive(clap::Subcommand)]
enum What {
    /// ns per step (or, with --solve, time to solution) of PMP and of DLS on spatial snakes of
    /// each DoF, and each log-log slope.
    #[command(long_about = SCALING_ABOUT)]
    Scaling(ScalingArgs),
}

const SCALING_ABOUT: &str = "\
ns per step of PMP and of a damped least-squares (DLS) baseline on spatial snakes \
(pmp_chain::synthetic::spatial_snake, 2 m long) of each DoF, and the least-squares log-log \
slope of each over all the DoFs given.

PMP: one Simulation::step(dt) of the paper's Euler (dt = 2^-13 s) with a position field pulling \
the tip to a reachable goal under a terminal gate (the snake has no joint limits, so no range \
of motion). DLS: one step on the same position task (forward kinematics, 3×n Jacobian, faer \
Cholesky, q += Δq), λ = 0.05, in the cheaper form: Jᵀ(JJᵀ + λ²I)⁻¹e (3×3 solve) for n ≥ 3.

Each size: warm-up, then batches until --min-time-ms has been timed; the median over batches \
is reported. A linear step has slope 1; PMP's is 1.05 or less from 16 to 4096 joints (pass \
--dof 16,32,64,128,256,512,1024,2048,4096 to fit exactly that range: the default list also \
has 7).

--solve: the time to solution instead, on snakes 1 m long whatever their DoF (links of 1/n; \
default sizes 16, 64, 256, 1024). For each size, --targets random reachable tip positions \
(seed 1, the same for both methods), each solved from the straight snake to 1e-4 m: PMP by one \
covert reach (pmp-reach's defaults in position mode, as `pmp reach --mode position` runs it), \
DLS by iterating its step (at most 10000), target by target one after the other. Reported per size: the median time of a solve, the \
median derivative evaluations (PMP) or iterations (DLS), how many targets each reached; then \
the log-log slope of each median time over the sizes.";

#[derive(clap::Args)]
struct ScalingArgs {
    /// Joint counts, comma-separated (each 1…10000) [default: 7,16,…,4096; with --solve
    /// 16,64,256,1024].
    #[arg(long, value_name = "N1,N2,…", value_delimiter = ',')]
    dof: Vec<usize>,
    /// Print JSON: {"dof", "pmp_ns", "dls_ns", "pmp_slope", "dls_slope", "dls_form"}; with
    /// --solve {"dof", "targets", "pmp_us", "pmp_evaluations", "pmp_reached", "dls_us",
    /// "dls_iterations", "dls_reached", "pmp_slope", "dls_slope"}.
    #[arg(long)]
    json: bool,
    /// Minimum timed duration per size and method (ms; step cost only).
    #[arg(long, value_name = "M", default_value_t = 200, conflicts_with = "solve")]
    min_time_ms: u64,
    /// Time whole solves to 1e-4 m on 1 m snakes instead of single steps.
    #[arg(long)]
    solve: bool,
    /// Targets per size (with --solve).
    #[arg(long, value_name = "N", default_value_t = 25, requires = "solve")]
    targets: usize,
}

/// The `--solve --json` output: per size, medians and counts of reached targets.
#[derive(Serialize)]
struct SolveJson {
    dof: Vec<usize>,
    targets: usize,
    pmp_us: Vec<f64>,
    pmp_evaluations: Vec<f64>,
    pmp_reached: Vec<usize>,
    dls_us: Vec<f64>,
    dls_iterations: Vec<f64>,
    dls_reached: Vec<usize>,
    pmp_slope: f64,
    dls_slope: f64,
}

/// The `--json` output: the documented keys, plus which DLS form ran at each size.
#[derive(Serialize)]
struct ScalingJson {
    dof: Vec<usize>,
    pmp_ns: Vec<f64>,
    dls_ns: Vec<f64>,
    pmp_slope: f64,
    dls_slope: f64,
    dls_form: Vec<&'static str>,
}

/// Runs `pmp bench …`.
pub fn run(args: &Args) -> Result<(), CliError> {
    match &args.what {
        What::Scaling(a) => scaling(a),
    }
}

/// Largest snake `--dof` accepts (pmp_chain::synthetic's bound).
const MAX_DOF: usize = 10_000;

/// The log-log slope line, or why there is none: a slope needs two different sizes.
fn slope_line(dof: &[usize], what: &str, pmp: f64, dls: f64) -> String {
    let (lo, hi) = (dof.iter().min().copied().unwrap_or(0), dof.iter().max().copied().unwrap_or(0));
    if lo == hi {
        return format!("no log-log slope: it needs at least two different sizes (--dof {lo} gives one)\n");
    }
    format!("log-log slope{what} over {lo} → {hi} joints: PMP {pmp:.3}, DLS {dls:.3}\n")
}

fn scaling(args: &ScalingArgs) -> Result<(), CliError> {
    // Before any timing: a bad size must not cost the sizes before it.
    if let Some(&n) = args.dof.iter().find(|&&n| n == 0 || n > MAX_DOF) {
        return Err(CliError::Message(format!("--dof {n}: each size must be 1…{MAX_DOF} joints")));
    }
    if args.solve {
        let dof = if args.dof.is_empty() { SOLVE_DOFS.to_vec() } else { args.dof.clone() };
        return solve(&dof, args.targets, args.json);
    }
    let dof = if args.dof.is_empty() { SCALING_DOFS.to_vec() } else { args.dof.clone() };
    if args.min_time_ms == 0 {
        return Err(CliError::Message("--min-time-ms must be at least 1".to_owned()));
    }
    let min_time = Duration::from_millis(args.min_time_ms);
    let err = CliError::from;
    let mut out = ScalingJson {
        dof: dof.clone(),
        pmp_ns: Vec::new(),
        dls_ns: Vec::new(),
        pmp_slope: f64::NAN,
        dls_slope: f64::NAN,
        dls_form: Vec::new(),
    };
    let mut text = String::new();
    if !args.json {
        emit("   dof   pmp ns/step   ns/joint    dls ns/step   ns/joint   dls form\n")?;
    }
    for &n in &dof {
        // Build each subject just before timing it, and drop it after: large snakes are big.
        let pmp = measure(&mut PmpScaling::new(n).map_err(err)?, min_time).map_err(err)?;
        let mut dls_subject = DlsScaling::new(n, Form::Auto).map_err(err)?;
        let form = dls_subject.form().name();
        let dls = measure(&mut dls_subject, min_time).map_err(err)?;
        drop(dls_subject);
        out.pmp_ns.push(pmp.median_ns);
        out.dls_ns.push(dls.median_ns);
        out.dls_form.push(form);
        if !args.json {
            // One line per size as it completes: large sizes take a while.
            emit(&format!(
                "{n:>6} {:>13.0} {:>10.1} {:>14.0} {:>10.1}   {form}\n",
                pmp.median_ns,
                pmp.median_ns / n as f64,
                dls.median_ns,
                dls.median_ns / n as f64
            ))?;
        }
    }
    let x: Vec<f64> = dof.iter().map(|&n| n as f64).collect();
    out.pmp_slope = loglog_slope(&x, &out.pmp_ns);
    out.dls_slope = loglog_slope(&x, &out.dls_ns);
    if args.json {
        let json = serde_json::to_string(&out).map_err(|e| CliError::Message(format!("cannot write JSON: {e}")))?;
        return emit(&(json + "\n"));
    }
    text.push_str(&slope_line(&dof, "", out.pmp_slope, out.dls_slope));
    if out.pmp_slope.is_finite() {
        let _ = writeln!(text, "(1 is a step linear in the DoF)");
    }
    emit(&text)
}

/// The median of what `f` gives over `solves`.
fn median_of(solves: &[Solve], f: impl Fn(&Solve) -> f64) -> f64 {
    pmp_reach::median(&solves.iter().map(f).collect::<Vec<_>>())
}

fn solve(dof: &[usize], targets: usize, json: bool) -> Result<(), CliError> {
    if targets == 0 {
        return Err(CliError::Message("--targets must be at least 1".to_owned()));
    }
    let err = CliError::from;
    let mut out = SolveJson {
        dof: dof.to_vec(),
        targets,
        pmp_us: Vec::new(),
        pmp_evaluations: Vec::new(),
        pmp_reached: Vec::new(),
        dls_us: Vec::new(),
        dls_iterations: Vec::new(),
        dls_reached: Vec::new(),
        pmp_slope: f64::NAN,
        dls_slope: f64::NAN,
    };
    if !json {
        emit(&format!(
            "time to 1e-4 m, {} per size, 1 m snakes (medians)\n   dof       pmp µs   evaluations  reached       dls µs   iterations  reached\n",
            crate::robot_arg::plural(targets, "target")
        ))?;
    }
    for &n in dof {
        let mut task = SolveTask::new(n, targets).map_err(err)?;
        // Target by target, one method then the other: a change in the machine's load then
        // falls on both (this 2-core VM's drifts moved a PMP-then-DLS ratio by 1.6×).
        let (mut pmp, mut dls) = (Vec::with_capacity(targets), Vec::with_capacity(targets));
        for i in 0..targets {
            pmp.push(task.pmp(i).map_err(err)?);
            dls.push(task.dls(i).map_err(err)?);
        }
        let reached = |s: &[Solve]| s.iter().filter(|s| s.reached).count();
        out.pmp_us.push(median_of(&pmp, |s| s.micros));
        out.pmp_evaluations.push(median_of(&pmp, |s| s.work as f64));
        out.pmp_reached.push(reached(&pmp));
        out.dls_us.push(median_of(&dls, |s| s.micros));
        out.dls_iterations.push(median_of(&dls, |s| s.work as f64));
        out.dls_reached.push(reached(&dls));
        if !json {
            let k = out.pmp_us.len() - 1;
            emit(&format!(
                "{n:>6} {:>12.1} {:>13.0} {:>5}/{targets:<3} {:>12.1} {:>12.0} {:>5}/{targets:<3}\n",
                out.pmp_us[k],
                out.pmp_evaluations[k],
                out.pmp_reached[k],
                out.dls_us[k],
                out.dls_iterations[k],
                out.dls_reached[k]
            ))?;
        }
    }
    let x: Vec<f64> = dof.iter().map(|&n| n as f64).collect();
    out.pmp_slope = loglog_slope(&x, &out.pmp_us);
    out.dls_slope = loglog_slope(&x, &out.dls_us);
    if json {
        let json = serde_json::to_string(&out).map_err(|e| CliError::Message(format!("cannot write JSON: {e}")))?;
        return emit(&(json + "\n"));
    }
    emit(&slope_line(dof, " of the median time", out.pmp_slope, out.dls_slope))
}
