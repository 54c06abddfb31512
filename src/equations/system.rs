//! Linear systems: many coupled degrees of freedom, `M a = -K x - D v` (a scene of masses,
//! springs and dampers), and the first-order `y' = J y`.
//!
//! A system is analysed through its modes (cs533d slides 11-14). With `K phi = omega^2 M phi`
//! (M-orthonormal `phi`, [`dense_modes`] or, for a large sparse system, [`sparse_extreme_modes`])
//! and damping proportional to it (Rayleigh `D = alpha M + beta K`, or any D that the modes
//! diagonalize), each mode is an oscillator `a = -omega^2 q - d q'` with
//! `d = phi^T D phi`, and every method acts on each separately. Non-proportional damping couples
//! the modes: then the undamped modes with their modal damping are only an estimate, and the
//! Jacobian's eigenvalues (exact for Runge-Kutta methods, whose map is `R(hJ)`) or the full
//! one-step map decide.
//!
//! The exact solution is modal when the modes decouple (each mode's closed form, O(n^2) per
//! evaluation), and otherwise `exp(tJ) y0` of the first-order Jacobian ([`LinearExact`]).

use nalgebra::{Complex, DMatrix};
use serde_json::json;

use super::RATE_RANGE;
use super::matrix::{Mass, Matrix};
use super::{
    Equation, EquationSummary, Mode, ModeKind, Monitor, Oscillator, OscillatorKind, Spectral,
    params,
};
use crate::dim::Dynamic;
use crate::error::StepError;
use crate::error::{Error, Result};
use crate::linalg::expm::{ExpAction, LinearExact};
use crate::linalg::fill::{FactorSize, cholesky_size};
use crate::linalg::modes::{SparseFactor, Which, dense_modes, sparse_extreme_modes};
use crate::linalg::{Csr, DenseFactor, StageFactor};
use crate::num::Num;
use crate::real::Real;

mod first_order;
#[cfg(test)]
mod tests;
pub use first_order::{defective_cluster, first_order_modes};

/// Systems up to this size get every mode (a dense eigensolver); larger ones their extreme
/// modes only.
pub const DENSE_MODES_MAX: usize = 2000;
/// Extreme modes computed at each end of the spectrum of a large system.
pub const EXTREME_MODES: usize = 6;
/// Relative size of `phi_i^T D phi_j` (i != j) below which damping counts as proportional.
pub const PROPORTIONAL_TOL: f64 = 1e-9;

/// Where a system's damping came from.
#[derive(Clone, Debug, PartialEq)]
pub enum DampingSpec {
    None,
    Matrix,
    Rayleigh { alpha: f64, beta: f64 },
}

/// How the system decomposes.
#[derive(Clone, Debug)]
pub enum Decomposition {
    /// Every mode, decoupled: `omega^2`, modal damping, M-orthonormal vectors.
    Full {
        omega2: Vec<f64>,
        d: Vec<f64>,
        phi: Vec<Vec<f64>>,
    },
    /// The extreme modes of a large system, decoupled: `(index, omega^2, d)`.
    Extreme { modes: Vec<(usize, f64, f64)> },
    /// The modes do not decouple.
    Coupled {
        /// Undamped modes with the diagonal of the modal damping, an estimate.
        estimate: Vec<(f64, f64)>,
        /// The Jacobian's eigenvalues, when the system is small enough to have them.
        jacobian: Option<Vec<Complex<f64>>>,
        reason: String,
    },
}

/// A second-order system `M a = -K x - D v`.
#[derive(Debug)]
pub struct SecondOrder {
    pub name: &'static str,
    pub n: usize,
    pub mass: Mass,
    pub k: Matrix,
    pub d: Option<Matrix>,
    pub damping: DampingSpec,
    pub x0: Vec<f64>,
    pub v0: Vec<f64>,
    pub decomposition: Decomposition,
    /// The exact solution, when the system is small enough.
    exact: Option<Exact>,
    /// Whether K is symmetric positive semi-definite (the energy norm applies).
    energy: bool,
    /// The size of the sparse factor of a stage matrix `M + c_v D + c_x K`, found once when
    /// first asked ([`SecondOrder::stage_factor_size`]).
    stage_fill: std::sync::OnceLock<Option<FactorSize>>,
}

#[derive(Debug)]
enum Exact {
    Modal {
        oscillators: Vec<Oscillator>,
    },
    Expm(Box<LinearExact>),
    /// `exp(tJ) y` by its action on the state (products with the sparse Jacobian only),
    /// advanced from sample to sample.
    Action(Box<ExpAction>),
}

/// A coupled system's first-order Jacobian up to this size has its exact solution by dense
/// scaling and squaring (`O(n^3)` an evaluation) when it has no well-conditioned modal form;
/// a larger one by the action of the exponential.
pub const EXPM_DENSE_MAX: usize = 100;

/// A first-order system `y' = J y`.
#[derive(Debug)]
pub struct FirstOrder {
    pub n: usize,
    pub j: Matrix,
    pub y0: Vec<f64>,
    pub eigenvalues: Vec<Complex<f64>>,
    /// A cluster of eigenvalues whose eigenspace is too small (a Jordan block).
    pub defective: Option<Complex<f64>>,
    exact: FirstExact,
}

/// The exact solution of `y' = J y`: a modal form or dense scaling and squaring
/// ([`LinearExact`]), or the action of the exponential for a Jacobian over
/// [`EXPM_DENSE_MAX`] with no well-conditioned modal form.
#[derive(Debug)]
enum FirstExact {
    Dense(LinearExact),
    Action(ExpAction),
}

