//! Self-collision and body–body fields against independent computations: exclusions against
//! the URDF's joint tree and parry's own distances, torques against finite differences of the
//! potential, stiffness products against the dense stiffness (blocked past 32 DoF), and
//! hull–hull witness points against a brute force over vertices, faces and edges.

mod common;

use common::{Draw, PANDA_MESHES, Rng, closest_point_on_triangle, fixture};
use nalgebra::{DMatrix, DVector, Matrix6xX, Point3, Rotation3, Translation3, Vector3};
use pmp_chain::{Data, Model, Pose};
use pmp_collide::parry3d_f64::query;
use pmp_collide::{
    Barrier, BodyCollisionField, CollideError, CollisionModel, Exclusion, SelfCollisionField, convert, mesh_hull,
};
use pmp_field::{Clock, CouplingField, Field, FieldWork, Pair, Side, State};
use pmp_urdf::{JointType, Robot};

const CLOCK: Clock = Clock { t: 0.0, sigma: &[] };

fn humanoid() -> Robot {
    Robot::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/humanoid.urdf")).unwrap()
}

fn state<'a>(model: &'a Model, data: &'a mut Data, q: &'a [f64]) -> State<'a> {
    data.update(model, q).unwrap();
    State { model, data, q }
}

/// A planar snake of `n` revolute joints (z axes), 5 cm links with capsules of radius 1 cm:
/// curled by `bend` per joint it closes on itself, so that far links meet.
fn snake(n: usize) -> Robot {
    let mut urdf = String::from(r#"<robot name="snake"><link name="l0"/>"#);
    for i in 1..=n {
        urdf += &format!(
            r#"<link name="l{i}"><collision><origin xyz="0.025 0 0" rpy="0 1.5707963267948966 0"/>
               <geometry><capsule radius="0.01" length="0.03"/></geometry></collision></link>
               <joint name="j{i}" type="revolute"><parent link="l{p}"/><child link="l{i}"/>
               <origin xyz="{x} 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>"#,
            p = i - 1,
            x = if i == 1 { 0.0 } else { 0.05 },
        );
    }
    Robot::from_urdf_str(&(urdf + "</robot>")).unwrap()
}

/// The number of moving joints between two links, by walking the URDF's parent links.
fn moving_joints_between(robot: &Robot, a: &str, b: &str) -> usize {
    let path = |link: &str| {
        let mut up = vec![(link.to_owned(), false)];
        while let Some(j) = robot.joints().iter().find(|j| j.child == up.last().unwrap().0) {
            up.push((j.parent.clone(), j.kind != JointType::Fixed));
        }
        up
    };
    let (pa, pb) = (path(a), path(b));
    let common = pa.iter().find(|(l, _)| pb.iter().any(|(m, _)| m == l)).unwrap().0.clone();
    let count = |p: &[(String, bool)]| {
        let upto = p.iter().position(|(l, _)| *l == common).unwrap();
        p[1..=upto].iter().filter(|(_, moving)| *moving).count()
    };
    count(&pa) + count(&pb)
}

#[test]
fn exclusions_follow_the_joint_tree_and_the_reference_posture() {
    let robot = humanoid();
    let model = robot.model();
    let collision = CollisionModel::from_robot(&robot).unwrap();
    let barrier = Barrier::new(0.05, 1.0).unwrap();
    let mut rng = Rng::new(17);
    let mut contact_seen = false;
    for _ in 0..20 {
        let q: Vec<f64> =
            model.variables().iter().map(|v| v.limits.map_or(0.0, |l| rng.uniform(l.lower, l.upper))).collect();
        let field = SelfCollisionField::new(&collision, model, &q, barrier).unwrap();
        let mut data = Data::new(model);
        data.update(model, &q).unwrap();
        let links: Vec<&str> = collision.links().iter().filter(|l| !l.shapes().is_empty()).map(|l| l.name()).collect();
        for (i, a) in links.iter().enumerate() {
            for b in &links[i + 1..] {
                // Expected: from the URDF's joints, and parry's distance between the shapes.
                let joints = moving_joints_between(&robot, a, b);
                let touching = collision.link_by_name(a).unwrap().shapes().iter().any(|sa| {
                    collision.link_by_name(b).unwrap().shapes().iter().any(|sb| {
                        let pose = |s: &pmp_collide::LinkShape| {
                            convert::pose_to_parry(&(data.frame_pose(s.frame()) * s.placement()))
                        };
                        query::distance(&pose(sa), &**sa.shape(), &pose(sb), &**sb.shape()).unwrap().distance <= 1e-6
                    })
                });
                let expected = match joints {
                    0 => Some(Exclusion::Rigid),
                    1 => Some(Exclusion::Adjacent),
                    _ if touching => Some(Exclusion::InContact),
                    _ => None,
                };
                contact_seen |= expected == Some(Exclusion::InContact);
                let got = field
                    .excluded()
                    .iter()
                    .find(|e| (e.a.as_str(), e.b.as_str()) == (*a, *b) || (e.a.as_str(), e.b.as_str()) == (*b, *a))
                    .map(|e| e.reason);
                assert_eq!(got, expected, "({a}, {b}) at {q:?}");
                let watched = field.link_pairs().iter().any(|&(x, y)| (x, y) == (*a, *b) || (x, y) == (*b, *a));
                assert_eq!(watched, expected.is_none(), "({a}, {b})");
            }
        }
    }
    assert!(contact_seen, "the postures should put some pair in contact");

    // The allow-list removes a watched pair; an unknown link is an error.
    let q = model.mid_configuration();
    let field = SelfCollisionField::new(&collision, model, &q, barrier).unwrap();
    let pairs = field.link_pairs().len();
    let (a, b) = field.link_pairs()[0];
    let (a, b) = (a.to_owned(), b.to_owned());
    let allowed = field.clone().allow(&[(&b, &a)]).unwrap();
    assert_eq!(allowed.link_pairs().len(), pairs - 1);
    assert!(allowed.excluded().iter().any(|e| e.reason == Exclusion::Allowed && e.a == b && e.b == a));
    let e = field.allow(&[("chest", "no_such_link")]).unwrap_err();
    assert!(matches!(e, CollideError::BadField { .. }) && e.to_string().contains("no_such_link"), "{e}");
    let e = SelfCollisionField::new(&collision, model, &[0.0; 2], barrier).unwrap_err();
    assert!(e.to_string().contains("reference posture"), "{e}");
}

fn self_potential(field: &SelfCollisionField, model: &Model, q: &[f64]) -> f64 {
    let mut data = Data::new(model);
    let s = state(model, &mut data, q);
    let mut u = 0.0;
    let b = field.barrier();
    field.for_each_proximity(&s, b.influence(), |p| u += b.potential(p.distance));
    u
}

/// A posture of the humanoid with its forearms crossed in front of the chest, where several
/// watched pairs are within 10 cm and none touch.
fn crossed_arms(model: &Model, field: &SelfCollisionField) -> Vec<f64> {
    let mut rng = Rng::new(23);
    let mut data = Data::new(model);
    for _ in 0..20000 {
        let q: Vec<f64> =
            model.variables().iter().map(|v| v.limits.map_or(0.0, |l| rng.uniform(l.lower, l.upper))).collect();
        let s = state(model, &mut data, &q);
        let (mut close, mut min) = (0, f64::INFINITY);
        field.for_each_proximity(&s, 0.1, |p| {
            close += 1;
            min = min.min(p.distance);
        });
        if close >= 3 && min > 0.01 {
            return q;
        }
    }
    panic!("no posture with three close pairs");
}

#[test]
fn self_collision_torques_are_minus_the_gradient_of_the_potential() {
    let robot = humanoid();
    let model = robot.model();
    let collision = CollisionModel::from_robot(&robot).unwrap();
    let q0 = model.mid_configuration();
    for capsules in [false, true] {
        let barrier = Barrier::new(0.1, 0.5).unwrap();
        let make = if capsules { SelfCollisionField::capsules } else { SelfCollisionField::new };
        let field = make(&collision, model, &q0, barrier).unwrap();
        let q = crossed_arms(model, &field);
        let mut data = Data::new(model);
        let s = state(model, &mut data, &q);
        let mut tau = vec![0.0; q.len()];
        field.add_torques(&s, &CLOCK, &mut FieldWork::default(), &mut tau).unwrap();
        let scale = tau.iter().fold(0.0_f64, |m, t| m.max(t.abs()));
        assert!(scale > 0.0);
        let h = 1e-6;
        for i in 0..q.len() {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[i] += h;
            qm[i] -= h;
            let fd = -(self_potential(&field, model, &qp) - self_potential(&field, model, &qm)) / (2.0 * h);
            // Convex clearances are C¹ in q: central differences are O(h²) (see obstacles.rs).
            assert!((fd - tau[i]).abs() <= 1e-5 * scale, "capsules {capsules}, joint {i}: τ {}, −∂U/∂q {fd}", tau[i]);
        }
    }
}

#[test]
fn self_collision_stiffness_product_is_the_dense_stiffness_past_one_block() {
    // 40 DoF: the dense stiffness is assembled in blocks of 32 columns.
    let robot = snake(40);
    let model = robot.model();
    let collision = CollisionModel::from_robot(&robot).unwrap();
    let straight = vec![0.0; 40];
    let field = SelfCollisionField::new(&collision, model, &straight, Barrier::new(0.05, 1.0).unwrap()).unwrap();
    // Curled into a ring that nearly closes (97 % of a turn): its ends meet within d₀.
    let q = vec![2.0 * std::f64::consts::PI / 40.0 * 0.97; 40];
    let mut data = Data::new(model);
    let s = state(model, &mut data, &q);
    let mut close = 0;
    field.for_each_proximity(&s, 0.05, |p| {
        assert!(p.distance > 0.0);
        close += 1;
    });
    assert!(close >= 1, "the ring should bring its ends within d₀");
    let n = q.len();
    let mut h = DMatrix::zeros(n, n);
    field.add_stiffness(&s, &CLOCK, &mut FieldWork::default(), &mut Matrix6xX::zeros(n), &mut h);
    assert!(h.norm() > 0.0);
    assert!((&h - h.transpose()).amax() <= 1e-12 * h.amax());
    assert!(h.clone().symmetric_eigen().eigenvalues.min() >= -1e-10 * h.amax());
    let mut rng = Rng::new(4);
    for _ in 0..5 {
        let v: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let mut out = vec![0.0; n];
        assert!(field.stiffness_forms().products());
        field.add_stiffness_product(&s, &CLOCK, &mut FieldWork::default(), &v, &mut out);
        let dense = &h * DVector::from_column_slice(&v);
        for i in 0..n {
            assert!((out[i] - dense[i]).abs() <= 1e-10 * h.amax(), "{i}: {} vs {}", out[i], dense[i]);
        }
    }
}

/// Two paper arms 0.9 m apart facing each other, at postures that bring their hands close.
fn two_arms() -> (Model, Model, BodyCollisionField) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/paper_arm.urdf");
    let robot = Robot::from_file(path).unwrap();
    let collision = CollisionModel::from_robot(&robot).unwrap();
    let a = robot.model().clone();
    let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI);
    let b = robot.model().placed_at(&Pose::from_parts(Translation3::new(0.0, -0.9, 0.0), turn));
    let field = BodyCollisionField::new(&collision, &collision, Barrier::new(0.15, 0.5).unwrap());
    (a, b, field)
}

