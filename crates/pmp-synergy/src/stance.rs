//! The ground's push shared between the feet: a body's effort limits when it stands on more than
//! the foot its chain is rooted at.
//!
//! Inverse dynamics of a chain fixed at one sole puts the whole body on that foot: the base
//! reaction W₀ ([`pmp_chain::rnea_reaction`]) is the ground's whole push, and the other foot
//! carries nothing. Standing on both, the ground pushes on every contact point c with a force
//! λ_c u_c inside its friction cone, and the joints then need
//!
//!   τ = τ₀ − Σ_c λ_c J_cᵀ u_c,   subject to   Σ_c λ_c (u_c, p_c × u_c) = W₀,   λ ≥ 0,
//!
//! (Jᵀ of each push taken off, Eq. 5; the pushes on the root foot have J = 0 and take the rest
//! of W₀). The feet carry the whole body: a root that is no foot (a chain rooted at the pelvis)
//! is left with nothing, which is floating-base inverse dynamics. The share is statically
//! indeterminate: the body chooses it (a torque-controlled humanoid by its whole-body
//! controller). The split here is the one that needs the least effort, Σ_j (τ_j / τ_max,j)², by
//! non-negative least squares (Lawson & Hanson 1974, ch. 23) with the wrench balance as heavily
//! weighted rows. Every contact's cone is the pyramid of four edges u = (n ± μ t)/√(1 + μ²)
//! inscribed in the Coulomb cone: the push at each point never slides, and each foot's centre of
//! pressure stays inside its contact polygon, without further constraints.
//!
//! The split is one the feet can make, so its torques are torques the robot can use: if they keep
//! the limits, the gesture is executable. Another split could only do better on the largest
//! ratio, and only a little: reweighting the rows toward the ∞-norm (p = 4 … 32) took Talos's
//! hardest posture (a hand 0.84 m ahead and 0.27 m low) from 1.056 to 1.049 of its hip's limit.

use nalgebra::{DMatrix, DVector, Vector3};
use pmp_chain::{Data, FrameId, Model};

use crate::SynergyError;

/// A foot on the ground: its link and its contact points (m, in the link's frame).
#[derive(Debug, Clone, PartialEq)]
pub struct Foot {
    pub frame: FrameId,
    pub points: Vec<Vector3<f64>>,
}

/// The feet a body stands on, for its effort limits ([`RateLimits::stance`](crate::RateLimits)):
/// the ground is the base frame's x–y plane, its normal z, and it pushes on every contact point
/// inside a friction cone of coefficient `friction` (μ, Coulomb).
#[derive(Debug, Clone, PartialEq)]
pub struct Stance {
    feet: Vec<Foot>,
    friction: f64,
}

impl Stance {
    /// `feet` on a ground of friction coefficient `friction` (finite, > 0). Errors
    /// ([`SynergyError::Stance`]): no foot, a foot without points, a non-finite point or
    /// friction.
    pub fn new(feet: Vec<Foot>, friction: f64) -> Result<Self, SynergyError> {
        let bad = |reason: String| Err(SynergyError::Stance { reason });
        if !(friction.is_finite() && friction > 0.0) {
            return bad(format!("the friction coefficient {friction} must be finite and > 0"));
        }
        if feet.is_empty() {
            return bad("no feet".into());
        }
        for f in &feet {
            if f.points.is_empty() {
                return bad(format!("foot #{} has no contact points", f.frame.index()));
            }
            if f.points.iter().flat_map(|p| p.iter()).any(|x| !x.is_finite()) {
                return bad(format!("foot #{} has a non-finite contact point", f.frame.index()));
            }
        }
        Ok(Self { feet, friction })
    }

    /// The feet.
    pub fn feet(&self) -> &[Foot] {
        &self.feet
    }

    /// μ.
    pub fn friction(&self) -> f64 {
        self.friction
    }

    /// Checks every foot's frame against `model`.
    pub(crate) fn check(&self, model: &Model) -> Result<(), SynergyError> {
        match self.feet.iter().find(|f| f.frame.index() >= model.frames().len()) {
            Some(f) => {
                Err(SynergyError::Stance { reason: format!("foot #{} is not a frame of the body", f.frame.index()) })
            }
            None => Ok(()),
        }
    }

    /// The four edges of every contact's friction pyramid, unit vectors.
    fn edges(&self) -> [Vector3<f64>; 4] {
        let mu = self.friction;
        let s = 1.0 / (1.0 + mu * mu).sqrt();
        [
            Vector3::new(mu, 0.0, 1.0) * s,
            Vector3::new(-mu, 0.0, 1.0) * s,
            Vector3::new(0.0, mu, 1.0) * s,
            Vector3::new(0.0, -mu, 1.0) * s,
        ]
    }
}

