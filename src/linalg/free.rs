//! Free modes at rounding: an omega^2 below what the entries of K determine is 0.
//!
//! A free (rigid-body) mode of a free-free chain has `K phi = 0` exactly, but an eigensolver
//! returns its omega^2 as rounding, about `eps ||K||` (`6e-17` on a 3-mass chain, so omega =
//! `1.2e-8`). Taken as a rate, that rounding put a false stability limit at
//! `dt omega ~ 1`, i.e. dt ~ 1e8, on methods that are unconditional. The test is a backward
//! error: moving each entry `K_ik` by `c eps |K_ik|`, with `c` four times the entries of a
//! row, changes the quadratic form `phi^T K phi` (the omega^2 of an M-normalized `phi`) by up
//! to `c eps |phi|^T |K| |phi|`. An omega^2 inside that band is 0 for a K within rounding of
//! the given one, and the data cannot tell it from a free mode. A soft mode that the entries
//! determine (K = diag(1e16, 1): `phi = e2`, `|phi|^T |K| |phi| = 1`) stays far outside it.

/// Set to 0 every `w2[j]` at the rounding level of K. `phi(i, j)` is entry i of the
/// M-normalized vector of mode j (`n` entries), `row_nnz` the largest number of entries in a row
/// of K, `k_norm` its infinity norm (a bound on `|||K|||_2` for a symmetric K), and `abs_k(x, y)`
/// sets `y = |K| x`. Only modes below the cheap bound `c eps k_norm ||phi||^2` pay for the
/// product.
pub fn zero_rounding_modes(
    w2: &mut [f64],
    n: usize,
    row_nnz: usize,
    k_norm: f64,
    phi: impl Fn(usize, usize) -> f64,
    mut abs_k: impl FnMut(&[f64], &mut [f64]),
) {
    let c = 4.0 * row_nnz.max(1) as f64 * f64::EPSILON;
    let (mut x, mut y) = (vec![0.0; n], vec![0.0; n]);
    for (j, w) in w2.iter_mut().enumerate() {
        if *w == 0.0 {
            continue;
        }
        for (i, xi) in x.iter_mut().enumerate() {
            *xi = phi(i, j).abs();
        }
        let norm2: f64 = x.iter().map(|v| v * v).sum();
        if w.abs() > c * k_norm * norm2 {
            continue;
        }
        abs_k(&x, &mut y);
        let q: f64 = x.iter().zip(&y).map(|(a, b)| a * b).sum();
        if w.abs() <= c * q {
            *w = 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense_abs(n: usize, k: &[f64]) -> impl FnMut(&[f64], &mut [f64]) + '_ {
        move |x, y| {
            for i in 0..n {
                y[i] = (0..n).map(|j| k[i * n + j].abs() * x[j]).sum();
            }
        }
    }

    #[test]
    fn rigid_mode_rounding_is_free_and_determined_soft_modes_stay() {
        // A 3-mass free-free chain: the rigid mode (1,1,1)/sqrt(3) with a rounding omega^2.
        let k = [1.0, -1.0, 0.0, -1.0, 2.0, -1.0, 0.0, -1.0, 1.0];
        let r = 1.0 / 3f64.sqrt();
        let phi = |i: usize, _j: usize| [r, r, r][i];
        let mut w2 = [1.5e-16];
        zero_rounding_modes(&mut w2, 3, 3, 4.0, phi, dense_abs(3, &k));
        assert_eq!(w2, [0.0]);
        // K = diag(1e16, 1): the soft mode e2 has omega^2 = 1, determined by its entry.
        let k = [1e16, 0.0, 0.0, 1.0];
        let mut w2 = [1.0];
        zero_rounding_modes(&mut w2, 2, 2, 1e16, |i, _| [0.0, 1.0][i], dense_abs(2, &k));
        assert_eq!(w2, [1.0]);
        // A free chain anchored by a soft spring of 1e-12: omega^2 = 1e-12/3 is kept.
        let k = [1.0 + 1e-12, -1.0, 0.0, -1.0, 2.0, -1.0, 0.0, -1.0, 1.0];
        let mut w2 = [1e-12 / 3.0];
        zero_rounding_modes(&mut w2, 3, 3, 4.0, phi, dense_abs(3, &k));
        assert_eq!(w2, [1e-12 / 3.0]);
    }
}
