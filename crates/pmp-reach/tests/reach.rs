//! pmp-reach against independent computations: a DH forward kinematics of the Panda, the
//! triangle inequality for an unreachable target, sequential runs for the parallel ones.

use std::f64::consts::FRAC_PI_2;
use std::path::PathBuf;

use nalgebra::{Matrix3, Matrix4, Vector3};
use pmp_chain::rotation::NotRotation;
use pmp_chain::{ChainError, Data, Model, OptionError};
use pmp_reach::*;
use pmp_synergy::{Integrator, RunOptions, Simulation};
use pmp_urdf::Robot;

fn panda() -> Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots/panda.urdf");
    Robot::from_file(path).unwrap().chain("panda_link0", "panda_link8").unwrap().into_model()
}

fn panda_reacher(options: ReachOptions) -> Reacher {
    Reacher::new(panda(), "panda_link8", options).unwrap()
}

// ---- Franka's published modified-DH table (base → flange), independent of the URDF. ----

const PANDA_A: [f64; 8] = [0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088, 0.0];
const PANDA_D: [f64; 8] = [0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0, 0.107];
const PANDA_ALPHA: [f64; 8] = [0.0, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, 0.0];

/// Craig's modified DH: Rx(α) · Tx(a) · Rz(θ) · Tz(d).
fn dh_modified(a: f64, alpha: f64, theta: f64, d: f64) -> Matrix4<f64> {
    let (sa, ca) = alpha.sin_cos();
    let (st, ct) = theta.sin_cos();
    Matrix4::new(ct, -st, 0.0, a, st * ca, ct * ca, -sa, -d * sa, st * sa, ct * sa, ca, d * ca, 0.0, 0.0, 0.0, 1.0)
}

fn panda_dh(q: &[f64]) -> Matrix4<f64> {
    (0..8).fold(Matrix4::identity(), |t, i| {
        let theta = if i < 7 { q[i] } else { 0.0 };
        t * dh_modified(PANDA_A[i], PANDA_ALPHA[i], theta, PANDA_D[i])
    })
}

/// The rotation angle of R by atan2 (accurate at every angle).
fn angle(r: &Matrix3<f64>) -> f64 {
    let s = Vector3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]).norm() / 2.0;
    s.atan2((r.trace() - 1.0) / 2.0)
}

#[test]
fn random_targets_are_reached_on_the_paper_arm_and_the_panda() {
    // The generated targets are reachable by construction; the defaults reach 99.9 % of
    // random Panda pose targets and 99.8 % of paper-arm ones (1000 each, see the crate docs).
    // These fixed seeds give targets that are reached: a regression would show here first.
    let arm = Reacher::new(Model::paper_arm(), "hand_tip", ReachOptions::default()).unwrap();
    let panda = panda_reacher(ReachOptions::default());
    for (name, reacher) in [("paper arm", &arm), ("panda", &panda)] {
        for (i, target) in reacher.random_targets(5, 3).unwrap().iter().enumerate() {
            let r = reacher.reach(target).unwrap();
            assert!(r.reached, "{name} target {i}: {r:?}");
            assert!(r.within_limits && r.position_error_m <= 1e-4 && r.orientation_error_rad.unwrap() <= 1e-3);
            assert!(r.evaluations > 0 && r.attempts >= 1 && r.micros > 0.0);
        }
    }
}

#[test]
fn the_final_posture_reproduces_the_reported_errors_by_dh_kinematics() {
    let reacher = panda_reacher(ReachOptions::default());
    let model = reacher.model().clone();
    for target in reacher.random_targets(10, 21).unwrap() {
        let r = reacher.reach(&target).unwrap();
        let t = panda_dh(&r.q);
        let p = Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)]);
        let rot: Matrix3<f64> = t.fixed_view::<3, 3>(0, 0).into_owned();
        let position_error = (p - target.target_position()).norm();
        let orientation_error = angle(&(target.target_rotation().unwrap().matrix().transpose() * rot));
        // Two double-precision FKs of one posture agree to ~1e-15 m per link (the URDF holds
        // the DH numbers as shortest decimals); 1e-12 leaves room and still catches any
        // error that matters against the 1e-4 m / 1e-3 rad tolerances.
        assert!((position_error - r.position_error_m).abs() < 1e-12, "{position_error} vs {}", r.position_error_m);
        let reported = r.orientation_error_rad.unwrap();
        assert!((orientation_error - reported).abs() < 1e-12, "{orientation_error} vs {reported}");
        let inside = model.variables().iter().zip(&r.q).all(|(v, x)| {
            let l = v.limits.unwrap();
            l.lower <= *x && *x <= l.upper
        });
        assert_eq!(inside, r.within_limits);
        assert_eq!(r.reached, inside && position_error <= 1e-4 && orientation_error <= 1e-3);
    }
}

