//! Scenario files (TOML): bodies, gates, tasks, integrator, duration. `scenarios/README.md`
//! documents the format with an annotated example.
//!
//! Parsing is in two stages. serde (with `deny_unknown_fields`) checks the shape: unknown keys
//! and wrong types come back as toml's messages, which name the key and show the line. Then
//! [`Scenario::build`] checks the meaning (known frames and gates, finite numbers, positive
//! durations, posture sizes) and names the offending key as a path such as `tasks[1].frame`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use pmp_chain::{Data, Model, Pose};
use pmp_collide::{Barrier, BodyCollisionField, CollisionModel, ObstacleField, SelfCollisionField, World};
use pmp_field::{
    GateId, Goal, Interpolation, MovingTarget, PoseField, PositionField, PostureField, RangeOfMotion, Stiffness,
    Stroke, Waypoints,
};
use pmp_neural::{LearnedPoseField, LearnedPositionField, Network, Output};
use pmp_synergy::{Compliance, FieldId, Gate, Integrator, RunOptions, Scene, Simulation};
use pmp_urdf::{Robot, Selection};
use serde::Deserialize;

use crate::clearance::{Watch, WatchedBody};
pub(crate) use crate::error::err;
use crate::obstacles::{ObstacleSpec, build_world};
use crate::robot::{LoadedRobot, load_robot};
use crate::{BodyWarning, ScenarioError};

mod events;
pub use events::{EventSpec, PolicySpec};

/// A scenario file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// One line saying what the gesture is.
    #[serde(default)]
    pub description: String,
    /// When to stop (s). Default: the last gate deadline.
    pub duration: Option<f64>,
    /// Record a sample every so many seconds (default 0.005).
    pub record_interval: Option<f64>,
    /// `[integrator]` (default: adaptive).
    #[serde(default)]
    pub integrator: IntegratorSpec,
    /// `[tolerances]`.
    #[serde(default)]
    pub tolerances: Tolerances,
    /// `[[bodies]]`: at least one.
    #[serde(default)]
    pub bodies: Vec<BodySpec>,
    /// `[[gates]]`.
    #[serde(default)]
    pub gates: Vec<GateSpec>,
    /// `[[tasks]]`.
    #[serde(default)]
    pub tasks: Vec<TaskSpec>,
    /// `[[obstacles]]`, shared by every body.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// Changes of goal in mid-gesture.
    #[serde(default)]
    pub events: Vec<EventSpec>,
    /// Measure every body's clearance even without obstacles or collision tasks (default false):
    /// a scenario run without its self- or body-collision task then shows how it would collide.
    #[serde(default)]
    pub measure_clearance: bool,
}

/// `[integrator]`: `kind = "adaptive"` (with `tolerance`) or `kind = "euler"` (with `dt`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "lowercase")]
pub enum IntegratorSpec {
    /// The gate-aware Rosenbrock integrator with step-size control.
    Adaptive {
        /// Its error tolerance (default: the integrator's).
        tolerance: Option<f64>,
    },
    /// The paper's fixed-step Euler integrator.
    Euler {
        /// Its step (s).
        dt: f64,
    },
}

impl Default for IntegratorSpec {
    fn default() -> Self {
        Self::Adaptive { tolerance: None }
    }
}

/// `[tolerances]`: when a task counts as reached.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Tolerances {
    /// Position tasks (m), default 1e-3.
    pub position: Option<f64>,
    /// Pose tasks (deg), default 0.0573 (1e-3 rad).
    pub pose_deg: Option<f64>,
}

/// `[[bodies]]`: a kinematic chain at a posture.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// The body's name (unique).
    pub name: String,
    /// `builtin:paper-arm`, `builtin:paper-arm-left` or a URDF path relative to the scenario file.
    pub robot: String,
    /// URDF only: the chain's base link (default: the robot's root).
    pub base: Option<String>,
    /// URDF only: the chain's tip link (a URDF needs `tip` or `tips`).
    pub tip: Option<String>,
    /// URDF only: several tips, for a tree (two arms on one torso); variables in tip order.
    pub tips: Option<Vec<String>>,
    /// Where the body's base sits in the world (m).
    pub translation: Option<[f64; 3]>,
    /// Initial posture (deg, or m for prismatic joints), base to tip. Default: mid-range.
    pub q0_deg: Option<Vec<f64>>,
    /// Diagonal compliance C (one positive entry per DoF). Default: identity.
    pub compliance: Option<Vec<f64>>,
}

/// `[[gates]]`: a terminal gate (`t0`, `duration`), a constant gate (`t0`, `rate`), or a stroke
/// sequence (`t0`, `duration`, `count`, `overlap`) that makes `count` gates.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GateSpec {
    /// The gate's name (unique), which tasks refer to.
    pub name: String,
    /// When it opens (s, default 0).
    #[serde(default)]
    pub t0: f64,
    /// Terminal gate or stroke sequence: how long (s; each stroke of a sequence).
    pub duration: Option<f64>,
    /// Constant gate Γ = rate (1/s) from t0 on.
    pub rate: Option<f64>,
    /// Stroke sequence: number of strokes.
    pub count: Option<usize>,
    /// Stroke sequence: overlap of consecutive strokes in [0, 1) (0.5 = the paper's).
    pub overlap: Option<f64>,
}

