//! `pmp.reach`: covert PMP reaches of a chain's tip to a batch of targets (pmp-reach), on
//! rayon's threads without holding the GIL. The same reacher as `pmp reach`, with the same
//! options, so the same targets give the same postures.

use std::time::Instant;

use nalgebra::{Matrix3, Vector3};
use numpy::{AllowTypeChange, PyArrayLikeDyn};
use pmp_reach::{Gains, Mode, ReachError, ReachOptions, ReachResult, Reacher, Start, Target};
use pmp_synergy::Integrator;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{rows, shaped};
use crate::errors::input;
use crate::interrupt::{self, CHECK_INTERVAL, with_note};
use crate::robot::Chain;

/// The `start` argument: "mid", "zero" or a posture.
fn start(value: &Bound<'_, PyAny>, chain: &Chain) -> PyResult<Start> {
    if let Ok(name) = value.extract::<String>() {
        return match name.as_str() {
            "mid" => Ok(Start::Mid),
            "zero" => Ok(Start::Zero),
            other => Err(input(format!("start: `{other}` is not mid, zero or a posture"))),
        };
    }
    let q: PyArrayLikeDyn<'_, f64, AllowTypeChange> = value.extract()?;
    let model = chain.model();
    let names: Vec<&str> = model.variables().iter().map(|v| v.name.as_str()).collect();
    match rows(&q, model.dof(), "start", &format!("one value per joint: {}", names.join(", ")))? {
        (q, None) => Ok(Start::Posture(q)),
        (_, Some(_)) => Err(input("start: one posture (dof,), not a batch")),
    }
}

fn gains(value: &Bound<'_, PyAny>) -> PyResult<Gains> {
    if let Ok(d) = value.cast::<PyDict>() {
        let mut g = pmp_reach::TUNED_GAINS;
        for (key, v) in d.iter() {
            let key: String = key.extract()?;
            let v: f64 = v.extract()?;
            let slot = match key.as_str() {
                "k1" => &mut g.k1,
                "k2" => &mut g.k2,
                "k3" => &mut g.k3,
                "k4" => &mut g.k4,
                "k_rom" => &mut g.k_rom,
                "gamma" => &mut g.gamma,
                _ => return Err(input(format!("gains: unknown key `{key}` (known: k1, k2, k3, k4, k_rom, gamma)"))),
            };
            *slot = v;
        }
        return Ok(g);
    }
    match value.extract::<Vec<f64>>()?[..] {
        [k1, k2, k3, k4, k_rom, gamma] => Ok(Gains { k1, k2, k3, k4, k_rom, gamma }),
        ref v => Err(input(format!("gains: expected 6 values K1, K2, K3, K4, K_RoM, γ (or a dict), got {}", v.len()))),
    }
}

