//! Tools handed from one body to another: how far apart the two bodies' copies of the tool's
//! frame were at the instant it changed hands.
//!
//! Each body holds its own copy of a handed tool's frame, where its hand grips it (`[[tools]]`
//! on both bodies, the giver's `until` equal to the taker's `from`). The hand-over is physical
//! only if both copies are at one pose then: otherwise the tool jumps between hands. The
//! scenario's tasks bring them together (a pose task on each copy, with the same goal, on
//! gates that close at the hand-over); this measures what they achieved.

use pmp_chain::Data;
use pmp_synergy::{Outcome, Simulation};

use crate::holding::handovers;
use crate::{Annotations, Holding};

/// One hand-over, as run.
#[derive(Debug, Clone, PartialEq)]
pub struct HandOver {
    /// The giver's `until` key, `tools[i].until`.
    pub key: String,
    /// The tool's name.
    pub tool: String,
    /// The body that let it go.
    pub from: String,
    /// The body that took it up.
    pub to: String,
    /// When (s, as run).
    pub t: f64,
    /// The distance between the two copies of the tool's frame then (m).
    pub gap: f64,
    /// The angle between their orientations then (rad).
    pub turn: f64,
}

/// Every hand-over of the scenario, measured on the record: both bodies' postures at its
/// instant, interpolated linearly between the two samples around it (second-order error
/// a·h²/8 in the tool's position: 6 µm at 2 m/s² between samples 5 ms apart, and none at
/// rest, where a hand-over at a deadline is).
pub(crate) fn measure(outcome: &Outcome, annotations: &Annotations, simulation: &Simulation) -> Vec<HandOver> {
    let holdings = &annotations.holdings;
    let bodies = simulation.scene().bodies();
    let mut out = Vec::new();
    for (giver, taker) in handovers(holdings) {
        let t = simulation.time_as_run(giver.until);
        let (Some(pose_g), Some(pose_t)) =
            (frame_at(outcome, simulation, giver, t), frame_at(outcome, simulation, taker, t))
        else {
            continue;
        };
        out.push(HandOver {
            key: format!("{}.until", giver.key),
            tool: giver.tool.clone(),
            from: bodies[giver.body].name.clone(),
            to: bodies[taker.body].name.clone(),
            t,
            gap: (pose_g.translation.vector - pose_t.translation.vector).norm(),
            turn: pose_g.rotation.angle_to(&pose_t.rotation),
        });
    }
    out
}

/// The pose of `h`'s tool frame at time `t` on the record (`None` outside it).
fn frame_at(outcome: &Outcome, simulation: &Simulation, h: &Holding, t: f64) -> Option<pmp_chain::Pose> {
    let samples = &outcome.record.samples;
    let k = samples.partition_point(|s| s.t <= t);
    let (a, b) = match k {
        0 => return None,
        k if k == samples.len() => (&samples[k - 1], &samples[k - 1]),
        k => (&samples[k - 1], &samples[k]),
    };
    if k == samples.len() && t > a.t {
        return None;
    }
    let w = if b.t > a.t { (t - a.t) / (b.t - a.t) } else { 0.0 };
    let (qa, qb) = (&a.bodies[h.body].q, &b.bodies[h.body].q);
    let q: Vec<f64> = qa.iter().zip(qb).map(|(x, y)| x + w * (y - x)).collect();
    let model = &simulation.scene().bodies()[h.body].model;
    let mut data = Data::new(model);
    data.update(model, &q).ok()?;
    Some(*data.frame_pose(h.frame))
}
