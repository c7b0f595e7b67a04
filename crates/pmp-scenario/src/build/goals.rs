//! Goals of position and pose tasks, and of the events that change them: a point, a path or a
//! rotation, from exactly one of the keys that can give it.

use std::sync::Arc;

use nalgebra::{Matrix3, Rotation3, Vector3};
use pmp_chain::{Data, FrameId, Model, Pose};
use pmp_field::{Goal, Interpolation, Waypoints};
use pmp_neural::Network;
use pmp_synergy::FieldId;

use super::bodies::BuiltBody;
use crate::ScenarioError;
use crate::check::{POSITION, axis_angle, degrees, err, rotation_matrix, vec3, waypoint};
use crate::format::{EventSpec, InterpolationSpec, PoseTask, PositionTask};

/// What a position or pose task measures: a frame of the body's kinematics, or the output of a
/// learned forward model.
#[derive(Clone)]
pub(super) enum TaskModel {
    Kinematics(FrameId),
    Learned(Arc<Network>),
}

/// A position or pose task, for the events that change its goal.
pub(super) struct GoalTask {
    pub body: usize,
    pub name: String,
    pub pose: bool,
    pub field: FieldId,
    pub on: TaskModel,
}

/// The keys that give a goal, in a task or in an event.
pub(super) struct GoalKeys<'a> {
    pub goal: Option<[f64; 3]>,
    pub goal_offset: Option<[f64; 3]>,
    pub goal_posture_deg: Option<&'a Vec<f64>>,
    pub goal_waypoints: Option<&'a Vec<[f64; 4]>>,
    pub goal_interpolation: Option<InterpolationSpec>,
    pub axis: Option<[f64; 3]>,
    pub angle_deg: Option<f64>,
    pub matrix: Option<[[f64; 3]; 3]>,
}

impl<'a> GoalKeys<'a> {
    /// A position task's goal keys.
    pub fn of_position(t: &'a PositionTask) -> Self {
        Self {
            goal: t.goal,
            goal_offset: t.goal_offset,
            goal_posture_deg: t.goal_posture_deg.as_ref(),
            goal_waypoints: t.goal_waypoints.as_ref(),
            goal_interpolation: t.goal_interpolation,
            axis: None,
            angle_deg: None,
            matrix: None,
        }
    }

    /// A pose task's goal keys.
    pub fn of_pose(t: &'a PoseTask) -> Self {
        Self {
            goal: None,
            goal_offset: None,
            goal_posture_deg: t.goal_posture_deg.as_ref(),
            goal_waypoints: None,
            goal_interpolation: None,
            axis: t.axis,
            angle_deg: t.angle_deg,
            matrix: t.matrix,
        }
    }

    /// An event's goal keys (of either kind: the event's task says which it needs).
    pub fn of_event(e: &'a EventSpec) -> Self {
        Self {
            goal: e.goal,
            goal_offset: e.goal_offset,
            goal_posture_deg: e.goal_posture_deg.as_ref(),
            goal_waypoints: e.goal_waypoints.as_ref(),
            goal_interpolation: e.goal_interpolation,
            axis: e.axis,
            angle_deg: e.angle_deg,
            matrix: e.matrix,
        }
    }

    /// Whether any key of a point goal is given.
    pub fn any_point(&self) -> bool {
        self.goal.is_some()
            || self.goal_offset.is_some()
            || self.goal_posture_deg.is_some()
            || self.goal_waypoints.is_some()
    }
}

