//! [`Robot`]: a URDF tree as a pmp-chain [`Model`], its joint descriptions and collision shapes.

use std::collections::HashMap;
use std::ffi::OsStr;
use std::path::Path;

use nalgebra::{Matrix3, Rotation3, Translation3, Unit, Vector3};
use pmp_chain::{Inertial, JointSpec, Limits, Model, ModelBuilder, Pose};

use crate::collision::{Collision, Geometry};
use crate::scan::JointLines;
use crate::{UrdfError, Warning, resolve_resource, scan, tree};

/// The motion a joint allows. URDF `floating`, `planar` and `spherical` joints are rejected when
/// loading ([`UrdfError::UnsupportedJoint`]), never silently fixed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointType {
    Revolute,
    /// Revolute without limits.
    Continuous,
    Prismatic,
    Fixed,
}

impl JointType {
    /// The URDF spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Revolute => "revolute",
            Self::Continuous => "continuous",
            Self::Prismatic => "prismatic",
            Self::Fixed => "fixed",
        }
    }
}

/// `<mimic>`: this joint's value is `multiplier · q[joint] + offset`.
#[derive(Debug, Clone, PartialEq)]
pub struct Mimic {
    pub joint: String,
    pub multiplier: f64,
    pub offset: f64,
}

/// One joint as loaded and validated (read-only description; the [`Model`] is what computes).
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointType,
    pub parent: String,
    pub child: String,
    /// Parent link frame → joint frame (URDF `<origin>`, rpy as fixed-axis roll, pitch, yaw).
    pub origin: Pose,
    /// Unit axis in the joint frame (URDF default x when `<axis>` is absent).
    pub axis: Unit<Vector3<f64>>,
    /// `None` for continuous and fixed joints, for URDF ≥ 1.2 joints without bounds, and for
    /// `lower > upper` (pybullet's "no limit", with a [`Warning`]).
    pub limits: Option<Limits>,
    /// `<limit velocity>` (rad/s or m/s); `None` when absent or 0 (urdfdom's "not given").
    pub velocity_limit: Option<f64>,
    /// `<limit effort>` (N·m or N); `None` when absent or 0 (urdfdom's "not given").
    pub effort_limit: Option<f64>,
    /// The joint this one follows. A `<mimic>` that pmp cannot honour (on a fixed joint, or
    /// naming a missing, fixed or mimic master) is not kept here: it is a [`Warning`].
    pub mimic: Option<Mimic>,
}

/// A robot loaded from URDF: the whole tree as a [`Model`] rooted at the root link, the joint
/// descriptions (parents first) and the collision shapes of every link.
///
/// Cut it into the part that moves with [`Robot::chain`] or [`Robot::select`].
#[derive(Debug, Clone)]
pub struct Robot {
    pub(crate) name: String,
    pub(crate) root: String,
    pub(crate) joints: Vec<Joint>,
    pub(crate) collisions: Vec<Collision>,
    /// Every link's `<inertial>` in the link's frame (links without one, or with mass and
    /// tensor all zero, are left out).
    pub(crate) inertials: Vec<(String, Inertial)>,
    pub(crate) model: Model,
    pub(crate) warnings: Vec<Warning>,
    /// Joints whose `<mimic>` was dropped because its master is unusable, with the reason: they
    /// move freely in [`Robot::model`], and a selection that moves one of them is refused.
    pub(crate) broken_mimics: Vec<(String, String)>,
}

impl Robot {
    /// Parses URDF text. Relative mesh paths cannot be resolved (there is no folder to resolve
    /// them in); `package://` ones are looked up through `ROS_PACKAGE_PATH`.
    pub fn from_urdf_str(text: &str) -> Result<Self, UrdfError> {
        parse(text, None)
    }

    /// Parses URDF text as if read from a file in `dir`: relative mesh paths are resolved
    /// there (what [`from_file`](Self::from_file) does with the text it reads). A robot sent
    /// to another process as its text is rebuilt with this.
    pub fn from_urdf_str_in(text: &str, dir: impl AsRef<Path>) -> Result<Self, UrdfError> {
        parse(text, Some(dir.as_ref()))
    }

