//! `[[tasks]]` added to the scene: one function per kind.

use std::sync::Arc;

use nalgebra::Vector3;
use pmp_collide::{Barrier, BodyCollisionField, ObstacleField, SelfCollisionField, World};
use pmp_field::{GateId, Goal, MovingTarget, PoseField, PositionField, PostureField, RangeOfMotion, Stiffness, Stroke};
use pmp_neural::{LearnedPoseField, LearnedPositionField};
use pmp_synergy::{BodyId, FieldId, Scene};

use super::bodies::{BuiltBody, body_index, shapes_of};
use super::gates::Gates;
use super::goals::{GoalKeys, GoalTask, TaskModel, point_goal, position_of, rotation_goal};
use super::network::{Networks, TaskOn};
use super::{BarrierNote, ReachNote, TaskNote};
use super::{BetweenBodies, LinkPairs};
use crate::check::{ANGLE, GAIN, POSITION, SIZE, err, vec3, within};
use crate::format::{
    BodyCollisionTask, GatingSpec, GeometrySpec, ObstaclesTask, PoseTask, PositionTask, PostureTask, RangeOfMotionTask,
    ReferenceSpec, SelfCollisionTask, TaskKindSpec, TaskSpec,
};
use crate::{ScenarioError, Warning};

/// The scene as the tasks are added to it, with what the tasks leave for the run and the
/// events.
pub(super) struct TaskScene<'a> {
    pub scene: Scene,
    pub gates: Gates<'a>,
    pub bodies: Vec<BuiltBody>,
    pub world: Arc<World>,
    pub networks: Networks<'a>,
    /// Via points of each record field, in binding order.
    pub via: Vec<(String, String, Vec<Vector3<f64>>)>,
    /// Position and pose tasks, for the events that change their goals.
    pub goal_tasks: Vec<GoalTask>,
    /// Per body, the link pairs its self-collision tasks allow to touch.
    pub allowed: Vec<LinkPairs>,
    /// Per body–body task, its key, its two bodies and the link pairs (of the first, of the
    /// second) it allows to touch.
    pub allowed_between: Vec<BetweenBodies>,
    /// Position and pose tasks, for the explanations of an unmet goal.
    pub notes: Vec<TaskNote>,
    /// Constraints that can hold a goal back (barriers, range of motion).
    pub barriers: Vec<BarrierNote>,
    /// What the tasks probably did not mean.
    pub warnings: Vec<Warning>,
}

