//! Mass properties and rate limits read from URDF, and inverse dynamics on URDF models against
//! finite differences of the Lagrangian L = T − V (independent of RNEA's recursion: the energies
//! come from each link's own `<inertial>` and the velocities `Data::point_velocity` /
//! `Data::angular_velocity` give, so neither the lumping nor the recursion is trusted).

use nalgebra::Vector3;
use pmp_chain::{Data, Model, rnea};
use pmp_testkit::rng::SplitMix64;
use pmp_urdf::{Robot, Selection, UrdfError};

const GRAVITY: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

/// Kinetic and potential energy at (q, q̇): T = Σ ½ m |v_c|² + ½ ωᵀ I ω and V = −Σ m g·c over
/// every link with an `<inertial>`, each at its own centre of mass and tensor.
fn energies(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> (f64, f64) {
    data.update(model, q).unwrap();
    let (mut t, mut u) = (0.0, 0.0);
    for name in model.frames() {
        let frame = model.frame_id(name).unwrap();
        let Some(b) = model.link_inertial(frame) else { continue };
        let pose = data.frame_pose(frame);
        let c = pose * nalgebra::Point3::from(b.com);
        let r = pose.rotation.matrix();
        let inertia = r * b.inertia * r.transpose();
        let vc = data.point_velocity(model, frame, &c, v);
        let w = data.angular_velocity(model, frame, v);
        t += 0.5 * b.mass * vc.norm_squared() + 0.5 * w.dot(&(inertia * w));
        u -= b.mass * GRAVITY.dot(&c.coords);
    }
    (t, u)
}

/// Finite-difference step of the Lagrangian check. A central difference errs by h²/6·|f‴|
/// (truncation) plus ≈ ε·|E|/h (round-off of the energies E it differences). The f here are
/// ∂T/∂q̇ along the motion, ∂T/∂q and ∂V/∂q: trigonometric in q with lever arms ≤ 1.3 m and
/// |q̇| ≤ 1, so |f‴| ≲ 10·max|τ| and truncation ≲ 2e-10 relative at h = 1e-5. The energies
/// stay below 500 J, so each difference's round-off is ≲ 2.2e-16·500/1e-5 ≈ 1.1e-8 N·m, and
/// max|τ| ≥ 1 N·m (asserted): three differences a torque keep the sum under [`FD_TOL`] = 1e-7.
const H: f64 = 1e-5;
const FD_TOL: f64 = 1e-7;

/// τ = d/dt(∂L/∂q̇) − ∂L/∂q by finite differences. T is quadratic in q̇, so ∂T/∂q̇ₖ is exact from
/// a unit-size central difference in q̇ (only round-off); its time derivative along (q̇, q̈) and
/// ∂(T − V)/∂q are central differences with step [`H`].
fn lagrangian_torques(model: &Model, q: &[f64], v: &[f64], a: &[f64]) -> Vec<f64> {
    let n = model.dof();
    let mut data = Data::new(model);
    let mut momentum = |q: &[f64], v: &[f64], k: usize| {
        let (mut up, mut down) = (v.to_vec(), v.to_vec());
        up[k] += 1.0;
        down[k] -= 1.0;
        (energies(model, &mut data, q, &up).0 - energies(model, &mut data, q, &down).0) / 2.0
    };
    let shifted = |x: &[f64], dx: &[f64], s: f64| x.iter().zip(dx).map(|(x, d)| x + s * d).collect::<Vec<_>>();
    let (q_up, q_down) = (shifted(q, v, H), shifted(q, v, -H));
    let (v_up, v_down) = (shifted(v, a, H), shifted(v, a, -H));
    let mut tau = vec![0.0; n];
    for k in 0..n {
        let dp_dt = (momentum(&q_up, &v_up, k) - momentum(&q_down, &v_down, k)) / (2.0 * H);
        let mut e = vec![0.0; n];
        e[k] = 1.0;
        let (t_up, u_up) = energies(model, &mut Data::new(model), &shifted(q, &e, H), v);
        let (t_down, u_down) = energies(model, &mut Data::new(model), &shifted(q, &e, -H), v);
        tau[k] = dp_dt - (t_up - t_down) / (2.0 * H) + (u_up - u_down) / (2.0 * H);
    }
    tau
}

/// max |τ − τ_L| / max |τ_L| of RNEA against the Lagrangian over `count` random motions.
fn worst_against_lagrangian(model: &Model, count: usize, seed: u64) -> f64 {
    let n = model.dof();
    let mut rng = SplitMix64::new(seed);
    let mut data = Data::new(model);
    let mut tau = vec![0.0; n];
    let mut worst: f64 = 0.0;
    for _ in 0..count {
        let q: Vec<f64> = model
            .variables()
            .iter()
            .map(|x| x.limits.map_or((-3.0, 3.0), |l| (l.lower, l.upper)))
            .map(|(lo, hi)| rng.uniform(lo, hi))
            .collect();
        let v: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let a: Vec<f64> = (0..n).map(|_| rng.uniform(-3.0, 3.0)).collect();
        rnea(model, &mut data, &q, &v, &a, &GRAVITY, &mut tau).unwrap();
        let expect = lagrangian_torques(model, &q, &v, &a);
        let scale = expect.iter().fold(0.0_f64, |m, t| m.max(t.abs()));
        assert!(scale > 1.0, "a check on near-zero torques proves nothing");
        let err = tau.iter().zip(&expect).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
        worst = worst.max(err / scale);
    }
    worst
}

/// robots/iiwa14.urdf (kinematics only) with an `<inertial>` for every link: masses, centres and
/// principal moments after the iiwa 14 of Drake's model collection (rounded), each given in
/// axes turned by an `rpy` (so the loader's rotation of the tensor is exercised), with products
/// of inertia; and a 0.8 kg tool on the fixed flange `iiwa_link_ee` (lumped into link 7).
fn iiwa14_with_inertials() -> String {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/iiwa14.urdf")).unwrap();
    let links: [(&str, f64, [f64; 3], [f64; 3]); 9] = [
        ("iiwa_link_0", 5.0, [-0.1, 0.0, 0.07], [0.05, 0.06, 0.03]),
        ("iiwa_link_1", 5.76, [0.0, -0.03, 0.12], [0.033, 0.0333, 0.0123]),
        ("iiwa_link_2", 6.35, [0.0003, 0.059, 0.042], [0.0305, 0.0304, 0.011]),
        ("iiwa_link_3", 3.5, [0.0, 0.03, 0.13], [0.025, 0.0238, 0.0076]),
        ("iiwa_link_4", 3.5, [0.0, 0.067, 0.034], [0.017, 0.0164, 0.006]),
        ("iiwa_link_5", 3.5, [0.0001, 0.021, 0.076], [0.01, 0.0087, 0.00449]),
        ("iiwa_link_6", 1.8, [0.0, 0.0006, 0.0004], [0.0049, 0.0047, 0.0036]),
        ("iiwa_link_7", 1.2, [0.0, 0.0, 0.02], [0.001, 0.001, 0.001]),
        ("iiwa_link_ee", 0.8, [0.01, -0.02, 0.05], [0.002, 0.003, 0.001]),
    ];
    let mut out = text.replace(r#"<link name="iiwa_link_ee"/>"#, r#"<link name="iiwa_link_ee"></link>"#);
    for (k, (name, mass, com, moments)) in links.iter().enumerate() {
        let open = format!(r#"<link name="{name}">"#);
        let (r, p, y) = (0.3 * k as f64, -0.2 + 0.1 * k as f64, 0.5);
        let [ixx, iyy, izz] = moments;
        let (ixy, ixz, iyz) = (0.1 * ixx.min(*iyy), -0.05 * ixx.min(*izz), 0.02 * iyy.min(*izz));
        let inertial = format!(
            r#"{open}<inertial><origin xyz="{} {} {}" rpy="{r} {p} {y}"/><mass value="{mass}"/><inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"/></inertial>"#,
            com[0], com[1], com[2]
        );
        assert!(out.contains(&open), "{name}");
        out = out.replacen(&open, &inertial, 1);
    }
    out
}

#[test]
fn iiwa14_rnea_matches_the_lagrangian() {
    let robot = Robot::from_urdf_str(&iiwa14_with_inertials()).unwrap();
    let model = robot.model();
    assert_eq!(model.dof(), 7);
    // Link 0 is fixed to the base: it carries nothing. The tool is lumped into link 7's body.
    assert!((model.moving_mass() - (5.76 + 6.35 + 3.5 * 3.0 + 1.8 + 1.2 + 0.8)).abs() < 1e-12);
    assert!((model.body_inertial(6).unwrap().mass - 2.0).abs() < 1e-15);
    let worst = worst_against_lagrangian(model, 20, 3);
    println!("iiwa14: max relative error against the Lagrangian {worst:e}");
    assert!(worst <= FD_TOL, "{worst:e}");
}

/// A tree with two moving branches off the torso (the neck, and the lift → shoulder → grip arm),
/// a prismatic joint, a mimic joint (multiplier −1.5), a general axis and a fixed side link, as
/// URDF: the mimic's torque lands on its master through the multiplier.
const TREE: &str = r#"<robot name="tree">
  <link name="base"/>
  <link name="torso"><inertial><origin xyz="0 0.05 0.3" rpy="0.2 0 0.1"/><mass value="8"/>
    <inertia ixx="0.3" ixy="0.01" ixz="0" iyy="0.25" iyz="0.02" izz="0.1"/></inertial></link>
  <link name="slider"><inertial><origin xyz="0.1 0 0"/><mass value="2"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0 0 0.2" rpy="0 0.4 0"/><mass value="3"/>
    <inertia ixx="0.04" ixy="0" ixz="0.003" iyy="0.04" iyz="0" izz="0.005"/></inertial></link>
  <link name="camera"><inertial><origin xyz="0.02 0 0.01"/><mass value="0.5"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="head"><inertial><origin xyz="0.03 0 0.08" rpy="0.1 0.2 0.3"/><mass value="1.5"/>
    <inertia ixx="0.006" ixy="0.0005" ixz="0" iyy="0.007" iyz="0" izz="0.004"/></inertial></link>
  <link name="finger"><inertial><origin xyz="0 0.03 0.05"/><mass value="0.4"/>
    <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0001"/></inertial></link>
  <joint name="waist" type="continuous"><parent link="base"/><child link="torso"/><axis xyz="0 0 1"/></joint>
  <joint name="lift" type="prismatic"><parent link="torso"/><child link="slider"/><origin xyz="0 0 0.5" rpy="0 0.3 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.2" upper="0.4" effort="100" velocity="0.5"/></joint>
  <joint name="shoulder" type="revolute"><parent link="slider"/><child link="arm"/><origin xyz="0.2 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="40" velocity="2"/></joint>
  <joint name="cam_mount" type="fixed"><parent link="torso"/><child link="camera"/><origin xyz="0 0.1 0.6" rpy="0 0 1"/></joint>
  <joint name="neck" type="revolute"><parent link="torso"/><child link="head"/><origin xyz="0 -0.1 0.7" rpy="0.2 0 0"/>
    <axis xyz="0 0.6 0.8"/><limit lower="-1.5" upper="1.5" effort="10" velocity="3"/></joint>
  <joint name="grip" type="revolute"><parent link="arm"/><child link="finger"/><origin xyz="0 0 0.4"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="5" velocity="1"/><mimic joint="shoulder" multiplier="-1.5" offset="0.1"/></joint>
</robot>"#;

#[test]
fn a_tree_with_prismatic_and_mimic_joints_matches_the_lagrangian() {
    let robot = Robot::from_urdf_str(TREE).unwrap();
    let model = robot.model();
    assert_eq!(model.dof(), 4);
    let worst = worst_against_lagrangian(model, 20, 5);
    println!("tree: max relative error against the Lagrangian {worst:e}");
    assert!(worst <= FD_TOL, "{worst:e}");
}

/// max relative difference between RNEA on a selection `cut` and RNEA on the whole tree `full`
/// with the joints not in the selection at rest at 0; `of_cut[i]` is the full variable of the
/// cut's variable i.
fn against_full(full: &Model, cut: &Model, of_cut: &[usize], seed: u64) -> f64 {
    let mut rng = SplitMix64::new(seed);
    let (mut df, mut dc) = (Data::new(full), Data::new(cut));
    let (mut tf, mut tc) = (vec![0.0; full.dof()], vec![0.0; cut.dof()]);
    let mut worst: f64 = 0.0;
    for _ in 0..50 {
        let (mut qf, mut vf, mut af) = (vec![0.0; full.dof()], vec![0.0; full.dof()], vec![0.0; full.dof()]);
        let q: Vec<f64> =
            cut.variables().iter().map(|x| x.limits.map_or(1.0, |l| rng.uniform(l.lower, l.upper))).collect();
        let v: Vec<f64> = (0..cut.dof()).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let a: Vec<f64> = (0..cut.dof()).map(|_| rng.uniform(-3.0, 3.0)).collect();
        for (i, &k) in of_cut.iter().enumerate() {
            (qf[k], vf[k], af[k]) = (q[i], v[i], a[i]);
        }
        rnea(full, &mut df, &qf, &vf, &af, &GRAVITY, &mut tf).unwrap();
        rnea(cut, &mut dc, &q, &v, &a, &GRAVITY, &mut tc).unwrap();
        let scale = of_cut.iter().fold(0.0_f64, |m, &k| m.max(tf[k].abs()));
        assert!(scale > 0.1);
        worst = worst.max(of_cut.iter().enumerate().fold(0.0_f64, |m, (i, &k)| m.max((tc[i] - tf[k]).abs())) / scale);
    }
    worst
}

#[test]
fn a_selection_lumps_the_locked_links_and_drops_those_above_its_base() {
    let robot = Robot::from_urdf_str(TREE).unwrap();
    let full = robot.model();
    let var = |name: &str| full.variable_index(name).unwrap();
    // base → slider locks the shoulder (and its mimic finger) and the neck at 0: the arm and
    // the finger ride on the slider's body, the head on the torso's.
    let chain = robot.chain("base", "slider").unwrap();
    assert_eq!(chain.model().dof(), 2);
    assert!((chain.model().moving_mass() - full.moving_mass()).abs() < 1e-12);
    let lumped = against_full(full, chain.model(), &[var("waist"), var("lift")], 11);
    // torso → finger: the torso and its camera sit on the new base and carry nothing (the waist
    // at 0 puts the torso's frame on the old base's, so gravity is the same vector).
    let upper = robot.chain("torso", "finger").unwrap();
    assert!((upper.model().moving_mass() - (2.0 + 3.0 + 0.4)).abs() < 1e-12, "the head is on the base now");
    let above = against_full(full, upper.model(), &[var("lift"), var("shoulder")], 12);
    // Two tips, base → slider and head: the shoulder locked, both branches moving.
    let two = robot.select(&Selection::new("base").tip("slider").tip("head")).unwrap();
    assert_eq!(two.model().dof(), 3);
    let order: Vec<usize> = two.model().variables().iter().map(|x| var(&x.name)).collect();
    let branches = against_full(full, two.model(), &order, 13);
    println!("selections against the whole tree: {lumped:e}, {above:e}, {branches:e}");
    // Same physics, different summation order (lumped tensors vs. the recursion): round-off.
    assert!(lumped <= 1e-12 && above <= 1e-12 && branches <= 1e-12, "{lumped:e} {above:e} {branches:e}");
}

#[test]
fn velocity_and_effort_limits_are_read_and_zero_means_not_given() {
    let robot = Robot::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/iiwa14.urdf")).unwrap();
    let model = robot.model();
    let efforts: Vec<f64> = model.effort_limits().into_iter().map(Option::unwrap).collect();
    assert_eq!(efforts, [320.0, 320.0, 176.0, 176.0, 110.0, 40.0, 40.0]);
    // 85 deg/s for A1, as the file's comment says KUKA publishes.
    assert!((model.velocity_limits()[0].unwrap() - 85f64.to_radians()).abs() < 1e-15);
    assert!(!model.has_inertia(), "robots/iiwa14.urdf is kinematics only");

    let joint = |limit: &str, kind: &str| {
        format!(
            r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
            <joint name="j" type="{kind}"><parent link="a"/><child link="b"/>{limit}</joint>
            <joint name="k" type="revolute"><parent link="b"/><child link="c"/>
              <limit lower="-1" upper="1" effort="3" velocity="4"/><mimic joint="j" multiplier="2"/></joint></robot>"#
        )
    };
    let read = |limit: &str, kind: &str| {
        let r = Robot::from_urdf_str(&joint(limit, kind))?;
        let m = r.model();
        Ok::<_, UrdfError>((m.velocity_limits(), m.effort_limits(), r.joint("j").unwrap().velocity_limit))
    };
    let given = read(r#"<limit lower="-1" upper="1" effort="12" velocity="2.5"/>"#, "revolute").unwrap();
    // The mimic joint k adds no variable and its own rate limits do not reach j's.
    assert_eq!(given, (vec![Some(2.5)], vec![Some(12.0)], Some(2.5)));
    let zeros = read(r#"<limit lower="-1" upper="1" effort="0" velocity="0"/>"#, "revolute").unwrap();
    assert_eq!(zeros, (vec![None], vec![None], None), "0 means not given, as urdfdom reads it");
    let no_effort = read(r#"<limit lower="-1" upper="1" velocity="3"/>"#, "revolute").unwrap();
    assert_eq!((no_effort.0, no_effort.1), (vec![Some(3.0)], vec![None]));
    let continuous = read(r#"<limit effort="7" velocity="6"/>"#, "continuous").unwrap();
    assert_eq!((continuous.0, continuous.1), (vec![Some(6.0)], vec![Some(7.0)]));
    let prismatic = read(r#"<limit lower="0" upper="0.1" effort="70" velocity="0.2"/>"#, "prismatic").unwrap();
    assert_eq!((prismatic.0, prismatic.1), (vec![Some(0.2)], vec![Some(70.0)]));
    for (limit, attribute) in [
        (r#"<limit lower="-1" upper="1" effort="1" velocity="-2"/>"#, "velocity"),
        (r#"<limit lower="-1" upper="1" effort="-1" velocity="2"/>"#, "effort"),
    ] {
        let e = read(limit, "revolute").unwrap_err();
        assert!(
            matches!(&e, UrdfError::BadRateLimit { joint, attribute: a, .. } if joint == "j" && *a == attribute),
            "{e}"
        );
        assert!(e.to_string().contains(attribute), "{e}");
    }
    // A NaN never reaches the model: the strict number pass refuses it, naming the attribute.
    let e = read(r#"<limit lower="-1" upper="1" effort="1" velocity="nan"/>"#, "revolute").unwrap_err();
    assert!(matches!(&e, UrdfError::BadNumber { attribute, .. } if attribute == "velocity"), "{e}");
}

#[test]
fn a_bad_inertial_names_its_link() {
    let text = r#"<robot name="r"><link name="a"/><link name="b"><inertial><mass value="-1"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
        <joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint></robot>"#;
    let e = Robot::from_urdf_str(text).unwrap_err();
    assert!(e.to_string().contains("link `b` inertial") && e.to_string().contains("negative"), "{e}");
}
