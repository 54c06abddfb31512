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
//!
//! The same holds for a first-order Jacobian: its eigenvalue 0 (a free mode, in a Jordan block
//! when undamped) is found by the structure of its null spaces and set to 0 exactly.

use nalgebra::{Complex, DMatrix};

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

/// The structure of the eigenvalue 0 of `j`: `(dim ker j, its Jordan blocks of size two or
/// more)`. With `N` a basis of the null space and `U` one of the left null space (singular
/// vectors of singular values below `1e-9 ||j||`), a null vector `N c` starts a chain of
/// length two exactly when it is in the range of `j`, that is when `U^T N c = 0`; so the
/// count of blocks is `dim ker(U^T N)`. For a system `J = [[0, I], [-M^-1 K, -M^-1 D]]` the
/// blocks are the free modes that `D` leaves undamped (`Z^T D Z` singular on the null space
/// `Z` of K): 1 per rigid mode of an undamped or stiffness-proportionally damped chain, 0 with
/// mass-proportional damping. Longer chains (a nilpotent block of size three) count once.
pub fn zero_structure(j: &DMatrix<f64>) -> (usize, usize) {
    let n = j.nrows();
    let scale = j.amax();
    if n == 0 || n != j.ncols() || j.iter().any(|v| !v.is_finite()) || scale == 0.0 {
        return (0, 0);
    }
    let Some(svd) = super::svd(&(j / scale)) else {
        return (0, 0);
    };
    let (Some(u), Some(vt)) = (&svd.u, &svd.v_t) else {
        return (0, 0);
    };
    let null: Vec<usize> = (0..n).filter(|&i| svd.singular_values[i] <= 1e-9).collect();
    if null.is_empty() {
        return (0, 0);
    }
    let c = DMatrix::from_fn(null.len(), null.len(), |r, k| {
        let (ur, vk) = (null[r], null[k]);
        (0..n).map(|i| u[(i, ur)] * vt[(vk, i)]).sum::<f64>()
    });
    let rank = super::singular_values(&c).map_or(0, |sv| sv.iter().filter(|&&s| s > 1e-6).count());
    (null.len(), null.len() - rank)
}

/// Set to exactly 0 the computed eigenvalues of `j` that are its eigenvalue 0 in rounding: the
/// `dim ker + blocks` of smallest modulus ([`zero_structure`]: the algebraic multiplicity of 0
/// when its Jordan blocks have size at most two), each only when within `1e-6 ||j||`. A Jordan
/// block of size two at 0 splits under rounding into a pair `+-sqrt(eps ||j||)` (a free-free
/// chain with non-proportional damping: `+6.5e-16 +- 1.9e-8 i` on 6 masses), and a real part
/// above 0 made every Runge-Kutta method "never stable" on the Jacobian's eigenvalues.
pub fn snap_zero_eigenvalues(j: &DMatrix<f64>, eig: &mut [Complex<f64>]) {
    let (null, blocks) = zero_structure(j);
    if null == 0 {
        return;
    }
    let radius = 1e-6 * j.amax();
    let mut order: Vec<usize> = (0..eig.len()).collect();
    order.sort_by(|&a, &b| eig[a].norm().total_cmp(&eig[b].norm()));
    for &i in order.iter().take(null + blocks) {
        if eig[i].norm() <= radius {
            eig[i] = Complex::new(0.0, 0.0);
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
    fn a_split_jordan_block_at_zero_is_snapped_and_other_eigenvalues_stay() {
        // [[0, 1], [0, 0]] + [-1]: eigenvalue 0 of algebraic multiplicity 2 (null 1, block 1).
        let j = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
        assert_eq!(zero_structure(&j), (1, 1));
        let mut eig = [
            Complex::new(6.5e-16, 1.9e-8),
            Complex::new(6.5e-16, -1.9e-8),
            Complex::new(-1.0, 0.0),
        ];
        snap_zero_eigenvalues(&j, &mut eig);
        assert_eq!(eig[0], Complex::new(0.0, 0.0));
        assert_eq!(eig[1], Complex::new(0.0, 0.0));
        assert_eq!(eig[2], Complex::new(-1.0, 0.0));
        // A non-singular matrix keeps its small eigenvalues.
        let j = DMatrix::from_row_slice(2, 2, &[-1e-7, 0.0, 0.0, -1.0]);
        let mut eig = [Complex::new(-1e-7, 0.0), Complex::new(-1.0, 0.0)];
        snap_zero_eigenvalues(&j, &mut eig);
        assert_eq!(eig[0], Complex::new(-1e-7, 0.0));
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
