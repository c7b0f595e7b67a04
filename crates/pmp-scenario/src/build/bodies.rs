//! `[[bodies]]` loaded (a built-in model or a URDF chain), placed and added to the scene.

use std::path::Path;

use pmp_chain::{Model, Pose};
use pmp_collide::CollisionModel;
use pmp_synergy::{Compliance, LimitKind, RateLimits, Scene};
use pmp_urdf::{JointType, Robot, RobotSource, Selection, UrdfError};

use crate::check::{GAIN, POSITION, RATE_LIMIT, degrees, err, vec3, within};
use crate::format::{BodySpec, LimitsSpec, PerJoint, ToolSpec};
use crate::{ScenarioError, Warning};

/// A body of the scene, as the tasks need it.
pub(super) struct BuiltBody {
    pub name: String,
    pub model: Model,
    pub q0: Vec<f64>,
    /// Whether the body's base is placed away from the world's origin (`translation`).
    pub placed: bool,
    /// The URDF selection the model was cut from (`None` for a built-in model).
    pub robot: Option<Robot>,
    /// Its collision shapes, loaded when the scenario has obstacles or collision tasks.
    pub collision: Option<CollisionModel>,
    /// Its tools' shapes (`[[tools]]`), added to `collision` when it is loaded.
    pub tool_shapes: Vec<pmp_urdf::Collision>,
    /// The selection's tips (URDF bodies), for messages.
    pub tips: Vec<String>,
    /// Per link below the base, the URDF's moving joints above it that the selection froze
    /// (the link lies past the chain's tips): a task on such a frame moves fewer joints than
    /// the URDF has for it.
    pub frozen: Vec<(String, Vec<String>)>,
}

/// Checks and loads `specs` (URDF paths relative to `dir`) and adds them to `scene`; the
/// URDFs' load warnings are appended to `warnings`.
pub(super) fn add_bodies(
    specs: &[BodySpec],
    tools: &[ToolSpec],
    dir: &Path,
    scene: &mut Scene,
    warnings: &mut Vec<Warning>,
) -> Result<Vec<BuiltBody>, ScenarioError> {
    super::tools::check_bodies(tools, &specs.iter().map(|b| b.name.as_str()).collect::<Vec<_>>())?;
    let mut bodies: Vec<BuiltBody> = Vec::new();
    for (i, b) in specs.iter().enumerate() {
        let path = format!("bodies[{i}]");
        if bodies.iter().any(|x| x.name == b.name) {
            return Err(err(&format!("{path}.name"), format!("duplicate body name `{}`", b.name)));
        }
        let Loaded { model, robot, tips, frozen } = load_body(b, dir, &path, warnings)?;
        let model = match b.translation {
            Some(t) => {
                let t = vec3(&format!("{path}.translation"), t, POSITION)?;
                model.placed_at(&Pose::translation(t.x, t.y, t.z))
            }
            None => model,
        };
        let (model, tool_shapes) = super::tools::attach(model, &b.name, tools, dir)?;
        let q0 = match &b.q0_deg {
            Some(q) => degrees(&format!("{path}.q0_deg"), q)?,
            None => model.mid_configuration(),
        };
        if q0.len() != model.dof() {
            let names: Vec<&str> = model.variables().iter().map(|v| v.name.as_str()).collect();
            return Err(err(
                &format!("{path}.q0_deg"),
                format!(
                    "{} values for the {} degrees of freedom of `{}` ({})",
                    q0.len(),
                    model.dof(),
                    b.name,
                    names.join(", ")
                ),
            ));
        }
        let then = "the gesture starts there, and the report will say `within_limits: false`";
        if let Some(w) = outside_limits(&model, &q0, &format!("{path}.q0_deg"), then) {
            warnings.push(w);
        }
        let id = scene.add_body(&b.name, model.clone(), q0.clone()).map_err(|e| err(&path, e))?;
        if let Some(c) = &b.compliance {
            if c.len() != model.dof() {
                return Err(err(
                    &format!("{path}.compliance"),
                    format!("{} entries for the {} degrees of freedom", c.len(), model.dof()),
                ));
            }
            for (k, x) in c.iter().enumerate() {
                within(&format!("{path}.compliance[{k}]"), *x, GAIN)?;
            }
            scene.set_compliance(id, Compliance::Diagonal(c.clone())).map_err(|e| err(&path, e))?;
        }
        let limits = rate_limits(&b.limits, &model, &format!("{path}.limits"))?;
        scene.set_limits(id, limits).map_err(|e| err(&format!("{path}.limits"), e))?;
        let placed = b.translation.is_some_and(|v| v != [0.0; 3]);
        bodies.push(BuiltBody {
            name: b.name.clone(),
            model,
            q0,
            placed,
            robot,
            collision: None,
            tool_shapes,
            tips,
            frozen,
        });
    }
    Ok(bodies)
}