/// The default initial position of a system: `x0_i = 2 frac(0.5 + (i + 1) phi) - 1` with phi
/// the golden ratio, a deterministic sequence in (-1, 1) with no symmetry, so that every mode
/// has a nonzero amplitude; v0 = 0.
pub fn default_state(n: usize) -> Vec<f64> {
    let phi = 0.618_033_988_749_894_9;
    (0..n)
        .map(|i| 2.0 * (0.5 + (i + 1) as f64 * phi).fract() - 1.0)
        .collect()
}

/// Why rates are bounded, for messages.
const RATES: &str = "the one-step maps square rates and multiply them by steps; beyond 1e150 \
                     double precision overflows, as for the scalar equations";

pub(super) fn invalid(arg: &str, value: impl ToString, allowed: impl Into<String>) -> Error {
    Error::invalid(arg, value, allowed)
}

fn check_matrix(arg: &str, m: &Matrix) -> Result<()> {
    if let Some((i, j, v)) = m.first_non_finite() {
        return Err(invalid(
            arg,
            format!("entry ({}, {}) = {v}", i + 1, j + 1),
            "finite entries",
        ));
    }
    Ok(())
}

pub(super) fn square(arg: &str, m: crate::input::MatrixData) -> Result<Matrix> {
    use crate::input::MatrixData;
    let (r, c) = (m.rows(), m.cols());
    if r != c {
        return Err(invalid(
            arg,
            format!("a {r} x {c} matrix"),
            "a square matrix",
        ));
    }
    let m = match m {
        MatrixData::Dense { rows, data, .. } => Matrix::Dense { n: rows, data },
        MatrixData::Sparse(c) => Matrix::Sparse(c),
    };
    check_matrix(arg, &m)?;
    Ok(m)
}

/// The inputs of `-e system`.
#[derive(Clone, Debug)]
pub struct SystemSpec {
    pub mass: Option<crate::input::MatrixData>,
    pub stiffness: crate::input::MatrixData,
    pub damping: Option<crate::input::MatrixData>,
    pub rayleigh: Option<(f64, f64)>,
    pub x0: Option<Vec<f64>>,
    pub v0: Option<Vec<f64>>,
}

pub(super) fn state(
    arg: &str,
    given: Option<Vec<f64>>,
    n: usize,
    default: impl FnOnce() -> Vec<f64>,
) -> Result<Vec<f64>> {
    match given {
        None => Ok(default()),
        Some(v) if v.len() != n => Err(invalid(
            arg,
            format!("a vector of {} entries", v.len()),
            format!("{n} entries, one per degree of freedom"),
        )),
        Some(v) => {
            if let Some(i) = v.iter().position(|c| !c.is_finite()) {
                return Err(invalid(
                    arg,
                    format!("entry {} = {}", i + 1, v[i]),
                    "finite entries",
                ));
            }
            Ok(v)
        }
    }
}

fn mass_from(m: Option<Matrix>, n: usize) -> Result<Mass> {
    let Some(m) = m else {
        return Ok(Mass::Identity(n));
    };
    if m.n() != n {
        return Err(invalid(
            "--mass",
            format!("a {0} x {0} matrix", m.n()),
            format!("{n} x {n}, the size of --stiffness"),
        ));
    }
    if let Err((i, j)) = m.symmetry(1e-12) {
        return Err(invalid(
            "--mass",
            format!(
                "M[{}][{}] = {} but M[{}][{}] = {}",
                i + 1,
                j + 1,
                Num(m.get(i, j)),
                j + 1,
                i + 1,
                Num(m.get(j, i))
            ),
            "a symmetric positive definite matrix",
        ));
    }
    let diagonal = (0..n).all(|i| match &m {
        Matrix::Sparse(c) => {
            c.indptr[i + 1] - c.indptr[i] <= 1
                && (c.indptr[i] == c.indptr[i + 1] || c.indices[c.indptr[i]] == i)
        }
        Matrix::Dense { data, .. } => (0..n).all(|j| i == j || data[i * n + j] == 0.0),
    });
    if diagonal {
        let d: Vec<f64> = (0..n).map(|i| m.get(i, i)).collect();
        if let Some(i) = d.iter().position(|v| *v <= 0.0) {
            return Err(invalid(
                "--mass",
                format!("M[{0}][{0}] = {1}", i + 1, Num(d[i])),
                "a positive definite matrix (every mass > 0)",
            ));
        }
        return Ok(if d.iter().all(|v| *v == 1.0) {
            Mass::Identity(n)
        } else {
            Mass::Diagonal(d)
        });
    }
    if m.is_sparse() && n > DENSE_MODES_MAX {
        return Err(invalid(
            "--mass",
            format!("a sparse non-diagonal {n} x {n} matrix"),
            "a diagonal (lumped) mass matrix for a large sparse system, or a dense one up to 2000 x 2000",
        ));
    }
    let data = m.to_dense();
    let mut c = crate::linalg::DenseCholesky::<f64>::new(n);
    c.matrix_mut().copy_from_slice(&data);
    if c.factor().is_err() {
        return Err(invalid(
            "--mass",
            "a matrix that is not positive definite (its Cholesky factorization fails)",
            "a symmetric positive definite matrix",
        ));
    }
    let l = c.matrix_mut().to_vec();
    Ok(Mass::Dense { m: data, l })
}

