//! Link pairs kept apart by the barrier: within one body ([`SelfCollisionField`]) and
//! between two bodies ([`BodyCollisionField`]), over the pairs of [`crate::link_pairs`].

use nalgebra::{DMatrix, Matrix6xX, Point3, Vector3};
use pmp_chain::{FrameId, Model};
use pmp_field::{Clock, CouplingField, Field, FieldError, FieldWork, Gating, Pair, Side, State, StiffnessForms};

use crate::barrier::{Barrier, Nearest};
use crate::link_pairs::{BodyPairs, ExcludedPair, PairProximity, SelfPairs};
use crate::query::Clearance;
use crate::{CollideError, CollisionModel};

/// Keeps the links of one body (a tree: two arms and a torso) away from each other: for every
/// watched pair of link shapes closer than d₀, the barrier force f(d) ([`Barrier`]) pushes the
/// two witness points apart, τ = J_bᵀ(f n) + J_aᵀ(−f n), both through the same body's Jacobian
/// (Eq. 5), so that τ = f ∂d/∂q climbs the clearance.
///
/// Watched pairs are [`SelfPairs`]': every pair of links with shapes but rigid, adjacent,
/// touching and allowed ([`allow`](Self::allow)) ones; [`excluded`](Self::excluded) lists
/// them with the reason. The gating trade-off is the obstacle field's (see [`ObstacleField`](crate::ObstacleField)).
#[derive(Debug, Clone)]
pub struct SelfCollisionField {
    name: String,
    pairs: SelfPairs,
    barrier: Barrier,
}

impl SelfCollisionField {
    /// Every collision shape of `collision` (the shapes of `model`, the body's kinematics),
    /// with pairs in contact at posture `reference` left out ([`SelfPairs::new`]).
    pub fn new(
        collision: &CollisionModel,
        model: &Model,
        reference: &[f64],
        barrier: Barrier,
    ) -> Result<Self, CollideError> {
        Ok(Self::with(SelfPairs::new(collision, model, reference)?, barrier))
    }

    /// The same with each link's bounding capsule for its shapes: cheaper, more conservative.
    pub fn capsules(
        collision: &CollisionModel,
        model: &Model,
        reference: &[f64],
        barrier: Barrier,
    ) -> Result<Self, CollideError> {
        Ok(Self::with(SelfPairs::capsules(collision, model, reference)?, barrier))
    }

    /// The barrier over `pairs`.
    pub fn with(pairs: SelfPairs, barrier: Barrier) -> Self {
        Self { name: "self_collision".to_owned(), pairs, barrier }
    }

    /// Leaves out the pairs of links named in `allowed` (either order): they may touch. A name
    /// that is not a link with shapes is an error.
    pub fn allow(self, allowed: &[(&str, &str)]) -> Result<Self, CollideError> {
        let pairs = self.pairs.allow_for(&self.name, allowed)?;
        Ok(Self { pairs, ..self })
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

    /// Its watched pairs, without the barrier.
    pub fn pairs(&self) -> &SelfPairs {
        &self.pairs
    }

    /// The watched pairs of links (each once, whatever their number of shapes).
    pub fn link_pairs(&self) -> Vec<(&str, &str)> {
        self.pairs.link_pairs()
    }

    /// The pairs left out, with the reason.
    pub fn excluded(&self) -> &[ExcludedPair] {
        self.pairs.excluded()
    }

    /// Calls `f` for every watched pair of shapes closer than `horizon` at this state. The
    /// field itself uses `horizon` = d₀.
    pub fn for_each_proximity(&self, state: &State, horizon: f64, f: impl FnMut(PairProximity)) {
        self.pairs.for_each_proximity(state, horizon, f);
    }

    /// The smallest clearance over the watched pairs ([`SelfPairs::clearance`]).
    pub fn clearance(&self, state: &State) -> Option<Clearance> {
        self.pairs.clearance(state)
    }
}

impl SelfCollisionField {
    /// Every proximity within d₀ at `state`, through `work`'s memo (the stiffness passes read
    /// those of the torques at the same posture; the memo's time is fixed at 0, since a body's
    /// own pairs do not move with time).
    fn each_proximity(&self, state: &State, work: &mut FieldWork, f: impl FnMut(PairProximity)) {
        let mut cold = None;
        let Nearest { narrow, memo, .. } = Nearest::of(work, &mut cold);
        let find = |found: &mut dyn FnMut(PairProximity)| {
            self.pairs.proximities(state, self.barrier.influence(), narrow, found)
        };
        memo.each(0.0, &[state.q], find, f);
    }
}

impl Field for SelfCollisionField {
    fn name(&self) -> &str {
        &self.name
    }
    fn gating(&self) -> Gating {
        Gating::Paced
    }
    fn make_work(&self, model: &pmp_chain::Model) -> FieldWork {
        let pairs = self.pairs.pair_count();
        Nearest::<PairProximity>::work(std::iter::empty(), pairs, pairs, 1 + model.dof())
    }
    fn carry(&mut self, frame: FrameId, carried: bool) -> bool {
        self.pairs.carry(frame, carried)
    }
    fn reset(&mut self) {
        self.pairs.carry_all();
    }
    fn hold(&self, _state: &State, work: &FieldWork) -> f64 {
        Nearest::<PairProximity>::hold(work, &self.barrier)
    }
    fn stiffness_forms(&self) -> StiffnessForms {
        StiffnessForms::Products
    }