/// `[[tasks]]`: a field on a body, bound to a gate.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSpec {
    /// Name in records and reports (default: the kind).
    pub name: Option<String>,
    /// The body (every kind but `body_collision`).
    #[serde(default)]
    pub body: String,
    /// body_collision: the two bodies kept apart.
    pub bodies: Option<Vec<String>>,
    /// `position`, `pose`, `range_of_motion`, `posture`, `obstacles`, `self_collision` or
    /// `body_collision`.
    pub kind: TaskKindSpec,
    /// The gate whose Γ gates this field.
    pub gate: String,
    /// position/pose: the frame (link or frame name of the body); optional with `model` (the
    /// network's frame).
    pub frame: Option<String>,
    /// position: goal in world coordinates (m).
    pub goal: Option<[f64; 3]>,
    /// position: goal relative to the frame's start position (m).
    pub goal_offset: Option<[f64; 3]>,
    /// position/pose: goal = the frame's position/rotation at this posture of the body (deg).
    pub goal_posture_deg: Option<Vec<f64>>,
    /// position: a moving goal, piecewise linear through [t, x, y, z] waypoints (s, m), met at
    /// the deadline.
    pub goal_waypoints: Option<Vec<[f64; 4]>>,
    /// position: how `goal_waypoints` are passed, `linear` (default) or `cubic` (smooth speed).
    pub goal_interpolation: Option<InterpolationSpec>,
    /// position: via points (m), one stroke each, timed by the stroke sequence `strokes`.
    pub via: Option<Vec<[f64; 3]>>,
    /// position: the stroke-sequence gate for `via` (as many gates as via points).
    pub strokes: Option<String>,
    /// pose: goal rotation as an axis (any length) and an angle (deg)…
    pub axis: Option<[f64; 3]>,
    /// …the angle about `axis` (deg)…
    pub angle_deg: Option<f64>,
    /// …or as a 3×3 rotation matrix (rows).
    pub matrix: Option<[[f64; 3]; 3]>,
    /// position/pose: target rate K₁/B (K₃/B), default 1.
    pub k1: Option<f64>,
    /// position: curl of the target's force lines in the xy-plane (deg, |α| < 90), default 0.
    pub alpha_deg: Option<f64>,
    /// position/pose: field stiffness K₂ (K₄), default 50 (15 for pose).
    pub k2: Option<f64>,
    /// range_of_motion/posture: gain (default 1).
    pub k: Option<f64>,
    /// range_of_motion: γ (default 50).
    pub gamma: Option<f64>,
    /// posture: rest posture (deg), default the body's start posture.
    pub rest_deg: Option<Vec<f64>>,
    /// obstacles, self_collision, body_collision: influence distance d₀ (m), default 0.1.
    pub influence: Option<f64>,
    /// obstacles: only these links' shapes.
    pub links: Option<Vec<String>>,
    /// obstacles, self_collision, body_collision: `shapes` (default) or `capsules`.
    /// position/pose: a network file written by `pmp learn` (relative to the scenario file):
    /// the field then acts on the learned forward model instead of the body's kinematics.
    pub model: Option<String>,
    /// self_collision: link pairs allowed to touch.
    pub allow: Option<Vec<[String; 2]>>,
}

/// `goal_interpolation`: how a moving goal passes its waypoints.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum InterpolationSpec {
    /// Piecewise linear.
    Linear,
    /// Cubic, with a continuous speed.
    Cubic,
}

/// Which collision geometry a collision field uses (the `model` key of a collision task).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CollisionKindSpec {
    /// The links' collision shapes (mesh hulls, primitives).
    #[default]
    Shapes,
    /// One bounding capsule per link: cheaper, more conservative.
    Capsules,
}

/// The kinds of task a scenario can ask for.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum TaskKindSpec {
    /// A frame's position toward a goal (Eq. 7).
    Position,
    /// A frame's rotation toward a goal (Rodrigues, Eqs. 16–17).
    Pose,
    /// The range-of-motion barrier (Eq. 10).
    RangeOfMotion,
    /// A pull toward a rest posture.
    Posture,
    /// The body's shapes kept off the obstacles.
    Obstacles,
    /// The body's links kept apart.
    SelfCollision,
    /// Two bodies kept apart.
    BodyCollision,
}

/// A ready scenario: the simulation and how to run it.
pub struct Built {
    /// The scene, ready to run.
    pub simulation: Simulation,
    /// How to run it (duration, record interval, tolerances).
    pub options: RunOptions,
    /// Gate names, in scene order (stroke sequences as `name[i]`).
    pub gate_names: Vec<String>,
    /// Via points of each record field (empty for single-goal tasks), in record field order.
    pub via: Vec<(String, String, Vec<Vector3<f64>>)>,
    /// The scenario's obstacles (possibly none).
    pub world: Arc<World>,
    /// The clearance checks, when the scenario has obstacles or collision tasks (or `measure_clearance`).
    pub watch: Option<Watch>,
    /// When the scenario's events change a goal (s), for the plots.
    pub event_times: Vec<f64>,
    /// What loading the bodies' URDFs warned about (defects that were read past).
    pub warnings: Vec<BodyWarning>,
    /// The scenario's `description`.
    pub description: String,
}

/// A field added to a scenario's scene by [`Scenario::build_with`]: bound to the body and the
/// gate of these names, made from the body's model (to look its frames up) when the scene is
/// built. `make`'s error becomes the message of the key `fields[i]`.
pub struct ExtraField {
    /// The body's name.
    pub body: String,
    /// The gate's name (a single gate, not a stroke sequence).
    pub gate: String,
    /// Makes the field from the body's model.
    pub make: MakeField,
}

/// How an [`ExtraField`] is made: from the body's model, or why not.
pub type MakeField = Box<dyn FnOnce(&Model) -> Result<Box<dyn pmp_field::Field>, String>>;

pub(crate) fn finite(path: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() { Ok(v) } else { Err(err(path, format!("must be a finite number, got {v}"))) }
}

pub(crate) fn positive(path: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v > 0.0 { Ok(v) } else { Err(err(path, format!("must be finite and positive, got {v}"))) }
}

pub(crate) fn vec3(path: &str, v: [f64; 3]) -> Result<Vector3<f64>, ScenarioError> {
    for (i, x) in v.iter().enumerate() {
        finite(&format!("{path}[{i}]"), *x)?;
    }
    Ok(Vector3::from(v))
}

fn degrees(path: &str, v: &[f64]) -> Result<Vec<f64>, ScenarioError> {
    v.iter().enumerate().map(|(i, d)| finite(&format!("{path}[{i}]"), *d).map(f64::to_radians)).collect()
}

/// Reads and parses a scenario file; the messages name the file and the key.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read { path: path.to_owned(), source })?;
    Scenario::from_toml_str(&text).map_err(|e| e.in_file(path))
}