impl SecondOrder {
    /// Build and analyse `-e system`.
    pub fn new(spec: SystemSpec) -> Result<Self> {
        let k = square("--stiffness", spec.stiffness)?;
        let n = k.n();
        if n == 0 {
            return Err(invalid(
                "--stiffness",
                "an empty matrix",
                "at least a 1 x 1 matrix",
            ));
        }
        if let Err((i, j)) = k.symmetry(1e-12) {
            return Err(invalid(
                "--stiffness",
                format!(
                    "K[{}][{}] = {} but K[{}][{}] = {}",
                    i + 1,
                    j + 1,
                    Num(k.get(i, j)),
                    j + 1,
                    i + 1,
                    Num(k.get(j, i))
                ),
                "a symmetric positive semi-definite matrix",
            ));
        }
        let mass = mass_from(spec.mass.map(|m| square("--mass", m)).transpose()?, n)?;
        let (d, damping) = match (spec.damping, spec.rayleigh) {
            (Some(_), Some(_)) => {
                return Err(invalid(
                    "--rayleigh",
                    "given with --damping",
                    "either --damping D or --rayleigh ALPHA,BETA",
                ));
            }
            (Some(d), None) => {
                let d = square("--damping", d)?;
                if d.n() != n {
                    return Err(invalid(
                        "--damping",
                        format!("a {0} x {0} matrix", d.n()),
                        format!("{n} x {n}, the size of --stiffness"),
                    ));
                }
                (Some(d), DampingSpec::Matrix)
            }
            (None, Some((alpha, beta))) => {
                for (what, v) in [("alpha", alpha), ("beta", beta)] {
                    if !(v.is_finite() && v >= 0.0) {
                        return Err(invalid(
                            "--rayleigh",
                            format!("{},{}", Num(alpha), Num(beta)),
                            format!("ALPHA,BETA finite and >= 0 ({what} is {})", Num(v)),
                        ));
                    }
                }
                let d = Matrix::combine(alpha, &mass.to_matrix(), beta, &k);
                (Some(d), DampingSpec::Rayleigh { alpha, beta })
            }
            (None, None) => (None, DampingSpec::None),
        };
        let x0 = state("--x0", spec.x0, n, || default_state(n))?;
        let v0 = state("--v0", spec.v0, n, || vec![0.0; n])?;
        Self::assemble("system", mass, k, d, damping, x0, v0, true)
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn assemble(
        name: &'static str,
        mass: Mass,
        k: Matrix,
        d: Option<Matrix>,
        damping: DampingSpec,
        x0: Vec<f64>,
        v0: Vec<f64>,
        symmetric: bool,
    ) -> Result<Self> {
        let n = k.n();
        let mut sys = SecondOrder {
            name,
            n,
            mass,
            k,
            d,
            damping,
            x0,
            v0,
            decomposition: Decomposition::Extreme { modes: vec![] },
            exact: None,
            energy: symmetric,
            stage_fill: std::sync::OnceLock::new(),
        };
        sys.decomposition = if symmetric {
            sys.modal()?
        } else {
            sys.coupled(
                "K is not symmetric, so there are no undamped modes".into(),
                vec![],
            )?
        };
        sys.check_rates()?;
        sys.exact = sys.exact_solution()?;
        Ok(sys)
    }

    /// The flags a mode's stiffness and damping come from, for messages.
    fn args(&self) -> (&'static str, &'static str) {
        match (self.name, &self.damping) {
            ("linear", _) => ("--jacobian", "--jacobian"),
            (_, DampingSpec::Rayleigh { .. }) => ("--stiffness", "--rayleigh"),
            _ => ("--stiffness", "--damping"),
        }
    }

    /// Every mode's rates within [`RATE_RANGE`], as the scalar equations' parameters are: the
    /// one-step maps square rates and multiply them by steps, so a mode with `omega = 1e154`
    /// (K with entries of 1e308) or `|d| = 1e308` has no honest verdict, and an `omega^2` that
    /// overflowed is not a free mode.
    fn check_rates(&self) -> Result<()> {
        let (k_arg, d_arg) = self.args();
        let pairs: Vec<(usize, f64, f64)> = match &self.decomposition {
            Decomposition::Full { omega2, d, .. } => omega2
                .iter()
                .zip(d)
                .enumerate()
                .map(|(i, (w, d))| (i, *w, *d))
                .collect(),
            Decomposition::Extreme { modes } => modes.clone(),
            Decomposition::Coupled {
                estimate, jacobian, ..
            } => {
                for z in jacobian.iter().flatten() {
                    let r = z.norm();
                    if r.is_nan() || r > RATE_RANGE {
                        return Err(invalid(
                            k_arg,
                            format!(
                                "the system, whose Jacobian has the eigenvalue {}",
                                crate::num::complex(*z)
                            ),
                            format!("eigenvalues |lambda| <= {RATE_RANGE:e} ({RATES})"),
                        ));
                    }
                }
                estimate
                    .iter()
                    .enumerate()
                    .map(|(i, (w, d))| (i, *w, *d))
                    .collect()
            }
        };
        // The modal omega and d come out of a decomposition that rounds: an input at the bound
        // (`--damping [[1e150]]`, omega^2 = 1e300) may come out an ulp or two above it, and
        // is what the user gave, so the bound allows a few ulps of that rounding.
        let bound = RATE_RANGE * (1.0 + 64.0 * f64::EPSILON);
        for (i, w2, d) in pairs {
            let omega = w2.max(0.0).sqrt();
            if omega.is_nan() || omega > bound {
                return Err(invalid(
                    k_arg,
                    format!(
                        "the system, whose mode {} has omega = {}",
                        i + 1,
                        Num(omega)
                    ),
                    format!("modes with omega <= {RATE_RANGE:e} ({RATES})"),
                ));
            }
            if d.is_nan() || d.abs() > bound {
                return Err(invalid(
                    d_arg,
                    format!(
                        "the system, whose mode {} has damping d = {}",
                        i + 1,
                        Num(d)
                    ),
                    format!("modes with |d| <= {RATE_RANGE:e} ({RATES})"),
                ));
            }
        }
        Ok(())
    }

    /// `phi^T D phi` for M-orthonormal vectors (n_modes^2 entries, row-major).
    fn modal_damping(&self, phi: &[Vec<f64>]) -> Vec<f64> {
        let Some(d) = &self.d else {
            return vec![0.0; phi.len() * phi.len()];
        };
        let n = self.n;
        let dphi: Vec<Vec<f64>> = phi
            .iter()
            .map(|p| {
                let mut y = vec![0.0; n];
                d.mul_acc(p, 1.0, &mut y);
                y
            })
            .collect();
        let m = phi.len();
        let mut out = vec![0.0; m * m];
        for i in 0..m {
            for j in 0..m {
                out[i * m + j] = phi[i].iter().zip(&dphi[j]).map(|(a, b)| a * b).sum();
            }
        }
        out
    }

    fn modal(&self) -> Result<Decomposition> {
        let n = self.n;
        let eig_err =
            |e: crate::linalg::EigenError| invalid("--stiffness", "the system", e.to_string());
        if n <= DENSE_MODES_MAX {
            let modes = dense_modes(
                n,
                &self.k.to_dense(),
                &self.mass.to_matrix().to_dense(),
                true,
            )
            .map_err(eig_err)?;
            if let DampingSpec::Rayleigh { alpha, beta } = self.damping {
                // D = alpha M + beta K is diagonal in the modes: d_i = alpha + beta omega_i^2.
                let d = modes.omega2.iter().map(|w2| alpha + beta * w2).collect();
                return Ok(Decomposition::Full {
                    omega2: modes.omega2,
                    d,
                    phi: modes.vectors,
                });
            }
            let m = modes.omega2.len();
            let dd = self.modal_damping(&modes.vectors);
            let diag: Vec<f64> = (0..m).map(|i| dd[i * m + i]).collect();
            let scale = dd.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let off = (0..m)
                .flat_map(|i| (0..m).filter(move |&j| j != i).map(move |j| (i, j)))
                .fold(0.0f64, |a, (i, j)| a.max(dd[i * m + j].abs()));
            if off > PROPORTIONAL_TOL * scale.max(f64::MIN_POSITIVE) {
                let estimate = modes.omega2.iter().copied().zip(diag).collect();
                return self.coupled(
                    format!("the damping is not proportional: the undamped modes do not diagonalize D (largest off-diagonal phi_i^T D phi_j = {off:.3e} against {scale:.3e})"),
                    estimate,
                );
            }
            return Ok(Decomposition::Full {
                omega2: modes.omega2,
                d: diag,
                phi: modes.vectors,
            });
        }
        // A large system: its extreme modes only.
        let (kc, mc) = (self.k.to_csr(), self.mass.to_matrix().to_csr());
        let mut out = Vec::new();
        for (which, base) in [
            (Which::Softest, 0usize),
            (Which::Stiffest, n - EXTREME_MODES.min(n)),
        ] {
            let m = sparse_extreme_modes(&kc, &mc, EXTREME_MODES, which, 1e-10).map_err(eig_err)?;
            let dd = self.modal_damping(&m.vectors);
            let c = m.omega2.len();
            for (i, w2) in m.omega2.iter().enumerate() {
                let idx = base + i;
                if !out.iter().any(|(j, _, _)| *j == idx) {
                    out.push((idx, *w2, dd[i * c + i]));
                }
            }
        }
        if matches!(self.damping, DampingSpec::Matrix) {
            // Proportional when D commutes with M^{-1} K on a few deterministic vectors.
            let mut v = default_state(n);
            let mut worst: f64 = 0.0;
            for _ in 0..3 {
                let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
                let mut t = vec![0.0; n];
                self.k.mul_acc(&v, 1.0, &mut t);
                self.mass.solve(&mut t);
                self.d
                    .as_ref()
                    .expect("a damping matrix")
                    .mul_acc(&t, 1.0, &mut a);
                let mut u = vec![0.0; n];
                self.d
                    .as_ref()
                    .expect("a damping matrix")
                    .mul_acc(&v, 1.0, &mut u);
                self.mass.solve(&mut u);
                self.k.mul_acc(&u, 1.0, &mut b);
                let diff = a
                    .iter()
                    .zip(&b)
                    .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
                let size = a.iter().fold(0.0f64, |m, p| m.max(p.abs()));
                worst = worst.max(diff / size.max(f64::MIN_POSITIVE));
                v.rotate_left(1);
            }
            if worst > 1e-8 {
                return Ok(Decomposition::Coupled {
                    estimate: out.iter().map(|&(_, w, d)| (w, d)).collect(),
                    jacobian: None,
                    reason: format!(
                        "the damping is not proportional (D M^-1 K - K M^-1 D is {worst:.2e} relative on test vectors); the system is too large for its Jacobian's eigenvalues, so the undamped extreme modes with their modal damping are an estimate"
                    ),
                });
            }
        }
        out.sort_by_key(|m| m.0);
        Ok(Decomposition::Extreme { modes: out })
    }

    /// The first-order Jacobian `[[0, I], [-M^{-1} K, -M^{-1} D]]`, dense.
    pub fn jacobian(&self) -> DMatrix<f64> {
        let n = self.n;
        let mut j = DMatrix::zeros(2 * n, 2 * n);
        for i in 0..n {
            j[(i, n + i)] = 1.0;
        }
        for c in 0..n {
            let mut e = vec![0.0; n];
            e[c] = 1.0;
            for (block, m) in [(0usize, Some(&self.k)), (n, self.d.as_ref())] {
                let Some(m) = m else { continue };
                let mut col = vec![0.0; n];
                m.mul_acc(&e, -1.0, &mut col);
                self.mass.solve(&mut col);
                for r in 0..n {
                    j[(n + r, block + c)] = col[r];
                }
            }
        }
        j
    }

    fn coupled(&self, reason: String, estimate: Vec<(f64, f64)>) -> Result<Decomposition> {
        if 2 * self.n <= 2 * DENSE_MODES_MAX {
            let j = self.jacobian();
            if let Some(v) = j.iter().find(|v| !v.is_finite()) {
                return Err(invalid(
                    self.args().0,
                    format!("the system, whose Jacobian -M^-1 K, -M^-1 D has an entry {v}"),
                    format!("a Jacobian within the largest double ({RATES})"),
                ));
            }
        }
        // A free mode's eigenvalue 0 is 0, not the rounding it splits into.
        let jacobian = (2 * self.n <= 2 * DENSE_MODES_MAX)
            .then(|| {
                let j = self.jacobian();
                jacobian_eigenvalues(&j).map(|mut e| {
                    crate::linalg::free::snap_zero_eigenvalues(&j, &mut e);
                    e
                })
            })
            .transpose()?;
        Ok(Decomposition::Coupled {
            estimate,
            jacobian,
            reason,
        })
    }

    fn exact_solution(&self) -> Result<Option<Exact>> {
        match &self.decomposition {
            Decomposition::Full { omega2, d, phi } => {
                // q0 = Phi^T M x0, q0' = Phi^T M v0.
                let (mut mx, mut mv) = (vec![0.0; self.n], vec![0.0; self.n]);
                self.mass.mul_acc(&self.x0, &mut mx);
                self.mass.mul_acc(&self.v0, &mut mv);
                let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| p * q).sum::<f64>();
                let oscillators = phi
                    .iter()
                    .zip(omega2.iter().zip(d))
                    .map(|(p, (w2, di))| {
                        Oscillator::new(
                            OscillatorKind::Oscillator,
                            w2.max(0.0),
                            *di,
                            dot(p, &mx),
                            dot(p, &mv),
                        )
                    })
                    .collect();
                Ok(Some(Exact::Modal { oscillators }))
            }
            Decomposition::Coupled { .. } if self.n <= DENSE_MODES_MAX => {
                let y0: Vec<f64> = self.x0.iter().chain(&self.v0).copied().collect();
                let e = LinearExact::new(&self.jacobian(), &y0).map_err(|e| {
                    Error::Numerical(format!("the exact solution of the system: {e:?}"))
                })?;
                if e.strategy() == "expm" && 2 * self.n > EXPM_DENSE_MAX {
                    return self.action().map(Some);
                }
                Ok(Some(Exact::Expm(Box::new(e))))
            }
            // A large system (its extreme modes only, or coupled): the action of exp(tJ).
            _ => self.action().map(Some),
        }
    }

