//! Cutting a robot into the part that moves: a chain from a base link to one or several tips.

use std::collections::{HashMap, HashSet};

use nalgebra::{Rotation3, Translation3};
use pmp_chain::Pose;

use crate::robot::{Shape, assemble};
use crate::{Joint, JointType, Robot, UrdfError, tree};

/// Which part of a robot moves: the joints between `base` and each tip (and, for mimic joints
/// on those paths, their masters and the masters' other followers). Every other joint is
/// locked, at the value given with [`lock`](Self::lock) or at 0.
///
/// ```
/// # use pmp_urdf::Selection;
/// let both_hands = Selection::new("pelvis").tip("right_hand_tip").tip("left_hand_tip");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    base: String,
    tips: Vec<String>,
    locked: Vec<(String, f64)>,
}

impl Selection {
    /// A selection whose model is rooted at the link `base`; add tips with [`tip`](Self::tip).
    pub fn new(base: &str) -> Self {
        Self { base: base.to_owned(), tips: Vec::new(), locked: Vec::new() }
    }

    /// Adds a tip link (anywhere in the tree; see [`Robot::select`]). The model's variables come in tip order:
    /// the joints to the first tip (base to tip), then the remaining ones to the second, …
    pub fn tip(mut self, tip: &str) -> Self {
        self.tips.push(tip.to_owned());
        self
    }

    /// Locks the independent joint `joint` (one that moves no tip) at `value` instead of 0.
    pub fn lock(mut self, joint: &str, value: f64) -> Self {
        self.locked.push((joint.to_owned(), value));
        self
    }
}

/// The rigid transform a joint applies at value `q`.
fn motion(j: &Joint, q: f64) -> Pose {
    match j.kind {
        JointType::Revolute | JointType::Continuous => {
            Pose::from_parts(Translation3::identity(), Rotation3::from_axis_angle(&j.axis, q))
        }
        JointType::Prismatic => Translation3::from(j.axis.into_inner() * q).into(),
        JointType::Fixed => Pose::identity(),
    }
}

/// A moving joint run in reverse, from its child link C to its parent P: the pose of P in C is
/// (O M(q))⁻¹ = M(q)⁻¹ O⁻¹ = R(−a, q) O⁻¹ (or a translation along −a). So: the same joint turning
/// about −a, from C to a link of its own, `JOINT.reversed`, at the joint itself; then a fixed
/// joint from there to P at O⁻¹. The variable keeps its meaning (the URDF joint's angle), its
/// limits, rate limits and mimic.
fn reverse(j: &Joint) -> (Joint, Joint) {
    let turning_link = format!("{}.reversed", j.name);
    let turning = Joint {
        parent: j.child.clone(),
        child: turning_link.clone(),
        origin: Pose::identity(),
        axis: -j.axis,
        ..j.clone()
    };
    // The frozen reverse of the joint at motion 0, hung from the new link instead of C.
    let hanging = Joint {
        name: format!("{}.reversed_origin", j.name),
        parent: turning_link,
        ..frozen(j, j.origin.inverse(), true)
    };
    (turning, hanging)
}

fn frozen(j: &Joint, origin: Pose, reversed: bool) -> Joint {
    let (parent, child) = if reversed { (&j.child, &j.parent) } else { (&j.parent, &j.child) };
    Joint {
        name: j.name.clone(),
        kind: JointType::Fixed,
        parent: parent.clone(),
        child: child.clone(),
        origin,
        axis: j.axis,
        limits: None,
        velocity_limit: None,
        effort_limit: None,
        mimic: None,
    }
}

impl Robot {
    /// The serial chain from link `base` to link `tip`, every other joint locked at 0.
    pub fn chain(&self, base: &str, tip: &str) -> Result<Robot, UrdfError> {
        self.select(&Selection::new(base).tip(tip))
    }

