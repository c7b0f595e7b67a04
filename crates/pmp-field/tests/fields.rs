//! The built-in fields against closed forms and energies on the paper arm (appendix A2) at
//! seeded random postures.
//!
//! Finite-difference tolerances. A central difference (f(q+h) − f(q−h))/2h of a function f
//! known to an absolute round-off δf errs by at most h²/6·max|f'''| (truncation) + δf/h
//! (round-off). Each test bounds |f'''| analytically:
//!
//! * positions: every partial derivative, of any order, of the hand point x(q) is a chain of
//!   cross products with unit joint axes applied to the hand's offset from a joint, so it is at
//!   most L = l₁ + l₂ + l₃ = 1.24 m long (the largest joint-to-hand distance);
//! * Rodrigues vectors: along one revolute joint, ρ̇ = G(ρ)a with |a| = 1 and
//!   G = ½(I + ρρᵀ − [ρ]×) (Eq. A26), so |ρ'| ≤ ½(1 + r)², |ρ''| ≤ ½(1 + r)³,
//!   |ρ'''| ≤ ¾(1 + r)⁴ (r = |ρ|; differentiate ρ' = ½(a + a×ρ + ρ(ρ·a)) twice);
//! * range of motion: exponentials, differentiated exactly.
//!
//! Round-off: forward kinematics through 7 joints takes ~3 roundings per joint on lengths
//! ≤ L, so each coordinate of x is within δx = 32εL; a Rodrigues vector is within
//! δρ = 32ε(1 + r)² (its quaternion divided by w = cos(θ/2) = (1 + r²)^(−1/2)).

// Joint-index loops mirror the component formulas (τᵢ, Hᵢⱼ) they check.
#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, Matrix3, Matrix6xX, Rotation3, Vector3};
use pmp_chain::{Data, Model, PAPER_L1, PAPER_L2, PAPER_L3, rotation};
use pmp_field::{
    Clock, Field, FieldError, FieldWork, GateId, MovingTarget, PoseField, PositionField, PostureField, RangeOfMotion,
    State, Stiffness,
};

const EPS: f64 = f64::EPSILON;
const L: f64 = PAPER_L1 + PAPER_L2 + PAPER_L3;
const SAMPLES: usize = 300;
const CLOCK: Clock = Clock { t: 0.0, sigma: &[0.0] };

/// The workspace's seeded test generator, with the draws these tests need.
type Rng = pmp_testkit::rng::SplitMix64;

trait Draw {
    fn uniform_in(&mut self, lo: f64, hi: f64) -> f64;
    fn vector(&mut self, radius: f64) -> Vector3<f64>;
    fn posture(&mut self, model: &Model, widen: f64) -> Vec<f64>;
    fn spd(&mut self, scale: f64) -> Matrix3<f64>;
}

