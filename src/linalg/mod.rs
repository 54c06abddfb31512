//! Linear algebra the steppers and analyses share: dense factorizations generic over the
//! number type, the assembly of implicit stage matrices, sparse storage and factorizations,
//! the modes of symmetric-definite pencils, and the matrix exponential.

pub mod csr;
pub mod dense;
pub mod expm;
pub mod fill;
pub mod free;
pub mod modes;

pub use csr::Csr;
pub use dense::{DenseCholesky, DenseFactor, DenseLu, FixedFactor, Singular, SmallFactor};

use crate::real::Real;

/// Why a modal computation or a factorization was refused or failed.
///
/// `what` always names the matrix and what was found; [`std::fmt::Display`] adds what is allowed.
/// In `NoConvergence`, `iterations` counts applications of the Lanczos operator to a vector
/// (0 for the dense eigensolver) and `residual` is the worst relative residual reached.
/// Shape problems (non-square, mismatched sizes, malformed CSR arrays) are reported as
/// `NotSymmetric`, singular matrices in [`modes::SparseFactor::new`] as `NotPositiveDefinite`.
#[derive(Debug, Clone, PartialEq)]
pub enum EigenError {
    NonFinite {
        what: String,
    },
    NotSymmetric {
        what: String,
    },
    NotPositiveDefinite {
        what: String,
    },
    NoConvergence {
        what: String,
        iterations: usize,
        residual: f64,
    },
    TooLarge {
        what: String,
        estimate: String,
    },
    /// A quantity of the problem beyond the largest double (omega^2 = K / M of a mass of
    /// 1e-320): not a free mode, and nothing the analysis can represent.
    Overflow {
        what: String,
    },
    /// A quantity of the problem below the smallest normal double (omega^2 = K / M of a mass of
    /// 1e308 on a unit spring): its digits are lost, and it is not a free mode either.
    Underflow {
        what: String,
    },
    /// A computed quantity is NaN (neither an overflow nor an underflow by itself).
    NotANumber {
        what: String,
    },
}

impl std::fmt::Display for EigenError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EigenError::NonFinite { what } => {
                write!(
                    f,
                    "non-finite input: {what}; every matrix entry (and the tolerance) must be a finite number, no NaN or infinity"
                )
            }
            EigenError::NotSymmetric { what } => write!(
                f,
                "{what}; the stiffness K and mass M must be square, of the same size and symmetric \
                 (|a_ij - a_ji| <= {:e} * max|a|)",
                modes::SYM_TOL,
            ),
            EigenError::NotPositiveDefinite { what } => write!(
                f,
                "{what}; the mass matrix M must be symmetric positive definite (every mass > 0), the stiffness K \
                 positive semi-definite (no spring with negative stiffness), and a matrix to factor must be non-singular"
            ),
            EigenError::NoConvergence {
                what,
                iterations,
                residual,
            } => write!(
                f,
                "{what} did not converge after {iterations} iterations (worst relative residual {residual:.3e}); \
                 ask for fewer modes, a looser tolerance (1e-8 to 1e-12 is reasonable), or use dense_modes for small n"
            ),
            EigenError::Overflow { what } => write!(
                f,
                "{what}: beyond the largest double (1.8e308), which the analysis cannot represent; \
                 give K and M in units that keep omega^2 = K / M within range"
            ),
            EigenError::Underflow { what } => write!(
                f,
                "{what}: below the smallest normal double (2.2e-308), which the analysis cannot represent; \
                 give K and M in units that keep omega^2 = K / M within range"
            ),
            EigenError::NotANumber { what } => write!(
                f,
                "{what}: not a number, which the analysis cannot represent; \
                 give K and M in units that keep omega^2 = K / M within range"
            ),
            EigenError::TooLarge { what, estimate } => {
                write!(
                    f,
                    "{what} is too large: it would need {estimate}; use sparse_extreme_modes for large scenes"
                )
            }
        }
    }
}

impl std::error::Error for EigenError {}

/// The singular values of `m` (real or complex), or None when it has a non-finite entry (NaN
/// included) or the iteration does not converge. The matrix is divided by its largest entry first, and the
/// iteration is capped: nalgebra's unbounded SVD loops forever on entries past about 1e154,
/// whose squares overflow.
pub fn singular_values<T>(m: &nalgebra::DMatrix<T>) -> Option<Vec<f64>>
where
    T: nalgebra::ComplexField<RealField = f64>,
{
    // `f64::max` ignores NaN: test every entry, or a NaN reaches nalgebra's sort and panics.
    if m.iter().any(|z| !z.clone().modulus().is_finite()) {
        return None;
    }
    let scale = m.iter().fold(0.0f64, |s, z| s.max(z.clone().modulus()));
    if scale == 0.0 {
        return Some(vec![0.0; m.nrows().min(m.ncols())]);
    }
    let b = m.map(|z| z.unscale(scale));
    let n = m.nrows().max(m.ncols());
    nalgebra::SVD::try_new(b, false, false, f64::EPSILON, 100 * n + 1000)
        .map(|svd| svd.singular_values.iter().map(|v| v * scale).collect())
}

