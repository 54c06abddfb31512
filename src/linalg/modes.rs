//! Modal analysis of linear mass–spring–damper scenes `M a = -K x - D v`.
//!
//! # Mathematics
//!
//! The undamped modes of a scene are the eigenpairs of the *generalized symmetric-definite*
//! eigenproblem
//!
//! ```text
//!     K φ = ω² M φ,        M = Mᵀ positive definite,  K = Kᵀ positive semi-definite,
//! ```
//!
//! whose eigenvalues `ω²` are real and non-negative and whose eigenvectors can be chosen
//! `M`-orthonormal, `Φᵀ M Φ = I`, `Φᵀ K Φ = diag(ω²)` (Golub & Van Loan, *Matrix Computations*,
//! 4th ed., §8.7; Parlett, *The Symmetric Eigenvalue Problem*, ch. 15).
//!
//! * [`dense_modes`] computes all of them: with `M = L Lᵀ` (Cholesky, or `L = diag(√mᵢᵢ)` for a
//!   diagonal `M`) the problem is equivalent to the standard symmetric problem
//!   `(L⁻¹ K L⁻ᵀ) y = ω² y`, `φ = L⁻ᵀ y` (Golub & Van Loan §8.7.2), which is solved by faer's
//!   self-adjoint eigensolver (Householder tridiagonalisation + divide and conquer).
//! * [`sparse_extreme_modes`] computes a few modes at one end of the spectrum of large sparse
//!   `(K, M)` with a block Lanczos method in the `M`-inner product with full
//!   reorthogonalisation and thick restarts (Saad, *Numerical Methods for Large Eigenvalue
//!   Problems*, 2nd ed., §6.3 and §6.7, Wu & Simon's thick restart; Parlett ch. 13), applied to a
//!   shift-and-invert operator `T = (K - τM)⁻¹ M` (Saad §8.5 / Ericsson & Ruhe's spectral
//!   transformation; Parlett §15.8), which is self-adjoint in the `M`-inner product.
//! * [`SparseFactor`] is a sparse Cholesky (`LLᵀ` with an AMD fill-reducing ordering) or sparse
//!   LU with partial pivoting (COLAMD column ordering) of `S = M + c₁ D + c₂ K`, solved in place
//!   without allocating.
//!
//! Every reported eigenpair carries its normwise relative residual (backward error)
//!
//! ```text
//!     η = ‖K φ − ω² M φ‖₂ / ((‖K‖ + |ω²| ‖M‖) ‖φ‖₂),       ‖·‖ = max absolute row sum,
//! ```
//!
//! which is the backward error of the pair for the generalized problem (Higham & Higham,
//! "Structured backward error and condition of generalized eigenvalue problems", 1998; the `‖·‖∞`
//! norm bounds the 2-norm of a symmetric matrix from above, so `η` is slightly pessimistic).
//!
//! All computations are sequential (`faer::Par::Seq`) and deterministic: the Lanczos start
//! vectors come from a fixed integer hash of the index, never from the operating system.

use std::fmt;

/// The errors of this module, kept at linalg's root (the CSR checks raise them too).
pub use super::EigenError;
use super::csr::Csr;

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::{
    LltRegularization, cholesky_in_place, cholesky_in_place_scratch,
};
use faer::linalg::evd::{ComputeEigenvectors, self_adjoint_evd, self_adjoint_evd_scratch};
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::sparse::linalg::cholesky::{
    LltRef, SymbolicCholesky, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::linalg::lu::{LuRef, NumericLu, SymbolicLu, factorize_symbolic_lu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Accum, Conj, Mat, MatMut, MatRef, Par, Side};

// ---------------------------------------------------------------------------------------------
// Tunables (documented in the public items that use them)
// ---------------------------------------------------------------------------------------------

/// Relative tolerance of the symmetry checks: `|a_ij − a_ji| ≤ SYM_TOL · max|a|`.
pub const SYM_TOL: f64 = 1e-12;
/// `K` counts as positive semi-definite when no eigenvalue is below `−PSD_TOL · scale`.
pub const PSD_TOL: f64 = 1e-10;
/// Largest memory (bytes) [`dense_modes`] may use (it needs about seven `n × n` matrices of
/// `f64`, so `n ≤ 12 380`).
pub const DENSE_MEMORY_LIMIT: f64 = 8.0 * 1024.0 * 1024.0 * 1024.0;
/// Largest memory (bytes) of the numerical values of one sparse Cholesky factor.
pub const SPARSE_FACTOR_MEMORY_LIMIT: f64 = 8.0 * 1024.0 * 1024.0 * 1024.0;
/// Cap on the number of operator applications (one application = one vector, i.e. one sparse
/// triangular solve pair for shift-invert) of one [`sparse_extreme_modes`] call.
pub const LANCZOS_MAX_OPERATOR_APPLICATIONS: usize = 6000;
/// Cap on the number of thick restarts of one [`sparse_extreme_modes`] call.
pub const LANCZOS_MAX_RESTARTS: usize = 600;
/// Cap on the number of shift changes (each one a new sparse factorization).
pub const LANCZOS_MAX_RESHIFTS: usize = 8;
/// Below this size (or when the Krylov basis would not be much smaller than `n`)
/// [`sparse_extreme_modes`] converts to dense and calls [`dense_modes`].
pub const SPARSE_DENSE_FALLBACK_N: usize = 300;

/// Largest reduced problem [`dense_modes`] re-solves by Jacobi's method when its spectrum is
/// graded (about `3 n^3` flops a sweep, 0.1 s at this size).
pub const JACOBI_MAX_N: usize = 256;
/// A spectrum is graded when some `|omega^2|` is below this fraction of the largest: the
/// eigensolver's absolute error `eps max(omega^2)` is then above 1e-10 of it.
pub const GRADED_SPECTRUM: f64 = 1e-6;

const PAR: Par = Par::Seq;

/// Eigenvalues and orthonormal eigenvectors (columns) of a symmetric matrix by the cyclic
/// Jacobi method with Rutishauser's rotations. An entry `a_pq` is annihilated unless it is
/// below `eps sqrt(|a_pp a_qq|)` (Demmel & Veselic, "Jacobi's method is more accurate than
/// QR", SIAM J. Matrix Anal. Appl. 13, 1992): then the eigenvalues of a graded matrix such as
/// `[[1e16, 1], [1, 1]]` come out to relative accuracy, where QR's error is `eps ||A||`.
/// None when 60 sweeps do not converge.
fn jacobi_eigen(mut a: Mat<f64>) -> Option<(Vec<f64>, Mat<f64>)> {
    let n = a.nrows();
    let mut v = Mat::<f64>::identity(n, n);
    let norm = (0..n)
        .flat_map(|j| (0..n).map(move |i| (i, j)))
        .fold(0.0f64, |m, (i, j)| m.max(a[(i, j)].abs()));
    let eps = f64::EPSILON;
    for _ in 0..60 {
        let mut rotated = false;
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[(p, q)];
                let (app, aqq) = (a[(p, p)], a[(q, q)]);
                if apq.abs() <= eps * (app.abs().sqrt() * aqq.abs().sqrt())
                    || apq.abs() <= 1e-32 * norm
                {
                    continue;
                }
                rotated = true;
                let theta = (aqq - app) / (2.0 * apq);
                let t = if theta.abs() > 1e150 {
                    0.5 / theta
                } else {
                    theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt())
                };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                let tau = s / (1.0 + c);
                let h = t * apq;
                a[(p, p)] = app - h;
                a[(q, q)] = aqq + h;
                a[(p, q)] = 0.0;
                a[(q, p)] = 0.0;
                for r in 0..n {
                    if r != p && r != q {
                        let (g, hh) = (a[(r, p)], a[(r, q)]);
                        let rp = g - s * (hh + g * tau);
                        let rq = hh + s * (g - hh * tau);
                        a[(r, p)] = rp;
                        a[(p, r)] = rp;
                        a[(r, q)] = rq;
                        a[(q, r)] = rq;
                    }
                    let (g, hh) = (v[(r, p)], v[(r, q)]);
                    v[(r, p)] = g - s * (hh + g * tau);
                    v[(r, q)] = hh + s * (g - hh * tau);
                }
            }
        }
        if !rotated {
            return Some(((0..n).map(|i| a[(i, i)]).collect(), v));
        }
    }
    None
}

// ---------------------------------------------------------------------------------------------
// Results (the errors, [`EigenError`], are linalg's own: the CSR checks raise them too)
// ---------------------------------------------------------------------------------------------

/// Eigenpairs of K phi = w2 M phi, ascending w2, with M-orthonormal vectors (phi^T M phi = I),
/// each with its relative residual ||K phi - w2 M phi|| / (||K|| + |w2| ||M||).
///
/// The residual is normalised by `‖φ‖₂` too (see the module documentation), so it is the
/// backward error of the pair; the norms of `K`, `M` are maximum absolute row sums.
#[derive(Debug, Clone, PartialEq)]
pub struct Modes {
    pub omega2: Vec<f64>,
    pub vectors: Vec<Vec<f64>>,
    pub residuals: Vec<f64>,
}

impl Modes {
    fn empty() -> Modes {
        Modes {
            omega2: Vec::new(),
            vectors: Vec::new(),
            residuals: Vec::new(),
        }
    }
}

