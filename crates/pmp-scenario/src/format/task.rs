//! `[[tasks]]`: a field on a body, bound to a gate. One struct per `kind`, each refusing the
//! keys of the others.

use serde::{Deserialize, Deserializer};

use super::InterpolationSpec;

/// `[[tasks]]`, by its `kind`.
#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum TaskSpec {
    /// A frame's position toward a goal (Eq. 7).
    Position(PositionTask),
    /// A frame's rotation toward a goal (Rodrigues, Eqs. 16–17).
    Pose(PoseTask),
    /// The range-of-motion barrier (Eq. 10).
    RangeOfMotion(RangeOfMotionTask),
    /// A pull toward a rest posture.
    Posture(PostureTask),
    /// The body's shapes kept off the obstacles.
    Obstacles(ObstaclesTask),
    /// The body's links kept apart.
    SelfCollision(SelfCollisionTask),
    /// Two bodies kept apart.
    BodyCollision(BodyCollisionTask),
    /// The centre of mass's ground projection kept inside the support polygon (§6).
    Balance(BalanceTask),
}

/// `kind = "position"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PositionTask {
    /// Name in records and reports (default `position`).
    pub name: Option<String>,
    /// The body.
    pub body: String,
    /// The gate whose Γ gates this field.
    pub gate: String,
    /// How the gate drives it: `shared` (Γ, Eq. 11) or `paced` (ξ̇, which falls to 0 at the
    /// deadline). Default: `shared` for goals (position, pose), `paced` for the others.
    pub gating: Option<GatingSpec>,
    /// The frame (link or frame name of the body); optional with `network` (the network's frame).
    pub frame: Option<String>,
    /// A network file written by `pmp learn` (relative to the scenario file): the field then
    /// acts on the learned forward model instead of the body's kinematics.
    pub network: Option<String>,
    /// Goal in world coordinates (m).
    pub goal: Option<[f64; 3]>,
    /// Goal relative to the frame's start position (m).
    pub goal_offset: Option<[f64; 3]>,
    /// Goal = the frame's position at this posture of the body (deg).
    pub goal_posture_deg: Option<Vec<f64>>,
    /// A moving goal, piecewise linear through [t, x, y, z] waypoints (s, m), met at the deadline.
    pub goal_waypoints: Option<Vec<[f64; 4]>>,
    /// How `goal_waypoints` are passed, `linear` (default) or `cubic` (smooth speed).
    pub goal_interpolation: Option<InterpolationSpec>,
    /// Via points (m), one stroke each, timed by the stroke sequence `strokes`.
    pub via: Option<Vec<[f64; 3]>>,
    /// The stroke-sequence gate for `via` (as many gates as via points).
    pub strokes: Option<String>,
    /// Target rate K₁/B, default 1.
    pub k1: Option<f64>,
    /// Curl of the target's force lines in the xy-plane (deg, |α| < 90), default 0.
    pub alpha_deg: Option<f64>,
    /// Field stiffness K₂, default 50.
    pub k2: Option<f64>,
}

/// `kind = "pose"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseTask {
    /// Name in records and reports (default `pose`).
    pub name: Option<String>,
    /// The body.
    pub body: String,
    /// The gate whose Γ gates this field.
    pub gate: String,
    /// How the gate drives it: `shared` (Γ, Eq. 11) or `paced` (ξ̇, which falls to 0 at the
    /// deadline). Default: `shared` for goals (position, pose), `paced` for the others.
    pub gating: Option<GatingSpec>,
    /// The frame (link or frame name of the body); optional with `network` (the network's frame).
    pub frame: Option<String>,
    /// A rotation network file written by `pmp learn --output rotation`.
    pub network: Option<String>,
    /// Goal = the frame's rotation at this posture of the body (deg)…
    pub goal_posture_deg: Option<Vec<f64>>,
    /// …or a rotation about an axis (any length)…
    pub axis: Option<[f64; 3]>,
    /// …by this angle (deg)…
    pub angle_deg: Option<f64>,
    /// …or a 3×3 rotation matrix (rows).
    pub matrix: Option<[[f64; 3]; 3]>,
    /// Where ρ is measured from: `midpoint` (the default) or `world`.
    #[serde(default)]
    pub reference: ReferenceSpec,
    /// Target rate K₃/B, default 1.
    pub k1: Option<f64>,
    /// Field stiffness K₄, default 15.
    pub k2: Option<f64>,
}