#[test]
fn an_unreachable_target_reports_its_residual() {
    // The paper arm's links add up to l1 + l2 + l3 = 1.24 m from the shoulder at the base
    // origin, so a target 3 m away is missed by at least 3 − 1.24 m (triangle inequality:
    // exact bound). The arm stretches toward it: only the elbow barrier (within
    // range/γ = 0.005 rad of its straight limit) keeps it from full extension, and a bend of
    // ε costs ≈ l1·l2/(l1 + l2)·ε²/2 ≪ 1 mm of reach, so 1 mm above the bound is generous.
    let options = ReachOptions { mode: Mode::Position, attempts: 2, ..ReachOptions::default() };
    let reacher = Reacher::new(Model::paper_arm(), "hand_tip", options).unwrap();
    let reach = pmp_chain::PAPER_L1 + pmp_chain::PAPER_L2 + pmp_chain::PAPER_L3;
    let target = Target::position(Vector3::new(3.0, -1.0, 1.0).normalize() * 3.0).unwrap();
    let r = reacher.reach(&target).unwrap();
    assert!(!r.reached);
    assert_eq!(r.attempts, 2, "every attempt runs for an unreachable target");
    assert!(r.orientation_error_rad.is_none());
    let bound = 3.0 - reach;
    assert!(r.position_error_m >= bound - 1e-12 && r.position_error_m <= bound + 1e-3, "{}", r.position_error_m);
}

#[test]
fn bad_inputs_are_typed_errors() {
    let p = Vector3::new(0.3, 0.1, 0.5);
    let r = *nalgebra::Rotation3::from_euler_angles(0.1, 0.2, 0.3).matrix();
    assert!(matches!(Target::position(Vector3::new(f64::NAN, 0.0, 0.0)), Err(TargetError::NonFinitePosition(_))));
    assert!(matches!(Target::pose(p, r * 2.0), Err(TargetError::Rotation(NotRotation::NotOrthonormal { .. }))));
    assert!(matches!(Target::pose(p, -r), Err(TargetError::Rotation(NotRotation::Reflection { .. }))));
    assert_eq!(TargetError::Rotation(NotRotation::NonFinite).field(), "rotation");

    let start = ReachOptions { start: Start::Posture(vec![0.0; 3]), ..ReachOptions::default() };
    let e = Reacher::new(panda(), "panda_link8", start).unwrap_err();
    assert_eq!(e, ReachError::Start(ChainError::DofMismatch { expected: 7, got: 3 }));
    assert!(e.to_string().contains("7 degrees of freedom"), "{e}");
    let nan_start = ReachOptions { start: Start::Posture(vec![f64::NAN; 7]), ..ReachOptions::default() };
    assert!(matches!(
        Reacher::new(panda(), "panda_link8", nan_start),
        Err(ReachError::Start(ChainError::NonFiniteConfiguration { index: 0, .. }))
    ));
    assert!(matches!(Reacher::new(panda(), "no_such_link", ReachOptions::default()), Err(ReachError::Tip(_))));
    let bad = |options: ReachOptions| Reacher::new(panda(), "panda_link8", options).unwrap_err();
    let gains = Gains { k2: -1.0, ..TUNED_GAINS };
    assert!(matches!(
        bad(ReachOptions { gains, ..ReachOptions::default() }),
        ReachError::Option(OptionError { name: "k2", .. })
    ));
    let gains = Gains { gamma: f64::INFINITY, ..TUNED_GAINS };
    assert!(matches!(
        bad(ReachOptions { gains, ..ReachOptions::default() }),
        ReachError::Option(OptionError { name: "gamma", .. })
    ));
    assert!(matches!(bad(ReachOptions { attempts: 0, ..ReachOptions::default() }), ReachError::Option(_)));
    assert!(matches!(bad(ReachOptions { duration: 0.0, ..ReachOptions::default() }), ReachError::Option(_)));
    let integrator = Integrator::Adaptive { tolerance: f64::NAN };
    assert!(matches!(bad(ReachOptions { integrator, ..ReachOptions::default() }), ReachError::Option(_)));

    // Pose mode needs a rotation; position mode ignores a missing one.
    let pose = panda_reacher(ReachOptions::default());
    assert_eq!(pose.reach(&Target::position(p).unwrap()), Err(ReachError::MissingRotation));
    let position = panda_reacher(ReachOptions { mode: Mode::Position, ..ReachOptions::default() });
    assert!(position.reach(&Target::position(p).unwrap()).is_ok());
}

/// Everything but the wall time, bit for bit.
fn same(a: &ReachResult, b: &ReachResult) -> bool {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    a.reached == b.reached
        && bits(&a.q) == bits(&b.q)
        && a.position_error_m.to_bits() == b.position_error_m.to_bits()
        && a.orientation_error_rad.map(f64::to_bits) == b.orientation_error_rad.map(f64::to_bits)
        && a.within_limits == b.within_limits
        && a.evaluations == b.evaluations
        && a.attempts == b.attempts
}

