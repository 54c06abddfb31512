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

/// The structure of the eigenvalue 0 of `j`: `(dim ker j, deficiency)`, the deficiency being
/// the algebraic multiplicity of 0 less its geometric one (the sum over its Jordan blocks of
/// their size less one: the power of `t` the exact flow `exp(t j)` grows by, summed). The nested
/// null spaces `ker j^k` are found without forming powers of `j` (whose entries `||j||^k` would
/// drown a soft mode): with `B` an orthonormal basis of `ker j^(k-1)`, `ker j^k` is the null
/// space of `(I - B B^T) j`, from its singular values below `1e-9 ||j||`. The sequence stops
/// when a dimension repeats. For a system `J = [[0, I], [-M^-1 K, -M^-1 D]]` the blocks are the
/// free modes that `D` leaves undamped (`Z^T D Z` singular on the null space `Z` of K), each of
/// size two: a deficiency of 1 per rigid mode of an undamped or stiffness-proportionally damped
/// chain, 0 with mass-proportional damping. A nilpotent block of size three (a vanishing third
/// derivative as a first-order system) has deficiency 2: its flow grows as `t^2`, and a method
/// whose map has the same Jordan block at 1 reproduces it.
pub fn zero_structure(j: &DMatrix<f64>) -> (usize, usize) {
    let n = j.nrows();
    let scale = j.amax();
    if n == 0 || n != j.ncols() || j.iter().any(|v| !v.is_finite()) || scale == 0.0 {
        return (0, 0);
    }
    let js = j / scale;
    let mut basis = DMatrix::<f64>::zeros(n, 0);
    let mut dims: Vec<usize> = Vec::new();
    while dims.len() < n {
        let m = if basis.ncols() == 0 {
            js.clone()
        } else {
            &js - &basis * (basis.transpose() * &js)
        };
        let Some(svd) = super::svd(&m) else {
            break;
        };
        let Some(vt) = &svd.v_t else {
            break;
        };
        let null: Vec<usize> = (0..svd.singular_values.len())
            .filter(|&i| svd.singular_values[i] <= 1e-9)
            .collect();
        if null.len() <= dims.last().copied().unwrap_or(0) {
            break;
        }
        basis = DMatrix::from_fn(n, null.len(), |r, c| vt[(null[c], r)]);
        dims.push(null.len());
    }
    match (dims.first(), dims.last()) {
        (Some(&first), Some(&last)) => (first, last - first),
        _ => (0, 0),
    }
}

/// Set to exactly 0 the computed eigenvalues of `j` that are its eigenvalue 0 in rounding: the
/// `dim ker + deficiency` of smallest modulus ([`zero_structure`]: the algebraic multiplicity
/// of 0), each only when within `1e-6 ||j||`. A Jordan
/// block of size two at 0 splits under rounding into a pair `+-sqrt(eps ||j||)` (a free-free
/// chain with non-proportional damping: `+6.5e-16 +- 1.9e-8 i` on 6 masses), and a real part
/// above 0 made every Runge-Kutta method "never stable" on the Jacobian's eigenvalues.
pub fn snap_zero_eigenvalues(j: &DMatrix<f64>, eig: &mut [Complex<f64>]) {
    let (null, deficiency) = zero_structure(j);
    if null == 0 {
        return;
    }
    let radius = 1e-6 * j.amax();
    let mut order: Vec<usize> = (0..eig.len()).collect();
    order.sort_by(|&a, &b| eig[a].norm().total_cmp(&eig[b].norm()));
    for &i in order.iter().take(null + deficiency) {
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
    fn nested_null_spaces_give_the_deficiency_of_every_block_size() {
        // A nilpotent block of size three and a decaying -1: dim ker 1, deficiency 2.
        let mut j = DMatrix::zeros(4, 4);
        j[(0, 1)] = 1.0;
        j[(1, 2)] = 1.0;
        j[(3, 3)] = -1.0;
        assert_eq!(zero_structure(&j), (1, 2));
        // Two blocks of size two and one of size one: dim ker 3, deficiency 2.
        let mut j = DMatrix::zeros(5, 5);
        j[(0, 1)] = 3.0;
        j[(2, 3)] = 1e-3;
        assert_eq!(zero_structure(&j), (3, 2));
        // Graded scales do not drown a soft eigenvalue: [[0, 1e8], [0, 0]] + [-1].
        let j = DMatrix::from_row_slice(3, 3, &[0.0, 1e8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
        assert_eq!(zero_structure(&j), (1, 1));
        // A size-four block: deficiency 3.
        let j = DMatrix::from_fn(4, 4, |r, c| if c == r + 1 { 1.0 } else { 0.0 });
        assert_eq!(zero_structure(&j), (1, 3));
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
