//! `pmp run --trajectory FILE.{csv,json} [--trajectory-rate HZ]`: the gesture resampled for a
//! robot's controller, in the format its extension names; a bad rate or extension is refused
//! before the gesture runs.

#[allow(dead_code, reason = "each test binary uses a part of the helpers")]
mod common;

use std::path::{Path, PathBuf};

use common::{fails, pmp, scratch, stdout};
use serde_json::Value;

fn scenario(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios").join(name).display().to_string()
}

fn run(dir: &Path, file: &str, extra: &[&str]) -> PathBuf {
    let traj = dir.join(file);
    let out = dir.join("out");
    let mut args = vec!["run", "", "--out", out.to_str().unwrap(), "--trajectory", traj.to_str().unwrap()];
    let s = scenario("panda_reach.toml");
    args[1] = &s;
    args.extend_from_slice(extra);
    let text = stdout(&pmp(&args));
    assert!(text.contains(traj.to_str().unwrap()), "the summary names the trajectory file: {text}");
    traj
}

#[test]
fn json_is_a_joint_trajectory_per_body_at_the_default_rate() {
    let dir = scratch("traj-json");
    let text = std::fs::read_to_string(run(&dir, "panda.json", &[])).unwrap();
    let json: Value = serde_json::from_str(&text).unwrap();
    let msg = &json["panda"];
    assert_eq!(msg["joint_names"][0], "panda_joint1");
    let points = msg["points"].as_array().unwrap();
    // 1.5 s at 1 kHz: 1501 points, the last at 1.5 s.
    assert_eq!(points.len(), 1501);
    assert_eq!(points[1500]["time_from_start"], serde_json::json!({"sec": 1, "nanosec": 500_000_000}));
    // The first point is the record's first posture, at rest.
    let record = std::fs::read_to_string(dir.join("out/record.csv")).unwrap();
    let head: Vec<&str> = record.lines().next().unwrap().split(',').collect();
    let first: Vec<f64> = record.lines().nth(1).unwrap().split(',').map(|c| c.parse().unwrap()).collect();
    let q1 = head.iter().position(|h| *h == "panda.q1_rad").unwrap();
    for j in 0..7 {
        assert_eq!(points[0]["positions"][j].as_f64().unwrap(), first[q1 + j]);
        assert_eq!(points[0]["velocities"][j].as_f64().unwrap(), 0.0);
    }
}

#[test]
fn csv_at_a_chosen_rate() {
    let dir = scratch("traj-csv");
    let text = std::fs::read_to_string(run(&dir, "panda.CSV", &["--trajectory-rate", "200"])).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(head.len(), 22);
    assert_eq!(head[0], "t_s");
    assert_eq!(head[1], "panda.panda_joint1_q_rad");
    assert_eq!(head[14], "panda.panda_joint7_qd_rad/s");
    let t: Vec<f64> = lines.map(|l| l.split(',').next().unwrap().parse().unwrap()).collect();
    assert_eq!(t.len(), 301);
    assert!((t[1] - 0.005).abs() < 1e-15);
    assert_eq!(*t.last().unwrap(), 1.5);
}

#[test]
fn bad_rates_and_extensions_are_refused_before_running() {
    let dir = scratch("traj-bad");
    let s = scenario("panda_reach.toml");
    let out = dir.join("out");
    let out = out.to_str().unwrap();
    let json = dir.join("t.json");
    for rate in ["0", "-5", "nan", "inf"] {
        fails(
            &["run", &s, "--out", out, "--trajectory", json.to_str().unwrap(), "--trajectory-rate", rate],
            "--trajectory-rate: trajectory rate",
        );
    }
    fails(&["run", &s, "--out", out, "--trajectory", dir.join("t.txt").to_str().unwrap()], "must end in .csv or .json");
    fails(&["run", &s, "--out", out, "--trajectory-rate", "100"], "--trajectory");
    // Refused before the gesture ran: nothing written.
    assert!(!Path::new(out).exists());
}