struct BuiltBody {
    name: String,
    model: Model,
    q0: Vec<f64>,
    /// The URDF selection the model was cut from (`None` for a built-in model).
    robot: Option<Robot>,
    /// Its collision shapes, loaded when the scenario has obstacles or collision tasks.
    collision: Option<CollisionModel>,
}

impl Scenario {
    /// Parses a scenario from its TOML text (the shape only: [`Scenario::build`] checks the
    /// meaning). The message names the key and shows the line.
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        toml::from_str(text).map_err(|e| ScenarioError::Parse { message: e.to_string() })
    }

    /// Checks the scenario and builds its simulation. `dir` is the scenario file's folder
    /// (URDF paths are relative to it).
    pub fn build(&self, dir: &Path) -> Result<Built, ScenarioError> {
        self.build_with(dir, Vec::new())
    }

    /// [`build`](Self::build), with fields the format cannot name (a Python callable, a
    /// user's own [`Field`](pmp_field::Field) type) bound to the scenario's bodies and gates by
    /// name, after its tasks. Their errors are keyed `fields[i]`.
    pub fn build_with(&self, dir: &Path, extra: Vec<ExtraField>) -> Result<Built, ScenarioError> {
        let integrator = match self.integrator {
            IntegratorSpec::Adaptive { tolerance: None } => Integrator::default(),
            IntegratorSpec::Adaptive { tolerance: Some(t) } => {
                Integrator::Adaptive { tolerance: positive("integrator.tolerance", t)? }
            }
            IntegratorSpec::Euler { dt } => Integrator::Euler { dt: positive("integrator.dt", dt)? },
        };
        let defaults = RunOptions::default();
        let options = RunOptions {
            until: self.duration.map(|d| positive("duration", d)).transpose()?,
            record_interval: Some(
                self.record_interval.map(|r| positive("record_interval", r)).transpose()?.unwrap_or(0.005),
            ),
            position_tolerance: match self.tolerances.position {
                Some(t) => positive("tolerances.position", t)?,
                None => defaults.position_tolerance,
            },
            orientation_tolerance: match self.tolerances.pose_deg {
                Some(t) => positive("tolerances.pose_deg", t)?.to_radians(),
                None => defaults.orientation_tolerance,
            },
            stop_when_reached: false,
            max_evaluations: None,
        };
        if self.bodies.is_empty() {
            return Err(err("bodies", "a scenario needs at least one [[bodies]] entry"));
        }
        if let Some(r) = options.record_interval {
            let span = options.until.unwrap_or(1.0);
            if span / r > 2e6 {
                return Err(err("record_interval", format!("{r} s gives more than 2 million samples")));
            }
        }

        let mut scene = Scene::new();
        // Gates: name → ids (one for a single gate, `count` for a stroke sequence).
        let mut gates: HashMap<&str, Vec<GateId>> = HashMap::new();
        let mut gate_names = Vec::new();
        for (i, g) in self.gates.iter().enumerate() {
            let path = format!("gates[{i}]");
            if gates.contains_key(g.name.as_str()) {
                return Err(err(&format!("{path}.name"), format!("duplicate gate name `{}`", g.name)));
            }
            let t0 = finite(&format!("{path}.t0"), g.t0)?;
            let made: Vec<Gate> = match (g.duration, g.rate, g.count) {
                (Some(d), None, None) => {
                    if g.overlap.is_some() {
                        return Err(err(
                            &format!("{path}.overlap"),
                            "only a stroke sequence (with `count`) has an overlap",
                        ));
                    }
                    vec![Gate::terminal(t0, positive(&format!("{path}.duration"), d)?).map_err(|e| err(&path, e))?]
                }
                (None, Some(rate), None) => {
                    vec![Gate::constant(t0, finite(&format!("{path}.rate"), rate)?).map_err(|e| err(&path, e))?]
                }
                (Some(d), None, Some(count)) => {
                    let d = positive(&format!("{path}.duration"), d)?;
                    if count == 0 {
                        return Err(err(&format!("{path}.count"), "a stroke sequence needs at least one stroke"));
                    }
                    let overlap = finite(&format!("{path}.overlap"), g.overlap.unwrap_or(0.5))?;
                    if !(0.0..1.0).contains(&overlap) {
                        return Err(err(&format!("{path}.overlap"), format!("must be in [0, 1), got {overlap}")));
                    }
                    Gate::strokes(t0, d, count, overlap).map_err(|e| err(&path, e))?
                }
                _ => {
                    return Err(err(
                        &path,
                        "give `duration` (terminal gate), `duration` and `count` (stroke sequence), or `rate` (constant gate)",
                    ));
                }
            };
            let single = made.len() == 1 && g.count.is_none();
            let ids = made
                .into_iter()
                .enumerate()
                .map(|(k, gate)| {
                    gate_names.push(if single { g.name.clone() } else { format!("{}[{k}]", g.name) });
                    scene.add_gate(gate)
                })
                .collect();
            gates.insert(&g.name, ids);
        }

        let mut bodies: Vec<BuiltBody> = Vec::new();
        let mut warnings = Vec::new();
        for (i, b) in self.bodies.iter().enumerate() {
            let path = format!("bodies[{i}]");
            if bodies.iter().any(|x| x.name == b.name) {
                return Err(err(&format!("{path}.name"), format!("duplicate body name `{}`", b.name)));
            }
            let (model, robot) = load_body(b, dir, &path, &mut warnings)?;
            let model = match b.translation {
                Some(t) => {
                    let t = vec3(&format!("{path}.translation"), t)?;
                    model.placed_at(&Pose::translation(t.x, t.y, t.z))
                }
                None => model,
            };
            let q0 = match &b.q0_deg {
                Some(q) => degrees(&format!("{path}.q0_deg"), q)?,
                None => model.mid_configuration(),
            };
            if q0.len() != model.dof() {
                return Err(err(
                    &format!("{path}.q0_deg"),
                    format!("{} values for the {} degrees of freedom of `{}`", q0.len(), model.dof(), b.name),
                ));
            }
            let id = scene.add_body(&b.name, model.clone(), q0.clone()).map_err(|e| err(&path, e))?;
            if let Some(c) = &b.compliance {
                if c.len() != model.dof() {
                    return Err(err(
                        &format!("{path}.compliance"),
                        format!("{} entries for the {} degrees of freedom", c.len(), model.dof()),
                    ));
                }
                for (k, x) in c.iter().enumerate() {
                    positive(&format!("{path}.compliance[{k}]"), *x)?;
                }
                scene.set_compliance(id, Compliance::Diagonal(c.clone())).map_err(|e| err(&path, e))?;
            }
            bodies.push(BuiltBody { name: b.name.clone(), model, q0, robot, collision: None });
        }

        let world = Arc::new(build_world(&self.obstacles, dir)?);
        let collides = |k: TaskKindSpec| {
            matches!(k, TaskKindSpec::Obstacles | TaskKindSpec::SelfCollision | TaskKindSpec::BodyCollision)
        };
        let needs_collision =
            self.measure_clearance || !self.obstacles.is_empty() || self.tasks.iter().any(|t| collides(t.kind));
        if needs_collision {
            for (i, b) in bodies.iter_mut().enumerate() {
                if let Some(robot) = &b.robot {
                    let collision =
                        CollisionModel::from_robot(robot).map_err(|e| err(&format!("bodies[{i}].robot"), e))?;
                    b.collision = Some(collision);
                }
            }
        }
        let mut allowed: Vec<Vec<(String, String)>> = vec![Vec::new(); bodies.len()];

        let mut via = Vec::new();
        // Position and pose tasks, for the events that change their goals.
        let mut goal_tasks: Vec<GoalTask> = Vec::new();
        // Learned models, loaded once per file (several tasks may share one).
        let mut networks: HashMap<PathBuf, Arc<Network>> = HashMap::new();
        for (i, t) in self.tasks.iter().enumerate() {
            let path = format!("tasks[{i}]");
            if t.kind == TaskKindSpec::BodyCollision {
                self.check_keys(t, &path)?;
                let gate = single_gate(&gates, &t.gate, &format!("{path}.gate"))?;
                let (a, b) = two_bodies(t, &bodies, &path)?;
                let barrier = barrier(t, &path)?;
                let (ca, cb) = (shapes_of(&bodies[a], &path)?, shapes_of(&bodies[b], &path)?);
                let field = match collision_kind(t, &path)? {
                    CollisionKindSpec::Shapes => BodyCollisionField::new(ca, cb, barrier),
                    CollisionKindSpec::Capsules => BodyCollisionField::capsules(ca, cb, barrier),
                };
                let field = field.named(t.name.as_deref().unwrap_or("body_collision"));
                let (a, b) = (pmp_synergy::BodyId(a), pmp_synergy::BodyId(b));
                scene.add_coupling(a, b, gate, field).map_err(|e| err(&path, e))?;
                continue;
            }
            if t.body.is_empty() {
                return Err(err(&format!("{path}.body"), "missing: which body the task acts on"));
            }
            let bi = body_index(&bodies, &t.body, &format!("{path}.body"))?;
            let gate = single_gate(&gates, &t.gate, &format!("{path}.gate"))?;
            let body = &bodies[bi];
            let name = t.name.clone().unwrap_or_else(|| kind_name(t.kind).to_owned());
            if matches!(t.kind, TaskKindSpec::RangeOfMotion | TaskKindSpec::Posture) && t.name.is_some() {
                return Err(err(&format!("{path}.name"), "range_of_motion and posture fields have fixed names"));
            }
            let id = pmp_synergy::BodyId(bi);
            self.check_keys(t, &path)?;
            match t.kind {
                TaskKindSpec::Position => {
                    // On a learned model, the network's prediction stands in for the kinematics
                    // wherever the task needs the frame's position (start, goal posture).
                    let on = task_model(t, body, &self.bodies[bi], dir, &mut networks, &path)?;
                    let position_at = |q: &[f64]| position_of(&on, body, q);
                    let k1 = positive(&format!("{path}.k1"), t.k1.unwrap_or(1.0))?;
                    let k2 = positive(&format!("{path}.k2"), t.k2.unwrap_or(50.0))?;
                    let alpha = finite(&format!("{path}.alpha_deg"), t.alpha_deg.unwrap_or(0.0))?;
                    let rate = if alpha == 0.0 {
                        Stiffness::isotropic(k1)
                    } else {
                        Stiffness::rotated(k1, alpha.to_radians())
                    }
                    .map_err(|e| err(&format!("{path}.alpha_deg"), e))?;
                    let keys = GoalKeys::of_task(t);
                    let (target, points) = match &t.via {
                        Some(points) if !keys.any_point() => {
                            let seq = t.strokes.as_deref().ok_or_else(|| {
                                err(
                                    &format!("{path}.strokes"),
                                    "`via` needs `strokes`: the stroke-sequence gate that times it",
                                )
                            })?;
                            let ids = gates
                                .get(seq)
                                .filter(|ids| {
                                    ids.len() > 1 || self.gates.iter().any(|g| g.name == seq && g.count.is_some())
                                })
                                .ok_or_else(|| unknown_gate(&format!("{path}.strokes"), seq, &gates, true))?;
                            if ids.len() != points.len() {
                                return Err(err(
                                    &format!("{path}.via"),
                                    format!("{} via points for the {} strokes of `{seq}`", points.len(), ids.len()),
                                ));
                            }
                            let pts: Vec<Vector3<f64>> = points
                                .iter()
                                .enumerate()
                                .map(|(k, p)| vec3(&format!("{path}.via[{k}]"), *p))
                                .collect::<Result<_, _>>()?;
                            let strokes = pts.iter().zip(ids).map(|(p, g)| Stroke { gate: *g, to: *p, rate }).collect();
                            (MovingTarget::through(strokes).map_err(|e| err(&path, e))?, pts)
                        }
                        via => {
                            let goal = if via.is_some() { None } else { point_goal(&keys, &position_at, body, &path)? };
                            let target = match goal {
                                Some(Goal::Point(g)) => MovingTarget::toward(gate, g, rate),
                                Some(Goal::Path(p)) => {
                                    MovingTarget::toward(gate, p.at(0.0), rate).map(|m| m.ending_on(p))
                                }
                                _ => {
                                    return Err(err(
                                        &path,
                                        "a position task needs exactly one of `goal`, `goal_offset`, `goal_posture_deg`, \
                                         `goal_waypoints`, `via`",
                                    ));
                                }
                            };
                            (target.map_err(|e| err(&path, e))?, Vec::new())
                        }
                    };
                    let stiffness = Stiffness::isotropic(k2).map_err(|e| err(&path, e))?;
                    let field = match on.clone() {
                        TaskModel::Kinematics(f) => {
                            let field =
                                PositionField::new(f, target, stiffness).map_err(|e| err(&path, e))?.named(&name);
                            scene.add_field(id, gate, field).map_err(|e| err(&path, e))?
                        }
                        TaskModel::Learned(n) => {
                            let field = LearnedPositionField::new(n, target, stiffness)
                                .map_err(|e| err(&format!("{path}.model"), e))?
                                .named(&name);
                            scene.add_field(id, gate, field).map_err(|e| err(&path, e))?
                        }
                    };
                    goal_tasks.push(GoalTask { body: bi, name: name.clone(), pose: false, field, on });
                    via.push((body.name.clone(), name, points));
                }
                TaskKindSpec::Pose => {
                    let on = task_model(t, body, &self.bodies[bi], dir, &mut networks, &path)?;
                    let k3 = positive(&format!("{path}.k1"), t.k1.unwrap_or(1.0))?;
                    let k4 = positive(&format!("{path}.k2"), t.k2.unwrap_or(15.0))?;
                    let rotation = rotation_goal(&GoalKeys::of_task(t), &on, body, &path)?.ok_or_else(|| {
                        err(
                            &path,
                            "a pose task needs exactly one of `axis` with `angle_deg`, `matrix`, `goal_posture_deg`",
                        )
                    })?;
                    let field = match on.clone() {
                        TaskModel::Kinematics(f) => {
                            let field =
                                PoseField::reach(f, &rotation, gate, k3, k4).map_err(|e| err(&path, e))?.named(&name);
                            scene.add_field(id, gate, field).map_err(|e| err(&path, e))?
                        }
                        TaskModel::Learned(n) => {
                            let field = LearnedPoseField::reach(n, &rotation, gate, k3, k4)
                                .map_err(|e| err(&format!("{path}.model"), e))?
                                .named(&name);
                            scene.add_field(id, gate, field).map_err(|e| err(&path, e))?
                        }
                    };
                    goal_tasks.push(GoalTask { body: bi, name: name.clone(), pose: true, field, on });
                    via.push((body.name.clone(), name, Vec::new()));
                }
                TaskKindSpec::RangeOfMotion => {
                    let k = positive(&format!("{path}.k"), t.k.unwrap_or(1.0))?;
                    let gamma = positive(&format!("{path}.gamma"), t.gamma.unwrap_or(50.0))?;
                    let field = RangeOfMotion::new(k, gamma).map_err(|e| err(&path, e))?;
                    scene.add_field(id, gate, field).map_err(|e| err(&path, e))?;
                    via.push((body.name.clone(), name, Vec::new()));
                }
                TaskKindSpec::Posture => {
                    let k = positive(&format!("{path}.k"), t.k.unwrap_or(1.0))?;
                    let rest = match &t.rest_deg {
                        Some(r) => posture(body, r, &format!("{path}.rest_deg"))?,
                        None => body.q0.clone(),
                    };
                    let field = PostureField::new(rest, k).map_err(|e| err(&path, e))?;
                    scene.add_field(id, gate, field).map_err(|e| err(&path, e))?;
                    via.push((body.name.clone(), name, Vec::new()));
                }
                TaskKindSpec::Obstacles => {
                    let barrier = barrier(t, &path)?;
                    let collision = shapes_of(body, &path)?;
                    let field = match collision_kind(t, &path)? {
                        CollisionKindSpec::Shapes => ObstacleField::new(collision, world.clone(), barrier),
                        CollisionKindSpec::Capsules => ObstacleField::capsules(collision, world.clone(), barrier),
                    };
                    let field = match &t.links {
                        Some(links) => {
                            let links: Vec<&str> = links.iter().map(String::as_str).collect();
                            field.only_links(&links).map_err(|e| err(&format!("{path}.links"), e))?
                        }
                        None => field,
                    };
                    scene.add_field(id, gate, field.named(&name)).map_err(|e| err(&path, e))?;
                    via.push((body.name.clone(), name, Vec::new()));
                }
                TaskKindSpec::SelfCollision => {
                    let barrier = barrier(t, &path)?;
                    let collision = shapes_of(body, &path)?;
                    let make = match collision_kind(t, &path)? {
                        CollisionKindSpec::Shapes => SelfCollisionField::new,
                        CollisionKindSpec::Capsules => SelfCollisionField::capsules,
                    };
                    let pairs: Vec<(&str, &str)> =
                        t.allow.iter().flatten().map(|[a, b]| (a.as_str(), b.as_str())).collect();
                    let field = make(collision, &body.model, &body.q0, barrier)
                        .and_then(|f| f.allow(&pairs))
                        .map_err(|e| err(&format!("{path}.allow"), e))?;
                    allowed[bi].extend(pairs.iter().map(|(a, b)| ((*a).to_owned(), (*b).to_owned())));
                    scene.add_field(id, gate, field.named(&name)).map_err(|e| err(&path, e))?;
                    via.push((body.name.clone(), name, Vec::new()));
                }
                TaskKindSpec::BodyCollision => unreachable!("handled above"),
            }
        }
        for (i, x) in extra.into_iter().enumerate() {
            let path = format!("fields[{i}]");
            let bi = body_index(&bodies, &x.body, &format!("{path}.body"))?;
            let gate = single_gate(&gates, &x.gate, &format!("{path}.gate"))?;
            let field = (x.make)(&bodies[bi].model).map_err(|e| err(&path, e))?;
            let name = field.name().to_owned();
            scene.add_field(pmp_synergy::BodyId(bi), gate, field).map_err(|e| err(&path, e))?;
            via.push((bodies[bi].name.clone(), name, Vec::new()));
        }
        let watch = if needs_collision {
            let has = |kind: TaskKindSpec, body: &str| {
                self.tasks.iter().any(|t| t.kind == kind && (body.is_empty() || t.body == body))
            };
            let watched: Vec<WatchedBody> = bodies
                .iter()
                .zip(&allowed)
                .map(|(b, allowed)| WatchedBody {
                    name: &b.name,
                    model: &b.model,
                    collision: b.collision.as_ref().filter(|c| c.shape_count() > 0),
                    q0: &b.q0,
                    allowed,
                    own: self.measure_clearance || has(TaskKindSpec::SelfCollision, &b.name),
                })
                .collect();
            let pairs = self.measure_clearance || has(TaskKindSpec::BodyCollision, "");
            Some(Watch::new(&watched, world.clone(), pairs)?)
        } else {
            None
        };
        // Record fields are ordered by body, then by binding order: reorder `via` to match.
        via.sort_by_key(|(b, _, _)| bodies.iter().position(|x| &x.name == b));
        let mut simulation = Simulation::new(scene, integrator)?;
        let event_times = events::schedule(&self.events, &goal_tasks, &bodies, &mut simulation)?;
        Ok(Built {
            simulation,
            options,
            gate_names,
            via,
            world,
            watch,
            event_times,
            warnings,
            description: self.description.clone(),
        })
    }

    /// Rejects keys that do not belong to a task's kind (serde cannot: the kind is a value).
    fn check_keys(&self, t: &TaskSpec, path: &str) -> Result<(), ScenarioError> {
        let present = [
            ("frame", t.frame.is_some()),
            ("goal", t.goal.is_some()),
            ("goal_offset", t.goal_offset.is_some()),
            ("goal_posture_deg", t.goal_posture_deg.is_some()),
            ("goal_waypoints", t.goal_waypoints.is_some()),
            ("goal_interpolation", t.goal_interpolation.is_some()),
            ("via", t.via.is_some()),
            ("strokes", t.strokes.is_some()),
            ("axis", t.axis.is_some()),
            ("angle_deg", t.angle_deg.is_some()),
            ("matrix", t.matrix.is_some()),
            ("k1", t.k1.is_some()),
            ("alpha_deg", t.alpha_deg.is_some()),
            ("k2", t.k2.is_some()),
            ("k", t.k.is_some()),
            ("gamma", t.gamma.is_some()),
            ("rest_deg", t.rest_deg.is_some()),
            ("influence", t.influence.is_some()),
            ("links", t.links.is_some()),
            ("model", t.model.is_some()),
            ("allow", t.allow.is_some()),
            ("bodies", t.bodies.is_some()),
        ];
        let allowed: &[&str] = match t.kind {
            TaskKindSpec::Position => &[
                "frame",
                "goal",
                "goal_offset",
                "goal_posture_deg",
                "goal_waypoints",
                "goal_interpolation",
                "via",
                "strokes",
                "k1",
                "alpha_deg",
                "k2",
                "model",
            ],
            TaskKindSpec::Pose => &["frame", "goal_posture_deg", "axis", "angle_deg", "matrix", "k1", "k2", "model"],
            TaskKindSpec::RangeOfMotion => &["k", "gamma"],
            TaskKindSpec::Posture => &["k", "rest_deg"],
            TaskKindSpec::Obstacles => &["influence", "k", "links", "model"],
            TaskKindSpec::SelfCollision => &["influence", "k", "model", "allow"],
            TaskKindSpec::BodyCollision => &["bodies", "influence", "k", "model"],
        };
        match present.iter().find(|(key, set)| *set && !allowed.contains(key)) {
            Some((key, _)) => Err(err(
                &format!("{path}.{key}"),
                format!("not a key of a `{}` task (its keys: {})", kind_name(t.kind), allowed.join(", ")),
            )),
            None => Ok(()),
        }
    }
}

