//! A pose task a half turn from the world: the Panda's flange points down in its ready pose (a
//! half turn about a horizontal axis from the world frame), where the world-frame Rodrigues
//! vector of Eqs. 16–17 diverges. Measured from the start–goal midpoint (the default), the
//! flange reaches a goal 179° about a horizontal axis, and a pose event re-centres the
//! reference; `reference = "world"` refuses the start with a typed error.

use std::path::Path;

use pmp_scenario::{ScenarioError, ScenarioRun, run_str};

fn scenario(reference: &str, goal: &str, extra: &str) -> String {
    format!(
        r#"
record_interval = 0.002

[[bodies]]
name = "panda"
robot = "robots/panda.urdf"
base = "panda_link0"
tip = "panda_link8"
q0_deg = [0, -45, 0, -135, 0, 90, 45]

[[gates]]
name = "reach"
duration = 2.0

[[tasks]]
name = "flange"
body = "panda"
kind = "position"
frame = "panda_link8"
goal_offset = [0.1, 0.1, 0.0]
gate = "reach"

[[tasks]]
name = "turn"
body = "panda"
kind = "pose"
frame = "panda_link8"
{goal}
gate = "reach"
{reference}

[[tasks]]
body = "panda"
kind = "range_of_motion"
gate = "reach"
{extra}
"#
    )
}

fn run(text: &str) -> Result<ScenarioRun, ScenarioError> {
    run_str(text, &Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."))
}

/// A rotation of 179° about the horizontal axis (cos 20°, sin 20°, 0), world frame: the flange
/// turned over (its z down, like the start) and twisted.
const GOAL_179: &str = "axis = [0.9397, 0.3420, 0.0]\nangle_deg = 179.0";

#[test]
fn the_turned_over_flange_reaches_a_goal_179_deg_about_a_horizontal_axis() {
    let out = run(&scenario("", GOAL_179, "")).unwrap();
    let report = &out.outcome.report;
    let turn = report.tasks.iter().find(|t| t.field == "turn").unwrap();
    println!("turn: final error {:.2e} rad; tasks {:?}", turn.error, report.tasks);
    // Reached to the default pose tolerance (1e-3 rad) with the position task.
    assert!(report.reached, "{:?}", report.tasks);
    // ρ was measured from the midpoint: |ρ| ≤ 1 at both ends (tan(θ/4), θ ≤ 180°), where the
    // world's ρ would be tan(179.x°/2) > 100.
    assert!(turn.value.norm() <= 1.0 && turn.goal.norm() <= 1.0, "{:?} {:?}", turn.value, turn.goal);
}

#[test]
fn the_world_reference_refuses_the_turned_over_start_with_a_typed_error() {
    let err = run(&scenario("reference = \"world\"", GOAL_179, "")).err().expect("a half turn from the world");
    let text = err.to_string();
    assert!(text.contains("half turn"), "{text}");
}

#[test]
fn a_pose_event_re_centres_the_reference_and_the_new_goal_is_reached() {
    let event = r#"
[[events]]
t = 0.8
task = "turn"
axis = [0.7071, -0.7071, 0.0]
angle_deg = 170.0
"#;
    let out = run(&scenario("", GOAL_179, event)).unwrap();
    let report = &out.outcome.report;
    assert!(report.reached, "{:?}", report.tasks);
}