/// The targets: positions (N, 3) and, in pose mode, rotations (N, 3, 3).
fn targets(
    positions: &PyArrayLikeDyn<'_, f64, AllowTypeChange>,
    rotations: Option<&PyArrayLikeDyn<'_, f64, AllowTypeChange>>,
    mode: Mode,
) -> PyResult<Vec<Target>> {
    let (p, batch) = rows(positions, 3, "positions", "x, y, z in metres")?;
    let count = batch.unwrap_or(1);
    let r = match (rotations, mode) {
        (Some(r), _) => {
            let view = r.as_array();
            let expected: &[usize] = if batch.is_some() { &[count, 3, 3] } else { &[3, 3] };
            if view.shape() != expected {
                return Err(input(format!(
                    "rotations: expected shape {expected:?} to match positions, got {:?}",
                    view.shape()
                )));
            }
            Some(view.iter().copied().collect::<Vec<f64>>())
        }
        (None, Mode::Pose) => return Err(input("pose mode needs rotations (N, 3, 3), or use mode=\"position\"")),
        (None, Mode::Position) => None,
    };
    (0..count)
        .map(|i| {
            let position = Vector3::new(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
            let rotation = r.as_ref().map(|r| Matrix3::from_row_slice(&r[9 * i..9 * i + 9]));
            Target::new(position, rotation).map_err(|e| input(format!("targets[{i}].{}: {e}", e.field())))
        })
        .collect()
}

/// Reaches the chain's tip to each target by a covert PMP gesture (`pmp reach --help` explains
/// the method and the defaults), on `threads` threads (default: every core) without holding
/// the GIL.
///
/// `positions` (N, 3) in metres in the chain's base frame, `rotations` (N, 3, 3) in pose mode;
/// one target (3,) gives results without the batch axis. `start`: "mid" (default), "zero" or a
/// posture. `gains`: a dict of k1, k2, k3, k4, k_rom, gamma, or the six values.
///
/// Returns a dict of arrays, one entry per target: `reached` (bool), `q` (N, dof),
/// `position_error_m`, `orientation_error_rad` (NaN in position mode), `within_limits` (bool),
/// `micros`, `evaluations`, `attempts`; `errors` (a list: None, or why the gesture failed) and
/// `wall_micros` (the whole batch). Bad input raises `pmp.InputError`.
///
/// The batch runs in chunks: `chunk` targets each (default: about 20 ms of work each, sized by
/// the rate measured so far). Between two chunks, on the calling thread, `progress(done,
/// total)` is called if given, and Python's signal handlers run: a Ctrl-C raises
/// `KeyboardInterrupt` within one chunk, with a note of how many targets were done.
#[pyfunction]
#[pyo3(signature = (
    chain, positions, rotations=None, mode="pose", *, start=None, duration=None, tolerance=None,
    attempts=None, budget=None, gains=None, threads=None, chunk=None, progress=None
))]
#[allow(clippy::too_many_arguments)]
pub fn reach<'py>(
    py: Python<'py>,
    chain: &Bound<'py, Chain>,
    positions: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    rotations: Option<PyArrayLikeDyn<'py, f64, AllowTypeChange>>,
    mode: &str,
    start: Option<&Bound<'py, PyAny>>,
    duration: Option<f64>,
    tolerance: Option<f64>,
    attempts: Option<usize>,
    budget: Option<usize>,
    gains: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
    chunk: Option<usize>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let chain = chain.get();
    let mode = match mode {
        "pose" => Mode::Pose,
        "position" => Mode::Position,
        other => return Err(input(format!("mode: `{other}` is not \"pose\" or \"position\""))),
    };
    let mut options = ReachOptions { mode, ..ReachOptions::default() };
    if let Some(s) = start {
        options.start = self::start(s, chain)?;
    }
    if let Some(t) = duration {
        options.duration = t;
    }
    if let Some(tolerance) = tolerance {
        options.integrator = Integrator::Adaptive { tolerance };
    }
    if let Some(n) = attempts {
        options.attempts = n;
    }
    if let Some(n) = budget {
        options.evaluation_budget = (n > 0).then_some(n);
    }
    if let Some(g) = gains {
        options.gains = self::gains(g)?;
    }
    let batched = positions.as_array().ndim() == 2;
    let targets = targets(&positions, rotations.as_ref(), mode)?;
    let reacher = Reacher::new(chain.model().clone(), chain.tip_name(), options).map_err(input)?;
    let threads = match threads {
        Some(0) => return Err(input("threads must be at least 1")),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let chunk = match chunk {
        Some(0) => return Err(input("chunk must be at least 1 target")),
        c => c,
    };
    let (results, wall_s) = reach_in_chunks(py, &reacher, &targets, threads, chunk, progress)?;
    output(py, &results, chain.model().dof(), batched, wall_s)
}

