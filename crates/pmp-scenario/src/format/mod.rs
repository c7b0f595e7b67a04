//! The scenario format as serde types: what a file may say, and nothing about what it means.
//! `scenarios/README.md` documents it with an annotated example.
//!
//! serde (with `deny_unknown_fields` on every struct) checks the shape: unknown keys and wrong
//! types come back as toml's messages, which name the key and show the line; a task's message
//! also names the task (`tasks[1]`) and its kind, whose struct lists the keys it takes.
//! [`Scenario::build`] then checks the meaning (`check.rs`, `build/`).

use std::path::Path;

use serde::Deserialize;

use crate::ScenarioError;

mod event;
mod obstacle;
mod task;
mod tool;

pub use event::{EventSpec, PolicySpec};
pub use obstacle::{ObstacleSpec, ShapeSpec};
pub use task::{
    BalanceTask, BodyCollisionTask, GatingSpec, GeometrySpec, ObstaclesTask, PoseTask, PositionTask, PostureTask,
    RangeOfMotionTask, ReferenceSpec, SelfCollisionTask, TaskKindSpec, TaskSpec,
};
pub use tool::{ToolShapeSpec, ToolSpec};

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
    /// How a gesture whose bodies have rate limits is timed: `within_limits` (default: on time
    /// if the limits allow, else late), `earliest` (as fast as they allow) or `as_built`
    /// (measured, not enforced).
    #[serde(default)]
    pub timing: TimingSpec,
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
    #[serde(default, deserialize_with = "task::tasks")]
    pub tasks: Vec<TaskSpec>,
    /// `[[obstacles]]`, shared by every body.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// `[[tools]]`: frames attached to the bodies' links.
    #[serde(default)]
    pub tools: Vec<ToolSpec>,
    /// Changes of goal in mid-gesture.
    #[serde(default)]
    pub events: Vec<EventSpec>,
    /// Measure every body's clearance even without obstacles or collision tasks (default false):
    /// a scenario run without its self- or body-collision task then shows how it would collide.
    #[serde(default)]
    pub measure_clearance: bool,
    /// The TOML text it was parsed from (not a key): build errors then name the line of the
    /// key at fault.
    #[serde(skip)]
    pub source: Option<std::sync::Arc<str>>,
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
    /// `[bodies.limits]`: the joint-rate limits its gestures keep.
    #[serde(default)]
    pub limits: LimitsSpec,
}

/// `timing`: see [`Scenario::timing`].
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum TimingSpec {
    /// On time if the limits allow it, else every gate slowed (`late_s` in the report).
    #[default]
    WithinLimits,
    /// As fast as the limits allow.
    Earliest,
    /// As built: the limits are measured and reported, not enforced.
    AsBuilt,
}

/// One value for every joint, or one per joint.
#[derive(Debug, Deserialize, Clone, PartialEq)]
#[serde(untagged)]
pub enum PerJoint {
    /// The same for every joint.
    All(f64),
    /// One per joint, base to tip.
    Each(Vec<f64>),
}

/// `[bodies.limits]`: rate limits in SI units (rad/s, rad/s², rad/s³, N·m; m/s… and N for a
/// prismatic joint), each one number for every joint or a list with one per joint.
#[derive(Debug, Deserialize, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// Apply the URDF's `<limit velocity effort>` (default true; a 0 there means "not given",
    /// as urdfdom reads it). The keys below override them.
    #[serde(default = "yes")]
    pub urdf: bool,
    /// |q̇| ≤ velocity.
    pub velocity: Option<PerJoint>,
    /// |q̈| ≤ acceleration.
    pub acceleration: Option<PerJoint>,
    /// |d³q/dt³| ≤ jerk.
    pub jerk: Option<PerJoint>,
    /// |τ| ≤ effort (inverse dynamics with the URDF's inertias, gravity included).
    pub effort: Option<PerJoint>,
}

fn yes() -> bool {
    true
}