impl TaskScene<'_> {
    /// Checks the task `path` and adds its field to the scene.
    pub fn add(&mut self, t: &TaskSpec, path: &str) -> Result<(), ScenarioError> {
        match t {
            TaskSpec::Position(t) => self.position(t, path),
            TaskSpec::Pose(t) => self.pose(t, path),
            TaskSpec::RangeOfMotion(t) => self.range_of_motion(t, path),
            TaskSpec::Posture(t) => self.posture(t, path),
            TaskSpec::Obstacles(t) => self.obstacles(t, path),
            TaskSpec::SelfCollision(t) => self.self_collision(t, path),
            TaskSpec::BodyCollision(t) => self.body_collision(t, path),
            TaskSpec::Balance(t) => self.balance(t, path),
        }
    }

    /// The task's body and gate.
    pub(super) fn bind(&self, body: &str, gate: &str, path: &str) -> Result<(usize, GateId), ScenarioError> {
        let bi = body_index(&self.bodies, body, &format!("{path}.body"))?;
        Ok((bi, self.gates.single(gate, &format!("{path}.gate"))?))
    }

    /// A position task (Eq. 7): toward a point, along a path, or through via points.
    fn position(&mut self, t: &PositionTask, path: &str) -> Result<(), ScenarioError> {
        let (bi, gate) = self.bind(&t.body, &t.gate, path)?;
        let name = t.name.clone().unwrap_or_else(|| TaskKindSpec::Position.name().to_owned());
        let body = &self.bodies[bi];
        // On a learned model, the network's prediction stands in for the kinematics wherever
        // the task needs the frame's position (start, goal posture).
        let on = TaskOn { network: t.network.as_deref(), frame: t.frame.as_deref(), kind: TaskKindSpec::Position };
        let on = self.networks.task_model(&on, body, path)?;
        let position_at = |q: &[f64]| position_of(&on, body, q);
        let k1 = within(&format!("{path}.k1"), t.k1.unwrap_or(1.0), GAIN)?;
        let k2 = within(&format!("{path}.k2"), t.k2.unwrap_or(50.0), GAIN)?;
        let alpha = within(&format!("{path}.alpha_deg"), t.alpha_deg.unwrap_or(0.0), ANGLE)?;
        let rate = if alpha == 0.0 { Stiffness::isotropic(k1) } else { Stiffness::rotated(k1, alpha.to_radians()) }
            .map_err(|e| err(&format!("{path}.alpha_deg"), e))?;
        let keys = GoalKeys::of_position(t);
        let (target, points) = match &t.via {
            Some(points) if !keys.any_point() => self.via_target(t, points, rate, path)?,
            via => {
                let goal = if via.is_some() { None } else { point_goal(&keys, &position_at, body, path)? };
                let target = match goal {
                    Some(Goal::Point(g)) => MovingTarget::toward(gate, g, rate),
                    Some(Goal::Path(p)) => MovingTarget::toward(gate, p.at(0.0), rate).map(|m| m.ending_on(p)),
                    _ => {
                        return Err(err(
                            path,
                            "a position task needs exactly one of `goal`, `goal_offset`, `goal_posture_deg`, \
                             `goal_waypoints`, `via`",
                        ));
                    }
                };
                (target.map_err(|e| err(path, e))?, Vec::new())
            }
        };
        let stiffness = Stiffness::isotropic(k2).map_err(|e| err(path, e))?;
        let id = BodyId(bi);
        let field = match on.clone() {
            TaskModel::Kinematics(f) => {
                let field = PositionField::new(f, target, stiffness).map_err(|e| err(path, e))?.named(&name);
                self.scene.add_field(id, gate, field).map_err(|e| err(path, e))?
            }
            TaskModel::Learned(n) => {
                let field = LearnedPositionField::new(n, target, stiffness)
                    .map_err(|e| err(&format!("{path}.network"), e))?
                    .named(&name);
                self.scene.add_field(id, gate, field).map_err(|e| err(path, e))?
            }
        };
        gate_by(&mut self.scene, field, t.gating, path)?;
        let reach = match &on {
            TaskModel::Kinematics(f) => {
                self.warnings.extend(frame_past_tip(body, *f, &format!("{path}.frame")));
                ReachNote::of(&body.model, &body.q0, *f)
            }
            TaskModel::Learned(_) => None,
        };
        let goals: Vec<Vector3<f64>> = match (&t.goal, &t.goal_waypoints) {
            (Some(g), _) => vec![Vector3::from(*g)],
            (None, Some(w)) => w.iter().map(|p| Vector3::new(p[1], p[2], p[3])).collect(),
            _ => Vec::new(),
        };
        let key = if t.goal.is_some() { format!("{path}.goal") } else { format!("{path}.goal_waypoints") };
        self.warnings.extend(posture_outside_limits(
            body,
            t.goal_posture_deg.as_deref(),
            &format!("{path}.goal_posture_deg"),
        ));
        if let Some(r) = &reach
            && let Some(far) = goals.iter().max_by(|a, b| r.distance(a).total_cmp(&r.distance(b)))
            && let Some(w) = r.beyond(far, &key)
        {
            self.warnings.push(w);
        }
        self.notes.push(TaskNote {
            body: body.name.clone(),
            field: name.clone(),
            key: path.to_owned(),
            gate: gate.0,
            reach,
        });
        self.goal_tasks.push(GoalTask { body: bi, name: name.clone(), pose: false, field, on });
        self.via.push((body.name.clone(), name, points));
        Ok(())
    }

    /// The target of a position task through its `via` points, one stroke of `strokes` each.
    fn via_target(
        &self,
        t: &PositionTask,
        points: &[[f64; 3]],
        rate: Stiffness,
        path: &str,
    ) -> Result<(MovingTarget, Vec<Vector3<f64>>), ScenarioError> {
        let key = format!("{path}.strokes");
        let seq = t
            .strokes
            .as_deref()
            .ok_or_else(|| err(&key, "`via` needs `strokes`: the stroke-sequence gate that times it"))?;
        let ids = self.gates.sequence(seq, &key)?;
        if ids.len() != points.len() {
            return Err(err(
                &format!("{path}.via"),
                format!("{} via points for the {} strokes of `{seq}`", points.len(), ids.len()),
            ));
        }
        let pts: Vec<Vector3<f64>> = points
            .iter()
            .enumerate()
            .map(|(k, p)| vec3(&format!("{path}.via[{k}]"), *p, POSITION))
            .collect::<Result<_, _>>()?;
        let strokes = pts.iter().zip(ids).map(|(p, g)| Stroke { gate: *g, to: *p, rate }).collect();
        Ok((MovingTarget::through(strokes).map_err(|e| err(path, e))?, pts))
    }

    /// A pose task (Rodrigues, Eqs. 16–17): toward a rotation.
    fn pose(&mut self, t: &PoseTask, path: &str) -> Result<(), ScenarioError> {
        let (bi, gate) = self.bind(&t.body, &t.gate, path)?;
        let name = t.name.clone().unwrap_or_else(|| TaskKindSpec::Pose.name().to_owned());
        let body = &self.bodies[bi];
        let on = TaskOn { network: t.network.as_deref(), frame: t.frame.as_deref(), kind: TaskKindSpec::Pose };
        let on = self.networks.task_model(&on, body, path)?;
        let k3 = within(&format!("{path}.k1"), t.k1.unwrap_or(1.0), GAIN)?;
        let k4 = within(&format!("{path}.k2"), t.k2.unwrap_or(15.0), GAIN)?;
        let rotation = rotation_goal(&GoalKeys::of_pose(t), &on, body, path)?.ok_or_else(|| {
            err(path, "a pose task needs exactly one of `axis` with `angle_deg`, `matrix`, `goal_posture_deg`")
        })?;
        self.warnings.extend(posture_outside_limits(
            body,
            t.goal_posture_deg.as_deref(),
            &format!("{path}.goal_posture_deg"),
        ));
        let id = BodyId(bi);
        let midpoint = t.reference == ReferenceSpec::Midpoint;
        let start = match &on {
            TaskModel::Kinematics(f) => {
                self.warnings.extend(frame_past_tip(body, *f, &format!("{path}.frame")));
                let mut data = pmp_chain::Data::new(&body.model);
                data.update(&body.model, &body.q0).map_err(|e| err(path, e))?;
                Some(data.frame_pose(*f).rotation)
            }
            TaskModel::Learned(_) => None,
        };
        let explain = |e: pmp_field::FieldError| -> ScenarioError {
            // The world-referenced field fails on a rotation a half turn from the world: say
            // which one it is (often the start, not the goal) and what to change.
            match (&start, midpoint) {
                (Some(r0), false) => {
                    let (at_start, at_goal) = (r0.angle().to_degrees(), rotation.angle().to_degrees());
                    err(
                        path,
                        format!(
                            "{e}. With `reference = \"world\"` the rotations are measured from the world frame: the \
                             frame at the start is {at_start:.1}° from it, the goal {at_goal:.1}°; a half turn has no \
                             Rodrigues vector. Use `reference = \"midpoint\"` (the default), which measures them \
                             from between the start and the goal"
                        ),
                    )
                }
                (Some(r0), true) => err(
                    path,
                    format!(
                        "{e}. The goal is {:.1}° from the frame's rotation at the start: two half turns lead there, \
                         so the gesture has no shortest way; tilt the goal by a few degrees, or start elsewhere",
                        r0.rotation_to(&rotation).angle().to_degrees()
                    ),
                ),
                (None, _) => err(path, e),
            }
        };
        // The world-referenced field cannot start (or end) a half turn from the world: say so
        // here, naming which rotation it is, rather than when the run begins.
        if let (Some(r0), false) = (&start, midpoint) {
            let half = |r: &nalgebra::Rotation3<f64>| pmp_chain::rotation::rodrigues_from_rotation(r).is_err();
            if half(r0) || half(&rotation) {
                let which = if half(r0) { "the frame's rotation at the start" } else { "the goal" };
                return Err(err(
                    &format!("{path}.reference"),
                    format!(
                        "with `reference = \"world\"` the rotations are measured from the world frame, and {which} is \
                         a half turn from it (start {:.1}°, goal {:.1}° from the world): its Rodrigues vector \
                         tan(θ/2)·u diverges. Use `reference = \"midpoint\"` (the default), which measures them \
                         from between the start and the goal",
                        r0.angle().to_degrees(),
                        rotation.angle().to_degrees()
                    ),
                ));
            }
        }
        if let (Some(r0), true) = (&start, midpoint) {
            let turn = r0.rotation_to(&rotation);
            let apart = turn.angle().to_degrees();
            if apart > NEAR_HALF_TURN_DEG && apart < 180.0 - 1e-4 {
                // The turn's axis in world coordinates (rotation_to is R_goal · R_startᵀ).
                let axis = turn.axis().map_or(nalgebra::Vector3::z(), |a| a.into_inner());
                self.warnings.push(Warning::new(
                    "near_half_turn",
                    path,
                    format!(
                        "the goal is {apart:.1}° from the frame's rotation at the start: near a half turn the \
                         other way round is nearly as short, and a degree of tilt in the goal picks between them. \
                         The gesture turns the frame {apart:.1}° about the world axis [{:.3}, {:.3}, {:.3}]; \
                         check that this is the way you mean",
                        axis.x, axis.y, axis.z
                    ),
                ));
            }
        }
        let field = match on.clone() {
            TaskModel::Kinematics(f) => {
                let field = if midpoint {
                    PoseField::reach_about_midpoint(f, &rotation, gate, k3, k4)
                } else {
                    PoseField::reach(f, &rotation, gate, k3, k4)
                };
                let field = field.map_err(explain)?.named(&name);
                self.scene.add_field(id, gate, field).map_err(|e| err(path, e))?
            }
            TaskModel::Learned(n) => {
                let field = if midpoint {
                    LearnedPoseField::reach_about_midpoint(n, &rotation, gate, k3, k4)
                } else {
                    LearnedPoseField::reach(n, &rotation, gate, k3, k4)
                };
                let field = field.map_err(|e| err(&format!("{path}.network"), e))?.named(&name);
                self.scene.add_field(id, gate, field).map_err(|e| err(path, e))?
            }
        };
        gate_by(&mut self.scene, field, t.gating, path)?;
        self.notes.push(TaskNote {
            body: body.name.clone(),
            field: name.clone(),
            key: path.to_owned(),
            gate: gate.0,
            reach: None,
        });
        self.goal_tasks.push(GoalTask { body: bi, name: name.clone(), pose: true, field, on });
        self.via.push((body.name.clone(), name, Vec::new()));
        Ok(())
    }

    /// The range-of-motion barrier (Eq. 10).
    fn range_of_motion(&mut self, t: &RangeOfMotionTask, path: &str) -> Result<(), ScenarioError> {
        let (bi, gate) = self.bind(&t.body, &t.gate, path)?;
        fixed_name(&t.name, path)?;
        let k = within(&format!("{path}.k"), t.k.unwrap_or(1.0), GAIN)?;
        let gamma = within(&format!("{path}.gamma"), t.gamma.unwrap_or(50.0), GAIN)?;
        let field = RangeOfMotion::new(k, gamma).map_err(|e| err(path, e))?;
        let field = if t.hard.unwrap_or(true) { field } else { field.soft() };
        self.barriers.push(BarrierNote {
            body: self.bodies[bi].name.clone(),
            task: TaskKindSpec::RangeOfMotion.name().to_owned(),
            key: path.to_owned(),
            kind: "range_of_motion",
            reach: 3.0 / gamma,
            shared: t.gating == Some(GatingSpec::Shared),
            balance: None,
        });
        let id = self.scene.add_field(BodyId(bi), gate, field).map_err(|e| err(path, e))?;
        gate_by(&mut self.scene, id, t.gating, path)?;
        self.via.push((self.bodies[bi].name.clone(), TaskKindSpec::RangeOfMotion.name().to_owned(), Vec::new()));
        Ok(())
    }

    /// A pull toward a rest posture.
    fn posture(&mut self, t: &PostureTask, path: &str) -> Result<(), ScenarioError> {
        let (bi, gate) = self.bind(&t.body, &t.gate, path)?;
        fixed_name(&t.name, path)?;
        let body = &self.bodies[bi];
        let k = within(&format!("{path}.k"), t.k.unwrap_or(1.0), GAIN)?;
        let rest = match &t.rest_deg {
            Some(r) => super::goals::posture(body, r, &format!("{path}.rest_deg"))?,
            None => body.q0.clone(),
        };
        self.warnings.extend(posture_outside_limits(body, t.rest_deg.as_deref(), &format!("{path}.rest_deg")));
        let field = PostureField::new(rest, k).map_err(|e| err(path, e))?;
        let id = self.scene.add_field(BodyId(bi), gate, field).map_err(|e| err(path, e))?;
        gate_by(&mut self.scene, id, t.gating, path)?;
        self.via.push((body.name.clone(), TaskKindSpec::Posture.name().to_owned(), Vec::new()));
        Ok(())
    }

    /// The body's shapes kept off the obstacles.
    fn obstacles(&mut self, t: &ObstaclesTask, path: &str) -> Result<(), ScenarioError> {
        let (bi, gate) = self.bind(&t.body, &t.gate, path)?;
        let name = t.name.clone().unwrap_or_else(|| TaskKindSpec::Obstacles.name().to_owned());
        let body = &self.bodies[bi];
        let barrier = barrier(t.influence, t.k, path)?;
        let collision = shapes_of(body, path)?;
        if self.world.obstacles().is_empty() {
            self.warnings.push(Warning::new(
                "no_obstacles",
                path,
                "an `obstacles` task, but the scenario has no `[[obstacles]]`: the field has nothing to keep the \
                 body off (add obstacles, or remove the task)",
            ));
        }
        self.barriers.push(BarrierNote {
            body: body.name.clone(),
            task: name.clone(),
            key: path.to_owned(),
            kind: "obstacle",
            reach: barrier.influence(),
            shared: t.gating == Some(GatingSpec::Shared),
            balance: None,
        });
        let field = match t.geometry {
            GeometrySpec::Shapes => ObstacleField::new(collision, self.world.clone(), barrier),
            GeometrySpec::Capsules => ObstacleField::capsules(collision, self.world.clone(), barrier),
        };
        let field = match &t.links {
            Some(links) => {
                let links: Vec<&str> = links.iter().map(String::as_str).collect();
                field.only_links(&links).map_err(|e| err(&format!("{path}.links"), e))?
            }
            None => field,
        };
        let id = self.scene.add_field(BodyId(bi), gate, field.named(&name)).map_err(|e| err(path, e))?;
        gate_by(&mut self.scene, id, t.gating, path)?;
        self.via.push((self.bodies[bi].name.clone(), name, Vec::new()));
        Ok(())
    }

    /// The body's links kept apart, but for the `allow`ed pairs.
    fn self_collision(&mut self, t: &SelfCollisionTask, path: &str) -> Result<(), ScenarioError> {
        let (bi, gate) = self.bind(&t.body, &t.gate, path)?;
        let name = t.name.clone().unwrap_or_else(|| TaskKindSpec::SelfCollision.name().to_owned());
        let body = &self.bodies[bi];
        let barrier = barrier(t.influence, t.k, path)?;
        let collision = shapes_of(body, path)?;
        self.barriers.push(BarrierNote {
            body: body.name.clone(),
            task: name.clone(),
            key: path.to_owned(),
            kind: "self",
            reach: barrier.influence(),
            shared: t.gating == Some(GatingSpec::Shared),
            balance: None,
        });
        let make = match t.geometry {
            GeometrySpec::Shapes => SelfCollisionField::new,
            GeometrySpec::Capsules => SelfCollisionField::capsules,
        };
        let pairs: Vec<(&str, &str)> = t.allow.iter().flatten().map(|[a, b]| (a.as_str(), b.as_str())).collect();
        let field = make(collision, &body.model, &body.q0, barrier)
            .and_then(|f| f.allow(&pairs))
            .map_err(|e| err(&format!("{path}.allow"), e))?;
        self.allowed[bi].extend(pairs.iter().map(|(a, b)| ((*a).to_owned(), (*b).to_owned())));
        let id = self.scene.add_field(BodyId(bi), gate, field.named(&name)).map_err(|e| err(path, e))?;
        gate_by(&mut self.scene, id, t.gating, path)?;
        self.via.push((self.bodies[bi].name.clone(), name, Vec::new()));
        Ok(())
    }

    /// Two bodies kept apart: a coupling, with no record field of its own.
    fn body_collision(&mut self, t: &BodyCollisionTask, path: &str) -> Result<(), ScenarioError> {
        let gate = self.gates.single(&t.gate, &format!("{path}.gate"))?;
        let key = format!("{path}.bodies");
        let [a, b] = t.bodies.as_slice() else {
            return Err(err(&key, format!("{} names: give two bodies", t.bodies.len())));
        };
        let (a, b) = (body_index(&self.bodies, a, &key)?, body_index(&self.bodies, b, &key)?);
        if a == b {
            return Err(err(&key, "the two bodies must differ (keep a body's own links apart with self_collision)"));
        }
        let barrier = barrier(t.influence, t.k, path)?;
        let (ca, cb) = (shapes_of(&self.bodies[a], path)?, shapes_of(&self.bodies[b], path)?);
        let task = t.name.clone().unwrap_or_else(|| TaskKindSpec::BodyCollision.name().to_owned());
        for body in [a, b] {
            self.barriers.push(BarrierNote {
                body: self.bodies[body].name.clone(),
                task: task.clone(),
                key: path.to_owned(),
                kind: "body",
                reach: barrier.influence(),
                shared: t.gating == Some(GatingSpec::Shared),
                balance: None,
            });
        }
        let field = match t.geometry {
            GeometrySpec::Shapes => BodyCollisionField::new(ca, cb, barrier),
            GeometrySpec::Capsules => BodyCollisionField::capsules(ca, cb, barrier),
        };
        let field = field.named(t.name.as_deref().unwrap_or(TaskKindSpec::BodyCollision.name()));
        let pairs: Vec<(&str, &str)> = t.allow.iter().flatten().map(|[a, b]| (a.as_str(), b.as_str())).collect();
        let field = field.allow(&pairs).map_err(|e| err(&format!("{path}.allow"), e))?;
        let allowed = pairs.iter().map(|(x, y)| ((*x).to_owned(), (*y).to_owned())).collect();
        self.allowed_between.push(BetweenBodies { key: path.to_owned(), a, b, allowed });
        let index = self.scene.add_coupling(BodyId(a), BodyId(b), gate, field).map_err(|e| err(path, e))?;
        if let Some(g) = t.gating {
            self.scene.set_coupling_gating(index, g.into()).map_err(|e| err(&format!("{path}.gating"), e))?;
        }
        Ok(())
    }
}

