//! The first-order test equation `x' = lambda x` (cs533d, the stability lectures), for real and
//! complex `lambda`.

use crate::num::Num;
use serde_json::json;

use super::catalogue::{X0, finite, representable};
use super::{
    AnyEquation, Block, Check, Default, Description, Equation, EquationSummary, Flag, Kind, Mode,
    ModeKind, Monitor, Param, RegionPlane, Spectral, Values, params,
};
use crate::dim::Fixed;
use crate::error::StepError;
use crate::error::{Error, Result};
use crate::linalg::{SmallFactor, stage_matrix};
use crate::real::Real;

pub use nalgebra::Complex;

/// `--lambda`: the eigenvalue, real or complex.
pub static LAMBDA: Flag = Flag {
    name: "lambda",
    kind: Kind::Complex,
    help: "Eigenvalue of the scalar equation, real or complex (`-1`, `2i`, `-1+2i`)",
    note: None,
    value_name: "LAMBDA",
};

static PARAMS: [Param; 2] = [
    Param {
        flag: &LAMBDA,
        default: Default::Number(-1.0),
        meaning: "eigenvalue",
        check: Check::Finite,
    },
    Param {
        flag: &X0,
        default: Default::Number(1.0),
        meaning: "initial position",
        check: Check::Finite,
    },
];

/// `-e scalar`.
pub static SCALAR: Description = Description {
    name: "scalar",
    aliases: &[],
    formula: "x' = lambda x (first order; lambda real or complex, e.g. -1+2i)",
    order: 1,
    params: &PARAMS,
    rate: "|lambda|",
    scaled_label: "dt·|λ|",
    plane: Some(RegionPlane::Complex),
    one_dof: true,
    build,
};

/// A real or complex `lambda` as given (`--lambda`), checked finite and representable.
pub fn read_lambda(v: &Values, p: &Param) -> Result<Complex<f64>> {
    let lambda = v.complex(p);
    let arg = p.flag.long();
    finite(&arg, lambda.re)?;
    finite(&arg, lambda.im)?;
    let given = if lambda.im == 0.0 {
        Num(lambda.re).to_string()
    } else {
        crate::num::complex(lambda)
    };
    representable(&arg, given, lambda.norm(), "|lambda|")?;
    Ok(lambda)
}

fn build(v: &Values) -> Result<AnyEquation> {
    let [lambda, x0] = &PARAMS;
    let x0 = v.real(x0)?;
    let lambda = read_lambda(v, lambda)?;
    Ok(if lambda.im == 0.0 {
        AnyEquation::Scalar(Scalar::new(lambda.re, x0))
    } else {
        AnyEquation::ComplexScalar(ComplexScalar::new(lambda, x0))
    })
}

/// `x' = lambda x` with real `lambda` and exact solution `x0 exp(lambda t)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scalar {
    pub lambda: f64,
    pub x0: f64,
}

impl Scalar {
    pub fn new(lambda: f64, x0: f64) -> Self {
        Scalar { lambda, x0 }
    }
}

/// Factor the stage matrix of a first-order equation with a constant Jacobian `j` (nv x nv).
fn factor_first_order<T: Real, const N: usize>(
    f: &mut SmallFactor<T, N>,
    nv: usize,
    j: &[f64],
    hcv: &[T],
) -> Result<(), StepError> {
    let s = (hcv.len() as f64).sqrt().round() as usize;
    let jt: Vec<T> = j.iter().map(|&v| T::from_f64(v)).collect();
    let mut m = vec![T::zero(); (s * nv) * (s * nv)];
    stage_matrix(s, nv, None, &[], &jt, false, &[], hcv, &mut m);
    f.factor_from(&m).map_err(|_| StepError::Singular)
}

impl Equation for Scalar {
    type Dim = Fixed<1>;
    type Factor<T: Real> = SmallFactor<T, 1>;

    fn dim(&self) -> Fixed<1> {
        Fixed
    }
    fn nx(&self) -> usize {
        0
    }
    fn is_linear(&self) -> bool {
        true
    }
    #[inline(always)]
    fn accel<T: Real>(&self, _t: f64, _x: &[T], y: &[T], out: &mut [T]) {
        out[0] = T::from_f64(self.lambda) * y[0];
    }
    fn new_factor<T: Real>(&self, stages: usize) -> SmallFactor<T, 1> {
        SmallFactor::new(stages)
    }
    fn factor<T: Real>(
        &self,
        f: &mut SmallFactor<T, 1>,
        _hcx: &[T],
        hcv: &[T],
        _at: Option<(&[T], &[T])>,
    ) -> Result<(), StepError> {
        factor_first_order(f, 1, &[self.lambda], hcv)
    }
    fn initial(&self, _x: &mut [f64], y: &mut [f64]) {
        y[0] = self.x0;
    }
    fn exact(&self, t: f64, _x: &mut [f64], y: &mut [f64]) {
        y[0] = self.x0 * (self.lambda * t).exp();
    }
    fn amplitude(&self, _x: &[f64], y: &[f64]) -> f64 {
        y[0].abs()
    }
    fn monitor(&self) -> Option<Monitor> {
        (self.lambda < 0.0 && self.x0 != 0.0).then_some(Monitor {
            block: Block::V,
            index: 0,
        })
    }
    fn monitor_scale(&self, h: f64, _x: &[f64], y: &[f64]) -> f64 {
        y[0].abs() * (1.0 + h * self.lambda.abs())
    }
    fn bounded(&self) -> bool {
        self.lambda <= 0.0
    }
    fn damped(&self) -> bool {
        false
    }
    fn spectral(&self) -> Spectral {
        Spectral::Modes(vec![Mode {
            label: "lambda".into(),
            kind: ModeKind::First {
                re: self.lambda,
                im: 0.0,
            },
        }])
    }
    fn summary(&self) -> EquationSummary {
        let rate = self.lambda.abs();
        EquationSummary {
            name: "scalar",
            description: format!(
                "scalar x' = lambda x, lambda = {}, x0 = {}",
                Num(self.lambda),
                Num(self.x0)
            ),
            parameters: params(&[
                ("lambda", json!({"re": self.lambda, "im": 0.0})),
                ("x0", json!(self.x0)),
            ]),
            dof: 1,
            first_order: true,
            rate: (rate > 0.0 && rate.is_finite()).then_some(rate),
            period: None,
        }
    }
}