/// The wrench rows' weight against the torque rows (both made dimensionless): the balance of
/// wrenches is kept to ~1/WEIGHT² of the torques' residual, a millionth of the body's weight.
const WEIGHT: f64 = 1e3;
/// The length (m) that makes the moment rows dimensionless, with the body's weight: a foot's size.
const LEVER: f64 = 0.1;
/// A ridge on every λ (λ in body weights, the torque rows in limits: both of order 1): the
/// pushes on the root foot move no joint, so without it their share among themselves is not
/// unique. It moves the least-squares residual by at most √RIDGE·‖λ‖/2 (a ridge regression's
/// bias where b is reachable), 5e-4 of a limit for a body on two feet (‖λ‖ ≲ 1 weight), and
/// keeps the normal equations' condition (WEIGHT² / RIDGE ≈ 1e12) within what a Cholesky
/// factorisation in f64 resolves.
const RIDGE: f64 = 1e-6;

/// Which torques a split is of: the motion's or gravity's alone. Each keeps its own warm start.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Part {
    Motion = 0,
    Gravity = 1,
}

/// The workspace of [`share`](Self::share) for one stance and model: the columns (one friction
/// edge at one contact each), the least-squares problem, and each [`Part`]'s last passive set.
/// Consecutive samples of a record share most of their active contacts: the solver starts from
/// the last sample's. Its buffers are made once (only the GEMM of the normal equations packs
/// into scratch of its own, matrixmultiply's).
#[derive(Debug)]
pub(crate) struct Split {
    stance: Stance,
    edges: [Vector3<f64>; 4],
    /// The body's weight (N): the unit of the pushes λ.
    weight: f64,
    /// n × m: each column's torques (N·m) when it pushes with the body's weight.
    torque: DMatrix<f64>,
    /// (6 + n) × m: each column's wrench (in weights and weight·LEVER, weighted) over its
    /// torques in limits; b, what they must make.
    a: DMatrix<f64>,
    b: DVector<f64>,
    taken: DVector<f64>,
    solver: Nnls,
    warm: [Vec<bool>; 2],
}

impl Split {
    pub(crate) fn new(stance: &Stance, model: &Model) -> Self {
        let dof = model.dof();
        let edges = stance.edges();
        let m = stance.feet.iter().map(|f| f.points.len()).sum::<usize>() * edges.len();
        Self {
            stance: stance.clone(),
            edges,
            weight: model.total_mass().max(1e-9) * 9.81,
            torque: DMatrix::zeros(dof, m),
            a: DMatrix::zeros(6 + dof, m),
            b: DVector::zeros(6 + dof),
            taken: DVector::zeros(dof),
            solver: Nnls::new(m, 6 + dof),
            warm: [vec![false; m], vec![false; m]],
        }
    }

    /// Takes off `tau` (the torques of a chain fixed at its root, whose base reaction is
    /// `reaction`, force and moment about the base origin) the feet's share of the ground's
    /// push, split to need the least effort against `limits` ([module](self)). `data` is at the
    /// posture. Where the feet cannot make `reaction` (the body would tip or slide: the balance
    /// task's zero-moment point limit slows such a gesture), the split is the least-squares
    /// compromise.
    pub(crate) fn share(
        &mut self,
        model: &Model,
        data: &Data,
        reaction: &(Vector3<f64>, Vector3<f64>),
        limits: &[f64],
        part: Part,
        tau: &mut [f64],
    ) {
        let (dof, weight) = (model.dof(), self.weight);
        // Rows: the balance of wrenches (weighted), then τ_j / τ_max,j (a free joint weighs
        // nothing).
        let mut c = 0;
        for foot in &self.stance.feet {
            let pose = data.frame_pose(foot.frame);
            for p in &foot.points {
                let p = pose * nalgebra::Point3::from(*p);
                for u in &self.edges {
                    let m = p.coords.cross(u);
                    for i in 0..3 {
                        self.a[(i, c)] = u[i] * WEIGHT;
                        self.a[(3 + i, c)] = m[i] / LEVER * WEIGHT;
                    }
                    let mut column = self.torque.column_mut(c);
                    column.fill(0.0);
                    data.add_force_torques(model, foot.frame, &p, &(u * weight), column.as_mut_slice());
                    c += 1;
                }
            }
        }
        let (force, moment) = reaction;
        for i in 0..3 {
            self.b[i] = WEIGHT * force[i] / weight;
            self.b[3 + i] = WEIGHT * moment[i] / (weight * LEVER);
        }
        for j in 0..dof {
            let scale = if limits[j].is_finite() { 1.0 / limits[j] } else { 0.0 };
            for c in 0..self.a.ncols() {
                self.a[(6 + j, c)] = self.torque[(j, c)] * scale;
            }
            self.b[6 + j] = tau[j] * scale;
        }
        let lambda = self.solver.solve(&self.a, &self.b, RIDGE, &mut self.warm[part as usize]);
        self.torque.mul_to(lambda, &mut self.taken);
        for (t, taken) in tau.iter_mut().zip(self.taken.iter()) {
            *t -= taken;
        }
    }
}

