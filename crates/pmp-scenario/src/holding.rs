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

/// Every hand-over among `holdings`, as (giver, taker): one body lets a tool go at the instant
/// another takes it up.
pub(crate) fn handovers(holdings: &[Holding]) -> impl Iterator<Item = (&Holding, &Holding)> {
    holdings.iter().filter(|g| g.until.is_finite()).flat_map(move |g| {
        let taken = move |t: &&Holding| t.tool == g.tool && t.body != g.body && t.from == g.until;
        holdings.iter().filter(taken).map(move |t| (g, t))
    })
}
