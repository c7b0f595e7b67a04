//! Building a checked scene from a [`Scenario`]: run options, gates, bodies, obstacles, tasks
//! (one function per kind, `tasks.rs`), fields given in code, clearance checks and events.
//!
//! Each part checks the meaning of its keys (known frames and gates, finite numbers, positive
//! durations, posture sizes) and names the offending key as a path such as `tasks[1].frame`.

use std::path::Path;
use std::sync::Arc;

use pmp_chain::Model;
use pmp_collide::World;
use pmp_synergy::{BodyId, Integrator, RunOptions, Scene, Simulation, Timing};

use crate::check::{
    DURATION, MAX_EULER_STEPS, MAX_SAMPLES, POSE_TOLERANCE, POSITION_TOLERANCE, RECORD_INTERVAL, STEP, TOLERANCE, err,
    within,
};
use crate::clearance::{Watch, WatchedBody};
use crate::format::{IntegratorSpec, Scenario, TaskKindSpec, TimingSpec};
use crate::{Holding, ScenarioError, Warning};

mod bodies;
mod events;
mod gates;
mod goals;
mod network;
mod standing;
mod tasks;
mod tools;
mod world;

pub use world::build_world;

/// Pairs of link names allowed to touch.
pub(super) type LinkPairs = Vec<(String, String)>;

/// A body–body task as the clearance checks and the hand-overs see it.
pub(super) struct BetweenBodies {
    /// Its key, `tasks[i]`.
    pub key: String,
    pub a: usize,
    pub b: usize,
    /// The link pairs (of `a`, of `b`) it allows to touch.
    pub allowed: LinkPairs,
}

/// What a scenario says about its gesture besides the scene: for the report, the record and
/// the pictures. [`Built`] and [`ScenarioRun`](crate::ScenarioRun) hold it.
pub struct Annotations {
    /// The scenario's `description`.
    pub description: String,
    /// Gate names, in scene order (stroke sequences as `name[i]`).
    pub gate_names: Vec<String>,
    /// Via points of each record field (empty for single-goal tasks), in record field order:
    /// (body, field, points).
    pub via: Vec<(String, String, Vec<nalgebra::Vector3<f64>>)>,
    /// The scenario's obstacles (possibly none).
    pub world: Arc<World>,
    /// When the scenario's events change a goal (s), for the plots.
    pub event_times: Vec<f64>,
    /// What the scenario probably did not mean, and URDF defects read past ([`Warning`]).
    pub warnings: Vec<Warning>,
    /// The position and pose tasks, for the explanations of an unmet goal.
    pub tasks: Vec<TaskNote>,
    /// The constraints that can hold a goal back: barriers (with their influence) and range of
    /// motion.
    pub barriers: Vec<BarrierNote>,
    /// The scenario's `duration` (s), if it gives one.
    pub duration: Option<f64>,
    /// The tools taken up or let go of in mid-gesture, and when (as built).
    pub holdings: Vec<Holding>,
}

/// A position or pose task as the explanations of an unmet goal see it.
#[derive(Debug, Clone)]
pub struct TaskNote {
    /// The body's name.
    pub body: String,
    /// The task's (field's) name.
    pub field: String,
    /// Its key, `tasks[i]`.
    pub key: String,
    /// The index of its gate in the scene.
    pub gate: usize,
    /// How far its frame can reach (a position task on the kinematics).
    pub reach: Option<ReachNote>,
}

/// How far a frame can ever be from the first joint of its chain ([`Model::reach_bound`]).
#[derive(Debug, Clone)]
pub struct ReachNote {
    /// The first moving joint on the frame's path from the base.
    pub joint: String,
    /// Its origin (world, m), fixed by the base.
    pub origin: nalgebra::Vector3<f64>,
    /// No posture puts the frame farther from `origin` than this (m).
    pub radius: f64,
}

impl ReachNote {
    /// The reach of `frame` of `model`, from the origin of its first joint at posture `q`.
    pub(crate) fn of(model: &Model, q: &[f64], frame: pmp_chain::FrameId) -> Option<Self> {
        let (first, radius) = model.reach_bound(frame)?;
        let mut data = pmp_chain::Data::new(model);
        data.update(model, q).ok()?;
        Some(Self { joint: model.joint_name(first).to_owned(), origin: data.joint_origin_axis(first).0.coords, radius })
    }

    /// The distance of `point` from the first joint (m).
    pub fn distance(&self, point: &nalgebra::Vector3<f64>) -> f64 {
        (point - self.origin).norm()
    }

