//! `pmp learn` (babble, train, test, save a network) and scenario tasks on a learned model
//! (`network = "FILE"`): the file loads back, the JSON is what the help says, bad options and bad
//! model files get messages, and scenarios/fig6_learned.toml reaches on the network and, within
//! the network's own error, on the true arm.

#[allow(dead_code, reason = "each test binary uses a part of the helpers")]
mod common;

use std::path::{Path, PathBuf};

use common::{fails, pmp, robot, scratch, stdout};
use nalgebra::Vector3;
use pmp_chain::{Data, Model};
use pmp_neural::Network;
use serde_json::Value;

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

/// Trains a tiny network with `pmp learn` (a second or so) and returns its path.
fn tiny(dir: &Path, name: &str, args: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let mut all = vec!["learn"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--samples", "200", "--hidden", "4", "--seconds", "1", "--test-samples", "10"]);
    all.extend_from_slice(&["--out", out.to_str().unwrap()]);
    stdout(&pmp(&all));
    out
}

#[test]
fn learn_writes_a_loadable_network_and_one_json_object() {
    let dir = scratch("learn-json");
    let file = dir.join("hand.safetensors");
    let out = stdout(&pmp(&[
        "learn",
        "builtin:paper-arm",
        "--tip",
        "hand_tip",
        "--samples",
        "500",
        "--hidden",
        "8",
        "--seconds",
        "5",
        "--test-samples",
        "500",
        "--json",
        "--out",
        file.to_str().unwrap(),
    ]));
    // Exactly one JSON object, with exactly the documented keys.
    let json: Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("not one JSON object ({e}): {out}"));
    let object = json.as_object().unwrap();
    let mut keys: Vec<&str> = object.keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(keys, ["architecture", "max_test_error_m", "samples", "seconds", "test_rms_m", "train_rms_m"]);
    assert_eq!(json["samples"], 500);
    for key in ["train_rms_m", "test_rms_m", "max_test_error_m", "seconds"] {
        let v = json[key].as_f64().unwrap_or_else(|| panic!("{key}: {json}"));
        assert!(v.is_finite() && v >= 0.0, "{key} = {v}");
    }
    let (rms, max) = (json["test_rms_m"].as_f64().unwrap(), json["max_test_error_m"].as_f64().unwrap());
    assert!(rms > 0.0 && max >= rms, "test RMS {rms}, max {max}");
    let architecture = json["architecture"].as_str().unwrap();
    assert!(architecture.starts_with("7-8-3 "), "{architecture}");

    // The file loads, is the network the JSON describes, and keeps the test numbers.
    let network = Network::load(&file).unwrap();
    assert_eq!(network.architecture().describe(), architecture);
    assert_eq!(network.inputs(), 7);
    assert_eq!(network.frame(), "hand_tip");
    let report = network.report().unwrap();
    assert_eq!(report.samples, 500);
    assert_eq!(report.train_rms, json["train_rms_m"].as_f64().unwrap());
    assert_eq!(report.test_rms, Some(rms));
    assert_eq!(report.max_test_error, Some(max));
    assert_eq!(report.test_samples, Some(500));
}

#[test]
fn learn_prints_a_summary_and_clips_ranges_to_the_limits() {
    let dir = scratch("learn-text");
    let file = dir.join("rotation.safetensors");
    // Joint 1 asks for −100…10° but its limit is −90°: clipped, with a warning on stderr.
    let o = pmp(&[
        "learn",
        "builtin:paper-arm",
        "--tip",
        "hand_tip",
        "--output",
        "rotation",
        "--samples",
        "300",
        "--hidden",
        "6,6",
        "--noise",
        "0.001",
        "--seconds",
        "1",
        "--test-samples",
        "50",
        "--ranges-deg",
        "-100:10,0:20,0:30,30:70,-5:5,-5:5,0:15",
        "--out",
        file.to_str().unwrap(),
    ]);
    let text = stdout(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("shoulder_yaw") && err.contains("clipped"), "{err}");
    for needle in ["babbled 300 samples", "-90.0:10.0", "7-6-6-9", "validation RMS", "test RMS", "full joint limits"] {
        assert!(text.contains(needle), "`{needle}` not in: {text}");
    }
    let network = Network::load(&file).unwrap();
    assert_eq!(network.outputs(), 9);
    assert_eq!(network.report().unwrap().noise, Some(0.001));
}

