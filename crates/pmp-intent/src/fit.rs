//! The fit of one candidate's path to an observation: the likelihood's maximisation over onset
//! t₀ and duration T, and the evidence (the likelihood marginalised over them and over κ).

use crate::deviation::Filter;
use crate::likelihood::{LN_TAU, Likelihood};

/// The search box and the shape of the likelihood.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Model {
    /// σ² of the measurement noise per coordinate (m²).
    pub noise2: f64,
    /// ε² of the model error, relative to the predicted displacement.
    pub model_error2: f64,
    /// Onset window [lo, hi] (s).
    pub onset: (f64, f64),
    /// ln T window.
    pub ln_duration: (f64, f64),
    /// Grid points in t₀ and in ln T.
    pub grid: (usize, usize),
}

/// The best fit of one candidate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Fit {
    pub onset: f64,
    pub duration: f64,
    /// ln p(observation | candidate, t₀*, T*).
    pub peak: f64,
    /// ln p(observation | candidate), t₀, ln T (Laplace) and κ marginalised.
    pub evidence: f64,
    /// The Laplace width: ln(evidence/peak) at the fitted κ.
    pub occam: f64,
    /// The deviation filters at (t₀*, T*), one per scale of [`DEVIATION_SCALES`], after the
    /// last sample.
    pub filters: [Filter; DEVIATION_SCALES.len()],
    /// Likelihood evaluations spent.
    pub evaluations: usize,
}

/// The factors on κ over which the evidence is marginalised (a log-uniform prior, κ/4 to 8κ):
/// partners deviate by different amounts (a straight reach by nearly none, a joint-space one by
/// many centimetres), and the fit is done at κ itself. Measured on the tuning seed: marginalised
/// this way every generator is at or above the velocity baseline; κ fixed, or one scale chosen
/// for all candidates by the total evidence, fell below it on the bowed and joint-space reaches.
pub(crate) const DEVIATION_SCALES: [f64; 6] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0];
/// The index of κ itself (factor 1) in [`DEVIATION_SCALES`].
const BASE_SCALE: usize = 2;

/// The coarse search looks at about this many samples (every k-th).
const COARSE_SAMPLES: usize = 24;

/// Fits t₀ and T: a grid over the window (t₀ uniform, T log-spaced), Nelder–Mead from its best
/// point in (t₀, ln T), then the Laplace evidence at the optimum.
///
/// Prior: t₀ and ln T uniform over the window. The evidence is
/// ln L* − ln(R₀ R₁) + ln 2π − ½ ln det(H + diag(2π/R₀², 2π/R₁²)), H the negative Hessian of
/// ln L at the optimum (finite differences, eigenvalues clamped at 0) and R the window sizes:
/// the Laplace approximation where the likelihood is peaked, and exactly L* where it is flat
/// (then the prior integrates to 1), e.g. in T before the hand has moved.
pub(crate) fn fit(like: &Likelihood, model: &Model) -> Fit {
    let (lo0, hi0) = model.onset;
    let (lo1, hi1) = model.ln_duration;
    let (n0, n1) = (model.grid.0.max(2), model.grid.1.max(2));
    let (h0, h1) = ((hi0 - lo0) / (n0 - 1) as f64, (hi1 - lo1) / (n1 - 1) as f64);
    let stride = like.t.len().div_ceil(COARSE_SAMPLES).max(1);
    let mut best = ([lo0, lo1], f64::NEG_INFINITY);
    for i in 0..n0 {
        for j in 0..n1 {
            let p = [lo0 + h0 * i as f64, lo1 + h1 * j as f64];
            let v = like.eval_every(p[0], p[1].exp(), stride);
            if v > best.1 {
                best = (p, v);
            }
        }
    }
    let search = Search { step: [0.5 * h0, 0.5 * h1], tolerance: [1e-5, 1e-4], spent: n0 * n1 };
    refine(like, model, best.0, &search)
}

