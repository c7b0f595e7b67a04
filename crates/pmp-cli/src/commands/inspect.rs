//! `pmp inspect ROBOT [--collision | --json]`: the tree, the tips, the degrees of freedom, the
//! load warnings and, with `--collision`, every link's collision shapes as pmp-collide builds
//! them; `--json` gives the same (without collision shapes) for programs.

use std::fmt::Write;

use pmp_chain::{JointKind, Model};
use pmp_collide::{CollisionModel, LinkGeometry, LinkShape};
use pmp_urdf::{Geometry, Joint, JointType, Robot, RobotSource};
use serde::Serialize;

use crate::CliError;
use crate::output::emit;
use crate::robot_arg::{self, ROBOT_HELP};

#[derive(clap::Args)]
pub struct Args {
    #[arg(help = ROBOT_HELP)]
    robot: String,
    /// Also list every link's collision shapes (sizes in m; for meshes, the vertex counts before
    /// and after the convex hull) and its bounding capsule. Reads the mesh files.
    #[arg(long)]
    collision: bool,
    /// Print JSON: {"name", "source" ("urdf" or "builtin"), "root", "dof", "links" (names; a
    /// built-in model: its frames), "joints": [{"name", "type" (revolute, continuous, prismatic,
    /// fixed, …), "parent", "child", "axis", "limits": [lower, upper] or null, "mimic":
    /// {"joint", "multiplier", "offset"} or null}…] (document order; a built-in model has none),
    /// "tips", "variables": [{"name", "type" (revolute or prismatic), "limits" (rad or m, or
    /// null)}…] (the degrees of freedom, base to tip), "collision_shapes", "warnings"}.
    #[arg(long, conflicts_with = "collision")]
    json: bool,
}

#[derive(Serialize)]
struct JsonJoint<'a> {
    name: &'a str,
    #[serde(rename = "type")]
    kind: &'a str,
    parent: &'a str,
    child: &'a str,
    axis: [f64; 3],
    limits: Option<[f64; 2]>,
    mimic: Option<JsonMimic<'a>>,
}

#[derive(Serialize)]
struct JsonMimic<'a> {
    joint: &'a str,
    multiplier: f64,
    offset: f64,
}

#[derive(Serialize)]
struct JsonVariable<'a> {
    name: &'a str,
    #[serde(rename = "type")]
    kind: &'static str,
    limits: Option<[f64; 2]>,
}

#[derive(Serialize)]
struct JsonRobot<'a> {
    name: &'a str,
    source: &'static str,
    root: &'a str,
    dof: usize,
    links: Vec<&'a str>,
    joints: Vec<JsonJoint<'a>>,
    tips: Vec<&'a str>,
    variables: Vec<JsonVariable<'a>>,
    collision_shapes: usize,
    warnings: Vec<robot_arg::JsonWarning<'a>>,
}

fn variables(model: &Model) -> Vec<JsonVariable<'_>> {
    model
        .variables()
        .iter()
        .map(|v| JsonVariable {
            name: &v.name,
            kind: match v.kind {
                JointKind::Revolute => "revolute",
                JointKind::Prismatic => "prismatic",
            },
            limits: v.limits.map(|l| [l.lower, l.upper]),
        })
        .collect()
}

/// The tips of a built-in model: on each joint that carries no other, the last frame it
/// carries (frames are listed parents first, so a frame fixed on the hand comes after it).
fn builtin_tips(model: &Model) -> Vec<&str> {
    let parents: Vec<Option<usize>> = (0..model.joint_count()).map(|j| model.joint_parent(j)).collect();
    let on = |name: &str| model.frame_id(name).ok().and_then(|f| model.frame_joint(f));
    let frames: Vec<&str> = model.frames().collect();
    (0..model.joint_count())
        .filter(|&j| !parents.contains(&Some(j)))
        .filter_map(|j| frames.iter().rev().find(|f| on(f) == Some(j)).copied())
        .collect()
}

