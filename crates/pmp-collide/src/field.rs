//! The obstacle field: world obstacles push the links of a body away, through Jᵀ at the
//! witness point on the link.

use std::sync::Arc;

use nalgebra::{DMatrix, Matrix6xX, Point3, Vector3};
use parry3d_f64::query;
use parry3d_f64::shape::SupportMap;
use pmp_chain::FrameId;
use pmp_field::{Clock, Field, FieldError, FieldWork, State, StiffnessForms};

use crate::convert::{point_from_parry, pose_to_parry};
use crate::pairs::add_point_stiffness;
use crate::part::{CENTRE, Part};
use crate::{CollideError, CollisionModel, World};

/// The barrier of the collision fields, in the spirit of Eq. 10's range of motion: a
/// repulsion f(d) = k (d₀/d − 1)² at clearance 0 < d < d₀, zero beyond the influence distance
/// d₀. It is C¹ at d₀ (f and f′ vanish there) and grows like k (d₀/d)² as d → 0, so that no
/// finite attraction can press a link into an obstacle: its potential
/// U(d) = k [d₀²(1/d − 1/d₀) − 2 d₀ ln(d₀/d) + d₀ − d] (f = −U′) is unbounded.
///
/// The law is evaluated at max(d, 10⁻⁴ d₀): below that (and for penetrating shapes, d ≤ 0) the
/// force holds at its ceiling 10⁸ k (nearly 10⁸ k at 10⁻⁴ d₀), huge but finite, so that a
/// moving obstacle that jumps onto an arm gives a strong push instead of a non-finite torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Barrier {
    influence: f64,
    gain: f64,
}

/// The barrier law holds below this fraction of d₀ (see [`Barrier`]).
const FLOOR: f64 = 1e-4;

impl Barrier {
    /// d₀ = `influence` (m) and k = `gain`, both finite and positive.
    pub fn new(influence: f64, gain: f64) -> Result<Self, CollideError> {
        let bad = |reason: String| CollideError::BadField { field: "barrier".to_owned(), reason };
        if !(influence.is_finite() && influence > 0.0) {
            return Err(bad(format!("the influence distance {influence} must be finite and > 0")));
        }
        if !(gain.is_finite() && gain > 0.0) {
            return Err(bad(format!("the gain {gain} must be finite and > 0")));
        }
        Ok(Self { influence, gain })
    }

    /// d₀ (m).
    pub fn influence(&self) -> f64 {
        self.influence
    }

    /// k.
    pub fn gain(&self) -> f64 {
        self.gain
    }

    /// (f(d), −f′(d)): the repulsion at clearance `d` and its stiffness, both ≥ 0.
    pub fn force(&self, d: f64) -> (f64, f64) {
        let d0 = self.influence;
        if d >= d0 {
            return (0.0, 0.0);
        }
        let d = d.max(FLOOR * d0);
        let x = d0 / d - 1.0;
        (self.gain * x * x, 2.0 * self.gain * x * d0 / (d * d))
    }

    /// U(d), the potential of [`force`](Self::force) above the floor (f = −U′): 0 beyond d₀.
    pub fn potential(&self, d: f64) -> f64 {
        let d0 = self.influence;
        if d >= d0 {
            return 0.0;
        }
        self.gain * (d0 * d0 * (1.0 / d - 1.0 / d0) - 2.0 * d0 * (d0 / d).ln() + d0 - d)
    }
}

/// The closest points of a link shape and an obstacle, within the influence distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Proximity {
    /// The link's frame.
    pub frame: FrameId,
    /// Index of the obstacle in the [`World`].
    pub obstacle: usize,
    /// The witness point on the link (world).
    pub point: Point3<f64>,
    /// Unit normal at `point`, out of the link toward the obstacle (world).
    pub normal: Vector3<f64>,
    /// Signed clearance (m): negative when the shapes penetrate.
    pub distance: f64,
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

/// Keeps a body's links away from the obstacles of a [`World`]: for every (link shape,
/// obstacle) pair closer than d₀, a force f(d) ([`Barrier`]) along the separating normal acts
/// at the witness point on the link, τ = Jᵀ F at that point (Eq. 5).
///
/// **Half-spaces** (floors, table tops) are met by every vertex of a polyhedral shape (by the
/// end balls of a capsule, by the rim points of a cylinder's circumscribed polygons): each one
/// within d₀ is a contact with its own barrier. The potential is then smooth where a single
/// closest point would jump between corners, which would make an integrator chatter when a
/// face settles on the table.
///
/// **Broad phase.** Each shape and obstacle has a bounding ball, and each shape a bounding
/// capsule: a pair whose balls, then whose capsule and ball, are more than d₀ apart costs a
/// distance or two. Balls and capsules against ball obstacles are then measured in closed
/// form; every other pair goes to parry's query (GJK, or EPA for penetrating shapes: the one
/// case that allocates).
///
/// **Gating.** Bound to the reach's gate, the field is pure PMP superposition: Γ scales the
/// attraction and the repulsion alike, so their balance, and the path around the obstacle,
/// does not depend on Γ, and the gesture ends at its deadline where the two balance (on the
/// goal when the goal is free). Bound to a constant gate (`Gate::constant`) the repulsion acts
/// at its own rate while the attraction's Γ grows without bound toward the deadline: the
/// avoidance then weakens relative to the reach as the deadline nears, and the terminal
/// attractor can pull a link closer to an obstacle in the last instants, never into it (the
/// barrier is unbounded). A constant gate suits obstacles that must be avoided between
/// gestures too, when no terminal gate is open.
#[derive(Debug, Clone)]
pub struct ObstacleField {
    name: String,
    parts: Vec<Part>,
    world: Arc<World>,
    barrier: Barrier,
}

