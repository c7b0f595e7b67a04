//! The immutable kinematic model.

use nalgebra::{Unit, Vector3};

use crate::{ChainError, Inertial, Pose};

/// The motion a moving joint allows. Fixed joints never reach the model: the builder folds
/// them into frame offsets, so [`Data::update`](crate::Data::update) never visits them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis by the joint value (rad).
    Revolute,
    /// Translation along the axis by the joint value (m).
    Prismatic,
}

/// A closed interval of joint values, `lower ≤ q ≤ upper`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    pub lower: f64,
    pub upper: f64,
}

impl Limits {
    /// The interval, checked: both ends finite and `lower ≤ upper`.
    pub fn new(lower: f64, upper: f64) -> Result<Self, ChainError> {
        Self::checked(lower, upper, "limits")
    }

    pub(crate) fn checked(lower: f64, upper: f64, joint: &str) -> Result<Self, ChainError> {
        if !lower.is_finite() || !upper.is_finite() {
            return Err(ChainError::NonFinite { what: format!("joint `{joint}` limits") });
        }
        if lower > upper {
            return Err(ChainError::BadLimits { joint: joint.to_owned(), lower, upper });
        }
        Ok(Self { lower, upper })
    }

    /// Middle of the interval.
    pub fn mid(&self) -> f64 {
        0.5 * (self.lower + self.upper)
    }

    /// Signed distance to the nearer bound: positive inside, negative outside.
    pub fn margin(&self, q: f64) -> f64 {
        (q - self.lower).min(self.upper - q)
    }
}

/// Index of a frame (a link, or a user frame with an offset) in a [`Model`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FrameId(pub(crate) usize);

impl FrameId {
    /// Position of the frame in [`Model::frames`].
    pub fn index(self) -> usize {
        self.0
    }
}

/// A moving joint: one node of the kinematic tree.
#[derive(Debug, Clone)]
pub(crate) struct JointNode {
    pub name: String,
    pub kind: JointKind,
    /// Parent node, `None` for a joint carried by the base. Always smaller than this
    /// node's own index (topological order).
    pub parent: Option<usize>,
    /// Parent node's frame (after its motion) → this joint's frame (before its motion).
    pub origin: Pose,
    /// Unit axis in this joint's frame.
    pub axis: Unit<Vector3<f64>>,
    /// Which fast path `update` takes for this axis.
    pub axis_kind: AxisKind,
    /// Whether `origin` is a pure translation (its rotation product can be skipped).
    pub origin_is_translation: bool,
    /// The joint value is `multiplier · q[variable] + offset`: (1, 0) for an independent
    /// joint, the URDF mimic coefficients for a mimic joint.
    pub variable: usize,
    pub multiplier: f64,
    pub offset: f64,
    /// The first node of the serial run ending here: every node in `run_start + 1..=self`
    /// has the previous node as parent. Ancestor walks then visit runs as index ranges, not
    /// as a chain of dependent parent loads.
    pub run_start: usize,
    /// Mass properties of the body this joint moves, in this joint's frame (after its motion):
    /// its child link and every link rigidly attached to it, lumped. `None`: massless.
    pub body: Option<Inertial>,
}

/// Axis classification for the update's fast paths: a rotation about a coordinate axis
/// changes only two columns of the rotation matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum AxisKind {
    X,
    Y,
    Z,
    General,
}

impl AxisKind {
    pub fn of(axis: &Vector3<f64>) -> Self {
        match (axis.x, axis.y, axis.z) {
            (x, y, z) if x == 1.0 && y == 0.0 && z == 0.0 => AxisKind::X,
            (x, y, z) if x == 0.0 && y == 1.0 && z == 0.0 => AxisKind::Y,
            (x, y, z) if x == 0.0 && y == 0.0 && z == 1.0 => AxisKind::Z,
            _ => AxisKind::General,
        }
    }
}

/// A frame rigidly attached to a node (or to the base when `node` is `None`).
#[derive(Debug, Clone)]
pub(crate) struct FrameNode {
    pub name: String,
    pub node: Option<usize>,
    pub offset: Pose,
    /// Whether `offset` is the identity (the frame pose is a copy of its node's).
    pub offset_is_identity: bool,
    pub is_link: bool,
    /// A link's own `<inertial>`, in the link's frame (before lumping).
    pub inertial: Option<Inertial>,
}