fn close_postures(a: &Model, b: &Model, field: &BodyCollisionField) -> (Vec<f64>, Vec<f64>) {
    let mut rng = Rng::new(31);
    let (mut da, mut db) = (Data::new(a), Data::new(b));
    let random = |rng: &mut Rng, m: &Model| -> Vec<f64> {
        m.variables().iter().map(|v| v.limits.map_or(0.0, |l| rng.uniform(l.lower, l.upper))).collect()
    };
    for _ in 0..20000 {
        let (qa, qb) = (random(&mut rng, a), random(&mut rng, b));
        let (sa, sb) = (state(a, &mut da, &qa), state(b, &mut db, &qb));
        let (mut close, mut min) = (0, f64::INFINITY);
        field.for_each_proximity(&sa, &sb, 0.15, |p| {
            close += 1;
            min = min.min(p.distance);
        });
        if close >= 2 && min > 0.01 {
            return (qa, qb);
        }
    }
    panic!("no close postures");
}

#[test]
fn body_collision_torques_are_minus_the_gradient_and_products_match_the_blocks() {
    let (a, b, field) = two_arms();
    let (qa, qb) = close_postures(&a, &b, &field);
    let potential = |qa: &[f64], qb: &[f64]| {
        let (mut da, mut db) = (Data::new(&a), Data::new(&b));
        let (sa, sb) = (state(&a, &mut da, qa), state(&b, &mut db, qb));
        let mut u = 0.0;
        let barrier = field.barrier();
        field.for_each_proximity(&sa, &sb, barrier.influence(), |p| u += barrier.potential(p.distance));
        u
    };
    let (mut da, mut db) = (Data::new(&a), Data::new(&b));
    let (sa, sb) = (state(&a, &mut da, &qa), state(&b, &mut db, &qb));
    let (mut ta, mut tb) = (vec![0.0; qa.len()], vec![0.0; qb.len()]);
    field.add_torques(&Pair { a: sa, b: sb }, &CLOCK, &mut FieldWork::default(), &mut ta, &mut tb).unwrap();
    let scale = ta.iter().chain(&tb).fold(0.0_f64, |m, t| m.max(t.abs()));
    assert!(scale > 0.0);
    let h = 1e-6;
    for i in 0..qa.len() {
        let (mut p, mut m) = (qa.clone(), qa.clone());
        p[i] += h;
        m[i] -= h;
        let fd = -(potential(&p, &qb) - potential(&m, &qb)) / (2.0 * h);
        assert!((fd - ta[i]).abs() <= 1e-5 * scale, "a joint {i}: τ {}, −∂U/∂q {fd}", ta[i]);
        let (mut p, mut m) = (qb.clone(), qb.clone());
        p[i] += h;
        m[i] -= h;
        let fd = -(potential(&qa, &p) - potential(&qa, &m)) / (2.0 * h);
        assert!((fd - tb[i]).abs() <= 1e-5 * scale, "b joint {i}: τ {}, −∂U/∂q {fd}", tb[i]);
    }
    let mut rng = Rng::new(8);
    for side in [Side::A, Side::B] {
        let n = 7;
        let mut hm = DMatrix::zeros(n, n);
        field.add_stiffness(
            &Pair { a: sa, b: sb },
            &CLOCK,
            &mut FieldWork::default(),
            side,
            &mut Matrix6xX::zeros(n),
            &mut hm,
        );
        assert!(hm.norm() > 0.0 && (&hm - hm.transpose()).amax() <= 1e-12 * hm.amax());
        let v: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let mut out = vec![0.0; n];
        assert!(field.stiffness_forms().products());
        field.add_stiffness_product(&Pair { a: sa, b: sb }, &CLOCK, &mut FieldWork::default(), side, &v, &mut out);
        let dense = &hm * DVector::from_column_slice(&v);
        for i in 0..n {
            assert!((out[i] - dense[i]).abs() <= 1e-12 * hm.amax(), "{side:?} {i}: {} vs {}", out[i], dense[i]);
        }
    }
    // The cross block is Σ κ g_a g_bᵀ over the close pairs, g = ∂d/∂q by central differences
    // of each pair's clearance (pairs come in a fixed order). Truncation is O(h²), negligible;
    // GJK's distances (cylinders here) carry ≈ 1e-11 m of noise, which a 2·10⁻⁶ rad difference
    // turns into ≈ 1e-5 of a gradient of order 1 m/rad: hence 1e-4 relative.
    let distances = |qa: &[f64], qb: &[f64]| {
        let (mut da, mut db) = (Data::new(&a), Data::new(&b));
        let (sa, sb) = (state(&a, &mut da, qa), state(&b, &mut db, qb));
        let mut d = Vec::new();
        field.for_each_proximity(&sa, &sb, field.barrier().influence(), |p| d.push(p.distance));
        d
    };
    let d0 = distances(&qa, &qb);
    let grad = |of_a: bool| -> Vec<Vec<f64>> {
        (0..7)
            .map(|i| {
                let (mut pa, mut ma, mut pb, mut mb) = (qa.clone(), qa.clone(), qb.clone(), qb.clone());
                if of_a {
                    pa[i] += h;
                    ma[i] -= h;
                } else {
                    pb[i] += h;
                    mb[i] -= h;
                }
                let (up, down) = (distances(&pa, &pb), distances(&ma, &mb));
                assert_eq!((up.len(), down.len()), (d0.len(), d0.len()), "the same pairs nearby");
                up.iter().zip(&down).map(|(u, d)| (u - d) / (2.0 * h)).collect()
            })
            .collect()
    };
    let (ga, gb) = (grad(true), grad(false));
    let mut expected = DMatrix::zeros(7, 7);
    for (p, d) in d0.iter().enumerate() {
        let kappa = field.barrier().force(*d).1;
        for i in 0..7 {
            for j in 0..7 {
                expected[(i, j)] += kappa * ga[i][p] * gb[j][p];
            }
        }
    }
    let mut cross = DMatrix::zeros(7, 7);
    let (mut ja, mut jb) = (Matrix6xX::zeros(7), Matrix6xX::zeros(7));
    field.add_cross_stiffness(&Pair { a: sa, b: sb }, &CLOCK, &mut FieldWork::default(), &mut ja, &mut jb, &mut cross);
    assert!(cross.amax() > 0.0);
    assert!((&cross - &expected).amax() <= 1e-4 * cross.amax(), "cross block\n{cross}\nvs\n{expected}");
    // The report's clearance is the smallest pair distance.
    let c = field.clearance(&sa, &sb).unwrap();
    let mut min = f64::INFINITY;
    field.for_each_proximity(&sa, &sb, f64::INFINITY, |p| min = min.min(p.distance));
    assert_eq!(c.distance, min);
}