impl ObstacleField {
    /// Every collision shape of `model` (convex hulls for meshes) against `world`.
    pub fn new(model: &CollisionModel, world: Arc<World>, barrier: Barrier) -> Self {
        let parts = Part::shapes(model);
        Self { name: "obstacles".to_owned(), parts, world, barrier }
    }

    /// The bounding capsule of every link that has collision shapes, against `world`: a
    /// cheaper, more conservative proxy (see [`LinkGeometry::bounding_capsule`](crate::LinkGeometry::bounding_capsule)).
    pub fn capsules(model: &CollisionModel, world: Arc<World>, barrier: Barrier) -> Self {
        let parts = Part::capsules(model);
        Self { name: "obstacles".to_owned(), parts, world, barrier }
    }

    /// Keeps only the shapes of the links named in `links`; an unknown name is an error.
    pub fn only_links(mut self, links: &[&str]) -> Result<Self, CollideError> {
        if let Some(missing) = links.iter().find(|l| !self.parts.iter().any(|p| p.link == **l)) {
            return Err(CollideError::BadField {
                field: self.name,
                reason: format!("no collision shape on a link named `{missing}`"),
            });
        }
        self.parts.retain(|p| links.contains(&p.link.as_str()));
        Ok(self)
    }

    /// The same field under another name (for records and messages).
    pub fn named(mut self, name: &str) -> Self {
        name.clone_into(&mut self.name);
        self
    }

    /// The world it avoids.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Its barrier.
    pub fn barrier(&self) -> Barrier {
        self.barrier
    }

    /// Number of link shapes it keeps away.
    pub fn part_count(&self) -> usize {
        self.parts.len()
    }

    /// Calls `f` for every (shape, obstacle) pair closer than `horizon` at this state and time
    /// `t`, after the broad phase. The field itself uses `horizon` = d₀.
    pub fn for_each_proximity(&self, state: &State, t: f64, horizon: f64, mut f: impl FnMut(Proximity)) {
        for (index, obstacle) in self.world.obstacles().iter().enumerate() {
            let pose = obstacle.pose_at(t);
            let plane = obstacle.shape().as_halfspace().map(|h| {
                let n = h.normal;
                (pose.rotation * Vector3::new(n.x, n.y, n.z), Point3::from(pose.translation.vector))
            });
            let bound = obstacle.bound().map(|(c, r)| (pose * c, r));
            let ball = obstacle.shape().as_ball().map(|b| (Point3::from(pose.translation.vector), b.radius));
            let support_map = obstacle.shape().as_support_map();
            // Converted once per obstacle, and only if some pair needs parry.
            let mut parry_obstacle = None;
            for part in &self.parts {
                let frame_pose = state.data.frame_pose(part.frame);
                if let Some((n, o)) = plane {
                    part.plane_proximities(frame_pose, &n, &o, horizon, |point, distance| {
                        f(Proximity { frame: part.frame, obstacle: index, point, normal: -n, distance });
                    });
                    continue;
                }
                let Some((c, r)) = bound else { continue };
                // Broad phase: bounding balls, then the part's bounding capsule (both contain
                // what they bound, so a pair they keep apart by more than the horizon is).
                if (frame_pose * part.center - c).norm() - r - part.radius > horizon {
                    continue;
                }
                let local = frame_pose.inverse_transform_point(&c);
                if part.capsule.signed_distance(&local) - r > horizon {
                    continue;
                }
                if let (true, Some((center, radius))) = (part.exact, ball)
                    && let Some((point, normal, distance)) = part.ball_contact(frame_pose, &center, radius)
                {
                    if distance < horizon {
                        f(Proximity { frame: part.frame, obstacle: index, point, normal, distance });
                    }
                    continue;
                }
                let parry_obstacle = *parry_obstacle.get_or_insert_with(|| pose_to_parry(&pose));
                let world = pose_to_parry(&(frame_pose * part.placement));
                let mut report = |c: &query::Contact| {
                    let (point, other) = (point_from_parry(c.point2), point_from_parry(c.point1));
                    // Between separated shapes the witness points (accurate to GJK's tolerance
                    // on the distance, ~1e-9 m) give the normal better than GJK's last search
                    // direction (~1e-4 off near edges); touching or penetrating, parry's.
                    let gap = other - point;
                    let normal = if c.dist > 1e-6 * part.radius && gap.norm() > 0.0 {
                        gap.normalize()
                    } else {
                        Vector3::new(c.normal2.x, c.normal2.y, c.normal2.z)
                    };
                    if c.dist < horizon && normal.iter().all(|v| v.is_finite()) {
                        f(Proximity { frame: part.frame, obstacle: index, point, normal, distance: c.dist });
                    }
                };
                if let (Some((part_map, part_inflate)), Some(map)) = (part.support_map(), support_map) {
                    // GJK (EPA when penetrating) on the two support maps, the obstacle first as
                    // below. Balls are met by their centres and capsules by their axes, a radius
                    // further: GJK is exact on those cores, and a ball's surface witness would
                    // inherit its direction error.
                    let pos12 = parry_obstacle.inv_mul(&world);
                    let (map, obstacle_inflate): (&dyn SupportMap, f64) = match ball {
                        Some((_, radius)) => (&CENTRE, radius),
                        None => (map, 0.0),
                    };
                    let inflate = part_inflate + obstacle_inflate;
                    let contact =
                        query::details::contact_support_map_support_map(&pos12, map, part_map, horizon + inflate);
                    if let Some(mut c) = contact {
                        c.transform_by_mut(&parry_obstacle, &world);
                        // From the part's core to its surface (normal2 points out of it).
                        c.point2 += c.normal2 * part_inflate;
                        c.dist -= inflate;
                        report(&c);
                    }
                    continue;
                }
                // The obstacle goes first: parry 0.31.1's (support map, half-space) contact
                // hands the wrong relative pose to its (half-space, support map) kernel, which
                // puts a floor on the wrong side; this order is the one it gets right.
                if let Ok(Some(c)) = query::contact(&parry_obstacle, &**obstacle.shape(), &world, &*part.shape, horizon)
                {
                    report(&c);
                }
            }
        }
    }

