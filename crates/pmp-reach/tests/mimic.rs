//! A chain through a mimic joint (multiplier ≠ 1, offset ≠ 0) reaches targets, checked by a
//! forward kinematics written here: planar rotations composed by hand, q₃ = m·q₂ + c.

use nalgebra::{Matrix3, Vector3};
use pmp_reach::{Mode, ReachOptions, Reacher, SplitMix64, Target};
use pmp_urdf::Robot;

/// Link lengths (m): joint 1 → joint 2 → joint 3 (the mimic) → joint 4 → tip, along x.
const LENGTHS: [f64; 4] = [0.4, 0.3, 0.25, 0.15];
/// The mimic joint 3 follows joint 2: q₃ = MULTIPLIER·q₂ + OFFSET.
const MULTIPLIER: f64 = 0.5;
const OFFSET: f64 = 0.3;
/// Joint 1's, 2's and 4's ranges, and the mimic's own range, which is the tighter one for its
/// master: −0.5 ≤ 0.5 q₂ + 0.3 ≤ 1.2 ⇔ −1.6 ≤ q₂ ≤ 1.8 (inside joint 2's ±2).
const LIMITS: [(f64, f64); 3] = [(-2.5, 2.5), (-2.0, 2.0), (-2.0, 2.0)];
const MIMIC_LIMITS: (f64, f64) = (-0.5, 1.2);

/// Four revolute joints about z in one plane; joint 3 mimics joint 2.
fn urdf() -> String {
    let joint = |i: usize, x: f64, limits: (f64, f64), mimic: &str| {
        format!(
            r#"<joint name="j{i}" type="revolute"><parent link="l{p}"/><child link="l{i}"/>
               <origin xyz="{x} 0 0"/><axis xyz="0 0 1"/>
               <limit lower="{}" upper="{}" effort="1" velocity="1"/>{mimic}</joint><link name="l{i}"/>"#,
            limits.0,
            limits.1,
            p = i - 1,
        )
    };
    let mimic = format!(r#"<mimic joint="j2" multiplier="{MULTIPLIER}" offset="{OFFSET}"/>"#);
    format!(
        r#"<robot name="mimic_arm"><link name="l0"/>{}{}{}{}
           <joint name="tip_joint" type="fixed"><parent link="l4"/><child link="tip"/>
           <origin xyz="{} 0 0"/></joint><link name="tip"/></robot>"#,
        joint(1, 0.0, LIMITS[0], ""),
        joint(2, LENGTHS[0], LIMITS[1], ""),
        joint(3, LENGTHS[1], MIMIC_LIMITS, &mimic),
        joint(4, LENGTHS[2], LIMITS[2], ""),
        LENGTHS[3],
    )
}

/// The tip's position and heading φ for the three independent variables (q₁, q₂, q₄): the
/// heading after joint k is θ₁ + … + θₖ, and each link adds its length along that heading.
fn fk(q: &[f64]) -> (Vector3<f64>, f64) {
    let theta = [q[0], q[1], MULTIPLIER * q[1] + OFFSET, q[2]];
    let (mut p, mut heading) = (Vector3::zeros(), 0.0);
    for (t, l) in theta.iter().zip(LENGTHS) {
        heading += t;
        p += l * Vector3::new(heading.cos(), heading.sin(), 0.0);
    }
    (p, heading)
}

fn rz(angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Targets of the hand-written FK at postures drawn uniformly inside every range, the mimic's
/// included (so each is reachable), from a fixed seed.
fn targets(count: usize) -> Vec<(Vector3<f64>, f64)> {
    let mut rng = SplitMix64::new(41);
    let mut uniform = |(lo, hi): (f64, f64)| lo + (hi - lo) * rng.next_f64();
    let master = (
        LIMITS[1].0.max((MIMIC_LIMITS.0 - OFFSET) / MULTIPLIER),
        LIMITS[1].1.min((MIMIC_LIMITS.1 - OFFSET) / MULTIPLIER),
    );
    (0..count)
        .map(|_| {
            let q = [uniform(LIMITS[0]), uniform(master), uniform(LIMITS[2])];
            fk(&q)
        })
        .collect()
}

/// |φ − ψ| wrapped to [0, π]: the angle of Rz(ψ)ᵀ Rz(φ).
fn heading_error(phi: f64, psi: f64) -> f64 {
    let e = (phi - psi).rem_euclid(std::f64::consts::TAU);
    e.min(std::f64::consts::TAU - e)
}

#[test]
fn a_chain_through_a_mimic_joint_reaches_its_targets_by_an_fk_of_our_own() {
    let robot = Robot::from_urdf_str(&urdf()).unwrap();
    let model = robot.chain("l0", "tip").unwrap().into_model();
    assert_eq!(model.dof(), 3, "the mimic joint has no variable of its own");
    // The mimic's range is folded into its master's: −1.6 ≤ q₂ ≤ 1.8.
    let l = model.variables()[1].limits.unwrap();
    assert!((l.lower + 1.6).abs() < 1e-12 && (l.upper - 1.8).abs() < 1e-12, "{l:?}");
    for mode in [Mode::Position, Mode::Pose] {
        let reacher = Reacher::new(model.clone(), "tip", ReachOptions { mode, ..ReachOptions::default() }).unwrap();
        let targets = targets(100);
        let mut reached = 0;
        for (i, (p, phi)) in targets.iter().enumerate() {
            let target = match mode {
                Mode::Position => Target::position(*p).unwrap(),
                Mode::Pose => Target::pose(*p, rz(*phi)).unwrap(),
            };
            let r = reacher.reach(&target).unwrap();
            let (tip, heading) = fk(&r.q);
            let position_error = (tip - p).norm();
            // Two double-precision FKs of one posture (4 rotations, 4 links of ≤ 0.4 m) agree to
            // a few ulps of 1 m, ~1e-15 m; 1e-12 still catches a mimic read with any other
            // multiplier or offset, which moves the tip by ~0.25·Δθ m.
            assert!((position_error - r.position_error_m).abs() < 1e-12, "{mode:?} {i}: {position_error} vs {r:?}");
            if let Some(reported) = r.orientation_error_rad {
                let own = heading_error(heading, *phi);
                // Both are accurate to a few ulps (pmp's by atan2 of the rotation's sine and
                // cosine, ours by wrapping φ − ψ): 1e-12 rad.
                assert!((own - reported).abs() < 1e-12, "{mode:?} {i}: {own} vs {reported}");
                assert!(own <= 1e-3, "{mode:?} {i}: heading off by {own} rad");
            }
            // The tip stays in its plane, and every joint, the mimic included, in its range.
            assert!(tip.z.abs() < 1e-12);
            let mimic = MULTIPLIER * r.q[1] + OFFSET;
            let inside = r.q.iter().zip(LIMITS).all(|(q, (lo, hi))| lo <= *q && *q <= hi)
                && MIMIC_LIMITS.0 - 1e-12 <= mimic
                && mimic <= MIMIC_LIMITS.1 + 1e-12;
            assert_eq!(inside, r.within_limits, "{mode:?} {i}: q {:?}, mimic {mimic}", r.q);
            assert!(position_error <= 1e-4 && inside, "{mode:?} {i}: {r:?}");
            reached += r.reached as usize;
        }
        // Every target is the FK of a posture inside the ranges: all are reachable.
        assert_eq!(reached, targets.len(), "{mode:?}");
        println!("{mode:?}: {reached} of {} targets reached", targets.len());
    }
}
