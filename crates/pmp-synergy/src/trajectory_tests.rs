use pmp_chain::JointKind;

use super::*;
use crate::{BodySample, Sample};

const A: f64 = 0.8; // amplitude (rad)
const W: f64 = 2.0 * std::f64::consts::PI * 1.3; // ω (rad/s): 1.3 Hz, quicker than a reach
const PHASE: [f64; 2] = [0.3, -1.1];

/// The analytic motion q_j = A sin(ωt + φ_j) and its n-th derivative.
fn motion(t: f64, j: usize, n: u32) -> f64 {
    A * W.powi(n as i32) * (W * t + PHASE[j] + n as f64 * std::f64::consts::FRAC_PI_2).sin()
}

fn joints() -> Vec<Vec<TrajectoryJoint>> {
    vec![(0..2).map(|j| TrajectoryJoint { name: format!("j{j}"), kind: JointKind::Revolute }).collect()]
}

/// A record of the analytic motion, exact q and q̇, at the given times.
fn record(times: &[f64]) -> Record {
    let samples = times
        .iter()
        .map(|&t| Sample {
            t,
            gamma: vec![],
            sigma: vec![],
            bodies: vec![BodySample {
                q: (0..2).map(|j| motion(t, j, 0)).collect(),
                qdot: (0..2).map(|j| motion(t, j, 1)).collect(),
            }],
            tasks: vec![],
        })
        .collect();
    Record { bodies: vec!["arm".into()], fields: vec![], samples }
}

/// Samples every `h` s from 0 to `end`, the end included (a shorter last interval).
fn times(h: f64, end: f64) -> Vec<f64> {
    let mut t: Vec<f64> = (0..).map(|k| k as f64 * h).take_while(|&t| t < end - 1e-12).collect();
    t.push(end);
    t
}

/// max over s in [0, 1] of |H2⁽ⁿ⁾(s)| + |H3⁽ⁿ⁾(s)|, H2 and H3 the quintic Hermite basis
/// functions that carry the end accelerations (H2 = s²(1−s)³/2, H3 = s³(1−s)²/2), on a grid of
/// 10⁴ intervals: their derivatives change by < 1e-3 between grid points, hence the +1e-3.
fn basis_norm(n: usize) -> f64 {
    let h2 = [0.0, 0.0, 0.5, -1.5, 1.5, -0.5];
    let h3 = [0.0, 0.0, 0.0, 0.5, -1.0, 0.5];
    let eval = |c: &[f64; 6], s: f64| -> f64 {
        (n..6).map(|k| c[k] * (k - n + 1..=k).map(|m| m as f64).product::<f64>() * s.powi((k - n) as i32)).sum()
    };
    (0..=10_000).map(|i| i as f64 / 1e4).map(|s| eval(&h2, s).abs() + eval(&h3, s).abs()).fold(0.0, f64::max) + 1e-3
}

#[test]
fn basis_norms_have_their_closed_forms() {
    // H2 + H3 = s²(1−s)²/2 ≥ 0, largest at s = 1/2: 1/32.
    assert!((basis_norm(0) - 1.0 / 32.0 - 1e-3).abs() < 1e-6);
    // |H2'| + |H3'| is largest at s = (3 − √3)/6, where both have the sign of
    // (H2 + H3)' = s(1−s)(1−2s): 1/(6√3).
    assert!((basis_norm(1) - 1.0 / (6.0 * 3f64.sqrt()) - 1e-3).abs() < 1e-6);
    // At s = 0, H2'' = 1 and H3'' = 0 (the knot's own q̈ estimate), and never more.
    assert!((basis_norm(2) - 1.0 - 1e-3).abs() < 1e-6);
}

