//! The obstacle field: world obstacles push the links of a body away, through Jᵀ at the
//! witness point on the link.

use std::sync::Arc;

use nalgebra::{DMatrix, Matrix6xX, Point3, Vector3};
use pmp_chain::FrameId;
use pmp_field::{Clock, Field, FieldError, FieldWork, Gating, State, StiffnessForms};

use crate::barrier::{Barrier, Nearest};
use crate::pairs::add_point_stiffness;
use crate::part::Part;
use crate::query::{Clearance, Narrow, PlacedObstacle, balls_apart, closest, contact_obstacle, plane_contacts};
use crate::{CollideError, CollisionModel, World};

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
/// distance or two. Balls and capsules against balls and boxes are then measured in closed
/// form; every other pair goes to GJK (EPA for penetrating shapes), warm-started in the
/// field's workspace from the same pair's last query, or to parry's general query.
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
    pairs: ObstaclePairs,
    barrier: Barrier,
}

impl ObstacleField {
    /// Every collision shape of `model` (convex hulls for meshes) against `world`.
    pub fn new(model: &CollisionModel, world: Arc<World>, barrier: Barrier) -> Self {
        Self { name: "obstacles".to_owned(), pairs: ObstaclePairs::new(model, world), barrier }
    }

    /// The bounding capsule of every link that has collision shapes, against `world`: a
    /// cheaper, more conservative proxy (see [`LinkGeometry::bounding_capsule`](crate::LinkGeometry::bounding_capsule)).
    pub fn capsules(model: &CollisionModel, world: Arc<World>, barrier: Barrier) -> Self {
        Self { name: "obstacles".to_owned(), pairs: ObstaclePairs::capsules(model, world), barrier }
    }

    /// Keeps only the shapes of the links named in `links`; an unknown name is an error.
    pub fn only_links(mut self, links: &[&str]) -> Result<Self, CollideError> {
        let parts = &mut self.pairs.parts;
        if let Some(missing) = links.iter().find(|l| !parts.iter().any(|p| p.link == **l)) {
            return Err(CollideError::BadField {
                field: self.name,
                reason: format!("no collision shape on a link named `{missing}`"),
            });
        }
        parts.retain(|p| links.contains(&p.link.as_str()));
        Ok(self)
    }

    /// The same field under another name (for records and messages).
    pub fn named(mut self, name: &str) -> Self {
        name.clone_into(&mut self.name);
        self
    }

    /// The world it avoids.
    pub fn world(&self) -> &World {
        &self.pairs.world
    }

    /// Its barrier.
    pub fn barrier(&self) -> Barrier {
        self.barrier
    }

    /// Number of link shapes it keeps away.
    pub fn part_count(&self) -> usize {
        self.pairs.parts.len()
    }

    /// Calls `f` for every (shape, obstacle) pair closer than `horizon` at this state and time
    /// `t` (see [`ObstaclePairs::for_each_proximity`]). The field itself uses `horizon` = d₀.
    pub fn for_each_proximity(&self, state: &State, t: f64, horizon: f64, f: impl FnMut(Proximity)) {
        self.pairs.for_each_proximity(state, t, horizon, f);
    }

    /// The smallest clearance between the body's shapes and the obstacles (see
    /// [`ObstaclePairs::clearance`]).
    pub fn clearance(&self, state: &State, t: f64) -> Option<Clearance> {
        self.pairs.clearance(state, t)
    }

    /// Its (shape, obstacle) pairs, without the barrier.
    pub fn pairs(&self) -> &ObstaclePairs {
        &self.pairs
    }

    /// Every proximity within d₀ at `state`, through `work`'s memo (the stiffness passes read
    /// those of the torques at the same state).
    fn each_proximity(&self, state: &State, clock: &Clock, work: &mut FieldWork, f: impl FnMut(Proximity)) {
        let mut cold = None;
        let Nearest { narrow, memo, .. } = Nearest::of(work, &mut cold);
        let find = |found: &mut dyn FnMut(Proximity)| {
            self.pairs.proximities(state, clock.t, self.barrier.influence, narrow, found)
        };
        memo.each(clock.t, &[state.q], find, f);
    }
}

