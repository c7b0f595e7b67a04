//! `pmp run` with the `rerun` feature: `gesture.rrd` is written and decodes back to the
//! documented entities, one skeleton per sample on the timeline `t`.
#![cfg(feature = "rerun")]

#[allow(dead_code, reason = "each test binary uses a part of the helpers")]
mod common;

use std::collections::BTreeMap;
use std::path::Path;

use common::{pmp, scratch};
use rerun::EntityPath;
use rerun::log::{Chunk, LogMsg};

#[test]
fn run_writes_a_rerun_recording_that_decodes_to_the_gesture() {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/fig6.toml");
    let out = scratch("rrd");
    let o = pmp(&["run", scenario.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("gesture.rrd"), "the summary names the recording: {stdout}");

    let path = out.join("gesture.rrd");
    let size = std::fs::metadata(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).len();
    assert!(size > 1000, "{}: only {size} bytes", path.display());

    let (rows, t_max) = decode(&path);
    check_fig6(&out, &rows, &t_max);
}

/// Rows per entity and the largest time on `t` (ns), from the decoded chunks.
fn decode(path: &Path) -> (BTreeMap<EntityPath, usize>, BTreeMap<EntityPath, i64>) {
    let mut rows: BTreeMap<EntityPath, usize> = BTreeMap::new();
    let mut t_max: BTreeMap<EntityPath, i64> = BTreeMap::new();
    let reader = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut store_info = false;
    for msg in re_log_encoding::DecoderApp::decode_eager(reader).expect("an RRD stream") {
        match msg.expect("a well-formed message") {
            LogMsg::SetStoreInfo(info) => {
                store_info = true;
                assert_eq!(info.info.application_id().to_string(), "pmp");
            }
            LogMsg::ArrowMsg(_, arrow) => {
                let chunk = Chunk::from_arrow_msg(&arrow).expect("a chunk");
                *rows.entry(chunk.entity_path().clone()).or_default() += chunk.num_rows();
                if let Some(t) = chunk.timelines().get(&rerun::TimelineName::from("t")) {
                    let m = t_max.entry(chunk.entity_path().clone()).or_insert(i64::MIN);
                    *m = (*m).max(t.time_range().max().as_i64());
                }
            }
            LogMsg::BlueprintActivationCommand(_) => {}
        }
    }
    assert!(store_info, "no store info in {}", path.display());
    (rows, t_max)
}

fn check_fig6(out: &Path, rows: &BTreeMap<EntityPath, usize>, t_max: &BTreeMap<EntityPath, i64>) {
    // One row per record sample for the animated entities.
    let csv = std::fs::read_to_string(out.join("record.csv")).unwrap();
    let samples = csv.lines().count() - 1;
    assert!(samples > 100, "{samples} samples");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let final_ns = (report["final_time_s"].as_f64().unwrap() * 1e9).round() as i64;
    for e in [
        "world/right/skeleton",
        "world/right/links",
        "world/right/hand/hand",
        "world/right/hand/target",
        "plots/distance/right/hand",
        "plots/torque/right/hand",
        "plots/gamma/reach",
    ] {
        let e = EntityPath::from(e);
        assert_eq!(rows.get(&e), Some(&samples), "{e}: rows per entity {rows:?}");
        let t = t_max.get(&e).copied();
        assert!(t.is_some_and(|t| (t - final_ns).abs() <= 1), "{e}: last t {t:?} ns, gesture ends at {final_ns} ns");
    }
    // Speeds: every sample but the interior deadlines (none in Fig. 6: one gate).
    let speed = rows.get(&EntityPath::from("plots/speed/right/hand")).copied().unwrap_or(0);
    assert!(speed + 1 >= samples && speed <= samples, "speed rows {speed} for {samples} samples");
    // Static: the whole paths and the goal, once each.
    for e in ["world/right/hand/path", "world/right/hand/target_path", "world/right/hand/goal"] {
        assert_eq!(rows.get(&EntityPath::from(e)), Some(&1), "{e}: rows per entity {rows:?}");
    }
}

#[test]
fn obstacles_are_in_the_recording_and_moving_ones_move() {
    // A ball crossing at 0.1 m/s and a fixed floor: the ball's mesh is logged at every sample,
    // the floor's once (static), and the clearance as a time series.
    let out = scratch("rrd_obstacles");
    std::fs::create_dir_all(&out).unwrap();
    let arm = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/paper_arm.urdf");
    let scenario = out.join("obstacles.toml");
    std::fs::write(
        &scenario,
        format!(
            r#"[[bodies]]
name = "arm"
robot = "{}"
tip = "hand_tip"
[[gates]]
name = "reach"
duration = 1.0
[[obstacles]]
name = "ball"
shape = "sphere"
radius = 0.08
translation = [0.3, -0.3, 0.3]
velocity = [0.0, 0.1, 0.0]
[[obstacles]]
name = "floor"
shape = "plane"
normal = [0, 0, 1]
offset = -0.6
[[tasks]]
name = "hand"
body = "arm"
kind = "position"
frame = "hand_tip"
goal_offset = [0.2, 0.2, 0.1]
gate = "reach"
[[tasks]]
body = "arm"
kind = "obstacles"
gate = "reach"
"#,
            arm.display()
        ),
    )
    .unwrap();
    let o = pmp(&["run", scenario.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (rows, t_max) = decode(&out.join("gesture.rrd"));
    let samples = std::fs::read_to_string(out.join("record.csv")).unwrap().lines().count() - 1;
    for e in ["world/obstacles/ball", "plots/clearance/arm"] {
        assert_eq!(rows.get(&EntityPath::from(e)), Some(&samples), "{e}: rows per entity {rows:?}");
        assert!(t_max.contains_key(&EntityPath::from(e)), "{e} is on the timeline");
    }
    let floor = EntityPath::from("world/obstacles/floor");
    assert_eq!(rows.get(&floor), Some(&1), "the fixed floor once: {rows:?}");
    assert!(!t_max.contains_key(&floor), "the fixed floor is static");
}

#[test]
fn an_unwritable_recording_is_an_error_not_a_panic() {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/fig6.toml");
    let out = scratch("rrd-blocked");
    // A folder where the file should go: the recording cannot be created.
    std::fs::create_dir_all(out.join("gesture.rrd")).unwrap();
    let o = pmp(&["run", scenario.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "a blocked gesture.rrd must fail the run");
    assert!(stderr.contains("cannot write") && stderr.contains("gesture.rrd"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}
