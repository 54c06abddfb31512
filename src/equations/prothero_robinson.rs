//! The Prothero-Robinson equation `y' = lambda (y - phi(t)) + phi'(t)`, `phi(t) = sin t`
//! (Prothero & Robinson 1974; Hairer & Wanner II, section IV.15): a stiff time-dependent
//! test whose solution `phi(t) + (x0 - phi(0)) e^(lambda t)` follows `phi` once the transient
//! has decayed. On it a Runge-Kutta method's error is that of its stages (stage order), not of
//! its classical order, when `|lambda| h` is large: order reduction.
//!
//! Its time scale is `phi`'s (rate 1: default T = 10 and the default steps do not shrink with
//! `lambda`); stability and damping are those of the homogeneous `y' = lambda y`.

use crate::num::Num;
use serde_json::json;

use super::catalogue::{Check, X0};
use super::scalar::{LAMBDA, read_lambda};
use super::{
    AnyEquation, Complex, Default, Description, Equation, EquationSummary, Mode, ModeKind, Monitor,
    Param, RegionPlane, Spectral, Values, params,
};
use crate::dim::Fixed;
use crate::error::{Result, StepError};
use crate::linalg::{SmallFactor, stage_matrix};
use crate::real::Real;

static PARAMS: [Param; 2] = [
    Param {
        flag: &LAMBDA,
        default: Default::Number(-1e4),
        meaning: "stiffness lambda (real or complex)",
        check: Check::Finite,
    },
    Param {
        flag: &X0,
        default: Default::Number(0.0),
        meaning: "initial value",
        check: Check::Finite,
    },
];

/// `-e prothero-robinson`.
pub static PROTHERO_ROBINSON: Description = Description {
    name: "prothero-robinson",
    aliases: &[],
    formula: "x' = lambda (x - sin t) + cos t (first order, stiff, time-dependent; limits are those of x' = lambda x)",
    order: 1,
    params: &PARAMS,
    rate: "1 (the time scale of sin t, whatever lambda)",
    scaled_label: "dt·|λ|",
    plane: Some(RegionPlane::Complex),
    one_dof: true,
    build,
};

fn build(v: &Values) -> Result<AnyEquation> {
    let [lambda, x0] = &PARAMS;
    let x0 = v.real(x0)?;
    let lambda = read_lambda(v, lambda)?;
    Ok(AnyEquation::ProtheroRobinson(ProtheroRobinson {
        lambda,
        x0,
    }))
}

/// `y' = lambda (y - sin t) + cos t`, carried as the real pair `(Re y, Im y)` (the imaginary
/// part stays 0 for a real `lambda`), so that a complex `lambda` runs in real arithmetic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProtheroRobinson {
    pub lambda: Complex<f64>,
    pub x0: f64,
}

impl Equation for ProtheroRobinson {
    type Dim = Fixed<2>;
    type Factor<T: Real> = SmallFactor<T, 2>;

