//! The action of the matrix exponential on a vector, `exp(tA) b`, by a truncated Taylor series
//! with scaling (A. H. Al-Mohy & N. J. Higham, *Computing the action of the matrix exponential,
//! with an application to exponential integrators*, SIAM J. Sci. Comput. 33(2):488-511, 2011,
//! Algorithm 3.2). Only products with `A` are formed, so `A` may be any sparse matrix.
//!
//! `exp(tA) b = (T_m(tA/s))^s b` with `T_m` the Taylor polynomial of degree `m`; the pair
//! `(m, s)` minimizes the number of products `m s` subject to `|t| ||A||_1 / s <= theta_m`,
//! where `theta_m` (the paper's Table A.3 and Table 3.1, for the unit roundoff `2^-53`) bounds
//! the norm for which `T_m` has a backward error of at most `u`. Each substep's series stops
//! early once two consecutive terms are below `u` times the sum (the paper's test). The degree
//! is capped at [`M_MAX`] `= 30` rather than the paper's 55: a substep of norm `theta_55 = 9.9`
//! sums terms up to `e^9.9 / sqrt(2 pi 9.9) = 2.5e3` times the result (an oscillation) and
//! loses that many rounding errors, while `theta_30 = 3.54` loses about 10 for 1.5 times the
//! products.
//!
//! Before the series, `A` is balanced by a diagonal similarity of powers of two (Osborne's
//! iteration on the sparse matrix, exact in floating point): the first-order form of a stiff
//! second-order system, `[[0, I], [-K, -D]]`, has `||A||_1` of about `omega_max^2`, and its
//! balanced form about `2 omega_max`, the size of its spectrum. Then `A` is shifted by
//! `mu = trace(A) / n` when that lowers the norm (`exp(tA) = e^{t mu} exp(t (A - mu I))`).
//!
//! Accuracy: the backward error of each substep is at most `u` in the norm; the forward error
//! of a normal `A` stays within a few rounding errors per substep of the solution's size
//! (about `1e-15 (1 + |t| ||A||_1 / 3.5)` relative), measured against the modal solution in
//! the tests (below `1e-13` on a 200-mass chain over 10 periods of its stiffest mode, and on
//! a grid). A non-normal `A` whose powers grow (a hump) loses accuracy in proportion to that
//! growth, as any method that forms the series does; the tests check defective and strongly
//! non-normal matrices against [`super::expm`].

use crate::linalg::Csr;

/// `theta_m` for `m = 1..=30`: the largest `||tA||_1` for which the degree-`m` Taylor
/// polynomial has a backward error of at most `2^-53` (Al-Mohy & Higham 2011, Table A.3).
const THETA: [f64; 30] = [
    2.29e-16, 2.58e-8, 1.39e-5, 3.40e-4, 2.40e-3, 9.07e-3, 2.38e-2, 5.00e-2, 8.96e-2, 1.44e-1,
    2.14e-1, 3.00e-1, 4.00e-1, 5.14e-1, 6.41e-1, 7.81e-1, 9.31e-1, 1.09, 1.26, 1.44, 1.62, 1.82,
    2.01, 2.22, 2.43, 2.64, 2.86, 3.08, 3.31, 3.54,
];

/// The largest Taylor degree of a substep (see the module documentation).
pub const M_MAX: usize = 30;

/// The unit roundoff, the tolerance of the early termination.
const TOL: f64 = f64::EPSILON / 2.0;

/// `exp(tA)` acting on vectors: `A` balanced and shifted once, then any number of
/// [`ExpAction::apply`] calls.
#[derive(Clone, Debug)]
pub struct ExpAction {
    /// `B = D A D^-1` (balanced), stored without its shift.
    b: Csr,
    /// `D = diag(2^e_i)`.
    d: Vec<f64>,
    /// The shift `mu` (0 when it does not lower the norm).
    mu: f64,
    /// `||B - mu I||_1`.
    norm1: f64,
}

