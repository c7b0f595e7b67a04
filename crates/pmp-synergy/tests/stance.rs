//! Effort limits in double support (`Stance`): the ground's push shared between the feet, on a
//! biped whose statics are known in closed form.
//!
//! The biped stands in the y–z plane, rooted at its left sole: left ankle, a massless shin up
//! and inward to the left hip, a 30 kg pelvis, the right hip, a massless shin down and outward to
//! the right ankle and sole, every joint about x. Its feet are 0.4 m apart, its hips 0.2 m: each
//! shin leans by θ, tan θ = 0.1/0.8. With massless shins and pinned joints it is a truss: the
//! shins are two-force members, and the ground holds it up with no torque at any joint if each
//! foot pushes along its shin, half the weight up and (tan θ)·Mg/2 inward, which friction
//! allows when μ ≥ tan θ. Fixed at its left sole alone, it needs its left ankle and hip to carry
//! the pelvis out at 0.2 m: M g · 0.2 m ≈ 59 N·m.

use nalgebra::{Matrix3, Vector3};
use pmp_chain::{Inertial, JointSpec, Model, ModelBuilder};
use pmp_synergy::{BodySample, Foot, LimitKind, RateLimits, Record, Sample, Stance, limit_use};

const MASS: f64 = 30.0;
const G: f64 = 9.81;

fn biped() -> Model {
    let mut b = ModelBuilder::new("biped", "left_sole");
    b.add_joint(JointSpec::continuous("left_ankle", "left_sole", "left_shin").at(0.0, 0.0, 0.05).axis(Vector3::x()))
        .unwrap();
    b.add_joint(JointSpec::continuous("left_hip", "left_shin", "pelvis").at(0.0, -0.1, 0.8).axis(Vector3::x()))
        .unwrap();
    b.add_joint(JointSpec::continuous("right_hip", "pelvis", "right_shin").at(0.0, -0.2, 0.0).axis(Vector3::x()))
        .unwrap();
    b.add_joint(
        JointSpec::continuous("right_ankle", "right_shin", "right_foot").at(0.0, -0.1, -0.8).axis(Vector3::x()),
    )
    .unwrap();
    b.add_joint(JointSpec::fixed("right_sole_joint", "right_foot", "right_sole").at(0.0, 0.0, -0.05)).unwrap();
    // The pelvis's mass midway between the hips, 0.1 m above them.
    let inertia = Matrix3::from_diagonal(&Vector3::new(0.3, 0.2, 0.3));
    b.set_inertial("pelvis", Inertial::new(MASS, Vector3::new(0.0, -0.1, 0.1), inertia).unwrap()).unwrap();
    b.build().unwrap()
}

/// The same biped rooted at its pelvis (the pelvis frame at its centre of mass, upright): its
/// legs hang from the hips to the soles, the ground 0.95 m below.
fn biped_from_the_pelvis() -> Model {
    let mut b = ModelBuilder::new("biped", "pelvis");
    b.add_joint(JointSpec::continuous("left_hip", "pelvis", "left_shin").at(0.0, 0.1, -0.1).axis(Vector3::x()))
        .unwrap();
    b.add_joint(JointSpec::continuous("left_ankle", "left_shin", "left_foot").at(0.0, 0.1, -0.8).axis(Vector3::x()))
        .unwrap();
    b.add_joint(JointSpec::fixed("left_sole_joint", "left_foot", "left_sole").at(0.0, 0.0, -0.05)).unwrap();
    b.add_joint(JointSpec::continuous("right_hip", "pelvis", "right_shin").at(0.0, -0.1, -0.1).axis(Vector3::x()))
        .unwrap();
    b.add_joint(
        JointSpec::continuous("right_ankle", "right_shin", "right_foot").at(0.0, -0.1, -0.8).axis(Vector3::x()),
    )
    .unwrap();
    b.add_joint(JointSpec::fixed("right_sole_joint", "right_foot", "right_sole").at(0.0, 0.0, -0.05)).unwrap();
    let inertia = Matrix3::from_diagonal(&Vector3::new(0.3, 0.2, 0.3));
    b.set_inertial("pelvis", Inertial::new(MASS, Vector3::zeros(), inertia).unwrap()).unwrap();
    b.build().unwrap()
}

/// Each sole's corners (m, in its frame): 20 × 10 cm.
fn corners() -> Vec<Vector3<f64>> {
    [(0.1, 0.05), (0.1, -0.05), (-0.1, 0.05), (-0.1, -0.05)].iter().map(|&(x, y)| Vector3::new(x, y, 0.0)).collect()
}

/// The biped standing still at q = 0 for 10 samples: its torques are its statics.
fn standing_torques(model: &Model, stance: Option<Stance>) -> Vec<f64> {
    let q = vec![0.0; model.dof()];
    let samples = (0..10)
        .map(|k| Sample {
            t: 0.01 * k as f64,
            gamma: vec![],
            sigma: vec![],
            bodies: vec![BodySample { q: q.clone(), qdot: vec![0.0; q.len()] }],
            tasks: vec![],
        })
        .collect();
    let record = Record { bodies: vec!["biped".into()], fields: vec![], samples };
    let limits = RateLimits { effort: Some(vec![100.0; model.dof()]), stance, ..Default::default() };
    let uses = limit_use(&record, 0, model, &limits).unwrap();
    let effort = uses.iter().find(|u| u.kind == LimitKind::Effort).unwrap();
    effort.peak.clone()
}

fn feet(model: &Model, which: &[&str], friction: f64) -> Stance {
    let feet = which.iter().map(|f| Foot { frame: model.frame_id(f).unwrap(), points: corners() }).collect();
    Stance::new(feet, friction).unwrap()
}

