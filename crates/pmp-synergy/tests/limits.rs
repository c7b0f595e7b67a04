//! Rate limits: their measurement against closed forms, and gestures re-timed to keep them,
//! checked by differences computed here, independently of the library's.

use nalgebra::Vector3;
use pmp_chain::Model;
use pmp_field::{Gating, PositionField, RangeOfMotion};
use pmp_synergy::{
    BodySample, Gate, LimitKind, RateLimits, Record, RunOptions, Sample, Scene, Simulation, SynergyError, Timing,
    limit_use, min_jerk,
};

const Q0_DEG: [f64; 7] = [0.0, 0.0, 0.0, 30.0, 0.0, 0.0, 0.0];

/// The paper arm reaching 0.6 m in 1 s, with the rate limits given.
fn reach(limits: RateLimits) -> Simulation {
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    let q0: Vec<f64> = Q0_DEG.iter().map(|d| d.to_radians()).collect();
    let mut scene = Scene::new();
    let body = scene.add_body("arm", arm, q0).unwrap();
    scene.set_limits(body, limits).unwrap();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
    let goal = Vector3::new(-0.1, -0.45, 0.1);
    scene.add_field(body, gate, PositionField::reach(hand, goal, gate, 1.0, 50.0).unwrap()).unwrap();
    scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
    Simulation::new(scene, Default::default()).unwrap()
}

/// Peak |q̇|, |q̈|, |jerk| per joint by central differences of an evenly sampled record (held at
/// rest before and after): what a user checks a record with.
fn peaks(record: &Record) -> [Vec<f64>; 3] {
    let q: Vec<&[f64]> = record.samples.iter().map(|s| s.bodies[0].q.as_slice()).collect();
    let h = record.samples[1].t - record.samples[0].t;
    let n = q.len() as isize;
    let at = |k: isize, j: usize| q[k.clamp(0, n - 1) as usize][j];
    let dof = q[0].len();
    let mut out = [vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]];
    for k in 0..n {
        for j in 0..dof {
            let v = (at(k + 1, j) - at(k - 1, j)) / (2.0 * h);
            let a = (at(k + 1, j) - 2.0 * at(k, j) + at(k - 1, j)) / (h * h);
            let jerk = (at(k + 2, j) - 2.0 * at(k + 1, j) + 2.0 * at(k - 1, j) - at(k - 2, j)) / (2.0 * h * h * h);
            for (o, x) in out.iter_mut().zip([v, a, jerk]) {
                o[j] = f64::max(o[j], x.abs());
            }
        }
    }
    out
}

fn options() -> RunOptions {
    RunOptions { record_interval: Some(1e-3), ..RunOptions::default() }
}

#[test]
fn limit_use_of_a_minimum_jerk_joint_matches_its_closed_form() {
    // q(t) = Δ·ξ(t/T): peak q̇ = 15Δ/(8T) at T/2, peak q̈ = 10Δ/(√3 T²) at T(1/2 ± √3/6), peak jerk
    // 60Δ/T³ at both ends. Central differences at h = T/1000 are exact to O(h²) relative in the
    // interior (≤ 1e-5 here). The jerk jumps from 0 at the start: the 4-point stencil first
    // sees it whole at τ = 2h/T, where q''' = 60(1 − 6τ + 6τ²)Δ/T³ is 1.2 % below its peak
    // (bound: 2 %).
    let (delta, duration, h) = (0.8, 1.0, 1e-3);
    let samples: Vec<Sample> = (0..=1000)
        .map(|k| {
            let t = k as f64 * h;
            let q = vec![delta * min_jerk(t / duration)];
            Sample { t, gamma: vec![], sigma: vec![], bodies: vec![BodySample { q, qdot: vec![0.0] }], tasks: vec![] }
        })
        .collect();
    let record = Record { bodies: vec!["joint".into()], fields: vec![], samples };
    let mut model = pmp_chain::ModelBuilder::new("one", "base");
    model.add_joint(pmp_chain::JointSpec::continuous("j", "base", "link")).unwrap();
    let model = model.build().unwrap();
    let limits = RateLimits {
        velocity: Some(vec![1.0]),
        acceleration: Some(vec![2.0]),
        jerk: Some(vec![30.0]),
        effort: None,
        support: None,
        stance: None,
    };
    let uses = limit_use(&record, 0, &model, &limits).unwrap();
    let (v, a, j) = (15.0 * delta / 8.0, 10.0 * delta / 3f64.sqrt(), 60.0 * delta);
    assert_eq!(
        uses.iter().map(|u| u.kind).collect::<Vec<_>>(),
        [LimitKind::Velocity, LimitKind::Acceleration, LimitKind::Jerk]
    );
    assert!((uses[0].peak[0] / v - 1.0).abs() < 1e-5, "{} vs {v}", uses[0].peak[0]);
    assert!((uses[0].at[0] - 0.5).abs() < 1.5e-3);
    assert!((uses[1].peak[0] / a - 1.0).abs() < 1e-5, "{} vs {a}", uses[1].peak[0]);
    assert!((uses[2].peak[0] / j - 1.0).abs() < 2e-2, "{} vs {j}", uses[2].peak[0]);
    // Stretch: velocity by the ratio, acceleration by its square root, jerk by its cube root.
    assert!((uses[0].stretch[0] - v / 1.0).abs() < 1e-4);
    assert!((uses[1].stretch[0] - (a / 2.0).sqrt()).abs() < 1e-4);
    assert!((uses[2].stretch[0] - (uses[2].peak[0] / 30.0).cbrt()).abs() < 1e-12);
}

