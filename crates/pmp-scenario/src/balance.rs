//! What a balance task's body did on the record: its centre of mass and its zero-moment point
//! against the support polygon.
//!
//! The balance field keeps the centre of mass's ground projection inside the polygon: balance
//! at rest. A gesture moves the mass, and the ground must also push it sideways: the point where
//! the ground's push has no moment (the zero-moment point, ZMP) moves away from the projection,
//! against the acceleration. In the cart–table model (Kajita et al. 2003: the body's mass at its
//! centre, no rate of angular momentum) p = c̄ − c_z/(g + c̈_z) · c̈̄. If p leaves the polygon the
//! feet roll over their edge. Slowing the whole gesture by α scales c̈ by 1/α² (the gated flow
//! keeps its path), so the factor that brings p back is closed-form, edge by edge.

use nalgebra::Vector2;
use pmp_synergy::{Outcome, Simulation, centre_of_mass_path, zero_moment_point, zmp_stretch};

use crate::Annotations;

/// One balance task's measures over the record.
#[derive(Debug, Clone, PartialEq)]
pub struct BalanceMeasure {
    /// The body.
    pub body: String,
    /// The task's name.
    pub task: String,
    /// The task's key, `tasks[i]`.
    pub key: String,
    /// The least clearance of the centre of mass's ground projection inside the polygon (m; the
    /// polygon's own edges, the margin not taken off).
    pub com_clearance: f64,
    /// The least clearance of the zero-moment point inside the polygon (m; negative: outside).
    pub zmp_clearance: f64,
    /// When it was least (s).
    pub zmp_at: f64,
    /// How much slower the whole gesture must be for the zero-moment point to stay inside by the
    /// task's margin, as the centre of mass does (1 when it does; ∞ when the centre of mass
    /// itself comes within the margin).
    pub slower_by: f64,
}

impl BalanceMeasure {
    /// Whether the gesture was too fast for this balance: its zero-moment point asked for
    /// longer gates (by more than a thousandth, the differences' error).
    pub fn too_fast(&self) -> bool {
        self.slower_by > 1.0 + 1e-3
    }
}

/// Every balance task's measures on the outcome's record (centre of mass per sample, its
/// acceleration by central differences, the record padded at both ends with its first and last
/// postures: at rest before and after).
pub(crate) fn measure(outcome: &Outcome, annotations: &Annotations, simulation: &Simulation) -> Vec<BalanceMeasure> {
    let samples = &outcome.record.samples;
    let mut out = Vec::new();
    for b in &annotations.barriers {
        let (Some(field), true) = (&b.balance, samples.len() >= 3) else { continue };
        let Some(bi) = simulation.scene().bodies().iter().position(|x| x.name == b.body) else { continue };
        let model = &simulation.scene().bodies()[bi].model;
        let Ok(path) = centre_of_mass_path(&outcome.record, bi, model) else { continue };
        let inside = |p: &Vector2<f64>| field.clearance(p) + field.margin();
        let (mut com_clearance, mut zmp_clearance, mut zmp_at, mut need) = (f64::INFINITY, f64::INFINITY, 0.0, 1.0_f64);
        for ((c, acc), sample) in path.iter().zip(samples) {
            com_clearance = com_clearance.min(inside(&Vector2::new(c.x, c.y)));
            let z = inside(&zero_moment_point(c, acc));
            if z < zmp_clearance {
                (zmp_clearance, zmp_at) = (z, sample.t);
            }
            need = need.max(zmp_stretch(field, c, acc));
        }
        out.push(BalanceMeasure {
            body: b.body.clone(),
            task: b.task.clone(),
            key: b.key.clone(),
            com_clearance,
            zmp_clearance,
            zmp_at,
            slower_by: need,
        });
    }
    out
}
