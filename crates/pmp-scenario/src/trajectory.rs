//! Writing a [`Trajectory`] for a robot: CSV with units in the headers, and JSON shaped like
//! ROS 2's `trajectory_msgs/msg/JointTrajectory`, one message per body.
//!
//! - **CSV**: one file for all bodies (they share the time grid): `t_s`, then per body in
//!   record order its q, then its q̇, then its q̈, each column named
//!   `{body}.{joint}_q_rad`, `{body}.{joint}_qd_rad/s`, `{body}.{joint}_qdd_rad/s^2` (`m`, `m/s`,
//!   `m/s^2` for a prismatic joint). The body prefix keeps two robots with the same joint names
//!   apart. `t_s` is on the record's clock (it starts at the record's first sample).
//! - **JSON**: an object keyed by body name, in record order. Each value is a complete
//!   `JointTrajectory` message (`header` with a zero stamp, which ROS controllers read as
//!   "start now", `joint_names`, `points` with `positions`, `velocities`, `accelerations`,
//!   `effort` (empty) and `time_from_start {sec, nanosec}` counted from the first point), so
//!   that `json[body]` can be sent as a `FollowJointTrajectory` goal's `trajectory` unchanged.
//!
//! Numbers are written shortest-exact: they parse back to the same `f64`.

use std::path::Path;

use pmp_chain::JointKind;
use pmp_synergy::{JointTrajectory, Trajectory, TrajectoryError};
use serde::Serialize;
use serde::ser::SerializeMap;

use crate::ScenarioRun;

impl ScenarioRun {
    /// The gesture's record resampled at `rate` Hz, with the joint names of every body's
    /// model (see [`Trajectory`]).
    pub fn trajectory(&self, rate: f64) -> Result<Trajectory, TrajectoryError> {
        Trajectory::from_scene(&self.outcome.record, self.simulation.scene(), rate)
    }
}

/// A trajectory file's format, as its extension says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrajectoryFormat {
    /// `.csv`: [`trajectory_csv`].
    Csv,
    /// `.json`: [`trajectory_json`].
    Json,
}

impl TrajectoryFormat {
    /// The format of `path` by its extension (`.csv` or `.json`, any case); `None` otherwise.
    pub fn of_path(path: &Path) -> Option<Self> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "csv" => Some(Self::Csv),
            "json" => Some(Self::Json),
            _ => None,
        }
    }

    /// The trajectory's text in this format.
    pub fn text(self, trajectory: &Trajectory) -> String {
        match self {
            Self::Csv => trajectory_csv(trajectory),
            Self::Json => trajectory_json(trajectory),
        }
    }
}

/// The units of q, q̇, q̈ of a joint kind, as the CSV's headers write them.
fn units(kind: JointKind) -> [&'static str; 3] {
    match kind {
        JointKind::Revolute => ["rad", "rad/s", "rad/s^2"],
        JointKind::Prismatic => ["m", "m/s", "m/s^2"],
    }
}

/// The CSV's header names, in column order (see the module doc).
pub fn trajectory_csv_headers(trajectory: &Trajectory) -> Vec<String> {
    let mut head = vec!["t_s".to_owned()];
    for b in &trajectory.bodies {
        for (n, what) in ["q", "qd", "qdd"].iter().enumerate() {
            head.extend(b.joints.iter().map(|j| format!("{}.{}_{what}_{}", b.body, j.name, units(j.kind)[n])));
        }
    }
    head
}

/// The trajectory as CSV text (see the module doc for its columns).
pub fn trajectory_csv(trajectory: &Trajectory) -> String {
    let mut out = trajectory_csv_headers(trajectory).join(",");
    out.push('\n');
    let mut row: Vec<String> = Vec::new();
    for (k, t) in trajectory.t.iter().enumerate() {
        row.clear();
        row.push(t.to_string());
        for b in &trajectory.bodies {
            for values in [b.position(k), b.velocity(k), b.acceleration(k)] {
                row.extend(values.iter().map(f64::to_string));
            }
        }
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

#[derive(Serialize)]
struct Time {
    sec: i32,
    nanosec: u32,
}

impl Time {
    /// A duration (s ≥ 0) as ROS's `builtin_interfaces/Duration`, rounded to the nanosecond.
    fn of(seconds: f64) -> Self {
        let ns = (seconds.max(0.0) * 1e9).round() as u64;
        Self { sec: (ns / 1_000_000_000) as i32, nanosec: (ns % 1_000_000_000) as u32 }
    }
}

#[derive(Serialize)]
struct Header {
    stamp: Time,
    frame_id: &'static str,
}

#[derive(Serialize)]
struct Point<'a> {
    positions: &'a [f64],
    velocities: &'a [f64],
    accelerations: &'a [f64],
    effort: [f64; 0],
    time_from_start: Time,
}

#[derive(Serialize)]
struct Message<'a> {
    header: Header,
    joint_names: Vec<&'a str>,
    points: Vec<Point<'a>>,
}

fn message<'a>(t: &[f64], b: &'a JointTrajectory) -> Message<'a> {
    let t0 = t.first().copied().unwrap_or(0.0);
    Message {
        header: Header { stamp: Time { sec: 0, nanosec: 0 }, frame_id: "" },
        joint_names: b.joint_names().collect(),
        points: (0..t.len())
            .map(|k| Point {
                positions: b.position(k),
                velocities: b.velocity(k),
                accelerations: b.acceleration(k),
                effort: [],
                time_from_start: Time::of(t[k] - t0),
            })
            .collect(),
    }
}

/// Bodies keyed by name in record order (a `serde_json::Value` would sort the keys).
struct Bodies<'a>(&'a Trajectory);

impl Serialize for Bodies<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.bodies.len()))?;
        for b in &self.0.bodies {
            map.serialize_entry(&b.body, &message(&self.0.t, b))?;
        }
        map.end()
    }
}

/// The trajectory as JSON text: `{body: JointTrajectory message}` (see the module doc).
pub fn trajectory_json(trajectory: &Trajectory) -> String {
    let mut text = serde_json::to_string(&Bodies(trajectory)).expect("plain data serialises");
    text.push('\n');
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_carry_into_seconds() {
        let t = Time::of(1.9999999999);
        assert_eq!((t.sec, t.nanosec), (2, 0));
        let t = Time::of(1.5);
        assert_eq!((t.sec, t.nanosec), (1, 500_000_000));
        let t = Time::of(0.001);
        assert_eq!((t.sec, t.nanosec), (0, 1_000_000));
    }
}