    fn add_torques(
        &self,
        state: &State,
        _clock: &Clock,
        work: &mut FieldWork,
        tau: &mut [f64],
    ) -> Result<(), FieldError> {
        let mut nearest = f64::INFINITY;
        self.each_proximity(state, work, |p| {
            nearest = nearest.min(p.distance);
            let (f, _) = self.barrier.force(p.distance);
            let (m, d) = (state.model, state.data);
            d.add_force_torques(m, p.frame_a, &p.point_a, &(-f * p.normal), tau);
            d.add_force_torques(m, p.frame_b, &p.point_b, &(f * p.normal), tau);
        });
        // For `hold` (a workspace made elsewhere keeps none).
        if let Some(n) = work.get_mut::<Nearest<PairProximity>>() {
            n.clearance = nearest;
        }
        Ok(())
    }

    fn add_stiffness(
        &self,
        state: &State,
        _clock: &Clock,
        work: &mut FieldWork,
        jacobian: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        // Gauss–Newton: H += κ g gᵀ, g = ∂d/∂q = J_bᵀ n − J_aᵀ n (two points, one body). g is
        // built in blocks of columns on the stack, so that no buffer of n is needed.
        self.each_proximity(state, work, |p| {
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

    fn add_stiffness_product(&self, state: &State, _clock: &Clock, work: &mut FieldWork, v: &[f64], out: &mut [f64]) {
        // H v = κ g (g·v), g·v = n·(v_b − v_a): the rate at which the clearance closes.
        self.each_proximity(state, work, |p| {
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
    pairs: BodyPairs,
    barrier: Barrier,
}

impl BodyCollisionField {
    /// Every collision shape of body `a` against every one of body `b`.
    pub fn new(a: &CollisionModel, b: &CollisionModel, barrier: Barrier) -> Self {
        Self::with(BodyPairs::new(a, b), barrier)
    }

    /// The same with each link's bounding capsule for its shapes.
    pub fn capsules(a: &CollisionModel, b: &CollisionModel, barrier: Barrier) -> Self {
        Self::with(BodyPairs::capsules(a, b), barrier)
    }

    /// The barrier over `pairs`.
    pub fn with(pairs: BodyPairs, barrier: Barrier) -> Self {
        Self { name: "body_collision".to_owned(), pairs, barrier }
    }

    /// Leaves out the pairs (link of `a`, link of `b`) in `allowed`: they may touch (a hand
    /// gripping a tool the other body holds). An unknown link is an error.
    pub fn allow(mut self, allowed: &[(&str, &str)]) -> Result<Self, CollideError> {
        self.pairs = self.pairs.allow_for(&self.name, allowed)?;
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

    /// Calls `f` for every (shape of `a`, shape of `b`) pair closer than `horizon`.
    pub fn for_each_proximity(&self, a: &State, b: &State, horizon: f64, f: impl FnMut(PairProximity)) {
        self.pairs.for_each_proximity(a, b, horizon, f);
    }

    /// The smallest clearance between the two bodies ([`BodyPairs::clearance`]).
    pub fn clearance(&self, a: &State, b: &State) -> Option<Clearance> {
        self.pairs.clearance(a, b)
    }
}

impl BodyCollisionField {
    /// Every proximity within d₀ between the bodies at `a` and `b`, through `work`'s memo (the
    /// stiffness passes, each side's and the cross blocks, read those of the torques at the
    /// same postures; no time in the memo's key, as for self-collision).
    fn each_proximity(&self, a: &State, b: &State, work: &mut FieldWork, f: impl FnMut(PairProximity)) {
        let mut cold = None;
        let Nearest { narrow, memo, .. } = Nearest::of(work, &mut cold);
        let find = |found: &mut dyn FnMut(PairProximity)| {
            self.pairs.proximities(a, b, self.barrier.influence(), narrow, found)
        };
        memo.each(0.0, &[a.q, b.q], find, f);
    }
}

impl CouplingField for BodyCollisionField {
    fn name(&self) -> &str {
        &self.name
    }
    fn gating(&self) -> Gating {
        Gating::Paced
    }
    fn make_work(&self, a: &pmp_chain::Model, b: &pmp_chain::Model) -> FieldWork {
        let pairs = self.pairs.pair_count();
        Nearest::<PairProximity>::work(std::iter::empty(), pairs, pairs, 1 + a.dof() + b.dof())
    }
    fn carry(&mut self, side: Side, frame: FrameId, carried: bool) -> bool {
        self.pairs.carry(side, frame, carried)
    }
    fn reset(&mut self) {
        self.pairs.carry_all();
    }
    fn stiffness_forms(&self) -> StiffnessForms {
        StiffnessForms::Products
    }

    fn add_torques(
        &self,
        Pair { a, b }: &Pair,
        _clock: &Clock,
        work: &mut FieldWork,
        tau_a: &mut [f64],
        tau_b: &mut [f64],
    ) -> Result<(), FieldError> {
        self.each_proximity(a, b, work, |p| {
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
        work: &mut FieldWork,
        side: Side,
        jacobian: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        self.each_proximity(a, b, work, |p| {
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
        work: &mut FieldWork,
        jac_a: &mut Matrix6xX<f64>,
        jac_b: &mut Matrix6xX<f64>,
        h_ab: &mut DMatrix<f64>,
    ) {
        // H_ab = κ g_a g_bᵀ with g_a = −J_aᵀ n, g_b = J_bᵀ n (the blocks of κ g gᵀ, g = ∂d/∂q).
        self.each_proximity(a, b, work, |p| {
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
        work: &mut FieldWork,
        side: Side,
        v: &[f64],
        out: &mut [f64],
    ) {
        // Side a: H_a v = J_aᵀ (κ (n·J_a v) n); side b likewise.
        self.each_proximity(a, b, work, |p| {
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