impl Draw for Rng {
    /// lo + (hi − lo)·u, u uniform in [0, 1) (the stream these tests were tuned on).
    fn uniform_in(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    fn vector(&mut self, radius: f64) -> Vector3<f64> {
        Vector3::new(self.uniform_in(-1.0, 1.0), self.uniform_in(-1.0, 1.0), self.uniform_in(-1.0, 1.0)) * radius
    }
    /// A posture within the joint ranges widened by `widen` × range on each side.
    fn posture(&mut self, model: &Model, widen: f64) -> Vec<f64> {
        model
            .variables()
            .iter()
            .map(|v| {
                let l = v.limits.expect("the paper arm is limited");
                let w = widen * (l.upper - l.lower);
                self.uniform_in(l.lower - w, l.upper + w)
            })
            .collect()
    }
    /// A symmetric positive-definite stiffness with ‖K‖ ~ `scale`.
    fn spd(&mut self, scale: f64) -> Matrix3<f64> {
        let a = Matrix3::from_fn(|_, _| self.uniform_in(-1.0, 1.0));
        (a.transpose() * a + Matrix3::identity()) * (scale / 3.0)
    }
}

fn data_at(model: &Model, q: &[f64]) -> Data {
    let mut data = Data::new(model);
    data.update(model, q).unwrap();
    data
}

/// τ of `field` at q (after `begin` at q).
fn torques(field: &mut dyn Field, model: &Model, q: &[f64]) -> Vec<f64> {
    let data = data_at(model, q);
    let state = State { model, data: &data, q };
    field.begin(&state).unwrap();
    let mut tau = vec![0.0; model.dof()];
    field.add_torques(&state, &CLOCK, &mut FieldWork::default(), &mut tau).unwrap();
    tau
}

fn stiffness(field: &dyn Field, model: &Model, q: &[f64]) -> DMatrix<f64> {
    let data = data_at(model, q);
    let state = State { model, data: &data, q };
    let mut jac = Matrix6xX::zeros(model.dof());
    let mut h = DMatrix::zeros(model.dof(), model.dof());
    field.add_stiffness(&state, &CLOCK, &mut FieldWork::default(), &mut jac, &mut h);
    h
}

/// A target that sits at `goal` for every σ (block A started at its goal).
fn fixed(goal: Vector3<f64>) -> MovingTarget {
    MovingTarget::toward(GateId(0), goal, Stiffness::isotropic(1.0).unwrap()).unwrap().starting_at(goal).unwrap()
}

fn with(q: &[f64], i: usize, dq: f64) -> Vec<f64> {
    let mut q = q.to_vec();
    q[i] += dq;
    q
}

fn hand_position(model: &Model, q: &[f64]) -> Vector3<f64> {
    data_at(model, q).frame_position(model.frame_id("hand_tip").unwrap()).coords
}

#[test]
fn position_torque_is_minus_the_energy_gradient() {
    // Eq. (7): τ = Jᵀ K (p_T − x) = −∂E/∂q for E = ½ (p_T − x)ᵀ K (p_T − x) when K is symmetric.
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    let mut rng = Rng::new(7);
    let h = 1e-5;
    let mut worst: f64 = 0.0;
    for n in 0..SAMPLES {
        let q = rng.posture(&arm, 0.0);
        let goal = rng.vector(0.9);
        let k = if n % 2 == 0 { Matrix3::identity() * 50.0 } else { rng.spd(50.0) };
        let knorm = k.norm(); // Frobenius ≥ spectral norm
        let mut field = PositionField::new(hand, fixed(goal), Stiffness::Matrix(k)).unwrap();
        let tau = torques(&mut field, &arm, &q);
        let energy = |q: &[f64]| {
            let e = goal - hand_position(&arm, q);
            0.5 * e.dot(&(k * e))
        };
        let e = (goal - hand_position(&arm, &q)).norm() + L * h;
        // E''' = 3e'ᵀKe'' + eᵀKe''' (e = p_T − x): |E'''| ≤ ‖K‖(3L² + |e|L).
        let truncation = h * h / 6.0 * knorm * (3.0 * L * L + e * L);
        // δE ≲ ‖K‖|e|√3δx + 4ε|E|; the analytic τ is ~7 products of size ‖K‖|e|L, 8ε each.
        let delta_e = knorm * e * 3f64.sqrt() * 32.0 * EPS * L + 4.0 * EPS * 0.5 * knorm * e * e;
        let tol = truncation + delta_e / h + 64.0 * EPS * knorm * e * L;
        for i in 0..arm.dof() {
            let grad = (energy(&with(&q, i, h)) - energy(&with(&q, i, -h))) / (2.0 * h);
            let err = (tau[i] + grad).abs();
            worst = worst.max(err / tol);
            assert!(err <= tol, "posture {n}, joint {i}: τ = {} vs −∂E/∂q = {} (|Δ| {err:e} > {tol:e})", tau[i], -grad);
        }
    }
    println!("position: worst |τ + ∂E/∂q| / tol = {worst:.3}");
}

#[test]
fn pose_torque_is_minus_the_energy_gradient() {
    // Eqs. (16)–(17): τ = J_ρᵀ K₄ (ρ_T − ρ) = −∂E/∂q for E = ½ (ρ_T − ρ)ᵀ K₄ (ρ_T − ρ), with
    // ρ = ρ(R_refᵀ R_ee(q)), for R_ref = I (the paper's) and for a reference near the posture.
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    let mut rng = Rng::new(11);
    let h = 1e-5;
    let mut used = 0;
    let mut worst: f64 = 0.0;
    for n in 0..SAMPLES {
        let q = rng.posture(&arm, 0.0);
        let r_ee = *data_at(&arm, &q).frame_pose(hand).rotation.matrix();
        let reference = if n % 2 == 0 {
            Rotation3::identity()
        } else {
            // Within ~60° of the hand's orientation: ρ stays moderate.
            Rotation3::from_matrix_unchecked(r_ee) * Rotation3::new(rng.vector(0.6))
        };
        let rho_of = |q: &[f64]| {
            let r = reference.inverse() * data_at(&arm, q).frame_pose(hand).rotation;
            rotation::rodrigues_from_rotation(&r).unwrap()
        };
        let rho = rho_of(&q);
        let r = rho.norm();
        // With R_ref = I, postures whose hand is turned by more than ~143° (|ρ| > 3) are left
        // out: the bound (1 + r)⁴ makes the difference test meaningless there.
        if r > 3.0 {
            continue;
        }
        used += 1;
        let target = rng.vector(0.6);
        let k = if n % 4 < 2 { Matrix3::identity() * 15.0 } else { rng.spd(15.0) };
        let knorm = k.norm();
        let mut field = PoseField::new(hand, fixed(target), Stiffness::Matrix(k)).unwrap().relative_to(reference);
        let tau = torques(&mut field, &arm, &q);
        let energy = |q: &[f64]| {
            let e = target - rho_of(q);
            0.5 * e.dot(&(k * e))
        };
        // Over [q − h, q + h], |ρ| grows by at most ½(1 + r)²h.
        let rmax = r + 0.5 * (1.0 + r).powi(2) * h;
        let e = (target - rho).norm() + 0.5 * (1.0 + rmax).powi(2) * h;
        // |E'''| ≤ ‖K‖(3|ρ'||ρ''| + |e||ρ'''|) ≤ ¾‖K‖(1 + r)⁴(1 + r + |e|).
        let truncation = h * h / 6.0 * 0.75 * knorm * (1.0 + rmax).powi(4) * (1.0 + rmax + e);
        let delta_rho = 32.0 * EPS * (1.0 + rmax).powi(2);
        let delta_e = knorm * e * 3f64.sqrt() * delta_rho + 4.0 * EPS * 0.5 * knorm * e * e;
        // The analytic τ: the moment Gᵀ K e (size ≤ ½(1 + r)²‖K‖|e|) through 7 axes, ~16ε each.
        let tol = truncation + delta_e / h + 16.0 * EPS * knorm * e * (1.0 + rmax).powi(2);
        for i in 0..arm.dof() {
            let grad = (energy(&with(&q, i, h)) - energy(&with(&q, i, -h))) / (2.0 * h);
            let err = (tau[i] + grad).abs();
            worst = worst.max(err / tol);
            assert!(err <= tol, "posture {n}, joint {i}: τ = {} vs −∂E/∂q = {} (|Δ| {err:e} > {tol:e})", tau[i], -grad);
        }
    }
    assert!(used >= SAMPLES / 2, "only {used} postures usable");
    println!("pose: {used} postures, worst |τ + ∂E/∂q| / tol = {worst:.3}");
}

/// (Δq, e⁺, e⁻) of Eq. (10) for variable i, from the model's limits.
fn rom_terms(model: &Model, gamma: f64, i: usize, q: f64) -> (f64, f64, f64) {
    let l = model.variables()[i].limits.unwrap();
    let dq = (l.upper - l.lower) / gamma;
    (dq, ((q - l.upper) / dq).exp(), (-(q - l.lower) / dq).exp())
}

#[test]
fn range_of_motion_is_eq_10_and_the_gradient_of_its_energy() {
    let arm = Model::paper_arm();
    let (k, gamma) = (1.0, 50.0);
    let mut rng = Rng::new(13);
    let h = 1e-6;
    for n in 0..SAMPLES {
        // 5 % past each limit: exponents up to γ·0.05 = 2.5 on the far side of a limit.
        let q = rng.posture(&arm, 0.05);
        let mut field = RangeOfMotion::new(k, gamma).unwrap();
        let tau = torques(&mut field, &arm, &q);
        // E = K Δq Σ [exp((q − q_max)/Δq) + exp(−(q − q_min)/Δq)]: ∂E/∂qᵢ = K(e⁺ − e⁻) = −τᵢ.
        let energy = |q: &[f64]| -> f64 {
            (0..arm.dof())
                .map(|i| {
                    let (dq, up, down) = rom_terms(&arm, gamma, i, q[i]);
                    k * dq * (up + down)
                })
                .sum()
        };
        let scale = energy(&q);
        for i in 0..arm.dof() {
            let (dq, up, down) = rom_terms(&arm, gamma, i, q[i]);
            let l = arm.variables()[i].limits.unwrap();
            let exponent = ((q[i] - l.upper) / dq).abs().max((q[i] - l.lower).abs() / dq);
            // Eq. (10): τᵢ = −K[e⁺ − e⁻]. exp of an argument x known to ε|x| is known to
            // (1 + |x|)ε relative; a few more roundings.
            let eq10 = -k * (up - down);
            let tol_eq10 = 4.0 * EPS * k * (up + down) * (1.0 + exponent);
            assert!((tau[i] - eq10).abs() <= tol_eq10, "posture {n}, joint {i}: τ = {} vs Eq. 10 {eq10}", tau[i]);
            // −∂E/∂qᵢ by differences: E''' = K(e⁺ − e⁻)/Δq² (×e^{h/Δq} ≈ 1 + 3e-5 over the
            // interval, ×2 margin); δE ≲ 4ε(1 + |x|max)·E summed over all 14 terms.
            let grad = (energy(&with(&q, i, h)) - energy(&with(&q, i, -h))) / (2.0 * h);
            let truncation = 2.0 * h * h / 6.0 * k * (up + down) / (dq * dq);
            let x_max = arm
                .variables()
                .iter()
                .zip(&q)
                .map(|(v, &x)| {
                    let l = v.limits.unwrap();
                    let d = (l.upper - l.lower) / gamma;
                    ((x - l.upper) / d).abs().max((x - l.lower).abs() / d)
                })
                .fold(0.0, f64::max);
            let tol = truncation + 4.0 * EPS * (1.0 + x_max) * scale / h + tol_eq10;
            assert!((tau[i] + grad).abs() <= tol, "posture {n}, joint {i}: τ = {} vs −∂E/∂q = {}", tau[i], -grad);
        }
    }
}

#[test]
fn range_of_motion_stays_finite_for_steep_barriers() {
    // With γ large, both barrier terms underflow at mid-range: the torque must be 0 there (the
    // exact value e^(−γ/2)·… is below the smallest double), not 0/0; near a limit it is the
    // exact single exponential, whose other term is e^(−γ)/e⁺ < 1e-300.
    let arm = Model::paper_arm();
    for gamma in [1e3, 2e3, 1e5] {
        let mut field = RangeOfMotion::new(1.0, gamma).unwrap();
        let mid = arm.mid_configuration();
        // At mid-range both exponents are −γ/2 (to a rounding of ~2εγ, which e^x turns into a
        // relative 2εγ): |τ| ≤ e^(−γ/2)(1 + 4εγ), exactly 0 once that underflows.
        let bound = (-gamma / 2.0).exp() * (1.0 + 4.0 * EPS * gamma);
        let tau = torques(&mut field, &arm, &mid);
        assert!(tau.iter().all(|t| t.abs() <= bound), "γ = {gamma}: mid-range torque {tau:?}");
        let l = arm.variables()[3].limits.unwrap();
        let mut q = mid.clone();
        q[3] = l.upper - 2.0 * (l.upper - l.lower) / gamma;
        let tau = torques(&mut field, &arm, &q);
        let want = -(-2.0_f64).exp();
        // The exponent (q − q_max)/Δq carries the roundings of q and q − q_max (≲ 2ε|q_max|)
        // divided by Δq; e^x turns that absolute error into a relative one.
        let dq = (l.upper - l.lower) / gamma;
        let tol = want.abs() * (4.0 * EPS * l.upper.abs() / dq + 4.0 * EPS);
        assert!((tau[3] - want).abs() <= tol, "γ = {gamma}: τ₃ = {} vs {want}", tau[3]);
    }
}

#[test]
fn range_of_motion_stiffness_is_exact_and_diagonal() {
    let arm = Model::paper_arm();
    let (k, gamma) = (1.0, 50.0);
    let mut rng = Rng::new(17);
    let h = 1e-6;
    let mut field = RangeOfMotion::new(k, gamma).unwrap();
    for n in 0..SAMPLES {
        let q = rng.posture(&arm, 0.05);
        let hm = stiffness(&field, &arm, &q);
        for i in 0..arm.dof() {
            let (dq, up, down) = rom_terms(&arm, gamma, i, q[i]);
            let l = arm.variables()[i].limits.unwrap();
            let x = ((q[i] - l.upper) / dq).abs().max((q[i] - l.lower).abs() / dq);
            // −∂τᵢ/∂qᵢ = K(e⁺ + e⁻)/Δq (same rounding argument as Eq. 10, |x| ≤ 1.1γ).
            let exact = k * (up + down) / dq;
            assert!((hm[(i, i)] - exact).abs() <= 4.0 * EPS * exact * (1.0 + x), "posture {n}, H[{i},{i}]");
            for j in 0..arm.dof() {
                let tau_p = torques(&mut field, &arm, &with(&q, j, h));
                let tau_m = torques(&mut field, &arm, &with(&q, j, -h));
                let fd = -(tau_p[i] - tau_m[i]) / (2.0 * h);
                if i == j {
                    // τ''' = −K(e⁺ + e⁻)/Δq³ (×2 margin); δτ ≲ 4ε(1 + |x|)K(e⁺ + e⁻).
                    let tol = 2.0 * h * h / 6.0 * exact / (dq * dq) + 4.0 * EPS * (1.0 + x) * k * (up + down) / h;
                    assert!((hm[(i, i)] - fd).abs() <= tol, "posture {n}, H[{i},{i}] = {} vs {fd}", hm[(i, i)]);
                } else {
                    // τᵢ depends on qᵢ alone: bit-for-bit unchanged, and H has no coupling.
                    assert_eq!(tau_p[i], tau_m[i], "posture {n}: τ{i} moved with q{j}");
                    assert_eq!(hm[(i, j)], 0.0, "posture {n}: H[{i},{j}]");
                }
            }
        }
    }
}

#[test]
fn posture_field_is_a_joint_space_spring() {
    let arm = Model::paper_arm();
    let mut rng = Rng::new(19);
    for _ in 0..SAMPLES {
        let (q, rest, k) = (rng.posture(&arm, 0.0), rng.posture(&arm, 0.0), rng.uniform_in(0.1, 10.0));
        let mut field = PostureField::new(rest.clone(), k).unwrap();
        let tau = torques(&mut field, &arm, &q);
        let hm = stiffness(&field, &arm, &q);
        for i in 0..arm.dof() {
            // τ = k(q_rest − q): one subtraction and one product, ≤ 2ε relative each.
            let expected = k * (rest[i] - q[i]);
            assert!((tau[i] - expected).abs() <= 4.0 * EPS * k * (rest[i].abs() + q[i].abs()));
            for j in 0..arm.dof() {
                assert_eq!(hm[(i, j)], if i == j { k } else { 0.0 });
            }
        }
    }
}

#[test]
fn position_stiffness_is_exact_where_the_force_vanishes() {
    // −∂τ/∂q = JᵀKJ − (∂Jᵀ/∂q)KF: at p_T = x(q) the force F vanishes, so Gauss–Newton is exact.
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    let mut rng = Rng::new(23);
    let h = 2e-5;
    let mut worst: f64 = 0.0;
    for n in 0..SAMPLES {
        let q = rng.posture(&arm, 0.0);
        let k = if n % 2 == 0 { Matrix3::identity() * 50.0 } else { rng.spd(50.0) };
        let knorm = k.norm();
        let mut field = PositionField::new(hand, fixed(hand_position(&arm, &q)), Stiffness::Matrix(k)).unwrap();
        let hm = stiffness(&field, &arm, &q);
        // Against the test's own JᵀKJ from the 6×7 Jacobian: ~3·7 roundings of terms ≤ ‖K‖L².
        let j = data_at(&arm, &q).jacobian(&arm, hand, &hand_position(&arm, &q).into());
        let jl = j.fixed_rows::<3>(0);
        let jkj = jl.transpose() * k * jl;
        assert!((&hm - &jkj).amax() <= 32.0 * EPS * knorm * L * L, "posture {n}: H ≠ JᵀKJ");
        // τ = −∂E/∂q, so ∂³τᵢ/∂qⱼ³ is a 4th derivative of E = ½eᵀKe: at most
        // ½·(4 + 6 + 4)‖K‖L² = 7‖K‖L² from the terms without e, plus ‖K‖|e|L with |e| ≤ Lh.
        // δτ ≲ √3·δx·‖K‖L (the force from a position error δx, through |J| ≤ L).
        let tol = h * h / 6.0 * knorm * (7.0 * L * L + L * L * h) + 3f64.sqrt() * 32.0 * EPS * L * knorm * L / h;
        for c in 0..arm.dof() {
            let tp = torques(&mut field, &arm, &with(&q, c, h));
            let tm = torques(&mut field, &arm, &with(&q, c, -h));
            for r in 0..arm.dof() {
                let fd = -(tp[r] - tm[r]) / (2.0 * h);
                let err = (hm[(r, c)] - fd).abs();
                worst = worst.max(err / tol);
                assert!(
                    err <= tol,
                    "posture {n}: H[{r},{c}] = {} vs −∂τ/∂q = {fd} (|Δ| {err:e} > {tol:e})",
                    hm[(r, c)]
                );
            }
        }
    }
    println!("position stiffness: worst |H + ∂τ/∂q| / tol = {worst:.3}");
}

#[test]
fn stiffness_products_are_the_gauss_newton_matrix_applied() {
    // add_stiffness_product must equal (JᵀKJ)·v for position, (J_ρᵀKJ_ρ)·v for pose (J_ρ = G J_ω,
    // Eq. A26, with the reference rotation folded in), and the dense diagonal for range of
    // motion and posture: each built here from the test's own 6×7 Jacobian. Far from the
    // target (random goals), so that the position field's dense H (with curvature) would not
    // do. Round-off: ~3·7 roundings of terms ≤ ‖K‖(1 + r)²L²|v| per entry.
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    let mut rng = Rng::new(71);
    for n in 0..SAMPLES {
        let q = rng.posture(&arm, 0.1);
        let v: Vec<f64> = (0..arm.dof()).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
        let vnorm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let data = data_at(&arm, &q);
        let state = State { model: &arm, data: &data, q: &q };
        let p = data.frame_position(hand);
        let j = data.jacobian(&arm, hand, &p);
        let (jl, ja) = (j.fixed_rows::<3>(0).into_owned(), j.fixed_rows::<3>(3).into_owned());
        let k = rng.spd(50.0);
        let reference = Rotation3::from_scaled_axis(rng.vector(1.0));
        let product = |field: &dyn Field| {
            let mut out = vec![0.0; arm.dof()];
            assert!(field.stiffness_forms().products(), "{} offers a product", field.name());
            field.add_stiffness_product(&state, &CLOCK, &mut FieldWork::default(), &v, &mut out);
            out
        };
        let check = |name: &str, got: &[f64], want: &nalgebra::DVector<f64>, scale: f64| {
            let tol = 64.0 * EPS * scale * vnorm;
            for (i, (g, w)) in got.iter().zip(want.iter()).enumerate() {
                assert!((g - w).abs() <= tol, "posture {n}: {name} product[{i}] = {g} vs {w} (tol {tol:e})");
            }
        };
        let vd = nalgebra::DVector::from_column_slice(&v);

        let position = PositionField::new(hand, fixed(rng.vector(1.0)), Stiffness::Matrix(k)).unwrap();
        check("position", &product(&position), &(jl.transpose() * k * &jl * &vd), k.norm() * L * L);

        let mut pose =
            PoseField::new(hand, fixed(rng.vector(0.5)), Stiffness::Matrix(k)).unwrap().relative_to(reference);
        pose.begin(&state).unwrap();
        let rho = rotation::rodrigues_from_rotation(&(reference.inverse() * data.frame_pose(hand).rotation)).unwrap();
        let j_rho = rotation::rodrigues_rate(&rho) * reference.inverse().matrix() * &ja;
        let r = rho.norm();
        check("pose", &product(&pose), &(j_rho.transpose() * k * &j_rho * &vd), k.norm() * (1.0 + r).powi(4));

        let rom = RangeOfMotion::new(1.0, 50.0).unwrap();
        let h = stiffness(&rom, &arm, &q);
        check("range of motion", &product(&rom), &(&h * &vd), h.amax());

        let posture = PostureField::new(vec![0.1; arm.dof()], 3.0).unwrap();
        check("posture", &product(&posture), &(&vd * 3.0), 3.0);
    }
}

fn invalid<T: std::fmt::Debug>(r: Result<T, FieldError>) -> bool {
    matches!(r, Err(FieldError::Invalid { .. }))
}

#[test]
fn bad_inputs_are_typed_errors() {
    let arm = Model::paper_arm();
    let hand = arm.frame_id("hand_tip").unwrap();
    let g = GateId(0);
    let good = Vector3::new(0.2, -0.3, 0.5);
    for bad in [f64::NAN, f64::INFINITY] {
        let v = Vector3::new(0.1, bad, 0.0);
        assert!(invalid(MovingTarget::toward(g, v, Stiffness::Isotropic(1.0))));
        assert!(invalid(MovingTarget::toward(g, good, Stiffness::Isotropic(1.0)).unwrap().starting_at(v)));
        assert!(invalid(PositionField::reach(hand, v, g, 1.0, 50.0)));
        assert!(invalid(PositionField::new(hand, fixed(good), Stiffness::Matrix(Matrix3::identity() * bad))));
        assert!(invalid(PoseField::new(hand, fixed(good), Stiffness::Matrix(Matrix3::identity() * bad))));
    }
    for k in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(invalid(Stiffness::isotropic(k)));
        assert!(invalid(Stiffness::rotated(k, 0.1)));
        assert!(invalid(PositionField::reach(hand, good, g, k, 50.0)));
        assert!(invalid(PositionField::reach(hand, good, g, 1.0, k)));
        assert!(invalid(PoseField::reach(hand, &Rotation3::identity(), g, 1.0, k)));
        assert!(invalid(RangeOfMotion::new(k, 50.0)));
        assert!(invalid(RangeOfMotion::new(1.0, k)));
        assert!(invalid(PostureField::new(vec![0.0; 7], k)));
    }
    // |α| ≥ 90° turns the rotated field into a repeller.
    assert!(invalid(Stiffness::rotated(1.0, std::f64::consts::FRAC_PI_2)));
    assert!(invalid(PostureField::new(vec![0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0], 1.0)));
    // A rest posture of the wrong length is accepted at construction and refused at `begin`.
    let q = arm.mid_configuration();
    let data = data_at(&arm, &q);
    let state = State { model: &arm, data: &data, q: &q };
    for len in [6, 8] {
        let mut field = PostureField::new(vec![0.0; len], 1.0).unwrap();
        assert!(invalid(field.begin(&state)), "rest of length {len}");
    }
    assert!(PostureField::new(vec![0.0; 7], 1.0).unwrap().begin(&state).is_ok());
}
