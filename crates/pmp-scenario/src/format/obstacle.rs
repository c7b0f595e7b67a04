//! `[[obstacles]]`: shapes with a pose and an optional motion, shared by every body.

use serde::Deserialize;

/// `[[obstacles]]`: a named shape in the world, sizes in URDF conventions.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Its name in clearances and reports.
    pub name: String,
    /// `sphere`, `box`, `capsule`, `cylinder`, `plane` or `mesh`.
    pub shape: ShapeSpec,
    /// sphere, capsule, cylinder: radius (m).
    pub radius: Option<f64>,
    /// capsule, cylinder: length along the shape's z (m; a capsule's caps excluded).
    pub length: Option<f64>,
    /// box: full side lengths (m).
    pub size: Option<[f64; 3]>,
    /// plane: the outward normal; the solid is {x : normal·x ≤ offset}.
    pub normal: Option<[f64; 3]>,
    /// plane: offset along the normal (m).
    pub offset: Option<f64>,
    /// mesh: a mesh file (STL, COLLADA, OBJ), relative to the scenario; its convex hull is used.
    pub file: Option<String>,
    /// mesh: scale per axis (default 1 1 1).
    pub scale: Option<[f64; 3]>,
    /// Position of the shape's centre in the world (m), default the origin.
    pub translation: Option<[f64; 3]>,
    /// Orientation: an axis with an angle (deg), or a rotation matrix (rows).
    pub axis: Option<[f64; 3]>,
    /// The angle about `axis` (deg).
    pub angle_deg: Option<f64>,
    /// The rotation matrix (rows).
    pub matrix: Option<[[f64; 3]; 3]>,
    /// A constant velocity (m/s) from `t0` (s, default 0).
    pub velocity: Option<[f64; 3]>,
    /// When a `velocity` motion starts (s).
    pub t0: Option<f64>,
    /// Piecewise-linear positions [[t, x, y, z], …] (times increasing).
    pub waypoints: Option<Vec<[f64; 4]>>,
}

/// The shapes an obstacle may take.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ShapeSpec {
    /// A ball (`radius`).
    Sphere,
    /// A box (`size`: full side lengths).
    Box,
    /// A capsule along its z (`radius`, `length` without the caps).
    Capsule,
    /// A cylinder along its z (`radius`, `length`).
    Cylinder,
    /// A half-space {x : normal·x ≤ offset} (`normal`, `offset`).
    Plane,
    /// The convex hull of a mesh file (`file`, `scale`).
    Mesh,
}
