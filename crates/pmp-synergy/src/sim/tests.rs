//! The adaptive integrator's stage solves against each other, and its table.

use super::rosenbrock::ros34pw2::*;
use super::*;
use crate::{Compliance, Gate};
use nalgebra::Vector3;
use pmp_chain::Model;
use pmp_chain::synthetic;
use pmp_field::{PositionField, RangeOfMotion};
use std::sync::Arc;

/// The adaptive integrator's workspace of `sim`.
fn adaptive(sim: &mut Simulation) -> &mut RosenbrockWork {
    let Method::Adaptive(ros) = &mut sim.method else { unreachable!("adaptive") };
    ros
}

/// A 60-joint snake reaching with its tip, range of motion on every joint.
fn snake(tolerance: f64) -> Simulation {
    snake_on(Integrator::Adaptive { tolerance })
}

/// [`snake`] with another integrator.
fn snake_on(integrator: Integrator) -> Simulation {
    let n = 60;
    let model = synthetic::spatial_snake(n, 2.0).unwrap();
    let tip = model.frame_id("tip").unwrap();
    let q0: Vec<f64> = (0..n).map(|i| 0.02 * ((i % 5) as f64 - 2.0)).collect();
    let mut scene = Scene::new();
    let body = scene.add_body("snake", model, q0).unwrap();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
    let goal = Vector3::new(0.6, -0.4, 1.2);
    scene.add_field(body, gate, PositionField::reach(tip, goal, gate, 1.0, 50.0).unwrap()).unwrap();
    scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
    Simulation::new(scene, integrator).unwrap()
}