fn kind_name(kind: TaskKindSpec) -> &'static str {
    match kind {
        TaskKindSpec::Position => "position",
        TaskKindSpec::Pose => "pose",
        TaskKindSpec::RangeOfMotion => "range_of_motion",
        TaskKindSpec::Posture => "posture",
        TaskKindSpec::Obstacles => "obstacles",
        TaskKindSpec::SelfCollision => "self_collision",
        TaskKindSpec::BodyCollision => "body_collision",
    }
}

/// A collision task's `model`: `shapes` (default) or `capsules`.
fn collision_kind(t: &TaskSpec, path: &str) -> Result<CollisionKindSpec, ScenarioError> {
    match t.model.as_deref() {
        None | Some("shapes") => Ok(CollisionKindSpec::Shapes),
        Some("capsules") => Ok(CollisionKindSpec::Capsules),
        Some(other) => Err(err(
            &format!("{path}.model"),
            format!("unknown collision model `{other}` of a `{}` task (known: shapes, capsules)", kind_name(t.kind)),
        )),
    }
}

/// The single gate named `name` (not a stroke sequence).
fn single_gate(gates: &HashMap<&str, Vec<GateId>>, name: &str, path: &str) -> Result<GateId, ScenarioError> {
    let ids = gates.get(name).filter(|ids| ids.len() == 1).ok_or_else(|| unknown_gate(path, name, gates, false))?;
    Ok(ids[0])
}

