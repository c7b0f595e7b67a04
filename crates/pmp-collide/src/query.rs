//! The narrow phase: how close is a body's shape to another shape, within a horizon?
//!
//! Entry points, one per question, in the manner of parry's `query`:
//!
//! - [`contact`]`(a, pose_a, b, pose_b, horizon, scratch)`: the closest points of parts `a`
//!   and `b` (links' shapes at their link poses), the unit normal out of `a` toward `b` and the
//!   signed distance, or `None` when they are `horizon` or more apart. The pair fields and
//!   their clearance measurements ask it;
//! - [`contact_obstacle`]: the same for a part and an obstacle at an instant
//!   ([`PlacedObstacle`]), for the obstacle field;
//! - [`plane_contacts`]: a part against a half-space, one contact per cover ball.
//!
//! Underneath, in this order (each step only when the previous one leaves the pair in play):
//!
//! 1. **Rejection** by bounding volumes: the bounding balls, then the part's bounding capsule
//!    against the other's (a part) or its bounding ball (an obstacle);
//! 2. **closed forms** for exact capsules (balls are capsules of length 0): segment–segment
//!    between two parts, segment–point against a ball obstacle, segment–box against a box
//!    obstacle ([`contact_capsule_box`], penetrating too);
//! 3. **GJK on cores** (EPA when penetrating): balls are met by their centres and capsules by
//!    their axes, a radius further, and large hulls by a hill-climbing support map;
//! 4. parry's general `query::contact` for any other shape.
//!
//! The normal comes from the witness points when the shapes are separated (accurate to GJK's
//! tolerance on the distance, ~1e-9 m, where its last search direction is ~1e-4 off near
//! edges), else from parry ([`witness_normal`]).
//!
//! An obstacle is handed to parry first (parry 0.31.1's (support map, half-space) contact hands
//! the wrong relative pose to its (half-space, support map) kernel, which puts a floor on the
//! wrong side; this order is the one it gets right), its witness stays on its core (a ball's
//! centre), and only the part's witness is moved to the surface. Two parts go to parry in
//! their order, and both witnesses are moved along the first one's normal.
//!
//! A field's queries run in its workspace ([`Narrow`]): GJK starts from the pair's last
//! direction and a hull's climb from its last vertex, and EPA keeps its buffers, so that
//! nothing allocates after a field's first penetrating pair. Cold queries (clearances for
//! records, a workspace made elsewhere) start from scratch and allocate in EPA.

use std::cell::OnceCell;

use nalgebra::{Point3, Vector3};
use parry3d_f64::math::{Pose as ParryPose, Vector};
use parry3d_f64::query::details::closest_points_segment_segment;
use parry3d_f64::query::epa::EPA;
use parry3d_f64::query::gjk::{self, CsoPoint, GJKResult, VoronoiSimplex};
use parry3d_f64::query::{self as parry, ClosestPoints};
use parry3d_f64::shape::{Segment, Shape, SupportMap};
use pmp_chain::Pose;

use crate::convert::{point_from_parry, point_to_parry, pose_to_parry};
use crate::part::{CENTRE, Part, polytope};
use crate::support::COLD;
use crate::{BoundingCapsule, Obstacle};

/// The closest points of a part `a` and what it is measured against, `b` (another part or
/// an obstacle), within the horizon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Contact {
    /// The witness point on `a` (world).
    pub point_a: Point3<f64>,
    /// The witness point on `b` (world); on an obstacle's core (a ball obstacle's centre).
    pub point_b: Point3<f64>,
    /// Unit normal out of `a` toward `b` (world).
    pub normal: Vector3<f64>,
    /// Signed distance (m), negative when they penetrate.
    pub distance: f64,
}

/// What a pair's last query leaves for its next one (see [`Narrow`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Warm {
    /// GJK's last direction (out of the first shape toward the second, in the first's frame);
    /// zero when there is none.
    dir: Vector,
    /// The vertex each part's hull climb ended on ([`COLD`]: none).
    vertex: [u32; 2],
}

impl Default for Warm {
    fn default() -> Self {
        Self { dir: Vector::ZERO, vertex: [COLD; 2] }
    }
}

/// A collision field's narrow-phase scratch: one [`Warm`] per pair and one EPA. With it no
/// query allocates (EPA keeps its buffers), and each pair's GJK starts from its last
/// direction, its hull climbs from their last vertices: the body moves little between the
/// evaluations of a step, so a warm GJK needs a few iterations and a climb a few edges.
/// The answers are the same as cold ones to GJK's tolerance.
pub(crate) struct Narrow {
    warm: Vec<Warm>,
    spare: Warm,
    epa: EPA,
    /// The world centres of the body's parts' bounding balls at this evaluation, placed once
    /// for every obstacle they are culled against.
    centres: Vec<Point3<f64>>,
}

impl Narrow {
    /// Scratch for `pairs` pairs, numbered by the caller.
    pub fn new(pairs: usize) -> Self {
        Self { warm: vec![Warm::default(); pairs], spare: Warm::default(), epa: EPA::new(), centres: Vec::new() }
    }

