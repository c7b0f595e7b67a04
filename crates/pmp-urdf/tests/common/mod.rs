//! Shared test helpers: the robots folder, a seeded generator, finite differences and an
//! independent serial-chain forward kinematics written from URDF numbers (no pmp code).
#![allow(dead_code)]

use std::path::PathBuf;

use nalgebra::{Matrix3, Matrix4, Matrix6xX, Point3, Vector3};
use pmp_chain::{Data, FrameId, Model, Pose};
use pmp_urdf::Robot;

/// `robots/NAME` at the workspace root.
pub fn robot_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots").join(name)
}

pub fn load(name: &str) -> Robot {
    Robot::from_file(robot_path(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The workspace's seeded test generator, so every run tests the same postures.
pub use pmp_testkit::rng::SplitMix64 as Rng;

/// A posture inside every limit (unlimited joints in [−π, π]).
pub fn random_q(model: &Model, rng: &mut Rng) -> Vec<f64> {
    model
        .variables()
        .iter()
        .map(|v| match v.limits {
            Some(l) => rng.uniform(l.lower, l.upper),
            None => rng.uniform(-std::f64::consts::PI, std::f64::consts::PI),
        })
        .collect()
}

/// Finite-difference step. Central differences err by h²/6·|f'''| (truncation) plus ≈ ε·|f|/h
/// (round-off). With lever arms ≤ 2 m, |f'''| ≤ 2 and h = 1e-5 bound both by 4e-11: the
/// acceptance bound 1e-8 leaves a margin of ≥ 100.
pub const FD_STEP: f64 = 1e-5;
/// Acceptance bound: |J − J_fd| ≤ 1e-8 · max(1, |J|).
pub const FD_TOL: f64 = 1e-8;
/// Two computations of the same product of ≤ 12 rigid transforms with lengths ≤ 2 m differ by
/// rounding only, ≈ 12 · 2 · ε ≈ 5e-15: 1e-12 (the bound asked) leaves a margin of 200.
pub const SAME_TOL: f64 = 1e-12;

pub fn fk(model: &Model, data: &mut Data, q: &[f64], frame: FrameId) -> Pose {
    data.update(model, q).unwrap();
    *data.frame_pose(frame)
}

/// 6×n Jacobian of the point `local` of `frame` by central differences of FK:
/// linear rows from the point's position, angular rows from vee(Ṙ Rᵀ).
pub fn fd_jacobian(model: &Model, q: &[f64], frame: FrameId, local: &Point3<f64>) -> Matrix6xX<f64> {
    let mut data = Data::new(model);
    let r0 = fk(model, &mut data, q, frame).rotation;
    let mut j = Matrix6xX::zeros(model.dof());
    let mut qq = q.to_vec();
    for k in 0..model.dof() {
        qq[k] = q[k] + FD_STEP;
        let plus = fk(model, &mut data, &qq, frame);
        qq[k] = q[k] - FD_STEP;
        let minus = fk(model, &mut data, &qq, frame);
        qq[k] = q[k];
        let dp = ((plus * local) - (minus * local)) / (2.0 * FD_STEP);
        let dr: Matrix3<f64> = (plus.rotation.matrix() - minus.rotation.matrix()) / (2.0 * FD_STEP);
        let w = dr * r0.matrix().transpose();
        let omega = Vector3::new(w[(2, 1)] - w[(1, 2)], w[(0, 2)] - w[(2, 0)], w[(1, 0)] - w[(0, 1)]) * 0.5;
        j.fixed_view_mut::<3, 1>(0, k).copy_from(&dp);
        j.fixed_view_mut::<3, 1>(3, k).copy_from(&omega);
    }
    j
}

/// max |a − b| / max(1, max |a|).
pub fn rel_err<R: nalgebra::Dim, C: nalgebra::Dim, S1, S2>(
    a: &nalgebra::Matrix<f64, R, C, S1>,
    b: &nalgebra::Matrix<f64, R, C, S2>,
) -> f64
where
    S1: nalgebra::RawStorage<f64, R, C>,
    S2: nalgebra::RawStorage<f64, R, C>,
{
    let scale = a.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
    a.iter().zip(b.iter()).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

/// max |pose_a − pose_b| over the 4×4 homogeneous matrices.
pub fn pose_err(a: &Pose, b: &Matrix4<f64>) -> f64 {
    (a.to_homogeneous() - b).abs().max()
}

// ---- Independent kinematics: plain 4×4 matrices, rotations written out by hand. ----

pub fn rot_x(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}
pub fn rot_y(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}
pub fn rot_z(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}
/// Rodrigues' formula R = I + sin θ [u]× + (1 − cos θ) [u]×², u the normalised axis.
pub fn rot_axis(axis: [f64; 3], angle: f64) -> Matrix3<f64> {
    let u = Vector3::from(axis).normalize();
    let k = Matrix3::new(0.0, -u.z, u.y, u.z, 0.0, -u.x, -u.y, u.x, 0.0);
    Matrix3::identity() + k * angle.sin() + k * k * (1.0 - angle.cos())
}
pub fn homogeneous(r: Matrix3<f64>, t: Vector3<f64>) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&t);
    m
}

/// One URDF joint of a serial chain: origin xyz / rpy, and the axis of a revolute joint
/// (`None` for a fixed joint).
#[derive(Clone, Copy, Debug)]
pub struct Row {
    pub xyz: [f64; 3],
    pub rpy: [f64; 3],
    pub axis: Option<[f64; 3]>,
}

pub const fn revolute(xyz: [f64; 3], rpy: [f64; 3], axis: [f64; 3]) -> Row {
    Row { xyz, rpy, axis: Some(axis) }
}
pub const fn fixed(xyz: [f64; 3], rpy: [f64; 3]) -> Row {
    Row { xyz, rpy, axis: None }
}

/// Tip pose of a serial chain of URDF rows and its geometric Jacobian (revolute columns
/// [z × (p − o); z], world-aligned, linear rows first), one column per revolute row.
pub fn serial(rows: &[Row], q: &[f64]) -> (Matrix4<f64>, Matrix6xX<f64>) {
    let mut t = Matrix4::identity();
    let mut axes = Vec::new();
    let mut k = 0;
    for row in rows {
        let [r, p, y] = row.rpy;
        t *= homogeneous(rot_z(y) * rot_y(p) * rot_x(r), Vector3::from(row.xyz));
        if let Some(axis) = row.axis {
            let z = t.fixed_view::<3, 3>(0, 0) * Vector3::from(axis).normalize();
            axes.push((Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)]), z));
            t *= homogeneous(rot_axis(axis, q[k]), Vector3::zeros());
            k += 1;
        }
    }
    assert_eq!(k, q.len(), "one value per revolute row");
    let p = Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)]);
    let mut j = Matrix6xX::zeros(k);
    for (c, (o, z)) in axes.iter().enumerate() {
        j.fixed_view_mut::<3, 1>(0, c).copy_from(&z.cross(&(p - o)));
        j.fixed_view_mut::<3, 1>(3, c).copy_from(z);
    }
    (t, j)
}

/// Standard DH: RotZ(θ) TransZ(d) TransX(a) RotX(α).
pub fn dh_standard(theta: f64, d: f64, a: f64, alpha: f64) -> Matrix4<f64> {
    homogeneous(rot_z(theta), Vector3::new(0.0, 0.0, d)) * homogeneous(rot_x(alpha), Vector3::new(a, 0.0, 0.0))
}

/// Modified DH (Craig): RotX(α) TransX(a) RotZ(θ) TransZ(d).
pub fn dh_modified(a: f64, alpha: f64, theta: f64, d: f64) -> Matrix4<f64> {
    homogeneous(rot_x(alpha), Vector3::new(a, 0.0, 0.0)) * homogeneous(rot_z(theta), Vector3::new(0.0, 0.0, d))
}
