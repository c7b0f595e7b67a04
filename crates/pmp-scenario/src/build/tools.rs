//! `[[tools]]`: frames attached to a body's links, before the body joins the scene.

use std::path::Path;

use nalgebra::Translation3;
use pmp_chain::{Data, FrameId, Inertial, Model, Pose};
use pmp_synergy::{BodyId, Simulation};
use pmp_urdf::{Collision, Geometry, Robot};

use super::BetweenBodies;
use crate::check::{LENGTH, POSITION, SIZE, TIME, axis_angle, err, vec3, within};
use crate::format::{ToolShapeSpec, ToolSpec};
use crate::holding::handovers;
use crate::{Holding, ScenarioError, Warning};

/// The frame name of tool `name`: what tasks write as `frame`.
pub(super) fn frame_name(name: &str) -> String {
    format!("tool:{name}")
}

/// Body `body`'s tools (`tools[i]` of the file; URDFs relative to `dir`) added to its model as
/// frames `tool:NAME` (and their masses); and their shapes, for its collision model.
pub(super) fn attach(
    mut model: Model,
    body: &str,
    tools: &[ToolSpec],
    dir: &Path,
) -> Result<(Model, Vec<Collision>), ScenarioError> {
    let mut shapes = Vec::new();
    for (i, t) in tools.iter().enumerate().filter(|(_, t)| t.body == body) {
        let path = format!("tools[{i}]");
        let link = model.frame_id(&t.link).map_err(|_| {
            err(&format!("{path}.link"), format!("body `{body}` has no link `{}` to hold tool `{}`", t.link, t.name))
        })?;
        let at = vec3(&format!("{path}.translation"), t.translation.unwrap_or([0.0; 3]), POSITION)?;
        let rotation = match (t.axis, t.angle_deg) {
            (Some(axis), Some(angle)) => axis_angle(&path, axis, angle)?,
            (None, None) => nalgebra::Rotation3::identity(),
            _ => return Err(err(&path, "give `axis` and `angle_deg` together")),
        };
        let offset = Pose::from_parts(Translation3::from(at), rotation);
        let name = frame_name(&t.name);
        if let Some(urdf) = &t.urdf {
            if t.shape.is_some() {
                return Err(err(&path, "a tool is a `urdf` or a `shape`, not both (the URDF has its shapes)"));
            }
            let (m, mut tool_shapes) = mount(model, link, offset, t, &dir.join(urdf), &path)?;
            model = m;
            shapes.append(&mut tool_shapes);
            continue;
        }
        if t.tip.is_some() {
            return Err(err(&format!("{path}.tip"), "`tip` names a link of the tool's `urdf`: give one"));
        }
        model = model.with_frame(&name, link, offset).map_err(|e| err(&format!("{path}.name"), e))?;
        if let Some(shape) = t.shape {
            let frame = model.frame_id(&name).expect("the tool's frame was just added");
            let (geometry, centre) = geometry(t, shape, &path)?;
            let centre = vec3(&format!("{path}.shape_translation"), t.shape_translation.unwrap_or(centre), POSITION)?;
            let origin = Pose::from_parts(Translation3::from(centre), nalgebra::Rotation3::identity());
            shapes.push(Collision { link: name, frame, name: Some(t.name.clone()), origin, geometry });
        } else if t.radius.is_some() || t.length.is_some() || t.size.is_some() || t.shape_translation.is_some() {
            return Err(err(&path, "`radius`, `length`, `size` and `shape_translation` need a `shape`"));
        }
    }
    Ok((model, shapes))
}