/// Refits from an earlier fit `from` (the same candidate, a sample or a few ago), without the
/// grid: one Newton step from its (t₀, ln T) on the gradient and Hessian of central differences
/// (7 evaluations), the Laplace width from that Hessian. What a stream does per sample: the
/// optimum moves little from one sample to the next, and Nelder–Mead spent 30–50 evaluations
/// to find it again. Where the Hessian is not negative definite there (the likelihood still
/// flat or the optimum moved far), Nelder–Mead as [`fit`] does.
pub(crate) fn refit(like: &Likelihood, model: &Model, from: &Fit) -> Fit {
    let (lo0, hi0) = model.onset;
    let (lo1, hi1) = model.ln_duration;
    let clamp = |p: [f64; 2]| [p[0].clamp(lo0, hi0), p[1].clamp(lo1, hi1)];
    let start = clamp([from.onset, from.duration.ln()]);
    let mut evaluations = 0;
    let mut f = |p: [f64; 2]| {
        evaluations += 1;
        let p = clamp(p);
        like.eval(p[0], p[1].exp())
    };
    let [s0, s1] = start;
    let (d0, d1) = LAPLACE_STEPS;
    let centre = f(start);
    let (plus0, minus0) = (f([s0 + d0, s1]), f([s0 - d0, s1]));
    let (plus1, minus1) = (f([s0, s1 + d1]), f([s0, s1 - d1]));
    let (g0, g1) = ((plus0 - minus0) / (2.0 * d0), (plus1 - minus1) / (2.0 * d1));
    // The negative Hessian; its cross term from one more corner (first order in the steps).
    let h00 = -(plus0 - 2.0 * centre + minus0) / (d0 * d0);
    let h11 = -(plus1 - 2.0 * centre + minus1) / (d1 * d1);
    let h01 = -(f([s0 + d0, s1 + d1]) - plus0 - plus1 + centre) / (d0 * d1);
    let det = h00 * h11 - h01 * h01;
    if !(h00 > 0.0 && det > 0.0) {
        let search = Search { step: [4.0 * d0, 2.0 * d1], tolerance: [1e-5, 1e-4], spent: evaluations };
        return refine(like, model, start, &search);
    }
    // The step of the quadratic model, kept within a few steps of the start (a trust region).
    let step = [(h11 * g0 - h01 * g1) / det, (h00 * g1 - h01 * g0) / det];
    let step = [step[0].clamp(-4.0 * d0, 4.0 * d0), step[1].clamp(-4.0 * d1, 4.0 * d1)];
    let moved = clamp([s0 + step[0], s1 + step[1]]);
    let value = f(moved);
    let (p, peak) = if value > centre { (moved, value) } else { (start, centre) };
    let occam = laplace_from(model, h00, h01, h11);
    finish(like, p, peak, occam, evaluations)
}

/// How [`refine`] searches.
struct Search {
    /// Nelder–Mead's initial steps in (t₀, ln T).
    step: [f64; 2],
    /// Its stopping size of the simplex in (t₀, ln T).
    tolerance: [f64; 2],
    /// Evaluations already spent, for the count.
    spent: usize,
}

/// Nelder–Mead from `start`, then the Laplace evidence at the optimum.
fn refine(like: &Likelihood, model: &Model, start: [f64; 2], search: &Search) -> Fit {
    let Search { step, tolerance, spent } = *search;
    let (lo0, hi0) = model.onset;
    let (lo1, hi1) = model.ln_duration;
    let mut evaluations = spent;
    let mut f = |p: [f64; 2]| {
        evaluations += 1;
        like.eval(p[0].clamp(lo0, hi0), p[1].clamp(lo1, hi1).exp())
    };
    let (p, peak) = nelder_mead(&mut f, start, step, tolerance, 200);
    let p = [p[0].clamp(lo0, hi0), p[1].clamp(lo1, hi1)];
    let occam = laplace_width(&mut f, model, p, peak);
    finish(like, p, peak, occam, evaluations)
}