/// The singular value decomposition `m = U S V^T` of a real matrix, with the same guards as
/// [`singular_values`]: None for a non-finite entry (NaN included) or an iteration that does
/// not converge; the singular values are those of `m` (scaled back).
pub fn svd(m: &nalgebra::DMatrix<f64>) -> Option<nalgebra::SVD<f64, nalgebra::Dyn, nalgebra::Dyn>> {
    if m.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let scale = m.amax();
    let n = m.nrows().max(m.ncols());
    if scale == 0.0 {
        return nalgebra::SVD::try_new(m.clone(), true, true, f64::EPSILON, 100 * n + 1000);
    }
    let mut svd = nalgebra::SVD::try_new(m / scale, true, true, f64::EPSILON, 100 * n + 1000)?;
    if svd.singular_values.iter().any(|v| !v.is_finite()) {
        return None;
    }
    svd.singular_values *= scale;
    Some(svd)
}

/// A factored Newton matrix of implicit stages: solves in place, allocating nothing.
pub trait StageFactor<T>: Send + Sync {
    /// Solve `A x = b` in place; false when the factorization is unusable.
    fn solve(&mut self, b: &mut [T]) -> bool;
}

impl<T: Real> StageFactor<T> for DenseFactor<T> {
    #[inline]
    fn solve(&mut self, b: &mut [T]) -> bool {
        DenseFactor::solve(self, b);
        b.iter().all(|v| v.is_finite())
    }
}

impl<T: Real, const N: usize> StageFactor<T> for SmallFactor<T, N> {
    #[inline(always)]
    fn solve(&mut self, b: &mut [T]) -> bool {
        SmallFactor::solve(self, b);
        b.iter().all(|v| v.is_finite())
    }
}

/// Write the Newton matrix of `s` coupled stages with `nv` unknowns each, row-major
/// `(s nv) x (s nv)`: block `(i, j)` is `delta_ij M - hcv_ij Fv_i - hcx_ij Fx_i`, with `M` the
/// mass matrix (the identity when `mass` is None), `Fx_i = dF/dx` and `Fv_i = dF/dv` (nv x nv,
/// row-major) evaluated for stage `i` (one pair for every stage when `per_stage` is false).
/// `hcx` and `hcv` are the s x s coefficients times `h^2` and `h`; `fx` is empty for a
/// first-order equation (cs533d slide 18: `M - dt dF/dv - dt^2 dF/dx`).
#[allow(clippy::too_many_arguments)]
pub fn stage_matrix<T: Real>(
    s: usize,
    nv: usize,
    mass: Option<&[f64]>,
    fx: &[T],
    fv: &[T],
    per_stage: bool,
    hcx: &[T],
    hcv: &[T],
    out: &mut [T],
) {
    let m = s * nv;
    debug_assert_eq!(out.len(), m * m);
    let first_order = fx.is_empty();
    for i in 0..s {
        let off = if per_stage { i * nv * nv } else { 0 };
        for j in 0..s {
            let (cx, cv) = (
                if first_order {
                    T::zero()
                } else {
                    hcx[i * s + j]
                },
                hcv[i * s + j],
            );
            for r in 0..nv {
                for c in 0..nv {
                    let mut v = -cv * fv[off + r * nv + c];
                    if !first_order {
                        v -= cx * fx[off + r * nv + c];
                    }
                    if i == j {
                        v += T::from_f64(match mass {
                            Some(mm) => mm[r * nv + c],
                            None => f64::from(u8::from(r == c)),
                        });
                    }
                    out[(i * nv + r) * m + j * nv + c] = v;
                }
            }
        }
    }
}

#[cfg(test)]
mod svd_tests {
    use nalgebra::DMatrix;

    #[test]
    fn non_finite_entries_are_refused_not_a_panic() {
        // `f64::max` skips NaN: a NaN among finite entries once reached nalgebra's sort.
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let m = DMatrix::from_row_slice(2, 2, &[1.0, bad, 0.0, 2.0]);
            assert!(super::singular_values(&m).is_none());
            assert!(super::svd(&m).is_none());
        }
        // Entries past 1e154 (squares overflow) are scaled: sigma = 3e300 and 2e300 exactly.
        let d = DMatrix::from_row_slice(2, 2, &[3e300, 0.0, 0.0, -2e300]);
        let mut sv = super::singular_values(&d).unwrap();
        sv.sort_by(f64::total_cmp);
        assert!(
            (sv[0] - 2e300).abs() < 1e286 && (sv[1] - 3e300).abs() < 1e286,
            "{sv:?}"
        );
        let s = super::svd(&d).unwrap();
        assert!((s.singular_values.max() - 3e300).abs() < 1e286);
    }
}
