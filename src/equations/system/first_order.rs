//! The first-order system `y' = J y` ([`FirstOrder`]): its modes from the eigenvalues of `J`
//! (one per conjugate pair, with a defective cluster found), and its stepping and analysis as
//! an [`Equation`].

use nalgebra::{Complex, DMatrix};
use serde_json::json;

use super::{
    DENSE_MODES_MAX, EXPM_DENSE_MAX, FirstExact, FirstOrder, RATES, default_state, invalid,
    jacobian_eigenvalues, state,
};
use crate::dim::Dynamic;
use crate::equations::matrix::Matrix;
use crate::equations::{
    Equation, EquationSummary, Mode, ModeKind, Monitor, RATE_RANGE, Spectral, params,
};
use crate::error::StepError;
use crate::error::{Error, Result};
use crate::linalg::DenseFactor;
use crate::linalg::expm::{ExpAction, LinearExact};
use crate::real::Real;

/// First-order modes from eigenvalues, one per conjugate pair (the one with `Im >= 0`).
pub fn first_order_modes(eig: &[Complex<f64>]) -> Vec<Mode> {
    eig.iter()
        .filter(|z| z.im >= 0.0)
        .enumerate()
        .map(|(i, z)| Mode {
            label: format!(
                "eigenvalue {} (lambda = {}{}i)",
                i + 1,
                crate::num::fixed(z.re, 6),
                crate::num::fixed_signed(z.im, 6)
            ),
            kind: ModeKind::First { re: z.re, im: z.im },
        })
        .collect()
}

impl FirstOrder {
    /// Build and analyse `-e linear --jacobian J` when J is not of the second-order block form.
    pub fn new(j: Matrix, y0: Option<Vec<f64>>) -> Result<Self> {
        let n = j.n();
        let y0 = state("--x0", y0, n, || default_state(n))?;
        if n > DENSE_MODES_MAX {
            return Err(invalid(
                "--jacobian",
                format!("a {n} x {n} matrix"),
                format!(
                    "at most {DENSE_MODES_MAX} x {DENSE_MODES_MAX} for a first-order system (its analysis needs every eigenvalue)"
                ),
            ));
        }
        let dense = j.to_nalgebra();
        let eigenvalues = jacobian_eigenvalues(&dense)?;
        if let Some(z) = eigenvalues
            .iter()
            .find(|z| z.norm().is_nan() || z.norm() > RATE_RANGE)
        {
            return Err(invalid(
                "--jacobian",
                if z.norm().is_finite() {
                    format!("a matrix with the eigenvalue {}", crate::num::complex(*z))
                } else {
                    "a matrix with an eigenvalue beyond the largest double (1.8e308)".into()
                },
                format!("eigenvalues |lambda| <= {RATE_RANGE:e} ({RATES})"),
            ));
        }
        let defective = defective_cluster(&dense, &eigenvalues);
        let exact = LinearExact::new(&dense, &y0)
            .map_err(|e| Error::Numerical(format!("the exact solution of y' = J y: {e:?}")))?;
        let exact = if exact.strategy() == "expm" && n > EXPM_DENSE_MAX {
            FirstExact::Action(ExpAction::new(&j.to_csr()).ok_or_else(|| {
                Error::Numerical("the exact solution of y' = J y: a non-finite Jacobian".into())
            })?)
        } else {
            FirstExact::Dense(exact)
        };
        Ok(FirstOrder {
            n,
            j,
            y0,
            eigenvalues,
            defective,
            exact,
        })
    }
}

/// A cluster of eigenvalues (within sqrt(eps) of each other) whose eigenspace is smaller than
/// the cluster: the centre of the first such cluster.
pub fn defective_cluster(a: &DMatrix<f64>, eig: &[Complex<f64>]) -> Option<Complex<f64>> {
    // On the balanced matrix (a similarity, so the same eigenvalues and Jordan structure), whose
    // size is that of the rates rather than of a coupling: on `[[-2, 1e300], [0, -1]]` the
    // tolerance from the entries of 1e300 made the eigenvalues -2 and -1 one cluster.
    let (a, _) = crate::linalg::expm::balance(a);
    let a = &a;
    let n = a.nrows();
    let scale = a.amax().max(1.0);
    let tol = 1e-6 * scale;
    let mut used = vec![false; eig.len()];
    for i in 0..eig.len() {
        if used[i] {
            continue;
        }
        let members: Vec<usize> = (i..eig.len())
            .filter(|&j| !used[j] && (eig[j] - eig[i]).norm() <= tol)
            .collect();
        for &j in &members {
            used[j] = true;
        }
        if members.len() < 2 {
            continue;
        }
        let mu = members.iter().map(|&j| eig[j]).sum::<Complex<f64>>() / members.len() as f64;
        let spread = members
            .iter()
            .map(|&j| (eig[j] - mu).norm())
            .fold(0.0, f64::max);
        let shifted = DMatrix::from_fn(n, n, |r, c| {
            Complex::new(a[(r, c)], 0.0) - if r == c { mu } else { Complex::new(0.0, 0.0) }
        });
        let Some(sv) = crate::linalg::singular_values(&shifted) else {
            continue;
        };
        let small = sv
            .iter()
            .filter(|&&s| s <= (100.0 * spread).max(1e-10 * scale))
            .count();
        if small < members.len() {
            return Some(mu);
        }
    }
    None
}

