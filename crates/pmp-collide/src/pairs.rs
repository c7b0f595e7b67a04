//! Link pairs kept apart by the barrier: within one body ([`SelfCollisionField`]) and
//! between two bodies ([`BodyCollisionField`]).

use nalgebra::{DMatrix, Matrix6xX, Point3, Vector3};
use pmp_chain::{Data, FrameId, Model};
use pmp_field::{Clock, CouplingField, Field, FieldError, FieldWork, Pair, Side, State, StiffnessForms};

use crate::part::{Part, pair_contact};
use crate::{Barrier, Clearance, CollideError, CollisionModel};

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

/// Keeps the links of one body (a tree: two arms and a torso) away from each other: for every
/// watched pair of link shapes closer than d₀, the barrier force f(d) ([`Barrier`]) pushes the
/// two witness points apart, τ = J_bᵀ(f n) + J_aᵀ(−f n), both through the same body's Jacobian
/// (Eq. 5), so that τ = f ∂d/∂q climbs the clearance.
///
/// Watched pairs are every pair of links with shapes, except (as MoveIt's SRDF
/// `disable_collisions`) rigidly attached links, adjacent links (one moving joint apart), pairs
/// already in contact at a reference posture, and pairs the user allows
/// ([`allow`](Self::allow)); [`excluded`](Self::excluded) lists them with the reason. The
/// gating trade-off is the obstacle field's (see [`ObstacleField`](crate::ObstacleField)).
#[derive(Debug, Clone)]
pub struct SelfCollisionField {
    name: String,
    parts: Vec<Part>,
    /// Watched pairs of parts (indices into `parts`).
    pairs: Vec<(usize, usize)>,
    excluded: Vec<ExcludedPair>,
    barrier: Barrier,
}

impl SelfCollisionField {
    /// Every collision shape of `collision` (the shapes of `model`, the body's kinematics),
    /// with pairs in contact at posture `reference` left out.
    pub fn new(
        collision: &CollisionModel,
        model: &Model,
        reference: &[f64],
        barrier: Barrier,
    ) -> Result<Self, CollideError> {
        Self::build(Part::shapes(collision), model, reference, barrier)
    }

    /// The same with each link's bounding capsule for its shapes: cheaper, more conservative.
    pub fn capsules(
        collision: &CollisionModel,
        model: &Model,
        reference: &[f64],
        barrier: Barrier,
    ) -> Result<Self, CollideError> {
        Self::build(Part::capsules(collision), model, reference, barrier)
    }

    fn build(parts: Vec<Part>, model: &Model, reference: &[f64], barrier: Barrier) -> Result<Self, CollideError> {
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
                            pair_contact(a, data.frame_pose(fa), b, data.frame_pose(fb), CONTACT).is_some()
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
        Ok(Self { name: "self_collision".to_owned(), parts, pairs, excluded, barrier })
    }

