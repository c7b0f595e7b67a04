//! The terminal-attractor gate Γ of appendix A1 (Eq. A1) and block A (Eq. 4) against
//! computations written here, independently of the library's formulas.
//!
//! Reference: ξ(τ) = 6τ⁵ − 15τ⁴ + 10τ³, τ = (t − t₀)/T; u = 1 − ξ; Γ = ξ̇/u = −(ln u)˙ (A1);
//! σ = ∫Γ = −ln u. Derivatives of ln u are written out below so that every finite-difference
//! tolerance can be derived from the step.

use nalgebra::{Matrix3, Vector3};
use pmp_field::{Clock, GateId, MovingTarget, Stiffness};
use pmp_synergy::analysis;
use pmp_synergy::{Gate, GateError, min_jerk};

const EPS: f64 = f64::EPSILON;
const T0: f64 = 0.3;
const T: f64 = 0.8;

fn gate() -> Gate {
    Gate::terminal(T0, T).unwrap()
}

/// The minimum-jerk polynomial, written as in the paper (not the library's Horner form).
fn xi_poly(tau: f64) -> f64 {
    6.0 * tau.powi(5) - 15.0 * tau.powi(4) + 10.0 * tau.powi(3)
}

/// u = 1 − ξ and its first three time derivatives at τ, for the gate (T0, T).
/// u is evaluated as ξ(1 − τ) (the profile's symmetry) so that it keeps relative accuracy near
/// the deadline; that identity is itself checked in `xi_is_the_minimum_jerk_polynomial`.
/// dξ/dτ = 30τ²(1−τ)², d²ξ/dτ² = 60τ(1−τ)(1−2τ), d³ξ/dτ³ = 60(1 − 6τ + 6τ²).
fn u_derivatives(tau: f64) -> [f64; 4] {
    let d1 = 30.0 * tau * tau * (1.0 - tau).powi(2);
    let d2 = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau);
    let d3 = 60.0 * (1.0 - 6.0 * tau + 6.0 * tau * tau);
    [xi_poly(1.0 - tau), -d1 / T, -d2 / (T * T), -d3 / T.powi(3)]
}

/// Γ, Γ' and Γ'' (time derivatives) from Γ = −(ln u)'.
fn gamma_and_derivatives(tau: f64) -> [f64; 3] {
    let [u, u1, u2, u3] = u_derivatives(tau);
    let (a, b, c) = (u1 / u, u2 / u, u3 / u);
    // (ln u)' = a, (ln u)'' = b − a², (ln u)''' = c − 3ab + 2a³.
    [-a, -(b - a * a), -(c - 3.0 * a * b + 2.0 * a * a * a)]
}

fn time(tau: f64) -> f64 {
    T0 + T * tau
}

/// τ on a linear grid plus remaining fractions s = 1 − τ log-spaced down to `s_min`.
fn taus(s_min: f64) -> Vec<f64> {
    let mut v: Vec<f64> = (1..100).map(|k| k as f64 / 100.0).collect();
    // 8 points per decade of s, from s = 0.1 down to s_min.
    let n = (-8.0 * s_min.log10()).round() as i32;
    v.extend((8..=n).map(|k| 1.0 - 10f64.powf(-(k as f64) / 8.0)));
    v
}

/// Absolute round-off bound δσ of σ = −ln u. u = s³(10 − 15s + 6s²): the bracket sums terms up
/// to 31 in size, so its absolute error is ≲ 31ε; near the opening (u ≈ 1) that is δσ ≈ 32ε,
/// near the deadline (bracket ≈ 10) a few ε relative to u, i.e. a few ε absolute in σ. The
/// logarithm adds ε|σ|. Hence δσ ≤ 32ε + 4εσ over the whole gate.
fn sigma_error(sigma: f64) -> f64 {
    32.0 * EPS + 4.0 * EPS * sigma
}

