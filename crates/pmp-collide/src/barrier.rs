//! The barrier law of the collision fields ([`Barrier`]).

use nalgebra::Vector3;
use pmp_chain::FrameId;
use pmp_field::FieldWork;

use crate::CollideError;
use crate::query::Narrow;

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
    pub(crate) influence: f64,
    gain: f64,
}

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

    /// (f(d), −f′(d)): the repulsion at clearance `d` and its stiffness, both ≥ 0
    /// ([`pmp_field::barrier_force`]).
    pub fn force(&self, d: f64) -> (f64, f64) {
        pmp_field::barrier_force(d, self.influence, self.gain)
    }

    /// How near the barrier is to being broken at clearance `d` (a paced field's hold, see
    /// `pmp_field::Field::hold`): 0 beyond d₀/20, 1 at contact, a smoothstep between. A goal's
    /// push that presses a link onto an obstacle yields its Γ in the last millimetres, so that
    /// the paced barrier holds the link clear.
    pub fn hold(&self, d: f64) -> f64 {
        pmp_field::barrier_hold(d, self.influence)
    }

    /// U(d), the potential of [`force`](Self::force) above the floor (f = −U′): 0 beyond d₀.
    pub fn potential(&self, d: f64) -> f64 {
        pmp_field::barrier_potential(d, self.influence, self.gain)
    }
}

/// A collision field's workspace: what its torques leave for its `hold` (the smallest
/// clearance they saw within d₀, ∞ if none); for a field that sums its contacts per link
/// before Jᵀ, one wrench per link frame (the force and its moment about the world origin);
/// its pairs' narrow-phase scratch ([`Narrow`]); and the proximities (`P`: obstacle or pair)
/// of its last pass ([`Memo`]).
#[derive(Debug)]
pub(crate) struct Nearest<P> {
    pub clearance: f64,
    pub wrenches: Vec<(FrameId, Vector3<f64>, Vector3<f64>)>,
    pub narrow: Narrow,
    pub memo: Memo<P>,
}

impl<P: Copy + Send + Sync + 'static> Nearest<P> {
    /// Nothing seen yet, for `pairs` pairs, with a wrench per frame of `frames` (each once, in
    /// first-seen order), room for `found` proximities at a state of `key` numbers.
    pub fn new(frames: impl Iterator<Item = FrameId>, pairs: usize, found: usize, key: usize) -> Self {
        let mut wrenches: Vec<(FrameId, Vector3<f64>, Vector3<f64>)> = Vec::new();
        for f in frames {
            if !wrenches.iter().any(|w| w.0 == f) {
                wrenches.push((f, Vector3::zeros(), Vector3::zeros()));
            }
        }
        Nearest { clearance: f64::INFINITY, wrenches, narrow: Narrow::new(pairs), memo: Memo::new(found, key) }
    }

    /// [`new`](Self::new) as a field's workspace.
    pub fn work(frames: impl Iterator<Item = FrameId>, pairs: usize, found: usize, key: usize) -> FieldWork {
        FieldWork::new(Self::new(frames, pairs, found, key))
    }

    /// The workspace in `work`, or (a workspace made elsewhere) a cold one put in `cold`:
    /// without wrenches, every query cold.
    pub fn of<'a>(work: &'a mut FieldWork, cold: &'a mut Option<Nearest<P>>) -> &'a mut Nearest<P> {
        match work.get_mut::<Nearest<P>>() {
            Some(n) => n,
            None => cold.insert(Self::new(std::iter::empty(), 0, 0, 0)),
        }
    }

    /// The field's hold under `barrier` from what its torques recorded (0 without a record).
    pub fn hold(work: &FieldWork, barrier: &Barrier) -> f64 {
        work.get::<Nearest<P>>().map_or(0.0, |n| barrier.hold(n.clearance))
    }
}

/// The proximities a collision field's last pass found, and the state it found them at (the
/// time and each body's posture). A step takes its stiffness where its torques were just
/// evaluated, and a matrix-free stage solve takes every stiffness product there too: those
/// passes read the proximities back instead of querying every pair again. Allocation-free
/// once sized: room for every pair's proximities is made with the workspace.
#[derive(Debug)]
pub(crate) struct Memo<P> {
    /// t, then every posture, concatenated.
    key: Vec<f64>,
    valid: bool,
    found: Vec<P>,
}

impl<P: Copy> Memo<P> {
    fn new(found: usize, key: usize) -> Self {
        Self { key: Vec::with_capacity(key), valid: false, found: Vec::with_capacity(found) }
    }

    /// Calls `f` on the proximities at time `t` and postures `qs`: the remembered ones when the
    /// last pass was at that state (bit for bit), else those `find` reports, remembered.
    pub fn each(&mut self, t: f64, qs: &[&[f64]], find: impl FnOnce(&mut dyn FnMut(P)), mut f: impl FnMut(P)) {
        let same = self.valid
            && self.key.first() == Some(&t)
            && self.key.len() == 1 + qs.iter().map(|q| q.len()).sum::<usize>()
            && self.key[1..].iter().eq(qs.iter().flat_map(|q| q.iter()));
        if same {
            self.found.iter().for_each(|p| f(*p));
            return;
        }
        self.valid = false;
        self.found.clear();
        find(&mut |p| {
            self.found.push(p);
            f(p);
        });
        self.key.clear();
        self.key.push(t);
        qs.iter().for_each(|q| self.key.extend_from_slice(q));
        self.valid = true;
    }
}
