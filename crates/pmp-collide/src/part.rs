//! A body's shape as the collision fields see it ([`Part`]), and the closest points of two of
//! them ([`pair_contact`]): for self-collision and between bodies.

use std::sync::Arc;

use nalgebra::{Point3, Vector3};
use parry3d_f64::math::Pose as ParryPose;
use parry3d_f64::query::details::closest_points_segment_segment;
use parry3d_f64::query::{self, ClosestPoints};
use parry3d_f64::shape::{Ball, Segment, SharedShape, SupportMap};
use pmp_chain::{FrameId, Pose};

use crate::convert::{point_from_parry, point_to_parry, pose_to_parry};
use crate::support::ClimbingHull;
use crate::{BoundingCapsule, CollisionModel, Sphere, bounding_capsule, cover_spheres};

/// A ball's centre, as a support map: a ball is met by its centre, a radius further (its
/// surface witness would inherit GJK's direction error, its centre does not).
pub(crate) const CENTRE: Ball = Ball { radius: 0.0 };

/// A shape of a body that a field keeps away from obstacles: a link's collision shape (or its
/// bounding capsule), placed in the link frame, with a bounding ball for the broad phase.
#[derive(Debug, Clone)]
pub(crate) struct Part {
    pub(crate) frame: FrameId,
    pub(crate) link: String,
    pub(crate) placement: Pose,
    pub(crate) shape: SharedShape,
    /// Bounding ball in the link frame.
    pub(crate) center: Point3<f64>,
    pub(crate) radius: f64,
    /// Balls in the link frame whose union's hull is the shape (its vertices for polyhedra):
    /// against a half-space, each is a contact of its own (see [`ObstacleField`]).
    pub(crate) cover: Vec<Sphere>,
    /// A capsule in the link frame that contains the shape: the second, tighter cull. When
    /// the shape *is* a ball or a capsule, `exact` says so, and distances to ball obstacles
    /// are taken in closed form from it.
    pub(crate) capsule: BoundingCapsule,
    pub(crate) exact: bool,
    /// For a large hull: its support map by hill climbing, shared by clones of the field.
    pub(crate) climber: Option<Arc<ClimbingHull>>,
    /// For a capsule: its axis, which GJK meets exactly (a polytope), a radius further.
    pub(crate) axis: Option<Segment>,
}

impl Part {
    pub(crate) fn new(frame: FrameId, link: &str, placement: Pose, shape: SharedShape) -> Self {
        let ball = shape.compute_local_bounding_sphere();
        let c = ball.center();
        let center = placement * Point3::new(c.x, c.y, c.z);
        let mut cover = Vec::new();
        cover_spheres(&*shape, &placement, &mut cover);
        // A ball or a capsule is its own bounding capsule, exactly.
        let own = match (shape.as_ball(), shape.as_capsule()) {
            (Some(b), _) => Some(BoundingCapsule {
                a: placement * Point3::origin(),
                b: placement * Point3::origin(),
                radius: b.radius,
            }),
            (_, Some(c)) => {
                let (a, b) = (point_from_parry(c.segment.a), point_from_parry(c.segment.b));
                Some(BoundingCapsule { a: placement * a, b: placement * b, radius: c.radius })
            }
            _ => None,
        };
        let exact = own.is_some();
        let fallback = BoundingCapsule { a: center, b: center, radius: ball.radius() };
        let capsule = own.or_else(|| bounding_capsule(&cover)).unwrap_or(fallback);
        let climber = shape.as_convex_polyhedron().and_then(ClimbingHull::new).map(Arc::new);
        let radius = ball.radius();
        let axis = shape.as_capsule().map(|c| c.segment);
        Self { frame, link: link.to_owned(), placement, shape, center, radius, cover, capsule, exact, climber, axis }
    }

    /// Against the half-space {x : n·x ≤ n·o}: calls `f(point, clearance)` for every cover ball
    /// closer than `horizon`. Each vertex (or cover ball) of the shape is a contact of its own,
    /// so that a face pressed on a table feels a smooth sum of pushes instead of one that jumps
    /// from corner to corner as the face tilts.
    pub(crate) fn plane_proximities(
        &self,
        frame_pose: &Pose,
        n: &Vector3<f64>,
        o: &Point3<f64>,
        horizon: f64,
        mut f: impl FnMut(Point3<f64>, f64),
    ) {
        if n.dot(&(frame_pose * self.center - o)) - self.radius > horizon {
            return;
        }
        for cover in &self.cover {
            let c = frame_pose * cover.center;
            let distance = n.dot(&(c - o)) - cover.radius;
            if distance < horizon {
                f(c - cover.radius * n, distance);
            }
        }
    }

