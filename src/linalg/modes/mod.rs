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
//!
//! The files: `types` holds the results ([`Modes`], [`Which`]) and the residual they
//! carry, `dense` the dense solver ([`dense_modes`], with Jacobi's method for a graded
//! spectrum), `factor` the sparse factorization ([`SparseFactor`]), `operator` the operators
//! Lanczos applies (the mass matrix and the spectral transformations), `lanczos` the block
//! Lanczos process (its basis, restarts and Ritz pairs) and `sparse` the search for the extreme
//! modes ([`sparse_extreme_modes`]: its checks, the choice and moves of the shift, the
//! convergence test and the extraction of the modes).

mod dense;
mod factor;
mod lanczos;
mod operator;
mod sparse;
mod types;

/// The errors of this module, kept at linalg's root (the CSR checks raise them too).
pub use super::EigenError;
pub use dense::dense_modes;
pub use factor::SparseFactor;
pub use sparse::sparse_extreme_modes;
pub use types::{Modes, Which};

use faer::Par;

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

#[cfg(test)]
mod tests {
    use super::dense::dense_too_large;
    use super::*;
    use crate::linalg::csr::Csr;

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