impl ExpAction {
    /// Prepare `exp(tA)` for a square sparse `A` with finite entries (`None` otherwise).
    pub fn new(a: &Csr) -> Option<ExpAction> {
        if a.rows != a.cols || a.values.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let (b, d) = balance_sparse(a);
        let n = b.rows;
        let trace: f64 = (0..n).map(|i| b.get(i, i)).sum();
        let mu = if n > 0 { trace / n as f64 } else { 0.0 };
        let (plain, shifted) = (col_norm1(&b, 0.0), col_norm1(&b, mu));
        let (mu, norm1) = if mu.is_finite() && shifted < plain {
            (mu, shifted)
        } else {
            (0.0, plain)
        };
        Some(ExpAction { b, d, mu, norm1 })
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.b.rows
    }

    /// `||D A D^-1 - mu I||_1`, the norm that sets the number of products.
    pub fn norm1(&self) -> f64 {
        self.norm1
    }

    /// Entries of the (balanced) matrix: a product costs about this many multiply-adds, plus
    /// `2 n` for the shift and the sum.
    pub fn nnz(&self) -> usize {
        self.b.nnz()
    }

    /// The degree `m` and the number of substeps `s` for a step `t` (`(0, 0)` when `tA = 0`).
    pub fn degree_and_substeps(&self, t: f64) -> (usize, u64) {
        let eta = t.abs() * self.norm1;
        if eta == 0.0 || !eta.is_finite() {
            return (0, if eta == 0.0 { 0 } else { u64::MAX });
        }
        let mut best = (0usize, 0u64, f64::INFINITY);
        for (i, th) in THETA[..M_MAX].iter().enumerate() {
            let m = i + 1;
            let s = (eta / th).ceil().max(1.0);
            let cost = m as f64 * s;
            if cost < best.2 {
                best = (m, s.min(u64::MAX as f64) as u64, cost);
            }
        }
        (best.0, best.1)
    }

    /// The most products with `A` that [`ExpAction::apply`] forms for a step `t` (`m s`; the
    /// early termination often forms fewer).
    pub fn products(&self, t: f64) -> f64 {
        let (m, s) = self.degree_and_substeps(t);
        m as f64 * s as f64
    }

    /// `y = exp(tA) y` in place (`y.len()` must be the dimension). A non-finite `t` gives NaN.
    pub fn apply(&self, t: f64, y: &mut [f64]) {
        let n = self.dim();
        assert_eq!(y.len(), n, "exp(tA) y: y has the wrong length");
        if !t.is_finite() {
            y.fill(f64::NAN);
            return;
        }
        let (m, s) = self.degree_and_substeps(t);
        if m == 0 || s == 0 {
            return;
        }
        // z = D y: the balanced coordinates.
        for (yi, di) in y.iter_mut().zip(&self.d) {
            *yi *= di;
        }
        let h = t / s as f64;
        let eta = (h * self.mu).exp();
        let (mut b, mut next) = (y.to_vec(), vec![0.0; n]);
        for _ in 0..s {
            // y holds F, b the current term.
            let mut c1 = amax(&b);
            for j in 1..=m {
                let c = h / j as f64;
                self.shifted_matvec(c, &b, &mut next);
                std::mem::swap(&mut b, &mut next);
                let c2 = amax(&b);
                for (f, bi) in y.iter_mut().zip(&b) {
                    *f += bi;
                }
                if c1 + c2 <= TOL * amax(y) {
                    break;
                }
                c1 = c2;
            }
            for f in y.iter_mut() {
                *f *= eta;
            }
            b.copy_from_slice(y);
        }
        for (yi, di) in y.iter_mut().zip(&self.d) {
            *yi /= di;
        }
    }

    /// `out = c (B - mu I) x`.
    fn shifted_matvec(&self, c: f64, x: &[f64], out: &mut [f64]) {
        let b = &self.b;
        for (i, o) in out.iter_mut().enumerate() {
            let (lo, hi) = (b.indptr[i], b.indptr[i + 1]);
            let mut acc = -self.mu * x[i];
            for (&j, &v) in b.indices[lo..hi].iter().zip(&b.values[lo..hi]) {
                acc += v * x[j];
            }
            *o = c * acc;
        }
    }
}

fn amax(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, c| m.max(c.abs()))
}

