//! The reusable workspace: forward kinematics and Jacobian products.

use nalgebra::{DMatrix, Matrix3xX, Matrix6xX, Point3, Rotation3, Vector3};

use crate::model::{AxisKind, JointNode};
use crate::{ChainError, FrameId, JointKind, Model, Pose, rotation};

/// Workspace for one [`Model`]: world poses and axes of every joint, world poses of every frame.
///
/// Allocate it once with [`Data::new`]; [`update`](Self::update) refills it in O(n) without
/// allocating, and every product below reads it (no forward kinematics is recomputed).
/// Products accumulate into `tau` (`+=`) so that several fields can share one torque vector.
/// It also holds the per-body scratch of [`rnea`](crate::rnea) (five 3-vectors a joint), so
/// inverse dynamics allocates nothing either.
///
/// The products take `tau` / `qdot` slices of length [`Model::dof`] and **panic** on another
/// length: that is a programming error, like an out-of-range index, not bad user input.
#[derive(Debug, Clone)]
pub struct Data {
    /// World pose of each joint frame, after the joint's own motion.
    pub(crate) node_pose: Vec<Pose>,
    /// World unit axis zᵢ of each joint.
    pub(crate) node_axis: Vec<Vector3<f64>>,
    /// Where each frame's pose lives: a frame with an identity offset *is* its joint's pose
    /// (most link frames), so only the others are stored and updated. On long chains this
    /// halves the memory `update` writes.
    frame_slot: Vec<FrameSlot>,
    /// Poses of the frames stored in their own slot, and which frame each one is.
    own_pose: Vec<Pose>,
    own_frame: Vec<usize>,
    /// The inverse-dynamics pass's per-body velocities, accelerations and wrenches.
    pub(crate) dynamics: DynamicsWork,
}

#[derive(Debug, Clone, Copy)]
enum FrameSlot {
    Node(usize),
    Own(usize),
}

impl Data {
    /// A workspace sized for `model`. Call [`update`](Self::update) before reading it.
    pub fn new(model: &Model) -> Self {
        Self {
            node_pose: vec![Pose::identity(); model.nodes.len()],
            node_axis: vec![Vector3::zeros(); model.nodes.len()],
            frame_slot: Vec::new(),
            own_pose: Vec::new(),
            own_frame: Vec::new(),
            dynamics: DynamicsWork::new(model.nodes.len()),
        }
        .with_frames(model)
    }

    fn with_frames(mut self, model: &Model) -> Self {
        for (k, f) in model.frames.iter().enumerate() {
            let slot = match f.node {
                Some(j) if f.offset_is_identity => FrameSlot::Node(j),
                _ => {
                    self.own_frame.push(k);
                    // Base-attached frames never move: their pose is set once, here.
                    self.own_pose.push(f.offset);
                    FrameSlot::Own(self.own_pose.len() - 1)
                }
            };
            self.frame_slot.push(slot);
        }
        self
    }

    /// Copies another workspace of the same model into this one without allocating (a
    /// snapshot of the kinematics at some posture). Panics if the models differ in size.
    pub fn copy_from(&mut self, other: &Data) {
        self.node_pose.copy_from_slice(&other.node_pose);
        self.node_axis.copy_from_slice(&other.node_axis);
        self.own_pose.copy_from_slice(&other.own_pose);
    }

