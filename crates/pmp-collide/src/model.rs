//! [`CollisionModel`]: every link's collision shapes as parry shapes, placed in the link frame.

use std::collections::HashMap;
use std::path::PathBuf;

use nalgebra::Point3;
use parry3d_f64::shape::SharedShape;
use pmp_chain::{FrameId, Pose};
use pmp_urdf::{Collision, Geometry, Robot};

use crate::capsule::{BoundingCapsule, Sphere, bounding_capsule, cover_spheres};
use crate::convert;
use crate::mesh::{MeshInfo, mesh_hull};
use crate::{CollideError, MAX_SHAPE_SIZE, MeshError};

/// One collision shape of a link: a parry shape and where it sits in the link frame.
///
/// At a configuration, the shape's world pose is `frame_pose · placement`, with `frame_pose`
/// the pose [`pmp_chain::Data`] computes for [`frame`](Self::frame).
#[derive(Debug, Clone)]
pub struct LinkShape {
    link: String,
    frame: FrameId,
    name: Option<String>,
    origin: Pose,
    placement: Pose,
    shape: SharedShape,
    geometry: Geometry,
    mesh: Option<MeshInfo>,
}

impl LinkShape {
    /// The link that carries the shape.
    pub fn link(&self) -> &str {
        &self.link
    }

    /// That link's frame in the robot's [`Model`](pmp_chain::Model).
    pub fn frame(&self) -> FrameId {
        self.frame
    }

    /// The `<collision name>`, if any.
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// The URDF `<collision><origin>`: link frame → geometry frame.
    pub fn origin(&self) -> &Pose {
        &self.origin
    }

    /// Link frame → the parry shape's own frame: [`origin`](Self::origin), followed for
    /// cylinders by a quarter turn about x that takes parry's cylinder axis (y) to URDF's (z).
    pub fn placement(&self) -> &Pose {
        &self.placement
    }

    /// The parry shape, in its own frame. Links that use the same mesh file with the same
    /// scale share one hull.
    pub fn shape(&self) -> &SharedShape {
        &self.shape
    }

    /// The URDF geometry it was built from (a mesh's `resolved` file is the one read).
    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }

    /// For a mesh: vertex and face counts before and after the hull.
    pub fn mesh_info(&self) -> Option<&MeshInfo> {
        self.mesh.as_ref()
    }

    /// Balls in the link frame whose union's convex hull contains the shape (see
    /// [`cover_spheres`]), appended to `out`.
    pub fn cover_spheres(&self, out: &mut Vec<Sphere>) {
        cover_spheres(&*self.shape, &self.placement, out);
    }
}

/// A link's collision geometry: its shapes (possibly none) and the origins of its child
/// joints, for a bounding capsule when it has no shape.
#[derive(Debug, Clone)]
pub struct LinkGeometry {
    name: String,
    frame: FrameId,
    shapes: Vec<LinkShape>,
    child_joint_origins: Vec<Point3<f64>>,
}

impl LinkGeometry {
    /// The link's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The link's frame in the robot's [`Model`](pmp_chain::Model).
    pub fn frame(&self) -> FrameId {
        self.frame
    }

    /// Its collision shapes, in URDF order.
    pub fn shapes(&self) -> &[LinkShape] {
        &self.shapes
    }

    /// The origins of the joints whose parent is this link (fixed ones included), in the link
    /// frame.
    pub fn child_joint_origins(&self) -> &[Point3<f64>] {
        &self.child_joint_origins
    }

    /// A capsule in the link frame that contains every shape of the link (see
    /// [`bounding_capsule`] for the fit).
    ///
    /// A link without shapes gets the capsule of radius `fallback_radius` around the link
    /// origin and its child joints' origins (the segment to the child joint for a link of a
    /// serial chain); a link with neither shapes nor child joints gets `None`, as does a
    /// negative or non-finite `fallback_radius` when it would be used.
    pub fn bounding_capsule(&self, fallback_radius: f64) -> Option<BoundingCapsule> {
        let mut spheres = Vec::new();
        if !self.shapes.is_empty() {
            self.shapes.iter().for_each(|s| s.cover_spheres(&mut spheres));
        } else if !self.child_joint_origins.is_empty() && fallback_radius >= 0.0 && fallback_radius.is_finite() {
            let points = std::iter::once(Point3::origin()).chain(self.child_joint_origins.iter().copied());
            spheres.extend(points.map(|center| Sphere { center, radius: fallback_radius }));
        }
        bounding_capsule(&spheres)
    }
}

