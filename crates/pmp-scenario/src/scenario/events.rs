//! `[[events]]`: changes of a task's goal in mid-gesture.
//!
//! ```toml
//! [[events]]
//! t = 0.4                 # when (s)
//! task = "reach"          # a position or pose task, by name (`body` too if two bodies share it)
//! goal = [0.1, -0.5, 0.3] # the new goal, in any form the task's kind takes
//! policy = "new_gate"     # or "keep_deadline" (the default)
//! duration = 0.8          # new_gate: the gesture now ends this long after t
//! ```

use nalgebra::Vector3;
use pmp_field::Goal;
use pmp_synergy::{Retiming, Simulation};
use serde::Deserialize;

use super::{BuiltBody, GoalKeys, GoalTask, err, finite, point_goal, position_of, positive, rotation_goal};
use crate::ScenarioError;

/// One `[[events]]` entry as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EventSpec {
    /// When the goal changes (s).
    pub t: f64,
    /// The task's name.
    pub task: String,
    /// The task's body, when several bodies have a task of that name.
    pub body: Option<String>,
    /// The new goal of a position task: a point (m)…
    pub goal: Option<[f64; 3]>,
    /// …relative to the frame's start position…
    pub goal_offset: Option<[f64; 3]>,
    /// …the frame's position (or a pose task's rotation) at this posture (deg)…
    pub goal_posture_deg: Option<Vec<f64>>,
    /// …or a moving point, [t, x, y, z] waypoints.
    pub goal_waypoints: Option<Vec<[f64; 4]>>,
    /// `linear` (default) or `cubic` passing of `goal_waypoints`.
    pub goal_interpolation: Option<super::InterpolationSpec>,
    /// The new goal of a pose task: an axis and an angle (deg)…
    pub axis: Option<[f64; 3]>,
    /// The angle about `axis` (deg).
    pub angle_deg: Option<f64>,
    /// …or a rotation matrix (rows).
    pub matrix: Option<[[f64; 3]; 3]>,
    /// `keep_deadline` (default) or `new_gate`.
    #[serde(default)]
    pub policy: PolicySpec,
    /// new_gate: how long from `t` the gesture now takes (s).
    pub duration: Option<f64>,
}

/// How the gesture is timed after the change.
#[derive(Debug, Deserialize, Default, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum PolicySpec {
    /// It still ends at its gate's deadline.
    #[default]
    KeepDeadline,
    /// Its gate is re-timed to end `duration` after the event.
    NewGate,
}

/// Checks every event and schedules it on the simulation; returns the event times.
pub(super) fn schedule(
    events: &[EventSpec],
    tasks: &[GoalTask],
    bodies: &[BuiltBody],
    simulation: &mut Simulation,
) -> Result<Vec<f64>, ScenarioError> {
    let mut times = Vec::with_capacity(events.len());
    for (i, e) in events.iter().enumerate() {
        let path = format!("events[{i}]");
        let t = finite(&format!("{path}.t"), e.t)?;
        if t < simulation.time() {
            return Err(err(
                &format!("{path}.t"),
                format!("{t} s is before the gesture starts ({} s)", simulation.time()),
            ));
        }
        let task = find_task(e, tasks, bodies, &path)?;
        let body = &bodies[task.body];
        let keys = GoalKeys {
            goal: e.goal,
            goal_offset: e.goal_offset,
            goal_posture_deg: e.goal_posture_deg.as_ref(),
            goal_waypoints: e.goal_waypoints.as_ref(),
            goal_interpolation: e.goal_interpolation,
            axis: e.axis,
            angle_deg: e.angle_deg,
            matrix: e.matrix,
        };
        let goal = if task.pose {
            if keys.goal.is_some() || keys.goal_offset.is_some() || keys.goal_waypoints.is_some() {
                return Err(err(
                    &path,
                    format!(
                        "`{}` is a pose task: give `axis` with `angle_deg`, `matrix` or `goal_posture_deg`",
                        task.name
                    ),
                ));
            }
            rotation_goal(&keys, &task.on, body, &path)?.map(Goal::Rotation)
        } else {
            if keys.axis.is_some() || keys.angle_deg.is_some() || keys.matrix.is_some() {
                return Err(err(
                    &path,
                    format!("`{}` is a position task: give a point goal, not a rotation", task.name),
                ));
            }
            let position_at = |q: &[f64]| -> Vector3<f64> { position_of(&task.on, body, q) };
            point_goal(&keys, &position_at, body, &path)?
        };
        let goal = goal.ok_or_else(|| {
            err(
                &path,
                if task.pose {
                    "an event on a pose task needs exactly one of `axis` with `angle_deg`, `matrix`, `goal_posture_deg`"
                } else {
                    "an event on a position task needs exactly one of `goal`, `goal_offset`, `goal_posture_deg`, `goal_waypoints`"
                },
            )
        })?;
        let timing = match (e.policy, e.duration) {
            (PolicySpec::KeepDeadline, None) => Retiming::KeepDeadline,
            (PolicySpec::KeepDeadline, Some(_)) => {
                return Err(err(&format!("{path}.duration"), "only a `new_gate` event takes a duration"));
            }
            (PolicySpec::NewGate, Some(d)) => Retiming::NewGate { duration: positive(&format!("{path}.duration"), d)? },
            (PolicySpec::NewGate, None) => {
                return Err(err(&format!("{path}.duration"), "missing: a `new_gate` event needs the new duration (s)"));
            }
        };
        simulation.schedule(t, task.field, goal, timing).map_err(|e| err(&path, e))?;
        times.push(t);
    }
    Ok(times)
}

/// The position or pose task an event names.
fn find_task<'a>(
    e: &EventSpec,
    tasks: &'a [GoalTask],
    bodies: &[BuiltBody],
    path: &str,
) -> Result<&'a GoalTask, ScenarioError> {
    let named: Vec<&GoalTask> = tasks
        .iter()
        .filter(|t| t.name == e.task && e.body.as_ref().is_none_or(|b| *b == bodies[t.body].name))
        .collect();
    match named.as_slice() {
        [task] => Ok(task),
        [] => {
            let known: Vec<String> = tasks.iter().map(|t| format!("{}/{}", bodies[t.body].name, t.name)).collect();
            Err(err(
                &format!("{path}.task"),
                format!("no position or pose task `{}` (tasks with a goal: {})", e.task, known.join(", ")),
            ))
        }
        _ => Err(err(&format!("{path}.body"), format!("several bodies have a task `{}`: say which body", e.task))),
    }
}