fn json(source: &RobotSource) -> Result<String, CliError> {
    let out = match source {
        RobotSource::Urdf(robot) => JsonRobot {
            name: robot.name(),
            source: "urdf",
            root: robot.root(),
            dof: robot.model().dof(),
            links: robot.links().collect(),
            joints: robot
                .joints()
                .iter()
                .map(|j| JsonJoint {
                    name: &j.name,
                    kind: j.kind.as_str(),
                    parent: &j.parent,
                    child: &j.child,
                    axis: [j.axis.x, j.axis.y, j.axis.z],
                    limits: j.limits.map(|l| [l.lower, l.upper]),
                    mimic: j.mimic.as_ref().map(|m| JsonMimic {
                        joint: &m.joint,
                        multiplier: m.multiplier,
                        offset: m.offset,
                    }),
                })
                .collect(),
            tips: robot.tips(),
            variables: variables(robot.model()),
            collision_shapes: robot.collisions().len(),
            warnings: robot_arg::json_warnings(robot.warnings()),
        },
        RobotSource::Builtin(model) => JsonRobot {
            name: model.name(),
            source: "builtin",
            root: source.root(),
            dof: model.dof(),
            links: model.frames().collect(),
            joints: Vec::new(),
            tips: builtin_tips(model),
            variables: variables(model),
            collision_shapes: 0,
            warnings: Vec::new(),
        },
    };
    serde_json::to_string_pretty(&out)
        .map(|j| j + "\n")
        .map_err(|e| CliError::Message(format!("cannot write JSON: {e}")))
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let source = robot_arg::load(&args.robot)?;
    if args.json {
        return emit(&json(&source)?);
    }
    let text = match source {
        RobotSource::Urdf(robot) if args.collision => {
            let collision = CollisionModel::from_robot(&robot).map_err(CliError::from)?;
            describe_robot(&robot) + &describe_collision(&collision)
        }
        RobotSource::Urdf(robot) => describe_robot(&robot),
        RobotSource::Builtin(_) if args.collision => {
            return Err(CliError::Message("a built-in model has no collision geometry (use a URDF)".to_owned()));
        }
        RobotSource::Builtin(model) => describe_model(&model),
    };
    emit(&text)
}

fn xyz(v: &nalgebra::Vector3<f64>) -> String {
    format!("[{}, {}, {}]", v.x, v.y, v.z)
}

fn shape_line(shape: &LinkShape) -> String {
    let origin = shape.origin();
    let mut s = match (shape.geometry(), shape.mesh_info()) {
        (Geometry::Box { size }, _) => format!("box {}", xyz(size)),
        (Geometry::Cylinder { radius, length }, _) => format!("cylinder r {radius} l {length}"),
        (Geometry::Capsule { radius, length }, _) => format!("capsule r {radius} l {length}"),
        (Geometry::Sphere { radius }, _) => format!("sphere r {radius}"),
        (Geometry::Mesh { filename, scale, .. }, info) => {
            let scale = if scale.iter().all(|&v| v == 1.0) { String::new() } else { format!(" scale {}", xyz(scale)) };
            let info = info.expect("a built mesh has its statistics");
            format!(
                "mesh {filename}{scale}: {} vertices → hull of {} vertices, {} faces",
                info.vertices, info.hull_vertices, info.hull_faces
            )
        }
    };
    if origin.translation.vector != nalgebra::Vector3::zeros() {
        let _ = write!(s, " at {}", xyz(&origin.translation.vector));
    }
    if origin.rotation != nalgebra::Rotation3::identity() {
        let (r, p, y) = origin.rotation.euler_angles();
        let _ = write!(s, " rpy [{r}, {p}, {y}]");
    }
    s
}

fn link_lines(s: &mut String, link: &LinkGeometry) {
    let _ = writeln!(s, "  {}{}", link.name(), if link.shapes().is_empty() { ": no shape" } else { "" });
    for shape in link.shapes() {
        let _ = writeln!(s, "    {}", shape_line(shape));
    }
    // A link without shapes has a capsule only over a guessed radius: not listed.
    if let Some(c) = link.shapes().first().and(link.bounding_capsule(0.0)) {
        let _ = writeln!(s, "    bounding capsule: r {:.4} l {:.4}", c.radius, c.length());
    }
}