    /// Forward kinematics at configuration `q`: one pass over the joints in topological order,
    /// then one over the frames. Rejects a wrong length or a non-finite value.
    pub fn update(&mut self, model: &Model, q: &[f64]) -> Result<(), ChainError> {
        model.check_configuration(q)?;
        // On serial stretches the parent is the previous joint: keep its pose in a local
        // instead of reading back what was just stored (a store-forwarding stall that
        // dominated the update).
        let mut previous = Pose::identity();
        for (i, n) in model.nodes.iter().enumerate() {
            let parent = match n.parent {
                Some(p) if p + 1 == i => previous,
                Some(p) => self.node_pose[p],
                None => Pose::identity(),
            };
            let mut pose = if n.origin_is_translation {
                Pose::from_parts(
                    (parent.translation.vector + parent.rotation * n.origin.translation.vector).into(),
                    parent.rotation,
                )
            } else {
                parent * n.origin
            };
            // The axis is invariant under the joint's own motion: read it before moving. A
            // coordinate axis is a column of the rotation: no product needed.
            let m = pose.rotation.matrix();
            self.node_axis[i] = match n.axis_kind {
                AxisKind::X => m.column(0).into_owned(),
                AxisKind::Y => m.column(1).into_owned(),
                AxisKind::Z => m.column(2).into_owned(),
                AxisKind::General => pose.rotation * n.axis.into_inner(),
            };
            let value = n.multiplier * q[n.variable] + n.offset;
            match n.kind {
                JointKind::Revolute => rotate_about(&mut pose, n, value),
                JointKind::Prismatic => pose.translation.vector += self.node_axis[i] * value,
            }
            self.node_pose[i] = pose;
            previous = pose;
        }
        for (pose, &k) in self.own_pose.iter_mut().zip(&self.own_frame) {
            let f = &model.frames[k];
            if let Some(j) = f.node {
                *pose = self.node_pose[j] * f.offset;
            }
        }
        Ok(())
    }

    /// World pose of a frame.
    pub fn frame_pose(&self, frame: FrameId) -> &Pose {
        match self.frame_slot[frame.0] {
            FrameSlot::Node(j) => &self.node_pose[j],
            FrameSlot::Own(k) => &self.own_pose[k],
        }
    }

    /// World position of a frame's origin.
    pub fn frame_position(&self, frame: FrameId) -> Point3<f64> {
        self.frame_pose(frame).translation.vector.into()
    }

    /// World position of a point given in a frame's coordinates.
    pub fn frame_point(&self, frame: FrameId, local: &Point3<f64>) -> Point3<f64> {
        self.frame_pose(frame) * local
    }

    /// World origin oᵢ and unit axis zᵢ of moving joint `index` (0 ≤ index < joint_count).
    pub fn joint_origin_axis(&self, index: usize) -> (Point3<f64>, Vector3<f64>) {
        (self.node_pose[index].translation.vector.into(), self.node_axis[index])
    }

    /// Calls `visit(node, oᵢ, zᵢ)` for every joint that moves `frame`, tip to base.
    #[inline]
    fn for_each_ancestor(
        &self,
        model: &Model,
        frame: FrameId,
        mut visit: impl FnMut(&JointNode, &Vector3<f64>, &Vector3<f64>),
    ) {
        let mut node = model.frames[frame.0].node;
        while let Some(j) = node {
            let start = model.nodes[j].run_start;
            for i in (start..=j).rev() {
                visit(&model.nodes[i], &self.node_pose[i].translation.vector, &self.node_axis[i]);
            }
            node = model.nodes[start].parent;
        }
    }

    /// τ += Jᵀ F, Eq. (5): the torques of a world force `force` applied at the world point
    /// `point`, which moves rigidly with `frame`. Revolute: τᵢ = zᵢ·((p − oᵢ) × F);
    /// prismatic: τᵢ = zᵢ·F; mimic joints add m·τᵢ to their master.
    pub fn add_force_torques(
        &self,
        model: &Model,
        frame: FrameId,
        point: &Point3<f64>,
        force: &Vector3<f64>,
        tau: &mut [f64],
    ) {
        assert_eq!(tau.len(), model.dof(), "tau has the wrong length");
        self.for_each_ancestor(model, frame, |n, o, z| {
            let t = match n.kind {
                JointKind::Revolute => z.dot(&(point.coords - o).cross(force)),
                JointKind::Prismatic => z.dot(force),
            };
            tau[n.variable] += n.multiplier * t;
        });
    }

