//! `pmp.Controller`: a scenario executed with feedback, one control tick at a time
//! (pmp-synergy's `Controller`). Each tick takes the robot's measured joints and returns the
//! commanded q, q̇, q̈ for the end of the tick, with the bodies' rate limits kept.

use std::path::PathBuf;

use numpy::{PyArray1, PyReadonlyArray1};
use pmp_synergy::{Controller, ControllerOptions};
use pyo3::prelude::*;

use crate::errors::{gesture, input};
use crate::interrupt::{Signals, with_note};
use crate::scenario::scenario_error;

/// A command as numpy arrays: (q, q̇, q̈).
type CommandArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// A scenario's gesture as a control loop: `Controller(scenario, dt=0.001,
/// follow_tolerance=0.01, pull=0.1)`; `tick(q, qd=None)` → (q, qd, qdd) numpy arrays, every
/// body's joints in scene order.
#[pyclass(name = "Controller", module = "pmp")]
pub struct PyController {
    inner: Controller,
}

#[pymethods]
impl PyController {
    #[new]
    #[pyo3(signature = (scenario, dt=0.001, follow_tolerance=0.01, pull=0.1))]
    fn new(py: Python<'_>, scenario: PathBuf, dt: f64, follow_tolerance: f64, pull: f64) -> PyResult<Self> {
        let spec = pmp_scenario::load(&scenario).map_err(scenario_error)?;
        let dir = scenario.parent().map(PathBuf::from).unwrap_or_default();
        let mut built = spec.build(&dir).map_err(|e| scenario_error(e.in_file(&scenario)))?;
        // The timing run can be long: a Ctrl-C stops it (the ticks never poll).
        let signals = Signals::default();
        built.simulation.set_interrupt(Some(signals.interrupt()));
        let options = ControllerOptions { dt, follow_tolerance, pull, run: built.options.clone() };
        options.validate().map_err(input)?;
        // Timing the gesture to the limits runs it covertly: without the GIL.
        let inner = py.detach(|| Controller::new(built.simulation, options));
        if let Some(signal) = signals.take() {
            let note = inner.err().map_or_else(|| "pmp: interrupted".to_owned(), |e| format!("pmp: {e}"));
            return Err(with_note(py, signal, &note));
        }
        let inner = inner.map_err(gesture)?;
        Ok(Self { inner })
    }

    /// One tick: the measured joints (and velocities, optional) in, the command out.
    #[pyo3(signature = (q, qd=None))]
    fn tick<'py>(
        &mut self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        qd: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyResult<CommandArrays<'py>> {
        let q = q.as_slice().map_err(input)?;
        let qd = match &qd {
            Some(v) => Some(v.as_slice().map_err(input)?),
            None => None,
        };
        let c = self.inner.tick(q, qd).map_err(|e| match e {
            pmp_synergy::SynergyError::Option(_) => input(e),
            e => gesture(e),
        })?;
        Ok((PyArray1::from_slice(py, c.q), PyArray1::from_slice(py, c.qd), PyArray1::from_slice(py, c.qdd)))
    }

    /// The gesture's time (s).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// The gesture's span as timed to the limits (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }

    /// Ticks whose command was clamped to the rate limits.
    #[getter]
    fn clamped(&self) -> usize {
        self.inner.clamped()
    }

    /// Ticks on which the measurement pulled the internal model.
    #[getter]
    fn pulled(&self) -> usize {
        self.inner.pulled()
    }
}
