//! The likelihood of an observation under one candidate's path, at one onset and duration.

use nalgebra::Vector3;
use pmp_synergy::min_jerk;

use crate::HandPath;

/// ln(2π).
pub(crate) const LN_TAU: f64 = 1.837_877_066_409_345_5;

/// The log-likelihood of the samples after the first, given one candidate's path.
///
/// Per sample i (τᵢ = (tᵢ − t₀)/T, ξ the gate's minimum-jerk profile):
/// xᵢ = P(τᵢ) + (c + δ)·(1 − ξ(τᵢ)) + eᵢ, eᵢ ~ N(0, vᵢ I), vᵢ = σ² + ε²|P(τᵢ) − P(0)|².
/// * P is the covert path from the observer's start posture, c = x₀ − P(0) the offset of the
///   first observed position from the covert start (≈ 0 when the start was inferred from it).
/// * δ is the unknown error of x₀ as the true start (x₀ is a noisy sample: δ ~ N(0, σ² I)).
///   A start offset decays as 1 − ξ: the moving target starts at the true hand and closes
///   (1 − e^(−K₁σ)) = ξ (K₁ = 1) of the way to the goal; a straight minimum-jerk path does
///   exactly the same. δ is marginalised in closed form (Gaussian), so the first sample's
///   information enters through δ's prior and the sample itself is left out of the sum.
/// * ε|P(τ) − P(0)| is the model error: a partner is not the observer (other gains, another
///   posture for the same hand position, another speed profile), and that error grows with the
///   distance the hand has moved; at the onset the prediction is exact.
pub(crate) struct Likelihood<'a> {
    pub t: &'a [f64],
    pub x: &'a [Vector3<f64>],
    pub path: &'a HandPath,
    pub offset: Vector3<f64>,
    pub noise2: f64,
    pub model_error2: f64,
    /// κ² of the deviation process, relative to the squared distance the path moves (0: none;
    /// see [`Likelihood::eval_deviating`]).
    pub deviation2: f64,
}

