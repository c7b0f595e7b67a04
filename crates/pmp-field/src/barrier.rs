//! The barrier law shared by the constraint fields: a repulsion that vanishes, with its slope,
//! at the influence distance d₀ and grows without bound toward contact. Each is `#[inline]`:
//! the collision fields of pmp-collide call them per pair, across the crate boundary.

/// The law holds below this fraction of d₀ (see [`barrier_force`]).
const FLOOR: f64 = 1e-4;

/// (f(d), −f′(d)) of the barrier f(d) = k (d₀/d − 1)² at clearance `d` (0 beyond d₀), in the
/// spirit of Eq. 10's range of motion: C¹ at d₀ (f and f′ vanish there), growing like
/// k (d₀/d)² as d → 0. Evaluated at max(d, 10⁻⁴ d₀): below that (and for d ≤ 0) the force
/// holds at its ceiling ~10⁸ k, huge but finite.
#[inline]
pub fn barrier_force(d: f64, d0: f64, k: f64) -> (f64, f64) {
    if d >= d0 {
        return (0.0, 0.0);
    }
    let d = d.max(FLOOR * d0);
    let x = d0 / d - 1.0;
    (k * x * x, 2.0 * k * x * d0 / (d * d))
}

/// U(d) = k [d₀²(1/d − 1/d₀) − 2 d₀ ln(d₀/d) + d₀ − d], the potential of [`barrier_force`]
/// above its floor (f = −U′), 0 beyond d₀: unbounded as d → 0, so that no finite attraction
/// can push through.
#[inline]
pub fn barrier_potential(d: f64, d0: f64, k: f64) -> f64 {
    if d >= d0 {
        return 0.0;
    }
    k * (d0 * d0 * (1.0 / d - 1.0 / d0) - 2.0 * d0 * (d0 / d).ln() + d0 - d)
}

/// How near the barrier is to being broken at clearance `d` (a paced field's
/// [`hold`](crate::Field::hold)): 0 beyond d₀/20, 1 at contact, a smoothstep between.
#[inline]
pub fn barrier_hold(d: f64, d0: f64) -> f64 {
    let x = (1.0 - d / (0.05 * d0)).clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}
