//! `[[obstacles]]` built into the `pmp_collide::World` shared by every body of the scene.

use std::path::Path;

use nalgebra::{Rotation3, Translation3};
use pmp_chain::Pose;
use pmp_collide::{Motion, Obstacle, World};

use crate::ScenarioError;
use crate::check::{
    DIRECTION, LENGTH, POSITION, SCALE, SIZE, SPEED, TIME, axis_angle, err, rotation_matrix, vec3, waypoint, within,
};
use crate::format::{ObstacleSpec, ShapeSpec};

impl ShapeSpec {
    fn name(self) -> &'static str {
        match self {
            ShapeSpec::Sphere => "sphere",
            ShapeSpec::Box => "box",
            ShapeSpec::Capsule => "capsule",
            ShapeSpec::Cylinder => "cylinder",
            ShapeSpec::Plane => "plane",
            ShapeSpec::Mesh => "mesh",
        }
    }

    /// The size keys of the shape.
    fn keys(self) -> &'static [&'static str] {
        match self {
            ShapeSpec::Sphere => &["radius"],
            ShapeSpec::Box => &["size"],
            ShapeSpec::Capsule | ShapeSpec::Cylinder => &["radius", "length"],
            ShapeSpec::Plane => &["normal", "offset"],
            ShapeSpec::Mesh => &["file", "scale"],
        }
    }
}

/// Builds the world of `specs` (mesh files relative to `dir`).
pub fn build_world(specs: &[ObstacleSpec], dir: &Path) -> Result<World, ScenarioError> {
    let mut world = World::new();
    for (i, o) in specs.iter().enumerate() {
        let path = format!("obstacles[{i}]");
        let obstacle = build(o, dir, &path)?;
        world.add(obstacle).map_err(|e| err(&format!("{path}.name"), e))?;
    }
    Ok(world)
}

fn build(o: &ObstacleSpec, dir: &Path, path: &str) -> Result<Obstacle, ScenarioError> {
    let key = |k: &str| format!("{path}.{k}");
    let present = [
        ("radius", o.radius.is_some()),
        ("length", o.length.is_some()),
        ("size", o.size.is_some()),
        ("normal", o.normal.is_some()),
        ("offset", o.offset.is_some()),
        ("file", o.file.is_some()),
        ("scale", o.scale.is_some()),
    ];
    let allowed = o.shape.keys();
    if let Some((k, _)) = present.iter().find(|(k, set)| *set && !allowed.contains(k)) {
        return Err(err(
            &key(k),
            format!("not a key of a `{}` obstacle (its sizes: {})", o.shape.name(), allowed.join(", ")),
        ));
    }
    let need =
        |k: &str, v: Option<f64>| v.ok_or_else(|| err(&key(k), format!("missing: a `{}` needs it", o.shape.name())));
    let translation = vec3(&key("translation"), o.translation.unwrap_or([0.0; 3]), POSITION)?;
    let rotation = match (o.axis, o.angle_deg, o.matrix) {
        (None, None, None) => Rotation3::identity(),
        (Some(axis), Some(angle), None) => axis_angle(path, axis, angle)?,
        (None, None, Some(m)) => rotation_matrix(&key("matrix"), m)?,
        _ => return Err(err(path, "give the rotation as `axis` with `angle_deg`, or as `matrix`")),
    };
    let pose = Pose::from_parts(Translation3::from(translation), rotation);
    let collide = |e: pmp_collide::CollideError| err(path, e);
    let obstacle = match o.shape {
        ShapeSpec::Sphere => {
            let r = within(&key("radius"), need("radius", o.radius)?, SIZE)?;
            Obstacle::new(&o.name, pmp_collide::SharedShape::ball(r), pose).map_err(collide)?
        }
        ShapeSpec::Box => {
            let size = o.size.ok_or_else(|| err(&key("size"), "missing: a `box` needs it"))?;
            let size = vec3(&key("size"), size, SIZE)?;
            Obstacle::cuboid(&o.name, size, pose).map_err(collide)?
        }
        ShapeSpec::Capsule | ShapeSpec::Cylinder => {
            let r = within(&key("radius"), need("radius", o.radius)?, SIZE)?;
            let l = need("length", o.length)?;
            if o.shape == ShapeSpec::Capsule {
                Obstacle::capsule(&o.name, r, within(&key("length"), l, LENGTH)?, pose).map_err(collide)?
            } else {
                Obstacle::cylinder(&o.name, r, within(&key("length"), l, SIZE)?, pose).map_err(collide)?
            }
        }
        ShapeSpec::Plane => {
            if o.translation.is_some() || o.axis.is_some() || o.matrix.is_some() {
                return Err(err(path, "a plane is placed by `normal` and `offset` only"));
            }
            let normal = o.normal.ok_or_else(|| err(&key("normal"), "missing: a `plane` needs it"))?;
            let n = vec3(&key("normal"), normal, DIRECTION)?;
            let offset = within(&key("offset"), need("offset", o.offset)?, POSITION)?;
            Obstacle::half_space(&o.name, n, offset).map_err(collide)?
        }
        ShapeSpec::Mesh => {
            let file = o.file.as_deref().ok_or_else(|| err(&key("file"), "missing: a `mesh` needs it"))?;
            let scale = vec3(&key("scale"), o.scale.unwrap_or([1.0; 3]), SCALE)?;
            Obstacle::convex_mesh(&o.name, &dir.join(file), scale, pose).map_err(collide)?
        }
    };
    let motion = match (o.velocity, &o.waypoints) {
        (None, None) => {
            if o.t0.is_some() {
                return Err(err(&key("t0"), "only a moving obstacle (with `velocity`) has a start time"));
            }
            return Ok(obstacle);
        }
        (Some(v), None) => Motion::Velocity {
            t0: within(&key("t0"), o.t0.unwrap_or(0.0), TIME)?,
            velocity: vec3(&key("velocity"), v, SPEED)?,
        },
        (None, Some(points)) => {
            if o.translation.is_some() {
                return Err(err(&key("translation"), "a waypoint motion gives the positions: drop `translation`"));
            }
            let mut path_points = Vec::new();
            for (k, p) in points.iter().enumerate() {
                path_points.push(waypoint(&format!("{}[{k}]", key("waypoints")), *p)?);
            }
            Motion::Waypoints(pmp_field::Waypoints::new(path_points).map_err(|e| err(&key("waypoints"), e))?)
        }
        (Some(_), Some(_)) => return Err(err(path, "give `velocity` or `waypoints`, not both")),
    };
    obstacle.moving(motion).map_err(|e| err(path, e))
}
