//! Position and pose tasks on a learned forward model (`network = "FILE"`, from `pmp learn`).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use pmp_neural::{Network, Output};

use super::bodies::BuiltBody;
use super::goals::{TaskModel, frame};
use crate::ScenarioError;
use crate::check::err;
use crate::format::TaskKindSpec;

/// The learned forward models of a scenario's tasks, each file loaded once (several tasks may
/// share one).
pub(super) struct Networks<'a> {
    /// The folder of relative paths.
    dir: &'a Path,
    loaded: HashMap<PathBuf, Arc<Network>>,
}

/// What a position or pose task acts on: its keys `network` and `frame`, and its kind.
pub(super) struct TaskOn<'a> {
    pub network: Option<&'a str>,
    pub frame: Option<&'a str>,
    pub kind: TaskKindSpec,
}

impl<'a> Networks<'a> {
    /// No network loaded yet; files are relative to `dir`.
    pub fn new(dir: &'a Path) -> Self {
        Self { dir, loaded: HashMap::new() }
    }

    /// The task's `network` (loaded once), checked against the body (same joints in the same
    /// order, an output of the task's kind, the task's `frame` if given); without `network`,
    /// the task's frame of the body's kinematics.
    pub fn task_model(&mut self, t: &TaskOn, body: &BuiltBody, path: &str) -> Result<TaskModel, ScenarioError> {
        let Some(file) = t.network else { return Ok(TaskModel::Kinematics(frame(body, t.frame, path)?)) };
        let key = format!("{path}.network");
        let file = self.dir.join(file);
        let network = match self.loaded.get(&file) {
            Some(n) => n.clone(),
            None => {
                let n = Arc::new(Network::load(&file).map_err(|e| err(&key, e))?);
                self.loaded.insert(file.clone(), n.clone());
                n
            }
        };
        check(t, &network, &file, body, path)?;
        Ok(TaskModel::Learned(network))
    }
}

/// Whether `network` (from `file`) fits the task and the body.
fn check(t: &TaskOn, network: &Network, file: &Path, body: &BuiltBody, path: &str) -> Result<(), ScenarioError> {
    let key = format!("{path}.network");
    let shown = file.display();
    let (expected, got) =
        (if t.kind == TaskKindSpec::Pose { Output::Rotation } else { Output::Position }, network.architecture().output);
    if expected != got {
        let what = |o: Output| if o == Output::Position { "position" } else { "rotation" };
        return Err(err(
            &key,
            format!(
                "`{shown}` predicts a {} but a `{}` task needs a {} (pmp learn --output {})",
                what(got),
                t.kind.name(),
                what(expected),
                what(expected)
            ),
        ));
    }
    let joints: Vec<&str> = body.model.variables().iter().map(|v| v.name.as_str()).collect();
    if network.inputs() != body.model.dof() {
        return Err(err(
            &key,
            format!(
                "`{shown}` has {} inputs but body `{}` has {} degrees of freedom ({}): it was trained on another body",
                network.inputs(),
                body.name,
                body.model.dof(),
                joints.join(", ")
            ),
        ));
    }
    if network.joints() != joints {
        return Err(err(
            &key,
            format!(
                "`{shown}` was trained on joints {} but body `{}` has {}",
                network.joints().join(", "),
                body.name,
                joints.join(", ")
            ),
        ));
    }
    if let Some(f) = t.frame
        && f != network.frame()
    {
        return Err(err(
            &format!("{path}.frame"),
            format!("`{f}`, but `{shown}` models frame `{}` (drop `frame` or make them agree)", network.frame()),
        ));
    }
    // The network predicts positions in the frame of the body it babbled on: a body placed
    // elsewhere would need its goals moved into that frame (rotations are unaffected).
    if t.kind == TaskKindSpec::Position && body.placed {
        return Err(err(
            &key,
            format!(
                "body `{}` has a `translation`, but a learned model predicts positions relative to the base it babbled on: place the body at the origin",
                body.name
            ),
        ));
    }
    Ok(())
}
