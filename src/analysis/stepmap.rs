//! The one-step map of a method on a linear equation, found by probing the method's own
//! stepper, and its spectrum.
//!
//! For an affine autonomous force every method here advances the internal state by an affine
//! map `z1 = S(h) z0 + s(h)`. Stepping the zero state gives `s`, stepping each basis vector
//! `e_i` gives `S e_i + s`. Nothing in this module knows a method's formula, so custom
//! tableaux are analysed like the built-in methods.

use nalgebra::{Complex, DMatrix, DVector};

use crate::equations::Equation;
use crate::error::{Error, Result};
use crate::methods::{Counts, StepError, Stepper};

/// Spectral radius allowed above 1 before a map counts as growing: a few hundred rounding
/// errors of the probed entries, far below any growth a run could see.
pub const RHO_TOL: f64 = 1e-12;
/// The largest tolerance on the radius, reached at scaled steps near 3e4: an explicit
/// method there has a radius far above 1, an implicit one that is really unstable at
/// infinity by less than this is called stable.
pub const MAX_TOL: f64 = 1e-3;
/// Eigenvalues closer than this are one cluster when deciding whether a unit-modulus
/// eigenvalue is defective (a defective double eigenvalue splits by about sqrt(eps)).
pub const CLUSTER_TOL: f64 = 1e-6;

/// The affine one-step map of the internal state.
#[derive(Clone, Debug)]
pub struct StepMap {
    pub matrix: DMatrix<f64>,
    pub offset: DVector<f64>,
    /// How much rounding the probed entries may carry, in units of [`RHO_TOL`]:
    /// `(1 + s)^2` with `s = h sqrt|da/dx| + h |da/dv|` the scaled step. A step combines
    /// terms up to `h^2 |da/dx|` times the state that cancel to O(1) (the trapezoidal rule's
    /// `a0 + a1` at large steps loses about eps s^2); a stability verdict must not read that
    /// noise as growth.
    pub rounding: f64,
}

/// Probe the stepper at step `h`. Fails if the stepper cannot take the step (a singular
/// Newton matrix).
pub fn probe<E: Equation, S: Stepper>(
    eq: &E,
    stepper: &mut S,
    h: f64,
) -> Result<StepMap, StepError> {
    let n = stepper.state_len();
    let mut counts = Counts::default();
    stepper.prepare(eq, h, &mut counts)?;
    let mut z = vec![0.0; n];
    stepper.step(eq, 0.0, &mut z, &mut counts)?;
    let offset = DVector::from_column_slice(&z);
    let mut matrix = DMatrix::zeros(n, n);
    for i in 0..n {
        z.fill(0.0);
        z[i] = 1.0;
        stepper.step(eq, 0.0, &mut z, &mut counts)?;
        for (r, zr) in z.iter().enumerate() {
            matrix[(r, i)] = zr - offset[r];
        }
    }
    let (nx, nv) = (eq.dim_x(), eq.dim_v());
    let (mut jx, mut jv) = (DMatrix::zeros(nv, nx), DMatrix::zeros(nv, nv));
    eq.jacobian(0.0, &vec![0.0; nx], &vec![0.0; nv], &mut jx, &mut jv);
    let jx_max = if nx > 0 { jx.amax() } else { 0.0 };
    let scaled = h * jx_max.sqrt() + h * jv.amax();
    Ok(StepMap {
        matrix,
        offset,
        rounding: (1.0 + scaled).powi(2),
    })
}

/// Eigenvalues of a one-step map and what they say about stability.
#[derive(Clone, Debug)]
pub struct Spectrum {
    pub eigenvalues: Vec<Complex<f64>>,
    /// max |mu|; infinite when the map itself is not finite.
    pub radius: f64,
    /// Some eigenvalue of modulus 1 belongs to a Jordan block (linear growth).
    pub defective_unit: bool,
    /// How far above 1 the radius may be and still count as 1: [`RHO_TOL`] times the
    /// probe's rounding factor, at most [`MAX_TOL`].
    pub tol: f64,
}

impl Spectrum {
    /// Stable: no eigenvalue outside the unit circle and none on it that is defective.
    pub fn is_stable(&self) -> bool {
        self.radius <= 1.0 + self.tol && !self.defective_unit
    }

    fn unbounded() -> Self {
        Spectrum {
            eigenvalues: Vec::new(),
            radius: f64::INFINITY,
            defective_unit: false,
            tol: RHO_TOL,
        }
    }
}

/// Eigenvalues by a real Schur decomposition with an iteration cap, after Parlett-Reinsch
/// balancing (so that a stiff map with entries of very different sizes keeps its accuracy).
/// Non-finite input is reported as an unbounded spectrum instead of looping; a decomposition
/// that does not converge is retried after a fixed orthogonal similarity.
pub fn spectrum(map: &StepMap) -> Result<Spectrum> {
    matrix_spectrum_tol(&map.matrix, (RHO_TOL * map.rounding).min(MAX_TOL))
}

/// [`spectrum`] of a bare matrix, with the tolerance [`RHO_TOL`].
pub fn matrix_spectrum(m: &DMatrix<f64>) -> Result<Spectrum> {
    matrix_spectrum_tol(m, RHO_TOL)
}