/// What an [`ObstacleField`] measures, without its barrier: a body's shapes (or their
/// bounding capsules) against the obstacles of a [`World`], for clearances in records and
/// reports.
#[derive(Debug, Clone)]
pub struct ObstaclePairs {
    parts: Vec<Part>,
    world: Arc<World>,
}

impl ObstaclePairs {
    /// Every collision shape of `model` (convex hulls for meshes) against `world`.
    pub fn new(model: &CollisionModel, world: Arc<World>) -> Self {
        Self { parts: Part::shapes(model), world }
    }

    /// The bounding capsule of every link that has collision shapes, against `world`.
    pub fn capsules(model: &CollisionModel, world: Arc<World>) -> Self {
        Self { parts: Part::capsules(model), world }
    }

    /// The world it measures against.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Takes up (`carried`) or puts down the shapes on `frame` (see [`Field::carry`]); whether
    /// any changed. A shape put down is skipped until taken up again.
    pub fn carry(&mut self, frame: FrameId, carried: bool) -> bool {
        crate::part::carry(&mut self.parts, frame, carried)
    }

    /// Every shape carried again, as built.
    pub(crate) fn carry_all(&mut self) {
        self.parts.iter_mut().for_each(|p| p.carried = true);
    }

    /// Calls `f` for every (shape, obstacle) pair closer than `horizon` at this state and time
    /// `t`: the closest points of each pair (closed forms, GJK or parry's query, after the
    /// bounding-volume rejections), and one contact per cover ball against a half-space.
    pub fn for_each_proximity(&self, state: &State, t: f64, horizon: f64, f: impl FnMut(Proximity)) {
        self.proximities(state, t, horizon, &mut Narrow::new(0), f);
    }

    /// Its number of (shape, obstacle) pairs.
    pub(crate) fn pair_count(&self) -> usize {
        self.parts.len() * self.world.obstacles().len()
    }

    /// The most proximities one pass can report: one per pair, one per cover ball against a
    /// half-space.
    fn proximity_capacity(&self) -> usize {
        let covers: usize = self.parts.iter().map(|p| p.cover.len()).sum();
        let planes = self.world.obstacles().iter().filter(|o| o.bound().is_none()).count();
        self.pair_count() + planes * covers
    }

    /// [`for_each_proximity`](Self::for_each_proximity), the queries warm-started from and
    /// into `narrow` (pair k = obstacle × shapes + shape).
    pub(crate) fn proximities(
        &self,
        state: &State,
        t: f64,
        horizon: f64,
        narrow: &mut Narrow,
        mut f: impl FnMut(Proximity),
    ) {
        let parts = self.parts.len();
        narrow.place(self.parts.iter().map(|p| state.data.frame_pose(p.frame) * p.center));
        for (index, obstacle) in self.world.obstacles().iter().enumerate() {
            let placed = PlacedObstacle::new(obstacle, t);
            if let Some(plane) = &placed.plane {
                let normal = -plane.0;
                for part in self.parts.iter().filter(|p| p.carried) {
                    plane_contacts(part, state.data.frame_pose(part.frame), plane, horizon, |point, distance| {
                        f(Proximity { frame: part.frame, obstacle: index, point, normal, distance });
                    });
                }
                continue;
            }
            let Some((c, r)) = placed.bound else { continue };
            for (i, part) in self.parts.iter().enumerate() {
                // The first cull on the centres placed above: most pairs end here.
                // (A shape put down is skipped after the cull: most pairs never ask.)
                if balls_apart(&narrow.centre(i), part.radius, &c, r, horizon) || !part.carried {
                    continue;
                }
                let pose = state.data.frame_pose(part.frame);
                if let Some(c) = contact_obstacle(part, pose, &placed, horizon, narrow.pair(index * parts + i)) {
                    let (point, normal, distance) = (c.point_a, c.normal, c.distance);
                    f(Proximity { frame: part.frame, obstacle: index, point, normal, distance });
                }
            }
        }
    }