    /// The smallest clearance between the body's shapes and the obstacles at this state and
    /// time `t`, over every pair (no influence cut-off), or `None` without shapes or
    /// obstacles. For records and reports, not for the step loop.
    pub fn clearance(&self, state: &State, t: f64) -> Option<Clearance> {
        let mut best: Option<Proximity> = None;
        self.for_each_proximity(state, t, f64::INFINITY, |p| {
            if best.is_none_or(|b| p.distance < b.distance) {
                best = Some(p);
            }
        });
        best.map(|p| Clearance {
            distance: p.distance,
            link: state.model.frame_name(p.frame).to_owned(),
            other: self.world.obstacles()[p.obstacle].name().to_owned(),
        })
    }
}

impl Field for ObstacleField {
    fn name(&self) -> &str {
        &self.name
    }
    fn stiffness_forms(&self) -> StiffnessForms {
        StiffnessForms::Products
    }

    fn add_torques(
        &self,
        state: &State,
        clock: &Clock,
        _work: &mut FieldWork,
        tau: &mut [f64],
    ) -> Result<(), FieldError> {
        self.for_each_proximity(state, clock.t, self.barrier.influence, |p| {
            let (f, _) = self.barrier.force(p.distance);
            // Away from the obstacle: −n, so that τ = Jᵀ F = f·∂d/∂q climbs the clearance.
            state.data.add_force_torques(state.model, p.frame, &p.point, &(-f * p.normal), tau);
        });
        Ok(())
    }

    fn add_stiffness(
        &self,
        state: &State,
        clock: &Clock,
        _work: &mut FieldWork,
        jacobian: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        // Gauss–Newton: H += κ g gᵀ with g = ∂d/∂q = −Jₚᵀ n and κ = −f′(d) ≥ 0 (symmetric PSD).
        self.for_each_proximity(state, clock.t, self.barrier.influence, |p| {
            let (_, kappa) = self.barrier.force(p.distance);
            add_point_stiffness(state, p.frame, &p.point, &p.normal, kappa, jacobian, h);
        });
    }

    fn add_stiffness_product(&self, state: &State, clock: &Clock, _work: &mut FieldWork, v: &[f64], out: &mut [f64]) {
        // H v = κ g (g·v) = Jᵀ (κ (n·J v) n): two O(n) passes per close pair.
        self.for_each_proximity(state, clock.t, self.barrier.influence, |p| {
            let (_, kappa) = self.barrier.force(p.distance);
            let rate = p.normal.dot(&state.data.point_velocity(state.model, p.frame, &p.point, v));
            state.data.add_force_torques(state.model, p.frame, &p.point, &(kappa * rate * p.normal), out);
        });
    }
}
