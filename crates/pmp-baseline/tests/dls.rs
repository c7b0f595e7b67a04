//! The DLS step against an independent nalgebra computation of the same formula, the two
//! forms against each other, and the iterative solver on the paper arm.

use nalgebra::{DMatrix, DVector, UnitQuaternion};
use pmp_baseline::{BaselineError, DlsOptions, DlsSolver, DlsStep, Form, Mode, clamp_to_limits};
use pmp_chain::{Data, FrameId, Model, Pose, synthetic};

/// Δq from nalgebra alone: J from `Data::jacobian`, e from the poses, and the task-space
/// formula Jᵀ(JJᵀ + λ²I)⁻¹e with nalgebra's Cholesky.
fn reference_delta(model: &Model, tip: FrameId, q: &[f64], goal: &Pose, task: Mode, damping: f64) -> DVector<f64> {
    let mut data = Data::new(model);
    data.update(model, q).unwrap();
    let pose = data.frame_pose(tip);
    let full = data.jacobian(model, tip, &data.frame_position(tip));
    let m = task.rows();
    let j = DMatrix::from_fn(m, model.dof(), |r, c| full[(r, c)]);
    let dp = goal.translation.vector - pose.translation.vector;
    let (rg, rt) =
        (UnitQuaternion::from_rotation_matrix(&goal.rotation), UnitQuaternion::from_rotation_matrix(&pose.rotation));
    let dr = (rg * rt.inverse()).scaled_axis();
    let e = DVector::from_fn(m, |r, _| if r < 3 { dp[r] } else { dr[r - 3] });
    let a = &j * j.transpose() + DMatrix::identity(m, m) * (damping * damping);
    j.transpose() * a.cholesky().expect("SPD").solve(&e)
}

fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let diff: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
    let scale: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    diff / scale
}

/// Cases: (model, tip, q, goal) with a goal a finite distance away.
fn cases() -> Vec<(Model, FrameId, Vec<f64>, Pose)> {
    let mut out = Vec::new();
    let arm = Model::paper_arm();
    let snakes = [synthetic::spatial_snake(4, 1.0).unwrap(), synthetic::spatial_snake(40, 2.0).unwrap()];
    for model in std::iter::once(arm).chain(snakes) {
        let n = model.dof();
        let tip = model.frame_id(if model.name() == "spatial_snake" { "tip" } else { "hand_tip" }).unwrap();
        let q: Vec<f64> = (0..n).map(|i| 0.3 + 0.7 * ((i as f64 * 1.7).sin()) / (1.0 + n as f64 / 10.0)).collect();
        let q_goal: Vec<f64> = q.iter().enumerate().map(|(i, x)| x + 0.2 * ((i as f64 * 0.9).cos())).collect();
        let mut data = Data::new(&model);
        data.update(&model, &q_goal).unwrap();
        let goal = *data.frame_pose(tip);
        out.push((model, tip, q, goal));
    }
    out
}

#[test]
fn step_matches_an_independent_nalgebra_computation_in_both_forms() {
    for (model, tip, q, goal) in cases() {
        for task in [Mode::Pose, Mode::Position] {
            let damping = 0.05;
            let reference = reference_delta(&model, tip, &q, &goal, task, damping);
            let mut moved = Vec::new();
            for form in [Form::TaskSpace, Form::JointSpace, Form::Auto] {
                let options = DlsOptions { mode: task, damping, gain: 0.5, form };
                let mut step = DlsStep::new(model.clone(), tip, options).unwrap();
                let mut q1 = q.clone();
                let e = step.step(&mut q1, &goal).unwrap();
                let rel = relative_difference(step.delta(), reference.as_slice());
                assert!(
                    rel < 1e-12,
                    "{} n={} {task:?} {form:?}: relative difference {rel:e}",
                    model.name(),
                    model.dof()
                );
                // q ← q + α Δq with α = 0.5.
                for ((a, b), d) in q1.iter().zip(&q).zip(step.delta()) {
                    assert_eq!(*a, b + 0.5 * d);
                }
                assert!(e.position > 0.0);
                assert_eq!(e.orientation == 0.0, task == Mode::Position);
                moved.push(q1);
            }
            assert!(relative_difference(&moved[0], &moved[1]) < 1e-12, "the two forms agree");
        }
    }
}

