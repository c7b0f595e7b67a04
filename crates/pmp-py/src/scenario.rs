//! Scenarios from Python: a file or TOML text (`run_scenario`, `run_scenario_str`), or a scene
//! composed with `pmp.Scene` (which writes the same format, `scene_toml`, and may add fields
//! defined in Python, `run_scene`). The result is report.json as a dict and record.csv as
//! numpy columns under its headers.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use nalgebra::Point3;
use numpy::PyArray1;
use pmp_scenario::{ExtraField, Scenario, ScenarioError, ScenarioRun};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::errors::{gesture, input, io};
use crate::field::{PyField, Raised};
use crate::interrupt::{Signals, with_note};
use crate::trajectory::Export;

/// A scenario error as an exception: an unreadable file an `OSError`, the rest bad input.
pub(crate) fn scenario_error(e: ScenarioError) -> PyErr {
    fn read_error(e: &ScenarioError) -> Option<&std::io::Error> {
        match e {
            ScenarioError::Read { source, .. } => Some(source),
            ScenarioError::InFile { source, .. } => read_error(source),
            _ => None,
        }
    }
    match read_error(&e) {
        Some(source) => io(source, &e),
        None => input(e),
    }
}

/// (report, record): report.json as a dict, record.csv's columns as float64 arrays; with an
/// export, (report, record, trajectory).
fn results<'py>(
    py: Python<'py>,
    run: &ScenarioRun,
    scenario: &str,
    export: Option<&Export<'_>>,
) -> PyResult<Bound<'py, PyTuple>> {
    let report = py.import("json")?.call_method1("loads", (run.report_json(scenario),))?;
    let record = PyDict::new(py);
    for (name, column) in run.record_columns() {
        record.set_item(name, PyArray1::from_vec(py, column))?;
    }
    match export {
        None => (report, record).into_pyobject(py),
        Some(export) => (report, record, export.apply(py, run)?).into_pyobject(py),
    }
}

/// Builds (bad input: `InputError`) and runs (a failure: `GestureError`, from the Python
/// field's own exception if one raised) without the GIL; `file` names the errors' file. A
/// signal during the run raises its handler's exception (`KeyboardInterrupt`) within
/// [`CHECK_INTERVAL`](crate::interrupt::CHECK_INTERVAL), noted with the time reached.
fn build_and_run(
    py: Python<'_>,
    scenario: &Scenario,
    dir: &Path,
    extra: Vec<ExtraField>,
    raised: &Raised,
    file: Option<&Path>,
) -> PyResult<ScenarioRun> {
    let in_file = |e: ScenarioError| match file {
        Some(f) => e.in_file(f),
        None => e,
    };
    let mut built = scenario.build_with(dir, extra).map_err(|e| scenario_error(in_file(e)))?;
    let signals = Signals::default();
    built.simulation.set_interrupt(Some(signals.interrupt()));
    let ran = py.detach(|| built.run());
    match ran {
        // A handler's exception always surfaces, even if the run got to its end meanwhile.
        Ok(run) => signals.take().map_or(Ok(run), Err),
        Err(e) => {
            let e = in_file(e);
            let cause = raised.lock().ok().and_then(|mut r| r.take());
            match (signals.take(), cause) {
                // The signal, seen by the run's poll or raised inside a Python field.
                (Some(signal), _) => Err(with_note(py, signal, &format!("pmp: {e}"))),
                (None, Some(c)) if c.is_instance_of::<PyKeyboardInterrupt>(py) => {
                    Err(with_note(py, c, &format!("pmp: {e}")))
                }
                (None, cause) => {
                    let error = gesture(e);
                    if let Some(cause) = cause {
                        error.set_cause(py, Some(cause));
                    }
                    Err(error)
                }
            }
        }
    }
}

/// Writes report.json and record.csv to `out` (as `pmp run --out`, without the pictures).
fn write(run: &ScenarioRun, out: &Path, scenario: &str) -> PyResult<()> {
    std::fs::create_dir_all(out).map_err(|e| io(&e, format!("cannot create `{}`: {e}", out.display())))?;
    // As `pmp run`: both land whole (pmp-io), report.json renamed last, so a new report is
    // never beside an old record.
    let fail = |e: pmp_io::WriteError| io(e.io_error(), &e);
    let mut batch = pmp_io::Batch::new();
    batch.write(out.join("record.csv"), run.record_csv()).map_err(fail)?;
    batch.write(out.join("report.json"), run.report_json(scenario)).map_err(fail)?;
    batch.commit().map_err(fail)
}

