//! Golden values of the paper figures' scenarios: each record's postures and task values at
//! t = 0, T/4, T/2, 3T/4 and T (T the record's last sample), against the values committed in
//! `tests/golden/paper_figures.json`, to 1e-12 relative.
//!
//! Why values and not a digest: a digest breaks on the last bit, and the last bits differ
//! across CPUs and libm versions (sin, cos, exp are not correctly rounded everywhere). Why
//! 1e-12: one libm ulp (1.1e-16) per call, through the ~10⁴ flow evaluations of a gesture
//! whose L-stable steps damp rather than grow perturbations, stays many orders below it; a
//! change of the model, the fields, the gate or the integrator's steps moves these values by
//! far more (a step of the record's 1–2 ms moves the posture by ~1e-3 rad).
//!
//! **Regenerating is a deliberate change**, to be made only when the numbers are meant to
//! move (a change of a scenario, or of the method), and said so in the commit:
//!
//! ```text
//! cargo test -p pmp-scenario --test golden -- --ignored regenerate_the_golden_values
//! ```

use std::path::{Path, PathBuf};

use pmp_scenario::run_file;
use serde_json::{Value, json};

/// The paper figures' scenarios. (fig6_learned.toml is left out: its network is retrained, on
/// a time budget, whenever its model file is regenerated; pmp-neural has its own golden file.)
const SCENARIOS: [&str; 4] = ["fig6.toml", "fig7.toml", "fig8.toml", "fig9.toml"];

/// The sampled fractions of the gesture's duration.
const FRACTIONS: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 1.0];

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn golden_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/paper_figures.json")
}

/// The values of one scenario's record: per sampled fraction, t, every body's posture (rad)
/// and every task's value (m, or a Rodrigues vector).
fn values(file: &str) -> Value {
    let run = run_file(&repo().join("scenarios").join(file)).unwrap();
    let record = &run.outcome.record;
    let end = record.samples.last().unwrap().t;
    let samples: Vec<Value> = FRACTIONS
        .iter()
        .map(|f| {
            let s =
                record.samples.iter().min_by(|a, b| (a.t - f * end).abs().total_cmp(&(b.t - f * end).abs())).unwrap();
            let bodies: serde_json::Map<String, Value> =
                record.bodies.iter().zip(&s.bodies).map(|(name, b)| (name.clone(), json!(b.q))).collect();
            let tasks: serde_json::Map<String, Value> = record
                .fields
                .iter()
                .zip(&s.tasks)
                .filter_map(|(info, trace)| {
                    let v = trace.task?.value;
                    Some((format!("{}.{}", info.body, info.name), json!([v.x, v.y, v.z])))
                })
                .collect();
            json!({ "t": s.t, "q_rad": bodies, "task_values": tasks })
        })
        .collect();
    json!({ "samples": samples })
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// |got − want|∞ ≤ 1e-12 · |want|∞ (relative to the vector's size, so that a joint near 0
/// is held to the same absolute accuracy as the others), `want` non-empty.
fn assert_close(what: &str, got: &Value, want: &Value) {
    let (got, want) = (numbers(got), numbers(want));
    assert_eq!(got.len(), want.len(), "{what}: length");
    let scale = want.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(f64::MIN_POSITIVE);
    let worst = got.iter().zip(&want).map(|(g, w)| (g - w).abs()).fold(0.0, f64::max);
    assert!(worst <= 1e-12 * scale, "{what}: {got:?} against the golden {want:?} ({:.1e} relative)", worst / scale);
}

#[test]
fn the_paper_figures_records_match_their_golden_values() {
    let golden: Value = serde_json::from_str(&std::fs::read_to_string(golden_file()).unwrap()).unwrap();
    for file in SCENARIOS {
        let (got, want) = (values(file), &golden["scenarios"][file]);
        let (got, want) = (got["samples"].as_array().unwrap(), want["samples"].as_array().expect(file));
        assert_eq!(got.len(), want.len(), "{file}");
        for (g, w) in got.iter().zip(want) {
            let t = w["t"].as_f64().unwrap();
            // Sample times are k·interval, computed, never accumulated: the same f64.
            assert_eq!(g["t"].as_f64().unwrap(), t, "{file}: sample times");
            for (section, entries) in [("q_rad", &w["q_rad"]), ("task_values", &w["task_values"])] {
                let entries = entries.as_object().unwrap();
                assert_eq!(g[section].as_object().unwrap().len(), entries.len(), "{file} {section} at {t}");
                for (name, want) in entries {
                    assert_close(&format!("{file} {section} {name} at t = {t}"), &g[section][name], want);
                }
            }
        }
    }
}

/// Writes `tests/golden/paper_figures.json` from today's runs. Ignored: run it only to change
/// the golden values on purpose (see the module's notes).
#[test]
#[ignore = "rewrites the golden file: a deliberate change"]
fn regenerate_the_golden_values() {
    let scenarios: serde_json::Map<String, Value> = SCENARIOS.iter().map(|f| (f.to_string(), values(f))).collect();
    let file = json!({
        "note": "Golden values of the paper figures' records (pmp-scenario/tests/golden.rs). Regenerating is a \
                 deliberate change: cargo test -p pmp-scenario --test golden -- --ignored regenerate_the_golden_values",
        "fractions_of_the_gesture": FRACTIONS,
        "scenarios": scenarios,
    });
    std::fs::create_dir_all(golden_file().parent().unwrap()).unwrap();
    std::fs::write(golden_file(), serde_json::to_string_pretty(&file).unwrap() + "\n").unwrap();
}
