//! Building a [`Model`] in code, with typed errors for bad input.

use std::collections::HashMap;

use nalgebra::{Rotation3, Unit, Vector3};

use crate::model::{AxisKind, FrameNode, JointNode, check_pose};
use crate::{ChainError, Inertial, JointKind, Limits, Model, Pose, Variable};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SpecKind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
}

/// One joint, as a URDF `<joint>` describes it: it connects an existing parent link to a new
/// child link through `origin` (parent link frame → joint frame) and moves about/along `axis`
/// (in the joint frame; default x, as in URDF).
#[derive(Debug, Clone)]
pub struct JointSpec {
    name: String,
    kind: SpecKind,
    parent: String,
    child: String,
    origin: Pose,
    axis: Vector3<f64>,
    limits: Option<(f64, f64)>,
    mimic: Option<(String, f64, f64)>,
    velocity: Option<f64>,
    effort: Option<f64>,
}

impl JointSpec {
    fn new(kind: SpecKind, name: &str, parent: &str, child: &str) -> Self {
        Self {
            name: name.to_owned(),
            kind,
            parent: parent.to_owned(),
            child: child.to_owned(),
            origin: Pose::identity(),
            axis: Vector3::x(),
            limits: None,
            mimic: None,
            velocity: None,
            effort: None,
        }
    }
    /// A revolute joint (rad); give it limits with [`limits`](Self::limits).
    pub fn revolute(name: &str, parent: &str, child: &str) -> Self {
        Self::new(SpecKind::Revolute, name, parent, child)
    }
    /// A revolute joint without limits.
    pub fn continuous(name: &str, parent: &str, child: &str) -> Self {
        Self::new(SpecKind::Continuous, name, parent, child)
    }
    /// A prismatic joint (m).
    pub fn prismatic(name: &str, parent: &str, child: &str) -> Self {
        Self::new(SpecKind::Prismatic, name, parent, child)
    }
    /// A rigid connection; the child link becomes a frame of the parent's body.
    pub fn fixed(name: &str, parent: &str, child: &str) -> Self {
        Self::new(SpecKind::Fixed, name, parent, child)
    }
    /// Parent link frame → joint frame.
    pub fn origin(mut self, origin: Pose) -> Self {
        self.origin = origin;
        self
    }
    /// Shorthand for a pure translation origin.
    pub fn at(self, x: f64, y: f64, z: f64) -> Self {
        self.origin(Pose::translation(x, y, z))
    }
    /// The joint axis in the joint frame; normalised when built (a zero axis is an error).
    pub fn axis(mut self, axis: Vector3<f64>) -> Self {
        self.axis = axis;
        self
    }
    /// Position limits `lower ≤ q ≤ upper` (ignored for continuous and fixed joints).
    pub fn limits(mut self, lower: f64, upper: f64) -> Self {
        self.limits = Some((lower, upper));
        self
    }
    /// The largest joint speed |q̇| (rad/s or m/s): finite and positive, or the build fails
    /// with [`ChainError::BadRateLimit`]; leave it unset for "no limit" (a URDF's 0). Ignored
    /// for fixed and mimic joints (a mimic joint's variable is its master's).
    pub fn velocity_limit(mut self, velocity: f64) -> Self {
        self.velocity = Some(velocity);
        self
    }
    /// The largest joint effort |τ| (N·m or N), checked as [`velocity_limit`](Self::velocity_limit).
    pub fn effort_limit(mut self, effort: f64) -> Self {
        self.effort = Some(effort);
        self
    }
    /// Makes this joint follow `master`: q = multiplier · q_master + offset (URDF `<mimic>`).
    pub fn mimic(mut self, master: &str, multiplier: f64, offset: f64) -> Self {
        self.mimic = Some((master.to_owned(), multiplier, offset));
        self
    }
}

struct LinkEntry {
    node: Option<usize>,
    offset: Pose,
}

struct PendingNode {
    node: JointNode,
    limits: Option<Limits>,
    mimic: Option<(String, f64, f64)>,
    velocity: Option<f64>,
    effort: Option<f64>,
}