/// Which end of the spectrum [`sparse_extreme_modes`] computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Which {
    /// Largest `ω²`.
    Stiffest,
    /// Smallest `ω²` (including rigid-body modes `ω² = 0`).
    Softest,
}

// ---------------------------------------------------------------------------------------------
// Dense
// ---------------------------------------------------------------------------------------------

fn check_dense(what: &str, n: usize, a: &[f64]) -> Result<(), EigenError> {
    if a.len() != n * n {
        return Err(EigenError::NotSymmetric {
            what: format!(
                "{what} has {} entries but a square row-major {n} x {n} matrix has {}",
                a.len(),
                n * n
            ),
        });
    }
    if let Some(p) = a.iter().position(|v| !v.is_finite()) {
        return Err(EigenError::NonFinite {
            what: format!("{what}[{}][{}] = {}", p / n, p % n, a[p]),
        });
    }
    let lim = SYM_TOL * a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for i in 0..n {
        for j in i + 1..n {
            if (a[i * n + j] - a[j * n + i]).abs() > lim {
                return Err(EigenError::NotSymmetric {
                    what: format!(
                        "{what} is not symmetric: {what}[{i}][{j}] = {} but {what}[{j}][{i}] = {}",
                        a[i * n + j],
                        a[j * n + i]
                    ),
                });
            }
        }
    }
    Ok(())
}