/// Tool `t`, the rigid URDF at `file`, mounted on `link` of `model` with its root at `mount`:
/// the frame `tool:NAME` at its tip link, its masses lumped into the link's body, and its
/// collision shapes, expressed in the tool's frame.
fn mount(
    model: Model,
    link: FrameId,
    mount: Pose,
    t: &ToolSpec,
    file: &Path,
    path: &str,
) -> Result<(Model, Vec<Collision>), ScenarioError> {
    let key = format!("{path}.urdf");
    let tool = Robot::from_file(file).map_err(|e| err(&key, e))?;
    let parts = tool.model();
    if parts.dof() > 0 {
        let moving: Vec<&str> = parts.variables().iter().map(|v| v.name.as_str()).collect();
        return Err(err(&key, format!("a tool is rigid, and this URDF has moving joints: {}", moving.join(", "))));
    }
    // Every link's pose in the tool's root frame (no joint moves).
    let mut data = Data::new(parts);
    data.update(parts, &[]).map_err(|e| err(&key, e))?;
    let tip = match &t.tip {
        Some(tip) => parts.frame_id(tip).map_err(|_| {
            let links: Vec<&str> = tool.links().collect();
            err(&format!("{path}.tip"), format!("the tool's URDF has no link `{tip}` (links: {})", links.join(", ")))
        })?,
        None => parts.frame_id(tool.root()).map_err(|e| err(&key, e))?,
    };
    let root_to_tip = *data.frame_pose(tip);
    let name = frame_name(&t.name);
    let mut model = model.with_frame(&name, link, mount * root_to_tip).map_err(|e| err(&format!("{path}.name"), e))?;
    let frame = model.frame_id(&name).expect("the tool's frame was just added");
    // Its masses, in the holding link's frame.
    let mut mass: Option<Inertial> = None;
    for f in tool.links().filter_map(|l| parts.frame_id(l).ok()) {
        if let Some(part) = parts.link_inertial(f) {
            let here = part.transformed(&(mount * data.frame_pose(f)));
            mass = Some(mass.map_or(here, |m| m.combined(&here)));
        }
    }
    if let Some(mass) = mass {
        model = model.with_payload(link, &mass).map_err(|e| err(&key, e))?;
    }
    let tip_inverse = root_to_tip.inverse();
    let shapes = tool
        .collisions()
        .iter()
        .map(|c| Collision {
            link: name.clone(),
            frame,
            name: Some(c.name.clone().unwrap_or_else(|| format!("{}/{}", t.name, c.link))),
            origin: tip_inverse * data.frame_pose(c.frame) * c.origin,
            geometry: c.geometry.clone(),
        })
        .collect();
    Ok((model, shapes))
}

/// A tool's shape and its default centre in the tool's frame: a capsule or cylinder back from
/// the tip along −z, a box or a sphere on the tip.
fn geometry(t: &ToolSpec, shape: ToolShapeSpec, path: &str) -> Result<(Geometry, [f64; 3]), ScenarioError> {
    let need = |v: Option<f64>, key: &str, range| {
        let v = v.ok_or_else(|| err(path, format!("a `{}` tool needs `{key}`", name(shape))))?;
        within(&format!("{path}.{key}"), v, range)
    };
    Ok(match shape {
        ToolShapeSpec::Capsule | ToolShapeSpec::Cylinder => {
            let (radius, length) = (need(t.radius, "radius", SIZE)?, need(t.length, "length", LENGTH)?);
            let back = if shape == ToolShapeSpec::Capsule { length / 2.0 + radius } else { length / 2.0 };
            let g = if shape == ToolShapeSpec::Capsule {
                Geometry::Capsule { radius, length }
            } else {
                Geometry::Cylinder { radius, length }
            };
            (g, [0.0, 0.0, -back])
        }
        ToolShapeSpec::Sphere => (Geometry::Sphere { radius: need(t.radius, "radius", SIZE)? }, [0.0; 3]),
        ToolShapeSpec::Box => {
            let size = t.size.ok_or_else(|| err(path, "a `box` tool needs `size`"))?;
            (Geometry::Box { size: vec3(&format!("{path}.size"), size, SIZE)? }, [0.0; 3])
        }
    })
}

fn name(shape: ToolShapeSpec) -> &'static str {
    match shape {
        ToolShapeSpec::Capsule => "capsule",
        ToolShapeSpec::Cylinder => "cylinder",
        ToolShapeSpec::Box => "box",
        ToolShapeSpec::Sphere => "sphere",
    }
}

