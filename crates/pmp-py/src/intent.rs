//! `pmp.Observer`: intention reading sample by sample (pmp-intent's `Stream`): which candidate
//! goal a partner is reaching for, updated at every observed hand position.

use nalgebra::Vector3;
use numpy::{AllowTypeChange, PyArray1, PyArrayLikeDyn};
use pmp_intent::{IntentOptions, Observer, Stream};
use pyo3::prelude::*;

use crate::arrays::rows;
use crate::errors::{gesture, input};
use crate::robot::Chain;

/// `Observer(chain, candidates, start=None, noise=0.002)`: the chain's own body as the model of
/// the partner's, its tip the observed hand; `candidates` an (N, 3) array of goals (m, in the
/// chain's base frame); `start` the partner's posture if known (else inferred at the 5th
/// sample). `push(t, x)` adds a sample and returns the posterior over the candidates (a numpy
/// array), or None before 5 samples.
#[pyclass(name = "Observer", module = "pmp")]
pub struct PyObserver {
    stream: Stream,
}

/// pmp-intent's errors: bad input (candidates, samples, start) or a covert gesture that failed.
fn intent_error(e: pmp_intent::IntentError) -> PyErr {
    match e {
        pmp_intent::IntentError::Gesture { .. } => gesture(e),
        e => input(e),
    }
}

#[pymethods]
impl PyObserver {
    #[new]
    #[pyo3(signature = (chain, candidates, start=None, noise=0.002))]
    fn new(
        chain: &Chain,
        candidates: PyArrayLikeDyn<'_, f64, AllowTypeChange>,
        start: Option<PyArrayLikeDyn<'_, f64, AllowTypeChange>>,
        noise: f64,
    ) -> PyResult<Self> {
        let (values, _) = rows(&candidates, 3, "candidates", "one [x, y, z] per goal")?;
        let goals: Vec<Vector3<f64>> = values.chunks(3).map(Vector3::from_column_slice).collect();
        let start = match &start {
            Some(q) => Some(rows(q, chain.model().dof(), "start", "one value per joint")?.0),
            None => None,
        };
        let options = IntentOptions { noise, ..IntentOptions::default() };
        let observer = Observer::new(chain.model().clone(), chain.tip_name(), options).map_err(intent_error)?;
        let stream = observer.stream(&goals, start.as_deref()).map_err(intent_error)?;
        Ok(Self { stream })
    }

    /// Adds the hand position `x` (3,) observed at time `t` (s, later than the last) and returns
    /// the posterior over the candidates, or None before 5 samples.
    fn push<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        x: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        let (x, batch) = rows(&x, 3, "x", "the hand position [x, y, z]")?;
        if batch.is_some() {
            return Err(input("x: one position (3,) per push"));
        }
        let ranking = self.stream.push(t, Vector3::from_column_slice(&x)).map_err(intent_error)?;
        Ok(ranking.map(|r| PyArray1::from_slice(py, &r.posterior)))
    }

    /// The posterior after the last sample (None before 5 samples).
    #[getter]
    fn posterior<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.stream.ranking().map(|r| PyArray1::from_slice(py, &r.posterior))
    }

    /// The most probable candidate (None before 5 samples).
    #[getter]
    fn best(&self) -> Option<usize> {
        self.stream.ranking().map(|r| r.best)
    }

    /// The samples so far.
    #[getter]
    fn samples(&self) -> usize {
        self.stream.observation().map_or(0, |o| o.len())
    }
}