fn dense_inf_norm(n: usize, a: &[f64]) -> f64 {
    (0..n)
        .map(|i| a[i * n..(i + 1) * n].iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Memory needed by [`dense_modes`] for size `n`.
fn dense_bytes(n: usize) -> f64 {
    7.0 * 8.0 * (n as f64) * (n as f64)
}

fn dense_too_large(n: usize) -> Option<EigenError> {
    (dense_bytes(n) > DENSE_MEMORY_LIMIT).then(|| EigenError::TooLarge {
        what: format!("a dense modal analysis of n = {n}"),
        estimate: format!(
            "about {:.1} GiB of memory (limit {:.0} GiB) and O(n^3) = {:.1e} flops",
            dense_bytes(n) / 1073741824.0,
            DENSE_MEMORY_LIMIT / 1073741824.0,
            10.0 * (n as f64).powi(3)
        ),
    })
}

/// All modes of dense symmetric `K`, `M` (row-major `n*n`).
///
/// Method (Golub & Van Loan §8.7.2; Parlett §15.2): `M = L Lᵀ` by Cholesky (`L = diag(√mᵢᵢ)`
/// when `M` is diagonal), `A = L⁻¹ K L⁻ᵀ` by two triangular solves, `A = Y Λ Yᵀ` by faer's
/// self-adjoint eigensolver (blocked Householder tridiagonalisation and divide-and-conquer; it is
/// about 8× faster than nalgebra's `SymmetricEigen` at `n = 1000`: 0.35 s against 2.8 s with
/// vectors on the 2-core test machine), `Φ = L⁻ᵀ Y`. Eigenvectors are always formed because the
/// residuals are computed from them; `want_vectors = false` only drops them from the result.
///
/// Errors: non-finite entries, wrong length or non-symmetric `K`/`M` (relative tolerance
/// [`SYM_TOL`]), `M` not positive definite (Cholesky fails, or a diagonal `mᵢᵢ ≤ 0`), `K` not
/// positive semi-definite (an eigenvalue below `−PSD_TOL · max|ω²|`; tiny negatives from
/// rounding are clamped to 0), more than [`DENSE_MEMORY_LIMIT`] bytes needed (`TooLarge`).
pub fn dense_modes(
    n: usize,
    k: &[f64],
    m: &[f64],
    want_vectors: bool,
) -> Result<Modes, EigenError> {
    check_dense("K", n, k)?;
    check_dense("M", n, m)?;
    if n == 0 {
        return Ok(Modes::empty());
    }
    if let Some(e) = dense_too_large(n) {
        return Err(e);
    }
    let k_norm = dense_inf_norm(n, k);
    let m_norm = dense_inf_norm(n, m);
    let m_is_diagonal = (0..n).all(|i| (0..n).all(|j| i == j || m[i * n + j] == 0.0));

    // Reduction to a standard symmetric problem.
    let mut scale = Vec::new();
    let mut chol: Option<Mat<f64>> = None;
    let mut a = if m_is_diagonal {
        scale.reserve(n);
        for i in 0..n {
            let mii = m[i * n + i];
            if mii <= 0.0 {
                return Err(EigenError::NotPositiveDefinite {
                    what: format!(
                        "M is diagonal with M[{i}][{i}] = {mii}, but every mass must be > 0"
                    ),
                });
            }
            scale.push(1.0 / mii.sqrt());
        }
        Mat::from_fn(n, n, |i, j| scale[i] * k[i * n + j] * scale[j])
    } else {
        let mut l = Mat::from_fn(n, n, |i, j| 0.5 * m[i * n + j] + 0.5 * m[j * n + i]);
        let mut mem = MemBuffer::new(cholesky_in_place_scratch::<f64>(n, PAR, Default::default()));
        if let Err(e) = cholesky_in_place(
            l.as_mut(),
            LltRegularization::default(),
            PAR,
            MemStack::new(&mut mem),
            Default::default(),
        ) {
            return Err(EigenError::NotPositiveDefinite {
                what: format!(
                    "M is not positive definite: its Cholesky factorization failed ({e:?})"
                ),
            });
        }
        for j in 0..n {
            for i in 0..j {
                l[(i, j)] = 0.0;
            }
        }
        let mut x = Mat::from_fn(n, n, |i, j| k[i * n + j]);
        solve_lower_triangular_in_place(l.as_ref(), x.as_mut(), PAR); // L⁻¹ K
        let mut a = x.transpose().to_owned(); // K L⁻ᵀ
        drop(x);
        solve_lower_triangular_in_place(l.as_ref(), a.as_mut(), PAR); // L⁻¹ K L⁻ᵀ
        chol = Some(l);
        a
    };
    for j in 0..n {
        for i in 0..j {
            // Halved before adding, so that entries of 1e308 do not overflow.
            let v = 0.5 * a[(i, j)] + 0.5 * a[(j, i)];
            a[(i, j)] = v;
            a[(j, i)] = v;
        }
    }
    // omega^2 = K / M must be a double: an entry of the reduced matrix beyond the largest one
    // (K = 1e300 on a mass of 1e-300, a mass of 1e-320) is an overflow, not a free mode.
    let mut a_max = 0.0f64;
    for j in 0..n {
        for i in 0..n {
            let v = a[(i, j)];
            if !v.is_finite() {
                let what = format!("entry ({}, {}) of M^-1/2 K M^-1/2 is {v}", i + 1, j + 1);
                return Err(if v.is_nan() {
                    EigenError::NotANumber {
                        what: format!("omega^2 = K / M: {what}"),
                    }
                } else {
                    EigenError::Overflow {
                        what: format!("omega^2 = K / M overflows: {what}"),
                    }
                });
            }
            a_max = a_max.max(v.abs());
        }
    }
    // ...and not below the smallest normal one: a reduced matrix whose largest entry is
    // subnormal or zero while K is not zero has lost its digits to underflow (a unit spring on
    // a mass of 1e308 has omega^2 = 1e-308), which is not a free mode either.
    let k_max = k.iter().fold(0.0f64, |mx, v| mx.max(v.abs()));
    if m_is_diagonal {
        // Diagonal entry by entry: a spring of 1e-100 on a mass of 1e300 reduces to exactly 0,
        // a free mode it is not. (An off-diagonal coupling that underflows is negligible.)
        for i in 0..n {
            let (kii, v) = (k[i * n + i], a[(i, i)]);
            if kii != 0.0 && v.abs() < f64::MIN_POSITIVE {
                return Err(EigenError::Underflow {
                    what: format!(
                        "omega^2 = K / M underflows: entry ({0}, {0}) of M^-1/2 K M^-1/2 is {v:e} from K = {kii:e}",
                        i + 1
                    ),
                });
            }
        }
    }
    if k_max > 0.0 && a_max < f64::MIN_POSITIVE {
        return Err(EigenError::Underflow {
            what: format!(
                "omega^2 = K / M underflows: the largest entry of M^-1/2 K M^-1/2 is {a_max:e} while max|K| = {k_max:e}"
            ),
        });
    }
    // The eigensolver works on the matrix scaled by a power of two to unit size (exactly), so
    // that its norms of rows of 1e308 entries do not overflow.
    let a_scale = if a_max > 0.0 {
        2f64.powi(a_max.log2().floor() as i32)
    } else {
        1.0
    };
    for j in 0..n {
        for i in 0..n {
            a[(i, j)] /= a_scale;
        }
    }

    // Kept for a graded spectrum (below), where the eigensolver's absolute accuracy loses
    // the soft modes.
    let graded_input = (n <= JACOBI_MAX_N).then(|| a.clone());
    let mut s = faer::diag::Diag::<f64>::zeros(n);
    let mut u = Mat::<f64>::zeros(n, n);
    {
        let mut mem = MemBuffer::new(self_adjoint_evd_scratch::<f64>(
            n,
            ComputeEigenvectors::Yes,
            PAR,
            Default::default(),
        ));
        self_adjoint_evd(
            a.as_ref(),
            s.as_mut(),
            Some(u.as_mut()),
            PAR,
            MemStack::new(&mut mem),
            Default::default(),
        )
        .map_err(|e| EigenError::NoConvergence {
            what: format!("the dense symmetric eigensolver (n = {n}) reported {e:?}"),
            iterations: 0,
            residual: f64::NAN,
        })?;
    }
    drop(a);
    let mut w2: Vec<f64> = (0..n).map(|i| s.column_vector()[i] * a_scale).collect();
    // A backward-stable eigensolver gives each omega^2 to about eps max(omega^2): at a
    // stiffness ratio of 1e16 the soft modes are rounding (K = diag(1e16, 1) had omega from
    // 1e8 to 1e8, its soft mode taken as free). Where the matrix's entries determine them,
    // Jacobi's method finds them to relative accuracy (Demmel & Veselic 1992).
    let top = w2.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if let Some(a) = graded_input
        && w2.iter().any(|v| v.abs() < GRADED_SPECTRUM * top)
        && let Some((wj, uj)) = jacobi_eigen(a)
    {
        w2 = wj.iter().map(|v| v * a_scale).collect();
        u = uj;
    }
    if let Some(i) = w2.iter().position(|v| !v.is_finite()) {
        let what = format!("an eigenvalue of M^-1/2 K M^-1/2 is {}", w2[i]);
        return Err(if w2[i].is_nan() {
            EigenError::NotANumber {
                what: format!("omega^2 = K / M: {what}"),
            }
        } else {
            EigenError::Overflow {
                what: format!("omega^2 = K / M overflows: {what}"),
            }
        });
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&x, &y| w2[x].total_cmp(&w2[y]));
    w2 = order.iter().map(|&i| w2[i]).collect();

    let big = w2.iter().fold(0.0f64, |mx, v| mx.max(v.abs()));
    if w2[0] < -PSD_TOL * big {
        return Err(EigenError::NotPositiveDefinite {
            what: format!(
                "K is not positive semi-definite: it has the eigenvalue omega^2 = {:.6e} < -{PSD_TOL:e} * max|omega^2| = {:.6e}",
                w2[0],
                -PSD_TOL * big
            ),
        });
    }
    for v in &mut w2 {
        if *v < 0.0 {
            *v = 0.0;
        }
    }

    // Φ = L⁻ᵀ Y (columns in ascending order).
    let mut phi = Mat::from_fn(n, n, |i, j| u[(i, order[j])]);
    drop(u);
    match &chol {
        None => {
            for j in 0..n {
                for i in 0..n {
                    phi[(i, j)] *= scale[i];
                }
            }
        }
        Some(l) => solve_upper_triangular_in_place(l.as_ref().transpose(), phi.as_mut(), PAR),
    }
    drop(chol);
    super::free::zero_rounding_modes(
        &mut w2,
        n,
        n,
        k_norm,
        |i, j| phi[(i, j)],
        |x, y| {
            for (i, yi) in y.iter_mut().enumerate() {
                *yi = (0..n).map(|c| k[i * n + c].abs() * x[c]).sum();
            }
        },
    );

    // Residuals R = K Φ − M Φ Λ.
    let kmat = Mat::from_fn(n, n, |i, j| k[i * n + j]);
    let mut kphi = Mat::<f64>::zeros(n, n);
    matmul(
        kphi.as_mut(),
        Accum::Replace,
        kmat.as_ref(),
        phi.as_ref(),
        1.0,
        PAR,
    );
    drop(kmat);
    let mut mphi = Mat::<f64>::zeros(n, n);
    if m_is_diagonal {
        for j in 0..n {
            for i in 0..n {
                mphi[(i, j)] = m[i * n + i] * phi[(i, j)];
            }
        }
    } else {
        let mmat = Mat::from_fn(n, n, |i, j| m[i * n + j]);
        matmul(
            mphi.as_mut(),
            Accum::Replace,
            mmat.as_ref(),
            phi.as_ref(),
            1.0,
            PAR,
        );
    }
    let residuals = (0..n)
        .map(|j| {
            let mut r2 = 0.0;
            let mut p2 = 0.0;
            for i in 0..n {
                let r = kphi[(i, j)] - w2[j] * mphi[(i, j)];
                r2 += r * r;
                p2 += phi[(i, j)] * phi[(i, j)];
            }
            relative_residual(r2.sqrt(), k_norm, m_norm, w2[j], p2.sqrt())
        })
        .collect();
    let vectors = if want_vectors {
        (0..n)
            .map(|j| (0..n).map(|i| phi[(i, j)]).collect())
            .collect()
    } else {
        Vec::new()
    };
    Ok(Modes {
        omega2: w2,
        vectors,
        residuals,
    })
}

fn relative_residual(r: f64, k_norm: f64, m_norm: f64, w2: f64, phi_norm: f64) -> f64 {
    let d = (k_norm + w2.abs() * m_norm) * phi_norm;
    if d > 0.0 {
        r / d
    } else if r == 0.0 {
        0.0
    } else {
        f64::INFINITY
    }
}

// ---------------------------------------------------------------------------------------------
// Sparse factorization
// ---------------------------------------------------------------------------------------------

enum FactorKind {
    Empty,
    Llt {
        symbolic: SymbolicCholesky<usize>,
        values: Vec<f64>,
    },
    Lu {
        symbolic: SymbolicLu<usize>,
        numeric: NumericLu<usize, f64>,
    },
}

/// A factorization of a sparse square matrix, done once; solves in place without allocating
/// (faer's scratch memory is preallocated in the struct).
///
/// * symmetric (tolerance [`SYM_TOL`]) with a positive diagonal: sparse Cholesky `P A Pᵀ = L Lᵀ`
///   with faer's approximate-minimum-degree ordering (supernodal or simplicial as faer decides);
/// * otherwise, or if Cholesky meets a non-positive pivot: sparse LU with partial pivoting
///   `P A Q = L U`, `Q` a COLAMD column ordering (Golub & Van Loan §3.4, §11.1; Davis, *Direct
///   Methods for Sparse Linear Systems*).
///
/// After factoring, one verification solve with a known solution is made; a non-finite result
/// or a relative error above 1e-2 (all digits lost: condition number ≳ 1e14) is reported as
/// `NotPositiveDefinite` ("singular"). All work is sequential.
pub struct SparseFactor {
    n: usize,
    kind: FactorKind,
    mem: MemBuffer,
    mem_cols: usize,
}

impl fmt::Debug for SparseFactor {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SparseFactor")
            .field("n", &self.n)
            .field("cholesky", &self.is_cholesky())
            .finish()
    }
}

impl SparseFactor {
    /// Cholesky (LLT, with faer's fill-reducing ordering) when `a` is symmetric and positive
    /// definite, else sparse LU with pivoting; `Err` when singular or non-finite.
    pub fn new(a: &Csr) -> Result<SparseFactor, EigenError> {
        a.validate("the matrix to factor")?;
        if a.rows != a.cols {
            return Err(EigenError::NotSymmetric {
                what: format!(
                    "the matrix to factor is {} x {}, not square",
                    a.rows, a.cols
                ),
            });
        }
        let n = a.rows;
        if n == 0 {
            return Ok(SparseFactor {
                n,
                kind: FactorKind::Empty,
                mem: MemBuffer::new(StackReq::EMPTY),
                mem_cols: usize::MAX,
            });
        }
        let diag_positive = a.diagonal_entries().iter().all(|&d| d > 0.0);
        let mut f = if diag_positive && a.is_symmetric(SYM_TOL) {
            Self::cholesky(a)?
        } else {
            None
        };
        if f.is_none() {
            f = Some(Self::lu(a)?);
        }
        let mut f = f.expect("set above");
        f.verify(a)?;
        Ok(f)
    }

    /// Sparse Cholesky of the symmetric `a` (lower triangle read); `Ok(None)` when a pivot is not
    /// positive (i.e. `a` is not numerically positive definite).
    fn cholesky(a: &Csr) -> Result<Option<SparseFactor>, EigenError> {
        let n = a.rows;
        // For a symmetric matrix the CSR arrays are also its CSC arrays.
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &a.indptr, None, &a.indices);
        let symbolic = factorize_symbolic_cholesky(
            sym,
            Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(|e| EigenError::TooLarge {
            what: format!("the symbolic Cholesky analysis of an n = {n} sparse matrix"),
            estimate: format!("more memory ({e:?})"),
        })?;
        let len = symbolic.len_val();
        if (len as f64) * 8.0 > SPARSE_FACTOR_MEMORY_LIMIT {
            return Err(EigenError::TooLarge {
                what: format!("the sparse Cholesky factor of an n = {n} matrix"),
                estimate: format!(
                    "{len} nonzeros = {:.1} GiB (limit {:.0} GiB)",
                    len as f64 * 8.0 / 1073741824.0,
                    SPARSE_FACTOR_MEMORY_LIMIT / 1073741824.0
                ),
            });
        }
        let mut values = vec![0.0f64; len];
        let mut mem = MemBuffer::try_new(
            symbolic.factorize_numeric_llt_scratch::<f64>(PAR, Default::default()),
        )
        .map_err(|_| EigenError::TooLarge {
            what: format!("the sparse Cholesky of an n = {n} matrix"),
            estimate: "more scratch memory".into(),
        })?;
        let mat = SparseColMatRef::new(sym, &a.values);
        let ok = symbolic
            .factorize_numeric_llt(
                &mut values,
                mat,
                Side::Lower,
                LltRegularization::default(),
                PAR,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .is_ok();
        drop(mem);
        if !ok {
            return Ok(None);
        }
        let req = symbolic.solve_in_place_scratch::<f64>(1, PAR);
        Ok(Some(SparseFactor {
            n,
            kind: FactorKind::Llt { symbolic, values },
            mem: MemBuffer::new(req),
            mem_cols: 1,
        }))
    }

    fn lu(a: &Csr) -> Result<SparseFactor, EigenError> {
        let n = a.rows;
        let (ptr, idx, val) = a.transpose_arrays(); // CSC of a
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &ptr, None, &idx);
        let symbolic =
            factorize_symbolic_lu(sym, Default::default()).map_err(|e| EigenError::TooLarge {
                what: format!("the symbolic LU analysis of an n = {n} sparse matrix"),
                estimate: format!("more memory ({e:?})"),
            })?;
        let mut numeric = NumericLu::new();
        let mut mem = MemBuffer::try_new(
            symbolic.factorize_numeric_lu_scratch::<f64>(PAR, Default::default()),
        )
        .map_err(|_| EigenError::TooLarge {
            what: format!("the sparse LU of an n = {n} matrix"),
            estimate: "more scratch memory".into(),
        })?;
        let mat = SparseColMatRef::new(sym, &val);
        if let Err(e) = symbolic.factorize_numeric_lu(
            &mut numeric,
            mat,
            PAR,
            MemStack::new(&mut mem),
            Default::default(),
        ) {
            return Err(EigenError::NotPositiveDefinite {
                what: format!(
                    "the {n} x {n} matrix is singular: sparse LU found no usable pivot ({e:?})"
                ),
            });
        }
        drop(mem);
        let req = symbolic.solve_in_place_scratch::<f64>(1, PAR);
        Ok(SparseFactor {
            n,
            kind: FactorKind::Lu { symbolic, numeric },
            mem: MemBuffer::new(req),
            mem_cols: 1,
        })
    }

    /// One solve with a known solution; rejects factors that lost all accuracy.
    fn verify(&mut self, a: &Csr) -> Result<(), EigenError> {
        let n = self.n;
        let x: Vec<f64> = (0..n).map(|i| 0.5 + unit_hash(i as u64, 0x5eed)).collect();
        let mut b = vec![0.0; n];
        a.matvec(&x, &mut b);
        self.solve_in_place(&mut b);
        let xmax = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let err = x.iter().zip(&b).fold(0.0f64, |m, (u, v)| {
            if v.is_finite() {
                m.max((u - v).abs())
            } else {
                f64::INFINITY
            }
        });
        if err.is_nan() || err > 1e-2 * xmax {
            return Err(EigenError::NotPositiveDefinite {
                what: format!(
                    "the {n} x {n} matrix is singular to working precision: a test solve with the {} factor has relative error {:.2e}",
                    if self.is_cholesky() { "Cholesky" } else { "LU" },
                    err / xmax
                ),
            });
        }
        Ok(())
    }

    /// `true` for a Cholesky factor, `false` for LU.
    pub fn is_cholesky(&self) -> bool {
        matches!(self.kind, FactorKind::Llt { .. } | FactorKind::Empty)
    }

    /// Solves `A x = rhs` in place (no allocation).
    ///
    /// # Panics
    /// If `rhs.len() != self.n()`.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) {
        self.solve_many_in_place(rhs, 1);
    }

    /// Solves `A X = B` in place for `ncols` right-hand sides stored column after column in
    /// `rhs`. Allocates (once) only when `ncols` exceeds every earlier `ncols`.
    ///
    /// # Panics
    /// If `rhs.len() != self.n() * ncols`.
    pub fn solve_many_in_place(&mut self, rhs: &mut [f64], ncols: usize) {
        assert_eq!(
            rhs.len(),
            self.n * ncols,
            "solve: right-hand side has the wrong length"
        );
        if self.n == 0 || ncols == 0 {
            return;
        }
        if ncols > self.mem_cols {
            let req = match &self.kind {
                FactorKind::Empty => StackReq::EMPTY,
                FactorKind::Llt { symbolic, .. } => {
                    symbolic.solve_in_place_scratch::<f64>(ncols, PAR)
                }
                FactorKind::Lu { symbolic, .. } => {
                    symbolic.solve_in_place_scratch::<f64>(ncols, PAR)
                }
            };
            self.mem = MemBuffer::new(req);
            self.mem_cols = ncols;
        }
        let b = MatMut::from_column_major_slice_mut(rhs, self.n, ncols);
        let stack = MemStack::new(&mut self.mem);
        match &self.kind {
            FactorKind::Empty => {}
            FactorKind::Llt { symbolic, values } => {
                LltRef::new(symbolic, values).solve_in_place_with_conj(Conj::No, b, PAR, stack)
            }
            FactorKind::Lu { symbolic, numeric } => {
                // SAFETY: `numeric` was produced by `symbolic.factorize_numeric_lu` on the matrix
                // whose pattern built `symbolic` (see `SparseFactor::lu`).
                let lu = unsafe { LuRef::new_unchecked(symbolic, numeric) };
                lu.solve_in_place_with_conj(Conj::No, b, PAR, stack)
            }
        }
    }

    /// The dimension `n` of the factored `n × n` matrix.
    pub fn n(&self) -> usize {
        self.n
    }
}