    /// Places every part's bounding-ball centre in the world (allocation-free once sized).
    pub fn place(&mut self, centres: impl Iterator<Item = Point3<f64>>) {
        self.centres.clear();
        self.centres.extend(centres);
    }

    /// Part `i`'s bounding-ball centre, as [`place`](Self::place)d.
    pub fn centre(&self, i: usize) -> Point3<f64> {
        self.centres[i]
    }

    /// Pair `k`'s scratch, taken only when the pair passes the bounding volumes.
    pub fn pair(&mut self, k: usize) -> Scratch<'_> {
        Scratch { narrow: self, k }
    }
}

impl std::fmt::Debug for Narrow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Narrow({} pairs)", self.warm.len())
    }
}

/// One pair's share of a [`Narrow`].
pub(crate) struct Scratch<'a> {
    narrow: &'a mut Narrow,
    k: usize,
}

impl Scratch<'_> {
    /// The pair's warm start (a cold one past the pairs the scratch was made for) and EPA.
    fn take(&mut self) -> (&mut Warm, &mut EPA) {
        let Narrow { warm, spare, epa, .. } = &mut *self.narrow;
        match warm.get_mut(self.k) {
            Some(w) => (w, epa),
            None => {
                *spare = Warm::default();
                (spare, epa)
            }
        }
    }
}

/// The smallest clearance between a body and what it must keep away from (obstacles, its own
/// links, another body's links), with where it is.
#[derive(Debug, Clone, PartialEq)]
pub struct Clearance {
    /// Signed distance (m): negative when shapes penetrate.
    pub distance: f64,
    /// The body's link.
    pub link: String,
    /// The obstacle, or the other link.
    pub other: String,
}

/// The first of the smallest-`distance` items that `each` reports (for clearances).
pub(crate) fn closest<P: Copy>(each: impl FnOnce(&mut dyn FnMut(P)), distance: impl Fn(&P) -> f64) -> Option<P> {
    let mut best: Option<P> = None;
    each(&mut |p| {
        if best.as_ref().is_none_or(|b| distance(&p) < distance(b)) {
            best = Some(p);
        }
    });
    best
}

/// An obstacle at one instant, with what the queries need of it, computed once for all parts.
pub(crate) struct PlacedObstacle<'a> {
    shape: &'a dyn Shape,
    /// For a half-space {x : n·x ≤ n·o}: (n, o), world.
    pub plane: Option<(Vector3<f64>, Point3<f64>)>,
    /// Bounding ball (world centre, radius); `None` for a half-space.
    bound: Option<(Point3<f64>, f64)>,
    /// For a ball: its centre (world) and radius.
    ball: Option<(Point3<f64>, f64)>,
    /// For a box: its half extents (its pose is `pose`).
    cuboid: Option<Vector3<f64>>,
    /// Its support map for GJK and how much to inflate it: a ball's centre and its radius, or
    /// the shape's own map.
    core: Option<(&'a dyn SupportMap, f64)>,
    /// Whether its core is a polytope ([`polytope`]).
    polytope: bool,
    pose: Pose,
    /// Its pose for parry, converted on the first query that needs it.
    parry_pose: OnceCell<ParryPose>,
}

impl<'a> PlacedObstacle<'a> {
    /// `obstacle` at time `t`.
    pub fn new(obstacle: &'a Obstacle, t: f64) -> Self {
        let pose = obstacle.pose_at(t);
        let shape = &**obstacle.shape();
        let plane = shape.as_halfspace().map(|h| {
            let n = h.normal;
            (pose.rotation * Vector3::new(n.x, n.y, n.z), Point3::from(pose.translation.vector))
        });
        let bound = obstacle.bound().map(|(c, r)| (pose * c, r));
        let ball = shape.as_ball().map(|b| (Point3::from(pose.translation.vector), b.radius));
        let cuboid = shape.as_cuboid().map(|c| Vector3::new(c.half_extents.x, c.half_extents.y, c.half_extents.z));
        let core = shape.as_support_map().map(|map| match ball {
            Some((_, radius)) => (&CENTRE as &dyn SupportMap, radius),
            None => (map, 0.0),
        });
        let polytope = ball.is_some() || polytope(shape);
        Self { shape, plane, bound, ball, cuboid, core, polytope, pose, parry_pose: OnceCell::new() }
    }
}

/// Part `a` at `pose_a` against the half-space {x : n·x ≤ n·o}: calls `f(point, distance)` for
/// every cover ball closer than `horizon`. Each vertex (or cover ball) of the shape is a
/// contact of its own, so that a face pressed on a table feels a smooth sum of pushes instead
/// of one that jumps from corner to corner as the face tilts.
pub(crate) fn plane_contacts(
    a: &Part,
    pose_a: &Pose,
    (n, o): &(Vector3<f64>, Point3<f64>),
    horizon: f64,
    mut f: impl FnMut(Point3<f64>, f64),
) {
    if n.dot(&(pose_a * a.center - o)) - a.radius > horizon {
        return;
    }
    for cover in &a.cover {
        let c = pose_a * cover.center;
        let distance = n.dot(&(c - o)) - cover.radius;
        if distance < horizon {
            f(c - cover.radius * n, distance);
        }
    }
}