/// Builds a [`Model`] link by link. Joints must be added parent first (topological order);
/// mimic masters may come later, they are resolved in [`build`](Self::build).
pub struct ModelBuilder {
    name: String,
    frames: Vec<FrameNode>,
    frame_index: HashMap<String, usize>,
    links: HashMap<String, LinkEntry>,
    joint_names: HashMap<String, Option<usize>>,
    nodes: Vec<PendingNode>,
}

impl ModelBuilder {
    /// A model whose tree starts at the link `base` (fixed in the world at the identity).
    pub fn new(name: &str, base: &str) -> Self {
        let mut b = Self {
            name: name.to_owned(),
            frames: Vec::new(),
            frame_index: HashMap::new(),
            links: HashMap::new(),
            joint_names: HashMap::new(),
            nodes: Vec::new(),
        };
        b.push_frame(base, None, Pose::identity(), true);
        b
    }

    fn push_frame(&mut self, name: &str, node: Option<usize>, offset: Pose, is_link: bool) {
        self.frame_index.insert(name.to_owned(), self.frames.len());
        let offset_is_identity = crate::model::is_identity(&offset);
        self.frames.push(FrameNode {
            name: name.to_owned(),
            node,
            offset,
            offset_is_identity,
            is_link,
            inertial: None,
        });
        if is_link {
            self.links.insert(name.to_owned(), LinkEntry { node, offset });
        }
    }

    /// Adds a joint and its child link.
    pub fn add_joint(&mut self, spec: JointSpec) -> Result<&mut Self, ChainError> {
        if self.joint_names.contains_key(&spec.name) {
            return Err(ChainError::DuplicateJoint(spec.name));
        }
        if self.frame_index.contains_key(&spec.child) {
            return Err(ChainError::DuplicateLink(spec.child));
        }
        let parent = self.links.get(&spec.parent).ok_or_else(|| ChainError::UnknownLink(spec.parent.clone()))?;
        check_pose(&spec.origin, || format!("joint `{}` origin", spec.name))?;
        let origin = parent.offset * spec.origin;
        let parent_node = parent.node;
        if spec.kind == SpecKind::Fixed {
            self.joint_names.insert(spec.name, None);
            self.push_frame(&spec.child, parent_node, origin, true);
            return Ok(self);
        }
        let norm = spec.axis.norm();
        if !norm.is_finite() || norm < 1e-12 {
            return Err(ChainError::BadAxis { joint: spec.name });
        }
        let limits = match (spec.kind, spec.limits) {
            (SpecKind::Continuous, _) | (_, None) => None,
            (_, Some((lo, hi))) => Some(Limits::checked(lo, hi, &spec.name)?),
        };
        for (what, value) in [("velocity", spec.velocity), ("effort", spec.effort)] {
            if let Some(value) = value
                && !(value.is_finite() && value > 0.0)
            {
                return Err(ChainError::BadRateLimit { joint: spec.name, what, value });
            }
        }
        if let Some((_, m, o)) = &spec.mimic
            && !(m.is_finite() && o.is_finite())
        {
            return Err(ChainError::NonFinite { what: format!("mimic coefficients of joint `{}`", spec.name) });
        }
        let kind = if spec.kind == SpecKind::Prismatic { JointKind::Prismatic } else { JointKind::Revolute };
        let index = self.nodes.len();
        self.joint_names.insert(spec.name.clone(), Some(index));
        self.nodes.push(PendingNode {
            node: JointNode {
                name: spec.name,
                kind,
                parent: parent_node,
                origin,
                axis: Unit::new_unchecked(spec.axis / norm),
                axis_kind: AxisKind::of(&(spec.axis / norm)),
                origin_is_translation: origin.rotation == Rotation3::identity(),
                variable: usize::MAX,
                multiplier: 1.0,
                offset: 0.0,
                run_start: index,
                body: None,
            },
            limits,
            mimic: spec.mimic,
            velocity: spec.velocity,
            effort: spec.effort,
        });
        self.push_frame(&spec.child, Some(index), Pose::identity(), true);
        Ok(self)
    }