// ---------------------------------------------------------------------------------------------
// Deterministic pseudo-random numbers
// ---------------------------------------------------------------------------------------------

/// SplitMix64 finaliser of `(i, seed)` mapped to `[-0.5, 0.5)`.
fn unit_hash(i: u64, seed: u64) -> f64 {
    let mut z = i.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ seed.wrapping_mul(0xD1B5_4A32_D192_ED03);
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

// ---------------------------------------------------------------------------------------------
// Sparse extreme modes: operators
// ---------------------------------------------------------------------------------------------

/// The mass matrix as an operator.
enum Mass<'a> {
    Diagonal(Vec<f64>),
    General(&'a Csr),
}

impl Mass<'_> {
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        match self {
            Mass::Diagonal(d) => {
                for ((yi, xi), di) in y.iter_mut().zip(x).zip(d) {
                    *yi = di * xi;
                }
            }
            Mass::General(m) => m.matvec(x, y),
        }
    }
    fn apply_block(&self, n: usize, x: &[f64], y: &mut [f64], cols: usize) {
        for j in 0..cols {
            self.apply(&x[j * n..(j + 1) * n], &mut y[j * n..(j + 1) * n]);
        }
    }
}

/// The Lanczos operator `T`, self-adjoint in the `M`-inner product.
enum Operator<'a> {
    /// `T = M⁻¹ K`, `θ = ω²` (only used for a non-diagonal, non-diagonally-dominant `M`).
    Plain { k: &'a Csr, m_factor: SparseFactor },
    /// `T = (K + σM)⁻¹ M`, `θ = 1/(ω² + σ)`, `σ > 0`.
    Softest { sigma: f64, factor: SparseFactor },
    /// `T = (τM − K)⁻¹ M`, `θ = 1/(τ − ω²)`, `τ > ω²_max`.
    Stiffest { tau: f64, factor: SparseFactor },
}