#[test]
fn a_gesture_too_fast_for_its_limits_ends_late_keeping_them_at_every_sample() {
    // As built, the reach peaks at ~2.6 rad/s on its fastest joint: limits of 1 rad/s,
    // 6 rad/s², 100 rad/s³ all bind.
    let limits = || RateLimits {
        velocity: Some(vec![1.0; 7]),
        acceleration: Some(vec![6.0; 7]),
        jerk: Some(vec![100.0; 7]),
        effort: None,
        support: None,
        stance: None,
    };
    let as_built = reach(limits()).run(&RunOptions { timing: Timing::AsBuilt, ..options() }).unwrap();
    let before = peaks(&as_built.record);
    assert!(before[0].iter().fold(0.0, |m: f64, x| m.max(*x)) > 2.0, "{before:?}");
    let timing = as_built.report.timing.clone().unwrap();
    assert!(!timing.limits_kept && timing.late_s == 0.0);

    let outcome = reach(limits()).run(&options()).unwrap();
    let timing = outcome.report.timing.clone().unwrap();
    assert!(timing.limits_kept, "{timing:?}");
    // Every joint within every limit at every 1 ms sample, by this test's own differences.
    let [v, a, j] = peaks(&outcome.record);
    for joint in 0..7 {
        assert!(
            v[joint] <= 1.0 && a[joint] <= 6.0 && j[joint] <= 100.0,
            "joint {joint}: {} {} {}",
            v[joint],
            a[joint],
            j[joint]
        );
    }
    assert!(timing.late_s > 0.3, "{timing:?}");
    assert!((timing.duration_s - outcome.report.final_time).abs() < 1e-9);
    // On its goal, late: the path is the same, only slower.
    assert!(outcome.report.reached, "{:?}", outcome.report.tasks);
    // The earliest span found from the first run, and the span as run, within 10 %.
    assert!(timing.duration_s <= 1.1 * timing.earliest_s, "{timing:?}");
    let bound = timing.bound_by.unwrap();
    assert_eq!(bound.body, "arm");
    assert!(bound.stretch > 1.0);
    // The hand path of the re-timed gesture is the gesture as built, re-timed: the final
    // postures agree to the integration tolerance.
    let (q1, q2) = (&as_built.report.bodies[0].q, &outcome.report.bodies[0].q);
    assert!(q1.iter().zip(q2).all(|(a, b)| (a - b).abs() < 1e-3), "{q1:?} {q2:?}");
}