    fn action(&self) -> Result<Exact> {
        let a = ExpAction::new(&self.jacobian_csr()).ok_or_else(|| {
            Error::Numerical("the exact solution of the system: a non-finite Jacobian".into())
        })?;
        Ok(Exact::Action(Box::new(a)))
    }

    /// The first-order Jacobian `[[0, I], [-M^{-1} K, -M^{-1} D]]`, sparse (with the pattern
    /// of K and D for a diagonal mass; dense blocks for a dense one).
    pub fn jacobian_csr(&self) -> Csr {
        let n = self.n;
        let mut t: Vec<(usize, usize, f64)> = (0..n).map(|i| (i, n + i, 1.0)).collect();
        if !self.mass.is_diagonal() {
            let j = self.jacobian();
            for c in 0..2 * n {
                for r in n..2 * n {
                    let v = j[(r, c)];
                    if v != 0.0 {
                        t.push((r, c, v));
                    }
                }
            }
            return Csr::from_triplets(2 * n, 2 * n, &t);
        }
        for (block, m) in [(0usize, Some(&self.k)), (n, self.d.as_ref())] {
            let Some(m) = m else { continue };
            let c = m.to_csr();
            for r in 0..n {
                let mr = self.mass.get(r, r);
                for p in c.indptr[r]..c.indptr[r + 1] {
                    t.push((n + r, block + c.indices[p], -c.values[p] / mr));
                }
            }
        }
        Csr::from_triplets(2 * n, 2 * n, &t)
    }