impl Operator<'_> {
    fn apply_block(&mut self, mass: &Mass, n: usize, x: &[f64], y: &mut [f64], cols: usize) {
        match self {
            Operator::Plain { k, m_factor } => {
                for j in 0..cols {
                    k.matvec(&x[j * n..(j + 1) * n], &mut y[j * n..(j + 1) * n]);
                }
                m_factor.solve_many_in_place(&mut y[..n * cols], cols);
            }
            Operator::Softest { factor, .. } | Operator::Stiffest { factor, .. } => {
                mass.apply_block(n, x, y, cols);
                factor.solve_many_in_place(&mut y[..n * cols], cols);
            }
        }
    }

    /// `ω²` of a Ritz value `θ`.
    fn lambda(&self, theta: f64) -> f64 {
        match self {
            Operator::Plain { .. } => theta,
            Operator::Softest { sigma, .. } => 1.0 / theta - sigma,
            Operator::Stiffest { tau, .. } => tau - 1.0 / theta,
        }
    }

    /// Bound on `|ω² − ω̂²|` for a Ritz pair with residual `rho` (an eigenvalue of `T` lies
    /// within `rho` of `θ`).
    fn lambda_error(&self, theta: f64, rho: f64) -> f64 {
        match self {
            Operator::Plain { .. } => rho,
            _ => {
                let t = theta.abs();
                if rho < 0.5 * t {
                    rho / (t * (t - rho))
                } else {
                    f64::INFINITY
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Block Lanczos with full reorthogonalisation and thick restart
// ---------------------------------------------------------------------------------------------

/// State of the block Lanczos process.
///
/// `v` holds `s` `M`-orthonormal basis vectors (column-major `n × cap`). The first `a` are
/// *active*: `T` has been applied to them and `T V_a = V_s H[0..s, 0..a]` holds (full
/// reorthogonalisation), so the Rayleigh–Ritz pairs of `H[0..a, 0..a]` have residual norms
/// `‖H[a..s, 0..a] y‖` (Saad §6.3.2, Parlett §13.2). The remaining `s − a` are pending.
struct Lanczos {
    n: usize,
    b: usize,
    cap: usize,
    keep: usize,
    v: Vec<f64>,
    h: Vec<f64>,
    a: usize,
    s: usize,
    w: Vec<f64>,
    mw: Vec<f64>,
    coef: Vec<f64>,
    acc: Vec<f64>,
    inblock: Vec<f64>,
    tmp: Vec<f64>,
    z: Vec<f64>,
    seed: u64,
    ops: usize,
    restarts: usize,
}

/// Rayleigh–Ritz data: values `theta`, vectors `y` (column-major `a × a`), residual norms.
struct Ritz {
    theta: Vec<f64>,
    y: Vec<f64>,
    rho: Vec<f64>,
}

const DEFLATION_TOL: f64 = 1e-12;

fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

impl Lanczos {
    fn new(n: usize, b: usize, cap: usize, keep: usize) -> Lanczos {
        Lanczos {
            n,
            b,
            cap,
            keep,
            v: vec![0.0; n * cap],
            h: vec![0.0; cap * cap],
            a: 0,
            s: 0,
            w: vec![0.0; n * b],
            mw: vec![0.0; n * b],
            coef: vec![0.0; cap * b],
            acc: vec![0.0; cap * b],
            inblock: vec![0.0; b * b],
            tmp: vec![0.0; n],
            z: Vec::new(),
            seed: 1,
            ops: 0,
            restarts: 0,
        }
    }

    fn hset(&mut self, i: usize, j: usize, x: f64) {
        self.h[i * self.cap + j] = x;
        self.h[j * self.cap + i] = x;
    }

    fn random_column(&mut self, j: usize) {
        let n = self.n;
        let seed = self.seed;
        self.seed += 1;
        for (i, x) in self.w[j * n..(j + 1) * n].iter_mut().enumerate() {
            *x = unit_hash(i as u64, seed);
        }
    }

    /// Classical Gram–Schmidt, twice, of the `cols` columns of `w` against `V[:, 0..s]` in the
    /// `M`-inner product; the coefficients are accumulated in `acc` (`s × cols`).
    fn project_out(&mut self, mass: &Mass, cols: usize, s: usize) {
        let n = self.n;
        self.acc[..s * cols].fill(0.0);
        if s == 0 {
            return;
        }
        for _ in 0..2 {
            mass.apply_block(n, &self.w, &mut self.mw, cols);
            let vref = MatRef::from_column_major_slice(&self.v[..n * s], n, s);
            let mwref = MatRef::from_column_major_slice(&self.mw[..n * cols], n, cols);
            let mut c = MatMut::from_column_major_slice_mut(&mut self.coef[..s * cols], s, cols);
            matmul(
                c.as_mut(),
                Accum::Replace,
                vref.transpose(),
                mwref,
                1.0,
                PAR,
            );
            let wm = MatMut::from_column_major_slice_mut(&mut self.w[..n * cols], n, cols);
            matmul(wm, Accum::Add, vref, c.as_ref(), -1.0, PAR);
            for (x, y) in self.acc[..s * cols].iter_mut().zip(&self.coef[..s * cols]) {
                *x += y;
            }
        }
    }

    /// `M`-normalises column `j` of `w` after orthogonalising it (twice) against the `added`
    /// vectors appended after position `s`; returns the coefficients in `inblock[.., j]` and the
    /// norm, or `None` if the column is numerically dependent (norm below `DEFLATION_TOL · norm0`).
    fn finish_column(
        &mut self,
        mass: &Mass,
        j: usize,
        s: usize,
        added: usize,
        norm0: f64,
        record: bool,
    ) -> Option<f64> {
        let n = self.n;
        let b = self.b;
        for _ in 0..2 {
            if added == 0 {
                break;
            }
            mass.apply(&self.w[j * n..(j + 1) * n], &mut self.tmp);
            for t in 0..added {
                let q = &self.v[(s + t) * n..(s + t + 1) * n];
                let c = dot(&self.tmp, q);
                let (wj, q) = (
                    &mut self.w[j * n..(j + 1) * n],
                    &self.v[(s + t) * n..(s + t + 1) * n],
                );
                for (x, y) in wj.iter_mut().zip(q) {
                    *x -= c * y;
                }
                if record {
                    self.inblock[t * b + j] += c;
                }
            }
        }
        mass.apply(&self.w[j * n..(j + 1) * n], &mut self.tmp);
        let beta = dot(&self.w[j * n..(j + 1) * n], &self.tmp).max(0.0).sqrt();
        if beta.is_finite() && beta > DEFLATION_TOL * norm0 && beta > 0.0 {
            Some(beta)
        } else {
            None
        }
    }

    /// Orthonormalises the `cols` columns of `w` against the basis and appends them as pending
    /// vectors. With `record`, the columns are `T v_{a+j}` and the coefficients go into `H`.
    /// Dependent columns are replaced by fresh pseudo-random vectors (coefficient 0: deflation).
    fn append(&mut self, mass: &Mass, cols: usize, record: bool) {
        let n = self.n;
        let b = self.b;
        let s = self.s;
        let limit = n.min(self.cap);
        // Norms before orthogonalisation.
        mass.apply_block(n, &self.w, &mut self.mw, cols);
        let norm0: Vec<f64> = (0..cols)
            .map(|j| {
                dot(&self.w[j * n..(j + 1) * n], &self.mw[j * n..(j + 1) * n])
                    .max(0.0)
                    .sqrt()
            })
            .collect();
        self.project_out(mass, cols, s);
        let acc_copy: Vec<f64> = if record {
            self.acc[..s * cols].to_vec()
        } else {
            Vec::new()
        };
        self.inblock.fill(0.0);
        let mut added = 0;
        for (j, &nrm0) in norm0.iter().enumerate() {
            if s + added >= limit {
                break;
            }
            let (beta, own) = match self.finish_column(mass, j, s, added, nrm0, record) {
                Some(bt) => (bt, bt),
                None => {
                    let mut got = None;
                    for _ in 0..3 {
                        got = self.random_replacement(mass, j, s + added);
                        if got.is_some() {
                            break;
                        }
                    }
                    match got {
                        Some(bt) => (bt, 0.0),
                        None => continue,
                    }
                }
            };
            let dst = (s + added) * n;
            for i in 0..n {
                self.v[dst + i] = self.w[j * n + i] / beta;
            }
            if record {
                self.inblock[added * b + j] = own;
            }
            added += 1;
        }
        if record {
            for j in 0..cols {
                let col = self.a + j;
                for l in 0..s {
                    self.hset(l, col, acc_copy[j * s + l]);
                }
                for t in 0..added {
                    let x = self.inblock[t * b + j];
                    self.hset(s + t, col, x);
                }
            }
        }
        self.s = s + added;
    }

    /// Puts a pseudo-random vector into column `j` of `w`, orthogonalised against
    /// `V[:, 0..upto]`; returns its `M`-norm unless it is numerically dependent.
    fn random_replacement(&mut self, mass: &Mass, j: usize, upto: usize) -> Option<f64> {
        let n = self.n;
        self.random_column(j);
        mass.apply(&self.w[j * n..(j + 1) * n], &mut self.tmp);
        let norm0 = dot(&self.w[j * n..(j + 1) * n], &self.tmp).sqrt();
        // `project_out` works on the leading columns of `w`: move column j to column 0 and back.
        if j != 0 {
            let (first, rest) = self.w.split_at_mut(j * n);
            first[..n].swap_with_slice(&mut rest[..n]);
        }
        self.project_out(mass, 1, upto);
        if j != 0 {
            let (first, rest) = self.w.split_at_mut(j * n);
            first[..n].swap_with_slice(&mut rest[..n]);
        }
        self.finish_column(mass, j, upto, 0, norm0, false)
    }

    /// Starts a new Krylov basis from the `cols` columns of `w` (padded with random vectors).
    fn start(&mut self, mass: &Mass, cols: usize) {
        for j in cols..self.b {
            self.random_column(j);
        }
        self.a = 0;
        self.s = 0;
        self.h.fill(0.0);
        self.append(mass, self.b, false);
    }

    /// Applies `T` to the next pending block and extends the basis.
    fn step(&mut self, op: &mut Operator, mass: &Mass) {
        let n = self.n;
        let chunk = self.b.min(self.s - self.a);
        let (a, v, w) = (self.a, &self.v, &mut self.w);
        op.apply_block(mass, n, &v[a * n..(a + chunk) * n], w, chunk);
        self.ops += chunk;
        // Invalid (non-finite) operator output cannot be orthogonalised; treat as zero.
        for x in &mut self.w[..chunk * n] {
            if !x.is_finite() {
                *x = 0.0;
            }
        }
        self.append(mass, chunk, true);
        self.a += chunk;
    }

    fn ritz(&self) -> Ritz {
        let (a, s, cap) = (self.a, self.s, self.cap);
        let ha = nalgebra::DMatrix::from_fn(a, a, |i, j| {
            0.5 * (self.h[i * cap + j] + self.h[j * cap + i])
        });
        let eig = nalgebra::SymmetricEigen::new(ha);
        let theta: Vec<f64> = eig.eigenvalues.iter().copied().collect();
        let y: Vec<f64> = eig.eigenvectors.as_slice().to_vec(); // column-major a × a
        let rho = (0..a)
            .map(|i| {
                let yi = &y[i * a..(i + 1) * a];
                (a..s)
                    .map(|l| {
                        let r: f64 = (0..a).map(|t| self.h[l * cap + t] * yi[t]).sum();
                        r * r
                    })
                    .sum::<f64>()
                    .sqrt()
            })
            .collect();
        Ritz { theta, y, rho }
    }

    /// `Z = V_a Y[:, idx]` into `self.z` (column-major `n × idx.len()`).
    fn ritz_vectors(&mut self, ritz: &Ritz, idx: &[usize]) {
        let (n, a) = (self.n, self.a);
        let k = idx.len();
        let mut yk = vec![0.0; a * k];
        for (c, &i) in idx.iter().enumerate() {
            yk[c * a..(c + 1) * a].copy_from_slice(&ritz.y[i * a..(i + 1) * a]);
        }
        self.z.resize(n * k, 0.0);
        let vref = MatRef::from_column_major_slice(&self.v[..n * a], n, a);
        let yref = MatRef::from_column_major_slice(&yk, a, k);
        let zm = MatMut::from_column_major_slice_mut(&mut self.z[..n * k], n, k);
        matmul(zm, Accum::Replace, vref, yref, 1.0, PAR);
    }

    /// Thick restart: keep the `keep` best Ritz vectors (in wanted order) and the pending block.
    fn restart(&mut self, ritz: &Ritz, order: &[usize]) {
        let (n, a, s, cap) = (self.n, self.a, self.s, self.cap);
        let k = self.keep.min(a);
        let idx = &order[..k];
        self.ritz_vectors(ritz, idx);
        let p = s - a;
        // Coupling of the kept Ritz vectors with the pending block: E Y_k.
        let mut ey = vec![0.0; p * k];
        for l in 0..p {
            for (c, &i) in idx.iter().enumerate() {
                ey[l * k + c] = (0..a)
                    .map(|t| self.h[(a + l) * cap + t] * ritz.y[i * a + t])
                    .sum();
            }
        }
        self.v.copy_within(a * n..s * n, k * n);
        self.v[..k * n].copy_from_slice(&self.z[..k * n]);
        self.h.fill(0.0);
        for (c, &i) in idx.iter().enumerate() {
            self.h[c * cap + c] = ritz.theta[i];
        }
        for l in 0..p {
            for c in 0..k {
                let x = ey[l * k + c];
                self.hset(k + l, c, x);
            }
        }
        self.a = k;
        self.s = k + p;
        self.restarts += 1;
    }
}

/// Orders Ritz indices best-first for `which`.
fn wanted_order(op: &Operator, ritz: &Ritz, which: Which) -> Vec<usize> {
    let lam: Vec<f64> = ritz.theta.iter().map(|&t| op.lambda(t)).collect();
    let mut idx: Vec<usize> = (0..ritz.theta.len()).collect();
    match which {
        Which::Softest => idx.sort_by(|&x, &y| lam[x].total_cmp(&lam[y])),
        Which::Stiffest => idx.sort_by(|&x, &y| lam[y].total_cmp(&lam[x])),
    }
    idx
}

/// `count` extreme modes at one end of the spectrum of sparse (K, M). `Which::Stiffest` =
/// largest omega2, `Which::Softest` = smallest.
///
/// # Method
/// Block Lanczos in the `M`-inner product with full (twice-is-enough classical Gram–Schmidt)
/// reorthogonalisation against the whole Krylov basis and thick restarts (Saad §6.3, §6.7;
/// Parlett ch. 13; Wu & Simon 2000), applied to a shift-and-invert operator whose wanted
/// eigenvalues are the largest (Saad §8.5, Parlett §15.8, Ericsson & Ruhe 1980):
///
/// * `Softest`: `T = (K + σM)⁻¹ M`, `θ = 1/(ω² + σ)`, with a sparse Cholesky of `K + σM`.
///   `σ₀ = 1e-8 · max_i kᵢᵢ/mᵢᵢ > 0`, so a singular positive semi-definite `K` (rigid-body
///   modes, `ω² = 0`) is fine; if Cholesky still fails, `σ` is multiplied by 100 (three times)
///   before `K` is declared indefinite.
/// * `Stiffest`: `T = (τM − K)⁻¹ M`, `θ = 1/(τ − ω²)`, with a Cholesky of `τM − K`, where
///   `τ₀ = (1 + 1e-8) ·` the Gershgorin bound of `M^{-1/2} K M^{-1/2}` (`> ω²_max`, so
///   `τM − K` is positive definite). For a non-diagonal `M`, the bound `‖K‖∞ / λ_min(M)` uses
///   the Gershgorin lower bound of `M` when `M` is strictly diagonally dominant; otherwise the
///   iteration starts as plain Lanczos on `T = M⁻¹ K` (Cholesky of `M`) and switches to
///   shift-invert at the first restart whose top Ritz value `θ̂₁` and residual `ρ₁` give a
///   `τ = θ̂₁ + max(ideal, 2ρ₁)` for which `τM − K` passes Cholesky.
/// * Adaptive shift: at a restart (unless the wanted pairs are already at relative residual
///   `< 1e-6`), when the Ritz estimates show the shift is far from the wanted group (distance
///   above 8× the ideal `max(½ spread of the wanted, ⅕ distance to the next, 1e-10 · scale)`) or
///   extremely close (below 1e-4×), the shift is moved to the ideal distance and the operator
///   refactored, and Lanczos restarts from the best Ritz vectors (at most
///   [`LANCZOS_MAX_RESHIFTS`] times). A shift that moves *into* the spectrum's gap (above 0
///   for `Softest`, i.e. `σ < 0`, when the softest `ω²` are far from 0; closer to `ω²_max` for
///   `Stiffest`) keeps twice the Ritz error bound from the extreme estimate and is only
///   accepted when the Cholesky of the shifted matrix succeeds, which proves that the shift is
///   still outside the spectrum (else the distance is multiplied by 8, three tries).
///
/// Block size `b = clamp(count, 2, 8)` (so doubly degenerate modes such as those of a square
/// grid are found), basis of at most `max(2·count + 6b, 40)` vectors, of which
/// `count + (cap − 2b − count)/2` Ritz vectors are kept at each restart. A Ritz pair is
/// converged when its Lanczos residual is below `0.1 · tol · |θ|`; then the true residual
/// (see [`Modes`]) of every returned pair is computed and must be `≤ tol`, otherwise the inner
/// tolerance is tightened (×0.01, down to 1e-15) and the iteration continues. Caps:
/// [`LANCZOS_MAX_OPERATOR_APPLICATIONS`] vector applications of `T` and
/// [`LANCZOS_MAX_RESTARTS`] restarts, after which `NoConvergence` is returned. `ω²` is the
/// Rayleigh quotient `φᵀKφ / φᵀMφ` of the final `M`-normalised vector.
///
/// Small problems (`n ≤` [`SPARSE_DENSE_FALLBACK_N`], or a basis not much smaller than `n`)
/// are solved densely with [`dense_modes`]. `count` is clamped to `n`. The result is in
/// ascending `ω²` for both ends.
///
/// # Errors
/// Malformed, non-square or mismatched matrices, non-symmetric `K`/`M`, non-finite entries or
/// `tol` (must be finite and `> 0`), `M` not positive definite (diagonal entry `≤ 0`, or
/// Cholesky of a non-diagonal `M` fails), `K` not positive semi-definite (a diagonal entry or a
/// computed `ω²` below `−PSD_TOL ·` scale, or `K + σM` not factorable), too large a factor,
/// no convergence.
pub fn sparse_extreme_modes(
    k: &Csr,
    m: &Csr,
    count: usize,
    which: Which,
    tol: f64,
) -> Result<Modes, EigenError> {
    k.validate("K")?;
    m.validate("M")?;
    if k.rows != k.cols {
        return Err(EigenError::NotSymmetric {
            what: format!("K is {} x {}, not square", k.rows, k.cols),
        });
    }
    if m.rows != m.cols {
        return Err(EigenError::NotSymmetric {
            what: format!("M is {} x {}, not square", m.rows, m.cols),
        });
    }
    if k.rows != m.rows {
        return Err(EigenError::NotSymmetric {
            what: format!("K is {0} x {0} but M is {1} x {1}", k.rows, m.rows),
        });
    }
    for (name, a) in [("K", k), ("M", m)] {
        if let Some((i, j, aij, aji)) = a.first_asymmetry(SYM_TOL) {
            return Err(EigenError::NotSymmetric {
                what: format!(
                    "{name} is not symmetric: {name}[{i}][{j}] = {aij} but {name}[{j}][{i}] = {aji}"
                ),
            });
        }
    }
    if !(tol.is_finite() && tol > 0.0) {
        return Err(EigenError::NonFinite {
            what: format!("tol = {tol} (must be a finite number > 0)"),
        });
    }
    let n = k.rows;
    let count = count.min(n);
    if count == 0 {
        return Ok(Modes::empty());
    }
    let md = m.diagonal_entries();
    if let Some(i) = md.iter().position(|&d| d <= 0.0) {
        return Err(EigenError::NotPositiveDefinite {
            what: format!(
                "M[{i}][{i}] = {}, but every diagonal mass entry must be > 0",
                md[i]
            ),
        });
    }
    let kd = k.diagonal_entries();
    let scale = kd
        .iter()
        .zip(&md)
        .map(|(a, b)| a / b)
        .fold(0.0f64, f64::max);
    let scale = if scale > 0.0 { scale } else { 1.0 };
    if let Some(i) = kd
        .iter()
        .zip(&md)
        .position(|(&d, &mi)| d < -PSD_TOL * scale * mi)
    {
        return Err(EigenError::NotPositiveDefinite {
            what: format!(
                "K is not positive semi-definite: K[{i}][{i}] = {} < 0",
                kd[i]
            ),
        });
    }

    let b = count.clamp(2, 8);
    let cap = (2 * count + 6 * b).max(40);
    if n <= SPARSE_DENSE_FALLBACK_N || 3 * cap >= n {
        return sparse_via_dense(k, m, count, which, tol);
    }
    let keep = count + (cap - 2 * b - count) / 2;

    let m_diagonal = m.is_diagonal();
    let mass = if m_diagonal {
        Mass::Diagonal(md.clone())
    } else {
        Mass::General(m)
    };
    let m_factor = if m_diagonal {
        None
    } else {
        match SparseFactor::cholesky(m)? {
            Some(f) => Some(f),
            None => {
                return Err(EigenError::NotPositiveDefinite {
                    what: "M is not positive definite: its sparse Cholesky factorization failed"
                        .into(),
                });
            }
        }
    };
    // The Cholesky of a non-diagonal M proved it positive definite; only Stiffest may use it.
    let m_factor = if which == Which::Stiffest {
        m_factor
    } else {
        None
    };
    let k_norm = k.inf_norm();
    let m_norm = m.inf_norm();

    let mut op = match which {
        Which::Softest => {
            let mut sigma = 1e-8 * scale;
            let mut found = None;
            for _ in 0..4 {
                if let Some(f) = SparseFactor::cholesky(&k.add_scaled(1.0, m, sigma))? {
                    found = Some(f);
                    break;
                }
                sigma *= 100.0;
            }
            match found {
                Some(factor) => Operator::Softest { sigma, factor },
                None => {
                    return Err(EigenError::NotPositiveDefinite {
                        what: format!(
                            "K is not positive semi-definite: K + sigma M is not positive definite even for sigma = {:.3e}",
                            sigma / 100.0
                        ),
                    });
                }
            }
        }
        Which::Stiffest => {
            let bound = if m_diagonal {
                let sq: Vec<f64> = md.iter().map(|d| d.sqrt()).collect();
                (0..n)
                    .map(|i| {
                        (k.indptr[i]..k.indptr[i + 1])
                            .map(|p| k.values[p].abs() / (sq[i] * sq[k.indices[p]]))
                            .sum::<f64>()
                    })
                    .fold(0.0, f64::max)
            } else {
                let low = (0..n)
                    .map(|i| {
                        (m.indptr[i]..m.indptr[i + 1])
                            .map(|p| {
                                if m.indices[p] == i {
                                    m.values[p]
                                } else {
                                    -m.values[p].abs()
                                }
                            })
                            .sum::<f64>()
                    })
                    .fold(f64::INFINITY, f64::min);
                if low > 0.0 { k_norm / low } else { f64::NAN }
            };
            let mut chosen = None;
            if bound.is_finite() {
                // K = 0 gives bound = 0: any positive shift works, take the scale.
                let mut tau = if bound > 0.0 {
                    bound * (1.0 + 1e-8)
                } else {
                    scale
                };
                for _ in 0..4 {
                    if let Some(f) = SparseFactor::cholesky(&m.add_scaled(tau, k, -1.0))? {
                        chosen = Some(Operator::Stiffest { tau, factor: f });
                        break;
                    }
                    tau *= 1.01;
                }
            }
            match chosen {
                Some(op) => op,
                None => {
                    let Some(mf) = m_factor else {
                        return Err(EigenError::NotPositiveDefinite {
                            what: "tau M - K is not positive definite above the Gershgorin bound of M^-1/2 K M^-1/2".into(),
                        });
                    };
                    Operator::Plain { k, m_factor: mf }
                }
            }
        }
    };

    let mut lz = Lanczos::new(n, b, cap, keep);
    lz.start(&mass, 0);
    let mut tol_inner = (0.1 * tol).max(1e-15);
    let mut reshifts = 0;
    let mut final_attempts = 0;
    let mut last_resid = f64::INFINITY;
    let fail = |lz: &Lanczos, resid: f64, what: &str| EigenError::NoConvergence {
        what: format!(
            "sparse Lanczos for the {count} {} modes of n = {n} ({what})",
            if which == Which::Softest {
                "softest"
            } else {
                "stiffest"
            }
        ),
        iterations: lz.ops,
        residual: resid,
    };
    loop {
        if lz.ops >= LANCZOS_MAX_OPERATOR_APPLICATIONS {
            return Err(fail(
                &lz,
                last_resid,
                &format!(
                    "cap of {LANCZOS_MAX_OPERATOR_APPLICATIONS} operator applications reached"
                ),
            ));
        }
        if lz.restarts >= LANCZOS_MAX_RESTARTS {
            return Err(fail(
                &lz,
                last_resid,
                &format!("cap of {LANCZOS_MAX_RESTARTS} restarts reached"),
            ));
        }
        let chunk = lz.b.min(lz.s - lz.a).max(1);
        if lz.s + chunk <= cap && lz.s == lz.a {
            // Nothing pending: the basis spans an invariant subspace; continue from a random vector.
            lz.random_column(0);
            lz.append(&mass, 1, false);
            if lz.s == lz.a {
                return Err(fail(&lz, last_resid, "Krylov basis exhausted"));
            }
            continue;
        }
        if lz.s + chunk > cap {
            let ritz = lz.ritz();
            let order = wanted_order(&op, &ritz, which);
            if reshifts < LANCZOS_MAX_RESHIFTS
                && lz.a > count
                && let Some(new_op) = try_reshift(&op, &ritz, &order, count, scale, k, m)?
            {
                op = new_op;
                reshifts += 1;
                let bb = lz.b.min(order.len());
                let mut idx: Vec<usize> = order[..bb].to_vec();
                // Fold the remaining wanted Ritz vectors into the last start column.
                let extra: Vec<usize> = order[bb..count.max(bb).min(order.len())].to_vec();
                idx.extend(extra.iter().copied());
                lz.ritz_vectors(&ritz, &idx);
                let nn = lz.n;
                lz.w[..bb * nn].copy_from_slice(&lz.z[..bb * nn]);
                for e in 0..extra.len() {
                    for i in 0..nn {
                        lz.w[(bb - 1) * nn + i] += lz.z[(bb + e) * nn + i];
                    }
                }
                lz.start(&mass, bb);
                continue;
            }
            lz.restart(&ritz, &order);
            continue;
        }
        lz.step(&mut op, &mass);
        if lz.a < count {
            continue;
        }
        let ritz = lz.ritz();
        let order = wanted_order(&op, &ritz, which);
        let wanted = &order[..count];
        let worst = wanted
            .iter()
            .map(|&i| ritz.rho[i] / ritz.theta[i].abs().max(f64::MIN_POSITIVE))
            .fold(0.0, f64::max);
        last_resid = worst;
        if worst.is_nan() || worst > tol_inner {
            continue;
        }
        // Converged in the Lanczos sense: check the true residuals.
        let modes = finalize(&mut lz, &ritz, wanted, k, &mass, k_norm, m_norm);
        let worst_true = modes.residuals.iter().fold(0.0f64, |a, &r| a.max(r));
        last_resid = worst_true;
        if worst_true <= tol {
            return check_psd(modes, scale).map(|mut modes| {
                zero_rounding_csr(&mut modes, k, k_norm);
                modes
            });
        }
        final_attempts += 1;
        if final_attempts > 4 || tol_inner <= 1e-15 {
            return Err(fail(
                &lz,
                worst_true,
                &format!("true relative residual {worst_true:.3e} above tol = {tol:.1e}"),
            ));
        }
        tol_inner = (tol_inner * 0.01).max(1e-15);
    }
}

/// Decides whether to move the shift; returns the new operator (already factored).
fn try_reshift<'a>(
    op: &Operator<'a>,
    ritz: &Ritz,
    order: &[usize],
    count: usize,
    scale: f64,
    k: &'a Csr,
    m: &'a Csr,
) -> Result<Option<Operator<'a>>, EigenError> {
    let lam = |i: usize| op.lambda(ritz.theta[order[i]]);
    let worst = order[..count]
        .iter()
        .map(|&i| ritz.rho[i] / ritz.theta[i].abs().max(f64::MIN_POSITIVE))
        .fold(0.0, f64::max);
    if worst < 1e-6 {
        return Ok(None); // nearly converged: keep going
    }
    let (l1, lc, lnext) = (lam(0), lam(count - 1), lam(count));
    if !(l1.is_finite() && lc.is_finite() && lnext.is_finite()) {
        return Ok(None);
    }
    let floor = 1e-10 * scale;
    let ideal = (0.5 * (lc - l1).abs())
        .max(0.2 * (lnext - l1).abs())
        .max(floor);
    // Distance from the shift to the nearest wanted estimate.
    let dist = match op {
        // Plain Lanczos: switch to shift-invert as soon as a safe shift is known.
        Operator::Plain { .. } => f64::INFINITY,
        Operator::Softest { sigma, .. } => l1 + sigma,
        Operator::Stiffest { tau, .. } => tau - l1,
    };
    let too_far = dist > 8.0 * ideal;
    let too_close = dist < 1e-4 * ideal;
    if !(too_far || too_close) {
        return Ok(None);
    }
    let useful = |new_dist: f64| {
        if too_far {
            new_dist < 0.25 * dist
        } else {
            new_dist > 4.0 * dist
        }
    };
    match op {
        Operator::Softest { .. } if l1 + floor <= ideal => {
            // The ideal shift -sigma is at or below 0: K + sigma M is positive definite.
            let new_sigma = (ideal - l1).max(floor);
            if !useful(new_sigma + l1) {
                return Ok(None);
            }
            Ok(
                SparseFactor::cholesky(&k.add_scaled(1.0, m, new_sigma))?.map(|factor| {
                    Operator::Softest {
                        sigma: new_sigma,
                        factor,
                    }
                }),
            )
        }
        Operator::Softest { .. } => {
            // The spectrum starts well above 0: move the shift -sigma into (0, omega2_min),
            // keeping twice the Ritz error bound below the lowest estimate; success of the
            // Cholesky of K + sigma M proves -sigma < omega2_min.
            let err = op.lambda_error(ritz.theta[order[0]], ritz.rho[order[0]]);
            if !err.is_finite() {
                return Ok(None);
            }
            let mut delta = ideal.max(2.0 * err);
            for _ in 0..3 {
                if !useful(delta) {
                    return Ok(None);
                }
                let new_sigma = delta - l1;
                if let Some(factor) = SparseFactor::cholesky(&k.add_scaled(1.0, m, new_sigma))? {
                    return Ok(Some(Operator::Softest {
                        sigma: new_sigma,
                        factor,
                    }));
                }
                delta *= 8.0;
            }
            Ok(None)
        }
        _ => {
            let err = op.lambda_error(ritz.theta[order[0]], ritz.rho[order[0]]);
            if !err.is_finite() {
                return Ok(None);
            }
            let mut delta = ideal.max(2.0 * err);
            for _ in 0..3 {
                if !useful(delta) {
                    return Ok(None);
                }
                let new_tau = l1 + delta;
                // Success of the Cholesky proves new_tau M - K > 0, i.e. new_tau > omega2_max.
                if let Some(factor) = SparseFactor::cholesky(&m.add_scaled(new_tau, k, -1.0))? {
                    return Ok(Some(Operator::Stiffest {
                        tau: new_tau,
                        factor,
                    }));
                }
                delta *= 8.0;
            }
            Ok(None)
        }
    }
}

/// Forms the wanted Ritz vectors, `M`-normalises them, and computes Rayleigh quotients and
/// true residuals; ascending `ω²`.
fn finalize(
    lz: &mut Lanczos,
    ritz: &Ritz,
    wanted: &[usize],
    k: &Csr,
    mass: &Mass,
    k_norm: f64,
    m_norm: f64,
) -> Modes {
    let n = lz.n;
    lz.ritz_vectors(ritz, wanted);
    let mut kphi = vec![0.0; n];
    let mut mphi = vec![0.0; n];
    let mut out: Vec<(f64, Vec<f64>, f64)> = Vec::with_capacity(wanted.len());
    for c in 0..wanted.len() {
        let mut phi = lz.z[c * n..(c + 1) * n].to_vec();
        mass.apply(&phi, &mut mphi);
        let nrm = dot(&phi, &mphi).max(f64::MIN_POSITIVE).sqrt();
        for x in &mut phi {
            *x /= nrm;
        }
        for x in &mut mphi {
            *x /= nrm;
        }
        k.matvec(&phi, &mut kphi);
        let w2 = dot(&phi, &kphi) / dot(&phi, &mphi);
        let r = kphi
            .iter()
            .zip(&mphi)
            .map(|(a, b)| (a - w2 * b) * (a - w2 * b))
            .sum::<f64>()
            .sqrt();
        let res = relative_residual(r, k_norm, m_norm, w2, dot(&phi, &phi).sqrt());
        out.push((w2, phi, res));
    }
    out.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut modes = Modes::empty();
    for (w2, phi, res) in out {
        modes.omega2.push(w2);
        modes.vectors.push(phi);
        modes.residuals.push(res);
    }
    modes
}

/// [`super::free::zero_rounding_modes`] on the modes of a sparse K.
fn zero_rounding_csr(modes: &mut Modes, k: &Csr, k_norm: f64) {
    let row_nnz = (0..k.rows)
        .map(|i| k.indptr[i + 1] - k.indptr[i])
        .max()
        .unwrap_or(0);
    let vectors = &modes.vectors;
    super::free::zero_rounding_modes(
        &mut modes.omega2,
        k.rows,
        row_nnz,
        k_norm,
        |i, j| vectors[j][i],
        |x, y| {
            for (i, yi) in y.iter_mut().enumerate() {
                *yi = (k.indptr[i]..k.indptr[i + 1])
                    .map(|p| k.values[p].abs() * x[k.indices[p]])
                    .sum();
            }
        },
    );
}

fn check_psd(mut modes: Modes, scale: f64) -> Result<Modes, EigenError> {
    if let Some(&w) = modes.omega2.first()
        && w < -PSD_TOL * scale
    {
        return Err(EigenError::NotPositiveDefinite {
            what: format!(
                "K is not positive semi-definite: it has the eigenvalue omega^2 = {w:.6e} < 0"
            ),
        });
    }
    for w in &mut modes.omega2 {
        if *w < 0.0 {
            *w = 0.0;
        }
    }
    Ok(modes)
}

fn sparse_via_dense(
    k: &Csr,
    m: &Csr,
    count: usize,
    which: Which,
    tol: f64,
) -> Result<Modes, EigenError> {
    let n = k.rows;
    let dense = |a: &Csr| {
        let mut d = vec![0.0; n * n];
        for i in 0..n {
            for p in a.indptr[i]..a.indptr[i + 1] {
                d[i * n + a.indices[p]] = a.values[p];
            }
        }
        d
    };
    let all = dense_modes(n, &dense(k), &dense(m), true)?;
    let range = match which {
        Which::Softest => 0..count,
        Which::Stiffest => n - count..n,
    };
    let modes = Modes {
        omega2: all.omega2[range.clone()].to_vec(),
        vectors: all.vectors[range.clone()].to_vec(),
        residuals: all.residuals[range].to_vec(),
    };
    let worst = modes.residuals.iter().fold(0.0f64, |a, &r| a.max(r));
    if worst > tol {
        return Err(EigenError::NoConvergence {
            what: format!("dense eigensolver used for n = {n}: residual above tol = {tol:.1e}"),
            iterations: 0,
            residual: worst,
        });
    }
    Ok(modes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csr_helpers() {
        let a = Csr::from_triplets(
            3,
            3,
            &[
                (0, 0, 1.0),
                (0, 1, 2.0),
                (0, 1, 1.0),
                (2, 2, 4.0),
                (1, 0, 3.0),
                (2, 0, -1.0),
            ],
        );
        assert_eq!(a.indptr, vec![0, 2, 3, 5]);
        assert_eq!(a.indices, vec![0, 1, 0, 0, 2]);
        assert_eq!(a.values, vec![1.0, 3.0, 3.0, -1.0, 4.0]);
        let mut y = vec![0.0; 3];
        a.matvec(&[1.0, 2.0, 3.0], &mut y);
        assert_eq!(y, vec![7.0, 3.0, 11.0]);
        assert!(!a.is_symmetric(1e-12));
        assert_eq!(a.diagonal_entries(), vec![1.0, 0.0, 4.0]);
        let s = a.add_scaled(1.0, &Csr::identity(3), 2.0);
        assert_eq!(s.diagonal_entries(), vec![3.0, 2.0, 6.0]);
        assert_eq!(s.indices.len(), 6);
        let t = Csr::from_triplets(2, 2, &[(0, 1, 1.0), (1, 0, 1.0 + 1e-15)]);
        assert!(t.is_symmetric(1e-12));
        assert!(!Csr::from_triplets(2, 3, &[]).is_symmetric(1e-12));
    }

    #[test]
    fn dense_size_limit() {
        assert!(dense_too_large(12_000).is_none());
        let e = dense_too_large(20_000).expect("n = 20000 is over the limit");
        assert!(matches!(e, EigenError::TooLarge { .. }));
        let s = e.to_string();
        assert!(
            s.contains("n = 20000") && s.contains("GiB") && s.contains("sparse_extreme_modes"),
            "{s}"
        );
    }

    #[test]
    fn hash_is_deterministic_and_spread() {
        assert_eq!(unit_hash(7, 3), unit_hash(7, 3));
        let mean: f64 = (0..10000).map(|i| unit_hash(i, 1)).sum::<f64>() / 10000.0;
        assert!(mean.abs() < 0.02);
        assert!((0..1000).all(|i| (-0.5..0.5).contains(&unit_hash(i, 9))));
    }
}
