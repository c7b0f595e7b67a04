//! Standing (the paper's §6): `kind = "balance"`, the whole body's centre of mass kept over the
//! feet.

use pmp_chain::Data;
use pmp_collide::{CollisionModel, ground_contacts};
use pmp_field::{BalanceField, CentreOfMassField};
use pmp_synergy::BodyId;

use super::BarrierNote;
use super::bodies::BuiltBody;
use super::tasks::{TaskScene, gate_by};
use crate::ScenarioError;
use crate::check::{GAIN, LENGTH, SIZE, err, within};
use crate::format::{BalanceTask, GatingSpec, TaskKindSpec};

/// A foot's lowest points within this height of the lowest of all the feet stand on the ground
/// (m): a sole modelled a few millimetres thick, or tilted by a degree over its 20 cm, stays one
/// flat contact.
const GROUND_TOLERANCE: f64 = 0.005;

impl TaskScene<'_> {
    /// The balance barrier on the body's centre of mass, over the polygon of `support` or of
    /// the `feet`'s ground contacts.
    pub(super) fn balance(&mut self, t: &BalanceTask, path: &str) -> Result<(), ScenarioError> {
        let (bi, gate) = self.bind(&t.body, &t.gate, path)?;
        let name = t.name.clone().unwrap_or_else(|| TaskKindSpec::Balance.name().to_owned());
        let body = &self.bodies[bi];
        // One support polygon per body: the zero-moment point's rate limit keeps one.
        if let Some(first) = self.barriers.iter().find(|b| b.body == body.name && b.kind == "balance") {
            return Err(err(
                &format!("{path}.body"),
                format!(
                    "body `{}` already has a balance task (`{}`): one support polygon per body (list every foot in it)",
                    body.name, first.key
                ),
            ));
        }
        if body.model.total_mass() <= 0.0 {
            return Err(err(
                &format!("{path}.body"),
                format!(
                    "body `{}` has no masses (its URDF has no <inertial>): no centre of mass to balance",
                    body.name
                ),
            ));
        }
        let margin = within(&format!("{path}.margin"), t.margin.unwrap_or(0.01), LENGTH)?;
        let influence = within(&format!("{path}.influence"), t.influence.unwrap_or(0.05), SIZE)?;
        let k = within(&format!("{path}.k"), t.k.unwrap_or(1.0), GAIN)?;
        let (points, key) = match (&t.support, &t.feet) {
            (Some(points), None) => (points.clone(), format!("{path}.support")),
            (None, Some(feet)) => (feet_contacts(body, feet, &format!("{path}.feet"))?, format!("{path}.feet")),
            _ => return Err(err(path, "a balance task needs exactly one of `support` (points) and `feet` (links)")),
        };
        let field = BalanceField::new(&points, margin, influence, k).map_err(|e| err(&key, e))?.named(&name);
        self.barriers.push(BarrierNote {
            body: body.name.clone(),
            task: name.clone(),
            key: path.to_owned(),
            kind: "balance",
            reach: influence,
            shared: t.gating == Some(GatingSpec::Shared),
            balance: Some(field.clone()),
        });
        // The zero-moment point joins the body's rate limits: a gesture too fast for its
        // balance is slowed where it must be, as for a joint's acceleration.
        let mut limits = self.scene.bodies()[bi].limits.clone();
        limits.support = Some(field.clone());
        self.scene.set_limits(BodyId(bi), limits).map_err(|e| err(path, e))?;
        let centroid = field.centroid();
        let id = self.scene.add_field(BodyId(bi), gate, field).map_err(|e| err(path, e))?;
        gate_by(&mut self.scene, id, t.gating, path)?;
        self.via.push((self.bodies[bi].name.clone(), name.clone(), Vec::new()));
        if let Some(k) = t.attract {
            let key = format!("{path}.attract");
            let k = within(&key, k, GAIN)?;
            let centre = format!("{name}_centre");
            let pull = CentreOfMassField::new([centroid.x, centroid.y], k).map_err(|e| err(&key, e))?.named(&centre);
            let id = self.scene.add_field(BodyId(bi), gate, pull).map_err(|e| err(&key, e))?;
            gate_by(&mut self.scene, id, t.gating, path)?;
            self.via.push((self.bodies[bi].name.clone(), centre, Vec::new()));
        }
        Ok(())
    }
}

/// The ground contacts of `feet` (links of `body`) at its start posture: their collision
/// shapes' lowest points (only their meshes are read).
fn feet_contacts(body: &BuiltBody, feet: &[String], key: &str) -> Result<Vec<[f64; 2]>, ScenarioError> {
    let robot = body.robot.as_ref().ok_or_else(|| {
        err(key, format!("body `{}` is a built-in model without collision shapes: give `support` points", body.name))
    })?;
    let feet: Vec<&str> = feet.iter().map(String::as_str).collect();
    if feet.is_empty() {
        return Err(err(key, "no feet: name the links that stand on the ground"));
    }
    let collision = CollisionModel::from_robot_links(robot, &feet).map_err(|e| err(key, e))?;
    let mut data = Data::new(&body.model);
    data.update(&body.model, &body.q0).map_err(|e| err(key, e))?;
    ground_contacts(&collision, &body.model, &data, &feet, GROUND_TOLERANCE).map_err(|e| err(key, e))
}
