//! The 7-DoF anthropomorphic arm of the paper, appendix A2 (Fig. 5).

use nalgebra::Vector3;

use crate::{JointSpec, Model, ModelBuilder, Pose};

/// Humerus length l₁ (m), Fig. 5.
pub const PAPER_L1: f64 = 0.5;
/// Forearm length l₂ (m), Fig. 5.
pub const PAPER_L2: f64 = 0.5;
/// Hand length l₃ (m), Fig. 5.
pub const PAPER_L3: f64 = 0.24;
/// Degrees of freedom of the paper's arm.
pub const PAPER_ARM_DOF: usize = 7;

/// Joint names, axes (Eqs. A2–A8) and human-like ranges (deg) of the right arm.
/// The paper gives no ranges; these are ours, chosen as typical adult active ranges
/// expressed in the paper's frame convention (see [`Model::paper_arm`]).
const JOINTS: [(&str, &str, [f64; 3], f64, f64); 7] = [
    ("shoulder_yaw", "shoulder_yaw_link", [0.0, 0.0, 1.0], -90.0, 90.0),
    ("shoulder_pitch", "shoulder_pitch_link", [0.0, 1.0, 0.0], -40.0, 150.0),
    ("shoulder_roll", "upper_arm", [1.0, 0.0, 0.0], -50.0, 170.0),
    ("elbow_roll", "forearm", [1.0, 0.0, 0.0], 0.0, 145.0),
    ("wrist_yaw", "wrist_yaw_link", [0.0, 0.0, 1.0], -90.0, 90.0),
    ("wrist_pitch", "wrist_pitch_link", [0.0, 1.0, 0.0], -30.0, 40.0),
    ("wrist_roll", "hand", [1.0, 0.0, 0.0], -70.0, 80.0),
];

/// The paper arm's dimensions: link lengths and a calibration offset at the elbow, for arms of
/// other sizes and for "true" arms that differ from the nominal model (appendix A3's model
/// correction). [`Default`] is the paper's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperArmDimensions {
    /// Humerus, forearm and hand lengths (m).
    pub l1: f64,
    pub l2: f64,
    pub l3: f64,
    /// A fixed rotation (rad) about the elbow axis between the upper arm and the elbow joint:
    /// the true elbow angle is q₄ + offset.
    pub elbow_offset: f64,
}

impl Default for PaperArmDimensions {
    fn default() -> Self {
        Self { l1: PAPER_L1, l2: PAPER_L2, l3: PAPER_L3, elbow_offset: 0.0 }
    }
}

fn build(name: &str, mirror: bool, dims: &PaperArmDimensions) -> Result<Model, crate::ChainError> {
    // Mirroring through the plane x = 0 (S = diag(−1, 1, 1)) maps the rotation about a by θ
    // to the rotation about −S·a by the same θ: q_left = q_right gives the mirror image.
    let mirror_axis = |a: [f64; 3]| {
        let a = Vector3::from(a);
        if mirror { Vector3::new(a.x, -a.y, -a.z) } else { a }
    };
    for (what, l) in [("l1", dims.l1), ("l2", dims.l2), ("l3", dims.l3), ("elbow offset", dims.elbow_offset)] {
        if !l.is_finite() {
            return Err(crate::ChainError::NonFinite { what: format!("paper arm {what}") });
        }
    }
    let offsets = [0.0, 0.0, 0.0, dims.l1, dims.l2, 0.0, 0.0];
    let mut b = ModelBuilder::new(name, "base");
    let mut parent = "base";
    for (k, ((joint, link, axis, lo, hi), z)) in JOINTS.iter().zip(offsets).enumerate() {
        let axis = mirror_axis(*axis);
        let mut origin = Pose::translation(0.0, 0.0, z);
        if k == 3 && dims.elbow_offset != 0.0 {
            origin.rotation =
                nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), dims.elbow_offset);
        }
        let spec =
            JointSpec::revolute(joint, parent, link).origin(origin).axis(axis).limits(lo.to_radians(), hi.to_radians());
        b.add_joint(spec)?;
        parent = link;
    }
    b.add_frame("hand_tip", "hand", Pose::translation(0.0, 0.0, dims.l3))?;
    b.build()
}

impl Model {
    /// The right arm of appendix A2, exactly: P = R₁R₂R₃{V₁ + R₄[V₂ + R₅R₆R₇V₃]} (Eq. A9) and
    /// R_ee = R₁…R₇ (Eq. A24), with V₁ = (0, 0, l₁), V₂ = (0, 0, l₂), V₃ = (0, 0, l₃).
    ///
    /// Frame convention (the paper's): the world frame sits at the shoulder; at q = 0 the arm
    /// is straight along +z. Joint axes are z (yaw), y (pitch), x (roll), x (elbow roll),
    /// z, y, x (wrist); q₁…q₃ act at the shoulder, q₄ at the elbow (0, 0, l₁) of the upper
    /// arm, q₅…q₇ at the wrist (0, 0, l₂) of the forearm. Frames: links `base`,
    /// `shoulder_yaw_link`, `shoulder_pitch_link`, `upper_arm`, `forearm`, `wrist_yaw_link`,
    /// `wrist_pitch_link`, `hand`, and the end-effector `hand_tip` at (0, 0, l₃) of `hand`.
    ///
    /// Ranges (our choice, the paper gives none; deg): yaw ±90, pitch −40…150,
    /// roll −50…170, elbow 0…145, wrist yaw ±90, wrist pitch −30…40, wrist roll −70…80.
    /// Reading x as lateral and z as down along the hanging arm, + pitch abducts, + roll
    /// flexes the shoulder forward and + elbow flexes the forearm forward.
    pub fn paper_arm() -> Model {
        build("paper_arm_right", false, &PaperArmDimensions::default()).expect("the built-in arm is well formed")
    }

    /// The right paper arm with other dimensions (same joints, axes and ranges). A "true" arm
    /// with an upper arm 4 % long, a forearm 3 % short and the elbow 2° off:
    /// `Model::paper_arm_with(&PaperArmDimensions { l1: 0.52, l2: 0.485, elbow_offset: 2f64.to_radians(), ..Default::default() })`.
    pub fn paper_arm_with(dims: &PaperArmDimensions) -> Result<Model, crate::ChainError> {
        build("paper_arm_right", false, dims)
    }

    /// The mirror image of [`paper_arm`](Self::paper_arm) through the plane x = 0: the same
    /// q gives the mirrored posture (positions (x, y, z) ↦ (−x, y, z)), with the same ranges.
    /// Place the two arms at their shoulders with [`Model::placed_at`].
    pub fn paper_arm_left() -> Model {
        build("paper_arm_left", true, &PaperArmDimensions::default()).expect("the built-in arm is well formed")
    }
}