    /// Reads and parses a URDF file; mesh paths are resolved relative to its folder.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, UrdfError> {
        let path = path.as_ref();
        if path.extension().is_some_and(|e| e == "xacro") {
            return Err(UrdfError::Xacro { hint: format!("file name `{}`", path.display()) });
        }
        let text = std::fs::read_to_string(path).map_err(|source| UrdfError::Io { path: path.to_owned(), source })?;
        parse(&text, path.parent())
    }

    /// The `<robot name>`.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The root link: the model's base, fixed at the world origin.
    pub fn root(&self) -> &str {
        &self.root
    }

    /// The kinematic model of the whole tree.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The model, dropping the descriptions.
    pub fn into_model(self) -> Model {
        self.model
    }

    /// Every joint (fixed ones included), parents first.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The joint named `name`.
    pub fn joint(&self, name: &str) -> Option<&Joint> {
        self.joints.iter().find(|j| j.name == name)
    }

    /// Every `<collision>` of every link.
    pub fn collisions(&self) -> &[Collision] {
        &self.collisions
    }

    /// Links in model frame order (the root first).
    pub fn links(&self) -> impl Iterator<Item = &str> {
        self.model.frames()
    }

    /// What the loader accepted with a change of meaning or dropped, in file order: unreadable
    /// visual data, ignored mimics, inverted limits read as "no limit".
    pub fn warnings(&self) -> &[Warning] {
        &self.warnings
    }

    /// The leaf links (no child joint): the candidate end effectors.
    pub fn tips(&self) -> Vec<&str> {
        self.links().filter(|l| !self.joints.iter().any(|j| j.parent == *l)).collect()
    }
}

/// URDF origin → pose; `from_euler_angles(r, p, y)` is Rz(y)·Ry(p)·Rx(r), the URDF convention.
fn pose(p: &urdf_rs::Pose) -> Pose {
    let ([x, y, z], [r, pi, ya]) = (p.xyz.0, p.rpy.0);
    Pose::from_parts(Translation3::new(x, y, z), Rotation3::from_euler_angles(r, pi, ya))
}

/// What [`convert_joint`] needs to know of the file around a joint.
struct JointContext<'a> {
    has_limit: bool,
    /// URDF ≥ 1.2: a `<limit>` may be absent.
    v1_2: bool,
    line: usize,
    warnings: &'a mut Vec<Warning>,
}

fn convert_joint(j: &urdf_rs::Joint, cx: JointContext<'_>) -> Result<Joint, UrdfError> {
    use urdf_rs::JointType as U;
    let kind = match j.joint_type {
        U::Revolute => JointType::Revolute,
        U::Continuous => JointType::Continuous,
        U::Prismatic => JointType::Prismatic,
        U::Fixed => JointType::Fixed,
        U::Floating | U::Planar | U::Spherical => {
            let kind = format!("{:?}", j.joint_type).to_lowercase();
            return Err(UrdfError::UnsupportedJoint { joint: j.name.clone(), kind });
        }
    };
    let axis = Vector3::from(j.axis.xyz.0);
    let axis = match Unit::try_new(axis, 1e-12) {
        Some(a) => a,
        // A fixed joint's axis is never used.
        None if kind == JointType::Fixed => Vector3::x_axis(),
        None => return Err(UrdfError::ZeroAxis { joint: j.name.clone() }),
    };
    let limits = match kind {
        JointType::Revolute | JointType::Prismatic => {
            // urdf-rs reads a missing <limit> as [0, 0]. Before URDF 1.2 that is an error (as in
            // urdfdom); from 1.2 on, missing bounds mean no limit (urdf-rs gives ±inf for
            // missing attributes, nothing for a missing element).
            if !cx.has_limit && !cx.v1_2 {
                return Err(UrdfError::MissingLimits { joint: j.name.clone(), kind: kind.as_str() });
            }
            let (lower, upper) = (j.limit.lower, j.limit.upper);
            if !cx.has_limit || (lower == f64::NEG_INFINITY && upper == f64::INFINITY) {
                None
            } else if lower.is_finite() && upper.is_finite() && lower <= upper {
                Some(Limits::new(lower, upper)?)
            } else if lower.is_finite() && upper.is_finite() {
                // pybullet's files write lower="1" upper="-1" for "no limit".
                let message = format!("lower {lower} > upper {upper}: read as no limit (pybullet's convention)");
                cx.warnings.push(Warning::new(format!("joint `{}` <limit>", j.name), cx.line, message));
                None
            } else {
                return Err(UrdfError::BadLimits { joint: j.name.clone(), lower, upper });
            }
        }
        JointType::Continuous | JointType::Fixed => None,
    };
    // urdfdom reads an absent or 0 velocity / effort as "not given"; URDF 1.2 (urdf-rs) reads
    // an absent one as infinity. A negative one is an error (urdf-rs checks only from 1.2 on).
    let rate = |attribute: &'static str, value: f64| match kind {
        JointType::Fixed => Ok(None),
        _ if value < 0.0 => Err(UrdfError::BadRateLimit { joint: j.name.clone(), attribute, value }),
        _ => Ok((value > 0.0 && value.is_finite()).then_some(value)),
    };
    let (velocity_limit, effort_limit) = if cx.has_limit {
        (rate("velocity", j.limit.velocity)?, rate("effort", j.limit.effort)?)
    } else {
        (None, None)
    };
    let mimic = j.mimic.as_ref().map(|m| Mimic {
        joint: m.joint.clone(),
        multiplier: m.multiplier.unwrap_or(1.0),
        offset: m.offset.unwrap_or(0.0),
    });
    Ok(Joint {
        name: j.name.clone(),
        kind,
        parent: j.parent.link.clone(),
        child: j.child.link.clone(),
        origin: pose(&j.origin),
        axis,
        limits,
        velocity_limit,
        effort_limit,
        mimic,
    })
}