fn matrix_spectrum_tol(m: &DMatrix<f64>, tol: f64) -> Result<Spectrum> {
    if m.iter().any(|v| !v.is_finite()) {
        return Ok(Spectrum::unbounded());
    }
    let n = m.nrows();
    let mut b = m.clone();
    nalgebra::linalg::balancing::balance_parlett_reinsch(&mut b);
    let eigenvalues = eigenvalues(&b)?;
    let radius = eigenvalues.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let defective_unit = defective_on_unit_circle(&b, &eigenvalues, n, tol);
    Ok(Spectrum {
        eigenvalues,
        radius,
        defective_unit,
        tol,
    })
}

fn eigenvalues(b: &DMatrix<f64>) -> Result<Vec<Complex<f64>>> {
    let n = b.nrows();
    let max_iter = 1000 + 100 * n;
    if let Some(s) = nalgebra::Schur::try_new(b.clone(), f64::EPSILON, max_iter) {
        return Ok(s.complex_eigenvalues().iter().copied().collect());
    }
    // A fixed Householder reflection Q = I - 2 u u^T / |u|^2 breaks the symmetry that stalls
    // the shifted QR iteration on permutation-like matrices; Q^T B Q has the same eigenvalues.
    let u = DVector::from_fn(n, |i, _| 1.0 + i as f64 * 0.618_033_988_749_895);
    let q = DMatrix::identity(n, n) - (&u * u.transpose()) * (2.0 / u.norm_squared());
    let rotated = q.transpose() * b * &q;
    nalgebra::Schur::try_new(rotated, f64::EPSILON, max_iter)
        .map(|s| s.complex_eigenvalues().iter().copied().collect())
        .ok_or_else(|| {
            Error::Numerical(format!(
                "the Schur iteration did not converge on the {n}x{n} one-step map"
            ))
        })
}

/// For each cluster of eigenvalues on the unit circle with multiplicity m > 1, the map is
/// defective there when the null space of `S - mu I` has dimension below m.
fn defective_on_unit_circle(b: &DMatrix<f64>, eig: &[Complex<f64>], n: usize, tol: f64) -> bool {
    let on_circle: Vec<Complex<f64>> = eig
        .iter()
        .copied()
        .filter(|z| (z.norm() - 1.0).abs() <= CLUSTER_TOL)
        .collect();
    let mut used = vec![false; on_circle.len()];
    let scale = b.amax().max(1.0);
    for i in 0..on_circle.len() {
        if used[i] {
            continue;
        }
        let members: Vec<usize> = (i..on_circle.len())
            .filter(|&j| !used[j] && (on_circle[j] - on_circle[i]).norm() <= CLUSTER_TOL)
            .collect();
        for &j in &members {
            used[j] = true;
        }
        if members.len() < 2 {
            continue;
        }
        // The centre of a split multiple eigenvalue is accurate to rounding even where the
        // members are off by sqrt(eps): judge "on the circle" by the centre.
        let mu = members.iter().map(|&j| on_circle[j]).sum::<Complex<f64>>() / members.len() as f64;
        if (mu.norm() - 1.0).abs() > tol {
            continue;
        }
        let shifted = DMatrix::from_fn(n, n, |r, c| {
            Complex::new(b[(r, c)], 0.0) - if r == c { mu } else { Complex::new(0.0, 0.0) }
        });
        let sv = shifted.singular_values();
        let nullity = sv.iter().filter(|&&s| s <= 1e-7 * scale).count();
        if nullity < members.len() {
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jordan_block_on_the_unit_circle_is_defective() {
        let j = DMatrix::from_row_slice(2, 2, &[-1.0, 1.0, 0.0, -1.0]);
        let s = matrix_spectrum(&j).unwrap();
        assert!((s.radius - 1.0).abs() < 1e-7);
        assert!(s.defective_unit && !s.is_stable());
        let d = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -1.0]);
        let s = matrix_spectrum(&d).unwrap();
        assert!(!s.defective_unit && s.is_stable());
    }

    #[test]
    fn permutation_and_non_finite_matrices_do_not_hang() {
        let p = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0]);
        let s = matrix_spectrum(&p).unwrap();
        assert!((s.radius - 1.0).abs() < 1e-12 && s.is_stable(), "{s:?}");
        let bad = DMatrix::from_row_slice(2, 2, &[f64::NAN, 0.0, 0.0, 1.0]);
        assert!(!matrix_spectrum(&bad).unwrap().is_stable());
    }

    #[test]
    fn stiff_rotation_keeps_unit_modulus() {
        // A rotation in unscaled coordinates (x, v) with sqrt(K) = 1e4.
        let (w, th) = (1e4, 0.3f64);
        let m = DMatrix::from_row_slice(2, 2, &[th.cos(), th.sin() / w, -w * th.sin(), th.cos()]);
        let s = matrix_spectrum(&m).unwrap();
        assert!((s.radius - 1.0).abs() < 1e-14, "{}", s.radius - 1.0);
    }
}
