//! The shared scaling subjects: a PMP call is exactly one Euler step, both subjects move the
//! snake toward its goal, and the log-log fit recovers a known exponent.

use std::time::Duration;

use pmp_baseline::Form;
use pmp_baseline::scaling::{DlsScaling, EULER_DT, PmpScaling, SnakeTask, Stepper, loglog_slope, measure};
use pmp_chain::Data;

fn tip_distance(task: &SnakeTask, q: &[f64]) -> f64 {
    let mut data = Data::new(&task.model);
    data.update(&task.model, q).unwrap();
    (data.frame_position(task.tip).coords - task.goal).norm()
}

#[test]
fn pmp_subject_is_one_euler_step_per_call_and_restarts_before_the_deadline() {
    let mut pmp = PmpScaling::new(24).unwrap();
    let d0 = tip_distance(pmp.task(), pmp.simulation().q(0));
    assert!(d0 > 0.1, "the goal is a real reach ({d0} m)");
    for k in 1..=50 {
        pmp.step().unwrap();
        assert_eq!(pmp.simulation().stats().steps, k, "exactly one Euler step per call");
        assert_eq!(pmp.simulation().time(), k as f64 * EULER_DT, "t is exact");
    }
    // Run past the restart point (0.9 s ≈ 7373 steps): time stays below it.
    pmp.time_steps(8000).unwrap();
    assert!(pmp.simulation().time() < 0.9 + EULER_DT);
    let mut fresh = PmpScaling::new(24).unwrap();
    fresh.time_steps(7000).unwrap();
    let d = tip_distance(fresh.task(), fresh.simulation().q(0));
    assert!(d < 0.5 * d0, "PMP moves the tip toward the goal: {d0} → {d}");
}

#[test]
fn dls_subject_converges_in_either_form() {
    for form in [Form::Auto, Form::JointSpace] {
        let mut dls = DlsScaling::new(24, form).unwrap();
        let d0 = tip_distance(dls.task(), dls.q());
        dls.time_steps(100).unwrap();
        let d = tip_distance(dls.task(), dls.q());
        assert!(d < 1e-6 * d0, "{form:?}: {d0} → {d}");
    }
    assert_eq!(DlsScaling::new(24, Form::Auto).unwrap().form(), Form::TaskSpace);
}

#[test]
fn loglog_slope_recovers_an_exponent_and_measure_reports_a_median() {
    let x = [7.0, 16.0, 64.0, 4096.0];
    let y: Vec<f64> = x.iter().map(|v: &f64| 3.0 * v.powf(1.37)).collect();
    assert!((loglog_slope(&x, &y) - 1.37).abs() < 1e-12);
    assert!(loglog_slope(&[5.0], &[1.0]).is_nan());
    let mut dls = DlsScaling::new(16, Form::Auto).unwrap();
    let m = measure(&mut dls, Duration::from_millis(20)).unwrap();
    assert!(m.median_ns > 0.0 && m.batches >= 5 && m.batch_steps >= 1);
}