    /// τ += Jᵀ W: the torques of a world wrench on `frame`, the force `force` and its moment
    /// `moment` about the world origin (Σ pₖ × Fₖ for forces Fₖ at points pₖ moving with
    /// `frame`): one walk for many forces on one link, equal to their [`add_force_torques`]
    /// summed. Revolute: τᵢ = zᵢ·(M − oᵢ × F); prismatic: τᵢ = zᵢ·F.
    ///
    /// [`add_force_torques`]: Self::add_force_torques
    pub fn add_wrench_torques(
        &self,
        model: &Model,
        frame: FrameId,
        force: &Vector3<f64>,
        moment: &Vector3<f64>,
        tau: &mut [f64],
    ) {
        assert_eq!(tau.len(), model.dof(), "tau has the wrong length");
        self.for_each_ancestor(model, frame, |n, o, z| {
            let t = match n.kind {
                JointKind::Revolute => z.dot(&(moment - o.cross(force))),
                JointKind::Prismatic => z.dot(force),
            };
            tau[n.variable] += n.multiplier * t;
        });
    }

    /// τ += J_ωᵀ M: the torques of a world moment `moment` acting on `frame`
    /// (revolute: τᵢ = zᵢ·M; prismatic joints feel no moment).
    pub fn add_moment_torques(&self, model: &Model, frame: FrameId, moment: &Vector3<f64>, tau: &mut [f64]) {
        assert_eq!(tau.len(), model.dof(), "tau has the wrong length");
        self.for_each_ancestor(model, frame, |n, _, z| {
            if n.kind == JointKind::Revolute {
                tau[n.variable] += n.multiplier * z.dot(moment);
            }
        });
    }

    /// ṗ = J_v q̇, Eq. (6): world velocity of the world point `point` moving with `frame`.
    pub fn point_velocity(&self, model: &Model, frame: FrameId, point: &Point3<f64>, qdot: &[f64]) -> Vector3<f64> {
        assert_eq!(qdot.len(), model.dof(), "qdot has the wrong length");
        let mut v = Vector3::zeros();
        self.for_each_ancestor(model, frame, |n, o, z| {
            let rate = n.multiplier * qdot[n.variable];
            v += match n.kind {
                JointKind::Revolute => z.cross(&(point.coords - o)) * rate,
                JointKind::Prismatic => z * rate,
            };
        });
        v
    }

    /// ω = J_ω q̇: world angular velocity of `frame`.
    pub fn angular_velocity(&self, model: &Model, frame: FrameId, qdot: &[f64]) -> Vector3<f64> {
        assert_eq!(qdot.len(), model.dof(), "qdot has the wrong length");
        let mut w = Vector3::zeros();
        self.for_each_ancestor(model, frame, |n, _, z| {
            if n.kind == JointKind::Revolute {
                w += z * (n.multiplier * qdot[n.variable]);
            }
        });
        w
    }

    /// h += scale · Σₖ Fₖ ∂²xₖ/∂q∂q for the world point `point` moving with `frame` and a force
    /// `force` held fixed: the curvature part of ∂(Jᵀ F)/∂q. For F = K(p_T − x) the exact
    /// −∂τ/∂q is Jᵀ K J − (this term with scale 1): the Gauss–Newton part misses it, and it
    /// dominates when a large pull meets a stretched arm.
    ///
    /// With a the joint nearer the base of a pair on the path and b the other (a = b allowed),
    /// ∂J_b/∂q_a = ∂J_a/∂q_b = ω_a × J_b, where ω_a = z_a for a revolute a and 0 for a prismatic
    /// one, and J_b is b's linear column. O(n²), no allocation.
    pub fn add_force_curvature(
        &self,
        model: &Model,
        frame: FrameId,
        point: &Point3<f64>,
        force: &Vector3<f64>,
        scale: f64,
        h: &mut DMatrix<f64>,
    ) {
        assert!(h.nrows() == model.dof() && h.ncols() == model.dof(), "h must be dof × dof");
        let column = |j: usize| match model.nodes[j].kind {
            JointKind::Revolute => self.node_axis[j].cross(&(point.coords - self.node_pose[j].translation.vector)),
            JointKind::Prismatic => self.node_axis[j],
        };
        let mut b = model.frames[frame.0].node;
        while let Some(jb) = b {
            let (nb, jcol) = (&model.nodes[jb], column(jb));
            let mut a = Some(jb);
            while let Some(ja) = a {
                let na = &model.nodes[ja];
                if na.kind == JointKind::Revolute {
                    let value = scale * na.multiplier * nb.multiplier * force.dot(&self.node_axis[ja].cross(&jcol));
                    h[(na.variable, nb.variable)] += value;
                    if ja != jb {
                        h[(nb.variable, na.variable)] += value;
                    }
                }
                a = na.parent;
            }
            b = nb.parent;
        }
    }