    /// Leaves out the pairs of links named in `allowed` (either order): they may touch. A name
    /// that is not a link with shapes is an error.
    pub fn allow(mut self, allowed: &[(&str, &str)]) -> Result<Self, CollideError> {
        for &(a, b) in allowed {
            for link in [a, b] {
                if !self.parts.iter().any(|p| p.link == link) {
                    return Err(CollideError::BadField {
                        field: self.name,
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

    /// The same field under another name (for records and messages).
    pub fn named(mut self, name: &str) -> Self {
        name.clone_into(&mut self.name);
        self
    }

    /// Its barrier.
    pub fn barrier(&self) -> Barrier {
        self.barrier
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

    /// Calls `f` for every watched pair of shapes closer than `horizon` at this state. The
    /// field itself uses `horizon` = d₀.
    pub fn for_each_proximity(&self, state: &State, horizon: f64, mut f: impl FnMut(PairProximity)) {
        for &(i, j) in &self.pairs {
            let (a, b) = (&self.parts[i], &self.parts[j]);
            let (pa, pb) = (state.data.frame_pose(a.frame), state.data.frame_pose(b.frame));
            if let Some(c) = pair_contact(a, pa, b, pb, horizon) {
                f(PairProximity {
                    frame_a: a.frame,
                    frame_b: b.frame,
                    point_a: c.point_a,
                    point_b: c.point_b,
                    normal: c.normal,
                    distance: c.distance,
                });
            }
        }
    }

    /// The smallest clearance over the watched pairs (no influence cut-off), or `None` when
    /// none is watched. For records and reports.
    pub fn clearance(&self, state: &State) -> Option<Clearance> {
        let best = closest(|f| self.for_each_proximity(state, f64::INFINITY, f))?;
        Some(Clearance {
            distance: best.distance,
            link: state.model.frame_name(best.frame_a).to_owned(),
            other: state.model.frame_name(best.frame_b).to_owned(),
        })
    }
}

/// The closest of the proximities that `each` reports.
fn closest(each: impl FnOnce(&mut dyn FnMut(PairProximity))) -> Option<PairProximity> {
    let mut best: Option<PairProximity> = None;
    each(&mut |p| {
        if best.is_none_or(|b| p.distance < b.distance) {
            best = Some(p);
        }
    });
    best
}

impl Field for SelfCollisionField {
    fn name(&self) -> &str {
        &self.name
    }
    fn stiffness_forms(&self) -> StiffnessForms {
        StiffnessForms::Products
    }

    fn add_torques(
        &self,
        state: &State,
        _clock: &Clock,
        _work: &mut FieldWork,
        tau: &mut [f64],
    ) -> Result<(), FieldError> {
        self.for_each_proximity(state, self.barrier.influence(), |p| {
            let (f, _) = self.barrier.force(p.distance);
            let (m, d) = (state.model, state.data);
            d.add_force_torques(m, p.frame_a, &p.point_a, &(-f * p.normal), tau);
            d.add_force_torques(m, p.frame_b, &p.point_b, &(f * p.normal), tau);
        });
        Ok(())
    }

    fn add_stiffness(
        &self,
        state: &State,
        _clock: &Clock,
        _work: &mut FieldWork,
        jacobian: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        // Gauss–Newton: H += κ g gᵀ, g = ∂d/∂q = J_bᵀ n − J_aᵀ n (two points, one body). g is
        // built in blocks of columns on the stack, so that no buffer of n is needed.
        self.for_each_proximity(state, self.barrier.influence(), |p| {
            let (_, kappa) = self.barrier.force(p.distance);
            add_outer(h, kappa, |start, out| {
                let (m, d) = (state.model, state.data);
                d.jacobian_into(m, p.frame_b, &p.point_b, jacobian);
                for (k, o) in out.iter_mut().enumerate() {
                    *o = p.normal.dot(&jacobian.fixed_view::<3, 1>(0, start + k));
                }
                d.jacobian_into(m, p.frame_a, &p.point_a, jacobian);
                for (k, o) in out.iter_mut().enumerate() {
                    *o -= p.normal.dot(&jacobian.fixed_view::<3, 1>(0, start + k));
                }
            });
        });
    }

    fn add_stiffness_product(&self, state: &State, _clock: &Clock, _work: &mut FieldWork, v: &[f64], out: &mut [f64]) {
        // H v = κ g (g·v), g·v = n·(v_b − v_a): the rate at which the clearance closes.
        self.for_each_proximity(state, self.barrier.influence(), |p| {
            let (_, kappa) = self.barrier.force(p.distance);
            let (m, d) = (state.model, state.data);
            let rate = p
                .normal
                .dot(&(d.point_velocity(m, p.frame_b, &p.point_b, v) - d.point_velocity(m, p.frame_a, &p.point_a, v)));
            d.add_force_torques(m, p.frame_b, &p.point_b, &(kappa * rate * p.normal), out);
            d.add_force_torques(m, p.frame_a, &p.point_a, &(-kappa * rate * p.normal), out);
        });
    }
}

/// Columns of g per block in [`add_outer`].
const BLOCK: usize = 32;

/// H += κ g gᵀ for an n-vector g that `fill(start, out)` writes, block by block
/// (`out` = g[start..start + out.len()]): O(n²) work and no allocation.
fn add_outer(h: &mut DMatrix<f64>, kappa: f64, mut fill: impl FnMut(usize, &mut [f64])) {
    let n = h.ncols();
    let (mut gi, mut gj) = ([0.0; BLOCK], [0.0; BLOCK]);
    for i0 in (0..n).step_by(BLOCK) {
        let bi = BLOCK.min(n - i0);
        fill(i0, &mut gi[..bi]);
        for j0 in (0..n).step_by(BLOCK) {
            let bj = BLOCK.min(n - j0);
            if j0 == i0 {
                gj[..bj].copy_from_slice(&gi[..bi]);
            } else {
                fill(j0, &mut gj[..bj]);
            }
            for (j, &g) in gj[..bj].iter().enumerate() {
                let kg = kappa * g;
                if kg != 0.0 {
                    for (i, &x) in gi[..bi].iter().enumerate() {
                        h[(i0 + i, j0 + j)] += x * kg;
                    }
                }
            }
        }
    }
}

/// H += κ g gᵀ with g = Jₚᵀ n, the Gauss–Newton stiffness of a barrier at one point of one
/// body (`jacobian` is scratch).
pub(crate) fn add_point_stiffness(
    state: &State,
    frame: FrameId,
    point: &Point3<f64>,
    normal: &Vector3<f64>,
    kappa: f64,
    jacobian: &mut Matrix6xX<f64>,
    h: &mut DMatrix<f64>,
) {
    state.data.jacobian_into(state.model, frame, point, jacobian);
    let g = |j: usize| normal.dot(&jacobian.fixed_view::<3, 1>(0, j));
    let n = jacobian.ncols();
    for j in 0..n {
        let gj = kappa * g(j);
        if gj != 0.0 {
            for i in 0..n {
                h[(i, j)] += g(i) * gj;
            }
        }
    }
}

/// Keeps two bodies apart (two Pandas facing each other, two different arms): for every pair
/// of a shape of body `a` and a shape of body `b` closer than d₀, the barrier force pushes the
/// witness points apart, each through its own body's Jacobian: τ_a = J_aᵀ(−f n),
/// τ_b = J_bᵀ(f n). A [`CouplingField`]: bind it between two bodies with
/// `Scene::add_coupling` (pmp-synergy).
#[derive(Debug, Clone)]
pub struct BodyCollisionField {
    name: String,
    parts_a: Vec<Part>,
    parts_b: Vec<Part>,
    barrier: Barrier,
}

impl BodyCollisionField {
    /// Every collision shape of body `a` against every one of body `b`.
    pub fn new(a: &CollisionModel, b: &CollisionModel, barrier: Barrier) -> Self {
        Self { name: "body_collision".to_owned(), parts_a: Part::shapes(a), parts_b: Part::shapes(b), barrier }
    }

    /// The same with each link's bounding capsule for its shapes.
    pub fn capsules(a: &CollisionModel, b: &CollisionModel, barrier: Barrier) -> Self {
        Self { name: "body_collision".to_owned(), parts_a: Part::capsules(a), parts_b: Part::capsules(b), barrier }
    }

    /// The same field under another name (for records and messages).
    pub fn named(mut self, name: &str) -> Self {
        name.clone_into(&mut self.name);
        self
    }

    /// Its barrier.
    pub fn barrier(&self) -> Barrier {
        self.barrier
    }

    /// Calls `f` for every (shape of `a`, shape of `b`) pair closer than `horizon`.
    pub fn for_each_proximity(&self, a: &State, b: &State, horizon: f64, mut f: impl FnMut(PairProximity)) {
        for pa in &self.parts_a {
            let pose_a = a.data.frame_pose(pa.frame);
            for pb in &self.parts_b {
                if let Some(c) = pair_contact(pa, pose_a, pb, b.data.frame_pose(pb.frame), horizon) {
                    f(PairProximity {
                        frame_a: pa.frame,
                        frame_b: pb.frame,
                        point_a: c.point_a,
                        point_b: c.point_b,
                        normal: c.normal,
                        distance: c.distance,
                    });
                }
            }
        }
    }

    /// The smallest clearance between the two bodies, with body `a`'s link first (no cut-off),
    /// or `None` when one has no shapes. For records and reports.
    pub fn clearance(&self, a: &State, b: &State) -> Option<Clearance> {
        let best = closest(|f| self.for_each_proximity(a, b, f64::INFINITY, f))?;
        Some(Clearance {
            distance: best.distance,
            link: a.model.frame_name(best.frame_a).to_owned(),
            other: b.model.frame_name(best.frame_b).to_owned(),
        })
    }
}

impl CouplingField for BodyCollisionField {
    fn name(&self) -> &str {
        &self.name
    }
    fn stiffness_forms(&self) -> StiffnessForms {
        StiffnessForms::Products
    }

    fn add_torques(
        &self,
        Pair { a, b }: &Pair,
        _clock: &Clock,
        _work: &mut FieldWork,
        tau_a: &mut [f64],
        tau_b: &mut [f64],
    ) -> Result<(), FieldError> {
        self.for_each_proximity(a, b, self.barrier.influence(), |p| {
            let (f, _) = self.barrier.force(p.distance);
            a.data.add_force_torques(a.model, p.frame_a, &p.point_a, &(-f * p.normal), tau_a);
            b.data.add_force_torques(b.model, p.frame_b, &p.point_b, &(f * p.normal), tau_b);
        });
        Ok(())
    }

    fn add_stiffness(
        &self,
        Pair { a, b }: &Pair,
        _clock: &Clock,
        _work: &mut FieldWork,
        side: Side,
        jacobian: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        self.for_each_proximity(a, b, self.barrier.influence(), |p| {
            let (_, kappa) = self.barrier.force(p.distance);
            match side {
                Side::A => add_point_stiffness(a, p.frame_a, &p.point_a, &p.normal, kappa, jacobian, h),
                Side::B => add_point_stiffness(b, p.frame_b, &p.point_b, &p.normal, kappa, jacobian, h),
            }
        });
    }

    fn add_cross_stiffness(
        &self,
        Pair { a, b }: &Pair,
        _clock: &Clock,
        _work: &mut FieldWork,
        jac_a: &mut Matrix6xX<f64>,
        jac_b: &mut Matrix6xX<f64>,
        h_ab: &mut DMatrix<f64>,
    ) {
        // H_ab = κ g_a g_bᵀ with g_a = −J_aᵀ n, g_b = J_bᵀ n (the blocks of κ g gᵀ, g = ∂d/∂q).
        self.for_each_proximity(a, b, self.barrier.influence(), |p| {
            let (_, kappa) = self.barrier.force(p.distance);
            a.data.jacobian_into(a.model, p.frame_a, &p.point_a, jac_a);
            b.data.jacobian_into(b.model, p.frame_b, &p.point_b, jac_b);
            for j in 0..jac_b.ncols() {
                let gb = kappa * p.normal.dot(&jac_b.fixed_view::<3, 1>(0, j));
                if gb != 0.0 {
                    for i in 0..jac_a.ncols() {
                        h_ab[(i, j)] -= p.normal.dot(&jac_a.fixed_view::<3, 1>(0, i)) * gb;
                    }
                }
            }
        });
    }

    fn add_stiffness_product(
        &self,
        Pair { a, b }: &Pair,
        _clock: &Clock,
        _work: &mut FieldWork,
        side: Side,
        v: &[f64],
        out: &mut [f64],
    ) {
        // Side a: H_a v = J_aᵀ (κ (n·J_a v) n); side b likewise.
        self.for_each_proximity(a, b, self.barrier.influence(), |p| {
            let (_, kappa) = self.barrier.force(p.distance);
            let (state, frame, point) = match side {
                Side::A => (a, p.frame_a, &p.point_a),
                Side::B => (b, p.frame_b, &p.point_b),
            };
            let rate = p.normal.dot(&state.data.point_velocity(state.model, frame, point, v));
            state.data.add_force_torques(state.model, frame, point, &(kappa * rate * p.normal), out);
        });
    }
}
