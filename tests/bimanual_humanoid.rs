//! Both hands of `robots/humanoid.urdf` (a 3-DoF torso carrying two paper
//! arms) reach their own goals under ONE gate, with the shared torso serving both (Eq. 18:
//! the torso's τ is the sum of both hands' Jᵀ F, counted once).

use nalgebra::Vector3;
use pmp::chain::{Data, Model};
use pmp::field::{Clock, Field, FieldWork, GateId, MovingTarget, PositionField, RangeOfMotion, State, Stiffness};
use pmp::figures::arrival_time;
use pmp::synergy::{Gate, Integrator, RateLimits, RunOptions, Scene, Simulation};
use pmp_urdf::{Robot, Selection};

const EPS: f64 = f64::EPSILON;
const URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/humanoid.urdf");
const TIPS: [&str; 2] = ["right_hand_tip", "left_hand_tip"];

/// Goals in the pelvis frame (x right, y backward, z down; shoulders at (±0.2, 0, −0.45)): both
/// in front of the body (−y), the right one low, the left one at pelvis height, 1.1 and 0.85 m
/// from their shoulders (an arm reaches 1.24 m). Even without range of motion the reach keeps
/// every joint ≥ 13° inside its range (measured); closer goals made the torso lean past its
/// roll limit, leaving the hands to converge against the barrier.
const GOALS: [[f64; 3]; 2] = [[0.3, -0.6, 0.45], [-0.3, -0.75, 0.0]];

/// The whole tree from the pelvis to both hands: torso (3), right arm (7), left arm (7).
fn humanoid() -> Model {
    let robot = Robot::from_file(URDF).unwrap();
    robot.select(&Selection::new("pelvis").tip(TIPS[0]).tip(TIPS[1])).unwrap().model().clone()
}

/// Start: torso upright, right arm as in Figs. 6–9 (elbow 30°), left arm raised as in Fig. 7,
/// so the hands start at different distances from their goals.
fn start(model: &Model) -> Vec<f64> {
    let arm_r = [0.0, 0.0, 0.0, 30.0, 0.0, 0.0, 0.0];
    let arm_l = [0.0, 10.0, 50.0, 80.0, 0.0, 0.0, 0.0];
    let q: Vec<f64> = [0.0, 0.0, 0.0].iter().chain(&arm_r).chain(&arm_l).map(|d: &f64| d.to_radians()).collect();
    assert_eq!(q.len(), model.dof());
    q
}

fn goal(i: usize) -> Vector3<f64> {
    Vector3::from(GOALS[i])
}

/// Variable index ranges of the torso and of each arm (the selection orders variables by tip).
fn group(model: &Model, prefix: &str) -> Vec<usize> {
    (0..model.dof()).filter(|&i| model.variables()[i].name.starts_with(prefix)).collect()
}

#[test]
fn both_hands_reach_their_goals_together() {
    let model = humanoid();
    assert!(model.variables().iter().all(|v| v.limits.is_some()));
    let q0 = start(&model);
    let mut scene = Scene::new();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
    let tips = TIPS.map(|t| model.frame_id(t).unwrap());
    let body = scene.add_body("humanoid", model, q0).unwrap();
    for (i, name) in ["right_hand", "left_hand"].iter().enumerate() {
        let field = PositionField::reach(tips[i], goal(i), gate, 1.0, 50.0).unwrap().named(name);
        scene.add_field(body, gate, field).unwrap();
    }
    scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
    let o = Simulation::new(scene, Integrator::default())
        .unwrap()
        .run(&RunOptions { record_interval: Some(0.0005), ..Default::default() })
        .unwrap();
    let (e0r, e0l) = (o.record.task_errors(0)[0], o.record.task_errors(1)[0]);
    // The two start distances differ (0.35 vs 0.65 m), so synchrony is not trivial.
    assert!((e0r - e0l).abs() > 0.1, "start distances {e0r} vs {e0l}");
    // The bound: both hands within 1 mm at T.
    for t in &o.report.tasks[..2] {
        assert!(t.error <= 1e-3, "{}: {} m", t.field, t.error);
    }
    assert!(o.report.within_limits, "limit violation {} rad", o.report.max_limit_violation());
    // One gate: each distance shrinks like its start distance times the same Γ-driven profile
    // (block A with K₁ = B is p₀ + (P − p₀)ξ), so the 1 % crossings coincide up to the hands'
    // tracking lags. The bound is 1 ms; records every 0.5 ms are linearly interpolated.
    let (a, b) = (arrival_time(&o.record, 0, 0.01), arrival_time(&o.record, 1, 0.01));
    assert!(a.is_finite() && b.is_finite() && a < 1.0 && b < 1.0, "{a} {b}");
    assert!((a - b).abs() <= 1e-3, "arrivals {a} vs {b} s");
}