/// A link's `<inertial>` in the link's frame: URDF gives the tensor about the centre of mass
/// in the axes of `<inertial><origin>`, so it turns by that origin's rotation (R I Rᵀ) and the
/// centre of mass is the origin's translation. urdf-rs reads an absent `<inertial>` as zeros:
/// that is no inertial (`None`).
fn convert_inertial(i: &urdf_rs::Inertial) -> Option<Inertial> {
    let t = &i.inertia;
    let tensor = Matrix3::new(t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz);
    if i.mass.value == 0.0 && tensor.iter().all(|&x| x == 0.0) {
        return None;
    }
    Some(Inertial { mass: i.mass.value, com: Vector3::zeros(), inertia: tensor }.transformed(&pose(&i.origin)))
}

/// Checks every `<mimic>` against the joint it names, as urdfdom does not. A mimic on a fixed
/// joint has no effect and is dropped; a mimic whose master is missing, itself, fixed or a mimic
/// cannot be honoured: it is dropped too and its joint is returned with the reason, so that a
/// selection that needs it can be refused (and one that does not, allowed).
fn check_mimics(
    joints: &mut [Joint],
    lines: &HashMap<String, JointLines>,
    warnings: &mut Vec<Warning>,
) -> Vec<(String, String)> {
    let kinds: HashMap<String, (JointType, bool)> =
        joints.iter().map(|j| (j.name.clone(), (j.kind, j.mimic.is_some()))).collect();
    let mut broken = Vec::new();
    for j in joints.iter_mut() {
        let Some(m) = &j.mimic else { continue };
        let reason = if j.kind == JointType::Fixed {
            None
        } else {
            match kinds.get(m.joint.as_str()) {
                None => Some(format!("its master `{}` does not exist", m.joint)),
                Some(_) if m.joint == j.name => Some("it mimics itself".to_owned()),
                Some((JointType::Fixed, _)) => Some(format!("its master `{}` is a fixed joint", m.joint)),
                Some((_, true)) => Some(format!("its master `{}` is itself a mimic joint", m.joint)),
                Some(_) => continue,
            }
        };
        let message = match &reason {
            None => "a fixed joint cannot move: the mimic is ignored".to_owned(),
            Some(r) => format!("{r}: the mimic is ignored, and a chain that moves this joint is refused"),
        };
        let line = lines.get(&j.name).map_or(0, |l| l.mimic);
        warnings.push(Warning::new(format!("joint `{}` <mimic>", j.name), line, message));
        if let Some(reason) = reason {
            broken.push((j.name.clone(), reason));
        }
        j.mimic = None;
    }
    broken
}

fn convert_geometry(
    link: &str,
    g: &urdf_rs::Geometry,
    dir: Option<&Path>,
    ros: Option<&OsStr>,
) -> Result<Geometry, UrdfError> {
    let non_negative = |what: &str, v: f64| {
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(UrdfError::BadGeometry { link: link.to_owned(), reason: format!("{what} {v} is negative") })
        }
    };
    Ok(match g {
        urdf_rs::Geometry::Box { size } => {
            for v in size.0 {
                non_negative("box size", v)?;
            }
            Geometry::Box { size: Vector3::from(size.0) }
        }
        urdf_rs::Geometry::Cylinder { radius, length } => Geometry::Cylinder {
            radius: non_negative("cylinder radius", *radius)?,
            length: non_negative("cylinder length", *length)?,
        },
        urdf_rs::Geometry::Capsule { radius, length } => Geometry::Capsule {
            radius: non_negative("capsule radius", *radius)?,
            length: non_negative("capsule length", *length)?,
        },
        urdf_rs::Geometry::Sphere { radius } => Geometry::Sphere { radius: non_negative("sphere radius", *radius)? },
        urdf_rs::Geometry::Mesh { filename, scale } => Geometry::Mesh {
            filename: filename.clone(),
            resolved: resolve_resource(filename, dir, ros),
            scale: scale.map_or_else(|| Vector3::repeat(1.0), |s| Vector3::from(s.0)),
        },
    })
}

