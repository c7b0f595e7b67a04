//! A small in-place LU factorisation with partial pivoting (column-major n×n), so that the
//! implicit steps solve (I + hCH)Δ = h f without allocating.

/// Factors `a` in place; returns false if it is singular to working precision.
pub(crate) fn factor(a: &mut [f64], n: usize, piv: &mut [usize]) -> bool {
    debug_assert!(a.len() == n * n && piv.len() >= n);
    for k in 0..n {
        // Column slices (no per-element bounds checks): the pivot column k and the columns
        // right of it, updated by a rank-one step.
        let (left, right) = a.split_at_mut((k + 1) * n);
        let col_k = &mut left[k * n..];
        let (mut p, mut best) = (k, col_k[k].abs());
        for (i, v) in col_k.iter().enumerate().skip(k + 1) {
            if v.abs() > best {
                (p, best) = (i, v.abs());
            }
        }
        if best == 0.0 || !best.is_finite() {
            return false;
        }
        piv[k] = p;
        if p != k {
            col_k.swap(k, p);
            for col in left[..k * n].chunks_exact_mut(n).chain(right.chunks_exact_mut(n)) {
                col.swap(k, p);
            }
        }
        let col_k = &mut left[k * n..];
        let d = col_k[k];
        col_k[k + 1..].iter_mut().for_each(|x| *x /= d);
        let multipliers = &col_k[k + 1..];
        for col in right.chunks_exact_mut(n) {
            let akj = col[k];
            if akj != 0.0 {
                col[k + 1..].iter_mut().zip(multipliers).for_each(|(x, m)| *x -= m * akj);
            }
        }
    }
    true
}

/// Solves in place with the factors of [`factor`]. The factorisation swaps whole rows
/// (multipliers included), so every swap is applied to b before forward substitution.
pub(crate) fn solve(a: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
    debug_assert!(a.len() == n * n && b.len() == n);
    for (k, &p) in piv.iter().enumerate().take(n) {
        b.swap(k, p);
    }
    for (k, col) in a.chunks_exact(n).enumerate() {
        let (head, tail) = b.split_at_mut(k + 1);
        let bk = head[k];
        tail.iter_mut().zip(&col[k + 1..]).for_each(|(x, m)| *x -= m * bk);
    }
    for (k, col) in a.chunks_exact(n).enumerate().rev() {
        let (head, tail) = b.split_at_mut(k);
        tail[0] /= col[k];
        let bk = tail[0];
        head.iter_mut().zip(&col[..k]).for_each(|(x, u)| *x -= u * bk);
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn solves_a_pivoting_system() {
        // [[0, 2, 1], [1, 1, 0], [3, 0, 1]] x = b, x = (1, −2, 3): needs a row swap at k = 0.
        let m = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
        let x = [1.0, -2.0, 3.0];
        let mut a: Vec<f64> = (0..9).map(|k| m[k % 3][k / 3]).collect();
        let mut b: Vec<f64> = m.iter().map(|r| r.iter().zip(&x).map(|(a, x)| a * x).sum()).collect();
        let mut piv = [0; 3];
        assert!(super::factor(&mut a, 3, &mut piv));
        super::solve(&a, 3, &piv, &mut b);
        for (u, v) in b.iter().zip(&x) {
            assert!((u - v).abs() < 1e-14, "{b:?}");
        }
        let mut singular = vec![1.0, 2.0, 2.0, 4.0];
        assert!(!super::factor(&mut singular, 2, &mut [0; 2]));
    }
}
