//! Reaching while standing (the paper's §6): a body on one foot reaches forward and low, far
//! enough that leaning the trunk alone would carry its centre of mass past the toes. The reach
//! and the balance are two fields under one gate (Eq. 11): the position field on the hand and
//! the balance barrier on the centre of mass's ground projection ([`BalanceField`]). With it,
//! the projection stays inside the foot by the margin at every recorded sample (2.3 cm inside
//! it at the nearest, measured) while the knees and hips fold and the hand still arrives;
//! without it, the same reach leaves the foot by 16 cm.

use nalgebra::{Vector2, Vector3};
use pmp::chain::{CenterOfMass, Data, Inertial, JointSpec, Model, ModelBuilder};
use pmp::field::{BalanceField, PositionField, RangeOfMotion};
use pmp::synergy::{Gate, Integrator, RunOptions, Scene, Simulation};

/// A sagittal stander, z up, x forward: ankle, knee and hip pitch, a trunk and an arm (shoulder
/// and elbow), human-like masses (kg) and lengths (m); the foot, fixed to the ground, is the base.
fn stander() -> Model {
    let mut b = ModelBuilder::new("stander", "foot");
    let y = Vector3::y();
    let joints = [
        JointSpec::revolute("ankle", "foot", "shank").at(0.0, 0.0, 0.08).axis(y).limits(-0.6, 0.6),
        JointSpec::revolute("knee", "shank", "thigh").at(0.0, 0.0, 0.45).axis(y).limits(-2.0, 0.0),
        JointSpec::revolute("hip", "thigh", "trunk").at(0.0, 0.0, 0.45).axis(y).limits(-0.3, 2.0),
        JointSpec::revolute("shoulder", "trunk", "upper_arm").at(0.0, 0.0, 0.5).axis(y).limits(-1.0, 3.0),
        JointSpec::revolute("elbow", "upper_arm", "forearm").at(0.0, 0.0, -0.3).axis(y).limits(0.0, 2.5),
    ];
    for j in joints {
        b.add_joint(j).unwrap();
    }
    b.add_frame("hand", "forearm", nalgebra::Translation3::new(0.0, 0.0, -0.3).into()).unwrap();
    for (link, m, z) in [
        ("foot", 2.0, 0.03),
        ("shank", 7.0, 0.22),
        ("thigh", 14.0, 0.22),
        ("trunk", 40.0, 0.3),
        ("upper_arm", 3.0, -0.15),
        ("forearm", 2.0, -0.15),
    ] {
        b.set_inertial(link, Inertial::point_mass(m, Vector3::new(0.0, 0.0, z)).unwrap()).unwrap();
    }
    b.build().unwrap()
}

/// The foot: 26 cm long (heel 6 cm behind the ankle), 10 cm wide.
const FOOT: [[f64; 2]; 4] = [[-0.06, -0.05], [0.20, -0.05], [0.20, 0.05], [-0.06, 0.05]];
const MARGIN: f64 = 0.01;
/// The balance barrier's influence d₀ (m).
const INFLUENCE: f64 = 0.04;
/// The integrator's error tolerance per step (rad). The barrier cannot be crossed by the flow
/// (its potential is unbounded); a recorded crossing would be integration error (37 µm at the
/// default 1e-5 with a reach pressed onto the margin, 0.24 µm at 1e-6, measured), so the test
/// runs at 1e-6.
const TOLERANCE: f64 = 1e-6;
/// The centre of mass is within this distance of every joint of the stander (m): a step's error
/// of `TOLERANCE` rad moves it by at most `LEVER · TOLERANCE`.
const LEVER: f64 = 1.6;