/// A warning when `frame` lies past the body's tips: joints between them are frozen.
fn frame_past_tip(b: &BuiltBody, frame: pmp_chain::FrameId, key: &str) -> Option<Warning> {
    let name = b.model.frame_name(frame);
    let (_, frozen) = b.frozen.iter().find(|(link, _)| link == name)?;
    let joints = frozen.iter().map(|j| format!("`{j}`")).collect::<Vec<_>>().join(", ");
    Some(Warning::new(
        "frame_past_tip",
        key,
        format!(
            "`{name}` lies past the chain's tip{} {}: the URDF's joint{} {joints} between them {} frozen \
             (the chain moves {} joints); to move {}, set the body's `tip = \"{name}\"`",
            if b.tips.len() == 1 { "" } else { "s" },
            b.tips.iter().map(|t| format!("`{t}`")).collect::<Vec<_>>().join(", "),
            if frozen.len() == 1 { "" } else { "s" },
            if frozen.len() == 1 { "is" } else { "are" },
            b.model.dof(),
            if frozen.len() == 1 { "it" } else { "them" },
        ),
    ))
}

/// A warning when a posture key (deg, already checked) puts joints outside their ranges.
fn posture_outside_limits(body: &BuiltBody, q_deg: Option<&[f64]>, key: &str) -> Option<Warning> {
    let q: Vec<f64> = q_deg?.iter().map(|d| d.to_radians()).collect();
    let then = "a posture the joints' ranges do not allow";
    super::bodies::outside_limits(&body.model, &q, key, then)
}

