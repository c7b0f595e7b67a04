//! Shared test helpers: random kinematic trees and central finite differences of FK.
#![allow(dead_code)]

use nalgebra::{Matrix3, Matrix6xX, Point3, Rotation3, Vector3};
use pmp_chain::{Data, FrameId, JointSpec, Model, ModelBuilder, Pose};
use proptest::prelude::*;

/// Finite-difference step. Central differences err by h²/6·|f'''| (truncation) plus
/// ≈ ε·|f|/h (round-off). With lever arms ≤ 15 m and mimic multipliers |m| ≤ 1.5
/// (|f'''| ≤ m³·r ≤ 51), h = 1e-5 bounds both by 1e-9 and 4e-10: 1e-8 leaves a margin of ≥ 7.
pub const FD_STEP: f64 = 1e-5;
/// Acceptance bound: |J − J_fd| ≤ 1e-8 · max(1, |J|).
pub const FD_TOL: f64 = 1e-8;

/// World pose of `frame` with `point_local` at configuration q.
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

/// A random rotation (axis, angle).
pub fn rotation() -> impl Strategy<Value = Rotation3<f64>> {
    (prop::array::uniform3(-1.0..1.0f64), 0.0..std::f64::consts::PI).prop_map(|(a, angle)| {
        let axis = Vector3::from(a);
        if axis.norm() < 1e-3 {
            Rotation3::identity()
        } else {
            Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle)
        }
    })
}

fn pose() -> impl Strategy<Value = Pose> {
    (prop::array::uniform3(-0.5..0.5f64), rotation()).prop_map(|(t, r)| Pose::from_parts(Vector3::from(t).into(), r))
}

/// What one random joint is.
#[derive(Debug, Clone)]
enum Kind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    /// Mimics the independent joint of this rank (mod their count), multiplier, offset.
    Mimic(usize, f64, f64),
}

fn kind() -> impl Strategy<Value = Kind> {
    prop_oneof![
        3 => Just(Kind::Revolute),
        1 => Just(Kind::Continuous),
        2 => Just(Kind::Prismatic),
        1 => Just(Kind::Fixed),
        2 => (0..64usize, -1.5..1.5f64, -0.5..0.5f64).prop_map(|(k, m, o)| Kind::Mimic(k, m, o)),
    ]
}

/// A random tree of 1..=30 joints (revolute, continuous, prismatic, fixed, mimic) with random
/// origins, unnormalised axes and a user frame on every third link; returned with the names
/// of its frames.
pub fn random_tree() -> impl Strategy<Value = Model> {
    prop::collection::vec((0..1000usize, kind(), pose(), prop::array::uniform3(-1.0..1.0f64), pose()), 1..=30).prop_map(
        |joints| {
            let mut b = ModelBuilder::new("random", "base");
            let mut links = vec!["base".to_owned()];
            let mut independent: Vec<String> = Vec::new();
            for (i, (parent, kind, origin, axis, frame_offset)) in joints.into_iter().enumerate() {
                let parent = links[parent % links.len()].clone();
                let (name, child) = (format!("j{i}"), format!("l{i}"));
                let mut axis = Vector3::from(axis);
                if axis.norm() < 0.1 {
                    axis = Vector3::z();
                }
                let spec = match &kind {
                    Kind::Revolute => JointSpec::revolute(&name, &parent, &child).limits(-2.0, 2.0),
                    Kind::Continuous => JointSpec::continuous(&name, &parent, &child),
                    Kind::Prismatic => JointSpec::prismatic(&name, &parent, &child).limits(-0.5, 0.5),
                    Kind::Fixed => JointSpec::fixed(&name, &parent, &child),
                    Kind::Mimic(k, m, o) if !independent.is_empty() => {
                        JointSpec::revolute(&name, &parent, &child).mimic(&independent[k % independent.len()], *m, *o)
                    }
                    Kind::Mimic(..) => JointSpec::prismatic(&name, &parent, &child),
                };
                b.add_joint(spec.origin(origin).axis(axis)).unwrap();
                if matches!(kind, Kind::Revolute | Kind::Continuous | Kind::Prismatic)
                    || (matches!(kind, Kind::Mimic(..)) && independent.is_empty())
                {
                    independent.push(name);
                }
                if i % 3 == 0 {
                    b.add_frame(&format!("tool{i}"), &child, frame_offset).unwrap();
                }
                links.push(child);
            }
            b.build().unwrap()
        },
    )
}
