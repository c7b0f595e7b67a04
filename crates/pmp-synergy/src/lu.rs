//! A small in-place LU factorisation with partial pivoting (column-major n×n), so that the
//! implicit steps solve (I + hCH)Δ = h f without allocating.

/// Factors `a` in place; returns false if it is singular to working precision.
pub(crate) fn factor(a: &mut [f64], n: usize, piv: &mut [usize]) -> bool {
    debug_assert!(a.len() == n * n && piv.len() >= n);
    // Arms have 6 or 7 DoF: with the size a constant, the loops below unroll (at these sizes
    // the generic loops spend most of their time on loop control).
    match n {
        6 => factor_n(a, 6, piv),
        7 => factor_n(a, 7, piv),
        _ => factor_n(a, n, piv),
    }
}

#[inline(always)]
fn factor_n(a: &mut [f64], n: usize, piv: &mut [usize]) -> bool {
    let a = &mut a[..n * n];
    for k in 0..n {
        let (mut p, mut best) = (k, a[k + k * n].abs());
        for i in k + 1..n {
            if a[i + k * n].abs() > best {
                (p, best) = (i, a[i + k * n].abs());
            }
        }
        if best == 0.0 || !best.is_finite() {
            return false;
        }
        piv[k] = p;
        if p != k {
            for j in 0..n {
                a.swap(k + j * n, p + j * n);
            }
        }
        let d = a[k + k * n];
        for i in k + 1..n {
            a[i + k * n] /= d;
        }
        for j in k + 1..n {
            let akj = a[k + j * n];
            if akj != 0.0 {
                for i in k + 1..n {
                    a[i + j * n] -= a[i + k * n] * akj;
                }
            }
        }
    }
    true
}

/// Solves in place with the factors of [`factor`]. The factorisation swaps whole rows
/// (multipliers included), so every swap is applied to b before forward substitution.
pub(crate) fn solve(a: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
    debug_assert!(a.len() == n * n && b.len() == n);
    match n {
        6 => solve_n(a, 6, piv, b),
        7 => solve_n(a, 7, piv, b),
        _ => solve_n(a, n, piv, b),
    }
}

#[inline(always)]
fn solve_n(a: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
    let (a, b) = (&a[..n * n], &mut b[..n]);
    for (k, &p) in piv.iter().enumerate().take(n) {
        b.swap(k, p);
    }
    for k in 0..n {
        let bk = b[k];
        for i in k + 1..n {
            b[i] -= a[i + k * n] * bk;
        }
    }
    for k in (0..n).rev() {
        b[k] /= a[k + k * n];
        let bk = b[k];
        for i in 0..k {
            b[i] -= a[i + k * n] * bk;
        }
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
        // The 6×6 and 7×7 paths (sizes known at compile time) against the generic code: the
        // same operations in the same order, so the same bits.
        for n in [6, 7] {
            let a0: Vec<f64> =
                (0..n * n).map(|k| ((k * 37 % 11) as f64 - 5.0) + if k % (n + 1) == 0 { 9.0 } else { 0.0 }).collect();
            let (mut fixed, mut generic) = (a0.clone(), a0.clone());
            let (mut piv_fixed, mut piv_generic) = (vec![0; n], vec![0; n]);
            assert!(super::factor(&mut fixed, n, &mut piv_fixed));
            assert!(super::factor_n(&mut generic, std::hint::black_box(n), &mut piv_generic));
            assert_eq!((&fixed, &piv_fixed), (&generic, &piv_generic), "n = {n}: factors");
            let b: Vec<f64> = (0..n).map(|i| i as f64 - 2.5).collect();
            let (mut x_fixed, mut x_generic) = (b.clone(), b.clone());
            super::solve(&fixed, n, &piv_fixed, &mut x_fixed);
            super::solve_n(&generic, std::hint::black_box(n), &piv_generic, &mut x_generic);
            assert_eq!(x_fixed, x_generic, "n = {n}: solutions");
            // And the solution solves the system: residual at round-off (entries ≤ 14, n ≤ 7).
            for r in 0..n {
                let ax: f64 = (0..n).map(|c| a0[r + c * n] * x_fixed[c]).sum();
                assert!((ax - b[r]).abs() <= 1e-12, "n = {n}: row {r} residual {}", ax - b[r]);
            }
        }
        let mut singular = vec![1.0, 2.0, 2.0, 4.0];
        assert!(!super::factor(&mut singular, 2, &mut [0; 2]));
    }
}