/// A pose goal closer than this to a half turn from the start (deg) is warned about.
const NEAR_HALF_TURN_DEG: f64 = 170.0;

/// A task's `gating`, if given, over its field's own.
pub(super) fn gate_by(
    scene: &mut Scene,
    field: FieldId,
    gating: Option<GatingSpec>,
    path: &str,
) -> Result<(), ScenarioError> {
    match gating {
        Some(g) => scene.set_gating(field, g.into()).map_err(|e| err(&format!("{path}.gating"), e)),
        None => Ok(()),
    }
}

/// Refuses a `name` of the fields whose names are fixed (range_of_motion, posture).
fn fixed_name(name: &Option<String>, path: &str) -> Result<(), ScenarioError> {
    match name {
        Some(_) => Err(err(&format!("{path}.name"), "range_of_motion and posture fields have fixed names")),
        None => Ok(()),
    }
}

/// A collision task's barrier: `influence` d₀ (m, default 0.1) and gain `k` (default 1).
fn barrier(influence: Option<f64>, k: Option<f64>, path: &str) -> Result<Barrier, ScenarioError> {
    let influence = within(&format!("{path}.influence"), influence.unwrap_or(0.1), SIZE)?;
    let k = within(&format!("{path}.k"), k.unwrap_or(1.0), GAIN)?;
    Barrier::new(influence, k).map_err(|e| err(path, e))
}
