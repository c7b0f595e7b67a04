//! A newcomer's first hour with `pmp` (issue 26): degrees typed as radians, values outside the
//! limits, misspelt names, zero counts, defaults and units that the help must show.

#[allow(dead_code, reason = "each test binary uses a part of the helpers")]
mod common;

use std::process::Output;

use common::{fails, pmp, robot, scratch, stdout};
use nalgebra::Vector3;
use pmp_chain::Model;
use pmp_intent::evaluation::{Generator, Random, reach, trial};
use pmp_reach::{ReachOptions, Reacher};
use pmp_synergy::Integrator;
use pmp_urdf::Robot;
use serde_json::{Value, json};

/// The issue's reproduction: the Panda's ready posture in degrees, typed as `--q`.
const PANDA_DEG: [f64; 7] = [0.0, -45.0, 0.0, -135.0, 0.0, 90.0, 45.0];

fn list(values: &[f64]) -> String {
    values.iter().map(f64::to_string).collect::<Vec<_>>().join(",")
}

fn radians(deg: &[f64]) -> Vec<f64> {
    deg.iter().map(|d| d.to_radians()).collect()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn json(out: &Output) -> Value {
    let text = stdout(out);
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}

fn fk_panda(extra: &[&str]) -> Output {
    let path = robot("panda.urdf");
    pmp(&[&["fk", path.as_str(), "--tip", "panda_link8"][..], extra].concat())
}

fn reach_panda(extra: &[&str]) -> Output {
    let path = robot("panda.urdf");
    pmp(&[&["reach", path.as_str(), "--tip", "panda_link8"][..], extra].concat())
}

/// An observation of the paper arm and its candidates, as files (see tests/intent.rs).
fn intent_files(dir: &std::path::Path) -> (String, String) {
    let model = std::sync::Arc::new(Model::paper_arm());
    let tip = model.frame_id("hand_tip").unwrap();
    let mut rng = Random::new(5);
    let trial = trial(&model, tip, &mut rng);
    let observed = reach(&model, tip, &trial, Generator::Pmp, 0.002, &mut rng).unwrap().observed(0.5);
    let obs = dir.join("observed.csv");
    std::fs::write(&obs, observed.to_csv()).unwrap();
    let list: Vec<[f64; 3]> = trial.candidates.iter().map(|c: &Vector3<f64>| [c.x, c.y, c.z]).collect();
    let cands = dir.join("candidates.json");
    std::fs::write(&cands, serde_json::to_string(&list).unwrap()).unwrap();
    (obs.display().to_string(), cands.display().to_string())
}

#[test]
fn degree_options_give_what_their_radian_twins_give() {
    // fk: --q-deg D is --q D·π/180, to the last digit.
    let deg = fk_panda(&["--q-deg", &list(&PANDA_DEG), "--json"]);
    let rad = fk_panda(&["--q", &list(&radians(&PANDA_DEG)), "--json"]);
    assert_eq!(json(&deg), json(&rad));
    assert!(stderr(&deg).is_empty(), "the ready posture is inside the limits: {}", stderr(&deg));
    // reach: one attempt, so the result is the gesture from that start.
    let start = [0.0, -30.0, 0.0, -120.0, 0.0, 100.0, 40.0];
    let common = ["--random", "2", "--seed", "3", "--attempts", "1", "--threads", "1", "--json"];
    let deg = json(&reach_panda(&[&common[..], &["--start-deg", &list(&start)]].concat()));
    let rad = json(&reach_panda(&[&common[..], &["--start", &list(&radians(&start))]].concat()));
    let mid = json(&reach_panda(&common));
    for key in ["q", "position_error_m", "evaluations"] {
        assert_eq!(deg["results"][0][key], rad["results"][0][key], "{key}");
    }
    assert_ne!(deg["results"][0]["q"], mid["results"][0]["q"], "--start-deg was not ignored");
    // intent: the start posture it reports is the one given.
    let dir = scratch("newcomer-intent");
    let (obs, cands) = intent_files(&dir);
    let args =
        ["intent", "builtin:paper-arm", "--tip", "hand_tip", "--observed", &obs, "--candidates", &cands, "--json"];
    let start = [10.0, 20.0, 30.0, 40.0, 0.0, 10.0, 0.0];
    let deg = json(&pmp(&[&args[..], &["--start-deg", &list(&start)]].concat()));
    let rad = json(&pmp(&[&args[..], &["--start", &list(&radians(&start))]].concat()));
    assert_eq!(deg["start"], json!(radians(&start)));
    assert_eq!(deg["posterior"], rad["posterior"]);
}

#[test]
fn radian_and_degree_twins_conflict_and_the_help_says_the_unit() {
    fails(&["fk", "builtin:paper-arm", "--tip", "hand_tip", "--q", "0", "--q-deg", "0"], "cannot be used with");
    fails(
        &["reach", "builtin:paper-arm", "--tip", "hand_tip", "--random", "1", "--start", "zero", "--start-deg", "0"],
        "cannot be used with",
    );
    for (command, option, twin) in
        [("fk", "--q", "--q-deg"), ("reach", "--start", "--start-deg"), ("intent", "--start", "--start-deg")]
    {
        let help = stdout(&pmp(&[command, "--help"]));
        let line = help.split(&format!("\n      {option} <")).nth(1).unwrap_or_else(|| panic!("{command}: {help}"));
        let line: String = line.split("\n      --").next().unwrap().split_whitespace().collect::<Vec<_>>().join(" ");
        assert!(
            line.contains("radians") && line.contains(&format!("{twin} for degrees")),
            "{command} {option}: {line}"
        );
        assert!(help.contains(&format!("{twin} <")), "{command}: no {twin}");
    }
}

#[test]
fn joint_values_outside_their_limits_warn_and_the_command_runs() {
    let out = fk_panda(&["--q", &list(&PANDA_DEG)]);
    assert!(stdout(&out).contains("position (m):"));
    assert_eq!(
        stderr(&out),
        "pmp: warning: --q: joint `panda_joint2` = -45 rad is outside its range [-1.7628, 1.7628] rad\n\
         pmp: warning: --q: joint `panda_joint4` = -135 rad is outside its range [-3.0718, -0.0698] rad\n\
         pmp: warning: --q: joint `panda_joint6` = 90 rad is outside its range [-0.0175, 3.7525] rad\n\
         pmp: warning: --q: joint `panda_joint7` = 45 rad is outside its range [-2.8973, 2.8973] rad\n\
         pmp: warning: --q: these look like degrees: use --q-deg\n"
    );
    // In JSON too (stdout stays the result); a value just past a limit is a slip, not degrees.
    let out = fk_panda(&["--q", "0,1.8,0,-1,0,1,0", "--json"]);
    json(&out);
    assert_eq!(
        stderr(&out),
        "pmp: warning: --q: joint `panda_joint2` = 1.8 rad is outside its range [-1.7628, 1.7628] rad\n"
    );
    // Degrees are warned about in degrees, and zero in its own name.
    let out = fk_panda(&["--q-deg", "0,0,0,10,0,90,0"]);
    assert!(out.status.success());
    assert_eq!(
        stderr(&out),
        "pmp: warning: --q-deg: joint `panda_joint4` = 10 deg is outside its range [-176.0012, -3.9992] deg\n"
    );
    assert!(stderr(&fk_panda(&["--q", "zero"])).contains("--q zero: joint `panda_joint4` = 0 rad is outside"));
    // Many at once: one line.
    let out = fk_panda(&["--q", "10,10,10,10,10,10,10"]);
    let err = stderr(&out);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(
        lines[0]
            .starts_with("pmp: warning: --q: 7 of 7 joint values are outside their ranges (`panda_joint1` = 10 rad, ")
    );
    // A file names the configuration; reach and intent warn about their start.
    let dir = scratch("newcomer-qfile");
    let file = dir.join("q.json");
    std::fs::write(&file, format!("[[0, 0, 0, -1, 0, 1, 0], [{}]]", list(&PANDA_DEG))).unwrap();
    let err = stderr(&fk_panda(&["--q-file", file.to_str().unwrap()]));
    assert!(err.contains("--q-file[1]: joint `panda_joint2` = -45 rad") && !err.contains("--q-file[0]"), "{err}");
    let out = reach_panda(&["--random", "1", "--attempts", "1", "--start", &list(&PANDA_DEG)]);
    assert!(out.status.success());
    let err = stderr(&out);
    assert!(err.contains("--start: joint `panda_joint4` = -135 rad is outside its range"), "{err}");
    assert!(err.ends_with("--start: these look like degrees: use --start-deg\n"), "{err}");
    let dir = scratch("newcomer-intent-limits");
    let (obs, cands) = intent_files(&dir);
    let out = pmp(&[
        "intent",
        "builtin:paper-arm",
        "--tip",
        "hand_tip",
        "--observed",
        &obs,
        "--candidates",
        &cands,
        "--start",
        "0,0,0,2.6,0,0,0",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        stderr(&out),
        "pmp: warning: --start: joint `elbow_roll` = 2.6 rad is outside its range [0, 2.5307] rad\n"
    );
}

#[test]
fn fk_takes_zero_and_mid() {
    let zero = json(&fk_panda(&["--q", "zero", "--json"]));
    assert_eq!(zero, json(&fk_panda(&["--q", "0,0,0,0,0,0,0", "--json"])));
    let mid = json(&fk_panda(&["--q", "mid", "--json"]));
    let model =
        Robot::from_file(robot("panda.urdf")).unwrap().chain("panda_link0", "panda_link8").unwrap().into_model();
    assert_eq!(mid["results"][0]["q"], json!(model.mid_configuration()));
    fails(&["fk", "builtin:paper-arm", "--tip", "hand_tip", "--q", "middle"], "`middle` is neither `mid`, `zero` nor");
}

#[test]
fn fk_text_is_rounded_and_its_json_exact() {
    let q = list(&radians(&PANDA_DEG));
    let text = stdout(&fk_panda(&["--q", &q]));
    let exact = json(&fk_panda(&["--q", &q, "--json"]));
    // The JSON keeps the rounding noise of y (about -7e-17 m); the text prints 0.
    let y = exact["results"][0]["position"][1].as_f64().unwrap();
    assert!(y != 0.0 && y.abs() < 1e-12, "{y}");
    assert!(!text.contains("e-"), "{text}");
    let position = text.lines().find_map(|l| l.strip_prefix("position (m):")).unwrap();
    let numbers: Vec<&str> = position.split_whitespace().collect();
    assert_eq!(numbers, ["0.306891", "0", "0.590282"], "{text}");
}

#[test]
fn reach_help_shows_the_real_defaults() {
    let help = stdout(&pmp(&["reach", "-h"]));
    assert!(!help.contains("see above"), "{help}");
    let d = ReachOptions::default();
    assert_eq!(d.integrator, Integrator::Settle, "the reach settles to its end posture");
    let g = d.gains;
    for want in [
        "[default: none, the settling integrator]".to_owned(),
        format!("[default: {}]", d.attempts),
        format!("[default: {}]", d.evaluation_budget.unwrap()),
        format!("[default: {},{},{},{},{},{}]", g.k1, g.k2, g.k3, g.k4, g.k_rom, g.gamma),
        format!("[default: {:e}]", d.position_tolerance),
        format!("[default: {:e}]", d.orientation_tolerance),
    ] {
        assert!(help.contains(&want), "no {want} in {help}");
    }
    assert!(help.contains("[default: 35]") && help.contains("[default: 300]"));
}

#[test]
fn the_integrator_tolerance_says_what_it_is_and_the_old_name_still_works() {
    let help = stdout(&pmp(&["reach", "-h"]));
    let line = help.lines().find(|l| l.contains("--integrator-tolerance <TOL>")).expect("the option is listed");
    assert!(line.contains("not how close the tip must come") && line.contains("--position-tolerance"), "{line}");
    assert!(!help.contains("--tolerance <"), "the old name is hidden: {help}");
    let run = |option: &str| json(&reach_panda(&["--random", "1", "--attempts", "1", option, "0.01", "--json"]));
    let (new, old) = (run("--integrator-tolerance"), run("--tolerance"));
    assert_eq!(new["results"][0]["q"], old["results"][0]["q"]);
    assert_ne!(
        new["results"][0]["evaluations"],
        json(&reach_panda(&["--random", "1", "--attempts", "1", "--json"]))["results"][0]["evaluations"]
    );
    // The reach's own tolerance: nothing is within 0 m of its target.
    let strict = json(&reach_panda(&["--random", "2", "--position-tolerance", "0", "--attempts", "1", "--json"]));
    assert_eq!(strict["success_rate"], json!(0.0), "{strict}");
    fails(
        &["reach", "builtin:paper-arm", "--tip", "hand_tip", "--random", "1", "--position-tolerance=-1"],
        "position_tolerance",
    );
}

#[test]
fn a_missing_one_of_several_options_names_them_all() {
    let out = fk_panda(&[]);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(err.contains("--q <") && err.contains("--q-deg <") && err.contains("--q-file <"), "{err}");
    let out = reach_panda(&[]);
    let err = stderr(&out);
    assert!(!out.status.success());
    assert!(err.contains("--targets <") && err.contains("--random <"), "{err}");
    fails(
        &["reach", "builtin:paper-arm", "--tip", "hand_tip", "--random", "1", "--targets", "t.json"],
        "cannot be used with",
    );
}

#[test]
fn inspect_json_has_the_tree_tips_dof_and_limits() {
    let got = json(&pmp(&["inspect", &robot("panda.urdf"), "--json"]));
    let mut keys: Vec<&str> = got.as_object().unwrap().keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        ["collision_shapes", "dof", "joints", "links", "name", "root", "source", "tips", "variables", "warnings"]
    );
    assert_eq!(got["source"], "urdf");
    assert_eq!(got["root"], "panda_link0");
    assert_eq!(got["dof"], 7);
    assert_eq!(got["tips"], json!(["panda_link8"]));
    assert_eq!(
        got["joints"][0],
        json!({"name": "panda_joint1", "type": "revolute", "parent": "panda_link0", "child": "panda_link1",
               "axis": [0.0, 0.0, 1.0], "limits": [-2.8973, 2.8973], "mimic": null})
    );
    assert_eq!(got["variables"][3], json!({"name": "panda_joint4", "type": "revolute", "limits": [-3.0718, -0.0698]}));
    let help = stdout(&pmp(&["inspect", "--help"]));
    for key in ["\"tips\"", "\"variables\"", "\"limits\"", "\"joints\""] {
        assert!(help.contains(key), "the help does not document {key}");
    }
    let builtin = json(&pmp(&["inspect", "builtin:paper-arm", "--json"]));
    assert_eq!(builtin["source"], "builtin");
    assert_eq!(builtin["tips"], json!(["hand_tip"]));
    assert_eq!(builtin["variables"].as_array().unwrap().len(), 7);
    fails(&["inspect", &robot("panda.urdf"), "--json", "--collision"], "cannot be used with");
}

#[test]
fn zero_counts_are_refused() {
    let panda = robot("panda.urdf");
    fails(&["reach", &panda, "--tip", "panda_link8", "--random", "0"], "--random 0: give at least 1 target");
    let dir = scratch("newcomer-empty");
    let empty = dir.join("targets.json");
    std::fs::write(&empty, "[]").unwrap();
    fails(
        &["reach", &panda, "--tip", "panda_link8", "--targets", empty.to_str().unwrap()],
        "the list of targets is empty",
    );
    fails(&["bench", "scaling", "--dof", "16,0"], "--dof 0: each size must be 1…10000 joints");
    fails(&["bench", "scaling", "--solve", "--targets", "0"], "--targets must be at least 1");
    fails(&["bench", "scaling", "--min-time-ms", "0"], "--min-time-ms must be at least 1");
    fails(&["intent-bench", "--trials", "0"], "--trials must be at least 1");
    let out = dir.join("net.safetensors").display().to_string();
    fails(&["learn", &panda, "--tip", "panda_link8", "--samples", "0", "--out", &out], "at least 2 samples");
    fails(
        &["learn", &panda, "--tip", "panda_link8", "--samples", "10", "--test-samples", "0", "--out", &out],
        "--test-samples 0",
    );
}

#[test]
fn bench_with_one_size_says_there_is_no_slope() {
    let text = stdout(&pmp(&["bench", "scaling", "--dof", "3", "--min-time-ms", "1"]));
    assert!(text.contains("no log-log slope: it needs at least two different sizes"), "{text}");
    assert!(!text.contains("NaN"), "{text}");
}

#[test]
fn counts_are_singular_or_plural() {
    let text = stdout(&reach_panda(&["--random", "1", "--threads", "1"]));
    assert!(text.contains(" for 1 target on 1 thread: "), "{text}");
    let text = stdout(&reach_panda(&["--random", "2", "--threads", "2"]));
    assert!(text.contains(" for 2 targets on 2 threads: "), "{text}");
    fails(&["fk", &robot("panda.urdf"), "--tip", "panda_link8", "--q", "0"], "has 1 value but the chain has 7 joints");
    fails(
        &["reach", &robot("panda.urdf"), "--tip", "panda_link8", "--random", "1", "--start", "0"],
        "--start has 1 value but",
    );
    fails(
        &["reach", &robot("panda.urdf"), "--tip", "panda_link8", "--random", "1", "--start-deg", "0,0"],
        "--start-deg has 2 values but the chain has 7 degrees of freedom",
    );
    fails(
        &["fk", &robot("paper_arm.urdf"), "--base", "hand", "--tip", "hand_tip", "--q", "0"],
        "has 1 value but the chain has 0 joints",
    );
}

#[test]
fn reach_json_gives_back_each_target() {
    let model =
        Robot::from_file(robot("panda.urdf")).unwrap().chain("panda_link0", "panda_link8").unwrap().into_model();
    let reacher = Reacher::new(model, "panda_link8", ReachOptions::default()).unwrap();
    let targets = reacher.random_targets(3, 9).unwrap();
    let got = json(&reach_panda(&["--random", "3", "--seed", "9", "--attempts", "1", "--json"]));
    for (result, target) in got["results"].as_array().unwrap().iter().zip(&targets) {
        let p = target.target_position();
        let m = target.target_rotation().unwrap();
        let m = m.matrix();
        let rotation: Vec<[f64; 3]> = (0..3).map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]]).collect();
        assert_eq!(result["target"], json!({"position": [p.x, p.y, p.z], "rotation": rotation}));
    }
    assert_eq!(got["results"].as_array().unwrap().len(), 3);
    // Position mode reaches positions only: no rotation given back.
    let got = json(&reach_panda(&["--random", "1", "--seed", "9", "--mode", "position", "--attempts", "1", "--json"]));
    let p = targets[0].target_position();
    assert_eq!(got["results"][0]["target"], json!({"position": [p.x, p.y, p.z]}));
}