/// One degree of freedom: an entry of the configuration vector q.
///
/// Its rate limits are the independent joint's own: a mimic joint's velocity and effort limits
/// are not folded in (unlike its position limits). A URDF `<limit velocity="0">` or
/// `effort="0"` reads as "not given" (`None`), as urdfdom reads it.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Name of the independent joint that owns it.
    pub name: String,
    pub kind: JointKind,
    /// `None` for continuous joints. Mimic joints' own limits are already folded in.
    pub limits: Option<Limits>,
    /// Largest |q̇| (rad/s or m/s), `None` when not given; finite and positive otherwise.
    pub velocity_limit: Option<f64>,
    /// Largest |τ| (N·m or N), `None` when not given; finite and positive otherwise.
    pub effort_limit: Option<f64>,
}

/// An immutable kinematic tree (links, moving joints in topological order, frames).
///
/// Build one with [`ModelBuilder`](crate::ModelBuilder), [`Model::paper_arm`] or
/// [`synthetic`](crate::synthetic); evaluate it with a [`Data`](crate::Data) workspace.
#[derive(Debug, Clone)]
pub struct Model {
    pub(crate) name: String,
    pub(crate) nodes: Vec<JointNode>,
    pub(crate) frames: Vec<FrameNode>,
    pub(crate) variables: Vec<Variable>,
    /// The links fixed to the base, lumped, in the base frame: they never move, but they count
    /// in the centre of mass.
    pub(crate) base_body: Option<Inertial>,
}

impl Model {
    /// The model's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Degrees of freedom: the length of a configuration vector.
    pub fn dof(&self) -> usize {
        self.variables.len()
    }

    /// The configuration variables in order.
    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    /// Every variable's velocity limit ([`Variable::velocity_limit`]), in DoF order.
    pub fn velocity_limits(&self) -> Vec<Option<f64>> {
        self.variables.iter().map(|v| v.velocity_limit).collect()
    }

    /// Every variable's effort limit ([`Variable::effort_limit`]), in DoF order.
    pub fn effort_limits(&self) -> Vec<Option<f64>> {
        self.variables.iter().map(|v| v.effort_limit).collect()
    }

    /// Whether any moving body has mass properties: without them [`rnea`](crate::rnea) gives
    /// zero torques. The paper arm has none; a URDF model has those of its `<inertial>`s.
    pub fn has_inertia(&self) -> bool {
        self.nodes.iter().any(|n| n.body.is_some())
    }

    /// The mass properties of the body moving joint `index` carries, in that joint's frame
    /// (after its motion): its child link and every link rigidly attached to it (fixed or
    /// locked joints) lumped into one. `None` for a massless body or an index out of range.
    /// Links fixed to the base carry nothing: they never move.
    pub fn body_inertial(&self, index: usize) -> Option<&Inertial> {
        self.nodes.get(index).and_then(|n| n.body.as_ref())
    }

    /// A link's own mass properties in its own frame, as given to the builder (before lumping);
    /// `None` for a massless link or a user frame.
    pub fn link_inertial(&self, frame: FrameId) -> Option<&Inertial> {
        self.frames.get(frame.0).and_then(|f| f.inertial.as_ref())
    }

    /// The total mass of the moving bodies (kg).
    pub fn moving_mass(&self) -> f64 {
        self.nodes.iter().filter_map(|n| n.body.map(|b| b.mass)).sum()
    }

    /// The links fixed to the base, lumped into one body in the base frame (`None` without
    /// mass there): they never move, so inverse dynamics ignores them, but the centre of mass
    /// counts them.
    pub fn base_inertial(&self) -> Option<&Inertial> {
        self.base_body.as_ref()
    }

    /// The whole model's mass: the moving bodies and the links fixed to the base (kg).
    pub fn total_mass(&self) -> f64 {
        self.moving_mass() + self.base_body.map_or(0.0, |b| b.mass)
    }

    /// Number of moving joints, mimic joints included (≥ [`dof`](Self::dof)).
    pub fn joint_count(&self) -> usize {
        self.nodes.len()
    }