impl Equation for FirstOrder {
    type Dim = Dynamic;
    type Factor<T: Real> = DenseFactor<T>;

    fn dim(&self) -> Dynamic {
        Dynamic(self.n)
    }
    fn nx(&self) -> usize {
        0
    }
    fn is_linear(&self) -> bool {
        true
    }
    #[inline]
    fn accel<T: Real>(&self, _t: f64, _x: &[T], y: &[T], out: &mut [T]) {
        Matrix::rows_into(&self.j, y, None, false, out);
    }
    fn new_factor<T: Real>(&self, stages: usize) -> DenseFactor<T> {
        DenseFactor::new(stages * self.n)
    }
    fn factor<T: Real>(
        &self,
        f: &mut DenseFactor<T>,
        _hcx: &[T],
        hcv: &[T],
        _at: Option<(&[T], &[T])>,
    ) -> Result<(), StepError> {
        let n = self.n;
        let s = (hcv.len() as f64).sqrt().round() as usize;
        let jt: Vec<T> = self.j.to_dense().iter().map(|v| T::from_f64(*v)).collect();
        let mut m = vec![T::zero(); (s * n) * (s * n)];
        crate::linalg::stage_matrix(s, n, None, &[], &jt, false, &[], hcv, &mut m);
        f.factor_from(&m).map_err(|_| StepError::Singular)
    }
    fn initial(&self, _x: &mut [f64], y: &mut [f64]) {
        y.copy_from_slice(&self.y0);
    }
    fn exact(&self, t: f64, _x: &mut [f64], y: &mut [f64]) {
        y.copy_from_slice(&self.y0);
        match &self.exact {
            _ if t == 0.0 => {}
            FirstExact::Dense(e) => e.eval(t, y),
            FirstExact::Action(a) => a.apply(t, y),
        }
    }
    fn exact_advance(&self, t: f64, interval: f64, x: &mut [f64], y: &mut [f64]) {
        match &self.exact {
            FirstExact::Action(a) => a.apply(interval, y),
            FirstExact::Dense(_) => self.exact(t, x, y),
        }
    }
    fn exact_work(&self, interval: f64) -> f64 {
        match &self.exact {
            FirstExact::Dense(e) => e.flops_per_eval() / 2.0,
            FirstExact::Action(a) => a.products(interval) * (a.nnz() as f64 + 8.0 * self.n as f64),
        }
    }
    fn exact_incremental(&self) -> bool {
        matches!(self.exact, FirstExact::Action(_))
    }
    fn amplitude(&self, _x: &[f64], y: &[f64]) -> f64 {
        y.iter().fold(0.0, |n: f64, c| n.hypot(*c))
    }
    fn monitor(&self) -> Option<Monitor> {
        None
    }
    fn monitor_scale(&self, _h: f64, _x: &[f64], _y: &[f64]) -> f64 {
        0.0
    }
    fn bounded(&self) -> bool {
        self.eigenvalues.iter().all(|z| z.re < 0.0)
            || (self.eigenvalues.iter().all(|z| z.re <= 0.0) && self.defective.is_none())
    }
    fn damped(&self) -> bool {
        false
    }
    fn spectral(&self) -> Spectral {
        let modes = first_order_modes(&self.eigenvalues);
        match self.defective {
            Some(mu) => Spectral::Coupled {
                estimate: modes.clone(),
                jacobian: Some(modes),
                reason: format!(
                    "J is defective (a Jordan block at lambda = {}{}i): the eigenvalues decide the radius, and the full map decides whether a unit eigenvalue is defective",
                    crate::num::fixed(mu.re, 6),
                    crate::num::fixed_signed(mu.im, 6)
                ),
            },
            None => Spectral::Modes(modes),
        }
    }
    fn summary(&self) -> EquationSummary {
        let rates: Vec<f64> = self
            .eigenvalues
            .iter()
            .map(|z| z.norm())
            .filter(|r| *r > 0.0)
            .collect();
        let stiffest = rates.iter().copied().fold(0.0, f64::max);
        let slowest = self
            .eigenvalues
            .iter()
            .filter(|z| z.im > 0.0)
            .map(|z| z.im)
            .fold(f64::INFINITY, f64::min);
        EquationSummary {
            name: "linear",
            description: format!(
                "linear y' = J y, n = {}, J {}; |lambda| up to {}{}",
                self.n,
                if self.j.is_sparse() {
                    "sparse"
                } else {
                    "dense"
                },
                crate::num::field::human(stiffest),
                if self.defective.is_some() {
                    ", defective"
                } else {
                    ""
                }
            ),
            parameters: params(&[("n", json!(self.n))]),
            dof: self.n,
            first_order: true,
            rate: (stiffest > 0.0).then_some(stiffest),
            period: slowest
                .is_finite()
                .then(|| 2.0 * std::f64::consts::PI / slowest),
        }
    }
}