    /// Whether the implicit stages are factored in sparse storage (K or D sparse).
    pub fn sparse_stages(&self) -> bool {
        self.k.is_sparse() || self.d.as_ref().is_some_and(|d| d.is_sparse())
    }

    /// The sparse factor of a one-stage matrix `M + c_v D + c_x K` (the pattern of M, K and D
    /// together, in the ordering the factorization uses), found once; `None` for dense stages
    /// or when the symbolic analysis is refused. The work budget charges implicit steps by it.
    pub fn stage_factor_size(&self) -> Option<FactorSize> {
        if !self.sparse_stages() {
            return None;
        }
        *self.stage_fill.get_or_init(|| {
            let mut a = self
                .k
                .to_csr()
                .add_scaled(1.0, &self.mass.to_matrix().to_csr(), 1.0);
            if let Some(d) = &self.d {
                a = a.add_scaled(1.0, &d.to_csr(), 1.0);
            }
            cholesky_size(&a)
        })
    }

    /// Whether the exact solution can be evaluated.
    pub fn has_exact(&self) -> bool {
        self.exact.is_some()
    }

    /// The modes as the analyses see them, with the rates of the stiffest and softest.
    pub fn modes(&self) -> Vec<Mode> {
        let label = |i: usize, w2: f64, d: f64| {
            format!(
                "mode {} of {} (omega = {}, d = {})",
                i + 1,
                self.n,
                crate::num::fixed(w2.max(0.0).sqrt(), 6),
                crate::num::fixed(d, 6)
            )
        };
        match &self.decomposition {
            Decomposition::Full { omega2, d, .. } => omega2
                .iter()
                .zip(d)
                .enumerate()
                .map(|(i, (w2, d))| Mode {
                    label: label(i, *w2, *d),
                    kind: ModeKind::Second {
                        k: w2.max(0.0),
                        d: *d,
                    },
                })
                .collect(),
            Decomposition::Extreme { modes } => modes
                .iter()
                .map(|&(i, w2, d)| Mode {
                    label: label(i, w2, d),
                    kind: ModeKind::Second { k: w2.max(0.0), d },
                })
                .collect(),
            Decomposition::Coupled { estimate, .. } => estimate
                .iter()
                .enumerate()
                .map(|(i, &(w2, d))| Mode {
                    label: format!("{} (estimate)", label(i, w2, d)),
                    kind: ModeKind::Second { k: w2.max(0.0), d },
                })
                .collect(),
        }
    }
}