/// Every tool taken up or let go of in mid-gesture (`from`, `until`), checked and scheduled on
/// the simulation as its body's shapes carried or put down (body `i` of `bodies` is the scene's
/// body `i`). One tool name on two bodies is one tool in two hands: never at once.
pub(super) fn schedule(
    tools: &[ToolSpec],
    bodies: &[&str],
    models: &[&Model],
    simulation: &mut Simulation,
) -> Result<Vec<Holding>, ScenarioError> {
    let start = simulation.time();
    let mut held: Vec<(usize, Holding)> = Vec::new();
    for (i, t) in tools.iter().enumerate().filter(|(_, t)| t.from.is_some() || t.until.is_some()) {
        let path = format!("tools[{i}]");
        let key = if t.from.is_some() { "from" } else { "until" };
        if t.urdf.is_some() {
            return Err(err(
                &format!("{path}.{key}"),
                "a tool given as a `urdf` has mass, which stays with the body that holds it: it is held \
                 throughout (give the tool as a `shape` to take it up or let it go)",
            ));
        }
        let from = t.from.map(|v| within(&format!("{path}.from"), v, TIME)).transpose()?;
        let until = t.until.map(|v| within(&format!("{path}.until"), v, TIME)).transpose()?;
        if let Some(from) = from.filter(|&f| f < start) {
            return Err(err(&format!("{path}.from"), format!("{from} s is before the gesture starts ({start} s)")));
        }
        let (from, until) = (from.unwrap_or(start), until.unwrap_or(f64::INFINITY));
        if until <= from {
            return Err(err(&format!("{path}.until"), format!("{until} s is not after `from` ({from} s)")));
        }
        let body = bodies.iter().position(|b| *b == t.body).expect("tools name bodies (check_bodies)");
        let frame = models[body].frame_id(&frame_name(&t.name)).expect("a tool's frame is in its body's model");
        let holding = Holding { key: path.clone(), tool: t.name.clone(), body, frame, from, until };
        if let Some((j, other)) = held.iter().find(|(_, h)| h.tool == t.name && h.from < until && from < h.until) {
            return Err(err(
                &format!("{path}.{key}"),
                format!(
                    "tool `{}` would be in two hands at once: body `{}` holds it over {}–{} s (tools[{j}])",
                    t.name, bodies[other.body], other.from, other.until
                ),
            ));
        }
        held.push((i, holding));
    }
    for (i, t) in tools.iter().enumerate() {
        let windowed = t.from.is_some() || t.until.is_some();
        if !windowed && held.iter().any(|(_, h)| h.tool == t.name) {
            return Err(err(
                &format!("tools[{i}]"),
                format!(
                    "tool `{}` changes hands elsewhere in the file, and this body holds it throughout: give it \
                     `from` or `until`",
                    t.name
                ),
            ));
        }
    }
    for (i, h) in &held {
        let path = format!("tools[{i}]");
        let carry = |simulation: &mut Simulation, t: f64, carried: bool| {
            simulation.schedule_carry(t, BodyId(h.body), h.frame, carried).map_err(|e| err(&path, e))
        };
        if h.from > start {
            carry(simulation, start, false)?;
            carry(simulation, h.from, true)?;
        }
        if h.until.is_finite() {
            carry(simulation, h.until, false)?;
        }
    }
    Ok(held.into_iter().map(|(_, h)| h).collect())
}

/// A warning for each hand-over between two bodies that a body–body task keeps apart with no
/// allowed pair on the tool: its barrier holds each hand off the tool the other holds, and the
/// two copies meet late, or not at all (the pass-the-stick scenario without its `allow`: 2.8 mm
/// apart after a gesture stretched from 4.9 to 43 s).
pub(super) fn blocked_grips(holdings: &[Holding], between: &[BetweenBodies], bodies: &[&str]) -> Vec<Warning> {
    let mut out = Vec::new();
    for (giver, taker) in handovers(holdings) {
        let frame = frame_name(&giver.tool);
        // A body–body task between the two, with no allowed pair on the tool.
        let blocking = |t: &&BetweenBodies| {
            ((t.a, t.b) == (giver.body, taker.body) || (t.a, t.b) == (taker.body, giver.body))
                && !t.allowed.iter().any(|(x, y)| *x == frame || *y == frame)
        };
        for t in between.iter().filter(blocking) {
            let (g, k) = (bodies[giver.body], bodies[taker.body]);
            // The pairs in the task's order of bodies: [link of the first, link of the second].
            let (first, second) = (bodies[t.a], bodies[t.b]);
            out.push(Warning::new(
                "grip_kept_apart",
                t.key.clone(),
                format!(
                    "tool `{}` changes hands from `{g}` to `{k}`, and this task keeps every pair of their links \
                     apart: its barrier holds each hand off the tool the other holds, and they meet late or not \
                     at all; allow the grips, as `allow = [[\"{frame}\", \"LINK OF {second}\"], \
                     [\"LINK OF {first}\", \"{frame}\"]]` (the links that grip it)",
                    giver.tool
                ),
            ));
        }
    }
    out
}

/// Every tool names a body of the scenario.
pub(super) fn check_bodies(tools: &[ToolSpec], bodies: &[&str]) -> Result<(), ScenarioError> {
    for (i, t) in tools.iter().enumerate() {
        if !bodies.contains(&t.body.as_str()) {
            return Err(err(
                &format!("tools[{i}].body"),
                format!("unknown body `{}` (bodies: {})", t.body, bodies.join(", ")),
            ));
        }
        if tools[..i].iter().any(|o| o.body == t.body && o.name == t.name) {
            return Err(err(&format!("tools[{i}].name"), format!("body `{}` has two tools `{}`", t.body, t.name)));
        }
    }
    Ok(())
}