/// Whether two bounding balls (world centres, radii) are farther apart than `horizon`: the
/// first cull of every pair, by squared distances (no square root on the pairs it rejects).
#[inline(always)]
pub(crate) fn balls_apart(ca: &Point3<f64>, ra: f64, cb: &Point3<f64>, rb: f64, horizon: f64) -> bool {
    let reach = horizon + ra + rb;
    reach < 0.0 || (ca - cb).norm_squared() > reach * reach
}

/// The closest points of parts `a` at link pose `pose_a` and `b` at `pose_b` (of one body or
/// of two), if closer than `horizon` (see the [module](self) for how). The callers cull by
/// the bounding balls first ([`balls_apart`], on centres placed once per evaluation).
pub(crate) fn contact(
    a: &Part,
    pose_a: &Pose,
    b: &Part,
    pose_b: &Pose,
    horizon: f64,
    mut scratch: Scratch,
) -> Option<Contact> {
    let (ca, cb) = (a.capsule.transformed(pose_a), b.capsule.transformed(pose_b));
    if ca.distance_to(&cb) > horizon {
        return None;
    }
    // Balls, capsules and cylinders' sides in closed form (a cylinder's barrel only where its
    // surface is the cylinder's: `Part::on_side`).
    if let (Some(sa), Some(sb)) = (a.closed_capsule(), b.closed_capsule()) {
        let (sa, sb) = (sa.transformed(pose_a), sb.transformed(pose_b));
        if let Some(c) = contact_capsule_capsule(&sa, &sb)
            && a.on_side(&sa, &(c.point_a - sa.radius * c.normal), c.distance)
            && b.on_side(&sb, &(c.point_b + sb.radius * c.normal), c.distance)
        {
            return (c.distance < horizon).then_some(c);
        }
    }
    let (wa, wb) = (pose_to_parry(&(pose_a * a.placement)), pose_to_parry(&(pose_b * b.placement)));
    let (warm, epa) = scratch.take();
    let contact = match (a.core(warm.vertex[0]), b.core(warm.vertex[1])) {
        (Some((ma, ia)), Some((mb, ib))) => {
            let dir = (a.polytope && b.polytope).then_some(&mut warm.dir);
            let c = contact_cores(&wa, ma.map(), &wb, mb.map(), horizon + ia + ib, dir, epa);
            warm.vertex = [ma.vertex(), mb.vertex()];
            c.map(|mut c| {
                // Back from the cores to the surfaces.
                let n1 = c.normal1;
                c.point1 += n1 * ia;
                c.point2 -= n1 * ib;
                c.dist -= ia + ib;
                c
            })
        }
        _ => parry::contact(&wa, &*a.shape, &wb, &*b.shape, horizon).ok().flatten(),
    }?;
    let floor = 1e-6 * a.radius.min(b.radius);
    within(contact.point1, contact.point2, contact.dist, floor, contact.normal1, horizon)
}

/// A part, its bounding ball's centre in the world `centre_a`, and an obstacle (not a
/// half-space: see [`plane_contacts`]).
// Inlined: most pairs end at the two bounding-volume rejections, which then cost no call (a
// call per pair was a quarter of an obstacle field where nothing is near).
#[inline(always)]
pub(crate) fn contact_obstacle(
    a: &Part,
    pose_a: &Pose,
    centre_a: &Point3<f64>,
    b: &PlacedObstacle,
    horizon: f64,
    scratch: Scratch,
) -> Option<Contact> {
    let (c, r) = b.bound?;
    if balls_apart(centre_a, a.radius, &c, r, horizon) {
        return None;
    }
    // Squared distances against squared reaches: no square root on the pairs rejected here.
    let reach = horizon + r + a.capsule.radius;
    if reach < 0.0 || a.capsule.axis_distance_squared(&pose_a.inverse_transform_point(&c)) > reach * reach {
        return None;
    }
    narrow_part_obstacle(a, pose_a, b, horizon, scratch)
}

/// [`contact_obstacle`] past the bounding volumes: the closed form for a ball or a box, else
/// GJK.
#[inline(never)]
fn narrow_part_obstacle(
    a: &Part,
    pose_a: &Pose,
    b: &PlacedObstacle,
    horizon: f64,
    mut scratch: Scratch,
) -> Option<Contact> {
    if let Some(capsule) = a.closed_capsule() {
        let capsule = capsule.transformed(pose_a);
        let closed = match (b.ball, b.cuboid) {
            (Some((center, radius)), _) => contact_capsule_ball(&capsule, &center, radius),
            (_, Some(half)) => contact_capsule_box(&capsule, &b.pose, &half),
            _ => None,
        };
        if let Some(c) = closed
            && a.on_side(&capsule, &(c.point_a - capsule.radius * c.normal), c.distance)
        {
            return (c.distance < horizon).then_some(c);
        }
    }
    let wb = *b.parry_pose.get_or_init(|| pose_to_parry(&b.pose));
    let wa = pose_to_parry(&(pose_a * a.placement));
    let (warm, epa) = scratch.take();
    let contact = match (a.core(warm.vertex[0]), b.core) {
        (Some((ma, ia)), Some((mb, ib))) => {
            let inflate = ia + ib;
            let dir = (a.polytope && b.polytope).then_some(&mut warm.dir);
            let c = contact_cores(&wb, mb, &wa, ma.map(), horizon + inflate, dir, epa);
            warm.vertex[0] = ma.vertex();
            let mut c = c?;
            // From the part's core to its surface (normal2 points out of it).
            c.point2 += c.normal2 * ia;
            c.dist -= inflate;
            c
        }
        _ => parry::contact(&wb, b.shape, &wa, &*a.shape, horizon).ok().flatten()?,
    };
    within(contact.point2, contact.point1, contact.dist, 1e-6 * a.radius, contact.normal2, horizon)
}