#[test]
fn parallel_batches_equal_sequential_reaches_bit_for_bit() {
    let reacher = panda_reacher(ReachOptions::default());
    let targets = reacher.random_targets(24, 5).unwrap();
    let sequential = reacher.reach_sequential(&targets);
    let parallel = with_threads(2, || reacher.reach_all(&targets)).unwrap();
    let single = with_threads(1, || reacher.reach_all(&targets)).unwrap();
    for (i, ((s, p), o)) in sequential.iter().zip(&parallel).zip(&single).enumerate() {
        let (s, p, o) = (s.as_ref().unwrap(), p.as_ref().unwrap(), o.as_ref().unwrap());
        assert!(same(s, p) && same(s, o), "target {i}: {s:?} vs {p:?} vs {o:?}");
    }
}

#[test]
fn run_batch_equals_one_simulation_at_a_time() {
    let reacher = Reacher::new(Model::paper_arm(), "hand_tip", ReachOptions::default()).unwrap();
    let targets = reacher.random_targets(6, 8).unwrap();
    let integrator = reacher.options().integrator;
    let options = RunOptions { record_interval: None, ..RunOptions::default() };
    let scenes = targets.iter().map(|t| reacher.scene(t).unwrap()).collect();
    let batch = with_threads(2, || run_batch(scenes, integrator, &options)).unwrap();
    for (t, b) in targets.iter().zip(batch) {
        let one = Simulation::new(reacher.scene(t).unwrap(), integrator).unwrap().run(&options).unwrap();
        let (b, one) = (b.unwrap().report, one.report);
        // Whole reports cannot be compared with ==: PoseField's error of an exactly reached pose
        // is acos(1 + ε) = NaN (see the crate notes). Posture and counters say it all.
        let bits = |q: &[f64]| q.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&b.bodies[0].q), bits(&one.bodies[0].q));
        assert_eq!(b.stats, one.stats);
    }
}

#[test]
fn random_targets_are_the_tip_pose_at_postures_inside_the_limits() {
    // Same seed, same targets; each is the FK of a posture drawn inside the limits, so the
    // target's position lies within the Panda's reach (≈ 1.19 m from the shoulder at 0.333 m).
    let model = panda();
    let tip = model.frame_id("panda_link8").unwrap();
    let a = random_reachable_targets(&model, tip, 50, 9).unwrap();
    assert_eq!(a, random_reachable_targets(&model, tip, 50, 9).unwrap());
    assert_ne!(a, random_reachable_targets(&model, tip, 50, 10).unwrap());
    let shoulder = Vector3::new(0.0, 0.0, 0.333);
    for t in &a {
        assert!((t.target_position() - shoulder).norm() < 0.316 + 0.0825 + 0.0825 + 0.384 + 0.088 + 0.107 + 1e-9);
        let r = t.target_rotation().unwrap();
        assert!((r.matrix().transpose() * r.matrix() - Matrix3::identity()).amax() < 1e-14);
    }
    // A posture generated the same way reproduces the first target through Data.
    let mut rng = SplitMix64::new(9);
    let q: Vec<f64> = model
        .variables()
        .iter()
        .map(|v| {
            let l = v.limits.unwrap();
            l.lower + (l.upper - l.lower) * rng.next_f64()
        })
        .collect();
    let mut data = Data::new(&model);
    data.update(&model, &q).unwrap();
    assert_eq!(data.frame_pose(tip).translation.vector, a[0].target_position());
}

#[test]
fn at_least_995_permille_of_random_panda_pose_targets_are_reached() {
    // The target: ≥ 99.5 % of random reachable Panda pose targets from mid-range,
    // reached inside the joint limits. The defaults reach 999/1000 (seed 1), 999 (seed 2) and
    // 1000 (seed 3); this checks 1000 targets of a seed they were not tuned on (1000 reached
    // when written; at most 5 misses allowed). Runtime: ≈ 1 s in the test profile on 2 cores.
    let reacher = panda_reacher(ReachOptions::default());
    let targets = reacher.random_targets(1000, 17).unwrap();
    let results = reacher.reach_all(&targets);
    let summary = Summary::of(&results);
    assert_eq!(summary.errors, 0);
    assert!(summary.success_rate >= 0.995, "{summary:?}");
    for r in results.iter().flatten().filter(|r| r.reached) {
        assert!(r.within_limits);
    }
}

#[test]
fn hard_targets_cost_a_few_gestures_not_dozens() {
    // The tail of the cost, in evaluations (deterministic, so not a timing): restarts from the
    // library postures nearest each target put the 95th percentile at 5.4–6.8× the median on
    // 300–1000 random Panda pose targets (six seeds); fresh restarts alone, at 14.6–23.4×.
    // 9× lies between the two, above the sampling spread of a 95th percentile over 300 targets.
    let reacher = panda_reacher(ReachOptions::default());
    let targets = reacher.random_targets(300, 5).unwrap();
    let results = reacher.reach_all(&targets);
    let mut evaluations: Vec<usize> = results.iter().map(|r| r.as_ref().unwrap().evaluations).collect();
    assert!(results.iter().all(|r| r.as_ref().unwrap().reached), "every target reached");
    evaluations.sort_unstable();
    let (median, p95) = (evaluations[150], evaluations[285]);
    assert!(p95 <= 9 * median, "p95 {p95} evaluations against a median of {median}");
}