    /// The smallest clearance between the body's shapes and the obstacles at this state and
    /// time `t`, over every pair (no influence cut-off), or `None` without shapes or
    /// obstacles. For records and reports, not for the step loop.
    pub fn clearance(&self, state: &State, t: f64) -> Option<Clearance> {
        closest(|f| self.for_each_proximity(state, t, f64::INFINITY, f), |p| p.distance).map(|p| Clearance {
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
    fn gating(&self) -> Gating {
        Gating::Paced
    }
    fn make_work(&self, model: &pmp_chain::Model) -> FieldWork {
        let frames = self.pairs.parts.iter().map(|p| p.frame);
        Nearest::<Proximity>::work(frames, self.pairs.pair_count(), self.pairs.proximity_capacity(), 1 + model.dof())
    }
    fn hold(&self, _state: &State, work: &FieldWork) -> f64 {
        Nearest::<Proximity>::hold(work, &self.barrier)
    }
    fn stiffness_forms(&self) -> StiffnessForms {
        StiffnessForms::Products
    }
    fn carry(&mut self, frame: FrameId, carried: bool) -> bool {
        self.pairs.carry(frame, carried)
    }
    fn reset(&mut self) {
        self.pairs.carry_all();
    }

    fn add_torques(
        &self,
        state: &State,
        clock: &Clock,
        work: &mut FieldWork,
        tau: &mut [f64],
    ) -> Result<(), FieldError> {
        let mut nearest = f64::INFINITY;
        let mut cold = None;
        let Nearest { clearance, wrenches, narrow, memo } = Nearest::of(work, &mut cold);
        // A link's contacts are summed into one wrench (force, moment about the world origin)
        // and mapped by one Jᵀ walk per link, not one per contact.
        wrenches.iter_mut().for_each(|(_, f, m)| (*f, *m) = (Vector3::zeros(), Vector3::zeros()));
        let find = |found: &mut dyn FnMut(Proximity)| {
            self.pairs.proximities(state, clock.t, self.barrier.influence, narrow, found)
        };
        memo.each(clock.t, &[state.q], find, |p| {
            nearest = nearest.min(p.distance);
            let (f, _) = self.barrier.force(p.distance);
            // Away from the obstacle: −n, so that τ = Jᵀ F = f·∂d/∂q climbs the clearance.
            let force = -f * p.normal;
            match wrenches.iter_mut().find(|w| w.0 == p.frame) {
                Some((_, sum, moment)) => {
                    *sum += force;
                    *moment += p.point.coords.cross(&force);
                }
                None => state.data.add_force_torques(state.model, p.frame, &p.point, &force, tau),
            }
        });
        for (frame, force, moment) in wrenches.iter().filter(|w| w.1 != Vector3::zeros()) {
            state.data.add_wrench_torques(state.model, *frame, force, moment, tau);
        }
        *clearance = nearest;
        Ok(())
    }

    fn add_stiffness(
        &self,
        state: &State,
        clock: &Clock,
        work: &mut FieldWork,
        jacobian: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        // Gauss–Newton: H += κ g gᵀ with g = ∂d/∂q = −Jₚᵀ n and κ = −f′(d) ≥ 0 (symmetric PSD).
        self.each_proximity(state, clock, work, |p| {
            let (_, kappa) = self.barrier.force(p.distance);
            add_point_stiffness(state, p.frame, &p.point, &p.normal, kappa, jacobian, h);
        });
    }

    fn add_stiffness_product(&self, state: &State, clock: &Clock, work: &mut FieldWork, v: &[f64], out: &mut [f64]) {
        // H v = κ g (g·v) = Jᵀ (κ (n·J v) n): two O(n) passes per close pair.
        self.each_proximity(state, clock, work, |p| {
            let (_, kappa) = self.barrier.force(p.distance);
            let rate = p.normal.dot(&state.data.point_velocity(state.model, p.frame, &p.point, v));
            state.data.add_force_torques(state.model, p.frame, &p.point, &(kappa * rate * p.normal), out);
        });
    }
}
