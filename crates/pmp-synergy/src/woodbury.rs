//! Exact stage solves for long chains: (I + γh·C·H) k = b with H = D + Lᵀ S L (a diagonal plus
//! the tasks' low-rank rows, [`StiffnessFactors`]) and C diagonal, by the Woodbury identity.
//!
//! With A = I + γh·C·D (diagonal), U = γh·C·Lᵀ (n×r) and V = S·L (r×n), the stage matrix is
//! A + U V, and
//!   (A + U V)⁻¹ b = A⁻¹ b − A⁻¹ U Z⁻¹ V A⁻¹ b,   Z = I_r + γh·S·(L A⁻¹ C Lᵀ)   (r×r).
//! Forming Z costs O(n·r²) once per step; each of the four stages then costs O(n·r), against
//! a handful of O(n) kinematic passes per GMRES iteration. For symmetric positive semi-definite
//! S the eigenvalues of S·P (P = L A⁻¹ C Lᵀ ⪰ 0) are real and ≥ 0, so Z's are ≥ 1: Z is never
//! singular, whatever γh.

use pmp_field::StiffnessFactors;

use crate::lu;

/// One body's factored stiffness and the Woodbury factors of its stage matrix.
#[derive(Debug, Clone)]
pub(crate) struct Woodbury {
    /// H = D + Lᵀ S L at the step's start, unweighted by γh.
    pub(crate) factors: StiffnessFactors,
    /// C's diagonal (ones for C = I).
    compliance: Vec<f64>,
    /// Every field gave its factors at the step's start (else the step falls back to GMRES).
    pub(crate) complete: bool,
    /// 1/A = 1/(1 + γh c d), per joint.
    a_inv: Vec<f64>,
    gamma_h: f64,
    /// The LU factors of Z (r×r, column-major) and its pivots.
    z: Vec<f64>,
    piv: Vec<usize>,
    /// r-long scratch.
    lv: Vec<f64>,
    slv: Vec<f64>,
}

impl Woodbury {
    /// For a body of `compliance.len()` DoF with diagonal compliance `compliance`.
    pub(crate) fn new(compliance: Vec<f64>) -> Self {
        let n = compliance.len();
        Self {
            factors: StiffnessFactors::default(),
            compliance,
            complete: false,
            a_inv: vec![0.0; n],
            gamma_h: 0.0,
            z: Vec::new(),
            piv: Vec::new(),
            lv: Vec::new(),
            slv: Vec::new(),
        }
    }

    /// The same for a new gesture of a body of as many DoF, in these buffers: C's diagonal
    /// `compliance` (`None`: C = I).
    pub(crate) fn renew(&mut self, compliance: Option<&[f64]>) {
        match compliance {
            Some(c) => self.compliance.copy_from_slice(c),
            None => self.compliance.fill(1.0),
        }
        self.complete = false;
        self.gamma_h = 0.0;
    }

    /// Factors I + γh·C·H for γh = `gamma_h`; false if it cannot (A or Z singular, or a
    /// non-finite entry): the step then uses GMRES.
    pub(crate) fn factor(&mut self, gamma_h: f64) -> bool {
        let f = &self.factors;
        let r = f.rank();
        self.gamma_h = gamma_h;
        for ((a, c), d) in self.a_inv.iter_mut().zip(&self.compliance).zip(f.diagonal()) {
            let diag = 1.0 + gamma_h * c * d;
            if !(diag.is_finite() && diag > 0.0) {
                return false;
            }
            *a = 1.0 / diag;
        }
        self.lv.resize(r, 0.0);
        self.slv.resize(r, 0.0);
        self.piv.resize(r, 0);
        self.z.clear();
        self.z.resize(r * r, 0.0);
        // P = L A⁻¹ C Lᵀ (symmetric) into z.
        for b in 0..r {
            for a in b..r {
                let terms = f.row(a).iter().zip(f.row(b)).zip(&self.a_inv).zip(&self.compliance);
                let p: f64 = terms.map(|(((x, y), ai), c)| x * y * ai * c).sum();
                (self.z[a + b * r], self.z[b + a * r]) = (p, p);
            }
        }
        // z holds P; Z = I + γh S P, column by column.
        for b in 0..r {
            self.lv.copy_from_slice(&self.z[b * r..(b + 1) * r]);
            f.apply_s(&self.lv, &mut self.slv);
            for a in 0..r {
                self.z[a + b * r] = gamma_h * self.slv[a] + if a == b { 1.0 } else { 0.0 };
            }
        }
        if self.z.iter().any(|x| !x.is_finite()) {
            return false;
        }
        lu::factor(&mut self.z, r, &mut self.piv)
    }

