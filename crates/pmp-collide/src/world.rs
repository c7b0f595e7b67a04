//! Obstacles in the world: parry shapes with a pose that may change with time.

use std::fmt::Debug;
use std::path::Path;
use std::sync::Arc;

use nalgebra::{Point3, Translation3, Unit, Vector3};
use parry3d_f64::shape::SharedShape;
use pmp_chain::Pose;
use pmp_field::{GoalPath, Waypoints};

use crate::CollideError;
use crate::convert::{self, vector_to_parry};
use crate::mesh::mesh_hull;

/// A user's motion of an obstacle: its pose at time `t` (s). For a partner's hand tracked by a
/// sensor, implement it over shared state that the control loop updates (a `Mutex<Pose>`, or
/// a seqlock): fields call it at every derivative evaluation, so it must not block long.
pub trait ObstacleMotion: Send + Sync + Debug {
    /// The obstacle's pose (world ← obstacle) at time `t`.
    fn pose(&self, t: f64) -> Pose;
}

/// How an obstacle moves.
#[derive(Debug, Clone)]
pub enum Motion {
    /// It stays where it is placed.
    Fixed,
    /// It translates at `velocity` (m/s) from time `t0` on; before `t0` it waits at its pose.
    Velocity {
        /// When it starts moving (s).
        t0: f64,
        /// Its velocity (m/s, world).
        velocity: Vector3<f64>,
    },
    /// Its position follows a path of `(t, position)` waypoints (pmp-field's, checked when
    /// made), held before the first and after the last; its orientation stays.
    Waypoints(Waypoints),
    /// A user's motion, replacing the obstacle's pose.
    Custom(Arc<dyn ObstacleMotion>),
}

/// A triangle mesh: vertices and triangles as index triples (counter-clockwise seen from
/// outside).
pub type TriangleMesh = (Vec<Point3<f64>>, Vec<[u32; 3]>);

/// An obstacle: a parry shape, its pose in the world and how that pose changes.
#[derive(Debug, Clone)]
pub struct Obstacle {
    name: String,
    shape: SharedShape,
    pose: Pose,
    motion: Motion,
    /// The shape's bounding sphere in its own frame (centre, radius); `None` for a half-space.
    bound: Option<(Point3<f64>, f64)>,
    /// What the queries need of the shape, asked once (placing it at every evaluation would
    /// otherwise ask the shape through a virtual call per kind).
    kind: ShapeKind,
}

/// An obstacle's shape as the queries meet it.
#[derive(Debug, Clone, Copy)]
pub(crate) enum ShapeKind {
    /// A half-space {x : n·x ≤ 0} in its own frame: its normal n.
    HalfSpace(Vector3<f64>),
    /// A ball of this radius (met by its centre).
    Ball(f64),
    /// A box of these half extents.
    Cuboid(Vector3<f64>),
    /// Another convex shape, through GJK; `polytope`: its support points are vertices.
    Other { polytope: bool },
}

/// The smallest size of an obstacle (m): a micron, below any robot's tolerance. A smaller
/// shape is a typo, and parry's GJK/EPA tolerances (absolute, ~1e-7) cannot resolve it.
pub const MIN_OBSTACLE_SIZE: f64 = 1e-6;

/// The largest size of any collision shape, obstacle or link (m): its sides, radii and
/// lengths, its bounding sphere's radius, a link shape's offset from its link. A robot scene
/// is metres; a kilometre holds any workcell. parry's EPA indexes out of bounds on a box side
/// of 1e308 m (issue 25), and its tolerances are absolute: shapes must stay within ~10¹⁰ of them.
pub const MAX_SHAPE_SIZE: f64 = 1e3;

fn check(name: &str, what: &str, values: &[f64]) -> Result<(), CollideError> {
    if values.iter().all(|v| (MIN_OBSTACLE_SIZE..=MAX_SHAPE_SIZE).contains(v)) {
        Ok(())
    } else {
        let reason = format!("{what} must be in [{MIN_OBSTACLE_SIZE}, {MAX_SHAPE_SIZE}] m, got {values:?}");
        Err(CollideError::BadObstacle { name: name.to_owned(), reason })
    }
}

fn check_pose(name: &str, pose: &Pose) -> Result<(), CollideError> {
    let finite = pose.translation.vector.iter().chain(pose.rotation.matrix().iter()).all(|v| v.is_finite());
    if finite {
        Ok(())
    } else {
        Err(CollideError::BadObstacle { name: name.to_owned(), reason: "its pose is not finite".to_owned() })
    }
}