/// min ‖A x − b‖² + ridge·‖x‖² over x ≥ 0: Lawson and Hanson's active-set algorithm (1974,
/// ch. 23, NNLS) on the normal equations (small dense problems: tens of unknowns), started from
/// a given passive set. Its buffers are made once.
#[derive(Debug)]
pub(crate) struct Nnls {
    at: DMatrix<f64>,
    gram: DMatrix<f64>,
    h: DVector<f64>,
    w: DVector<f64>,
    x: DVector<f64>,
    z: DVector<f64>,
    passive: Vec<bool>,
    /// The passive variables, and their normal equations factored in place (k × k, row-major).
    index: Vec<usize>,
    factor: Vec<f64>,
}

impl Nnls {
    /// For `n` unknowns and `rows` equations.
    pub(crate) fn new(n: usize, rows: usize) -> Self {
        Self {
            at: DMatrix::zeros(n, rows),
            gram: DMatrix::zeros(n, n),
            h: DVector::zeros(n),
            w: DVector::zeros(n),
            x: DVector::zeros(n),
            z: DVector::zeros(n),
            passive: vec![false; n],
            index: Vec::with_capacity(n),
            factor: vec![0.0; n * n],
        }
    }

    /// The minimiser, started from the passive set `warm` (the variables expected positive),
    /// which it leaves as the solution's.
    pub(crate) fn solve(&mut self, a: &DMatrix<f64>, b: &DVector<f64>, ridge: f64, warm: &mut [bool]) -> &DVector<f64> {
        let n = a.ncols();
        // Aᵀ A through an explicit transpose: the product then runs as a blocked GEMM.
        a.transpose_to(&mut self.at);
        self.at.mul_to(a, &mut self.gram);
        for i in 0..n {
            self.gram[(i, i)] += ridge;
        }
        self.at.mul_to(b, &mut self.h);
        let tol = 1e-13 * (1.0 + self.h.amax());
        // A feasible start: the warm set's minimiser, less every variable it makes negative.
        self.passive.copy_from_slice(warm);
        loop {
            self.solve_passive();
            let mut dropped = false;
            for i in 0..n {
                if self.passive[i] && self.z[i] <= 0.0 {
                    (self.passive[i], dropped) = (false, true);
                }
            }
            if !dropped {
                break;
            }
        }
        self.x.copy_from(&self.z);
        // Each outer pass frees one variable; each inner pass fixes at least one: 3n bounds both.
        for _ in 0..3 * n.max(1) {
            self.gram.mul_to(&self.x, &mut self.w);
            let mut best: Option<usize> = None;
            for i in 0..n {
                let wi = self.h[i] - self.w[i];
                if !self.passive[i] && wi > tol && best.is_none_or(|j| wi > self.h[j] - self.w[j]) {
                    best = Some(i);
                }
            }
            let Some(j) = best else { break };
            self.passive[j] = true;
            for _ in 0..3 * n {
                self.solve_passive();
                // Step from x toward z as far as the first passive variable that reaches zero.
                let mut alpha = 1.0_f64;
                for i in 0..n {
                    if self.passive[i] && self.z[i] <= 0.0 {
                        alpha = alpha.min(self.x[i] / (self.x[i] - self.z[i]));
                    }
                }
                if alpha >= 1.0 {
                    self.x.copy_from(&self.z);
                    break;
                }
                for i in 0..n {
                    self.x[i] += alpha * (self.z[i] - self.x[i]);
                }
                let floor = 1e-15 * (1.0 + self.x.amax());
                for i in 0..n {
                    if self.passive[i] && self.x[i] <= floor {
                        (self.passive[i], self.x[i]) = (false, 0.0);
                    }
                }
            }
        }
        warm.copy_from_slice(&self.passive);
        &self.x
    }