/// GJK (EPA when penetrating) on two support maps at world poses `pos1`, `pos2`: their
/// contact within `prediction`, in the world. GJK starts from `dir` (out of the first toward
/// the second, in the first's frame; zero or `None`: along the line between the frames) and
/// leaves its last direction there; EPA works in `epa`'s buffers. As parry's
/// `contact_support_map_support_map`, warm-started and without allocating.
///
/// Only polytopes are warm-started ([`polytope`]): from the last direction GJK ends at once on
/// the same vertices, while on a curved core (a cylinder) it starts on nearly coincident
/// support points and converges slower than from the line between the frames (measured on
/// two Pandas' cylinders: 12 % slower).
fn contact_cores(
    pos1: &ParryPose,
    map1: &dyn SupportMap,
    pos2: &ParryPose,
    map2: &dyn SupportMap,
    prediction: f64,
    mut dir: Option<&mut Vector>,
    epa: &mut EPA,
) -> Option<parry::Contact> {
    let pos12 = pos1.inv_mul(pos2);
    let start = match dir.as_deref() {
        Some(d) if d.length_squared() > 0.0 => *d,
        _ => pos12.translation.try_normalize().unwrap_or(Vector::X),
    };
    let mut simplex = VoronoiSimplex::new();
    simplex.reset(CsoPoint::from_shapes(&pos12, map1, map2, start));
    let result = match gjk::closest_points(&pos12, map1, map2, prediction, true, &mut simplex) {
        GJKResult::Intersection => epa.closest_points(&pos12, map1, map2, &simplex),
        GJKResult::ClosestPoints(p1, p2, n) => Some((p1, p2, n)),
        GJKResult::NoIntersection(last) | GJKResult::Proximity(last) => {
            if let Some(d) = dir.as_deref_mut() {
                *d = last;
            }
            None
        }
    };
    let (point1, point2_1, normal1) = result?;
    if let Some(d) = dir {
        *d = normal1;
    }
    let dist = (point2_1 - point1).dot(normal1);
    let point2 = pos12.inverse_transform_point(point2_1);
    let normal2 = pos12.rotation.inverse() * -normal1;
    let mut c = parry::Contact::new(point1, point2, normal1, normal2, dist);
    c.transform_by_mut(pos1, pos2);
    Some(c)
}

/// The contact from the witness points `point_a` (on `a`) and `point_b`, if closer than
/// `horizon` and with a finite normal ([`witness_normal`]; `fallback` is parry's normal out
/// of `a`).
fn within(
    point_a: Vector,
    point_b: Vector,
    distance: f64,
    floor: f64,
    fallback: Vector,
    horizon: f64,
) -> Option<Contact> {
    let (point_a, point_b) = (point_from_parry(point_a), point_from_parry(point_b));
    let normal = witness_normal(&point_a, &point_b, distance, floor, fallback);
    (distance < horizon && normal.iter().all(|v| v.is_finite())).then_some(Contact {
        point_a,
        point_b,
        normal,
        distance,
    })
}

/// The unit normal from `from` toward `to`: their direction when the shapes are more than
/// `floor` apart, else (touching or penetrating) parry's `fallback`.
fn witness_normal(from: &Point3<f64>, to: &Point3<f64>, distance: f64, floor: f64, fallback: Vector) -> Vector3<f64> {
    let gap = to - from;
    if distance > floor && gap.norm() > 0.0 {
        gap.normalize()
    } else {
        Vector3::new(fallback.x, fallback.y, fallback.z)
    }
}

/// Two capsules (world), in closed form: `None` when their axes meet (no normal).
fn contact_capsule_capsule(a: &BoundingCapsule, b: &BoundingCapsule) -> Option<Contact> {
    let segment = |c: &BoundingCapsule| Segment::new(point_to_parry(&c.a), point_to_parry(&c.b));
    let ClosestPoints::WithinMargin(p, q) =
        closest_points_segment_segment(&ParryPose::IDENTITY, &segment(a), &segment(b), f64::MAX)
    else {
        return None;
    };
    let (p, q) = (point_from_parry(p), point_from_parry(q));
    let gap = (q - p).norm();
    let normal = (gap > 1e-12 * (1.0 + a.radius + b.radius)).then(|| (q - p) / gap)?;
    Some(Contact {
        point_a: p + a.radius * normal,
        point_b: q - b.radius * normal,
        normal,
        distance: gap - a.radius - b.radius,
    })
}