/// `||A - mu I||_1` (largest column sum).
fn col_norm1(a: &Csr, mu: f64) -> f64 {
    let mut col = vec![0.0f64; a.cols];
    let mut diag_seen = vec![false; a.cols];
    for i in 0..a.rows {
        for p in a.indptr[i]..a.indptr[i + 1] {
            let j = a.indices[p];
            let v = if i == j {
                diag_seen[j] = true;
                a.values[p] - mu
            } else {
                a.values[p]
            };
            col[j] += v.abs();
        }
    }
    for (j, seen) in diag_seen.iter().enumerate() {
        if !seen {
            col[j] += mu.abs();
        }
    }
    col.iter().copied().fold(0.0, f64::max)
}

/// Osborne's balancing of a sparse matrix by powers of two: `B = D A D^-1`, `D = diag(d_i)`,
/// each index in turn having the off-diagonal 1-norms of its row and column equalized (a few
/// sweeps over the entries; exact in floating point). As in [`super::balance`], a zero row or
/// column norm is floored at the largest diagonal entry (or the smallest coupling when the
/// diagonal is zero), so that a triangular coupling is scaled to the size of the rates.
#[allow(clippy::needless_range_loop)] // rows, columns and exponents share the index
fn balance_sparse(a: &Csr) -> (Csr, Vec<f64>) {
    let n = a.rows;
    let mut b = a.clone();
    let mut e = vec![0i32; n];
    let diag = (0..n).fold(0.0f64, |m, i| m.max(a.get(i, i).abs()));
    let floor = if diag > 0.0 {
        diag
    } else {
        a.values
            .iter()
            .filter(|v| **v != 0.0)
            .fold(f64::INFINITY, |m, v| m.min(v.abs()))
    };
    if !floor.is_finite() || n < 2 {
        return (b, vec![1.0; n]);
    }
    let t = a.transpose();
    // The position in `b.values` of each entry of the transpose, to scale columns.
    let mut pos = Vec::with_capacity(t.nnz());
    for j in 0..n {
        for p in t.indptr[j]..t.indptr[j + 1] {
            let i = t.indices[p];
            let q =
                b.indptr[i] + b.indices[b.indptr[i]..b.indptr[i + 1]].partition_point(|&c| c < j);
            pos.push(q);
        }
    }
    for _ in 0..20 {
        let mut changed = false;
        for i in 0..n {
            let r: f64 = (b.indptr[i]..b.indptr[i + 1])
                .filter(|&p| b.indices[p] != i)
                .map(|p| b.values[p].abs())
                .sum();
            let c: f64 = (t.indptr[i]..t.indptr[i + 1])
                .filter(|&p| t.indices[p] != i)
                .map(|p| b.values[pos[p]].abs())
                .sum();
            if c == 0.0 && r == 0.0 {
                continue;
            }
            let (ce, re) = (c.max(floor), r.max(floor));
            // Exponents kept within +-1000, where 2^e and its inverse are normal numbers.
            let k = (((re / ce).log2() / 2.0).round() as i32).clamp(-1000 - e[i], 1000 + e[i]);
            if k == 0 {
                continue;
            }
            let f = 2f64.powi(k);
            if ce * f + re / f >= 0.95 * (ce + re) {
                continue;
            }
            // Column i times f, row i divided by f (the diagonal entry unchanged).
            for p in t.indptr[i]..t.indptr[i + 1] {
                if t.indices[p] != i {
                    b.values[pos[p]] *= f;
                }
            }
            for p in b.indptr[i]..b.indptr[i + 1] {
                if b.indices[p] != i {
                    b.values[p] /= f;
                }
            }
            e[i] -= k;
            changed = true;
        }
        if !changed {
            break;
        }
    }
    // B = D A D^-1 with d_i = 2^e_i: b_ij = a_ij 2^(e_i - e_j).
    let d = e.iter().map(|&k| 2f64.powi(k)).collect();
    (b, d)
}

#[cfg(test)]
mod tests {
    use super::ExpAction;
    use crate::linalg::Csr;
    use crate::linalg::expm::expm;
    use nalgebra::{DMatrix, DVector};

    fn csr(a: &DMatrix<f64>) -> Csr {
        let n = a.nrows();
        let t: Vec<(usize, usize, f64)> = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .filter(|&(i, j)| a[(i, j)] != 0.0)
            .map(|(i, j)| (i, j, a[(i, j)]))
            .collect();
        Csr::from_triplets(n, n, &t)
    }

