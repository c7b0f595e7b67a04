//! A newcomer's first hour with scenario files (issue 26): every unmet goal says why, slips that
//! run are warned about, misspelt names get "did you mean", and `pmp run` has `--json` and
//! `--strict`. Each test writes the mistake a new user makes and reads what `pmp run` answers.

#[allow(dead_code, reason = "each test binary uses a part of the helpers")]
mod common;

use std::path::PathBuf;
use std::process::Output;

use common::{pmp, robot, scratch};
use serde_json::Value;

/// The paper arm reaching 5 cm forward in 1 s: a scenario that works, for one change each.
const ARM: &str = r#"
[[bodies]]
name = "arm"
robot = "builtin:paper-arm"

[[gates]]
name = "reach"
duration = 1.0

[[tasks]]
name = "hand"
body = "arm"
kind = "position"
frame = "hand_tip"
gate = "reach"
goal_offset = [0.05, 0.0, 0.0]
"#;

/// The Panda (no rate limits: fast) reaching past a pole whose barrier is gated "shared": it
/// still pushes at the deadline.
fn pole(shared: bool, influence: f64) -> String {
    format!(
        r#"
[[bodies]]
name = "panda"
robot = "{}"
base = "panda_link0"
tip = "panda_link8"
q0_deg = [-40, 0, 0, -130, 0, 130, 45]
[bodies.limits]
urdf = false

[[obstacles]]
name = "pole"
shape = "cylinder"
radius = 0.04
length = 1.0
translation = [0.60, 0.47, 0.5]

[[gates]]
name = "reach"
duration = 2.0

[[tasks]]
name = "flange"
body = "panda"
kind = "position"
frame = "panda_link8"
goal_posture_deg = [30, 30, 0, -90, 0, 120, 45]
gate = "reach"

[[tasks]]
name = "pole"
body = "panda"
kind = "obstacles"
gate = "reach"
influence = {influence}
{}
"#,
        robot("panda.urdf"),
        if shared { "gating = \"shared\"" } else { "" }
    )
}

/// The UR5 (robots/ur5.urdf) with the body keys `body`, reaching its tool0 5 cm up in 1 s.
fn ur5(body: &str) -> String {
    format!(
        "[[bodies]]\nname = \"arm\"\nrobot = \"{}\"\n{body}\n\n[[gates]]\nname = \"reach\"\nduration = 1.0\n\n\
         [[tasks]]\nbody = \"arm\"\nkind = \"position\"\nframe = \"tool0\"\ngate = \"reach\"\ngoal_offset = [0, 0, 0.05]\n",
        robot("ur5.urdf")
    )
}

/// Runs `pmp run` on `text` (written as NAME.toml) with `extra` options.
fn run(name: &str, text: &str, extra: &[&str]) -> (Output, PathBuf) {
    let dir = scratch(name);
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let o = pmp(&[&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()][..], extra].concat());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{name} panicked: {err}");
    (o, out)
}

