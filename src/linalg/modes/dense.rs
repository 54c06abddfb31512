//! The dense modal solver: every mode of dense symmetric `K`, `M` by reduction to a standard
//! symmetric eigenproblem (faer's eigensolver, or Jacobi's method for a graded spectrum), with
//! the input checks and the memory limit.

use super::types::{Modes, relative_residual};
use super::{DENSE_MEMORY_LIMIT, EigenError, GRADED_SPECTRUM, JACOBI_MAX_N, PAR, PSD_TOL, SYM_TOL};

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{
    LltRegularization, cholesky_in_place, cholesky_in_place_scratch,
};
use faer::linalg::evd::{ComputeEigenvectors, self_adjoint_evd, self_adjoint_evd_scratch};
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{Accum, Mat};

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

pub(super) fn dense_too_large(n: usize) -> Option<EigenError> {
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
    let m_is_diagonal = (0..n).all(|i| (0..n).all(|j| i == j || m[i * n + j] == 0.0));
    let (a, reduction) = reduce(n, k, m, m_is_diagonal)?;
    let a_max = check_reduced_range(n, k, &a, m_is_diagonal)?;
    let (w2, u) = eigen(n, a, a_max)?;
    let (w2, order) = ascending_spectrum(w2)?;
    let phi = back_transform(n, u, &order, reduction);
    let mut w2 = w2;
    crate::linalg::free::zero_rounding_modes(
        &mut w2,
        n,
        n,
        dense_inf_norm(n, k),
        |i, j| phi[(i, j)],
        |x, y| {
            for (i, yi) in y.iter_mut().enumerate() {
                *yi = (0..n).map(|c| k[i * n + c].abs() * x[c]).sum();
            }
        },
    );
    let residuals = residuals(n, k, m, m_is_diagonal, &phi, &w2);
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

/// How `K phi = omega^2 M phi` was reduced to `A y = omega^2 y`: by `L = diag(sqrt(m_ii))`
/// (the scale `1 / sqrt(m_ii)` kept) or by the Cholesky factor `L` of `M`.
enum Reduction {
    Diagonal(Vec<f64>),
    Cholesky(Mat<f64>),
}

/// Reduction to a standard symmetric problem: `A = L⁻¹ K L⁻ᵀ`, symmetrised; errors when `M`
/// is not positive definite.
fn reduce(
    n: usize,
    k: &[f64],
    m: &[f64],
    m_is_diagonal: bool,
) -> Result<(Mat<f64>, Reduction), EigenError> {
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
    let reduction = match chol {
        None => Reduction::Diagonal(scale),
        Some(l) => Reduction::Cholesky(l),
    };
    Ok((a, reduction))
}

/// The largest entry of the reduced matrix `a`, after checking that `omega^2 = K / M` neither
/// overflows nor underflows in it.
fn check_reduced_range(
    n: usize,
    k: &[f64],
    a: &Mat<f64>,
    m_is_diagonal: bool,
) -> Result<f64, EigenError> {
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
    Ok(a_max)
}

/// The eigenvalues and eigenvectors of the reduced matrix `a` (largest entry `a_max`):
/// faer's eigensolver on `a` scaled to unit size, then Jacobi's method for a graded spectrum.
fn eigen(n: usize, mut a: Mat<f64>, a_max: f64) -> Result<(Vec<f64>, Mat<f64>), EigenError> {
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
    Ok((w2, u))
}

/// `omega^2` in ascending order and the order (indices into `w2`), after checking that every
/// one is finite and `K` positive semi-definite; tiny negatives from rounding are clamped to 0.
fn ascending_spectrum(mut w2: Vec<f64>) -> Result<(Vec<f64>, Vec<usize>), EigenError> {
    let n = w2.len();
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

    Ok((w2, order))
}

/// `Φ = L⁻ᵀ Y`, the columns of `u` taken in `order`.
fn back_transform(n: usize, u: Mat<f64>, order: &[usize], reduction: Reduction) -> Mat<f64> {
    // Φ = L⁻ᵀ Y (columns in ascending order).
    let mut phi = Mat::from_fn(n, n, |i, j| u[(i, order[j])]);
    drop(u);
    match &reduction {
        Reduction::Diagonal(scale) => {
            for j in 0..n {
                for i in 0..n {
                    phi[(i, j)] *= scale[i];
                }
            }
        }
        Reduction::Cholesky(l) => {
            solve_upper_triangular_in_place(l.as_ref().transpose(), phi.as_mut(), PAR)
        }
    }
    drop(reduction);
    phi
}

/// The relative residual of each mode (column of `phi`, with `w2`): `R = K Φ − M Φ Λ`.
fn residuals(
    n: usize,
    k: &[f64],
    m: &[f64],
    m_is_diagonal: bool,
    phi: &Mat<f64>,
    w2: &[f64],
) -> Vec<f64> {
    let k_norm = dense_inf_norm(n, k);
    let m_norm = dense_inf_norm(n, m);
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
    (0..n)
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
        .collect()
}
