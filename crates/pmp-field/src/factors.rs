//! A body's stiffness in factored form, H = D + Lᵀ S L: a diagonal (range of motion, posture)
//! plus a low-rank part (each task's Jᵀ K J, of rank ≤ 3). Long chains solve their implicit
//! stages with it exactly in O(n·r²) (Woodbury), instead of iterating on products.

use nalgebra::{DMatrix, Matrix3, Vector3};

/// H = D + Lᵀ S L of one body, filled by [`Field::add_stiffness_factors`](crate::Field::add_stiffness_factors).
///
/// L is r×n (the task rows, r = the sum of the fields' ranks) and S is r×r, block-diagonal (one
/// block per field's task). Every entry a field adds is scaled by the current weight (its gate's
/// share, set by the scheduler). The buffers keep their capacity between steps: after the first
/// step, filling them allocates nothing.
#[derive(Debug, Clone, Default)]
pub struct StiffnessFactors {
    n: usize,
    weight: f64,
    diagonal: Vec<f64>,
    /// L, row-major: row a at a·n .. (a + 1)·n.
    rows: Vec<f64>,
    /// The diagonal blocks of S: (first row, size, the block column-major in `s`).
    blocks: Vec<(usize, usize, usize)>,
    s: Vec<f64>,
}

impl StiffnessFactors {
    /// Empties the factors for a body of `n` DoF (H = 0) and sets the weight to 1.
    pub fn clear(&mut self, n: usize) {
        self.n = n;
        self.weight = 1.0;
        self.diagonal.clear();
        self.diagonal.resize(n, 0.0);
        self.rows.clear();
        self.blocks.clear();
        self.s.clear();
    }

    /// Scales everything added from now on by `weight` (the scheduler's gate share).
    pub fn set_weight(&mut self, weight: f64) {
        self.weight = weight;
    }

    /// The body's DoF.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// r, the number of rows of L.
    pub fn rank(&self) -> usize {
        self.rows.len() / self.n.max(1)
    }

    /// D += weight · `d` at joint `i`.
    pub fn add_diagonal(&mut self, i: usize, d: f64) {
        self.diagonal[i] += self.weight * d;
    }

    /// H += weight · Cᵀ S C for a 3-row task, C's column j being `column(j)` (C = J for a
    /// position, J_ρ for a pose).
    pub fn add_rank3(&mut self, column: impl Fn(usize) -> Vector3<f64>, s: &Matrix3<f64>) {
        let (n, first) = (self.n, self.rank());
        self.rows.resize((first + 3) * n, 0.0);
        for j in 0..n {
            let c = column(j);
            for a in 0..3 {
                self.rows[(first + a) * n + j] = c[a];
            }
        }
        self.blocks.push((first, 3, self.s.len()));
        self.s.extend(s.iter().map(|x| self.weight * x));
    }

    /// D, one entry per joint.
    pub fn diagonal(&self) -> &[f64] {
        &self.diagonal
    }

    /// Row `a` of L.
    pub fn row(&self, a: usize) -> &[f64] {
        &self.rows[a * self.n..(a + 1) * self.n]
    }

    /// S as a dense r×r matrix (for tests and small checks; allocates).
    pub fn s_dense(&self) -> DMatrix<f64> {
        let r = self.rank();
        let mut m = DMatrix::zeros(r, r);
        for &(first, size, at) in &self.blocks {
            for j in 0..size {
                for i in 0..size {
                    m[(first + i, first + j)] = self.s[at + i + j * size];
                }
            }
        }
        m
    }

    /// out = S x (x and out of length r).
    pub fn apply_s(&self, x: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for &(first, size, at) in &self.blocks {
            for j in 0..size {
                let xj = x[first + j];
                for i in 0..size {
                    out[first + i] += self.s[at + i + j * size] * xj;
                }
            }
        }
    }

    /// out = L v (v of length n, out of length r).
    pub fn apply_l(&self, v: &[f64], out: &mut [f64]) {
        for (a, x) in out.iter_mut().enumerate() {
            *x = self.row(a).iter().zip(v).map(|(l, v)| l * v).sum();
        }
    }

    /// out += H v = D v + Lᵀ S (L v); `lv` and `slv` are r-long scratch.
    pub fn add_product(&self, v: &[f64], lv: &mut [f64], slv: &mut [f64], out: &mut [f64]) {
        self.apply_l(v, lv);
        self.apply_s(lv, slv);
        for ((o, d), x) in out.iter_mut().zip(&self.diagonal).zip(v) {
            *o += d * x;
        }
        for (a, &c) in slv.iter().enumerate() {
            if c != 0.0 {
                out.iter_mut().zip(self.row(a)).for_each(|(o, l)| *o += c * l);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_product_is_that_of_the_assembled_matrix() {
        // H = D + Lᵀ S L assembled densely against the factored product, with a non-symmetric S
        // block (a rotated stiffness keeps its curl) and a weight.
        let n = 5;
        let mut f = StiffnessFactors::default();
        f.clear(n);
        f.add_diagonal(1, 2.0);
        f.set_weight(0.5);
        let s = Matrix3::new(3.0, 1.0, 0.0, -1.0, 2.0, 0.5, 0.0, 0.2, 1.0);
        f.add_rank3(|j| Vector3::new(j as f64, 1.0 - j as f64, 0.3 * j as f64 * j as f64), &s);
        f.add_diagonal(4, 1.0);
        let l = DMatrix::from_fn(3, n, |a, j| f.row(a)[j]);
        let mut h = l.transpose() * f.s_dense() * &l;
        h[(1, 1)] += 2.0;
        h[(4, 4)] += 0.5;
        let v: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
        let expected = &h * nalgebra::DVector::from_column_slice(&v);
        let (mut lv, mut slv, mut out) = (vec![0.0; 3], vec![0.0; 3], vec![0.0; n]);
        f.add_product(&v, &mut lv, &mut slv, &mut out);
        for i in 0..n {
            // Sums of a few O(1) products: rounding only.
            assert!((out[i] - expected[i]).abs() < 1e-13, "{i}: {} vs {}", out[i], expected[i]);
        }
        assert_eq!(f.rank(), 3);
        assert_eq!(f.s_dense()[(0, 0)], 1.5);
    }
}