impl Default for LimitsSpec {
    fn default() -> Self {
        Self { urdf: true, velocity: None, acceleration: None, jerk: None, effort: None }
    }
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

/// `goal_interpolation`: how a moving goal passes its waypoints.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum InterpolationSpec {
    /// Piecewise linear.
    Linear,
    /// Cubic, with a continuous speed.
    Cubic,
}

/// Reads and parses a scenario file; the messages name the file and the key.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read { path: path.to_owned(), source })?;
    Scenario::from_toml_str(&text).map_err(|e| e.in_file(path))
}

impl Scenario {
    /// Parses a scenario from its TOML text (the shape only: [`Scenario::build`] checks the
    /// meaning). The message names the key and shows the line.
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        toml::from_str(text)
            .map_err(|e: toml::de::Error| {
                let table = e.span().and_then(|span| text.get(span)).unwrap_or_default();
                let (message, hint) = (e.to_string(), parse_hint(e.message(), table));
                let message = if hint.is_empty() { message } else { format!("{}{hint}\n", message.trim_end()) };
                ScenarioError::Parse { message }
            })
            .map(|s: Scenario| Scenario { source: Some(text.into()), ..s })
    }
}

/// Keys (and values) of other tools and of habit, and the scenario's word for them
/// (`half_extents` of parry and rapier for `size`; `position` for `translation`; `ball` for
/// `sphere`).
const KEY_ALIASES: &[(&str, &str)] = &[
    ("half_extents", "size (full side lengths, m)"),
    ("extents", "size (full side lengths, m)"),
    ("dimensions", "size (full side lengths, m)"),
    ("position", "translation"),
    ("pos", "translation"),
    ("origin", "translation"),
    ("xyz", "translation"),
    ("target", "goal"),
    ("q0", "q0_deg (degrees)"),
    ("q0_rad", "q0_deg (degrees)"),
    ("start", "q0_deg (degrees)"),
    ("start_deg", "q0_deg"),
    ("rest", "rest_deg (degrees)"),
    ("angle", "angle_deg (degrees)"),
    ("link", "frame"),
    ("ee", "frame"),
    ("urdf", "robot"),
    ("type", "kind"),
    ("d0", "influence"),
    ("margin", "influence"),
    // Values (shape and task kinds) of other tools.
    ("ball", "sphere"),
    ("cube", "box"),
    ("cuboid", "box"),
    ("halfspace", "plane"),
    ("collision", "obstacles"),
    ("joint_limits", "range_of_motion"),
];

/// What to add to toml's message so that it says what to change: "did you mean" for an unknown
/// key or kind (by edit distance among the ones toml lists, or a key of another tool), and for
/// a list written as one table (`[bodies]` for `[[bodies]]`), the right brackets. `table` is
/// the text toml's span points at.
fn parse_hint(message: &str, table: &str) -> String {
    let quoted = |s: &str| -> Vec<String> { s.split('`').skip(1).step_by(2).map(str::to_owned).collect() };
    if message.contains("\nhint: ") {
        return String::new(); // the task's own hint says it better
    }
    for (head, what) in [("unknown field `", "key"), ("unknown variant `", "value")] {
        let Some(start) = message.find(head) else { continue };
        let rest = &message[start + head.len()..];
        let Some(end) = rest.find('`') else { continue };
        let given = &rest[..end];
        let expected = quoted(rest.get(end + 1..).unwrap_or_default());
        if let Some(&(_, key)) = KEY_ALIASES.iter().find(|(alias, _)| *alias == given)
            && expected.iter().any(|e| key.split(' ').next() == Some(e.as_str()))
        {
            return format!("\nhint: the {what} for this is `{key}`");
        }
        if let Some(c) = pmp_chain::names::closest(given, expected.iter().map(String::as_str)) {
            return format!("\nhint: did you mean `{c}`?");
        }
    }
    let trimmed = table.trim();
    if message.contains("invalid type: map, expected a sequence")
        && let Some(name) = trimmed.strip_prefix('[').and_then(|t| t.strip_suffix(']'))
        && !name.starts_with('[')
    {
        return format!(
            "\nhint: `{name}` is a list of tables: write `[[{name}]]` (double brackets) before each entry, \
             not `[{name}]`"
        );
    }
    String::new()
}