#[test]
fn learn_rejects_bad_options_with_messages() {
    let dir = scratch("learn-bad");
    let out = dir.join("x.safetensors");
    let out = out.to_str().unwrap();
    let base = ["learn", "builtin:paper-arm", "--tip", "hand_tip", "--out", out, "--seconds", "1"];
    let with = |extra: &[&'static str]| {
        let mut args = base.to_vec();
        args.extend_from_slice(extra);
        args
    };
    fails(&with(&["--samples", "0"]), "--samples 0");
    fails(&with(&["--samples", "1"]), "at least 2");
    fails(&with(&["--samples", "100", "--hidden", "0"]), "--hidden: `0`");
    fails(&with(&["--samples", "100", "--hidden", "8,x"]), "--hidden: `x`");
    fails(&with(&["--samples", "100", "--noise", "-0.1"]), "--noise -0.1");
    fails(&with(&["--samples", "100", "--test-samples", "0"]), "--test-samples");
    let nowhere = ["learn", "builtin:paper-arm", "--tip", "hand_tip", "--samples", "100", "--out", "/nonexistent/x"];
    fails(&nowhere, "`/nonexistent` does not exist");
    fails(&with(&["--samples", "100", "--ranges-deg", "0:10"]), "1 pair but the chain has 7 degrees of freedom");
    fails(&with(&["--samples", "100", "--ranges-deg", "10:0,0:1,0:1,0:1,0:1,0:1,0:1"]), "lo > hi");
    fails(&with(&["--samples", "100", "--ranges-deg", "0:1,0:1,0:1,-30:-10,0:1,0:1,0:1"]), "outside its limits");
    fails(&with(&["--samples", "100", "--ranges-deg", "0:1,0:1,0:1,0:1,0:1,0:1,a:1"]), "`a` is not a finite number");
    let unknown = ["learn", "builtin:paper-arm", "--tip", "hand_top", "--samples", "100", "--out", out];
    fails(&unknown, "unknown tip `hand_top`");
    let urdf = robot("paper_arm.urdf");
    fails(&["learn", &urdf, "--tip", "hand_top", "--samples", "100", "--out", out], "hand_top");
    assert!(!Path::new(out).exists(), "nothing is written on failure");
}

/// The paper arm's true hand at `q`.
fn true_hand(q: &[f64]) -> Vector3<f64> {
    let model = Model::paper_arm();
    let mut data = Data::new(&model);
    data.update(&model, q).unwrap();
    data.frame_pose(model.frame_id("hand_tip").unwrap()).translation.vector
}

fn column(header: &[&str], name: &str) -> usize {
    header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("{name} in {header:?}"))
}

