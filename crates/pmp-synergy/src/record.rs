//! What a gesture did, sample by sample.

use nalgebra::Vector3;
use pmp_field::TaskSample;

use crate::Scene;

/// One field's state at a sample.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskTrace {
    /// The task (value, moving target, goal, error), if the field serves one.
    pub task: Option<TaskSample>,
    /// ẋ = J q̇ of the task.
    pub velocity: Option<Vector3<f64>>,
    /// |τ| of the field (before gating).
    pub torque_norm: f64,
}

/// One body's state at a sample.
#[derive(Debug, Clone, PartialEq)]
pub struct BodySample {
    pub q: Vec<f64>,
    /// q̇: with the adaptive integrator, the derivative of the recorded path (a fourth-order
    /// stencil on the samples, which are its states); with Euler, the flow it applied.
    pub qdot: Vec<f64>,
}

/// The state of the scene at time `t`.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    pub t: f64,
    /// Γ of every gate (exact; Euler's saturated values show in its σ).
    pub gamma: Vec<f64>,
    /// Progress σ of every gate as the integrator used it.
    pub sigma: Vec<f64>,
    pub bodies: Vec<BodySample>,
    /// One entry per field, in [`Record::fields`] order.
    pub tasks: Vec<TaskTrace>,
}

/// A field's place in a record.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldInfo {
    pub body: String,
    pub name: String,
}

/// The samples of a gesture: at its start, at every record interval, and at its end.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    pub bodies: Vec<String>,
    pub fields: Vec<FieldInfo>,
    pub samples: Vec<Sample>,
}

impl Record {
    pub(crate) fn new(scene: &Scene) -> Self {
        let mut fields = Vec::new();
        for (bi, body) in scene.bodies.iter().enumerate() {
            for b in scene.bindings.iter().filter(|b| b.body == bi) {
                fields.push(FieldInfo { body: body.name.clone(), name: b.field.name().to_owned() });
            }
        }
        Self { bodies: scene.bodies.iter().map(|b| b.name.clone()).collect(), fields, samples: Vec::new() }
    }

    /// Index of the field `name` on body `body`.
    pub fn field(&self, body: &str, name: &str) -> Option<usize> {
        self.fields.iter().position(|f| f.body == body && f.name == name)
    }

    /// Sample times.
    pub fn times(&self) -> Vec<f64> {
        self.samples.iter().map(|s| s.t).collect()
    }

    fn task_series<T>(&self, field: usize, f: impl Fn(&TaskTrace) -> Option<T>) -> Vec<T> {
        self.samples.iter().filter_map(|s| s.tasks.get(field).and_then(&f)).collect()
    }

    /// The task value x(q) over time (the hand path of a position field).
    pub fn task_values(&self, field: usize) -> Vec<Vector3<f64>> {
        self.task_series(field, |t| t.task.map(|s| s.value))
    }

    /// The moving target p_T(t) over time.
    pub fn moving_targets(&self, field: usize) -> Vec<Vector3<f64>> {
        self.task_series(field, |t| t.task.map(|s| s.moving_target))
    }

    /// Distance to the goal over time.
    pub fn task_errors(&self, field: usize) -> Vec<f64> {
        self.task_series(field, |t| t.task.map(|s| s.error))
    }

    /// |ẋ| over time.
    pub fn task_speeds(&self, field: usize) -> Vec<f64> {
        self.task_series(field, |t| t.velocity.map(|v| v.norm()))
    }

    /// |τ| of a field over time.
    pub fn torque_norms(&self, field: usize) -> Vec<f64> {
        self.task_series(field, |t| Some(t.torque_norm))
    }

    /// Joint angles of body `body` over time.
    pub fn joint_angles(&self, body: usize) -> Vec<Vec<f64>> {
        self.samples.iter().map(|s| s.bodies[body].q.clone()).collect()
    }
}