/// The batch in chunks, each on rayon's threads without the GIL (other Python threads go on
/// meanwhile); between two chunks, on the calling thread, `progress(done, total)` and
/// Python's signal handlers. `chunk` targets per chunk, or (`None`) as many as take about
/// [`CHECK_INTERVAL`] at the rate measured so far: a Ctrl-C stops the batch within one chunk.
/// The results and the batch's wall time (s).
fn reach_in_chunks(
    py: Python<'_>,
    reacher: &Reacher,
    targets: &[Target],
    threads: usize,
    chunk: Option<usize>,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<(Vec<Reached>, f64)> {
    let clock = Instant::now();
    let total = targets.len();
    let mut results = Vec::with_capacity(total);
    // The first chunk gives each thread one target: its rate sizes the next ones.
    let mut size = chunk.unwrap_or(threads);
    let mut busy_s = 0.0;
    while results.len() < total {
        let slice = &targets[results.len()..(results.len() + size).min(total)];
        let (part, s) = py.detach(|| {
            let clock = Instant::now();
            (reacher.reach_on(slice, threads, &|| ()), clock.elapsed().as_secs_f64())
        });
        results.extend(part.map_err(input)?);
        busy_s += s;
        let done = results.len();
        let stopped = |e| with_note(py, e, &format!("pmp.reach: stopped after {done} of {total} targets"));
        if let Some(progress) = progress {
            progress.call1((done, total)).map_err(stopped)?;
        }
        interrupt::check(py).map_err(stopped)?;
        if chunk.is_none() {
            let rate = done as f64 / busy_s.max(1e-9);
            // At least a target per thread, at most MAX_CHUNK (unless there are more threads).
            let wanted = (rate * CHECK_INTERVAL.as_secs_f64()).round().min(MAX_CHUNK as f64) as usize;
            size = wanted.max(threads);
        }
    }
    Ok((results, clock.elapsed().as_secs_f64()))
}

/// One target's outcome.
type Reached = Result<ReachResult, ReachError>;

/// The largest automatic chunk (targets). The size follows the mean rate so far, so a run of
/// cheap targets (reached at once) before costly ones (unreachable: every attempt spent)
/// makes a chunk longer than [`CHECK_INTERVAL`]; this caps how long.
const MAX_CHUNK: usize = 1 << 14;

/// The results as numpy arrays, one entry per target (a single target: no batch axis).
fn output<'py>(
    py: Python<'py>,
    results: &[Result<ReachResult, ReachError>],
    n: usize,
    batched: bool,
    wall_s: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let count = results.len();
    let ok = |f: &dyn Fn(&ReachResult) -> f64| -> Vec<f64> {
        results.iter().map(|r| r.as_ref().map_or(f64::NAN, f)).collect()
    };
    let mut q = Vec::with_capacity(count * n);
    for r in results {
        match r {
            Ok(r) => q.extend_from_slice(&r.q),
            Err(_) => q.extend(std::iter::repeat_n(f64::NAN, n)),
        }
    }
    let flag =
        |f: &dyn Fn(&ReachResult) -> bool| -> Vec<bool> { results.iter().map(|r| r.as_ref().is_ok_and(f)).collect() };
    let count_of = |f: &dyn Fn(&ReachResult) -> usize| -> Vec<i64> {
        results.iter().map(|r| r.as_ref().map_or(0, |r| f(r) as i64)).collect()
    };
    let out = PyDict::new(py);
    let shape: &[usize] = if batched { &[count] } else { &[] };
    let vector = |values: Vec<f64>| shaped(py, values, shape);
    out.set_item("reached", shaped(py, flag(&|r| r.reached), shape)?)?;
    out.set_item("q", if batched { shaped(py, q, &[count, n])? } else { shaped(py, q, &[n])? })?;
    out.set_item("position_error_m", vector(ok(&|r| r.position_error_m))?)?;
    out.set_item("orientation_error_rad", vector(ok(&|r| r.orientation_error_rad.unwrap_or(f64::NAN)))?)?;
    out.set_item("within_limits", shaped(py, flag(&|r| r.within_limits), shape)?)?;
    out.set_item("micros", vector(ok(&|r| r.micros))?)?;
    out.set_item("evaluations", shaped(py, count_of(&|r| r.evaluations), shape)?)?;
    out.set_item("attempts", shaped(py, count_of(&|r| r.attempts), shape)?)?;
    let errors: Vec<Option<String>> = results.iter().map(|r| r.as_ref().err().map(|e| e.to_string())).collect();
    if batched {
        out.set_item("errors", errors)?;
    } else {
        out.set_item("errors", errors.into_iter().next().flatten())?;
    }
    out.set_item("wall_micros", wall_s * 1e6)?;
    Ok(out)
}