    /// A new robot rooted at the selection's base (now the world origin) in which only the
    /// selected joints move; locked joints become fixed joints at their locked value. Every link
    /// and collision shape is kept: links above the base hang from it through the inverted
    /// (locked) joints between the base and the old root.
    ///
    /// The base may be any link, a tip need not lie below it: a chain from a sole to a hand
    /// climbs from the sole to the lowest link the two share (the pelvis) through the leg's
    /// joints run in reverse ([`Joint`]s from child to parent turning about −axis, each with a
    /// link `JOINT.reversed` of its own), then descends to the hand. A reversed joint keeps its
    /// variable (the URDF joint's angle), limits, rate limits and mimic; forward kinematics and
    /// Jacobians are Pinocchio's seen from the new root (`crates/pmp-py/tests/test_reroot.py`).
    pub fn select(&self, selection: &Selection) -> Result<Robot, UrdfError> {
        let joints = &self.joints;
        let n = joints.len();
        let link_exists = |l: &str| self.model.frame_id(l).is_ok();
        let unknown_link = |l: &str| UrdfError::UnknownLink {
            name: l.to_owned(),
            hint: pmp_chain::names::hint(l, self.model.frames()),
        };
        let index: HashMap<&str, usize> = joints.iter().enumerate().map(|(i, j)| (j.name.as_str(), i)).collect();
        let parent_joint: HashMap<&str, usize> =
            joints.iter().enumerate().map(|(i, j)| (j.child.as_str(), i)).collect();
        let base = selection.base.as_str();
        if !link_exists(base) {
            return Err(unknown_link(base));
        }
        if selection.tips.is_empty() {
            return Err(UrdfError::NoTips);
        }
        // The joints from the base up to the old root, and the links on that path.
        let mut above = vec![false; n];
        let mut up_path: HashSet<&str> = HashSet::from([base]);
        let mut link = base;
        while let Some(&j) = parent_joint.get(link) {
            above[j] = true;
            link = &joints[j].parent;
            up_path.insert(link);
        }
        // Rank of each joint on a base → tip path: the first tip whose path holds it. A path
        // climbs from the base to the tip's lowest ancestor on the base's own path to the root
        // (through joints run in reverse), then descends to the tip.
        let mut rank: Vec<Option<usize>> = vec![None; n];
        let mut reversed = vec![false; n];
        for (t, tip) in selection.tips.iter().enumerate() {
            if !link_exists(tip) {
                return Err(unknown_link(tip));
            }
            let mut link = tip.as_str();
            while !up_path.contains(link) {
                let &j = parent_joint
                    .get(link)
                    .ok_or_else(|| UrdfError::TipNotBelowBase { base: base.to_owned(), tip: tip.clone() })?;
                rank[j].get_or_insert(t);
                link = &joints[j].parent;
            }
            let mut climb = base;
            while climb != link {
                let j = parent_joint[climb];
                rank[j].get_or_insert(t);
                reversed[j] = true;
                climb = &joints[j].parent;
            }
        }
        let master = |j: &Joint| j.mimic.as_ref().map(|m| index[m.joint.as_str()]);
        let mut moving = vec![false; n];
        for (i, j) in joints.iter().enumerate().filter(|(i, j)| rank[*i].is_some() && j.kind != JointType::Fixed) {
            if let Some((_, reason)) = self.broken_mimics.iter().find(|(name, _)| *name == j.name) {
                return Err(UrdfError::BadMimic { joint: j.name.clone(), reason: reason.clone() });
            }
            moving[i] = true;
            if let Some(m) = master(j) {
                moving[m] = true;
            }
        }
        for (i, j) in joints.iter().enumerate() {
            if master(j).is_some_and(|m| moving[m]) {
                moving[i] = true;
            }
        }
        let mut value = vec![0.0; n];
        let mut seen = vec![false; n];
        for (name, v) in &selection.locked {
            let &i = index.get(name.as_str()).ok_or_else(|| UrdfError::UnknownJoint {
                name: name.clone(),
                hint: pmp_chain::names::hint(name, joints.iter().map(|j| j.name.as_str())),
            })?;
            let j = &joints[i];
            let bad = |reason: String| Err(UrdfError::BadLock { joint: name.clone(), reason });
            if j.kind == JointType::Fixed {
                return bad("it is a fixed joint".to_owned());
            }
            if let Some(m) = &j.mimic {
                return bad(format!("it is a mimic joint: lock its master `{}`", m.joint));
            }
            if moving[i] {
                return bad("it moves a selected tip".to_owned());
            }
            if !v.is_finite() {
                return bad(format!("the value {v} is not finite"));
            }
            if let Some(l) = j.limits
                && l.margin(*v) < 0.0
            {
                return bad(format!("the value {v} is outside its limits [{}, {}]", l.lower, l.upper));
            }
            if std::mem::replace(&mut seen[i], true) {
                return bad("it is locked twice".to_owned());
            }
            value[i] = *v;
        }
        let mut cut = Vec::with_capacity(n);
        // A moving joint on the climb runs in reverse: its child link now carries its parent.
        // Each adds a link of its own (see `reverse`), and its edge to the old parent.
        let mut extra: Vec<(Joint, usize)> = Vec::new();
        for (i, j) in joints.iter().enumerate() {
            cut.push(if moving[i] {
                if above[i] && !reversed[i] {
                    return Err(UrdfError::MovingJointAboveBase { joint: j.name.clone() });
                }
                if reversed[i] {
                    let (turning, hanging) = reverse(j);
                    extra.push((hanging, i));
                    turning
                } else {
                    j.clone()
                }
            } else {
                let q = match (&j.mimic, master(j)) {
                    (Some(m), Some(k)) => m.multiplier * value[k] + m.offset,
                    _ => value[i],
                };
                let origin = j.origin * motion(j, q);
                if above[i] { frozen(j, origin.inverse(), true) } else { frozen(j, origin, false) }
            });
        }
        let mut names: Vec<String> = self.model.frames().map(str::to_owned).collect();
        for (hanging, i) in extra {
            names.push(hanging.parent.clone());
            rank.push(rank[i]);
            cut.push(hanging);
        }
        let links: HashMap<&str, usize> = names.iter().enumerate().map(|(i, l)| (l.as_str(), i)).collect();
        let edges: Vec<(usize, usize)> =
            cut.iter().map(|j| (links[j.parent.as_str()], links[j.child.as_str()])).collect();
        let order = tree::topological(links[base], &edges, |i| (rank[i].unwrap_or(usize::MAX), i));
        debug_assert_eq!(order.len(), cut.len(), "a re-rooted tree reaches every joint");
        let mut slots: Vec<Option<Joint>> = cut.into_iter().map(Some).collect();
        let ordered = order.iter().filter_map(|&i| slots[i].take()).collect();
        let shapes: Vec<Shape> =
            self.collisions.iter().map(|c| (c.link.clone(), c.name.clone(), c.origin, c.geometry.clone())).collect();
        let mut robot = assemble(&self.name, base, ordered, shapes, self.inertials.clone())?;
        robot.warnings.clone_from(&self.warnings);
        robot.broken_mimics.clone_from(&self.broken_mimics);
        Ok(robot)
    }
}