    /// Adds a named frame rigidly attached to an existing frame `parent` at `offset`
    /// (e.g. a tool tip).
    pub fn add_frame(&mut self, name: &str, parent: &str, offset: Pose) -> Result<&mut Self, ChainError> {
        if self.frame_index.contains_key(name) {
            return Err(ChainError::DuplicateFrame(name.to_owned()));
        }
        let &p = self.frame_index.get(parent).ok_or_else(|| ChainError::UnknownFrame(parent.to_owned()))?;
        check_pose(&offset, || format!("frame `{name}` offset"))?;
        let (node, base) = (self.frames[p].node, self.frames[p].offset);
        self.push_frame(name, node, base * offset, false);
        Ok(self)
    }

    /// Gives the link `link` its mass properties, in the link's own frame (replacing any given
    /// before). When the model is built they are lumped into the body of the moving joint that
    /// carries the link (parallel-axis theorem), so that a link on a fixed joint adds to its
    /// parent's body; a link fixed to the base carries nothing (it never moves).
    pub fn set_inertial(&mut self, link: &str, inertial: Inertial) -> Result<&mut Self, ChainError> {
        let &k = self.frame_index.get(link).ok_or_else(|| ChainError::UnknownLink(link.to_owned()))?;
        if !self.frames[k].is_link {
            return Err(ChainError::UnknownLink(link.to_owned()));
        }
        self.frames[k].inertial = Some(inertial.checked(&format!("link `{link}` inertial"))?);
        Ok(self)
    }

    /// Resolves mimic joints, assigns configuration variables, lumps the links' mass properties
    /// into their bodies and returns the model.
    pub fn build(self) -> Result<Model, ChainError> {
        let Self { name, frames, joint_names, mut nodes, .. } = self;
        let mut base_body: Option<Inertial> = None;
        for f in &frames {
            // A link's frame is its body's frame times `offset`: re-express, then add up. Links
            // fixed to the base never move, but they weigh: the centre of mass counts them.
            let Some(inertial) = f.inertial else { continue };
            let here = inertial.transformed(&f.offset);
            let body = match f.node {
                Some(j) => &mut nodes[j].node.body,
                None => &mut base_body,
            };
            *body = Some(body.map_or(here, |b| b.combined(&here)));
        }
        let mut variables = Vec::new();
        for p in nodes.iter_mut().filter(|p| p.mimic.is_none()) {
            p.node.variable = variables.len();
            variables.push(Variable {
                name: p.node.name.clone(),
                kind: p.node.kind,
                limits: p.limits,
                velocity_limit: p.velocity,
                effort_limit: p.effort,
            });
        }
        for i in 0..nodes.len() {
            let Some((master, m, o)) = nodes[i].mimic.clone() else { continue };
            let joint = nodes[i].node.name.clone();
            let bad = |reason: String| ChainError::BadMimic { joint: joint.clone(), reason };
            let master_index = match joint_names.get(&master) {
                None => return Err(bad(format!("its master `{master}` does not exist"))),
                Some(None) => return Err(bad(format!("its master `{master}` is a fixed joint"))),
                Some(Some(k)) => *k,
            };
            if nodes[master_index].mimic.is_some() {
                return Err(bad(format!("its master `{master}` is itself a mimic joint")));
            }
            let var = nodes[master_index].node.variable;
            nodes[i].node.variable = var;
            nodes[i].node.multiplier = m;
            nodes[i].node.offset = o;
            // The mimic's own range restricts its master: lower ≤ m·q + o ≤ upper.
            if let Some(l) = nodes[i].limits
                && m != 0.0
            {
                let (a, b) = ((l.lower - o) / m, (l.upper - o) / m);
                let implied = Limits { lower: a.min(b), upper: a.max(b) };
                let merged = match variables[var].limits {
                    None => implied,
                    Some(v) => Limits { lower: v.lower.max(implied.lower), upper: v.upper.min(implied.upper) },
                };
                if merged.lower > merged.upper {
                    return Err(bad(format!("its limits leave no admissible value of `{master}`")));
                }
                variables[var].limits = Some(merged);
            }
        }
        let mut nodes: Vec<JointNode> = nodes.into_iter().map(|p| p.node).collect();
        for i in 0..nodes.len() {
            nodes[i].run_start = if i > 0 && nodes[i].parent == Some(i - 1) { nodes[i - 1].run_start } else { i };
        }
        Ok(Model { name, nodes, frames, variables, base_body })
    }
}
