//! The partner's deviation from a family's path, corrected by the deadline: the likelihood as a
//! Kalman filter over a minimum-jerk feedback process (see [`Likelihood::eval_deviating`]).

use nalgebra::Vector3;

use crate::likelihood::{LN_TAU, Likelihood};

/// The least remaining fraction of the gesture the deviation's correction is computed with:
/// the min-jerk feedback gains grow as 1/(1 − τ)³, and a deviation left so close to the
/// deadline is corrected within one step anyway.
const LEAST_REMAINING: f64 = 0.02;

impl Likelihood<'_> {
    /// The likelihood when the partner deviates from the path and corrects toward it: the
    /// observation is xᵢ = P(τᵢ) + e(τᵢ) + noise (variance vᵢ as in [`eval_every`]), where the
    /// deviation e (per coordinate: position, velocity, acceleration in τ) follows minimum-jerk
    /// feedback toward zero at the deadline (Hoff & Arbib 1993: the jerk that brings the
    /// current state to rest at the goal by τ = 1) driven by white jerk of intensity
    /// κ²|P(1) − P(0)|² (a partner's deviations grow with the size of the movement: signal-
    /// dependent noise). A deviation now must shrink as the deadline nears, so where a curved
    /// reach bends back toward the true goal, a wrong one's deviation keeps growing and costs
    /// noise. e starts at τ = 0 as the start error (c + δ, 0, 0); without noise it decays as
    /// (c + δ)(1 − ξ(τ)), and the likelihood is [`eval_every`]'s exactly (tested).
    ///
    /// A Kalman filter, one 3 × 3 covariance for the three coordinates (the process and the
    /// noise are isotropic): the exact noise-free transition between samples (the quintic from
    /// the current state to rest at τ = 1), and the step's noise as integrated white jerk
    /// (the feedback within one step left out: a step is ≤ 1/30 of the gesture). Allocation-free.
    ///
    /// [`eval_every`]: Self::eval_every
    pub fn eval_deviating(&self, onset: f64, duration: f64) -> f64 {
        let mut filter = Filter::new(self, onset, duration);
        for (t, x) in self.t.iter().zip(self.x).skip(1) {
            filter.step(self, *t, x);
        }
        filter.value(self.noise2)
    }
}

/// The deviation filter after some samples, at one onset, duration and κ: what
/// [`Likelihood::eval_deviating`] runs over every sample, and what a stream keeps and advances
/// by one sample per push.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Filter {
    onset: f64,
    inv_t: f64,
    /// Intensity of the white jerk (τ units).
    q: f64,
    cov: Mat3,
    /// Per coordinate: the deviation's position, velocity, acceleration.
    mean: Mat3,
    /// −½ Σ r²/s so far.
    chi: f64,
    /// The last τ the state was propagated to.
    done: f64,
    /// Σ ln(sᵢ/σ²) as ln_ratio + ln product, one logarithm per 8 samples: each ratio is ≥ 1
    /// and, with deviations of metres at the largest κ, below ~10⁸, so 8 of them stay finite.
    ln_ratio: f64,
    product: f64,
    n: usize,
    inv_noise2: f64,
}

impl Filter {
    /// Before the first sample after x₀: the deviation at τ = 0 is the start error (c + δ, 0, 0),
    /// δ ~ N(0, σ²).
    pub fn new(like: &Likelihood, onset: f64, duration: f64) -> Self {
        let (c, start) = (like.offset, like.path.start());
        Self {
            onset,
            inv_t: 1.0 / duration,
            q: like.deviation2 * (like.path.end() - start).norm_squared(),
            cov: [[like.noise2, 0.0, 0.0], [0.0; 3], [0.0; 3]],
            mean: [[c.x, 0.0, 0.0], [c.y, 0.0, 0.0], [c.z, 0.0, 0.0]],
            chi: 0.0,
            done: 0.0,
            ln_ratio: 0.0,
            product: 1.0,
            n: 0,
            inv_noise2: 1.0 / like.noise2,
        }
    }

