//! `pmp figures`: the PNGs are real plots and `summary.json` meets the bounds of
//! tests/paper_figures.rs (the same `pmp::figures` functions, default integrator).

#[allow(dead_code, reason = "each test binary uses a part of the helpers")]
mod common;

use common::{assert_real_plot, pmp, scratch};
use serde_json::Value;

#[test]
fn figures_meet_the_paper_figure_bounds() {
    let out = scratch("figures");
    let o = pmp(&["figures", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for n in [2, 3, 4, 6, 7, 8, 9] {
        assert_real_plot(&out.join(format!("fig{n}.png")));
    }
    let s: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    // Exactly the agreed keys.
    let keys = |v: &Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>().join(",");
    assert_eq!(keys(&s), "fig2,fig3,fig4,fig6,fig7,fig8,fig9");
    assert_eq!(
        keys(&s["fig2"]),
        "curved_max_dev_over_chord,final_error_m,peak_speed_time_s,straight_max_dev_over_chord"
    );
    assert_eq!(keys(&s["fig3"]), "final_error_m,max_speed_jump_m_s,target1_miss_m");
    assert_eq!(keys(&s["fig4"]), "power_law_slope,r_c_v,r_logc_logv");
    assert_eq!(keys(&s["fig6"]), "final_position_error_m,start_distance_m");
    assert_eq!(keys(&s["fig7"]), "arrival_difference_s,final_position_error_m");
    assert_eq!(keys(&s["fig8"]), "final_position_error_m,max_limit_violation_rad");
    assert_eq!(keys(&s["fig9"]), "final_pose_error_deg,final_position_error_m,max_limit_violation_rad");
    let f = |fig: &str, key: &str| s[fig][key].as_f64().unwrap_or_else(|| panic!("{fig}.{key}: {}", s[fig][key]));

    // Bounds of tests/paper_figures.rs.
    assert!(f("fig2", "straight_max_dev_over_chord") <= 1e-9);
    assert!((f("fig2", "curved_max_dev_over_chord") - 0.0974).abs() <= 1e-3);
    assert!((f("fig2", "peak_speed_time_s") - 0.5).abs() <= 1e-3);
    assert!(f("fig2", "final_error_m") <= 1e-9);
    assert!(f("fig3", "target1_miss_m") > 0.01);
    // ≤ 1 % of the peak speed between 1 ms samples (peak ≈ 0.6 m/s for 0.45 m of path in 1.5 s).
    let jump = f("fig3", "max_speed_jump_m_s");
    assert!(jump > 0.0 && jump <= 0.01 * 0.7, "{jump}");
    assert!(f("fig3", "final_error_m") <= 1e-9);
    assert!((-0.36..=-0.28).contains(&f("fig4", "power_law_slope")));
    assert!(f("fig4", "r_logc_logv") <= -0.9);
    assert!(f("fig4", "r_c_v") < -0.3);
    assert!((f("fig6", "start_distance_m") - 1.04).abs() < 1e-12);
    assert!(f("fig6", "final_position_error_m") <= 1e-6);
    assert!(f("fig7", "arrival_difference_s") <= 1e-3);
    let fig7 = s["fig7"]["final_position_error_m"].as_array().unwrap();
    assert_eq!(fig7.len(), 2);
    assert!(fig7.iter().all(|e| e.as_f64().unwrap() <= 1e-3), "{fig7:?}");
    assert!(f("fig8", "max_limit_violation_rad") <= 1f64.to_radians());
    assert!(f("fig8", "final_position_error_m") <= 5e-3);
    assert!(f("fig9", "final_position_error_m") <= 1e-4);
    assert!(f("fig9", "final_pose_error_deg") <= 0.005);
    assert!(f("fig9", "max_limit_violation_rad") == 0.0, "within limits");
}

#[test]
fn figures_into_an_unwritable_folder_fail_cleanly() {
    let o = pmp(&["figures", "--out", "/proc/pmp-cannot-write-here"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("cannot create the output folder"), "{err}");
}