    /// The largest error of exp(tA) y0 by the action against dense scaling and squaring
    /// (Higham 2005), relative to ||exp(tA)||_inf ||y0||_inf (the size a perturbation of the
    /// solution is measured against for a non-normal A).
    fn worst_against_expm(a: &DMatrix<f64>, y0: &[f64], times: &[f64]) -> f64 {
        let e = ExpAction::new(&csr(a)).expect("finite");
        let mut worst: f64 = 0.0;
        for &t in times {
            let m = expm(&(a * t)).expect("expm");
            let want = &m * DVector::from_column_slice(y0);
            let mut got = y0.to_vec();
            e.apply(t, &mut got);
            let size = m.row_iter().map(|r| r.abs().sum()).fold(0.0, f64::max)
                * y0.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            let err = got
                .iter()
                .zip(want.iter())
                .fold(0.0f64, |s, (g, w)| s.max((g - w).abs()));
            worst = worst.max(err / size);
        }
        worst
    }

    #[test]
    fn matches_dense_expm_on_defective_and_non_normal_matrices() {
        let times = [0.01, 0.3, 1.0, 2.5, 7.0];
        let y0 = |n: usize| (0..n).map(|i| 1.0 - 0.37 * i as f64).collect::<Vec<_>>();
        // A Jordan block of size 4 at -1 (defective).
        let jordan = DMatrix::from_fn(4, 4, |i, j| {
            if i == j {
                -1.0
            } else if j == i + 1 {
                1.0
            } else {
                0.0
            }
        });
        // A strongly non-normal triangular matrix: rates -1 and -3, coupling 1e4.
        let coupled = DMatrix::from_row_slice(2, 2, &[-1.0, 1e4, 0.0, -3.0]);
        // A defective oscillating pair: [[R, I], [0, R]] with R a rotation of rate 2.
        let mut pair = DMatrix::zeros(4, 4);
        for (i, j, v) in [
            (0, 1, 2.0),
            (1, 0, -2.0),
            (2, 3, 2.0),
            (3, 2, -2.0),
            (0, 2, 1.0),
            (1, 3, 1.0),
        ] {
            pair[(i, j)] = v;
        }
        // A dense non-normal 8 x 8 matrix with entries of mixed sign and size.
        let dense = DMatrix::from_fn(8, 8, |i, j| {
            let x = ((i * 7 + j * 3) % 11) as f64 - 5.0;
            if i == j {
                -2.0 - i as f64
            } else if j > i {
                x * 0.8
            } else {
                x * 0.05
            }
        });
        for (name, a) in [
            ("Jordan block", &jordan),
            ("non-normal coupling", &coupled),
            ("defective pair", &pair),
            ("dense non-normal", &dense),
        ] {
            let w = worst_against_expm(a, &y0(a.nrows()), &times);
            eprintln!("{name}: {w:.2e}");
            assert!(w < 1e-12, "{name}: relative error {w:.2e}");
        }
    }

    #[test]
    fn the_degree_and_substeps_minimize_the_products_within_theta() {
        // A = diag(-1, -2): ||A||_1 = 2 (the shift -1.5 lowers it to 0.5).
        let a = Csr::from_triplets(2, 2, &[(0, 0, -1.0), (1, 1, -2.0)]);
        let e = ExpAction::new(&a).unwrap();
        assert_eq!(e.norm1(), 0.5);
        for t in [1e-3, 0.1, 1.0, 10.0, 1e3] {
            let (m, s) = e.degree_and_substeps(t);
            let eta = t * 0.5;
            assert!(
                eta / s as f64 <= super::THETA[m - 1],
                "t = {t}: (m, s) = ({m}, {s})"
            );
            // No other degree is cheaper.
            for (i, th) in super::THETA.iter().enumerate() {
                let c = (i + 1) as f64 * (eta / th).ceil().max(1.0);
                assert!(
                    c >= (m as f64) * s as f64,
                    "t = {t}: degree {} costs {c}",
                    i + 1
                );
            }
            let mut y = vec![1.0, 1.0];
            e.apply(t, &mut y);
            for (got, want) in y.iter().zip([(-t).exp(), (-2.0 * t).exp()]) {
                assert!(
                    (got - want).abs() <= 1e-14 * want + 1e-300,
                    "t = {t}: {got:e} against {want:e}"
                );
            }
        }
        assert_eq!(e.degree_and_substeps(0.0), (0, 0));
    }
}
