//! A small in-place LU factorisation with partial pivoting (column-major n×n), so that the
//! implicit steps solve (I + hCH)Δ = h f without allocating.

/// Factors `a` in place; returns false if it is singular to working precision.
pub(crate) fn factor(a: &mut [f64], n: usize, piv: &mut [usize]) -> bool {
    debug_assert!(a.len() == n * n && piv.len() >= n);
    match n {
        6 => factor_fixed::<6>(a, piv),
        7 => factor_fixed::<7>(a, piv),
        _ => factor_any(a, n, piv),
    }
}

/// [`factor_any`] with the size known at compile time (the same operations in the same order).
fn factor_fixed<const N: usize>(a: &mut [f64], piv: &mut [usize]) -> bool {
    let a = &mut a[..N * N];
    for k in 0..N {
        let (mut p, mut best) = (k, a[k + k * N].abs());
        for i in k + 1..N {
            if a[i + k * N].abs() > best {
                (p, best) = (i, a[i + k * N].abs());
            }
        }
        if best == 0.0 || !best.is_finite() {
            return false;
        }
        piv[k] = p;
        if p != k {
            for j in 0..N {
                a.swap(k + j * N, p + j * N);
            }
        }
        let d = a[k + k * N];
        for i in k + 1..N {
            a[i + k * N] /= d;
        }
        for j in k + 1..N {
            let akj = a[k + j * N];
            if akj != 0.0 {
                for i in k + 1..N {
                    a[i + j * N] -= a[i + k * N] * akj;
                }
            }
        }
    }
    true
}

fn factor_any(a: &mut [f64], n: usize, piv: &mut [usize]) -> bool {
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
    // Arms have 6 or 7 DoF: with the size known at compile time the substitutions unroll
    // (the generic loops spend most of their time on loop control at these sizes).
    match n {
        6 => solve_fixed::<6>(a, piv, b),
        7 => solve_fixed::<7>(a, piv, b),
        _ => solve_any(a, n, piv, b),
    }
}

fn solve_any(a: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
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

fn solve_fixed<const N: usize>(a: &[f64], piv: &[usize], b: &mut [f64]) {
    let a = &a[..N * N];
    let mut x = [0.0; N];
    x.copy_from_slice(&b[..N]);
    for (k, &p) in piv.iter().enumerate().take(N) {
        x.swap(k, p);
    }
    for k in 0..N {
        let xk = x[k];
        for i in k + 1..N {
            x[i] -= a[i + k * N] * xk;
        }
    }
    for k in (0..N).rev() {
        x[k] /= a[k + k * N];
        let xk = x[k];
        for i in 0..k {
            x[i] -= a[i + k * N] * xk;
        }
    }
    b[..N].copy_from_slice(&x);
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
        // The unrolled 6×6 and 7×7 paths equal the generic one (same operations, same order).
        for n in [6, 7] {
            let mut a: Vec<f64> =
                (0..n * n).map(|k| ((k * 37 % 11) as f64 - 5.0) + if k % (n + 1) == 0 { 9.0 } else { 0.0 }).collect();
            let (mut generic, mut piv_generic) = (a.clone(), vec![0; n]);
            assert!(super::factor_any(&mut generic, n, &mut piv_generic));
            let mut piv = vec![0; n];
            assert!(super::factor(&mut a, n, &mut piv));
            assert_eq!((&a, &piv), (&generic, &piv_generic), "n = {n}: factors");
            let b: Vec<f64> = (0..n).map(|i| i as f64 - 2.5).collect();
            let (mut fixed, mut any) = (b.clone(), b.clone());
            super::solve(&a, n, &piv, &mut fixed);
            super::solve_any(&a, n, &piv, &mut any);
            assert_eq!(fixed, any, "n = {n}");
        }
        let mut singular = vec![1.0, 2.0, 2.0, 4.0];
        assert!(!super::factor(&mut singular, 2, &mut [0; 2]));
    }
}