#[test]
fn targets_file_rotation_errors_are_whole_and_indexed() {
    let dir = scratch("newcomer-rotation");
    let file = dir.join("targets.json");
    let good = r#"{"position": [0.4, 0, 0.5], "rotation": [[1, 0, 0], [0, -1, 0], [0, 0, -1]]}"#;
    let bad = r#"{"position": [0.4, 0, 0.5], "rotation": [[1, 0, 0], [0, 2, 0], [0, 0, 1]]}"#;
    std::fs::write(&file, format!("[{good}, {good}, {bad}]")).unwrap();
    let path = file.display().to_string();
    let out = reach_panda(&["--targets", &path]);
    assert!(!out.status.success());
    let err = stderr(&out);
    let want = format!("pmp: error: `{path}`: targets[2].rotation: not a rotation: max |RᵀR − I| = ");
    assert!(err.starts_with(&want), "{err}");
    assert!(err.trim_end().ends_with(')') && err.contains("exceeds 1e-6 ("), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
}

#[test]
fn wrong_names_suggest_the_closest() {
    // A built-in model's tip (a URDF's is pmp-urdf's message, tests/cli.rs).
    fails(
        &["fk", "builtin:paper-arm", "--tip", "hand_tp", "--q", "zero"],
        "unknown tip `hand_tp`; did you mean `hand_tip`?",
    );
    fails(
        &["reach", "builtin:paper-arm", "--tip", "hand_tp", "--random", "1"],
        "did you mean `hand_tip`? (known: `base`, ",
    );
    fails(
        &["fk", "builtin:paper-ram", "--tip", "hand_tip", "--q", "zero"],
        "unknown built-in robot `paper-ram`; did you mean `builtin:paper-arm`?",
    );
    fails(
        &["fk", "paper-arm", "--tip", "hand_tip", "--q", "zero"],
        "did you mean the built-in model `builtin:paper-arm`?",
    );
    fails(
        &["fk", &robot("panda.urdf"), "--base", "panda_lnk0", "--tip", "panda_link8", "--q", "zero"],
        "did you mean `panda_link0`?",
    );
}

#[test]
fn inspect_counts_one_link_as_one() {
    let dir = scratch("newcomer-one-link");
    let file = dir.join("r.urdf");
    std::fs::write(&file, r#"<robot name="r"><link name="a"><collision><geometry><sphere radius="0.1"/></geometry></collision></link></robot>"#).unwrap();
    let file = file.display().to_string();
    let text = stdout(&pmp(&["inspect", &file, "--collision"]));
    assert!(text.starts_with("robot `r`: 0 DoF, 1 link, 0 joints (0 fixed), root `a`"), "{text}");
    assert!(text.contains("\ncollision: 1 shape on 1 of 1 link ("), "{text}");
}

#[test]
fn slips_of_the_hand_get_clear_messages() {
    let panda = robot("panda.urdf");
    let missing = panda.trim_end_matches(".urdf");
    fails(&["inspect", missing], &format!("did you mean `{panda}`?"));
    let dir = scratch("newcomer-seed");
    let file = dir.join("targets.json");
    std::fs::write(&file, r#"[{"position": [0.4, 0, 0.5]}]"#).unwrap();
    let file = file.display().to_string();
    let args = ["reach", &panda, "--tip", "panda_link8", "--mode", "position", "--targets", &file];
    fails(&[&args[..], &["--seed", "2"]].concat(), "--seed is the seed of --random");
    assert!(pmp(&args).status.success());
    // Negative numbers reach the checks instead of being taken for options.
    fails(&["reach", &panda, "--tip", "panda_link8", "--random", "1", "--duration", "-1"], "`duration` = -1");
    fails(&["reach", &panda, "--tip", "panda_link8", "--random", "1", "--gains", "-1,1,1,1,1,1"], "`k1` = -1");
}

#[test]
fn a_large_q_file_counts_its_warnings_instead_of_listing_them() {
    let dir = scratch("newcomer-many");
    let file = dir.join("q.json");
    let bad = "[0, 0, 0, 0, 0, 1, 0]";
    std::fs::write(&file, format!("[{}]", [bad; 8].join(", "))).unwrap();
    let out = fk_panda(&["--q-file", file.to_str().unwrap(), "--json"]);
    assert_eq!(json(&out)["results"].as_array().unwrap().len(), 8);
    let err = stderr(&out);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 6, "{err}");
    assert!(lines[4].starts_with("pmp: warning: --q-file[4]: joint `panda_joint4` = 0 rad"), "{err}");
    assert_eq!(lines[5], "pmp: warning: --q-file: 3 configurations have values outside their limits too");
}

#[test]
fn a_built_in_model_prints_its_joints_as_a_urdf_tree_does() {
    let text = stdout(&pmp(&["inspect", "builtin:paper-arm"]));
    // The URDF's word for the kind and limits to 4 decimals, not `Revolute` and 17 digits.
    assert!(text.contains("  shoulder_yaw (revolute, limits [-1.5708, 1.5708])"), "{text}");
    assert!(!text.contains("Revolute") && !text.contains("1.5707963267948966"), "{text}");
}

#[test]
fn degree_lists_of_the_wrong_length_are_refused_not_cut() {
    // Seven degrees for the four joints up to panda_link4: the length check sees all seven.
    let path = robot("panda.urdf");
    fails(&["fk", &path, "--tip", "panda_link4", "--q-deg", "0,0,0,-90,0,0,0"], "7 values but the chain has 4 joints");
}
