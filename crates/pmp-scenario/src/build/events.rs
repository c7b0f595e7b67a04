//! `[[events]]`: each event checked against the task it names and scheduled on the simulation.

use nalgebra::Vector3;
use pmp_field::Goal;
use pmp_synergy::{Retiming, Simulation};

use super::bodies::BuiltBody;
use super::goals::{GoalKeys, GoalTask, point_goal, position_of, rotation_goal};
use crate::ScenarioError;
use crate::check::{DURATION, TIME, err, within};
use crate::format::{EventSpec, PolicySpec};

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
        let t = within(&format!("{path}.t"), e.t, TIME)?;
        if t < simulation.time() {
            return Err(err(
                &format!("{path}.t"),
                format!("{t} s is before the gesture starts ({} s)", simulation.time()),
            ));
        }
        let task = find_task(e, tasks, bodies, &path)?;
        let body = &bodies[task.body];
        let keys = GoalKeys::of_event(e);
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
            (PolicySpec::NewGate, Some(d)) => {
                Retiming::NewGate { duration: within(&format!("{path}.duration"), d, DURATION)? }
            }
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
            let closest = pmp_chain::names::closest(&e.task, tasks.iter().map(|t| t.name.as_str()));
            let hint = closest.map_or(String::new(), |c| format!("; did you mean `{c}`?"));
            Err(err(
                &format!("{path}.task"),
                format!("no position or pose task `{}`{hint} (tasks with a goal: {})", e.task, known.join(", ")),
            ))
        }
        _ => Err(err(&format!("{path}.body"), format!("several bodies have a task `{}`: say which body", e.task))),
    }
}