/// A body's `[bodies.limits]` over the model's own (the URDF's velocity and effort, unless
/// `urdf = false`).
fn rate_limits(spec: &LimitsSpec, model: &Model, path: &str) -> Result<RateLimits, ScenarioError> {
    let mut limits = if spec.urdf { RateLimits::of_model(model) } else { RateLimits::default() };
    let dof = model.dof();
    let keys = [
        (LimitKind::Velocity, &spec.velocity),
        (LimitKind::Acceleration, &spec.acceleration),
        (LimitKind::Jerk, &spec.jerk),
        (LimitKind::Effort, &spec.effort),
    ];
    for (kind, value) in keys {
        let Some(value) = value else { continue };
        let key = format!("{path}.{}", kind.name());
        let values = match value {
            PerJoint::All(x) => vec![*x; dof],
            PerJoint::Each(v) if v.len() == dof => v.clone(),
            PerJoint::Each(v) => {
                return Err(err(&key, format!("{} values for the {dof} joints (or one for all)", v.len())));
            }
        };
        for (j, x) in values.iter().enumerate() {
            within(&format!("{key}[{j}]"), *x, RATE_LIMIT)?;
        }
        let slot = match kind {
            LimitKind::Velocity => &mut limits.velocity,
            LimitKind::Acceleration => &mut limits.acceleration,
            LimitKind::Jerk => &mut limits.jerk,
            LimitKind::Effort => &mut limits.effort,
            LimitKind::Balance => continue,
        };
        *slot = Some(values);
    }
    Ok(limits)
}

/// Loads every URDF body's collision shapes.
pub(super) fn load_collisions(bodies: &mut [BuiltBody]) -> Result<(), ScenarioError> {
    for (i, b) in bodies.iter_mut().enumerate() {
        if let Some(robot) = &b.robot {
            let mut collision = CollisionModel::from_robot(robot).map_err(|e| err(&format!("bodies[{i}].robot"), e))?;
            for shape in &b.tool_shapes {
                collision = collision.with_frame_shape(shape).map_err(|e| err("tools", e))?;
            }
            b.collision = Some(collision);
        } else if !b.tool_shapes.is_empty() {
            return Err(err(
                "tools",
                format!(
                    "body `{}` is a built-in model without a collision model: its tools' shapes need a URDF",
                    b.name
                ),
            ));
        }
    }
    Ok(())
}

/// A body's model as loaded: the chain, the URDF selection it was cut from (`None` for a
/// built-in model), the tips and the frozen joints above each link (see [`BuiltBody`]).
struct Loaded {
    model: Model,
    robot: Option<Robot>,
    tips: Vec<String>,
    frozen: Vec<(String, Vec<String>)>,
}

