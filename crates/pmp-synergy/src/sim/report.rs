//! Joint-limit tracking during a run and the end report.

use pmp_field::{Clock, State, TaskKind, TaskSample};

use super::RunOptions;
use super::eval::{Flow, kinematics_failed};
use crate::SynergyError;
use crate::report::{BodyReport, Report, TaskReport};

impl Flow {
    /// Updates each body's worst joint-limit violation with the current posture.
    pub(super) fn track_limits(&mut self) {
        for (body, w) in self.scene.bodies.iter().zip(self.bodies.iter_mut()) {
            let q = w.of(&self.y);
            for (v, x) in body.model.variables().iter().zip(q) {
                if let Some(l) = v.limits {
                    w.worst_violation = w.worst_violation.max(-l.margin(*x));
                }
            }
        }
    }

    /// The report of the gesture so far: each task against its tolerance, each body's posture
    /// and limit margins. `converged`: every deadline segment ended with the posture settled.
    pub(super) fn report(&mut self, options: &RunOptions, converged: bool) -> Result<Report, SynergyError> {
        let y = self.y.clone();
        let clock_sigma = self.sigma.clone();
        let mut tasks = Vec::new();
        let mut bodies = Vec::new();
        for (bi, (body, w)) in self.scene.bodies.iter().zip(self.bodies.iter_mut()).enumerate() {
            let q = w.of(&y);
            w.data.update(&body.model, q).map_err(kinematics_failed(self.t))?;
            let state = State { model: &body.model, data: &w.data, q };
            let clock = Clock { t: self.t, sigma: &clock_sigma };
            let bound = self.scene.bindings.iter().zip(&self.closed).filter(|(b, _)| b.body == bi);
            for (binding, closed) in bound {
                // Judged when its gate closed, if that was before now.
                let (at, task) = match closed {
                    Some((at, task)) if *at < self.t => (*at, *task),
                    _ => (self.t, binding.field.task(&state, &clock)),
                };
                if let Some(TaskSample { kind, value, goal, error, .. }) = task {
                    let tolerance = match kind {
                        TaskKind::Position => options.position_tolerance,
                        TaskKind::Pose => options.orientation_tolerance,
                        TaskKind::Other => options.position_tolerance,
                    };
                    tasks.push(TaskReport {
                        body: body.name.clone(),
                        field: binding.field.name().to_owned(),
                        kind,
                        error,
                        tolerance,
                        reached: error <= tolerance,
                        value,
                        goal,
                        at,
                    });
                }
            }
            let margins: Vec<Option<f64>> =
                body.model.variables().iter().zip(q).map(|(v, x)| v.limits.map(|l| l.margin(*x))).collect();
            let min_margin = margins.iter().flatten().copied().fold(f64::INFINITY, f64::min);
            bodies.push(BodyReport {
                name: body.name.clone(),
                joint_names: body.model.variables().iter().map(|v| v.name.clone()).collect(),
                q: q.to_vec(),
                limit_margins: margins,
                min_limit_margin: min_margin,
                worst_limit_violation: w.worst_violation,
                limit_use: Vec::new(),
                speed_ceiling: w.ceiling_hit,
            });
        }
        let within = bodies.iter().all(|b| b.worst_limit_violation <= 0.0);
        Ok(Report {
            reached: tasks.iter().all(|t| t.reached),
            within_limits: within,
            final_time: self.t,
            converged,
            tasks,
            bodies,
            timing: None,
            stats: self.stats,
        })
    }
}