/// `x' = lambda x` with complex `lambda = a + b i`, carried as the real pair (Re x, Im x) with
/// the real Jacobian `[[a, -b], [b, a]]`, so that every method runs in real arithmetic and its
/// one-step map has the eigenvalues `R(h lambda)` and its conjugate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComplexScalar {
    pub lambda: Complex<f64>,
    pub x0: f64,
}

impl ComplexScalar {
    pub fn new(lambda: Complex<f64>, x0: f64) -> Self {
        ComplexScalar { lambda, x0 }
    }
}

impl Equation for ComplexScalar {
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
    fn accel<T: Real>(&self, _t: f64, _x: &[T], y: &[T], out: &mut [T]) {
        let (a, b) = (T::from_f64(self.lambda.re), T::from_f64(self.lambda.im));
        out[0] = a * y[0] - b * y[1];
        out[1] = b * y[0] + a * y[1];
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
    ) -> Result<(), StepError> {
        let Complex { re: a, im: b } = self.lambda;
        factor_first_order(f, 2, &[a, -b, b, a], hcv)
    }
    fn initial(&self, _x: &mut [f64], y: &mut [f64]) {
        y[0] = self.x0;
        y[1] = 0.0;
    }
    fn exact(&self, t: f64, _x: &mut [f64], y: &mut [f64]) {
        let z = (self.lambda * t).exp() * self.x0;
        y[0] = z.re;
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
        Spectral::Modes(vec![Mode {
            label: "lambda".into(),
            kind: ModeKind::First {
                re: self.lambda.re,
                im: self.lambda.im,
            },
        }])
    }
    fn summary(&self) -> EquationSummary {
        let rate = self.lambda.norm();
        EquationSummary {
            name: "scalar",
            description: format!(
                "scalar x' = lambda x, lambda = {}, x0 = {}",
                crate::num::complex(self.lambda),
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
            rate: (rate > 0.0 && rate.is_finite()).then_some(rate),
            period: Some(2.0 * std::f64::consts::PI / self.lambda.im.abs()),
        }
    }
}

/// Parse a real or complex number: `-1`, `2.5e3`, `2i`, `-i`, `-1+2i`, `1e-3-4.5i`.
pub fn parse_complex(s: &str) -> Result<Complex<f64>> {
    let bad = || {
        Error::invalid(
            "--lambda",
            s,
            "a real or complex number such as -1, 2i or -1+2i",
        )
    };
    let t: String = s.chars().filter(|c| !c.is_whitespace()).collect();
    if t.is_empty() {
        return Err(bad());
    }
    let num = |p: &str| -> Result<f64> {
        match p {
            "" | "+" => Ok(1.0),
            "-" => Ok(-1.0),
            _ => p.parse::<f64>().map_err(|_| bad()),
        }
    };
    let z = if let Some(body) = t.strip_suffix(['i', 'j']) {
        // Split at the last sign that is not the leading one and not an exponent's.
        let bytes = body.as_bytes();
        let split = (1..bytes.len()).rev().find(|&i| {
            (bytes[i] == b'+' || bytes[i] == b'-') && !matches!(bytes[i - 1], b'e' | b'E')
        });
        match split {
            Some(i) => Complex::new(body[..i].parse().map_err(|_| bad())?, num(&body[i..])?),
            None => Complex::new(0.0, num(body)?),
        }
    } else {
        Complex::new(t.parse().map_err(|_| bad())?, 0.0)
    };
    if z.re.is_finite() && z.im.is_finite() {
        Ok(z)
    } else {
        Err(Error::invalid(
            "--lambda",
            s,
            "a finite real or complex number",
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::equations::tests::assert_satisfies;

    #[test]
    fn parses_complex_forms() {
        let cases = [
            ("-1", (-1.0, 0.0)),
            ("2i", (0.0, 2.0)),
            ("-i", (0.0, -1.0)),
            ("-1+2i", (-1.0, 2.0)),
            ("1e-3-4.5i", (1e-3, -4.5)),
            ("-2e+1+1e-1i", (-20.0, 0.1)),
            ("3-i", (3.0, -1.0)),
        ];
        for (s, (re, im)) in cases {
            let z = parse_complex(s).unwrap();
            assert_eq!((z.re, z.im), (re, im), "{s}");
        }
        for s in ["", "abc", "1+", "i+1", "nan", "inf", "--1", "1+2"] {
            assert!(parse_complex(s).is_err(), "{s} should be rejected");
        }
    }

    #[test]
    fn exact_solution_satisfies_equation() {
        assert_satisfies(&Scalar::new(-1.0, 1.0), &[0.0, 0.5, 3.0]);
        assert_satisfies(
            &ComplexScalar::new(Complex::new(-0.5, 3.0), 2.0),
            &[0.0, 0.5, 3.0],
        );
        assert_satisfies(
            &ComplexScalar::new(Complex::new(0.0, -1.0), 1.0),
            &[0.0, 1.0, 7.0],
        );
    }
}
