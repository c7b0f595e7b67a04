//! Typed errors of model building and kinematic queries.

/// Everything that can go wrong when a model is built or queried.
///
/// Each variant names the offending element so that a message reaches the user intact
/// (a URDF loader, a scenario file or a CLI can print it as is).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChainError {
    #[error("duplicate link name `{0}`")]
    DuplicateLink(String),
    #[error("duplicate joint name `{0}`")]
    DuplicateJoint(String),
    #[error("duplicate frame name `{0}`")]
    DuplicateFrame(String),
    #[error("unknown link `{0}`")]
    UnknownLink(String),
    #[error("unknown joint `{0}`")]
    UnknownJoint(String),
    #[error("unknown frame `{0}`")]
    UnknownFrame(String),
    #[error("joint `{joint}`: the axis must be finite and non-zero")]
    BadAxis { joint: String },
    #[error("{what}: value is not finite")]
    NonFinite { what: String },
    #[error("joint `{joint}`: limits [{lower}, {upper}] are not an interval (lower must not exceed upper)")]
    BadLimits { joint: String, lower: f64, upper: f64 },
    #[error("mimic joint `{joint}`: {reason}")]
    BadMimic { joint: String, reason: String },
    #[error("configuration has {got} values but the model has {expected} degrees of freedom")]
    DofMismatch { expected: usize, got: usize },
    #[error("configuration value {index} (`{name}`) is not finite: {value}")]
    NonFiniteConfiguration { index: usize, name: String, value: f64 },
    #[error("rotation of {angle_deg:.6} deg is too close to a half turn: its Rodrigues vector tan(θ/2)·u diverges")]
    HalfTurn { angle_deg: f64 },
    /// Two rotations a half turn apart: two shortest paths join them, so no geodesic midpoint.
    #[error(
        "the rotations are {angle_deg:.6} deg apart, a half turn: two shortest paths join them, so they have no midpoint"
    )]
    NoMidpoint { angle_deg: f64 },
    #[error("{what}: {reason}")]
    BadInertial { what: String, reason: String },
    /// A centre of mass asked of a model without mass (no `<inertial>`, or all of mass 0).
    #[error("model `{model}` has no mass (no link has an <inertial> with a mass > 0): it has no centre of mass")]
    NoMass { model: String },
    /// A joint's velocity or effort limit that is not a finite positive number.
    #[error("joint `{joint}`: {what} limit {value} must be finite and positive (leave it unset for no limit)")]
    BadRateLimit { joint: String, what: &'static str, value: f64 },
    /// A joint-space vector other than a configuration (`v`, `a`, `tau`) of the wrong length.
    #[error("{what} has {got} values but the model has {expected} degrees of freedom")]
    LengthMismatch { what: &'static str, expected: usize, got: usize },
    /// A non-finite entry of a joint-space vector other than a configuration.
    #[error("{what} value {index} (`{name}`) is not finite: {value}")]
    NonFiniteValue { what: &'static str, index: usize, name: String, value: f64 },
    #[error("synthetic chain: {0}")]
    BadSynthetic(String),
}