/// Closest points of segments pq and rs (Ericson, Real-Time Collision Detection, 5.1.9).
fn segment_segment(p: &Point3<f64>, q: &Point3<f64>, r: &Point3<f64>, s: &Point3<f64>) -> f64 {
    let (d1, d2, w) = (q - p, s - r, p - r);
    let (a, e, f) = (d1.dot(&d1), d2.dot(&d2), d2.dot(&w));
    let (c, b) = (d1.dot(&w), d1.dot(&d2));
    let denom = a * e - b * b;
    let mut sc = if denom > 1e-300 { ((b * f - c * e) / denom).clamp(0.0, 1.0) } else { 0.0 };
    let mut tc = (b * sc + f) / e;
    if tc < 0.0 {
        tc = 0.0;
        sc = (-c / a).clamp(0.0, 1.0);
    } else if tc > 1.0 {
        tc = 1.0;
        sc = ((b - c) / a).clamp(0.0, 1.0);
    }
    ((p + sc * d1) - (r + tc * d2)).norm()
}

#[test]
fn hull_to_hull_witnesses_agree_with_brute_force() {
    // Two Panda link hulls at random separated poses: the distance between convex polytopes
    // is the least of the vertex–face and edge–edge distances, found here without parry.
    let mut rng = Rng::new(41);
    let hull_robot = |name: &str| {
        let file = fixture(&format!("panda/{name}.stl"));
        let urdf = format!(
            r#"<robot name="r"><link name="l"><collision><geometry><mesh filename="{}"/></geometry></collision></link></robot>"#,
            file.display()
        );
        let robot = Robot::from_urdf_str(&urdf).unwrap();
        let hull = mesh_hull(&file, &Vector3::repeat(1.0)).unwrap();
        let points: Vec<Point3<f64>> = hull.hull.points().iter().map(|v| Point3::new(v.x, v.y, v.z)).collect();
        let triangles: Vec<[Point3<f64>; 3]> = hull.triangles.iter().map(|t| t.map(|i| points[i as usize])).collect();
        (CollisionModel::from_robot(&robot).unwrap(), robot.model().clone(), triangles)
    };
    let mut checked = 0;
    for pair in PANDA_MESHES.windows(2).step_by(2) {
        let (ca, ma, ta) = hull_robot(pair[0]);
        let (cb, mb, tb) = hull_robot(pair[1]);
        let field = BodyCollisionField::new(&ca, &cb, Barrier::new(1.0, 1.0).unwrap());
        for _ in 0..10 {
            let rotation = Rotation3::new(rng.vector(std::f64::consts::PI));
            let pose = Pose::from_parts(Translation3::from(rng.vector(1.0).normalize() * 0.3), rotation);
            let mb = mb.placed_at(&pose);
            let (mut da, mut db) = (Data::new(&ma), Data::new(&mb));
            let (sa, sb) = (state(&ma, &mut da, &[]), state(&mb, &mut db, &[]));
            let mut found = Vec::new();
            field.for_each_proximity(&sa, &sb, 1.0, |p| found.push(p));
            let [p] = found[..] else { continue };
            if p.distance <= 1e-3 {
                continue; // the brute force below is for separated hulls
            }
            let tb: Vec<[Point3<f64>; 3]> = tb.iter().map(|t| t.map(|v| pose * v)).collect();
            let mut best = f64::INFINITY;
            for (from, to) in [(&ta, &tb), (&tb, &ta)] {
                for t in from {
                    for v in t {
                        for u in to {
                            best = best.min((closest_point_on_triangle(v, &u[0], &u[1], &u[2]) - v).norm());
                        }
                    }
                }
            }
            for t in &ta {
                for u in &tb {
                    for i in 0..3 {
                        for j in 0..3 {
                            best = best.min(segment_segment(&t[i], &t[(i + 1) % 3], &u[j], &u[(j + 1) % 3]));
                        }
                    }
                }
            }
            // GJK's tolerance on Panda-sized hulls is far below a micrometre (see obstacles.rs).
            assert!((p.distance - best).abs() < 1e-7, "{pair:?}: {} vs {best}", p.distance);
            // The witnesses are on the hulls and as far apart as the distance, along the normal.
            assert!(((p.point_b - p.point_a).norm() - p.distance).abs() < 1e-7);
            assert!((p.point_b - p.point_a - p.distance * p.normal).norm() < 1e-6);
            checked += 1;
        }
    }
    assert!(checked >= 20, "too few separated pairs checked ({checked})");
}

