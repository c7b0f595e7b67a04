//! Inverse dynamics against the closed-form Lagrangian torques of a 2-link planar arm, the
//! builder's mass lumping and rate limits, typed errors for bad input, and no allocation.

use nalgebra::{Matrix3, Rotation3, Vector3};
use pmp_chain::{ChainError, Data, Inertial, JointSpec, Model, ModelBuilder, Pose, gravity_torques, rnea};
use pmp_testkit::allocations_in;
use pmp_testkit::rng::SplitMix64;

#[global_allocator]
static GLOBAL: pmp_testkit::Counting = pmp_testkit::Counting;

const G: f64 = 9.81;

/// The planar arm's parameters: link lengths, masses, centres of mass along each link, and
/// each body's inertia about its centre of mass around z.
struct Planar {
    l1: f64,
    m1: f64,
    lc1: f64,
    i1: f64,
    m2: f64,
    lc2: f64,
    i2: f64,
}

/// τ of the 2-link planar arm (joints about z, angles from x, gravity −y), from its Lagrangian
/// (Spong, Hutchinson & Vidyasagar, *Robot Modeling and Control*, §7.4.2 (7.83)-(7.85)):
/// M₁₁ = m₁lc₁² + m₂(l₁² + lc₂² + 2l₁lc₂ cos q₂) + I₁ + I₂, M₁₂ = m₂(lc₂² + l₁lc₂ cos q₂) + I₂,
/// M₂₂ = m₂lc₂² + I₂, h = −m₂l₁lc₂ sin q₂, g₁ = (m₁lc₁ + m₂l₁) g cos q₁ + m₂lc₂ g cos(q₁+q₂),
/// g₂ = m₂lc₂ g cos(q₁+q₂).
fn closed_form(p: &Planar, q: [f64; 2], v: [f64; 2], a: [f64; 2]) -> [f64; 2] {
    let c2 = q[1].cos();
    let m11 = p.m1 * p.lc1 * p.lc1 + p.m2 * (p.l1 * p.l1 + p.lc2 * p.lc2 + 2.0 * p.l1 * p.lc2 * c2) + p.i1 + p.i2;
    let m12 = p.m2 * (p.lc2 * p.lc2 + p.l1 * p.lc2 * c2) + p.i2;
    let m22 = p.m2 * p.lc2 * p.lc2 + p.i2;
    let h = -p.m2 * p.l1 * p.lc2 * q[1].sin();
    let g12 = p.m2 * p.lc2 * G * (q[0] + q[1]).cos();
    let g1 = (p.m1 * p.lc1 + p.m2 * p.l1) * G * q[0].cos() + g12;
    [
        m11 * a[0] + m12 * a[1] + h * v[1] * v[1] + 2.0 * h * v[0] * v[1] + g1,
        m12 * a[0] + m22 * a[1] - h * v[0] * v[0] + g12,
    ]
}

/// The arm as a model: link 1 a rod with a tensor whose x/y entries must not matter (only I_zz
/// enters a rotation about z), link 2 split into a rod and a tool on a fixed joint whose tensor
/// is stated in axes turned about x (so the lumping must rotate and shift it). Returns the model
/// and the planar parameters of the lumped second body, computed by hand.
fn planar_arm() -> (Model, Planar) {
    let (l1, l2) = (0.8, 0.6);
    let (m1, m2a, m2b) = (2.5, 1.5, 0.7);
    let i1 = m1 * l1 * l1 / 12.0;
    let i2a = m2a * l2 * l2 / 12.0;
    // The tool: diag(ia, ib, ic) in axes turned by φ about x → I_zz = ib sin²φ + ic cos²φ.
    let (ia, ib, ic, phi) = (0.01, 0.02, 0.03, 0.7_f64);
    let tool_zz = ib * phi.sin().powi(2) + ic * phi.cos().powi(2);
    let mut b = ModelBuilder::new("planar", "base");
    b.add_joint(JointSpec::continuous("j1", "base", "link1").axis(Vector3::z())).unwrap();
    b.add_joint(JointSpec::continuous("j2", "link1", "link2").at(l1, 0.0, 0.0).axis(Vector3::z())).unwrap();
    b.add_joint(JointSpec::fixed("tool_joint", "link2", "tool").at(l2, 0.0, 0.0)).unwrap();
    let mut t1 = Matrix3::from_diagonal(&Vector3::new(0.004, 0.05, i1));
    t1[(0, 1)] = 0.001;
    t1[(1, 0)] = 0.001;
    b.set_inertial("link1", Inertial::new(m1, Vector3::new(l1 / 2.0, 0.0, 0.0), t1).unwrap()).unwrap();
    let rod2 =
        Inertial::new(m2a, Vector3::new(l2 / 2.0, 0.0, 0.0), Matrix3::from_diagonal(&Vector3::new(0.0, i2a, i2a)));
    b.set_inertial("link2", rod2.unwrap()).unwrap();
    let turned =
        Pose::from_parts(nalgebra::Translation3::new(0.0, 0.0, 0.0), Rotation3::from_euler_angles(phi, 0.0, 0.0));
    let tool = Inertial::new(m2b, Vector3::zeros(), Matrix3::from_diagonal(&Vector3::new(ia, ib, ic))).unwrap();
    b.set_inertial("tool", tool.transformed(&turned)).unwrap();
    // A mass on the base never moves: it must change nothing.
    b.set_inertial("base", Inertial::point_mass(100.0, Vector3::new(0.3, 0.0, 0.0)).unwrap()).unwrap();
    let model = b.build().unwrap();
    let m2 = m2a + m2b;
    let lc2 = (m2a * l2 / 2.0 + m2b * l2) / m2;
    let i2 = i2a + m2a * (l2 / 2.0 - lc2).powi(2) + tool_zz + m2b * (l2 - lc2).powi(2);
    (model, Planar { l1, m1, lc1: l1 / 2.0, i1, m2, lc2, i2 })
}

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let err = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    err / b.iter().map(|y| y.abs()).fold(0.0, f64::max)
}