    fn dim(&self) -> Fixed<2> {
        Fixed
    }
    fn nx(&self) -> usize {
        0
    }
    fn is_linear(&self) -> bool {
        true
    }
    #[inline(always)]
    fn accel<T: Real>(&self, t: f64, _x: &[T], y: &[T], out: &mut [T]) {
        let (a, b) = (T::from_f64(self.lambda.re), T::from_f64(self.lambda.im));
        let (s, c) = t.sin_cos();
        // lambda (y - phi) + phi', with y - phi formed in T.
        let d0 = y[0] - T::from_f64(s);
        out[0] = a * d0 - b * y[1] + T::from_f64(c);
        out[1] = b * d0 + a * y[1];
    }
    fn new_factor<T: Real>(&self, stages: usize) -> SmallFactor<T, 2> {
        SmallFactor::new(2 * stages)
    }
    fn factor<T: Real>(
        &self,
        f: &mut SmallFactor<T, 2>,
        _hcx: &[T],
        hcv: &[T],
        _at: Option<(&[T], &[T])>,
    ) -> std::result::Result<(), StepError> {
        let Complex { re: a, im: b } = self.lambda;
        let s = (hcv.len() as f64).sqrt().round() as usize;
        let j: Vec<T> = [a, -b, b, a].iter().map(|&v| T::from_f64(v)).collect();
        let mut m = vec![T::zero(); (2 * s) * (2 * s)];
        stage_matrix(s, 2, None, &[], &j, false, &[], hcv, &mut m);
        f.factor_from(&m).map_err(|_| StepError::Singular)
    }
    fn initial(&self, _x: &mut [f64], y: &mut [f64]) {
        y[0] = self.x0;
        y[1] = 0.0;
    }
    fn exact(&self, t: f64, _x: &mut [f64], y: &mut [f64]) {
        if t == 0.0 {
            return self.initial(_x, y);
        }
        // phi(t) + (x0 - phi(0)) e^(lambda t), phi(0) = 0.
        let z = (self.lambda * t).exp() * self.x0;
        y[0] = t.sin() + z.re;
        y[1] = z.im;
    }
    fn amplitude(&self, _x: &[f64], y: &[f64]) -> f64 {
        y[0].hypot(y[1])
    }
    fn monitor(&self) -> Option<Monitor> {
        None
    }
    fn monitor_scale(&self, _h: f64, _x: &[f64], _y: &[f64]) -> f64 {
        0.0
    }
    fn bounded(&self) -> bool {
        self.lambda.re <= 0.0
    }
    fn damped(&self) -> bool {
        false
    }
    fn spectral(&self) -> Spectral {
        // The forcing does not enter the one-step map: its mode is y' = lambda y.
        Spectral::Modes(vec![Mode {
            label: "lambda".into(),
            kind: ModeKind::First {
                re: self.lambda.re,
                im: self.lambda.im,
            },
        }])
    }
    fn homogeneous(&self) -> Option<AnyEquation> {
        // y' = lambda y from the transient's start, or from 1 when there is none.
        let x0 = if self.x0 == 0.0 { 1.0 } else { self.x0 };
        Some(if self.lambda.im == 0.0 {
            AnyEquation::Scalar(super::Scalar::new(self.lambda.re, x0))
        } else {
            AnyEquation::ComplexScalar(super::ComplexScalar::new(self.lambda, x0))
        })
    }
    fn summary(&self) -> EquationSummary {
        let lambda = if self.lambda.im == 0.0 {
            Num(self.lambda.re).to_string()
        } else {
            crate::num::complex(self.lambda)
        };
        EquationSummary {
            name: "prothero-robinson",
            description: format!(
                "prothero-robinson x' = lambda (x - sin t) + cos t, lambda = {lambda}, x0 = {}",
                Num(self.x0)
            ),
            parameters: params(&[
                (
                    "lambda",
                    json!({"re": self.lambda.re, "im": self.lambda.im}),
                ),
                ("x0", json!(self.x0)),
            ]),
            dof: 1,
            first_order: true,
            // The time scale of phi = sin t, not 1 / |lambda|.
            rate: Some(1.0),
            period: Some(2.0 * std::f64::consts::PI),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::equations::tests::assert_satisfies;

    #[test]
    fn exact_solution_satisfies_the_equation() {
        for lambda in [
            Complex::new(-1.0, 0.0),
            Complex::new(-50.0, 0.0),
            Complex::new(-2.0, 3.0),
            Complex::new(0.5, 0.0),
        ] {
            assert_satisfies(&ProtheroRobinson { lambda, x0: 0.7 }, &[0.0, 0.1, 1.0, 3.7]);
        }
    }

    #[test]
    fn exact_solution_is_phi_plus_the_decaying_transient() {
        let e = ProtheroRobinson {
            lambda: Complex::new(-1e4, 0.0),
            x0: 2.0,
        };
        let (mut x, mut y) = ([0.0; 0], [0.0; 2]);
        for t in [1e-4, 0.5, 10.0] {
            e.exact(t, &mut x, &mut y);
            let want = t.sin() + 2.0 * (-1e4 * t).exp();
            assert!((y[0] - want).abs() <= 1e-15 * want.abs().max(1.0), "{y:?}");
            assert_eq!(y[1], 0.0);
        }
    }
}
