//! The observer's own reach is recognised, its timing recovered; noise; every bad input gets its
//! typed error; CSV and JSON parsing; the covert path's table against a finely recorded and a
//! real-time run (time-scale invariance).

use std::sync::Arc;

use nalgebra::Vector3;
use pmp_chain::Model;
use pmp_field::{Gains, PositionField, RangeOfMotion};
use pmp_intent::evaluation::Random;
use pmp_intent::{
    HandPath, IntentError, IntentOptions, MIN_SAMPLES, Observation, Observer, PATH_INTERVALS, covert_path,
    parse_candidates,
};
use pmp_synergy::{Gate, Integrator, RunOptions, Scene, Simulation};

const START: [f64; 7] = [0.3, 0.4, 0.6, 1.2, 0.0, 0.1, 0.0];

fn observer(options: IntentOptions) -> Observer {
    Observer::new(Model::paper_arm(), "hand_tip", options).unwrap()
}

/// Six goals around the start hand, 18–40 cm away and ≥ 10 cm apart.
fn goals(observer: &Observer) -> Vec<Vector3<f64>> {
    let h = observer.hand(&START).unwrap();
    [[0.25, 0.1, -0.1], [-0.2, 0.15, 0.0], [0.0, -0.25, 0.15], [0.1, 0.3, 0.2], [-0.15, -0.1, -0.25], [0.3, -0.2, 0.1]]
        .iter()
        .map(|d| h + Vector3::from(*d))
        .collect()
}

/// A real-time PMP reach of the paper arm (the observer's own gains, from START): gate
/// Γ(onset, T), sampled every 10 ms from `clock` on, up to onset + fraction·T, with noise.
fn own_reach(goal: Vector3<f64>, onset: f64, duration: f64, fraction: f64, noise: f64, seed: u64) -> Observation {
    let model = Arc::new(Model::paper_arm());
    let tip = model.frame_id("hand_tip").unwrap();
    let mut scene = Scene::new();
    let body = scene.add_body("partner", model, START.to_vec()).unwrap();
    let gate = scene.add_gate(Gate::terminal(onset, duration).unwrap());
    let g = Gains::PAPER;
    scene.add_field(body, gate, PositionField::reach(tip, goal, gate, g.k1, g.k2).unwrap()).unwrap();
    scene.add_field(body, gate, RangeOfMotion::new(g.k_rom, g.gamma).unwrap()).unwrap();
    let until = onset + fraction * duration;
    let options = RunOptions { until: Some(until), record_interval: Some(0.01), ..RunOptions::default() };
    let record = Simulation::new(scene, Integrator::default()).unwrap().run(&options).unwrap().record;
    let mut rng = Random::new(seed);
    let (mut t, mut x) = (Vec::new(), Vec::new());
    for (ti, xi) in record.times().iter().zip(record.task_values(0)) {
        // The run's end may repeat the last record time.
        if t.last().is_some_and(|&last| ti + 3.0 <= last) {
            continue;
        }
        // The CSV clock need not start at the onset, nor at 0: shift it by 3 s.
        t.push(ti + 3.0);
        x.push(xi + Vector3::new(rng.normal(), rng.normal(), rng.normal()) * noise);
    }
    Observation::new(t, x).unwrap()
}