/// The model of a body's `robot`: a built-in model whole, or the URDF's chain from `base` to
/// `tip` (or `tips`), with the URDF it was cut from.
fn load_body(b: &BodySpec, dir: &Path, path: &str, warnings: &mut Vec<Warning>) -> Result<Loaded, ScenarioError> {
    let key = format!("{path}.robot");
    let source = RobotSource::parse_in(&b.robot, dir).map_err(|e| match e {
        UrdfError::Io { .. } => err(&key, format!("{e}{}", missing_robot_hint(&b.robot, dir))),
        e => err(&key, e),
    })?;
    match source {
        RobotSource::Builtin(model) => {
            let keys = [("base", b.base.is_some()), ("tip", b.tip.is_some()), ("tips", b.tips.is_some())];
            if let Some((key, _)) = keys.iter().find(|(_, set)| *set) {
                return Err(err(
                    &format!("{path}.{key}"),
                    "a built-in robot is used whole (base and tips are for URDFs)",
                ));
            }
            Ok(Loaded { model, robot: None, tips: Vec::new(), frozen: Vec::new() })
        }
        RobotSource::Urdf(robot) => {
            let (tips, tips_key): (Vec<&str>, String) = match (&b.tip, &b.tips) {
                (Some(tip), None) => (vec![tip.as_str()], format!("{path}.tip")),
                (None, Some(tips)) if !tips.is_empty() => {
                    (tips.iter().map(String::as_str).collect(), format!("{path}.tips"))
                }
                (Some(_), Some(_)) => return Err(err(&format!("{path}.tips"), "give `tip` or `tips`, not both")),
                _ => {
                    let leaves = quoted(&robot.tips());
                    return Err(err(
                        &format!("{path}.tip"),
                        format!("a URDF body needs `tip` (a link) or `tips` (the URDF's outermost links: {leaves})"),
                    ));
                }
            };
            let base = b.base.as_deref().unwrap_or(robot.root());
            let base_key = format!("{path}.base");
            let selection = tips.iter().fold(Selection::new(base), |s, t| s.tip(t));
            let chain = robot.select(&selection).map_err(|e| match &e {
                UrdfError::UnknownLink { name, .. } if b.base.as_deref() == Some(name.as_str()) => err(&base_key, e),
                UrdfError::UnknownLink { .. } | UrdfError::TipNotBelowBase { .. } => err(&tips_key, e),
                _ => err(path, e),
            })?;
            if chain.model().dof() == 0 {
                return Err(err(
                    &tips_key,
                    format!(
                        "the chain from `{base}` to {} moves no joint (only fixed joints between them): a tip is a \
                         link the arm carries, such as the URDF's outermost links {}",
                        quoted(&tips),
                        quoted(&robot.tips())
                    ),
                ));
            }
            warnings.extend(chain.warnings().iter().map(|w| Warning::new("urdf", key.clone(), w.to_string())));
            let frozen = frozen_joints(&robot, chain.model(), base);
            Ok(Loaded {
                model: chain.model().clone(),
                robot: Some(chain),
                tips: tips.iter().map(|t| (*t).to_owned()).collect(),
                frozen,
            })
        }
    }
}

/// Names as a message lists them: `a`, `b`, `c`.
fn quoted(names: &[&str]) -> String {
    names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
}

/// What a robot path that names no file probably meant: a file of a close name in its folder,
/// or the same path from the current directory (robot paths are relative to the scenario's
/// folder).
fn missing_robot_hint(robot: &str, dir: &Path) -> String {
    let given = Path::new(robot);
    if given.is_relative() && given.is_file() && !dir.as_os_str().is_empty() && dir != Path::new(".") {
        return format!(
            "; robot paths are relative to the scenario file's folder `{}`, and `{robot}` is a file from the \
             current directory: give it from the scenario's folder, or as an absolute path",
            dir.display()
        );
    }
    let wanted = dir.join(given);
    let (Some(folder), Some(name)) = (wanted.parent(), wanted.file_name().and_then(|n| n.to_str())) else {
        return String::new();
    };
    let Ok(entries) = std::fs::read_dir(folder) else { return String::new() };
    let files: Vec<String> = entries
        .flatten()
        .filter_map(|e| e.file_name().to_str().map(str::to_owned))
        .filter(|f| f.ends_with(".urdf"))
        .collect();
    match pmp_chain::names::closest(name, files.iter().map(String::as_str)) {
        Some(f) => format!("; did you mean `{}`?", Path::new(robot).with_file_name(f).display()),
        None => String::new(),
    }
}

