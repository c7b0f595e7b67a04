//! `pmp intent … --json` on a generated observation: the documented keys, a posterior that sums
//! to 1, the true goal first; a bad CSV fails with its line; `pmp intent-bench --json` runs.

#[allow(dead_code, reason = "each test binary uses a part of the helpers")]
mod common;

use common::{fails, pmp, scratch, stdout};
use nalgebra::Vector3;
use pmp_chain::Model;
use pmp_intent::evaluation::{Generator, Random, reach, trial};
use serde_json::Value;

/// A trial of the evaluation (PMP generator with other gains, start not given), 50 % observed,
/// written as files; returns (observed CSV, candidates JSON, true index).
fn files(dir: &std::path::Path) -> (String, String, usize) {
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
    (obs.display().to_string(), cands.display().to_string(), trial.truth)
}

#[test]
fn intent_json_ranks_the_true_goal_first() {
    let dir = scratch("intent-json");
    let (obs, cands, truth) = files(&dir);
    let args = ["intent", "builtin:paper-arm", "--tip", "hand_tip", "--observed", &obs, "--candidates", &cands];
    let out = stdout(&pmp(&[&args[..], &["--json"]].concat()));
    let json: Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("not one JSON object ({e}): {out}"));
    for key in ["posterior", "best", "log_likelihood", "duration_s", "micros"] {
        assert!(json.get(key).is_some(), "missing {key}: {json}");
    }
    let posterior: Vec<f64> = json["posterior"].as_array().unwrap().iter().map(|p| p.as_f64().unwrap()).collect();
    assert_eq!(posterior.len(), 6);
    assert!((posterior.iter().sum::<f64>() - 1.0).abs() < 1e-9, "{posterior:?}");
    assert!(posterior.iter().all(|p| (0.0..=1.0).contains(p)));
    assert_eq!(json["best"].as_u64(), Some(truth as u64), "{json}");
    assert_eq!(json["log_likelihood"].as_array().unwrap().len(), 6);
    assert!(json["duration_s"].as_array().unwrap().iter().all(|d| (0.3..=3.0).contains(&d.as_f64().unwrap())));
    assert!(json["micros"].as_f64().unwrap() > 0.0);
    // The table names the same best.
    let table = stdout(&pmp(&args));
    assert!(table.contains(&format!("best: candidate {truth} ")), "{table}");
}

#[test]
fn intent_errors_name_the_file_and_line() {
    let dir = scratch("intent-errors");
    let (obs, cands, _) = files(&dir);
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "t_s,x,y,z\n0,0.1,0.2,0.3\n0.01,0.1,oops,0.3\n").unwrap();
    let bad = bad.display().to_string();
    let base = ["intent", "builtin:paper-arm", "--tip", "hand_tip", "--candidates"];
    fails(&[&base[..], &[&cands, "--observed", &bad]].concat(), "line 3");
    fails(&[&base[..], &[&cands, "--observed", &bad]].concat(), "bad.csv");
    let bad_json = dir.join("bad.json");
    std::fs::write(&bad_json, "[[0, 0, 0], [1, 2]]").unwrap();
    fails(&[&base[..], &[bad_json.to_str().unwrap(), "--observed", &obs]].concat(), "[1]: expected [x, y, z]");
    fails(&[&base[..], &[&cands, "--observed", &obs, "--start", "0,0,0"]].concat(), "7 degrees of freedom");
    fails(&[&base[..], &[&cands, "--observed", &obs, "--noise", "0"]].concat(), "--noise");
    fails(&["intent", "builtin:paper-arm", "--tip", "finger", "--candidates", &cands, "--observed", &obs], "finger");
}

#[test]
fn intent_bench_json_reports_every_cell() {
    let out = stdout(&pmp(&["intent-bench", "--trials", "2", "--seed", "9", "--json"]));
    let json: Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("not JSON ({e}): {out}"));
    let cells = json["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 24, "6 generators × 4 fractions");
    let names: std::collections::BTreeSet<&str> = cells.iter().map(|c| c["generator"].as_str().unwrap()).collect();
    assert_eq!(names.into_iter().collect::<Vec<_>>(), ["curved", "joint", "min-jerk", "other-arm", "pmp", "skewed"]);
    for c in cells {
        for key in ["pmp_accuracy", "baseline_accuracy", "calibration_error"] {
            assert!((0.0..=1.0).contains(&c[key].as_f64().unwrap()), "{c}");
        }
        // Confident errors at ≥ 0.99 are among those at ≥ 0.9.
        assert!(c["confident_wrong"].as_u64().unwrap() <= c["wrong_at_90"].as_u64().unwrap(), "{c}");
    }
    assert!(json["median_micros"].as_f64().unwrap() > 0.0);
    fails(&["intent-bench", "--trials", "1", "--deviation=-1"], "deviation");
}

#[test]
fn intent_stream_prints_the_posterior_at_every_sample_and_plots_it() {
    let dir = scratch("intent-stream");
    let (obs, cands, truth) = files(&dir);
    let samples = std::fs::read_to_string(&obs).unwrap().lines().count() - 1;
    let args = ["intent", "builtin:paper-arm", "--tip", "hand_tip", "--observed", &obs, "--candidates", &cands];
    let png = dir.join("posterior.png");
    let out = stdout(&pmp(&[&args[..], &["--stream", "--json", "--plot", png.to_str().unwrap()]].concat()));
    let lines: Vec<Value> = out.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    // One line per sample from the 5th on, in time order, each posterior summing to 1.
    assert_eq!(lines.len(), samples - 4, "{out}");
    let times: Vec<f64> = lines.iter().map(|l| l["t_s"].as_f64().unwrap()).collect();
    assert!(times.windows(2).all(|w| w[1] > w[0]));
    for l in &lines {
        let p: f64 = l["posterior"].as_array().unwrap().iter().map(|p| p.as_f64().unwrap()).sum();
        assert!((p - 1.0).abs() < 1e-9, "{l}");
    }
    // The last line is the ranking of the whole observation: the true goal, as without --stream.
    let last = lines.last().unwrap();
    assert_eq!(last["best"].as_u64().unwrap() as usize, truth);
    let whole: Value = serde_json::from_str(&stdout(&pmp(&[&args[..], &["--json"]].concat()))).unwrap();
    let (a, b) = (last["posterior"].as_array().unwrap(), whole["posterior"].as_array().unwrap());
    for (x, y) in a.iter().zip(b) {
        assert!((x.as_f64().unwrap() - y.as_f64().unwrap()).abs() < 0.01, "{a:?} vs {b:?}");
    }
    common::assert_real_plot(&png);
    // The text form: a header and one row per ranked sample.
    let text = stdout(&pmp(&[&args[..], &["--stream"]].concat()));
    assert!(text.starts_with("     t_s       p0"), "{text}");
    assert_eq!(text.lines().count(), samples - 4 + 1);
}