#[test]
fn warm_started_body_queries_give_the_cold_answers() {
    // Two Pandas with their mesh hulls (GJK between hulls, EPA where they cross), at postures
    // with several close pairs, swaying 5 mrad a joint per evaluation: a workspace carried
    // along the path (warm GJK and hull climbs) against a fresh one at every posture (cold).
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/panda/panda.urdf");
    let robot = Robot::from_file(path).unwrap().chain("panda_link0", "panda_hand").unwrap();
    let collision = CollisionModel::from_robot(&robot).unwrap();
    let a = robot.model().clone();
    let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI);
    let b = robot.model().placed_at(&Pose::from_parts(Translation3::new(0.8, 0.0, 0.0), turn));
    let field = BodyCollisionField::new(&collision, &collision, Barrier::new(0.1, 1.0).unwrap());
    let (mut da, mut db) = (Data::new(&a), Data::new(&b));
    let mut rng = Rng::new(3);
    let random = |rng: &mut Rng, m: &Model| -> Vec<f64> {
        m.variables().iter().map(|v| v.limits.map_or(0.0, |l| rng.uniform(l.lower, l.upper))).collect()
    };
    let close = |da: &mut Data, db: &mut Data, qa: &[f64], qb: &[f64]| {
        let (mut n, mut into) = (0, 0);
        field.for_each_proximity(&state(&a, da, qa), &state(&b, db, qb), 0.1, |p| {
            n += 1;
            into += usize::from(p.distance < 0.0);
        });
        (n, into)
    };
    let (qa, qb) = (0..20000)
        .map(|_| (random(&mut rng, &a), random(&mut rng, &b)))
        .find(|(qa, qb)| close(&mut da, &mut db, qa, qb).0 >= 6)
        .expect("close postures");
    let mut warm = field.make_work(&a, &b);
    let (mut pairs, mut penetrating, mut worst) = (0, 0, 0.0f64);
    for (qa, qb) in pmp_testkit::sway(&qa, 40, 0.005).into_iter().zip(pmp_testkit::sway(&qb, 40, 0.005)) {
        let (n, into) = close(&mut da, &mut db, &qa, &qb);
        (pairs, penetrating) = (pairs + n, penetrating + into);
        let pair = Pair { a: state(&a, &mut da, &qa), b: state(&b, &mut db, &qb) };
        let torques = |work: &mut FieldWork| {
            let (mut ta, mut tb) = (vec![0.0; 7], vec![0.0; 7]);
            field.add_torques(&pair, &CLOCK, work, &mut ta, &mut tb).unwrap();
            [ta, tb].concat()
        };
        let (tw, tc) = (torques(&mut warm), torques(&mut field.make_work(&a, &b)));
        let norm = tc.iter().map(|t| t * t).sum::<f64>().sqrt();
        worst = worst.max(tw.iter().zip(&tc).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt() / norm);
    }
    assert!(pairs >= 40 * 4, "{pairs} pairs within d₀");
    assert!(worst <= 1e-6, "warm and cold torques differ by {worst:e} of their norm");
}

