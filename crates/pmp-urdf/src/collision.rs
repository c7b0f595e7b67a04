//! Collision geometry kept beside the model, for obstacle and self-collision fields.

use std::path::PathBuf;

use nalgebra::Vector3;
use pmp_chain::{FrameId, Pose};

/// A collision shape, in the coordinates of its [`Collision::origin`] frame (URDF conventions:
/// cylinders and capsules along z, centred; boxes centred).
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// `<box size>`.
    Box {
        /// Full side lengths (m).
        size: Vector3<f64>,
    },
    /// `<cylinder>` along z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Full length (m).
        length: f64,
    },
    /// `<capsule>` along z: a cylinder of `length` capped by two hemispheres of `radius`.
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Length of the axis segment (m), the caps excluded.
        length: f64,
    },
    /// `<sphere>`.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A mesh file: `filename` as written in the URDF, `resolved` the file found on this machine
    /// (see [`resolve_resource`](crate::resolve_resource)), `None` when none was found.
    Mesh {
        /// The file name as written in the URDF.
        filename: String,
        /// The file found on this machine, if any.
        resolved: Option<PathBuf>,
        /// `<mesh scale>`, componentwise; NaN when the attribute is not three finite numbers
        /// (a [`Warning`](crate::Warning) says so): the kinematics load, a shape cannot be built.
        scale: Vector3<f64>,
    },
}

impl Geometry {
    /// The URDF element name: `box`, `cylinder`, `capsule`, `sphere` or `mesh`.
    pub fn kind(&self) -> &'static str {
        match self {
            Geometry::Box { .. } => "box",
            Geometry::Cylinder { .. } => "cylinder",
            Geometry::Capsule { .. } => "capsule",
            Geometry::Sphere { .. } => "sphere",
            Geometry::Mesh { .. } => "mesh",
        }
    }
}

/// One `<collision>` element of a link.
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    /// The link that carries it.
    pub link: String,
    /// That link's frame in the model.
    pub frame: FrameId,
    /// The element's `name` attribute, if any.
    pub name: Option<String>,
    /// Link frame → geometry frame.
    pub origin: Pose,
    /// The shape, in the `origin` frame.
    pub geometry: Geometry,
}
