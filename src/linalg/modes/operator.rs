//! The operators of the Lanczos process: the mass matrix, and the plain and shift-and-invert
//! operators `T` (self-adjoint in the `M`-inner product) with the map from a Ritz value back to
//! `omega^2`.

use super::factor::SparseFactor;
use crate::linalg::csr::Csr;

/// The mass matrix as an operator.
pub(super) enum Mass<'a> {
    Diagonal(Vec<f64>),
    General(&'a Csr),
}

impl Mass<'_> {
    pub(super) fn apply(&self, x: &[f64], y: &mut [f64]) {
        match self {
            Mass::Diagonal(d) => {
                for ((yi, xi), di) in y.iter_mut().zip(x).zip(d) {
                    *yi = di * xi;
                }
            }
            Mass::General(m) => m.matvec(x, y),
        }
    }
    pub(super) fn apply_block(&self, n: usize, x: &[f64], y: &mut [f64], cols: usize) {
        for j in 0..cols {
            self.apply(&x[j * n..(j + 1) * n], &mut y[j * n..(j + 1) * n]);
        }
    }
}

/// The Lanczos operator `T`, self-adjoint in the `M`-inner product.
pub(super) enum Operator<'a> {
    /// `T = M⁻¹ K`, `θ = ω²` (only used for a non-diagonal, non-diagonally-dominant `M`).
    Plain { k: &'a Csr, m_factor: SparseFactor },
    /// `T = (K + σM)⁻¹ M`, `θ = 1/(ω² + σ)`, `σ > 0`.
    Softest { sigma: f64, factor: SparseFactor },
    /// `T = (τM − K)⁻¹ M`, `θ = 1/(τ − ω²)`, `τ > ω²_max`.
    Stiffest { tau: f64, factor: SparseFactor },
}

impl Operator<'_> {
    pub(super) fn apply_block(
        &mut self,
        mass: &Mass,
        n: usize,
        x: &[f64],
        y: &mut [f64],
        cols: usize,
    ) {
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
    pub(super) fn lambda(&self, theta: f64) -> f64 {
        match self {
            Operator::Plain { .. } => theta,
            Operator::Softest { sigma, .. } => 1.0 / theta - sigma,
            Operator::Stiffest { tau, .. } => tau - 1.0 / theta,
        }
    }

    /// Bound on `|ω² − ω̂²|` for a Ritz pair with residual `rho` (an eigenvalue of `T` lies
    /// within `rho` of `θ`).
    pub(super) fn lambda_error(&self, theta: f64, rho: f64) -> f64 {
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
