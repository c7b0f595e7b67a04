//! The `pmp` binary end to end: output equal to the library to the last digit, clear errors.

#[allow(dead_code, reason = "each test binary uses a part of the helpers")]
mod common;

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
use std::path::PathBuf;

use common::{fails, pmp, robot, stdout};
use pmp_chain::{Data, Model};
use pmp_urdf::Robot;
use serde_json::{Value, json};

/// What the library gives for one configuration of `model` (base = world), in the JSON layout.
fn library(model: &Model, tip: &str, columns: &[usize], q_chain: &[f64]) -> Value {
    let mut q = vec![0.0; model.dof()];
    for (&c, &v) in columns.iter().zip(q_chain) {
        q[c] = v;
    }
    let mut data = Data::new(model);
    data.update(model, &q).unwrap();
    let frame = model.frame_id(tip).unwrap();
    let pose = data.frame_pose(frame);
    let p = pose.translation.vector;
    let r = pose.rotation.matrix();
    let j = data.jacobian(model, frame, &p.into());
    json!({
        "q": q_chain,
        "position": [p.x, p.y, p.z],
        "rotation": (0..3).map(|i| vec![r[(i, 0)], r[(i, 1)], r[(i, 2)]]).collect::<Vec<_>>(),
        "jacobian": (0..6).map(|row| columns.iter().map(|&c| j[(row, c)]).collect::<Vec<_>>()).collect::<Vec<_>>(),
    })
}

#[test]
fn fk_json_of_a_urdf_chain_is_the_library_result_to_the_last_digit() {
    // Awkward decimals (no short binary form) and a value at a limit.
    let configurations = [
        vec![0.1, -FRAC_PI_4, 0.3, -3.0 * FRAC_PI_4, 0.123456789012345, FRAC_PI_2, FRAC_PI_4],
        vec![2.8973, 1.7628, -2.8973, -0.0698, 1e-9, 3.7525, -1.0 / 3.0],
    ];
    let file = std::env::temp_dir().join(format!("pmp-cli-test-{}.json", std::process::id()));
    std::fs::write(&file, serde_json::to_string(&configurations).unwrap()).unwrap();
    let path = robot("panda.urdf");
    let out = pmp(&[
        "fk",
        &path,
        "--base",
        "panda_link0",
        "--tip",
        "panda_link8",
        "--q-file",
        file.to_str().unwrap(),
        "--json",
    ]);
    std::fs::remove_file(&file).ok();
    // serde_json with float_roundtrip parses the printed decimals exactly: equal Values mean
    // equal f64s.
    let got: Value = serde_json::from_str(&stdout(&out)).unwrap();
    let chain = Robot::from_file(&path).unwrap().chain("panda_link0", "panda_link8").unwrap();
    let model = chain.model();
    let columns: Vec<usize> = (0..model.dof()).collect();
    let names: Vec<&str> = model.variables().iter().map(|v| v.name.as_str()).collect();
    let results: Vec<Value> = configurations.iter().map(|q| library(model, "panda_link8", &columns, q)).collect();
    assert_eq!(got, json!({ "joints": names, "results": results, "warnings": [] }));
    assert_eq!(got["joints"][0], "panda_joint1");
}

