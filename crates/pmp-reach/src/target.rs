//! Validated reach targets and random reachable ones.

use nalgebra::{Matrix3, Rotation3, Vector3};
use pmp_chain::{Data, FrameId, JointKind, Model};

use crate::{ReachError, TargetError};

pub use pmp_chain::rotation::ORTHONORMAL_TOLERANCE;

/// A target of the chain's tip, in the chain's base frame: a position (m) and, for pose
/// reaches, a rotation. Built only through the validating constructors, so a `Target` is
/// always finite with a proper rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    position: Vector3<f64>,
    rotation: Option<Rotation3<f64>>,
}

impl Target {
    /// A target. `rotation` (if any) must be orthonormal within [`ORTHONORMAL_TOLERANCE`] with
    /// det = +1; it is then re-orthonormalised so that later products stay exact rotations
    /// (unless it already is one to rounding: a target printed in full and read back is the
    /// same target).
    pub fn new(position: Vector3<f64>, rotation: Option<Matrix3<f64>>) -> Result<Self, TargetError> {
        if position.iter().any(|x| !x.is_finite()) {
            return Err(TargetError::NonFinitePosition([position.x, position.y, position.z]));
        }
        let rotation = rotation.map(check_rotation).transpose()?;
        Ok(Self { position, rotation })
    }

    /// A position target (position mode, or pose mode will refuse it).
    pub fn position(position: Vector3<f64>) -> Result<Self, TargetError> {
        Self::new(position, None)
    }

    /// A pose target.
    pub fn pose(position: Vector3<f64>, rotation: Matrix3<f64>) -> Result<Self, TargetError> {
        Self::new(position, Some(rotation))
    }

    /// The target position (m).
    pub fn target_position(&self) -> Vector3<f64> {
        self.position
    }

    /// The target rotation, if any.
    pub fn target_rotation(&self) -> Option<Rotation3<f64>> {
        self.rotation
    }
}

fn check_rotation(m: Matrix3<f64>) -> Result<Rotation3<f64>, TargetError> {
    pmp_chain::rotation::rotation_from_matrix(&m).map_err(TargetError::Rotation)
}

/// SplitMix64: a tiny, well-mixed, seedable generator (no dependency, same numbers everywhere).
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `count` targets of frame `tip` that the model can reach by construction: for each, a
/// posture drawn uniformly inside the joint limits (unlimited revolute joints in [−π, π),
/// unlimited prismatic ones in [−1, 1) m), and the tip pose there (position and rotation).
/// The same `seed` gives the same targets on every machine.
pub fn random_reachable_targets(
    model: &Model,
    tip: FrameId,
    count: usize,
    seed: u64,
) -> Result<Vec<Target>, ReachError> {
    check_frame(model, tip)?;
    let mut rng = SplitMix64::new(seed);
    let mut data = Data::new(model);
    let mut q = vec![0.0; model.dof()];
    let mut targets = Vec::with_capacity(count);
    for _ in 0..count {
        for (x, v) in q.iter_mut().zip(model.variables()) {
            let (lo, hi) = match (v.limits, v.kind) {
                (Some(l), _) => (l.lower, l.upper),
                (None, JointKind::Revolute) => (-std::f64::consts::PI, std::f64::consts::PI),
                (None, JointKind::Prismatic) => (-1.0, 1.0),
            };
            *x = lo + (hi - lo) * rng.next_f64();
        }
        data.update(model, &q).map_err(ReachError::Tip)?;
        let pose = data.frame_pose(tip);
        targets.push(Target::pose(pose.translation.vector, *pose.rotation.matrix())?);
    }
    Ok(targets)
}

/// `Ok` if `frame` is a frame of `model` (a [`FrameId`] may come from another model).
pub(crate) fn check_frame(model: &Model, frame: FrameId) -> Result<(), ReachError> {
    if frame.index() < model.frames().len() {
        Ok(())
    } else {
        Err(ReachError::Tip(pmp_chain::ChainError::UnknownFrame(format!("#{}", frame.index()))))
    }
}

#[cfg(test)]
mod tests {
    use pmp_chain::rotation::NotRotation;

    use super::*;

    #[test]
    fn rotations_are_validated() {
        let p = Vector3::new(0.1, 0.2, 0.3);
        let r = *Rotation3::from_euler_angles(0.3, -1.2, 2.0).matrix();
        assert!(Target::pose(p, r).is_ok());
        // 1e-7 of noise (a rotation printed with 7 digits) passes and is projected back.
        let noisy = r + Matrix3::repeat(1e-7);
        let t = Target::pose(p, noisy).unwrap();
        let back = t.target_rotation().unwrap();
        assert!((back.matrix().transpose() * back.matrix() - Matrix3::identity()).amax() < 1e-15);
        assert!(matches!(Target::pose(p, r * 1.01), Err(TargetError::Rotation(NotRotation::NotOrthonormal { .. }))));
        assert!(matches!(Target::pose(p, -r), Err(TargetError::Rotation(NotRotation::Reflection { .. }))));
        // Projection is idempotent: a projected rotation is kept bit for bit.
        assert_eq!(Target::pose(p, *back.matrix()).unwrap().target_rotation(), Some(back));
        let mut nan = r;
        nan[(1, 2)] = f64::NAN;
        assert_eq!(Target::pose(p, nan), Err(TargetError::Rotation(NotRotation::NonFinite)));
        assert!(matches!(
            Target::position(Vector3::new(f64::INFINITY, 0.0, 0.0)),
            Err(TargetError::NonFinitePosition(_))
        ));
    }

    #[test]
    fn splitmix_is_uniform_enough() {
        // 10⁴ draws: the mean of U[0,1) has σ = 1/√(12·10⁴) ≈ 0.0029; 0.01 is > 3σ.
        let mut rng = SplitMix64::new(7);
        let draws: Vec<f64> = (0..10_000).map(|_| rng.next_f64()).collect();
        assert!(draws.iter().all(|x| (0.0..1.0).contains(x)));
        let mean = draws.iter().sum::<f64>() / draws.len() as f64;
        assert!((mean - 0.5).abs() < 0.01, "{mean}");
    }
}
