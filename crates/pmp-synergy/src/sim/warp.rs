//! The gesture's own clock: the map between real time t and the time s that every gate runs
//! on, and the gates as seen in real time through it.
//!
//! The gated flow keeps its path under any common, monotone change of the gates' clock: with
//! ds/dt = λ, dq/dt = λ·Σ_g Γ_g(s) C τ_g traces the same q(s) (the moving targets are
//! functions of σ, and σ_g(t) = σ_g(s(t))). Slowing the clock (λ < 1) where a gesture would
//! break a joint's rate limit, and only there, keeps the path and lets the rest stay on time.
//! [`Warp::Identity`] is the gesture as built, exactly (every map returns its argument).

use crate::Gate;

/// s(t), tabulated as K(s) = dt/ds (the slow-down factor) at nodes s₀ + i·h, linear between
/// them and constant beyond the ends; t(s₀) = s₀.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Warp {
    /// s = t.
    Identity,
    Table {
        s0: f64,
        h: f64,
        k: Vec<f64>,
        t: Vec<f64>,
    },
}

impl Warp {
    /// The warp with dt/ds = `k[i]` at s = s0 + i·h.
    pub fn table(s0: f64, h: f64, k: Vec<f64>) -> Self {
        let mut t = Vec::with_capacity(k.len());
        let mut acc = s0;
        for i in 0..k.len() {
            if i > 0 {
                acc += 0.5 * h * (k[i - 1] + k[i]);
            }
            t.push(acc);
        }
        Self::Table { s0, h, k, t }
    }

    /// The slow-down factor dt/ds at gesture time `s`.
    pub fn factor_at_s(&self, s: f64) -> f64 {
        match self {
            Self::Identity => 1.0,
            Self::Table { s0, h, k, .. } => {
                let x = (s - s0) / h;
                if x <= 0.0 {
                    return k[0];
                }
                let i = x.floor() as usize;
                if i + 1 >= k.len() {
                    return *k.last().expect("a table has nodes");
                }
                let u = x - i as f64;
                k[i] + (k[i + 1] - k[i]) * u
            }
        }
    }

    /// The slow-down factor dt/ds at real time `t`.
    pub fn factor_at_real(&self, t: f64) -> f64 {
        match self {
            Self::Identity => 1.0,
            warp => warp.factor_at_s(warp.s(t)),
        }
    }

    /// Real time at gesture time `s`.
    pub fn t(&self, s: f64) -> f64 {
        match self {
            Self::Identity => s,
            Self::Table { s0, h, k, t } => {
                if !s.is_finite() {
                    return s;
                }
                let x = (s - s0) / h;
                if x <= 0.0 {
                    return s0 + k[0] * (s - s0);
                }
                let i = x.floor() as usize;
                let last = k.len() - 1;
                if i >= last {
                    return t[last] + k[last] * (s - (s0 + last as f64 * h));
                }
                let u = x - i as f64;
                t[i] + h * u * (k[i] + 0.5 * (k[i + 1] - k[i]) * u)
            }
        }
    }

    /// Gesture time at real time `t` (the inverse of [`t`](Self::t)).
    pub fn s(&self, t: f64) -> f64 {
        match self {
            Self::Identity => t,
            Self::Table { s0, h, k, t: nodes } => {
                if !t.is_finite() {
                    return t;
                }
                if t <= *s0 {
                    return s0 + (t - s0) / k[0];
                }
                let last = k.len() - 1;
                if t >= nodes[last] {
                    return s0 + last as f64 * h + (t - nodes[last]) / k[last];
                }
                let i = nodes.partition_point(|&x| x <= t).saturating_sub(1).min(last - 1);
                // t − tᵢ = h·(kᵢ u + ½Δk u²): the root in [0, 1], in the form without
                // cancellation.
                let (b, a) = (h * k[i], 0.5 * h * (k[i + 1] - k[i]));
                let d = t - nodes[i];
                let u = 2.0 * d / (b + (b * b + 4.0 * a * d).max(0.0).sqrt());
                s0 + (i as f64 + u.clamp(0.0, 1.0)) * h
            }
        }
    }
}

/// A gate seen in real time through the warp: its events at real times, Γ per real second.
#[derive(Clone, Copy)]
pub(super) struct Clocked<'a> {
    pub gate: &'a Gate,
    pub warp: &'a Warp,
}

impl Clocked<'_> {
    /// When the gate opens (real time).
    pub fn start(&self) -> f64 {
        self.warp.t(self.gate.start())
    }

    /// Its deadline (real time; `None` for a constant gate).
    pub fn end(&self) -> Option<f64> {
        self.gate.end().map(|e| self.warp.t(e))
    }

    /// Γ per real second: Γ(s)·ds/dt.
    pub fn gamma(&self, t: f64) -> f64 {
        match self.warp {
            Warp::Identity => self.gate.gamma(t),
            warp => {
                let s = warp.s(t);
                self.gate.gamma(s) / warp.factor_at_s(s)
            }
        }
    }

    /// Progress σ at real time `t`.
    pub fn sigma(&self, t: f64) -> f64 {
        self.gate.sigma(self.warp.s(t))
    }

    /// (real t, Γ per real second) at progress σ.
    pub fn clock_at_sigma(&self, sigma: f64) -> (f64, f64) {
        let (s, gamma) = self.gate.clock_at_sigma(sigma);
        match self.warp {
            Warp::Identity => (s, gamma),
            warp => (warp.t(s), gamma / warp.factor_at_s(s)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Warp;

    #[test]
    fn a_table_warp_and_its_inverse_agree_and_integrate_the_factor() {
        // K rises linearly from 1 to 3 over [0, 1], then holds: t(1) = 2, t(2) = 5.
        let k: Vec<f64> = (0..=10).map(|i| 1.0 + 0.2 * i as f64).collect();
        let w = Warp::table(0.0, 0.1, k);
        assert!((w.t(1.0) - 2.0).abs() < 1e-12);
        assert!((w.t(2.0) - 5.0).abs() < 1e-12);
        assert!((w.t(-1.0) + 1.0).abs() < 1e-12);
        for i in 0..=300 {
            let s = -0.5 + i as f64 * 0.01;
            assert!((w.s(w.t(s)) - s).abs() < 1e-12, "s = {s}");
        }
        // dt/ds by a central difference against the factor.
        let (s, d) = (0.537, 1e-6);
        let dt_ds = (w.t(s + d) - w.t(s - d)) / (2.0 * d);
        assert!((dt_ds - w.factor_at_s(s)).abs() < 1e-8);
    }

    #[test]
    fn identity_is_exact() {
        let w = Warp::Identity;
        for x in [-1e308, -3.0, 0.0, 0.1, 1.0 / 3.0, 7.5] {
            assert_eq!(w.s(x), x);
            assert_eq!(w.t(x), x);
        }
    }
}