#[test]
fn gamma_vanishes_outside_and_is_positive_inside() {
    let g = gate();
    for t in [-1.0, 0.0, T0 - 1e-9, T0, T0 + T, T0 + T + 1e-9, 5.0] {
        assert_eq!(g.gamma(t), 0.0, "Γ({t}) must be 0 outside (t₀, t₀+T)");
    }
    for tau in taus(1e-9) {
        let t = time(tau);
        assert!(g.gamma(t) > 0.0 && g.gamma(t).is_finite(), "Γ({t}) = {}", g.gamma(t));
    }
    // Just inside the opening: Γ ≈ 3τ²/T > 0 (τ = 1e-6 s / T is representable).
    assert!(g.gamma(T0 + 1e-6) > 0.0);
}

#[test]
fn gamma_equals_the_closed_form() {
    // Γ = ξ̇/(1 − ξ) from the test's own derivatives. Both sides are a handful of roundings of
    // quantities of relative accuracy ~ε (u is evaluated in its accurate form), plus the
    // library's s = 1 − (t − t₀)/T, which carries an absolute error ≲ 2ε(|t|/T) and therefore a
    // relative error in Γ ≈ 3/s near the deadline of 2ε|t|/(T s)·1 (Γ ∝ 1/s) and, near the
    // start, 2·2ε|t|/(T τ) (Γ ∝ τ²). Hence rel tol = 32ε + 8ε(|t|/T)(1/s + 1/τ).
    let g = gate();
    for tau in taus(1e-9) {
        let t = time(tau);
        // The test's τ is recomputed from t so that both sides see the same instant.
        let tau_t = (t - T0) / T;
        let expected = gamma_and_derivatives(tau_t)[0];
        let rel = (g.gamma(t) - expected).abs() / expected;
        let tol = 32.0 * EPS + 8.0 * EPS * (t.abs() / T) * (1.0 / (1.0 - tau_t) + 1.0 / tau_t);
        assert!(rel <= tol, "τ = {tau_t}: Γ = {} vs {expected} (rel {rel:e} > {tol:e})", g.gamma(t));
    }
}

#[test]
fn sigma_derivative_is_gamma() {
    // Central difference D = (σ(t+h) − σ(t−h))/2h. Truncation ≤ h²/6·max|σ'''| = h²/6·max|Γ''|
    // over [t−h, t+h]; with h ≤ sT/100 (s = remaining fraction) Γ'' varies by ≤ (1.01)³ ≈ 3 %
    // there, covered by a factor 2 on |Γ''(t)|. Round-off: σ carries δσ (see `sigma_error`),
    // so D carries ≲ 2δσ/2h = δσ/h.
    let g = gate();
    for tau in taus(1e-4) {
        let (t, s) = (time(tau), 1.0 - tau);
        let h = (1e-6 * T).min(0.01 * s * T).min(0.01 * tau * T);
        let d = (g.sigma(t + h) - g.sigma(t - h)) / (2.0 * h);
        let [gamma, _, gamma2] = gamma_and_derivatives(tau);
        let tol = 2.0 * h * h / 6.0 * gamma2.abs() + sigma_error(g.sigma(t + h)) / h;
        assert!((d - gamma).abs() <= tol, "τ = {tau}: dσ/dt = {d} vs Γ = {gamma} (|Δ| > {tol:e})");
    }
}

/// Composite 5-point Gauss–Legendre quadrature of f on [a, b] with n panels.
fn gauss_legendre(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let x = [0.0, 0.538_469_310_105_683_1, -0.538_469_310_105_683_1, 0.906_179_845_938_664, -0.906_179_845_938_664];
    let w = [
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_5,
        0.478_628_670_499_366_5,
        0.236_926_885_056_189_1,
        0.236_926_885_056_189_1,
    ];
    let h = (b - a) / n as f64;
    (0..n)
        .map(|i| {
            let mid = a + (i as f64 + 0.5) * h;
            x.iter().zip(&w).map(|(xk, wk)| wk * f(mid + 0.5 * h * xk)).sum::<f64>() * 0.5 * h
        })
        .sum()
}

