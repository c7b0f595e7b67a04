//! # pmp-urdf
//!
//! URDF robots as [`pmp_chain::Model`]s. [`Robot::from_file`] / [`Robot::from_urdf_str`] read a
//! URDF (through urdf-rs, after a strict pass of our own), validate its structure with typed
//! errors that name the element ([`UrdfError`]), sort the joints parents first and build the
//! model of the whole tree, keeping the joint descriptions and every link's collision shapes.
//! [`Robot::chain`] and [`Robot::select`] cut out the part that moves (a base link and one or
//! several tips) as a new robot whose other joints are locked. [`RobotSource`] loads a robot by
//! the name `pmp`'s arguments, scenario files and Python give it (`builtin:paper-arm` or a URDF
//! path) and cuts its chain, with the rule that a built-in model has only its own base.
//!
//! What is read follows urdfdom, the parser behind ROS, Pinocchio, MoveIt and KDL, and is
//! stricter only where a file is wrong for kinematics:
//! * **Read:** revolute, continuous, prismatic and fixed joints, `<mimic>` (multiplier 1 and
//!   offset 0 by default), the default axis x, box / cylinder / capsule / sphere / mesh
//!   collisions, `package://` mesh names resolved without ROS ([`resolve_resource`]), xacro
//!   *output* (the `xmlns:xacro` declaration it keeps is not xacro input), URDF versions 1.0–1.2.
//! * **Mass properties:** each link's `<inertial>` (mass, origin xyz / rpy, ixx … izz; the
//!   tensor is turned from the origin's axes into the link's) is lumped into the moving body
//!   that carries the link ([`pmp_chain::Model::body_inertial`]): links on fixed joints, and in a
//!   [`Robot::select`] links on locked joints too (e.g. a Panda's fingers), so that
//!   [`pmp_chain::rnea`] on a chain gives what Pinocchio gives on the full robot with the other
//!   joints locked (`buildReducedModel`). Links fixed to the selection's base (those above it
//!   too, through the frozen joints) are its [`pmp_chain::Model::base_inertial`]: inverse dynamics
//!   ignores them, the centre of mass counts them.
//! * **Rate limits:** `<limit velocity effort>` of revolute, continuous and prismatic joints
//!   become [`pmp_chain::Variable::velocity_limit`] and [`pmp_chain::Variable::effort_limit`]. As in
//!   urdfdom, **a value of 0 (or an absent attribute) means "not given"** (`None`), not "cannot
//!   move"; a negative value is an error ([`UrdfError::BadRateLimit`]). A mimic joint's variable
//!   keeps its master's rate limits.
//! * **Read with a [`Warning`]** ([`Robot::warnings`], with element and line): defects in
//!   `<visual>` and `<material>` (which pmp never reads, so they cannot stop a load); a mimic on
//!   a fixed joint (it has no effect); a mimic whose master is missing, fixed or itself a mimic
//!   (dropped: its joint moves freely in [`Robot::model`], and a [`Robot::select`] that moves it
//!   is refused with [`UrdfError::BadMimic`]); `lower > upper`, pybullet's "no limit"; a
//!   repeated element that urdfdom reads once (a joint's second `<axis>`, `<origin>` or
//!   `<limit>`, a second shape in a `<geometry>`: the first counts, as in urdfdom); a collision
//!   `<mesh scale>` that is not three finite numbers (the kinematics load, and building that
//!   shape fails later, as building any shape of a missing mesh does); `quat_xyzw` in a URDF 1.0
//!   file (ignored, as urdfdom ignores it; URDF 1.1 and 1.2 apply it).
//! * **Refused with an error** that names the element: unexpanded xacro (`xacro:` elements,
//!   `${…}` / `$(…)`), a `version` that is not `major.minor` or not supported, floating /
//!   planar / spherical joints, malformed or non-finite numbers and vectors of the wrong length
//!   (with their line), duplicate names, unknown links, several roots, cycles.
//!
//! ```
//! use pmp_chain::Data;
//! use pmp_urdf::Robot;
//! let urdf = r#"<robot name="pendulum">
//!   <link name="base"/><link name="rod"/><link name="tip"/>
//!   <joint name="swing" type="continuous"><parent link="base"/><child link="rod"/>
//!     <axis xyz="0 1 0"/></joint>
//!   <joint name="tip_joint" type="fixed"><parent link="rod"/><child link="tip"/>
//!     <origin xyz="0 0 -1"/></joint>
//! </robot>"#;
//! let robot = Robot::from_urdf_str(urdf).unwrap();
//! let model = robot.model();
//! let mut data = Data::new(model);
//! data.update(model, &[std::f64::consts::FRAC_PI_2]).unwrap();
//! let tip = data.frame_position(model.frame_id("tip").unwrap());
//! assert!((tip - nalgebra::Point3::new(-1.0, 0.0, 0.0)).norm() < 1e-15);
//! ```

mod collision;
mod error;
mod package;
mod robot;
mod scan;
mod select;
mod source;
mod tree;
mod warning;

pub use collision::{Collision, Geometry};
pub use error::UrdfError;
pub use package::resolve_resource;
pub use robot::{Joint, JointType, Mimic, Robot};
pub use select::Selection;
pub use source::{BUILTINS, RobotChain, RobotSource};
pub use warning::Warning;