    /// Writes the 6×n Jacobian of the world point `point` moving with `frame` into `out`:
    /// world-aligned, linear rows (0..3) first, angular rows (3..6) after, one column per
    /// configuration variable. Columns of variables that do not move the frame are zero.
    pub fn jacobian_into(&self, model: &Model, frame: FrameId, point: &Point3<f64>, out: &mut Matrix6xX<f64>) {
        assert_eq!(out.ncols(), model.dof(), "the Jacobian must have one column per DoF");
        out.fill(0.0);
        self.for_each_ancestor(model, frame, |n, o, z| {
            let (lin, ang) = match n.kind {
                JointKind::Revolute => (z.cross(&(point.coords - o)), *z),
                JointKind::Prismatic => (*z, Vector3::zeros()),
            };
            let mut col = out.column_mut(n.variable);
            for r in 0..3 {
                col[r] += n.multiplier * lin[r];
                col[r + 3] += n.multiplier * ang[r];
            }
        });
    }

    /// The 6×n Jacobian of a frame point (allocates; see [`jacobian_into`](Self::jacobian_into)).
    pub fn jacobian(&self, model: &Model, frame: FrameId, point: &Point3<f64>) -> Matrix6xX<f64> {
        let mut j = Matrix6xX::zeros(model.dof());
        self.jacobian_into(model, frame, point, &mut j);
        j
    }

    /// The pose Jacobian J_ρ = ∂ρ/∂q of Eq. (A26) for the frame's world Rodrigues vector ρ:
    /// J_ρ = G(ρ) J_ω with G the [`rodrigues_rate`](rotation::rodrigues_rate) matrix. Allocates;
    /// a pose field never needs it (it maps Φ through Gᵀ and [`add_moment_torques`](Self::add_moment_torques)).
    pub fn rodrigues_jacobian(&self, model: &Model, frame: FrameId) -> Result<Matrix3xX<f64>, ChainError> {
        let rho = rotation::rodrigues_from_rotation(&self.frame_pose(frame).rotation)?;
        let j = self.jacobian(model, frame, &self.frame_position(frame));
        Ok(rotation::rodrigues_rate(&rho) * j.fixed_rows::<3>(3))
    }
}

/// pose.rotation ← pose.rotation · Rot(axis, angle). About a coordinate axis only two columns
/// change (c·a + s·b, c·b − s·a); any other axis takes nalgebra's axis-angle matrix.
#[inline]
fn rotate_about(pose: &mut Pose, n: &JointNode, angle: f64) {
    let (s, c) = angle.sin_cos();
    let (i, j) = match n.axis_kind {
        AxisKind::X => (1, 2),
        AxisKind::Y => (2, 0),
        AxisKind::Z => (0, 1),
        AxisKind::General => {
            pose.rotation *= Rotation3::from_axis_angle(&n.axis, angle);
            return;
        }
    };
    let m = pose.rotation.matrix_mut_unchecked();
    let (a, b) = (m.column(i).into_owned(), m.column(j).into_owned());
    m.set_column(i, &(a * c + b * s));
    m.set_column(j, &(b * c - a * s));
}

/// Inverse dynamics' per-body quantities of one pass (`crate::rnea`), sized once in [`Data::new`] (five 3-vectors a joint).
#[derive(Debug, Clone)]
pub(crate) struct DynamicsWork {
    pub omega: Vec<Vector3<f64>>,
    pub alpha: Vec<Vector3<f64>>,
    /// Linear acceleration of each joint origin, gravity included (a₀ = −g).
    pub accel: Vec<Vector3<f64>>,
    /// Force and moment (about the joint origin) the joint passes to its subtree.
    pub force: Vec<Vector3<f64>>,
    pub moment: Vec<Vector3<f64>>,
}

impl DynamicsWork {
    pub fn new(joints: usize) -> Self {
        let zeros = || vec![Vector3::zeros(); joints];
        Self { omega: zeros(), alpha: zeros(), accel: zeros(), force: zeros(), moment: zeros() }
    }
}