/// A position goal from exactly one of `goal`, `goal_offset` (from the frame's position at the
/// start posture), `goal_posture_deg`, `goal_waypoints`; `None` if none or several are given.
pub(super) fn point_goal(
    keys: &GoalKeys,
    position_at: &dyn Fn(&[f64]) -> Vector3<f64>,
    body: &BuiltBody,
    path: &str,
) -> Result<Option<Goal>, ScenarioError> {
    if keys.goal_interpolation.is_some() && keys.goal_waypoints.is_none() {
        return Err(err(&format!("{path}.goal_interpolation"), "only `goal_waypoints` are interpolated"));
    }
    Ok(Some(match (keys.goal, keys.goal_offset, keys.goal_posture_deg, keys.goal_waypoints) {
        (Some(goal), None, None, None) => Goal::Point(vec3(&format!("{path}.goal"), goal, POSITION)?),
        (None, Some(offset), None, None) => {
            Goal::Point(position_at(&body.q0) + vec3(&format!("{path}.goal_offset"), offset, POSITION)?)
        }
        (None, None, Some(q), None) => {
            Goal::Point(position_at(&posture(body, q, &format!("{path}.goal_posture_deg"))?))
        }
        (None, None, None, Some(points)) => {
            let key = format!("{path}.goal_waypoints");
            let points = points
                .iter()
                .enumerate()
                .map(|(k, p)| waypoint(&format!("{key}[{k}]"), *p))
                .collect::<Result<Vec<_>, ScenarioError>>()?;
            let interpolation = match keys.goal_interpolation {
                Some(InterpolationSpec::Cubic) => Interpolation::Cubic,
                Some(InterpolationSpec::Linear) | None => Interpolation::Linear,
            };
            Goal::Path(Arc::new(Waypoints::new(points).map_err(|e| err(&key, e))?.interpolated(interpolation)))
        }
        _ => return Ok(None),
    }))
}

/// A pose goal from exactly one of `axis` with `angle_deg`, `matrix`, `goal_posture_deg` (the
/// rotation the task's frame, or its learned model, has there); `None` if none or several.
pub(super) fn rotation_goal(
    keys: &GoalKeys,
    on: &TaskModel,
    body: &BuiltBody,
    path: &str,
) -> Result<Option<Rotation3<f64>>, ScenarioError> {
    Ok(Some(match (keys.axis, keys.angle_deg, keys.matrix, keys.goal_posture_deg) {
        (Some(axis), Some(angle), None, None) => axis_angle(path, axis, angle)?,
        (None, None, Some(m), None) => rotation_matrix(&format!("{path}.matrix"), m)?,
        (None, None, None, Some(q)) => {
            let q = posture(body, q, &format!("{path}.goal_posture_deg"))?;
            match on {
                TaskModel::Kinematics(f) => frame_pose(&body.model, &q, *f).rotation,
                // The rotation the network predicts there, made orthonormal.
                TaskModel::Learned(n) => nearest_rotation(&Matrix3::from_row_slice(&n.predict(&q))),
            }
        }
        _ => return Ok(None),
    }))
}

/// The frame's position at posture `q`: by the body's kinematics or by its learned model.
pub(super) fn position_of(on: &TaskModel, body: &BuiltBody, q: &[f64]) -> Vector3<f64> {
    match on {
        TaskModel::Kinematics(f) => frame_pose(&body.model, q, *f).translation.vector,
        TaskModel::Learned(n) => Vector3::from_column_slice(&n.predict(q)),
    }
}

/// The frame `name` (the key `{path}.frame`) of the body.
pub(super) fn frame(body: &BuiltBody, name: Option<&str>, path: &str) -> Result<FrameId, ScenarioError> {
    let key = format!("{path}.frame");
    let name = name.ok_or_else(|| err(&key, "missing: which frame of the body"))?;
    body.model.frame_id(name).map_err(|_| {
        let hint = pmp_chain::names::hint(name, body.model.frames());
        err(&key, format!("unknown frame `{name}` of body `{}`{hint}", body.name))
    })
}

/// A posture of the body (deg), in radians, with one value per degree of freedom.
pub(super) fn posture(body: &BuiltBody, q: &[f64], path: &str) -> Result<Vec<f64>, ScenarioError> {
    let q = degrees(path, q)?;
    if q.len() != body.model.dof() {
        return Err(err(
            path,
            format!("{} values for the {} degrees of freedom of `{}`", q.len(), body.model.dof(), body.name),
        ));
    }
    Ok(q)
}

/// The rotation nearest to `m` (Frobenius norm), by SVD: a network's rotation matrix is only
/// nearly orthonormal.
fn nearest_rotation(m: &Matrix3<f64>) -> Rotation3<f64> {
    let svd = m.svd(true, true);
    let (u, v_t) = (svd.u.expect("computed"), svd.v_t.expect("computed"));
    let mut d = Matrix3::identity();
    if (u * v_t).determinant() < 0.0 {
        d[(2, 2)] = -1.0;
    }
    Rotation3::from_matrix_unchecked(u * d * v_t)
}

fn frame_pose(model: &Model, q: &[f64], frame: FrameId) -> Pose {
    let mut data = Data::new(model);
    data.update(model, q).expect("posture checked against the model");
    *data.frame_pose(frame)
}