fn fixed(goal: Vector3<f64>) -> MovingTarget {
    MovingTarget::toward(GateId(0), goal, Stiffness::isotropic(1.0).unwrap()).unwrap().starting_at(goal).unwrap()
}

/// τ of the given hand fields (accumulated into one vector, as the scheduler does) at q.
fn torques(model: &Model, q: &[f64], hands: &[usize]) -> Vec<f64> {
    let mut data = Data::new(model);
    data.update(model, q).unwrap();
    let state = State { model, data: &data, q };
    let mut tau = vec![0.0; model.dof()];
    for &i in hands {
        let mut f =
            PositionField::new(model.frame_id(TIPS[i]).unwrap(), fixed(goal(i)), Stiffness::Isotropic(50.0)).unwrap();
        f.begin(&state).unwrap();
        f.add_torques(&state, &Clock { t: 0.0, sigma: &[0.0] }, &mut FieldWork::default(), &mut tau).unwrap();
    }
    tau
}

#[test]
fn the_torso_gets_the_sum_of_both_hands_torques_once() {
    let model = humanoid();
    let (torso, right, left) = (group(&model, "torso_"), group(&model, "right_"), group(&model, "left_"));
    assert_eq!((torso.len(), right.len(), left.len()), (3, 7, 7));
    // The start posture, and one with the torso turned and bent.
    let mut q1 = start(&model);
    q1[..3].copy_from_slice(&[0.3, 0.4, -0.2]);
    for q in [start(&model), q1] {
        let (tr, tl, both) = (torques(&model, &q, &[0]), torques(&model, &q, &[1]), torques(&model, &q, &[0, 1]));
        for &i in &torso {
            // Both hands pull on the torso…
            assert!(tr[i].abs() > 1e-3 && tl[i].abs() > 1e-3, "torso {i}: {} {}", tr[i], tl[i]);
            // …and the two-field body gets exactly their sum (one addition: ≤ ε|sum|).
            assert!((both[i] - (tr[i] + tl[i])).abs() <= EPS * (tr[i] + tl[i]).abs(), "torso {i}");
        }
        // One hand's field does not reach the other arm's joints: exactly zero.
        for &i in &left {
            assert_eq!(tr[i], 0.0, "right hand field on {}", model.variables()[i].name);
            assert_eq!(both[i], tl[i]);
        }
        for &i in &right {
            assert_eq!(tl[i], 0.0, "left hand field on {}", model.variables()[i].name);
            assert_eq!(both[i], tr[i]);
        }
    }
}

#[test]
fn the_scheduler_counts_the_torso_once() {
    // Through the scheduler: with Γ ≡ 1 (a constant gate, open for t > 0), an Euler step from
    // t = dt gives q₂ = q₁ + dt·C·Σ τ(q₁) (Eq. 18, C = I); the first step, at t = 0 where Γ = 0,
    // must not move anything (q₁ = q₀). Euler saturates Γ at 1/(dt·λmax) ≈ 1e6/λmax,
    // far above 1 for dt = 1e-6, so it does not act. (q₁ − q₀)/dt then equals τ_r + τ_l up to
    // the rounding of q₁: ≤ ε|q|/dt ≈ 4e-10 for |q| ≤ 2.
    let model = humanoid();
    let mut q0 = start(&model);
    q0[..3].copy_from_slice(&[0.3, 0.4, -0.2]);
    let dt = 1e-6;
    let mut scene = Scene::new();
    let gate = scene.add_gate(Gate::constant(0.0, 1.0).unwrap());
    let body = scene.add_body("humanoid", model.clone(), q0.clone()).unwrap();
    // The scheduler's sums are checked tick by tick on a constant gate (no end to time to): the
    // URDF's rate limits are left out.
    scene.set_limits(body, RateLimits::default()).unwrap();
    for (i, tip) in TIPS.iter().enumerate() {
        let field = PositionField::new(model.frame_id(tip).unwrap(), fixed(goal(i)), Stiffness::Isotropic(50.0));
        scene.add_field(body, gate, field.unwrap()).unwrap();
    }
    let mut sim = Simulation::new(scene, Integrator::Euler { dt }).unwrap();
    assert_eq!(sim.time(), 0.0);
    sim.step(dt).unwrap();
    assert_eq!(sim.q(0), &q0[..], "Γ(0) = 0, yet the body moved");
    sim.step(dt).unwrap();
    let (tr, tl) = (torques(&model, &q0, &[0]), torques(&model, &q0, &[1]));
    for i in 0..model.dof() {
        let rate = (sim.q(0)[i] - q0[i]) / dt;
        let tol = 2.0 * EPS * (q0[i].abs() + 1.0) / dt;
        assert!((rate - (tr[i] + tl[i])).abs() <= tol, "{}: {rate} vs {}", model.variables()[i].name, tr[i] + tl[i]);
    }
}