fn parse(text: &str, dir: Option<&Path>) -> Result<Robot, UrdfError> {
    let mut scanned = scan::scan(text)?;
    let urdf =
        urdf_rs::read_from_string(&scanned.kinematic_text(text)).map_err(|e| UrdfError::Invalid(e.to_string()))?;
    let links: Vec<&str> = urdf.links.iter().map(|l| l.name.as_str()).collect();
    let edges: Vec<(&str, &str, &str)> =
        urdf.joints.iter().map(|j| (j.name.as_str(), j.parent.link.as_str(), j.child.link.as_str())).collect();
    let tree = tree::validate(&links, &edges)?;
    let mut warnings = std::mem::take(&mut scanned.warnings);
    let v1_2 = scanned.version >= (1, 2);
    let mut joints = tree
        .order
        .iter()
        .map(|&j| {
            let joint = &urdf.joints[j];
            let line = scanned.joint_lines.get(&joint.name).map_or(0, |l| l.limit);
            let has_limit = scanned.has_limit(&joint.name);
            convert_joint(joint, JointContext { has_limit, v1_2, line, warnings: &mut warnings })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let broken_mimics = check_mimics(&mut joints, &scanned.joint_lines, &mut warnings);
    warnings.sort_by_key(|w| w.line);
    let ros = std::env::var_os("ROS_PACKAGE_PATH");
    let mut shapes = Vec::new();
    for link in &urdf.links {
        for (i, c) in link.collision.iter().enumerate() {
            let mut geometry = convert_geometry(&link.name, &c.geometry, dir, ros.as_deref())?;
            // An unreadable `scale` was cut by the scan (with a warning): NaN makes building the
            // shape fail, as urdfdom fails the link, while the kinematics load.
            if let Geometry::Mesh { scale, .. } = &mut geometry
                && scanned.bad_mesh_scales.iter().any(|(l, k)| *l == link.name && *k == i)
            {
                *scale = Vector3::repeat(f64::NAN);
            }
            shapes.push((link.name.clone(), c.name.clone(), pose(&c.origin), geometry));
        }
    }
    let inertials =
        urdf.links.iter().filter_map(|l| convert_inertial(&l.inertial).map(|i| (l.name.clone(), i))).collect();
    let mut robot = assemble(&urdf.name, links[tree.root], joints, shapes, inertials)?;
    robot.warnings = warnings;
    robot.broken_mimics = broken_mimics;
    Ok(robot)
}

/// Link name, element name, origin, geometry: a collision before its frame is known.
pub(crate) type Shape = (String, Option<String>, Pose, Geometry);

/// Builds the model of `joints` (parents first) rooted at `root` with the links' mass
/// properties, and places the shapes on it (with no warnings: the caller carries those over).
pub(crate) fn assemble(
    name: &str,
    root: &str,
    joints: Vec<Joint>,
    shapes: Vec<Shape>,
    inertials: Vec<(String, Inertial)>,
) -> Result<Robot, UrdfError> {
    let mut builder = ModelBuilder::new(name, root);
    for j in &joints {
        let spec = match j.kind {
            JointType::Revolute => JointSpec::revolute(&j.name, &j.parent, &j.child),
            JointType::Continuous => JointSpec::continuous(&j.name, &j.parent, &j.child),
            JointType::Prismatic => JointSpec::prismatic(&j.name, &j.parent, &j.child),
            JointType::Fixed => JointSpec::fixed(&j.name, &j.parent, &j.child),
        };
        let mut spec = spec.origin(j.origin).axis(j.axis.into_inner());
        if let Some(l) = j.limits {
            spec = spec.limits(l.lower, l.upper);
        }
        if let Some(m) = &j.mimic {
            spec = spec.mimic(&m.joint, m.multiplier, m.offset);
        }
        if let Some(v) = j.velocity_limit {
            spec = spec.velocity_limit(v);
        }
        if let Some(e) = j.effort_limit {
            spec = spec.effort_limit(e);
        }
        builder.add_joint(spec)?;
    }
    for (link, inertial) in &inertials {
        builder.set_inertial(link, *inertial)?;
    }
    let model = builder.build()?;
    let collisions = shapes
        .into_iter()
        .map(|(link, name, origin, geometry)| {
            Ok(Collision { frame: model.frame_id(&link)?, link, name, origin, geometry })
        })
        .collect::<Result<Vec<_>, UrdfError>>()?;
    let (warnings, broken_mimics) = (Vec::new(), Vec::new());
    Ok(Robot {
        name: name.to_owned(),
        root: root.to_owned(),
        joints,
        collisions,
        inertials,
        model,
        warnings,
        broken_mimics,
    })
}