/// For each link below `base`, the moving joints of `robot` on its way up to `base` that the
/// selected `model` does not move.
fn frozen_joints(robot: &Robot, model: &Model, base: &str) -> Vec<(String, Vec<String>)> {
    let parent_joint: std::collections::HashMap<&str, &pmp_urdf::Joint> =
        robot.joints().iter().map(|j| (j.child.as_str(), j)).collect();
    let moves = |j: &pmp_urdf::Joint| {
        let master = j.mimic.as_ref().map_or(j.name.as_str(), |m| m.joint.as_str());
        model.variable_index(master).is_ok()
    };
    let mut out = Vec::new();
    for link in robot.links() {
        let (mut at, mut frozen) = (link, Vec::new());
        let mut below_base = false;
        while let Some(j) = parent_joint.get(at) {
            if at == base {
                break;
            }
            if j.kind != JointType::Fixed && !moves(j) {
                frozen.push(j.name.clone());
            }
            at = &j.parent;
            below_base |= at == base;
        }
        if below_base && !frozen.is_empty() {
            frozen.reverse();
            out.push((link.to_owned(), frozen));
        }
    }
    out
}

/// A warning when `q` puts joints of `model` outside their ranges (the key `key`, in degrees).
/// `then` says what follows from it.
pub(super) fn outside_limits(model: &Model, q: &[f64], key: &str, then: &str) -> Option<Warning> {
    let outside: Vec<String> = model
        .variables()
        .iter()
        .zip(q)
        .filter_map(|(v, &x)| {
            let l = v.limits?;
            (l.margin(x) < 0.0).then(|| {
                let unit = if v.kind == pmp_chain::JointKind::Prismatic { "m" } else { "deg" };
                let show = |x: f64| if unit == "m" { x } else { x.to_degrees() };
                format!("`{}` = {:.4} outside [{:.4}, {:.4}] {unit}", v.name, show(x), show(l.lower), show(l.upper))
            })
        })
        .collect();
    (!outside.is_empty()).then(|| {
        Warning::new(
            "joint_outside_limits",
            key,
            format!(
                "{} joint{} outside {} range: {}; {then} (the values are degrees)",
                outside.len(),
                if outside.len() == 1 { "" } else { "s" },
                if outside.len() == 1 { "its" } else { "their" },
                outside.join(", ")
            ),
        )
    })
}

/// The index of the body `name`, or an error of `key` that lists the bodies.
pub(super) fn body_index(bodies: &[BuiltBody], name: &str, key: &str) -> Result<usize, ScenarioError> {
    bodies.iter().position(|b| b.name == name).ok_or_else(|| {
        let known: Vec<&str> = bodies.iter().map(|b| b.name.as_str()).collect();
        let hint = pmp_chain::names::closest(name, known.iter().copied())
            .map_or(String::new(), |c| format!("; did you mean `{c}`?"));
        err(key, format!("unknown body `{name}`{hint} (bodies: {})", known.join(", ")))
    })
}

/// A body's collision shapes, or why it has none.
pub(super) fn shapes_of<'a>(body: &'a BuiltBody, path: &str) -> Result<&'a CollisionModel, ScenarioError> {
    match &body.collision {
        Some(c) if c.shape_count() > 0 => Ok(c),
        Some(_) => Err(err(path, format!("body `{}` has no collision shapes in its URDF", body.name))),
        None => Err(err(
            path,
            format!(
                "body `{}` is a built-in model without collision shapes (use a URDF, such as robots/paper_arm.urdf)",
                body.name
            ),
        )),
    }
}