#[test]
fn planar_arm_matches_its_lagrangian() {
    let (model, p) = planar_arm();
    assert!(model.has_inertia());
    assert!((model.moving_mass() - (p.m1 + p.m2)).abs() < 1e-15, "the base's mass is not a moving body's");
    let mut data = Data::new(&model);
    let mut rng = SplitMix64::new(7);
    let mut worst = 0.0_f64;
    let mut tau = [0.0; 2];
    for _ in 0..1000 {
        let mut draw = |s: f64| [rng.uniform(-s, s), rng.uniform(-s, s)];
        let (q, v, a) = (draw(3.1), draw(4.0), draw(10.0));
        rnea(&model, &mut data, &q, &v, &a, &Vector3::new(0.0, -G, 0.0), &mut tau).unwrap();
        worst = worst.max(rel(&tau, &closed_form(&p, q, v, a)));
    }
    // Both sides are ~30 flops of magnitude ≤ 100 N·m: round-off is a few ε, far below 1e-12.
    println!("planar arm: max relative error {worst:e}");
    assert!(worst <= 1e-12, "{worst:e}");
    // At rest only gravity remains; gravity along the joint axes does nothing.
    gravity_torques(&model, &mut data, &[0.3, -0.4], &Vector3::new(0.0, -G, 0.0), &mut tau).unwrap();
    assert!(rel(&tau, &closed_form(&p, [0.3, -0.4], [0.0; 2], [0.0; 2])) <= 1e-12);
    gravity_torques(&model, &mut data, &[0.3, -0.4], &Vector3::new(0.0, 0.0, -G), &mut tau).unwrap();
    assert!(tau.iter().all(|t| t.abs() < 1e-12), "{tau:?}");
}

#[test]
fn a_mimic_joint_adds_its_torque_times_its_multiplier() {
    // A second arm whose elbow mimics the first arm's elbow (q = −2 q₁ + 0.1) weighs on the
    // shared variable as −2 × its own torque: compare with the same arm as a free joint.
    let build = |mimic: bool| {
        let mut b = ModelBuilder::new("pair", "base");
        b.add_joint(JointSpec::continuous("a", "base", "a1").axis(Vector3::y())).unwrap();
        let elbow = JointSpec::continuous("b", "a1", "b1").at(0.0, 0.0, 0.5).axis(Vector3::y());
        b.add_joint(if mimic { elbow.mimic("a", -2.0, 0.1) } else { elbow }).unwrap();
        let rod = Inertial::new(1.0, Vector3::new(0.1, 0.0, 0.25), Matrix3::identity() * 0.01).unwrap();
        b.set_inertial("a1", rod).unwrap();
        b.set_inertial("b1", rod).unwrap();
        b.build().unwrap()
    };
    let (mimic, free) = (build(true), build(false));
    assert_eq!(mimic.dof(), 1);
    let (q, v, a) = (0.4, -1.3, 2.0);
    let g = Vector3::new(0.0, 0.0, -G);
    let mut tau_free = [0.0; 2];
    rnea(&free, &mut Data::new(&free), &[q, -2.0 * q + 0.1], &[v, -2.0 * v], &[a, -2.0 * a], &g, &mut tau_free)
        .unwrap();
    let mut tau = [0.0; 1];
    rnea(&mimic, &mut Data::new(&mimic), &[q], &[v], &[a], &g, &mut tau).unwrap();
    let expect = tau_free[0] - 2.0 * tau_free[1];
    assert!((tau[0] - expect).abs() <= 1e-13 * expect.abs().max(1.0), "{} vs {expect}", tau[0]);
}

