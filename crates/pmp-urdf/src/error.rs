//! Typed errors of URDF loading and sub-model selection.

use std::path::PathBuf;

use pmp_chain::ChainError;

/// Everything that can go wrong when a URDF is read, validated, turned into a model or cut into
/// a sub-model. Every variant names the offending element so a message reaches the user intact.
#[derive(Debug, thiserror::Error)]
pub enum UrdfError {
    #[error("cannot read `{}`: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error("xacro input ({hint}): run `xacro` first to expand it into plain URDF")]
    Xacro { hint: String },
    #[error("malformed XML at line {line}: {message}")]
    Xml { line: usize, message: String },
    #[error("<robot version=\"{value}\">: {reason}")]
    BadVersion { value: String, reason: String },
    #[error("<robot version=\"{value}\">: unsupported URDF version (pmp reads 1.0, 1.1 and 1.2)")]
    UnsupportedVersion { value: String },
    #[error("{element}, line {line}: attribute `{attribute}=\"{value}\"` must be {expected}")]
    BadNumber { element: String, line: usize, attribute: String, value: String, expected: String },
    /// urdf-rs rejected the document (missing required element or attribute, unknown joint type…).
    #[error("invalid URDF: {0}")]
    Invalid(String),
    #[error("the robot has no link")]
    NoLinks,
    #[error("a {0} has an empty name")]
    EmptyName(&'static str),
    #[error("duplicate link name `{0}`")]
    DuplicateLink(String),
    #[error("duplicate joint name `{0}`")]
    DuplicateJoint(String),
    #[error("joint `{joint}`: its {role} link `{link}` does not exist")]
    DanglingJoint { joint: String, role: &'static str, link: String },
    #[error("link `{link}` is the child of two joints, `{first}` and `{second}`")]
    SeveralParents { link: String, first: String, second: String },
    #[error("several root links (links that are no joint's child): {}", .0.join(", "))]
    SeveralRoots(Vec<String>),
    #[error("the joints form a cycle through link(s) {}", .0.join(", "))]
    Cycle(Vec<String>),
    #[error("joint `{joint}`: type `{kind}` is not supported (only revolute, continuous, prismatic and fixed)")]
    UnsupportedJoint { joint: String, kind: String },
    #[error("joint `{joint}`: the axis is zero")]
    ZeroAxis { joint: String },
    #[error("joint `{joint}`: a {kind} joint needs a <limit> element")]
    MissingLimits { joint: String, kind: &'static str },
    #[error("joint `{joint}`: limits [{lower}, {upper}] are not a finite interval")]
    BadLimits { joint: String, lower: f64, upper: f64 },
    /// A negative `<limit velocity>` or `effort` (0 is "not given", as in urdfdom).
    #[error("joint `{joint}` <limit>: {attribute}=\"{value}\" is negative (0 means not given)")]
    BadRateLimit { joint: String, attribute: &'static str, value: f64 },
    #[error("mimic joint `{joint}`: {reason}")]
    BadMimic { joint: String, reason: String },
    #[error("link `{link}`: collision geometry {reason}")]
    BadGeometry { link: String, reason: String },
    #[error(transparent)]
    Chain(#[from] ChainError),
    /// `hint`: "did you mean" and, when they are few, the links there are
    /// ([`pmp_chain::names::hint`]).
    #[error("no link named `{name}`{hint}")]
    UnknownLink { name: String, hint: String },
    #[error("no joint named `{name}`{hint}")]
    UnknownJoint { name: String, hint: String },
    #[error("a selection needs at least one tip link")]
    NoTips,
    #[error("link `{tip}` is not below the base link `{base}`")]
    TipNotBelowBase { base: String, tip: String },
    #[error("joint `{joint}` cannot be locked: {reason}")]
    BadLock { joint: String, reason: String },
    #[error(
        "joint `{joint}` moves a selected tip but lies above the base, off every base → tip path (a mimic master there is not supported)"
    )]
    MovingJointAboveBase { joint: String },
    /// `builtin:NAME` names no built-in model.
    #[error("unknown built-in robot `{name}` (known: builtin:paper-arm, builtin:paper-arm-left)")]
    UnknownBuiltin { name: String },
    /// A chain of a built-in model asked for a base other than the model's own.
    #[error(
        "a built-in model has only its own base `{root}`, not `{base}` (use a URDF such as robots/paper_arm.urdf for other bases)"
    )]
    BuiltinBase { base: String, root: String },
}
