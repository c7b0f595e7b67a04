//! Standing (the paper's §6): `kind = "balance"`, the whole body's centre of mass kept over the
//! feet.

use nalgebra::{Point3, Vector3};
use pmp_chain::Data;
use pmp_collide::{CollisionModel, foot_contacts};
use pmp_field::{BalanceField, CentreOfMassField};
use pmp_synergy::{BodyId, Foot, Stance};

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

/// Contact points of a foot closer than this (m) are one contact of its stance.
const CONTACT_MERGE: f64 = 1e-3;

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
        let friction = within(&format!("{path}.friction"), t.friction.unwrap_or(0.5), GAIN)?;
        let (points, key, stance) = match (&t.support, &t.feet) {
            (Some(points), None) => (points.clone(), format!("{path}.support"), None),
            (None, Some(feet)) => {
                let key = format!("{path}.feet");
                let (stance, points) = stance(body, feet, friction, &key)?;
                (points, key, Some(stance))
            }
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
        limits.stance = stance;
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

/// The feet `feet` (links of `body`) with their ground contacts at its start posture
/// ([`feet_contacts`]): as a stance, each point once in its link's frame, and as the support
/// polygon's points on the ground.
fn stance(
    body: &BuiltBody,
    feet: &[String],
    friction: f64,
    key: &str,
) -> Result<(Stance, Vec<[f64; 2]>), ScenarioError> {
    let (points, data) = feet_contacts(body, feet, key)?;
    let ground = points.iter().flatten().map(|p| [p.x, p.y]).collect();
    let mut out = Vec::new();
    for (name, points) in feet.iter().zip(points) {
        let frame = body.model.frame_id(name).map_err(|e| err(key, e))?;
        let inverse = data.frame_pose(frame).inverse();
        let mut local: Vec<Vector3<f64>> = Vec::new();
        for p in points {
            let p = (inverse * p).coords;
            // The fan of support directions finds a box's corner several times, and a sphere's
            // bottom as 16 points within r/100 of it: one contact each (pushes a millimetre
            // apart differ in moment by a thousandth of their force times a metre).
            if !local.iter().any(|q| (q - p).norm() < CONTACT_MERGE) {
                local.push(p);
            }
        }
        if !local.is_empty() {
            out.push(Foot { frame, points: local });
        }
    }
    Ok((Stance::new(out, friction).map_err(|e| err(key, e))?, ground))
}

/// Each foot's ground contacts (base frame).
type FootPoints = Vec<Vec<Point3<f64>>>;

/// The ground contacts of `feet` (links of `body`) at its start posture, foot by foot: their
/// collision shapes' lowest points (only their meshes are read); and the kinematics there.
fn feet_contacts(body: &BuiltBody, feet: &[String], key: &str) -> Result<(FootPoints, Data), ScenarioError> {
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
    let points = foot_contacts(&collision, &body.model, &data, &feet, GROUND_TOLERANCE).map_err(|e| err(key, e))?;
    Ok((points, data))
}