#[test]
fn integral_equals_quadrature_of_gamma() {
    let g = gate();
    let intervals = [(0.0, 0.5), (0.1, 0.9), (0.3, 0.7), (0.5, 0.99), (0.9, 0.999), (0.01, 0.02)];
    for (ta, tb) in intervals {
        let (a, b) = (time(ta), time(tb));
        // Γ is smooth on [a, b] (b stays short of the deadline): the 10th-order rule converges
        // like n⁻¹⁰, so |Q_n − Q_2n| bounds the error of Q_n (the error of Q_2n is ~1000×
        // smaller). Round-off: 5n terms each ~ε relative, and the library's ln(ξ(s_a)/ξ(s_b))
        // is within ~2δσ of its exact value.
        let n = 400;
        let (q1, q2) = (gauss_legendre(|t| g.gamma(t), a, b, n), gauss_legendre(|t| g.gamma(t), a, b, 2 * n));
        let exact = g.integral(a, b);
        let tol = (q1 - q2).abs() + 10.0 * n as f64 * EPS * q2.abs() + 2.0 * sigma_error(g.sigma(b));
        assert!((exact - q2).abs() <= tol, "[{ta}, {tb}]: ∫Γ = {exact} vs quadrature {q2} (tol {tol:e})");
        // The integral is also σ(b) − σ(a) by definition of σ.
        assert!((exact - (g.sigma(b) - g.sigma(a))).abs() <= 2.0 * sigma_error(g.sigma(b)));
    }
    // From before the gate: the whole progress. To (or past) the deadline: ∞. Outside: 0.
    assert_eq!(g.integral(T0 - 1.0, time(0.5)), g.sigma(time(0.5)));
    assert_eq!(g.integral(time(0.2), T0 + T), f64::INFINITY);
    assert_eq!(g.integral(time(0.999_999), T0 + T + 1.0), f64::INFINITY);
    assert_eq!(g.integral(T0 - 2.0, T0 - 1.0), 0.0);
    assert_eq!(g.integral(T0 + T + 1.0, T0 + T + 2.0), 0.0);
}

#[test]
fn xi_is_the_minimum_jerk_polynomial() {
    // The polynomial's terms are ≤ 15 in size and the sum takes ~6 roundings: |Δ| ≤ 6·15·ε,
    // plus the library's 1 − ξ(s) (one more ε) and the ε|t|/T error of τ itself times ξ' ≤ 1.875.
    let g = gate();
    for tau in taus(1e-9) {
        let t = time(tau);
        let tau_t = (t - T0) / T;
        let tol = 100.0 * EPS + 2.0 * 1.875 * EPS * t.abs() / T;
        assert!((g.xi(t) - xi_poly(tau_t)).abs() <= tol, "ξ({tau_t}) = {} vs {}", g.xi(t), xi_poly(tau_t));
        // The symmetry u_derivatives relies on: 1 − ξ(τ) = ξ(1 − τ), same bound.
        assert!((1.0 - xi_poly(tau_t) - xi_poly(1.0 - tau_t)).abs() <= 100.0 * EPS);
    }
    assert_eq!(g.xi(T0 - 1.0), 0.0);
    assert_eq!(g.xi(T0), 0.0);
    assert_eq!(g.xi(T0 + T), 1.0);
    assert_eq!(g.xi(T0 + T + 1.0), 1.0);
}

