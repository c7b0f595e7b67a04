//! A field defined in Python, for prototyping: a callable `f(t, q, position, rotation)` that
//! returns a force (3,) or a wrench (6,: force, then moment) on a point of a frame. pmp maps
//! it onto the joints through the transpose Jacobian, τ += Jᵀ F (Eq. 5), and gates it with the
//! task's Γ like every other field (Eq. 18).
//!
//! Each evaluation takes the GIL and builds four small numpy arrays: it costs microseconds
//! where a built-in field costs a fraction of one (see the README's Python section). The
//! first exception the callable raises stops the gesture and is re-raised from it.

use std::sync::{Arc, Mutex};

use nalgebra::{DMatrix, Matrix6xX, Point3, Vector3};
use numpy::{AllowTypeChange, PyArray1, PyArrayLikeDyn, PyArrayMethods};
use pmp_chain::FrameId;
use pmp_field::{Clock, Field, FieldError, FieldWork, Gating, State, StiffnessForms};
use pyo3::prelude::*;

/// The first exception a Python field raised, shared with the run that re-raises it.
pub type Raised = Arc<Mutex<Option<PyErr>>>;

/// A field whose force a Python callable computes.
pub struct PyField {
    pub name: String,
    pub callable: Py<PyAny>,
    pub frame: FrameId,
    /// The point, in the frame's coordinates.
    pub point: Point3<f64>,
    /// If given, the stiffness k of the force (F ≈ −k δx near equilibrium), so that the
    /// implicit integrator treats the field as stiff: H += k Jᵀ J (Gauss–Newton).
    pub stiffness: Option<f64>,
    /// Goal attractor (Γ) or constraint (ξ̇): the caller says which.
    pub gating: Gating,
    pub raised: Raised,
}

impl std::fmt::Debug for PyField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PyField").field("name", &self.name).finish_non_exhaustive()
    }
}

impl PyField {
    /// Calls the callable; its force and moment (zero for a 3-vector).
    fn wrench(&self, state: &State, clock: &Clock) -> Result<(Vector3<f64>, Vector3<f64>), PyErr> {
        Python::attach(|py| {
            let pose = state.data.frame_pose(self.frame);
            let p = state.data.frame_point(self.frame, &self.point);
            let r = pose.rotation.matrix();
            let rotation: Vec<f64> = (0..3).flat_map(|i| (0..3).map(move |j| r[(i, j)])).collect();
            let args = (
                clock.t,
                PyArray1::from_slice(py, state.q),
                PyArray1::from_slice(py, p.coords.as_slice()),
                PyArray1::from_vec(py, rotation).reshape([3, 3])?,
            );
            let value = self.callable.call1(py, args)?;
            let value: PyArrayLikeDyn<'_, f64, AllowTypeChange> = value.extract(py)?;
            let view = value.as_array();
            let v: Vec<f64> = view.iter().copied().collect();
            let (force, moment) = match (view.ndim(), v.len()) {
                (1, 3) => (Vector3::new(v[0], v[1], v[2]), Vector3::zeros()),
                (1, 6) => (Vector3::new(v[0], v[1], v[2]), Vector3::new(v[3], v[4], v[5])),
                _ => {
                    return Err(pyo3::exceptions::PyValueError::new_err(format!(
                        "field `{}` returned shape {:?}: expected a force (3,) or a wrench (6,)",
                        self.name,
                        view.shape()
                    )));
                }
            };
            if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "field `{}` returned {x}: every component must be finite",
                    self.name
                )));
            }
            Ok((force, moment))
        })
    }

    /// Keeps the first exception for the run to re-raise; the gesture stops with its text.
    fn fail(&self, e: PyErr) -> FieldError {
        let reason = e.to_string();
        if let Ok(mut slot) = self.raised.lock() {
            slot.get_or_insert(e);
        }
        FieldError::Invalid { field: self.name.clone(), reason }
    }
}

impl Field for PyField {
    fn name(&self) -> &str {
        &self.name
    }
    fn gating(&self) -> Gating {
        self.gating
    }
    fn stiffness_forms(&self) -> StiffnessForms {
        StiffnessForms::Products
    }

    fn add_torques(
        &self,
        state: &State,
        clock: &Clock,
        _work: &mut FieldWork,
        tau: &mut [f64],
    ) -> Result<(), FieldError> {
        let (force, moment) = self.wrench(state, clock).map_err(|e| self.fail(e))?;
        let p = state.data.frame_point(self.frame, &self.point);
        // τ += Jᵀ F at the point, + J_ωᵀ M (Eq. 5).
        state.data.add_force_torques(state.model, self.frame, &p, &force, tau);
        if moment != Vector3::zeros() {
            state.data.add_moment_torques(state.model, self.frame, &moment, tau);
        }
        Ok(())
    }

    fn add_stiffness(
        &self,
        state: &State,
        _: &Clock,
        _work: &mut FieldWork,
        jacobian: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        if let Some(k) = self.stiffness {
            let p = state.data.frame_point(self.frame, &self.point);
            state.data.jacobian_into(state.model, self.frame, &p, jacobian);
            let jv = jacobian.fixed_rows::<3>(0);
            *h += k * jv.transpose() * jv;
        }
    }

    fn add_stiffness_product(&self, state: &State, _: &Clock, _work: &mut FieldWork, v: &[f64], out: &mut [f64]) {
        if let Some(k) = self.stiffness {
            // out += k Jᵀ (J v), matrix-free.
            let p = state.data.frame_point(self.frame, &self.point);
            let jv = state.data.point_velocity(state.model, self.frame, &p, v);
            state.data.add_force_torques(state.model, self.frame, &p, &(k * jv), out);
        }
    }
}