/// The index of the body `name`, or an error of `key` that lists the bodies.
fn body_index(bodies: &[BuiltBody], name: &str, key: &str) -> Result<usize, ScenarioError> {
    bodies.iter().position(|b| b.name == name).ok_or_else(|| {
        let known: Vec<&str> = bodies.iter().map(|b| b.name.as_str()).collect();
        err(key, format!("unknown body `{name}` (bodies: {})", known.join(", ")))
    })
}

/// A collision task's barrier: `influence` d₀ (m, default 0.1) and gain `k` (default 1).
fn barrier(t: &TaskSpec, path: &str) -> Result<Barrier, ScenarioError> {
    let influence = positive(&format!("{path}.influence"), t.influence.unwrap_or(0.1))?;
    let k = positive(&format!("{path}.k"), t.k.unwrap_or(1.0))?;
    Barrier::new(influence, k).map_err(|e| err(path, e))
}

/// A body's collision shapes, or why it has none.
fn shapes_of<'a>(body: &'a BuiltBody, path: &str) -> Result<&'a CollisionModel, ScenarioError> {
    match &body.collision {
        Some(c) if c.shape_count() > 0 => Ok(c),
        Some(_) => Err(err(path, format!("body `{}` has no collision shapes in its URDF", body.name))),
        None => Err(err(
            path,
            format!(
                "body `{}` is a built-in model without collision shapes (use a URDF, such as robots/paper_arm.urdf)",
                body.name
            ),
        )),
    }
}