/// The fit at (t₀, ln T) = `p` with its peak and Laplace width: κ marginalised over
/// [`DEVIATION_SCALES`] (log-uniform prior), each at `p` with the same width:
/// ln Σ p(κ) p(x | κ). The filters are kept: a stream advances them.
fn finish(like: &Likelihood, p: [f64; 2], peak: f64, occam: f64, mut evaluations: usize) -> Fit {
    let pass = |deviation2: f64| {
        let scaled = Likelihood { deviation2, ..*like };
        let mut filter = Filter::new(&scaled, p[0], p[1].exp());
        for (t, x) in like.t.iter().zip(like.x).skip(1) {
            filter.step(&scaled, *t, x);
        }
        filter
    };
    let (filters, passes) = match like.deviation2 > 0.0 {
        true => (DEVIATION_SCALES.map(|scale| pass(like.deviation2 * scale * scale)), DEVIATION_SCALES.len()),
        false => ([pass(0.0); DEVIATION_SCALES.len()], 1),
    };
    evaluations += passes;
    let evidence = marginal(&filters, like.noise2) + occam;
    Fit { onset: p[0], duration: p[1].exp(), peak, evidence, occam, filters, evaluations }
}

/// ln of the mean over the scales of p(x | κ).
fn marginal(filters: &[Filter; DEVIATION_SCALES.len()], noise2: f64) -> f64 {
    let values = filters.map(|f| f.value(noise2));
    let top = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    top + (values.iter().map(|v| (v - top).exp()).sum::<f64>() / values.len() as f64).ln()
}

/// `fit` with the last sample of `like` taken in, at the same (t₀, T) and Laplace width: what a
/// stream does between refits (a few µs: one filter step per scale).
pub(crate) fn advance(like: &Likelihood, fit: &Fit) -> Fit {
    let (Some(t), Some(x)) = (like.t.last(), like.x.last()) else { return *fit };
    // Each filter holds its own scale's jerk intensity: the step reads only the path and noise.
    let mut filters = fit.filters;
    for filter in &mut filters {
        filter.step(like, *t, x);
    }
    let peak = filters[BASE_SCALE].value(like.noise2);
    Fit { peak, evidence: marginal(&filters, like.noise2) + fit.occam, filters, evaluations: 0, ..*fit }
}

/// Steps of the finite differences of the Hessian in (t₀, ln T): small against the peak's width
/// (a few ms, 1 % in T) yet far above the table's interpolation noise.
const LAPLACE_STEPS: (f64, f64) = (2e-3, 1e-2);

/// ln(evidence/peak) of the Laplace approximation at the optimum `p` of `f` (value `peak`):
/// the negative Hessian by central differences.
fn laplace_width(f: &mut impl FnMut([f64; 2]) -> f64, model: &Model, p: [f64; 2], peak: f64) -> f64 {
    let (d0, d1) = LAPLACE_STEPS;
    let mut at = |a: f64, b: f64| f([p[0] + a, p[1] + b]);
    let h00 = -(at(d0, 0.0) - 2.0 * peak + at(-d0, 0.0)) / (d0 * d0);
    let h11 = -(at(0.0, d1) - 2.0 * peak + at(0.0, -d1)) / (d1 * d1);
    let h01 = -(at(d0, d1) - at(d0, -d1) - at(-d0, d1) + at(-d0, -d1)) / (4.0 * d0 * d1);
    laplace_from(model, h00, h01, h11)
}

/// ln(evidence/peak) for the negative Hessian [[h00, h01], [h01, h11]] of ln L in (t₀, ln T).
fn laplace_from(model: &Model, h00: f64, h01: f64, h11: f64) -> f64 {
    let (r0, r1) = (model.onset.1 - model.onset.0, model.ln_duration.1 - model.ln_duration.0);
    let [e0, e1, c, s] = eigen_sym2(h00, h01, h11);
    let (e0, e1) = (e0.max(0.0), e1.max(0.0));
    // H⁺ = V diag(e) Vᵀ with V = [[c, −s], [s, c]], plus the prior's curvature.
    let (p0, p1) = (std::f64::consts::TAU / (r0 * r0), std::f64::consts::TAU / (r1 * r1));
    let a00 = e0 * c * c + e1 * s * s + p0;
    let a11 = e0 * s * s + e1 * c * c + p1;
    let a01 = (e0 - e1) * c * s;
    let det = a00 * a11 - a01 * a01;
    -(r0 * r1).ln() + LN_TAU - 0.5 * det.ln()
}