    /// Why `goal` cannot be reached, when it is beyond the radius: a sentence, with a hint at
    /// millimetres when the goal read in metres ÷ 1000 would be within reach.
    pub fn why_beyond(&self, goal: &nalgebra::Vector3<f64>) -> Option<String> {
        let d = self.distance(goal);
        if d <= self.radius {
            return None;
        }
        // A goal typed in millimetres is hundreds of reaches away, and within reach ÷ 1000.
        let mm = goal / 1000.0;
        let hint = if d > 50.0 * self.radius && self.distance(&mm) <= self.radius {
            format!(
                " (given in mm? scenario lengths are in metres: [{:.4}, {:.4}, {:.4}] is within reach)",
                mm.x, mm.y, mm.z
            )
        } else {
            String::new()
        };
        Some(format!(
            "the goal is {d:.3} m from joint `{}` at [{:.3}, {:.3}, {:.3}], beyond the {:.3} m the chain can ever \
             reach from it{hint}",
            self.joint, self.origin.x, self.origin.y, self.origin.z, self.radius
        ))
    }

    /// A `goal_beyond_reach` warning of `key` when `goal` is out of reach.
    pub(crate) fn beyond(&self, goal: &nalgebra::Vector3<f64>, key: &str) -> Option<Warning> {
        let why = self.why_beyond(goal)?;
        Some(Warning::new("goal_beyond_reach", key, format!("{why}: the gesture will end short of it")))
    }
}

/// A constraint that can hold a body's goals back.
#[derive(Debug, Clone)]
pub struct BarrierNote {
    /// The body it acts on.
    pub body: String,
    /// The task's name.
    pub task: String,
    /// Its key, `tasks[i]`.
    pub key: String,
    /// `obstacle`, `self`, `body` (the clearance kinds), `range_of_motion` or `balance`.
    pub kind: &'static str,
    /// Where it starts to act: a barrier's influence d₀ (m); for the range of motion, the zone
    /// near each limit where it holds goals back, as a fraction of the joint's range (3/γ).
    pub reach: f64,
    /// Gated `shared` (Γ, like a goal) rather than paced: its push then grows to the deadline.
    pub shared: bool,
    /// A balance task's field, to measure the centre of mass's clearance at the end.
    pub balance: Option<pmp_field::BalanceField>,
}

/// A ready scenario: the simulation and how to run it.
pub struct Built {
    /// The scene, ready to run.
    pub simulation: Simulation,
    /// How to run it (duration, record interval, tolerances).
    pub options: RunOptions,
    /// The clearance checks, when the scenario has obstacles or collision tasks (or `measure_clearance`).
    pub watch: Option<Watch>,
    /// Gate names, via points, obstacles, event times, warnings, description.
    pub annotations: Annotations,
}

/// A field added to a scenario's scene by [`Scenario::build_with`]: bound to the body and the
/// gate of these names, made from the body's model (to look its frames up) when the scene is
/// built. `make`'s error becomes the message of the key `fields[i]`.
pub struct ExtraField {
    /// The body's name.
    pub body: String,
    /// The gate's name (a single gate, not a stroke sequence).
    pub gate: String,
    /// Makes the field from the body's model.
    pub make: MakeField,
}

/// How an [`ExtraField`] is made: from the body's model, or why not.
pub type MakeField = Box<dyn FnOnce(&Model) -> Result<Box<dyn pmp_field::Field>, String>>;

impl Scenario {
    /// Checks the scenario and builds its simulation. `dir` is the scenario file's folder
    /// (URDF paths are relative to it).
    pub fn build(&self, dir: &Path) -> Result<Built, ScenarioError> {
        self.build_with(dir, Vec::new())
    }

    /// [`build`](Self::build), with fields the format cannot name (a Python callable, a
    /// user's own [`Field`](pmp_field::Field) type) bound to the scenario's bodies and gates by
    /// name, after its tasks. Their errors are keyed `fields[i]`.
    pub fn build_with(&self, dir: &Path, extra: Vec<ExtraField>) -> Result<Built, ScenarioError> {
        let mut built = self.build_checked(dir, extra).map_err(|e| e.at_line(self.source.as_deref()))?;
        if let Some(text) = self.source.as_deref() {
            for w in &mut built.annotations.warnings {
                w.line = crate::lines::line_of(text, &w.key);
            }
        }
        Ok(built)
    }

