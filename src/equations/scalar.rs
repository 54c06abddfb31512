//! The first-order test equation `x' = lambda x` (cs533d, the stability lectures).

use nalgebra::DMatrix;

use super::{Block, Equation};
use crate::error::{Error, Result};

pub use nalgebra::Complex;

/// `x' = lambda x` with exact solution `x(t) = x0 exp(lambda t)`.
///
/// A real `lambda` gives a one-component state. A complex `lambda = a + b i` is carried as the
/// real pair (Re x, Im x) with the real Jacobian `[[a, -b], [b, a]]`, so that every method runs
/// in real arithmetic and its one-step map has the eigenvalues `R(h lambda)` and its conjugate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scalar {
    pub lambda: Complex<f64>,
    pub x0: f64,
}

impl Scalar {
    pub fn new(lambda: Complex<f64>, x0: f64) -> Self {
        Scalar { lambda, x0 }
    }

    fn complex(&self) -> bool {
        self.lambda.im != 0.0
    }
}

impl Equation for Scalar {
    fn dim_x(&self) -> usize {
        0
    }
    fn dim_v(&self) -> usize {
        if self.complex() { 2 } else { 1 }
    }
    fn is_linear(&self) -> bool {
        true
    }
    #[inline(always)]
    fn accel(&self, _t: f64, _x: &[f64], y: &[f64], out: &mut [f64]) {
        let Complex { re: a, im: b } = self.lambda;
        if self.complex() {
            out[0] = a * y[0] - b * y[1];
            out[1] = b * y[0] + a * y[1];
        } else {
            out[0] = a * y[0];
        }
    }
    fn jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        _y: &[f64],
        _jx: &mut DMatrix<f64>,
        jv: &mut DMatrix<f64>,
    ) {
        let Complex { re: a, im: b } = self.lambda;
        if self.complex() {
            jv.copy_from_slice(&[a, b, -b, a]);
        } else {
            jv[(0, 0)] = a;
        }
    }
    fn exact(&self, t: f64, _x: &mut [f64], y: &mut [f64]) {
        let z = (self.lambda * t).exp() * self.x0;
        y[0] = z.re;
        if self.complex() {
            y[1] = z.im;
        }
    }
    fn amplitude(&self, _x: &[f64], y: &[f64]) -> f64 {
        y.iter().map(|c| c * c).sum::<f64>().sqrt()
    }
    fn monotone_component(&self) -> Option<Block> {
        (!self.complex() && self.lambda.re < 0.0 && self.x0 != 0.0).then_some(Block::V)
    }
    fn bounded(&self) -> bool {
        self.lambda.re <= 0.0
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
        assert_satisfies(&Scalar::new(Complex::new(-1.0, 0.0), 1.0), &[0.0, 0.5, 3.0]);
        assert_satisfies(&Scalar::new(Complex::new(-0.5, 3.0), 2.0), &[0.0, 0.5, 3.0]);
        assert_satisfies(&Scalar::new(Complex::new(0.0, -1.0), 1.0), &[0.0, 1.0, 7.0]);
    }
}