#[test]
fn time_and_gamma_at_sigma_invert_sigma() {
    let g = gate();
    assert_eq!(g.time_at_sigma(0.0), T0);
    assert_eq!(g.time_at_sigma(f64::INFINITY), T0 + T);
    assert_eq!(g.gamma_at_sigma(f64::INFINITY), f64::INFINITY);
    // Down to the last 1e-9·T before the deadline, log-spaced toward it.
    for tau in taus(1e-9) {
        let t = time(tau);
        let sigma = g.sigma(t);
        let [gamma, gamma1, _] = gamma_and_derivatives((t - T0) / T);
        // σ(t) is known to an absolute δσ (`sigma_error`). The inverse maps δσ to
        // δt = δσ/Γ (its exact conditioning, large near the opening where Γ → 0) and adds its
        // own rounding of t = t₀ + T(1 − s): ≲ 4ε(|t₀| + T).
        let dsigma = sigma_error(sigma);
        let tol_t = dsigma / gamma + 4.0 * EPS * (T0.abs() + T);
        let back = g.time_at_sigma(sigma);
        assert!((back - t).abs() <= tol_t, "τ = {tau}: t = {t}, back {back} (|Δ| {:e} > {tol_t:e})", (back - t).abs());
        // Γ(σ) vs Γ(t): the same δσ moves Γ by |dΓ/dσ|·δσ = |Γ'/Γ|·δσ/Γ… relative; plus the
        // few roundings of the formula. Relative bound: |Γ'|/Γ²·δσ + 16ε.
        let rel_tol = gamma1.abs() / (gamma * gamma) * dsigma + 16.0 * EPS;
        let rel = (g.gamma_at_sigma(sigma) - g.gamma(t)).abs() / g.gamma(t);
        assert!(
            rel <= rel_tol,
            "τ = {tau}: Γ(σ) = {} vs Γ(t) = {} (rel {rel:e} > {rel_tol:e})",
            g.gamma_at_sigma(sigma),
            g.gamma(t)
        );
    }
}

fn target(p0: Vector3<f64>, goal: Vector3<f64>, k: f64) -> MovingTarget {
    MovingTarget::toward(GateId(0), goal, Stiffness::isotropic(k).unwrap()).unwrap().starting_at(p0).unwrap()
}

#[test]
fn block_a_with_k1_equal_b_is_the_minimum_jerk_polynomial() {
    // Eq. (4) with K₁ = B: p_T = p₀ + (I − e^{−σ})(P − p₀) and e^{−σ} = 1 − ξ, so
    // p_T = p₀ + (P − p₀)ξ(t). Round-off: e^{−σ} = exp(ln u) is within ~(2 + σ)ε relative of u,
    // i.e. ≲ 4ε absolute (u(2 + σ) ≤ 2 for u ≤ 1), plus the polynomial's 100ε (above), both
    // times |P − p₀|, plus ε|p₀| per addition. The bound is 1e-9; this is far tighter.
    let (p0, goal) = (Vector3::new(0.1, -0.2, 0.4), Vector3::new(0.5, 0.3, -0.2));
    let d = goal - p0;
    let a = target(p0, goal, 1.0);
    let g = gate();
    let tol = 110.0 * EPS * d.norm() + 4.0 * EPS * p0.norm() + 2.0 * 1.875 * EPS * (T0 + T) / T * d.norm();
    assert!(tol <= 1e-9);
    let mut worst: f64 = 0.0;
    for tau in taus(1e-9) {
        let t = time(tau);
        let expected = p0 + d * xi_poly((t - T0) / T);
        let err = (a.value(&Clock { t, sigma: &[g.sigma(t)] }) - expected).norm();
        worst = worst.max(err);
        assert!(err <= tol, "τ = {tau}: |Δ| = {err:e} > {tol:e}");
    }
    assert!(worst <= tol);
    // At and after the deadline (σ = ∞) the target is p₀ + (P − p₀): the goal to two roundings.
    assert!(
        (a.value(&Clock { t: T0 + T, sigma: &[g.sigma(T0 + T)] }) - goal).norm()
            <= 2.0 * EPS * (p0.norm() + goal.norm())
    );
}

