//! Bounding capsules: one cheap convex proxy per link.
//!
//! A capsule (a segment `a b` swept by a ball of `radius`) is convex, and its distance to a
//! point or to another capsule is a segment–point or segment–segment distance minus the radii:
//! 5 and 60 ns, against 1 to 5 µs for parry's GJK on a Panda link hull (`benches/collide.rs`). [`bounding_capsule`] fits one that
//! **contains** a set of balls; each shape contributes balls whose union's convex hull contains
//! it ([`cover_spheres`]), so the capsule contains the shape.

use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};
use parry3d_f64::math::Pose as ParryPose;
use parry3d_f64::query::ClosestPoints;
use parry3d_f64::query::details::closest_points_segment_segment;
use parry3d_f64::shape::{Capsule, Segment, Shape, SharedShape};
use pmp_chain::Pose;

use crate::convert::{point_from_parry, point_to_parry};

/// Points sampled on each rim of a cylinder by [`cover_spheres`]. The samples are the vertices
/// of the regular polygon *circumscribed* about the rim (distance r / cos(π/N) from the axis),
/// so their hull contains the cylinder and overshoots it by r (1/cos(π/N) − 1) ≈ 0.5 % of r.
pub const CYLINDER_RIM_POINTS: usize = 32;

/// A ball: a point with a radius (0 for a bare point).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: Point3<f64>,
    /// Radius, ≥ 0.
    pub radius: f64,
}

/// A capsule in a link's frame: every point within `radius` of the segment from `a` to `b`.
/// `a == b` makes it a ball.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundingCapsule {
    /// One end of the axis segment.
    pub a: Point3<f64>,
    /// The other end.
    pub b: Point3<f64>,
    /// Radius, ≥ 0.
    pub radius: f64,
}

impl BoundingCapsule {
    /// The capsule as a parry shape; its segment is already in the link frame, so its placement
    /// in the link is the identity.
    pub fn shape(&self) -> SharedShape {
        SharedShape::new(self.to_parry())
    }

    /// The capsule as a parry [`Capsule`] (link frame).
    pub fn to_parry(&self) -> Capsule {
        Capsule::new(point_to_parry(&self.a), point_to_parry(&self.b), self.radius)
    }

    /// Length of the axis segment |b − a|.
    pub fn length(&self) -> f64 {
        (self.b - self.a).norm()
    }

    /// Volume π r² |b − a| + 4/3 π r³.
    pub fn volume(&self) -> f64 {
        let r = self.radius;
        std::f64::consts::PI * r * r * (self.length() + 4.0 / 3.0 * r)
    }

    /// The same capsule expressed in another frame: `pose · a`, `pose · b` (e.g. the world, with
    /// the link's pose from forward kinematics).
    pub fn transformed(&self, pose: &Pose) -> BoundingCapsule {
        BoundingCapsule { a: pose * self.a, b: pose * self.b, radius: self.radius }
    }

    /// Distance between this capsule and `other`, both in one frame: the distance between
    /// their axis segments (closed form, parry's segment–segment) minus both radii. It is the
    /// exact distance between the surfaces when ≥ 0; negative when they overlap, then how deep
    /// the nearest points of the two axes lie inside each other (not the penetration depth).
    ///
    /// Prefer it to `parry3d_f64::query::distance` on two capsule shapes: that goes through
    /// GJK, which is 20× slower here and, on rounded shapes, accurate only to ≈ 10⁻⁴ relative.
    pub fn distance_to(&self, other: &BoundingCapsule) -> f64 {
        let segment = |c: &BoundingCapsule| Segment::new(point_to_parry(&c.a), point_to_parry(&c.b));
        let axes = match closest_points_segment_segment(&ParryPose::IDENTITY, &segment(self), &segment(other), f64::MAX)
        {
            ClosestPoints::WithinMargin(p, q) => (p - q).length(),
            _ => 0.0,
        };
        axes - self.radius - other.radius
    }

    /// Signed distance from `p` to the surface: negative inside.
    pub fn signed_distance(&self, p: &Point3<f64>) -> f64 {
        self.axis_distance_squared(p).sqrt() - self.radius
    }