/// The collision geometry of a robot, immutable (the Model half of Pinocchio's
/// `GeometryModel` / `GeometryData` split): every link of the robot's model, in frame order,
/// with its shapes placed in the link frame.
#[derive(Debug, Clone)]
pub struct CollisionModel {
    links: Vec<LinkGeometry>,
}

impl CollisionModel {
    /// Builds every `<collision>` of `robot`: box → cuboid, sphere → ball, capsule → capsule,
    /// cylinder → cylinder (turned from URDF's z axis to parry's y), mesh → the convex hull of
    /// its vertices with `scale` applied (STL, COLLADA and OBJ files; see
    /// [`mesh_hull`](crate::mesh_hull)).
    ///
    /// Fails on the first shape that cannot be built, naming its link (and file): a mesh not
    /// found or unreadable, a mesh without volume, a zero or non-finite size or scale. Loading
    /// the robot itself never reads meshes; only this does.
    pub fn from_robot(robot: &Robot) -> Result<Self, CollideError> {
        Self::of_links(robot, |_| true)
    }

    /// [`from_robot`](Self::from_robot) for the shapes of the links named in `links` only (the
    /// other links are kept, without shapes): a foot's geometry for its ground contacts reads
    /// no other link's mesh.
    pub fn from_robot_links(robot: &Robot, links: &[&str]) -> Result<Self, CollideError> {
        Self::of_links(robot, |link| links.contains(&link))
    }

    fn of_links(robot: &Robot, keep: impl Fn(&str) -> bool) -> Result<Self, CollideError> {
        let model = robot.model();
        let mut links = Vec::new();
        for name in model.frames() {
            let frame = model.frame_id(name).expect("a frame name of the model");
            if !model.is_link(frame) {
                continue;
            }
            let child_joint_origins = robot
                .joints()
                .iter()
                .filter(|j| j.parent == name)
                .map(|j| Point3::from(j.origin.translation.vector))
                .collect();
            links.push(LinkGeometry { name: name.to_owned(), frame, shapes: Vec::new(), child_joint_origins });
        }
        links.sort_by_key(|l| l.frame);
        let mut hulls = HashMap::new();
        for collision in robot.collisions().iter().filter(|c| keep(&c.link)) {
            let shape = link_shape(collision, &mut hulls)?;
            let link = links
                .binary_search_by_key(&collision.frame, |l| l.frame)
                .expect("a collision's frame is a link of the robot's model");
            links[link].shapes.push(shape);
        }
        Ok(Self { links })
    }

    /// The model with a shape on a frame that is not a link (a tool's, added to the chain's
    /// model after the robot was loaded: [`pmp_chain::Model::with_frame`]): `collision` names
    /// the frame and its pose in it. The frame becomes a link of this collision model, named as
    /// `collision.link` says, after every link of the robot.
    pub fn with_frame_shape(mut self, collision: &Collision) -> Result<Self, CollideError> {
        let shape = link_shape(collision, &mut HashMap::new())?;
        match self.links.binary_search_by_key(&collision.frame, |l| l.frame) {
            Ok(i) => self.links[i].shapes.push(shape),
            Err(i) => self.links.insert(
                i,
                LinkGeometry {
                    name: collision.link.clone(),
                    frame: collision.frame,
                    shapes: vec![shape],
                    child_joint_origins: Vec::new(),
                },
            ),
        }
        Ok(self)
    }

    /// Every link, in model frame order (links without shapes included).
    pub fn links(&self) -> &[LinkGeometry] {
        &self.links
    }

    /// The link with frame `frame`.
    pub fn link(&self, frame: FrameId) -> Option<&LinkGeometry> {
        self.links.binary_search_by_key(&frame, |l| l.frame).ok().map(|i| &self.links[i])
    }

    /// The link named `name`.
    pub fn link_by_name(&self, name: &str) -> Option<&LinkGeometry> {
        self.links.iter().find(|l| l.name == name)
    }