#[test]
fn rate_limits_are_kept_per_variable() {
    let mut b = ModelBuilder::new("limits", "base");
    b.add_joint(JointSpec::revolute("a", "base", "l1").limits(-1.0, 1.0).velocity_limit(2.0).effort_limit(50.0))
        .unwrap();
    b.add_joint(JointSpec::prismatic("b", "l1", "l2").limits(0.0, 0.2).velocity_limit(0.3)).unwrap();
    // A mimic joint's own rate limits do not reach the variable: its master's do.
    b.add_joint(JointSpec::revolute("c", "l2", "l3").mimic("a", 1.0, 0.0).velocity_limit(0.01)).unwrap();
    let model = b.build().unwrap();
    assert_eq!(model.velocity_limits(), vec![Some(2.0), Some(0.3)]);
    assert_eq!(model.effort_limits(), vec![Some(50.0), None]);
    assert_eq!(Model::paper_arm().velocity_limits(), vec![None; 7]);
    assert!(!Model::paper_arm().has_inertia());
    for (spec, what, value) in [
        (JointSpec::revolute("x", "base", "y").velocity_limit(0.0), "velocity", 0.0),
        (JointSpec::revolute("x", "base", "y").velocity_limit(-1.0), "velocity", -1.0),
        (JointSpec::revolute("x", "base", "y").effort_limit(f64::INFINITY), "effort", f64::INFINITY),
    ] {
        let mut b = ModelBuilder::new("bad", "base");
        let e = b.add_joint(spec).err().unwrap();
        assert!(
            matches!(&e, ChainError::BadRateLimit { joint, what: w, value: v } if joint == "x" && *w == what && *v == value),
            "{e}"
        );
    }
    let mut b = ModelBuilder::new("nan", "base");
    let e = b.add_joint(JointSpec::revolute("x", "base", "y").effort_limit(f64::NAN)).err().unwrap();
    assert!(matches!(e, ChainError::BadRateLimit { what: "effort", .. }), "{e}");
}

#[test]
fn bad_input_gets_typed_errors() {
    let (model, _) = planar_arm();
    let mut data = Data::new(&model);
    let g = Vector3::new(0.0, 0.0, -G);
    let mut tau = [0.0; 2];
    let ok = [0.1, 0.2];
    let e = rnea(&model, &mut data, &[0.1], &ok, &ok, &g, &mut tau).unwrap_err();
    assert!(matches!(e, ChainError::DofMismatch { expected: 2, got: 1 }), "{e}");
    let e = rnea(&model, &mut data, &ok, &[0.1; 3], &ok, &g, &mut tau).unwrap_err();
    assert!(matches!(e, ChainError::LengthMismatch { what: "v", expected: 2, got: 3 }), "{e}");
    let e = rnea(&model, &mut data, &ok, &ok, &[], &g, &mut tau).unwrap_err();
    assert!(matches!(e, ChainError::LengthMismatch { what: "a", .. }), "{e}");
    let e = rnea(&model, &mut data, &ok, &ok, &ok, &g, &mut [0.0; 3]).unwrap_err();
    assert!(matches!(e, ChainError::LengthMismatch { what: "tau", .. }), "{e}");
    let e = rnea(&model, &mut data, &[0.1, f64::NAN], &ok, &ok, &g, &mut tau).unwrap_err();
    assert!(matches!(&e, ChainError::NonFiniteConfiguration { index: 1, name, .. } if name == "j2"), "{e}");
    let e = rnea(&model, &mut data, &ok, &[f64::INFINITY, 0.0], &ok, &g, &mut tau).unwrap_err();
    assert!(matches!(&e, ChainError::NonFiniteValue { what: "v", index: 0, name, .. } if name == "j1"), "{e}");
    assert_eq!(e.to_string(), "v value 0 (`j1`) is not finite: inf");
    let e = rnea(&model, &mut data, &ok, &ok, &[0.0, f64::NAN], &g, &mut tau).unwrap_err();
    assert!(matches!(e, ChainError::NonFiniteValue { what: "a", index: 1, .. }), "{e}");
    let e = rnea(&model, &mut data, &ok, &ok, &ok, &Vector3::new(0.0, f64::NAN, 0.0), &mut tau).unwrap_err();
    assert!(matches!(&e, ChainError::NonFinite { what } if what == "gravity"), "{e}");
    let e = gravity_torques(&model, &mut data, &ok, &g, &mut [0.0; 1]).unwrap_err();
    assert!(matches!(e, ChainError::LengthMismatch { what: "tau", .. }), "{e}");
    // Bad mass properties name the link.
    let mut b = ModelBuilder::new("m", "base");
    b.add_joint(JointSpec::continuous("j", "base", "l")).unwrap();
    b.add_frame("tcp", "l", Pose::identity()).unwrap();
    let negative = Inertial { mass: -1.0, com: Vector3::zeros(), inertia: Matrix3::zeros() };
    let e = b.set_inertial("l", negative).err().unwrap();
    assert!(matches!(&e, ChainError::BadInertial { what, .. } if what == "link `l` inertial"), "{e}");
    assert!(matches!(b.set_inertial("ghost", negative).err().unwrap(), ChainError::UnknownLink(_)));
    let point = Inertial::point_mass(1.0, Vector3::zeros()).unwrap();
    assert!(
        matches!(b.set_inertial("tcp", point).err().unwrap(), ChainError::UnknownLink(_)),
        "a user frame is no link"
    );
}