#[test]
fn block_a_speed_peaks_at_mid_gate() {
    // Samples every dt from 0; T0 + T/2 = 0.7 falls between samples (0.7/dt = 538.46).
    let g = gate();
    let a = target(Vector3::zeros(), Vector3::new(0.3, 0.1, 0.0), 1.0);
    let dt = 0.0013;
    let t: Vec<f64> = (0..=((T0 + T) / dt) as usize).map(|k| k as f64 * dt).collect();
    let x: Vec<Vector3<f64>> = t.iter().map(|&ti| a.value(&Clock { t: ti, sigma: &[g.sigma(ti)] })).collect();
    let v = analysis::speed(&t, &x);
    let peak = analysis::peak_time(&t, &v);
    // The speed ∝ ξ'(τ) = 30(1/16 − w²/2 + w⁴), w = τ − ½, is even about the peak (and so is
    // its central difference). A parabola through three samples at offsets δ + kh (|δ| ≤ h/2,
    // h = dt/T) of f = c₀ − c₂w² − c₄w⁴ puts the vertex at −δ[1 + (c₄/c₂)(h² − 4δ²)]: an error
    // ≤ |δ|·2·h² ≤ h³ in τ (|c₄/c₂| = 2). Factor 2 for the neglected terms; the speed's
    // round-off (~1e-13 relative) moves the vertex by ~1e-13/(c₂h²/c₀)·h, negligible.
    let h = dt / T;
    let tol = 2.0 * h.powi(3) * T;
    assert!((peak - (T0 + T / 2.0)).abs() <= tol, "peak at {peak}, |Δ| {:e} > {tol:e}", (peak - 0.7).abs());
}

#[test]
fn block_a_with_k1_not_b_follows_the_power_of_one_minus_xi() {
    // p_T = P + (p₀ − P)e^{−(K₁/B)σ} = P + (p₀ − P)(1 − ξ)^{K₁/B}. The test's 1 − ξ (direct
    // polynomial, ≤ τ = 0.99 so 1 − ξ ≥ 1e-5) carries an absolute error ≲ 100ε, i.e. a relative
    // one 100ε/u, raised to the power k: relative k·100ε/u. Plus (2 + kσ)ε from exp/ln.
    let (p0, goal) = (Vector3::new(0.0, 0.2, 0.1), Vector3::new(-0.4, 0.5, 0.3));
    let g = gate();
    for k in [0.4, 2.5] {
        let a = target(p0, goal, k);
        for tau in (1..100).map(|i| i as f64 / 100.0) {
            let t = time(tau);
            let u = 1.0 - xi_poly((t - T0) / T);
            let expected = goal + (p0 - goal) * u.powf(k);
            let scale = (p0 - goal).norm() * u.powf(k);
            let tol = scale * (k * 100.0 * EPS / u + (2.0 + k * g.sigma(t)) * EPS) + 4.0 * EPS * goal.norm();
            let err = (a.value(&Clock { t, sigma: &[g.sigma(t)] }) - expected).norm();
            assert!(err <= tol, "k = {k}, τ = {tau}: |Δ| = {err:e} > {tol:e}");
        }
    }
}

#[test]
fn strokes_are_spaced_by_one_minus_overlap() {
    for (t0, dur, n, overlap) in [(0.0, 1.0, 2, 0.5), (0.2, 0.5, 12, 0.5), (1.0, 0.3, 4, 0.0), (0.0, 2.0, 3, 0.25)] {
        let gates = Gate::strokes(t0, dur, n, overlap).unwrap();
        assert_eq!(gates.len(), n);
        for (i, g) in gates.iter().enumerate() {
            // Start i opens after i advances of (1 − overlap)T; a few roundings of ≤ |t₀| + nT.
            let expected = t0 + i as f64 * dur * (1.0 - overlap);
            let tol = 4.0 * EPS * (t0.abs() + n as f64 * dur);
            assert!((g.start() - expected).abs() <= tol, "stroke {i}: {} vs {expected}", g.start());
            let end = g.end().unwrap();
            assert!((end - g.start() - dur).abs() <= tol, "stroke {i} lasts {}", end - g.start());
            if i > 0 {
                // The next opens when the previous has run 1 − overlap of its course: ξ_prev
                // there equals ξ(1 − overlap).
                let prev = &gates[i - 1];
                assert!((prev.xi(g.start()) - xi_poly(1.0 - overlap)).abs() <= 1e-12);
            }
        }
    }
    assert!(Gate::strokes(0.0, 1.0, 0, 0.5).unwrap().is_empty());
}

