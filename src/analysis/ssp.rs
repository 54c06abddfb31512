//! Kraaijevanger's radius of absolute monotonicity: the SSP coefficient of a Runge-Kutta
//! method, computed from its tableau.
//!
//! With `K = [[A, 0], [b^T, 0]]` ((s+1) x (s+1)) a method is absolutely monotonic at r >= 0
//! when `I + r K` is invertible, `K (I + r K)^{-1} >= 0` and `r K (I + r K)^{-1} e <= e`
//! componentwise (Kraaijevanger 1991; Gottlieb, Ketcheson and Shu, *Strong Stability
//! Preserving Runge-Kutta and Multistep Time Discretizations*, 2011, ch. 3). The set of such r
//! is an interval [0, C]; C is found by bisection. A method with coefficient C keeps every
//! monotonicity (or contractivity) property that Forward Euler has at step h0, for any
//! nonlinear problem, at steps up to C h0: the notes' "TVD-RK3 is fine whenever Forward Euler
//! is" is C = 1 for TVD-RK3.

use nalgebra::DMatrix;

use crate::methods::Tableau;

/// Rounding allowed in the componentwise conditions.
const TOL: f64 = 1e-13;
/// Coefficients beyond this are reported as infinite (unconditionally SSP).
pub const SSP_MAX: f64 = 1e6;

fn feasible(k: &DMatrix<f64>, r: f64) -> bool {
    let n = k.nrows();
    let m = DMatrix::identity(n, n) + k * r;
    let Some(inv) = m.try_inverse() else {
        return false;
    };
    let p = k * inv;
    if p.iter().any(|&x| x < -TOL || !x.is_finite()) {
        return false;
    }
    (0..n).all(|i| r * p.row(i).sum() <= 1.0 + TOL)
}

/// The SSP coefficient C (infinite when absolutely monotonic up to [`SSP_MAX`]).
pub fn ssp_coefficient(t: &Tableau) -> f64 {
    let s = t.stages();
    let k = DMatrix::from_fn(s + 1, s + 1, |i, j| {
        if j == s {
            0.0
        } else if i < s {
            t.a(i, j)
        } else {
            t.b[j]
        }
    });
    if !feasible(&k, 0.0) || !feasible(&k, 1e-12) {
        return 0.0;
    }
    if feasible(&k, SSP_MAX) {
        return f64::INFINITY;
    }
    let (mut lo, mut hi) = (1e-12, SSP_MAX);
    while hi - lo > 1e-12 * hi {
        let mid = 0.5 * (lo + hi);
        if feasible(&k, mid) {
            lo = mid
        } else {
            hi = mid
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Known coefficients (Gottlieb, Ketcheson and Shu 2011, tables 2.1 and 3.1).
    #[test]
    fn known_ssp_coefficients() {
        let near = |t: Tableau, c: f64| {
            let got = ssp_coefficient(&t);
            assert!((got - c).abs() <= 1e-9 * c.max(1.0), "{t:?}: {got} vs {c}");
        };
        near(Tableau::forward_euler(), 1.0);
        near(Tableau::heun(), 1.0);
        near(Tableau::ssprk3(), 1.0);
        near(Tableau::rk4(), 0.0);
        near(Tableau::rk3(), 0.0);
        near(Tableau::midpoint(), 0.0);
        near(Tableau::trapezoidal(), 2.0);
        near(Tableau::implicit_midpoint(), 2.0);
        assert_eq!(ssp_coefficient(&Tableau::backward_euler()), f64::INFINITY);
    }
}