/// The ground projection's clearance inside the foot less the margin, at every recorded
/// posture (the smallest), computed here from the centre of mass, not by the field.
fn least_clearance(model: &Model, postures: impl Iterator<Item = Vec<f64>>, field: &BalanceField) -> f64 {
    let (mut data, mut com) = (Data::new(model), CenterOfMass::new(model));
    postures
        .map(|q| {
            data.update(model, &q).unwrap();
            let c = com.update(model, &data).unwrap();
            field.clearance(&Vector2::new(c.x, c.y))
        })
        .fold(f64::INFINITY, f64::min)
}

/// What a reach did: the least clearance of the projection, the hand's final error, whether
/// the joint limits held, and the peak joint speed (rad/s).
struct Reach {
    clearance: f64,
    error: f64,
    within_limits: bool,
    /// The fastest joint speed over the gesture, and over its last 5 % (rad/s).
    peak_speed: f64,
    late_speed: f64,
}

/// The reach's deadline (s).
const DEADLINE: f64 = 1.5;

fn reach(balance: bool) -> Reach {
    let model = stander();
    let field = BalanceField::new(&FOOT, MARGIN, INFLUENCE, 200.0).unwrap();
    // Standing, arm down; the goal 0.5 m forward, 0.8 m up (at the hip).
    let q0 = vec![0.0, -0.05, 0.05, 0.0, 0.1];
    let goal = Vector3::new(0.5, 0.0, 0.8);
    let hand = model.frame_id("hand").unwrap();
    let mut scene = Scene::new();
    let gate = scene.add_gate(Gate::terminal(0.0, DEADLINE).unwrap());
    let body = scene.add_body("stander", model.clone(), q0).unwrap();
    scene.add_field(body, gate, PositionField::reach(hand, goal, gate, 1.0, 50.0).unwrap()).unwrap();
    scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0).unwrap()).unwrap();
    if balance {
        scene.add_field(body, gate, field.clone()).unwrap();
    }
    let o = Simulation::new(scene, Integrator::Adaptive { tolerance: TOLERANCE })
        .unwrap()
        .run(&RunOptions { record_interval: Some(0.005), ..Default::default() })
        .unwrap();
    let samples = &o.record.samples;
    let speed = |s: &pmp::synergy::Sample| s.bodies[0].qdot.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let late = 0.95 * DEADLINE;
    Reach {
        clearance: least_clearance(&model, samples.iter().map(|s| s.bodies[0].q.clone()), &field),
        error: o.report.tasks[0].error,
        within_limits: o.report.within_limits,
        peak_speed: samples.iter().map(speed).fold(0.0, f64::max),
        late_speed: samples.iter().filter(|s| s.t >= late).map(speed).fold(0.0, f64::max),
    }
}

#[test]
fn the_balance_field_keeps_the_centre_of_mass_over_the_foot() {
    let free = reach(false);
    assert!(
        free.clearance < -0.02,
        "the reach alone must leave the foot (by > 2 cm past the margin): {} m",
        free.clearance
    );
    assert!(free.error < 1e-3, "unbalanced, the hand arrives: {} m", free.error);
    let held = reach(true);
    // Two steps' integration error at most past the margin line.
    assert!(
        held.clearance > -2.0 * LEVER * TOLERANCE,
        "the projection left the foot less the margin by {} m",
        -held.clearance
    );
    assert!(held.within_limits);
    // The reach slides along the balance boundary (the knees and hips fold, the trunk leans):
    // the hand arrives within the report's tolerance.
    assert!(held.error < 1e-3, "balanced, the hand still arrives: {} m short", held.error);
    // And the body comes to rest by the deadline, with nothing squeezed into its last instant:
    // a minimum-jerk profile's speed over its last 5 % is at most 3.6 % of its peak
    // (30 s²(1 − s)² at s = 0.95 against 1.875); the folding starts late, when the projection
    // nears the margin, so allow 10 %.
    assert!(
        held.late_speed <= 0.1 * held.peak_speed,
        "joint speed {} rad/s in the last 5 % against a peak of {} rad/s",
        held.late_speed,
        held.peak_speed
    );
}