/// `kind = "range_of_motion"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeOfMotionTask {
    /// Refused: the field's name is fixed.
    pub name: Option<String>,
    /// The body.
    pub body: String,
    /// The gate whose Γ gates this field.
    pub gate: String,
    /// How the gate drives it: `shared` (Γ, Eq. 11) or `paced` (ξ̇, which falls to 0 at the
    /// deadline). Default: `shared` for goals (position, pose), `paced` for the others.
    pub gating: Option<GatingSpec>,
    /// Gain (default 1).
    pub k: Option<f64>,
    /// γ (default 50).
    pub gamma: Option<f64>,
    /// Whether the limits are hard (default true): near a limit no other field, goal or
    /// constraint, presses the joint through it. `false`: Eq. 10 alone, the paper's soft
    /// barrier, which a stronger pull pushes slightly past (the paper's figures).
    pub hard: Option<bool>,
}

/// `kind = "posture"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PostureTask {
    /// Refused: the field's name is fixed.
    pub name: Option<String>,
    /// The body.
    pub body: String,
    /// The gate whose Γ gates this field.
    pub gate: String,
    /// How the gate drives it: `shared` (Γ, Eq. 11) or `paced` (ξ̇, which falls to 0 at the
    /// deadline). Default: `shared` for goals (position, pose), `paced` for the others.
    pub gating: Option<GatingSpec>,
    /// Gain (default 1).
    pub k: Option<f64>,
    /// Rest posture (deg), default the body's start posture.
    pub rest_deg: Option<Vec<f64>>,
}

/// `kind = "obstacles"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstaclesTask {
    /// Name in records and reports (default `obstacles`).
    pub name: Option<String>,
    /// The body.
    pub body: String,
    /// The gate whose Γ gates this field.
    pub gate: String,
    /// How the gate drives it: `shared` (Γ, Eq. 11) or `paced` (ξ̇, which falls to 0 at the
    /// deadline). Default: `shared` for goals (position, pose), `paced` for the others.
    pub gating: Option<GatingSpec>,
    /// Influence distance d₀ (m), default 0.1.
    pub influence: Option<f64>,
    /// Gain (default 1).
    pub k: Option<f64>,
    /// Only these links' shapes.
    pub links: Option<Vec<String>>,
    /// `shapes` (default) or `capsules`.
    #[serde(default)]
    pub geometry: GeometrySpec,
}

/// `kind = "self_collision"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SelfCollisionTask {
    /// Name in records and reports (default `self_collision`).
    pub name: Option<String>,
    /// The body.
    pub body: String,
    /// The gate whose Γ gates this field.
    pub gate: String,
    /// How the gate drives it: `shared` (Γ, Eq. 11) or `paced` (ξ̇, which falls to 0 at the
    /// deadline). Default: `shared` for goals (position, pose), `paced` for the others.
    pub gating: Option<GatingSpec>,
    /// Influence distance d₀ (m), default 0.1.
    pub influence: Option<f64>,
    /// Gain (default 1).
    pub k: Option<f64>,
    /// `shapes` (default) or `capsules`.
    #[serde(default)]
    pub geometry: GeometrySpec,
    /// Link pairs allowed to touch.
    pub allow: Option<Vec<[String; 2]>>,
}

/// `kind = "body_collision"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyCollisionTask {
    /// Name in records and reports (default `body_collision`).
    pub name: Option<String>,
    /// The two bodies kept apart.
    pub bodies: Vec<String>,
    /// The gate whose Γ gates this field.
    pub gate: String,
    /// How the gate drives it: `shared` (Γ, Eq. 11) or `paced` (ξ̇, which falls to 0 at the
    /// deadline). Default: `shared` for goals (position, pose), `paced` for the others.
    pub gating: Option<GatingSpec>,
    /// Influence distance d₀ (m), default 0.1.
    pub influence: Option<f64>,
    /// Gain (default 1).
    pub k: Option<f64>,
    /// `shapes` (default) or `capsules`.
    #[serde(default)]
    pub geometry: GeometrySpec,
    /// Pairs [link of the first body, link of the second] allowed to touch (a hand gripping a
    /// tool the other body holds, `tool:NAME`).
    pub allow: Option<Vec<[String; 2]>>,
}

