//! `pmp run`: every file in `scenarios/` runs and reaches its goals; broken scenarios get
//! messages that name the offending key.

#[allow(dead_code, reason = "each test binary uses a part of the helpers")]
mod common;

use std::path::{Path, PathBuf};

use common::{assert_real_plot, pmp, scratch};
use serde_json::Value;

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

#[test]
fn every_scenario_runs_and_reaches_its_goals() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(scenarios_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    let names: Vec<String> = files.iter().map(|p| p.file_stem().unwrap().to_string_lossy().into_owned()).collect();
    for required in ["fig6", "fig7", "fig8", "fig9", "handwriting", "panda_reach"] {
        assert!(names.iter().any(|n| n == required), "scenarios/{required}.toml is missing: {names:?}");
    }
    let root = scratch("scenarios");
    for (file, name) in files.iter().zip(&names) {
        let out = root.join(name);
        let o = pmp(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(stdout.contains("reached yes") && stdout.contains("gesture.png"), "{name}: {stdout}");

        let report: Value = serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
        assert_eq!(report["reached"], true, "{name}: {report:#}");
        // A shipped scenario is one a user copies: it must not carry a slip worth a warning.
        assert_eq!(report["warnings"], serde_json::json!([]), "{name}: {report:#}");
        assert_eq!(report["within_limits"], true, "{name}: {report:#}");
        let tasks = report["tasks"].as_array().unwrap();
        assert!(!tasks.is_empty(), "{name}: no tasks");
        for t in tasks {
            let (e, tol) = (t["error"].as_f64().unwrap(), t["tolerance"].as_f64().unwrap());
            assert!(e <= tol, "{name}: {t}");
            let unit = t["error_unit"].as_str().unwrap();
            assert_eq!(unit, if t["kind"] == "pose" { "rad" } else { "m" }, "{name}");
        }
        match name.as_str() {
            // The barrier on its own constant gate (10/s) balances the attractor, gated by Γ, at
            // e·Γ ≈ 0.07 m/s (tests/paper_figures.rs, Fig. 8); the gesture ends at the deadline
            // horizon, where the minimum-jerk Γ is 3.0e6 /s, so e ≈ 2.4e-8 m: not zero, and far
            // below Eq. 11's shared-gate residual (2.6 mm). The range allows a factor ~2.5 each way.
            "fig8" => {
                let e = tasks[0]["error"].as_f64().unwrap();
                assert!((1e-8..=1e-7).contains(&e), "fig8 residual {e}");
            }
            "fig7" => assert_eq!(tasks.len(), 2),
            // The goal changed at 0.4 s. The residual to the new goal (5.2e-5 m) is what a direct
            // reach to that goal leaves too (5.4e-5 m): the range-of-motion barrier pushing back
            // at the final posture, ~e^(−8) of its strength 29° from a limit, which the null space
            // does not absorb by the deadline (without the barrier: 6e-13 m). Not the change, and
            // far from the old goal (20 cm).
            "retarget" => {
                let e = tasks[0]["error"].as_f64().unwrap();
                assert!(e <= 1e-4, "retarget residual {e}");
            }
            "fig9" => {
                assert!(tasks[0]["error"].as_f64().unwrap() <= 1e-4);
                assert!(tasks[1]["error_deg"].as_f64().unwrap() <= 0.005);
            }
            _ => assert!(tasks[0]["error"].as_f64().unwrap() <= 1e-6, "{name}: {}", tasks[0]),
        }

        let csv = std::fs::read_to_string(out.join("record.csv")).unwrap();
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(header[0], "t_s");
        assert!(header.iter().any(|h| h.starts_with("gamma.")), "{name}: {header:?}");
        assert!(header.iter().any(|h| h.ends_with(".speed_m/s")), "{name}: {header:?}");
        assert!(header.iter().any(|h| h.ends_with(".torque_norm")), "{name}: {header:?}");
        let rows: Vec<Vec<f64>> =
            lines.map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap_or(f64::NAN)).collect()).collect();
        assert!(rows.len() > 100, "{name}: {} rows", rows.len());
        assert!(rows.iter().all(|r| r.len() == header.len()), "{name}: ragged CSV");
        let final_time = report["final_time_s"].as_f64().unwrap();
        assert!((rows.last().unwrap()[0] - final_time).abs() < 1e-9, "{name}");
        assert!(rows.windows(2).all(|w| w[1][0] > w[0][0]), "{name}: times increase");

        assert_real_plot(&out.join("gesture.png"));
    }
}