/// The eigenvalues of a dense matrix by a capped real Schur iteration (non-finite input and a
/// non-converging iteration are errors, never a hang).
pub fn jacobian_eigenvalues(j: &DMatrix<f64>) -> Result<Vec<Complex<f64>>> {
    if j.iter().any(|v| !v.is_finite()) {
        return Err(Error::Numerical(
            "the Jacobian has non-finite entries".into(),
        ));
    }
    let n = j.nrows();
    // Balanced first (as LAPACK's xGEEV does): the same eigenvalues, found to the size of the
    // rates rather than of the largest coupling.
    let (j, _) = crate::linalg::expm::balance(j);
    let scale = j.amax().max(f64::MIN_POSITIVE);
    let a = &j / scale;
    nalgebra::Schur::try_new(a, f64::EPSILON, 100 * n + 1000)
        .map(|s| s.complex_eigenvalues().iter().map(|z| z * scale).collect())
        .ok_or_else(|| {
            Error::Numerical(format!(
                "the eigenvalue iteration did not converge on the {n} x {n} Jacobian"
            ))
        })
}

/// The Newton factor of a system's implicit stages: dense, or a sparse factorization (which
/// exists in `f64` only).
pub enum SystemFactor<T: Real> {
    Dense(DenseFactor<T>, usize),
    Sparse(Option<Box<SparseFactor>>),
}

impl<T: Real> StageFactor<T> for SystemFactor<T> {
    fn solve(&mut self, b: &mut [T]) -> bool {
        match self {
            SystemFactor::Dense(f, _) => StageFactor::solve(f, b),
            SystemFactor::Sparse(Some(f)) => match T::as_f64_slice_mut(b) {
                Some(b) => {
                    f.solve_in_place(b);
                    b.iter().all(|v| v.is_finite())
                }
                None => false,
            },
            SystemFactor::Sparse(None) => false,
        }
    }
}

fn is_f64<T: Real>() -> bool {
    T::EPS == <f64 as Real>::EPS
}

/// `K x + D v` into `out` (overwriting): minus the force.
#[inline]
fn minus_force<T: Real>(k: &Matrix, d: Option<&Matrix>, x: &[T], v: &[T], out: &mut [T]) {
    out.fill(T::zero());
    k.mul_acc(x, 1.0, out);
    if let Some(d) = d {
        d.mul_acc(v, 1.0, out);
    }
}

impl Equation for SecondOrder {
    type Dim = Dynamic;
    type Factor<T: Real> = SystemFactor<T>;