#[test]
fn allowed_body_pairs_are_left_out_and_put_down_shapes_skipped() {
    // Two arms at close postures: allowing the closest pair of links (a hand gripping what the
    // other holds) removes exactly that pair's proximities; putting a link's shapes down (a tool
    // handed over) removes its; reset carries them again. Unknown links are errors.
    let (a, b, field) = two_arms();
    let (qa, qb) = close_postures(&a, &b, &field);
    let (mut da, mut db) = (Data::new(&a), Data::new(&b));
    let (sa, sb) = (state(&a, &mut da, &qa), state(&b, &mut db, &qb));
    let pairs = |field: &BodyCollisionField| {
        let mut found = Vec::new();
        field.for_each_proximity(&sa, &sb, 0.15, |p| found.push((p.frame_a, p.frame_b)));
        found
    };
    let all = pairs(&field);
    let (fa, fb) = all[0];
    let allowed = field.clone().allow(&[(a.frame_name(fa), b.frame_name(fb))]).unwrap();
    let kept: Vec<_> = all.iter().copied().filter(|p| *p != (fa, fb)).collect();
    assert_eq!(pairs(&allowed), kept);
    let mut carried = field.clone();
    assert!(CouplingField::carry(&mut carried, Side::B, fb, false));
    assert_eq!(pairs(&carried), all.iter().copied().filter(|p| p.1 != fb).collect::<Vec<_>>());
    CouplingField::reset(&mut carried);
    assert_eq!(pairs(&carried), all);
    let e = field.allow(&[("forearm", "no_such_link")]).unwrap_err().to_string();
    assert!(e.contains("no_such_link"), "{e}");
}