/// `kind = "balance"`: whole-body reaching while standing (the paper's §6). The body's base
/// frame is the ground's (root it at a sole, z up); the whole robot's centre of mass counts,
/// the links outside the body's chains at their frozen posture.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BalanceTask {
    /// Name in records and reports (default `balance`).
    pub name: Option<String>,
    /// The body.
    pub body: String,
    /// The gate whose Γ gates this field.
    pub gate: String,
    /// How the gate drives it: `shared` (Γ, Eq. 11) or `paced` (ξ̇, the default).
    pub gating: Option<GatingSpec>,
    /// The support polygon's points, [x, y] in the base frame (m): their convex hull…
    pub support: Option<Vec<[f64; 2]>>,
    /// …or the links whose collision shapes stand on the ground: their lowest points at the
    /// start posture (within 5 mm of the lowest).
    pub feet: Option<Vec<String>>,
    /// How far inside the polygon's edges the projection stays (m, default 0.01).
    pub margin: Option<f64>,
    /// Influence distance d₀ inside the margin (m), default 0.05.
    pub influence: Option<f64>,
    /// Gain (default 1).
    pub k: Option<f64>,
    /// The ground's friction coefficient μ under the `feet` (default 0.5): with effort limits,
    /// the ground's push is split between the feet inside their friction cones (see
    /// `pmp_synergy::Stance`).
    pub friction: Option<f64>,
    /// A posture of balance (N/m, none by default): also pull the centre of mass's ground
    /// projection toward the polygon's centroid with this stiffness (a field named
    /// `NAME_centre`, paced on the same gate).
    pub attract: Option<f64>,
}

/// `gating`: how a task's gate drives its field ([`pmp_field::Gating`]).
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum GatingSpec {
    /// Weight Γ, diverging at the deadline: a goal attractor (Eq. 11 as written).
    Shared,
    /// Weight ξ̇ = Γ·(1 − ξ), the gate's bell-shaped rate: a constraint that never makes the
    /// posture jump at the deadline.
    Paced,
}

impl From<GatingSpec> for pmp_field::Gating {
    fn from(g: GatingSpec) -> Self {
        match g {
            GatingSpec::Shared => Self::Shared,
            GatingSpec::Paced => Self::Paced,
        }
    }
}

/// `reference`: where a pose task measures its Rodrigues vector from
/// ([`pmp_field::PoseFrame`]).
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceSpec {
    /// The geodesic midpoint of the start and the goal (re-centred at a change of goal): any
    /// goal short of a half turn from the start, a flange pointing down included.
    #[default]
    Midpoint,
    /// The world frame, as Eqs. 16–17 write it: refuses a start or goal a half turn from it.
    World,
}

/// `geometry`: which collision geometry a collision field uses.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum GeometrySpec {
    /// The links' collision shapes (mesh hulls, primitives).
    #[default]
    Shapes,
    /// One bounding capsule per link: cheaper, more conservative.
    Capsules,
}

/// The kinds of task a scenario can ask for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TaskKindSpec {
    /// `position`.
    Position,
    /// `pose`.
    Pose,
    /// `range_of_motion`.
    RangeOfMotion,
    /// `posture`.
    Posture,
    /// `obstacles`.
    Obstacles,
    /// `self_collision`.
    SelfCollision,
    /// `body_collision`.
    BodyCollision,
    /// `balance`.
    Balance,
}

impl TaskKindSpec {
    /// The kind as the format writes it (`range_of_motion`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Position => "position",
            Self::Pose => "pose",
            Self::RangeOfMotion => "range_of_motion",
            Self::Posture => "posture",
            Self::Obstacles => "obstacles",
            Self::SelfCollision => "self_collision",
            Self::BodyCollision => "body_collision",
            Self::Balance => "balance",
        }
    }
}

impl TaskSpec {
    /// The task's kind.
    pub fn kind(&self) -> TaskKindSpec {
        match self {
            Self::Position(_) => TaskKindSpec::Position,
            Self::Pose(_) => TaskKindSpec::Pose,
            Self::RangeOfMotion(_) => TaskKindSpec::RangeOfMotion,
            Self::Posture(_) => TaskKindSpec::Posture,
            Self::Obstacles(_) => TaskKindSpec::Obstacles,
            Self::SelfCollision(_) => TaskKindSpec::SelfCollision,
            Self::BodyCollision(_) => TaskKindSpec::BodyCollision,
            Self::Balance(_) => TaskKindSpec::Balance,
        }
    }