/// Runs a scenario file (scenarios/README.md): `(report, record)`, report.json as a dict and
/// record.csv's columns as float64 arrays under its headers (NaN for an empty cell). With
/// `out`, also writes report.json and record.csv there, as `pmp run` does.
///
/// With `trajectory_rate` (Hz) or `trajectory_out` (a `.csv` or `.json` file, written as
/// `pmp run --trajectory` does; rate 1000 Hz if not given), returns `(report, record,
/// trajectory)`: the gesture resampled at that rate, `{body: {"joint_names", "t",
/// "positions", "velocities", "accelerations"}}` with (points, joints) arrays.
///
/// Raises `pmp.InputError` for a malformed scenario, `pmp.GestureError` for a gesture that
/// failed, `FileNotFoundError` for a missing file.
#[pyfunction]
#[pyo3(signature = (path, out=None, *, trajectory_rate=None, trajectory_out=None))]
pub fn run_scenario<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: Option<PathBuf>,
    trajectory_rate: Option<f64>,
    trajectory_out: Option<PathBuf>,
) -> PyResult<Bound<'py, PyTuple>> {
    let export = Export::of(trajectory_rate, trajectory_out.as_deref())?;
    let scenario = pmp_scenario::load(&path).map_err(scenario_error)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let run = build_and_run(py, &scenario, dir, Vec::new(), &Raised::default(), Some(&path))?;
    let name = path.display().to_string();
    if let Some(out) = out {
        write(&run, &out, &name)?;
    }
    results(py, &run, &name, export.as_ref())
}

/// Runs a scenario given as TOML text; relative paths resolve in `base_dir`. The trajectory
/// arguments are `run_scenario`'s.
#[pyfunction]
#[pyo3(signature = (toml_text, base_dir=PathBuf::from("."), out=None, *, trajectory_rate=None, trajectory_out=None))]
pub fn run_scenario_str<'py>(
    py: Python<'py>,
    toml_text: &str,
    base_dir: PathBuf,
    out: Option<PathBuf>,
    trajectory_rate: Option<f64>,
    trajectory_out: Option<PathBuf>,
) -> PyResult<Bound<'py, PyTuple>> {
    let export = Export::of(trajectory_rate, trajectory_out.as_deref())?;
    let outputs = Outputs { out: out.as_deref(), export: export.as_ref(), name: "<string>" };
    run_text(py, toml_text, &base_dir, Vec::new(), &Raised::default(), &outputs)
}

/// Where a run's results go: report.json and record.csv to `out`, a trajectory if asked; the
/// run is called `name` in report.json.
struct Outputs<'a> {
    out: Option<&'a Path>,
    export: Option<&'a Export<'a>>,
    name: &'a str,
}

/// Parses, builds and runs TOML text with `extra` fields.
fn run_text<'py>(
    py: Python<'py>,
    toml_text: &str,
    base_dir: &Path,
    extra: Vec<ExtraField>,
    raised: &Raised,
    outputs: &Outputs<'_>,
) -> PyResult<Bound<'py, PyTuple>> {
    let scenario = Scenario::from_toml_str(toml_text).map_err(scenario_error)?;
    let run = build_and_run(py, &scenario, base_dir, extra, raised, None)?;
    if let Some(out) = outputs.out {
        write(&run, out, outputs.name)?;
    }
    results(py, &run, outputs.name, outputs.export)
}

/// The scenario TOML of a scene description (JSON text from `pmp.Scene`).
#[pyfunction]
#[pyo3(name = "_scene_toml")]
pub fn scene_toml(json_text: &str) -> PyResult<String> {
    let value: toml::Value = serde_json::from_str(json_text).map_err(input)?;
    toml::to_string(&value).map_err(input)
}

/// A field defined in Python, as `pmp.Scene` passes it: (body, gate, name, callable, frame,
/// point, stiffness, gating).
type FieldArgs = (String, String, String, Py<PyAny>, String, [f64; 3], Option<f64>, String);

/// Runs a `pmp.Scene`: its TOML, plus its Python fields.
#[pyfunction]
#[pyo3(name = "_run_scene", signature = (toml_text, base_dir, fields, out=None, trajectory_rate=None, trajectory_out=None))]
pub fn run_scene<'py>(
    py: Python<'py>,
    toml_text: &str,
    base_dir: PathBuf,
    fields: Vec<FieldArgs>,
    out: Option<PathBuf>,
    trajectory_rate: Option<f64>,
    trajectory_out: Option<PathBuf>,
) -> PyResult<Bound<'py, PyTuple>> {
    let export = Export::of(trajectory_rate, trajectory_out.as_deref())?;
    let raised: Raised = Arc::new(Mutex::new(None));
    let extra = fields
        .into_iter()
        .map(|f| {
            let raised = raised.clone();
            let (body, gate, name, callable, frame, point, stiffness, gating) = f;
            let make = move |model: &pmp_chain::Model| -> Result<Box<dyn pmp_field::Field>, String> {
                let gating = match gating.as_str() {
                    "shared" => pmp_field::Gating::Shared,
                    "paced" => pmp_field::Gating::Paced,
                    other => {
                        return Err(format!(
                            "gating must be \"shared\" (a goal) or \"paced\" (a constraint), got {other:?}"
                        ));
                    }
                };
                let frame = model.frame_id(&frame).map_err(|e| format!("frame: {e}"))?;
                if let Some(k) = stiffness.filter(|k| !(k.is_finite() && *k >= 0.0)) {
                    return Err(format!("stiffness must be finite and ≥ 0, got {k}"));
                }
                let point = Point3::from(point);
                Ok(Box::new(PyField { name, callable, frame, point, stiffness, gating, raised }))
            };
            ExtraField { body, gate, make: Box::new(make) }
        })
        .collect();
    let outputs = Outputs { out: out.as_deref(), export: export.as_ref(), name: "<scene>" };
    run_text(py, toml_text, &base_dir, extra, &raised, &outputs)
}