#[test]
fn bad_gates_are_typed_errors() {
    for d in [0.0, -1.0, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(Gate::terminal(0.0, d), Err(GateError::Duration(d)));
    }
    for d in [0.0, -1.0] {
        assert_eq!(Gate::strokes(0.0, d, 2, 0.5), Err(GateError::Duration(d)));
    }
    // A non-finite duration is refused by `strokes` too, as the duration (it is checked before
    // the start times t₀ + i·T(1 − overlap) are computed).
    assert_eq!(Gate::strokes(0.0, f64::INFINITY, 2, 0.5), Err(GateError::Duration(f64::INFINITY)));
    assert!(matches!(Gate::strokes(0.0, f64::NAN, 2, 0.5), Err(GateError::Duration(d)) if d.is_nan()));
    assert!(matches!(Gate::terminal(0.0, f64::NAN), Err(GateError::Duration(d)) if d.is_nan()));
    assert!(matches!(Gate::terminal(f64::NAN, 1.0), Err(GateError::Start(s)) if s.is_nan()));
    assert_eq!(Gate::terminal(f64::INFINITY, 1.0), Err(GateError::Start(f64::INFINITY)));
    assert!(matches!(Gate::strokes(f64::NAN, 1.0, 2, 0.5), Err(GateError::Start(s)) if s.is_nan()));
    assert!(matches!(Gate::constant(f64::NAN, 1.0), Err(GateError::Start(s)) if s.is_nan()));
    assert_eq!(Gate::constant(0.0, -1.0), Err(GateError::Rate(-1.0)));
    assert!(matches!(Gate::constant(0.0, f64::NAN), Err(GateError::Rate(r)) if r.is_nan()));
}

#[test]
fn rotated_stiffness_decay_is_the_matrix_exponential() {
    // exp(−σK)v from nalgebra's Padé scaling-and-squaring against the library's closed form
    // e^{−σkc}(cos(σks)I − sin(σks)J). Padé is accurate to ~ε·‖σK‖ per squaring level, so with
    // ‖σK‖ ≤ 10 (≤ 4 squarings) the relative error is ≲ 1e-14; 1e-12·|v| leaves margin for the
    // closed form's own trigonometric roundings (≲ 4ε·σk).
    let v = Vector3::new(0.3, -0.7, 0.2);
    for (k, alpha_deg) in [(1.0, -15.0), (2.0, 30.0), (0.5, 80.0), (1.0, 0.0)] {
        let alpha = f64::to_radians(alpha_deg);
        let stiffness = Stiffness::rotated(k, alpha).unwrap();
        let (s, c) = alpha.sin_cos();
        // §3: K = k[[cos α, sin α], [−sin α, cos α]] in the plane, k along z.
        let kmat = Matrix3::new(k * c, k * s, 0.0, -k * s, k * c, 0.0, 0.0, 0.0, k);
        assert!((stiffness.matrix() - kmat).amax() <= EPS * k);
        for sigma in [0.0, 0.1, 1.0, 3.0, 10.0 / k] {
            let expected = (kmat * -sigma).exp() * v;
            let got = stiffness.decay(sigma, &v);
            assert!(
                (got - expected).norm() <= 1e-12 * v.norm(),
                "k {k}, α {alpha_deg}°, σ {sigma}: {got} vs {expected}"
            );
        }
        assert_eq!(stiffness.decay(f64::INFINITY, &v), Vector3::zeros());
    }
}

