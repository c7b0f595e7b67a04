//! Which link pairs are measured, and their closest points: within one body ([`SelfPairs`],
//! with the exclusions of MoveIt's SRDF) and between two bodies ([`BodyPairs`]). The collision
//! fields ([`SelfCollisionField`](crate::SelfCollisionField),
//! [`BodyCollisionField`](crate::BodyCollisionField)) add a barrier to them; the clearance
//! measurements of records use them as they are.

use nalgebra::{Point3, Vector3};
use pmp_chain::{Data, FrameId, Model};
use pmp_field::{Side, State};

use crate::part::Part;
use crate::query::{Clearance, Contact, Narrow, balls_apart, closest, contact};
use crate::{CollideError, CollisionModel};

/// Two link shapes closer than the horizon: the closest points and the normal between them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairProximity {
    /// The first link's frame (of the body, or of body `a`).
    pub frame_a: FrameId,
    /// The second link's frame (of the same body, or of body `b`).
    pub frame_b: FrameId,
    /// The witness point on the first link (world).
    pub point_a: Point3<f64>,
    /// The witness point on the second link (world).
    pub point_b: Point3<f64>,
    /// Unit normal out of the first link toward the second (world).
    pub normal: Vector3<f64>,
    /// Signed clearance (m): negative when the shapes penetrate.
    pub distance: f64,
}

impl PairProximity {
    fn new(frame_a: FrameId, frame_b: FrameId, c: &Contact) -> Self {
        let (point_a, point_b, normal, distance) = (c.point_a, c.point_b, c.normal, c.distance);
        Self { frame_a, frame_b, point_a, point_b, normal, distance }
    }
}

/// Why a self-collision field leaves a pair of links out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exclusion {
    /// No moving joint between them: their distance never changes.
    Rigid,
    /// One moving joint between them: neighbours, whose shapes usually overlap at the joint.
    Adjacent,
    /// Their shapes touch or overlap at the reference posture (MoveIt's "default" rule).
    InContact,
    /// The user allowed the pair to touch.
    Allowed,
}

/// A pair of links a self-collision field leaves out, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExcludedPair {
    /// One link.
    pub a: String,
    /// The other.
    pub b: String,
    /// Why.
    pub reason: Exclusion,
}

/// Two shapes count as in contact at the reference posture below this clearance (m).
const CONTACT: f64 = 1e-6;

/// The watched pairs of a body's link shapes: every pair of links with shapes, except (as
/// MoveIt's SRDF `disable_collisions`) rigidly attached links, adjacent links (one moving joint
/// apart), pairs already in contact at a reference posture, and pairs the user allows
/// ([`allow`](Self::allow)); [`excluded`](Self::excluded) lists them with the reason.
#[derive(Debug, Clone)]
pub struct SelfPairs {
    parts: Vec<Part>,
    /// Watched pairs of parts (indices into `parts`).
    pairs: Vec<(usize, usize)>,
    excluded: Vec<ExcludedPair>,
}

impl SelfPairs {
    /// Every collision shape of `collision` (the shapes of `model`, the body's kinematics),
    /// with pairs in contact at posture `reference` left out.
    pub fn new(collision: &CollisionModel, model: &Model, reference: &[f64]) -> Result<Self, CollideError> {
        Self::build(Part::shapes(collision), model, reference)
    }

    /// The same with each link's bounding capsule for its shapes: cheaper, more conservative.
    pub fn capsules(collision: &CollisionModel, model: &Model, reference: &[f64]) -> Result<Self, CollideError> {
        Self::build(Part::capsules(collision), model, reference)
    }

    fn build(parts: Vec<Part>, model: &Model, reference: &[f64]) -> Result<Self, CollideError> {
        let mut data = Data::new(model);
        data.update(model, reference).map_err(|e| CollideError::BadField {
            field: "self_collision".into(),
            reason: format!("reference posture: {e}"),
        })?;
        let mut frames: Vec<FrameId> = parts.iter().map(|p| p.frame).collect();
        frames.dedup();
        let of = |frame: FrameId| parts.iter().enumerate().filter(move |(_, p)| p.frame == frame).map(|(i, _)| i);
        let (mut pairs, mut excluded) = (Vec::new(), Vec::new());
        for (i, &fa) in frames.iter().enumerate() {
            for &fb in &frames[i + 1..] {
                let touching = || {
                    of(fa).any(|ia| {
                        of(fb).any(|ib| {
                            let (a, b) = (&parts[ia], &parts[ib]);
                            let (pa, pb) = (data.frame_pose(fa), data.frame_pose(fb));
                            contact(a, pa, b, pb, CONTACT, Narrow::new(0).pair(0)).is_some()
                        })
                    })
                };
                let reason = match model.joints_between(fa, fb) {
                    0 => Some(Exclusion::Rigid),
                    1 => Some(Exclusion::Adjacent),
                    _ if touching() => Some(Exclusion::InContact),
                    _ => None,
                };
                match reason {
                    Some(reason) => excluded.push(ExcludedPair {
                        a: model.frame_name(fa).to_owned(),
                        b: model.frame_name(fb).to_owned(),
                        reason,
                    }),
                    None => pairs.extend(of(fa).flat_map(|ia| of(fb).map(move |ib| (ia, ib)))),
                }
            }
        }
        Ok(Self { parts, pairs, excluded })
    }