#[test]
fn earliest_timing_runs_the_gesture_as_fast_as_its_limits_allow() {
    // As built the reach peaks at 6.3 rad/s: limits of 8 rad/s and 80 rad/s² leave it slack.
    let limits =
        || RateLimits { velocity: Some(vec![8.0; 7]), acceleration: Some(vec![80.0; 7]), ..Default::default() };
    let within = reach(limits()).run(&options()).unwrap().report.timing.unwrap();
    assert!(within.late_s == 0.0 && within.limits_kept, "{within:?}");
    let earliest = reach(limits()).run(&RunOptions { timing: Timing::Earliest, ..options() }).unwrap();
    let t = earliest.report.timing.clone().unwrap();
    println!("within {within:?}\nearliest {t:?}");
    assert!(t.limits_kept && t.duration_s < 0.9 * within.asked_s, "{t:?}");
    let [v, a, _] = peaks(&earliest.record);
    // Close to a limit somewhere: within the 2 % margin and the smoothing of the slow-down.
    let used = (0..7).map(|j| (v[j] / 8.0).max((a[j] / 80.0).sqrt())).fold(0.0, f64::max);
    assert!(used <= 1.0 && used > 0.8, "{used}");
}

#[test]
fn stepping_a_limited_scene_needs_a_fit_and_then_keeps_the_limits() {
    let limits = RateLimits { velocity: Some(vec![1.0; 7]), ..Default::default() };
    let mut sim = reach(limits);
    assert!(matches!(sim.step(1e-3), Err(SynergyError::NotFitted { .. })));
    let timing = sim.fit(&options()).unwrap().unwrap();
    assert!(timing.late_s > 0.0 && sim.time() == 0.0);
    let mut q = vec![sim.q(0).to_vec()];
    while sim.time() < timing.duration_s {
        sim.step(1e-3).unwrap();
        q.push(sim.q(0).to_vec());
    }
    let peak = q.windows(3).flat_map(|w| (0..7).map(move |j| (w[2][j] - w[0][j]).abs() / 2e-3)).fold(0.0, f64::max);
    assert!(peak <= 1.0, "{peak}");
}

#[test]
fn bad_limits_are_refused_naming_the_key() {
    let arm = Model::paper_arm();
    let mut scene = Scene::new();
    let body = scene.add_body("arm", arm, vec![0.0; 7]).unwrap();
    let cases = [
        (RateLimits { velocity: Some(vec![1.0; 6]), ..Default::default() }, "velocity"),
        (
            RateLimits { acceleration: Some(vec![1.0, 1.0, -2.0, 1.0, 1.0, 1.0, 1.0]), ..Default::default() },
            "acceleration[2]",
        ),
        (RateLimits { jerk: Some(vec![f64::NAN; 7]), ..Default::default() }, "jerk[0]"),
        (RateLimits { velocity: Some(vec![0.0; 7]), ..Default::default() }, "velocity[0]"),
        // The paper arm has no inertias: no torque to compare with an effort limit.
        (RateLimits { effort: Some(vec![10.0; 7]), ..Default::default() }, "effort"),
    ];
    for (limits, key) in cases {
        match scene.set_limits(body, limits) {
            Err(SynergyError::Limit { key: k, body, .. }) => assert_eq!((k.as_str(), body.as_str()), (key, "arm")),
            other => panic!("{key}: {other:?}"),
        }
    }
    // ∞ leaves a joint free.
    let free = RateLimits { velocity: Some(vec![f64::INFINITY; 7]), ..Default::default() };
    scene.set_limits(body, free).unwrap();
}

/// The paper arm from Fig. 9's start toward `goal` in 1 s, with a range of motion gated by
/// `gating` and the rate limits given: the outcome, recorded every millisecond.
fn reach_with_rom(goal: Vector3<f64>, gating: Gating, limits: RateLimits) -> pmp_synergy::Outcome {
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    let mut scene = Scene::new();
    let q0 = Q0_DEG.iter().map(|d| d.to_radians()).collect();
    let body = scene.add_body("arm", arm, q0).unwrap();
    scene.set_limits(body, limits).unwrap();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
    scene.add_field(body, gate, PositionField::reach(hand, goal, gate, 1.0, 50.0).unwrap()).unwrap();
    let rom = scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
    scene.set_gating(rom, gating).unwrap();
    Simulation::new(scene, Default::default()).unwrap().run(&options()).unwrap()
}

/// The largest joint speed (rad/s) over the millisecond ending `back` samples before the end.
fn speed_before_end(out: &pmp_synergy::Outcome, back: usize) -> f64 {
    let s = &out.record.samples;
    let k = s.len() - 1 - back;
    (0..7).map(|j| (s[k].bodies[0].q[j] - s[k - 1].bodies[0].q[j]).abs() / 1e-3).fold(0.0, f64::max)
}