#[test]
fn fk_text_of_a_builtin_arm_is_the_library_result_rounded_to_6_decimals() {
    let q = [0.1, 0.2, 0.3, 1.0, -0.4, 0.1, 0.2];
    let arg = q.map(|v| v.to_string()).join(",");
    let text = stdout(&pmp(&["fk", "builtin:paper-arm", "--tip", "hand_tip", "--q", &arg]));
    let model = Model::paper_arm();
    let columns: Vec<usize> = (0..7).collect();
    let want = library(&model, "hand_tip", &columns, &q);
    // Every number of the text output, in order, parsed exactly by str::parse.
    let numbers: Vec<f64> = text
        .lines()
        .filter(|l| !l.starts_with("joints") && !l.ends_with(':') && !l.starts_with("jacobian"))
        .flat_map(|l| l.split_whitespace().filter_map(|t| t.parse::<f64>().ok()).collect::<Vec<_>>())
        .collect();
    let flat: Vec<f64> = ["q", "position", "rotation", "jacobian"]
        .iter()
        .flat_map(|k| {
            let v = &want[k];
            let rows: Vec<&Value> = if v[0].is_array() { v.as_array().unwrap().iter().collect() } else { vec![v] };
            rows.into_iter().flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap())).collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(numbers.len(), 7 + 3 + 9 + 42);
    for (got, want) in numbers.iter().zip(&flat) {
        assert!((got - want).abs() <= 5e-7, "{got} is not {want} rounded to 6 decimals");
    }
    // Fixed decimals, no exponents: `0` for what rounds to zero, else 6 decimals.
    let tokens: Vec<&str> =
        text.lines().skip(1).flat_map(str::split_whitespace).filter(|t| t.parse::<f64>().is_ok()).collect();
    assert!(tokens.iter().all(|t| *t == "0" || t.split_once('.').is_some_and(|(_, d)| d.len() == 6)), "{text}");
    assert!(text.starts_with("joints: shoulder_yaw shoulder_pitch"));
}

#[test]
fn fk_of_a_partial_chain_lists_only_its_joints() {
    // Base → forearm moves with the four shoulder and elbow joints only.
    let out = stdout(&pmp(&["fk", &robot("paper_arm.urdf"), "--tip", "forearm", "--q", "0,0,0,0", "--json"]));
    let got: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(got["joints"], json!(["shoulder_yaw", "shoulder_pitch", "shoulder_roll", "elbow_roll"]));
    assert_eq!(got["results"][0]["position"], json!([0.0, 0.0, 0.5]));
    // The left builtin arm is accepted too.
    let left = stdout(&pmp(&["fk", "builtin:paper-arm-left", "--tip", "forearm", "--q=-0.5,0,0,0", "--json"]));
    let left: Value = serde_json::from_str(&left).unwrap();
    assert_eq!(left["joints"].as_array().unwrap().len(), 4);
}

#[test]
fn inspect_prints_tree_tips_and_dof() {
    let text = stdout(&pmp(&["inspect", &robot("humanoid.urdf")]));
    assert!(text.contains("17 DoF"), "{text}");
    assert!(
        text.contains("tips: right_hand_tip, left_hand_tip") || text.contains("tips: left_hand_tip, right_hand_tip")
    );
    assert!(text.contains(
        "torso_pitch (revolute, axis [-1, 0, 0], limits [-0.3490658503988659, 1.0471975511965976]) → torso_pitch_link"
    ));
    assert!(text.contains("    right_shoulder_mount (fixed) → right_arm_base"), "{text}");
    let builtin = stdout(&pmp(&["inspect", "builtin:paper-arm"]));
    assert!(builtin.contains("7 DoF") && builtin.contains("hand_tip"));
}

#[test]
fn errors_are_messages_not_panics() {
    let panda = robot("panda.urdf");
    fails(&["fk", "/nonexistent.urdf", "--tip", "x", "--q", "0"], "cannot read");
    fails(&["fk", "builtin:nope", "--tip", "x", "--q", "0"], "unknown built-in");
    fails(&["fk", &panda, "--tip", "panda_link8", "--q", "0,1,oops"], "`oops` is not a finite number");
    fails(&["fk", &panda, "--tip", "panda_link8", "--q", "0,nan,0,0,0,0,0"], "`nan`");
    fails(&["fk", &panda, "--tip", "panda_link8", "--q", "0,1"], "has 2 values but the chain has 7 joints");
    // A chain rooted below its tip runs the joints between them in reverse: link8 → link2 climbs
    // joints 7 to 3.
    fails(&["fk", &panda, "--base", "panda_link8", "--tip", "panda_link2", "--q", "0"], "the chain has 5 joints");
    fails(&["fk", &panda, "--tip", "ghost", "--q", "0"], "no link named `ghost`");
    fails(&["fk", "builtin:paper-arm", "--base", "forearm", "--tip", "hand_tip", "--q", "0"], "built-in model");
    fails(&["fk", &panda, "--tip", "panda_link8", "--q-file", "/nonexistent.json"], "cannot read");
    let bad = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../pmp-urdf/tests/malformed/garbled_vector.urdf");
    fails(&["inspect", bad.to_str().unwrap()], "1 oops 2 3");
    fails(&["fk", &panda, "--tip", "panda_link8"], "--q");
}