    /// The name of moving joint `index` (0 ≤ index < [`joint_count`](Self::joint_count)).
    pub fn joint_name(&self, index: usize) -> &str {
        &self.nodes[index].name
    }

    /// Names of all frames (links first-come, user frames) in index order.
    pub fn frames(&self) -> impl ExactSizeIterator<Item = &str> {
        self.frames.iter().map(|f| f.name.as_str())
    }

    /// The moving joint that carries moving joint `index` (its parent in the tree): `None` for a
    /// joint on the base, or an index out of range. With [`frame_joint`](Self::frame_joint), the
    /// tree's shape, for drawing it.
    pub fn joint_parent(&self, index: usize) -> Option<usize> {
        self.nodes.get(index).and_then(|n| n.parent)
    }

    /// How far `frame` can ever be from the origin of the first moving joint on its path (the
    /// joint nearest the base): that joint, and an upper bound on the distance (m). `None` for a
    /// frame no joint moves. Revolute joints keep the distances between consecutive joint
    /// origins, so the bound is their sum (the arm stretched straight); a prismatic joint adds
    /// its travel twice (it moves its own origin too); an unlimited prismatic joint makes it
    /// infinite. Explains "beyond reach" without solving anything.
    pub fn reach_bound(&self, frame: FrameId) -> Option<(usize, f64)> {
        let f = self.frames.get(frame.0)?;
        let mut node = f.node?;
        let mut radius = f.offset.translation.vector.norm();
        loop {
            let n = &self.nodes[node];
            if n.kind == JointKind::Prismatic {
                let travel = self.variables[n.variable]
                    .limits
                    .map_or(f64::INFINITY, |l| l.lower.abs().max(l.upper.abs()) * n.multiplier.abs() + n.offset.abs());
                radius += 2.0 * travel;
            }
            match n.parent {
                Some(p) => {
                    radius += n.origin.translation.vector.norm();
                    node = p;
                }
                None => return Some((node, radius)),
            }
        }
    }

    /// The moving joint that carries `frame`: `None` for a frame fixed to the base.
    pub fn frame_joint(&self, frame: FrameId) -> Option<usize> {
        self.frames.get(frame.0).and_then(|f| f.node)
    }

    /// Whether the frame is a link (as opposed to a user frame added with an offset).
    pub fn is_link(&self, frame: FrameId) -> bool {
        self.frames[frame.0].is_link
    }

    /// The model with one more frame, `name`, rigidly attached to the frame `parent` at
    /// `offset` (a tool's tip on a flange): what [`ModelBuilder::add_frame`](crate::ModelBuilder::add_frame)
    /// does, on a model already built (from a URDF). The new frame comes last, so every
    /// existing [`FrameId`] keeps its meaning; make [`Data`](crate::Data) after.
    pub fn with_frame(mut self, name: &str, parent: FrameId, offset: Pose) -> Result<Self, ChainError> {
        if self.frames.iter().any(|f| f.name == name) {
            return Err(ChainError::DuplicateFrame(name.to_owned()));
        }
        let p = self.frame_node(parent)?;
        check_pose(&offset, || format!("frame `{name}` offset"))?;
        let offset = p.offset * offset;
        let node = p.node;
        self.frames.push(FrameNode {
            name: name.to_owned(),
            node,
            offset_is_identity: is_identity(&offset),
            offset,
            is_link: false,
            inertial: None,
        });
        Ok(self)
    }

    /// The model carrying one more rigid body, `payload` (described in `frame`'s coordinates),
    /// fixed to `frame`: a held tool's mass, lumped into the body that carries the frame (the
    /// base's, for a frame fixed to it), so that the centre of mass and inverse dynamics count
    /// it. Make [`Data`](crate::Data) and any centre-of-mass pass after.
    pub fn with_payload(mut self, frame: FrameId, payload: &Inertial) -> Result<Self, ChainError> {
        let f = self.frame_node(frame)?;
        let here = payload.checked(&format!("the payload on `{}`", f.name))?.transformed(&f.offset);
        let body = match f.node {
            Some(j) => &mut self.nodes[j].body,
            None => &mut self.base_body,
        };
        *body = Some(body.map_or(here, |b| b.combined(&here)));
        Ok(self)
    }