/// A re-timed gate keeps Γ and σ continuous at the change, closes exactly when asked, and
/// satisfies Γ·(time left) = h(τ) = 30τ²/(1 + 3τ + 6τ²) of a minimum-jerk gate, which bounds
/// how far it can be stretched (h < 3).
#[test]
fn a_retimed_gate_continues_smoothly_and_closes_when_asked() {
    let g = Gate::terminal(0.0, 1.0).unwrap();
    for (t, duration) in [(0.2, 1.5), (0.4, 0.8), (0.4, 0.3), (0.7, 0.35), (0.95, 0.05)] {
        let r = g.retimed(t, duration).unwrap();
        assert_eq!(r.end(), Some(t + duration), "closes when asked");
        let (gamma, sigma) = (g.gamma(t), g.sigma(t));
        assert!((r.gamma(t) - gamma).abs() <= 1e-12 * gamma, "Γ continuous at {t}: {gamma} vs {}", r.gamma(t));
        assert!((r.sigma(t) - sigma).abs() <= 1e-12 * (1.0 + sigma), "σ continuous at {t}");
        // The inverse clock agrees with the forward one on the new course.
        for u in [0.1, 0.5, 0.9] {
            let ti = t + u * duration;
            let (back, gamma_back) = r.clock_at_sigma(r.sigma(ti));
            assert!((back - ti).abs() <= 1e-12, "t(σ(t)) at {ti}: {back}");
            assert!((gamma_back - r.gamma(ti)).abs() <= 1e-9 * r.gamma(ti));
        }
        assert_eq!(r.sigma(t + duration), f64::INFINITY);
    }
    // h(τ) → 3: at 60 % Γ = h(0.6)/0.4 s, so 3/Γ is the longest smooth duration.
    let h = |tau: f64| 30.0 * tau * tau / (1.0 + 3.0 * tau + 6.0 * tau * tau);
    assert!((g.gamma(0.6) * 0.4 - h(0.6)).abs() < 1e-12);
    let longest = 3.0 / g.gamma(0.6);
    assert!(g.retimed(0.6, 0.999 * longest).is_ok());
    assert!(matches!(g.retimed(0.6, longest), Err(GateError::TooLong { .. })));
    // Before it opens, a re-timed gate is a fresh one from now.
    let fresh = Gate::terminal(0.5, 1.0).unwrap().retimed(0.2, 0.6).unwrap();
    assert_eq!(fresh.end(), Some(0.2 + 0.6));
    assert!((fresh.start() - 0.2).abs() < 1e-15 && fresh.gamma(0.2) == 0.0 && fresh.sigma(0.2) == 0.0);
    assert!((fresh.xi(0.5) - min_jerk(0.5)).abs() < 1e-12);
    assert!(g.retimed(0.4, 0.0).is_err() && g.retimed(f64::NAN, 1.0).is_err());
}

/// A gate's times are bounded by MAX_GATE_TIME (10⁹ s): a stroke sequence opening at −1e308 s
/// ran for minutes, its memory growing (issue 25), because t₀ + T rounds to t₀ there.
#[test]
fn absurd_gate_times_and_stroke_counts_are_refused() {
    use pmp_synergy::{MAX_GATE_TIME, MAX_STROKES};
    assert_eq!(Gate::strokes(-1e308, 0.4, 3, 0.5), Err(GateError::Start(-1e308)));
    assert_eq!(Gate::terminal(0.0, 1e308), Err(GateError::Duration(1e308)));
    assert_eq!(Gate::constant(2e9, 1.0), Err(GateError::Start(2e9)));
    assert_eq!(Gate::strokes(0.0, 0.4, MAX_STROKES + 1, 0.5), Err(GateError::Strokes(MAX_STROKES + 1)));
    // Every stroke's start is checked: strokes of 10⁹ s advancing 0.5·10⁹ s each pass 10⁹ s
    // at the fourth.
    assert!(matches!(Gate::strokes(0.0, MAX_GATE_TIME, MAX_STROKES, 0.5), Err(GateError::Start(_))));
    let g = Gate::terminal(0.0, 1.0).unwrap();
    assert_eq!(g.retimed(-1e308, 1.0), Err(GateError::Start(-1e308)));
    // At the bounds they are gates.
    assert!(Gate::terminal(-MAX_GATE_TIME, MAX_GATE_TIME).is_ok());
    assert_eq!(Gate::strokes(0.0, 0.4, MAX_STROKES, 0.5).map(|g| g.len()), Ok(MAX_STROKES));
}