    fn dim(&self) -> Dynamic {
        Dynamic(2 * self.n)
    }
    fn nx(&self) -> usize {
        self.n
    }
    fn is_linear(&self) -> bool {
        true
    }
    #[inline]
    fn accel<T: Real>(&self, _t: f64, x: &[T], v: &[T], out: &mut [T]) {
        // The force -(K x + D v), row by row in one pass (the operations of minus_force and
        // a negation, in their order).
        Matrix::rows_into(&self.k, x, self.d.as_ref().map(|d| (d, v)), true, out);
        self.mass.solve(out);
    }
    #[inline]
    fn residual<T: Real>(&self, _t: f64, x: &[T], v: &[T], w: &[T], r: &mut [T]) {
        // r = M w - F = M w + K x + D v (cs533d slide 19: the symmetric form).
        minus_force(&self.k, self.d.as_ref(), x, v, r);
        self.mass.mul_acc(w, r);
    }
    fn explicit_stage_solve<T: Real>(&self, r: &mut [T]) -> bool {
        self.mass.solve(r);
        true
    }
    fn new_factor<T: Real>(&self, stages: usize) -> SystemFactor<T> {
        let sparse = self.k.is_sparse() || self.d.as_ref().is_some_and(|d| d.is_sparse());
        if sparse && is_f64::<T>() {
            SystemFactor::Sparse(None)
        } else {
            SystemFactor::Dense(DenseFactor::new(stages * self.n), stages)
        }
    }
    fn factor<T: Real>(
        &self,
        f: &mut SystemFactor<T>,
        hcx: &[T],
        hcv: &[T],
        _at: Option<(&[T], &[T])>,
    ) -> Result<(), StepError> {
        let n = self.n;
        let s = (hcv.len() as f64).sqrt().round() as usize;
        // Blocks (i, j): delta_ij M + hcv_ij D + hcx_ij K (the slide-19 matrix
        // M - h dF/dv - h^2 dF/dx with F = -K x - D v).
        match f {
            SystemFactor::Dense(f, _) => {
                let m = s * n;
                let mut a = vec![T::zero(); m * m];
                for bi in 0..s {
                    for bj in 0..s {
                        let (cx, cv) = (hcx[bi * s + bj], hcv[bi * s + bj]);
                        for r in 0..n {
                            for c in 0..n {
                                let mut v = cx * T::from_f64(self.k.get(r, c));
                                if let Some(d) = &self.d {
                                    v += cv * T::from_f64(d.get(r, c));
                                }
                                if bi == bj {
                                    v += T::from_f64(self.mass.get(r, c));
                                }
                                a[(bi * n + r) * m + bj * n + c] = v;
                            }
                        }
                    }
                }
                f.factor_from(&a).map_err(|_| StepError::Singular)
            }
            SystemFactor::Sparse(slot) => {
                let (kc, mc) = (self.k.to_csr(), self.mass.to_matrix().to_csr());
                let dc = self.d.as_ref().map(|d| d.to_csr());
                let mut t = Vec::new();
                for bi in 0..s {
                    for bj in 0..s {
                        let (cx, cv) = (hcx[bi * s + bj].to_f64(), hcv[bi * s + bj].to_f64());
                        let mut push = |m: &Csr, c: f64| {
                            if c == 0.0 {
                                return;
                            }
                            for r in 0..n {
                                for p in m.indptr[r]..m.indptr[r + 1] {
                                    t.push((bi * n + r, bj * n + m.indices[p], c * m.values[p]));
                                }
                            }
                        };
                        push(&kc, cx);
                        if let Some(d) = &dc {
                            push(d, cv);
                        }
                        if bi == bj {
                            push(&mc, 1.0);
                        }
                    }
                }
                let a = Csr::from_triplets(s * n, s * n, &t);
                *slot = Some(Box::new(
                    SparseFactor::new(&a).map_err(|_| StepError::Singular)?,
                ));
                Ok(())
            }
        }
    }
    fn initial(&self, x: &mut [f64], v: &mut [f64]) {
        x.copy_from_slice(&self.x0);
        v.copy_from_slice(&self.v0);
    }
    fn exact(&self, t: f64, x: &mut [f64], v: &mut [f64]) {
        if t == 0.0 {
            return self.initial(x, v);
        }
        match &self.exact {
            Some(Exact::Modal { oscillators }) => {
                let Decomposition::Full { phi, .. } = &self.decomposition else {
                    unreachable!("modal exact solutions come with every mode")
                };
                x.fill(0.0);
                v.fill(0.0);
                for (p, o) in phi.iter().zip(oscillators) {
                    let (mut q, mut qd) = ([0.0], [0.0]);
                    o.exact(t, &mut q, &mut qd);
                    for i in 0..self.n {
                        x[i] += p[i] * q[0];
                        v[i] += p[i] * qd[0];
                    }
                }
            }
            Some(Exact::Expm(e)) => {
                let mut y = vec![0.0; 2 * self.n];
                e.eval(t, &mut y);
                x.copy_from_slice(&y[..self.n]);
                v.copy_from_slice(&y[self.n..]);
            }
            Some(Exact::Action(_)) => {
                x.copy_from_slice(&self.x0);
                v.copy_from_slice(&self.v0);
                self.exact_advance(t, t, x, v);
            }
            None => {
                x.fill(f64::NAN);
                v.fill(f64::NAN);
            }
        }
    }
    fn exact_advance(&self, t: f64, interval: f64, x: &mut [f64], v: &mut [f64]) {
        let Some(Exact::Action(a)) = &self.exact else {
            return self.exact(t, x, v);
        };
        let mut y: Vec<f64> = x.iter().chain(v.iter()).copied().collect();
        a.apply(interval, &mut y);
        x.copy_from_slice(&y[..self.n]);
        v.copy_from_slice(&y[self.n..]);
    }
    fn exact_work(&self, interval: f64) -> f64 {
        let n = self.n as f64;
        match &self.exact {
            Some(Exact::Modal { oscillators }) => {
                let m = oscillators.len() as f64;
                2.0 * m * n + super::CLOSED_FORM_WORK * m
            }
            Some(Exact::Expm(e)) => e.flops_per_eval() / 2.0,
            Some(Exact::Action(a)) => a.products(interval) * (a.nnz() as f64 + 8.0 * n),
            None => 0.0,
        }
    }
    fn exact_incremental(&self) -> bool {
        matches!(self.exact, Some(Exact::Action(_)))
    }
    fn amplitude(&self, x: &[f64], v: &[f64]) -> f64 {
        if !self.energy {
            return x.iter().chain(v).fold(0.0, |n: f64, c| n.hypot(*c));
        }
        // The energy norm sqrt(x^T K x + v^T M v).
        // Computed on the state divided by its largest entry, so that neither overflows.
        let s = x.iter().chain(v).fold(0.0f64, |m, c| m.max(c.abs()));
        if s == 0.0 || !s.is_finite() {
            return s;
        }
        let (xs, vs): (Vec<f64>, Vec<f64>) = (
            x.iter().map(|c| c / s).collect(),
            v.iter().map(|c| c / s).collect(),
        );
        let (mut kx, mut mv) = (vec![0.0; self.n], vec![0.0; self.n]);
        self.k.mul_acc(&xs, 1.0, &mut kx);
        self.mass.mul_acc(&vs, &mut mv);
        let e: f64 = xs.iter().zip(&kx).map(|(a, b)| a * b).sum::<f64>()
            + vs.iter().zip(&mv).map(|(a, b)| a * b).sum::<f64>();
        s * e.max(0.0).sqrt()
    }
    fn monitor(&self) -> Option<Monitor> {
        None
    }
    fn monitor_scale(&self, _h: f64, _x: &[f64], _v: &[f64]) -> f64 {
        0.0
    }
    fn bounded(&self) -> bool {
        true
    }
    fn damped(&self) -> bool {
        self.d.is_some()
    }
    fn has_exact(&self) -> bool {
        self.exact.is_some()
    }
    fn spectral(&self) -> Spectral {
        match &self.decomposition {
            Decomposition::Coupled {
                jacobian, reason, ..
            } => Spectral::Coupled {
                estimate: self.modes(),
                jacobian: jacobian.as_ref().map(|l| first_order_modes(l)),
                reason: reason.clone(),
            },
            _ => Spectral::Modes(self.modes()),
        }
    }
    fn summary(&self) -> EquationSummary {
        let mut modes = self.modes();
        if modes.is_empty()
            && let Decomposition::Coupled {
                jacobian: Some(j), ..
            } = &self.decomposition
        {
            modes = first_order_modes(j);
        }
        let rates: Vec<f64> = modes.iter().filter_map(|m| m.kind.rate()).collect();
        let stiffest = rates.iter().copied().fold(0.0, f64::max);
        // The header's omegas are the modes' undamped frequencies: a free mode's rate is its
        // damping (a coupled free-free chain's rigid mode has `d = phi^T D phi`), not an omega.
        let omega = |k: &ModeKind| match *k {
            ModeKind::Second { k, .. } => (k > 0.0).then(|| k.sqrt()),
            ModeKind::First { .. } => k.rate(),
        };
        let omegas: Vec<f64> = modes.iter().filter_map(|m| omega(&m.kind)).collect();
        let free = modes
            .iter()
            .filter(|m| matches!(m.kind, ModeKind::Second { k, .. } if k == 0.0))
            .count();
        let slowest = modes
            .iter()
            .filter_map(|m| m.kind.oscillation().map(|o| o.0))
            .fold(f64::INFINITY, f64::min);
        let damping = match &self.damping {
            DampingSpec::None => "no damping".to_string(),
            DampingSpec::Matrix => format!(
                "D {}",
                if self.d.as_ref().is_some_and(|d| d.is_sparse()) {
                    "sparse"
                } else {
                    "dense"
                }
            ),
            DampingSpec::Rayleigh { alpha, beta } => {
                format!(
                    "Rayleigh damping alpha = {}, beta = {}",
                    Num(*alpha),
                    Num(*beta)
                )
            }
        };
        let coupling = match &self.decomposition {
            Decomposition::Full { .. } => "every mode",
            Decomposition::Extreme { .. } => "extreme modes",
            Decomposition::Coupled { .. } => "coupled (non-proportional damping)",
        };
        EquationSummary {
            name: self.name,
            description: format!(
                "{} M a = -K x - D v, n = {}, M {}, K {} ({} entries), {damping}; {coupling}; {}",
                self.name,
                self.n,
                self.mass.describe(),
                if self.k.is_sparse() {
                    "sparse"
                } else {
                    "dense"
                },
                self.k.nnz(),
                omega_range(&omegas, free),
            ),
            parameters: params(&[
                ("n", json!(self.n)),
                ("mass", json!(self.mass.describe())),
                ("stiffness_nnz", json!(self.k.nnz())),
                ("damping", json!(damping)),
            ]),
            dof: self.n,
            first_order: false,
            rate: (stiffest > 0.0).then_some(stiffest),
            period: slowest
                .is_finite()
                .then(|| 2.0 * std::f64::consts::PI / slowest),
        }
    }
}

/// The header's range of the modes' undamped frequencies, `omega from A to B`, with the free
/// (rigid-body) modes counted, or what there is when no mode has a frequency.
fn omega_range(omegas: &[f64], free: usize) -> String {
    use crate::num::field::human;
    let stiffest = omegas.iter().copied().fold(0.0, f64::max);
    let softest = omegas.iter().copied().fold(f64::INFINITY, f64::min);
    let free_text = match free {
        0 => String::new(),
        1 => " and 1 free mode".to_string(),
        n => format!(" and {n} free modes"),
    };
    if !(softest.is_finite() && stiffest > 0.0) {
        "omega = 0 for every mode (all free)".to_string()
    } else {
        format!(
            "omega from {} to {}{free_text}",
            human(softest),
            human(stiffest)
        )
    }
}