/// The two bodies of a `body_collision` task.
fn two_bodies(t: &TaskSpec, bodies: &[BuiltBody], path: &str) -> Result<(usize, usize), ScenarioError> {
    if !t.body.is_empty() {
        return Err(err(&format!("{path}.body"), "a body_collision task names its two `bodies`"));
    }
    let key = format!("{path}.bodies");
    let names = t.bodies.as_deref().ok_or_else(|| err(&key, "missing: the two bodies to keep apart"))?;
    let [a, b] = names else {
        return Err(err(&key, format!("{} names: give two bodies", names.len())));
    };
    let (a, b) = (body_index(bodies, a, &key)?, body_index(bodies, b, &key)?);
    if a == b {
        return Err(err(&key, "the two bodies must differ (keep a body's own links apart with self_collision)"));
    }
    Ok((a, b))
}

fn unknown_gate(path: &str, name: &str, gates: &HashMap<&str, Vec<GateId>>, sequence: bool) -> ScenarioError {
    let mut known: Vec<&str> = gates.keys().copied().collect();
    known.sort_unstable();
    match (gates.get(name), sequence) {
        (Some(_), true) => err(path, format!("gate `{name}` is not a stroke sequence (give it `count`)")),
        (Some(_), false) => err(path, format!("gate `{name}` is a stroke sequence: bind the field to a single gate")),
        (None, _) => err(path, format!("unknown gate `{name}` (gates: {})", known.join(", "))),
    }
}