/// A capsule `a` and a ball (`center`, `radius`), world, in closed form: `None` when the
/// centre is on the axis (no normal). The ball's witness is its centre.
fn contact_capsule_ball(a: &BoundingCapsule, center: &Point3<f64>, radius: f64) -> Option<Contact> {
    let ab = a.b - a.a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 { ((center - a.a).dot(&ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    let axis = a.a + t * ab;
    let offset = center - axis;
    let gap = offset.norm();
    let normal = (gap > 1e-12 * (1.0 + a.radius)).then(|| offset / gap)?;
    Some(Contact { point_a: axis + a.radius * normal, point_b: *center, normal, distance: gap - a.radius - radius })
}

/// A capsule `a` (world) and a box of half extents `half` at `pose`, in closed form. The box's
/// witness is on its surface. A capsule whose axis stays outside the box but whose radius
/// reaches in is measured exactly too: its signed distance is the axis's distance less the
/// radius; one whose axis reaches into the box, by its deepest axis point ([`deepest_in_box`]).
///
/// In the box's frame the axis is p(t) = p₀ + t·d, t ∈ [0, 1], and its squared distance to the
/// box is f(t) = Σᵢ max(|pᵢ(t)| − hᵢ, 0)²: convex, and quadratic between the (at most six)
/// values of t where a coordinate crosses a face's plane. On each piece the coordinates
/// outside their slab are fixed, so f = Σ (p₀ᵢ + t dᵢ − sᵢ hᵢ)² and its minimiser is exact;
/// the smallest over the pieces is the distance. GJK converges to it only to its tolerance
/// (parry: ~1e-9 m, 2.4 µs a pair here).
fn contact_capsule_box(a: &BoundingCapsule, pose: &Pose, half: &Vector3<f64>) -> Option<Contact> {
    let p0 = pose.inverse_transform_point(&a.a).coords;
    let d = pose.inverse_transform_point(&a.b).coords - p0;
    // The piece boundaries: 0, 1 and every crossing of a face's plane inside (0, 1).
    let mut cuts = [0.0f64; 8];
    let mut n = 0;
    let mut push = |t: f64| {
        if t > 0.0 && t < 1.0 {
            cuts[n] = t;
            n += 1;
        }
    };
    for i in 0..3 {
        if d[i] != 0.0 {
            push((half[i] - p0[i]) / d[i]);
            push((-half[i] - p0[i]) / d[i]);
        }
    }
    let cuts = &mut cuts[..n];
    cuts.sort_unstable_by(f64::total_cmp);
    let outside = |p: &Vector3<f64>| -> Vector3<f64> { Vector3::from_fn(|i, _| p[i] - p[i].clamp(-half[i], half[i])) };
    let mut best = (f64::INFINITY, 0.0);
    let mut lo = 0.0;
    for hi in cuts.iter().copied().chain(std::iter::once(1.0)) {
        // The coordinates outside their slab on (lo, hi), from its middle: sᵢ hᵢ is the face.
        let mid = p0 + d * (0.5 * (lo + hi));
        let (mut qa, mut qb) = (0.0, 0.0);
        for i in 0..3 {
            if mid[i].abs() > half[i] {
                let face = half[i].copysign(mid[i]);
                qa += d[i] * d[i];
                qb += d[i] * (p0[i] - face);
            }
        }
        let t = if qa > 0.0 { (-qb / qa).clamp(lo, hi) } else { lo };
        let f = outside(&(p0 + d * t)).norm_squared();
        if f < best.0 {
            best = (f, t);
        }
        lo = hi;
    }
    let gap = best.0.sqrt();
    let (axis, on_box, normal_box, signed) = if gap > 1e-12 * (1.0 + a.radius) {
        let axis = p0 + d * best.1;
        let on_box = axis - outside(&axis);
        (axis, on_box, (on_box - axis) / gap, gap)
    } else {
        deepest_in_box(&p0, &d, half)?
    };
    let normal = pose.rotation * normal_box;
    let axis = pose * Point3::from(axis);
    Some(Contact {
        point_a: axis + a.radius * normal,
        point_b: pose * Point3::from(on_box),
        normal,
        distance: signed - a.radius,
    })
}

/// In a box's frame: the axis point, the box's point, the unit normal from the first toward
/// the second, and the signed distance of the axis (m).
type AxisContact = (Vector3<f64>, Vector3<f64>, Vector3<f64>, f64);

/// The axis p(t) = p₀ + t·d, t ∈ [0, 1], where it reaches into the box (half extents `half`,
/// box frame): its deepest point by the box's signed distance, the face point nearest it, the
/// normal out of the axis toward the box there (minus the face's outward normal: continuous
/// with the separated case at contact) and the signed distance (≤ 0).
///
/// Inside the box the signed distance is g(t) = maxᵢ (|pᵢ(t)| − hᵢ): the maximum of six lines
/// in t, convex and piecewise linear, so its minimum over [0, 1] is at an end or where two of
/// the lines cross. Less the radius, this is the axis's signed distance to the box rounded by
/// the radius (as when they are apart), not EPA's minimum translation (which moves the whole
/// capsule out, and may only be deeper): both are 0 at contact, and a barrier needs a
/// continuous depth and a direction out.
fn deepest_in_box(p0: &Vector3<f64>, d: &Vector3<f64>, half: &Vector3<f64>) -> Option<AxisContact> {
    let g = |t: f64| (0..3).map(|i| (p0[i] + t * d[i]).abs() - half[i]).fold(f64::NEG_INFINITY, f64::max);
    // Line k = 2i + side: side·pᵢ(t) − hᵢ = (side·p₀ᵢ − hᵢ) + t·side·dᵢ.
    let line = |k: usize| {
        let (i, side) = (k / 2, if k.is_multiple_of(2) { 1.0 } else { -1.0 });
        (side * p0[i] - half[i], side * d[i])
    };
    let mut best = (g(0.0), 0.0);
    let mut offer = |t: f64| {
        if (0.0..=1.0).contains(&t) {
            let v = g(t);
            if v < best.0 {
                best = (v, t);
            }
        }
    };
    offer(1.0);
    for k in 0..6 {
        for l in k + 1..6 {
            let ((ck, sk), (cl, sl)) = (line(k), line(l));
            if sk != sl {
                offer((cl - ck) / (sk - sl));
            }
        }
    }
    let (signed, t) = best;
    let p = p0 + d * t;
    let i = (0..3).max_by(|&i, &j| (p[i].abs() - half[i]).total_cmp(&(p[j].abs() - half[j])))?;
    let outward = Vector3::ith(i, 1.0f64.copysign(p[i]));
    let mut on_box = p;
    on_box[i] = half[i].copysign(p[i]);
    signed.is_finite().then_some((p, on_box, -outward, signed))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Translation3;
    use parry3d_f64::shape::{Capsule, Cuboid};

    /// The closed form over random capsules and boxes (up to 30 cm apart, some penetrating,
    /// some with the axis deep in the box) against two independent computations: a ternary
    /// search of the box's signed distance along the axis (convex in t: the signed distance of
    /// a convex set is convex; each value the exact point–box signed distance), to 1e-12 m; and
    /// parry's GJK and EPA. Separated, GJK stops at its tolerance (a few µm on rounded shapes
    /// here) and so may only be farther; with the axis inside, EPA's minimum translation moves
    /// the whole capsule out, so it may only be deeper. The witnesses are checked on their
    /// shapes and the distance apart (they need not be unique where the axis is parallel to a
    /// face).
    #[test]
    fn a_capsule_against_a_box_matches_parry() {
        let mut state = 7u64;
        let mut uniform = move |lo: f64, hi: f64| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
        };
        let (mut separated, mut inside) = (0, 0);
        for case in 0..3000 {
            let half = Vector3::new(uniform(0.02, 0.1), uniform(0.02, 0.1), uniform(0.02, 0.1));
            let axis = Vector3::new(uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-1.0, 1.0));
            let pose = Pose::from_parts(
                Translation3::new(uniform(-0.2, 0.2), uniform(-0.2, 0.2), uniform(-0.2, 0.2)),
                nalgebra::Rotation3::from_scaled_axis(axis),
            );
            // One case in four centred in or near the box, the axis reaching into it.
            let centre = if case % 4 == 0 {
                pose * Point3::from(half.map(|h| h * uniform(-1.2, 1.2)))
            } else {
                Point3::new(uniform(-0.4, 0.4), uniform(-0.4, 0.4), uniform(-0.4, 0.4))
            };
            let along = Vector3::new(uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-1.0, 1.0)) * uniform(0.0, 0.15);
            let capsule = BoundingCapsule { a: centre - along, b: centre + along, radius: uniform(0.01, 0.05) };
            let c = contact_capsule_box(&capsule, &pose, &half).expect("a closed form for every pair");
            let shape_a = Capsule::new(point_to_parry(&capsule.a), point_to_parry(&capsule.b), capsule.radius);
            let shape_b = Cuboid::new(Vector::new(half.x, half.y, half.z));
            let theirs =
                parry::contact(&ParryPose::IDENTITY, &shape_a, &pose_to_parry(&pose), &shape_b, 1.0).unwrap().unwrap();
            let (p0, p1) = (pose.inverse_transform_point(&capsule.a), pose.inverse_transform_point(&capsule.b));
            let signed = |t: f64| {
                let p = p0 + (p1 - p0) * t;
                let q = Vector3::from_fn(|i, _| p[i].abs() - half[i]);
                q.map(|v| v.max(0.0)).norm() + q.max().min(0.0)
            };
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..200 {
                let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
                if signed(m1) <= signed(m2) { hi = m2 } else { lo = m1 }
            }
            let reference = signed(0.5 * (lo + hi)) - capsule.radius;
            assert!((c.distance - reference).abs() <= 1e-12, "distance {} vs search {reference}", c.distance);
            if reference + capsule.radius > 0.0 {
                separated += 1;
                assert!(c.distance <= theirs.dist + 1e-9, "distance {} vs parry {}", c.distance, theirs.dist);
            } else {
                inside += 1;
                assert!(c.distance >= theirs.dist - 1e-9, "depth {} vs EPA {}", c.distance, theirs.dist);
            }
            assert!(((c.point_b - c.point_a).norm() - c.distance.abs()).abs() <= 1e-12, "witnesses the distance apart");
            assert!((c.normal.norm() - 1.0).abs() <= 1e-12);
            // The box's witness is on its surface; the capsule's on its own when they are
            // apart, and in it (the radius along the normal from the deepest axis point) when
            // the axis is in the box.
            let local = pose.inverse_transform_point(&c.point_b).coords;
            let on_face = (0..3).any(|i| (local[i].abs() - half[i]).abs() <= 1e-12);
            assert!(on_face && (0..3).all(|i| local[i].abs() <= half[i] + 1e-12), "box witness {local:?}");
            let ab = capsule.b - capsule.a;
            let t = ((c.point_a - capsule.a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
            let from_axis = (c.point_a - (capsule.a + t * ab)).norm();
            let on_capsule = (from_axis - capsule.radius).abs() <= 1e-9;
            let in_capsule = from_axis <= capsule.radius + 1e-9;
            assert!(
                if reference + capsule.radius > 0.0 { on_capsule } else { in_capsule },
                "capsule witness {from_axis}"
            );
        }
        assert!(separated > 1000 && inside > 300, "{separated} separated and {inside} inside cases");
    }

    /// A cylinder met on its side, in closed form: random pairs of a cylinder and a cylinder,
    /// a capsule or a ball (parts), and of a cylinder and a box obstacle. Whenever `contact` /
    /// `contact_obstacle` must take the barrel's closed form (apart, the axis witness strictly
    /// between the ends), its answer is checked on its own: each witness lies on its shape's
    /// surface (a cylinder's on its side), the distance apart. The barrel capsule contains the
    /// cylinder, so its distance is a lower bound of theirs; witnesses on the shapes at that
    /// distance make it exact. For a capsule or a ball it is also checked against an
    /// independent distance (a ternary search along the axis of the exact point–cylinder
    /// distance) to 1e-12 m, and for every shape it is never farther than parry's GJK on the
    /// shapes. Every other pair (rims, caps, penetrations) must get the answer of the GJK path,
    /// bit for bit.
    #[test]
    fn cylinders_met_on_their_side_in_closed_form() {
        use parry3d_f64::shape::SharedShape;
        let frame = pmp_chain::Model::paper_arm().frame_id("hand_tip").unwrap();
        let mut state = 11u64;
        let mut uniform = move |lo: f64, hi: f64| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
        };
        let pose = |uniform: &mut dyn FnMut(f64, f64) -> f64, spread: f64| {
            let axis = Vector3::new(uniform(-3.0, 3.0), uniform(-3.0, 3.0), uniform(-3.0, 3.0));
            let at = Translation3::new(uniform(-spread, spread), uniform(-spread, spread), uniform(-spread, spread));
            Pose::from_parts(at, nalgebra::Rotation3::from_scaled_axis(axis))
        };
        // On a shape's surface: a cylinder's side (radius r, |y| ≤ h in its frame), a ball's
        // or a capsule's surface, a box's faces.
        let on_shape = |shape: &SharedShape, at: &Pose, w: &Point3<f64>| -> bool {
            let l = at.inverse_transform_point(w);
            if let Some(c) = shape.as_cylinder() {
                ((l.x * l.x + l.z * l.z).sqrt() - c.radius).abs() <= 1e-12 && l.y.abs() <= c.half_height + 1e-12
            } else if let Some(b) = shape.as_ball() {
                (l.coords.norm() - b.radius).abs() <= 1e-12
            } else if let Some(c) = shape.as_capsule() {
                let (a, b) = (point_from_parry(c.segment.a), point_from_parry(c.segment.b));
                let t = ((l - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
                ((l - (a + t * (b - a))).norm() - c.radius).abs() <= 1e-12
            } else if let Some(q) = shape.as_cuboid() {
                let h = q.half_extents;
                let h = [h.x, h.y, h.z];
                (0..3).any(|i| (l[i].abs() - h[i]).abs() <= 1e-12) && (0..3).all(|i| l[i].abs() <= h[i] + 1e-12)
            } else {
                unreachable!("the test's shapes")
            }
        };
        let (mut closed, mut other) = (0, 0);
        for case in 0..2000 {
            let cylinder = SharedShape::cylinder(uniform(0.02, 0.2), uniform(0.01, 0.08));
            let b_shape = match case % 5 {
                0 | 1 => SharedShape::cylinder(uniform(0.02, 0.2), uniform(0.01, 0.08)),
                2 => SharedShape::capsule_y(uniform(0.02, 0.2), uniform(0.01, 0.08)),
                3 => SharedShape::ball(uniform(0.01, 0.08)),
                _ => SharedShape::cuboid(uniform(0.02, 0.1), uniform(0.02, 0.1), uniform(0.02, 0.1)),
            };
            let a = Part::new(frame, "a", Pose::identity(), cylinder.clone());
            let b = Part::new(frame, "b", Pose::identity(), b_shape.clone());
            let (pose_a, pose_b) = (pose(&mut uniform, 0.0), pose(&mut uniform, 0.4));
            let horizon = 10.0;
            let barrel = a.barrel.as_ref().unwrap().transformed(&pose_a);
            // What the closed form gives, and whether the queries must take it.
            let (ours, closed_form, taken) = if case % 5 < 4 {
                let sb = b.closed_capsule().unwrap().transformed(&pose_b);
                let c = contact_capsule_capsule(&barrel, &sb);
                let taken = c.as_ref().is_some_and(|c| {
                    a.on_side(&barrel, &(c.point_a - barrel.radius * c.normal), c.distance)
                        && b.on_side(&sb, &(c.point_b + sb.radius * c.normal), c.distance)
                });
                (contact(&a, &pose_a, &b, &pose_b, horizon, Narrow::new(0).pair(0)), c, taken)
            } else {
                let half = b_shape.as_cuboid().unwrap().half_extents;
                let half = Vector3::new(half.x, half.y, half.z);
                let mut world = crate::World::new();
                world.add(crate::Obstacle::cuboid("box", 2.0 * half, pose_b).unwrap()).unwrap();
                let placed = PlacedObstacle::new(&world.obstacles()[0], 0.0);
                let centre = pose_a * a.center;
                let c = contact_capsule_box(&barrel, &pose_b, &half);
                let taken =
                    c.as_ref().is_some_and(|c| a.on_side(&barrel, &(c.point_a - barrel.radius * c.normal), c.distance));
                (contact_obstacle(&a, &pose_a, &centre, &placed, horizon, Narrow::new(0).pair(0)), c, taken)
            };
            let ours = ours.expect("every pair is within the horizon");
            let (pa, pb) = (pose_to_parry(&pose_a), pose_to_parry(&pose_b));
            let theirs = if case % 5 == 4 {
                parry::contact(&pb, &*b_shape, &pa, &*cylinder, horizon).unwrap().unwrap().dist
            } else {
                parry::contact(&pa, &*cylinder, &pb, &*b_shape, horizon).unwrap().unwrap().dist
            };
            // Independent, for a capsule or a ball: its axis's distance to the cylinder (point
            // to cylinder in closed form, convex along the axis: a ternary search), less its
            // radius.
            let round = b_shape.as_capsule().map(|c| (c.radius, c.segment)).or(b_shape
                .as_ball()
                .map(|b| (b.radius, parry3d_f64::shape::Segment::new(Vector::ZERO, Vector::ZERO))));
            let reference = round.map(|(radius, axis)| {
                let cyl = cylinder.as_cylinder().unwrap();
                let (e0, e1) = (point_from_parry(axis.a), point_from_parry(axis.b));
                let to_cylinder = |t: f64| {
                    let l = pose_a.inverse_transform_point(&(pose_b * (e0 + (e1 - e0) * t)));
                    let radial = (l.x * l.x + l.z * l.z).sqrt() - cyl.radius;
                    let axial = l.y.abs() - cyl.half_height;
                    Vector3::new(radial.max(0.0), axial.max(0.0), 0.0).norm() + radial.max(axial).min(0.0)
                };
                let (mut lo, mut hi) = (0.0, 1.0);
                for _ in 0..200 {
                    let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
                    if to_cylinder(m1) <= to_cylinder(m2) { hi = m2 } else { lo = m1 }
                }
                to_cylinder(0.5 * (lo + hi)) - radius
            });
            if taken {
                closed += 1;
                let c = closed_form.unwrap();
                assert_eq!(
                    (ours.point_a, ours.point_b, ours.distance),
                    (c.point_a, c.point_b, c.distance),
                    "case {case}"
                );
                assert!(on_shape(&cylinder, &pose_a, &ours.point_a), "case {case}: cylinder witness");
                assert!(on_shape(&b_shape, &pose_b, &ours.point_b), "case {case}: the other witness");
                assert!(((ours.point_b - ours.point_a).norm() - ours.distance).abs() <= 1e-12, "case {case}");
                assert!(ours.distance <= theirs + 1e-12, "case {case}: {} farther than GJK's {theirs}", ours.distance);
                if let Some(reference) = reference {
                    assert!(
                        (ours.distance - reference).abs() <= 1e-12,
                        "case {case}: {} vs {reference}",
                        ours.distance
                    );
                }
            } else {
                other += 1;
                let mut gjk = a.clone();
                gjk.barrel = None;
                let path = if case % 5 < 4 {
                    contact(&gjk, &pose_a, &b, &pose_b, horizon, Narrow::new(0).pair(0))
                } else {
                    let half = b_shape.as_cuboid().unwrap().half_extents;
                    let mut world = crate::World::new();
                    let size = 2.0 * Vector3::new(half.x, half.y, half.z);
                    world.add(crate::Obstacle::cuboid("box", size, pose_b).unwrap()).unwrap();
                    let placed = PlacedObstacle::new(&world.obstacles()[0], 0.0);
                    let centre = pose_a * gjk.center;
                    contact_obstacle(&gjk, &pose_a, &centre, &placed, horizon, Narrow::new(0).pair(0))
                };
                let path = path.unwrap();
                assert_eq!((ours.point_a, ours.distance), (path.point_a, path.distance), "case {case}: GJK's answer");
            }
        }
        assert!(closed > 250 && other > 250, "{closed} in closed form, {other} by GJK");
    }
}