impl Obstacle {
    /// Any parry shape at `pose` (world ← shape), its bounding sphere's radius at most
    /// [`MAX_SHAPE_SIZE`]. Prefer the constructors below, which take URDF conventions (full
    /// box sizes, capsule and cylinder axes along z).
    pub fn new(name: &str, shape: SharedShape, pose: Pose) -> Result<Self, CollideError> {
        check_pose(name, &pose)?;
        let bound = (shape.as_halfspace().is_none()).then(|| {
            let sphere = shape.compute_local_bounding_sphere();
            let c = sphere.center();
            (Point3::new(c.x, c.y, c.z), sphere.radius())
        });
        if let Some((c, r)) = bound
            && !(r <= MAX_SHAPE_SIZE && c.coords.norm() <= MAX_SHAPE_SIZE)
        {
            let reason = format!("its bounding sphere (radius {r} m) must lie within {MAX_SHAPE_SIZE} m of its centre");
            return Err(CollideError::BadObstacle { name: name.to_owned(), reason });
        }
        let kind = if let Some(h) = shape.as_halfspace() {
            ShapeKind::HalfSpace(Vector3::new(h.normal.x, h.normal.y, h.normal.z))
        } else if let Some(b) = shape.as_ball() {
            ShapeKind::Ball(b.radius)
        } else if let Some(c) = shape.as_cuboid() {
            ShapeKind::Cuboid(Vector3::new(c.half_extents.x, c.half_extents.y, c.half_extents.z))
        } else {
            ShapeKind::Other { polytope: crate::support::polytope(&*shape) }
        };
        Ok(Self { name: name.to_owned(), shape, pose, motion: Motion::Fixed, bound, kind })
    }

    /// A ball of `radius` (m) centred at `center`.
    pub fn ball(name: &str, radius: f64, center: Point3<f64>) -> Result<Self, CollideError> {
        check(name, "the radius", &[radius])?;
        Self::new(name, SharedShape::ball(radius), Translation3::from(center.coords).into())
    }

    /// A box of full side lengths `size` (m), centred at `pose`.
    pub fn cuboid(name: &str, size: Vector3<f64>, pose: Pose) -> Result<Self, CollideError> {
        check(name, "every side", size.as_slice())?;
        Self::new(name, SharedShape::cuboid(size.x / 2.0, size.y / 2.0, size.z / 2.0), pose)
    }

    /// A capsule: a segment of `length` (m) along the local z axis, centred at `pose`,
    /// inflated by `radius`.
    pub fn capsule(name: &str, radius: f64, length: f64, pose: Pose) -> Result<Self, CollideError> {
        check(name, "the radius", &[radius])?;
        if !(0.0..=MAX_SHAPE_SIZE).contains(&length) {
            let reason = format!("the length must be in [0, {MAX_SHAPE_SIZE}] m, got {length}");
            return Err(CollideError::BadObstacle { name: name.to_owned(), reason });
        }
        Self::new(name, SharedShape::capsule_z(length / 2.0, radius), pose)
    }

    /// A cylinder of `radius` and `length` (m) along the local z axis, centred at `pose`.
    pub fn cylinder(name: &str, radius: f64, length: f64, pose: Pose) -> Result<Self, CollideError> {
        check(name, "the radius and the length", &[radius, length])?;
        Self::new(name, SharedShape::cylinder(length / 2.0, radius), pose * convert::y_to_z())
    }

    /// The half-space {x : n·x ≤ offset} (a floor, a table's top seen from above): solid
    /// below the plane whose unit normal `normal` points into free space.
    pub fn half_space(name: &str, normal: Vector3<f64>, offset: f64) -> Result<Self, CollideError> {
        let bad = |reason: &str| CollideError::BadObstacle { name: name.to_owned(), reason: reason.to_owned() };
        let n = Unit::try_new(normal, 1e-12)
            .filter(|n| n.iter().all(|v| v.is_finite()))
            .ok_or(bad("the normal must be finite and non-zero"))?;
        if !offset.is_finite() {
            return Err(bad("the offset must be finite"));
        }
        // parry's half-space is {x : n·x ≤ 0} in its frame: place its frame on the plane.
        let pose = Translation3::from(n.into_inner() * offset).into();
        Self::new(name, SharedShape::halfspace(vector_to_parry(&n)), pose)
    }