fn load_body(
    b: &BodySpec,
    dir: &Path,
    path: &str,
    warnings: &mut Vec<BodyWarning>,
) -> Result<(Model, Option<Robot>), ScenarioError> {
    let robot = if b.robot.starts_with("builtin:") { PathBuf::from(&b.robot) } else { dir.join(&b.robot) };
    let loaded = load_robot(robot.to_str().unwrap_or(&b.robot)).map_err(|e| err(&format!("{path}.robot"), e))?;
    match loaded {
        LoadedRobot::Builtin(model) => {
            let keys = [("base", b.base.is_some()), ("tip", b.tip.is_some()), ("tips", b.tips.is_some())];
            if let Some((key, _)) = keys.iter().find(|(_, set)| *set) {
                return Err(err(
                    &format!("{path}.{key}"),
                    "a built-in robot is used whole (base and tips are for URDFs)",
                ));
            }
            Ok((model, None))
        }
        LoadedRobot::Urdf(robot) => {
            let tips: Vec<&str> = match (&b.tip, &b.tips) {
                (Some(tip), None) => vec![tip.as_str()],
                (None, Some(tips)) if !tips.is_empty() => tips.iter().map(String::as_str).collect(),
                (Some(_), Some(_)) => return Err(err(&format!("{path}.tips"), "give `tip` or `tips`, not both")),
                _ => return Err(err(&format!("{path}.tip"), "a URDF body needs `tip` (a link) or `tips`")),
            };
            let base = b.base.as_deref().unwrap_or(robot.root());
            let selection = tips.iter().fold(Selection::new(base), |s, t| s.tip(t));
            let chain = robot.select(&selection).map_err(|e| err(path, e))?;
            let key = format!("{path}.robot");
            warnings.extend(chain.warnings().iter().map(|w| BodyWarning { key: key.clone(), warning: w.clone() }));
            Ok((chain.model().clone(), Some(chain)))
        }
    }
}

/// What a position or pose task measures: a frame of the body's kinematics, or the output of a
/// learned forward model.
#[derive(Clone)]
enum TaskModel {
    Kinematics(pmp_chain::FrameId),
    Learned(Arc<Network>),
}

/// The task's `model`: the network file (loaded once, through `cache`), checked against the
/// body (same joints in the same order, an output of the task's kind, the task's `frame` if
/// given); without `model`, the task's frame of the body's kinematics.
fn task_model(
    t: &TaskSpec,
    body: &BuiltBody,
    spec: &BodySpec,
    dir: &Path,
    cache: &mut HashMap<PathBuf, Arc<Network>>,
    path: &str,
) -> Result<TaskModel, ScenarioError> {
    let Some(file) = &t.model else { return Ok(TaskModel::Kinematics(frame(body, t, path)?)) };
    let key = format!("{path}.model");
    let file = dir.join(file);
    let network = match cache.get(&file) {
        Some(n) => n.clone(),
        None => {
            let n = Arc::new(Network::load(&file).map_err(|e| err(&key, e))?);
            cache.insert(file.clone(), n.clone());
            n
        }
    };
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
                kind_name(t.kind),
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
    if let Some(f) = &t.frame
        && f != network.frame()
    {
        return Err(err(
            &format!("{path}.frame"),
            format!("`{f}`, but `{shown}` models frame `{}` (drop `frame` or make them agree)", network.frame()),
        ));
    }
    // The network predicts positions in the frame of the body it babbled on: a body placed
    // elsewhere would need its goals moved into that frame (rotations are unaffected).
    if t.kind == TaskKindSpec::Position && spec.translation.is_some_and(|v| v != [0.0; 3]) {
        return Err(err(
            &key,
            format!(
                "body `{}` has a `translation`, but a learned model predicts positions relative to the base it babbled on: place the body at the origin",
                body.name
            ),
        ));
    }
    Ok(TaskModel::Learned(network))
}

/// The rotation nearest to `m` (Frobenius norm), by SVD: a network's rotation matrix is only
/// nearly orthonormal.
/// A position or pose task, for the events that change its goal.
struct GoalTask {
    body: usize,
    name: String,
    pose: bool,
    field: FieldId,
    on: TaskModel,
}