/// The matrix-free stage solves (GMRES on stiffness products) against the dense LU of the
/// same body: two W-methods on one ODE, W = Gauss–Newton vs W with the curvature term. Both
/// keep order 3, so at tolerance 1e-9 their postures agree to the integration error; a wrong
/// stage solve would leave an O(1) difference or fail the step control.
#[test]
fn matrix_free_stages_match_the_dense_solve() {
    let options = RunOptions { record_interval: None, ..Default::default() };
    let mut krylov = snake(1e-9);
    assert!(adaptive(&mut krylov).bodies[0].krylov.is_some(), "60 DoF with product fields is matrix-free");
    let k = krylov.run(&options).unwrap();
    let mut dense = snake(1e-9);
    let Method::Adaptive(ros) = &mut dense.method else { unreachable!("adaptive") };
    ros.force_dense(&mut dense.flow, 0);
    let d = dense.run(&options).unwrap();
    let diff = k.report.bodies[0].q.iter().zip(&d.report.bodies[0].q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    // Global error ≲ 100 × the local tolerance (1 + |q|) over the gesture's ~100 steps.
    assert!(diff <= 1e-6, "matrix-free vs dense posture: {diff:e}");
    assert!(k.report.tasks[0].error <= 1e-6 && d.report.tasks[0].error <= 1e-6, "both reach");
    println!(
        "matrix-free {} evaluations, dense {}, |Δq| {diff:e}",
        k.report.stats.evaluations, d.report.stats.evaluations
    );
}

/// The exact (Woodbury) stage solves against GMRES on the same products: the same W, solved
/// to GMRES's relative residual 1e-10, so the postures agree to far below the integration
/// error (the step controller sees the same errors up to ~1e-10 of the tolerance).
#[test]
fn woodbury_stages_match_gmres() {
    let options = RunOptions { record_interval: None, ..Default::default() };
    let mut exact = snake(1e-9);
    let e = exact.run(&options).unwrap();
    assert!(adaptive(&mut exact).bodies[0].krylov.as_ref().unwrap().woodbury.as_ref().is_some_and(|wb| wb.complete));
    let mut iterative = snake(1e-9);
    adaptive(&mut iterative).bodies[0].krylov.as_mut().unwrap().woodbury = None;
    let g = iterative.run(&options).unwrap();
    let diff = e.report.bodies[0].q.iter().zip(&g.report.bodies[0].q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    // Stage errors ~1e-10 relative, over ~100 steps of |k| ≲ 1: ≲ 1e-8.
    assert!(diff <= 1e-8, "Woodbury vs GMRES posture: {diff:e}");
    assert_eq!(e.report.stats.steps, g.report.stats.steps, "the same step sequence");
    println!("Woodbury {} steps, GMRES {}, |Δq| {diff:e}", e.report.stats.steps, g.report.stats.steps);
}

/// The order-3 conditions of a Rosenbrock method (Hairer & Wanner IV.7) with βᵢⱼ = aᵢⱼ + gᵢⱼ,
/// and the order-2 conditions of the embedded solution: guards against a mistyped digit.
#[test]
fn ros34pw2_meets_its_order_conditions() {
    let beta = |i: usize, j: usize| A[i][j] + G[i][j];
    let beta_sum = |i: usize| (0..i).map(|j| beta(i, j)).sum::<f64>();
    let alpha = |i: usize| A[i].iter().sum::<f64>();
    let g = GAMMA;
    let eps = 1e-14;
    for b in [B, B_EMBEDDED] {
        assert!((b.iter().sum::<f64>() - 1.0).abs() < eps);
        assert!(((0..4).map(|i| b[i] * beta_sum(i)).sum::<f64>() - (0.5 - g)).abs() < eps);
    }
    assert!(((0..4).map(|i| B[i] * alpha(i).powi(2)).sum::<f64>() - 1.0 / 3.0).abs() < eps);
    let tree: f64 = (0..4).map(|i| B[i] * (0..i).map(|j| beta(i, j) * beta_sum(j)).sum::<f64>()).sum();
    assert!((tree - (1.0 / 6.0 - g + g * g)).abs() < eps);
}

/// A run without a record takes no sample (no record evaluation, no sample's kinematics and
/// field passes), and it ends on the same posture: the samples only read the flow, they never
/// step it.
#[test]
fn a_run_without_a_record_ends_where_one_with_a_record_does() {
    for integrator in [Integrator::Settle, Integrator::Adaptive { tolerance: 1e-6 }] {
        let run = |record_interval: Option<f64>, record: bool| {
            snake_on(integrator).run(&RunOptions { record_interval, record, ..Default::default() }).unwrap()
        };
        let (with, without) = (run(None, true), run(None, false));
        // Without a record an interval asks for nothing: no sample to land on.
        let interval_unused = run(Some(0.01), false);
        assert_eq!(interval_unused.report.bodies[0].q, without.report.bodies[0].q, "{integrator:?}");
        assert!(interval_unused.record.samples.is_empty());
        assert_eq!(with.report.bodies[0].q, without.report.bodies[0].q, "{integrator:?}: the same end posture");
        assert_eq!(with.record.samples.len(), 2, "the start and the end");
        assert!(without.record.samples.is_empty(), "no sample");
        // Each sample evaluates the flow once for its velocity.
        assert_eq!((with.report.stats.record_evaluations, without.report.stats.record_evaluations), (2, 0));
    }
}

/// A renewed simulation runs its gesture exactly as a new one: the same samples, end posture
/// and counters, bit for bit. The sequence takes over every kind of workspace and drops it:
/// the same 60-joint snake again (matrix-free, Woodbury) with another goal and another
/// compliance, the 7-joint one (dense LU) in between, the integrator changed on the way.
#[test]
fn a_renewed_simulation_runs_as_a_new_one() {
    let long = Arc::new(synthetic::spatial_snake(60, 2.0).unwrap());
    let short = Arc::new(synthetic::spatial_snake(7, 1.0).unwrap());
    let scene = |model: &Arc<Model>, goal: [f64; 3], stiff_base: bool| {
        let n = model.dof();
        let tip = model.frame_id("tip").unwrap();
        let q0: Vec<f64> = (0..n).map(|i| 0.02 * ((i % 5) as f64 - 2.0)).collect();
        let mut scene = Scene::new();
        let body = scene.add_body("snake", model.clone(), q0).unwrap();
        if stiff_base {
            let c = (0..n).map(|i| if i < n / 4 { 0.3 } else { 1.0 }).collect();
            scene.set_compliance(body, Compliance::Diagonal(c)).unwrap();
        }
        let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
        let reach = PositionField::reach(tip, Vector3::from(goal), gate, 1.0, 50.0).unwrap();
        scene.add_field(body, gate, reach).unwrap();
        scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
        scene
    };
    let (near, far) = ([0.6, -0.4, 1.2], [-0.5, 0.7, 1.0]);
    let euler = Integrator::Euler { dt: 2e-3 };
    let adaptive = Integrator::Adaptive { tolerance: 1e-6 };
    let gestures = [
        (&long, near, false, Integrator::Settle),
        (&long, far, true, Integrator::Settle),
        (&short, [0.3, 0.2, 0.8], false, adaptive),
        (&long, near, false, adaptive),
        (&long, far, false, euler),
        (&short, [0.2, -0.3, 0.7], true, euler),
        (&long, far, true, Integrator::Settle),
    ];
    let options = RunOptions { record_interval: Some(0.1), ..Default::default() };
    let mut sim: Option<Simulation> = None;
    for (i, &(model, goal, stiff_base, integrator)) in gestures.iter().enumerate() {
        let fresh = Simulation::new(scene(model, goal, stiff_base), integrator).unwrap().run(&options).unwrap();
        let mut renewed = match sim.take() {
            Some(s) => s.renew(scene(model, goal, stiff_base), integrator).unwrap(),
            None => Simulation::new(scene(model, goal, stiff_base), integrator).unwrap(),
        };
        let again = renewed.run(&options).unwrap();
        let moved =
            fresh.record.samples[0].bodies[0].q.iter().zip(&fresh.report.bodies[0].q).map(|(a, b)| (a - b).abs());
        assert!(moved.fold(0.0, f64::max) > 0.05, "gesture {i} moves");
        assert_eq!(again.report.bodies[0].q, fresh.report.bodies[0].q, "gesture {i}: end posture");
        assert_eq!(again.report.stats, fresh.report.stats, "gesture {i}: counters");
        assert_eq!(again.record.samples, fresh.record.samples, "gesture {i}: samples");
        sim = Some(renewed);
    }
}