#[test]
fn fig6_learned_reaches_on_the_network_and_on_the_true_arm() {
    let out = scratch("fig6-learned");
    let file = scenarios_dir().join("fig6_learned.toml");
    let o = pmp(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: Value = serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["reached"], true, "{report:#}");
    assert_eq!(report["within_limits"], true, "{report:#}");
    let task = &report["tasks"][0];
    // The error as the network sees it: the terminal gate drives the field's own task value
    // (the network's x(q)) onto the goal by the deadline, whichever model the field pulls on, so
    // the bound is the one the analytic fig6 meets (scenarios.rs: 1e-6 m; both leave ~1e-11 m).
    let seen = task["error"].as_f64().unwrap();
    assert!(seen <= 1e-6, "network-view error {seen} m");

    // The true hand: |FK(q) − goal| ≤ |net(q) − goal| + |FK(q) − net(q)|. The second term is the
    // network's model error at the final posture, which lies inside the babbling region (checked
    // below); its recorded measure there is the validation RMS (held-out babbling samples: the
    // test RMS is over the full joint limits, where a regional network extrapolates wildly). One
    // posture may sit above the RMS: at 20 000 postures uniform in the region, 1 % of the errors
    // exceed 3× it and 0.4 % 4× (the box's corners, far from the gesture's path; this one's is
    // ~0.6×), so 4× the RMS (~5.5 mm) is the bound.
    let network = Network::load(scenarios_dir().join("models/paper_arm_hand.safetensors")).unwrap();
    let validation = network.report().unwrap().validation_rms;
    assert!(validation > 0.0 && validation < 5e-3, "validation RMS {validation} m: regenerate the model?");
    let q: Vec<f64> = report["bodies"][0]["q_rad"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let (offset, scale) = (&network.scaling().0.offset, &network.scaling().0.scale);
    for (i, qi) in q.iter().enumerate() {
        let (lo, hi) = (offset[i] - scale[i], offset[i] + scale[i]);
        assert!((lo..=hi).contains(qi), "q[{i}] = {qi} outside the babbling range [{lo}, {hi}]");
    }
    let goal = Vector3::from_iterator(task["goal"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()));
    let true_error = (true_hand(&q) - goal).norm();
    let bound = seen + 4.0 * validation;
    assert!(true_error <= bound, "true hand {true_error} m from the goal, bound {bound} m");

    // The speed profile (the network's J q̇) stays bell-shaped: one peak near mid-gesture, at
    // the analytic Fig. 6's 2.23 m/s within 5 %.
    let csv = std::fs::read_to_string(out.join("record.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let (t, v) = (column(&header, "t_s"), column(&header, "right.hand.speed_m/s"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    let speeds: Vec<f64> = rows.iter().map(|r| r[v]).collect();
    let peak = speeds.iter().copied().enumerate().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
    assert!((peak.1 - 2.23).abs() < 0.05 * 2.23, "peak speed {} m/s", peak.1);
    assert!((0.4..0.6).contains(&rows[peak.0][t]), "peak at t = {}", rows[peak.0][t]);
    assert!(speeds[..=peak.0].windows(2).all(|w| w[1] >= w[0] - 1e-9), "the speed rises to its peak");
    assert!(speeds[peak.0..].windows(2).all(|w| w[1] <= w[0] + 1e-9), "…and falls after it");
}

const ARM: &str = "robot = \"builtin:paper-arm\"\nq0_deg = [0, 0, 0, 30, 0, 0, 0]";

/// Writes a scenario (body `right` = `body`) next to `dir`'s files and runs it; returns stderr
/// (the run must fail).
fn broken(dir: &Path, name: &str, body: &str, task: &str) -> String {
    let text = format!(
        "[[bodies]]\nname = \"right\"\n{body}\n\
         [[gates]]\nname = \"reach\"\nduration = 1.0\n\
         [[tasks]]\nbody = \"right\"\ngate = \"reach\"\n{task}\n"
    );
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    let o = pmp(&["run", file.to_str().unwrap(), "--out", dir.join(format!("{name}-out")).to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "{name} should fail");
    assert!(err.starts_with("pmp: error: ") && !err.contains("panicked"), "{name}: {err}");
    assert!(err.contains(&format!("{name}.toml")), "{name}: the message names the file: {err}");
    err
}

#[test]
fn scenarios_with_bad_models_name_the_problem() {
    let dir = scratch("learn-bad-models");
    // Networks for the wrong body (4 DoF: the URDF arm cut at the forearm; 7 DoF of the Panda),
    // the wrong output (a rotation) and the right one (for the frame and translation cases).
    tiny(&dir, "forearm.safetensors", &[&robot("paper_arm.urdf"), "--tip", "forearm"]);
    tiny(&dir, "rotation.safetensors", &["builtin:paper-arm", "--tip", "hand_tip", "--output", "rotation"]);
    tiny(&dir, "hand.safetensors", &["builtin:paper-arm", "--tip", "hand_tip"]);
    tiny(&dir, "panda.safetensors", &[&robot("panda.urdf"), "--tip", "panda_link8"]);
    std::fs::write(dir.join("garbage.safetensors"), b"not a network").unwrap();

    let position = |model: &str| format!("kind = \"position\"\nnetwork = \"{model}\"\ngoal = [0.3, -0.5, 0.6]");
    let urdf = format!("robot = \"{}\"\ntip = \"hand_tip\"", robot("paper_arm.urdf"));
    let cases: [(&str, &str, String, &[&str]); 10] = [
        ("missing", ARM, position("no_such.safetensors"), &["tasks[0].network", "no_such.safetensors"]),
        (
            "garbage",
            ARM,
            position("garbage.safetensors"),
            &["tasks[0].network", "garbage.safetensors", "not a safetensors"],
        ),
        ("other_dof", ARM, position("forearm.safetensors"), &["tasks[0].network", "4 inputs", "7 degrees of freedom"]),
        (
            "other_output",
            ARM,
            position("rotation.safetensors"),
            &["tasks[0].network", "predicts a rotation", "--output position"],
        ),
        (
            "other_frame",
            ARM,
            position("hand.safetensors") + "\nframe = \"forearm\"",
            &["tasks[0].frame", "`forearm`", "hand_tip"],
        ),
        (
            "pose_on_position",
            ARM,
            "kind = \"pose\"\nnetwork = \"hand.safetensors\"\naxis = [0, 0, 1]\nangle_deg = 10".to_owned(),
            &["tasks[0].network", "predicts a position", "a `pose` task needs a rotation"],
        ),
        (
            "translated",
            "robot = \"builtin:paper-arm\"\ntranslation = [0.2, 0, 0]",
            position("hand.safetensors"),
            &["tasks[0].network", "translation", "place the body at the origin"],
        ),
        // A collision task's `geometry` is `shapes` or `capsules`.
        (
            "collision_geometry",
            &urdf,
            "kind = \"self_collision\"\ngeometry = \"capsule\"".to_owned(),
            &["tasks[0] (a `self_collision` task)", "unknown variant `capsule`", "`shapes` or `capsules`"],
        ),
        // The old key `model` names its replacement.
        (
            "old_model_key",
            ARM,
            position("hand.safetensors").replace("network", "model"),
            &["tasks[0] (a `position` task)", "`model` is renamed", "network = \"hand.safetensors\""],
        ),
        // 7 inputs, but another robot's joints.
        ("other_joints", ARM, position("panda.safetensors"), &["tasks[0].network", "panda_joint1", "shoulder_yaw"]),
    ];
    for (name, body, task, needles) in &cases {
        let err = broken(&dir, name, body, task);
        for needle in *needles {
            assert!(err.contains(needle), "{name}: `{needle}` not in: {err}");
        }
    }
}

#[test]
fn learned_tasks_take_every_goal_form_and_share_a_file() {
    // goal_posture_deg and a pose task on a rotation network, two tasks on one file: the
    // scenario builds and runs (the tiny networks are imprecise, so only running is checked).
    let dir = scratch("learn-forms");
    tiny(&dir, "hand.safetensors", &["builtin:paper-arm", "--tip", "hand_tip"]);
    tiny(&dir, "rotation.safetensors", &["builtin:paper-arm", "--tip", "hand_tip", "--output", "rotation"]);
    let text = "duration = 1.0\n\
        [[bodies]]\nname = \"right\"\nrobot = \"builtin:paper-arm\"\nq0_deg = [0, 0, 0, 30, 0, 0, 0]\n\
        [[gates]]\nname = \"reach\"\nduration = 1.0\n\
        [[tasks]]\nname = \"a\"\nbody = \"right\"\ngate = \"reach\"\nkind = \"position\"\nnetwork = \"hand.safetensors\"\n\
        goal_posture_deg = [10, 10, 20, 60, 0, 0, 10]\n\
        [[tasks]]\nname = \"b\"\nbody = \"right\"\ngate = \"reach\"\nkind = \"position\"\nnetwork = \"hand.safetensors\"\n\
        goal_offset = [0, 0, 0]\nk2 = 1.0\n\
        [[tasks]]\nname = \"c\"\nbody = \"right\"\ngate = \"reach\"\nkind = \"pose\"\nnetwork = \"rotation.safetensors\"\n\
        frame = \"hand_tip\"\ngoal_posture_deg = [10, 10, 20, 60, 0, 0, 10]\n";
    let file = dir.join("forms.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let o = pmp(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: Value = serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let kinds: Vec<&str> = report["tasks"].as_array().unwrap().iter().map(|t| t["kind"].as_str().unwrap()).collect();
    assert_eq!(kinds, ["position", "position", "pose"]);
}
