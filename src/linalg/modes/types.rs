//! The results of a modal computation: the modes ([`Modes`]), the end of the spectrum asked
//! for ([`Which`]), and the relative residual every returned pair carries.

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
    pub(super) fn empty() -> Modes {
        Modes {
            omega2: Vec::new(),
            vectors: Vec::new(),
            residuals: Vec::new(),
        }
    }
}

/// Which end of the spectrum [`sparse_extreme_modes`](super::sparse_extreme_modes) computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Which {
    /// Largest `ω²`.
    Stiffest,
    /// Smallest `ω²` (including rigid-body modes `ω² = 0`).
    Softest,
}

pub(super) fn relative_residual(r: f64, k_norm: f64, m_norm: f64, w2: f64, phi_norm: f64) -> f64 {
    let d = (k_norm + w2.abs() * m_norm) * phi_norm;
    if d > 0.0 {
        r / d
    } else if r == 0.0 {
        0.0
    } else {
        f64::INFINITY
    }
}