#[test]
fn an_analytic_motion_is_followed_to_the_derived_bound() {
    for (h, end, rate) in [(0.01, 1.234, 1000.0), (0.002, 0.9, 1000.0), (0.02, 1.5, 250.0)] {
        let knots = times(h, end);
        let traj = Trajectory::resample(&record(&knots), &joints(), rate).unwrap();
        let m = |n: u32| A * W.powi(n as i32);
        // q̈ at a knot: Taylor's remainder of the three-point derivative of q̇ is h0(h0+h1)/6
        // q⁗ one-sided (h²/3 at most), h0h1/6 centred; the next term adds h³ q⁽⁵⁾ at most.
        let da = h * h / 3.0 * m(4) + h.powi(3) * m(5);
        // The polynomial's own error with exact end data, h⁶/46080 q⁽⁶⁾ in q (s³(1−s)³/720 ≤
        // 1/46080); for q̇ and q̈ the same kernel's s-derivatives, bounded by 1/100 and 1/10.
        let bound = [
            h * h * basis_norm(0) * da + h.powi(6) / 46080.0 * m(6),
            h * basis_norm(1) * da + h.powi(5) / 100.0 * m(6),
            basis_norm(2) * da + h.powi(4) / 10.0 * m(6),
        ];
        let body = &traj.bodies[0];
        let mut worst = [0.0f64; 3];
        for (k, &t) in traj.t.iter().enumerate() {
            for j in 0..2 {
                let got = [body.position(k)[j], body.velocity(k)[j], body.acceleration(k)[j]];
                for n in 0..3 {
                    worst[n] = worst[n].max((got[n] - motion(t, j, n as u32)).abs());
                }
            }
        }
        for n in 0..3 {
            assert!(worst[n] <= bound[n], "h {h}: derivative {n} off by {:e}, bound {:e}", worst[n], bound[n]);
            // The bound is not vacuous: the leading term is within 20x of what happens.
            assert!(worst[n] > bound[n] / 20.0, "h {h}: derivative {n} off by {:e}, bound {:e}", worst[n], bound[n]);
        }
    }
}

#[test]
fn the_grid_is_uniform_and_ends_exactly_at_the_end() {
    let knots = times(0.01, 1.5);
    let traj = Trajectory::resample(&record(&knots), &joints(), 1000.0).unwrap();
    assert_eq!(traj.len(), 1501);
    assert_eq!(*traj.t.last().unwrap(), 1.5);
    for (k, t) in traj.t.iter().enumerate() {
        assert!((t - k as f64 / 1000.0).abs() < 1e-12);
    }
    // An end off the grid: the last interval is shorter.
    let traj = Trajectory::resample(&record(&times(0.01, 1.5004)), &joints(), 1000.0).unwrap();
    assert_eq!(traj.len(), 1502);
    assert_eq!(traj.t[1500], 1.5);
    assert_eq!(traj.t[1501], 1.5004);
}

#[test]
fn recorded_samples_are_passed_through() {
    let knots = times(0.01, 0.5);
    let rec = record(&knots);
    let traj = Trajectory::resample(&rec, &joints(), 100.0).unwrap();
    assert_eq!(traj.len(), knots.len());
    for (k, s) in rec.samples.iter().enumerate() {
        for j in 0..2 {
            assert!((traj.bodies[0].position(k)[j] - s.bodies[0].q[j]).abs() < 1e-14);
            assert!((traj.bodies[0].velocity(k)[j] - s.bodies[0].qdot[j]).abs() < 1e-12);
        }
    }
}

#[test]
fn a_near_duplicate_end_sample_is_merged() {
    let mut knots = times(0.01, 0.5);
    knots.push(0.5 + 1e-13);
    let traj = Trajectory::resample(&record(&knots), &joints(), 100.0).unwrap();
    assert_eq!(*traj.t.last().unwrap(), 0.5 + 1e-13);
    assert!(traj.bodies[0].accelerations.iter().all(|a| a.is_finite()));
}

#[test]
fn bad_input_gets_typed_errors() {
    let rec = record(&times(0.01, 0.5));
    for rate in [0.0, -5.0, f64::NAN, f64::INFINITY] {
        let e = Trajectory::resample(&rec, &joints(), rate).unwrap_err();
        assert!(matches!(e, TrajectoryError::Rate { .. }), "{e}");
        assert!(e.to_string().contains("trajectory rate"));
    }
    let one = record(&[0.0]);
    assert_eq!(Trajectory::resample(&one, &joints(), 10.0), Err(TrajectoryError::TooFewSamples { samples: 1 }));
    let dup = record(&[0.0, 1e-12]);
    assert_eq!(Trajectory::resample(&dup, &joints(), 10.0), Err(TrajectoryError::TooFewSamples { samples: 1 }));
    let back = record(&[0.0, 0.2, 0.1]);
    assert!(matches!(
        Trajectory::resample(&back, &joints(), 10.0),
        Err(TrajectoryError::NotIncreasing { index: 2, .. })
    ));
    let mut nan = record(&[0.0, 0.1, 0.2]);
    nan.samples[1].bodies[0].qdot[1] = f64::NAN;
    assert!(matches!(Trajectory::resample(&nan, &joints(), 10.0), Err(TrajectoryError::NonFinite { .. })));
    let mut three = joints();
    three[0].push(TrajectoryJoint { name: "j2".into(), kind: JointKind::Revolute });
    assert_eq!(
        Trajectory::resample(&rec, &three, 10.0),
        Err(TrajectoryError::Joints { body: "arm".into(), given: 3, recorded: 2 })
    );
    assert_eq!(Trajectory::resample(&rec, &[], 10.0), Err(TrajectoryError::Bodies { given: 0, recorded: 1 }));
}