    /// z: the unconstrained minimiser on the passive variables, the others zero
    /// (G_PP z_P = h_P by Cholesky; the ridge makes G positive definite).
    fn solve_passive(&mut self) {
        self.index.clear();
        self.index.extend((0..self.passive.len()).filter(|&i| self.passive[i]));
        let k = self.index.len();
        let f = &mut self.factor[..k * k];
        for r in 0..k {
            for c in 0..=r {
                f[r * k + c] = self.gram[(self.index[r], self.index[c])];
            }
        }
        // L Lᵀ in the lower triangle.
        for r in 0..k {
            for c in 0..=r {
                let mut sum = f[r * k + c];
                for t in 0..c {
                    sum -= f[r * k + t] * f[c * k + t];
                }
                f[r * k + c] = if r == c { sum.max(f64::MIN_POSITIVE).sqrt() } else { sum / f[c * k + c] };
            }
        }
        self.z.fill(0.0);
        // L y = h_P, then Lᵀ z_P = y (y kept in z's passive entries).
        for r in 0..k {
            let mut sum = self.h[self.index[r]];
            for t in 0..r {
                sum -= f[r * k + t] * self.z[self.index[t]];
            }
            self.z[self.index[r]] = sum / f[r * k + r];
        }
        for r in (0..k).rev() {
            let mut sum = self.z[self.index[r]];
            for t in r + 1..k {
                sum -= f[t * k + r] * self.z[self.index[t]];
            }
            self.z[self.index[r]] = sum / f[r * k + r];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A seeded generator on [0, 1) (SplitMix64; this crate has no test dependencies).
    struct Draw(u64);
    impl Draw {
        fn unit(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// NNLS against its optimality conditions (Karush–Kuhn–Tucker; the problem is convex, so
    /// they certify the global minimum): x ≥ 0, the gradient w = Aᵀ(b − Ax) − ridge·x ≤ 0
    /// everywhere and = 0 where x > 0; from a cold start and from a random warm one, the same
    /// minimum (the ridge makes it unique) and its passive set left in `warm`. Random problems,
    /// tall and wide. The bound: the normal equations lose up to cond(AᵀA + ridge)·ε of ‖Aᵀb‖;
    /// the wide draws are rank-deficient, so the ridge sets it, σ²_max/ridge ≈ 30/1e-6, ~3e-9
    /// relative, which 1e-9·(1 + ‖Aᵀb‖∞) covers for ‖Aᵀb‖∞ of a few and more.
    #[test]
    fn nnls_meets_its_optimality_conditions() {
        let mut rng = Draw(3);
        for trial in 0..200 {
            let (rows, cols) = if trial % 2 == 0 { (12, 7) } else { (6, 15) };
            let a = DMatrix::from_fn(rows, cols, |_, _| 2.0 * rng.unit() - 1.0);
            let b = DVector::from_fn(rows, |_, _| 4.0 * rng.unit() - 2.0);
            let ridge = 1e-6;
            let mut solver = Nnls::new(cols, rows);
            // Cold, then warm from a random passive set (the ridge makes the minimum unique:
            // both must find it).
            let cold = solver.solve(&a, &b, ridge, &mut vec![false; cols]).clone();
            let mut warm: Vec<bool> = (0..cols).map(|_| rng.unit() < 0.5).collect();
            let warmed = solver.solve(&a, &b, ridge, &mut warm).clone();
            let scale = 1e-9 * (1.0 + (a.transpose() * &b).amax());
            for x in [&cold, &warmed] {
                let w = a.transpose() * (&b - &a * x) - x * ridge;
                for i in 0..cols {
                    assert!(x[i] >= 0.0, "trial {trial}: x[{i}] = {}", x[i]);
                    assert!(w[i] <= scale, "trial {trial}: gradient {} > 0 at {i}", w[i]);
                    if x[i] > 0.0 {
                        assert!(w[i].abs() <= scale, "trial {trial}: gradient {} at free {i}", w[i]);
                    }
                }
            }
            assert!((&cold - &warmed).amax() < 1e-9 * (1.0 + cold.amax()), "trial {trial}");
            assert!(warm.iter().zip(cold.iter()).all(|(p, x)| *p == (*x > 0.0)), "trial {trial}: the passive set left");
        }
    }

    /// Where the unconstrained least-squares solution is positive, NNLS is it.
    #[test]
    fn nnls_is_least_squares_inside_the_orthant() {
        let a = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 2.0, 1.0, 1.0]);
        let truth = DVector::from_row_slice(&[0.7, 1.3]);
        let x = Nnls::new(2, 3).solve(&a, &(&a * &truth), 0.0, &mut [false; 2]).clone();
        assert!((x - truth).norm() < 1e-12);
    }
}
