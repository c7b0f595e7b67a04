//! When a body holds a tool: what the collision fields, the clearances measured on the record
//! and the hand-overs' measures share.

use pmp_chain::FrameId;

/// When a body holds a tool (`[[tools]]` with `from` or `until`), in the gesture's time as
/// built.
#[derive(Debug, Clone, PartialEq)]
pub struct Holding {
    /// Its entry's key, `tools[i]`.
    pub key: String,
    /// The tool's name.
    pub tool: String,
    /// The holding body (its index in the scene).
    pub body: usize,
    /// Its frame `tool:NAME` in that body's model.
    pub frame: FrameId,
    /// When the body takes it up (s; the gesture's start when the file does not say).
    pub from: f64,
    /// When it lets go (s; ∞ when the file does not say).
    pub until: f64,
}

impl Holding {
    /// Whether the body holds the tool at time `t` (as built): from `from`, until `until`.
    pub fn holds(&self, t: f64) -> bool {
        self.from <= t && t < self.until
    }
}