fn describe_collision(collision: &CollisionModel) -> String {
    let with_shapes = collision.links().iter().filter(|l| !l.shapes().is_empty()).count();
    let mut s = format!(
        "\ncollision: {} on {with_shapes} of {} (sizes in m, origins in the link frame)\n",
        robot_arg::plural(collision.shape_count(), "shape"),
        robot_arg::plural(collision.links().len(), "link")
    );
    for link in collision.links() {
        link_lines(&mut s, link);
    }
    s
}

fn joint_line(j: &Joint) -> String {
    let mut s = format!("{} ({}", j.name, j.kind.as_str());
    if j.kind != JointType::Fixed {
        let a = j.axis;
        let _ = write!(s, ", axis [{}, {}, {}]", a.x, a.y, a.z);
    }
    if let Some(l) = j.limits {
        let _ = write!(s, ", limits [{}, {}]", l.lower, l.upper);
    }
    if let Some(m) = &j.mimic {
        let _ = write!(s, ", mimics {} × {} + {}", m.joint, m.multiplier, m.offset);
    }
    s + ")"
}

fn describe_robot(robot: &Robot) -> String {
    let model = robot.model();
    let fixed = robot.joints().iter().filter(|j| j.kind == JointType::Fixed).count();
    let mut s = format!(
        "robot `{}`: {} DoF, {}, {} ({} fixed), root `{}`\n\ntree:\n",
        robot.name(),
        model.dof(),
        robot_arg::plural(robot.links().count(), "link"),
        robot_arg::plural(robot.joints().len(), "joint"),
        fixed,
        robot.root()
    );
    // Depth-first with an explicit stack (a deep URDF must not overflow the call stack); each
    // line is a joint and the link it carries, indented by depth.
    let _ = writeln!(s, "{}", robot.root());
    // Children pushed in reverse so that they pop in document order.
    let children = |link: &str, depth: usize| -> Vec<(&Joint, usize)> {
        robot.joints().iter().rev().filter(|j| j.parent == link).map(|j| (j, depth)).collect()
    };
    let mut stack = children(robot.root(), 1);
    while let Some((j, depth)) = stack.pop() {
        let _ = writeln!(s, "{}{} → {}", "  ".repeat(depth), joint_line(j), j.child);
        stack.extend(children(&j.child, depth + 1));
    }
    let _ = writeln!(s, "\ntips: {}", robot.tips().join(", "));
    let names: Vec<&str> = model.variables().iter().map(|v| v.name.as_str()).collect();
    let _ = writeln!(s, "degrees of freedom ({}): {}", model.dof(), names.join(", "));
    let _ = writeln!(s, "collision shapes: {}", robot.collisions().len());
    if !robot.warnings().is_empty() {
        let _ = writeln!(s, "\nwarnings ({}):", robot.warnings().len());
        for w in robot.warnings() {
            let _ = writeln!(s, "  {w}");
        }
    }
    s
}

fn describe_model(model: &Model) -> String {
    let mut s = format!("built-in model `{}`: {} DoF\n\nframes:\n", model.name(), model.dof());
    for name in model.frames() {
        let _ = writeln!(s, "  {name}");
    }
    let _ = writeln!(s, "\ntips: {}", builtin_tips(model).join(", "));
    let _ = writeln!(s, "\ndegrees of freedom:");
    for v in model.variables() {
        // As a URDF's tree prints them: the URDF's word for the kind, limits to 4 decimals.
        let kind = match v.kind {
            pmp_chain::JointKind::Revolute => "revolute",
            pmp_chain::JointKind::Prismatic => "prismatic",
        };
        let _ = match v.limits {
            Some(l) => writeln!(s, "  {} ({kind}, limits [{:.4}, {:.4}])", v.name, l.lower, l.upper),
            None => writeln!(s, "  {} ({kind}, unlimited)", v.name),
        };
    }
    s
}