    /// Every shape of every link, links in frame order.
    pub fn shapes(&self) -> impl Iterator<Item = &LinkShape> {
        self.links.iter().flat_map(|l| l.shapes.iter())
    }

    /// Number of shapes.
    pub fn shape_count(&self) -> usize {
        self.links.iter().map(|l| l.shapes.len()).sum()
    }

    /// [`LinkGeometry::bounding_capsule`] of every link, in the order of
    /// [`links`](Self::links).
    pub fn bounding_capsules(&self, fallback_radius: f64) -> Vec<Option<BoundingCapsule>> {
        self.links.iter().map(|l| l.bounding_capsule(fallback_radius)).collect()
    }
}

/// Hulls already built, by file and scale (bit patterns), shared between links.
type HullCache = HashMap<(PathBuf, [u64; 3]), (SharedShape, MeshInfo)>;

fn link_shape(c: &Collision, hulls: &mut HullCache) -> Result<LinkShape, CollideError> {
    let degenerate =
        |kind: &'static str, reason: String| CollideError::DegenerateShape { link: c.link.clone(), kind, reason };
    let positive = |v: f64| v > 0.0 && v.is_finite();
    let mut placement = c.origin;
    let (shape, mesh) = match &c.geometry {
        &Geometry::Box { size } => {
            if !size.iter().all(|&v| positive(v)) {
                return Err(degenerate("box", format!("size {} {} {}: each side must be > 0", size.x, size.y, size.z)));
            }
            (SharedShape::cuboid(0.5 * size.x, 0.5 * size.y, 0.5 * size.z), None)
        }
        &Geometry::Sphere { radius } => {
            if !positive(radius) {
                return Err(degenerate("sphere", format!("radius {radius} must be > 0")));
            }
            (SharedShape::ball(radius), None)
        }
        &Geometry::Capsule { radius, length } => {
            if !(positive(radius) && length >= 0.0 && length.is_finite()) {
                return Err(degenerate("capsule", format!("radius {radius} must be > 0, length {length} ≥ 0")));
            }
            (SharedShape::capsule_z(0.5 * length, radius), None)
        }
        &Geometry::Cylinder { radius, length } => {
            if !positive(radius) || !positive(length) {
                return Err(degenerate("cylinder", format!("radius {radius} and length {length} must be > 0")));
            }
            placement *= convert::y_to_z();
            (SharedShape::cylinder(0.5 * length, radius), None)
        }
        Geometry::Mesh { filename, resolved, scale } => {
            let Some(path) = resolved else {
                return Err(CollideError::MeshNotFound { link: c.link.clone(), filename: filename.clone() });
            };
            if !scale.iter().all(|&s| s != 0.0 && s.is_finite()) {
                return Err(degenerate(
                    "mesh",
                    format!("scale {} {} {}: each must be finite and non-zero", scale.x, scale.y, scale.z),
                ));
            }
            let key = (path.clone(), [scale.x, scale.y, scale.z].map(f64::to_bits));
            let (shape, info) = match hulls.get(&key) {
                Some(built) => built.clone(),
                None => {
                    let hull = mesh_hull(path, scale).map_err(|e: MeshError| e.for_link(&c.link))?;
                    let built = (SharedShape::new(hull.hull), hull.info);
                    hulls.insert(key, built.clone());
                    built
                }
            };
            (shape, Some(info))
        }
    };
    // parry's EPA indexes out of bounds on a box side of 1e308 m (issue 25): every shape and
    // its offset from the link within MAX_SHAPE_SIZE (a kilometre) before parry sees them.
    let radius = shape.compute_local_bounding_sphere().radius();
    let offset = placement.translation.vector.norm();
    if !(radius <= MAX_SHAPE_SIZE && offset <= MAX_SHAPE_SIZE) {
        let reason =
            format!("its bounding radius ({radius} m) and its offset ({offset} m) must be ≤ {MAX_SHAPE_SIZE} m");
        return Err(degenerate(c.geometry.kind(), reason));
    }
    Ok(LinkShape {
        link: c.link.clone(),
        frame: c.frame,
        name: c.name.clone(),
        origin: c.origin,
        placement,
        shape,
        geometry: c.geometry.clone(),
        mesh,
    })
}