#[test]
fn load_warnings_are_printed_and_carried_in_json() {
    let fixture = |name: &str| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../pmp-urdf/tests/accepted").join(name).display().to_string()
    };
    let talos_like = fixture("mimic_on_fixed.urdf");
    let text = stdout(&pmp(&["inspect", &talos_like]));
    assert!(text.contains("warnings (1):\n  joint `pad_joint` <mimic>, line 15: "), "{text}");
    let out = stdout(&pmp(&["fk", &talos_like, "--tip", "pad", "--q", "0.5", "--json"]));
    let got: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(got["warnings"][0]["element"], json!("joint `pad_joint` <mimic>"));
    assert_eq!(got["warnings"][0]["line"], json!(15));
    assert!(got["warnings"][0]["message"].as_str().unwrap().contains("ignored"));
    // In text mode they go to stderr, so that stdout stays the result.
    let out = pmp(&["fk", &talos_like, "--tip", "pad", "--q", "0.5"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("pmp: warning: "), "{out:?}");
    assert!(!stdout(&out).contains("warning"));
    let out = stdout(&pmp(&["reach", &talos_like, "--tip", "pad", "--random", "2", "--mode", "position", "--json"]));
    let got: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(got["warnings"].as_array().unwrap().len(), 1);
    // A chain through a mimic whose master is missing is refused, naming both joints.
    let alex_like = fixture("missing_mimic_master.urdf");
    fails(&["fk", &alex_like, "--tip", "index", "--q", "0.1"], "`index_q1` does not exist");
    assert!(stdout(&pmp(&["fk", &alex_like, "--tip", "head", "--q", "0.1"])).contains("position"));
}

#[test]
fn inspect_collision_lists_every_links_shapes() {
    let text = stdout(&pmp(&["inspect", &robot("humanoid.urdf"), "--collision"]));
    let listing = text.split("\ncollision: ").nth(1).expect("a collision section");
    // The humanoid's forearm is a 0.5 m cylinder of radius 4 cm; its bounding capsule keeps
    // that length and radius up to the 32-gon rim factor 1/cos(π/32) = 1.0048.
    assert!(
        listing.contains(
            "  right_forearm\n    cylinder r 0.04 l 0.5 at [0, 0, 0.25]\n    bounding capsule: r 0.0402 l 0.5000\n"
        ),
        "{listing}"
    );
    assert!(listing.contains("  right_hand_tip: no shape\n"), "{listing}");
    // A mesh that cannot be found is an error here, naming the link, and never for kinematics.
    let dir = common::scratch("missing-mesh");
    let file = dir.join("r.urdf");
    std::fs::write(&file, r#"<robot name="r"><link name="a"><collision><geometry><mesh filename="meshes/gone.stl"/></geometry></collision></link></robot>"#).unwrap();
    let file = file.display().to_string();
    assert!(stdout(&pmp(&["inspect", &file])).contains("collision shapes: 1"));
    fails(&["inspect", &file, "--collision"], "link `a`: mesh `meshes/gone.stl` not found");
    fails(&["inspect", "builtin:paper-arm", "--collision"], "no collision geometry");
}