    /// Takes in the sample (t, x), later than the last one taken.
    pub fn step(&mut self, like: &Likelihood, t: f64, x: &Vector3<f64>) {
        let tau = (t - self.onset) * self.inv_t;
        // Before the onset the hand rests (the deviation holds); after the deadline it is over.
        let (a, b) = (self.done.max(0.0), tau.min(1.0));
        if b > a {
            let f = transition(a, b);
            self.cov = add(&congruent(&f, &self.cov), &jerk_noise(self.q, b - a));
            for m in &mut self.mean {
                *m = apply(&f, m);
            }
        }
        self.done = self.done.max(tau);
        let p = like.path.at(tau);
        let r2 = like.noise2 + like.model_error2 * (p - like.path.start()).norm_squared();
        let cov = &mut self.cov;
        let s = cov[0][0] + r2;
        let inv_s = 1.0 / s;
        let gain = [cov[0][0] * inv_s, cov[1][0] * inv_s, cov[2][0] * inv_s];
        let mut r2_sum = 0.0;
        for (c, m) in self.mean.iter_mut().enumerate() {
            let r = x[c] - p[c] - m[0];
            r2_sum += r * r;
            for k in 0..3 {
                m[k] += gain[k] * r;
            }
        }
        self.chi -= 0.5 * r2_sum * inv_s;
        self.product *= s * self.inv_noise2;
        self.n += 1;
        if self.n.is_multiple_of(8) {
            self.ln_ratio += self.product.ln();
            self.product = 1.0;
        }
        let row = cov[0];
        for (i, g) in gain.iter().enumerate() {
            for j in 0..3 {
                cov[i][j] -= g * row[j];
            }
        }
    }

    /// ln p(the samples taken).
    pub fn value(&self, noise2: f64) -> f64 {
        let n = self.n as f64;
        self.chi - 1.5 * (n * (LN_TAU + noise2.ln()) + self.ln_ratio + self.product.ln())
    }
}

type Mat3 = [[f64; 3]; 3];

/// The noise-free transition of a deviation (position, velocity, acceleration in τ) from τ = a
/// to τ = b under minimum-jerk feedback to rest at τ = 1: the quintic Hermite basis with
/// zero end conditions, s = (b − a)/D, D = 1 − a (at least [`LEAST_REMAINING`]):
/// h₀ = 1 − 10s³ + 15s⁴ − 6s⁵, h₁ = s − 6s³ + 8s⁴ − 3s⁵, h₂ = ½(s² − 3s³ + 3s⁴ − s⁵).
fn transition(a: f64, b: f64) -> Mat3 {
    let d = (1.0 - a).max(LEAST_REMAINING);
    let inv_d = 1.0 / d;
    let s = ((b - a) * inv_d).min(1.0);
    let (s2, s3) = (s * s, s * s * s);
    let (s4, s5) = (s3 * s, s3 * s2);
    let h = [
        1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5,
        s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5,
        0.5 * (s2 - 3.0 * s3 + 3.0 * s4 - s5),
    ];
    let h1 = [
        -30.0 * s2 + 60.0 * s3 - 30.0 * s4,
        1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4,
        0.5 * (2.0 * s - 9.0 * s2 + 12.0 * s3 - 5.0 * s4),
    ];
    let h2 = [
        -60.0 * s + 180.0 * s2 - 120.0 * s3,
        -36.0 * s + 96.0 * s2 - 60.0 * s3,
        0.5 * (2.0 - 18.0 * s + 36.0 * s2 - 20.0 * s3),
    ];
    // p(b) = p h₀ + (v D) h₁ + (a D²) h₂; d/dτ = (1/D) d/ds.
    [[h[0], d * h[1], d * d * h[2]], [h1[0] / d, h1[1], d * h1[2]], [h2[0] / (d * d), h2[1] / d, h2[2]]]
}

/// The covariance of white jerk of intensity `q` integrated over `dt` (position, velocity,
/// acceleration).
fn jerk_noise(q: f64, dt: f64) -> Mat3 {
    let (d2, d3) = (dt * dt, dt * dt * dt);
    let (d4, d5) = (d3 * dt, d3 * d2);
    [
        [q * d5 / 20.0, q * d4 / 8.0, q * d3 / 6.0],
        [q * d4 / 8.0, q * d3 / 3.0, q * d2 / 2.0],
        [q * d3 / 6.0, q * d2 / 2.0, q * dt],
    ]
}