    /// out = C·H·v (the stage right-hand side's W-product).
    pub(crate) fn product(&mut self, v: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        self.factors.add_product(v, &mut self.lv, &mut self.slv, out);
        out.iter_mut().zip(&self.compliance).for_each(|(o, c)| *o *= c);
    }

    /// b ← (I + γh·C·H)⁻¹ b, with the factors of [`factor`](Self::factor).
    pub(crate) fn solve(&mut self, b: &mut [f64]) {
        let f = &self.factors;
        let r = f.rank();
        // y = A⁻¹ b, then Z s = S L y.
        b.iter_mut().zip(&self.a_inv).for_each(|(x, a)| *x *= a);
        f.apply_l(b, &mut self.lv);
        f.apply_s(&self.lv, &mut self.slv);
        lu::solve(&self.z, r, &self.piv, &mut self.slv);
        // k = y − A⁻¹ γh C Lᵀ s.
        for (a, &s) in self.slv.iter().enumerate() {
            if s == 0.0 {
                continue;
            }
            let gs = self.gamma_h * s;
            for (((x, l), ai), c) in b.iter_mut().zip(f.row(a)).zip(&self.a_inv).zip(&self.compliance) {
                *x -= ai * c * gs * l;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

    /// The Woodbury solve against a dense LU of the assembled stage matrix, for two rank-3
    /// tasks (one with a non-symmetric S), a diagonal and a diagonal compliance, from a small
    /// step to a very stiff one.
    #[test]
    fn the_solve_is_that_of_the_assembled_matrix() {
        let n = 9;
        let compliance: Vec<f64> = (0..n).map(|i| 0.5 + 0.1 * i as f64).collect();
        let mut wb = Woodbury::new(compliance.clone());
        wb.factors.clear(n);
        (0..n).for_each(|i| wb.factors.add_diagonal(i, if i % 3 == 0 { 40.0 } else { 0.0 }));
        let s1 = Matrix3::new(50.0, 0.0, 0.0, 0.0, 50.0, 0.0, 0.0, 0.0, 50.0);
        wb.factors.add_rank3(|j| Vector3::new((j as f64).cos(), (0.3 * j as f64).sin(), 0.1 * j as f64), &s1);
        wb.factors.set_weight(0.7);
        let s2 = Matrix3::new(5.0, 1.0, 0.0, -1.0, 5.0, 0.0, 0.0, 0.0, 2.0);
        wb.factors.add_rank3(|j| Vector3::new(1.0, j as f64 - 4.0, (j * j) as f64 * 0.05), &s2);
        let l = DMatrix::from_fn(6, n, |a, j| wb.factors.row(a)[j]);
        let h = DMatrix::from_diagonal(&DVector::from_column_slice(wb.factors.diagonal()))
            + l.transpose() * wb.factors.s_dense() * &l;
        let c = DMatrix::from_diagonal(&DVector::from_column_slice(&compliance));
        let b: Vec<f64> = (0..n).map(|i| (1.3 * i as f64).sin()).collect();
        for gamma_h in [1e-3, 0.1, 10.0, 1e4] {
            assert!(wb.factor(gamma_h));
            let m = DMatrix::identity(n, n) + gamma_h * &c * &h;
            let expected = m.clone().lu().solve(&DVector::from_column_slice(&b)).unwrap();
            let mut k = b.clone();
            wb.solve(&mut k);
            // A backward-stable solve leaves a relative residual and forward error of a few ε·κ(M);
            // Woodbury is not backward stable in general, but with Z's eigenvalues ≥ 1 it loses
            // no more than that. κ(M) grows with γh (up to ~1e8 here): the bound follows it.
            let singular = m.clone().singular_values();
            let kappa = singular.max() / singular.min();
            let bound = 100.0 * f64::EPSILON * kappa;
            let residual = &m * DVector::from_column_slice(&k) - DVector::from_column_slice(&b);
            let rel = residual.norm() / DVector::from_column_slice(&b).norm();
            assert!(rel < bound, "γh {gamma_h}: residual {rel:e}, κ {kappa:e}");
            let diff = (DVector::from_column_slice(&k) - &expected).norm() / expected.norm();
            assert!(diff < bound, "γh {gamma_h}: against LU {diff:e}, κ {kappa:e}");
            println!("γh {gamma_h}: κ {kappa:.1e}, residual {rel:.1e}, against LU {diff:.1e}");
            let mut product = vec![0.0; n];
            wb.product(&b, &mut product);
            let expected = &c * &h * DVector::from_column_slice(&b);
            let err = (DVector::from_column_slice(&product) - &expected).norm() / expected.norm();
            assert!(err < 1e-13, "C·H·v {err:e}");
        }
    }
}
