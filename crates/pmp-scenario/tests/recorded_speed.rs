//! The recorded speed is as smooth as the gesture: handwriting's and Fig. 9's hand speeds, as
//! recorded at the default tolerance, against an independent reference, the central difference
//! of a tightly converged run's hand path.

use std::path::{Path, PathBuf};

use pmp_scenario::{IntegratorSpec, Scenario, run};
use pmp_synergy::Record;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn record(file: &str, edit: impl Fn(&mut Scenario)) -> Record {
    let path = repo().join("scenarios").join(file);
    let mut scenario = Scenario::from_toml_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    edit(&mut scenario);
    run(&scenario, path.parent().unwrap()).unwrap().outcome.record
}

/// The largest |v − v_ref| over the record of `field`, as a fraction of the peak speed.
///
/// The reference runs at tolerance 1e-10 with samples every δ = 0.1 ms; v_ref(t) is
/// |p(t + δ) − p(t − δ)| / 2δ of its hand path, which owes nothing to the recorded speeds. Its
/// error: truncation δ²|p‴|/6, with |p‴| ≲ v_peak·(2π/0.2 s)² ≈ 2.5e3 m/s³ for handwriting's
/// 0.4 s strokes: 4e-6 m/s, 2e-6 of the peak; and the path's error (~1e-10 m) over 2δ: 5e-7
/// m/s. Both are < 1 % of the bound asserted.
fn worst_speed_error(file: &str, field_name: &str) -> f64 {
    worst_speed_error_at(file, field_name, None)
}

fn worst_speed_error_at(file: &str, field_name: &str, tolerance: Option<f64>) -> f64 {
    let fine = 1e-4;
    let recorded = record(file, |s| {
        if let Some(t) = tolerance {
            s.integrator = IntegratorSpec::Adaptive { tolerance: Some(t) };
        }
    });
    let reference = record(file, |s| {
        s.record_interval = Some(fine);
        s.integrator = IntegratorSpec::Adaptive { tolerance: Some(1e-10) };
    });
    let field = recorded.field("right", field_name).expect("the hand field");
    let speeds = recorded.task_speeds(field);
    let path = reference.task_values(reference.field("right", field_name).unwrap());
    let times = reference.times();
    let peak = speeds.iter().copied().fold(0.0, f64::max);
    let mut worst = 0.0_f64;
    let (mut t_worst, mut path_worst) = (0.0, 0.0_f64);
    let values = recorded.task_values(field);
    for ((sample, v), x) in recorded.samples.iter().zip(&speeds).zip(&values) {
        // The reference sample at the same time (both grids start at 0).
        let k = (sample.t / fine).round() as usize;
        if k == 0 || k + 1 >= path.len() {
            continue;
        }
        assert!((times[k] - sample.t).abs() < 1e-9, "grids agree at {}", sample.t);
        let v_ref = (path[k + 1] - path[k - 1]).norm() / (2.0 * fine);
        path_worst = path_worst.max((x - path[k]).norm());
        if (v - v_ref).abs() / peak > worst {
            t_worst = sample.t;
        }
        worst = worst.max((v - v_ref).abs() / peak);
    }
    println!(
        "{file} tol {tolerance:?}: worst {worst:.3e} of peak {peak:.3} at t = {t_worst}, path error {path_worst:.3e} m"
    );
    worst
}

/// The bound asked: 0.2 % of the peak. What it excludes: with cubic Hermite dense output (or the
/// flow evaluated at the recorded posture), handwriting's speed erred by 1.4 % (1.6 %) of its
/// peak, in sample-to-sample ripples, because the stiff hand field turns the integrator's
/// tolerated posture error into speed. Measured now: 8.6e-4 (handwriting), 1.9e-6 (Fig. 9).
#[test]
fn handwriting_records_a_smooth_hand_speed() {
    let worst = worst_speed_error("handwriting.toml", "hand");
    assert!(worst <= 2e-3, "largest recorded-speed error: {:.3} % of the peak", 100.0 * worst);
}

/// Fig. 9 at its own scale. Its single 1 s reach is gentle (|p‴| ≤ 60 D/T³ ≈ 30 m/s³: the
/// reference's truncation is 5e-8 m/s), and its recorded speed errs by 1.9e-6 of the peak at the
/// default tolerance. The comparison itself has a floor: with the recorded run converged 100×
/// tighter (tolerance 1e-7), the error reads 8.9e-6, the reference's own error (its path's
/// ~1e-10 m over 2δ and the differences of two adaptive grids), not the recorded flow's. The bound
/// is twice that floor, 2e-5, a hundredth of handwriting's: a regression of Fig. 9's recorded
/// speed by more than 10× fails it, where the shared 2e-3 let 1000× through.
#[test]
fn fig9_records_a_smooth_hand_speed() {
    let worst = worst_speed_error("fig9.toml", "hand");
    assert!(worst <= 2e-5, "largest recorded-speed error: {:.5} % of the peak", 100.0 * worst);
}

/// The numbers quoted above: both scenarios at tolerances 1e-5 (the default), 1e-6 and 1e-7.
#[test]
#[ignore = "a measurement, printed: cargo test -p pmp-scenario --test recorded_speed -- --ignored --nocapture"]
fn measure_the_recorded_speed_error_against_the_tolerance() {
    for t in [1e-5, 1e-6, 1e-7] {
        worst_speed_error_at("fig9.toml", "hand", Some(t));
        worst_speed_error_at("handwriting.toml", "hand", Some(t));
    }
}