#[test]
fn a_paced_barrier_never_makes_the_posture_jump_at_the_deadline() {
    // Fig. 9's goal (the hand at a posture inside every range) with the range of motion on the
    // reach gate. Shared (Eq. 11), the barrier's push along the null space, multiplied by the
    // diverging Γ, moves the posture in the last instant; paced, every joint comes to rest with
    // the hand (q̇ ∝ ξ̇ ∝ (T − t)²).
    let arm = Model::paper_arm();
    let mut data = pmp_chain::Data::new(&arm);
    let goal_q: Vec<f64> = [-10.0, 30.0, 60.0, 70.0, 20.0, 5.0, -10.0].iter().map(|d: &f64| d.to_radians()).collect();
    data.update(&arm, &goal_q).unwrap();
    let goal = data.frame_position(arm.frame_id("hand_tip").unwrap()).coords;
    let shared = reach_with_rom(goal, Gating::Shared, RateLimits::default());
    let paced = reach_with_rom(goal, Gating::Paced, RateLimits::default());
    let (s_last, s_before) = (speed_before_end(&shared, 0), speed_before_end(&shared, 5));
    let (p_last, p_before) = (speed_before_end(&paced, 0), speed_before_end(&paced, 5));
    println!("last ms vs 5 ms before: shared {s_last:.4} / {s_before:.4}, paced {p_last:.5} / {p_before:.5} rad/s");
    // Paced: the last millisecond (mean T − t = 0.5 ms) moves (0.5/5.5)² ≈ 1/120 of what the
    // millisecond 5 ms earlier does; bound 1/10.
    assert!(p_last < 0.1 * p_before, "paced {p_last} vs {p_before}");
    assert!(paced.report.reached && paced.report.within_limits, "{:?}", paced.report.tasks);
    // Shared: faster at the very end than 5 ms before.
    assert!(s_last > s_before, "shared {s_last} vs {s_before}");
}

#[test]
fn a_joint_pushed_against_its_limit_is_held_and_the_landing_slowed_to_its_rates() {
    // Fig. 8's goal, which pushes joints against their ranges: the barrier must hold against
    // the attractor to the deadline. Against a goal under the full Γ a paced barrier would give
    // way by Δq·ln(1/(1 − ξ)) (39 Δq at the integrator's deadline horizon); near its limit each
    // joint takes out of the goal's push the part that presses it there (`Field::yield_push`),
    // so the joint stops where the exponential barrier, e^(depth/Δq), meets the goal's pull at
    // equal weights, K₂|e||J| ≈ 10: depth ≤ Δq·ln 10 ≈ 2.3 Δq. Bound: 3 Δq of the joint with the
    // smallest Δq (Eq. 11's shared gate stays inside: its barrier is as strong as the goal from
    // the start). Measured: 0.000° (1.88° when the whole goal yielded its Γ to the nearest
    // limit, pressing on the others).
    let goal = Vector3::new(-0.1, -0.2, -0.1);
    let shared = reach_with_rom(goal, Gating::Shared, RateLimits::default());
    let paced = reach_with_rom(goal, Gating::Paced, RateLimits::default());
    let (vs, vp) = (shared.report.max_limit_violation(), paced.report.max_limit_violation());
    println!("violation: shared {:.3} deg, paced {:.3} deg", vs.to_degrees(), vp.to_degrees());
    let dq = Model::paper_arm()
        .variables()
        .iter()
        .filter_map(|v| v.limits.map(|l| (l.upper - l.lower) / 50.0))
        .fold(f64::INFINITY, f64::min);
    assert!(vp <= 3.0 * dq, "paced {vp} vs shared {vs}, Δq {dq}");
    // The balance's slow mode still lands fast (7.8 rad/s at the elbow, measured). With a velocity limit
    // the clock is slowed there: the landing keeps it.
    let limited =
        reach_with_rom(goal, Gating::Paced, RateLimits { velocity: Some(vec![2.0; 7]), ..Default::default() });
    let timing = limited.report.timing.clone().unwrap();
    println!("{timing:?}");
    assert!(timing.limits_kept, "{timing:?}");
    let [v, _, _] = peaks(&limited.record);
    assert!(v.iter().all(|&x| x <= 2.0), "{v:?}");
}