    /// Leaves out the pairs of links named in `allowed` (either order): they may touch. A name
    /// that is not a link with shapes is an error.
    pub fn allow(self, allowed: &[(&str, &str)]) -> Result<Self, CollideError> {
        self.allow_for("self_collision", allowed)
    }

    /// [`allow`](Self::allow), with errors naming `field`.
    pub(crate) fn allow_for(mut self, field: &str, allowed: &[(&str, &str)]) -> Result<Self, CollideError> {
        for &(a, b) in allowed {
            for link in [a, b] {
                if !self.parts.iter().any(|p| p.link == link) {
                    return Err(CollideError::BadField {
                        field: field.to_owned(),
                        reason: format!("allowed pair ({a}, {b}): no collision shape on a link named `{link}`"),
                    });
                }
            }
            let parts = &self.parts;
            let is = |(i, j): &(usize, usize)| {
                let (x, y) = (parts[*i].link.as_str(), parts[*j].link.as_str());
                (x, y) == (a, b) || (x, y) == (b, a)
            };
            if self.pairs.iter().any(is) {
                self.pairs.retain(|p| !is(p));
                let reason = Exclusion::Allowed;
                self.excluded.push(ExcludedPair { a: a.to_owned(), b: b.to_owned(), reason });
            }
        }
        Ok(self)
    }

    /// The watched pairs of links (each once, whatever their number of shapes).
    pub fn link_pairs(&self) -> Vec<(&str, &str)> {
        let mut pairs: Vec<(&str, &str)> =
            self.pairs.iter().map(|&(i, j)| (self.parts[i].link.as_str(), self.parts[j].link.as_str())).collect();
        pairs.dedup();
        pairs
    }

    /// The pairs left out, with the reason.
    pub fn excluded(&self) -> &[ExcludedPair] {
        &self.excluded
    }

    /// Takes up (`carried`) or puts down the shapes on `frame` (a tool; see
    /// [`Field::carry`](pmp_field::Field::carry)); whether any changed.
    pub fn carry(&mut self, frame: FrameId, carried: bool) -> bool {
        crate::part::carry(&mut self.parts, frame, carried)
    }

    /// Every shape carried again, as built.
    pub(crate) fn carry_all(&mut self) {
        self.parts.iter_mut().for_each(|p| p.carried = true);
    }

    /// Calls `f` for every watched pair of shapes closer than `horizon` at this state.
    pub fn for_each_proximity(&self, state: &State, horizon: f64, f: impl FnMut(PairProximity)) {
        self.proximities(state, horizon, &mut Narrow::new(0), f);
    }

    /// Its number of watched pairs of shapes.
    pub(crate) fn pair_count(&self) -> usize {
        self.pairs.len()
    }

    /// [`for_each_proximity`](Self::for_each_proximity), the queries warm-started from and
    /// into `narrow` (pair k = the k-th watched pair).
    pub(crate) fn proximities(
        &self,
        state: &State,
        horizon: f64,
        narrow: &mut Narrow,
        mut f: impl FnMut(PairProximity),
    ) {
        narrow.place(self.parts.iter().map(|p| state.data.frame_pose(p.frame) * p.center));
        for (k, &(i, j)) in self.pairs.iter().enumerate() {
            let (a, b) = (&self.parts[i], &self.parts[j]);
            // Shapes put down and allowed pairs are skipped after the cull: most pairs never ask.
            if balls_apart(&narrow.centre(i), a.radius, &narrow.centre(j), b.radius, horizon)
                || !(a.carried && b.carried)
            {
                continue;
            }
            let (pa, pb) = (state.data.frame_pose(a.frame), state.data.frame_pose(b.frame));
            if let Some(c) = contact(a, pa, b, pb, horizon, narrow.pair(k)) {
                f(PairProximity::new(a.frame, b.frame, &c));
            }
        }
    }

    /// The smallest clearance over the watched pairs (no influence cut-off), or `None` when
    /// none is watched. For records and reports.
    pub fn clearance(&self, state: &State) -> Option<Clearance> {
        let best = closest(|f| self.for_each_proximity(state, f64::INFINITY, f), |p| p.distance)?;
        Some(Clearance {
            distance: best.distance,
            link: state.model.frame_name(best.frame_a).to_owned(),
            other: state.model.frame_name(best.frame_b).to_owned(),
        })
    }
}

/// Every pair of a shape of body `a` and a shape of body `b`.
#[derive(Debug, Clone)]
pub struct BodyPairs {
    parts_a: Vec<Part>,
    parts_b: Vec<Part>,
    /// Pairs of frames (of `a`, of `b`) allowed to touch ([`allow`](Self::allow)).
    allowed: Vec<(FrameId, FrameId)>,
}

