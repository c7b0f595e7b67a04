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

use serde::Deserialize;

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