    fn build_checked(&self, dir: &Path, extra: Vec<ExtraField>) -> Result<Built, ScenarioError> {
        let (integrator, options) = self.run_options()?;
        let mut scene = Scene::new();
        let gates = gates::Gates::add(&self.gates, &mut scene)?;
        budget(&integrator, &options, gates.last_end)?;
        let mut warnings = Vec::new();
        let mut bodies = bodies::add_bodies(&self.bodies, &self.tools, dir, &mut scene, &mut warnings)?;
        let world = Arc::new(build_world(&self.obstacles, dir)?);
        let collides = self.tasks.iter().any(|t| {
            matches!(t.kind(), TaskKindSpec::Obstacles | TaskKindSpec::SelfCollision | TaskKindSpec::BodyCollision)
        });
        let needs_collision = self.measure_clearance || !self.obstacles.is_empty() || collides;
        if needs_collision {
            bodies::load_collisions(&mut bodies)?;
        }
        let mut s = tasks::TaskScene {
            scene,
            gates,
            allowed: vec![Vec::new(); bodies.len()],
            allowed_between: Vec::new(),
            bodies,
            world,
            networks: network::Networks::new(dir),
            via: Vec::new(),
            goal_tasks: Vec::new(),
            notes: Vec::new(),
            barriers: Vec::new(),
            warnings: Vec::new(),
        };
        for (i, t) in self.tasks.iter().enumerate() {
            s.add(t, &format!("tasks[{i}]"))?;
        }
        for (i, x) in extra.into_iter().enumerate() {
            let path = format!("fields[{i}]");
            let bi = bodies::body_index(&s.bodies, &x.body, &format!("{path}.body"))?;
            let gate = s.gates.single(&x.gate, &format!("{path}.gate"))?;
            let field = (x.make)(&s.bodies[bi].model).map_err(|e| err(&path, e))?;
            let name = field.name().to_owned();
            s.scene.add_field(BodyId(bi), gate, field).map_err(|e| err(&path, e))?;
            s.via.push((s.bodies[bi].name.clone(), name, Vec::new()));
        }
        let mut watch = if needs_collision { Some(self.watch(&s)?) } else { None };
        // Record fields are ordered by body, then by binding order: reorder `via` to match.
        let bodies = &s.bodies;
        s.via.sort_by_key(|(b, _, _)| bodies.iter().position(|x| &x.name == b));
        let mut simulation = Simulation::new(s.scene, integrator)?;
        let event_times = events::schedule(&self.events, &s.goal_tasks, &s.bodies, &mut simulation)?;
        let names: Vec<&str> = s.bodies.iter().map(|b| b.name.as_str()).collect();
        let models: Vec<&Model> = s.bodies.iter().map(|b| &b.model).collect();
        let holdings = tools::schedule(&self.tools, &names, &models, &mut simulation)?;
        warnings.extend(tools::blocked_grips(&holdings, &s.allowed_between, &names));
        if let Some(w) = &mut watch {
            w.hold_at(&holdings, simulation.time());
        }
        // A body with an obstacles task must not start inside an obstacle (Watch::overlap).
        let avoiding =
            |name: &str| self.tasks.iter().any(|t| t.kind() == TaskKindSpec::Obstacles && t.body() == Some(name));
        let q0: Vec<Option<&[f64]>> = s.bodies.iter().map(|b| avoiding(&b.name).then_some(b.q0.as_slice())).collect();
        if let Some((body, link, obstacle, depth)) = watch.as_ref().and_then(|w| w.overlap(0.0, &q0)) {
            let i = self.obstacles.iter().position(|o| o.name == obstacle).unwrap_or(0);
            let message = format!(
                "overlaps link `{link}` of body `{body}` by {depth:.3} m at the start: a barrier cannot push a link \
                 out of an obstacle it starts inside; move the obstacle or the start posture"
            );
            return Err(err(&format!("obstacles[{i}]"), message));
        }
        warnings.append(&mut s.warnings);
        if let (Some(until), Some(end)) = (options.until, s.gates.last_end)
            && until < end
        {
            warnings.push(Warning::new(
                "duration_before_deadline",
                "duration",
                format!(
                    "the run stops at {until} s, before the last gate deadline at {end} s: its goals cannot be \
                     met; remove `duration` (the default runs to the last deadline) or make it ≥ {end}"
                ),
            ));
        }
        let annotations = Annotations {
            description: self.description.clone(),
            gate_names: s.gates.names,
            via: s.via,
            world: s.world,
            event_times,
            warnings,
            tasks: s.notes,
            barriers: s.barriers,
            duration: options.until,
            holdings,
        };
        Ok(Built { simulation, options, watch, annotations })
    }