/// Limits that would slow a gesture beyond what its check run may hold end at the cap, smooth,
/// with an honest report. A velocity limit of 1e-6 rad/s asks the 1 s reach for a stretch of
/// thousands where its joints move; the check runs every millisecond and holds at most 2·10⁵
/// samples, so dt/ds stops at 2·10⁵ · 1 ms / 1 s = 200 everywhere. (An absurd URDF inertia asked
/// 10⁸ this way, and the uncapped run grew to 23 GB.)
#[test]
fn limits_beyond_the_largest_stretch_end_at_it_and_say_they_were_not_kept() {
    let limits = RateLimits { velocity: Some(vec![1e-6; 7]), ..RateLimits::default() };
    let outcome = reach(limits).run(&options()).unwrap();
    let timing = outcome.report.timing.expect("a limited run is timed");
    let bound = timing.bound_by.clone().expect("a limit bound it");
    println!(
        "stretch {:.1}, late {:.1} s, earliest {:.1} s, bound by {bound:?}",
        timing.stretch, timing.late_s, timing.earliest_s
    );
    assert!(!timing.limits_kept);
    assert_eq!(bound.kind, LimitKind::Velocity);
    assert!(bound.stretch > 200.0, "the limit asks for more than the cap: {}", bound.stretch);
    assert!(timing.stretch <= 200.0 * (1.0 + 1e-9), "{}", timing.stretch);
    // What keeping it would take, said: the earliest end that keeps the limit lies beyond.
    assert!(timing.earliest_s > timing.duration_s, "{} vs {}", timing.earliest_s, timing.duration_s);
    assert!(outcome.record.samples.len() <= 200_002);
}

/// The paper arm still (no goal), a posture field pulling joint `J` 0.3 rad past its upper
/// limit with stiffness `k`, against the range of motion (K_RoM = 1, γ = 50), both paced on one
/// 1 s gate: the largest excess over the limit (rad) and the range's Δq.
fn posture_against_the_range(hard: bool, k: f64) -> (f64, f64) {
    const J: usize = 3;
    let arm = Model::paper_arm();
    let limits = arm.variables()[J].limits.unwrap();
    let q0: Vec<f64> = Q0_DEG.iter().map(|d| d.to_radians()).collect();
    let mut rest = q0.clone();
    rest[J] = limits.upper + 0.3;
    let mut scene = Scene::new();
    let body = scene.add_body("arm", arm, q0).unwrap();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
    scene.add_field(body, gate, pmp_field::PostureField::new(rest, k).unwrap()).unwrap();
    let rom = RangeOfMotion::new(1.0, 50.0).unwrap();
    scene.add_field(body, gate, if hard { rom } else { rom.soft() }).unwrap();
    let out = Simulation::new(scene, Default::default()).unwrap().run(&options()).unwrap();
    let excess = out.record.samples.iter().map(|s| s.bodies[0].q[J] - limits.upper).fold(f64::MIN, f64::max);
    (excess, (limits.upper - limits.lower) / 50.0)
}

#[test]
fn a_hard_range_of_motion_holds_a_joint_that_another_constraint_presses_past_its_limit() {
    let k = 50.0;
    // Eq. 10 alone: the two paced fields settle where they balance, k (r − q) = K_RoM e^(δ/Δq)
    // with δ the excess and r − q = 0.3 − δ: past the limit by δ ≈ Δq ln(k · 0.3) (solved here).
    let (soft, dq) = posture_against_the_range(false, k);
    let mut delta = 0.0;
    for _ in 0..50 {
        delta = dq * (k * (0.3 - delta)).ln();
    }
    println!("soft: {soft:.5} rad past (balance {delta:.5}, Δq {dq:.4}); k = {k}");
    // The paced flow relaxes at a rate ≳ k per unit of ξ, so it is at the balance by the end
    // (e^(−50) of the start left); 2 % covers Eq. 10's other exponential and the step error.
    assert!((soft - delta).abs() <= 0.02 * delta, "soft {soft} against the balance {delta}");
    // Hard (the default): the posture field yields at the limit like any goal would, and the
    // joint passes it by no more than a step's error (1e-5 rad at the default tolerance).
    let (hard, _) = posture_against_the_range(true, k);
    println!("hard: {hard:.2e} rad past");
    assert!(hard <= 1e-5, "hard: {hard} rad past the limit");
}
