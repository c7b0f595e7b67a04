//! A body's shape as the collision fields see it ([`Part`]): a link's shape with what the
//! queries ([`crate::query`]) need of it, computed once.

use std::sync::Arc;

use nalgebra::Point3;
use parry3d_f64::shape::{Ball, Segment, SharedShape, SupportMap};
use pmp_chain::{FrameId, Pose};

use crate::convert::point_from_parry;
use crate::support::{COLD, ClimbingHull, Hinted, polytope};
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
    /// against a half-space, each is a contact of its own (see [`crate::ObstacleField`]).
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
    /// Whether its core for GJK is a polytope (see [`polytope`]).
    pub(crate) polytope: bool,
    /// Whether the body holds it now: a tool's shape before it is taken up or after it is let
    /// go is skipped by every query ([`carry`]).
    pub(crate) carried: bool,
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
        let polytope = exact || polytope(&*shape);
        let link = link.to_owned();
        Self {
            frame,
            link,
            placement,
            shape,
            center,
            radius,
            cover,
            capsule,
            exact,
            climber,
            axis,
            polytope,
            carried: true,
        }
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

    /// Its core for GJK and how much to inflate it: a ball's centre or a capsule's axis and
    /// its radius (GJK converges exactly on points and segments, slowly on rounded shapes), a
    /// large hull's hill climber starting at vertex `from` ([`COLD`]: its best fixed start),
    /// or the shape's own map.
    pub(crate) fn core(&self, from: u32) -> Option<(Core<'_>, f64)> {
        if let Some(ball) = self.shape.as_ball() {
            return Some((Core::Map(&CENTRE), ball.radius));
        }
        if let (Some(axis), Some(c)) = (&self.axis, self.shape.as_capsule()) {
            return Some((Core::Map(axis), c.radius));
        }
        match &self.climber {
            Some(climber) => Some((Core::Climb(Hinted::new(climber, from)), 0.0)),
            None => self.shape.as_support_map().map(|map| (Core::Map(map), 0.0)),
        }
    }
}

/// Takes up (`carried`) or puts down every part on `frame`; whether any changed.
pub(crate) fn carry(parts: &mut [Part], frame: FrameId, carried: bool) -> bool {
    let mut changed = false;
    for part in parts.iter_mut().filter(|p| p.frame == frame && p.carried != carried) {
        part.carried = carried;
        changed = true;
    }
    changed
}

/// A part's core for GJK: a hull climbed from a remembered vertex, or another support map.
pub(crate) enum Core<'a> {
    Climb(Hinted<'a>),
    Map(&'a dyn SupportMap),
}

impl Core<'_> {
    pub(crate) fn map(&self) -> &dyn SupportMap {
        match self {
            Core::Climb(hinted) => hinted,
            Core::Map(map) => *map,
        }
    }

    /// The vertex the last climb ended on ([`COLD`] for other maps).
    pub(crate) fn vertex(&self) -> u32 {
        match self {
            Core::Climb(hinted) => hinted.at.get(),
            Core::Map(_) => COLD,
        }
    }
}