/// Eigen-decomposition of [[a, b], [b, d]]: [λ₀, λ₁, cos θ, sin θ], the first eigenvector
/// being (cos θ, sin θ).
fn eigen_sym2(a: f64, b: f64, d: f64) -> [f64; 4] {
    let theta = 0.5 * (2.0 * b).atan2(a - d);
    let (s, c) = theta.sin_cos();
    let l0 = a * c * c + 2.0 * b * c * s + d * s * s;
    let l1 = a * s * s - 2.0 * b * c * s + d * c * c;
    [l0, l1, c, s]
}

/// Maximises `f` from `start` by Nelder–Mead (2-D) with initial steps `step`, until the
/// simplex is within `tol` in every coordinate or `max` evaluations are spent.
fn nelder_mead(
    f: &mut impl FnMut([f64; 2]) -> f64,
    start: [f64; 2],
    step: [f64; 2],
    tol: [f64; 2],
    max: usize,
) -> ([f64; 2], f64) {
    // Minimise −f.
    let mut s = [start, [start[0] + step[0], start[1]], [start[0], start[1] + step[1]]];
    let mut v = [-f(s[0]), -f(s[1]), -f(s[2])];
    let mut spent = 3;
    let lerp = |a: [f64; 2], b: [f64; 2], t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
    while spent < max {
        // Order best (0) to worst (2).
        let mut idx = [0, 1, 2];
        idx.sort_by(|&i, &j| v[i].total_cmp(&v[j]));
        s = [s[idx[0]], s[idx[1]], s[idx[2]]];
        v = [v[idx[0]], v[idx[1]], v[idx[2]]];
        let small = (0..2).all(|k| {
            let (lo, hi) = s.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p[k]), h.max(p[k])));
            hi - lo <= tol[k]
        });
        if small {
            break;
        }
        let centroid = lerp(s[0], s[1], 0.5);
        let reflected = lerp(centroid, s[2], -1.0);
        let fr = -f(reflected);
        spent += 1;
        if fr < v[0] {
            let expanded = lerp(centroid, s[2], -2.0);
            let fe = -f(expanded);
            spent += 1;
            (s[2], v[2]) = if fe < fr { (expanded, fe) } else { (reflected, fr) };
        } else if fr < v[1] {
            (s[2], v[2]) = (reflected, fr);
        } else {
            let (towards, ft) = if fr < v[2] { (reflected, fr) } else { (s[2], v[2]) };
            let contracted = lerp(centroid, towards, 0.5);
            let fc = -f(contracted);
            spent += 1;
            if fc < ft {
                (s[2], v[2]) = (contracted, fc);
            } else {
                for i in 1..3 {
                    s[i] = lerp(s[0], s[i], 0.5);
                    v[i] = -f(s[i]);
                }
                spent += 2;
            }
        }
    }
    let best = (0..3).min_by(|&i, &j| v[i].total_cmp(&v[j])).unwrap_or(0);
    (s[best], -v[best])
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::HandPath;

    #[test]
    fn nelder_mead_finds_the_peak_of_a_tilted_quadratic() {
        let mut f =
            |p: [f64; 2]| -(3.0 * (p[0] - 0.3).powi(2) + 2.0 * (p[0] - 0.3) * (p[1] + 0.7) + (p[1] + 0.7).powi(2));
        let (p, v) = nelder_mead(&mut f, [0.0, 0.0], [0.1, 0.1], [1e-7, 1e-7], 500);
        assert!((p[0] - 0.3).abs() < 1e-6 && (p[1] + 0.7).abs() < 1e-6, "{p:?}");
        assert!(v > -1e-11);
    }

    /// The Laplace evidence against brute-force quadrature of the likelihood over the prior
    /// (t₀ uniform in its window, ln T uniform in its window) on a small case: a straight
    /// minimum-jerk path observed for 40 % of a 1 s reach, 2 mm of noise. The likelihood is
    /// peaked in both directions there, where the Laplace approximation holds: to 0.02 nats.
    #[test]
    fn the_laplace_evidence_matches_quadrature() {
        let (a, b) = (Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.3, 0.1, -0.05));
        let path = HandPath::straight(a, b);
        let (onset, duration) = (0.05, 1.0);
        let t: Vec<f64> = (0..46).map(|i| 0.01 * i as f64).collect();
        let mut seed = 7u64;
        let mut noise = || {
            // A sum of 12 uniforms − 6: a near-Gaussian N(0, 1), reproducible.
            (0..12)
                .map(|_| {
                    seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                    (seed >> 11) as f64 / (1u64 << 53) as f64
                })
                .sum::<f64>()
                - 6.0
        };
        let x: Vec<Vector3<f64>> = t
            .iter()
            .map(|&ti| path.at((ti - onset) / duration) + Vector3::new(noise(), noise(), noise()) * 0.002)
            .collect();
        let like = Likelihood {
            t: &t,
            x: &x,
            path: &path,
            offset: x[0] - a,
            noise2: 4e-6,
            model_error2: 0.0025,
            deviation2: 0.0,
        };
        let model = Model {
            noise2: 4e-6,
            model_error2: 0.0025,
            onset: (-0.1, 0.45),
            ln_duration: (0.3f64.ln(), 3f64.ln()),
            grid: (24, 16),
        };
        let fitted = fit(&like, &model);
        // ∫∫ L(t₀, T) p(t₀) p(ln T) dt₀ d ln T on a fine grid around the peak (the rest of the
        // window holds nothing: L falls by e^-50 within a few widths), midpoint rule.
        let (r0, r1) = (model.onset.1 - model.onset.0, model.ln_duration.1 - model.ln_duration.0);
        let (n, half0, half1) = (400, 0.06, 0.3);
        let (h0, h1) = (2.0 * half0 / n as f64, 2.0 * half1 / n as f64);
        let (c0, c1) = (fitted.onset, fitted.duration.ln());
        let (mut sum, mut edge) = (0.0, 0.0f64);
        for i in 0..n {
            for j in 0..n {
                let p0 = c0 - half0 + (i as f64 + 0.5) * h0;
                let p1 = c1 - half1 + (j as f64 + 0.5) * h1;
                if (model.onset.0..=model.onset.1).contains(&p0)
                    && (model.ln_duration.0..=model.ln_duration.1).contains(&p1)
                {
                    let l = (like.eval(p0, p1.exp()) - fitted.peak).exp();
                    sum += l * h0 * h1;
                    if i == 0 || j == 0 || i == n - 1 || j == n - 1 {
                        edge = edge.max(l);
                    }
                }
            }
        }
        // The box holds the mass: at its edges the likelihood is below 1e-6 of its peak.
        assert!(edge < 1e-6, "the quadrature box is too small: {edge:e} of the peak at its edge");
        let quadrature = fitted.peak + (sum / (r0 * r1)).ln();
        assert!((fitted.evidence - quadrature).abs() < 0.02, "Laplace {} vs quadrature {quadrature}", fitted.evidence);
    }

    #[test]
    fn the_base_scale_is_kappa_itself() {
        assert_eq!(DEVIATION_SCALES[BASE_SCALE], 1.0);
    }

    #[test]
    fn eigen_sym2_diagonalises() {
        let (a, b, d) = (2.0, -0.7, 0.5);
        let [l0, l1, c, s] = eigen_sym2(a, b, d);
        // A v = λ v for both eigenvectors.
        for (l, (x, y)) in [(l0, (c, s)), (l1, (-s, c))] {
            assert!((a * x + b * y - l * x).abs() < 1e-12 && (b * x + d * y - l * y).abs() < 1e-12);
        }
    }
}
