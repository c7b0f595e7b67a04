//! The collision scenarios of `scenarios/`: with their collision tasks (obstacles,
//! self_collision, body_collision) they reach their goals and no body's shapes ever penetrate;
//! the same files without those tasks (obstacles kept, clearance still measured) collide, so
//! each scenario shows its collision field at work rather than a gesture that was free anyway.
//!
//! The bound is the physical one, 0 m, on both sides: `min_clearance_m` is the signed distance
//! between the true collision shapes (negative: they penetrate), the smallest over every recorded
//! sample, and `penetrations` counts the samples below 0. With the barrier the scenarios keep
//! 2–4 cm from what they avoid; without it they go 1–8 cm deep. Run with `--nocapture` to see
//! the numbers.

#[allow(dead_code, reason = "each test binary uses a part of the helpers")]
mod common;

use std::path::{Path, PathBuf};

use common::{pmp, scratch};
use serde_json::Value;

/// The task kinds that keep shapes apart: dropped for the "without" variant.
const COLLISION_KINDS: [&str; 3] = ["obstacles", "self_collision", "body_collision"];

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

/// One body's clearance over a gesture, from `report.json`.
#[derive(Debug)]
struct Clearance {
    body: String,
    min: f64,
    penetrations: u64,
    /// `link <-> other (kind) at t`, for messages.
    at: String,
}

/// Runs `scenario` into `out`; returns `report.json` (the run must succeed: the exit status is
/// 0 whenever the gesture ran, reached or not).
fn run(scenario: &Path, out: &Path) -> Value {
    let o = pmp(&["run", scenario.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}: {}", scenario.display(), String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("report.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// The bodies whose clearance was measured (those with collision shapes).
fn clearances(report: &Value) -> Vec<Clearance> {
    report["bodies"]
        .as_array()
        .expect("report.json has bodies")
        .iter()
        .filter(|b| b["min_clearance_m"].is_number())
        .map(|b| Clearance {
            body: b["name"].as_str().unwrap().to_owned(),
            min: b["min_clearance_m"].as_f64().unwrap(),
            penetrations: b["penetrations"].as_u64().expect("penetrations is a count"),
            at: format!(
                "{} <-> {} ({}) at t = {} s",
                b["link"].as_str().unwrap_or("?"),
                b["other"].as_str().unwrap_or("?"),
                b["kind"].as_str().unwrap_or("?"),
                b["t_s"]
            ),
        })
        .collect()
}

/// The scenario `src` without its collision tasks, written into `dir`, robot and mesh paths
/// made absolute (they are relative to the scenario file). Obstacles are measured whenever there
/// are any; a body's own links and the pairs of bodies only with a self- or body-collision task,
/// so when such a task is dropped the variant sets `measure_clearance = true` to keep measuring
/// what the task watched.
fn without_collision_tasks(src: &Path, dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(src).unwrap();
    let mut table: toml::Table = text.parse().unwrap_or_else(|e| panic!("{}: {e}", src.display()));
    let base = src.parent().unwrap();
    let absolute = |v: &mut toml::Value| {
        if let Some(p) = v.as_str().filter(|p| !p.starts_with("builtin:")) {
            *v = toml::Value::String(base.join(p).display().to_string());
        }
    };
    let tasks = table.get_mut("tasks").and_then(toml::Value::as_array_mut).expect("the scenario has tasks");
    let kind = |t: &toml::Value| t.get("kind").and_then(toml::Value::as_str).unwrap_or("").to_owned();
    let dropped: Vec<String> = tasks.iter().map(kind).filter(|k| COLLISION_KINDS.contains(&k.as_str())).collect();
    assert!(!dropped.is_empty(), "{}: no collision task to leave out", src.display());
    tasks.retain(|t| !COLLISION_KINDS.contains(&kind(t).as_str()));
    for (key, field) in [("bodies", "robot"), ("obstacles", "file")] {
        for item in table.get_mut(key).and_then(toml::Value::as_array_mut).into_iter().flatten() {
            if let Some(v) = item.get_mut(field) {
                absolute(v);
            }
        }
    }
    if dropped.iter().any(|k| k != "obstacles") {
        table.insert("measure_clearance".into(), toml::Value::Boolean(true));
    }
    let path = dir.join(format!("{}_without.toml", src.file_stem().unwrap().to_string_lossy()));
    std::fs::write(&path, toml::to_string(&table).unwrap()).unwrap();
    path
}

fn print(name: &str, label: &str, report: &Value, clearance: &[Clearance]) {
    for c in clearance {
        println!(
            "{name} {label}: reached {}, {} min clearance {:+.4} m ({}), {} penetrating samples",
            report["reached"], c.body, c.min, c.at, c.penetrations
        );
    }
}

/// Runs `scenarios/NAME.toml` with and without its collision tasks.
fn check(name: &str) {
    let src = scenarios_dir().join(format!("{name}.toml"));
    let root = scratch(&format!("collision-{name}"));

    // With the collision tasks: on time at the goals, and every measured body stays clear.
    // `> 0` is the physical bound (touching is 0, penetrating below); the barrier grows without
    // bound as the clearance falls, so a run that holds it keeps a margin of centimetres, but
    // the test asks only for what the field promises: no contact, at no sample.
    let report = run(&src, &root.join("with"));
    let with = clearances(&report);
    print(name, "with   ", &report, &with);
    assert_eq!(report["reached"], true, "{name}: the goals are reachable round the obstacle: {report:#}");
    assert!(!with.is_empty(), "{name}: no body's clearance was measured: {report:#}");
    for c in &with {
        assert!(c.min > 0.0, "{name}: {} penetrates with the collision field: {:+.4} m, {}", c.body, c.min, c.at);
        assert_eq!(c.penetrations, 0, "{name}: {} has penetrating samples", c.body);
    }

    // Without them: something collides, i.e. the scenario really puts a collision in the way.
    // `< 0` again is the physical bound: a negative signed distance is an actual penetration,
    // not merely a near miss.
    let variant = without_collision_tasks(&src, &root);
    let report = run(&variant, &root.join("without"));
    let without = clearances(&report);
    print(name, "without", &report, &without);
    assert!(!without.is_empty(), "{name}: no clearance measured without the collision tasks: {report:#}");
    let worst = without.iter().min_by(|a, b| a.min.total_cmp(&b.min)).unwrap();
    assert!(worst.min < 0.0, "{name}: nothing collides without the collision tasks: {without:?}");
    assert!(worst.penetrations > 0, "{name}: {worst:?}");
}

#[test]
fn panda_reaches_round_a_pole() {
    check("reach_around_pole");
}

#[test]
fn paper_arm_reaches_under_the_table() {
    check("under_the_table");
}

#[test]
fn paper_arm_lets_a_moving_ball_pass() {
    check("moving_obstacle");
}

#[test]
fn humanoid_hands_cross_without_touching() {
    check("humanoid_crossing");
}

#[test]
fn two_pandas_pass_each_other() {
    check("two_pandas");
}