#[test]
fn rnea_does_not_allocate() {
    let (model, _) = planar_arm();
    let mut data = Data::new(&model);
    let mut tau = [0.0; 2];
    let g = Vector3::new(0.0, 0.0, -G);
    let count = allocations_in(|| {
        for k in 0..10 {
            let x = 0.1 * k as f64;
            rnea(&model, &mut data, &[x, -x], &[1.0, x], &[x, 2.0], &g, &mut tau).unwrap();
            gravity_torques(&model, &mut data, &[x, x], &g, &mut tau).unwrap();
        }
    });
    assert_eq!(count, 0);
}

/// A small tree on a massive base: a trunk (revolute) with two branches, one ending in a
/// prismatic slide, a link fixed to the trunk, masses everywhere.
fn tree() -> Model {
    let mut b = ModelBuilder::new("tree", "base");
    let body = |m: f64, x: f64, y: f64, z: f64| {
        let i = Matrix3::new(0.02, 0.001, 0.0, 0.001, 0.03, 0.002, 0.0, 0.002, 0.01) * m;
        Inertial::new(m, Vector3::new(x, y, z), i).unwrap()
    };
    b.add_joint(JointSpec::revolute("trunk", "base", "torso").at(0.0, 0.0, 0.3).axis(Vector3::z())).unwrap();
    b.add_joint(JointSpec::fixed("head_mount", "torso", "head").at(0.0, 0.0, 0.4)).unwrap();
    b.add_joint(JointSpec::revolute("left", "torso", "left_arm").at(0.0, 0.2, 0.3).axis(Vector3::new(1.0, 0.5, 0.0)))
        .unwrap();
    b.add_joint(JointSpec::prismatic("slide", "left_arm", "left_hand").at(0.0, 0.3, 0.0).axis(Vector3::y())).unwrap();
    b.add_joint(JointSpec::revolute("right", "torso", "right_arm").at(0.0, -0.2, 0.3).axis(Vector3::x())).unwrap();
    for (link, inertial) in [
        ("base", body(3.0, 0.02, 0.0, 0.05)),
        ("torso", body(8.0, 0.0, 0.01, 0.15)),
        ("head", body(2.0, 0.0, 0.0, 0.08)),
        ("left_arm", body(1.5, 0.0, 0.15, 0.0)),
        ("left_hand", body(0.4, 0.0, 0.05, 0.01)),
        ("right_arm", body(1.5, 0.0, -0.15, 0.0)),
    ] {
        b.set_inertial(link, inertial).unwrap();
    }
    b.build().unwrap()
}