fn apply(f: &Mat3, m: &[f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| f[i][0] * m[0] + f[i][1] * m[1] + f[i][2] * m[2])
}

/// F P Fᵀ for a symmetric P (the result is symmetric: its upper triangle is computed).
fn congruent(f: &Mat3, p: &Mat3) -> Mat3 {
    let mut fp = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            fp[i][j] = f[i][0] * p[0][j] + f[i][1] * p[1][j] + f[i][2] * p[2][j];
        }
    }
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in i..3 {
            let v = fp[i][0] * f[j][0] + fp[i][1] * f[j][1] + fp[i][2] * f[j][2];
            out[i][j] = v;
            out[j][i] = v;
        }
    }
    out
}

fn add(a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] + b[i][j]))
}

#[cfg(test)]
mod tests {
    use nalgebra::{DMatrix, DVector};
    use pmp_synergy::min_jerk;

    use super::*;
    use crate::HandPath;

    /// A curved path, samples from before the onset to past the deadline, a start offset.
    fn case() -> (Vec<f64>, Vec<Vector3<f64>>, HandPath, Vector3<f64>) {
        let points: Vec<Vector3<f64>> = (0..=200)
            .map(|i| {
                let s = min_jerk(i as f64 / 200.0);
                Vector3::new(0.3 * s, 0.12 * s * s, -0.05 * s)
            })
            .collect();
        let path = HandPath::from_points(points).unwrap();
        let t: Vec<f64> = (0..14).map(|i| 0.1 * i as f64).collect();
        let x = t
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                let wobble = Vector3::new((3.0 * t).sin(), (2.0 * t).cos() - 1.0, t * t) * 0.01;
                path.at((t - 0.15) / 1.1) + wobble + Vector3::new(0.001 * (i as f64).cos(), 0.0, 0.0)
            })
            .collect();
        (t, x, path, Vector3::new(0.003, -0.002, 0.001))
    }

    /// Without the deviation process the filter is the closed-form likelihood (the start error
    /// decays as 1 − ξ, the model error as measurement variance), samples before the onset and
    /// after the deadline included.
    #[test]
    fn without_deviation_the_filter_is_the_closed_form_likelihood() {
        let (t, x, path, offset) = case();
        let like =
            Likelihood { t: &t, x: &x, path: &path, offset, noise2: 4e-6, model_error2: 0.0025, deviation2: 0.0 };
        let (filter, closed) = (like.eval_deviating(0.15, 1.1), like.eval_every(0.15, 1.1, 1));
        assert!((filter - closed).abs() < 1e-9 * closed.abs(), "{filter} vs {closed}");
    }

    /// The transition is the flow of a linear system: from a to b then b to c is a to c (the
    /// minimum-jerk path from a point on a minimum-jerk path is that path); it ends at rest at
    /// τ = 1; its velocity and acceleration rows are the derivatives of its position row in b
    /// (finite differences); and a start offset decays as 1 − ξ(τ).
    #[test]
    fn the_transition_is_the_min_jerk_flow() {
        let mul = |a: &Mat3, b: &Mat3| -> Mat3 {
            std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
        };
        let close = |a: &Mat3, b: &Mat3, tol: f64| (0..3).all(|i| (0..3).all(|j| (a[i][j] - b[i][j]).abs() < tol));
        let (a, b, c) = (0.1, 0.37, 0.8);
        assert!(close(&mul(&transition(b, c), &transition(a, b)), &transition(a, c), 1e-9));
        assert!(close(&transition(0.3, 1.0), &[[0.0; 3]; 3], 1e-12));
        let h = 1e-5;
        for j in 0..3 {
            let row = |b: f64, r: usize| transition(a, b)[r][j];
            let velocity = (row(b + h, 0) - row(b - h, 0)) / (2.0 * h);
            let acceleration = (row(b + h, 1) - row(b - h, 1)) / (2.0 * h);
            assert!((velocity - row(b, 1)).abs() < 1e-6 * (1.0 + velocity.abs()), "{velocity} vs {}", row(b, 1));
            assert!((acceleration - row(b, 2)).abs() < 1e-5 * (1.0 + acceleration.abs()));
        }
        for tau in [0.1, 0.5, 0.9] {
            assert!((transition(0.0, tau)[0][0] - (1.0 - min_jerk(tau))).abs() < 1e-12);
        }
    }

    /// The filter against the explicit Gaussian log-density of the stacked observations: the
    /// deviation at every sample a linear function of the start state and of each step's jerk
    /// noise, so per coordinate y − P ~ N(μ, Σ) with Σᵢⱼ = [Φᵢ P₀ Φⱼᵀ + Σₖ Φᵢₖ Qₖ Φⱼₖᵀ]₀₀ + δᵢⱼ vᵢ.
    #[test]
    fn the_filter_is_the_gaussian_density_of_the_stacked_observations() {
        let (t, x, path, offset) = case();
        let (noise2, model_error2, deviation2) = (4e-6, 0.0004, 9.0);
        let like = Likelihood { t: &t, x: &x, path: &path, offset, noise2, model_error2, deviation2 };
        let (onset, duration) = (0.15, 1.1);
        let q = deviation2 * (path.end() - path.start()).norm_squared();
        let taus: Vec<f64> = t[1..].iter().map(|t| (t - onset) / duration).collect();
        let n = taus.len();
        // Φ from τ = 0 to sample i, and the steps (F, Q) between samples, as the filter takes them.
        let mul = |a: &DMatrix<f64>, b: &DMatrix<f64>| a * b;
        let of = |m: &Mat3| DMatrix::from_fn(3, 3, |i, j| m[i][j]);
        let (mut steps, mut done) = (Vec::new(), 0.0f64);
        for &tau in &taus {
            let (a, b) = (done.max(0.0), tau.min(1.0));
            steps.push(if b > a {
                (of(&transition(a, b)), of(&jerk_noise(q, b - a)))
            } else {
                (DMatrix::identity(3, 3), DMatrix::zeros(3, 3))
            });
            done = done.max(tau);
        }
        // Φ(i ← k): the product of the steps k+1..=i.
        let phi = |i: usize, k: usize| (k + 1..=i).fold(DMatrix::<f64>::identity(3, 3), |m, s| mul(&steps[s].0, &m));
        let start_cov = DMatrix::from_fn(3, 3, |i, j| if i == 0 && j == 0 { noise2 } else { 0.0 });
        let mut cov = DMatrix::<f64>::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                let (pi, pj) = (mul(&phi(i, 0), &steps[0].0), mul(&phi(j, 0), &steps[0].0));
                let mut c = (&pi * &start_cov * pj.transpose())[(0, 0)];
                for (k, (_, noise)) in steps.iter().enumerate().take(i.min(j) + 1) {
                    c += (phi(i, k) * noise * phi(j, k).transpose())[(0, 0)];
                }
                cov[(i, j)] = c;
            }
            let p = path.at(taus[i]);
            cov[(i, i)] += noise2 + model_error2 * (p - path.start()).norm_squared();
        }
        let chol = cov.clone().cholesky().unwrap();
        let ln_det: f64 = chol.l().diagonal().iter().map(|d| 2.0 * d.ln()).sum();
        let mut explicit = 0.0;
        for c in 0..3 {
            let r = DVector::from_fn(n, |i, _| {
                let decay = (mul(&phi(i, 0), &steps[0].0))[(0, 0)];
                x[i + 1][c] - path.at(taus[i])[c] - offset[c] * decay
            });
            explicit += -0.5 * r.dot(&chol.solve(&r)) - 0.5 * ln_det - 0.5 * n as f64 * LN_TAU;
        }
        let filter = like.eval_deviating(onset, duration);
        assert!((filter - explicit).abs() < 1e-8 * explicit.abs(), "{filter} vs {explicit}");
    }
}