    /// The closest points of this part, a ball or a capsule (`exact`), at `frame_pose` and a
    /// ball obstacle (`center`, `radius`, world), in closed form.
    pub(crate) fn ball_contact(
        &self,
        frame_pose: &Pose,
        center: &Point3<f64>,
        radius: f64,
    ) -> Option<(Point3<f64>, Vector3<f64>, f64)> {
        let (a, b) = (frame_pose * self.capsule.a, frame_pose * self.capsule.b);
        let ab = b - a;
        let len2 = ab.norm_squared();
        let t = if len2 > 0.0 { ((center - a).dot(&ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
        let axis = a + t * ab;
        let offset = center - axis;
        let gap = offset.norm();
        // A centre on the axis has no normal: let parry's general query decide.
        let normal = (gap > 1e-12 * (1.0 + self.capsule.radius)).then(|| offset / gap)?;
        Some((axis + self.capsule.radius * normal, normal, gap - self.capsule.radius - radius))
    }

    /// Every collision shape of `model` (convex hulls for meshes).
    pub(crate) fn shapes(model: &CollisionModel) -> Vec<Part> {
        model.shapes().map(|s| Part::new(s.frame(), s.link(), *s.placement(), s.shape().clone())).collect()
    }

    /// The bounding capsule of every link of `model` that has shapes.
    pub(crate) fn capsules(model: &CollisionModel) -> Vec<Part> {
        model
            .links()
            .iter()
            .filter(|l| !l.shapes().is_empty())
            .filter_map(|l| Some(Part::new(l.frame(), l.name(), Pose::identity(), l.bounding_capsule(0.0)?.shape())))
            .collect()
    }

    /// Its support map for GJK and how much to inflate it: a ball's centre or a capsule's axis
    /// and its radius (GJK converges exactly on points and segments, slowly on rounded
    /// shapes), a large hull's hill climber, or the shape's own map.
    pub(crate) fn support_map(&self) -> Option<(&dyn SupportMap, f64)> {
        if let Some(ball) = self.shape.as_ball() {
            return Some((&CENTRE, ball.radius));
        }
        if let (Some(axis), Some(c)) = (&self.axis, self.shape.as_capsule()) {
            return Some((axis, c.radius));
        }
        match &self.climber {
            Some(climber) => Some((&**climber, 0.0)),
            None => self.shape.as_support_map().map(|m| (m, 0.0)),
        }
    }
}

/// The closest points of two parts (of one body or of two), within `horizon`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PairContact {
    /// The witness point on the first part (world).
    pub point_a: Point3<f64>,
    /// The witness point on the second part (world).
    pub point_b: Point3<f64>,
    /// Unit normal out of the first part toward the second (world).
    pub normal: Vector3<f64>,
    /// Signed clearance (m), negative when they penetrate.
    pub distance: f64,
}

/// The closest points of part `a` at link pose `pose_a` and part `b` at `pose_b`, if closer
/// than `horizon`. Broad phase: bounding balls, then bounding capsules; balls and capsules
/// between themselves in closed form; everything else by parry's GJK (EPA when penetrating).
pub(crate) fn pair_contact(a: &Part, pose_a: &Pose, b: &Part, pose_b: &Pose, horizon: f64) -> Option<PairContact> {
    if (pose_a * a.center - pose_b * b.center).norm() - a.radius - b.radius > horizon {
        return None;
    }
    let (ca, cb) = (a.capsule.transformed(pose_a), b.capsule.transformed(pose_b));
    if ca.distance_to(&cb) > horizon {
        return None;
    }
    if a.exact
        && b.exact
        && let Some(c) = capsule_contact(&ca, &cb)
    {
        return (c.distance < horizon).then_some(c);
    }
    let (wa, wb) = (pose_to_parry(&(pose_a * a.placement)), pose_to_parry(&(pose_b * b.placement)));
    let contact = match (a.support_map(), b.support_map()) {
        (Some((ma, ia)), Some((mb, ib))) => {
            let pos12 = wa.inv_mul(&wb);
            query::details::contact_support_map_support_map(&pos12, ma, mb, horizon + ia + ib).map(|mut c| {
                c.transform_by_mut(&wa, &wb);
                // Back from the centres to the balls' surfaces.
                let n1 = c.normal1;
                c.point1 += n1 * ia;
                c.point2 -= n1 * ib;
                c.dist -= ia + ib;
                c
            })
        }
        _ => query::contact(&wa, &*a.shape, &wb, &*b.shape, horizon).ok().flatten(),
    }?;
    let (point_a, point_b) = (point_from_parry(contact.point1), point_from_parry(contact.point2));
    // Separated: the witness points give the normal better than GJK's last direction.
    let gap = point_b - point_a;
    let normal = if contact.dist > 1e-6 * a.radius.min(b.radius) && gap.norm() > 0.0 {
        gap.normalize()
    } else {
        Vector3::new(contact.normal1.x, contact.normal1.y, contact.normal1.z)
    };
    (contact.dist < horizon && normal.iter().all(|v| v.is_finite())).then_some(PairContact {
        point_a,
        point_b,
        normal,
        distance: contact.dist,
    })
}

/// Two capsules (world), in closed form: `None` when their axes meet (no normal).
fn capsule_contact(a: &BoundingCapsule, b: &BoundingCapsule) -> Option<PairContact> {
    let segment = |c: &BoundingCapsule| Segment::new(point_to_parry(&c.a), point_to_parry(&c.b));
    let ClosestPoints::WithinMargin(p, q) =
        closest_points_segment_segment(&ParryPose::IDENTITY, &segment(a), &segment(b), f64::MAX)
    else {
        return None;
    };
    let (p, q) = (point_from_parry(p), point_from_parry(q));
    let gap = (q - p).norm();
    let normal = (gap > 1e-12 * (1.0 + a.radius + b.radius)).then(|| (q - p) / gap)?;
    Some(PairContact {
        point_a: p + a.radius * normal,
        point_b: q - b.radius * normal,
        normal,
        distance: gap - a.radius - b.radius,
    })
}