#[test]
fn handwriting_follows_its_strokes_through_one_spanning_gate() {
    let out = scratch("handwriting");
    let file = scenarios_dir().join("handwriting.toml");
    let o = pmp(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.stdout.is_empty(), "--quiet prints nothing");
    let report: Value = serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let gates: Vec<&str> = report["gates"].as_array().unwrap().iter().map(|g| g.as_str().unwrap()).collect();
    assert_eq!(gates.len(), 15, "{gates:?}");
    assert_eq!(gates[0], "strokes[0]");
    assert_eq!(gates[14], "pen");
    assert!((report["final_time_s"].as_f64().unwrap() - 3.0).abs() < 1e-12);
    // The hand writes in the plane y = −0.55 once the first stroke has brought it there.
    let csv = std::fs::read_to_string(out.join("record.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |h: &str| header.iter().position(|x| *x == h).unwrap_or_else(|| panic!("{h} in {header:?}"));
    let (t, x, y) = (col("t_s"), col("right.hand.value_x_m"), col("right.hand.value_y_m"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    let writing: Vec<&Vec<f64>> = rows.iter().filter(|r| r[t] >= 1.0).collect();
    let off_plane = writing.iter().map(|r| (r[y] + 0.55).abs()).fold(0.0, f64::max);
    assert!(off_plane < 0.02, "{off_plane}");
    // …and moves left to right across the letters.
    let (x0, x1) = (writing[0][x], writing.last().unwrap()[x]);
    assert!(x1 - x0 > 0.25, "{x0} → {x1}");
}

/// Writes `text` as a scenario and runs it; returns stderr (the run must fail).
fn broken(name: &str, text: &str) -> String {
    let dir = scratch(&format!("broken-{name}"));
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    let o = pmp(&["run", file.to_str().unwrap(), "--out", dir.join("out").to_str().unwrap()]);
    assert!(!o.status.success(), "{name} should fail");
    assert!(!dir.join("out/report.json").exists(), "{name}: no output on failure");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(err.starts_with("pmp: error: ") && !err.contains("panicked"), "{name}: {err}");
    assert!(err.contains(&format!("{name}.toml")), "{name}: the message names the file: {err}");
    err
}

const BODY: &str = "[[bodies]]\nname = \"right\"\nrobot = \"builtin:paper-arm\"\nq0_deg = [0, 0, 0, 30, 0, 0, 0]\n";
const GATE: &str = "[[gates]]\nname = \"reach\"\nduration = 1.0\n";

fn task(extra: &str) -> String {
    format!("[[tasks]]\nbody = \"right\"\nkind = \"position\"\nframe = \"hand_tip\"\ngate = \"reach\"\n{extra}\n")
}

fn scenario(top: &str, task_extra: &str) -> String {
    format!("{top}\n{BODY}{GATE}{}", task(task_extra))
}

#[test]
fn a_good_base_scenario_runs() {
    // The broken cases below each change one thing in this one.
    let dir = scratch("good");
    let file = dir.join("good.toml");
    std::fs::write(&file, scenario("duration = 1.0", "goal = [0.3, -0.5, 0.6]")).unwrap();
    let o = pmp(&["run", file.to_str().unwrap(), "--out", dir.join("out").to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn broken_scenarios_name_the_problem() {
    let cases: [(&str, String, &[&str]); 13] = [
        (
            "unknown_key",
            scenario("durration = 1.0", "goal = [0.3, -0.5, 0.6]"),
            &["unknown field `durration`", "line 1"],
        ),
        ("unknown_task_key", scenario("", "goal = [0.3, -0.5, 0.6]\nstifness = 3"), &["unknown field `stifness`"]),
        ("wrong_type", scenario("duration = \"one\"", "goal = [0.3, -0.5, 0.6]"), &["duration", "invalid type"]),
        (
            "wrong_kind",
            scenario("", "goal = [0.3, -0.5, 0.6]").replace("\"position\"", "\"positon\""),
            &["unknown variant `positon`"],
        ),
        (
            "unknown_frame",
            scenario("", "goal = [0.3, -0.5, 0.6]").replace("hand_tip", "hand_top"),
            &["tasks[0].frame", "unknown frame `hand_top`", "hand_tip"],
        ),
        (
            "negative_duration",
            scenario("duration = -1.0", "goal = [0.3, -0.5, 0.6]"),
            &["duration", "must be in", "got -1"],
        ),
        ("nan_goal", scenario("", "goal = [nan, -0.5, 0.6]"), &["tasks[0].goal[0]", "finite", "NaN"]),
        (
            "unknown_gate",
            scenario("", "goal = [0.3, -0.5, 0.6]").replace("gate = \"reach\"", "gate = \"rech\""),
            &["tasks[0].gate", "unknown gate `rech`"],
        ),
        (
            "unknown_body",
            scenario("", "goal = [0.3, -0.5, 0.6]").replace("body = \"right\"", "body = \"rigth\""),
            &["tasks[0].body", "unknown body `rigth`"],
        ),
        (
            "posture_size",
            scenario("", "goal = [0.3, -0.5, 0.6]").replace("[0, 0, 0, 30, 0, 0, 0]", "[0, 30]"),
            &["bodies[0].q0_deg", "2 values", "7 degrees of freedom"],
        ),
        (
            "two_goals",
            scenario("", "goal = [0.3, -0.5, 0.6]\ngoal_offset = [0, 0, 0.1]"),
            &["tasks[0]", "exactly one of"],
        ),
        (
            "key_of_other_kind",
            scenario("", "goal = [0.3, -0.5, 0.6]\ngamma = 50"),
            &["tasks[0] (a `position` task)", "unknown field `gamma`"],
        ),
        (
            "missing_urdf",
            scenario("", "goal = [0.3, -0.5, 0.6]").replace("builtin:paper-arm", "no_such_robot.urdf"),
            &["bodies[0].robot", "no_such_robot.urdf"],
        ),
    ];
    for (name, text, needles) in &cases {
        let err = broken(name, text);
        for needle in *needles {
            assert!(err.contains(needle), "{name}: `{needle}` not in: {err}");
        }
    }
}

#[test]
fn broken_events_name_the_problem() {
    let base = scenario("", "name = \"hand\"\ngoal = [0.3, -0.5, 0.6]");
    let event = |body: &str| format!("{base}\n[[events]]\n{body}\n");
    let cases: [(&str, String, &[&str]); 8] = [
        (
            "unknown_task",
            event("t = 0.4\ntask = \"hnd\"\ngoal = [0, 0, 0.5]"),
            &["events[0].task", "`hnd`", "right/hand"],
        ),
        ("no_goal", event("t = 0.4\ntask = \"hand\""), &["events[0]", "exactly one of"]),
        ("rotation_goal", event("t = 0.4\ntask = \"hand\"\naxis = [0, 0, 1]\nangle_deg = 30"), &["position task"]),
        ("nan_time", event("t = nan\ntask = \"hand\"\ngoal = [0, 0, 0.5]"), &["events[0].t", "finite"]),
        (
            "duration_without_new_gate",
            event("t = 0.4\ntask = \"hand\"\ngoal = [0, 0, 0.5]\nduration = 1"),
            &["events[0].duration", "new_gate"],
        ),
        (
            "new_gate_without_duration",
            event("t = 0.4\ntask = \"hand\"\ngoal = [0, 0, 0.5]\npolicy = \"new_gate\""),
            &["events[0].duration", "missing"],
        ),
        (
            "bad_policy",
            event("t = 0.4\ntask = \"hand\"\ngoal = [0, 0, 0.5]\npolicy = \"later\""),
            &["unknown variant `later`"],
        ),
        (
            "interpolation_without_waypoints",
            scenario("", "goal = [0.3, -0.5, 0.6]\ngoal_interpolation = \"cubic\""),
            &["tasks[0].goal_interpolation", "goal_waypoints"],
        ),
    ];
    for (name, text, needles) in &cases {
        let err = broken(name, text);
        for needle in *needles {
            assert!(err.contains(needle), "{name}: `{needle}` not in: {err}");
        }
    }
    // A new gate too long for the gesture's speed at the event fails the run with the bound.
    let late = event("t = 0.9\ntask = \"hand\"\ngoal = [0.3, -0.5, 0.5]\npolicy = \"new_gate\"\nduration = 2");
    let err = broken("too_long", &late);
    assert!(err.contains("at most") && err.contains("t = 0.9"), "{err}");
}

#[test]
fn missing_scenario_file_is_a_clear_error() {
    let o = pmp(&["run", "/nonexistent/scenario.toml", "--out", scratch("missing").to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("cannot read `/nonexistent/scenario.toml`"), "{err}");
}