    /// The integrator and the run options (`[integrator]`, `duration`, `record_interval`,
    /// `[tolerances]`).
    fn run_options(&self) -> Result<(Integrator, RunOptions), ScenarioError> {
        let integrator = match self.integrator {
            IntegratorSpec::Adaptive { tolerance: None } => Integrator::default(),
            IntegratorSpec::Adaptive { tolerance: Some(t) } => {
                Integrator::Adaptive { tolerance: within("integrator.tolerance", t, TOLERANCE)? }
            }
            IntegratorSpec::Euler { dt } => Integrator::Euler { dt: within("integrator.dt", dt, STEP)? },
        };
        let defaults = RunOptions::default();
        let options = RunOptions {
            until: self.duration.map(|d| within("duration", d, DURATION)).transpose()?,
            record_interval: Some(
                self.record_interval
                    .map(|r| within("record_interval", r, RECORD_INTERVAL))
                    .transpose()?
                    .unwrap_or(0.005),
            ),
            record: true,
            position_tolerance: match self.tolerances.position {
                Some(t) => within("tolerances.position", t, POSITION_TOLERANCE)?,
                None => defaults.position_tolerance,
            },
            orientation_tolerance: match self.tolerances.pose_deg {
                Some(t) => within("tolerances.pose_deg", t, POSE_TOLERANCE)?.to_radians(),
                None => defaults.orientation_tolerance,
            },
            stop_when_reached: false,
            max_evaluations: None,
            timing: match self.timing {
                TimingSpec::WithinLimits => Timing::WithinLimits,
                TimingSpec::Earliest => Timing::Earliest,
                TimingSpec::AsBuilt => Timing::AsBuilt,
            },
            speed_ceiling: true,
        };
        if self.bodies.is_empty() {
            return Err(err("bodies", "a scenario needs at least one [[bodies]] entry"));
        }
        Ok((integrator, options))
    }

    /// The clearance checks: every body against the obstacles, a body against itself when it
    /// has a self-collision task, the bodies pairwise when there is a body–body task (both
    /// always with `measure_clearance`).
    fn watch(&self, s: &tasks::TaskScene) -> Result<Watch, ScenarioError> {
        let has = |kind: TaskKindSpec, body: Option<&str>| {
            self.tasks.iter().any(|t| t.kind() == kind && (body.is_none() || t.body() == body))
        };
        let watched: Vec<WatchedBody> = s
            .bodies
            .iter()
            .zip(&s.allowed)
            .map(|(b, allowed)| WatchedBody {
                name: &b.name,
                model: &b.model,
                collision: b.collision.as_ref().filter(|c| c.shape_count() > 0),
                q0: &b.q0,
                allowed,
                own: self.measure_clearance || has(TaskKindSpec::SelfCollision, Some(&b.name)),
            })
            .collect();
        let pairs = self.measure_clearance || has(TaskKindSpec::BodyCollision, None);
        let mut watch = Watch::new(&watched, s.world.clone(), pairs)?;
        for between in &s.allowed_between {
            let allowed: Vec<(&str, &str)> = between.allowed.iter().map(|(x, y)| (x.as_str(), y.as_str())).collect();
            watch.allow_between(between.a, between.b, &allowed)?;
        }
        Ok(watch)
    }
}

/// The run's size: its record at most [`MAX_SAMPLES`] samples (it must fit in memory), Euler's
/// steps at most [`MAX_EULER_STEPS`], over the run's span (`duration`, else the last gate
/// deadline; rate limits may stretch it, up to the fit's own bound).
fn budget(integrator: &Integrator, options: &RunOptions, last_end: Option<f64>) -> Result<(), ScenarioError> {
    let Some(span) = options.until.or(last_end) else { return Ok(()) };
    if let Some(r) = options.record_interval
        && span / r > MAX_SAMPLES
    {
        return Err(err(
            "record_interval",
            format!("a record every {r} s over {span} s is {:.3e} samples, more than {MAX_SAMPLES:e}", span / r),
        ));
    }
    if let Integrator::Euler { dt } = *integrator
        && span / dt > MAX_EULER_STEPS
    {
        return Err(err(
            "integrator.dt",
            format!("{:.3e} steps over {span} s, more than {MAX_EULER_STEPS:e}", span / dt),
        ));
    }
    Ok(())
}
