//! Where a pose task measures ρ from (`PoseFrame`): the midpoint of the start and the goal puts
//! both ends at |ρ| = tan(θ/4), and a change of goal that re-centres it keeps the moving
//! target's rotation and angular velocity continuous (checked by finite differences of the
//! world rotation, not by the formula the code uses).

use nalgebra::{Rotation3, Unit, Vector3};
use pmp_chain::rotation::{rodrigues_from_rotation, rotation_from_rodrigues};
use pmp_chain::{Data, Model};
use pmp_field::{Clock, Field, FieldError, GateId, MovingTarget, PoseField, PoseFrame, State, Stiffness};

/// σ and Γ of one minimum-jerk gate over [0, 1] at t.
fn clock(t: f64) -> ([f64; 1], [f64; 1]) {
    let tau = t.clamp(0.0, 1.0);
    let xi = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
    let xidot = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau);
    ([-(1.0 - xi).ln()], [if tau > 0.0 && tau < 1.0 { xidot / (1.0 - xi) } else { 0.0 }])
}

/// The moving target's rotation in the world at t: R_ref · R(ρ_T(t)).
fn world(frame: &PoseFrame, target: &MovingTarget, t: f64) -> Rotation3<f64> {
    let (sigma, _) = clock(t);
    let rho = target.value(&Clock { t, sigma: &sigma });
    frame.rotation().copied().unwrap_or_else(Rotation3::identity) * rotation_from_rodrigues(&rho)
}

fn target() -> MovingTarget {
    MovingTarget::toward(GateId(0), Vector3::zeros(), Stiffness::isotropic(1.0).unwrap()).unwrap()
}

#[test]
fn a_midpoint_reference_puts_start_and_goal_at_a_quarter_turn_of_rho() {
    let start = Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI); // turned over
    let axis = Unit::new_normalize(Vector3::new(0.5, 0.8, 0.0)); // horizontal
    let goal = start * Rotation3::from_axis_angle(&axis, 179f64.to_radians());
    let mut frame = PoseFrame::midpoint(goal);
    let mut t = target();
    frame.begin("pose", &start, &mut t).unwrap();
    let reference = *frame.rotation().unwrap();
    let rho_start = rodrigues_from_rotation(&(reference.inverse() * start)).unwrap();
    let rho_goal = t.strokes()[0].to;
    // ρ_start = −ρ_goal, |ρ| = tan(179°/4) = 0.9913: far from the half turn where tan(θ/2) → ∞.
    let quarter = (179f64.to_radians() / 4.0).tan();
    assert!((rho_goal.norm() - quarter).abs() < 1e-12, "{}", rho_goal.norm());
    assert!((rho_start + rho_goal).norm() < 1e-12, "{rho_start:?} vs {rho_goal:?}");
    // The goal as seen from the reference is the goal.
    assert!((reference * rotation_from_rodrigues(&rho_goal)).matrix().relative_eq(goal.matrix(), 1e-12, 1e-12));
}

#[test]
fn re_centring_at_a_change_of_goal_keeps_the_targets_rotation_and_spin_continuous() {
    let start = Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::new(1.0, 0.2, 0.1)), 3.0);
    let goal = start * Rotation3::from_axis_angle(&Vector3::y_axis(), 2.5);
    let new_goal = Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::new(-0.3, 0.1, 1.0)), 2.8);
    let mut frame = PoseFrame::midpoint(goal);
    let mut t = target();
    frame.begin("pose", &start, &mut t).unwrap();
    t.begin(rodrigues_from_rotation(&(frame.rotation().unwrap().inverse() * start)).unwrap());
    let (te, h) = (0.4, 1e-6);
    let (before, before_prev) = (world(&frame, &t, te), world(&frame, &t, te - h));
    let (sigma, gamma) = clock(te);
    let old_reference = *frame.rotation().unwrap();
    frame.retarget(&Clock { t: te, sigma: &sigma }, &gamma, GateId(0), &new_goal, &mut t).unwrap();
    assert!((frame.rotation().unwrap().inverse() * old_reference).angle() > 0.1, "the reference moved");
    let (after, after_next) = (world(&frame, &t, te), world(&frame, &t, te + h));
    // Same rotation at the event, to rounding (a few ε through two Rodrigues conversions).
    // Compared entrywise: `angle()` of a near-identity rotation goes through acos, which
    // resolves no angle below √(2ε) ≈ 2e-8.
    let jump = (before.matrix() - after.matrix()).amax();
    assert!(jump < 1e-12, "{jump}");
    // One-sided differences of the world rotation before and after: each is ω(tₑ) + O(h|ω̇|);
    // |ω̇| ≲ 30 rad/s² here (a 2.5 rad turn in 1 s, Γ up to 1.9/s), so they agree to ~1e-4.
    let spin_before = (before * before_prev.inverse()).scaled_axis() / h;
    let spin_after = (after_next * after.inverse()).scaled_axis() / h;
    assert!(spin_before.norm() > 0.5, "the target turns at the event: {spin_before:?}");
    assert!((spin_before - spin_after).norm() < 1e-4 * (1.0 + spin_before.norm()), "{spin_before:?} vs {spin_after:?}");
    // And it arrives: at the deadline the target is the new goal.
    // (Entrywise again, to the same rounding.)
    let miss = (world(&frame, &t, 1.0).matrix() - new_goal.matrix()).amax();
    assert!(miss < 1e-12, "{miss}");
}

#[test]
fn a_pose_field_about_the_midpoint_refuses_an_exact_half_turn_from_its_start() {
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    let q = vec![0.1, 0.4, -0.2, 1.0, 0.3, -0.2, 0.1];
    let mut data = Data::new(&arm);
    data.update(&arm, &q).unwrap();
    let start = data.frame_pose(hand).rotation;
    let gate = GateId(0);
    let turned = start * Rotation3::from_axis_angle(&Vector3::z_axis(), 180f64.to_radians());
    let mut field = PoseField::reach_about_midpoint(hand, &turned, gate, 1.0, 15.0).unwrap();
    let state = State { model: &arm, data: &data, q: &q };
    match field.begin(&state) {
        Err(FieldError::Chain(pmp_chain::ChainError::NoMidpoint { angle_deg })) => {
            assert!((angle_deg - 180.0).abs() < 1e-6)
        }
        other => panic!("expected NoMidpoint, got {other:?}"),
    }
    // 179° is reached from a reference a quarter-turn of ρ away: the task starts at error 179°.
    let goal = start * Rotation3::from_axis_angle(&Vector3::z_axis(), 179f64.to_radians());
    let mut field = PoseField::reach_about_midpoint(hand, &goal, gate, 1.0, 15.0).unwrap();
    field.begin(&state).unwrap();
    let sample = field.task(&state, &Clock { t: 0.0, sigma: &[0.0] }).unwrap();
    assert!((sample.error.to_degrees() - 179.0).abs() < 1e-9, "{}", sample.error.to_degrees());
    assert!((sample.value.norm() - (179f64.to_radians() / 4.0).tan()).abs() < 1e-12);
}
