//! Restarted GMRES for the implicit stages of long chains whose fields give their stiffness
//! only as products (else `woodbury` solves them exactly): (I + γh·C·H) k = r with H applied
//! as a product (O(n) per application), never formed. H is a sum of low-rank task terms
//! (rank ≤ 3 per position or pose field) plus a diagonal (range of motion, posture), so the
//! iteration converges in a handful of products, whatever n.

/// Workspace for GMRES(m) on vectors of length n (allocated once).
#[derive(Debug, Clone)]
pub(crate) struct Gmres {
    n: usize,
    m: usize,
    /// Orthonormal Krylov basis, m + 1 vectors of length n, contiguous.
    basis: Vec<f64>,
    /// Upper Hessenberg matrix, column-major (m + 1) × m.
    hess: Vec<f64>,
    cos: Vec<f64>,
    sin: Vec<f64>,
    /// The rotated right-hand side β e₁.
    g: Vec<f64>,
    work: Vec<f64>,
}

impl Gmres {
    pub(crate) fn new(n: usize, m: usize) -> Self {
        Self {
            n,
            m,
            basis: vec![0.0; (m + 1) * n],
            hess: vec![0.0; (m + 1) * m],
            cos: vec![0.0; m],
            sin: vec![0.0; m],
            g: vec![0.0; m + 1],
            work: vec![0.0; n],
        }
    }