impl BodyPairs {
    /// Every collision shape of body `a` against every one of body `b`.
    pub fn new(a: &CollisionModel, b: &CollisionModel) -> Self {
        Self { parts_a: Part::shapes(a), parts_b: Part::shapes(b), allowed: Vec::new() }
    }

    /// The same with each link's bounding capsule for its shapes.
    pub fn capsules(a: &CollisionModel, b: &CollisionModel) -> Self {
        Self { parts_a: Part::capsules(a), parts_b: Part::capsules(b), allowed: Vec::new() }
    }

    /// Leaves out the pairs (link of `a`, link of `b`) named in `allowed`: they may touch (a hand
    /// gripping a tool the other body holds). A name that is not a link with shapes on its body
    /// is an error.
    pub fn allow(self, allowed: &[(&str, &str)]) -> Result<Self, CollideError> {
        self.allow_for("body_collision", allowed)
    }

    /// [`allow`](Self::allow), with errors naming `field`.
    pub(crate) fn allow_for(mut self, field: &str, allowed: &[(&str, &str)]) -> Result<Self, CollideError> {
        for &(a, b) in allowed {
            let frame = |parts: &[Part], link: &str, body: &str| {
                parts.iter().find(|p| p.link == link).map(|p| p.frame).ok_or_else(|| CollideError::BadField {
                    field: field.to_owned(),
                    reason: format!(
                        "allowed pair ({a}, {b}): no collision shape on a link of body {body} named `{link}`"
                    ),
                })
            };
            let pair = (frame(&self.parts_a, a, "a")?, frame(&self.parts_b, b, "b")?);
            if !self.allowed.contains(&pair) {
                self.allowed.push(pair);
            }
        }
        Ok(self)
    }

    /// Takes up (`carried`) or puts down the shapes body `side` has on `frame` (a tool handed
    /// over; see [`Field::carry`](pmp_field::Field::carry)); whether any changed.
    pub fn carry(&mut self, side: Side, frame: FrameId, carried: bool) -> bool {
        let parts = match side {
            Side::A => &mut self.parts_a,
            Side::B => &mut self.parts_b,
        };
        crate::part::carry(parts, frame, carried)
    }

    /// Every shape carried again, as built.
    pub(crate) fn carry_all(&mut self) {
        self.parts_a.iter_mut().chain(&mut self.parts_b).for_each(|p| p.carried = true);
    }

    /// Calls `f` for every (shape of `a`, shape of `b`) pair closer than `horizon`.
    pub fn for_each_proximity(&self, a: &State, b: &State, horizon: f64, f: impl FnMut(PairProximity)) {
        self.proximities(a, b, horizon, &mut Narrow::new(0), f);
    }

    /// Its number of (shape of `a`, shape of `b`) pairs.
    pub(crate) fn pair_count(&self) -> usize {
        self.parts_a.len() * self.parts_b.len()
    }

    /// [`for_each_proximity`](Self::for_each_proximity), the queries warm-started from and
    /// into `narrow` (pair k = shape of `a` × shapes of `b` + shape of `b`).
    pub(crate) fn proximities(
        &self,
        a: &State,
        b: &State,
        horizon: f64,
        narrow: &mut Narrow,
        mut f: impl FnMut(PairProximity),
    ) {
        // Both bodies' centres in one list: body b's after body a's.
        let centres_a = self.parts_a.iter().map(|p| a.data.frame_pose(p.frame) * p.center);
        narrow.place(centres_a.chain(self.parts_b.iter().map(|p| b.data.frame_pose(p.frame) * p.center)));
        let first_b = self.parts_a.len();
        for (i, pa) in self.parts_a.iter().enumerate() {
            let (pose_a, centre_a) = (a.data.frame_pose(pa.frame), narrow.centre(i));
            for (j, pb) in self.parts_b.iter().enumerate() {
                // Shapes put down and allowed pairs are skipped after the cull: most pairs never ask.
                if balls_apart(&centre_a, pa.radius, &narrow.centre(first_b + j), pb.radius, horizon)
                    || !(pa.carried && pb.carried)
                    || self.allowed.contains(&(pa.frame, pb.frame))
                {
                    continue;
                }
                let (pose_b, k) = (b.data.frame_pose(pb.frame), i * self.parts_b.len() + j);
                if let Some(c) = contact(pa, pose_a, pb, pose_b, horizon, narrow.pair(k)) {
                    f(PairProximity::new(pa.frame, pb.frame, &c));
                }
            }
        }
    }

    /// The smallest clearance between the two bodies, with body `a`'s link first (no cut-off),
    /// or `None` when one has no shapes. For records and reports.
    pub fn clearance(&self, a: &State, b: &State) -> Option<Clearance> {
        let best = closest(|f| self.for_each_proximity(a, b, f64::INFINITY, f), |p| p.distance)?;
        Some(Clearance {
            distance: best.distance,
            link: a.model.frame_name(best.frame_a).to_owned(),
            other: b.model.frame_name(best.frame_b).to_owned(),
        })
    }
}
