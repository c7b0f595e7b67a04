//! `pmp reach` end to end: JSON equal to the library's results, clear errors on bad input.

#[allow(dead_code, reason = "each test binary uses a part of the helpers")]
mod common;

use std::path::PathBuf;

use common::{fails, pmp, robot, stdout};
use pmp_reach::{Mode, ReachOptions, ReachResult, Reacher, Summary, Target};
use pmp_urdf::Robot;
use serde_json::{Value, json};

fn scratch(name: &str, contents: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pmp-reach-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, contents).unwrap();
    path
}

fn panda_reacher(mode: Mode) -> Reacher {
    let model =
        Robot::from_file(robot("panda.urdf")).unwrap().chain("panda_link0", "panda_link8").unwrap().into_model();
    Reacher::new(model, "panda_link8", ReachOptions { mode, ..ReachOptions::default() }).unwrap()
}

const PANDA: [&str; 5] = ["reach", "", "--base", "panda_link0", "--tip"];

fn panda_args<'a>(path: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = PANDA.to_vec();
    args[1] = path;
    args.push("panda_link8");
    args.extend_from_slice(extra);
    args
}

fn as_f64s(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// One JSON result against the library's, to the last digit (serde_json parses and prints
/// f64 round trip), wall time aside.
fn check_result(json: &Value, lib: &ReachResult) {
    let keys: Vec<&str> = json.as_object().unwrap().keys().map(String::as_str).collect();
    for key in ["reached", "q", "position_error_m", "orientation_error_rad", "within_limits", "micros"] {
        assert!(keys.contains(&key), "missing {key} in {json}");
    }
    assert_eq!(json["reached"], lib.reached);
    assert_eq!(as_f64s(&json["q"]), lib.q);
    assert_eq!(json["position_error_m"].as_f64().unwrap(), lib.position_error_m);
    assert_eq!(json["orientation_error_rad"].as_f64(), lib.orientation_error_rad);
    assert_eq!(json["within_limits"], lib.within_limits);
    assert_eq!(json["evaluations"], lib.evaluations);
    assert_eq!(json["attempts"], lib.attempts);
    assert!(json["micros"].as_f64().unwrap() > 0.0);
}

#[test]
fn random_targets_json_matches_the_library() {
    let path = robot("panda.urdf");
    let out = pmp(&panda_args(&path, &["--random", "6", "--seed", "4", "--json", "--threads", "2"]));
    let json: Value = serde_json::from_str(&stdout(&out)).unwrap();
    let mut top: Vec<&str> = json.as_object().unwrap().keys().map(String::as_str).collect();
    top.sort_unstable();
    assert_eq!(top, ["median_micros", "p95_micros", "results", "success_rate", "wall_micros", "warnings"]);
    assert_eq!(json["warnings"], serde_json::json!([]), "robots/panda.urdf loads without warnings");
    let reacher = panda_reacher(Mode::Pose);
    let targets = reacher.random_targets(6, 4).unwrap();
    let library = reacher.reach_sequential(&targets);
    let results = json["results"].as_array().unwrap();
    assert_eq!(results.len(), 6);
    for (j, lib) in results.iter().zip(&library) {
        check_result(j, lib.as_ref().unwrap());
    }
    assert_eq!(json["success_rate"].as_f64().unwrap(), Summary::of(&library).success_rate);
    // The summary is the median and nearest-rank p95 of the printed per-target times.
    let micros: Vec<f64> = results.iter().map(|r| r["micros"].as_f64().unwrap()).collect();
    assert_eq!(json["median_micros"].as_f64().unwrap(), pmp_reach::median(&micros));
    assert_eq!(json["p95_micros"].as_f64().unwrap(), pmp_reach::percentile(&micros, 95.0));
}

#[test]
fn a_targets_file_gives_the_library_results_in_both_modes() {
    let reacher = panda_reacher(Mode::Pose);
    let targets = reacher.random_targets(3, 12).unwrap();
    let entries: Vec<Value> = targets
        .iter()
        .map(|t| {
            let p = t.target_position();
            let r = t.target_rotation().unwrap();
            let m = r.matrix();
            json!({"position": [p.x, p.y, p.z], "rotation": (0..3).map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]]).collect::<Vec<_>>()})
        })
        .collect();
    let file = scratch("targets.json", &serde_json::to_string(&entries).unwrap());
    let (path, file) = (robot("panda.urdf"), file.display().to_string());
    let out = pmp(&panda_args(&path, &["--targets", &file, "--json"]));
    let json: Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(json["results"].as_array().unwrap().len(), targets.len(), "one result per target");
    for (j, t) in json["results"].as_array().unwrap().iter().zip(&targets) {
        check_result(j, &reacher.reach(t).unwrap());
    }
    // Text: a table line per target and the summary.
    let text = stdout(&pmp(&panda_args(&path, &["--targets", &file])));
    assert!(text.contains("reached: 3/3 (100.0 %)"), "{text}");
    assert!(text.lines().filter(|l| l.trim_start().starts_with(['0', '1', '2'])).count() >= 3, "{text}");
    assert!(text.contains("median") && text.contains("p95") && text.contains("reaches/s"), "{text}");

    // Position mode: targets without rotation, orientation error null.
    let positions: Vec<Value> = targets
        .iter()
        .map(|t| {
            let p = t.target_position();
            json!({"position": [p.x, p.y, p.z]})
        })
        .collect();
    let file = scratch("positions.json", &serde_json::to_string(&positions).unwrap()).display().to_string();
    let out = pmp(&panda_args(&path, &["--targets", &file, "--json", "--mode", "position"]));
    let json: Value = serde_json::from_str(&stdout(&out)).unwrap();
    let position = panda_reacher(Mode::Position);
    assert_eq!(json["results"].as_array().unwrap().len(), targets.len(), "one result per target");
    for (j, t) in json["results"].as_array().unwrap().iter().zip(&targets) {
        let t = Target::position(t.target_position()).unwrap();
        check_result(j, &position.reach(&t).unwrap());
        assert!(j["orientation_error_rad"].is_null());
    }
}