/// The keys that give a goal, in a task or in an event.
struct GoalKeys<'a> {
    goal: Option<[f64; 3]>,
    goal_offset: Option<[f64; 3]>,
    goal_posture_deg: Option<&'a Vec<f64>>,
    goal_waypoints: Option<&'a Vec<[f64; 4]>>,
    goal_interpolation: Option<InterpolationSpec>,
    axis: Option<[f64; 3]>,
    angle_deg: Option<f64>,
    matrix: Option<[[f64; 3]; 3]>,
}

impl<'a> GoalKeys<'a> {
    fn of_task(t: &'a TaskSpec) -> Self {
        Self {
            goal: t.goal,
            goal_offset: t.goal_offset,
            goal_posture_deg: t.goal_posture_deg.as_ref(),
            goal_waypoints: t.goal_waypoints.as_ref(),
            goal_interpolation: t.goal_interpolation,
            axis: t.axis,
            angle_deg: t.angle_deg,
            matrix: t.matrix,
        }
    }

    /// Whether any key of a point goal is given.
    fn any_point(&self) -> bool {
        self.goal.is_some()
            || self.goal_offset.is_some()
            || self.goal_posture_deg.is_some()
            || self.goal_waypoints.is_some()
    }
}

/// A position goal from exactly one of `goal`, `goal_offset` (from the frame's position at the
/// start posture), `goal_posture_deg`, `goal_waypoints`; `None` if none or several are given.
fn point_goal(
    keys: &GoalKeys,
    position_at: &dyn Fn(&[f64]) -> Vector3<f64>,
    body: &BuiltBody,
    path: &str,
) -> Result<Option<Goal>, ScenarioError> {
    if keys.goal_interpolation.is_some() && keys.goal_waypoints.is_none() {
        return Err(err(&format!("{path}.goal_interpolation"), "only `goal_waypoints` are interpolated"));
    }
    Ok(Some(match (keys.goal, keys.goal_offset, keys.goal_posture_deg, keys.goal_waypoints) {
        (Some(goal), None, None, None) => Goal::Point(vec3(&format!("{path}.goal"), goal)?),
        (None, Some(offset), None, None) => {
            Goal::Point(position_at(&body.q0) + vec3(&format!("{path}.goal_offset"), offset)?)
        }
        (None, None, Some(q), None) => {
            Goal::Point(position_at(&posture(body, q, &format!("{path}.goal_posture_deg"))?))
        }
        (None, None, None, Some(points)) => {
            let key = format!("{path}.goal_waypoints");
            let points = points
                .iter()
                .enumerate()
                .map(|(k, p)| {
                    Ok((finite(&format!("{key}[{k}]"), p[0])?, vec3(&format!("{key}[{k}]"), [p[1], p[2], p[3]])?))
                })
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
fn rotation_goal(
    keys: &GoalKeys,
    on: &TaskModel,
    body: &BuiltBody,
    path: &str,
) -> Result<Option<Rotation3<f64>>, ScenarioError> {
    Ok(Some(match (keys.axis, keys.angle_deg, keys.matrix, keys.goal_posture_deg) {
        (Some(axis), Some(angle), None, None) => {
            let a = vec3(&format!("{path}.axis"), axis)?;
            let angle = finite(&format!("{path}.angle_deg"), angle)?;
            let a = Unit::try_new(a, 1e-12).ok_or_else(|| err(&format!("{path}.axis"), "must not be zero"))?;
            Rotation3::from_axis_angle(&a, angle.to_radians())
        }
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
fn position_of(on: &TaskModel, body: &BuiltBody, q: &[f64]) -> Vector3<f64> {
    match on {
        TaskModel::Kinematics(f) => frame_pose(&body.model, q, *f).translation.vector,
        TaskModel::Learned(n) => Vector3::from_column_slice(&n.predict(q)),
    }
}

fn nearest_rotation(m: &Matrix3<f64>) -> Rotation3<f64> {
    let svd = m.svd(true, true);
    let (u, v_t) = (svd.u.expect("computed"), svd.v_t.expect("computed"));
    let mut d = Matrix3::identity();
    if (u * v_t).determinant() < 0.0 {
        d[(2, 2)] = -1.0;
    }
    Rotation3::from_matrix_unchecked(u * d * v_t)
}

fn frame(body: &BuiltBody, t: &TaskSpec, path: &str) -> Result<pmp_chain::FrameId, ScenarioError> {
    let name = t.frame.as_deref().ok_or_else(|| err(&format!("{path}.frame"), "missing: which frame of the body"))?;
    body.model.frame_id(name).map_err(|_| {
        let frames: Vec<&str> = body.model.frames().collect();
        err(
            &format!("{path}.frame"),
            format!("unknown frame `{name}` of body `{}` (frames: {})", body.name, frames.join(", ")),
        )
    })
}

fn posture(body: &BuiltBody, q: &[f64], path: &str) -> Result<Vec<f64>, ScenarioError> {
    let q = degrees(path, q)?;
    if q.len() != body.model.dof() {
        return Err(err(
            path,
            format!("{} values for the {} degrees of freedom of `{}`", q.len(), body.model.dof(), body.name),
        ));
    }
    Ok(q)
}

fn frame_pose(model: &Model, q: &[f64], frame: pmp_chain::FrameId) -> Pose {
    let mut data = Data::new(model);
    data.update(model, q).expect("posture checked against the model");
    *data.frame_pose(frame)
}

pub(crate) fn rotation_matrix(path: &str, m: [[f64; 3]; 3]) -> Result<Rotation3<f64>, ScenarioError> {
    for (i, row) in m.iter().enumerate() {
        vec3(&format!("{path}[{i}]"), *row)?;
    }
    let r = Matrix3::from_fn(|i, j| m[i][j]);
    let orthogonality = (r.transpose() * r - Matrix3::identity()).amax();
    if orthogonality > 1e-6 || r.determinant() < 0.0 {
        return Err(err(
            path,
            format!("not a rotation (|RᵀR − I| = {orthogonality:.2e}, det = {:.6})", r.determinant()),
        ));
    }
    Ok(Rotation3::from_matrix_eps(&r, 1e-12, 100, Rotation3::identity()))
}