    /// The convex hull of a mesh file's vertices (STL, COLLADA, OBJ), `scale` applied, at
    /// `pose`.
    pub fn convex_mesh(name: &str, path: &Path, scale: Vector3<f64>, pose: Pose) -> Result<Self, CollideError> {
        check(name, "every scale factor (in absolute value)", &[scale.x.abs(), scale.y.abs(), scale.z.abs()])?;
        let hull =
            mesh_hull(path, &scale).map_err(|source| CollideError::ObstacleMesh { name: name.to_owned(), source })?;
        Self::new(name, SharedShape::new(hull.hull), pose)
    }

    /// The same obstacle, moving as `motion`.
    pub fn moving(mut self, motion: Motion) -> Result<Self, CollideError> {
        let bad = |reason: &str| CollideError::BadObstacle { name: self.name.clone(), reason: reason.to_owned() };
        match &motion {
            Motion::Velocity { t0, velocity } if !(t0.is_finite() && velocity.iter().all(|v| v.is_finite())) => {
                return Err(bad("its velocity and start time must be finite"));
            }
            _ => {}
        }
        self.motion = motion;
        Ok(self)
    }

    /// Its name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Its parry shape, in its own frame.
    pub fn shape(&self) -> &SharedShape {
        &self.shape
    }

    /// Its motion.
    pub fn motion(&self) -> &Motion {
        &self.motion
    }

    /// Whether it moves.
    pub fn is_moving(&self) -> bool {
        !matches!(self.motion, Motion::Fixed)
    }

    /// Its bounding sphere in its own frame (centre, radius); `None` for a half-space.
    pub(crate) fn bound(&self) -> Option<(Point3<f64>, f64)> {
        self.bound
    }

    pub(crate) fn kind(&self) -> ShapeKind {
        self.kind
    }

    /// Its surface as triangles in its own frame, for pictures (the rerun recording): balls,
    /// capsules and cylinders tessellated, boxes and hulls as they are, a half-space as a
    /// 2 m × 2 m patch of its boundary round its point. `None` for another parry shape.
    pub fn surface_mesh(&self) -> Option<TriangleMesh> {
        let s = &self.shape;
        let (vertices, triangles) = if let Some(b) = s.as_ball() {
            b.to_trimesh(24, 12)
        } else if let Some(c) = s.as_cuboid() {
            c.to_trimesh()
        } else if let Some(c) = s.as_capsule() {
            c.to_trimesh(24, 8)
        } else if let Some(c) = s.as_cylinder() {
            c.to_trimesh(32)
        } else if let Some(h) = s.as_convex_polyhedron() {
            h.to_trimesh()
        } else if let Some(h) = s.as_halfspace() {
            // Two in-plane axes orthogonal to the normal.
            let n = Vector3::new(h.normal.x, h.normal.y, h.normal.z);
            let u = n.cross(&if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() }).normalize();
            let v = n.cross(&u);
            let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
            let points = corners.iter().map(|&(a, b)| Point3::from(a * u + b * v)).collect();
            return Some((points, vec![[0, 1, 2], [0, 2, 3]]));
        } else {
            return None;
        };
        Some((vertices.iter().map(|v| Point3::new(v.x, v.y, v.z)).collect(), triangles))
    }

    /// Its pose (world ← shape) at time `t`.
    pub fn pose_at(&self, t: f64) -> Pose {
        match &self.motion {
            Motion::Fixed => self.pose,
            Motion::Velocity { t0, velocity } => Translation3::from(velocity * (t - t0).max(0.0)) * self.pose,
            Motion::Waypoints(w) => Pose::from_parts(Translation3::from(w.at(t)), self.pose.rotation),
            Motion::Custom(m) => m.pose(t),
        }
    }
}

/// The obstacles of a scene, shared by the fields that avoid them.
#[derive(Debug, Clone, Default)]
pub struct World {
    obstacles: Vec<Obstacle>,
}

impl World {
    /// An empty world.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds an obstacle; names must be unique.
    pub fn add(&mut self, obstacle: Obstacle) -> Result<usize, CollideError> {
        if self.obstacles.iter().any(|o| o.name == obstacle.name) {
            return Err(CollideError::BadObstacle { name: obstacle.name, reason: "the name is used twice".into() });
        }
        self.obstacles.push(obstacle);
        Ok(self.obstacles.len() - 1)
    }

    /// The obstacles, in the order they were added.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }
}