/// Fixed at its left sole, the left ankle and hip each hold the pelvis's weight at 0.2 m
/// (rnea; exact to round-off). A stance of the root foot alone changes nothing: its pushes
/// move no joint.
#[test]
fn on_its_root_foot_alone_the_biped_carries_its_pelvis_on_one_leg() {
    let model = biped();
    let lever = MASS * G * 0.2;
    for stance in [None, Some(feet(&model, &["left_sole"], 0.5))] {
        let tau = standing_torques(&model, stance);
        assert!((tau[0] - lever).abs() < 1e-9 * lever, "left ankle {}", tau[0]);
        assert!((tau[1] - MASS * G * 0.1).abs() < 1e-9 * lever, "left hip {}", tau[1]);
        assert!(tau[2].abs() < 1e-9 * lever && tau[3].abs() < 1e-9 * lever, "{tau:?}");
    }
}

/// On both feet, with friction enough for the shins' lean (μ = 0.5 > tan θ = 0.125), the split
/// that needs the least effort is the truss's: no torque anywhere. The bound: the exact split
/// reaches zero on every row, so only the solver's ridge ρ = 1e-6 keeps it from zero, by at most
/// √ρ‖λ‖/2 in units of the limit (a ridge regression's bias where b is reachable). Here ‖λ‖ ≤ Σλ
/// = √(1 + μ²) body weights (the edges' vertical parts carry one weight): 5.6e-4 of the 100 N·m
/// limit, 0.056 N·m, a thousandth of the one-legged torque.
#[test]
fn on_both_feet_the_least_effort_split_is_the_truss_with_no_torque() {
    let model = biped();
    let mu: f64 = 0.5;
    let tau = standing_torques(&model, Some(feet(&model, &["left_sole", "right_sole"], mu)));
    let bound = 1e-3 * (1.0 + mu * mu).sqrt() / 2.0 * 100.0;
    assert!(tau.iter().all(|t| t.abs() < bound), "{tau:?} against {bound}");
}

/// With too little friction for the lean (μ = 0.05 < tan θ), the feet cannot push along the
/// shins: the joints must take what friction cannot, and sharing still needs less than one leg
/// carrying everything. The floor, from the statics of one leg (massless shin, y–z plane): a
/// foot's push (f_y, f_z) at its centre of pressure gives its ankle the torque τ_A and its hip
/// τ_H = τ_A + 0.1 f_z + 0.8 f_y (the hip 0.1 m inward and 0.8 m above the ankle). Friction
/// bounds |f_y| ≤ μ f_z (the pyramid's edges lie on the cone along y), so
/// |τ_H − τ_A| ≥ 0.8 (tan θ − μ) f_z, and one of the two is at least half of that. The foot that
/// carries more carries at least Mg/2: some joint needs 0.4 (tan θ − μ) Mg/2, whatever the split.
#[test]
fn with_too_little_friction_the_joints_take_what_the_feet_cannot() {
    let model = biped();
    let (mu, tan) = (0.05, 0.1 / 0.8);
    let tau = standing_torques(&model, Some(feet(&model, &["left_sole", "right_sole"], mu)));
    let worst = tau.iter().fold(0.0_f64, |m, t| m.max(t.abs()));
    let floor = 0.4 * (tan - mu) * MASS * G / 2.0;
    // The split keeps the wrench balance to a millionth of the weight (its rows' weight): over
    // the body's 1 m height that may lower a torque by 1e-6 Mg · 1 m below the exact statics.
    assert!(worst >= floor - 1e-6 * MASS * G, "{tau:?} against at least {floor}");
    assert!(worst < 0.5 * MASS * G * 0.2, "{tau:?}: sharing needs less than half the one-legged torque");
}

/// Which link is the root is the model's choice, not the body's: rooted at its pelvis, with no
/// foot fixed, the biped on both feet has the same least-effort split and the same torques (in
/// magnitude: a joint run from the other side turns the other way). The pelvis, now the fixed
/// base, carries nothing: the feet carry the whole body (floating-base inverse dynamics). On the
/// friction-limited stance, where the torques are not zero. The bound: the two problems are the
/// same (same contacts, same edges, the same objective of the same pushes) but for the moments'
/// reference point in the weighted balance rows, so each solution is within the solver's own
/// error of the exact split: its ridge's bias, √ρ‖λ‖/2 of the 100 N·m limit (0.056 N·m, as in
/// the truss), and the balance rows' miss of 1e-6 body weights over the body's 1 m (3e-4 N·m).
/// Twice their sum: 0.12 N·m, against torques of 4.4 N·m here and 0 or 59 N·m if the base's
/// reaction or the feet were taken wrong.
#[test]
fn rooted_at_the_pelvis_the_biped_needs_the_same_torques() {
    let (sole, pelvis) = (biped(), biped_from_the_pelvis());
    let both = ["left_sole", "right_sole"];
    let from_sole = standing_torques(&sole, Some(feet(&sole, &both, 0.05)));
    let from_pelvis = standing_torques(&pelvis, Some(feet(&pelvis, &both, 0.05)));
    let scale = from_sole.iter().fold(0.0_f64, |m, t| m.max(t.abs()));
    assert!(scale > 1.0, "{from_sole:?}");
    for (i, name) in ["left_ankle", "left_hip", "right_hip", "right_ankle"].iter().enumerate() {
        let j = pelvis.variables().iter().position(|v| v.name == *name).unwrap();
        assert!((from_sole[i] - from_pelvis[j]).abs() < 0.12, "{name}: {from_sole:?} against {from_pelvis:?}");
    }
    // Without the stance, the fixed pelvis would hold the body up: no torque at all.
    assert!(standing_torques(&pelvis, None).iter().all(|t| t.abs() < 1e-12), "a fixed pelvis");
}