    /// Squared distance from `p` to the axis segment.
    pub fn axis_distance_squared(&self, p: &Point3<f64>) -> f64 {
        let ab = self.b - self.a;
        let len2 = ab.norm_squared();
        let t = if len2 > 0.0 { ((p - self.a).dot(&ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
        (p - (self.a + t * ab)).norm_squared()
    }
}

/// Balls whose union's convex hull contains `shape` placed at `placement` (both in the link
/// frame), appended to `out`:
/// * ball → itself; capsule → its two end balls;
/// * cuboid → its 8 corners; convex polyhedron → its vertices (radius 0);
/// * cylinder → the vertices of the polygons circumscribed about its two rims,
///   [`CYLINDER_RIM_POINTS`] each (the cylinder is the hull of its rims, each rim lies inside
///   its polygon);
/// * any other parry shape → the 8 corners of its local bounding box.
pub fn cover_spheres(shape: &dyn Shape, placement: &Pose, out: &mut Vec<Sphere>) {
    let mut point = |p: Point3<f64>, radius: f64| out.push(Sphere { center: placement * p, radius });
    let corners = |h: Vector3<f64>| {
        (0..8).map(move |i| {
            let s = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
            Point3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z)
        })
    };
    if let Some(ball) = shape.as_ball() {
        point(Point3::origin(), ball.radius);
    } else if let Some(capsule) = shape.as_capsule() {
        point(point_from_parry(capsule.segment.a), capsule.radius);
        point(point_from_parry(capsule.segment.b), capsule.radius);
    } else if let Some(cuboid) = shape.as_cuboid() {
        let h = cuboid.half_extents;
        corners(Vector3::new(h.x, h.y, h.z)).for_each(|c| point(c, 0.0));
    } else if let Some(hull) = shape.as_convex_polyhedron() {
        hull.points().iter().for_each(|&v| point(point_from_parry(v), 0.0));
    } else if let Some(cylinder) = shape.as_cylinder() {
        // parry's cylinders lie along their local y axis.
        let n = CYLINDER_RIM_POINTS;
        let r = cylinder.radius / (std::f64::consts::PI / n as f64).cos();
        for k in 0..n {
            let (s, c) = (2.0 * std::f64::consts::PI * k as f64 / n as f64).sin_cos();
            for y in [-cylinder.half_height, cylinder.half_height] {
                point(Point3::new(r * c, y, r * s), 0.0);
            }
        }
    } else {
        let aabb = shape.compute_local_aabb();
        let (lo, hi) = (point_from_parry(aabb.mins), point_from_parry(aabb.maxs));
        let centre = nalgebra::center(&lo, &hi);
        corners(0.5 * (hi - lo)).for_each(|c| point(centre + c.coords, 0.0));
    }
}

/// A capsule that contains every ball of `spheres`, or `None` for no balls or a non-finite
/// one.
///
/// **Containment.** For any axis line m + t u, the capsule below contains every ball exactly
/// (up to round-off, ≈ 10⁻¹⁵ of the extent). Let tᵢ = (pᵢ − m)·u, ρᵢ the distance from the
/// centre pᵢ to the line, R = maxᵢ(ρᵢ + rᵢ):
/// * ball i lies inside the capsule of radius R on the segment [s₀, s₁] iff pᵢ is within
///   R − rᵢ of it, i.e. iff the distance from tᵢ to [s₀, s₁] is at most
///   hᵢ = √((R − rᵢ)² − ρᵢ²) (real, since R − rᵢ ≥ ρᵢ): iff s₀ ≤ tᵢ + hᵢ and s₁ ≥ tᵢ − hᵢ;
/// * so the shortest segment is s₀ = lo = minᵢ(tᵢ + hᵢ), s₁ = hi = maxᵢ(tᵢ − hᵢ) when lo ≤ hi;
///   when hi < lo, the point s = (lo + hi)/2 satisfies both conditions for every i
///   (tᵢ − hᵢ ≤ hi ≤ s ≤ lo ≤ tᵢ + hᵢ), so the ball of radius R about it contains every ball.
///
/// **Choice of the line** (only tightness depends on it). Directions: the three principal axes
/// of the centres' covariance, then a pattern search around the best one (turns of 0.25 rad,
/// halved down to 10⁻³ rad). For each direction the line passes through the centroid of the
/// centres or through the centre of the smallest circle around the balls projected on the plane
/// across it (approximated by Bădoiu–Clarkson iterations), whichever fits better. The capsule of least volume wins, against the balls about the
/// centroid and about the approximate smallest enclosing ball too, so the result is never
/// larger than the bounding ball about the centroid. It is exact for a single capsule or ball,
/// and not optimal in general.
pub fn bounding_capsule(spheres: &[Sphere]) -> Option<BoundingCapsule> {
    let finite = |s: &Sphere| s.center.coords.iter().all(|x| x.is_finite()) && s.radius.is_finite();
    if spheres.is_empty() || !spheres.iter().all(finite) {
        return None;
    }
    let spheres: Vec<Sphere> = spheres.iter().map(|s| Sphere { radius: s.radius.max(0.0), ..*s }).collect();
    let n = spheres.len() as f64;
    let c = Point3::from(spheres.iter().map(|s| s.center.coords).sum::<Vector3<f64>>() / n);
    let cov: Matrix3<f64> = spheres
        .iter()
        .map(|s| {
            let d = s.center - c;
            d * d.transpose()
        })
        .sum();
    let ball_about = |m: Point3<f64>| BoundingCapsule {
        a: m,
        b: m,
        radius: spheres.iter().map(|s| (s.center - m).norm() + s.radius).fold(0.0, f64::max),
    };
    let smaller = |x: BoundingCapsule, y: BoundingCapsule| if y.volume() < x.volume() { y } else { x };
    let mut best = smaller(ball_about(c), ball_about(enclosing_centre(&spheres, &c, None)));

    let axes = SymmetricEigen::new(cov).eigenvectors;
    // Through the centroid (exact for symmetric shapes) or the approximate centre of the
    // projections, whichever is smaller.
    let along = |u: &Vector3<f64>| {
        smaller(fit_along(&spheres, &c, u), fit_along(&spheres, &enclosing_centre(&spheres, &c, Some(u)), u))
    };
    let (mut u, mut fit) = axes
        .column_iter()
        .map(|u| u.normalize())
        .map(|u| (u, along(&u)))
        .fold(None, |b: Option<(Vector3<f64>, BoundingCapsule)>, (u, f)| match b {
            Some((_, bf)) if bf.volume() <= f.volume() => b,
            _ => Some((u, f)),
        })
        .expect("three axes");
    let mut step = 0.25;
    while step > 1e-3 {
        let (e1, e2) = perpendiculars(&u);
        let trial = [e1, -e1, e2, -e2]
            .iter()
            .map(|e| (u + step * e).normalize())
            .map(|v| (v, along(&v)))
            .find(|(_, f)| f.volume() < fit.volume());
        match trial {
            Some((v, f)) => (u, fit) = (v, f),
            None => step *= 0.5,
        }
    }
    best = smaller(best, fit);
    Some(best)
}

/// Two unit vectors completing `u` to an orthonormal basis.
fn perpendiculars(u: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let seed = if u.x.abs() < 0.6 { Vector3::x() } else { Vector3::y() };
    let e1 = u.cross(&seed).normalize();
    (e1, u.cross(&e1))
}

/// Approximate centre of the smallest ball (or, with `axis`, of the smallest circle in the
/// plane across the axis) containing every ball: Bădoiu–Clarkson iterations
/// m ← m + (f − m)/(k + 2) toward the farthest point f of the farthest ball, started at
/// `start` (the result stays on the plane through `start` across the axis). The error falls
/// as 1/k: 128 iterations are within about 1 % of the optimum, enough for a line whose
/// capsule is then fitted exactly.
fn enclosing_centre(spheres: &[Sphere], start: &Point3<f64>, axis: Option<&Vector3<f64>>) -> Point3<f64> {
    let flat = |v: Vector3<f64>| axis.map_or(v, |u| v - v.dot(u) * u);
    let mut m = *start;
    for k in 0..128 {
        let (far, _) = spheres
            .iter()
            .map(|s| (s, flat(s.center - m).norm() + s.radius))
            .fold((&spheres[0], f64::NEG_INFINITY), |best, x| if x.1 > best.1 { x } else { best });
        let d = flat(far.center - m);
        // The far side of the farthest ball; a ball centred on m (to round-off) has no
        // preferred side.
        let norm = d.norm();
        let reach = if norm > 1e-9 * far.radius { d * (1.0 + far.radius / norm) } else { d };
        m += reach / (k as f64 + 2.0);
    }
    m
}

/// The shortest capsule of least radius about the line m + t u that contains every ball (see
/// [`bounding_capsule`]).
fn fit_along(spheres: &[Sphere], m: &Point3<f64>, u: &Vector3<f64>) -> BoundingCapsule {
    let axial = |s: &Sphere| {
        let d = s.center - m;
        let t = d.dot(u);
        (t, (d - t * u).norm(), s.radius)
    };
    let radius = spheres.iter().map(axial).map(|(_, rho, r)| rho + r).fold(0.0, f64::max);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (t, rho, r) in spheres.iter().map(axial) {
        // max(0, ·): R − r ≥ ρ holds exactly, but not always after rounding.
        let h = ((radius - r).powi(2) - rho * rho).max(0.0).sqrt();
        lo = lo.min(t + h);
        hi = hi.max(t - h);
    }
    let (s0, s1) = if lo <= hi { (lo, hi) } else { (0.5 * (lo + hi), 0.5 * (lo + hi)) };
    BoundingCapsule { a: m + s0 * u, b: m + s1 * u, radius }
}