impl Likelihood<'_> {
    /// ln p(samples 1.. | t₀, T), δ marginalised. Allocation-free.
    pub fn eval(&self, onset: f64, duration: f64) -> f64 {
        if self.deviation2 > 0.0 { self.eval_deviating(onset, duration) } else { self.eval_every(onset, duration, 1) }
    }

    /// The same over every `stride`-th sample (1, 1 + stride, …): the coarse search's cheaper
    /// stand-in, whose maximum lies near the full one's.
    pub fn eval_every(&self, onset: f64, duration: f64, stride: usize) -> f64 {
        let inv_t = 1.0 / duration;
        let start = self.path.start();
        let inv_noise2 = 1.0 / self.noise2;
        let (mut chi2, mut a) = (0.0, inv_noise2);
        let mut b = Vector3::zeros();
        // Σ ln vᵢ = n ln σ² + ln Π (vᵢ/σ²): one logarithm per 32 samples, not one per sample
        // (each ratio is 1 + (ε d/σ)² ≤ ~10³, so 32 of them stay far from overflow).
        let (mut ln_ratio, mut product, mut n) = (0.0, 1.0, 0usize);
        for (t, x) in self.t.iter().zip(self.x).skip(1).step_by(stride.max(1)) {
            let tau = (t - onset) * inv_t;
            let p = self.path.at(tau);
            // 1 − ξ(τ) = ξ(1 − τ): the profile is symmetric (min_jerk clamps to [0, 1]).
            let w = min_jerk(1.0 - tau);
            let r = x - p - self.offset * w;
            let ratio = 1.0 + self.model_error2 * inv_noise2 * (p - start).norm_squared();
            let inv_v = inv_noise2 / ratio;
            chi2 += r.norm_squared() * inv_v;
            b += r * (w * inv_v);
            a += w * w * inv_v;
            product *= ratio;
            n += 1;
            if n % 32 == 0 {
                ln_ratio += product.ln();
                product = 1.0;
            }
        }
        let n = n as f64;
        let ln_v = n * self.noise2.ln() + ln_ratio + product.ln();
        // ∫ N(δ; 0, σ²I) Πᵢ N(rᵢ; wᵢ δ, vᵢ I) dδ, per coordinate: a = 1/σ² + Σ wᵢ²/vᵢ,
        // b = Σ wᵢ rᵢ / vᵢ.
        -0.5 * chi2 - 1.5 * ln_v - 1.5 * n * LN_TAU + 0.5 * b.norm_squared() / a - 1.5 * (a * self.noise2).ln()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The likelihood against the explicit Gaussian log-density of the stacked residuals: per
    /// coordinate, r ~ N(0, diag(vᵢ) + σ² w wᵀ) (the start error δ integrated out by hand, as
    /// covariance), on a small case with a curved path and a start offset.
    #[test]
    fn the_likelihood_is_the_gaussian_density_of_the_stacked_residuals() {
        use nalgebra::{DMatrix, DVector};
        let points: Vec<Vector3<f64>> = (0..=100)
            .map(|i| {
                let s = i as f64 / 100.0;
                Vector3::new(0.3 * s, 0.1 * s * s, -0.05 * s)
            })
            .collect();
        let path = HandPath::from_points(points).unwrap();
        let t: Vec<f64> = (0..9).map(|i| 0.1 * i as f64).collect();
        let x: Vec<Vector3<f64>> = t
            .iter()
            .enumerate()
            .map(|(i, &t)| path.at((t - 0.05) / 1.2) + Vector3::new(0.002 * (i as f64).sin(), 0.003, -0.001 * i as f64))
            .collect();
        let offset = Vector3::new(0.004, -0.002, 0.001);
        let (noise2, model_error2) = (4e-6, 0.05f64.powi(2));
        let like = Likelihood { t: &t, x: &x, path: &path, offset, noise2, model_error2, deviation2: 0.0 };
        let (onset, duration) = (0.05, 1.2);
        let n = t.len() - 1;
        let mut explicit = 0.0;
        for c in 0..3 {
            let mut cov = DMatrix::<f64>::zeros(n, n);
            let (mut r, mut w) = (DVector::<f64>::zeros(n), DVector::<f64>::zeros(n));
            for i in 0..n {
                let tau = (t[i + 1] - onset) / duration;
                let p = path.at(tau);
                w[i] = min_jerk(1.0 - tau);
                r[i] = (x[i + 1] - p - offset * w[i])[c];
                cov[(i, i)] = noise2 + model_error2 * (p - path.start()).norm_squared();
            }
            cov += &w * w.transpose() * noise2;
            let chol = cov.cholesky().unwrap();
            let ln_det: f64 = chol.l().diagonal().iter().map(|d| 2.0 * d.ln()).sum();
            explicit += -0.5 * r.dot(&chol.solve(&r)) - 0.5 * ln_det - 0.5 * n as f64 * LN_TAU;
        }
        let computed = like.eval(onset, duration);
        assert!((computed - explicit).abs() < 1e-9 * explicit.abs(), "{computed} vs {explicit}");
    }

    /// The closed-form marginalisation of the start error δ against brute-force quadrature: per
    /// coordinate, ∫ N(δ; 0, σ²) Πᵢ N(rᵢ − wᵢ δ; 0, vᵢ) dδ by the midpoint rule over ±25σ
    /// (the integrand is Gaussian, 0.1 µm steps against a width of ≥ 0.5 mm), on a small case
    /// with a curved path, a start offset and the model error.
    #[test]
    fn the_start_error_marginal_matches_quadrature() {
        let points: Vec<Vector3<f64>> =
            (0..=100).map(|i| i as f64 / 100.0).map(|s| Vector3::new(0.25 * s, 0.08 * s * s, 0.03 * s)).collect();
        let path = HandPath::from_points(points).unwrap();
        let t: Vec<f64> = (0..10).map(|i| 0.08 * i as f64).collect();
        let x: Vec<Vector3<f64>> = t
            .iter()
            .enumerate()
            .map(|(i, &t)| path.at((t - 0.04) / 0.9) + Vector3::new(0.003, -0.001 * i as f64, 0.002 * (i as f64).cos()))
            .collect();
        let offset = Vector3::new(0.002, 0.001, -0.003);
        let (noise2, model_error2) = (4e-6, 0.03f64.powi(2));
        let like = Likelihood { t: &t, x: &x, path: &path, offset, noise2, model_error2, deviation2: 0.0 };
        let (onset, duration) = (0.04, 0.9);
        let (half, steps) = (25.0 * noise2.sqrt(), 500_000);
        let h = 2.0 * half / steps as f64;
        let mut quadrature = 0.0;
        for c in 0..3 {
            let log_integrand = |delta: f64| {
                let mut l = -0.5 * delta * delta / noise2 - 0.5 * (LN_TAU + noise2.ln());
                for (ti, xi) in t.iter().zip(&x).skip(1) {
                    let tau = (ti - onset) / duration;
                    let p = path.at(tau);
                    let w = min_jerk(1.0 - tau);
                    let v = noise2 + model_error2 * (p - path.start()).norm_squared();
                    let r = xi[c] - p[c] - (offset[c] + delta) * w;
                    l -= 0.5 * r * r / v + 0.5 * (LN_TAU + v.ln());
                }
                l
            };
            let values: Vec<f64> = (0..steps).map(|k| log_integrand(-half + (k as f64 + 0.5) * h)).collect();
            let top = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            quadrature += top + (values.iter().map(|v| (v - top).exp()).sum::<f64>() * h).ln();
        }
        let closed = like.eval(onset, duration);
        assert!((closed - quadrature).abs() < 1e-6, "closed form {closed} vs quadrature {quadrature}");
    }
}
