//! Shared test support: a seeded generator, fixtures, and closed-form geometry written
//! independently of parry.
#![allow(dead_code)]

use std::path::PathBuf;

use nalgebra::{Matrix3, Point3, Rotation3, Vector3};
use pmp_chain::Pose;

/// `tests/fixtures/<name>`.
pub fn fixture(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures")).join(name)
}

/// The Panda collision meshes shipped as fixtures.
pub const PANDA_MESHES: [&str; 10] =
    ["link0", "link1", "link2", "link3", "link4", "link5", "link6", "link7", "hand", "finger"];

/// The workspace's seeded test generator, so every run sees the same points.
pub use pmp_testkit::rng::SplitMix64 as Rng;

/// Vectors, points and rotations drawn from [`Rng`].
pub trait Draw {
    /// Each component uniform in [−half_width, half_width).
    fn vector(&mut self, half_width: f64) -> Vector3<f64>;

    /// A point with [`vector`](Self::vector)'s coordinates.
    fn point(&mut self, half_width: f64) -> Point3<f64> {
        Point3::from(self.vector(half_width))
    }

    /// Roll, pitch, yaw each uniform in (−π, π).
    fn rpy(&mut self) -> [f64; 3];
}

impl Draw for Rng {
    fn vector(&mut self, half_width: f64) -> Vector3<f64> {
        Vector3::from_fn(|_, _| self.uniform(-half_width, half_width))
    }

    fn rpy(&mut self) -> [f64; 3] {
        let pi = std::f64::consts::PI;
        [self.uniform(-pi, pi), self.uniform(-pi, pi), self.uniform(-pi, pi)]
    }
}

/// URDF's rpy (fixed axes x, then y, then z: R = Rz(yaw) Ry(pitch) Rx(roll)), written out from
/// the elementary matrices rather than through nalgebra's Euler helper.
pub fn rpy_matrix([r, p, y]: [f64; 3]) -> Matrix3<f64> {
    let (sr, cr) = r.sin_cos();
    let (sp, cp) = p.sin_cos();
    let (sy, cy) = y.sin_cos();
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cr, -sr, 0.0, sr, cr);
    let ry = Matrix3::new(cp, 0.0, sp, 0.0, 1.0, 0.0, -sp, 0.0, cp);
    let rz = Matrix3::new(cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0);
    rz * ry * rx
}

/// The pose with translation `xyz` and rotation `rpy` (URDF `<origin>`).
pub fn urdf_pose(xyz: Vector3<f64>, rpy: [f64; 3]) -> Pose {
    Pose::from_parts(xyz.into(), Rotation3::from_matrix_unchecked(rpy_matrix(rpy)))
}

/// `<origin xyz rpy>` text.
pub fn origin_xml(xyz: &Vector3<f64>, rpy: &[f64; 3]) -> String {
    format!(
        r#"<origin xyz="{:.17e} {:.17e} {:.17e}" rpy="{:.17e} {:.17e} {:.17e}"/>"#,
        xyz.x, xyz.y, xyz.z, rpy[0], rpy[1], rpy[2]
    )
}

/// Closest point of triangle abc to p (Ericson, *Real-Time Collision Detection*, §5.1.5:
/// Voronoi regions of the vertices, then of the edges, else the face).
pub fn closest_point_on_triangle(p: &Point3<f64>, a: &Point3<f64>, b: &Point3<f64>, c: &Point3<f64>) -> Point3<f64> {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

pub fn point_triangle_distance(p: &Point3<f64>, t: &[Point3<f64>; 3]) -> f64 {
    (p - closest_point_on_triangle(p, &t[0], &t[1], &t[2])).norm()
}

/// Length of the diagonal of a point set's bounding box.
pub fn diagonal(points: &[Point3<f64>]) -> f64 {
    let lo = points.iter().fold(Vector3::repeat(f64::INFINITY), |m, p| m.inf(&p.coords));
    let hi = points.iter().fold(Vector3::repeat(f64::NEG_INFINITY), |m, p| m.sup(&p.coords));
    (hi - lo).norm()
}