/// The whole body's linear and angular momentum (about the origin) at q with velocity v, link
/// by link from forward kinematics alone: each link's centre of mass and orientation at q ± δv,
/// central differences for their rates (ω from Ṙ Rᵀ). Independent of the Newton–Euler passes.
fn momentum(model: &Model, q: &[f64], v: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
    let delta = 1e-5;
    let at = |s: f64| {
        let qs: Vec<f64> = q.iter().zip(v).map(|(q, v)| q + s * v).collect();
        let mut data = Data::new(model);
        data.update(model, &qs).unwrap();
        data
    };
    let (minus, mid, plus) = (at(-delta), at(0.0), at(delta));
    let (mut p, mut l) = (Vector3::zeros(), Vector3::zeros());
    for name in model.frames() {
        let frame = model.frame_id(name).unwrap();
        let Some(inertial) = model.link_inertial(frame) else { continue };
        let centre = |d: &Data| (d.frame_pose(frame) * nalgebra::Point3::from(inertial.com)).coords;
        let c = centre(&mid);
        let cdot = (centre(&plus) - centre(&minus)) / (2.0 * delta);
        let r = mid.frame_pose(frame).rotation;
        let rdot =
            (plus.frame_pose(frame).rotation.matrix() - minus.frame_pose(frame).rotation.matrix()) / (2.0 * delta);
        let w = rdot * r.matrix().transpose();
        let omega = Vector3::new(w[(2, 1)] - w[(1, 2)], w[(0, 2)] - w[(2, 0)], w[(1, 0)] - w[(0, 1)]) / 2.0;
        let inertia = r.matrix() * inertial.inertia * r.matrix().transpose();
        p += cdot * inertial.mass;
        l += c.cross(&(cdot * inertial.mass)) + inertia * omega;
    }
    (p, l)
}

/// The base's reaction is the rate of the whole body's momentum less gravity's wrench (Newton
/// and Euler on the whole body): at rest exactly the weight held up at the centre of mass; in
/// motion, against the momentum's rate by central differences along q(t) = q + v t + a t²/2.
/// The bound: nested differences (δ = 1e-5 inside h = 1e-4) leave ~1e-16/(δh) ≈ 1e-7 of
/// round-off and O(h²) ≈ 1e-8 of truncation on forces of tens of newtons: 1e-5 relative.
#[test]
fn the_base_reaction_is_the_momentum_rate_less_gravity() {
    let model = tree();
    let gravity = Vector3::new(0.0, 0.0, -G);
    let mass = model.total_mass();
    let mut rng = SplitMix64::new(5);
    let mut data = Data::new(&model);
    let mut tau = vec![0.0; model.dof()];
    for _ in 0..20 {
        let mut draw = |s: f64| (0..model.dof()).map(|_| s * (2.0 * rng.unit() - 1.0)).collect::<Vec<f64>>();
        let (q, v, a) = (draw(1.5), draw(2.0), draw(5.0));
        let zero = vec![0.0; model.dof()];
        // At rest: F = −M g at the centre of mass.
        let (f, m) = pmp_chain::rnea_reaction(&model, &mut data, &q, &zero, &zero, &gravity, &mut tau).unwrap();
        let c = pmp_chain::CenterOfMass::new(&model).update(&model, &data).unwrap().coords;
        assert!((f - (-gravity * mass)).norm() < 1e-12 * mass * G, "{f}");
        assert!((m - c.cross(&f)).norm() < 1e-12 * mass * G, "{m} against {}", c.cross(&f));
        // The torques are rnea's.
        let mut plain = vec![0.0; model.dof()];
        let (f, m) = pmp_chain::rnea_reaction(&model, &mut data, &q, &v, &a, &gravity, &mut tau).unwrap();
        rnea(&model, &mut data, &q, &v, &a, &gravity, &mut plain).unwrap();
        assert_eq!(tau, plain);
        // In motion: F = Ṗ − M g, N = L̇ − c × M g.
        let h = 1e-4;
        let state = |t: f64| {
            let qt: Vec<f64> = (0..q.len()).map(|i| q[i] + v[i] * t + 0.5 * a[i] * t * t).collect();
            let vt: Vec<f64> = (0..q.len()).map(|i| v[i] + a[i] * t).collect();
            momentum(&model, &qt, &vt)
        };
        let ((p0, l0), (p1, l1)) = (state(-h), state(h));
        let (pdot, ldot) = ((p1 - p0) / (2.0 * h), (l1 - l0) / (2.0 * h));
        let weight = -gravity * mass;
        let scale = weight.norm() + pdot.norm();
        assert!((f - (pdot + weight)).norm() < 1e-5 * scale, "force {f} against {}", pdot + weight);
        let turn = ldot + c.cross(&weight);
        assert!((m - turn).norm() < 1e-5 * (scale + ldot.norm()), "moment {m} against {turn}");
    }
}
