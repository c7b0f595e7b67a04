//! A scenario's gesture as joint trajectories (`trajectory_rate=` of the run functions): a dict
//! per body of numpy arrays, and the file `pmp run --trajectory` writes (CSV or ROS 2
//! `JointTrajectory` JSON, by extension).

use std::path::Path;

use numpy::PyArray1;
use pmp_scenario::ScenarioRun;
use pmp_scenario::trajectory::TrajectoryFormat;
use pmp_synergy::Trajectory;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::shaped;
use crate::errors::{input, io};

/// What a run was asked to export: the rate (Hz) and, optionally, a file.
pub struct Export<'a> {
    pub rate: f64,
    pub file: Option<(&'a Path, TrajectoryFormat)>,
}

impl<'a> Export<'a> {
    /// The export asked by `trajectory_rate` and `trajectory_out` (rate 1000 Hz when only a
    /// file is given), checked before the gesture runs; `None` when neither is given.
    pub fn of(rate: Option<f64>, out: Option<&'a Path>) -> PyResult<Option<Self>> {
        if rate.is_none() && out.is_none() {
            return Ok(None);
        }
        let rate = rate.unwrap_or(1000.0);
        if !(rate.is_finite() && rate > 0.0) {
            return Err(input(format!("trajectory_rate: {}", pmp_synergy::TrajectoryError::Rate { rate })));
        }
        let file = match out {
            None => None,
            Some(path) => Some((
                path,
                TrajectoryFormat::of_path(path).ok_or_else(|| {
                    input(format!("trajectory_out `{}`: the file must end in .csv or .json", path.display()))
                })?,
            )),
        };
        Ok(Some(Self { rate, file }))
    }

    /// Resamples the run, writes the file if one was asked, and returns the trajectory as
    /// `{body: {"joint_names", "t", "positions", "velocities", "accelerations"}}`.
    pub fn apply<'py>(&self, py: Python<'py>, run: &ScenarioRun) -> PyResult<Bound<'py, PyDict>> {
        let trajectory = run.trajectory(self.rate).map_err(input)?;
        if let Some((path, format)) = self.file {
            // Whole or not at all (pmp-io), as `pmp run --trajectory` writes it.
            pmp_io::write(path, format.text(&trajectory)).map_err(|e| io(e.io_error(), &e))?;
        }
        dict(py, &trajectory)
    }
}

/// One dict per body: joint names, times (s, on the record's clock) and (points, joints)
/// arrays of q, q̇, q̈.
fn dict<'py>(py: Python<'py>, trajectory: &Trajectory) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let n = trajectory.len();
    for b in &trajectory.bodies {
        let body = PyDict::new(py);
        body.set_item("joint_names", b.joint_names().collect::<Vec<_>>())?;
        body.set_item("t", PyArray1::from_vec(py, trajectory.t.clone()))?;
        let shape = [n, b.dof()];
        body.set_item("positions", shaped(py, b.positions.clone(), &shape)?)?;
        body.set_item("velocities", shaped(py, b.velocities.clone(), &shape)?)?;
        body.set_item("accelerations", shaped(py, b.accelerations.clone(), &shape)?)?;
        out.set_item(&b.body, body)?;
    }
    Ok(out)
}