    /// Frame `frame`'s node, or an error for an id from another model.
    fn frame_node(&self, frame: FrameId) -> Result<&FrameNode, ChainError> {
        self.frames.get(frame.0).ok_or_else(|| ChainError::UnknownFrame(format!("#{}", frame.0)))
    }

    /// The frame named `name`.
    pub fn frame_id(&self, name: &str) -> Result<FrameId, ChainError> {
        self.frames
            .iter()
            .position(|f| f.name == name)
            .map(FrameId)
            .ok_or_else(|| ChainError::UnknownFrame(name.to_owned()))
    }

    /// Name of a frame.
    pub fn frame_name(&self, frame: FrameId) -> &str {
        &self.frames[frame.0].name
    }

    /// Index of the variable owned by the independent joint `name`.
    pub fn variable_index(&self, name: &str) -> Result<usize, ChainError> {
        self.variables.iter().position(|v| v.name == name).ok_or_else(|| ChainError::UnknownJoint(name.to_owned()))
    }

    /// A posture inside every limit: the middle of each limited range, 0 for continuous joints.
    pub fn mid_configuration(&self) -> Vec<f64> {
        self.variables.iter().map(|v| v.limits.map_or(0.0, |l| l.mid())).collect()
    }

    /// The variables that move frame `frame` (the ancestors of its node), each once, in
    /// base-to-tip order. Useful to extract a sub-chain or to size a Jacobian.
    pub fn variables_moving(&self, frame: FrameId) -> Vec<usize> {
        let mut vars = Vec::new();
        let mut node = self.frames[frame.0].node;
        while let Some(j) = node {
            let v = self.nodes[j].variable;
            if !vars.contains(&v) {
                vars.push(v);
            }
            node = self.nodes[j].parent;
        }
        vars.reverse();
        vars
    }

    /// The number of moving joints (mimic joints included) on the tree path between frames
    /// `a` and `b`: 0 when they are rigidly attached to each other, 1 for neighbouring links
    /// (as self-collision checks count adjacency).
    pub fn joints_between(&self, a: FrameId, b: FrameId) -> usize {
        let ancestors = |frame: FrameId| {
            std::iter::successors(self.frames[frame.0].node, |&j| self.nodes[j].parent).collect::<Vec<_>>()
        };
        let (a, b) = (ancestors(a), ancestors(b));
        // Both lists end at a root; the common tail is the shared ancestry.
        let common = a.iter().rev().zip(b.iter().rev()).take_while(|(x, y)| x == y).count();
        a.len() + b.len() - 2 * common
    }

    /// Checks a configuration: right length, every value finite.
    pub fn check_configuration(&self, q: &[f64]) -> Result<(), ChainError> {
        if q.len() != self.dof() {
            return Err(ChainError::DofMismatch { expected: self.dof(), got: q.len() });
        }
        match q.iter().position(|x| !x.is_finite()) {
            Some(index) => Err(ChainError::NonFiniteConfiguration {
                index,
                name: self.variables[index].name.clone(),
                value: q[index],
            }),
            None => Ok(()),
        }
    }

    /// A copy of this model placed at `base` in the world: every root joint and base-attached
    /// frame is premultiplied by it. Use it to put two arms at their shoulders.
    pub fn placed_at(&self, base: &Pose) -> Model {
        let mut m = self.clone();
        for n in m.nodes.iter_mut().filter(|n| n.parent.is_none()) {
            n.origin = base * n.origin;
        }
        for f in m.frames.iter_mut().filter(|f| f.node.is_none()) {
            f.offset = base * f.offset;
            f.offset_is_identity = is_identity(&f.offset);
        }
        for n in m.nodes.iter_mut() {
            n.origin_is_translation = n.origin.rotation == nalgebra::Rotation3::identity();
        }
        m
    }
}

pub(crate) fn is_identity(pose: &Pose) -> bool {
    *pose == Pose::identity()
}

/// An offset or placement with no NaN or infinity, or an error naming `what`.
pub(crate) fn check_pose(pose: &Pose, what: impl FnOnce() -> String) -> Result<(), ChainError> {
    let finite =
        pose.translation.vector.iter().all(|x| x.is_finite()) && pose.rotation.matrix().iter().all(|x| x.is_finite());
    if finite { Ok(()) } else { Err(ChainError::NonFinite { what: what() }) }
}
