//! `pmp bench scaling`: the JSON keys, one entry per DoF, the DLS form named, a text
//! table with the slopes, and clear errors.

#[allow(dead_code, reason = "each test binary uses a part of the helpers")]
mod common;

use common::{pmp, stdout};
use serde_json::Value;

#[test]
fn scaling_json_has_its_documented_keys() {
    let out = stdout(&pmp(&["bench", "scaling", "--dof", "7,16,32", "--min-time-ms", "5", "--json"]));
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["dof"], serde_json::json!([7, 16, 32]));
    for key in ["pmp_ns", "dls_ns"] {
        let ns = v[key].as_array().unwrap();
        assert_eq!(ns.len(), 3, "{key}");
        assert!(ns.iter().all(|x| x.as_f64().unwrap() > 0.0), "{key}: {ns:?}");
    }
    for key in ["pmp_slope", "dls_slope"] {
        assert!(v[key].as_f64().unwrap().is_finite(), "{key}");
    }
    assert_eq!(v["dls_form"], serde_json::json!(["task_space", "task_space", "task_space"]));
}

#[test]
fn scaling_text_prints_a_row_per_dof_and_the_slopes() {
    let out = stdout(&pmp(&["bench", "scaling", "--dof", "8,24", "--min-time-ms", "5"]));
    assert!(out.lines().any(|l| l.trim_start().starts_with("8 ")), "{out}");
    assert!(out.lines().any(|l| l.trim_start().starts_with("24 ")), "{out}");
    assert!(out.contains("slope over 8 → 24 joints") && out.contains("linear in the DoF"), "{out}");
}

#[test]
fn scaling_rejects_bad_sizes() {
    for (args, needle) in [
        (&["bench", "scaling", "--dof", "0"][..], "joints"),
        (&["bench", "scaling", "--dof", "20000"][..], "joints"),
        (&["bench", "scaling", "--dof", "7", "--min-time-ms", "0"][..], "min-time-ms"),
    ] {
        let out = pmp(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn solve_json_reports_time_work_and_success_per_dof() {
    let out = stdout(&pmp(&["bench", "scaling", "--solve", "--dof", "16,64", "--targets", "3", "--json"]));
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["dof"], serde_json::json!([16, 64]));
    assert_eq!(v["targets"], 3);
    for key in ["pmp_us", "pmp_evaluations", "dls_us", "dls_iterations"] {
        let x = v[key].as_array().unwrap();
        assert_eq!(x.len(), 2, "{key}");
        assert!(x.iter().all(|x| x.as_f64().unwrap() > 0.0), "{key}: {x:?}");
    }
    // The targets are tip positions of sampled postures, so both methods reach them all on a
    // 1 m snake (measured: 25 of 25 at every size); a miss is a regression.
    assert_eq!(v["pmp_reached"], serde_json::json!([3, 3]));
    assert_eq!(v["dls_reached"], serde_json::json!([3, 3]));
    for key in ["pmp_slope", "dls_slope"] {
        assert!(v[key].as_f64().unwrap().is_finite(), "{key}");
    }
}

#[test]
fn solve_rejects_what_does_not_apply() {
    for (args, needle) in [
        (&["bench", "scaling", "--solve", "--targets", "0"][..], "targets"),
        (&["bench", "scaling", "--targets", "3"][..], "--solve"),
        (&["bench", "scaling", "--solve", "--min-time-ms", "5"][..], "min-time-ms"),
    ] {
        let out = pmp(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}