    /// Solves A x = b from x = 0 to a relative residual `rtol`, with `apply(v, out)` setting
    /// out = A v. Returns the number of products, or `None` if `restarts` restarts did not
    /// converge (or a product was not finite).
    pub(crate) fn solve(
        &mut self,
        b: &[f64],
        x: &mut [f64],
        rtol: f64,
        restarts: usize,
        mut apply: impl FnMut(&[f64], &mut [f64]),
    ) -> Option<usize> {
        let (n, m) = (self.n, self.m);
        x.fill(0.0);
        let b_norm = norm(b);
        if b_norm == 0.0 {
            return Some(0);
        }
        if !b_norm.is_finite() {
            return None;
        }
        let mut products = 0;
        for _ in 0..=restarts {
            // r = b − A x into basis vector 0.
            apply(x, &mut self.work);
            products += 1;
            let (v0, _) = self.basis.split_at_mut(n);
            v0.iter_mut().zip(b).zip(&self.work).for_each(|((v, b), ax)| *v = b - ax);
            let beta = norm(v0);
            if !beta.is_finite() {
                return None;
            }
            if beta <= rtol * b_norm {
                return Some(products);
            }
            v0.iter_mut().for_each(|v| *v /= beta);
            self.g.fill(0.0);
            self.g[0] = beta;
            let mut k = 0;
            while k < m {
                // w = A v_k, orthogonalised against v_0…v_k (modified Gram–Schmidt).
                let (head, tail) = self.basis.split_at_mut((k + 1) * n);
                let w = &mut tail[..n];
                apply(&head[k * n..], w);
                products += 1;
                for j in 0..=k {
                    let vj = &head[j * n..(j + 1) * n];
                    let hjk = dot(w, vj);
                    self.hess[j + k * (m + 1)] = hjk;
                    w.iter_mut().zip(vj).for_each(|(w, v)| *w -= hjk * v);
                }
                let w_norm = norm(w);
                if !w_norm.is_finite() {
                    return None;
                }
                self.hess[k + 1 + k * (m + 1)] = w_norm;
                if w_norm > 0.0 {
                    w.iter_mut().for_each(|v| *v /= w_norm);
                }
                // Apply the previous Givens rotations to the new column, then a new one.
                let col = &mut self.hess[k * (m + 1)..(k + 1) * (m + 1)];
                for j in 0..k {
                    let (a, b) = (col[j], col[j + 1]);
                    col[j] = self.cos[j] * a + self.sin[j] * b;
                    col[j + 1] = -self.sin[j] * a + self.cos[j] * b;
                }
                let (a, b) = (col[k], col[k + 1]);
                let r = a.hypot(b);
                let (c, s) = if r == 0.0 { (1.0, 0.0) } else { (a / r, b / r) };
                (self.cos[k], self.sin[k]) = (c, s);
                col[k] = r;
                col[k + 1] = 0.0;
                self.g[k + 1] = -s * self.g[k];
                self.g[k] *= c;
                k += 1;
                if self.g[k].abs() <= rtol * b_norm || w_norm == 0.0 {
                    break;
                }
            }
            // Back-substitute H y = g (y in g's first k entries), then x += V y.
            for i in (0..k).rev() {
                let mut s = self.g[i];
                for j in i + 1..k {
                    s -= self.hess[i + j * (m + 1)] * self.g[j];
                }
                self.g[i] = s / self.hess[i + i * (m + 1)];
            }
            for j in 0..k {
                let yj = self.g[j];
                x.iter_mut().zip(&self.basis[j * n..(j + 1) * n]).for_each(|(x, v)| *x += yj * v);
            }
        }
        // Converged only if the last restart's true residual says so.
        apply(x, &mut self.work);
        let residual: f64 = b.iter().zip(&self.work).map(|(b, ax)| (b - ax) * (b - ax)).sum::<f64>().sqrt();
        (residual <= rtol * b_norm).then_some(products + 1)
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

#[cfg(test)]
mod tests {
    use super::Gmres;

    /// A = I + D + Uᵀ S U (D ≥ 0 diagonal with a few large entries, U 3×n, S SPD): the
    /// structure of I + γh·C·H. GMRES must match a dense solve and need few products.
    #[test]
    fn solves_identity_plus_low_rank_plus_diagonal() {
        let n = 200;
        let mut seed = 7_u64;
        let mut rand = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let u: Vec<[f64; 3]> = (0..n).map(|_| [rand(), rand(), rand()]).collect();
        let s = [[40.0, 3.0, 0.0], [3.0, 20.0, 1.0], [0.0, 1.0, 5.0]];
        let d: Vec<f64> = (0..n).map(|i| if i % 50 == 0 { 300.0 } else { 1e-3 * rand().abs() }).collect();
        let apply = |v: &[f64], out: &mut [f64]| {
            let mut uv = [0.0; 3];
            for (ui, vi) in u.iter().zip(v) {
                for r in 0..3 {
                    uv[r] += ui[r] * vi;
                }
            }
            let suv: Vec<f64> = (0..3).map(|r| (0..3).map(|c| s[r][c] * uv[c]).sum()).collect();
            for i in 0..n {
                out[i] = v[i] * (1.0 + d[i]) + (0..3).map(|r| u[i][r] * suv[r]).sum::<f64>();
            }
        };
        let b: Vec<f64> = (0..n).map(|_| rand()).collect();
        let mut x = vec![0.0; n];
        let mut gmres = Gmres::new(n, 30);
        let products = gmres.solve(&b, &mut x, 1e-12, 3, apply).expect("converges");
        // Dense reference: nalgebra LU of the same matrix.
        let mut a = nalgebra::DMatrix::zeros(n, n);
        let mut col = vec![0.0; n];
        for j in 0..n {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            apply(&e, &mut col);
            a.set_column(j, &nalgebra::DVector::from_column_slice(&col));
        }
        let reference = a.lu().solve(&nalgebra::DVector::from_column_slice(&b)).unwrap();
        let err = (nalgebra::DVector::from_column_slice(&x) - &reference).amax();
        // A is symmetric with eigenvalues in [1, ~400], so ‖A⁻¹‖ ≤ 1 and the 1e-12 relative
        // residual bounds GMRES's error by 1e-12·‖b‖ (‖b‖ ≈ 4). LU's own error is ~cond·ε·‖x‖
        // ≈ 400·2.2e-16·4 ≈ 4e-13; allow it ten times.
        let (b_norm, x_norm) = (b.iter().map(|v| v * v).sum::<f64>().sqrt(), reference.norm());
        let bound = 1e-12 * b_norm + 10.0 * 400.0 * f64::EPSILON * x_norm;
        assert!(err <= bound, "GMRES vs LU: {err:e} > {bound:e}");
        // Rank 3 + 4 large diagonal entries + a cluster near 1: ~8 directions, plus slack for
        // the tiny diagonal spread.
        assert!(products <= 20, "{products} products");
    }
}