fn outputs(o: &Output) -> (String, String) {
    (String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

fn report(out: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap()
}

/// A scenario that must fail to build: its message.
fn refused(name: &str, text: &str) -> String {
    let (o, _) = run(name, text, &[]);
    assert!(!o.status.success(), "{name} ran");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The 1-based line of the first line of `text` that starts with `start`.
fn line(text: &str, start: &str) -> usize {
    text.lines().position(|l| l.starts_with(start)).unwrap() + 1
}

fn has(haystack: &str, needles: &[&str]) {
    for n in needles {
        assert!(haystack.contains(n), "`{n}` not in:\n{haystack}");
    }
}

#[test]
fn a_barrier_pushing_at_the_deadline_is_named_with_its_clearance_and_the_fix_works() {
    let (o, out) = run("shared_pole", &pole(true, 0.1), &[]);
    let (stdout, _) = outputs(&o);
    assert!(o.status.success());
    has(
        &stdout,
        &["reached NO", "NOT REACHED", "why (barrier_at_deadline)", "`pole`", "panda_link7", "influence 0.1 m"],
    );
    let r = report(&out);
    let why = &r["tasks"][0]["why"][0];
    assert_eq!(why["kind"], "barrier_at_deadline", "{r:#}");
    let message = why["message"].as_str().unwrap();
    assert!(message.contains("remove `gating = \"shared\"`"), "{message}");
    // The final clearance the message quotes is the one the record measured at the deadline.
    let last = r["bodies"][0]["min_clearance_m"].as_f64().unwrap();
    assert!(last < 0.1, "{r:#}");
    // What it says to do reaches the goal: the paced default fades the barrier by the deadline,
    // and so does an influence below the clearance the goal leaves (3.5 cm here).
    let (o, out) = run("paced_pole", &pole(false, 0.1), &[]);
    assert!(o.status.success());
    assert_eq!(report(&out)["reached"], true);
    let (_, out) = run("narrow_pole", &pole(true, 0.03), &[]);
    assert_eq!(report(&out)["reached"], true);
}

#[test]
fn a_goal_in_millimetres_is_warned_about_before_and_explained_after() {
    let text = ARM.replace("goal_offset = [0.05, 0.0, 0.0]", "goal = [550, -250, 250]");
    let (o, out) = run("millimetres", &text, &[]);
    let (stdout, stderr) = outputs(&o);
    has(&stderr, &["warning", "tasks[0].goal (line", "beyond the", "given in mm?", "[0.5500, -0.2500, 0.2500]"]);
    has(&stdout, &["reached NO", "why (beyond_reach)", "the chain can ever reach"]);
    let r = report(&out);
    assert_eq!(r["warnings"][0]["kind"], "goal_beyond_reach");
    assert_eq!(r["tasks"][0]["why"][0]["kind"], "beyond_reach");
    // The paper arm's reach from its shoulder is its three segments: 0.28 + 0.28 + 0.12 m... as
    // the model says (Model::reach_bound), quoted in the message.
    assert!(r["tasks"][0]["why"][0]["message"].as_str().unwrap().contains("joint `"), "{r:#}");
    // Beyond reach in metres too, without the millimetre hint when ÷1000 does not explain it.
    let text = ARM.replace("goal_offset = [0.05, 0.0, 0.0]", "goal = [0.0, -9.0, 0.0]");
    let (o, _) = run("far", &text, &[]);
    let (_, stderr) = outputs(&o);
    has(&stderr, &["beyond the"]);
    assert!(!stderr.contains("mm?"), "{stderr}");
}

#[test]
fn a_duration_shorter_than_the_gate_is_warned_and_the_cut_is_the_reason() {
    let text = format!("duration = 0.5\n{ARM}");
    let (o, out) = run("cut", &text, &[]);
    let (stdout, stderr) = outputs(&o);
    has(&stderr, &["duration (line 1)", "before the last gate deadline at 1 s"]);
    has(&stdout, &["reached NO", "why (cut_short)", "`duration = 0.5`", "gate `reach` closes at 1 s"]);
    let r = report(&out);
    assert_eq!(r["warnings"][0]["kind"], "duration_before_deadline");
    let whys = r["tasks"][0]["why"].as_array().unwrap();
    assert_eq!(whys.len(), 1, "the cut is the whole story: {whys:?}");
}

#[test]
fn a_body_through_an_obstacle_is_not_reached_even_with_its_goal_met() {
    // A ball around the Panda's elbow at the start, and no obstacles task: the hand reaches its
    // goal, the elbow stays inside the ball.
    let text = format!(
        r#"
[[bodies]]
name = "panda"
robot = "{}"
base = "panda_link0"
tip = "panda_link8"
q0_deg = [-40, 0, 0, -130, 0, 130, 45]
[bodies.limits]
urdf = false

[[obstacles]]
name = "ball"
shape = "sphere"
radius = 0.12
translation = [0.063, -0.053, 0.649]   # panda_link4 at the start

[[gates]]
name = "reach"
duration = 1.0

[[tasks]]
body = "panda"
kind = "position"
frame = "panda_link8"
gate = "reach"
goal_offset = [0.0, 0.0, 0.05]
"#,
        robot("panda.urdf")
    );
    let (o, out) = run("inside", &text, &[]);
    let (stdout, _) = outputs(&o);
    assert!(o.status.success());
    has(&stdout, &["reached NO (every goal met, but see below)", "START IN COLLISION", "PENETRATION", "`ball`"]);
    assert!(!stdout.contains("reached yes"), "{stdout}");
    let r = report(&out);
    assert_eq!((r["reached"].as_bool(), r["goals_met"].as_bool()), (Some(false), Some(true)), "{r:#}");
    let kinds: Vec<&str> = r["why"].as_array().unwrap().iter().map(|w| w["kind"].as_str().unwrap()).collect();
    assert_eq!(kinds, ["start_in_collision", "penetration"], "{r:#}");
    // --strict makes it a failure for scripts, the files written all the same.
    let (o, out) = run("inside_strict", &text, &["--strict", "--quiet"]);
    assert!(!o.status.success());
    has(&outputs(&o).1, &["--strict", "did not reach its goals"]);
    assert!(out.join("report.json").exists() && out.join("record.csv").exists());
}

#[test]
fn slips_that_run_are_warned_about_with_their_key_and_line() {
    // A start posture outside the joint ranges.
    let text =
        ARM.replace("robot = \"builtin:paper-arm\"", "robot = \"builtin:paper-arm\"\nq0_deg = [0, 0, 0, 400, 0, 0, 0]");
    let (o, _) = run("q0", &text, &[]);
    has(&outputs(&o).1, &["bodies[0].q0_deg (line 5)", "joint outside its range", "= 400.0000 outside"]);
    // An obstacles task without obstacles.
    let text = pole(false, 0.1).replace("[[obstacles]]\nname = \"pole\"\nshape = \"cylinder\"\nradius = 0.04\nlength = 1.0\ntranslation = [0.60, 0.47, 0.5]", "");
    let (o, out) = run("no_obstacles", &text, &[]);
    has(&outputs(&o).1, &["tasks[1] (line", "an `obstacles` task, but the scenario has no `[[obstacles]]`"]);
    assert_eq!(report(&out)["warnings"][0]["kind"], "no_obstacles");
    // A task frame past the chain's tip: the UR5 cut at wrist_2_link, its task on tool0.
    let (o, out) = run("past_tip", &ur5("tip = \"wrist_2_link\""), &[]);
    has(
        &outputs(&o).1,
        &[
            "tasks[0].frame (line",
            "`tool0` lies past the chain's tip `wrist_2_link`",
            "`wrist_3_joint`",
            "tip = \"tool0\"",
        ],
    );
    assert_eq!(report(&out)["warnings"][0]["kind"], "frame_past_tip");
    // The shipped scenarios warn about nothing (every_scenario_runs_and_reaches_its_goals
    // checks `warnings` is empty in each report).
}

#[test]
fn half_turns_name_the_rotation_at_fault() {
    // reference = "world" with the hand starting a half turn from the world: the message says
    // it is the start, not the goal, and what to change.
    let pose = |extra: &str| {
        format!("{ARM}\n[[tasks]]\nbody = \"arm\"\nkind = \"pose\"\nframe = \"hand_tip\"\ngate = \"reach\"\n{extra}\n")
            .replace("robot = \"builtin:paper-arm\"", "robot = \"builtin:paper-arm\"\nq0_deg = [180, 0, 0, 0, 0, 0, 0]")
    };
    let err = refused("world_half_turn", &pose("axis = [0, 0, 1]\nangle_deg = 90\nreference = \"world\""));
    has(
        &err,
        &[
            "tasks[1].reference (line",
            "the frame's rotation at the start is a half turn",
            "start 180.0°, goal 90.0°",
            "reference = \"midpoint\"",
        ],
    );
    // A goal 179° from the start runs, with a warning naming the turn it takes.
    let (o, out) = run(
        "near_half_turn",
        &pose("axis = [1, 0, 0]\nangle_deg = 179\nreference = \"world\"")
            .replace("q0_deg = [180, 0, 0, 0, 0, 0, 0]", "q0_deg = [0, 0, 0, 0, 0, 0, 0]")
            .replace("\nreference = \"world\"", ""),
        &[],
    );
    has(
        &outputs(&o).1,
        &[
            "tasks[1] (line",
            "179.0° from the frame's rotation at the start",
            "about the world axis [1.000, 0.000, 0.000]",
        ],
    );
    assert_eq!(report(&out)["warnings"][0]["kind"], "near_half_turn");
}

#[test]
fn misspelt_names_and_keys_get_did_you_mean() {
    has(
        &refused("tip", &ur5("tip = \"tool_0\"")),
        &["bodies[0].tip (line 4)", "no link named `tool_0`; did you mean `tool0`?"],
    );
    has(
        &refused("base", &ur5("tip = \"tool0\"\nbase = \"bse_link\"")),
        &["bodies[0].base", "did you mean `base_link`?"],
    );
    has(&refused("fixed_tip", &ur5("tip = \"base_link\"")), &["bodies[0].tip", "moves no joint", "outermost links"]);
    has(&refused("no_tip", &ur5("")), &["bodies[0].tip", "needs `tip`", "`tool0`"]);
    let good = ur5("tip = \"tool0\"");
    // A misspelt robot file, and a path given from the current directory instead of the
    // scenario's folder (tests run in crates/pmp-cli, the scenario is written elsewhere).
    let misspelt = good.replace(&robot("ur5.urdf"), &robot("ur55.urdf"));
    has(
        &refused("robot_file", &misspelt),
        &["bodies[0].robot (line 3)", "cannot read", "did you mean `", "ur5.urdf`?"],
    );
    let from_cwd = good.replace(&robot("ur5.urdf"), "../../robots/ur5.urdf");
    has(&refused("robot_cwd", &from_cwd), &["relative to the scenario file's folder", "from the current directory"]);
    let at = format!("tasks[0].frame (line {})", line(&good, "frame"));
    has(&refused("frame", &good.replace("frame = \"tool0\"", "frame = \"tool_0\"")), &[&at, "did you mean `tool0`?"]);
    has(
        &refused("gate", &good.replace("gate = \"reach\"", "gate = \"raech\"")),
        &["tasks[0].gate", "did you mean `reach`?"],
    );
    has(&refused("body", &good.replace("body = \"arm\"", "body = \"amr\"")), &["tasks[0].body", "did you mean `arm`?"]);
    has(
        &refused("key", &good.replace("goal_offset", "goal_ofset")),
        &["unknown field `goal_ofset`", "hint: did you mean `goal_offset`?"],
    );
    has(
        &refused("kind", &good.replace("\"position\"", "\"positon\"")),
        &["unknown variant `positon`", "did you mean `position`?"],
    );
    has(
        &refused("table", &good.replace("[[bodies]]", "[bodies]")),
        &["`bodies` is a list of tables: write `[[bodies]]`"],
    );
    let box_ = format!("{good}\n[[obstacles]]\nname = \"box\"\nshape = \"box\"\nhalf_extents = [0.1, 0.1, 0.1]\n");
    has(
        &refused("alias", &box_),
        &["unknown field `half_extents`", "the key for this is `size (full side lengths, m)`"],
    );
    let ball = format!("{good}\n[[obstacles]]\nname = \"ball\"\nshape = \"ball\"\nradius = 0.1\n");
    has(&refused("ball", &ball), &["unknown variant `ball`", "the value for this is `sphere`"]);
    // A point of two numbers names its key; a position goal in a pose task says where it goes.
    has(
        &refused("short_point", &good.replace("goal_offset = [0, 0, 0.05]", "goal_offset = [0, 0.05]")),
        &["invalid length 2", "(in `goal_offset`: a point is [x, y, z]"],
    );
    let pose = good.replace("kind = \"position\"", "kind = \"pose\"");
    has(
        &refused("pose_point", &pose),
        &["unknown field `goal_offset`", "a pose task's goal is a rotation", "`position` task of its own"],
    );
    // A task key of another kind lists that kind's keys only.
    let err = refused(
        "other_kind",
        &good.replace("goal_offset = [0, 0, 0.05]", "goal_offset = [0, 0, 0.05]\ninfluence = 0.1"),
    );
    has(&err, &["tasks[0] (a `position` task): unknown field `influence`", "`goal_offset`"]);
    assert!(!err.contains("`geometry`"), "{err}");
}

#[test]
fn a_rounded_rotation_matrix_says_its_tolerance_line_and_the_alternative() {
    let text = format!(
        "{ARM}\n[[tasks]]\nbody = \"arm\"\nkind = \"pose\"\nframe = \"hand_tip\"\ngate = \"reach\"\n\
         matrix = [[0.707, -0.707, 0], [0.707, 0.707, 0], [0, 0, 1]]\n"
    );
    let err = refused("matrix", &text);
    let at = format!("tasks[1].matrix (line {})", line(&text, "matrix"));
    has(&err, &[&at, "not a rotation: max |RᵀR − I| = ", "exceeds 1e-6", "`axis`", "`angle_deg`"]);
}

#[test]
fn run_json_is_the_report_and_names_the_record_columns_of_the_joints() {
    let (o, out) = run("json", ARM, &["--json"]);
    assert!(o.status.success());
    let printed: Value = serde_json::from_str(&String::from_utf8_lossy(&o.stdout)).unwrap();
    assert_eq!(printed, report(&out));
    let body = &printed["bodies"][0];
    let columns: Vec<&str> = body["record_columns"].as_array().unwrap().iter().map(|c| c.as_str().unwrap()).collect();
    assert_eq!(columns.len(), body["joint_names"].as_array().unwrap().len());
    assert_eq!(columns[0], "arm.q1_rad");
    // Each named column is in record.csv.
    let csv = std::fs::read_to_string(out.join("record.csv")).unwrap();
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert!(columns.iter().all(|c| head.contains(c)), "{columns:?} vs {head:?}");
    assert_eq!((printed["reached"].as_bool(), printed["goals_met"].as_bool()), (Some(true), Some(true)));
    assert_eq!(printed["posture_settled"], printed["converged"]);
    assert!(printed["warnings"].as_array().unwrap().is_empty());
    assert!(printed["tasks"][0].get("why").is_none(), "a reached task has no `why`");
}
