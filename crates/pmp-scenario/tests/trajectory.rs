//! The trajectory export of a real gesture: the shipped Panda reach resampled at 1 kHz, written
//! as CSV and as ROS 2 `JointTrajectory` JSON, and read back.

use std::path::{Path, PathBuf};

use pmp_scenario::trajectory::{trajectory_csv, trajectory_csv_headers, trajectory_json};
use pmp_scenario::{Scenario, ScenarioRun, run};
use pmp_synergy::TrajectoryError;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn panda(record_interval: f64) -> ScenarioRun {
    let path = repo().join("scenarios/panda_reach.toml");
    let mut scenario = Scenario::from_toml_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    scenario.record_interval = Some(record_interval);
    run(&scenario, path.parent().unwrap()).unwrap()
}

#[test]
fn json_is_one_joint_trajectory_message_per_body() {
    let ran = panda(0.005);
    let traj = ran.trajectory(1000.0).unwrap();
    let json: serde_json::Value = serde_json::from_str(&trajectory_json(&traj)).unwrap();
    let bodies = json.as_object().unwrap();
    assert_eq!(bodies.keys().collect::<Vec<_>>(), ["panda"]);
    let msg = &json["panda"];
    let names: Vec<&str> = msg["joint_names"].as_array().unwrap().iter().map(|n| n.as_str().unwrap()).collect();
    assert_eq!(names, (1..=7).map(|j| format!("panda_joint{j}")).collect::<Vec<_>>());
    assert_eq!(msg["header"]["stamp"]["sec"], 0);
    let points = msg["points"].as_array().unwrap();
    assert_eq!(points.len(), 1501);
    let last = &points[1500];
    assert_eq!(
        (last["time_from_start"]["sec"].as_i64(), last["time_from_start"]["nanosec"].as_i64()),
        (Some(1), Some(500_000_000))
    );
    assert_eq!(points[7]["time_from_start"]["nanosec"], 7_000_000);
    // Every 5th point is a record sample: its posture and velocity, exactly as recorded.
    for (i, s) in ran.outcome.record.samples.iter().enumerate() {
        let p = &points[5 * i];
        for j in 0..7 {
            assert!((p["positions"][j].as_f64().unwrap() - s.bodies[0].q[j]).abs() < 1e-13);
            assert!((p["velocities"][j].as_f64().unwrap() - s.bodies[0].qdot[j]).abs() < 1e-11);
        }
        assert_eq!(p["accelerations"].as_array().unwrap().len(), 7);
        assert_eq!(p["effort"].as_array().unwrap().len(), 0);
    }
}

#[test]
fn csv_has_t_q_qd_qdd_per_joint_and_parses_back_exactly() {
    let traj = panda(0.005).trajectory(500.0).unwrap();
    let text = trajectory_csv(&traj);
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(head, trajectory_csv_headers(&traj));
    assert_eq!(head.len(), 1 + 3 * 7);
    assert_eq!(head[1], "panda.panda_joint1_q_rad");
    assert_eq!(head[8], "panda.panda_joint1_qd_rad/s");
    assert_eq!(head[21], "panda.panda_joint7_qdd_rad/s^2");
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|c| c.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 751);
    let b = &traj.bodies[0];
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row[0], traj.t[k]);
        assert_eq!(&row[1..8], b.position(k));
        assert_eq!(&row[8..15], b.velocity(k));
        assert_eq!(&row[15..22], b.acceleration(k));
    }
}

/// A 1 ms record, thinned to every 5th sample and resampled at 1 kHz, against the samples it
/// dropped: one run, so the difference is the interpolation's alone (two runs on different
/// record grids differ by the integrator's tolerance, ~1e-6 rad here).
///
/// The bound is the unit tests' (`pmp-synergy`'s trajectory tests), the motion's q⁗ measured by
/// fourth differences of the 5 ms samples, doubled for that estimate's own error. The last
/// 10 ms are left out: there the gesture's flow is no longer smooth (Γ diverges at the
/// deadline), and the accelerations of two interpolations disagree by up to 0.2 rad/s².
#[test]
fn a_thinned_record_resampled_matches_the_samples_it_dropped() {
    let fine = panda(0.001);
    let record = &fine.outcome.record;
    let mut thinned = record.clone();
    thinned.samples = record.samples.iter().step_by(5).cloned().collect();
    assert_eq!(thinned.samples.last().unwrap().t, record.samples.last().unwrap().t);
    let traj = pmp_synergy::Trajectory::from_scene(&thinned, fine.simulation.scene(), 1000.0).unwrap();
    assert_eq!(traj.len(), record.samples.len());
    let h: f64 = 0.005;
    let q = |k: usize, j: usize| thinned.samples[k].bodies[0].q[j];
    let end = record.samples.last().unwrap().t - 0.01;
    let mut m4 = 0.0f64;
    for k in 0..thinned.samples.len() - 4 {
        if thinned.samples[k + 4].t <= end {
            for j in 0..7 {
                let d4 = q(k, j) - 4.0 * q(k + 1, j) + 6.0 * q(k + 2, j) - 4.0 * q(k + 3, j) + q(k + 4, j);
                m4 = m4.max(2.0 * d4.abs() / h.powi(4));
            }
        }
    }
    // q̈ at a knot within h²/3·q⁗, times the basis norms of q, q̇, q̈ (1/32, 1/(6√3), 1).
    let da = h * h / 3.0 * m4;
    let bound = [h * h / 32.0 * da, h / (6.0 * 3f64.sqrt()) * da, da];
    let b = &traj.bodies[0];
    let mut worst = [0.0f64; 3];
    for (k, s) in record.samples.iter().enumerate() {
        assert!((s.t - traj.t[k]).abs() < 1e-12);
        if s.t > end || k == 0 || k + 1 == record.samples.len() {
            continue;
        }
        for j in 0..7 {
            // q̈ of the fine record: central difference of its q̇ (error δ²/6 q⁽⁴⁾, 1e-5 of da).
            let a = (record.samples[k + 1].bodies[0].qdot[j] - record.samples[k - 1].bodies[0].qdot[j]) / 0.002;
            let got =
                [b.position(k)[j] - s.bodies[0].q[j], b.velocity(k)[j] - s.bodies[0].qdot[j], b.acceleration(k)[j] - a];
            for n in 0..3 {
                worst[n] = worst[n].max(got[n].abs());
            }
        }
    }
    eprintln!("q⁗ ≤ {m4:.1} rad/s⁴; worst {worst:?}, bound {bound:?}");
    for n in 0..3 {
        assert!(worst[n] <= bound[n], "derivative {n}: {:e} > {:e}", worst[n], bound[n]);
    }
}

#[test]
fn a_bad_rate_is_a_typed_error() {
    let ran = panda(0.005);
    for rate in [0.0, -1.0, f64::NAN] {
        assert!(matches!(ran.trajectory(rate), Err(TrajectoryError::Rate { .. })));
    }
}
