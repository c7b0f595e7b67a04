//! # pmp-collide
//!
//! The collision geometry of a URDF robot as [parry3d](parry3d_f64) shapes, for obstacle and
//! self-collision distances.
//!
//! [`CollisionModel::from_robot`] turns every `<collision>` of a [`pmp_urdf::Robot`] into a
//! [`LinkShape`]: a parry [`SharedShape`] with its link's frame ([`pmp_chain::FrameId`]) and its
//! placement in that frame ([`pmp_chain::Pose`]). Boxes, spheres, capsules and cylinders map
//! to parry's exact primitives (cylinders turned from URDF's z axis to parry's y); a mesh
//! becomes the **convex hull** of its vertices, `scale` applied ([`mesh_hull`]; STL, COLLADA
//! and OBJ through `mesh-loader`). A mesh that is missing or unreadable is a [`CollideError`]
//! naming the link and the file, raised here and never when only the kinematics is loaded.
//!
//! [`LinkGeometry::bounding_capsule`] offers a cheap proxy per link: a capsule that contains
//! every shape of the link (or spans its joint origins when it has none), with point and
//! capsule distances in tens of nanoseconds.
//!
//! **Obstacles.** A [`World`] holds [`Obstacle`]s: balls, boxes, capsules, cylinders,
//! half-spaces (floors, table tops) and convex meshes, fixed or moving ([`Motion`]: constant
//! velocity, waypoints, or a user's [`ObstacleMotion`], e.g. a partner's hand tracked by a
//! sensor). An [`ObstacleField`] is a `pmp_field::Field` that keeps a body's shapes (or their
//! bounding capsules) away from them with a C¹ barrier ([`Barrier`]), pushing at the witness
//! point on each link through Jᵀ.
//!
//! **Measuring without forces.** [`ObstaclePairs`], [`SelfPairs`] (with MoveIt-style
//! exclusions) and [`BodyPairs`] are what the three fields watch, without their barrier:
//! clearances for records and reports come from them.
//!
//! **What lives where.** `model.rs`, `mesh.rs`, `capsule.rs`: the collision model (shapes per
//! link, hulls, bounding capsules). `world.rs`: obstacles. `part.rs`: a shape as the queries
//! see it. `query.rs`: the narrow phase, one entry point per question (`contact`,
//! `plane_contacts`), documented on one screen. `field.rs` (obstacles), `link_pairs.rs` and
//! `pairs.rs` (self and body–body): which pairs are watched, and the fields that turn the
//! answers into torques through `barrier.rs`'s law. `ground.rs`: where the feet touch the
//! ground ([`ground_contacts`]), the corners of a support polygon.
//!
//! The model is immutable, as Pinocchio's `GeometryModel`; world poses come from
//! [`pmp_chain::Data`] (`frame_pose · placement`), and [`convert`] turns them into parry poses.
//! parry is re-exported as [`parry3d_f64`] so that users need not depend on it.
//!
//! ```
//! use pmp_collide::{CollisionModel, convert, parry3d_f64::query::PointQuery};
//! use pmp_urdf::Robot;
//!
//! let urdf = r#"<robot name="post">
//!   <link name="base">
//!     <collision><origin xyz="0 0 0.5"/><geometry><cylinder radius="0.1" length="1"/></geometry></collision>
//!   </link>
//! </robot>"#;
//! let robot = Robot::from_urdf_str(urdf).unwrap();
//! let collision = CollisionModel::from_robot(&robot).unwrap();
//! let post = &collision.link_by_name("base").unwrap().shapes()[0];
//! assert_eq!(post.geometry().kind(), "cylinder");
//!
//! // The link sits at the world origin: a point 0.3 m beside the axis, at mid-height, is
//! // 0.2 m from the surface.
//! let pose = convert::pose_to_parry(post.placement());
//! let p = convert::point_to_parry(&nalgebra::Point3::new(0.3, 0.0, 0.5));
//! let d = post.shape().distance_to_point(&pose, p, true);
//! assert!((d - 0.2).abs() < 1e-12);
//!
//! // The bounding capsule contains the cylinder: its radius is the rim's (0.1 m) enlarged by
//! // the circumscribed-polygon factor 1/cos(π/32).
//! let capsule = collision.link_by_name("base").unwrap().bounding_capsule(0.05).unwrap();
//! assert!(capsule.radius >= 0.1 && capsule.radius < 0.1006);
//! ```

#![warn(missing_docs)]

mod barrier;
mod capsule;
pub mod convert;
mod error;
mod field;
mod ground;
mod link_pairs;
mod mesh;
mod model;
mod pairs;
mod part;
mod query;
mod support;
mod world;

pub use parry3d_f64;
pub use parry3d_f64::shape::SharedShape;

pub use barrier::Barrier;
pub use capsule::{BoundingCapsule, CYLINDER_RIM_POINTS, Sphere, bounding_capsule, cover_spheres};
pub use error::{CollideError, MeshError};
pub use field::{ObstacleField, ObstaclePairs, Proximity};
pub use ground::{foot_contacts, ground_contacts};
pub use link_pairs::{BodyPairs, ExcludedPair, Exclusion, PairProximity, SelfPairs};
pub use mesh::{MeshHull, MeshInfo, MeshVertices, load_mesh_vertices, mesh_hull};
pub use model::{CollisionModel, LinkGeometry, LinkShape};
pub use pairs::{BodyCollisionField, SelfCollisionField};
pub use query::Clearance;
pub use world::{MAX_SHAPE_SIZE, MIN_OBSTACLE_SIZE, Motion, Obstacle, ObstacleMotion, TriangleMesh, World};
