//! `pmp bench scaling [--dof 7,16,…,4096] [--json] [--min-time-ms M]`: the step cost of PMP and
//! of a damped least-squares baseline on synthetic snakes, and the log-log slope of each.
//!
//! The subjects and the timing loop are `pmp_baseline::scaling`'s, the same ones
//! `benches/scaling.rs` uses, so the command and the criterion bench measure the same thing.

use std::fmt::Write as _;
use std::time::Duration;

use pmp_baseline::Form;
use pmp_baseline::scaling::{DlsScaling, PmpScaling, SCALING_DOFS, loglog_slope, measure};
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
    /// ns per step of PMP and of DLS on spatial snakes of each DoF, and each log-log slope.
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
is reported. The target (PMP slope ≤ 1.05) refers to 16 → 4096 joints: pass \
--dof 16,32,64,128,256,512,1024,2048,4096 to fit exactly that range (the default list also \
has 7).";

#[derive(clap::Args)]
struct ScalingArgs {
    /// Joint counts, comma-separated (each 1…10000).
    #[arg(long, value_name = "N1,N2,…", value_delimiter = ',', default_values_t = SCALING_DOFS)]
    dof: Vec<usize>,
    /// Print JSON: {"dof", "pmp_ns", "dls_ns", "pmp_slope", "dls_slope", "dls_form"}.
    #[arg(long)]
    json: bool,
    /// Minimum timed duration per size and method (ms).
    #[arg(long, value_name = "M", default_value_t = 200)]
    min_time_ms: u64,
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

fn scaling(args: &ScalingArgs) -> Result<(), CliError> {
    if args.dof.is_empty() {
        return Err(CliError("--dof: give at least one joint count".to_owned()));
    }
    if args.min_time_ms == 0 {
        return Err(CliError("--min-time-ms must be at least 1".to_owned()));
    }
    let min_time = Duration::from_millis(args.min_time_ms);
    let err = |e: pmp_baseline::BaselineError| CliError(e.to_string());
    let mut out = ScalingJson {
        dof: args.dof.clone(),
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
    for &n in &args.dof {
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
    let x: Vec<f64> = args.dof.iter().map(|&n| n as f64).collect();
    out.pmp_slope = loglog_slope(&x, &out.pmp_ns);
    out.dls_slope = loglog_slope(&x, &out.dls_ns);
    if args.json {
        let json = serde_json::to_string(&out).map_err(|e| CliError(format!("cannot write JSON: {e}")))?;
        return emit(&(json + "\n"));
    }
    let (lo, hi) = (args.dof.iter().min().expect("non-empty"), args.dof.iter().max().expect("non-empty"));
    let _ = writeln!(text, "log-log slope over {lo} → {hi} joints: PMP {:.3}, DLS {:.3}", out.pmp_slope, out.dls_slope);
    let _ = writeln!(text, "(target: PMP slope ≤ 1.05 from 16 to 4096 joints)");
    emit(&text)
}
