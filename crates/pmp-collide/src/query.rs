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
use crate::part::{CENTRE, Part};
use crate::support::COLD;
use crate::world::ShapeKind;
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

/// An obstacle placed in the world at one instant, with what the queries need of it.
pub(crate) struct PlacedObstacle<'a> {
    shape: &'a dyn Shape,
    /// For a half-space {x : n·x ≤ n·o}: (n, o), world.
    pub plane: Option<(Vector3<f64>, Point3<f64>)>,
    /// Bounding ball (world centre, radius); `None` for a half-space.
    pub bound: Option<(Point3<f64>, f64)>,
    /// For a ball: its centre (world) and radius.
    ball: Option<(Point3<f64>, f64)>,
    /// For a box: its half extents (its pose is `pose`).
    cuboid: Option<Vector3<f64>>,
    /// Whether its core is a polytope ([`crate::support::polytope`]).
    polytope: bool,
    pose: Pose,
    /// Its pose for parry, converted on the first query that needs it.
    parry_pose: OnceCell<ParryPose>,
}

impl<'a> PlacedObstacle<'a> {
    /// `obstacle` at time `t`.
    pub fn new(obstacle: &'a Obstacle, t: f64) -> Self {
        let pose = obstacle.pose_at(t);
        let origin = Point3::from(pose.translation.vector);
        let (mut plane, mut ball, mut cuboid, mut polytope) = (None, None, None, true);
        match obstacle.kind() {
            ShapeKind::HalfSpace(n) => plane = Some((pose.rotation * n, origin)),
            ShapeKind::Ball(radius) => ball = Some((origin, radius)),
            ShapeKind::Cuboid(half) => cuboid = Some(half),
            ShapeKind::Other { polytope: p } => polytope = p,
        }
        let bound = obstacle.bound().map(|(c, r)| (pose * c, r));
        let shape = &**obstacle.shape();
        Self { shape, plane, bound, ball, cuboid, polytope, pose, parry_pose: OnceCell::new() }
    }

    /// Its support map for GJK and how much to inflate it: a ball's centre and its radius, or
    /// the shape's own map.
    fn core(&self) -> Option<(&'a dyn SupportMap, f64)> {
        match self.ball {
            Some((_, radius)) => Some((&CENTRE as &dyn SupportMap, radius)),
            None => self.shape.as_support_map().map(|map| (map, 0.0)),
        }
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
    if a.exact
        && b.exact
        && let Some(c) = contact_capsule_capsule(&ca, &cb)
    {
        return (c.distance < horizon).then_some(c);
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

/// A part and an obstacle (not a half-space: see [`plane_contacts`]) whose bounding balls
/// the caller has found within `horizon` ([`balls_apart`]).
// Inlined: most of these pairs end at the capsule rejection, which then costs no call.
#[inline(always)]
pub(crate) fn contact_obstacle(
    a: &Part,
    pose_a: &Pose,
    b: &PlacedObstacle,
    horizon: f64,
    scratch: Scratch,
) -> Option<Contact> {
    let (c, r) = b.bound?;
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
    if a.exact {
        let capsule = a.capsule.transformed(pose_a);
        let closed = match (b.ball, b.cuboid) {
            (Some((center, radius)), _) => contact_capsule_ball(&capsule, &center, radius),
            (_, Some(half)) => contact_capsule_box(&capsule, &b.pose, &half),
            _ => None,
        };
        if let Some(c) = closed {
            return (c.distance < horizon).then_some(c);
        }
    }
    let wb = *b.parry_pose.get_or_init(|| pose_to_parry(&b.pose));
    let wa = pose_to_parry(&(pose_a * a.placement));
    let (warm, epa) = scratch.take();
    let contact = match (a.core(warm.vertex[0]), b.core()) {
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
/// Only polytopes are warm-started ([`crate::support::polytope`]): from the last direction GJK ends at once on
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
        if f > best.0 {
            // f is convex: past its minimum it only grows, piece after piece.
            break;
        }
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
mod tests;