#[test]
fn malformed_input_is_a_clear_error() {
    let path = robot("panda.urdf");
    let good = r#"{"position": [0.4, 0.0, 0.5], "rotation": [[1, 0, 0], [0, -1, 0], [0, 0, -1]]}"#;
    let cases = [
        (
            format!("[{good}, {{\"position\": [0.4, 0, 0.5], \"rotation\": [[1, 0, 0], [0, 2, 0], [0, 0, 1]]}}]"),
            "targets[1].rotation: not a rotation: max |RᵀR − I| = ",
        ),
        (
            format!("[{good}, {{\"position\": [0.4, 0, 0.5], \"rotation\": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}}]"),
            "targets[1].rotation: not a rotation: det = ",
        ),
        ("[{\"rotation\": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}]".to_owned(), "targets[0]: missing \"position\""),
        ("[{\"position\": [0.4, 0.5]}]".to_owned(), "targets[0].position: expected a list of 3 numbers"),
        ("[{\"position\": [0.4, \"x\", 0.5]}]".to_owned(), "targets[0].position[1]: expected a number"),
        (format!("[{good}, {{\"position\": [0.4, 0, 0.5]}}]"), "targets[1]: pose mode needs a \"rotation\""),
        ("[{\"position\": [0.4, 0, 0.5], \"rot\": 1}]".to_owned(), "targets[0]: unknown key `rot`"),
        ("{\"position\": [0.4, 0, 0.5]}".to_owned(), "expected a JSON list of targets"),
        ("[{\"position\": [0.4, 0, 0.5]".to_owned(), "invalid JSON"),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let file = scratch(&format!("bad{i}.json"), text).display().to_string();
        fails(&panda_args(&path, &["--targets", &file]), needle);
    }
    fails(&panda_args(&path, &["--targets", "/nonexistent/targets.json"]), "cannot read `/nonexistent/targets.json`");
    fails(
        &panda_args(&path, &["--random", "2", "--start", "0.1,0.2,0.3"]),
        "--start has 3 values but the chain has 7 degrees of freedom",
    );
    fails(&panda_args(&path, &["--random", "2", "--start", "0.1,x"]), "--start: `x` is not a finite number");
    fails(&panda_args(&path, &["--random", "2", "--threads", "0"]), "--threads must be at least 1");
    fails(&panda_args(&path, &["--random", "2", "--gains", "1,2,3"]), "--gains: expected 6 values");
    fails(&panda_args(&path, &["--random", "2", "--tolerance", "0"]), "integrator tolerance");
    fails(&panda_args(&path, &["--random", "2", "--attempts", "0"]), "attempts");
    fails(&panda_args(&path, &[]), "--targets");
    fails(&["reach", "builtin:paper-arm", "--base", "forearm", "--tip", "hand_tip", "--random", "1"], "built-in model");
}

#[test]
fn builtin_arm_and_start_postures() {
    // Seven comma-separated values start the paper arm there; zero and mid are starts too. One
    // attempt, so the final posture is the gesture's from that start: the command's results are
    // the library's with the same start, and the three starts end in three different postures
    // (a command that ignored --start would match the library for one start only).
    let model = pmp_chain::Model::paper_arm();
    let starts = [
        ("0,0.3,0.2,1.0,0,0,0", pmp_reach::Start::Posture(vec![0.0, 0.3, 0.2, 1.0, 0.0, 0.0, 0.0])),
        ("zero", pmp_reach::Start::Zero),
        ("mid", pmp_reach::Start::Mid),
    ];
    let mut finals = Vec::new();
    for (arg, start) in starts {
        let out = pmp(&[
            "reach",
            "builtin:paper-arm",
            "--tip",
            "hand_tip",
            "--random",
            "2",
            "--seed",
            "3",
            "--start",
            arg,
            "--attempts",
            "1",
            "--json",
        ]);
        let json: Value = serde_json::from_str(&stdout(&out)).unwrap();
        let results = json["results"].as_array().unwrap();
        let options = ReachOptions { start, attempts: 1, ..ReachOptions::default() };
        let reacher = Reacher::new(model.clone(), "hand_tip", options).unwrap();
        let lib = reacher.reach_sequential(&reacher.random_targets(2, 3).unwrap());
        assert_eq!(results.len(), lib.len(), "one result per target");
        for (json, lib) in results.iter().zip(&lib) {
            check_result(json, lib.as_ref().unwrap());
        }
        finals.push(as_f64s(&results[0]["q"]));
    }
    for (i, a) in finals.iter().enumerate() {
        for b in &finals[i + 1..] {
            assert!(a.iter().zip(b).any(|(x, y)| (x - y).abs() > 1e-3), "{a:?} vs {b:?}");
        }
    }
}

#[test]
fn no_progress_bar_off_a_terminal() {
    // The tests' stderr is a pipe, as in CI or `pmp reach … 2> log`: the bar stays hidden, so
    // stderr carries only what went wrong (here nothing) and stdout only the results.
    let out = pmp(&["reach", "builtin:paper-arm", "--tip", "hand_tip", "--random", "40", "--threads", "2"]);
    assert!(out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout(&out).contains("reached: "), "{}", stdout(&out));
}