#[test]
fn auto_picks_the_smaller_system() {
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    let snake = synthetic::spatial_snake(4, 1.0).unwrap();
    let tip = snake.frame_id("tip").unwrap();
    let form = |model: &Model, frame, task| {
        DlsStep::new(model.clone(), frame, DlsOptions { mode: task, ..Default::default() }).unwrap().form()
    };
    assert_eq!(form(&arm, hand, Mode::Pose), Form::TaskSpace); // 7 > 6
    assert_eq!(form(&snake, tip, Mode::Pose), Form::JointSpace); // 4 < 6
    assert_eq!(form(&snake, tip, Mode::Position), Form::TaskSpace); // 4 > 3
    assert_eq!(Form::Auto.resolve(6, 6), Form::TaskSpace);
}

#[test]
fn bad_options_and_lengths_are_rejected() {
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    for (damping, gain) in [(0.0, 1.0), (f64::NAN, 1.0), (0.1, -1.0), (0.1, f64::INFINITY)] {
        let options = DlsOptions { damping, gain, ..Default::default() };
        let e = DlsStep::new(arm.clone(), hand, options).unwrap_err();
        let name = if damping.is_finite() && damping > 0.0 { "gain" } else { "damping" };
        assert!(matches!(e, BaselineError::Option(ref o) if o.name == name), "{e}");
    }
    let mut step = DlsStep::new(arm.clone(), hand, DlsOptions::default()).unwrap();
    assert!(step.step(&mut [0.0; 6], &Pose::identity()).is_err());
    assert!(step.step(&mut [f64::NAN; 7], &Pose::identity()).is_err());
}

#[test]
fn solver_converges_on_a_reachable_paper_arm_target_within_limits() {
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    // Fig. 9's goal posture (deg): a pose the arm can reach inside its ranges.
    let goal_deg = [-10.0_f64, 30.0, 60.0, 70.0, 20.0, 5.0, -10.0];
    let q_goal: Vec<f64> = goal_deg.iter().map(|d| d.to_radians()).collect();
    let mut data = Data::new(&arm);
    data.update(&arm, &q_goal).unwrap();
    let target = *data.frame_pose(hand);
    let q0: Vec<f64> = [0.0_f64, 0.0, 0.0, 30.0, 0.0, 0.0, 0.0].iter().map(|d| d.to_radians()).collect();
    let mut solver = DlsSolver::new(arm.clone(), hand, DlsOptions::default()).unwrap();
    let s = solver.solve(&target, &q0, 500, 1e-8).unwrap();
    assert!(s.converged, "{} iterations, final {:?}", s.iterations, s.final_error());
    assert_eq!(s.errors.len(), s.iterations + 1);
    assert!(s.final_error().position <= 1e-8 && s.final_error().orientation <= 1e-8);
    assert!(s.errors[0].position > 0.3, "a real reach");
    let mut clamped = s.q.clone();
    clamp_to_limits(&arm, &mut clamped);
    assert_eq!(clamped, s.q, "the solution is within the joint limits");
    // Verify with an independent forward kinematics.
    data.update(&arm, &s.q).unwrap();
    assert!((data.frame_position(hand).coords - target.translation.vector).norm() < 1e-8);

    // Out of iterations: reported, not converged.
    let s = solver.solve(&target, &q0, 2, 1e-8).unwrap();
    assert!(!s.converged && s.iterations == 2 && s.errors.len() == 3);
}

#[test]
fn solver_clamps_to_joint_limits() {
    // A target outside the elbow's range: the solver must keep every joint within its limits.
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    let target = Pose::translation(0.0, 0.05, 0.1);
    let options = DlsOptions { mode: Mode::Position, ..Default::default() };
    let mut solver = DlsSolver::new(arm.clone(), hand, options).unwrap();
    let s = solver.solve(&target, &arm.mid_configuration(), 300, 1e-9).unwrap();
    for (x, v) in s.q.iter().zip(arm.variables()) {
        let l = v.limits.unwrap();
        assert!(l.lower <= *x && *x <= l.upper, "{} = {x} outside [{}, {}]", v.name, l.lower, l.upper);
    }
}
