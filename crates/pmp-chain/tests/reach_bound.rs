//! `Model::reach_bound`: no posture puts a frame farther from its chain's first joint than the
//! bound, and the bound is tight where the arm can stretch straight.

use pmp_chain::{Data, JointSpec, Model, ModelBuilder, PAPER_L1, PAPER_L2, PAPER_L3};

/// Distances of `frame` from the first joint's origin over a grid of random postures.
fn distances(model: &Model, frame: &str, samples: usize) -> (f64, Vec<f64>) {
    let id = model.frame_id(frame).unwrap();
    let (first, bound) = model.reach_bound(id).unwrap();
    let mut data = Data::new(model);
    let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let out = (0..samples)
        .map(|_| {
            let q: Vec<f64> = model
                .variables()
                .iter()
                .map(|v| v.limits.map_or(6.0 * next() - 3.0, |l| l.lower + (l.upper - l.lower) * next()))
                .collect();
            data.update(model, &q).unwrap();
            (data.frame_position(id) - data.joint_origin_axis(first).0).norm()
        })
        .collect();
    (bound, out)
}

#[test]
fn the_paper_arm_reaches_at_most_its_three_segments() {
    let arm = Model::paper_arm();
    let (bound, d) = distances(&arm, "hand_tip", 2000);
    // Shoulder, elbow and wrist joints sit at the segment ends: the bound is the stretched arm.
    assert!((bound - (PAPER_L1 + PAPER_L2 + PAPER_L3)).abs() < 1e-12, "{bound}");
    assert!(d.iter().all(|&x| x <= bound + 1e-12));
    // The elbow straight (q4 = 0) puts the hand at the bound exactly.
    let mut data = Data::new(&arm);
    data.update(&arm, &[0.3, 0.2, -0.1, 0.0, 0.0, 0.0, 0.0]).unwrap();
    let (first, _) = arm.reach_bound(arm.frame_id("hand_tip").unwrap()).unwrap();
    let stretched = (data.frame_position(arm.frame_id("hand_tip").unwrap()) - data.joint_origin_axis(first).0).norm();
    assert!((stretched - bound).abs() < 1e-12, "{stretched} vs {bound}");
}

#[test]
fn a_prismatic_joint_adds_its_travel_and_a_fixed_frame_has_no_bound() {
    let mut b = ModelBuilder::new("slide", "base");
    b.add_joint(JointSpec::prismatic("slide", "base", "carriage").limits(-0.2, 0.5)).unwrap();
    b.add_joint(JointSpec::revolute("turn", "carriage", "arm").at(0.0, 0.0, 0.1).limits(-3.0, 3.0)).unwrap();
    b.add_frame("tip", "arm", pmp_chain::Pose::translation(0.3, 0.0, 0.0)).unwrap();
    b.add_frame("plate", "base", pmp_chain::Pose::translation(0.0, 0.0, 1.0)).unwrap();
    let m = b.build().unwrap();
    let (bound, d) = distances(&m, "tip", 2000);
    assert!((bound - (0.3 + 0.1 + 2.0 * 0.5)).abs() < 1e-12, "{bound}");
    assert!(d.iter().all(|&x| x <= bound));
    assert_eq!(m.reach_bound(m.frame_id("plate").unwrap()), None);
}