#[test]
fn the_observers_own_reach_is_ranked_first_and_its_timing_recovered() {
    let observer = observer(IntentOptions::default());
    let goals = goals(&observer);
    // Recovery tolerances. The hand leaves its start like 10 D τ³ (minimum jerk): with σ = 2 mm
    // and D ≈ 0.3 m it is indistinguishable from rest until τ ≈ (σ/(10 D))^⅓ ≈ 0.09, so the onset
    // is pinned only by the shape of what follows, and t₀ trades off against T (a later onset
    // with a shorter T). The scatter is noise, not bias: over 4 noise seeds per case, the fits
    // fall within ±4 % of T and ±14 ms of t₀ (mean ≈ 0), the worst seed seen at 6.8 % and 20 ms
    // (T = 0.8 s, 40 % observed: 32 samples). Allowed: 10 % and 30 ms, 1.5× that worst.
    let cases = [(0, 0.05, 1.2, 0.5), (2, 0.0, 0.8, 0.4), (3, 0.08, 1.5, 0.6), (5, 0.03, 1.0, 0.5)];
    for (seed, (k, onset, duration, fraction)) in cases.into_iter().enumerate() {
        let observed = own_reach(goals[k], onset, duration, fraction, 0.002, seed as u64);
        let r = observer.rank(&observed, &goals, Some(&START)).unwrap();
        let case = format!("goal {k}, T = {duration}, onset {onset}: {r:?}");
        assert_eq!(r.best, k, "{case}");
        assert!(r.posterior[k] > 0.95, "{case}");
        assert!((r.posterior.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{case}");
        assert!((r.duration_s[k] - duration).abs() < 0.1 * duration, "{case}");
        assert!((r.onset_s[k] - (onset + 3.0)).abs() < 0.03, "{case}");
        assert!(r.log_likelihood.iter().all(|l| l.is_finite()) && r.micros > 0.0, "{case}");
    }
}

#[test]
fn an_inferred_start_posture_puts_the_hand_at_the_first_sample() {
    let observer = observer(IntentOptions::default());
    let goals = goals(&observer);
    let observed = own_reach(goals[1], 0.05, 1.0, 0.5, 0.002, 9);
    let r = observer.rank(&observed, &goals, None).unwrap();
    assert_eq!(r.best, 1, "{r:?}");
    // The covert reach meets its target to 1e-4 m (pmp-reach's tolerance).
    let hand = observer.hand(&r.start).unwrap();
    assert!((hand - observed.positions()[0]).norm() < 2e-4, "{hand} vs {}", observed.positions()[0]);
}

#[test]
fn noise_robustness() {
    let goals = goals(&observer(IntentOptions::default()));
    // Noise-free, and 2.5× the default noise (the observer is told σ).
    for (noise, told) in [(0.0, 0.002), (0.005, 0.005)] {
        let observer = observer(IntentOptions { noise: told, ..IntentOptions::default() });
        for (seed, k) in [(1, 4), (2, 0), (3, 3)] {
            let observed = own_reach(goals[k], 0.04, 1.1, 0.5, noise, seed);
            let r = observer.rank(&observed, &goals, Some(&START)).unwrap();
            assert_eq!(r.best, k, "σ = {noise}: {r:?}");
            assert!(r.posterior[k] > 0.9, "σ = {noise}: {r:?}");
        }
    }
    // Coarser noise flattens the posterior: the same reach seen with σ = 5 mm is less certain
    // than with 2 mm (the likelihood's scale is 1/σ²).
    let sharp = observer(IntentOptions::default());
    let blurred = observer(IntentOptions { noise: 0.005, ..IntentOptions::default() });
    let clean = own_reach(goals[2], 0.04, 1.1, 0.3, 0.0, 0);
    let a = sharp.rank(&clean, &goals, Some(&START)).unwrap();
    let b = blurred.rank(&clean, &goals, Some(&START)).unwrap();
    let entropy = |p: &[f64]| -p.iter().filter(|&&x| x > 0.0).map(|x| x * x.ln()).sum::<f64>();
    assert!(entropy(&b.posterior) > entropy(&a.posterior), "{a:?} {b:?}");
}

#[test]
fn single_and_multi_thread_rankings_agree() {
    let goals = goals(&observer(IntentOptions::default()));
    let observed = own_reach(goals[3], 0.02, 0.9, 0.5, 0.002, 4);
    let one = observer(IntentOptions { parallel: false, ..IntentOptions::default() });
    let many = observer(IntentOptions { parallel: true, ..IntentOptions::default() });
    let (a, b) = (one.rank(&observed, &goals, None).unwrap(), many.rank(&observed, &goals, None).unwrap());
    // Each candidate's gesture and fit is a pure function of its inputs: bit for bit.
    assert_eq!(a.log_likelihood, b.log_likelihood);
    assert_eq!(a.duration_s, b.duration_s);
}

#[test]
fn the_covert_path_matches_a_fine_record_and_a_real_time_run() {
    let model = Arc::new(Model::paper_arm());
    let tip = model.frame_id("hand_tip").unwrap();
    // A reachable goal: the hand at another posture.
    let goal = Observer::new(model.clone(), "hand_tip", IntentOptions::default())
        .unwrap()
        .hand(&[0.1, 0.6, 0.9, 0.8, 0.1, 0.0, 0.2])
        .unwrap();
    let path = covert_path(&model, tip, &START, goal, &Gains::PAPER, 1e-5).unwrap();
    assert_eq!(path.points().len(), PATH_INTERVALS + 1);
    let run = |onset: f64, duration: f64, interval: f64, tolerance: f64| {
        let mut scene = Scene::new();
        let body = scene.add_body("arm", model.clone(), START.to_vec()).unwrap();
        let gate = scene.add_gate(Gate::terminal(onset, duration).unwrap());
        scene.add_field(body, gate, PositionField::reach(tip, goal, gate, 1.0, 50.0).unwrap()).unwrap();
        scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
        let options = RunOptions { record_interval: Some(interval), ..RunOptions::default() };
        let integrator = Integrator::Adaptive { tolerance };
        Simulation::new(scene, integrator).unwrap().run(&options).unwrap().record
    };
    // 0.2 mm = 10 % of the default σ; the measured deviations are ~0.08 mm, the free-stepping
    // integrator's error at 1e-5 rad (the interpolation adds ~1e-8 m).
    let fine = run(0.0, 1.0, 0.001, 1e-7);
    for (t, x) in fine.times().iter().zip(fine.task_values(0)) {
        assert!((path.at(*t) - x).norm() < 2e-4, "τ = {t}: {} vs {x}", path.at(*t));
    }
    // Time-scale invariance: a gesture of another duration and onset, in real time, lies on the
    // same path at τ = (t − t₀)/T, and sits at its start before the onset.
    let other = run(0.07, 1.3, 0.01, 1e-7);
    for (t, x) in other.times().iter().zip(other.task_values(0)) {
        assert!((path.at((t - 0.07) / 1.3) - x).norm() < 2e-4, "t = {t}");
    }
    assert_eq!(path.at(-0.5), path.start());
    assert_eq!(path.at(1.5), path.end());
    assert!((path.end() - goal).norm() < 1e-4, "the gesture ends at its goal at the deadline");
}

#[test]
fn csv_parsing() {
    let text = "t_s,x,y,z\r\n0.0, 0.1,0.2,0.3\n\n0.01,0.1,0.2,0.31\n 0.02 ,1e-1,0.2,0.32\n";
    let o = Observation::from_csv(text).unwrap();
    assert_eq!(o.times(), [0.0, 0.01, 0.02]);
    assert_eq!(o.positions()[2], Vector3::new(0.1, 0.2, 0.32));
    // Full precision both ways.
    let o = Observation::new(vec![0.1, 0.2 + 1e-17], vec![Vector3::new(1.0 / 3.0, -2e-9, 7.0); 2]).unwrap();
    assert_eq!(Observation::from_csv(&o.to_csv()).unwrap(), o);
}

#[test]
fn csv_errors_name_the_line() {
    let cases: [(&str, IntentError); 8] = [
        ("", IntentError::Empty),
        ("t_s,x,y,z\n", IntentError::Empty),
        ("time,x,y,z\n0,0,0,0\n", IntentError::Header { line: 1, found: "time,x,y,z".into() }),
        ("t_s,x,y,z\n0,0,0,0\n0.1,0,0\n", IntentError::Columns { line: 3, found: 3 }),
        ("t_s,x,y,z\n0,0,0,0\n\n0.1,0,abc,0\n", IntentError::NotANumber { line: 4, column: "y", text: "abc".into() }),
        ("t_s,x,y,z\n0,0,0,NaN\n", IntentError::NonFinite { line: 2, column: "z", value: f64::NAN }),
        (
            "t_s,x,y,z\n0,0,0,0\n0.1,0,0,0\n0.1,0,0,0\n",
            IntentError::TimeNotIncreasing { line: 4, t: 0.1, previous: 0.1 },
        ),
        ("t_s,x,y,z\n0,0,0,0\n-1,0,0,0\n", IntentError::TimeNotIncreasing { line: 3, t: -1.0, previous: 0.0 }),
    ];
    for (text, expected) in cases {
        let e = Observation::from_csv(text).unwrap_err();
        // NaN ≠ NaN: compare the messages, which carry every field.
        assert_eq!(e.to_string(), expected.to_string(), "{text:?}");
    }
    let e = Observation::from_csv("t_s,x,y,z\n0,0,inf,0\n").unwrap_err();
    assert!(matches!(e, IntentError::NonFinite { line: 2, column: "y", .. }), "{e}");
    assert!(Observation::from_csv("t_s,x,y,z\n0,0,0,0\n0.1,0,0,0,5\n").unwrap_err().to_string().contains("line 3"));
    // The same checks on values given directly.
    assert!(matches!(Observation::new(vec![0.0], vec![]), Err(IntentError::Lengths { times: 1, positions: 0 })));
    assert!(matches!(Observation::new(vec![], vec![]), Err(IntentError::Empty)));
    let e = Observation::new(vec![0.0, f64::NAN], vec![Vector3::zeros(); 2]).unwrap_err();
    assert!(matches!(e, IntentError::NonFinite { line: 3, column: "t_s", .. }), "{e}");
}

#[test]
fn candidates_parsing_and_errors() {
    let goals = parse_candidates("[[0.1, 0.2, 0.3], [1, -2, 3e-1]]").unwrap();
    assert_eq!(goals, [Vector3::new(0.1, 0.2, 0.3), Vector3::new(1.0, -2.0, 0.3)]);
    for (text, needle) in [
        ("[[0.1, 0.2, 0.3]", "invalid JSON"),
        ("{\"a\": 1}", "expected a JSON list"),
        ("[[0.1, 0.2]]", "[0]: expected [x, y, z]"),
        ("[[0, 0, 0], [0.1, \"y\", 0.3]]", "[1][1]: expected a number"),
        ("[[0, 0, 1e999]]", "invalid JSON"),
    ] {
        let e = parse_candidates(text).unwrap_err();
        assert!(matches!(e, IntentError::Candidates(_)) && e.to_string().contains(needle), "{text}: {e}");
    }
    assert_eq!(parse_candidates("[]"), Err(IntentError::NoCandidates));
}

#[test]
fn bad_inputs_get_typed_errors() {
    let observer = observer(IntentOptions::default());
    let goals = goals(&observer);
    let observed = own_reach(goals[0], 0.05, 1.0, 0.5, 0.002, 1);
    let short = observed.prefix(MIN_SAMPLES - 1);
    assert_eq!(
        observer.rank(&short, &goals, None).unwrap_err(),
        IntentError::TooFewSamples { got: MIN_SAMPLES - 1, needed: MIN_SAMPLES }
    );
    assert_eq!(observer.rank(&observed, &[], None).unwrap_err(), IntentError::NoCandidates);
    let mut bad = goals.clone();
    bad[2].y = f64::INFINITY;
    assert!(matches!(observer.rank(&observed, &bad, None), Err(IntentError::NonFiniteCandidate { index: 2, .. })));
    assert_eq!(
        observer.rank(&observed, &goals, Some(&START[..6])).unwrap_err(),
        IntentError::Start(pmp_chain::ChainError::DofMismatch { expected: 7, got: 6 })
    );
    let mut nan = START;
    nan[3] = f64::NAN;
    assert!(matches!(
        observer.rank(&observed, &goals, Some(&nan)),
        Err(IntentError::Start(pmp_chain::ChainError::NonFiniteConfiguration { index: 3, .. }))
    ));
    assert!(matches!(
        Observer::new(Model::paper_arm(), "finger", IntentOptions::default()),
        Err(IntentError::Tip(pmp_chain::ChainError::UnknownFrame(_)))
    ));
    for options in [
        IntentOptions { noise: 0.0, ..IntentOptions::default() },
        IntentOptions { model_error: -0.1, ..IntentOptions::default() },
        IntentOptions { durations: (2.0, 1.0), ..IntentOptions::default() },
        IntentOptions { grid: (1, 8), ..IntentOptions::default() },
    ] {
        let e = Observer::new(Model::paper_arm(), "hand_tip", options).unwrap_err();
        assert!(matches!(e, IntentError::Option(_)), "{e}");
    }
    // A covert gesture that fails: from a start far outside the joint ranges (40 rad of
    // shoulder yaw), the range-of-motion barrier's torque (e^300, clamped) stalls the steps.
    let mut far = START;
    far[0] = 40.0;
    match observer.rank(&observed, &goals, Some(&far)) {
        Err(IntentError::Gesture { candidate: 0, .. }) => {}
        other => panic!("expected a failed gesture toward candidate 0, got {other:?}"),
    }
    // The first observed position out of the observer's reach (2 m from the shoulder; the arm
    // is 1.24 m long).
    let t: Vec<f64> = (0..6).map(|i| i as f64 * 0.01).collect();
    let away = Observation::new(t, vec![Vector3::new(2.0, 0.0, 0.0); 6]).unwrap();
    assert!(matches!(observer.rank(&away, &goals, None), Err(IntentError::StartUnreachable { .. })));
}

#[test]
fn the_straight_path_is_the_minimum_jerk_line() {
    let (a, b) = (Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.4, 0.1, 0.2));
    let path = HandPath::straight(a, b);
    // Linear interpolation of the quintic over 1000 intervals: |error| ≤ h²/8 · max|ξ''|·|b − a|
    // with max|ξ''| = 10/√3 (at τ = ½ ∓ √3/6), about 7.2e-7 |b − a|.
    let bound = 1e-6 / 8.0 * 10.0 / 3f64.sqrt() * (b - a).norm() * 1.01;
    for k in 0..=997 {
        let tau = k as f64 / 997.0;
        let exact = a + (b - a) * pmp_synergy::min_jerk(tau);
        assert!((path.at(tau) - exact).norm() <= bound, "τ = {tau}");
    }
    assert_eq!(path.start(), a);
    assert!((path.end() - b).norm() < 1e-15);
}

/// A straight minimum-jerk reach toward `goal` from the START hand: onset 0.05 s, T = 1 s,
/// sampled every 10 ms up to `fraction`, with 2 mm of noise.
fn straight_reach(observer: &Observer, goal: Vector3<f64>, fraction: f64, seed: u64) -> Observation {
    let start = observer.hand(&START).unwrap();
    let mut rng = Random::new(seed);
    let n = ((0.05 + fraction) / 0.01).floor() as usize + 1;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
    let x = t
        .iter()
        .map(|t| {
            let noise = Vector3::new(rng.normal(), rng.normal(), rng.normal()) * 0.002;
            start + (goal - start) * pmp_synergy::min_jerk(t - 0.05) + noise
        })
        .collect();
    Observation::new(t, x).unwrap()
}

#[test]
fn each_family_explains_the_movements_of_its_kind() {
    let o = observer(IntentOptions::default());
    let goals = goals(&o);
    for k in 0..goals.len() {
        // A straight reach: ranked right, and explained mostly by the straight family.
        let straight = o.rank(&straight_reach(&o, goals[k], 0.5, 10 + k as u64), &goals, Some(&START)).unwrap();
        assert_eq!(straight.best, k, "{straight:?}");
        assert!(straight.straight_share[k] > 0.5, "goal {k}: {:?}", straight.straight_share);
        // The observer's own reach: ranked right, and explained mostly by its own gesture.
        let own = o.rank(&own_reach(goals[k], 0.05, 1.0, 0.5, 0.002, 20 + k as u64), &goals, Some(&START)).unwrap();
        assert_eq!(own.best, k, "{own:?}");
        assert!(own.straight_share[k] < 0.5, "goal {k}: {:?}", own.straight_share);
    }
    // Without the straight family, the shares are 0 and the likelihood is the own gesture's.
    let own_only = observer(IntentOptions { straight_paths: false, ..IntentOptions::default() });
    let r = own_only.rank(&own_reach(goals[0], 0.05, 1.0, 0.5, 0.002, 7), &goals, Some(&START)).unwrap();
    assert!(r.straight_share.iter().all(|&s| s == 0.0));
}

#[test]
fn the_calibration_error_is_the_weighted_gap_between_accuracy_and_confidence() {
    use pmp_intent::evaluation::calibration_error;
    // Bin [0.9, 1]: 10 rankings at 0.95, 9 right: |0.9 − 0.95| on 10 of 12. Bin [0.5, 0.6): 2 at
    // 0.55, 1 right: |0.5 − 0.55| on 2 of 12. ECE = (10·0.05 + 2·0.05)/12 = 0.05.
    let mut pairs = vec![(0.95, true); 9];
    pairs.push((0.95, false));
    pairs.extend([(0.55, true), (0.55, false)]);
    assert!((calibration_error(&pairs) - 0.05).abs() < 1e-12);
    // Right as often as it says: 0; always sure and always wrong: 1.
    assert!(calibration_error(&[(0.25, true), (0.25, false), (0.25, false), (0.25, false)]).abs() < 1e-12);
    assert!((calibration_error(&[(1.0, false); 5]) - 1.0).abs() < 1e-12);
    assert_eq!(calibration_error(&[]), 0.0);
}

#[test]
fn a_stream_follows_the_ranking_from_scratch_sample_by_sample() {
    let o = observer(IntentOptions { parallel: false, ..IntentOptions::default() });
    let goals = goals(&o);
    let observed = own_reach(goals[2], 0.05, 1.0, 0.6, 0.002, 31);
    let mut stream = o.stream(&goals, Some(&START)).unwrap();
    let (t, x) = (observed.times(), observed.positions());
    let mut worst: f64 = 0.0;
    for i in 0..t.len() {
        let got = stream.push(t[i], x[i]).unwrap().cloned();
        let n = i + 1;
        if n < MIN_SAMPLES {
            assert!(got.is_none(), "{n} samples: no ranking yet");
            continue;
        }
        let got = got.unwrap();
        // The same samples ranked from scratch (grid search and all).
        let scratch = o.rank(&observed.prefix(n), &goals, Some(&START)).unwrap();
        let mut sorted = scratch.posterior.clone();
        sorted.sort_by(|a, b| b.total_cmp(a));
        // Where the ranking is decided (a margin of 0.1), the stream decides the same.
        if sorted[0] - sorted[1] > 0.1 {
            assert_eq!(got.best, scratch.best, "{n} samples: {got:?} vs {scratch:?}");
        }
        let diff = got.posterior.iter().zip(&scratch.posterior).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        worst = worst.max(diff);
    }
    // From 32 samples on, a push refits the leader and one other candidate by a Newton step
    // from their last optima and advances the rest at theirs: the posteriors stay within 0.01
    // of the grid search's (0.005 measured). (Refitting from the start, at 13 samples, they
    // differed by 0.07 and ranked another candidate first: T is barely constrained then, and a
    // refit stays in a local optimum; refitting one candidate per push in turn, the leader's
    // optimum five samples old, 0.078.)
    assert!(worst < 0.01, "largest posterior difference {worst}");
    assert_eq!(stream.ranking().unwrap().best, 2);
    assert_eq!(stream.observation().unwrap().len(), t.len());
}

#[test]
fn a_stream_refuses_bad_samples_and_keeps_what_it_had() {
    let o = observer(IntentOptions::default());
    let goals = goals(&o);
    let mut stream = o.stream(&goals, Some(&START)).unwrap();
    let h = o.hand(&START).unwrap();
    for i in 0..MIN_SAMPLES {
        stream.push(0.01 * i as f64, h).unwrap();
    }
    let before = stream.clone().ranking().cloned();
    let nan = stream.push(1.0, Vector3::new(f64::NAN, 0.0, 0.0)).unwrap_err();
    assert!(matches!(nan, IntentError::NonFinite { column: "x", .. }), "{nan}");
    let late = stream.push(0.0, h).unwrap_err();
    assert!(matches!(late, IntentError::TimeNotIncreasing { .. }), "{late}");
    assert_eq!(stream.observation().unwrap().len(), MIN_SAMPLES);
    assert_eq!(stream.ranking().cloned(), before);
    // Candidates: one is nothing to choose between, two at the same place are one goal.
    assert_eq!(o.stream(&goals[..1], None).unwrap_err(), IntentError::OneCandidate);
    let twice = [goals[0], goals[1], goals[0] + Vector3::new(1e-4, 0.0, 0.0)];
    assert!(matches!(
        o.stream(&twice, None).unwrap_err(),
        IntentError::DuplicateCandidates { first: 0, second: 2, .. }
    ));
    assert_eq!(parse_candidates("[[0, 0, 0]]"), Err(IntentError::OneCandidate));
}

#[test]
fn the_velocity_baseline_picks_the_candidate_a_straight_line_heads_for() {
    let o = observer(IntentOptions::default());
    let goals = goals(&o);
    for (k, goal) in goals.iter().enumerate() {
        // A straight minimum-jerk reach toward each candidate, 2 mm of noise, 30 % observed: the
        // velocity at the last samples points at it.
        let observed = straight_reach(&o, *goal, 0.3, 40 + k as u64);
        assert_eq!(pmp_intent::evaluation::velocity_baseline(&observed, &goals), k);
    }
    // A hand at rest has no direction: the baseline still answers, with a valid index.
    let h = o.hand(&START).unwrap();
    let still = Observation::new((0..6).map(|i| i as f64 * 0.01).collect(), vec![h; 6]).unwrap();
    assert!(pmp_intent::evaluation::velocity_baseline(&still, &goals) < goals.len());
}