    /// The body the task acts on (`None` for `body_collision`, which names two).
    pub fn body(&self) -> Option<&str> {
        match self {
            Self::Position(t) => Some(&t.body),
            Self::Pose(t) => Some(&t.body),
            Self::RangeOfMotion(t) => Some(&t.body),
            Self::Posture(t) => Some(&t.body),
            Self::Obstacles(t) => Some(&t.body),
            Self::SelfCollision(t) => Some(&t.body),
            Self::Balance(t) => Some(&t.body),
            Self::BodyCollision(_) => None,
        }
    }
}

/// `[[tasks]]`, each task's errors prefixed by its place and kind (`tasks[1] (a `pose` task):
/// unknown field `gamma`, expected one of …`): serde's messages of a tagged enum name neither.
/// The key `model` of older files is refused with the name of its replacement.
pub(super) fn tasks<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Vec<TaskSpec>, D::Error> {
    let tables = Vec::<toml::Table>::deserialize(deserializer)?;
    tables
        .into_iter()
        .enumerate()
        .map(|(i, table)| {
            let kind = table.get("kind").and_then(toml::Value::as_str).map(str::to_owned);
            let at = match &kind {
                Some(kind) => format!("tasks[{i}] ({} `{kind}` task)", if kind.starts_with('o') { "an" } else { "a" }),
                None => format!("tasks[{i}]"),
            };
            if let (Some(model), Some(new)) = (table.get("model"), kind.as_deref().and_then(renamed_model)) {
                return Err(serde::de::Error::custom(format!(
                    "{at}: the key `model` is renamed: use `{new} = {model}` (see scenarios/README.md)"
                )));
            }
            TaskSpec::deserialize(toml::Value::Table(table.clone())).map_err(|e| {
                let hint = task_hint(kind.as_deref(), e.message(), &table);
                serde::de::Error::custom(format!("{at}: {}{hint}", e.message()))
            })
        })
        .collect()
}

/// What the key `model` of older files is now called in a task of `kind`: `network` (a
/// learned model) or `geometry` (`shapes` or `capsules`).
fn renamed_model(kind: &str) -> Option<&'static str> {
    match kind {
        "position" | "pose" => Some("network"),
        "obstacles" | "self_collision" | "body_collision" => Some("geometry"),
        _ => None,
    }
}

/// What a task's parse error leaves out: which key has a list of the wrong length (serde names
/// none), and for a goal key of the other goal kind, where that goal goes.
fn task_hint(kind: Option<&str>, message: &str, table: &toml::Table) -> String {
    if let Some(rest) = message.strip_prefix("invalid length ") {
        let n: Option<usize> = rest.split(',').next().and_then(|n| n.trim().parse().ok());
        let keys: Vec<&str> = table
            .iter()
            .filter(|(_, v)| v.as_array().is_some_and(|a| Some(a.len()) == n))
            .map(|(k, _)| k.as_str())
            .collect();
        if !keys.is_empty() {
            let keys: Vec<String> = keys.iter().map(|k| format!("`{k}`")).collect();
            return format!(" (in {}: a point is [x, y, z] in m, a waypoint [t, x, y, z])", keys.join(" or "));
        }
        return String::new();
    }
    let unknown = message.strip_prefix("unknown field `").and_then(|r| r.split('`').next());
    let position_goal = ["goal", "goal_offset", "goal_waypoints", "via", "strokes", "alpha_deg"];
    let pose_goal = ["axis", "angle_deg", "matrix", "reference"];
    match (kind, unknown) {
        (Some("pose"), Some(k)) if position_goal.contains(&k) => format!(
            "\nhint: `{k}` is a position goal; a pose task's goal is a rotation (`axis` + `angle_deg`, `matrix` or \
             `goal_posture_deg`): give the position in a `position` task of its own"
        ),
        (Some("position"), Some(k)) if pose_goal.contains(&k) => format!(
            "\nhint: `{k}` is a rotation goal; a position task's goal is a point (`goal`, `goal_offset`, \
             `goal_posture_deg`, `goal_waypoints`, `via`): give the rotation in a `pose` task of its own"
        ),
        _ => String::new(),
    }
}
